"""measure_scene: a scene's ROIs measured as render + measure of it would, with or without windows.

Where the expected values come from:

- the plain path's numbers are, by definition, those of ``flickervideo render`` (EXR) and
  ``flickervideo measure`` of its folder: ``metrics.json``'s ``rois`` and ``notes``,
  ``timeseries.csv``, ``run.json``'s ``ground_truth.rois`` and ``notes``, ``groundtruth.csv``,
  read here from the files the commands write (series and metrics to 1e-6 relative, the exact
  truth to 1e-12, as the brief of ``measure_scene`` asks; in fact they are equal);
- the windowed path (``flickervideo/render/window.py``: only the pixels the ROIs need) gives the
  plain path's numbers bit for bit without noise: the same float32 operations pixel by pixel;
- with noise the windows draw their own noise (keyed by seed, frame, exposure and window), so
  their per-frame ROI means must agree with the render's in distribution: a two-sample
  Kolmogorov-Smirnov test (``scipy.stats.ks_2samp``) on 240 frames of a steady dim lamp keeps
  the null (p > 0.01), and the same test rejects it (p < 1e-3) when the lamp is 2 % brighter (a
  shift of about 0.6 of the means' spread: p was 1e-7 to 1e-22 on the four planes), so a pass
  is not for want of power; the same on the paper pixel's noise (p 0.99 and 2e-14); the
  fixed-pattern maps a window uses are the whole frame's, cropped (the same values).

The scenes: every shipped scene (au, paper, RGGB, RCCB, three-exposure DOL HDR, split pixel)
cut to three frames as ``tests/_render_digest.py``'s ``short_scene`` cuts them, with the sensor's
noise off; and variants for what no shipped scene has: lens blur (au and RGGB), a companding
ADC, and a 16 x 16 LED ROI at an odd offset through RGGB, three DOL exposures and a 12-bit
companding ADC (the benchmark's scene); per CFA plane on the raw and merged mosaics.
"""

from __future__ import annotations

import csv
import json
from typing import Any

import numpy as np
import pytest
import yaml
from _cli import run_cli
from _render_digest import FRAMES, SCENES, START_MS
from scipy import stats

from flickervideo.render import render
from flickervideo.scene import scene_from_dict
from flickervideo.sweep.scene_series import measure_scene

SHIPPED = sorted(p.stem for p in SCENES.glob("*.yaml"))
KNEES = [[0, 0], [2048, 2048], [4095, 3000]]


def _short(name: str) -> dict[str, Any]:
    """The shipped scene's data cut as ``short_scene`` cuts it (frames, start, stretches)."""
    data = yaml.safe_load((SCENES / f"{name}.yaml").read_text(encoding="utf-8"))
    data["camera"]["frames"] = FRAMES
    data["camera"]["start_ms"] = START_MS.get(name, data["camera"].get("start_ms", 0.0))
    m = data.get("measure") or {}
    for key in ("start_frame", "reference_off_frames", "reference_on_frames"):
        m.pop(key, None)
    data.setdefault("output", {})["formats"] = ["exr"]
    return data


def _quiet(data: dict[str, Any]) -> dict[str, Any]:
    """The scene with its sensor's noise off (the paper pixel's noise section removed)."""
    sensor = data.get("sensor")
    if sensor is not None and sensor.get("model") == "paper":
        sensor.pop("noise", None)
    elif sensor is not None:
        sensor["noise"] = False
    return data


def led16(*, noise: bool = False, frames: int = 3, luminance: float = 2000.0) -> dict[str, Any]:
    """A 16 x 16 LED ROI (odd offset) through RGGB, three DOL exposures, 12-bit companding ADC."""
    return {
        "name": "led16",
        "seed": 3,
        "camera": {"width": 96, "height": 64, "fps": 30, "frames": frames,
                   "line_time_us": 20.0},
        "sensor": {"cfa": "RGGB", "full_well_e": 10000, "read_noise_e": 2.0, "prnu": 0.01,
                   "dsnu_e": 1.0, "row_noise_e": 0.5, "noise": noise,
                   "adc": {"bits": 12, "gain_e_per_dn": 2.5, "black_level_dn": 64,
                           "companding": KNEES}},
        "hdr": {"timing": "sequential", "exposures": [
            {"exposure_ms": 8.0}, {"exposure_ms": 1.0}, {"exposure_ms": 0.125}]},
        "background": {"level": 1.0, "luminance_cd_m2": 20.0},
        "lights": [{"name": "led", "rect": [37, 21, 20, 20], "luminance_cd_m2": luminance,
                    "source": {"kind": "pwm", "frequency_hz": 90.0, "duty_cycle": 0.3}}],
        "rois": [{"name": "led", "x": 39, "y": 23, "width": 16, "height": 16},
                 {"name": "road", "x": 4, "y": 4, "width": 16, "height": 16}],
        "measure": {"reference_off_roi": "road"},
        "output": {"formats": ["exr"]},
    }  # fmt: skip


