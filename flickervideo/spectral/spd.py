"""Spectral power distributions of lights on the common grid, and their photometry.

Exports :func:`spectrum`, a relative spectral radiance on
:data:`~flickervideo.spectral.WAVELENGTHS_NM` from a name, a blackbody temperature, a single-LED
description or a CSV file (the forms are listed in :data:`SPECTRUM_FORMS`); the photometric and
radiometric integrals :func:`luminance_per_unit` and :func:`radiance_per_unit`; and
:func:`normalise`, which scales an SPD to a given luminance or integrated radiance.

Models
------
- **Named SPDs** are colour-science's tables ``colour.SDS_ILLUMINANTS`` (CIE illuminants A, D65,
  FL1-FL12, FL3.x, HP1-HP5, LED-B1 ... LED-V2, ISO 7589) and ``colour.SDS_LIGHT_SOURCES``
  (measured lamps and LEDs, e.g. ``"3-LED-1 (457/540/605)"``), tabulated at 2, 5 or 10 nm and
  interpolated to 1 nm as CIE 167:2005 recommends: Sprague (1880) quintic interpolation for
  uniformly spaced data (``colour.SpragueInterpolator``; cubic spline otherwise), which passes
  through the tabulated values; the result is clipped at 0 (Sprague can ring below 0 next to
  narrow lines) and is 0 outside the table's range. colour's tables carry a
  ``LinearInterpolator`` that ``SpectralDistribution.interpolate`` would keep by default, so the
  interpolator is named explicitly.
- **Blackbody**: Planck's law, ``colour.sd_blackbody``.
- **Single LED**: the Ohno (2005) model as implemented by ``colour.sd_single_led``:
  S = (g + 2 g^5) / 3 with g = exp(-((lambda - lambda_0) / D)^2). colour calls D the "half
  spectral width", but D is neither the full nor the half width at half maximum: S = 1/2 where
  g + 2 g^5 = 3/2, i.e. g* = 0.80861, so FWHM = 2 D sqrt(-ln g*) = 0.92182 D. :func:`spectrum`
  takes the FWHM and passes D = fwhm_nm / 0.92182 to colour (the keyword is
  ``half_spectral_width`` since colour-science 0.4.4; before, it was called ``fwhm`` for the same
  D, which was no more the FWHM then than now). Typical automotive LEDs: red
  (traffic lights, tail lights) 625 nm, amber 590 nm, FWHM 15-25 nm.
- **CSV**: a measured curve, interpolated linearly onto the grid, 0 outside its range.
- **Photometry**: the luminance of a spectral radiance L_e(lambda) in W/(sr m^2 nm) is
  L_v = K_m * integral(L_e V dlambda) in cd/m^2, K_m = 683 lm/W, with V the CIE 1924 photopic
  luminous efficiency function (``colour.colorimetry.SDS_LEFS_PHOTOPIC["CIE 1924 Photopic
  Standard Observer"]``, tabulated at 1 nm, so it is read on the grid without interpolation).
  Integrals are trapezoidal on the grid (380-780 nm).

References
----------
CIE 018:2019, *The basis of physical photometry* (V(lambda) of 1924, K_m = 683 lm/W).
CIE 167:2005, *Recommended practice for tabulating spectral data for use in colour
computations* (Sprague interpolation of uniformly tabulated data).
Y. Ohno, *Spectral design considerations for white LED color rendering*, Optical Engineering
44(11), 111302 (2005). colour-science 0.4, ``colour.colorimetry.generation`` and
``colour.colorimetry.blackbody``.
"""

from __future__ import annotations

import difflib
import functools
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_interval, check_positive, show
from ..errors import ParameterError
from ._curves import csv_curve
from .grid import _END_NM, _START_NM, _STEP_NM, WAVELENGTHS_NM, FloatArray, integrate

__all__ = [
    "K_M_LM_W",
    "SPECTRUM_FORMS",
    "SpectrumSpec",
    "luminance_per_unit",
    "normalise",
    "radiance_per_unit",
    "spectrum",
]

