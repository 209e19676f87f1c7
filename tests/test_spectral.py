"""The spectral stage: SPDs, photometry, filters, QE and channel weights.

Where the numbers come from:

- channel weights are checked against an independent integration with colour-science objects
  (``colour.SpectralDistribution`` arithmetic, ``numpy.trapezoid`` over the SD's own
  wavelengths) and against hand computations from the camera equation E = pi L T / (4 N^2);
- luminance is checked against ``colour.luminous_flux`` / ``colour.luminous_efficacy`` (which
  apply K_m = 683 lm/W and the CIE 1924 V(lambda) to an SD) and against V(555 nm) = 1;
- blackbody spectra against Planck's law written out here; Ohno LEDs by measuring the FWHM of
  the generated curve; named SPDs against colour's tables at their tabulated wavelengths;
- filter and QE shapes against the values stated in ``flickervideo/spectral/filters.py``.
"""

from __future__ import annotations

import math
import re

import colour
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flickervideo.errors import FlickerVideoError, InputError, ParameterError
from flickervideo.optics import channel_weights
from flickervideo.spectral import (
    CHANNEL_KINDS,
    WAVELENGTHS_NM,
    filter_transmittance,
    integrate,
    luminance_per_unit,
    normalise,
    quantum_efficiency,
    radiance_per_unit,
    spectrum,
)

W = WAVELENGTHS_NM
N = W.size
H = 6.62607015e-34  # J s, exact (SI 2019)
C = 299792458.0  # m/s, exact
K_B = 1.380649e-23  # J/K, exact


def _at(curve, nm):
    return float(curve[np.flatnonzero(W == nm)[0]])


def _write(tmp_path, text, name="curve.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _fwhm(values):
    """Full width at half maximum of a single-peaked curve on W, crossings linearly interpolated."""
    half = values.max() / 2
    above = np.flatnonzero(values >= half)
    i0, i1 = above[0], above[-1]
    left = W[i0 - 1] + (half - values[i0 - 1]) / (values[i0] - values[i0 - 1])
    right = W[i1] + (values[i1] - half) / (values[i1] - values[i1 + 1])
    return right - left


# -- grid ----------------------------------------------------------------------------------------


def test_grid_is_380_to_780_nm_in_1_nm_steps_and_read_only():
    assert W.dtype == np.float64
    assert W.shape == (401,)
    assert W[0] == 380.0 and W[-1] == 780.0
    np.testing.assert_array_equal(np.diff(W), 1.0)
    with pytest.raises(ValueError, match="read-only"):
        W[0] = 0.0


def test_integrate_trapezoid_and_n_dimensional():
    # integral of 1 over 380-780 nm is 400 nm; of lambda it is (780^2 - 380^2) / 2 (trapezoid is
    # exact for linear functions)
    assert float(integrate(np.ones(N))) == pytest.approx(400.0, rel=1e-15)
    assert float(integrate(W)) == pytest.approx((780**2 - 380**2) / 2, rel=1e-14)
    stack = np.stack([np.ones(N), W, 2 * np.ones(N)]).reshape(3, 1, N)
    out = integrate(stack)
    assert out.shape == (3, 1)
    np.testing.assert_allclose(out[:, 0], [400.0, 232000.0, 800.0], rtol=1e-14)
    np.testing.assert_allclose(out[:, 0], np.trapezoid(stack[:, 0], W), rtol=1e-14)
    with pytest.raises(ParameterError, match=r"401 samples .* got shape \(400,\)"):
        integrate(np.ones(400))


# -- named SPDs ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "table"),
    [
        ("LED-B3", colour.SDS_ILLUMINANTS),
        ("FL2", colour.SDS_ILLUMINANTS),
        ("D65", colour.SDS_ILLUMINANTS),
        ("A", colour.SDS_ILLUMINANTS),
        ("3-LED-1 (457/540/605)", colour.SDS_LIGHT_SOURCES),
    ],
)
def test_named_spd_follows_colour_table_at_its_nodes(name, table):
    values = spectrum(name)
    assert values.shape == (N,) and values.dtype == np.float64
    assert values.min() >= 0 and values.max() == 1.0
    # colour's interpolation (Sprague) passes through the tabulated values, so on the nodes inside
    # 380-780 nm the ratio to the table is the one scale factor of spectrum()
    sd = table[name]
    nodes = sd.wavelengths[(sd.wavelengths >= 380) & (sd.wavelengths <= 780)]
    tab = sd[nodes]
    keep = tab > 1e-6 * tab.max()
    ratio = np.array([_at(values, x) for x in nodes[keep]]) / tab[keep]
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-9)


