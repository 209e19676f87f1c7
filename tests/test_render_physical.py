"""Physical-mode rendering (a scene with a ``sensor:`` section): raw DN, CFA, HDR, files.

Where the expected values come from:

- electrons: the camera equation of ``flickervideo/spectral/weights.py``'s docstring,
  E(lambda) = pi L(lambda) T / (4 N^2), photons = E lambda / (h c), electrons per second
  w = p^2 * integral(E lambda / (h c) QE F_k dlambda), recomputed here with numpy's trapezoid on
  380..780 nm from the curves *as documented* in ``flickervideo/spectral/filters.py`` (silicon
  QE 0.65 exp(-(lambda - 575)^2 / (2 140^2)); the IR cut, a logistic 50 % at 650 nm with slope
  8 nm; R a logistic long pass from 590 nm, G and B Gaussians at 535 and 460 nm with sigma 40 nm,
  all with peak 0.9; C the IR cut alone) and a spectrum defined here: a flat CSV spectrum scaled
  to an integrated radiance (``radiance_w_sr_m2``: L(lambda) = radiance / 400 nm), or the
  Ohno (2005) single-LED shape (g + 2 g^5) / 3, g = exp(-((lambda - peak) / D)^2),
  D = FWHM / (2 sqrt(-ln g*)) = FWHM / 0.92182 with g* the root of g + 2 g^5 = 3/2
  (``spectral/spd.py``'s docstring), whose absolute scale cancels in the ratios it is used for;
  h and c are the exact SI 2019 values;
- the light's integral over row r's window of frame k, [start + k / fps + r line_time +
  offset_e, ... + exposure_e] (``docs/design.md``, "Rolling-shutter windows"), in closed form for a
  step PWM written here: the drive is on for frac(f t - phase / 360) < D, so the on-time up to
  x = f t - phase / 360 is (floor(x) D + min(frac(x), D)) / f;
- the pixel chain with ``noise: false`` (``sensor/pixel.py`` docstring, "noise = False turns
  every random term off"): DN = clip(rint(min(e + dark, full_well) / gain) + black, 0,
  2^bits - 1), dark = rate x exposure x 2^((T - 25) / doubling); the package computes in
  float32 (relative rounding ~2e-7), so pixels whose DN before rounding lies within 1e-3 of a
  half-integer are allowed to differ by one code (the test checks that they are rare);
- the HDR merge: ``sensor/hdr.py``'s docstring, m_0 = x_0, m_e = a m_{e-1} + (1 - a) r_e x_e
  with a = clip((end sat - x_{e-1}) / ((end - start) sat), 0, 1), written out here and compared
  with ``flickervideo.isp.alpha_merge`` of the raw layers (as ``PhysicalImaging.planes`` of
  ``render.imaging`` does);
- EXR channel names and header attributes: ``PhysicalImaging.planes``' and ``exr_attributes``'
  documentation (``raw.e0``, ``raw.e1``, ..., ``hdr``, one plane
  per CFA kind with yellow as ``Ye``, and ``Y``), read back with the OpenEXR 3.5 bindings
  (``OpenEXR.File(path, separate_channels=True)``) directly, not with ``flickervideo.io``;
- demosaicing: ``sensor/cfa.py``'s docstring (a kind's own sites keep the raw value; on a Bayer
  tile the interpolation is bilinear: R at a G site on an R row is the mean of its two R
  neighbours, at a B site the mean of its four diagonal R neighbours); ``Y`` is
  ``render._luminance``'s rule (C if present, else Rec. 709 weights of R, G, B, else the mean);
- randomness: ``docs/design.md``, "Reproducibility" (generators keyed by seed, frame and
  exposure, so any frame can be rendered alone) and the schema's ``sensor.seed`` ("default: the
  scene's seed");
- MP4: H.264 (libx264, crf 18, yuv420p, BT.709 limited range) decoded with PyAV. The stored
  luma Y' is compared with the BT.709 limited-range luma of ``PhysicalImaging.display``,
  16 + 219 (0.2126 R + 0.7152 G + 0.0722 B) / 255, within 3 codes two pixels inside the patches
  (rounding 1, libx264's quantisation of flat content at crf 18 about 2; measured 2.4); RGB,
  converted by swscale with the BT.709 matrix given explicitly, within 10 codes there (an error
  of one code in Cb or Cr moves B or R by about 2 codes, 1.8556 x 255 / 224, and 4:2:0
  subsampling shares the chroma of 2 x 2 pixels; measured 8 on the saturated amber patch) and
  within 3 codes on average over the whole frame, edges included (measured 2.6). The MKV is
  FFV1, lossless, so bit for bit.
"""

from __future__ import annotations

import csv
import json
import math

import av
import numpy as np
import OpenEXR
import pytest
from av.video.reformatter import ColorRange, Colorspace

from flickervideo.errors import ParameterError, SceneError
from flickervideo.isp import alpha_merge, to_display
from flickervideo.render import plan_render, render, row_integrals
from flickervideo.scene import scene_from_dict
from flickervideo.sensor import saturation_dn

