"""FDI is undefined where X_ref,off is no off level; MMP's reference says when it holds MMP down.

Where the numbers come from:

- the rule (``metrics.off_level_cases``): (A) x_ref_off > (1 + threshold) x x_dark, known only
  with the light model; (B) no frame distinguishable from X_ref,off, the mean within the
  threshold of it, and the ROI's light steady (model) or unknown (no model); checked on series
  whose contrasts are exact binary fractions (0.625 over 0.5: 0.25);
- x_dark under a gate (``render.dark``): ``p2020_validation``'s frame-synchronous blink opens
  for the first 0.15 / 30 s = 5 ms of each global 11 ms exposure, so with its PWM held at its
  minimum (0.25) the patch reads 5 x 0.25 = 1.25 au, while 11 ms x the blink's minimum is 0;
- the README's own example scene (its ``## Scene files`` block, read from README.md): a 90 Hz,
  10 % lamp over an off level of 0.25 at 30 fps, 11 ms (f / fps = 3, so every frame holds the
  same light: 11 x 0.25 and one whole 1.111 ms pulse of 0.5, 3.306 au) with
  ``reference_off_frames: [0, 30]`` while it is lit: X_ref,off = 3.306 au against x_dark =
  11 x 0.25 = 2.75 au, more than 10 % above it: case (A), FDI undefined (it read 0,
  "invisible");
- the chart (``p2020_chart``) on a shortened timeline (its lamps off until 0.2 s, steady until
  0.4 s, its reference stretches and start frame moved to match): at 5 ms its LEDs' x_dark is
  5 x 0.25 = 1.25 au (the dim row's 5 x 0.05), the background's 5 x 0.05 = 0.25 au; the
  off_reference, dc_on_reference and background ROIs hold constant lights, so their own off
  stretch is their level: case (B) with the model; each LED has an off state: defined;
- the shipped ``led_patch`` dataset's configuration 14 (90.5 Hz, 50 %, 11 ms, rolling), by
  hand from the chart's levels: X_ref,on = 11 ms x 0.75 = 8.25 au (its on-reference patch
  is lit at the LED's on level), the LED's signal 11 ms x (0.25 + 0.5 x 0.5) = 5.5 au (an
  11 ms exposure holds 0.9955 periods of 90.5 Hz, so every frame is within 0.02 % of that), so
  X_ref,on is 1.5x the mean and every frame is farther than delta x 8.25 = 0.825 from it:
  MMP 0, with a note; its configuration 5 (90.5 Hz, 10 %, 5 ms, global shutter): the 1.1 ms
  pulse drifts by 1/60 period per frame, so most frames miss it and the mean stays within
  10 % of the off patch: a lamp with an off state, FDI defined;
- sweeps: the shipped ``hdr_merge`` sweep's 60 Hz light at a short exposure of 0.02 and
  0.5 ms (its configurations 0 and 1200): 60 Hz is twice 30 fps, so every frame's short
  exposure falls at the same phase, in the dark part of the 20 % pulse; the merge takes the
  saturated lamp from it and the signal is 0 in every frame, against the RC edge's minimum
  (2e-119): the lamp vanishes, FDI exactly 0; a steady light (contrast 0) is case (B);
- another camera's video (PNG frames written with OpenCV): a patch at code 100 in every frame
  against its own first frames, (B) without a model; a black reference (code 0) with the lamp
  at code 200 afterwards: every frame distinguishable, FDI 1.
"""

from __future__ import annotations

import copy
import html
import json
import re
from importlib import resources
from pathlib import Path

import cv2
import numpy as np
import pandas as pd
import pytest
import yaml
from _old_sweeps import OLD

from flickervideo.dataset import load_dataset
from flickervideo.dataset.task import index_rows
from flickervideo.errors import ParameterError
from flickervideo.light import PWM, Constant
from flickervideo.light.combine import Blink, Scaled, Schedule
from flickervideo.measure import measure, open_measurement
from flickervideo.metrics import (
    OFF_LEVEL_CASES,
    MetricContext,
    Reference,
    fdi,
    fdi_undefined_note,
    get_metric,
    is_not_dark,
    is_off_level,
    light_steady,
    mmp_reference_note,
    off_level_cases,
    off_level_cases_from,
    on_reference_far,
    on_reference_kinds,
    references,
)
from flickervideo.render import render
from flickervideo.render.dark import dark_signals, floor_light
from flickervideo.render.plan import plan_render
from flickervideo.render.truth import RoiTruth
from flickervideo.scene import load_scene, scene_from_dict
from flickervideo.sweep import run_sweep, sweep_from_dict
from flickervideo.sweep.report import write_report
from tests._cli import run_cli

