"""Measuring physical renders: per CFA plane, raw saturation, and the HDR flicker artefact.

Where the expected values come from:

- CFA planes: ``sensor/cfa.py``'s docstring (a plane is every h-th row and w-th column from its
  place in the tile; Bayer's G sites are Gr on the red row and Gb on the blue row, RCCB gives
  R, Cr, Cb, B, RCCC gives R, C1, C2, C3) and ``measure.measure``'s ("on a raw mosaic channel
  each ROI is measured per CFA plane, ``led/R``, ``led/Gr``, ..."). The plane means are
  recomputed here from the mosaic read with the OpenEXR bindings directly, sub-sampled by hand
  with the absolute row and column parity of the plane (so an ROI at an odd offset starts on
  the other kind); FMI by hand, (max - min) / (max + min);
- raw saturation: ``measure.measure``'s docstring ("each ROI is flagged when a raw exposure
  saturates in it") and ``render._static_attributes`` (the DN of a saturated pixel per
  exposure): min(round(full_well / gain) + black, 2^bits - 1), by hand; with companding the ADC
  outputs the companded code of that DN (``sensor/pixel.py``: "With companding expose returns
  adc.compand(saturation_dn(params))"), here by hand on the knee points;
- the HDR flicker artefact (``flickervideo/scenes/headlamp_hdr.yaml`` and ``sensor/hdr.py``)
  from the scene's timing alone, on a 64-column crop of the shipped scenes that keeps every
  timing parameter and the lamp's rows (94..105 are the lamp ROI's rows, line time 15 us). The
  197 Hz, 20 % PWM drive is on for frac(197 t) < 0.2 (phase 0), 1.015 ms every 5.076 ms; its RC
  edge (hlc 0.002) has tau = hlc / (ln 2 f) = 14.6 us. Row r of frame k starts at k / 30 + r
  15 us; the exposures last 11, 0.6875 and 0.043 ms, back to back (sequential, no gap).

  * an 11 ms window always holds at least two whole pulse lengths of drive-on time
    (11 ms > 2 periods), which at 20 000 cd/m^2 is far beyond the 10 000 e- full well on every
    CFA site (checked here against the render's own weights): the long exposure saturates in
    every frame and, alone, would not flicker (FMI 0 on the lamp's raw.e0);
  * so the merge (alpha 0 above 95 % of saturation) takes the lamp from the two short exposures
    only. Upper bound: where neither of them overlaps a pulse (extended by 10 tau for the RC
    tail: e^-10 of the level is left), the lamp is dark: *at most* the frames where some ROI row's
    middle or short window meets a pulse can be lit. Lower bound: where every ROI row's short
    window lies inside a pulse at least 5 tau after its start (lamp above 99 %), the middle
    exposure overlaps the same pulse by at least 5 tau, so either exposure the merge uses holds
    thousands of DN: those frames *are* lit. Counted here, the upper bound is below half the
    frames, so FDI < 0.5 follows from the timing; "lit" is P2020's FDI criterion, (X - X_ref,off)
    / X_ref,off >= 0.1 with X_ref,off the background ROI (the scene's measure defaults);
  * the split pixel (``lfm_split_pixel.yaml``): the small photodiode integrates the same 11 ms
    at 1/256 sensitivity, so it holds 2 or 3 pulses in every frame: never dark (FDI = 1), and
    never saturated (at most 3 pulse lengths of drive-on time, 1/256 of the long exposure's
    electrons, are below its full well);
- measuring the MP4 (H.264 8-bit codes of the tone-mapped merged image): the display mapping
  is monotonic, so the same bounds hold for its lit frames.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from importlib import resources

import numpy as np
import OpenEXR
import pytest
import yaml

from flickervideo.cli import main
from flickervideo.errors import ParameterError
from flickervideo.measure import measure, open_measurement
from flickervideo.render import plan_render, render
from flickervideo.scene import scene_from_dict

W, H = 64, 48


def _scene_dict(*, lights, cfa="RGGB", sensor=None, hdr=None, camera=None, rois=None):
    cam = {
        "width": W,
        "height": H,
        "fps": 30,
        "frames": 5,
        "exposure_ms": 2.0,
        "line_time_us": 100.0,
    }
    cam.update(camera or {})
    sens = {
        "cfa": cfa,
        "full_well_e": 10000,
        "read_noise_e": 2.0,
        "prnu": 0.01,
        "dsnu_e": 1.0,
        "adc": {"bits": 12, "gain_e_per_dn": 2.5, "black_level_dn": 64},
    }
    sens.update(sensor or {})
    d = {
        "camera": cam,
        "sensor": sens,
        "background": {"level": 1.0, "luminance_cd_m2": 300.0},
        "lights": list(lights),
        "output": {"formats": ["exr"]},
    }
    if hdr is not None:
        d["hdr"] = hdr
        cam.pop("exposure_ms")
    if rois is not None:
        d["rois"] = rois
    return d


def _lamp(name, rect, luminance, source=None):
    return {
        "name": name,
        "rect": list(rect),
        "luminance_cd_m2": luminance,
        "source": source or {"kind": "constant", "level": 1.0},
    }


def _channel(folder, name):
    """(F, R, C) frames of one channel, read with the OpenEXR bindings directly."""
    out = []
    for path in sorted((folder / "frames").glob("*.exr")):
        with OpenEXR.File(str(path), separate_channels=True) as f:
            out.append(np.array(f.channels()[name].pixels, dtype=np.float64))
    return np.stack(out)


def _measure(folder, channel, **kw):
    src, rois, opts = open_measurement(folder, channel=channel)
    return measure(src, rois, opts, **kw)


def _fmi(x):
    return (x.max() - x.min()) / (x.max() + x.min())


# -- per CFA plane -------------------------------------------------------------------------------
PLANES = {
    "RGGB": {"R": (0, 0), "Gr": (0, 1), "Gb": (1, 0), "B": (1, 1)},
    "RCCB": {"R": (0, 0), "Cr": (0, 1), "Cb": (1, 0), "B": (1, 1)},
    "RCCC": {"R": (0, 0), "C1": (0, 1), "C2": (1, 0), "C3": (1, 1)},
}
ROIS = [
    {"name": "even", "x": 8, "y": 4, "width": 20, "height": 16},
    {"name": "odd", "x": 33, "y": 7, "width": 13, "height": 11},  # starts on a B-row, G-col
    {"name": "thin", "x": 4, "y": 30, "width": 1, "height": 9},  # one even column: 2 planes
]


@pytest.mark.parametrize("cfa", list(PLANES))
def test_raw_mosaic_is_measured_per_cfa_plane(tmp_path, cfa):
    pwm = {
        "kind": "pwm",
        "frequency_hz": 97.0,
        "duty_cycle": 0.4,
        "edge": "step",
        "offset": 0.1,
        "contrast": 1.0,
    }
    d = _scene_dict(
        cfa=cfa,
        rois=ROIS,
        lights=[
            _lamp("a", (6, 2, 44, 40), 400.0, pwm),
            _lamp("b", (0, 28, 12, 20), 200.0, {"kind": "constant", "level": 1.0}),
        ],
    )
    render(scene_from_dict(d, name="p"), tmp_path / "out")
    res = _measure(tmp_path / "out", "raw.e0")
    assert res.source["per_plane"] is True and res.source["channel"] == "raw.e0"
    planes = PLANES[cfa]
    want_names = [f"{r['name']}/{p}" for r in ROIS[:2] for p in planes]
    want_names += [f"thin/{p}" for p, (_, col) in planes.items() if col == 0]
    assert [e["name"] for e in res.rois] == want_names
    raw = _channel(tmp_path / "out", "raw.e0")
    rows, cols = np.arange(H), np.arange(W)
    for j, entry in enumerate(res.rois):
        roi = next(r for r in ROIS if r["name"] == entry["roi"])
        pr, pc = planes[entry["plane"]]
        ys = rows[roi["y"] : roi["y"] + roi["height"]]
        xs = cols[roi["x"] : roi["x"] + roi["width"]]
        sub = raw[:, ys[ys % 2 == pr]][:, :, xs[xs % 2 == pc]]
        assert sub.shape[1] > 0 and sub.shape[2] > 0
        want = sub.mean(axis=(1, 2))
        np.testing.assert_allclose(res.series.mean[:, j], want, rtol=1e-12)
        assert entry["fmi"] == pytest.approx(_fmi(want), rel=1e-9)
        assert entry["raw_saturated"] == {"raw.e0": False}
    # the planes of one ROI really differ (the red-filtered sites see less of a white lamp)
    by_name = {e["name"]: e["mean"] for e in res.rois}
    other = "C1" if cfa == "RCCC" else "B"
    assert abs(by_name["even/R"] - by_name[f"even/{other}"]) > 10


def test_per_plane_only_on_a_mosaic(tmp_path):
    d = _scene_dict(cfa="RCCB", lights=[_lamp("a", (8, 8, 32, 24), 2000.0)])
    render(scene_from_dict(d, name="p"), tmp_path / "out")
    merged = _measure(tmp_path / "out", "hdr")  # the merged mosaic: per plane by default
    assert merged.source["per_plane"] is True
    assert {e["plane"] for e in merged.rois} == {"R", "Cr", "Cb", "B"}
    whole = _measure(tmp_path / "out", "hdr", per_plane=False)
    assert [e["name"] for e in whole.rois] == ["a", "background"]
    hdr = _channel(tmp_path / "out", "hdr")
    roi = next(r for r in whole.series.rois if r.name == "a")
    ys, xs = roi.slices
    np.testing.assert_allclose(
        whole.series.mean[:, 0], hdr[:, ys, xs].mean(axis=(1, 2)), rtol=1e-12
    )
    luma = _measure(tmp_path / "out", "Y")  # a demosaiced plane: whole ROIs
    assert luma.source["per_plane"] is False
    assert [e["plane"] for e in luma.rois] == [None, None]
    src, rois, opts = open_measurement(tmp_path / "out", channel="Y")
    with pytest.raises(ParameterError, match="per-plane measurement needs a raw mosaic channel"):
        measure(src, rois, opts, per_plane=True)


# -- raw saturation --------------------------------------------------------------------------------
def test_rois_are_flagged_where_a_raw_exposure_saturates(tmp_path):
    hdr = {"timing": "sequential", "exposures": [{"exposure_ms": 4.0}, {"exposure_ms": 0.25}]}
    pwm = {
        "kind": "pwm",
        "frequency_hz": 37.0,
        "duty_cycle": 0.3,
        "edge": "step",
        "offset": 0.0,
        "contrast": 1.0,
    }
    rois = [
        {"name": "bright", "x": 4, "y": 4, "width": 12, "height": 12},
        {"name": "blink", "x": 24, "y": 4, "width": 12, "height": 40},
        {"name": "dim", "x": 44, "y": 4, "width": 12, "height": 12},
    ]
    d = _scene_dict(
        hdr=hdr,
        rois=rois,
        camera={"frames": 8},
        lights=[
            _lamp("bright", (2, 2, 16, 16), 6000.0),  # saturates 4 ms, not 0.25 ms
            _lamp("blink", (22, 2, 16, 44), 6000.0, pwm),  # saturates 4 ms in some frames only
            _lamp("dim", (42, 2, 16, 16), 200.0),
        ],
    )
    scene = scene_from_dict(d, name="s")
    render(scene, tmp_path / "out")
    sat_dn = min(round(10000 / 2.5) + 64, 4095)  # 4064
    res = _measure(tmp_path / "out", "Y")
    assert res.source["raw_saturation_dn"] == {"raw.e0": sat_dn, "raw.e1": sat_dn}
    got = {e["name"]: e for e in res.rois}
    raws = [_channel(tmp_path / "out", f"raw.e{e}") for e in range(2)]
    for r in rois:
        region = (
            slice(None),
            slice(r["y"], r["y"] + r["height"]),
            slice(r["x"], r["x"] + r["width"]),
        )
        flags = [raw[region].max(axis=(1, 2)) >= sat_dn for raw in raws]
        entry = got[r["name"]]
        assert entry["raw_saturated"] == {f"raw.e{e}": bool(flags[e].any()) for e in range(2)}
        assert entry["raw_saturated_fraction"] == {
            f"raw.e{e}": pytest.approx(flags[e].mean()) for e in range(2)
        }
        assert entry["saturated"] is bool(flags[0].any() or flags[1].any())
    # what the flags say, by construction of the scene
    assert got["bright"]["raw_saturated_fraction"] == {"raw.e0": 1.0, "raw.e1": 0.0}
    assert 0 < got["blink"]["raw_saturated_fraction"]["raw.e0"] < 1
    assert got["dim"]["raw_saturated"] == {"raw.e0": False, "raw.e1": False}
    # the exact electrons of run.json agree on which exposure saturates
    run = json.loads((tmp_path / "out" / "run.json").read_text())
    truth = {e["name"]: e for e in run["ground_truth"]["rois"]}
    assert truth["bright"]["saturates"] == [True, False]
    assert truth["dim"]["saturates"] == [False, False]


def test_raw_saturation_is_flagged_with_companding(tmp_path):
    knees = [[0, 0], [2048, 2048], [4095, 3000]]
    d = _scene_dict(
        lights=[_lamp("a", (0, 0, W, H), 1e5)],
        rois=[{"name": "a", "x": 8, "y": 8, "width": 16, "height": 16}],
        sensor={
            "adc": {"bits": 12, "gain_e_per_dn": 2.5, "black_level_dn": 64, "companding": knees}
        },
    )
    render(scene_from_dict(d, name="c"), tmp_path / "out")
    raw = _channel(tmp_path / "out", "raw.e0")
    # a saturated pixel (4064 linear DN) is coded on the second segment, by hand
    code = round(2048 + (4064 - 2048) * (3000 - 2048) / (4095 - 2048))
    assert np.all(raw[:, 8:24, 8:24] == code)
    res = _measure(tmp_path / "out", "raw.e0", per_plane=False)
    assert res.rois[0]["raw_saturated"] == {"raw.e0": True}


# -- the HDR flicker artefact and its cure ---------------------------------------------------------
F_HZ, DUTY = 197.0, 0.2
TAU_S = 0.002 / (math.log(2) * F_HZ)  # the RC edge's time constant, hlc / (ln 2 f)
LAMP_ROWS = np.arange(94, 106)
SHORT = (11.0e-3, 11.6875e-3, 11.6875e-3 + 0.04296875e-3)  # middle start, short start, end


def _shipped(name):
    d = yaml.safe_load(resources.files("flickervideo.scenes").joinpath(name).read_text())
    # the timing the derivations of this section assume, as the shipped file gives it
    cam, lamp = d["camera"], d["lights"][0]
    assert (cam["fps"], cam["frames"], cam["line_time_us"], cam.get("start_ms", 0)) == (
        30,
        90,
        15,
        0,
    )
    src = lamp["source"]
    assert (src["frequency_hz"], src["duty_cycle"], src["hlc"]) == (F_HZ, DUTY, 0.002)
    assert src.get("phase_deg", 0) == 0 and src["offset"] == 0 and src["edge"] == "rc"
    exposures = [e["exposure_ms"] for e in d["hdr"]["exposures"]]
    if name == "headlamp_hdr.yaml":
        assert d["hdr"]["timing"] == "sequential" and d["hdr"]["gap_us"] == 0
        assert exposures == [11, 0.6875, 0.04296875]
    else:
        assert d["hdr"]["timing"] == "simultaneous" and exposures == [11, 11]
        assert d["hdr"]["exposures"][1]["sensitivity"] == 1 / 256
    assert lamp["circle"] == {"center": [160, 100], "radius": 16}
    d["camera"]["width"] = W  # a crop: the lamp keeps its rows, so its timing is unchanged
    lamp["circle"]["center"] = [32, 100]
    return d


@pytest.fixture(scope="module")
def headlamp(tmp_path_factory):
    d = _shipped("headlamp_hdr.yaml")
    out = tmp_path_factory.mktemp("headlamp") / "out"
    scene = scene_from_dict(d, name="headlamp_hdr")
    roi = next(r for r in scene.rois if r.name == "headlamp")
    assert (roi.y, roi.height) == (LAMP_ROWS[0], LAMP_ROWS.size)
    render(scene, out)
    return scene, out


@pytest.fixture(scope="module")
def split_pixel(tmp_path_factory):
    d = _shipped("lfm_split_pixel.yaml")
    d["output"]["formats"] = ["exr"]
    out = tmp_path_factory.mktemp("split") / "out"
    scene = scene_from_dict(d, name="lfm_split_pixel")
    render(scene, out)
    return scene, out


def _meets(a, b, lo_s, hi_s):
    """Does [a, b] overlap some [n / f + lo_s, n / f + hi_s]?"""
    n0 = np.floor(a * F_HZ) - 1
    return np.any(
        [(n / F_HZ + lo_s < b) & (n / F_HZ + hi_s > a) for n in (n0, n0 + 1, n0 + 2)], axis=0
    )


def _within(a, b, lo_s, hi_s):
    """Does [a, b] lie inside some [n / f + lo_s, n / f + hi_s]?"""
    n0 = np.floor(a * F_HZ) - 1
    return np.any(
        [(n / F_HZ + lo_s <= a) & (b <= n / F_HZ + hi_s) for n in (n0, n0 + 1, n0 + 2)], axis=0
    )


def _on_time(a, b):
    """Drive-on time of the step drive over [a, b], s."""

    def up_to(t):
        x = F_HZ * t
        return (np.floor(x) * DUTY + np.minimum(x - np.floor(x), DUTY)) / F_HZ

    return up_to(b) - up_to(a)


def _bounds(frames):
    """Frames that may be lit (upper) and frames that must be lit (lower), from the timing."""
    upper, lower = set(), set()
    for k in range(frames):
        t = k / 30 + LAMP_ROWS * 15e-6
        if _meets(t + SHORT[0], t + SHORT[2], 0.0, DUTY / F_HZ + 10 * TAU_S).any():
            upper.add(k)
        if _within(t + SHORT[1], t + SHORT[2], 5 * TAU_S, DUTY / F_HZ).all():
            lower.add(k)
    return upper, lower


def _lit(result):
    """Frames whose lamp ROI passes P2020's FDI test against the background ROI."""
    names = [e["name"] for e in result.rois]
    x = result.series.mean[:, names.index("headlamp")]
    off = result.rois[names.index("headlamp")]["x_ref_off"]
    assert off == pytest.approx(result.series.mean[:, names.index("background")].mean())
    return {int(k) for k in np.flatnonzero((x - off) / off >= 0.1)}


