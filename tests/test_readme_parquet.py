"""The README's Parquet examples run with what ``pip install .`` installs: pyarrow, not pandas.

Where the expectation comes from: ``pyproject.toml``'s ``dependencies`` list pyarrow and not
pandas (pandas is only in the ``test`` extra), so a user's fresh install has no pandas; the
README's code that reads a sweep's ``results/`` and a dataset's ``index/`` must run without it.
Each README block that reads Parquet is run here in a fresh interpreter in which ``import
pandas`` fails as it does where pandas is not installed (a finder first on ``sys.meta_path``
that raises ``ModuleNotFoundError``), from a folder holding a small sweep and a small dataset
at the README's paths.
"""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import yaml
from _cli import run_cli

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
#: A first import finder that finds no pandas: ``import pandas`` fails as where it is not installed
BLOCKER = """\
import sys


class NoPandas:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == "pandas":
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)


sys.meta_path.insert(0, NoPandas())
"""
SCENE = {
    "name": "led_patch",
    "camera": {"width": 32, "height": 24, "fps": 30, "frames": 4, "exposure_ms": 5},
    "background": {"level": 0.05},
    "lights": [{"name": "led", "rect": [4, 4, 12, 12],
                "source": {"kind": "pwm", "frequency_hz": 145, "duty_cycle": 0.25}}],
}  # fmt: skip


def _blocks() -> list[str]:
    found = re.findall(r"^```python\n(.*?)^```", README, re.M | re.S)
    return [b for b in found if "read_table" in b]


def test_pandas_is_not_installed_by_pip_install_dot():
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    names = [re.split(r"[<>=\[ ]", d)[0].lower() for d in deps["dependencies"]]
    assert "pyarrow" in names and "pandas" not in names


def test_the_readme_reads_parquet_without_pandas():
    assert "read_parquet" not in README and "import pandas" not in README
    assert _blocks(), "the README shows how to read the Parquet tables"


def test_the_readme_parquet_examples_run_without_pandas(tmp_path):
    lamp = {"name": "lamp", "camera": {"width": 8, "height": 8, "fps": 30, "frames": 30,
                                       "exposure_ms": 5, "line_time_us": 0},
            "sensor": {"model": "paper"},
            "lights": [{"name": "led", "rect": [0, 0, 8, 8],
                        "source": {"kind": "pwm", "frequency_hz": 90, "duty_cycle": 0.5}}],
            "rois": [{"name": "led", "x": 2, "y": 2, "width": 4, "height": 4,
                      "light": "led"}]}  # fmt: skip
    sweep = {"name": "my_map", "scene": lamp,
             "axes": {"lights[name=led].source.frequency_hz": [70, 90, 110]}}  # fmt: skip
    (tmp_path / "my_map.yaml").write_text(yaml.safe_dump(sweep), encoding="utf-8")
    dataset = {"name": "led_patch", "scene": SCENE, "formats": ["exr"],
               "axes": {"lights[name=led].source.frequency_hz": [90.5, 301]}}  # fmt: skip
    (tmp_path / "led_patch.yaml").write_text(yaml.safe_dump(dataset), encoding="utf-8")
    for argv in (["sweep", "my_map.yaml", "--workers", "1", "-q"],
                 ["dataset", "led_patch.yaml", "--workers", "1", "-q"]):  # fmt: skip
        rc, _, err = run_cli_in(tmp_path, argv)
        assert rc == 0, err
    blocked = subprocess.run([sys.executable, "-c", BLOCKER + "import pandas"],
                             capture_output=True, text=True, timeout=60)  # fmt: skip
    assert blocked.returncode == 1 and "No module named 'pandas'" in blocked.stderr
    assert _blocks()
    for block in _blocks():
        done = subprocess.run([sys.executable, "-c", BLOCKER + block], cwd=tmp_path,
                              capture_output=True, text=True, timeout=120)  # fmt: skip
        assert done.returncode == 0, done.stderr
        assert done.stdout.split() == ["3", "renders/000000", done.stdout.split()[2]]
        assert 0 <= float(done.stdout.split()[2]) <= 1


def run_cli_in(folder: Path, argv: list[str]) -> tuple[int, str, str]:
    import os

    here = os.getcwd()
    os.chdir(folder)
    try:
        return run_cli(argv)
    finally:
        os.chdir(here)
