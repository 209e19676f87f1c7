"""The scenes shipped in ``flickervideo/scenes/``: they load, validate, render, and show what their
comments promise.

Where the expected values come from:

- each scene's own comment: p2020_chart (a schedule per lamp: off level for the first second,
  the PWM's DC-equivalent level, its time average, for the next, then PWM; measure takes
  X_ref,off from frames 1-27, X_ref,on from 31-57 and the metrics from frame 61, so no row's
  exposure in those stretches straddles a change), banding_ac50 (full-wave 50 Hz AC flickers at
  100 Hz, a 7 ms exposure shows bands, 10 ms integrates one whole period in every row so the
  bands vanish), traffic_light (the red lamp is lit for the first 3 s, then shows only a faint
  level, 0.04);
- exposure windows from ``docs/design.md``, "Rolling-shutter windows" (row r of frame k starts at
  start + k / fps + r * line_time); the whole-period integral of |sin| by hand, 2 / pi per unit
  time, so a 10 ms window of offset 0.05 + |sin| gives 1000 x 0.01 x (0.05 + 2 / pi) au;
- the duty-cycle mean of a PWM light (offset + contrast x D; an RC edge keeps the drive's
  average) for the chart's DC-equivalent levels.

The 1920x1080 chart renders only two frames here; the others are cut with
``flickervideo.scene.load.with_frames``.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from _cli import run_cli

from flickervideo.geometry import Rect
from flickervideo.light.combine import Schedule
from flickervideo.light.pwm import PWM
from flickervideo.render import iter_frames, plan_render, render
from flickervideo.scene import default_scene_path, load_scene
from flickervideo.scene.load import with_frames

SCENES = Path(str(resources.files("flickervideo") / "scenes"))
SHIPPED = sorted(p.name for p in SCENES.glob("*.yaml"))


def test_the_scenes_of_issues_3_and_4_are_shipped():
    assert SHIPPED == [
        "banding_ac50.yaml", "headlamp_hdr.yaml", "lfm_split_pixel.yaml", "p2020_chart.yaml",
        "p2020_validation.yaml", "paper_hdr.yaml", "traffic_light.yaml",
        "traffic_light_rggb.yaml",
    ]  # fmt: skip
    assert default_scene_path() == SCENES / "p2020_chart.yaml"
    assert load_scene().name == "p2020_chart"


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scene_validates(name):
    rc, out, err = run_cli(["validate", str(SCENES / name)])
    assert rc == 0 and err == ""
    assert f"valid scene {name.removesuffix('.yaml')!r}" in out


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scene_loads_and_its_rois_fit(name):
    s = load_scene(SCENES / name)
    cam = s.camera
    assert s.rois, name
    for r in s.rois:
        assert r.x + r.width <= cam.width and r.y + r.height <= cam.height, r
    names = [r.name for r in s.rois]
    assert len(set(names)) == len(names)
    m = s.measure
    assert m.start_frame < cam.frames
    for ab in (m.reference_off_frames, m.reference_on_frames):
        assert ab is None or 0 <= ab[0] < ab[1] <= cam.frames
    assert cam.exposure_ms <= 1000 / cam.fps
    assert cam.height * cam.line_time_us / 1000 <= 1000 / cam.fps


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scene_renders_small(name, tmp_path):
    s = with_frames(load_scene(SCENES / name), 2)
    assert s.camera.frames == 2
    res = render(s, tmp_path / "out", formats=["exr", "mp4"])
    assert sorted(p.name for p in (tmp_path / "out" / "frames").iterdir()) == [
        "000000.exr", "000001.exr",
    ]  # fmt: skip
    assert (tmp_path / "out" / "video.mp4").stat().st_size > 0
    assert res.roi_series.shape == (2, len(s.rois))
    assert np.all(np.isfinite(res.roi_series)) and np.all(res.roi_series >= 0)
    assert np.any(res.roi_series > 0)


def test_with_frames_keeps_cuts_or_drops_the_measure_defaults():
    chart = load_scene()
    assert chart.camera.frames == 300
    assert chart.measure.start_frame == 61
    assert chart.measure.reference_off_frames == [1, 28]
    assert chart.measure.reference_on_frames == [31, 58]
    assert chart.notes == ()
    cut = with_frames(chart, 100)  # everything fits: nothing changes, nothing to say
    assert cut.measure == chart.measure and cut.notes == ()
    cut = with_frames(chart, 60)
    assert cut.camera.frames == 60 and cut.resolved["camera"]["frames"] == 60
    assert cut.measure.start_frame == 0  # 61 is beyond 60 frames
    assert cut.measure.reference_off_frames == [1, 28]  # still inside
    assert cut.measure.reference_on_frames == [31, 58]
    assert (
        len(cut.notes) == 1
        and "measure.start_frame 61 is after the last frame (59)" in (cut.notes[0])
    )
    cut = with_frames(chart, 40)
    assert cut.measure.reference_on_frames == [31, 40]  # begins inside: cut at the last frame
    assert (
        "measure.reference_on_frames [31, 58] ends after the last frame: cut to [31, 40]"
        in (cut.notes[0])
    )
    cut = with_frames(chart, 30)
    assert cut.measure.reference_on_frames is None
    assert "reference_on_frames" not in cut.resolved["measure"]  # absent, as in any scene
    more = with_frames(chart, 1000)  # the lights are defined at all times: the video goes on
    assert more.camera.frames == 1000 and more.measure == chart.measure
    assert more.notes[0].startswith("rendering 1000 frames, more than the scene's 300")


# -- the chart -------------------------------------------------------------------------------------


def test_chart_has_one_roi_per_lamp_inside_it_and_a_clear_background_roi():
    s = load_scene()
    assert (s.camera.width, s.camera.height, s.camera.fps) == (1920, 1080, 30.0)
    assert s.camera.line_time_us == pytest.approx(1e6 / (30 * 1125))  # 29.63 us, 45 blank rows
    assert len(s.lights) == 42
    by = {r.name: r for r in s.rois}
    assert list(by) == [lp.name for lp in s.lights] + ["background"]
    for lp in s.lights:
        r, shape = by[lp.name], lp.shape
        assert isinstance(shape, Rect) and r.light == lp.name
        assert shape.x <= r.x and r.x + r.width <= shape.x + shape.width
        assert shape.y <= r.y and r.y + r.height <= shape.y + shape.height
    bg = by["background"]
    for lp in s.lights:
        x0, y0, x1, y1 = lp.shape.bbox()
        assert bg.x + bg.width <= x0 or bg.x >= x1 or bg.y + bg.height <= y0 or bg.y >= y1
    # no two lamps overlap, so each ROI sees its own lamp only
    boxes = [lp.shape.bbox() for lp in s.lights]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1 :]:
            assert a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1]


def test_chart_schedules_match_its_comment():
    s = load_scene()
    pwm_lamps = [lp for lp in s.lights if isinstance(lp.source, Schedule)]
    assert len(pwm_lamps) == 40
    for lp in pwm_lamps:
        sch = lp.source
        assert sch.change_times_s == (1.0, 2.0)
        off, steady, pwm = sch.lights
        assert isinstance(pwm, PWM)
        assert off.level == pwm.offset, lp.name  # off: the LED's off level
        want = pwm.offset + pwm.contrast * pwm.duty_cycle  # the DC-equivalent level
        assert steady.level == pytest.approx(want, rel=1e-12), lp.name
        assert pwm.mean() == pytest.approx(want, rel=1e-9), lp.name
    freqs = sorted({lp.source.lights[2].frequency_hz for lp in pwm_lamps})
    assert freqs == [70, 90.5, 145, 180.5, 301, 499, 1003, 1997]
    assert s.light("off_reference").source.level == 0.25
    assert s.light("dc_on_reference").source.level == 0.75


def test_chart_reference_stretches_do_not_straddle_a_change():
    s = load_scene()
    timing = s.camera.timing()
    m = s.measure

    def span(a, b):
        t0, t1 = timing.windows(np.arange(a, b), s.camera.height)
        return float(t0.min()), float(t1.max())

    lo, hi = span(*m.reference_off_frames)
    assert 0.0 <= lo and hi < 1.0
    lo, hi = span(*m.reference_on_frames)
    assert 1.0 <= lo and hi < 2.0
    lo, _ = span(m.start_frame, s.camera.frames)
    assert lo >= 2.0


def test_chart_renders_two_frames_with_the_lamps_at_their_off_level(tmp_path):
    s = with_frames(load_scene(), 2)
    res = render(s, tmp_path / "chart", formats=["exr"])
    by = dict(zip(res.roi_names, res.roi_series.T, strict=True))
    # the first second: every lamp at its off level, exposure 5 ms; the board at 0.05
    assert by["led_70hz_d10"] == pytest.approx([0.25 * 5] * 2, rel=1e-12)
    assert by["led_1997hz_d50dim"] == pytest.approx([0.05 * 5] * 2, rel=1e-12)
    assert by["dc_on_reference"] == pytest.approx([0.75 * 5] * 2, rel=1e-12)
    assert by["background"] == pytest.approx([0.05 * 5] * 2, rel=1e-12)


# -- banding -------------------------------------------------------------------------------------


def _row_levels(scene):
    """Each row's signal divided by the background image (the row integral), per frame."""
    plan = plan_render(scene)
    img = plan.background
    mask = img > 0.02
    out = []
    for frame in (f.channels["Y"] for f in iter_frames(plan)):
        ratio = np.divide(frame, img, out=np.full(frame.shape, np.nan), where=mask)
        out.append(ratio)
    return out