def test_the_long_exposure_saturates_in_every_frame_and_alone_would_not_flicker(headlamp):
    scene, out = headlamp
    # timing: every row's 11 ms window holds at least two pulse lengths of drive-on time
    k = np.arange(90)[:, None]
    t = k / 30 + LAMP_ROWS[None, :] * 15e-6
    on = _on_time(t, t + 11e-3)
    assert on.min() >= 2 * DUTY / F_HZ * (1 - 1e-9)
    # ... which is far beyond the full well on every site (weights: e-/s at level 1; the RC edge
    # delays the light by about tau = 15 us, nothing against the margin of 3)
    plan = plan_render(scene)
    weights = plan.imaging.weights[plan.names.index("headlamp")]
    assert weights.min() * 2 * DUTY / F_HZ > 3 * 10000
    res = _measure(out, "raw.e0")
    lamp = [e for e in res.rois if e["roi"] == "headlamp"]
    assert [e["plane"] for e in lamp] == ["R", "Cr", "Cb", "B"]
    for e in lamp:
        assert e["raw_saturated_fraction"]["raw.e0"] == 1.0
        assert e["min"] == e["max"] == 4064.0  # every pixel at saturation in every frame
        assert e["fmi"] == 0.0
        assert e["fdi"] == 1.0  # and it stands out from the road


