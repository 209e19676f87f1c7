"""Colour-filter transmittances and the silicon quantum efficiency, on the common grid.

Exports :data:`CHANNEL_KINDS`, :func:`filter_transmittance` and :func:`quantum_efficiency`.

Channel kinds
-------------

====  ========================  ===============================================================
kind  name                      representative colour filter (edges at half the peak)
====  ========================  ===============================================================
R     red                       long pass from 590 nm; with the IR cut a band 590-650 nm,
                                maximum near 620 nm
G     green                     Gaussian, peak 535 nm, sigma 40 nm (FWHM 94 nm)
B     blue                      Gaussian, peak 460 nm, sigma 40 nm (FWHM 94 nm)
C     clear                     no colour filter: the IR-cut filter alone
Y     yellow (red + green)      long pass from 500 nm
M     magenta (red + blue)      notch, 1 - 0.95 Gaussian at 540 nm, sigma 35 nm
T     cyan, "turquoise"         short pass up to 575 nm
      (green + blue)
I     near-infrared             clear without the IR-cut filter: transmittance 1
====  ========================  ===============================================================

The dye curves have a peak transmittance of 0.9, a typical value for pigment colour filters;
long and short passes are logistic edges 0.9 / (1 + exp(-s (lambda - lambda_e) / 10 nm)), s = 1
for a long pass and -1 for a short pass, at half the peak at the edge lambda_e (10 %-90 % of the
peak over 44 nm). Every kind except "C" and "I" is multiplied by the IR-cut filter, "C" is the
IR-cut filter, "I" has none. The IR-cut filter is a logistic short pass, 1 in the pass band,
50 % at 650 nm, slope 8 nm (10 %-90 % over 632-668 nm).

These curves are **representative smooth shapes, not a specific sensor's data**: they put the
channels where Bayer and RCCB/RYYCy sensors put them, so that the relative response of channels to
red, amber and white lights is plausible. For a real camera give measured curves
(``curve={"csv": path}``): a measured curve is the whole stack (colour filter, IR cut, cover
glass) and is used as it is.

Quantum efficiency
------------------
The default ``"silicon"`` curve is the shape of a front-side-illuminated CMOS pixel,
QE(lambda) = 0.65 exp(-(lambda - 575 nm)^2 / (2 (140 nm)^2)): 65 % at 575 nm, 30 % at 400 nm,
22 % at 780 nm (9 % at 850 nm). Fill factor and microlens gain are part of it (the QE is per
pixel area). It is a representative shape, not a measured device.

All curves are sampled on :data:`~flickervideo.spectral.WAVELENGTHS_NM` unless other wavelengths
are asked for (``wavelengths_nm``, e.g. to look at the near-infrared beyond 780 nm).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import show, validate_choice
from ..errors import ParameterError
from ._curves import check_wavelengths, csv_curve
from .grid import FloatArray

__all__ = ["CHANNEL_KINDS", "QE_MODELS", "filter_transmittance", "quantum_efficiency"]

CHANNEL_KINDS: Mapping[str, str] = MappingProxyType(
    {
        "R": "red",
        "G": "green",
        "B": "blue",
        "C": "clear (no colour filter, behind the IR-cut filter)",
        "Y": "yellow (red + green)",
        "M": "magenta (red + blue)",
        "T": 'cyan, "turquoise" (green + blue)',
        "I": "near-infrared (clear without the IR-cut filter)",
    }
)
"""Single-letter channel kinds and what they are (see the module docstring for the curves)."""

QE_MODELS: tuple[str, ...] = ("silicon",)
"""Names of the built-in quantum-efficiency curves."""

_DYE_PEAK = 0.9
_EDGE_NM = 10.0
_IR_CUT_50_NM = 650.0
_IR_CUT_SLOPE_NM = 8.0


def filter_transmittance(
    kind: str,
    *,
    curve: Mapping[str, Any] | None = None,
    base: str | os.PathLike[str] = Path("."),
    wavelengths_nm: npt.ArrayLike | None = None,
) -> FloatArray:
    """Transmittance of a pixel's filter stack (colour filter and IR cut).

    Parameters
    ----------
    kind : str
        A key of :data:`CHANNEL_KINDS`.
    curve : mapping, optional
        ``{"csv": path}``: a measured transmittance of the whole stack (two columns
        wavelength_nm, transmittance in [0, 1]; the rules of
        :func:`~flickervideo.spectral.spectrum`), used instead of the representative curve.
    base : path-like
        Folder that a relative CSV path is taken from.
    wavelengths_nm : (M,) array_like, nm, optional
        Where to evaluate the curve. Default: the grid, M = N.

    Returns
    -------
    (M,) ndarray
        Transmittance in [0, 1] (a CSV curve is 0 outside its range).
    """
    validate_choice("channel kind", kind, CHANNEL_KINDS)
    wl = check_wavelengths("wavelengths_nm", wavelengths_nm)
    if curve is not None:
        if not isinstance(curve, Mapping):
            raise ParameterError(f'curve must be {{"csv": "file.csv"}}, got {show(curve)}')
        return csv_curve("curve", curve, wl, base=base, what="transmittance", max_value=1.0)
    if kind == "I":
        return np.ones_like(wl)
    ir_cut = _logistic(-(wl - _IR_CUT_50_NM) / _IR_CUT_SLOPE_NM)
    if kind == "C":
        return ir_cut
    dye = {
        "R": lambda: _logistic((wl - 590.0) / _EDGE_NM),
        "G": lambda: _gaussian(wl, 535.0, 40.0),
        "B": lambda: _gaussian(wl, 460.0, 40.0),
        "Y": lambda: _logistic((wl - 500.0) / _EDGE_NM),
        "M": lambda: 1.0 - 0.95 * _gaussian(wl, 540.0, 35.0),
        "T": lambda: _logistic(-(wl - 575.0) / _EDGE_NM),
    }[kind]()
    return _DYE_PEAK * dye * ir_cut


def quantum_efficiency(
    spec: str | Mapping[str, Any] = "silicon",
    *,
    base: str | os.PathLike[str] = Path("."),
    wavelengths_nm: npt.ArrayLike | None = None,
) -> FloatArray:
    """Quantum efficiency of the pixel, electrons per incident photon.

    Parameters
    ----------
    spec : str or mapping
        ``"silicon"`` (the default curve of the module docstring: 0.65 at 575 nm, Gaussian with
        sigma 140 nm) or ``{"csv": path}`` (two columns wavelength_nm, QE in [0, 1]).
    base, wavelengths_nm
        As :func:`filter_transmittance`.

    Returns
    -------
    (M,) ndarray
        QE in [0, 1], fill factor and microlenses included.
    """
    wl = check_wavelengths("wavelengths_nm", wavelengths_nm)
    if isinstance(spec, Mapping):
        return csv_curve(
            "quantum_efficiency", spec, wl, base=base, what="quantum efficiency", max_value=1.0
        )
    validate_choice("quantum_efficiency", spec, QE_MODELS)
    return 0.65 * _gaussian(wl, 575.0, 140.0)


def _logistic(x: FloatArray) -> FloatArray:
    """1 / (1 + exp(-x)), without overflow for large |x|."""
    return np.asarray(0.5 * (1.0 + np.tanh(0.5 * x)), dtype=np.float64)


def _gaussian(wl: FloatArray, centre_nm: float, sigma_nm: float) -> FloatArray:
    return np.asarray(np.exp(-0.5 * ((wl - centre_nm) / sigma_nm) ** 2), dtype=np.float64)