README = Path(__file__).resolve().parents[1] / "README.md"
SCENES = Path(str(resources.files("flickervideo") / "scenes"))
HOW = ("measure.reference_off_frames", "measure.reference_off_roi",
       "--reference-off-frames A:B", "--reference-off-roi NAME")  # fmt: skip


def _strict(text: str) -> dict:
    """JSON as RFC 8259 has it: NaN and Infinity refused."""

    def refuse(name: str) -> None:
        raise AssertionError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


# -- the rule -------------------------------------------------------------------------------------


def test_case_a_the_reference_is_brighter_than_the_dark_series():
    # the README example: X_ref,off 3.3 au, x_dark 2.75 au: 3.3 > 1.1 x 2.75 = 3.025
    assert is_not_dark(3.3, x_dark=2.75, threshold=0.1) is True
    # the boundary, exact in binary: 1.25 = (1 + 0.25) x 1 is not more than the threshold above
    assert is_not_dark(1.25, x_dark=1.0, threshold=0.25) is False
    assert is_not_dark(1.25, x_dark=1.0, threshold=0.2499) is True
    np.testing.assert_array_equal(is_not_dark([1.0, 2.0, 1.0], x_dark=[1.0, 1.0, np.nan],
                                              threshold=0.1), [False, True, False])  # fmt: skip
    # (A) needs the series' mean within the threshold above X_ref,off too: 3.3 au and 3.6 au
    # against 3.3 au are (A) (3.6 / 3.3 - 1 = 0.09); 4.0 au is told from it (a lamp far above an
    # ambient patch that is brighter than its black off state: the headlamp scenes)
    x = np.array([[3.3, 3.6, 4.0], [3.3, 3.6, 4.0]])
    np.testing.assert_array_equal(off_level_cases(x, x_ref_off=3.3, threshold=0.1,
                                                  not_dark=True), [1, 1, 0])  # fmt: skip


def test_case_b_needs_a_steady_light_or_nothing_known():
    # a series at its reference in every frame: steady light (2), no model (3), off state (0)
    x = np.full((3, 1), 2.0)
    assert off_level_cases(x, x_ref_off=2.0, threshold=0.1, steady=True).tolist() == [2]
    assert off_level_cases(x, x_ref_off=2.0, threshold=0.1).tolist() == [3]
    assert off_level_cases(x, x_ref_off=2.0, threshold=0.1, steady=False).tolist() == [0]
    assert OFF_LEVEL_CASES == ("not_dark", "steady", "cannot_tell")
    # a frame as distinguishable as the threshold (FDI's >=): 0.625 over 0.5 is exactly 0.25
    y = [0.5, 0.625]
    assert off_level_cases(y, x_ref_off=0.5, threshold=0.25) == 0
    # just under it: no frame distinguishable, mean 0.5625 within 0.2500001 x 0.5 of 0.5
    assert off_level_cases(y, x_ref_off=0.5, threshold=0.2500001) == 3
    # a series far below the reference (a dark ROI against a grey patch): not (B)
    assert off_level_cases([0.1, 0.2], x_ref_off=0.5) == 0
    # the mean's boundary, exact in binary: |0.375 - 0.5| = 0.25 x 0.5 is within it
    assert off_level_cases([0.375, 0.375], x_ref_off=0.5, threshold=0.25) == 3
    assert off_level_cases([0.375, 0.375], x_ref_off=0.5, threshold=0.2499) == 0
    # (A) comes first when both hold
    assert off_level_cases(x, x_ref_off=2.0, not_dark=True, steady=True).tolist() == [1]