def test_named_spd_returns_a_fresh_array():
    a = spectrum("D65")
    a[:] = 0
    assert spectrum("D65").max() == 1.0


def test_unknown_name_lists_close_matches_and_where_the_names_are():
    with pytest.raises(ParameterError, match=r"'LED-B9'.*close matches: .*'LED-B3'") as info:
        spectrum("LED-B9")
    assert "colour.SDS_ILLUMINANTS and colour.SDS_LIGHT_SOURCES" in str(info.value)
    with pytest.raises(ParameterError, match=r'for a file write \{"csv": "lamp.csv"\}'):
        spectrum("lamp.csv")


def test_wrong_spec_type_and_keys():
    with pytest.raises(ParameterError, match=r"must be a name or a mapping, got 3000.*cct_k"):
        spectrum(3000)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"unknown keys \['cct', 'colour'\]; valid forms"):
        spectrum({"cct": 3000, "colour": "red"})
    with pytest.raises(ParameterError, match=r"keys \['peak_nm'\] do not match one form"):
        spectrum({"peak_nm": 625})
    with pytest.raises(ParameterError, match=r"keys \['cct_k', 'csv'\] do not match one form"):
        spectrum({"cct_k": 3000, "csv": "x.csv"})


# -- blackbody -----------------------------------------------------------------------------------


@pytest.mark.parametrize("cct", [1000.0, 2856.0, 6500.0, 20000.0])
def test_blackbody_follows_planck_law(cct):
    values = spectrum({"cct_k": cct})
    # Planck: L ~ lambda^-5 / (exp(c2 / (lambda T)) - 1). colour uses c2 = 0.014388 m K, the
    # value fixed by ITS-90; h c / k = 0.0143877688 m K would move the shape by up to 3e-4
    # relative at 1000 K (c2 / (lambda T) spans 18-38 over the grid, times 1.6e-5)
    lam = W * 1e-9
    planck = lam**-5 / np.expm1(0.014388 / (lam * cct))
    np.testing.assert_allclose(values, planck / planck.max(), rtol=1e-12)
    exact = lam**-5 / np.expm1(H * C / (lam * K_B * cct))
    np.testing.assert_allclose(values, exact / exact.max(), rtol=5e-4)
    assert values.max() == 1.0


def test_blackbody_efficacy_matches_colour():
    # colour.luminous_efficacy = 683 * integral(S V) / integral(S) over the SD's wavelengths
    for cct in (2000.0, 2856.0, 5000.0):
        values = spectrum({"cct_k": cct})
        sd = colour.sd_blackbody(cct, colour.SpectralShape(380, 780, 1))
        ours = luminance_per_unit(values) / radiance_per_unit(values)
        assert ours == pytest.approx(colour.luminous_efficacy(sd), rel=1e-12)
    # a hotter body (below ~6000 K) puts more of its 380-780 nm power near 555 nm
    eff = [luminance_per_unit(s) / radiance_per_unit(s) for s in map(spectrum, _ccts())]
    assert eff == sorted(eff)


def _ccts():
    return [{"cct_k": t} for t in (1000.0, 2000.0, 3000.0, 4000.0)]


@pytest.mark.parametrize("cct", [500, 30000, -1, float("nan"), "hot"])
def test_blackbody_temperature_out_of_range(cct):
    with pytest.raises(ParameterError, match=r"cct_k must be"):
        spectrum({"cct_k": cct})


# -- single LED ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("peak", "fwhm"), [(625.0, 20.0), (590.0, 15.0), (555.0, 25.0), (625.0, 25.0), (460.0, 18.0)]
)
def test_single_led_peak_and_fwhm(peak, fwhm):
    values = spectrum({"peak_nm": peak, "fwhm_nm": fwhm})
    assert W[np.argmax(values)] == peak
    assert values.max() == 1.0
    assert _fwhm(values) == pytest.approx(fwhm, abs=1.0)