#: Edits of ``led16``: a sparse 4x4 tile (halo 3), mono (1x1 tile, no halo), an odd-sized frame
#: with an ROI in its corner (windows clipped at the frame's edge, off the tile grid), and an ROI
#: overlapping the LED's (their windows merge).
LED16 = {
    "cfa4x4": lambda d: d["sensor"].update(cfa="RGGBGRBGGBRGBGGR"),
    "mono": lambda d: d["sensor"].update(cfa="mono"),
    "edge": lambda d: (
        d["camera"].update(width=95, height=63),
        d["rois"].append({"name": "corner", "x": 80, "y": 48, "width": 15, "height": 15}),
    ),
    "overlap": lambda d: d["rois"].append(
        {"name": "half", "x": 47, "y": 31, "width": 16, "height": 16}
    ),
}


def _variant(key: str) -> tuple[dict[str, Any], str | None]:
    """The scene data of a case and the channel measured (None: the default, Y)."""
    if key.startswith("led16"):
        what, _, channel = key.partition("/")
        data = led16()
        for edit in what.split("+")[1:]:
            LED16[edit](data)
        return data, channel or None
    name, _, what = key.partition("+")
    data = _quiet(_short(name))
    if what == "blur":
        data.setdefault("optics", {})["blur_sigma_px"] = 1.5
    elif what == "companding":
        data["sensor"]["adc"]["companding"] = KNEES
    elif what:
        return data, what  # a channel
    return data, None


CASES = [
    *SHIPPED,
    "traffic_light+blur",
    "traffic_light_rggb+blur",
    "headlamp_hdr+companding",
    "traffic_light_rggb+raw.e0",
    "headlamp_hdr+hdr",
    "led16",
    "led16/raw.e1",
    "led16+cfa4x4/hdr",
    "led16+cfa4x4",
    "led16+mono",
    "led16+edge/raw.e0",
    "led16+overlap/raw.e2",
]


@pytest.mark.parametrize("key", CASES)
def test_windowed_equals_whole_frames(key):
    data, channel = _variant(key)
    scene = scene_from_dict(data, base=SCENES, name=data.get("name", key))
    plain = measure_scene(scene, channel=channel, windowed=False)
    win = measure_scene(scene, channel=channel)
    assert win.windows is not None and plain.windows is None
    assert np.array_equal(win.measurement.series.mean, plain.measurement.series.mean)
    assert np.array_equal(win.measurement.series.maximum, plain.measurement.series.maximum)
    assert win.rois == plain.rois
    assert win.notes == plain.notes
    assert win.truth == plain.truth and win.truth_notes == plain.truth_notes
    assert np.array_equal(win.truth_series, plain.truth_series)
    if channel is not None and channel.startswith(("raw.", "hdr")):
        # per CFA plane, as measure does on a mosaic
        assert all(r["plane"] for r in win.rois) and len(win.rois) > len(scene.rois)


def test_windows_merge_and_keep_the_cfa_phase():
    data, _ = _variant("led16+overlap")
    data["rois"].append({"name": "far", "x": 70, "y": 5, "width": 3, "height": 3})
    win = measure_scene(scene_from_dict(data, name="led16")).windows
    # RGGB: halo 1, starts rounded down and ends up to even; led (39, 23, 16 x 16) and half
    # (47, 31) overlap and merge into rows 22-48, columns 38-64; the road (4, 4) and far
    # (70, 5, 3 x 3) stand alone
    assert win is not None
    got = sorted((w.r0, w.r1, w.c0, w.c1) for w in win)
    assert got == [(2, 22, 2, 22), (4, 10, 68, 74), (22, 48, 38, 64)]