def test_black_reference():
    # every frame black, nothing known: (B) cannot tell; a lamp with an off state: FDI 0
    assert off_level_cases([0.0, 0.0], x_ref_off=0.0) == 3
    assert off_level_cases([0.0, 0.0], x_ref_off=0.0, steady=False) == 0
    # a lit lamp against black: every frame distinguishable (FDI's x > 0), defined
    assert off_level_cases([0.0, 0.01], x_ref_off=0.0) == 0
    # a noisy black level below 0 is taken as 0, as FDI takes it
    assert off_level_cases([0.0, 0.01], x_ref_off=-0.02) == 0
    assert is_off_level([0.0, 0.0], x_ref_off=-0.02) is False


def test_off_level_cases_broadcast_with_unknown_entries_and_nan():
    x = np.full((3, 2, 4), 1.0)
    x[:, 1, :] = 2.0
    steady = np.array([[True, False, None, None]] * 2, dtype=object)
    not_dark = np.array([[None, None, None, True]] * 2, dtype=object)
    got = off_level_cases(x, x_ref_off=np.array([[1.0], [1.0]]), threshold=0.1,
                          not_dark=not_dark, steady=steady)  # fmt: skip
    assert got.shape == (2, 4)
    # the last column's second row reads 2.0 against 1.0: its mean is told from X_ref,off, so
    # (A) does not hold there even where the model says the reference is not dark
    np.testing.assert_array_equal(got, [[2, 0, 3, 1], [0, 0, 0, 0]])
    # NaN entries are unknown as None are
    np.testing.assert_array_equal(
        off_level_cases(x[:, 0, :2], x_ref_off=1.0, steady=[np.nan, 0.0]), [3, 0]
    )
    # a series holding NaN: FDI is NaN there anyway; 0 unless (A) holds
    assert off_level_cases([np.nan, 1.0], x_ref_off=1.0) == 0
    assert off_level_cases([np.nan, 1.0], x_ref_off=1.0, not_dark=True) == 1
    # from the mean and maximum (a limit over phase), as from the frames
    assert off_level_cases_from(1.0, 1.05, x_ref_off=1.0, steady=True) == 2
    assert off_level_cases_from(1.0, 1.2, x_ref_off=1.0, steady=True) == 0
    np.testing.assert_array_equal(light_steady([0.25, 0.25], [0.25, 0.75]), [True, False])


def test_builtin_fdi_is_nan_by_the_rule():
    x = np.array([[1.0, 1.0, 0.0, 1.0], [1.05, 1.3, 0.0, 1.05]])
    off = [1.0, 1.0, 0.0, 1.0]
    # the paper's equation: (1.3 - 1) / 1 reaches 0.1 in one of two frames
    np.testing.assert_allclose(fdi(x, x_ref_off=off), [0.0, 0.5, 0.0, 0.0])
    builtin = get_metric("fdi")
    # nothing known: the first, third and fourth are (B) cannot tell
    got = builtin(x, MetricContext(x_ref_off=off, threshold=0.1))["fdi"]
    np.testing.assert_array_equal(got, [np.nan, 0.5, np.nan, np.nan])
    # a sweep's light extremes: steady where equal; lamps with an off state keep FDI 0
    ctx = MetricContext(x_ref_off=off, light_minimum=[0.25, 0.25, 0.0, 0.5],
                        light_maximum=[0.75, 0.75, 1.0, 0.5])  # fmt: skip
    np.testing.assert_array_equal(builtin(x, ctx)["fdi"], [0.0, 0.5, 0.0, np.nan])
    # light_steady given wins over the extremes; (A) blanks the first (mean 1.025, within the
    # threshold of its not-dark reference) but not the second (mean 1.15: told from it)
    ctx = MetricContext(x_ref_off=off, light_minimum=[0.0] * 4, light_maximum=[1.0] * 4,
                        light_steady=[False, False, True, False],
                        x_ref_off_not_dark=[True, True, False, None])  # fmt: skip
    np.testing.assert_array_equal(builtin(x, ctx)["fdi"], [np.nan, 0.5, np.nan, 0.0])
    assert np.isnan(builtin(x, MetricContext())["fdi"]).all()  # no off reference