def test_single_led_is_colours_ohno_shape_with_the_mapped_width():
    # colour's half_spectral_width D: S = (g + 2 g^5) / 3, g = exp(-((l - p) / D)^2); for this D
    # the FWHM is 0.92182 D, so fwhm 20 nm means D = 21.696 nm
    d = 20.0 / 0.9218231196498204
    sd = colour.sd_single_led(625, colour.SpectralShape(380, 780, 1), half_spectral_width=d)
    np.testing.assert_allclose(spectrum({"peak_nm": 625, "fwhm_nm": 20}), sd.values, rtol=1e-12)
    # colour's parameter taken as the FWHM would give a curve 8 % too narrow
    narrow = colour.sd_single_led(625, colour.SpectralShape(380, 780, 1), half_spectral_width=20)
    assert _fwhm(narrow.values) == pytest.approx(20.0 * 0.92182, abs=0.1)


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ({"peak_nm": 625, "fwhm_nm": 0}, r"fwhm_nm must be in \(0, 300\], got 0"),
        ({"peak_nm": 625, "fwhm_nm": 400}, r"fwhm_nm must be in \(0, 300\], got 400"),
        ({"peak_nm": 250, "fwhm_nm": 20}, r"peak_nm must be in \[300, 1100\], got 250"),
        ({"peak_nm": float("inf"), "fwhm_nm": 20}, r"peak_nm must be a finite number"),
    ],
)
def test_single_led_errors(spec, message):
    with pytest.raises(ParameterError, match=message):
        spectrum(spec)


# -- CSV -----------------------------------------------------------------------------------------


def test_csv_spectrum_header_comments_blank_lines_and_interpolation(tmp_path):
    _write(
        tmp_path,
        "wavelength_nm,value\n"
        "# measured with a spectroradiometer\n"
        "\n"
        "500, 0\n"
        "510, 2  # peak\n"
        "520, 1\n"
        "530, 1\n"
        "540, 0\n",
        name="lamp.csv",
    )
    values = spectrum({"csv": "lamp.csv"}, base=tmp_path)
    # scaled to a maximum of 1: the samples become 0, 1, 0.5, 0.5, 0; linear in between; 0 outside
    assert _at(values, 510) == 1.0
    assert _at(values, 505) == pytest.approx(0.5)
    assert _at(values, 515) == pytest.approx(0.75)
    assert _at(values, 525) == pytest.approx(0.5)
    assert _at(values, 499) == 0.0 and _at(values, 541) == 0.0
    # an absolute path ignores base
    again = spectrum({"csv": str(tmp_path / "lamp.csv")}, base=tmp_path / "elsewhere")
    np.testing.assert_array_equal(values, again)


def test_csv_without_header(tmp_path):
    _write(tmp_path, "\n".join(f"{x},{x - 400}" for x in range(400, 800, 50)))
    values = spectrum({"csv": "curve.csv"}, base=tmp_path)
    assert _at(values, 750) == 1.0  # samples 400..750 nm, value 0..350
    assert _at(values, 575) == pytest.approx(175 / 350)
    assert _at(values, 751) == 0.0


@pytest.mark.parametrize(
    ("body", "line", "message"),
    [
        ("wl,v\n500,1\n510,x\n520,1\n530,1\n540,1\n", 3, r"must be numbers"),
        ("500,1\n510,1\n520,1\nwl,v\n530,1\n540,1\n", 4, r"must be numbers"),
        ("500,1\n510,1\n510,1\n520,1\n530,1\n", 3, r"strictly increasing, got 510.0 after 510"),
        ("500,1\n510,1\n505,1\n520,1\n530,1\n", 3, r"strictly increasing, got 505.0 after 510"),
        ("500,1\n510,-0.5\n520,1\n530,1\n540,1\n", 2, r"must be >= 0, got -0.5"),
        ("290,1\n510,1\n520,1\n530,1\n540,1\n", 1, r"wavelength_nm must be in \[300, 1100\]"),
        ("500,1\n510,1\n520,1\n530,1\n1200,1\n", 5, r"wavelength_nm must be in \[300, 1100\]"),
        ("500,1\n510,nan\n520,1\n530,1\n540,1\n", 2, r"values must be finite"),
        ("500,1\n510,1,3\n520,1\n530,1\n540,1\n", 2, r"expected two columns"),
        ("500,1\n510\n520,1\n530,1\n540,1\n", 2, r"expected two columns"),
    ],
)
def test_csv_errors_name_file_and_line(tmp_path, body, line, message):
    path = _write(tmp_path, body)
    with pytest.raises(ParameterError, match=re.escape(f"{path}, line {line}: ") + ".*" + message):
        spectrum({"csv": "curve.csv"}, base=tmp_path)