W, H = 64, 48
H_J_S = 6.62607015e-34  # Planck constant, exact (SI 2019)
C_M_S = 299792458.0  # speed of light, exact
WL = np.arange(380.0, 781.0)  # nm, the grid of flickervideo.spectral
H264_LUMA_TOLERANCE = 3
H264_RGB_TOLERANCE = 10
H264_MEAN_TOLERANCE = 3.0
# FWHM / D of the Ohno shape: S = 1/2 where g + 2 g^5 = 3/2, FWHM = 2 D sqrt(-ln g)
_G_HALF = next(r.real for r in np.roots([2, 0, 0, 0, 1, -1.5]) if abs(r.imag) < 1e-12)
OHNO_FWHM_PER_D = 2 * math.sqrt(-math.log(_G_HALF))

PWM = {
    "kind": "pwm",
    "frequency_hz": 150.0,
    "duty_cycle": 0.3,
    "edge": "step",
    "offset": 0.05,
    "contrast": 1.0,
    "phase_deg": 30.0,
}


# -- independent models --------------------------------------------------------------------------
def _logistic(x):
    return 1.0 / (1.0 + np.exp(-x))


def _filter(kind):
    """The documented representative filter curves (spectral/filters.py docstring)."""
    ir_cut = _logistic(-(WL - 650.0) / 8.0)
    dye = {
        "R": lambda: _logistic((WL - 590.0) / 10.0),
        "G": lambda: np.exp(-0.5 * ((WL - 535.0) / 40.0) ** 2),
        "B": lambda: np.exp(-0.5 * ((WL - 460.0) / 40.0) ** 2),
        "Y": lambda: _logistic((WL - 500.0) / 10.0),
    }
    if kind == "C":
        return ir_cut
    return 0.9 * dye[kind]() * ir_cut


def _weight(spd, kind, *, pitch_um=3.0, f_number=2.0, transmittance=0.9):
    """Electrons per second per unit level at a pixel of ``kind``: the camera equation."""
    qe = 0.65 * np.exp(-((WL - 575.0) ** 2) / (2 * 140.0**2))
    irradiance = math.pi * spd * transmittance / (4 * f_number**2)  # W / (m^2 nm)
    photons = irradiance * (WL * 1e-9) / (H_J_S * C_M_S)  # photons / (s m^2 nm)
    return (pitch_um * 1e-6) ** 2 * np.trapezoid(photons * qe * _filter(kind), WL)


def _flat_spd(radiance):
    """The flat CSV spectrum of :func:`_flat_csv` scaled to ``radiance`` W/(sr m^2)."""
    return np.full(WL.size, radiance / 400.0)


def _led_spd(peak_nm, fwhm_nm):
    """Ohno (2005) single-LED shape, relative (the scale cancels in the ratios it is used for)."""
    g = np.exp(-(((WL - peak_nm) / (fwhm_nm / OHNO_FWHM_PER_D)) ** 2))
    return (g + 2 * g**5) / 3


def _flat_csv(folder):
    (folder / "flat.csv").write_text(
        "wavelength_nm,value\n" + "".join(f"{w},1.0\n" for w in range(380, 781, 100))
    )
    return {"csv": "flat.csv"}


def _on_time(spec, t):
    """Time the step-PWM drive has been on from x = 0 to x = f t - phase / 360, s."""
    x = spec["frequency_hz"] * t - spec.get("phase_deg", 0.0) / 360.0
    n = np.floor(x)
    return (n * spec["duty_cycle"] + np.minimum(x - n, spec["duty_cycle"])) / spec["frequency_hz"]


def _pwm_integral(spec, a, b):
    """Exact integral of a step PWM's level over [a, b], level x s."""
    return spec["offset"] * (b - a) + spec["contrast"] * (_on_time(spec, b) - _on_time(spec, a))


def _windows(scene_dict, k, rows, e=0, offset_ms=0.0):
    cam = scene_dict["camera"]
    exposures = (
        [x["exposure_ms"] for x in scene_dict["hdr"]["exposures"]]
        if "hdr" in scene_dict
        else [cam["exposure_ms"]]
    )
    t0 = (cam.get("start_ms", 0.0) + offset_ms) / 1000 + k / cam["fps"]
    t0 = t0 + rows * cam["line_time_us"] * 1e-6
    return t0, t0 + exposures[e] / 1000


# -- scenes ----------------------------------------------------------------------------------------
def _scene_dict(
    *,
    lights,
    cfa="RGGB",
    sensor=None,
    hdr=None,
    camera=None,
    background=None,
    rois=None,
    output=None,
    seed=0,
):
    cam = {
        "width": W,
        "height": H,
        "fps": 30,
        "frames": 4,
        "exposure_ms": 2.0,
        "line_time_us": 100.0,
    }
    cam.update(camera or {})
    sens = {
        "cfa": cfa,
        "pixel_pitch_um": 3.0,
        "full_well_e": 10000,
        "read_noise_e": 2.0,
        "dark_current_e_per_s": 10.0,
        "prnu": 0.01,
        "dsnu_e": 1.0,
        "row_noise_e": 0.5,
        "noise": True,
        "adc": {"bits": 12, "gain_e_per_dn": 2.5, "black_level_dn": 64},
    }
    for key, value in (sensor or {}).items():
        sens[key] = {**sens[key], **value} if key == "adc" else value
    d = {
        "seed": seed,
        "camera": cam,
        "optics": {"f_number": 2.0, "transmittance": 0.9},
        "sensor": sens,
        "background": background or {"level": 0.0},
        "lights": list(lights),
        "output": output or {"formats": ["exr"]},
    }
    if hdr is not None:
        d["hdr"] = hdr
        cam.pop("exposure_ms", None)
    if rois is not None:
        d["rois"] = rois
    return d