def test_fdi_notes_say_the_case_and_the_fix():
    ref = "mean of each ROI over frames 0..29"
    a = fdi_undefined_note(["a", "b"], reference=ref, threshold=0.1, case="not_dark")
    assert a.startswith(f"FDI undefined for 'a', 'b': X_ref,off ({ref}) is no off level "
                        "there: it is more than the threshold (10 %) brighter than the series "
                        "with every light at its lowest level (X_ref,off > (1 + 0.1) x "
                        "x_dark")  # fmt: skip
    assert "the off stretch or patch was taken while the lamp was lit" in a
    b = fdi_undefined_note(["c"], reference=ref, threshold=0.1, case="steady")
    assert "no frame is distinguishable from it by FDI's Weber test" in b
    assert "the ROI's light is steady (its maximum equals its minimum" in b
    c = fdi_undefined_note(["d"], reference=ref, threshold=0.1, case="cannot_tell")
    assert ("this video cannot tell a lamp that never lit from a reference that is not dark"
            in c)  # fmt: skip
    for note in (a, b, c):
        for fix in HOW:
            assert fix in note
    many = fdi_undefined_note([f"r{i}" for i in range(6)], reference=ref, threshold=0.1,
                              case="steady")  # fmt: skip
    assert many.startswith("FDI undefined for 'r0', 'r1', 'r2', 'r3' and 2 more:")
    with pytest.raises(ParameterError, match="case must be one of not_dark, steady, "
                                             "cannot_tell, got 'lit'"):  # fmt: skip
        fdi_undefined_note(["a"], reference=ref, threshold=0.1, case="lit")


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


def test_x_dark_keeps_a_gates_envelope():
    pwm = PWM(frequency_hz=70, duty_cycle=0.1, edge="rc", hlc=0.001, offset=0.25, contrast=0.5)
    assert floor_light(pwm) is None  # a constant at its minimum: exposure x minimum
    gate = Blink(carrier=pwm, frequency_hz=30, duty_cycle=0.15)
    assert gate.minimum() == 0.0
    floored = floor_light(gate)
    assert isinstance(floored, Blink) and floored.carrier == Constant(level=pwm.minimum())
    held = floor_light(Schedule(lights=(Constant(level=0.25), gate), change_times_s=(0.0,)))
    assert isinstance(held, Schedule) and held.lights[0] == Constant(level=0.25)
    assert held.lights[1] == floored
    assert floor_light(Scaled(light=gate, factor=2.0)) == Scaled(light=floored, factor=2.0)
    # p2020_validation's 5 ms patch: the gate opens for the first 5 ms of every 11 ms global
    # exposure, so its darkest frame is 5 ms x 0.25 = 1.25 au, not 11 ms x its minimum, 0
    scene = scene_from_dict({
        "name": "gated",
        "camera": {"width": 16, "height": 8, "fps": 30, "frames": 4, "exposure_ms": 11,
                   "line_time_us": 0},
        "background": {"level": 0.0},
        "lights": [{"name": "g", "rect": [0, 0, 8, 8], "source": gate.to_dict()},
                   {"name": "p", "rect": [8, 0, 8, 8], "source": pwm.to_dict()}],
    })  # fmt: skip
    plan = plan_render(scene)
    truth = RoiTruth.of(plan)
    got = dict(zip(truth.names, dark_signals(plan, truth), strict=True))
    assert got["g"] == pytest.approx(5 * 0.25, rel=1e-12)
    assert got["p"] == pytest.approx(11 * 0.25, rel=1e-12)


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
    # steady (90 Hz = 3 x 30 fps): the off stretch holds the lamp's own level, the off level
    # over 11 ms and one whole 1.111 ms pulse of 0.5: 2.75 + 0.5 x 1.111 = 3.306 au
    assert lamp["fmi"] == pytest.approx(0.0, abs=1e-12)
    assert lamp["x_ref_off"] == pytest.approx(11 * 0.25 + 0.5 * 0.1 / 90 * 1000, rel=1e-6)
    assert lamp["x_dark"] == pytest.approx(11 * 0.25, rel=1e-12)  # 2.75 au
    assert lamp["x_ref_off_not_dark"] is True and lamp["light_steady"] is False
    assert lamp["fdi"] is None
    assert lamp["fdi_note"].startswith("FDI undefined for 'led_90hz': X_ref,off (mean of each "
                                       "ROI over frames 0..29) is no off level there: it is more "
                                       "than the threshold (10 %) brighter")  # fmt: skip
    assert lamp["fdi_note"] in run["notes"]
    # measure with the render's own settings: (A)'s verdict from run.json, the same note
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
    # another stretch (not the render's): (A) unknown; the lamp has an off state, so the
    # frames decide: every frame at the stretch's level, FDI 0 and defined
    rc, printed, err = run_cli(["measure", str(out), "-o", str(tmp_path / "m3"), "-q",
                                "--reference-off-frames", "0:10"])  # fmt: skip
    assert rc == 0, err
    (m,) = _strict((tmp_path / "m3" / "metrics.json").read_text(encoding="utf-8"))["rois"]
    assert m["fdi"] == 0.0 and m["fdi_note"] is None


