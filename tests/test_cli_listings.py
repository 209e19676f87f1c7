"""``scenes`` lists every shipped file by kind; ``plot`` has a default scene; ``study`` says what.

Where the expected values come from: the package's own folders of shipped files
(``flickervideo/scenes``, ``sweeps``, ``datasets``, listed here with :mod:`pathlib`), each file's
opening comment read here line by line; the default scene of ``render`` (``p2020_chart``, the
README's Quick start); the study folder as :func:`os.listdir` finds it.
"""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib.image
from _cli import run_cli

PACKAGE = Path(__file__).resolve().parents[1] / "flickervideo"


def _first_sentence(path: Path) -> str:
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line.lstrip("#").strip())
    return re.split(r"(?<=[.!?])\s+", " ".join(lines), maxsplit=1)[0]


def test_scenes_lists_the_shipped_sweeps_and_datasets_by_kind():
    rc, stdout, err = run_cli(["scenes"])
    assert rc == 0 and err == ""
    rows = [line.split(None, 2) for line in stdout.splitlines()]
    want = [
        (kind, p.stem)
        for kind, folder in (("scene", "scenes"), ("sweep", "sweeps"), ("dataset", "datasets"))
        for p in sorted((PACKAGE / folder).glob("*.yaml"))
    ]
    assert [(r[0], r[1]) for r in rows] == want
    assert ("sweep", "lfm_map") in want and ("dataset", "led_patch") in want
    by = {(r[0], r[1]): r[2] for r in rows}
    for kind, folder in (("sweep", "sweeps"), ("dataset", "datasets")):
        for p in (PACKAGE / folder).glob("*.yaml"):
            said = by[(kind, p.stem)]
            assert len(said) <= 100 and _first_sentence(p).startswith(said)  # its opening words
    assert by[("sweep", "lfm_map")] == "Where an exposure mitigates LED flicker"
    assert max(len(line) for line in stdout.splitlines()) <= 130


def test_plot_without_a_scene_plots_the_default_scene(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, stdout, err = run_cli(["plot", "--frames", "1"])
    assert (rc, err) == (0, "")
    assert stdout == "wrote outputs/p2020_chart_timing.png\n"
    img = matplotlib.image.imread(tmp_path / "outputs" / "p2020_chart_timing.png")
    assert img.shape[0] > 100 and float(img[..., :3].std()) > 0.05


def test_study_says_what_it_wrote(tmp_path):
    out = tmp_path / "study"
    argv = ["study", "p2020", "-o", str(out), "--frequencies", "70,415", "--duty-cycles",
            "0.1,0.5", "--exposures-ms", "5,11", "--frames", "30", "-q"]  # fmt: skip
    rc, stdout, err = run_cli(argv)
    assert (rc, err) == (0, "")
    figures = sorted(p.name for p in out.iterdir() if p.suffix == ".png")
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["results.csv", "summary.md", "study.json", *figures]
    )
    assert not (out / "figures").exists()  # the figures are in the folder itself
    assert stdout == (
        f"wrote {out}/ (results.csv, summary.md, study.json, {len(figures)} PNG figures "
        f"{figures[0]} ... {figures[-1]})\n"
    )