def test_csv_too_few_samples_names_the_file(tmp_path):
    path = _write(tmp_path, "wl,v\n500,1\n510,1\n")
    with pytest.raises(ParameterError, match=re.escape(f"{path}: needs at least 3 samples, got 2")):
        spectrum({"csv": "curve.csv"}, base=tmp_path)


def test_csv_of_three_rows_is_a_triangle(tmp_path):
    """Three rows are the smallest curve with a peak (the README's minimum): a triangle, read by
    linear interpolation, 0 outside 500-600 nm, 1 at 550 nm, 0.5 at 525 and 575 nm."""
    _write(tmp_path, "wl,v\n500,0\n550,1\n600,0\n")
    got = spectrum({"csv": "curve.csv"}, base=tmp_path)
    assert got[W == 550][0] == 1.0
    assert got[W == 525][0] == pytest.approx(0.5) and got[W == 575][0] == pytest.approx(0.5)
    assert np.all(got[(W < 500) | (W > 600)] == 0)


def test_csv_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match=r"missing.csv: cannot read the spectral radiance CSV"):
        spectrum({"csv": "missing.csv"}, base=tmp_path)
    with pytest.raises(ParameterError, match=r"spectrum\['csv'\] must be a file path, got 3"):
        spectrum({"csv": 3})


# -- photometry ----------------------------------------------------------------------------------


def test_luminance_matches_colour_luminous_flux():
    # colour.luminous_flux = 683 * trapezoid(S V) over the SD's wavelengths, V the CIE 1924 curve
    for spec in ("D65", "FL2", {"peak_nm": 590, "fwhm_nm": 18}):
        values = spectrum(spec)
        sd = colour.SpectralDistribution(values, W)
        assert luminance_per_unit(values) == pytest.approx(colour.luminous_flux(sd), rel=1e-12)


def test_narrow_555_nm_led_of_1_w_is_683_cd():
    # V(555 nm) = 1 and K_m = 683 lm/W: 1 W/(sr m^2) of 555 nm light is 683 cd/m^2; a 3 nm wide
    # LED sees V within 0.9995 of 1 over its width (V(553) = 0.9991, V(557) = 0.9990)
    led = normalise(spectrum({"peak_nm": 555, "fwhm_nm": 3}), radiance_w_sr_m2=1.0)
    assert radiance_per_unit(led) == pytest.approx(1.0, rel=1e-12)
    assert luminance_per_unit(led) == pytest.approx(683.0, rel=2e-3)
    assert luminance_per_unit(led) < 683.0


@pytest.mark.parametrize("target", [1e-3, 1.0, 250.0, 1e5])
def test_normalise_to_luminance(target):
    for spec in ("LED-B3", {"cct_k": 2856}, {"peak_nm": 625, "fwhm_nm": 20}):
        out = normalise(spectrum(spec), luminance_cd_m2=target)
        assert luminance_per_unit(out) == pytest.approx(target, rel=1e-12)
        np.testing.assert_allclose(out / out.max(), spectrum(spec), rtol=1e-12)


def test_normalise_to_radiance():
    out = normalise(spectrum("A"), radiance_w_sr_m2=2.5)
    assert radiance_per_unit(out) == pytest.approx(2.5, rel=1e-12)


def test_normalise_needs_exactly_one_positive_target():
    spd = spectrum("D65")
    with pytest.raises(ParameterError, match="exactly one of luminance_cd_m2 or radiance_w_sr_m2"):
        normalise(spd)
    with pytest.raises(ParameterError, match="exactly one of luminance_cd_m2 or radiance_w_sr_m2"):
        normalise(spd, luminance_cd_m2=1.0, radiance_w_sr_m2=1.0)
    with pytest.raises(ParameterError, match=r"luminance_cd_m2 must be > 0, got 0"):
        normalise(spd, luminance_cd_m2=0)
    with pytest.raises(ParameterError, match=r"radiance_w_sr_m2 must be a finite number"):
        normalise(spd, radiance_w_sr_m2=float("nan"))


