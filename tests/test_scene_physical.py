"""Physical-mode scene files: the ``sensor``, ``optics``, ``hdr`` sections and light photometry.

Where the expected values come from:

- keys, bounds and defaults: the declarations of ``flickervideo.scene.spec`` (``SENSOR``,
  ``ADC``, ``OPTICS``, ``HDR``, ``HDR_EXPOSURE``, ``MERGE``, the photometric light keys) and their
  documentation strings, written out here as literal numbers (pixel pitch 3 um, RGGB, silicon QE,
  10 000 e- full well, 2 e- read noise, 10 e-/s dark current at 25 C doubling every 6.5 C, PRNU
  0.5 %, DSNU 1 e-, no row noise, noise on, a 12-bit ADC at 2.5 e-/DN with a 64 DN black level;
  f/2, T = 0.9; HDR sensitivity 1, the sensor's full well, sequential, no gap, alpha merge from
  0.8 to 0.95 of saturation; spectrum D65), so a changed default is caught;
- exposure placement: ``docs/design.md``, "Rolling-shutter windows" (row r of frame k, exposure e
  starts at start + k / fps + r line_time + offset_e) and ``flickervideo.sensor.hdr``'s definition
  of the timings: sequential offset_e = offset_{e-1} + exposure_{e-1} + gap, simultaneous
  offset_e = 0, explicit offsets as given; an exposure must end within the frame period (1 / fps);
- spectra, computed here independently of the package: Planck's law for ``{cct_k: T}``, with
  the second radiation constant c2 = 1.4388e-2 m K of CIE 15:2004 (the value colour-science's
  ``sd_blackbody`` uses; CODATA's hc/k = 1.438777e-2 shifts the normalised curve by 7e-5); the
  CIE tables of ``colour.SDS_ILLUMINANTS`` at their own 5 nm nodes for named SPDs (the
  package's Sprague interpolation passes through the nodes); the peak and the full width at
  half maximum for ``{peak_nm, fwhm_nm}``; luminance L_v = 683 lm/W x the trapezoidal integral
  of L_e V over 380-780 nm with the CIE 1924 photopic V (CIE 018:2019); the piecewise-linear
  interpolation of a CSV, 0 outside its range;
- the silicon QE and the representative filter curves: the formulas of
  ``flickervideo.spectral.filters``'s docstring (QE 0.65 exp(-(l - 575)^2 / (2 140^2)); the IR
  cut, a logistic short pass at 50 % at 650 nm with an 8 nm slope; red, 0.9 x a logistic long pass
  at 590 nm with a 10 nm slope x the IR cut; near-infrared, 1);
- CSV rules: ``flickervideo.spectral._curves.read_csv_curve`` (strictly increasing wavelengths,
  values >= 0, <= 1 for a QE or a transmittance, at least 3 samples; errors name the file and the
  1-based line of the file);
- messages: ``STYLE.md`` items 3 and 7 (``file:line: key.path: message``, the valid names listed,
  "did you mean"), the CLI's documented exit status 2 with one line on stderr;
- line numbers: the line of the offending key in the text written by the test (:func:`_line`).

"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from importlib import resources
from pathlib import Path
from typing import Any

import colour
import jsonschema
import numpy as np
import pytest
import yaml
from _cli import run_cli
from _scene_text import line_of, load_raises, replace_once, write_scene
from colour.colorimetry import SDS_LEFS_PHOTOPIC

from flickervideo.errors import SceneError
from flickervideo.geometry import Circle, Rect
from flickervideo.scene import json_schema, load_scene, scene_from_dict
from flickervideo.sensor.cfa import CFA, CFA_PATTERNS

SCENES = Path(str(resources.files("flickervideo") / "scenes"))
PHYSICAL_SHIPPED = ["headlamp_hdr.yaml", "lfm_split_pixel.yaml", "traffic_light_rggb.yaml"]
GRID_NM = np.arange(380.0, 781.0, 1.0)  # the documented common grid, 380-780 nm in 1 nm steps
C2_M_K = 1.4388e-2  # second radiation constant, m K (CIE 15:2004)
K_M = 683.0  # lm/W

# A physical scene with every key given, none at its default value.
PHYS = """\
name: phys
seed: 7
camera:
  width: 64
  height: 48
  fps: 30
  frames: 4
  line_time_us: 20
optics:
  f_number: 2.8
  transmittance: 0.8
sensor:
  pixel_pitch_um: 4.2
  cfa: RCCB
  qe: silicon
  full_well_e: 20000
  read_noise_e: 3.5
  dark_current_e_per_s: 40
  temperature_c: 31.5
  dark_doubling_c: 7
  prnu: 0.01
  dsnu_e: 2
  row_noise_e: 0.25
  noise: false
  seed: 123
  adc:
    bits: 14
    gain_e_per_dn: 1.5
    black_level_dn: 128
hdr:
  timing: sequential
  gap_us: 250
  exposures:
    - {exposure_ms: 16}
    - {exposure_ms: 2, sensitivity: 0.5, full_well_e: 5000}
    - {exposure_ms: 0.125, sensitivity: 0.25}
  merge: {method: alpha, start: 0.7, end: 0.9}
background:
  level: 1.0
  luminance_cd_m2: 5
  spectrum: A
lights:
  - name: red
    rect: [10, 8, 20, 16]
    luminance_cd_m2: 4000
    spectrum: {peak_nm: 625, fwhm_nm: 20}
    source: {kind: pwm, frequency_hz: 90, duty_cycle: 0.3}
  - name: warm
    circle: {center: [48, 30], radius: 8}
    luminance_cd_m2: 100
    spectrum: {cct_k: 3000}
    source: {kind: constant, level: 1}
"""

# The smallest physical scene: an empty sensor section and one light in physical units.
MINIMAL = """\
camera:
  width: 64
  height: 48
  fps: 30
  frames: 4
  exposure_ms: 5
sensor: {}
lights:
  - name: a
    rect: [10, 8, 20, 16]
    luminance_cd_m2: 100
    source: {kind: constant, level: 1}
