"""The seed paper's pixel as a scene's sensor model (``sensor: {model: paper}``).

Where the expected values come from:

- the seed paper (Wittpahl, Braun, Deegan, "Photo-diode model"): the signal is the light's
  integral over the exposure (level x ms) times the sensitivity, clipped at the full well. The
  integral is computed here by ``scipy.integrate.quad`` of the step-PWM level written out
  (offset + contrast while the phase is inside the duty cycle), not by the light model;
- the sweep engine's series (:func:`flickervideo.sweep.pixel.series`) of the same configuration
  (one row of a rolling shutter, the same HDR exposures, gains, full wells and merge band):
  the render's exact model series must equal it to 1e-12 au, which is what makes a scene and a
  sweep one camera;
- the closed form of the noise: Poisson(k x) / k + N(0, sigma / k) has mean x and variance
  x / k + (sigma / k)^2; the tolerances are 5 standard errors of the sample size;
- reproducibility: frames depend on the seed, frame and exposure alone (the same files on 1
  and 2 threads, and again with the same seed).
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import OpenEXR
import pytest
import yaml
from _cli import run_cli
from scipy import integrate

from flickervideo.isp import alpha_merge
from flickervideo.light import from_dict
from flickervideo.render import PaperImaging, render
from flickervideo.scene import load_scene, scene_from_dict, scene_path
from flickervideo.sweep import shipped_sweep
from flickervideo.sweep.pixel import Batch, hdr_offsets, saturation_level, series

PWM = {
    "kind": "pwm",
    "frequency_hz": 73.0,
    "duty_cycle": 0.3,
    "edge": "step",
    "offset": 0.05,
    "contrast": 1.0,
    "phase_deg": 30.0,
}
FPS, LINE_US = 30.0, 20.0


def _level(t):
    """The step PWM's level at time t (s), written out."""
    phase = (PWM["frequency_hz"] * t - PWM["phase_deg"] / 360.0) % 1.0
    return PWM["offset"] + PWM["contrast"] * (phase < PWM["duty_cycle"])


def _quad_au(a, b):
    """The light's integral over [a, b] s, au (level x ms), by adaptive quadrature."""
    f = PWM["frequency_hz"]
    # the level's edges inside the window, so that quad integrates smooth pieces
    n0, n1 = math.floor(a * f) - 1, math.ceil(b * f) + 1
    shift = PWM["phase_deg"] / 360.0
    edges = [(n + shift + d) / f for n in range(n0, n1) for d in (0.0, PWM["duty_cycle"])]
    inside = sorted(t for t in edges if a < t < b)
    value, _ = integrate.quad(_level, a, b, points=inside or None, limit=200, epsabs=1e-13)
    return 1000.0 * value


def _scene(sensor, *, hdr=None, camera=None, lights=None, seed=0, rois=None):
    cam = {"width": 6, "height": 4, "fps": FPS, "frames": 12, "line_time_us": LINE_US}
    if hdr is None:
        cam["exposure_ms"] = 11.0
    d = {
        "seed": seed,
        "camera": cam | (camera or {}),
        "lights": lights or [{"name": "led", "rect": [0, 0, 6, 4], "source": PWM}],
        "rois": rois
        or [{"name": f"row{r}", "x": 1, "y": r, "width": 4, "height": 1} for r in range(4)],
        "output": {"formats": ["exr"]},
    }
    if sensor is not None:  # (sensor: null is a physical sensor with every default)
        d["sensor"] = sensor
    if hdr is not None:
        d["hdr"] = hdr
    return scene_from_dict(d, name="paper")