def test_windows_need_their_halo(monkeypatch):
    import flickervideo.render.window as window

    data = led16()
    data.pop("hdr")  # one exposure: the lamp is lit in Y
    data["camera"]["exposure_ms"] = 8.0
    data.pop("measure")
    # a 4 x 4 ROI at even offsets on the lamp's left edge (the lamp starts at column 37)
    data["rois"] = [{"name": "edge", "x": 36, "y": 24, "width": 4, "height": 4}]
    scene = scene_from_dict(data, name="led16")
    plain = measure_scene(scene, windowed=False)
    assert measure_scene(scene).measurement.series.mean.tolist() == (
        plain.measurement.series.mean.tolist()
    )
    monkeypatch.setattr(window, "halo_px", lambda plan: 0)
    bare = measure_scene(scene)
    # without the halo the window is the ROI, and the demosaic mirrors at its edge (column 36
    # sees column 37, lit, where the frame has 35, dark): the ROI's Y comes out brighter
    assert bare.windows == (window.Window(24, 28, 36, 40),)
    assert np.all(bare.measurement.series.mean > plain.measurement.series.mean)


def test_windows_are_fewer_pixels_on_the_chart():
    data = _quiet(_short("p2020_chart"))
    scene = scene_from_dict(data, base=SCENES, name="p2020_chart")
    win = measure_scene(scene)
    assert win.windows is not None
    area = sum((w.r1 - w.r0) * (w.c1 - w.c0) for w in win.windows)
    # au has no halo and the chart's 43 ROIs do not overlap: the windows are the ROIs, 42
    # patches of 78 x 78 and the 192 x 108 background, 13 % of the 1920 x 1080 frame
    assert len(win.windows) == len(scene.rois) == 43
    assert area == sum(r.width * r.height for r in scene.rois) == 42 * 78 * 78 + 192 * 108


def _close(got: Any, want: Any, rel: float, where: str = "") -> None:
    """``got`` equals ``want`` (parsed JSON), numbers to ``rel`` relative."""
    if isinstance(want, dict):
        assert isinstance(got, dict) and got.keys() == want.keys(), where
        for k in want:
            _close(got[k], want[k], rel, f"{where}.{k}")
    elif isinstance(want, list | tuple):
        assert isinstance(got, list | tuple) and len(got) == len(want), where
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            _close(g, w, rel, f"{where}[{i}]")
    elif isinstance(want, float) and not isinstance(got, bool):
        assert got == pytest.approx(want, rel=rel, abs=0), where
    else:
        assert got == want, where


def _csv(path) -> np.ndarray:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))[1:]
    return np.array([[float(v) for v in r[1:]] for r in rows])


def _render_and_measure(scene, folder, channel=None, metrics=(), more=()):
    render(scene, folder / "render", formats=["exr"], metrics=metrics)
    argv = ["measure", str(folder / "render"), "--output", str(folder / "m"), "--quiet", *more]
    argv += [] if channel is None else ["--channel", channel]
    rc, _, err = run_cli(argv + [x for m in metrics for x in ("--metric", m)])
    assert rc == 0, err
    metrics = json.loads((folder / "m" / "metrics.json").read_text())
    run = json.loads((folder / "render" / "run.json").read_text())
    return metrics, run


#: Extra metrics of a case (named with FMI, as a campaign names them: it is not added twice).
EXTRA = {"paper_hdr": ("fmi", "percent_flicker"), "led16/raw.e1": ("percent_flicker",)}