SpectrumSpec = str | Mapping[str, Any]
"""What :func:`spectrum` accepts: a name or one of the mappings of :data:`SPECTRUM_FORMS`."""

K_M_LM_W = 683.0
"""Maximum luminous efficacy of photopic vision K_m, lm/W (CIE)."""

SPECTRUM_FORMS: tuple[str, ...] = (
    '"<name>" (a key of colour.SDS_ILLUMINANTS or colour.SDS_LIGHT_SOURCES)',
    '{"cct_k": T} (Planck blackbody, 500 < T < 30000 K)',
    '{"peak_nm": p, "fwhm_nm": w} (single LED, Ohno 2005)',
    '{"csv": "file.csv"} (two columns wavelength_nm, value)',
)
"""The forms of a spectrum specification, as listed in error messages."""

_FORM_KEYS: tuple[frozenset[str], ...] = (
    frozenset({"cct_k"}),
    frozenset({"peak_nm", "fwhm_nm"}),
    frozenset({"csv"}),
)
_KNOWN_KEYS = frozenset().union(*_FORM_KEYS)

_V_NAME = "CIE 1924 Photopic Standard Observer"


def _colour() -> Any:
    """colour-science, imported on first use (it takes seconds to import)."""
    import colour

    return colour


def _shape() -> Any:
    c = _colour()
    return c.SpectralShape(_START_NM, _END_NM, _STEP_NM)


def _named_tables() -> tuple[tuple[str, Any], ...]:
    c = _colour()
    return (
        ("colour.SDS_ILLUMINANTS", c.SDS_ILLUMINANTS),
        ("colour.SDS_LIGHT_SOURCES", c.SDS_LIGHT_SOURCES),
    )


def _ohno_fwhm_per_width() -> float:
    """FWHM / D of the Ohno (2005) shape (g + 2 g^5) / 3, g = exp(-(x / D)^2): 0.92182."""
    lo, hi = 0.5, 1.0  # g + 2 g^5 rises from 0.5625 to 3 on this interval; solve it = 3/2
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid + 2.0 * mid**5 < 1.5 else (lo, mid)
    return 2.0 * math.sqrt(-math.log(0.5 * (lo + hi)))


_OHNO_FWHM_PER_WIDTH = _ohno_fwhm_per_width()


def spectrum(spec: SpectrumSpec, *, base: str | os.PathLike[str] = Path(".")) -> FloatArray:
    """Relative spectral radiance of a light on the common grid.

    Parameters
    ----------
    spec : str or mapping
        One of :data:`SPECTRUM_FORMS`:

        - a colour-science SPD name, e.g. ``"D65"``, ``"A"``, ``"FL2"``, ``"LED-B3"`` (keys of
          ``colour.SDS_ILLUMINANTS``) or ``"3-LED-1 (457/540/605)"`` (``colour.SDS_LIGHT_SOURCES``);
        - ``{"cct_k": T}``: a Planck blackbody, T in (500, 30000) K;
        - ``{"peak_nm": p, "fwhm_nm": w}``: a single LED (Ohno 2005) peaking at p nm, p in
          [300, 1100], with full width at half maximum w nm, w in (0, 300];
        - ``{"csv": path}``: a measured curve, two columns (wavelength_nm, value), header row
          optional, ``#`` comments, at least 3 samples, wavelengths strictly increasing in
          300-1100 nm, values >= 0; linear interpolation, 0 outside the file's range.
    base : path-like
        Folder that a relative CSV path is taken from (the scene file's folder).

    Returns
    -------
    (N,) ndarray, relative W/(sr m^2 nm)
        The SPD on :data:`~flickervideo.spectral.WAVELENGTHS_NM`, >= 0, scaled to a maximum
        of 1 (all zeros if the curve has no power on the grid, e.g. an infrared-only CSV); use
        :func:`normalise` for an absolute scale.

    Raises
    ------
    ParameterError
        Unknown name (with close matches), unknown or incomplete keys, values out of range,
        CSV content errors (with file and line).
    InputError
        The CSV file cannot be read.
    """
    if isinstance(spec, str):
        values = _named(spec).copy()
    elif isinstance(spec, Mapping):
        values = _from_mapping(spec, base)
    else:
        raise ParameterError(
            f"spectrum must be a name or a mapping, got {show(spec)}; valid forms: "
            + "; ".join(SPECTRUM_FORMS)
        )
    np.clip(values, 0.0, None, out=values)
    peak = float(values.max())
    if peak > 0:
        values /= peak
    return values