def _exr(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {n: np.array(c.pixels, dtype=np.float64) for n, c in f.channels().items()}


def _frames(folder):
    return [_exr(p) for p in sorted((folder / "frames").glob("*.exr"))]


def _truth(folder):
    with open(folder / "groundtruth.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "frame"}


def _window(k, r, exposure_ms=11.0, offset_ms=0.0):
    a = k / FPS + r * LINE_US * 1e-6 + offset_ms / 1000.0
    return a, a + exposure_ms / 1000.0


# -- the model: sensitivity x the exact integral, clipped ---------------------------------------
def test_exr_roi_means_are_sensitivity_times_the_quad_integral_clipped(tmp_path):
    gain = 1.7
    exact = np.array([[_quad_au(*_window(k, r)) for r in range(4)] for k in range(12)])
    well = float(np.median(gain * exact))  # about half the rows of the frames clip
    scene = _scene({"model": "paper", "sensitivity": gain, "full_well_au": well})
    render(scene, tmp_path / "out")
    frames = _frames(tmp_path / "out")
    assert len(frames) == 12 and set(frames[0]) == {"Y"}  # one exposure: the au path's one plane
    got = np.array([[f["Y"][r, 1:5].mean() for r in range(4)] for f in frames])
    want = np.minimum(gain * exact, well)
    assert 0.2 < np.mean(want == well) < 0.8  # both sides of the clip are tested
    np.testing.assert_allclose(got, want, rtol=2e-7)  # float32 planes
    truth = _truth(tmp_path / "out")  # the model series (float64) and the light's au
    for r in range(4):
        np.testing.assert_allclose(truth[f"row{r}"], want[:, r], rtol=1e-12)
        np.testing.assert_allclose(truth[f"row{r}.au.e0"], exact[:, r], rtol=1e-12)
    record = json.loads((tmp_path / "out" / "run.json").read_text(encoding="utf-8"))
    assert record["sensor"]["model"] == "paper"
    assert record["sensor"]["sensitivity"] == [gain] and record["sensor"]["full_well_au"] == [well]
    entry = record["ground_truth"]["rois"][0]
    assert entry["mean_au"] == pytest.approx(want[:, 0].mean(), rel=1e-12)
    assert entry["light_mean_au"] == [pytest.approx(exact[:, 0].mean(), rel=1e-12)]


def test_no_full_well_and_unit_sensitivity_is_the_au_render(tmp_path):
    render(_scene(None), tmp_path / "au")  # no sensor at all: the paper's au as it is
    render(_scene({"model": "paper"}), tmp_path / "paper")
    for a, p in zip(_frames(tmp_path / "au"), _frames(tmp_path / "paper"), strict=True):
        np.testing.assert_array_equal(a["Y"], p["Y"])


# -- HDR: the render's merge is the sweep engine's -----------------------------------------------
HDR = {
    "timing": "sequential",
    "gap_us": 50.0,
    "exposures": [
        {"exposure_ms": 11.0, "sensitivity": 1.0, "full_well_au": 6.2},
        {"exposure_ms": 1.0, "sensitivity": 2.0, "full_well_au": 100.0},
    ],
    "merge": {"start": 0.8, "end": 0.95},
}


def test_hdr_merge_equals_the_sweep_engines_series(tmp_path):
    scene = _scene({"model": "paper", "sensitivity": 1.5}, hdr=HDR, camera={"frames": 30})
    render(scene, tmp_path / "out")
    truth = _truth(tmp_path / "out")
    exposures = (11.0, 1.0)
    batch = Batch(
        ids=np.array([0]),
        fps=FPS,
        frames=30,
        start_ms=0.0,
        line_time_us=LINE_US,
        rows=(1, 2),  # the one-row ROI row1
        exposures_ms=exposures,
        offsets_ms=hdr_offsets(exposures, "sequential", 50.0, None),
        gains=(1.5 * 1.0, 1.5 * 2.0),  # the sensor's sensitivity x each exposure's
        full_wells=(6.2, 100.0),
        merge=(0.8, 0.95),
        noise=None,
    )
    swept = series(from_dict(PWM), batch)[0]
    # the blend band [0.8, 0.95] x 6.2 au of the long exposure is crossed: all three regimes
    long = 1.5 * truth["row1.au.e0"]
    assert np.any(long < 0.8 * 6.2) and np.any(long > 0.95 * 6.2)
    np.testing.assert_allclose(truth["row1"], swept, rtol=0, atol=1e-12)
    # and the EXR planes: each exposure's signal, and Y their merge (float32)
    frames = _frames(tmp_path / "out")
    assert set(frames[0]) == {"au.e0", "au.e1", "Y"}
    for k, f in enumerate(frames):
        e0, e1 = f["au.e0"][1, 1:5], f["au.e1"][1, 1:5]
        np.testing.assert_allclose(e0, min(long[k], 6.2), rtol=2e-7)
        np.testing.assert_allclose(e1, 3.0 * truth["row1.au.e1"][k], rtol=2e-7)
        by_hand = alpha_merge([e0, e1], ratios=[1.0, 11.0 * 1.5 / (1.0 * 3.0)],
                              saturations=[6.2, 100.0], start=0.8, end=0.95)  # fmt: skip
        np.testing.assert_allclose(f["Y"][1, 1:5], by_hand, rtol=1e-6)
        np.testing.assert_allclose(f["Y"][1, 1:5], swept[k], rtol=1e-6)


# -- noise: the closed form, and reproducibility -------------------------------------------------
DC = {"kind": "constant", "level": 0.5}


def _dc_scene(seed=0, noise=None):
    noise = noise or {"electrons_per_au": 20.0, "read_noise_e": 3.0}
    return _scene(
        {"model": "paper", "noise": noise},
        camera={"width": 64, "height": 64, "frames": 5, "exposure_ms": 10.0},
        lights=[{"name": "dc", "rect": [0, 0, 64, 64], "source": DC}],
        rois=[{"name": "all", "x": 0, "y": 0, "width": 64, "height": 64}],
        seed=seed,
    )


def test_shot_and_read_noise_have_the_closed_form_mean_and_variance(tmp_path):
    render(_dc_scene(), tmp_path / "out")
    x = np.stack([f["Y"] for f in _frames(tmp_path / "out")]).ravel()  # 5 x 64 x 64 samples
    n, mean, k, sigma = x.size, 5.0, 20.0, 3.0  # 0.5 x 10 ms = 5 au = 100 e-
    var = mean / k + (sigma / k) ** 2  # 0.2725 au^2
    # 5 standard errors: of the mean sqrt(var / n); of the variance var sqrt(2 / (n - 1)) (the
    # sum is close to normal at 100 e-: its excess kurtosis, 1 / (k x) = 0.01, is negligible)
    assert abs(x.mean() - mean) < 5 * math.sqrt(var / n)
    assert abs(x.var(ddof=1) - var) < 5 * var * math.sqrt(2 / (n - 1))
    # the shot part alone is whole electrons: (x k - read part) is not, but read_noise 0 is
    render(_dc_scene(noise={"electrons_per_au": 20.0}), tmp_path / "shot")
    y = _frames(tmp_path / "shot")[0]["Y"] * 20.0
    np.testing.assert_allclose(y, np.rint(y), atol=1e-4)
    # the truth is the noiseless model
    assert _truth(tmp_path / "out")["all"] == pytest.approx([5.0] * 5, rel=1e-12)


def test_same_seed_same_frames_on_one_or_two_threads(tmp_path):
    render(_dc_scene(seed=4), tmp_path / "a", threads=1)
    render(_dc_scene(seed=4), tmp_path / "b", threads=2)
    render(_dc_scene(seed=5), tmp_path / "c", threads=1)
    a, b, c = (_frames(tmp_path / n) for n in "abc")
    for fa, fb in zip(a, b, strict=True):
        np.testing.assert_array_equal(fa["Y"], fb["Y"])
    assert np.mean(a[0]["Y"] != c[0]["Y"]) > 0.5  # another seed, other noise
    assert np.mean(a[0]["Y"] != a[1]["Y"]) > 0.5  # drawn per frame
    assert (tmp_path / "a" / "groundtruth.csv").read_bytes() == (
        tmp_path / "b" / "groundtruth.csv"
    ).read_bytes()


def test_the_sensor_seed_overrides_the_scenes(tmp_path):
    s = _dc_scene(seed=9)
    own = scene_from_dict(
        s.resolved
        | {"seed": 1, "sensor": {"model": "paper", "seed": 9,
                                 "noise": {"electrons_per_au": 20.0, "read_noise_e": 3.0}}},
        name="paper",
    )  # fmt: skip
    render(s, tmp_path / "a")
    render(own, tmp_path / "b")
    np.testing.assert_array_equal(_frames(tmp_path / "a")[2]["Y"], _frames(tmp_path / "b")[2]["Y"])


# -- the command line: measure reads the model's signal; one-line refusals ------------------------
SCENE = """\
camera: {width: 8, height: 4, fps: 30, frames: 4, exposure_ms: 11}
sensor:
  model: paper
  sensitivity: 2.0
  full_well_au: 5.0
lights:
  - name: led
    rect: [0, 0, 8, 4]
    source: {kind: constant, level: 0.2}
output: {formats: [exr]}
"""


def test_measure_of_a_paper_render_measures_the_model_signal(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(SCENE, encoding="utf-8")
    rc, _, err = run_cli(["render", str(path), "-o", str(tmp_path / "r"), "-q"])
    assert rc == 0, err
    rc, _, err = run_cli(["measure", str(tmp_path / "r"), "-o", str(tmp_path / "m"), "-q"])
    assert rc == 0, err
    metrics = json.loads((tmp_path / "m" / "metrics.json").read_text(encoding="utf-8"))
    # 0.2 x 11 ms = 2.2 au, x 2 = 4.4 au, under the 5 au full well
    assert metrics["rois"][0]["mean"] == pytest.approx(4.4, rel=1e-6)


@pytest.mark.parametrize(
    ("old", "new", "line", "message"),
    [
        ("model: paper", "model: unknown", 3, "sensor.model: 'unknown' is invalid"),
        ("  full_well_au: 5.0", "  full_well_au: 5.0\n  cfa: RGGB", 6,
         "sensor.cfa: is a key of sensor model 'physical', not of model 'paper'"),
        ("full_well_au: 5.0", "full_well_au: 0", 5, "sensor.full_well_au: must be > 0, got 0"),
        ("full_well_au: 5.0", "full_well_e: 5.0", 5,
         "sensor.full_well_e: is a key of sensor model 'physical', not of model 'paper'"),
    ],
)  # fmt: skip
def test_bad_keys_are_one_line_errors_with_exit_2(tmp_path, old, new, line, message):
    assert SCENE.count(old) == 1
    path = tmp_path / "p.yaml"
    path.write_text(SCENE.replace(old, new), encoding="utf-8")
    rc, out, err = run_cli(["render", str(path), "-o", str(tmp_path / "r"), "-q"])
    assert rc == 2 and out == ""
    assert len(err.splitlines()) == 1, err
    assert f"p.yaml:{line}: {message}" in err
    assert not (tmp_path / "r").exists()


def test_a_physical_sensor_refuses_the_paper_keys(tmp_path):
    text = SCENE.replace("  model: paper\n  sensitivity: 2.0\n", "  cfa: mono\n")
    path = tmp_path / "p.yaml"
    path.write_text(text, encoding="utf-8")
    rc, _, err = run_cli(["validate", str(path)])
    assert rc == 2
    assert "sensor.full_well_au: is a key of sensor model 'paper', not of model 'physical'" in err
    assert len(err.splitlines()) == 1


# -- the shipped example ------------------------------------------------------------------------
def test_the_shipped_paper_hdr_scene_shows_the_merge_artefact_its_comment_describes(tmp_path):
    scene = load_scene(scene_path("paper_hdr"))
    assert scene.paper is not None and scene.sensor is None
    assert scene.paper.full_wells_au == (4.0, 4.0) and scene.paper.noise == (100.0, 2.0)
    render(scene, tmp_path / "r", formats=["exr"])
    record = json.loads((tmp_path / "r" / "run.json").read_text(encoding="utf-8"))
    lamp = next(r for r in record["ground_truth"]["rois"] if r["name"] == "lamp")
    # 11 ms x 0.2 x level 5 = 11 au on average saturates the 4 au long exposure; the short
    # exposure's at most 0.6875 ms x 5 = 3.4 au does not reach its 4 au
    assert lamp["light_mean_au"][0] == pytest.approx(11.0, rel=0.01)
    assert lamp["saturates"] == [True, False]
    # the merged exact series flickers fully (FMI 1: frames where the short exposure misses
    # every pulse are 0) where the long exposure alone holds two or three pulses (FMI 0.17)
    assert lamp["fmi"] == pytest.approx(1.0) and lamp["min_au"] == 0.0
    long = _truth(tmp_path / "r")["lamp.au.e0"]
    assert (long.max() - long.min()) / (long.max() + long.min()) < 0.2


def test_the_shipped_paper_hdr_lamp_is_the_hdr_merge_sweeps_series_at_its_point(tmp_path):
    """The scene's comment: one point of sweeps/hdr_merge.yaml, the same numbers."""
    sweep = yaml.safe_load(shipped_sweep("hdr_merge").read_text(encoding="utf-8"))["scene"]
    pixel, hdr = sweep["sensor"], sweep["hdr"]
    exposures = (hdr["exposures"][0]["exposure_ms"], 0.6875)  # the scene's point of the axis
    light = from_dict(sweep["lights"][0]["source"] | {"frequency_hz": 197.0})
    batch = Batch(
        ids=np.array([0]),
        fps=sweep["camera"]["fps"],
        frames=60,  # the scene's first 60 of the sweep's 300 frames
        start_ms=0.0,
        line_time_us=0.0,
        rows=(0, 1),
        exposures_ms=exposures,
        offsets_ms=hdr_offsets(exposures, hdr["timing"], 0.0, None),
        gains=(pixel["sensitivity"],) * 2,
        full_wells=(pixel["full_well_au"],) * 2,
        merge=(hdr["merge"]["start"], hdr["merge"]["end"]),
        noise=None,
    )
    render(load_scene(scene_path("paper_hdr")), tmp_path / "r", formats=["exr"])
    np.testing.assert_allclose(
        _truth(tmp_path / "r")["lamp"], series(light, batch)[0], rtol=0, atol=1e-12
    )


def test_x_dark_is_in_the_model_signals_unit(tmp_path):
    """FDI's off-level rule compares X_ref,off with x_dark: both after the sensitivity."""
    scene = _scene(
        {"model": "paper", "sensitivity": 3.0},
        lights=[{"name": "led", "rect": [0, 0, 6, 4], "source": PWM | {"offset": 0.2}}],
        rois=[{"name": "row0", "x": 1, "y": 0, "width": 4, "height": 1}],
    )
    render(scene, tmp_path / "r")
    entry = json.loads((tmp_path / "r" / "run.json").read_text(encoding="utf-8"))
    # the PWM's lowest level, its offset 0.2, for 11 ms, times the sensitivity 3
    assert entry["ground_truth"]["rois"][0]["x_dark"] == pytest.approx(3.0 * 11.0 * 0.2)


def test_measure_flags_the_roi_whose_signal_reaches_the_full_well(tmp_path):
    """measure reads each plane's saturation from the EXR header: the sweep's rule."""
    path = tmp_path / "p.yaml"
    # 0.2 x 11 ms x 2 = 4.4 au against a 4.0 au well: clipped in every frame
    path.write_text(SCENE.replace("full_well_au: 5.0", "full_well_au: 4.0"), encoding="utf-8")
    assert run_cli(["render", str(path), "-o", str(tmp_path / "r"), "-q"])[0] == 0
    for channel in ([], ["--channel", "Y"]):  # Y is the default channel
        argv = ["measure", str(tmp_path / "r"), "-o", str(tmp_path / "m"), "-q", "--overwrite"]
        assert run_cli(argv + channel)[0] == 0
        metrics = json.loads((tmp_path / "m" / "metrics.json").read_text(encoding="utf-8"))
        assert metrics["saturation_level"] == 4.0
        assert metrics["rois"][0]["saturated"] is True
    path.write_text(SCENE, encoding="utf-8")  # 4.4 au under the 5 au well
    assert run_cli(["render", str(path), "-o", str(tmp_path / "r"), "-q", "--overwrite"])[0] == 0
    argv = ["measure", str(tmp_path / "r"), "-o", str(tmp_path / "m"), "-q", "--overwrite"]
    assert run_cli(argv)[0] == 0
    metrics = json.loads((tmp_path / "m" / "metrics.json").read_text(encoding="utf-8"))
    assert metrics["saturation_level"] == 5.0 and metrics["rois"][0]["saturated"] is False


def test_the_merged_planes_saturation_is_the_sweeps(tmp_path):
    scene = _scene({"model": "paper", "sensitivity": 1.5}, hdr=HDR)
    plan_levels = PaperImaging(scene).saturation()
    batch_top = saturation_level(
        Batch(
            ids=np.array([0]), fps=FPS, frames=2, start_ms=0.0, line_time_us=0.0, rows=(0, 1),
            exposures_ms=(11.0, 1.0), offsets_ms=(0.0, 11.0), gains=(1.5, 3.0),
            full_wells=(6.2, 100.0), merge=(0.8, 0.95), noise=None,
        )
    )[0]  # fmt: skip
    assert plan_levels == {"au.e0": 6.2, "au.e1": 100.0, "Y": batch_top}
    assert batch_top == pytest.approx(100.0 * 11.0 * 1.5 / 3.0)