@pytest.mark.parametrize("key", [*SHIPPED, "traffic_light_rggb+blur", "led16/raw.e1"])
def test_equals_render_and_measure(key, tmp_path):
    data, channel = _variant(key)
    scene = scene_from_dict(data, base=SCENES, name=data.get("name", key))
    extra = EXTRA.get(key, ())
    got = measure_scene(scene, channel=channel, metrics=extra)
    given = tuple(m for m in extra if m != "fmi")
    metrics, run = _render_and_measure(scene, tmp_path, channel, given)
    if extra:
        assert "percent_flicker" in got.rois[0] and "percent_flicker" in got.truth[0]
    _close(got.rois, metrics["rois"], 1e-6, "rois")
    assert got.notes == metrics["notes"]
    series = _csv(tmp_path / "m" / "timeseries.csv")
    np.testing.assert_allclose(got.measurement.series.mean, series, rtol=1e-6, atol=0)
    _close(got.truth, run["ground_truth"]["rois"], 1e-12, "ground_truth")
    assert got.truth_notes == run["notes"]
    exact = _csv(tmp_path / "render" / "groundtruth.csv")
    np.testing.assert_allclose(got.truth_series.reshape(exact.shape), exact, rtol=1e-12, atol=0)


def _noisy(luminance: float = 2000.0, frames: int = 240):
    return scene_from_dict(led16(noise=True, frames=frames, luminance=luminance), name="led16")


def test_noise_plain_path_is_the_render(tmp_path):
    scene = _noisy(frames=4)
    got = measure_scene(scene, channel="raw.e1", windowed=False)
    metrics, _ = _render_and_measure(scene, tmp_path, "raw.e1")
    _close(got.rois, metrics["rois"], 1e-15, "rois")  # the same draws: equal


def _means(scene, *, windowed):
    # a dim lamp (about 24 e- a pixel in the 8 ms exposure, 9-16 DN above black): a 2 % change
    # shifts a plane's mean (64 pixels) by about 0.6 of its frame-to-frame spread
    s = measure_scene(scene, channel="raw.e0", windowed=windowed)
    return s.measurement.series.mean  # (F, n): led and road, per CFA plane


def test_noise_agrees_in_distribution_and_the_test_has_power():
    steady = {"source": {"kind": "constant", "level": 1.0}}
    data = led16(noise=True, frames=240, luminance=1.5)
    data["lights"][0].update(steady)
    base = _means(scene_from_dict(data, name="led16"), windowed=False)
    win = _means(scene_from_dict(data, name="led16"), windowed=True)
    data["lights"][0]["luminance_cd_m2"] = 1.5 * 1.02
    brighter = _means(scene_from_dict(data, name="led16"), windowed=True)
    led = [0, 1, 2, 3]  # the LED's four planes (R, Gr, Gb, B)
    for j in led:
        assert stats.ks_2samp(base[:, j], win[:, j]).pvalue > 0.01
        assert stats.ks_2samp(base[:, j], brighter[:, j]).pvalue < 1e-3
    # the draws differ from the render's (their own streams), the distribution does not
    assert not np.array_equal(base, win)
    assert np.mean(win[:, led]) == pytest.approx(np.mean(base[:, led]), rel=0.01)


def test_frames_cut_the_measurement_as_render_frames_does(tmp_path):
    from flickervideo.scene import load_scene, with_frames

    scene = load_scene(SCENES / "p2020_validation.yaml")
    # 12 frames: the off stretch [0, 30) is cut to [0, 12), the start frame 30 goes back to 0,
    # and render and measure both say so in their notes
    got = measure_scene(scene, frames=12)
    metrics, run = _render_and_measure(with_frames(scene, 12), tmp_path)
    assert got.options.reference_off_frames == (0, 12) and got.options.start_frame == 0
    assert any(n.startswith("render: ") for n in got.notes)
    assert got.notes == metrics["notes"] and got.truth_notes == run["notes"]
    _close(got.rois, metrics["rois"], 1e-6, "rois")
    _close(got.truth, run["ground_truth"]["rois"], 1e-12, "ground_truth")


def test_paper_pixel_noise_agrees_in_distribution():
    data = yaml.safe_load((SCENES / "paper_hdr.yaml").read_text(encoding="utf-8"))
    data["camera"]["frames"] = 240
    data["lights"][0]["source"] = {"kind": "constant", "level": 0.1}  # 1.1 au: below the well
    data["rois"] = [{"name": "spot", "x": 30, "y": 20, "width": 4, "height": 4}]
    data.pop("measure")

    def spot(level, windowed):
        data["lights"][0]["source"]["level"] = level
        s = measure_scene(scene_from_dict(data, name="paper"), windowed=windowed)
        return s.series.mean[:, 0]

    # 110 e- a pixel: a 16-pixel mean spreads by about 0.026 au, a 2 % change moves it 0.022
    base, win, brighter = spot(0.1, False), spot(0.1, True), spot(0.102, True)
    assert stats.ks_2samp(base, win).pvalue > 0.01
    assert stats.ks_2samp(base, brighter).pvalue < 1e-3
    assert not np.array_equal(base, win)


