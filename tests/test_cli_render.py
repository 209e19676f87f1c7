"""``flickervideo render`` on the command line: outputs, atomicity and errors.

Where the expected behaviour comes from: ``docs/design.md``, "Outputs" (a render writes one
folder) and ``docs/design.md``, "Safety" (files appear whole or not at all),
``flickervideo.io.outdir`` (a non-empty folder that is not an earlier render, recognised by its
``run.json``, is refused unless ``--overwrite``; work goes to a hidden ``.NAME.partial-*`` folder
beside the target, removed when the run fails) and the CLI module docstring (library errors are one
line on stderr, exit status 2; an interrupted render exits 130 and writes nothing). Frame counts are
the scene's (or ``--frames N``). Failures are injected by replacing the EXR and video writers the
renderer calls with ones that raise after a few frames.
"""

from __future__ import annotations

import json
from pathlib import Path

import av
import pytest
from _cli import run_cli

import flickervideo.io.exr as exr_mod
import flickervideo.io.video_writer as video_writer_mod
from flickervideo.cli import main
from flickervideo.errors import InputError

SCENE = """\
name: small
camera: {width: 64, height: 48, fps: 30, frames: 10, exposure_ms: 5}
background: {level: 0.1}
lights:
  - name: a
    rect: [10, 8, 20, 16]
    source: {kind: pwm, frequency_hz: 70, duty_cycle: 0.3, offset: 0.2, contrast: 1}
output:
  formats: [exr, mp4]
  video: {preset: ultrafast}
"""


def _scene(tmp_path: Path, text: str = SCENE) -> Path:
    p = tmp_path / "small.yaml"
    p.write_text(text)
    return p


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def _hidden(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def test_render_writes_the_scene_formats(tmp_path):
    out = tmp_path / "runs" / "out"
    rc, stdout, err = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q"])
    assert rc == 0 and err == ""
    assert stdout == f"wrote {out}/ (frames/, video.mp4, run.json, rois.json, groundtruth.csv)\n"
    assert sorted(p.name for p in out.iterdir()) == [
        "frames", "groundtruth.csv", "rois.json", "run.json", "video.mp4",
    ]  # fmt: skip
    assert len(list((out / "frames").iterdir())) == 10
    assert _hidden(out.parent) == []


def test_run_json_records_the_command_that_was_run(tmp_path):
    scene = _scene(tmp_path)
    out = tmp_path / "out"
    argv = ["render", str(scene), "-o", str(out), "-q", "--format", "exr"]
    assert run_cli(argv)[0] == 0
    command = json.loads((out / "run.json").read_text())["command"]
    assert command[-len(argv) :] == argv, command


def test_render_default_output_folder_is_outputs_scene_name(tmp_path, monkeypatch):
    scene = _scene(tmp_path)
    monkeypatch.chdir(tmp_path)
    rc, _, _ = run_cli(["render", str(scene), "-q", "--format", "exr"])
    assert rc == 0
    assert (tmp_path / "outputs" / "small" / "run.json").is_file()


@pytest.mark.parametrize("n", [1, 3, 9])
def test_render_frames_n_renders_n_frames(tmp_path, n):
    out = tmp_path / "out"
    rc, _, _ = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q", "--frames", str(n)])
    assert rc == 0
    assert sorted(p.name for p in (out / "frames").iterdir()) == [f"{k:06d}.exr" for k in range(n)]
    run = json.loads((out / "run.json").read_text())
    assert run["timing"]["frames"] == n and run["scene"]["camera"]["frames"] == n
    assert len((out / "groundtruth.csv").read_text().splitlines()) == n + 1
    with av.open(str(out / "video.mp4")) as c:
        assert c.streams.video[0].frames == n


def test_render_frames_0_is_refused(tmp_path):
    out = tmp_path / "out"
    rc, _, err = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q", "--frames", "0"])
    assert rc == 2 and "frames must be an integer >= 1, got 0" in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("fmt", "files"),
    [
        ("exr", ["frames", "groundtruth.csv", "rois.json", "run.json"]),
        ("mkv", ["groundtruth.csv", "rois.json", "run.json", "video_lossless.mkv"]),
        ("exr, mp4 ,mkv", ["frames", "groundtruth.csv", "rois.json", "run.json", "video.mp4",
                           "video_lossless.mkv"]),
    ],
)  # fmt: skip
def test_render_format_option(tmp_path, fmt, files):
    out = tmp_path / "out"
    rc, _, _ = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q", "--format", fmt,
                     "--frames", "2"])  # fmt: skip
    assert rc == 0
    assert sorted(p.name for p in out.iterdir()) == files
    run = json.loads((out / "run.json").read_text())
    assert run["outputs"]["formats"] == [f.strip() for f in fmt.split(",")]


@pytest.mark.parametrize("fmt", ["gif", "exr,avi"])
def test_render_unknown_format_is_a_clear_error(tmp_path, fmt):
    out = tmp_path / "out"
    rc, stdout, err = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q", "--format",
                            fmt])  # fmt: skip
    bad = fmt.split(",")[-1]
    assert rc == 2 and stdout == ""
    assert err == (
        f"flickervideo: error: format {bad!r} is invalid, it must be one of ('exr', 'mp4', 'mkv')\n"
    )
    assert not out.exists() and _hidden(tmp_path) == []