def test_infrared_only_spd_cannot_take_a_luminance(tmp_path):
    _write(tmp_path, "wavelength_nm,value\n800,0\n850,1\n900,0.5\n950,0.2\n1000,0\n")
    ir = spectrum({"csv": "curve.csv"}, base=tmp_path)
    np.testing.assert_array_equal(ir, 0.0)  # nothing of it lies on 380-780 nm
    with pytest.raises(ParameterError, match=r"zero luminance on 380-780 nm.*infrared-only"):
        normalise(ir, luminance_cd_m2=100.0)
    with pytest.raises(ParameterError, match=r"zero radiance on 380-780 nm"):
        normalise(ir, radiance_w_sr_m2=1.0)


@pytest.mark.parametrize("func", [luminance_per_unit, radiance_per_unit])
def test_photometry_refuses_bad_spds(func):
    bad = np.ones(N)
    bad[10] = np.nan
    with pytest.raises(ParameterError, match=r"spd must be finite, got nan at 390 nm"):
        func(bad)
    bad[10] = -1.0
    with pytest.raises(ParameterError, match=r"spd must be >= 0, got -1.0 at 390 nm"):
        func(bad)
    with pytest.raises(ParameterError, match=r"spd must have shape \(401,\).*got \(2, 401\)"):
        func(np.ones((2, N)))
    with pytest.raises(ParameterError, match="spd must be an array of numbers"):
        func("bright")


# -- filters -------------------------------------------------------------------------------------


def test_channel_kinds_are_the_documented_letters():
    assert tuple(CHANNEL_KINDS) == ("R", "G", "B", "C", "Y", "M", "T", "I")
    with pytest.raises(TypeError):
        CHANNEL_KINDS["X"] = "x"  # type: ignore[index]


@pytest.mark.parametrize("kind", list(CHANNEL_KINDS))
def test_filters_are_transmittances(kind):
    t = filter_transmittance(kind)
    assert t.shape == (N,) and t.dtype == np.float64
    assert np.all(t >= 0) and np.all(t <= 1)


def test_filter_peaks_and_bands_where_documented():
    t = {k: filter_transmittance(k) for k in CHANNEL_KINDS}
    assert W[np.argmax(t["B"])] == 460 and t["B"].max() == pytest.approx(0.9, abs=1e-6)
    assert W[np.argmax(t["G"])] == 535 and t["G"].max() == pytest.approx(0.9, abs=1e-6)
    assert 615 <= W[np.argmax(t["R"])] <= 625  # long pass from 590 nm times the IR cut
    assert _at(t["R"], 590) == pytest.approx(0.45, abs=0.01)  # half the 0.9 peak at its edge
    # complementary filters: pass their two primaries, block the third
    assert _at(t["Y"], 450) < 0.05 and _at(t["Y"], 535) > 0.8 and _at(t["Y"], 620) > 0.8
    assert _at(t["M"], 540) < 0.1 and _at(t["M"], 460) > 0.8 and _at(t["M"], 620) > 0.8
    assert _at(t["T"], 620) < 0.05 and _at(t["T"], 460) > 0.8 and _at(t["T"], 535) > 0.8
    # a red traffic LED (625 nm) reaches R far more than G or B
    assert _at(t["R"], 625) > 10 * max(_at(t["G"], 625), _at(t["B"], 625))


def test_ir_cut_and_near_infrared_channel():
    clear = filter_transmittance("C")
    assert _at(clear, 650) == pytest.approx(0.5, abs=1e-12)  # IR cut: 50 % at 650 nm
    assert _at(clear, 550) > 0.99 and _at(clear, 700) < 0.01
    far = [850.0, 940.0]
    np.testing.assert_array_equal(filter_transmittance("I", wavelengths_nm=far), 1.0)
    for kind in "RGBCYMT":
        assert np.all(filter_transmittance(kind, wavelengths_nm=far) < 1e-6)
    np.testing.assert_array_equal(filter_transmittance("I"), 1.0)


def test_filter_unknown_kind_and_bad_wavelengths():
    with pytest.raises(ParameterError, match=r"channel kind 'X' is invalid, it must be one of"):
        filter_transmittance("X")
    with pytest.raises(ParameterError, match=r"wavelengths_nm must be finite"):
        filter_transmittance("R", wavelengths_nm=[500.0, np.nan])
    with pytest.raises(ParameterError, match=r"wavelengths_nm must be a non-empty 1-D array"):
        filter_transmittance("R", wavelengths_nm=[[500.0]])