def test_windows_use_the_whole_frames_fixed_patterns():
    from flickervideo.render import plan_render
    from flickervideo.render.window import WindowedPlan

    plan = plan_render(scene_from_dict(led16(noise=True), name="led16"))
    wplan = WindowedPlan.of(plan)
    assert len(wplan.parts) == 2
    for i, part in enumerate(wplan.parts):
        ys, xs = part.window.slices
        assert part.plan.imaging.window == i and plan.imaging.window is None
        for own, whole in zip(part.plan.imaging.fixed, plan.imaging.fixed, strict=True):
            assert np.array_equal(own.prnu_gain, whole.prnu_gain[ys, xs])
            assert np.array_equal(own.dsnu_e, whole.dsnu_e[ys, xs])
            assert own.prnu_gain.std() > 0  # prnu 0.01: a map, not ones


def test_window_noise_streams_are_their_own_and_reproducible():
    from flickervideo.sensor.noise import frame_rng, window_rng

    def draw(rng):
        return rng.standard_normal(8).tolist()

    # SeedSequence(seed, spawn_key=(2, k, e, w)): reproducible, and apart from the frame's
    # stream (0, k, e), its children (the chain's shot, read and row noise) and other windows
    first = draw(window_rng(5, 3, 1, 0))
    assert first == draw(window_rng(5, 3, 1, 0))
    others = [draw(window_rng(5, 3, 1, 1)), draw(window_rng(5, 4, 1, 0)), draw(frame_rng(5, 3, 1))]
    others += [draw(c) for c in frame_rng(5, 3, 1).spawn(3)]
    assert all(first != o for o in others)


def test_options_override_the_folders_defaults_as_measure_does(tmp_path):
    from flickervideo.errors import ParameterError

    scene = scene_from_dict(led16(frames=4), name="led16")
    # an on patch and a stretch off reference, which replaces the scene's off patch (road)
    given = {"reference_on_roi": "road", "reference_off_frames": (0, 2), "threshold": None}
    got = measure_scene(scene, options=given)
    more = ["--reference-on-roi", "road", "--reference-off-frames", "0:2"]
    metrics, _ = _render_and_measure(scene, tmp_path, more=more)
    assert got.options.reference_off_roi is None and got.options.threshold == 0.1
    assert got.rois[0]["x_ref_on_kind"] == metrics["rois"][0]["x_ref_on_kind"]
    _close(got.rois, metrics["rois"], 1e-6, "rois")
    assert got.notes == metrics["notes"]
    with pytest.raises(ParameterError, match="reference-on-roi 'lamp' names no ROI"):
        measure_scene(scene, options={"reference_on_roi": "lamp"})


def test_the_canvas_holds_the_windows_rows_only_where_sums_are_the_frames():
    from flickervideo.sweep.scene_series import scene_frames

    chart = scene_from_dict(_quiet(_short("p2020_chart")), base=SCENES, name="p2020_chart")
    src = scene_frames(chart)
    # six rows of 78-pixel patches and the background's 108 rows (27-135, which meet the first
    # patch row, 116-194): 557 of the 1080 rows, every column
    assert src.canvas is not None and (src.canvas.height, src.canvas.width) == (557, 1920)
    assert [r.y for r in src.rois][:2] == [116 - 27, 116 - 27] and src.rois[0].x == chart.rois[0].x
    # led16 measured per plane: 4 x 2 regions cost more summed one by one than tables of its
    # 38 x 96 canvas (rows 2-40) would, so measure would take tables there: whole frames; its Y
    # (2 regions) is summed directly on the canvas
    small = scene_from_dict(led16(), name="led16")
    assert scene_frames(small, channel="raw.e0").canvas is None
    assert scene_frames(small).canvas == scene_frames(small, channel="Y").canvas
    assert scene_frames(small).canvas.height == 38