# -- the chart, on a shortened timeline ----------------------------------------------------------

#: The chart's lamps off until 0.2 s and steady until 0.4 s (its file: 1 s and 2 s), its
#: stretches within those (frame 4's last row ends at 4/30 s + 32 ms + 5 ms = 170 ms; frame 7's
#: first starts at 233 ms), 20 frames.
CHART_MEASURE = {"start_frame": 13, "reference_off_frames": [1, 5],
                 "reference_on_frames": [7, 11]}  # fmt: skip
STEADY_ROIS = ("off_reference", "dc_on_reference", "background")


@pytest.fixture(scope="module")
def short_chart(tmp_path_factory):
    data = yaml.safe_load((SCENES / "p2020_chart.yaml").read_text(encoding="utf-8"))
    for light in data["lights"]:
        if light["source"].get("kind") == "schedule":
            light["source"]["change_times_s"] = [0.2, 0.4]
    data["camera"]["frames"] = 20
    data["measure"].update(CHART_MEASURE)
    out = tmp_path_factory.mktemp("chart") / "render"
    render(scene_from_dict(data, base=SCENES, name="chart"), out, formats=("mp4",))
    return out


def test_chart_steady_rois_are_undefined_with_the_model_every_led_defined(short_chart):
    run = _strict((short_chart / "run.json").read_text(encoding="utf-8"))
    truth = {e["name"]: e for e in run["ground_truth"]["rois"]}
    leds = [n for n in truth if n.startswith("led_")]
    assert len(leds) == 40
    for name in leds:
        e = truth[name]
        assert e["fdi"] is not None and e["fdi_note"] is None, name
        assert e["light_steady"] is False and e["x_ref_off_not_dark"] is False, name
        dark = 5 * (0.05 if name.endswith("dim") else 0.25)  # exposure x the off level
        assert e["x_dark"] == pytest.approx(dark, rel=1e-12), name
        assert e["x_ref_off"] == pytest.approx(dark, rel=1e-9), name  # its off stretch
    for name in STEADY_ROIS:
        e = truth[name]
        assert e["fdi"] is None and e["light_steady"] is True, name
        assert e["x_ref_off_not_dark"] is False, name
        assert "the ROI's light is steady" in e["fdi_note"], name
    assert truth["background"]["x_dark"] == pytest.approx(5 * 0.05, rel=1e-12)
    assert truth["dc_on_reference"]["x_dark"] == pytest.approx(5 * 0.75, rel=1e-12)
    (note,) = [n for n in run["notes"] if n.startswith("FDI undefined")]
    assert note.startswith("FDI undefined for 'off_reference', 'dc_on_reference', "
                           "'background': X_ref,off (mean of each ROI over frames 1..4) is no "
                           "off level there: no frame is distinguishable")  # fmt: skip


def _chart_measured(folder: Path, linearize: str) -> dict[str, dict]:
    """``measure`` of the chart's video with its own settings (the library: no figures)."""
    src, rois, options = open_measurement(folder / "video.mp4", linearize=linearize)
    return {r["name"]: r for r in measure(src, rois, options).rois}


def test_chart_measured_on_codes_keeps_the_fast_dim_patches_defined(short_chart):
    # sRGB codes compress the 10 % patches' contrast: over 180 Hz a 5 ms exposure holds their
    # time average, 0.3 against 0.25, and on codes that is within 10 %: FDI 0, a number
    got = _chart_measured(short_chart, "none")
    fast = [f"led_{f}_d10" for f in ("180p5hz", "301hz", "499hz", "1003hz", "1997hz")]
    for name in fast:
        assert got[name]["fdi"] == 0.0 and got[name]["fdi_note"] is None, name
    assert all(got[n]["fdi"] is not None for n in got if n.startswith("led_"))
    for name in STEADY_ROIS:
        assert got[name]["fdi"] is None, name
        assert "the ROI's light is steady" in got[name]["fdi_note"], name
    # decoded, the same patches are seen in every frame
    lin = _chart_measured(short_chart, "auto")
    assert all(lin[n]["fdi"] == 1.0 for n in fast)