"""

# The same scene without a sensor: the paper's arbitrary unit.
NO_SENSOR = MINIMAL.replace("sensor: {}\n", "").replace("    luminance_cd_m2: 100\n", "")


def _replace(old: str, new: str, text: str = PHYS) -> str:
    return replace_once(old, new, text)


def _where(text: str, needle: str, path: str) -> str:
    """The regex prefix ``scene.yaml:LINE: path: `` of an error at the line of ``needle``."""
    return rf"scene\.yaml:{line_of(text, needle)}: {re.escape(path)}: "


@pytest.fixture(scope="module")
def phys(tmp_path_factory):
    return load_scene(write_scene(tmp_path_factory.mktemp("phys"), PHYS))


@pytest.fixture(scope="module")
def minimal(tmp_path_factory):
    return load_scene(write_scene(tmp_path_factory.mktemp("minimal"), MINIMAL))


def _v() -> np.ndarray:
    v = SDS_LEFS_PHOTOPIC["CIE 1924 Photopic Standard Observer"]
    return np.interp(GRID_NM, v.wavelengths, v.values, left=0.0, right=0.0)


def _luminance(spd: np.ndarray) -> float:
    return K_M * float(np.trapezoid(spd * _v(), GRID_NM))


def _planck(t_k: float) -> np.ndarray:
    lam = GRID_NM * 1e-9
    return lam**-5 / np.expm1(C2_M_K / (lam * t_k))


def _node_ratios(spd: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    """spd / spd(560 nm) and the CIE table's value / value(560 nm) at the table's nodes."""
    sd = colour.SDS_ILLUMINANTS[name]
    nodes = np.array([w for w in sd.wavelengths if 380 <= w <= 780])
    table = np.array([sd[w] for w in nodes])
    got = spd[(nodes - 380).astype(int)]
    return got / spd[180], table / sd[560]


# -- a physical scene resolves as documented -----------------------------------------------------


def test_physical_scene_has_a_sensor_and_an_hdr_section(phys):
    assert phys.physical
    assert phys.sensor is not None and phys.hdr is not None


def test_sensor_fields(phys):
    s = phys.sensor
    assert s.cfa == CFA("RCCB") and s.cfa.name == "RCCB" and s.cfa.pattern == "RCCB"
    assert s.cfa.kinds == ("R", "C", "B")
    assert [p.name for p in s.cfa.planes] == ["R", "Cr", "Cb", "B"]
    assert s.pixel_pitch_um == 4.2
    assert s.seed == 123  # sensor.seed wins over the scene's seed 7


def test_one_pixel_chain_per_hdr_exposure_with_its_own_full_well(phys):
    pixels = phys.sensor.pixels
    # exposure 1 gives full_well_e 5000; exposures 0 and 2 take the sensor's 20000
    assert [p.full_well_e for p in pixels] == [20000.0, 5000.0, 20000.0]
    for p in pixels:
        assert (p.read_noise_e, p.dark_current_e_per_s, p.temperature_c) == (3.5, 40.0, 31.5)
        assert (p.dark_doubling_c, p.prnu, p.dsnu_e, p.row_noise_e) == (7.0, 0.01, 2.0, 0.25)
        assert p.noise is False
        assert (p.adc.bits, p.adc.gain_e_per_dn, p.adc.black_level_dn) == (14, 1.5, 128.0)
        assert p.adc.companding is None and p.adc.max_dn == 2**14 - 1


def test_optics(phys):
    o = phys.optics
    assert (o.f_number, o.transmittance, o.blur_sigma_px) == (2.8, 0.8, 0.0)


def test_hdr_exposures_replace_camera_exposure(phys):
    cam = phys.camera
    assert cam.exposure_ms == 16.0  # the first HDR exposure
    assert cam.exposures_ms == (16.0, 2.0, 0.125)
    assert phys.resolved["camera"]["exposure_ms"] == 16.0


def test_sequential_offsets_follow_each_exposure_plus_the_gap(phys):
    # offset_0 = 0, offset_1 = 16 + 0.25, offset_2 = 16.25 + 2 + 0.25 (ms)
    assert phys.camera.offsets_ms == pytest.approx((0.0, 16.25, 18.5), abs=1e-12)
    h = phys.hdr
    assert (h.timing, h.gap_us) == ("sequential", 250.0)


def test_exposure_windows_follow_the_design_formula(phys):
    t0, t1 = phys.camera.timing().windows([2], [5])
    # start 0 + k / fps + r line_time + offset_e, k = 2, r = 5, line time 20 us
    base = 2 / 30 + 5 * 20e-6
    assert t0[0, 0] == pytest.approx([base, base + 16.25e-3, base + 18.5e-3], abs=1e-12)
    assert t1[0, 0] - t0[0, 0] == pytest.approx([16e-3, 2e-3, 0.125e-3], abs=1e-12)


def test_sensitivities_and_merge_band(phys):
    h = phys.hdr
    assert phys.sensitivities == (1.0, 0.5, 0.25)
    assert (h.merge.start, h.merge.end) == (0.7, 0.9)


def test_simultaneous_exposures_all_start_with_the_row(tmp_path):
    s = load_scene(write_scene(tmp_path, _replace("timing: sequential", "timing: simultaneous")))
    assert s.camera.offsets_ms == (0.0, 0.0, 0.0)  # the gap applies to sequential timing only
    assert s.camera.exposures_ms == (16.0, 2.0, 0.125) and s.hdr.timing == "simultaneous"


def test_explicit_offsets_are_taken_as_given(tmp_path):
    text = _replace("timing: sequential", "timing: explicit\n  offsets_ms: [0, 20, 30]")
    s = load_scene(write_scene(tmp_path, text))
    assert s.camera.offsets_ms == pytest.approx((0.0, 20.0, 30.0), abs=1e-12)


def test_camera_exposure_equal_to_the_first_hdr_exposure_is_accepted(tmp_path):
    s = load_scene(write_scene(tmp_path, _replace("  line_time_us: 20\n", "  exposure_ms: 16\n")))
    assert s.camera.exposure_ms == 16.0 and s.camera.exposures_ms == (16.0, 2.0, 0.125)


def test_an_exposure_ending_exactly_at_the_frame_period_is_allowed(tmp_path):
    text = _replace("fps: 30", "fps: 25")  # 40 ms period
    text = _replace("    - {exposure_ms: 16}\n", "    - {exposure_ms: 30}\n", text)
    text = _replace("exposure_ms: 2, sensitivity", "exposure_ms: 9.25, sensitivity", text)
    text = _replace("exposure_ms: 0.125, sensitivity", "exposure_ms: 0.25, sensitivity", text)
    # 30 + 0.25 gap + 9.25 + 0.25 gap + 0.25 = 40 ms, exactly the period
    s = load_scene(write_scene(tmp_path, text))
    assert s.camera.offsets_ms[-1] + s.camera.exposures_ms[-1] == pytest.approx(40.0)


def test_led_spectrum_peaks_and_has_its_fwhm_and_luminance(phys):
    spd = phys.light("red").spd
    assert spd.shape == GRID_NM.shape
    assert GRID_NM[np.argmax(spd)] == 625.0
    above = GRID_NM[spd >= 0.5 * spd.max()]  # the half-maximum band on the 1 nm grid
    assert 19.0 <= above[-1] - above[0] <= 21.0
    assert _luminance(spd) == pytest.approx(4000.0, rel=1e-9)


def test_blackbody_spectrum_is_plancks_law_at_the_luminance(phys):
    spd = phys.light("warm").spd
    planck = _planck(3000.0)
    np.testing.assert_allclose(spd / spd[200], planck / planck[200], rtol=1e-5)
    assert _luminance(spd) == pytest.approx(100.0, rel=1e-9)


def test_named_background_spectrum_follows_the_cie_table(phys):
    spd = phys.background.spd
    got, want = _node_ratios(spd, "A")
    np.testing.assert_allclose(got, want, rtol=1e-6)
    assert _luminance(spd) == pytest.approx(5.0, rel=1e-9)


def test_light_shapes_and_levels_in_physical_mode(phys):
    red, warm = phys.lights
    assert red.shape == Rect(x=10, y=8, width=20, height=16)
    assert warm.shape == Circle(center_x=48, center_y=30, radius=8)
    assert phys.background.level == 1.0


def test_radiance_instead_of_luminance(tmp_path):
    text = MINIMAL.replace("luminance_cd_m2: 100", "radiance_w_sr_m2: 2.5")
    spd = load_scene(write_scene(tmp_path, text)).light("a").spd
    assert float(np.trapezoid(spd, GRID_NM)) == pytest.approx(2.5, rel=1e-9)
    got, want = _node_ratios(spd, "D65")  # no spectrum: D65
    np.testing.assert_allclose(got, want, rtol=1e-6)


def test_csv_spectrum_is_interpolated_linearly_and_zero_outside(tmp_path):
    (tmp_path / "lamp.csv").write_text(
        "wavelength_nm,radiance\n# a triangle\n500,0\n550,1\n600,0\n650,0\n700,0\n",
        encoding="utf-8",
    )
    text = MINIMAL.replace("    luminance_cd_m2: 100\n", "    luminance_cd_m2: 50\n"
                           "    spectrum: {csv: lamp.csv}\n")  # fmt: skip
    spd = load_scene(write_scene(tmp_path, text)).light("a").spd
    want = np.interp(GRID_NM, [500, 550, 600], [0, 1, 0], left=0, right=0)
    np.testing.assert_allclose(spd / spd.max(), want, atol=1e-12)
    assert _luminance(spd) == pytest.approx(50.0, rel=1e-9)


def test_qe_and_filters_are_the_documented_curves(phys):
    s = phys.sensor
    np.testing.assert_allclose(s.qe, 0.65 * np.exp(-((GRID_NM - 575) ** 2) / (2 * 140**2)))
    assert set(s.filters) == {"R", "C", "B"}  # one curve per kind of the CFA
    ir_cut = 1 / (1 + np.exp((GRID_NM - 650) / 8))
    np.testing.assert_allclose(s.filters["C"], ir_cut, rtol=1e-9, atol=1e-15)
    red = 0.9 / (1 + np.exp(-(GRID_NM - 590) / 10)) * ir_cut
    np.testing.assert_allclose(s.filters["R"], red, rtol=1e-9, atol=1e-15)


def test_custom_cfa_and_measured_filter_and_qe_curves(tmp_path):
    (tmp_path / "r.csv").write_text("400,0\n500,0\n600,0.8\n700,0.8\n780,0\n", encoding="utf-8")
    (tmp_path / "qe.csv").write_text("380,0.5\n480,0.5\n580,0.5\n680,0.5\n780,0.5\n", "utf-8")
    text = _replace("cfa: RCCB", "cfa: RGBI\n  filters:\n    R: {csv: r.csv}")
    text = _replace("qe: silicon", "qe: {csv: qe.csv}", text)
    s = load_scene(write_scene(tmp_path, text)).sensor
    assert s.cfa.size == 2 and s.cfa.kinds == ("R", "G", "B", "I")
    np.testing.assert_allclose(s.qe, 0.5)
    want = np.interp(GRID_NM, [400, 500, 600, 700, 780], [0, 0, 0.8, 0.8, 0], left=0, right=0)
    np.testing.assert_allclose(s.filters["R"], want, atol=1e-12)
    np.testing.assert_allclose(s.filters["I"], 1.0)  # near-infrared: no filter at all


def test_a_16_letter_custom_cfa_is_a_4x4_tile(tmp_path):
    text = MINIMAL.replace("sensor: {}", "sensor: {cfa: RGBIGRIBBIRGIBGR}")
    cfa = load_scene(write_scene(tmp_path, text)).sensor.cfa
    assert cfa.size == 4 and cfa.tile.shape == (4, 4) and cfa.kinds == ("R", "G", "B", "I")


@pytest.mark.parametrize("name", list(CFA_PATTERNS))
def test_every_named_cfa_is_accepted(tmp_path, name):
    text = MINIMAL.replace("sensor: {}", f"sensor: {{cfa: {name}}}")
    cfa = load_scene(write_scene(tmp_path, text)).sensor.cfa
    assert cfa.name == name and cfa.pattern == CFA_PATTERNS[name]


# -- defaults ------------------------------------------------------------------------------------


def test_sensor_defaults(minimal):
    s = minimal.sensor
    assert s.cfa == CFA("RGGB") and s.pixel_pitch_um == 3.0
    assert s.seed == 0  # the scene's seed, 0 by default
    (p,) = s.pixels  # no hdr: one exposure, one pixel chain
    assert p.full_well_e == 10000.0
    assert (p.read_noise_e, p.dark_current_e_per_s, p.temperature_c) == (2.0, 10.0, 25.0)
    assert (p.dark_doubling_c, p.prnu, p.dsnu_e, p.row_noise_e) == (6.5, 0.005, 1.0, 0.0)
    assert p.noise is True
    assert (p.adc.bits, p.adc.gain_e_per_dn, p.adc.black_level_dn) == (12, 2.5, 64.0)
    assert p.adc.companding is None
    np.testing.assert_allclose(s.qe, 0.65 * np.exp(-((GRID_NM - 575) ** 2) / (2 * 140**2)))
    assert set(s.filters) == {"R", "G", "B"}


def test_sensor_seed_defaults_to_the_scene_seed(tmp_path):
    s = load_scene(write_scene(tmp_path, "seed: 42\n" + MINIMAL))
    assert s.sensor.seed == 42


def test_optics_defaults(minimal):
    o = minimal.optics
    assert (o.f_number, o.transmittance, o.blur_sigma_px) == (2.0, 0.9, 0.0)


def test_no_hdr_section_means_one_exposure_at_offset_zero(minimal):
    assert minimal.hdr is None
    assert minimal.camera.exposures_ms == (5.0,) and minimal.camera.offsets_ms == (0.0,)


def test_hdr_defaults(tmp_path):
    text = MINIMAL.replace("  exposure_ms: 5\n", "").replace(
        "sensor: {}\n",
        "sensor: {full_well_e: 7000}\nhdr:\n  exposures:\n    - {exposure_ms: 8}\n"
        "    - {exposure_ms: 1}\n",
    )
    s = load_scene(write_scene(tmp_path, text))
    h = s.hdr
    assert s.sensitivities == (1.0, 1.0)
    assert (h.timing, h.gap_us, h.merge.start, h.merge.end) == ("sequential", 0.0, 0.8, 0.95)
    assert [p.full_well_e for p in s.sensor.pixels] == [7000.0, 7000.0]  # the sensor's
    assert s.camera.exposure_ms == 8.0
    assert s.camera.offsets_ms == pytest.approx((0.0, 8.0), abs=1e-12)  # sequential, no gap


def test_spectrum_defaults_to_d65(minimal):
    got, want = _node_ratios(minimal.light("a").spd, "D65")
    np.testing.assert_allclose(got, want, rtol=1e-6)


def test_an_unlit_background_needs_no_photometry(minimal):
    # no level, image or source: the background is 0, so it needs no luminance
    assert minimal.background.level == 0.0 and minimal.background.spd is None


def test_scene_without_sensor_is_not_physical(tmp_path):
    s = load_scene(write_scene(tmp_path, NO_SENSOR))
    assert not s.physical and s.sensor is None and s.hdr is None
    assert s.light("a").spd is None and s.background.spd is None
    assert "sensor" not in s.resolved and "hdr" not in s.resolved


def _types(schema: dict[str, Any]) -> list[str]:
    t = schema.get("type", [])
    return [t] if isinstance(t, str) else t


def _schema_defaults_checked(schema: dict[str, Any], resolved: dict[str, Any], path: str) -> int:
    checked = 0
    for name, sub in schema.get("properties", {}).items():
        sub = sub.get("else", sub)  # a section with variants: its default one (physical sensor)
        if "default" in sub and not (path == "" and name == "lights"):  # the scene has a light
            assert resolved[name] == sub["default"], f"{path}.{name}"
            checked += 1
        if "object" in _types(sub) and isinstance(resolved.get(name), dict):
            checked += _schema_defaults_checked(sub, resolved[name], f"{path}.{name}")
        items = sub.get("items", {})
        if "object" in _types(items) and isinstance(resolved.get(name), list):
            for i, entry in enumerate(resolved[name]):
                checked += _schema_defaults_checked(items, entry, f"{path}.{name}[{i}]")
    return checked


def test_resolved_physical_scene_holds_every_documented_default():
    data = yaml.safe_load(MINIMAL)
    del data["camera"]["exposure_ms"]
    data["hdr"] = {"exposures": [{"exposure_ms": 8}, {"exposure_ms": 1}]}
    s = scene_from_dict(data)
    n = _schema_defaults_checked(json_schema(), s.resolved, "")
    # 17 of an arbitrary-unit scene (test_scene_schema's 18 less lights), the light's roi, 15
    # of the sensor (pitch, cfa, qe, full well, read noise, dark current, temperature, doubling,
    # prnu, dsnu, row noise, noise; adc bits, gain, black level), 2 sensitivities, timing, gap
    # and the merge's method, start and end
    assert n == 17 + 1 + 15 + 2 + 2 + 3
    assert s.resolved["sensor"]["adc"] == {"bits": 12, "gain_e_per_dn": 2.5,
                                           "black_level_dn": 64.0}  # fmt: skip


# -- errors: the CFA -----------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["bayer", "Bayer-RGGB", "rgb"])
def test_unknown_cfa_name_lists_the_valid_ones(tmp_path, name):
    text = _replace("cfa: RCCB", f"cfa: {name}")
    msg = load_raises(
        tmp_path,
        text,
        _where(text, "cfa:", "sensor.cfa") + re.escape(f"cfa pattern {name!r} is invalid"),
    )
    for valid in CFA_PATTERNS:
        assert repr(valid) in msg
    assert "custom string of 4 (2x2) or 16 (4x4) letters" in msg


@pytest.mark.parametrize(
    ("cfa", "pattern"),
    [
        ("RGB", r"'RGB' has 3 letters, a custom pattern must have 4 \(2x2 tile\) or 16"),
        ("RGGBRGGBRGGBRGGBR", r"'RGGBRGGBRGGBRGGBR' has 17 letters, a custom pattern must "
                              r"have 4 \(2x2 tile\) or 16"),
        ("RGXB", r"'RGXB': letter 'X' at position 2 is not a channel kind, it must be one of "
                 r"R, G, B, C, Y, M, T, I"),
        ("rggb", r"'rggb': letter 'r' at position 0 is not a channel kind"),
        ("RGGBRGGBRGGBRGG_", r"'RGGBRGGBRGGBRGG_': letter '_' at position 15 is not a channel "
                             r"kind"),
    ],
)  # fmt: skip
def test_bad_custom_cfa_strings(tmp_path, cfa, pattern):
    text = _replace("cfa: RCCB", f"cfa: {cfa}")
    load_raises(tmp_path, text, _where(text, "cfa:", "sensor.cfa") + "cfa pattern " + pattern)


def test_cfa_of_the_wrong_type(tmp_path):
    text = _replace("cfa: RCCB", "cfa: 4")
    load_raises(tmp_path, text, _where(text, "cfa:", "sensor.cfa") + "must be a non-empty string")


# -- errors: spectra -----------------------------------------------------------------------------


def test_unknown_light_spectrum_name_lists_close_ones(tmp_path):
    text = _replace("spectrum: {cct_k: 3000}", "spectrum: D66")
    msg = load_raises(
        tmp_path,
        text,
        _where(text, "spectrum: D66", "lights[1].spectrum")
        + r"spectrum 'D66' is not a known SPD name \(close matches: 'D65'",
    )
    assert "colour.SDS_ILLUMINANTS and colour.SDS_LIGHT_SOURCES" in msg  # where the names are


def test_unknown_background_spectrum_name(tmp_path):
    text = _replace("spectrum: A\n", "spectrum: LED-B33\n")
    load_raises(
        tmp_path,
        text,
        _where(text, "LED-B33", "background.spectrum")
        + r"spectrum 'LED-B33' is not a known SPD name \(close matches: 'LED-B3'",
    )


def test_spectrum_name_that_is_a_file_suggests_the_csv_form(tmp_path):
    text = _replace("spectrum: A\n", "spectrum: lamp.csv\n")
    load_raises(
        tmp_path, text, r"background\.spectrum: .*for a file write \{\"csv\": \"lamp\.csv\"\}"
    )


@pytest.mark.parametrize(
    ("spec", "pattern"),
    [
        ("{peak: 625}", r"spectrum has unknown keys \['peak'\]; valid forms: "),
        ("{peak_nm: 625}", r"spectrum keys \['peak_nm'\] do not match one form; valid forms: "),
        ("{cct_k: 100}", r"spectrum cct_k must be in \(500, 30000\), got 100"),
        ("{peak_nm: 625, fwhm_nm: 0}", r"spectrum fwhm_nm must be in \(0, 300\], got 0"),
        ("42", r"must be a name or a mapping such as \{csv: file\}, got a number 42"),
        ("[1, 2]", r"must be a name or a mapping such as \{csv: file\}, got a list"),
    ],
)
def test_bad_spectrum_specs(tmp_path, spec, pattern):
    text = _replace("spectrum: {peak_nm: 625, fwhm_nm: 20}", f"spectrum: {spec}")
    msg = load_raises(
        tmp_path, text, _where(text, f"spectrum: {spec}", "lights[0].spectrum") + pattern
    )
    if "valid forms" in pattern:
        for form in ("cct_k", "peak_nm", "fwhm_nm", "csv"):
            assert form in msg


# CSV curves: (what the test breaks, the file's text, the message after "FILE, line N: ")
_BAD_CSV = {
    "non-monotonic": (
        "wavelength_nm,value\n400,0.1\n500,0.5\n490,0.3\n600,0.2\n700,0.1\n",
        4,
        r"wavelength_nm must be strictly increasing, got 490\.0 after 500\.0",
    ),
    "repeated wavelength": (
        "400,0.1\n500,0.5\n# a comment\n500,0.3\n600,0.2\n700,0.1\n",
        4,
        r"wavelength_nm must be strictly increasing, got 500\.0 after 500\.0",
    ),
    "negative": ("400,0.1\n450,0.2\n500,-0.5\n600,0.3\n700,0.1\n", 3, r"must be >= 0, got -0\.5"),
}
_TARGETS = {
    # where the CSV is named: (replaced text, new text, needle of the key's line, key path)
    "light spectrum": (
        "spectrum: {peak_nm: 625, fwhm_nm: 20}",
        "spectrum: {csv: curve.csv}",
        "spectrum: {csv",
        "lights[0].spectrum",
    ),
    "background spectrum": (
        "spectrum: A\n",
        "spectrum: {csv: curve.csv}\n",
        "spectrum: {csv",
        "background.spectrum",
    ),
    "qe": ("qe: silicon", "qe: {csv: curve.csv}", "qe: {csv", "sensor.qe"),
    "filter": (
        "cfa: RCCB",
        "cfa: RCCB\n  filters:\n    C: {csv: curve.csv}",
        "C: {csv",
        "sensor.filters.C",
    ),
}


@pytest.mark.parametrize("target", list(_TARGETS))
@pytest.mark.parametrize("problem", list(_BAD_CSV))
def test_bad_csv_curve_names_its_file_and_line(tmp_path, target, problem):
    body, csv_line, message = _BAD_CSV[problem]
    (tmp_path / "curve.csv").write_text(body, encoding="utf-8")
    old, new, needle, path = _TARGETS[target]
    text = _replace(old, new)
    csv_path = re.escape(str(tmp_path / "curve.csv"))
    load_raises(
        tmp_path, text, _where(text, needle, path) + rf"{csv_path}, line {csv_line}: .*{message}"
    )


@pytest.mark.parametrize("target", list(_TARGETS))
def test_csv_curve_with_too_few_samples_names_its_file(tmp_path, target):
    (tmp_path / "curve.csv").write_text("wavelength_nm,v\n400,0.1\n500,0.5\n")
    old, new, needle, path = _TARGETS[target]
    text = _replace(old, new)
    csv_path = re.escape(str(tmp_path / "curve.csv"))
    load_raises(
        tmp_path, text, _where(text, needle, path) + rf"{csv_path}: needs at least 3 samples, got 2"
    )


@pytest.mark.parametrize("target", ["qe", "filter"])
def test_qe_and_transmittance_csv_above_one_are_refused(tmp_path, target):
    (tmp_path / "curve.csv").write_text("400,0.1\n500,0.5\n600,1.2\n700,0.1\n780,0\n")
    old, new, needle, path = _TARGETS[target]
    text = _replace(old, new)
    load_raises(
        tmp_path, text, _where(text, needle, path) + r".*curve\.csv, line 3: .* <= 1, got 1\.2"
    )


@pytest.mark.parametrize("target", list(_TARGETS))
def test_missing_csv_curve_names_the_key_and_the_file(tmp_path, target):
    old, new, needle, path = _TARGETS[target]
    text = _replace(old, new)
    load_raises(tmp_path, text, _where(text, needle, path) + r".*curve\.csv: cannot read the ")


def test_unknown_qe_model_lists_the_valid_one(tmp_path):
    text = _replace("qe: silicon", "qe: germanium")
    load_raises(
        tmp_path,
        text,
        _where(text, "qe:", "sensor.qe")
        + r".*'germanium' is invalid, it must be one of \('silicon'\)",
    )


# -- errors: HDR ---------------------------------------------------------------------------------


def test_sequential_exposures_overlapping_the_next_frame(tmp_path):
    text = _replace("exposure_ms: 2, sensitivity", "exposure_ms: 17.5, sensitivity")
    # exposure 1 starts at 16.25 ms and ends at 33.75 ms > 33.333 ms (30 fps)
    load_raises(
        tmp_path,
        text,
        _where(text, "exposures:", "hdr.exposures[1]")
        + r"ends 33\.75 ms after the row's start, after the next frame begins "
        r"\(frame period 33\.3333 ms at 30 fps\)",
    )


def test_the_gap_can_push_an_exposure_into_the_next_frame(tmp_path):
    text = _replace("exposure_ms: 2, sensitivity", "exposure_ms: 16.5, sensitivity")
    text = _replace("exposure_ms: 0.125, sensitivity", "exposure_ms: 0.01, sensitivity", text)
    # the last exposure ends at 16 + 16.5 + 0.01 + 2 gap = 32.51 ms + 2 gap (30 fps: 33.333 ms)
    for gap_us, end_ms in ((0, 32.51), (400, 33.31)):
        s = load_scene(write_scene(tmp_path, _replace("gap_us: 250", f"gap_us: {gap_us}", text)))
        assert s.camera.offsets_ms[-1] + s.camera.exposures_ms[-1] == pytest.approx(end_ms)
    text = _replace("gap_us: 250", "gap_us: 450", text)  # 33.41 ms
    load_raises(
        tmp_path,
        text,
        _where(text, "exposures:", "hdr.exposures[2]") + r"ends 33\.41 ms after the row's start",
    )


def test_simultaneous_exposure_longer_than_the_frame(tmp_path):
    text = _replace("timing: sequential", "timing: simultaneous")
    text = _replace("exposure_ms: 2, sensitivity", "exposure_ms: 34, sensitivity", text)
    load_raises(
        tmp_path, text, r"hdr\.exposures\[1\]: ends 34 ms after the row's start, after the next"
    )


def test_explicit_offset_overlapping_the_next_frame(tmp_path):
    text = _replace("timing: sequential", "timing: explicit\n  offsets_ms: [0, 20, 33.3]")
    load_raises(tmp_path, text, r"hdr\.exposures\[2\]: ends 33\.425 ms after the row's start")


@pytest.mark.parametrize(
    ("merge", "pattern"),
    [
        ("{start: 0.9, end: 0.9}", r"merge start must be < end, got start 0\.9 and end 0\.9"),
        ("{start: 0.95, end: 0.8}", r"merge start must be < end, got start 0\.95 and end 0\.8"),
        ("{start: 0.95}", r"merge start must be < end, got start 0\.95 and end 0\.95"),  # default
        ("{end: 0.5}", r"merge start must be < end, got start 0\.8 and end 0\.5"),  # default start
    ],
)
def test_merge_start_must_be_below_end(tmp_path, merge, pattern):
    text = _replace("merge: {method: alpha, start: 0.7, end: 0.9}", f"merge: {merge}")
    load_raises(tmp_path, text, _where(text, "merge:", "hdr.merge") + pattern)


@pytest.mark.parametrize(
    ("merge", "pattern"),
    [
        ("{start: 0}", r"hdr\.merge\.start: must be in \(0, 1\), got 0"),
        ("{end: 1.5}", r"hdr\.merge\.end: must be in \(0, 1\], got 1\.5"),
        ("{method: mean}", r"hdr\.merge\.method: 'mean' is invalid, it must be one of \('alpha'\)"),
        ("{strat: 0.5}", r"hdr\.merge\.strat: unknown key; did you mean 'start'\?"),
    ],
)
def test_merge_keys_out_of_range(tmp_path, merge, pattern):
    text = _replace("merge: {method: alpha, start: 0.7, end: 0.9}", f"merge: {merge}")
    load_raises(tmp_path, text, pattern)


def test_camera_exposure_different_from_the_first_hdr_exposure(tmp_path):
    text = _replace("  line_time_us: 20\n", "  exposure_ms: 11\n")
    load_raises(
        tmp_path,
        text,
        _where(text, "exposure_ms: 11", "camera.exposure_ms")
        + r"11 ms differs from the first HDR exposure \(16 ms\); the HDR exposures replace it: "
        r"remove camera\.exposure_ms or make them equal",
    )


def test_without_hdr_the_camera_exposure_is_required(tmp_path):
    text = MINIMAL.replace("  exposure_ms: 5\n", "")
    load_raises(tmp_path, text, r"camera\.exposure_ms: is required \(or give an hdr section\)")


@pytest.mark.parametrize(
    ("old", "new", "pattern"),
    [
        ("timing: sequential", "timing: staggered",
         r"hdr\.timing: 'staggered' is invalid, it must be one of \('sequential', 'simultaneous', "
         r"'explicit'\)"),
        ("timing: sequential", "timing: simultanous", r"did you mean 'simultaneous'\?"),
        ("gap_us: 250", "gap_us: -1", r"hdr\.gap_us: must be >= 0, got -1"),
        ("{exposure_ms: 16}", "{exposure_ms: 0}", r"hdr\.exposures\[0\]\.exposure_ms: must be > 0"),
        ("{exposure_ms: 16}", "{sensitivity: 1}", r"hdr\.exposures\[0\]\.exposure_ms: is required"),
        ("sensitivity: 0.5,", "sensitivity: 0,", r"hdr\.exposures\[1\]\.sensitivity: must be > 0"),
        ("{exposure_ms: 16}", "{exposure: 16}",
         r"hdr\.exposures\[0\]\.exposure: unknown key; did you mean 'exposure_ms'\? \(valid "
         r"keys: exposure_ms, sensitivity, full_well_e, full_well_au\)"),
        ("  exposures:\n", "  exposure:\n",
         r"hdr\.exposure: unknown key; did you mean 'exposures'\? \(valid keys: exposures, timing, "
         r"gap_us, offsets_ms, merge\)"),
    ],
)  # fmt: skip
def test_bad_hdr_keys(tmp_path, old, new, pattern):
    load_raises(tmp_path, _replace(old, new), pattern)


@pytest.mark.parametrize(
    ("hdr", "pattern"),
    [
        ("hdr: {timing: sequential}", r"hdr\.exposures: is required"),
        ("hdr: {exposures: []}", r"hdr\.exposures: must hold at least 1 item, got 0"),
        ("hdr: {exposures: {exposure_ms: 5}}", r"hdr\.exposures: must be a list, got a mapping"),
        ("hdr: {exposures: [5]}", r"hdr\.exposures\[0\]: must be a mapping, got a number 5"),
        ("hdr: 5", r"hdr: must be a mapping, got a number 5"),
    ],
)
def test_bad_hdr_sections(tmp_path, hdr, pattern):
    text = MINIMAL.replace("  exposure_ms: 5\n", "") + hdr + "\n"
    load_raises(tmp_path, text, pattern)


@pytest.mark.parametrize(
    ("old", "new", "pattern"),
    [
        ("timing: sequential", "timing: explicit",
         r"hdr\.offsets_ms: timing 'explicit' needs offsets_ms"),
        ("timing: sequential", "timing: explicit\n  offsets_ms: [0, 20]",
         r"hdr\.offsets_ms: must hold one offset per exposure \(3\), got 2"),
        ("timing: sequential", "timing: sequential\n  offsets_ms: [0, 20, 30]",
         r"hdr\.offsets_ms: applies to timing 'explicit' only, not 'sequential'"),
        ("timing: sequential", "timing: explicit\n  offsets_ms: [0, -1, 30]",
         r"hdr\.offsets_ms\[1\]: must be >= 0, got -1"),
    ],
)  # fmt: skip
def test_bad_explicit_offsets(tmp_path, old, new, pattern):
    load_raises(tmp_path, _replace(old, new), r"scene\.yaml:\d+: " + pattern)


@pytest.mark.parametrize(
    "new",
    [
        "timing: explicit",
        "timing: explicit\n  offsets_ms: [0, 20]",
        "timing: sequential\n  offsets_ms: [0, 20, 30]",
    ],
)
def test_explicit_offset_errors_name_the_scene_key(tmp_path, new):
    msg = load_raises(tmp_path, _replace("timing: sequential", new), r"hdr")
    assert "offsets_ms" in msg and "offsets_s " not in msg


# -- errors: the ADC and the full well -----------------------------------------------------------


@pytest.mark.parametrize(
    ("bits", "pattern"),
    [(7, r"must be in \[8, 24\], got 7"), (25, r"must be in \[8, 24\], got 25"),
     (12.5, r"must be an integer, got a number 12\.5"), ("twelve", r"must be an integer")],
)  # fmt: skip
def test_adc_bits_outside_8_to_24_are_refused(tmp_path, bits, pattern):
    text = _replace("bits: 14", f"bits: {bits}")
    load_raises(tmp_path, text, _where(text, "bits:", "sensor.adc.bits") + pattern)


@pytest.mark.parametrize("bits", [8, 24])
def test_adc_bits_8_and_24_are_accepted(tmp_path, bits):
    text = _replace(
        "black_level_dn: 128", "black_level_dn: 16", _replace("bits: 14", f"bits: {bits}")
    )
    s = load_scene(write_scene(tmp_path, text))
    assert {p.adc.bits for p in s.sensor.pixels} == {bits}
    assert s.sensor.pixels[0].adc.max_dn == 2**bits - 1


@pytest.mark.parametrize(
    ("old", "new", "pattern"),
    [
        ("black_level_dn: 128", "black_level_dn: 20000",
         r"sensor\.adc: black_level_dn must be in \[0, 16383\), got 20000"),
        ("black_level_dn: 128", "black_level_dn: 6.5",
         r"sensor\.adc: black_level_dn must be a whole number of DN, got 6\.5"),
        ("black_level_dn: 128", "black_level_dn: -1", r"sensor\.adc\.black_level_dn: must be >= 0"),
        ("gain_e_per_dn: 1.5", "gain_e_per_dn: 0", r"sensor\.adc\.gain_e_per_dn: must be > 0"),
        ("black_level_dn: 128", "black_level_dn: 128\n    companding: [[1, 0], [16383, 4095]]",
         r"sensor\.adc: companding must start at \(0, 0\)"),
        ("bits: 14", "bitz: 14",
         r"sensor\.adc\.bitz: unknown key; did you mean 'bits'\? \(valid keys: bits, "
         r"gain_e_per_dn, black_level_dn, companding\)"),
        ("  adc:\n    bits: 14\n    gain_e_per_dn: 1.5\n    black_level_dn: 128\n", "  adc: 12\n",
         r"sensor\.adc: must be a mapping, got a number 12"),
    ],
)  # fmt: skip
def test_bad_adc(tmp_path, old, new, pattern):
    load_raises(tmp_path, _replace(old, new), r"scene\.yaml:\d+: " + pattern)


@pytest.mark.parametrize("value", ["0", "-1", "0.0"])
def test_sensor_full_well_must_be_positive(tmp_path, value):
    text = _replace("full_well_e: 20000", f"full_well_e: {value}")
    load_raises(
        tmp_path,
        text,
        _where(text, f"full_well_e: {value}", "sensor.full_well_e") + f"must be > 0, got {value}",
    )


@pytest.mark.parametrize("value", ["0", "-5000"])
def test_hdr_exposure_full_well_must_be_positive(tmp_path, value):
    text = _replace("full_well_e: 5000}", f"full_well_e: {value}}}")
    load_raises(tmp_path, text, rf"hdr\.exposures\[1\]\.full_well_e: must be > 0, got {value}")


def test_pixel_chain_error_without_hdr_names_the_sensor(tmp_path):
    text = MINIMAL.replace("sensor: {}", "sensor: {prnu: 1.5}")
    load_raises(tmp_path, text, r"scene\.yaml:\d+: sensor\.prnu: must be in \[0, 1\), got 1\.5")


def test_pixel_chain_error_with_hdr_names_the_sensor(tmp_path):
    text = _replace("prnu: 0.01", "prnu: 1.5")
    load_raises(tmp_path, text, r"scene\.yaml:\d+: sensor\.prnu: must be in \[0, 1\), got 1\.5")


# -- errors: physical keys without a sensor ------------------------------------------------------


@pytest.mark.parametrize(
    ("insert", "path"),
    [
        ("    luminance_cd_m2: 100\n", "lights[0].luminance_cd_m2"),
        ("    radiance_w_sr_m2: 2\n", "lights[0].radiance_w_sr_m2"),
        ("    spectrum: D65\n", "lights[0].spectrum"),
        ("    spectrum: {peak_nm: 625, fwhm_nm: 20}\n", "lights[0].spectrum"),
    ],
)
def test_light_photometry_without_a_sensor_is_refused(tmp_path, insert, path):
    text = NO_SENSOR.replace("    source: {kind: constant", insert + "    source: {kind: constant")
    load_raises(
        tmp_path,
        text,
        _where(text, insert.strip(), path)
        + r"applies only to a scene with a sensor section \(physical units\); remove it or add "
        r"sensor:",
    )


@pytest.mark.parametrize(
    ("background", "needle", "path"),
    [
        ("background: {level: 1, luminance_cd_m2: 5}", "background:", "background.luminance_cd_m2"),
        ("background:\n  level: 1\n  spectrum: A", "spectrum: A", "background.spectrum"),
    ],
)
def test_background_photometry_without_a_sensor_is_refused(tmp_path, background, needle, path):
    text = NO_SENSOR + background + "\n"
    load_raises(
        tmp_path, text, _where(text, needle, path) + "applies only to a scene with a sensor"
    )


def test_hdr_without_a_sensor_is_refused(tmp_path):
    text = (
        NO_SENSOR.replace("  exposure_ms: 5\n", "") + "hdr:\n  exposures:\n    - {exposure_ms: 5}\n"
    )
    load_raises(
        tmp_path,
        text,
        _where(text, "hdr:", "hdr")
        + r"needs a sensor section \(HDR exposures are merged in DN, or in au with sensor model: "
        r"paper\)",
    )


@pytest.mark.parametrize("optics", ["optics: {f_number: 2.8}", "optics: {transmittance: 0.5}"])
def test_camera_equation_optics_without_a_sensor_is_refused(tmp_path, optics):
    load_raises(tmp_path, NO_SENSOR + optics + "\n", r"optics\.(f_number|transmittance): .*sensor")


def test_optics_blur_without_a_sensor_is_fine(tmp_path):
    s = load_scene(write_scene(tmp_path, NO_SENSOR + "optics: {blur_sigma_px: 1.5}\n"))
    assert s.optics.blur_sigma_px == 1.5 and not s.physical


def test_an_empty_sensor_key_is_a_sensor_with_its_defaults(tmp_path):
    s = load_scene(write_scene(tmp_path, MINIMAL.replace("sensor: {}", "sensor:")))
    assert s.physical and s.sensor.cfa == CFA("RGGB")


# -- errors: lights in physical mode -------------------------------------------------------------


def test_background_is_not_a_light_name(tmp_path):
    text = _replace("name: warm", "name: background")
    load_raises(
        tmp_path,
        text,
        _where(text, "name: background", "lights[1].name")
        + r"'background' is reserved for the background's ROI and source; choose another name",
    )


def test_a_light_needs_physical_units_with_a_sensor(tmp_path):
    text = _replace("    luminance_cd_m2: 100\n", "")
    load_raises(
        tmp_path,
        text,
        _where(text, "name: warm", "lights[1]")
        + r"needs luminance_cd_m2 \(or radiance_w_sr_m2\): the scene has a sensor section",
    )


def test_a_lit_background_needs_physical_units_with_a_sensor(tmp_path):
    text = _replace("  luminance_cd_m2: 5\n", "")
    load_raises(tmp_path, text, r"scene\.yaml:\d+: background: needs luminance_cd_m2 \(or radiance")


def test_luminance_and_radiance_together_are_refused(tmp_path):
    text = _replace(
        "    luminance_cd_m2: 100\n", "    luminance_cd_m2: 100\n    radiance_w_sr_m2: 1\n"
    )
    load_raises(
        tmp_path,
        text,
        _where(text, "name: warm", "lights[1]")
        + "give luminance_cd_m2 or radiance_w_sr_m2, not both",
    )


# -- errors: unknown keys and wrong types --------------------------------------------------------


@pytest.mark.parametrize(
    ("old", "new", "path", "hint", "valid"),
    [
        ("full_well_e: 20000", "ful_well_e: 20000", "sensor.ful_well_e", "full_well_e",
         "model, pixel_pitch_um, cfa, qe, filters, full_well_e, read_noise_e, "
         "dark_current_e_per_s, temperature_c, dark_doubling_c, prnu, dsnu_e, row_noise_e, "
         "noise, seed, adc"),
        ("read_noise_e: 3.5", "read_nosie_e: 3.5", "sensor.read_nosie_e", "read_noise_e", None),
        ("f_number: 2.8", "f_numbr: 2.8", "optics.f_numbr", "f_number",
         "blur_sigma_px, f_number, transmittance"),
        ("transmittance: 0.8", "transmitance: 0.8", "optics.transmitance", "transmittance", None),
        ("gap_us: 250", "gap_ms: 250", "hdr.gap_ms", "gap_us", None),
        ("luminance_cd_m2: 4000", "luminance: 4000", "lights[0].luminance", "luminance_cd_m2",
         None),
        ("luminance_cd_m2: 5", "luminance_cd_m: 5", "background.luminance_cd_m", "luminance_cd_m2",
         None),
    ],
)  # fmt: skip
def test_typos_in_physical_sections_suggest_the_right_key(tmp_path, old, new, path, hint, valid):
    text = _replace(old, new)
    msg = load_raises(
        tmp_path,
        text,
        _where(text, new, path) + re.escape(f"unknown key; did you mean {hint!r}?"),
    )
    if valid is not None:
        assert f"(valid keys: {valid})" in msg


def test_unknown_filter_kind_lists_the_channel_kinds(tmp_path):
    text = _replace("cfa: RCCB", "cfa: RCCB\n  filters:\n    X: {csv: x.csv}")
    load_raises(
        tmp_path,
        text,
        _where(text, "X: {csv", "sensor.filters.X") + r"unknown key \(valid keys: R, G, B, C, Y, M",
    )


@pytest.mark.parametrize(
    ("old", "new", "pattern"),
    [
        ("pixel_pitch_um: 4.2", "pixel_pitch_um: small",
         r"sensor\.pixel_pitch_um: must be a number, got a string 'small'"),
        ("pixel_pitch_um: 4.2", "pixel_pitch_um: 0", r"sensor\.pixel_pitch_um: must be > 0, got 0"),
        ("read_noise_e: 3.5", "read_noise_e: -1", r"sensor\.read_noise_e: must be >= 0, got -1"),
        ("prnu: 0.01", "prnu: '1%'", r"sensor\.prnu: must be a number, got a string '1%'"),
        ("noise: false", "noise: 'off'", r"sensor\.noise: must be true or false, got 'off'"),
        ("seed: 123", "seed: 1.5", r"sensor\.seed: must be an integer, got a number 1\.5"),
        ("seed: 123", "seed: -3", r"sensor\.seed: must be >= 0, got -3"),
        ("full_well_e: 20000", "full_well_e: .inf",
         r"sensor\.full_well_e: must be a finite number"),
        ("full_well_e: 20000", "full_well_e: [1]",
         r"sensor\.full_well_e: must be a number, got a list"),
        ("f_number: 2.8", "f_number: 0", r"optics\.f_number: must be > 0, got 0"),
        ("transmittance: 0.8", "transmittance: 1.5",
         r"optics\.transmittance: must be in \(0, 1\], got 1\.5"),
        ("transmittance: 0.8", "transmittance: high",
         r"optics\.transmittance: must be a number, got a string 'high'"),
        ("luminance_cd_m2: 4000", "luminance_cd_m2: bright",
         r"lights\[0\]\.luminance_cd_m2: must be a number, got a string 'bright'"),
        ("luminance_cd_m2: 4000", "luminance_cd_m2: 0",
         r"lights\[0\]\.luminance_cd_m2: must be > 0, got 0"),
        ("luminance_cd_m2: 5", "luminance_cd_m2: -5",
         r"background\.luminance_cd_m2: must be > 0, got -5"),
        ("gap_us: 250", "gap_us: long", r"hdr\.gap_us: must be a number, got a string 'long'"),
        ("exposure_ms: 2, sensitivity: 0.5", "exposure_ms: 2, sensitivity: half",
         r"hdr\.exposures\[1\]\.sensitivity: must be a number, got a string 'half'"),
        ("merge: {method: alpha, start: 0.7, end: 0.9}", "merge: alpha",
         r"hdr\.merge: must be a mapping, got a string 'alpha'"),
        ("timing: sequential", "timing: 1",
         r"hdr\.timing: must be a non-empty string, got a number"),
    ],
)  # fmt: skip
def test_wrong_types_and_ranges_name_the_key_and_the_value(tmp_path, old, new, pattern):
    text = _replace(old, new)
    load_raises(
        tmp_path, text, rf"scene\.yaml:{line_of(text, new.split(',')[-1].strip())}: " + pattern
    )


@pytest.mark.parametrize(
    ("section", "pattern"),
    [
        ("sensor: 5", r"sensor: must be a mapping, got a number 5"),
        ("sensor: [RGGB]", r"sensor: must be a mapping, got a list \['RGGB'\]"),
        ("sensor: {adc: 12}", r"sensor\.adc: must be a mapping, got a number 12"),
        ("sensor: {filters: [R]}", r"sensor\.filters: must be a mapping, got a list"),
        ("sensor: {filters: {R: 5}}", r"sensor\.filters\.R: must be a mapping \{csv: file\}"),
    ],
)
def test_wrong_section_types(tmp_path, section, pattern):
    load_raises(tmp_path, MINIMAL.replace("sensor: {}", section), pattern)


def test_scene_from_dict_physical_errors_say_scene():
    data = yaml.safe_load(MINIMAL)
    data["sensor"] = {"cfa": "bayer"}
    with pytest.raises(SceneError, match=r"^scene: sensor\.cfa: cfa pattern 'bayer' is invalid"):
        scene_from_dict(data)


# -- the CLI -------------------------------------------------------------------------------------


def test_validate_good_physical_scene(tmp_path):
    p = write_scene(tmp_path, PHYS)
    rc, out, err = run_cli(["validate", str(p)])
    assert rc == 0 and err == ""
    assert f"{p}: valid scene 'phys': 64x48, 4 frames at 30 fps, exposure 16 ms" in out
    assert "2 lights" in out


@pytest.mark.parametrize("name", PHYSICAL_SHIPPED)
def test_validate_shipped_physical_scenes(name):
    rc, out, err = run_cli(["validate", str(SCENES / name)])
    assert rc == 0 and err == ""
    assert f"valid scene {name.removesuffix('.yaml')!r}" in out


@pytest.mark.parametrize(
    ("old", "new", "needle", "message"),
    [
        ("cfa: RCCB", "cfa: bayer", "cfa:", "sensor.cfa: cfa pattern 'bayer' is invalid"),
        ("bits: 14", "bits: 25", "bits:", "sensor.adc.bits: must be in [8, 24], got 25"),
        ("merge: {method: alpha, start: 0.7, end: 0.9}", "merge: {start: 0.9, end: 0.8}",
         "merge:", "hdr.merge: merge start must be < end"),
    ],
)  # fmt: skip
def test_validate_bad_physical_scene_exits_2_naming_file_line_and_key(
    tmp_path, old, new, needle, message
):
    text = _replace(old, new)
    p = write_scene(tmp_path, text)
    rc, out, err = run_cli(["validate", str(p)])
    assert rc == 2 and out == ""
    assert err.startswith(f"flickervideo: error: {p}:{line_of(text, needle)}: {message}")
    assert err.count("\n") == 1


def test_validate_as_a_module_subprocess(tmp_path):
    bad = write_scene(tmp_path, _replace("full_well_e: 20000", "full_well_e: 0"), "bad.yaml")
    good = write_scene(tmp_path, PHYS, "good.yaml")
    cmd = [sys.executable, "-m", "flickervideo", "validate"]
    r = subprocess.run([*cmd, str(bad)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stdout == ""
    assert f"{bad}:" in r.stderr and "sensor.full_well_e: must be > 0, got 0" in r.stderr
    r = subprocess.run([*cmd, str(good)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "valid scene 'phys'" in r.stdout


# -- the JSON Schema -----------------------------------------------------------------------------


def test_schema_documents_the_sensor_keys():
    # the physical model is the sensor section's default variant (the paper model is its
    # "then": test_paper_sensor.py)
    sensor = json_schema()["properties"]["sensor"]["else"]
    # null is a sensor with every default ("sensor:" alone in a file)
    assert sensor["type"] == ["object", "null"] and sensor["additionalProperties"] is False
    assert "required" not in sensor
    p = sensor["properties"]
    assert list(p) == [
        "model", "pixel_pitch_um", "cfa", "qe", "filters", "full_well_e", "read_noise_e",
        "dark_current_e_per_s", "temperature_c", "dark_doubling_c", "prnu", "dsnu_e",
        "row_noise_e", "noise", "seed", "adc",
    ]  # fmt: skip
    assert p["cfa"]["type"] == "string" and p["cfa"]["default"] == "RGGB"
    for name in ("RGGB", "RCCB", "RCCC", "mono", "custom"):
        assert name in p["cfa"]["description"]
    assert p["full_well_e"] == p["full_well_e"] | {"type": "number", "exclusiveMinimum": 0,
                                                   "default": 10000.0}  # fmt: skip
    assert p["noise"]["type"] == "boolean" and p["noise"]["default"] is True
    assert p["seed"]["type"] == ["integer", "null"] and p["seed"]["minimum"] == 0
    assert set(p["filters"]["properties"]) == {"R", "G", "B", "C", "Y", "M", "T", "I"}
    adc = p["adc"]
    assert adc["additionalProperties"] is False
    bits = adc["properties"]["bits"]
    assert (bits["type"], bits["minimum"], bits["maximum"], bits["default"]) == (
        "integer", 8, 24, 12,
    )  # fmt: skip
    assert adc["properties"]["gain_e_per_dn"]["default"] == 2.5
    assert adc["properties"]["black_level_dn"]["default"] == 64.0


def test_schema_documents_optics_hdr_and_photometry():
    s = json_schema()["properties"]
    optics = s["optics"]["properties"]
    assert optics["f_number"]["exclusiveMinimum"] == 0 and optics["f_number"]["default"] == 2.0
    assert optics["transmittance"]["maximum"] == 1 and optics["transmittance"]["default"] == 0.9
    hdr = s["hdr"]
    assert hdr["required"] == ["exposures"] and hdr["additionalProperties"] is False
    assert "sensor" in hdr["description"]
    ex = hdr["properties"]["exposures"]
    assert ex["minItems"] == 1 and ex["items"]["required"] == ["exposure_ms"]
    assert set(ex["items"]["properties"]) == {
        "exposure_ms", "sensitivity", "full_well_e", "full_well_au"
    }  # fmt: skip
    assert ex["items"]["properties"]["full_well_e"]["exclusiveMinimum"] == 0
    assert hdr["properties"]["timing"]["enum"] == ["sequential", "simultaneous", "explicit"]
    assert hdr["properties"]["gap_us"]["minimum"] == 0
    merge = hdr["properties"]["merge"]["properties"]
    assert merge["method"]["enum"] == ["alpha"]
    assert (merge["start"]["default"], merge["end"]["default"]) == (0.8, 0.95)
    for where in (s["background"], s["lights"]["items"]):
        p = where["properties"]
        assert p["luminance_cd_m2"]["exclusiveMinimum"] == 0
        assert p["radiance_w_sr_m2"]["exclusiveMinimum"] == 0
        string, *forms, null = p["spectrum"]["anyOf"]
        assert null == {"type": "null"}  # left out: D65
        assert string["type"] == "string" and string["maxLength"] == 100
        assert [set(f["required"]) for f in forms] == [
            {"cct_k"}, {"peak_nm", "fwhm_nm"}, {"csv"},
        ]  # fmt: skip
        for form in forms:
            assert set(form["properties"]) == set(form["required"])
            assert form["additionalProperties"] is False


def test_cli_schema_prints_the_physical_keys():
    rc, out, err = run_cli(["schema"])
    assert rc == 0 and err == ""
    printed = json.loads(out)
    assert printed == json_schema()
    assert (
        printed["properties"]["sensor"]["else"]["properties"]["adc"]["properties"]["bits"][
            "maximum"
        ]
        == 24
    )
    assert "exposures" in printed["properties"]["hdr"]["properties"]


@pytest.fixture(scope="module")
def validator():
    jsonschema.Draft202012Validator.check_schema(json_schema())
    return jsonschema.Draft202012Validator(json_schema())


@pytest.mark.parametrize("name", PHYSICAL_SHIPPED)
def test_shipped_physical_scenes_satisfy_the_json_schema(validator, name):
    data = yaml.safe_load((SCENES / name).read_text(encoding="utf-8"))
    assert "sensor" in data  # it is a physical scene
    validator.validate(data)


@pytest.mark.parametrize("text", [PHYS, MINIMAL], ids=["full", "minimal"])
def test_test_scenes_satisfy_the_json_schema(validator, text):
    validator.validate(yaml.safe_load(text))


@pytest.mark.parametrize(
    ("old", "new", "path", "words"),
    [
        ("bits: 14", "bits: 25", ["sensor", "adc", "bits"], "greater than the maximum of 24"),
        ("bits: 14", "bits: 7", ["sensor", "adc", "bits"], "less than the minimum of 8"),
        ("full_well_e: 20000", "full_well_e: 0", ["sensor", "full_well_e"], "minimum of 0"),
        ("full_well_e: 5000}", "full_well_e: 0}", ["hdr", "exposures", 1, "full_well_e"],
         "minimum of 0"),
        ("full_well_e: 20000", "ful_well_e: 20000", ["sensor"], "'ful_well_e' was unexpected"),
        ("f_number: 2.8", "f_numbr: 2.8", ["optics"], "'f_numbr' was unexpected"),
        ("bits: 14", "bitz: 14", ["sensor", "adc"], "'bitz' was unexpected"),
        ("timing: sequential", "timing: staggered", ["hdr", "timing"], "'staggered' is not one"),
        ("  exposures:\n", "  exposure:\n", ["hdr"], "'exposures' is a required property"),
        ("gap_us: 250", "gap_us: -1", ["hdr", "gap_us"], "less than the minimum of 0"),
        ("start: 0.7, end: 0.9", "start: 0.7, end: 1.5", ["hdr", "merge", "end"],
         "greater than the maximum of 1"),
        ("spectrum: {cct_k: 3000}", "spectrum: {cct: 3000}", ["lights", 1, "spectrum"],
         "not valid under any"),
        ("luminance_cd_m2: 4000", "luminance_cd_m2: 0", ["lights", 0, "luminance_cd_m2"],
         "minimum of 0"),
        ("luminance_cd_m2: 5", "luminance_cd_m2: -5", ["background", "luminance_cd_m2"],
         "minimum of 0"),
        ("noise: false", "noise: 'no'", ["sensor", "noise"], "not of type 'boolean'"),
        ("cfa: RCCB", "cfa: 5", ["sensor", "cfa"], "not of type 'string'"),
    ],
)  # fmt: skip
def test_json_schema_rejects_bad_physical_scenes(validator, old, new, path, words):
    data = yaml.safe_load(_replace(old, new))
    errors = [(list(e.absolute_path), e.message) for e in validator.iter_errors(data)]
    assert any(p == path and words in m for p, m in errors), errors
    with pytest.raises(SceneError):  # and the loader refuses it too
        scene_from_dict(data)


def test_json_schema_defaults_match_the_documented_values():
    p = json_schema()["properties"]
    sensor = {k: v.get("default") for k, v in p["sensor"]["else"]["properties"].items()}
    assert sensor == {
        "model": None, "pixel_pitch_um": 3.0, "cfa": "RGGB", "qe": "silicon", "filters": None,
        "full_well_e": 10000.0, "read_noise_e": 2.0, "dark_current_e_per_s": 10.0,
        "temperature_c": 25.0, "dark_doubling_c": 6.5, "prnu": 0.005, "dsnu_e": 1.0,
        "row_noise_e": 0.0, "noise": True, "seed": None, "adc": None,
    }  # fmt: skip
    hdr = p["hdr"]["properties"]
    assert hdr["exposures"]["items"]["properties"]["sensitivity"]["default"] == 1.0
    assert "default" not in hdr["exposures"]["items"]["properties"]["full_well_e"]
    assert (hdr["timing"]["default"], hdr["gap_us"]["default"]) == ("sequential", 0.0)
    assert math.isclose(hdr["merge"]["properties"]["end"]["default"], 0.95)


# -- errors: exposure order and filters the CFA does not use -------------------------------------


@pytest.mark.parametrize(
    ("old", "new", "index", "pattern"),
    [
        # 2 ms x 0.5 = 1 ms, then 0.125 ms x 16 = 2 ms: more exposed than the one before it
        ("{exposure_ms: 0.125, sensitivity: 0.25}", "{exposure_ms: 0.125, sensitivity: 16}", 2,
         r"exposure x sensitivity 2 ms exceeds the previous exposure's 1 ms: list the exposures "
         r"longest first"),
        ("{exposure_ms: 16}", "{exposure_ms: 0.75}", 1,
         r"exposure x sensitivity 1 ms exceeds the previous exposure's 0\.75 ms"),
    ],
)  # fmt: skip
def test_exposures_must_be_listed_most_exposed_first(tmp_path, old, new, index, pattern):
    """The merge is chained from the most exposed (exposure x sensitivity) to the least."""
    text = _replace(old, new)
    load_raises(tmp_path, text, rf"scene\.yaml:\d+: hdr\.exposures\[{index}\]: " + pattern)


def test_split_pixel_with_equal_times_is_ordered_by_sensitivity(tmp_path):
    """Equal exposure times are fine when the sensitivities fall (a split pixel)."""
    text = _replace("timing: sequential", "timing: simultaneous")
    text = text.replace("{exposure_ms: 2, sensitivity: 0.5, full_well_e: 5000}",
                        "{exposure_ms: 16, sensitivity: 0.5, full_well_e: 5000}")  # fmt: skip
    text = text.replace("{exposure_ms: 0.125, sensitivity: 0.25}", "{exposure_ms: 16, "
                        "sensitivity: 0.25}")  # fmt: skip
    s = load_scene(write_scene(tmp_path, text))
    assert s.camera.exposures_ms == (16.0, 16.0, 16.0)
    assert s.sensitivities == (1.0, 0.5, 0.25)
    swapped = text.replace("sensitivity: 0.25}", "sensitivity: 0.75}")
    load_raises(tmp_path, swapped, r"hdr\.exposures\[2\]: exposure x sensitivity 12 ms exceeds")


def test_a_filter_curve_for_a_kind_the_cfa_lacks_is_refused(tmp_path):
    (tmp_path / "g.csv").write_text("wavelength_nm,t\n400,0.1\n500,0.9\n600,0.1\n700,0\n780,0\n")
    text = _replace("cfa: RCCB", "cfa: RCCB\n  filters:\n    G: {csv: g.csv}")
    load_raises(
        tmp_path,
        text,
        _where(text, "G: {csv", "sensor.filters.G")
        + r"the CFA RCCB has no G sites \(its kinds: R, C, B\)",
    )