def _white(name="lamp", rect=(8, 4, 40, 36), source=None, **photometry):
    if "luminance_cd_m2" not in photometry and "radiance_w_sr_m2" not in photometry:
        photometry["luminance_cd_m2"] = 2000.0
    return {
        "name": name,
        "rect": list(rect),
        "source": source or {"kind": "constant", "level": 1.0},
        **photometry,
    }


def _build(d, base="."):
    return scene_from_dict(d, base=base, name="t")


def _read(path):
    """Channels and header of an EXR frame through the OpenEXR bindings directly."""
    with OpenEXR.File(str(path), separate_channels=True) as f:
        channels = {name: np.array(c.pixels) for name, c in f.channels().items()}
        header = dict(f.header())
    return channels, header


def _attr(header, key):
    v = header[key]
    return float(np.asarray(v).ravel()[0]) if isinstance(v, np.ndarray) else v


def _frames(folder):
    return sorted((folder / "frames").glob("*.exr"))


# -- exactness with noise off ----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("adc", "clip"),
    [
        ({"bits": 12, "gain_e_per_dn": 2.5, "black_level_dn": 64}, "full_well"),
        ({"bits": 10, "gain_e_per_dn": 2.5, "black_level_dn": 64}, "adc"),
    ],
)
def test_noise_off_raw_is_the_quantised_exact_electrons(tmp_path, adc, clip):
    radiance = 6.4  # W/(sr m^2): the G sites of fully lit rows exceed the 6000 e- full well
    spec = {**PWM, "duty_cycle": 0.5}
    d = _scene_dict(
        lights=[_white(source=spec, spectrum=_flat_csv(tmp_path), radiance_w_sr_m2=radiance)],
        sensor={
            "noise": False,
            "full_well_e": 6000,
            "dark_current_e_per_s": 500.0,
            "temperature_c": 31.5,
            "dark_doubling_c": 6.5,
            "adc": adc,
        },
        camera={"start_ms": 1.5},
    )
    render(_build(d, tmp_path), tmp_path / "out")
    weight = {k: _weight(_flat_spd(radiance), k) for k in "RGB"}
    kinds = np.array([["R", "G"], ["G", "B"]])
    site_w = np.vectorize(weight.get)(np.tile(kinds, (H // 2, W // 2)))
    dark = 500.0 * 2e-3 * 2.0  # rate x exposure x 2^((31.5 - 25) / 6.5)
    top = 2 ** adc["bits"] - 1
    rows = np.arange(H)
    margin_ok, clipped, n = 0, 0, 0
    for k, path in enumerate(_frames(tmp_path / "out")):
        raw = _read(path)[0]["raw.e0"]
        t0, t1 = _windows(d, k, rows)
        integral = _pwm_integral(spec, t0, t1)  # (R,) level x s
        inside = np.zeros((H, W))
        inside[4:40, 8:48] = 1.0  # the rect [8, 4, 40, 36] covers whole pixels
        electrons = site_w * integral[:, None] * inside + dark
        q = np.minimum(electrons, 6000.0) / adc["gain_e_per_dn"]
        want = np.clip(np.rint(q) + adc["black_level_dn"], 0, top)
        safe = np.abs(q - np.floor(q) - 0.5) > 1e-3
        np.testing.assert_array_equal(raw[safe], want[safe])
        assert np.abs(raw - want).max() <= 1
        margin_ok += int(safe.sum())
        n += raw.size
        limit = 6000.0 / adc["gain_e_per_dn"] + 64 if clip == "full_well" else top
        clipped += int(np.count_nonzero(raw == limit))
        # rolling shutter: the rows of the patch saw different windows, hence different signals
        assert np.unique(integral[4:40]).size > 8
        assert np.unique(raw[4:40, 9]).size > 10
    assert margin_ok > 0.98 * n
    # both branches ran: some pixels clipped (full well or ADC), most did not
    assert 0 < clipped < 0.5 * n


def test_plan_weights_are_the_camera_equation(tmp_path):
    d = _scene_dict(
        cfa="RCCB",
        lights=[
            _white("flat", (0, 0, 32, 48), spectrum=_flat_csv(tmp_path), radiance_w_sr_m2=3.0),
            _white("red", (32, 0, 32, 48), spectrum={"peak_nm": 625, "fwhm_nm": 20}),
        ],
    )
    plan = plan_render(_build(d, tmp_path))
    assert plan.names == ("background", "flat", "red")
    want_flat = [_weight(_flat_spd(3.0), k) for k in ("R", "C", "B")]
    np.testing.assert_allclose(plan.imaging.weights[1], want_flat, rtol=1e-9)
    np.testing.assert_array_equal(plan.imaging.weights[0], 0.0)  # a dark background (level 0)
    # the LED's absolute scale comes from its luminance; its channel ratios do not
    led = [_weight(_led_spd(625, 20), k) for k in ("R", "C", "B")]
    np.testing.assert_allclose(
        plan.imaging.weights[2] / plan.imaging.weights[2][0], np.divide(led, led[0]), rtol=1e-6
    )


# -- CFA geometry ----------------------------------------------------------------------------------
@pytest.mark.parametrize("cfa", ["RGGB", "RCCB"])
def test_a_red_light_lights_the_r_sites_far_more_than_the_b_sites(tmp_path, cfa):
    # a 24-bit ADC at 1 e-/DN with a huge full well, so that the faint B sites are not lost in
    # quantisation: R gets about 1e7 e-, B about 5e3 e-
    d = _scene_dict(
        cfa=cfa,
        lights=[
            _white(
                "red", (0, 0, W, H), spectrum={"peak_nm": 625, "fwhm_nm": 20}, luminance_cd_m2=5e5
            )
        ],
        sensor={
            "noise": False,
            "full_well_e": 2e7,
            "dark_current_e_per_s": 0.0,
            "adc": {"bits": 24, "gain_e_per_dn": 1.0, "black_level_dn": 0},
        },
        camera={"frames": 1},
    )
    render(_build(d), tmp_path / "out")
    raw = _read(_frames(tmp_path / "out")[0])[0]["raw.e0"].astype(np.float64)
    r_sites, b_sites = raw[0::2, 0::2], raw[1::2, 1::2]  # R top-left, B bottom-right
    assert np.ptp(r_sites) == 0 and np.ptp(b_sites) == 0  # a flat, steady light
    led = _led_spd(625, 20)
    ratio = _weight(led, "R") / _weight(led, "B")
    assert ratio > 1000  # the 625 nm LED lies far in the blue filter's tail
    assert r_sites[0, 0] / b_sites[0, 0] == pytest.approx(ratio, rel=1e-3)
    middle = "G" if cfa == "RGGB" else "C"
    for other in (raw[0::2, 1::2], raw[1::2, 0::2]):
        want = _weight(led, middle) / _weight(led, "R")
        assert other[0, 0] / r_sites[0, 0] == pytest.approx(want, rel=1e-3)


# -- EXR files -------------------------------------------------------------------------------------
HDR3 = {
    "timing": "sequential",
    "gap_us": 20.0,
    "exposures": [
        {"exposure_ms": 4.0},
        {"exposure_ms": 1.0, "sensitivity": 1.0},
        {"exposure_ms": 0.25, "sensitivity": 2.0, "full_well_e": 5000},
    ],
    "merge": {"method": "alpha", "start": 0.7, "end": 0.9},
}


@pytest.mark.parametrize(
    ("cfa", "hdr", "planes"),
    [
        ("RGGB", None, {"R", "G", "B"}),
        ("RCCC", None, {"R", "C"}),
        ("RCCB", None, {"R", "C", "B"}),
        ("RYYB", None, {"R", "Ye", "B"}),  # a custom tile; yellow is Ye, Y is the luminance
        ("mono", None, {"C"}),
        ("RGGB", HDR3, {"R", "G", "B"}),
    ],
    ids=["RGGB", "RCCC", "RCCB", "RYYB", "mono", "RGGB-hdr3"],
)
def test_exr_channels_and_header(tmp_path, cfa, hdr, planes):
    d = _scene_dict(cfa=cfa, hdr=hdr, lights=[_white()], camera={"frames": 2})
    render(_build(d), tmp_path / "out")
    files = _frames(tmp_path / "out")
    assert [f.name for f in files] == ["000000.exr", "000001.exr"]
    n_exp = 1 if hdr is None else 3
    raws = {f"raw.e{e}" for e in range(n_exp)}
    for k, path in enumerate(files):
        channels, header = _read(path)
        assert set(channels) == raws | {"hdr", "Y"} | planes
        for name, c in channels.items():
            assert c.dtype == np.float32 and c.shape == (H, W), name
        letters = {"mono": "C"}.get(cfa, cfa)
        assert header["flickervideo.cfa"] == letters
        assert header["flickervideo.cfa_tile"] == ("1x1" if cfa == "mono" else "2x2")
        assert header["flickervideo.exposures"] == n_exp
        assert header["flickervideo.adc_bits"] == 12
        assert _attr(header, "flickervideo.black_level_dn") == 64.0
        assert header["flickervideo.frame"] == k
        exposures = [4.0, 1.0, 0.25] if hdr else [2.0]
        offsets = [0.0, 4.02, 5.04] if hdr else [0.0]  # sequential: each 20 us after the last
        sens = [1.0, 1.0, 2.0] if hdr else [1.0]
        wells = [10000, 10000, 5000] if hdr else [10000]
        for e in range(n_exp):
            assert _attr(header, f"flickervideo.exposure_ms.e{e}") == exposures[e]
            assert _attr(header, f"flickervideo.offset_ms.e{e}") == pytest.approx(offsets[e])
            assert _attr(header, f"flickervideo.sensitivity.e{e}") == sens[e]
            # min(round(full_well / gain) + black, 2^bits - 1)
            want = min(round(wells[e] / 2.5) + 64, 4095)
            assert _attr(header, f"flickervideo.saturation_dn.e{e}") == want
        # raw codes are whole numbers inside the ADC's range
        for name in raws:
            raw = channels[name]
            assert np.all(raw == np.rint(raw)) and raw.min() >= 0 and raw.max() <= 4095


def _merge_by_hand(linear, ratios, sats, start, end):
    m = np.asarray(linear[0], np.float64)
    for e in range(1, len(linear)):
        x_prev = np.asarray(linear[e - 1], np.float64)
        lo, hi = start * sats[e - 1], end * sats[e - 1]
        a = np.clip((hi - x_prev) / (hi - lo), 0.0, 1.0)
        m = a * m + (1 - a) * ratios[e] * np.asarray(linear[e], np.float64)
    return m


def test_hdr_layer_is_the_alpha_merge_of_the_raw_layers(tmp_path):
    # a bright PWM patch: the rolling shutter spreads its rows over every level, from dark to
    # far beyond the long exposure's saturation, so the blend band is crossed
    spec = {**PWM, "offset": 0.0, "frequency_hz": 97.0, "duty_cycle": 0.5}
    d = _scene_dict(
        hdr=HDR3,
        background={"level": 1.0, "luminance_cd_m2": 300.0},
        lights=[_white(source=spec, luminance_cd_m2=30000.0)],
    )
    render(_build(d), tmp_path / "out")
    sats = [4000.0, 4000.0, 2000.0]  # linear: round(well / gain), DN above black
    ratios = [1.0, 4.0, 4.0 / (0.25 * 2.0)]  # (4 ms x 1) / (exposure x sensitivity)
    blended = shortest = 0
    for path in _frames(tmp_path / "out"):
        channels, _ = _read(path)
        linear = [channels[f"raw.e{e}"] - np.float32(64) for e in range(3)]
        want = alpha_merge(linear, ratios=ratios, saturations=sats, start=0.7, end=0.9)
        np.testing.assert_array_equal(channels["hdr"], want)
        by_hand = _merge_by_hand(linear, ratios, sats, 0.7, 0.9)
        np.testing.assert_allclose(channels["hdr"], by_hand, rtol=1e-6, atol=1e-3)
        x0, x1 = linear[0], linear[1]
        blended += int(np.count_nonzero((x0 > 0.7 * 4000) & (x0 < 0.9 * 4000)))
        blended += int(np.count_nonzero((x1 > 0.7 * 4000) & (x1 < 0.9 * 4000)))
        # where neither longer exposure nears saturation the merged value is the long one's
        low = (x0 < 0.7 * 4000) & (x1 < 0.7 * 4000)
        np.testing.assert_array_equal(channels["hdr"][low], x0[low])
        # where both longer exposures are saturated, the shortest (x 8) is used
        both = (x0 >= 0.9 * 4000) & (x1 >= 0.9 * 4000)
        np.testing.assert_allclose(channels["hdr"][both], 8.0 * linear[2][both], rtol=1e-6)
        shortest += int(both.sum())
    assert blended > 0 and shortest > 0


@pytest.mark.parametrize("cfa", ["RGGB", "RCCB", "RYYB"])
def test_demosaiced_planes_and_luminance(tmp_path, cfa):
    spec = {**PWM, "frequency_hz": 97.0}
    d = _scene_dict(
        cfa=cfa,
        background={"level": 1.0, "luminance_cd_m2": 300.0},
        lights=[_white(source=spec, spectrum={"peak_nm": 600, "fwhm_nm": 40})],
        camera={"frames": 2},
    )
    render(_build(d), tmp_path / "out")
    names = {"RGGB": "RGGB", "RCCB": "RCCB", "RYYB": ["R", "Ye", "Ye", "B"]}[cfa]
    tile = np.array(list(names)).reshape(2, 2)
    site = np.tile(tile, (H // 2, W // 2))
    for path in _frames(tmp_path / "out"):
        c, _ = _read(path)
        hdr = c["hdr"]
        for plane in set(names):
            # at its own sites a plane is the merged mosaic itself
            np.testing.assert_array_equal(c[plane][site == plane], hdr[site == plane])
        # bilinear interpolation of the top-left kind (R) on the interior, by hand
        r, col = 10, 21  # row 10 holds R sites; col 21 is the second kind of that row
        assert c["R"][r, col] == pytest.approx((hdr[r, col - 1] + hdr[r, col + 1]) / 2, rel=1e-6)
        r, col = 11, 21  # the bottom-right site: the mean of four diagonal R neighbours
        diag = (hdr[10, 20] + hdr[10, 22] + hdr[12, 20] + hdr[12, 22]) / 4
        assert c["R"][r, col] == pytest.approx(diag, rel=1e-6)
        if cfa == "RGGB":
            want = 0.2126 * c["R"] + 0.7152 * c["G"] + 0.0722 * c["B"]
            np.testing.assert_allclose(c["Y"], want, rtol=1e-6, atol=1e-4)
        elif cfa == "RCCB":
            np.testing.assert_array_equal(c["Y"], c["C"])
        else:  # no clear and no G plane: the mean of the planes
            want = (c["R"] + c["Ye"] + c["B"]) / 3
            np.testing.assert_allclose(c["Y"], want, rtol=1e-6, atol=1e-4)


# -- reproducibility -----------------------------------------------------------------------------
def _repro_dict(**kw):
    hdr = {"timing": "sequential", "exposures": [{"exposure_ms": 3.0}, {"exposure_ms": 0.5}]}
    return _scene_dict(
        hdr=hdr,
        background={"level": 1.0, "luminance_cd_m2": 500.0},
        lights=[_white(source={**PWM, "frequency_hz": 89.0})],
        camera={"frames": 10},
        **kw,
    )


def _all_pixels(folder):
    return [_read(p)[0] for p in _frames(folder)]


def test_same_scene_and_seed_give_identical_frames(tmp_path):
    d = _repro_dict(seed=7)
    render(_build(d), tmp_path / "a")
    render(_build(d), tmp_path / "b")
    a, b = _all_pixels(tmp_path / "a"), _all_pixels(tmp_path / "b")
    assert len(a) == len(b) == 10
    for fa, fb in zip(a, b, strict=True):
        assert set(fa) == set(fb)
        for name in fa:
            np.testing.assert_array_equal(fa[name].view(np.uint32), fb[name].view(np.uint32))
    # the noise is on and drawn per frame: the steady background below the lamp (rows 40..47)
    # gets different codes in consecutive frames
    for k in range(9):
        assert np.mean(a[k]["raw.e0"][40:] != a[k + 1]["raw.e0"][40:]) > 0.5


def test_a_frame_rendered_alone_equals_the_same_frame_of_the_sequence(tmp_path):
    scene = _build(_repro_dict(seed=3))
    render(scene, tmp_path / "out")
    files = _all_pixels(tmp_path / "out")
    plan = plan_render(scene)
    for k in (0, 9):  # 9 is in the second block of row integrals (8 frames a block)
        h = [row_integrals(plan, [k], exposure=e)[:, 0, :] for e in range(2)]
        alone = plan.imaging.planes(plan, k, h)
        assert set(alone) == set(files[k])
        for name, data in alone.items():
            np.testing.assert_array_equal(data, files[k][name], err_msg=f"frame {k} {name}")


def test_the_sensor_seed_sets_the_noise(tmp_path):
    base = _repro_dict(seed=1)
    render(_build(base), tmp_path / "seed1")
    other = _repro_dict(seed=2)
    render(_build(other), tmp_path / "seed2")
    pinned = _repro_dict(seed=2)
    pinned["sensor"]["seed"] = 1  # the sensor's own seed wins over the scene's
    render(_build(pinned), tmp_path / "pinned")
    s1, s2, sp = (_all_pixels(tmp_path / n) for n in ("seed1", "seed2", "pinned"))
    for k in range(10):
        differ = np.mean(s1[k]["raw.e0"] != s2[k]["raw.e0"])
        assert differ > 0.5  # read noise of 2 e- moves most codes at 2.5 e-/DN
        for name in s1[k]:
            np.testing.assert_array_equal(s1[k][name], sp[k][name])
    rj = json.loads((tmp_path / "pinned" / "run.json").read_text())
    assert rj["seed"] == 2 and rj["sensor"]["seed"] == 1


# -- run.json and groundtruth.csv -----------------------------------------------------------------
def test_run_json_records_the_sensor_and_the_exact_electrons(tmp_path):
    spec = {**PWM, "frequency_hz": 123.0, "duty_cycle": 0.4}
    radiance = 1.5
    hdr = {
        "timing": "sequential",
        "gap_us": 20.0,
        "exposures": [
            {"exposure_ms": 2.0},
            {"exposure_ms": 0.5, "sensitivity": 0.5, "full_well_e": 8000},
        ],
    }
    rois = [
        {"name": "lamp", "x": 12, "y": 6, "width": 20, "height": 30},
        {"name": "dark", "x": 52, "y": 40, "width": 8, "height": 6},
    ]
    d = _scene_dict(
        hdr=hdr,
        rois=rois,
        lights=[_white(source=spec, spectrum=_flat_csv(tmp_path), radiance_w_sr_m2=radiance)],
        sensor={"noise": False, "dark_current_e_per_s": 200.0},
        camera={"frames": 6, "start_ms": 0.7},
    )
    d["measure"] = {"start_frame": 1}
    render(_build(d, tmp_path), tmp_path / "out")
    out = tmp_path / "out"
    rj = json.loads((out / "run.json").read_text())
    w = {k: _weight(_flat_spd(radiance), k) for k in "RGB"}
    # sensor and HDR parameters
    s = rj["sensor"]
    assert s["cfa"] == "RGGB" and s["kinds"] == ["R", "G", "B"] and s["seed"] == 0
    assert s["saturation_dn"] == [4064.0, 3264.0]  # round(well / 2.5) + 64
    cw = s["channel_weights_e_per_s_per_level"]
    assert set(cw) == {"background", "lamp"}
    for k in "RGB":
        assert cw["lamp"][k] == pytest.approx(w[k], rel=1e-9)
        assert cw["background"][k] == 0.0
    assert rj["timing"]["exposures_ms"] == [2.0, 0.5]
    assert rj["timing"]["offsets_ms"] == pytest.approx([0.0, 2.02])
    assert rj["scene"]["hdr"]["exposures"][1]["sensitivity"] == 0.5
    assert rj["scene"]["hdr"]["timing"] == "sequential" and rj["scene"]["hdr"]["gap_us"] == 20.0
    assert rj["scene"]["hdr"]["merge"] == {"method": "alpha", "start": 0.8, "end": 0.95}
    assert "raw.e0, raw.e1 " in rj["outputs"]["frames"]
    assert "R, G, B (demosaiced planes), Y" in rj["outputs"]["frames"]
    assert rj["scene"]["sensor"]["noise"] is False
    # the exact series, by hand: each row of the ROI holds two kinds (R, G or G, B), so its
    # mean weight is that pair's mean; the ROI mean is the mean over its rows
    rows = np.arange(6, 36)
    row_w = np.where(rows % 2 == 0, (w["R"] + w["G"]) / 2, (w["G"] + w["B"]) / 2)
    sens, offs = [1.0, 0.5], [0.0, 2.02]
    with open(out / "groundtruth.csv", newline="") as fh:
        table = list(csv.reader(fh))
    assert table[0] == ["frame", "lamp.e0", "lamp.e1", "dark.e0", "dark.e1"]
    series = np.array([[float(v) for v in row[1:]] for row in table[1:]])
    assert series.shape == (6, 4)
    for k in range(6):
        for e in range(2):
            t0, t1 = _windows(d, k, rows, e, offset_ms=offs[e])
            want = sens[e] * np.mean(row_w * _pwm_integral(spec, t0, t1))
            assert series[k, e] == pytest.approx(want, rel=1e-6)
            assert series[k, 2 + e] == 0.0
    gt = {r["name"]: r for r in rj["ground_truth"]["rois"]}
    lamp = gt["lamp"]
    mean_level = spec["offset"] + spec["contrast"] * spec["duty_cycle"]
    w_roi = (w["R"] + 2 * w["G"] + w["B"]) / 4  # an even ROI on RGGB
    for e, (exposure, sensitivity) in enumerate(((2e-3, 1.0), (0.5e-3, 0.5))):
        want = w_roi * mean_level * exposure * sensitivity  # the light's long-run average
        assert lamp["light_long_run_mean_electrons"][e] == pytest.approx(want, rel=1e-6)
        # the series' own mean over the measured frames (from frame 1)
        assert lamp["mean_electrons"][e] == pytest.approx(series[1:, e].mean(), rel=1e-12)
        assert lamp["min_electrons"][e] == pytest.approx(series[1:, e].min(), rel=1e-12)
        assert lamp["max_electrons"][e] == pytest.approx(series[1:, e].max(), rel=1e-12)
    assert lamp["full_well_e"] == [10000, 8000]
    assert lamp["saturates"] == [False, False]
    assert gt["dark"]["max_electrons"] == [0.0, 0.0]
    # the noise-off frames: ROI mean of (raw - black) x gain - dark = the exact electrons, to
    # the rounding of each pixel to a whole DN (at most half a DN, 1.25 e-)
    for k, path in enumerate(_frames(out)):
        c, _ = _read(path)
        for e, dark in enumerate((200.0 * 2e-3, 200.0 * 0.5e-3)):
            roi = c[f"raw.e{e}"][6:36, 12:32].astype(np.float64)
            got = np.mean((roi - 64) * 2.5) - dark
            assert got == pytest.approx(series[k, e], abs=1.25)


def test_mean_electrons_scale_with_the_first_exposures_sensitivity(tmp_path):
    hdr = {
        "timing": "simultaneous",
        "exposures": [
            {"exposure_ms": 4.0, "sensitivity": 2.0},
            {"exposure_ms": 4.0, "sensitivity": 0.25},
        ],
    }
    d = _scene_dict(
        hdr=hdr,
        lights=[_white("lamp", (0, 0, W, H))],
        rois=[{"name": "all", "x": 0, "y": 0, "width": W, "height": H}],
        sensor={"noise": False},
        camera={"frames": 2},
    )
    render(_build(d), tmp_path / "out")
    rj = json.loads((tmp_path / "out" / "run.json").read_text())
    entry = rj["ground_truth"]["rois"][0]
    # a steady light: the time average is every frame's value
    assert entry["min_electrons"] == pytest.approx(entry["max_electrons"], rel=1e-9)
    assert entry["mean_electrons"] == pytest.approx(entry["min_electrons"], rel=1e-12)
    long_run = entry["light_long_run_mean_electrons"]
    assert long_run == pytest.approx(entry["min_electrons"], rel=1e-6)


# -- videos ---------------------------------------------------------------------------------------
def _decode(path):
    """(luma, RGB) frames of an H.264 file: the stored Y' plane, and RGB by swscale with the
    BT.709 limited-range matrix given explicitly."""
    lumas, rgbs = [], []
    with av.open(str(path)) as c:
        for vf in c.decode(video=0):
            plane = vf.planes[0]
            y = np.frombuffer(plane, np.uint8).reshape(plane.height, plane.line_size)
            lumas.append(y[: vf.height, : vf.width].astype(np.float64))
            rgb = vf.reformat(
                format="rgb24", src_colorspace=Colorspace.ITU709, src_color_range=ColorRange.MPEG
            )
            rgbs.append(rgb.to_ndarray())
    return lumas, rgbs


def test_mp4_shows_the_display_image_of_the_merged_frame(tmp_path):
    lights = [
        _white(
            "amber",
            (8, 8, 24, 24),
            spectrum={"peak_nm": 590, "fwhm_nm": 15},
            luminance_cd_m2=3000.0,
        ),
        _white(
            "white",
            (36, 8, 20, 32),
            luminance_cd_m2=2500.0,
            source={
                "kind": "ac",
                "mains_hz": 50.0,
                "rectification": "full",
                "offset": 0.2,
                "contrast": 1.0,
            },
        ),
    ]
    d = _scene_dict(
        lights=lights,
        sensor={"noise": False},
        background={"level": 1.0, "luminance_cd_m2": 800.0},
        output={"formats": ["mp4"]},
        camera={"frames": 3},
    )
    scene = _build(d)
    res = render(scene, tmp_path / "out")
    assert "video.mp4" in res.files
    lumas, rgbs = _decode(tmp_path / "out" / "video.mp4")
    assert len(rgbs) == 3
    plan = plan_render(scene)
    interior = np.zeros((H, W), bool)  # two pixels away from every patch edge
    interior[10:30, 10:30] = interior[10:38, 38:54] = True
    interior[:6, :] = interior[42:, :] = True  # background
    for k, (luma, got) in enumerate(zip(lumas, rgbs, strict=True)):
        h = [row_integrals(plan, [k])[:, 0, :]]
        want = plan.imaging.display(plan.imaging.planes(plan, k, h))
        assert want.shape == (H, W, 3) and want.dtype == np.uint8
        # BT.709 limited-range luma of the display image, by hand
        w = want.astype(np.float64)
        y709 = 16 + 219 * (0.2126 * w[..., 0] + 0.7152 * w[..., 1] + 0.0722 * w[..., 2]) / 255
        assert np.abs(luma - y709)[interior].max() <= H264_LUMA_TOLERANCE, k
        diff = np.abs(got.astype(int) - want.astype(int))
        assert diff[interior].max() <= H264_RGB_TOLERANCE, k
        assert diff.mean() <= H264_MEAN_TOLERANCE, k
        # the picture is not trivial: the amber patch is orange, the background grey
        amber, grey = want[20, 20].astype(int), want[2, 2].astype(int)
        assert amber[0] > amber[2] + 100 and np.ptp(grey) <= 2
    # the white patch follows its 100 Hz flicker from row to row (rolling shutter)
    assert np.ptp(want[10:38, 45, 1]) > 20


def test_mkv_stores_raw_e0_as_16_bit_codes(tmp_path):
    d = _scene_dict(
        lights=[_white(luminance_cd_m2=20000.0)],
        output={"formats": ["exr", "mkv"]},
        camera={"frames": 3},
    )
    render(_build(d), tmp_path / "out")
    out = tmp_path / "out"
    raws = [c["raw.e0"] for c in _all_pixels(out)]
    with av.open(str(out / "video_lossless.mkv")) as c:
        stream = c.streams.video[0]
        assert stream.codec_context.name == "ffv1"
        frames = [vf.to_ndarray(format="gray16le") for vf in c.decode(stream)]
        assert c.streams.video[0].codec_context.pix_fmt == "gray16le"
    assert len(frames) == 3
    for got, raw in zip(frames, raws, strict=True):
        assert got.dtype == np.uint16
        np.testing.assert_array_equal(got, raw.astype(np.uint16))
    assert raws[0].max() == 4064  # the bright patch saturates: codes as the ADC gave them
    rj = json.loads((out / "run.json").read_text())
    assert rj["outputs"]["video_lossless.mkv"]["content"] == "raw.e0 codes (DN)"


def test_mkv_is_refused_for_an_adc_of_more_than_16_bits(tmp_path):
    d = _scene_dict(lights=[_white()], output={"formats": ["exr"]}, sensor={"adc": {"bits": 20}})
    # a render asked for mkv refuses before it writes anything
    with pytest.raises(ParameterError, match=r"format 'mkv' .*16-bit.* 20 bits"):
        render(_build(d), tmp_path / "out", formats=["mkv"])
    assert not (tmp_path / "out").exists()
    # a scene asking for mkv is refused where it says so, when it is built (as validate does)
    d["output"]["formats"] = ["mkv"]
    with pytest.raises(SceneError, match=r"output\.formats: format 'mkv' .*16-bit.* 20 bits"):
        _build(d)
    # 16 bits is accepted
    d["sensor"]["adc"]["bits"] = 16
    render(_build(d), tmp_path / "ok")
    assert (tmp_path / "ok" / "video_lossless.mkv").is_file()


def test_clipped_whites_are_shown_neutral_not_pink(tmp_path):
    """Where the pixel clips, white balance must not tint: the balanced channels clip together.

    A D65 patch bright enough to fill the well in every channel gives R = G = B = the saturation
    (DN above black) in the demosaiced planes; white balance multiplies them by unequal gains,
    so without a common ceiling the patch would show pink. The display clips the balanced
    signal at the lowest balanced ceiling, the ceiling x min(gains): all three codes equal the
    tone map of that value, by hand: Reinhard y = v / (1 + v), v = x / middle, then sRGB.
    """
    d = _scene_dict(
        lights=[_white("sun", (8, 8, 40, 32), luminance_cd_m2=5e6)],
        sensor={"noise": False},
        background={"level": 1.0, "luminance_cd_m2": 50.0},
        camera={"frames": 1},
    )
    scene = _build(d)
    plan = plan_render(scene)
    channels = plan.imaging.planes(plan, 0, [row_integrals(plan, [0])[:, 0, :]])
    p = scene.sensor.pixels[0]
    sat = saturation_dn(p) - p.adc.black_level_dn
    for c in ("R", "G", "B"):
        np.testing.assert_array_equal(channels[c][16:32, 16:40], sat)  # every channel clipped
    gains = [plan.imaging.white_balance[c] for c in ("R", "G", "B")]
    assert max(gains) / min(gains) > 1.2  # white balance is far from neutral here
    shown = plan.imaging.display(channels)
    patch = shown[16:32, 16:40].reshape(-1, 3)
    assert (patch == patch[0]).all() and patch[0][0] == patch[0][1] == patch[0][2]
    v = sat * min(gains) / sat  # the ceiling over the default middle (the saturation)
    want = to_display(v / (1 + v), white=1.0, transfer="srgb")
    assert patch[0][0] == want
    # below the ceiling the gains still apply: the background is balanced, so it is grey too,
    # and a coloured light stays coloured (test_mp4_shows_the_display_image_of_the_merged_frame)
    grey = shown[2, 2].astype(int)
    assert np.ptp(grey) <= 2 and grey[0] < patch[0][0]