# -- another camera's video -----------------------------------------------------------------------


def _frames(folder: Path, codes: list[int]) -> Path:
    """PNG frames of a 16x16 patch on a black 32x32 frame, one code per frame."""
    folder.mkdir()
    for k, code in enumerate(codes):
        img = np.zeros((32, 32), np.uint8)
        img[8:24, 8:24] = code
        cv2.imwrite(str(folder / f"f{k:03d}.png"), img)
    rois = folder.parent / f"{folder.name}_rois.json"
    rois.write_text(json.dumps([{"name": "lamp", "x": 10, "y": 10, "width": 12, "height": 12}]))
    return rois


def _measure(tmp_path: Path, frames: Path, rois: Path, *extra: str) -> dict:
    out = tmp_path / f"m_{frames.name}"
    rc, _, err = run_cli(["measure", str(frames), "--rois", str(rois), "-o", str(out), "-q",
                          *extra])  # fmt: skip
    assert rc == 0, err
    (entry,) = _strict((out / "metrics.json").read_text(encoding="utf-8"))["rois"]
    return entry


def test_another_cameras_steady_patch_cannot_tell(tmp_path):
    frames = tmp_path / "steady"
    rois = _frames(frames, [100] * 12)
    got = _measure(tmp_path, frames, rois, "--reference-off-frames", "0:4", "--start-frame", "4")
    assert got["x_ref_off"] == 100.0 and got["fdi"] is None
    assert got["fdi_note"].startswith("FDI undefined for 'lamp': X_ref,off (mean of each ROI "
                                      "over frames 0..3) is no off level there: no frame is "
                                      "distinguishable")  # fmt: skip
    assert (
        "this video cannot tell a lamp that never lit from a reference that is not dark"
        in (got["fdi_note"])
    )


def test_another_cameras_black_reference(tmp_path):
    # lit after a black stretch: every measured frame distinguishable from 0
    frames = tmp_path / "lit"
    rois = _frames(frames, [0] * 4 + [200] * 8)
    got = _measure(tmp_path, frames, rois, "--reference-off-frames", "0:4", "--start-frame", "4")
    assert got["x_ref_off"] == 0.0 and got["fdi"] == 1.0 and got["fdi_note"] is None
    # black throughout: nothing tells a lamp that never lit from a black reference
    frames = tmp_path / "black"
    rois = _frames(frames, [0] * 12)
    got = _measure(tmp_path, frames, rois, "--reference-off-frames", "0:4", "--start-frame", "4")
    assert got["fdi"] is None and "cannot tell" in got["fdi_note"]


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


def test_led_patch_config_5_is_defined_against_its_off_patch(tmp_path):
    plan = load_dataset("led_patch")
    assert plan.values(5) == {
        "lights[name=led].source.frequency_hz": 90.5,
        "lights[name=led].source.duty_cycle": 0.1,
        "camera.exposure_ms": 5.0,
        "camera.line_time_us": 0.0,
    }
    out = tmp_path / "r"
    render(plan.config_scene(5), out, formats=("mp4",))
    truth = {e["name"]: e for e in _strict((out / "run.json").read_text())["ground_truth"]["rois"]}
    led, off_patch = truth["led"], truth["off_reference"]
    # X_ref,off is the off patch, 5 ms x 0.25 = 1.25 au; the LED's mean is within 10 % of it,
    # but the LED has an off state: FDI is a number, the fraction of frames that catch a pulse
    assert led["x_ref_off"] == pytest.approx(1.25, rel=1e-12)
    assert (led["mean_au"] - 1.25) / 1.25 < 0.1
    assert led["fdi"] is not None and led["fdi_note"] is None
    assert 0 < led["fdi"] < 1
    assert led["light_steady"] is False
    assert led["x_dark"] == pytest.approx(1.25, rel=1e-12)  # the LED's own off level
    # the off patch against itself: (B), a steady light
    assert off_patch["fdi"] is None and "the ROI's light is steady" in off_patch["fdi_note"]
    # measured from the video with the render's settings: the same verdicts
    rc, _, err = run_cli(["measure", str(out / "video.mp4"), "-o", str(tmp_path / "m"), "-q"])
    assert rc == 0, err
    got = {r["name"]: r for r in _strict((tmp_path / "m" / "metrics.json").read_text())["rois"]}
    assert got["led"]["fdi"] is not None and got["led"]["fdi_note"] is None
    assert got["off_reference"]["fdi"] is None
    assert got["off_reference"]["fdi_note"] == off_patch["fdi_note"]