def test_render_refuses_a_folder_holding_other_files(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("precious")
    (out / "sub").mkdir()
    (out / "sub" / "data.bin").write_bytes(b"\x00\x01")
    before = _snapshot(out)
    rc, stdout, err = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q"])
    assert rc == 2 and stdout == ""
    assert err.startswith(f"flickervideo: error: {out}: folder holds other files")
    assert "--overwrite" in err
    assert _snapshot(out) == before
    assert _hidden(tmp_path) == []


def test_render_overwrite_replaces_such_a_folder(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("old")
    rc, _, _ = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q", "--overwrite",
                     "--format", "exr"])  # fmt: skip
    assert rc == 0
    assert not (out / "notes.txt").exists() and (out / "run.json").is_file()


def test_render_into_an_empty_folder(tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    rc, _, _ = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q", "--format", "exr"])
    assert rc == 0 and (out / "run.json").is_file()


def test_render_onto_a_file_is_refused(tmp_path):
    out = tmp_path / "file"
    out.write_text("x")
    rc, _, err = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q"])
    assert rc == 2 and f"{out}: exists and is not a folder" in err
    assert out.read_text() == "x"


def test_rerender_replaces_an_earlier_render(tmp_path):
    scene = _scene(tmp_path)
    out = tmp_path / "out"
    assert run_cli(["render", str(scene), "-o", str(out), "-q", "--format", "exr"])[0] == 0
    (out / "report.html").write_text("left from before")  # a file a render folder may hold
    first = json.loads((out / "run.json").read_text())
    assert first["timing"]["frames"] == 10
    assert run_cli(["render", str(scene), "-o", str(out), "-q", "--frames", "4",
                 "--format", "exr,mkv"])[0] == 0  # fmt: skip
    assert not (out / "report.html").exists()
    assert len(list((out / "frames").iterdir())) == 4
    assert (out / "video_lossless.mkv").is_file()
    assert json.loads((out / "run.json").read_text())["timing"]["frames"] == 4
    assert _hidden(tmp_path) == []


def _failing_exr(monkeypatch, after: int, exc: BaseException):
    real = exr_mod.write_exr  # the writer looks it up when it writes
    calls = []

    def write_exr(*args, **kwargs):
        if len(calls) == after:
            raise exc
        calls.append(1)
        real(*args, **kwargs)

    monkeypatch.setattr(exr_mod, "write_exr", write_exr)
    return calls


def test_failure_during_rendering_leaves_nothing(tmp_path, monkeypatch):
    calls = _failing_exr(monkeypatch, 3, InputError("disk full (injected)"))
    out = tmp_path / "out"
    rc, stdout, err = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q",
                            "--format", "exr,mp4,mkv"])  # fmt: skip
    assert len(calls) == 3  # three frames were written before the failure
    assert rc == 2 and stdout == "" and "disk full (injected)" in err
    assert not out.exists()
    assert _hidden(tmp_path) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.yaml"]


def test_failure_during_a_rerender_keeps_the_earlier_render(tmp_path, monkeypatch):
    scene = _scene(tmp_path)
    out = tmp_path / "out"
    assert run_cli(["render", str(scene), "-o", str(out), "-q", "--format", "exr,mp4"])[0] == 0
    before = _snapshot(out)
    _failing_exr(monkeypatch, 2, InputError("injected"))
    rc, _, _ = run_cli(["render", str(scene), "-o", str(out), "-q", "--frames", "5"])
    assert rc == 2
    assert _snapshot(out) == before
    assert _hidden(tmp_path) == []


def test_unexpected_exception_propagates_and_leaves_nothing(tmp_path, monkeypatch):
    real = video_writer_mod.VideoWriter

    class Exploding(real):
        def write(self, frame):
            if self.frames == 4:
                raise RuntimeError("encoder crashed (injected)")
            super().write(frame)

    monkeypatch.setattr(video_writer_mod, "VideoWriter", Exploding)
    out = tmp_path / "out"
    with pytest.raises(RuntimeError, match="injected"):
        main(["render", str(_scene(tmp_path)), "-o", str(out), "-q", "--format", "mp4,mkv"])
    assert not out.exists()
    assert _hidden(tmp_path) == []


def test_interrupted_render_exits_130_and_writes_nothing(tmp_path, monkeypatch):
    _failing_exr(monkeypatch, 2, KeyboardInterrupt())
    out = tmp_path / "out"
    rc, _, err = run_cli(["render", str(_scene(tmp_path)), "-o", str(out), "-q"])
    assert rc == 130
    assert f"render interrupted; nothing was written to {out}" in err
    assert not out.exists() and _hidden(tmp_path) == []


def test_render_of_a_bad_scene_is_a_clear_error(tmp_path):
    scene = _scene(tmp_path, SCENE.replace("duty_cycle: 0.3", "duty_cycle: 1.3"))
    out = tmp_path / "out"
    rc, _, err = run_cli(["render", str(scene), "-o", str(out), "-q"])
    assert rc == 2
    assert err == (
        f"flickervideo: error: {scene}:7: lights[0].source.duty_cycle: must be in (0, 1), got 1.3\n"
    )
    assert not out.exists()


def test_render_of_a_missing_scene(tmp_path):
    rc, _, err = run_cli(["render", str(tmp_path / "nope.yaml"), "-o", str(tmp_path / "o"), "-q"])
    assert rc == 2 and "nope.yaml: scene file not found" in err