def test_the_merged_headlamp_is_dark_in_most_frames(headlamp):
    _, out = headlamp
    upper, lower = _bounds(90)
    assert len(upper) < 45  # the timing alone says: fewer than half the frames can be lit
    assert lower  # and some must be
    res = _measure(out, "hdr", per_plane=False)
    lit = _lit(res)
    assert lower <= lit <= upper
    lamp = next(e for e in res.rois if e["name"] == "headlamp")
    assert lamp["fdi"] == pytest.approx(len(lit) / 90)
    assert lamp["fdi"] < 0.5
    assert 90 - len(lit) > 45  # most merged frames are dark
    # the merge took the lamp from the short exposures: the shortest never saturates
    assert lamp["raw_saturated_fraction"] == pytest.approx(
        {"raw.e0": 1.0, "raw.e1": lamp["raw_saturated_fraction"]["raw.e1"], "raw.e2": 0.0}
    )
    # the lamp ROI is dark where the timing says no short exposure sees the lamp
    dark = sorted(set(range(90)) - upper)
    x = res.series.mean[:, 0]
    assert np.all(x[dark] < lamp["x_ref_off"])


def test_negative_linear_means_are_noted_and_raw_stays_positive(headlamp):
    """Dark frames of the merged lamp are noise around 0 DN above black, times the exposure
    ratio: ROI means go below 0 and FMI = (max - min) / (max + min) exceeds 1 (its definition);
    the measurement says so. raw.e0 holds the black level (64 DN) and stays positive."""
    _, out = headlamp
    res = _measure(out, "hdr", per_plane=False)
    lamp = next(e for e in res.rois if e["name"] == "headlamp")
    assert lamp["min"] < 0  # (the scene's seed is fixed: this is deterministic)
    assert lamp["fmi"] == pytest.approx(_fmi(res.series.mean[:, 0]))
    assert lamp["fmi"] > 1
    assert any(n.startswith("ROI means below 0 in headlamp") for n in res.notes)
    raw = _measure(out, "raw.e0", per_plane=False)
    assert min(e["min"] for e in raw.rois) > 0
    assert not any("below 0" in n for n in raw.notes)