def test_banding_ac50_shows_bands_along_the_frame():
    s = with_frames(load_scene(SCENES / "banding_ac50.yaml"), 2)
    assert s.camera.exposure_ms == 7.0 and s.background.image is not None
    for ratio in _row_levels(s):
        rows = np.nanmean(ratio, axis=1)
        # within a row the signal is the image times one integral
        spread = np.nanmax(ratio, axis=1) - np.nanmin(ratio, axis=1)
        assert np.nanmax(spread / rows) < 1e-5
        # along the frame the rows differ: 7 ms windows of a 10 ms flicker period
        assert np.nanmax(rows) / np.nanmin(rows) > 1.3
        # about three dark-bright cycles over the 32 ms readout: count the local minima
        smooth = rows[~np.isnan(rows)]
        minima = np.sum((smooth[1:-1] < smooth[:-2]) & (smooth[1:-1] <= smooth[2:]))
        assert 3 <= minima <= 4


def test_banding_ac50_with_whole_periods_has_no_bands(tmp_path):
    text = (SCENES / "banding_ac50.yaml").read_text()
    assert text.count("exposure_ms: 7\n") == 1
    (tmp_path / "street.png").write_bytes((SCENES / "street.png").read_bytes())
    copy = tmp_path / "banding10.yaml"
    copy.write_text(text.replace("exposure_ms: 7\n", "exposure_ms: 10\n"))
    s = with_frames(load_scene(copy), 2)
    want = 1000 * 0.010 * (0.05 + 2 / math.pi)  # one whole period of offset + |sin|
    for ratio in _row_levels(s):
        rows = np.nanmean(ratio, axis=1)
        assert np.nanmax(rows) / np.nanmin(rows) - 1 < 1e-6
        np.testing.assert_allclose(rows[~np.isnan(rows)], want, rtol=1e-6)


