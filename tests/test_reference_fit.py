"""FDI is undefined where X_ref,off is no off level; MMP's reference says when it holds MMP down.

Where the numbers come from:

- the rule (``metrics.is_off_level``): X_ref,off is no off level for a series when
  x_ref_off > 0 and (mean - x_ref_off) / x_ref_off < threshold; checked on series whose means
  and contrasts are exact binary fractions (0.625 over 0.5: 0.25);
- the README's own example scene (its ``## Scene files`` block, read from README.md): a 90 Hz
  lamp at 30 fps (f / fps = 3, so every frame holds the same light and the series is steady)
  with ``reference_off_frames: [0, 30]`` while it is lit: X_ref,off is the series' own level,
  contrast 0, so FDI is undefined (it read 0, "invisible");
- the shipped ``led_patch`` dataset's configuration 14 (90.5 Hz, 50 %, 11 ms, rolling), by
  hand from the chart's levels: X_ref,on = 11 ms x 0.75 = 8.25 au (its on-reference patch
  is lit at the LED's on level), the LED's signal 11 ms x (0.25 + 0.5 x 0.5) = 5.5 au (an
  11 ms exposure holds 0.9955 periods of 90.5 Hz, so every frame is within 0.02 % of that), so
  X_ref,on is 1.5x the mean and every frame is farther than delta x 8.25 = 0.825 from it:
  MMP 0, with a note;
- a sweep whose 2 % duty light has a mean 0.25 + 0.5 x 0.02 = 0.26, 4 % above its off level
  0.25: FDI NaN there and one line in ``summary.md``.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from flickervideo.dataset import load_dataset
from flickervideo.dataset.task import index_rows
from flickervideo.metrics import (
    MetricContext,
    Reference,
    fdi,
    fdi_undefined_note,
    get_metric,
    is_off_level,
    mmp_reference_note,
    on_reference_far,
    on_reference_kinds,
    references,
)
from flickervideo.render import render
from flickervideo.scene import load_scene
from flickervideo.sweep import run_sweep, sweep_from_dict
from flickervideo.sweep.report import write_report
from tests._cli import run_cli

README = Path(__file__).resolve().parents[1] / "README.md"


def _strict(text: str) -> dict:
    """JSON as RFC 8259 has it: NaN and Infinity refused."""

    def refuse(name: str) -> None:
        raise AssertionError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


# -- the rule -------------------------------------------------------------------------------------


def test_is_off_level_by_hand():
    # columns: mean 1.075 (7.5 % above 1: lit), 1.15 (15 %), 0.625 over 0.5 (25 %), black
    x = np.array([[1.0, 1.0, 0.5, 0.0], [1.15, 1.3, 0.75, 0.0]])
    off = np.array([1.0, 1.0, 0.5, 0.0])
    np.testing.assert_array_equal(is_off_level(x, x_ref_off=off, threshold=0.1),
                                  [False, True, True, True])  # fmt: skip
    # the boundary: a contrast of exactly the threshold is distinguishable (FDI's >=)
    assert is_off_level([0.5, 0.75], x_ref_off=0.5, threshold=0.25) is True
    assert is_off_level([0.5, 0.75], x_ref_off=0.5, threshold=0.2500001) is False
    # below the off level (a dark ROI against a grey patch): no off level for it either
    assert is_off_level([0.1, 0.2], x_ref_off=0.5) is False
    # a black or negative reference (a noisy black level) is always an off level
    assert is_off_level([0.0, 0.0], x_ref_off=0.0) is True
    assert is_off_level([0.0, 0.01], x_ref_off=-0.02) is True


def test_is_off_level_broadcasts_and_leaves_nan_to_fdi():
    x = np.ones((3, 2, 4))
    x[:, 1, :] = 2.0
    got = is_off_level(x, x_ref_off=np.array([[1.0], [1.0]]), threshold=0.1)
    assert got.shape == (2, 4)
    np.testing.assert_array_equal(got, [[False] * 4, [True] * 4])
    assert is_off_level([np.nan, 1.0], x_ref_off=1.0) is True  # FDI itself is NaN there


def test_builtin_fdi_is_nan_where_the_papers_fdi_counts_frames():
    x = np.array([[1.0, 1.0, 0.0], [1.15, 1.3, 0.0]])
    # the paper's equation: (1.15 - 1) / 1 and (1.3 - 1) / 1 reach 0.1 in one of two frames
    np.testing.assert_allclose(fdi(x, x_ref_off=[1.0, 1.0, 0.0]), [0.5, 0.5, 0.0])
    builtin = get_metric("fdi")
    got = builtin(x, MetricContext(x_ref_off=[1.0, 1.0, 0.0], threshold=0.1))["fdi"]
    # lit reference: undefined; distinguishable mean: the paper's value; black and dark: 0
    np.testing.assert_array_equal(got, [np.nan, 0.5, 0.0])
    assert np.isnan(builtin(x, MetricContext())["fdi"]).all()  # no off reference


def test_on_reference_far_and_the_note_by_hand():
    # led_patch config 14: X_ref,on 11 x 0.75 = 8.25 against a signal of 11 x 0.5 = 5.5
    x = np.full((4, 2), 5.5)
    x[:, 1] = 8.25 * 0.95  # within delta of it
    np.testing.assert_array_equal(on_reference_far(x, x_ref_on=8.25, delta=0.1), [True, False])
    # the boundary, exact in binary: |4.5 - 4| = 0.125 x 4 is within delta
    assert on_reference_far([4.5], x_ref_on=4.0, delta=0.125) is False
    note = mmp_reference_note(["led"], [8.25 / 5.5], reference="mean of ROI 'p'", delta=0.1,
                              kinds=["on_level_patch"])  # fmt: skip
    assert note.startswith("MMP is low because of X_ref,on, not the flicker, for 'led' "
                           "(X_ref,on is 1.5x its mean, on_level_patch): X_ref,on (mean of ROI "
                           "'p') is farther than delta (10 %) from the series' mean")  # fmt: skip
    assert note.endswith("see README, 'Which X_ref,on'")
    many = mmp_reference_note([f"r{i}" for i in range(6)], [2.0] * 6, reference="r", delta=0.1)
    assert "'r3' (X_ref,on is 2x its mean) and 2 more:" in many


def test_fdi_note_names_the_fix():
    note = fdi_undefined_note(["a", "b"], reference="mean of each ROI over frames 0..29",
                              threshold=0.1)  # fmt: skip
    assert note.startswith("FDI undefined for 'a', 'b': X_ref,off (mean of each ROI over "
                           "frames 0..29) is no off level there")  # fmt: skip
    for fix in ("measure.reference_off_frames", "measure.reference_off_roi",
                "--reference-off-frames A:B", "--reference-off-roi NAME"):  # fmt: skip
        assert fix in note


def test_on_reference_kinds_name_each_reference():
    x = np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]])
    assert references(x, on_frames=(0, 2)).on.label == "frames 0:2"
    assert references(x).on.label == "segment_mean"
    patch = references(x, on_columns=[2, 2, 2], on_name="on").on
    assert on_reference_kinds(patch) == ["patch on"] * 3
    # patch level 3: the on level of series 0's light, the time average of series 1's
    kinds = on_reference_kinds(patch, on_level=[3.0, 6.0, np.nan], dc_equivalent=[1.5, 3.0, 2.0])
    assert kinds == ["on_level_patch", "dc_equivalent_patch", "patch on"]
    assert (
        on_reference_kinds(Reference(np.zeros(2), "frames", "s", "frames 3:9"))
        == ["frames 3:9"] * 2
    )


# -- the README's example scene -------------------------------------------------------------------


def _readme_scene(folder: Path) -> Path:
    text = README.read_text(encoding="utf-8")
    block = re.search(r"## Scene files.*?```yaml\n(.*?)```", text, re.S)
    assert block is not None
    path = folder / "my_chart.yaml"
    path.write_text(block.group(1), encoding="utf-8")
    return path


def test_readme_example_fdi_is_null_with_its_note(tmp_path):
    scene = load_scene(_readme_scene(tmp_path))
    assert list(scene.measure.reference_off_frames) == [0, 30]
    out = tmp_path / "render"
    render(scene, out)
    run = _strict((out / "run.json").read_text(encoding="utf-8"))
    lamp = run["ground_truth"]["rois"][0]
    assert lamp["name"] == "led_90hz"
    # steady (90 Hz = 3 x 30 fps): the off stretch holds the lamp's own level
    assert lamp["fmi"] == pytest.approx(0.0, abs=1e-12)
    assert lamp["x_ref_off"] == pytest.approx(lamp["mean_au"], rel=1e-12)
    assert lamp["fdi"] is None
    assert lamp["fdi_note"].startswith("FDI undefined for 'led_90hz': X_ref,off (mean of each "
                                       "ROI over frames 0..29) is no off level")  # fmt: skip
    assert lamp["fdi_note"] in run["notes"]
    # measure: metrics.json, the printed table and --json say the same
    rc, printed, err = run_cli(["measure", str(out), "-o", str(tmp_path / "m"), "-q"])
    assert rc == 0, err
    row = next(line for line in printed.splitlines() if line.startswith("led_90hz"))
    assert row.split()[:4] == ["led_90hz", "0.000", "-", "1.000"]
    assert f"note: {lamp['fdi_note']}" in printed.splitlines()
    metrics = _strict((tmp_path / "m" / "metrics.json").read_text(encoding="utf-8"))
    (m,) = metrics["rois"]
    assert m["fdi"] is None and m["fdi_note"] == lamp["fdi_note"]
    assert lamp["fdi_note"] in metrics["notes"]
    rc, printed, err = run_cli(["measure", str(out), "-o", str(tmp_path / "m2"), "-q", "--json"])
    assert rc == 0, err
    assert _strict(printed)["rois"][0]["fdi"] is None
    # the pages: the value as a dash (a missing value), the note above the table
    for folder in (out, tmp_path / "m"):
        rc, _, err = run_cli(["report", str(folder), "-q"])
        assert rc == 0, err
        page = (folder / "report.html").read_text(encoding="utf-8")
        notes = [html.unescape(n) for n in re.findall(r"<li>(.*?)</li>", page, re.S)]
        assert any(lamp["fdi_note"] in n for n in notes), folder
        table = re.search(r'<table class="data" id="roi-table".*?</table>', page, re.S)
        assert table is not None
        heads = [html.unescape(h) for h in re.findall(r"<th[^>]*>(.*?)</th>", table.group(0))]
        cells = re.findall(r"<td[^>]*>(.*?)</td>", table.group(0).split("<tbody>")[1])
        for col, head in enumerate(heads):
            if head.startswith("FDI"):
                assert cells[col] == "\u2013", (folder, head)


# -- the led_patch dataset's configuration 14 -----------------------------------------------------


def test_led_patch_config_14_says_its_on_level_patch_holds_mmp_down(tmp_path):
    plan = load_dataset("led_patch")
    assert plan.values(14) == {
        "lights[name=led].source.frequency_hz": 90.5,
        "lights[name=led].source.duty_cycle": 0.5,
        "camera.exposure_ms": 11.0,
        "camera.line_time_us": 202.02,
    }
    out = tmp_path / "r"
    render(plan.config_scene(14), out, formats=plan.formats)
    record = _strict((out / "run.json").read_text(encoding="utf-8"))
    truth = {e["name"]: e for e in record["ground_truth"]["rois"]}
    led, on_patch, off_patch = truth["led"], truth["dc_on_reference"], truth["off_reference"]
    exposure, off, on, duty = 11.0, 0.25, 0.75, 0.5
    assert led["x_ref_on"] == pytest.approx(exposure * on, rel=1e-9)  # 8.25
    assert led["mean_au"] == pytest.approx(exposure * (off + (on - off) * duty), rel=3e-4)  # 5.5
    assert led["fmi"] < 3e-4 and led["mmp"] == 0.0
    assert led["x_ref_on_kind"] == "on_level_patch"
    assert on_patch["x_ref_on_kind"] == "on_level_patch"  # a steady lamp: its own on level
    assert off_patch["x_ref_on_kind"] == "patch dc_on_reference"  # 0.75 is not 0.25's level
    assert led["mmp_note"].startswith(
        "MMP is low because of X_ref,on, not the flicker, for 'led' (X_ref,on is 1.5x its mean, "
        "on_level_patch)"
    )
    assert on_patch["mmp_note"] is None and on_patch["mmp"] == 1.0
    assert any(n.startswith("MMP is low because of X_ref,on") and "'led'" in n
               for n in record["notes"])  # fmt: skip
    # the dataset index: the same fields, per ROI, from run.json
    rows = pd.DataFrame(index_rows(plan, 14, record)).set_index("roi")
    assert rows.loc["led", "x_ref_on_kind"] == "on_level_patch"
    assert rows.loc["led", "mmp_note"] == led["mmp_note"]
    assert rows.loc["led", "light_long_run_mean_au"] == pytest.approx(5.5, rel=1e-12)
    # measure of the render's video (sRGB codes, decoded; white 8.25 au): the render's names
    video, rois = str(out / "video.mp4"), str(out / "rois.json")
    rc, printed, err = run_cli(["measure", video, "--rois", rois, "-o", str(tmp_path / "m"), "-q"])
    assert rc == 0, err
    got = {r["name"]: r for r in _strict((tmp_path / "m" / "metrics.json").read_text())["rois"]}
    assert got["led"]["x_ref_on_kind"] == "on_level_patch" and got["led"]["mmp"] == 0.0
    assert got["led"]["mmp_note"].startswith(
        "MMP is low because of X_ref,on, not the flicker, for 'led' (X_ref,on is 1.5x its mean"
    )
    assert any("MMP is low because of X_ref,on" in line for line in printed.splitlines())


def test_measure_of_other_inputs_names_the_patch(tmp_path):
    # the same render's frames measured with another patch as the on reference: not the one
    # the render named, so measure names it by its ROI
    plan = load_dataset("led_patch")
    out = tmp_path / "r"
    render(plan.config_scene(14), out, formats=("mp4",))
    rc, _, err = run_cli(["measure", str(out / "video.mp4"), "--rois", str(out / "rois.json"),
                          "--reference-on-roi", "off_reference", "-o", str(tmp_path / "m"),
                          "-q"])  # fmt: skip
    assert rc == 0, err
    got = _strict((tmp_path / "m" / "metrics.json").read_text())["rois"]
    assert {r["x_ref_on_kind"] for r in got} == {"patch off_reference"}


# -- a sweep --------------------------------------------------------------------------------------


def test_sweep_fdi_is_nan_where_the_light_hardly_leaves_its_off_level(tmp_path):
    data = {
        "name": "dim",
        "light": dict(
            kind="pwm",
            frequency_hz=90,
            duty_cycle=0.5,
            edge="rc",
            hlc=0.001,
            offset=0.25,
            contrast=0.5,
        ),
        "camera": {"fps": 30, "frames": 30, "exposure_ms": 11},
        "axes": {"light.duty_cycle": [0.02, 0.5]},
        "metrics": ["fmi", "fdi", "mmp"],
        "phase_averaged": True,
    }
    folder = run_sweep(sweep_from_dict(data), tmp_path / "s", workers=1, report=write_report).folder
    df = pd.read_parquet(folder / "results").sort_values("config_id")
    # 2 %: mean 11 x 0.26 = 2.86 au, 4 % above X_ref,off = 11 x 0.25 = 2.75 au
    assert (df["x_mean"].iloc[0] - 2.75) / 2.75 == pytest.approx(0.04, abs=1e-3)
    assert np.isnan(df["fdi"].iloc[0]) and np.isnan(df["fdi_phase_avg"].iloc[0])
    # 50 %: mean 5.5 au, every frame twice the off level
    assert df["fdi"].iloc[1] == 1.0 and df["fdi_phase_avg"].iloc[1] == 1.0
    summary = (folder / "summary.md").read_text(encoding="utf-8")
    section = summary.split("## Metrics over all configurations\n")[1].split("\n## ")[0]
    assert "FDI undefined for 1 of 2 configurations: X_ref,off (the light's off level)" in section


def test_mmp_note_cites_the_paper_only_for_a_reference_above_the_mean():
    above = mmp_reference_note(["a"], [1.5], reference="r", delta=0.1)
    below = mmp_reference_note(["a"], [0.5], reference="r", delta=0.1)
    assert "the seed paper's finding about the on-level reference" in above
    assert "seed paper" not in below and "(X_ref,on is 0.5x its mean)" in below