# -- sweeps ---------------------------------------------------------------------------------------


def test_hdr_merge_vanishing_lamp_keeps_fdi_zero(tmp_path):
    data = copy.deepcopy(OLD["hdr_merge"])  # the engine's form of the shipped sweep
    data["axes"] = {"pixel.hdr.exposures[1].exposure_ms": [0.02, 0.5],
                    "light.frequency_hz": [60.0]}  # fmt: skip
    folder = run_sweep(sweep_from_dict(data), tmp_path / "s", workers=1, report=write_report).folder
    df = pd.read_parquet(folder / "results").sort_values("config_id")
    # the merged signal is 0 in every frame, X_ref,off the RC edge's minimum through the pixel
    assert (df["x_max"] == 0.0).all()
    assert (df["x_ref_off"] > 0).all() and (df["x_ref_off"] < 1e-100).all()
    assert df["fdi"].tolist() == [0.0, 0.0]
    assert "FDI undefined" not in (folder / "summary.md").read_text(encoding="utf-8")


def test_sweep_fdi_is_nan_only_for_a_steady_light(tmp_path):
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
        "axes": {"light.duty_cycle": [0.02, 0.5], "light.contrast": [0.0, 0.5]},
        "metrics": ["fmi", "fdi", "mmp"],
        "phase_averaged": True,
    }
    folder = run_sweep(sweep_from_dict(data), tmp_path / "s", workers=1, report=write_report).folder
    df = pd.read_parquet(folder / "results").set_index(["light.duty_cycle", "light.contrast"])
    # 2 %: mean 11 x 0.26 = 2.86 au, 4 % above X_ref,off = 11 x 0.25 = 2.75 au, and an 11 ms
    # exposure holds 0.99 periods, so no frame reaches 10 %: a lamp that reads as off, FDI 0
    lamp = df.loc[(0.02, 0.5)]
    assert (lamp["x_mean"] - 2.75) / 2.75 == pytest.approx(0.04, abs=1e-3)
    assert lamp["fdi"] == 0.0 and lamp["fdi_phase_avg"] == 0.0
    # 50 %: mean 5.5 au, every frame twice the off level
    assert df.loc[(0.5, 0.5), "fdi"] == 1.0 and df.loc[(0.5, 0.5), "fdi_phase_avg"] == 1.0
    # contrast 0: a steady light at 0.25, its off level its only level: (B), at any duty
    for duty in (0.02, 0.5):
        flat = df.loc[(duty, 0.0)]
        assert np.isnan(flat["fdi"]) and np.isnan(flat["fdi_phase_avg"])
    summary = (folder / "summary.md").read_text(encoding="utf-8")
    section = summary.split("## Metrics over all configurations\n")[1].split("\n## ")[0]
    assert ("FDI undefined for 2 of 4 configurations: X_ref,off (the light's off level) is no "
            "off level there: no frame is distinguishable") in section  # fmt: skip
    assert "these are steady lights" in section
    # the sweep's page says it under the same table
    rc, _, err = run_cli(["report", str(folder), "-q"])
    assert rc == 0, err
    page = html.unescape((folder / "report.html").read_text(encoding="utf-8"))
    (line,) = [n for n in section.splitlines() if n.startswith("FDI undefined")]
    assert line.rstrip(".") in page


def test_mmp_note_cites_the_paper_only_for_a_reference_above_the_mean():
    above = mmp_reference_note(["a"], [1.5], reference="r", delta=0.1)
    below = mmp_reference_note(["a"], [0.5], reference="r", delta=0.1)
    assert "the seed paper's finding about the on-level reference" in above
    assert "seed paper" not in below and "(X_ref,on is 0.5x its mean)" in below
