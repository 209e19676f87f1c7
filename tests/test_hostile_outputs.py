"""Hostile output paths: ``-o`` where no output may go, links, replacement, bytes, plot files.

Where the expected behaviour comes from: ``docs/design.md``, "Safety" and the docstrings of
``flickervideo.io.outdir`` (the current folder, a mount point and names longer than the file
system allows are refused; a symbolic link is followed, the folder it points to replaced; only
an earlier output of the same kind, recognised by its record and its files, is replaced without
``--overwrite``, and never a folder holding the command's input), ``flickervideo.io.atomic``
(hidden names fit ``NAME_MAX``) and ``flickervideo.cli.plot`` (the extension chooses the format;
a folder gets the default name; an existing file needs ``--overwrite`` unless it is an earlier
plot). The rule for each refusal: exit status 2, one line naming the path, nothing left behind.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from _cli import run_cli

from flickervideo import __version__
from flickervideo.io.atomic import hidden_name, name_max
from flickervideo.io.outkind import OutputKind
from flickervideo.measure.report import OUTPUT as MEASURE_OUTPUT
from flickervideo.render.manifest import OUTPUT as RENDER_OUTPUT
from flickervideo.study.report import OUTPUT as STUDY_OUTPUT
from flickervideo.sweep.run import OUTPUT as SWEEP_OUTPUT

SCENE = """\
name: small
camera: {width: 32, height: 24, fps: 30, frames: 4, exposure_ms: 5}
background: {level: 0.1}
lights:
  - name: a
    rect: [4, 4, 12, 10]
    source: {kind: pwm, frequency_hz: 70, duty_cycle: 0.3, offset: 0.2, contrast: 1}
output:
  formats: [exr, mp4]
  video: {preset: ultrafast}