def test_filter_csv_override_is_used_as_is(tmp_path):
    _write(tmp_path, "wavelength_nm,transmittance\n600,0.2\n650,0.9\n700,1.0\n750,1\n800,0.4\n")
    t = filter_transmittance("R", curve={"csv": "curve.csv"}, base=tmp_path)
    # no IR cut is applied on top of a measured curve
    assert _at(t, 700) == 1.0 and _at(t, 625) == pytest.approx(0.55)
    assert _at(t, 599) == 0.0
    far = filter_transmittance("R", curve={"csv": "curve.csv"}, base=tmp_path, wavelengths_nm=[775])
    assert far[0] == pytest.approx(0.7)


def test_filter_csv_above_one_is_refused_with_file_and_line(tmp_path):
    path = _write(tmp_path, "wl,t\n600,0.2\n650,0.9\n700,1.2\n750,1\n800,0.4\n")
    with pytest.raises(
        ParameterError, match=re.escape(f"{path}, line 4: transmittance must be <= 1, got 1.2")
    ):
        filter_transmittance("R", curve={"csv": "curve.csv"}, base=tmp_path)
    with pytest.raises(ParameterError, match=r'curve must be \{"csv": "file.csv"\}'):
        filter_transmittance("R", curve="curve.csv")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r'curve must be \{"csv": "file.csv"\}, got keys'):
        filter_transmittance("R", curve={"csv": "curve.csv", "scale": 2})


# -- quantum efficiency --------------------------------------------------------------------------


def test_default_qe_shape():
    # filters.py: 0.65 exp(-(l - 575)^2 / (2 140^2)): 65 % at 575 nm, 30 % at 400, 22 % at 780
    qe = quantum_efficiency()
    assert qe.shape == (N,) and np.all(qe > 0) and np.all(qe <= 1)
    assert W[np.argmax(qe)] == 575 and qe.max() == pytest.approx(0.65)
    assert 0.6 <= qe.max() <= 0.7
    assert _at(qe, 400) == pytest.approx(0.30, abs=0.01)
    assert 0.2 <= _at(qe, 780) <= 0.3
    assert np.all(np.diff(qe[W <= 575]) > 0) and np.all(np.diff(qe[W >= 575]) < 0)
    assert quantum_efficiency(wavelengths_nm=[1100.0])[0] < 1e-3  # silicon is blind beyond 1.1 um


def test_qe_csv_and_errors(tmp_path):
    _write(tmp_path, "400,0.3\n500,0.5\n600,0.6\n700,0.4\n800,0.2\n")
    qe = quantum_efficiency({"csv": "curve.csv"}, base=tmp_path)
    assert _at(qe, 550) == pytest.approx(0.55) and _at(qe, 390) == 0.0
    path = _write(tmp_path, "400,0.3\n500,1.5\n600,0.6\n700,0.4\n800,0.2\n", name="bad.csv")
    with pytest.raises(
        ParameterError, match=re.escape(f"{path}, line 2: quantum efficiency must be <= 1")
    ):
        quantum_efficiency({"csv": "bad.csv"}, base=tmp_path)
    with pytest.raises(ParameterError, match=r"quantum_efficiency 'germanium' is invalid"):
        quantum_efficiency("germanium")


# -- channel weights -----------------------------------------------------------------------------


def _colour_weight(spd, filt, qe, *, pitch_um, f_number, transmittance):
    """The camera equation evaluated with colour-science SDs and numpy.trapezoid."""
    sd = (
        colour.SpectralDistribution(spd, W)
        * colour.SpectralDistribution(filt, W)
        * colour.SpectralDistribution(qe, W)
    )
    photons = sd.values * (sd.wavelengths * 1e-9) / (H * C)
    integral = np.trapezoid(photons, sd.wavelengths)
    return math.pi * transmittance / (4 * f_number**2) * (pitch_um * 1e-6) ** 2 * integral


