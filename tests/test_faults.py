"""Faults a run meets: signals, SIGKILL, a full disk, a second run into the same target.

Where the expected behaviour comes from: ``docs/design.md``, "Safety" (signals, full disks,
locks) and the docstrings of ``flickervideo.io.interrupts`` (SIGINT, SIGTERM and SIGHUP stop a
command as Ctrl-C does, exit status 128 + the signal's number), ``flickervideo.io.locks`` (a target
is locked while a run writes it; a second run refuses at once, naming the first; a temporary folder
is stale when no live process holds its owner record's lock) and ``flickervideo.io.outdir``
(holding the lock, a run removes what killed runs left; a full disk, ENOSPC, EDQUOT or EFBIG,
is one error line naming the target, with nothing left behind).

Signals and SIGKILL are sent to real ``flickervideo`` processes. A full disk is made three ways:
``RLIMIT_FSIZE`` in the child (Python ignores SIGXFSZ, so a write past the limit fails with
EFBIG), a small tmpfs inside a private mount namespace (``unshare``, where the machine allows
it), and ``OSError(ENOSPC)`` injected in-process at each place a command writes.
"""

from __future__ import annotations

import errno
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from _cli import run_cli

from flickervideo.errors import InputError
from flickervideo.io.locks import claim, hold, is_stale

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
#: Frames of a render that runs long enough to be stopped (it never gets to the end).
LONG = "20000"
STUDY = ["study", "p2020", "--frequencies", "90,100", "--duty-cycles", "0.1", "--exposures-ms",
         "1,5", "-q"]  # fmt: skip


def _scene(folder: Path) -> Path:
    p = folder / "small.yaml"
    p.write_text(SCENE)
    return p


def _hidden(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def _command(*args: str) -> list[str]:
    return [sys.executable, "-m", "flickervideo", *args]


def _start_render(scene: Path, out: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        _command("render", str(scene), "-o", str(out), "-q", "--frames", LONG),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=out.parent,
    )


def _wait_for_frames(proc: subprocess.Popen[str], parent: Path, n: int = 2) -> None:
    """Wait until the render's partial folder holds ``n`` frames."""
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        frames = [f for p in parent.glob(".out.partial-*") for f in p.glob("frames/*.exr")]
        if len(frames) >= n:
            return
        time.sleep(0.05)
    proc.kill()
    pytest.fail("the render wrote no frames within 60 s")


@pytest.fixture
def earlier(tmp_path) -> tuple[Path, Path, dict[str, bytes]]:
    """A scene and an earlier render of it at ``tmp_path/out``, with its files' bytes."""
    scene = _scene(tmp_path)
    out = tmp_path / "out"
    assert run_cli(["render", str(scene), "-o", str(out), "-q"])[0] == 0
    files = {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    return scene, out, files


# ---------------------------------------------------------------------------------------------
# signals


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_signal_mid_render_leaves_the_earlier_render_and_nothing_else(earlier, sig):
    scene, out, files = earlier
    proc = _start_render(scene, out)
    _wait_for_frames(proc, out.parent)
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, stderr
    assert stdout == "" and "Traceback" not in stderr
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("flickervideo: render interrupted") and str(out) in last
    if sig != signal.SIGINT:
        assert signal.Signals(sig).name in last
    now = {str(p.relative_to(out)): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert now == files
    assert _hidden(out.parent) == []


def test_sigkill_mid_render_then_a_rerun_removes_what_it_left(earlier):
    scene, out, files = earlier
    proc = _start_render(scene, out)
    _wait_for_frames(proc, out.parent)
    proc.kill()
    proc.communicate(timeout=60)
    left = _hidden(out.parent)
    assert any(n.startswith(".out.partial-") for n in left), left  # SIGKILL cannot be caught
    assert (out / "run.json").read_bytes() == files["run.json"]
    rc, _, err = run_cli(["render", str(scene), "-o", str(out), "-q", "--frames", "2"])
    assert rc == 0, err
    assert _hidden(out.parent) == []  # the killed run's partial folder and lock are gone
    assert len(list((out / "frames").iterdir())) == 2


def test_a_live_runs_temporary_folder_is_not_stale(tmp_path):
    folder = tmp_path / ".out.partial-0123abcd"
    folder.mkdir()
    fd = claim(folder)
    try:
        assert not is_stale(folder)  # its owner (this process) holds the record's lock
    finally:
        os.close(fd)
    assert is_stale(folder)  # what a dead process leaves: the kernel dropped its lock
    shutil.rmtree(folder)
    folder.mkdir()
    assert is_stale(folder)  # no record at all: its maker died before writing it


# ---------------------------------------------------------------------------------------------
# two runs into the same target


def test_a_second_render_into_the_same_target_refuses(earlier):
    scene, out, _ = earlier
    proc = _start_render(scene, out)
    _wait_for_frames(proc, out.parent)
    try:
        rc, stdout, err = run_cli(["render", str(scene), "-o", str(out), "-q", "--frames", "2"])
        assert rc == 2 and stdout == ""
        assert err.count("\n") == 1 and f"{out}: another flickervideo process" in err
        assert f"pid {proc.pid}" in err and "is writing it" in err
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM
    assert _hidden(out.parent) == []  # the lock file went with the first run
    assert run_cli(["render", str(scene), "-o", str(out), "-q", "--frames", "2"])[0] == 0


def test_the_lock_is_reentrant_and_refuses_other_holders(tmp_path):
    target = tmp_path / "out"
    with hold(target), hold(target):  # the same process may take it again
        assert _hidden(tmp_path) == [".out.lock"]
        child = subprocess.run(
            [sys.executable, "-c", "import sys; from flickervideo.io.locks import hold\n"
             f"with hold({str(target)!r}): pass"],
            capture_output=True, text=True, timeout=60, check=False,
        )  # fmt: skip
        assert child.returncode != 0 and "another flickervideo process" in child.stderr
    assert _hidden(tmp_path) == []


# ---------------------------------------------------------------------------------------------
# a full disk


def _file_size_limit(n: int):
    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (n, n))

    return limit


def _full_disk_commands(tmp_path: Path, rendered: Path) -> dict[str, list[str]]:
    scene = _scene(tmp_path)
    return {
        "render": "render traffic_light -o target -q --format exr,mp4,mkv --frames 10".split(),
        "measure": ["measure", str(rendered), "-o", "target", "-q"],
        "study": [*STUDY, "-o", "target"],
        "sweep": ["sweep", "p2020", "-o", "target", "-q", "--workers", "1"],
        "plot": ["plot", str(scene), "-o", "target.png", "--frames", "1"],
    }


@pytest.mark.parametrize("limit", [2_000, 20_000])  # at the first file, or later (figures, MKV)
def test_full_disk_by_file_size_limit(tmp_path, earlier, limit):
    _, rendered, _ = earlier
    work = tmp_path / "work"
    work.mkdir()
    for name, args in _full_disk_commands(tmp_path, rendered).items():
        proc = subprocess.run(
            _command(*args),
            capture_output=True,
            text=True,
            cwd=work,
            timeout=120,
            preexec_fn=_file_size_limit(limit),
            check=False,
        )
        assert proc.returncode == 2, (name, proc.stderr)
        last = proc.stderr.splitlines()[-1]  # after the note --frames 10 gives
        assert "Traceback" not in proc.stderr, proc.stderr
        assert last.startswith("flickervideo: error: target"), proc.stderr
        assert "not written: the disk is full" in last, proc.stderr
        left = sorted(os.listdir(work))
        if name == "sweep" and left:  # finished chunks are kept, and said to be, for --resume
            assert left == [".target.sweep-partial"] and "for --resume" in last, last
            shutil.rmtree(work / left[0])
        assert sorted(os.listdir(work)) == [], (name, os.listdir(work))


def test_full_disk_on_a_small_tmpfs(tmp_path):
    unshare = shutil.which("unshare")
    if unshare is None:
        pytest.skip("no unshare(1)")
    probe = subprocess.run([unshare, "-rm", "true"], capture_output=True, check=False)
    if probe.returncode != 0:
        pytest.skip("no private mount namespace here (unprivileged user namespaces are off)")
    disk = tmp_path / "disk"
    disk.mkdir()
    scene = _scene(tmp_path)
    script = (
        f"mount -t tmpfs -o size=200k tmpfs {disk} || exit 77; cd {disk}; "
        f"{sys.executable} -m flickervideo render {scene} -o target -q --frames 200; "
        "echo rc=$?; ls -A"
    )
    proc = subprocess.run(
        [unshare, "-rm", "sh", "-c", script], capture_output=True, text=True, timeout=120
    )
    if proc.returncode == 77:
        pytest.skip("tmpfs cannot be mounted here")
    assert proc.stdout == "rc=2\n", (proc.stdout, proc.stderr)  # and nothing on the disk
    last = proc.stderr.splitlines()[-1]  # after the note --frames 200 gives
    assert "Traceback" not in proc.stderr and last.startswith("flickervideo: error: target: ")
    assert "No space left on device" in last and "nothing was left behind" in last


def _enospc(*args: object, **kwargs: object) -> None:
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), "injected")