"""


def _scene(folder: Path, name: str = "small.yaml") -> Path:
    p = folder / name
    p.write_text(SCENE)
    return p


def _hidden(parent: Path) -> list[str]:
    """Hidden entries (temporary folders, locks) left in ``parent``."""
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _refused(rc: int, stdout: str, err: str, *needles: str) -> None:
    assert rc == 2 and stdout == "", err
    assert err.startswith("flickervideo: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for n in needles:
        assert n in err, err


def _render(scene: Path, out: Path | str, *more: str) -> tuple[int, str, str]:
    return run_cli(["render", str(scene), "-o", str(out), "-q", *more])


# ---------------------------------------------------------------------------------------------
# 1. targets that cannot be renamed, and long names


@pytest.mark.parametrize("given", [".", "..", "./"])
def test_output_that_is_or_holds_the_current_folder_is_refused(tmp_path, monkeypatch, given):
    work = tmp_path / "work"
    work.mkdir()
    scene = _scene(tmp_path)
    monkeypatch.chdir(work)
    _refused(*_render(scene, given), f"{Path(given)}: is the current folder or holds it")
    assert list(work.iterdir()) == [] and _hidden(tmp_path) == []


def test_output_that_is_a_mount_point_is_refused(tmp_path):
    mount = next((p for p in ("/dev/shm", "/proc", "/sys", "/dev") if os.path.ismount(p)), None)
    if mount is None:
        pytest.skip("no mount point to try")
    _refused(*_render(_scene(tmp_path), mount), f"{mount}: is a mount point")
    assert not any(n.startswith(f".{Path(mount).name}.") for n in os.listdir(Path(mount).parent))


@pytest.mark.parametrize("length", [238, 247, 250, 255])
def test_folder_names_up_to_name_max_render_and_rerender(tmp_path, length):
    if name_max(tmp_path) < length:
        pytest.skip(f"this file system takes names of at most {name_max(tmp_path)} bytes")
    scene = _scene(tmp_path)
    out = tmp_path / ("n" * length)
    for _ in range(2):  # the second run replaces the first
        rc, _, err = _render(scene, out, "--format", "exr")
        assert rc == 0, err
    assert (out / "run.json").is_file() and _hidden(tmp_path) == []


def test_a_name_longer_than_name_max_is_refused(tmp_path):
    limit = name_max(tmp_path)
    out = tmp_path / ("n" * (limit + 1))
    _refused(*_render(_scene(tmp_path), out), f"the name is {limit + 1} bytes long")
    assert _hidden(tmp_path) == []


@pytest.mark.parametrize("length", [1, 200, 238, 255])
@pytest.mark.parametrize("kind", ["partial", "old", "lock", "sweep-partial"])
def test_hidden_names_fit_name_max(tmp_path, length, kind):
    target = tmp_path / ("é" * (length // 2) + "x" * (length % 2))
    for unique in (True, False):
        name = hidden_name(target, kind, unique=unique).name
        assert name.startswith(".") and len(os.fsencode(name)) <= name_max(tmp_path)
        name.encode("utf-8")  # always text: the libraries that write take UTF-8 paths
    other = tmp_path / ("é" * (length // 2) + "y" * (length % 2 + 1))
    assert hidden_name(target, kind, unique=False) != hidden_name(other, kind, unique=False)


# ---------------------------------------------------------------------------------------------
# 2. symbolic links


def test_symlink_to_an_earlier_render_is_followed(tmp_path):
    scene = _scene(tmp_path)
    real = tmp_path / "real"
    assert _render(scene, real, "--format", "exr")[0] == 0
    link = tmp_path / "link"
    link.symlink_to(real)
    rc, _, err = _render(scene, link, "--format", "exr", "--frames", "2")
    assert rc == 0, err
    assert link.is_symlink() and os.readlink(link) == str(real)  # the link stays
    assert sorted(p.name for p in (real / "frames").iterdir()) == ["000000.exr", "000001.exr"]
    assert _hidden(tmp_path) == []  # no .real.old-* nor .link.*


def test_dangling_symlink_is_refused(tmp_path):
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "nowhere")
    _refused(*_render(_scene(tmp_path), link), "is a symbolic link to", "which does not exist")
    assert link.is_symlink() and not (tmp_path / "nowhere").exists()
    assert _hidden(tmp_path) == []


def test_symlink_to_a_folder_of_other_files_is_refused(tmp_path):
    other = tmp_path / "photos"
    other.mkdir()
    (other / "a.jpg").write_bytes(b"precious")
    (tmp_path / "link").symlink_to(other)
    _refused(*_render(_scene(tmp_path), tmp_path / "link"), "--overwrite")
    assert _tree(other) == {"a.jpg": b"precious"}


# ---------------------------------------------------------------------------------------------
# 3. replacement only of the tool's own outputs


def _record(kind: str | None, **more: object) -> str:
    rec: dict[str, object] = {"software": {"flickervideo": __version__}, **more}
    if kind is not None:
        rec["kind"] = kind
    return json.dumps(rec)


@pytest.mark.parametrize(
    ("kind", "record", "files"),
    [
        (RENDER_OUTPUT, _record("flickervideo render"), ["rois.json", "frames/000000.exr"]),
        (STUDY_OUTPUT, _record("flickervideo study p2020"), ["results.csv", "fmi_1ms.png"]),
        (SWEEP_OUTPUT, _record("flickervideo sweep"), ["results/part-000000.parquet"]),
        (MEASURE_OUTPUT, _record("render", rois=[], notes=[], input="x"), ["timeseries.csv"]),
    ],
)
def test_output_kinds_recognise_their_own_folders_only(tmp_path, kind: OutputKind, record, files):
    folder = tmp_path / "out"
    for f in files:
        (folder / f).parent.mkdir(parents=True, exist_ok=True)
        (folder / f).write_bytes(b"x")
    (folder / kind.marker).write_text(record)
    assert kind.reason(folder) is None
    (folder / "notes.txt").write_text("mine")  # anything else: not an earlier output
    assert "notes.txt" in str(kind.reason(folder))
    (folder / "notes.txt").unlink()
    (folder / kind.marker).write_text("{}")  # a record that is not flickervideo's
    assert "is not the record of a flickervideo" in str(kind.reason(folder))
    (folder / kind.marker).unlink()
    (folder / kind.marker).symlink_to(tmp_path / "elsewhere.json")
    assert "no " + kind.marker in str(kind.reason(folder))


def test_folder_with_a_foreign_run_json_is_refused(tmp_path):
    out = tmp_path / "project"
    out.mkdir()
    (out / "run.json").write_text('{"job": 17}')
    (out / "thesis.tex").write_text("precious")
    before = _tree(out)
    _refused(*_render(_scene(tmp_path), out), "is not the record of a flickervideo render")
    assert _tree(out) == before and _hidden(tmp_path) == []


def test_earlier_render_with_a_file_added_is_refused(tmp_path):
    scene = _scene(tmp_path)
    out = tmp_path / "out"
    assert _render(scene, out, "--format", "exr")[0] == 0
    (out / "my_notes.txt").write_text("precious")
    before = _tree(out)
    _refused(*_render(scene, out, "--format", "exr"), "my_notes.txt", "--overwrite")
    assert _tree(out) == before


def test_overwrite_refuses_a_target_holding_the_scene(tmp_path):
    out = tmp_path / "project"
    out.mkdir()
    scene = _scene(out)
    _refused(*_render(scene, out, "--overwrite"), "holds an input of this command")
    assert scene.read_text() == SCENE and _hidden(tmp_path) == []


def test_overwrite_refuses_a_target_holding_the_measured_video(tmp_path):
    out = tmp_path / "r"
    assert _render(_scene(tmp_path), out)[0] == 0
    before = _tree(out)
    argv = ["measure", str(out / "video.mp4"), "--rois", str(out / "rois.json"), "-q"]
    _refused(*run_cli([*argv, "-o", str(out), "--overwrite"]), "holds an input of this command")
    _refused(*run_cli(["measure", str(out), "-q", "-o", str(out), "--overwrite"]), "is an input")
    assert _tree(out) == before


def test_overwrite_refuses_a_target_holding_the_roi_file(tmp_path):
    r = tmp_path / "r"
    assert _render(_scene(tmp_path), r)[0] == 0
    out = tmp_path / "m"
    out.mkdir()
    rois = out / "rois.json"
    rois.write_bytes((r / "rois.json").read_bytes())
    argv = ["measure", str(r / "video.mp4"), "--rois", str(rois), "-q", "-o", str(out)]
    _refused(*run_cli([*argv, "--overwrite"]), f"({rois})")
    assert rois.read_bytes() == (r / "rois.json").read_bytes()


def test_render_folder_as_measure_output_is_refused(tmp_path):
    scene = _scene(tmp_path)
    r1, r2 = tmp_path / "r1", tmp_path / "r2"
    assert _render(scene, r1)[0] == 0 and _render(scene, r2)[0] == 0
    before = _tree(r2)
    _refused(*run_cli(["measure", str(r1), "-q", "-o", str(r2)]), "no metrics.json", "--overwrite")
    assert _tree(r2) == before


# ---------------------------------------------------------------------------------------------
# 4. paths that are not UTF-8


def _bytes_name(folder: Path, raw: bytes) -> Path:
    p = folder / os.fsdecode(raw)
    try:
        p.mkdir()
        p.rmdir()
    except (OSError, UnicodeError):
        pytest.skip("this file system takes no names that are not UTF-8")
    return p


def test_render_and_measure_into_folders_that_are_not_utf8(tmp_path):
    out = _bytes_name(tmp_path, b"render\xff")
    rc, _, err = _render(_scene(tmp_path), out, "--format", "exr,mp4,mkv")
    assert rc == 0, err
    assert (out / "frames" / "000000.exr").is_file() and (out / "video_lossless.mkv").is_file()
    m = _bytes_name(tmp_path, b"measure\xfe")
    rc, _, err = run_cli(["measure", str(out), "-q", "-o", str(m)])
    assert rc == 0, err
    for name in ("metrics.json", "timeseries.png", "rois.png", "metrics.png"):
        assert (m / name).stat().st_size > 0
    assert _hidden(tmp_path) == []


def test_scene_file_name_that_is_not_utf8(tmp_path):
    folder = _bytes_name(tmp_path, b"scenes\xff")
    folder.mkdir()
    scene = _scene(folder, os.fsdecode(b"sc\xe9ne.yaml"))
    out = tmp_path / "out"
    rc, _, err = _render(scene, out, "--format", "exr")
    assert rc == 0, err
    json.loads((out / "run.json").read_text(encoding="utf-8"))


# ---------------------------------------------------------------------------------------------
# 5. plot


def _plot(scene: Path, *more: str) -> tuple[int, str, str]:
    return run_cli(["plot", str(scene), "--frames", "1", "--rows", "2", *more])


MAGIC = {
    "a.png": b"\x89PNG",
    "a.jpg": b"\xff\xd8\xff",
    "a.JPEG": b"\xff\xd8\xff",
    "a.pdf": b"%PDF",
    "a.svg": b"<?xml",
}


@pytest.mark.parametrize("name", sorted(MAGIC))
def test_plot_chooses_the_format_by_extension(tmp_path, name):
    out = tmp_path / name
    rc, stdout, err = _plot(_scene(tmp_path), "-o", str(out))
    assert rc == 0 and stdout == f"wrote {out}\n", err
    assert out.read_bytes().startswith(MAGIC[name])
    assert _hidden(tmp_path) == []


@pytest.mark.parametrize("name", ["a.xyz", "a.gif.txt", "noextension"])
def test_plot_refuses_an_unknown_extension(tmp_path, name):
    _refused(*_plot(_scene(tmp_path), "-o", str(tmp_path / name)), "chosen by it", ".png")
    assert not (tmp_path / name).exists() and _hidden(tmp_path) == []


@pytest.mark.parametrize("trailing", ["", "/"])
def test_plot_into_a_folder_writes_the_default_name(tmp_path, trailing):
    folder = tmp_path / "figs"
    if not trailing:
        folder.mkdir()
    rc, _, err = _plot(_scene(tmp_path), "-o", f"{folder}{trailing}")
    assert rc == 0, err
    assert (folder / "small_timing.png").read_bytes().startswith(b"\x89PNG")


def test_plot_refuses_an_existing_file_without_overwrite(tmp_path):
    out = tmp_path / "a.png"
    out.write_bytes(b"precious")
    scene = _scene(tmp_path)
    _refused(*_plot(scene, "-o", str(out)), f"{out}: exists", "--overwrite")
    assert out.read_bytes() == b"precious"
    assert _plot(scene, "-o", str(out), "--overwrite")[0] == 0
    assert out.read_bytes().startswith(b"\x89PNG")
    rc, _, err = _plot(scene, "-o", str(out))  # now an earlier plot: replaced without asking
    assert rc == 0, err
    assert _hidden(tmp_path) == []


def test_plot_refuses_to_replace_its_scene(tmp_path):
    scene = tmp_path / "scene.svg"  # a scene file that happens to be named like a figure
    scene.write_text(SCENE)
    _refused(*_plot(scene, "-o", str(scene), "--overwrite"), "is an input of this command")
    assert scene.read_text() == SCENE
