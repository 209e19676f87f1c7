"""Curves given as CSV files (wavelength_nm, value), checked and put on a wavelength grid.

Private helpers shared by :mod:`~flickervideo.spectral.spd` and
:mod:`~flickervideo.spectral.filters`: :func:`read_csv_curve` reads and checks a two-column
file with errors that name the file and the line; :func:`csv_curve` resolves the ``{"csv": path}``
form against a base folder and interpolates linearly onto the requested wavelengths, 0 outside
the file's range; :func:`check_wavelengths` validates a query wavelength array.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import show
from .._csv import read_number_rows
from ..errors import ParameterError
from .grid import WAVELENGTHS_NM

__all__ = ["check_wavelengths", "csv_curve", "read_csv_curve"]

FloatArray = npt.NDArray[np.float64]

# Linear interpolation needs 2 samples; 3 is the least that describes a curve with a peak (a
# band-pass filter, an emission line rising and falling), the smallest file the README promises.
MIN_SAMPLES = 3
RANGE_NM = (300.0, 1100.0)


def read_csv_curve(
    path: str | os.PathLike[str], *, what: str, max_value: float | None = None
) -> tuple[FloatArray, FloatArray]:
    """Read a curve from a CSV file with two columns: wavelength in nm, value.

    A first content row that is not numeric is a header; ``#`` starts a comment (whole line or
    the rest of a line); blank lines are skipped. Refused, naming the file and the line:
    non-numeric or non-finite cells, a row without exactly two cells, wavelengths that are not
    strictly increasing or lie outside 300-1100 nm, negative values, values above ``max_value``.
    Fewer than 3 samples are refused naming the file.

    Parameters
    ----------
    path : path-like
        The CSV file.
    what : str
        What the values are, for messages (e.g. ``"spectral radiance"``, ``"transmittance"``).
    max_value : float, optional
        Largest value allowed (1 for a transmittance or a quantum efficiency).

    Returns
    -------
    wavelengths_nm, values : (M,) ndarray
        The samples, M >= 3.
    """
    name = os.fspath(path)
    lo, hi = RANGE_NM
    wl: list[float] = []
    val: list[float] = []
    rows = read_number_rows(
        name, what=what, columns=("wavelength_nm", what), increasing="wavelength_nm"
    )
    for lineno, (x, y) in rows:
        if not lo <= x <= hi:
            raise ParameterError(
                f"{name}, line {lineno}: wavelength_nm must be in [{lo:g}, {hi:g}], got {show(x)}"
            )
        if y < 0:
            raise ParameterError(f"{name}, line {lineno}: {what} must be >= 0, got {show(y)}")
        if max_value is not None and y > max_value:
            raise ParameterError(
                f"{name}, line {lineno}: {what} must be <= {max_value:g}, got {show(y)}"
            )
        wl.append(x)
        val.append(y)
    if len(wl) < MIN_SAMPLES:
        raise ParameterError(f"{name}: needs at least {MIN_SAMPLES} samples, got {len(wl)}")
    return np.asarray(wl, dtype=np.float64), np.asarray(val, dtype=np.float64)


def csv_curve(
    param: str,
    spec: Mapping[str, Any],
    wavelengths_nm: FloatArray,
    *,
    base: str | os.PathLike[str],
    what: str,
    max_value: float | None = None,
) -> FloatArray:
    """The ``{"csv": path}`` form: read the file (relative to ``base``), interpolate onto a grid.

    Linear interpolation between the samples, 0 outside the file's wavelength range.
    """
    extra = sorted(set(spec) - {"csv"}, key=str)
    if extra or "csv" not in spec:
        raise ParameterError(
            f'{param} must be {{"csv": "file.csv"}}, got keys {show(sorted(spec, key=str))}'
        )
    file = spec["csv"]
    if not isinstance(file, str | os.PathLike):
        raise ParameterError(f"{param}['csv'] must be a file path, got {show(file)}")
    x, y = read_csv_curve(Path(base) / file, what=what, max_value=max_value)
    return np.interp(wavelengths_nm, x, y, left=0.0, right=0.0)


def check_wavelengths(name: str, wavelengths_nm: npt.ArrayLike | None) -> FloatArray:
    """Return the query wavelengths as a 1-D float64 array; ``None`` gives the common grid."""
    if wavelengths_nm is None:
        return WAVELENGTHS_NM
    try:
        arr = np.asarray(wavelengths_nm, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be numbers, got {show(wavelengths_nm)}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError(f"{name} must be a non-empty 1-D array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParameterError(f"{name} must be finite, got {show(wavelengths_nm)}")
    return arr