def luminance_per_unit(spd: npt.ArrayLike) -> float:
    """Luminance of a spectral radiance: K_m * integral(spd * V) dlambda over the grid.

    Parameters
    ----------
    spd : (N,) array_like, W/(sr m^2 nm)
        Spectral radiance on :data:`~flickervideo.spectral.WAVELENGTHS_NM`, finite, >= 0.

    Returns
    -------
    float, cd/m^2
        The luminance, with K_m = 683 lm/W and the CIE 1924 photopic V(lambda).
    """
    arr = _check_spd(spd)
    return K_M_LM_W * float(integrate(arr * _photopic_v()))


def radiance_per_unit(spd: npt.ArrayLike) -> float:
    """Integrated radiance of a spectral radiance, W/(sr m^2): integral(spd) dlambda.

    ``spd`` as :func:`luminance_per_unit`; the integral runs over the grid (380-780 nm).
    """
    return float(integrate(_check_spd(spd)))


def normalise(
    spd: npt.ArrayLike,
    *,
    luminance_cd_m2: float | None = None,
    radiance_w_sr_m2: float | None = None,
) -> FloatArray:
    """Scale an SPD to a luminance or to an integrated radiance.

    Parameters
    ----------
    spd : (N,) array_like, relative W/(sr m^2 nm)
        Spectral radiance on the grid, finite, >= 0.
    luminance_cd_m2 : float, optional
        Target luminance, cd/m^2, > 0.
    radiance_w_sr_m2 : float, optional
        Target radiance integrated over 380-780 nm, W/(sr m^2), > 0. Give exactly one of the two.

    Returns
    -------
    (N,) ndarray, W/(sr m^2 nm)
        ``spd`` times the factor that gives it the target.

    Raises
    ------
    ParameterError
        Neither or both targets, a target <= 0, or an SPD whose luminance (radiance) on the grid
        is zero, e.g. an infrared-only curve with a luminance target.
    """
    arr = _check_spd(spd)
    if (luminance_cd_m2 is None) == (radiance_w_sr_m2 is None):
        raise ParameterError(
            "give exactly one of luminance_cd_m2 or radiance_w_sr_m2, got "
            f"luminance_cd_m2={show(luminance_cd_m2)}, radiance_w_sr_m2={show(radiance_w_sr_m2)}"
        )
    value: float | None
    if luminance_cd_m2 is not None:
        name, value, have = "luminance_cd_m2", luminance_cd_m2, luminance_per_unit(arr)
        why = "zero luminance on 380-780 nm (no visible power, e.g. an infrared-only curve)"
    else:
        name, value, have = "radiance_w_sr_m2", radiance_w_sr_m2, radiance_per_unit(arr)
        why = "zero radiance on 380-780 nm"
    target = check_positive(name, value)
    if have <= 0:
        raise ParameterError(f"{name}={show(value)} cannot be reached: the spectrum has {why}")
    return arr * (target / have)


# -- helpers -------------------------------------------------------------------------------------


def _from_mapping(spec: Mapping[str, Any], base: str | os.PathLike[str]) -> FloatArray:
    keys = frozenset(spec)
    unknown = sorted(str(k) for k in keys - _KNOWN_KEYS)
    if unknown:
        raise ParameterError(
            f"spectrum has unknown keys {show(unknown)}; valid forms: " + "; ".join(SPECTRUM_FORMS)
        )
    if keys not in _FORM_KEYS:
        raise ParameterError(
            f"spectrum keys {show(sorted(keys))} do not match one form; valid forms: "
            + "; ".join(SPECTRUM_FORMS)
        )
    if keys == {"cct_k"}:
        cct = check_interval("spectrum cct_k", spec["cct_k"], 500.0, 30000.0)
        return _blackbody(cct)
    if keys == {"peak_nm", "fwhm_nm"}:
        peak = check_interval(
            "spectrum peak_nm", spec["peak_nm"], 300.0, 1100.0, closed_low=True, closed_high=True
        )
        fwhm = check_interval("spectrum fwhm_nm", spec["fwhm_nm"], 0.0, 300.0, closed_high=True)
        return _single_led(peak, fwhm)
    return csv_curve(
        "spectrum", spec, WAVELENGTHS_NM, base=base, what="spectral radiance", max_value=None
    )