def test_channel_weights_match_colour_integration():
    # same grid, same trapezoid: agreement to rounding, rtol 1e-12
    spds = np.stack(
        [
            normalise(spectrum("D65"), luminance_cd_m2=1000.0),
            normalise(spectrum({"peak_nm": 625, "fwhm_nm": 20}), luminance_cd_m2=300.0),
            normalise(spectrum("FL2"), radiance_w_sr_m2=2.0),
        ]
    )
    kinds = "RGBC"
    filters = np.stack([filter_transmittance(k) for k in kinds])
    qe = quantum_efficiency()
    opts = {"f_number": 1.8, "transmittance": 0.9}
    got = channel_weights(spds, filters, qe, pixel_pitch_um=4.2, **opts)
    assert got.shape == (3, 4)
    for s in range(3):
        for k in range(4):
            want = _colour_weight(spds[s], filters[k], qe, pitch_um=4.2, **opts)
            assert got[s, k] == pytest.approx(want, rel=1e-12)


def test_channel_weights_hand_check_equal_energy_white():
    """1000 cd/m^2 equal-energy white, f/2, T = 1, 3 um pixel, QE 0.6 flat.

    Hand computation: integral of V over 380-780 nm = 106.857 nm (CIE 1924 table), so the
    flat spectral radiance is L = 1000 / (683 * 106.857) = 1.37018e-2 W/(sr m^2 nm). Photon
    radiance: L * integral(lambda / (h c)) dlambda = L * 1e-9 m/nm * (780^2 - 380^2) / 2 nm^2
    (= 232000 nm^2) / (h c = 1.98645e-25 J m) = 1.60025e19 photons/(s sr m^2) (equivalently
    L * 400 nm = 5.4807 W/(sr m^2) at the mean photon energy h c / 580 nm = 3.4249e-19 J).
    Camera equation: pi / (4 * 2^2) = 0.19635 sr -> 3.14208e18 photons/(s m^2); pixel area
    9e-12 m^2 -> 2.82787e7 photons/s; QE 0.6 -> 1.6967e7 electrons/s.

    With the clear filter "C" (IR cut, 50 % at 650 nm), roughly the photons below 650 nm:
    (650^2 - 380^2) / (780^2 - 380^2) = 0.59935 of that, 1.0169e7 electrons/s.
    """
    white = normalise(np.ones(N), luminance_cd_m2=1000.0)
    filters = np.stack([np.ones(N), filter_transmittance("C")])
    w = channel_weights(white[None], filters, np.full(N, 0.6), pixel_pitch_um=3.0, f_number=2.0)
    assert w[0, 0] == pytest.approx(1.6967e7, rel=0.01)
    assert w[0, 1] == pytest.approx(1.0169e7, rel=0.02)


def test_channel_weights_hand_check_555_nm_photons_per_lumen():
    """1000 cd/m^2 of 555 nm light at f/2, 3 um pixel, QE 0.6, no filter.

    1 lm at 555 nm is 1/683 W; a 555 nm photon carries h c / 555 nm = 3.5793e-19 J, so
    1 lm = 4.0906e15 photons/s. 1000 cd/m^2 -> 4.0906e18 photons/(s sr m^2); times
    pi / 16 sr * 9e-12 m^2 * 0.6 = 1.0603e-12 -> 4.3374e6 electrons/s (a 3 nm wide LED: its mean
    V is 0.9995, so 0.05 % more radiance for the same luminance).
    """
    led = normalise(spectrum({"peak_nm": 555, "fwhm_nm": 3}), luminance_cd_m2=1000.0)
    w = channel_weights(led[None], np.ones((1, N)), np.full(N, 0.6), pixel_pitch_um=3.0, f_number=2)
    assert w[0, 0] == pytest.approx(4.3374e6, rel=0.005)


def test_channel_weights_scale_with_optics():
    spd = normalise(spectrum("D65"), luminance_cd_m2=100.0)[None]
    f = np.ones((1, N))
    qe = quantum_efficiency()
    base = channel_weights(spd, f, qe, pixel_pitch_um=3.0, f_number=2.0)
    # pitch^2, 1 / N^2, T
    both = channel_weights(spd, f, qe, pixel_pitch_um=6.0, f_number=4.0, transmittance=0.5)
    assert both[0, 0] == pytest.approx(base[0, 0] * 4 / 4 * 0.5, rel=1e-12)