@pytest.mark.parametrize(
    ("site", "args"),
    [
        ("flickervideo.io.exr.write_exr", ["render", "SCENE", "--format", "exr"]),
        ("flickervideo.render.manifest.write_json", ["render", "SCENE", "--format", "exr"]),
        ("flickervideo.measure.report.write_json", ["measure", "RENDERED"]),
        ("flickervideo.study.report.write_json", STUDY),
        ("flickervideo.sweep.cluster.write_json", ["sweep", "p2020", "--workers", "1"]),
        ("flickervideo.sweep.cluster.write_json", ["dataset", "led_patch", "--workers", "1"]),
    ],
)
def test_full_disk_injected_at_each_write_site(tmp_path, earlier, monkeypatch, site, args):
    scene, rendered, _ = earlier
    monkeypatch.setattr(site, _enospc)
    out = tmp_path / "full" / "target"
    argv = [{"SCENE": str(scene), "RENDERED": str(rendered)}.get(a, a) for a in args]
    rc, stdout, err = run_cli([*argv, "-o", str(out), "-q"])
    assert rc == 2 and stdout == "", err
    assert err == f"flickervideo: error: {out}: not written: the disk is full (No space left on " \
                  "device); nothing was left behind\n"  # fmt: skip
    assert not (tmp_path / "full").exists() or os.listdir(tmp_path / "full") == []


def test_input_error_for_a_full_disk_is_raised_by_the_library(tmp_path, monkeypatch):
    from flickervideo.render import render
    from flickervideo.scene import load_scene

    monkeypatch.setattr("flickervideo.render.manifest.write_json", _enospc)
    with pytest.raises(InputError, match=r"out: not written: the disk is full"):
        render(load_scene(_scene(tmp_path)), tmp_path / "out", formats=["exr"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.yaml"]