def _blackbody(cct_k: float) -> FloatArray:
    sd = _colour().sd_blackbody(cct_k, _shape())
    return np.array(sd.values, dtype=np.float64)


def _single_led(peak_nm: float, fwhm_nm: float) -> FloatArray:
    sd = _colour().sd_single_led(
        peak_nm, _shape(), method="Ohno 2005", half_spectral_width=fwhm_nm / _OHNO_FWHM_PER_WIDTH
    )
    return np.array(sd.values, dtype=np.float64)


@functools.lru_cache(maxsize=64)
def _named(name: str) -> FloatArray:
    for _, table in _named_tables():
        if name in table:
            sd = table[name].copy()
            shape = sd.shape
            if shape.interval != _STEP_NM:
                c = _colour()
                # CIE 167:2005's recommendation, named explicitly: colour's datasets come with
                # a LinearInterpolator, which ``interpolate()`` would otherwise keep
                method = c.SpragueInterpolator if sd.is_uniform() else c.CubicSplineInterpolator
                sd.interpolate(c.SpectralShape(shape.start, shape.end, _STEP_NM), method)
            out = np.interp(WAVELENGTHS_NM, sd.wavelengths, sd.values, left=0.0, right=0.0)
            out.setflags(write=False)
            return out
    raise ParameterError(_unknown_name_message(name))


def _unknown_name_message(name: str) -> str:
    keys = [str(k) for _, table in _named_tables() for k in table]
    by_lower = {k.lower(): k for k in keys}
    close = [by_lower[m] for m in difflib.get_close_matches(name.lower(), by_lower, n=5)]
    hint = f"close matches: {', '.join(repr(c) for c in close)}" if close else "no close match"
    if name.lower().endswith(".csv"):
        hint += f'; for a file write {{"csv": "{name}"}}'
    tables = " and ".join(t for t, _ in _named_tables())
    return (
        f"spectrum {show(name)} is not a known SPD name ({hint}); the names are the keys of "
        f"{tables} (e.g. sorted(colour.SDS_LIGHT_SOURCES))"
    )


@functools.lru_cache(maxsize=1)
def _photopic_v() -> FloatArray:
    """CIE 1924 photopic V(lambda) on the grid, 0 outside its table (360-830 nm).

    Read by ``np.interp`` rather than ``SpectralDistribution.align``, whose default extrapolation
    repeats the end values instead of giving 0 (it matters only if the grid is widened).
    """
    v = _colour().colorimetry.SDS_LEFS_PHOTOPIC[_V_NAME]
    out = np.interp(WAVELENGTHS_NM, v.wavelengths, v.values, left=0.0, right=0.0)
    out.setflags(write=False)
    return out


def _check_spd(spd: npt.ArrayLike) -> FloatArray:
    try:
        arr = np.asarray(spd, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"spd must be an array of numbers, got {spd!r}") from None
    if arr.shape != WAVELENGTHS_NM.shape:
        raise ParameterError(
            f"spd must have shape {WAVELENGTHS_NM.shape} (the grid 380-780 nm), got {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        i = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ParameterError(f"spd must be finite, got {arr[i]!r} at {WAVELENGTHS_NM[i]:g} nm")
    if np.any(arr < 0):
        i = int(np.flatnonzero(arr < 0)[0])
        raise ParameterError(f"spd must be >= 0, got {arr[i]!r} at {WAVELENGTHS_NM[i]:g} nm")
    return arr