def test_the_display_video_shows_the_same_artefact(headlamp):
    _, out = headlamp
    src, rois, opts = open_measurement(out / "video.mp4", rois_path=out / "rois.json")
    assert src.kind == "video" and src.n_frames == 90
    res = measure(src, rois, opts)
    # the MP4 is tagged sRGB: decoded to linear light (code 255 = 1), and its tone map noted
    assert res.source["linearized"] == "srgb" and res.source["saturation_level"] == 1.0
    assert any("tone-mapped" in n for n in res.notes)
    upper, lower = _bounds(90)
    lit = _lit(res)
    assert lower <= lit <= upper
    lamp = next(e for e in res.rois if e["name"] == "headlamp")
    assert lamp["fdi"] < 0.5
    assert "raw_saturated" not in lamp  # a video carries no raw exposures


def test_the_split_pixel_sees_the_lamp_in_every_frame(split_pixel, tmp_path):
    scene, out = split_pixel
    # timing: both photodiodes integrate 11 ms, at least two and at most three pulse lengths
    k = np.arange(90)[:, None]
    t = k / 30 + LAMP_ROWS[None, :] * 15e-6
    on = _on_time(t, t + 11e-3)
    assert on.min() >= 2 * DUTY / F_HZ * (1 - 1e-9)
    assert on.max() <= 3 * DUTY / F_HZ * (1 + 1e-9)
    plan = plan_render(scene)
    w = plan.imaging.weights[plan.names.index("headlamp")]  # e-/s at level 1, per CFA kind
    assert w.max() * 3 * DUTY / F_HZ / 256 < 10000  # the small photodiode never saturates
    # measured through the command line, per plane of the merged mosaic
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(
            ["measure", str(out), "--channel", "hdr", "-o", str(tmp_path / "m"), "--json", "-q"]
        )
    assert rc == 0
    got = {e["name"]: e for e in json.loads(buf.getvalue())["rois"]}
    for plane in ("R", "Cr", "Cb", "B"):
        e = got[f"headlamp/{plane}"]
        assert e["fdi"] == 1.0  # no frame dark
        assert e["min"] > 10 * e["x_ref_off"]
        assert e["raw_saturated_fraction"] == {"raw.e0": 1.0, "raw.e1": 0.0}
    metrics = json.loads((tmp_path / "m" / "metrics.json").read_text())
    assert metrics["channel"] == "hdr" and metrics["per_plane"] is True