# -- traffic light -----------------------------------------------------------------------------


def test_traffic_light_red_is_lit_for_three_seconds_then_dark():
    s = load_scene(SCENES / "traffic_light.yaml")
    assert s.camera.frames == 180 and s.camera.fps == 30
    names = [r.name for r in s.rois]
    assert names == ["red", "amber", "green", "background"]  # the housing has roi: false
    red = s.rois[0]
    timing = s.camera.timing()
    rows = np.arange(red.y, red.y + red.height)
    t0, t1 = timing.windows(np.arange(180), rows)
    lit = t1[:, -1, 0] <= 3.0  # every ROI row's exposure ends before the change
    dark = t0[:, 0, 0] >= 3.0
    assert lit.sum() == 90 and dark.sum() == 90  # frames 0-89 and 90-179
    plan = plan_render(s)
    means = np.array(
        [f[red.slices].mean(dtype=np.float64) for f in (x.channels["Y"] for x in iter_frames(plan))]
    )
    # dark: the faint level 0.04 for the 1 ms exposure, in every frame
    np.testing.assert_allclose(means[dark], 0.04 * 1.0, rtol=1e-6)
    # lit: a 200 Hz PWM of 4 x 40 % on average (1.6 au), every frame well above the faint level
    assert means[lit].min() > 10 * 0.04
    assert means[lit].mean() == pytest.approx(4 * 0.4 * 1.0, rel=0.1)
    assert np.ptp(means[lit]) > 0.5  # the short exposure catches the PWM in different phases
