"""The README's Quick start is what CI runs, and its test line sets up the tools it needs.

The promise (README, Quick start): exactly two command lines, the first installs and renders the
default scene, the second installs what the tests need (the outside readers, through
``tests/install-tools.sh``) and runs them; ``.ci/run`` runs that second line verbatim. These
tests run the script with a PATH made for each case: the tools present (nothing to do), no
apt-get (the missing package named, failure), and no root nor sudo (the command to run named,
failure). Nothing here installs anything.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "tests" / "install-tools.sh"


def _quick_start() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    block = re.search(r"^## Quick start\n\n```\n(.*?)```", text, re.S | re.M)
    assert block, "README.md has no Quick start code block"
    return [line for line in block.group(1).splitlines() if line.strip()]


def test_quick_start_holds_two_lines_render_and_tests():
    lines = _quick_start()
    assert len(lines) == 2, lines
    assert lines[0] == "pip install . && flickervideo render"
    assert lines[1] == 'sh tests/install-tools.sh && pip install ".[test]" && python -m pytest'


def test_ci_runs_the_second_line_verbatim():
    """.ci/run holds the README's test command as one line of its own, and runs nothing after."""
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    lines = [ln for ln in ci.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    assert _quick_start()[1] in lines
    assert lines[-1] == _quick_start()[1]  # the last command: its status is CI's
    assert "set -euo pipefail" in lines


def _bin(tmp_path: Path, *, commands: dict[str, str]) -> dict[str, str]:
    """An environment whose PATH holds only sh's basics and the given fake commands."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for name in ("sh", "echo", "true"):
        real = shutil.which(name)
        assert real is not None
        (bin_dir / name).symlink_to(real)
    for name, body in commands.items():
        path = bin_dir / name
        path.write_text(f"#!/bin/sh\n{body}\n", encoding="utf-8")
        path.chmod(0o755)
    return {**os.environ, "PATH": str(bin_dir)}


def _run(env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    sh = shutil.which("sh")
    assert sh is not None
    return subprocess.run([sh, str(SCRIPT)], env=env, capture_output=True, text=True, timeout=60)


def test_tools_present_nothing_to_do(tmp_path):
    env = _bin(tmp_path, commands={"chromium": "exit 0", "apt-get": "echo CALLED; exit 9"})
    r = _run(env)
    assert r.returncode == 0, r.stderr
    assert "CALLED" not in r.stdout + r.stderr


def test_missing_tool_without_apt_get_is_named_and_fails(tmp_path):
    r = _run(_bin(tmp_path, commands={}))
    assert r.returncode == 1
    assert "chromium" in r.stderr and "no apt-get" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_missing_tool_without_root_names_the_command(tmp_path):
    fake = {"apt-get": "echo CALLED; exit 9", "id": "echo 1000"}  # no sudo on this PATH
    r = _run(_bin(tmp_path, commands=fake))
    assert r.returncode == 1
    assert "sudo apt-get install chromium" in r.stderr
    assert "CALLED" not in r.stdout + r.stderr


def test_missing_tool_as_root_installs_with_apt_get(tmp_path):
    log = tmp_path / "apt.log"
    fake = {"apt-get": f'echo "$@" >> {log}', "id": "echo 0"}
    r = _run(_bin(tmp_path, commands=fake))
    assert r.returncode == 0, r.stderr
    calls = log.read_text(encoding="utf-8").splitlines()
    assert calls[0].startswith("update")
    assert calls[1].split()[-1] == "chromium" and "install" in calls[1].split()