def test_channel_weights_n_dimensional():
    spds = np.stack([spectrum(s) for s in ("A", "D65", "FL2", "LED-B3", "LED-B1", "FL11")])
    filters = np.stack([filter_transmittance(k) for k in "RGB"])
    qe = quantum_efficiency()
    flat = channel_weights(spds, filters, qe, pixel_pitch_um=3.0, f_number=2.0)
    grid = channel_weights(spds.reshape(2, 3, N), filters, qe, pixel_pitch_um=3.0, f_number=2.0)
    assert grid.shape == (2, 3, 3)
    np.testing.assert_allclose(grid.reshape(6, 3), flat, rtol=1e-14)
    one = channel_weights(spds[0], filters, qe, pixel_pitch_um=3.0, f_number=2.0)
    assert one.shape == (3,)
    np.testing.assert_allclose(one, flat[0], rtol=1e-14)


@settings(max_examples=40, deadline=None)
@given(
    a=st.floats(0, 1e3, allow_nan=False),
    b=st.floats(0, 1e3, allow_nan=False),
    i=st.integers(0, 3),
    j=st.integers(0, 3),
)
def test_channel_weights_are_linear_in_the_spectrum(a, b, i, j):
    names = ("A", "FL2", "LED-B3", "D65")
    s1, s2 = spectrum(names[i]), spectrum(names[j])
    filters = np.stack([filter_transmittance(k) for k in "RGBI"])
    qe = quantum_efficiency()
    kw = {"pixel_pitch_um": 2.1, "f_number": 1.6}
    lhs = channel_weights(a * s1 + b * s2, filters, qe, **kw)
    rhs = a * channel_weights(s1, filters, qe, **kw) + b * channel_weights(s2, filters, qe, **kw)
    np.testing.assert_allclose(lhs, rhs, rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"pixel_pitch_um": 0.0}, r"pixel_pitch_um must be > 0, got 0.0"),
        ({"pixel_pitch_um": float("nan")}, r"pixel_pitch_um must be a finite number"),
        ({"f_number": -2.0}, r"f_number must be > 0, got -2.0"),
        ({"transmittance": 0.0}, r"transmittance must be in \(0, 1\], got 0.0"),
        ({"transmittance": 1.2}, r"transmittance must be in \(0, 1\], got 1.2"),
    ],
)
def test_channel_weights_parameter_errors(kwargs, message):
    opts = {"pixel_pitch_um": 3.0, "f_number": 2.0, **kwargs}
    with pytest.raises(ParameterError, match=message):
        channel_weights(np.ones((1, N)), np.ones((1, N)), np.ones(N), **opts)


def test_channel_weights_array_errors():
    good = {"pixel_pitch_um": 3.0, "f_number": 2.0}
    s, f, q = np.ones((1, N)), np.ones((2, N)), np.full(N, 0.5)
    with pytest.raises(ParameterError, match=r"spds must have shape \(S, 401\).*\(1, 400\)"):
        channel_weights(np.ones((1, 400)), f, q, **good)
    with pytest.raises(ParameterError, match=r"filters must have shape \(K, 401\).*\(401,\)"):
        channel_weights(s, np.ones(N), q, **good)
    with pytest.raises(ParameterError, match=r"qe must have shape \(401,\).*\(1, 401\)"):
        channel_weights(s, f, q[None], **good)
    bad = s.copy()
    bad[0, 5] = np.nan
    with pytest.raises(ParameterError, match=r"spds must be finite and >= 0, got nan.*385 nm"):
        channel_weights(bad, f, q, **good)
    bad[0, 5] = -1.0
    with pytest.raises(ParameterError, match=r"spds must be finite and >= 0, got -1.0"):
        channel_weights(bad, f, q, **good)
    hot = f.copy()
    hot[1, 0] = 1.5
    with pytest.raises(ParameterError, match=r"filters must be finite and in \[0, 1\].*\(1, 0\)"):
        channel_weights(s, hot, q, **good)
    with pytest.raises(ParameterError, match=r"qe must be finite and in \[0, 1\], got inf"):
        channel_weights(s, f, np.full(N, np.inf), **good)
    with pytest.raises(ParameterError, match=r"spds must be an array of numbers"):
        channel_weights([["a"] * N], f, q, **good)


def test_errors_belong_to_the_package_family():
    with pytest.raises(FlickerVideoError):
        spectrum("no such lamp")
    with pytest.raises(ValueError):
        spectrum({"cct_k": 1})
