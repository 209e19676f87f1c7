"""The IEEE P2020 flicker metrics FMI, FDI and MMP (the seed paper's eqs. 1-3).

Exports :func:`fmi`, :func:`fdi` and :func:`mmp`. Signals are arrays with frames on axis 0; every
function broadcasts over the other axes (ROIs, CFA planes, configurations) and returns one value
per series, a fraction in [0, 1] (the paper prints FMI as 100x). A series holding NaN or inf gives
NaN: its metric cannot be decided.

References
----------
Wittpahl, Braun, Deegan: *An analytic-numerical image flicker study to test novel flicker
metrics*, eq. 1 (FMI, Michelson contrast), eq. 2 (FDI, Weber contrast against the "off"
reference) and eq. 3 (MMP, the fraction of frames within delta of the "on" reference).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_non_negative
from ..errors import ParameterError

__all__ = ["fdi", "fmi", "mmp"]


def _signal(x: npt.ArrayLike) -> npt.NDArray[np.float64]:
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"x must be an array of signal values, got {x!r}") from None
    if arr.ndim == 0 or arr.shape[0] == 0:
        raise ParameterError(f"x must hold at least one frame on axis 0, got shape {arr.shape}")
    return arr


def _reference(name: str, ref: npt.ArrayLike, shape: tuple[int, ...]) -> npt.NDArray[np.float64]:
    try:
        arr = np.asarray(ref, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number or an array, got {ref!r}") from None
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ParameterError(f"{name} must be finite and >= 0, got {ref!r}")
    try:
        return np.broadcast_to(arr, shape)
    except ValueError:
        raise ParameterError(
            f"{name} of shape {arr.shape} does not broadcast against the series shape {shape}"
        ) from None


def _finish(frac: npt.NDArray[np.float64], x: npt.NDArray[np.float64]) -> Any:
    out = np.where(np.all(np.isfinite(x), axis=0), frac, np.nan)
    return out[()] if out.ndim == 0 else out


def fmi(x: npt.ArrayLike) -> Any:
    """Flicker modulation index, (max - min) / (max + min) over the frames (eq. 1).

    Parameters
    ----------
    x : (F, ...) array_like
        Signal per frame (any unit with a true zero: au, electrons, DN above black).

    Returns
    -------
    float or (...) ndarray
        FMI as a fraction; 0 for a steady or an all-zero series.

    Examples
    --------
    >>> float(fmi([1.0, 3.0, 2.0]))
    0.5
    """
    arr = _signal(x)
    hi, lo = np.max(arr, axis=0), np.min(arr, axis=0)
    den = hi + lo
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(den != 0, (hi - lo) / np.where(den != 0, den, 1.0), 0.0)
    return _finish(out, arr)


def fdi(x: npt.ArrayLike, *, x_ref_off: npt.ArrayLike, threshold: float = 0.1) -> Any:
    """Flicker detection index: the fraction of frames distinguishable from "off" (eq. 2).

    A frame counts when its Weber contrast against the off reference reaches the threshold,
    (x - x_ref_off) / x_ref_off >= threshold. With ``x_ref_off = 0`` every frame with x > 0 is
    distinguishable (the limit of the Weber contrast), never a NaN.

    This is the paper's equation for any reference. Whether ``x_ref_off`` is an off level for
    the series at all is not its business: the built-in ``fdi`` metric (which ``render``,
    ``measure`` and the sweeps call) gives NaN where it is no off level: brighter than the
    series with every light at its lowest level, or a level no frame leaves where nothing says
    the lamp has a darker state (:func:`~flickervideo.metrics.reference_fit.off_level_cases`),
    where this gives a number (often 0).

    Parameters
    ----------
    x : (F, ...) array_like
        Signal per frame.
    x_ref_off : float or (...) array_like
        The "off" (background) reference level, in the unit of ``x``, >= 0; broadcasts over the
        series.
    threshold : float
        Weber contrast threshold, >= 0 (P2020 and the paper use 0.1).

    Returns
    -------
    float or (...) ndarray
        FDI as a fraction of frames in [0, 1].

    Examples
    --------
    >>> float(fdi([1.0, 1.05, 1.2, 2.0], x_ref_off=1.0, threshold=0.1))
    0.5
    """
    arr = _signal(x)
    thr = check_non_negative("threshold", threshold)
    ref = _reference("x_ref_off", x_ref_off, arr.shape[1:])
    with np.errstate(invalid="ignore"):
        c = arr - ref
        if np.all(ref > 0):  # the usual case, without the zero-reference limit's selects
            c /= ref
            hit = c >= thr
        else:
            c /= np.where(ref > 0, ref, 1.0)
            hit = np.where(ref > 0, c >= thr, arr > 0)
    return _finish(np.count_nonzero(hit, axis=0) / hit.shape[0], arr)


def mmp(x: npt.ArrayLike, *, x_ref_on: npt.ArrayLike, delta: float = 0.1) -> Any:
    """Modulation mitigation probability: the fraction of frames near the "on" reference (eq. 3).

    A frame counts when |x - x_ref_on| <= delta * x_ref_on. Which reference is used decides what
    the number means; see :mod:`flickervideo.metrics.references` for the choices.

    Parameters
    ----------
    x : (F, ...) array_like
        Signal per frame.
    x_ref_on : float or (...) array_like
        The expected ("on") level, in the unit of ``x``, >= 0; broadcasts over the series.
    delta : float
        Relative tolerance, >= 0 (the paper uses 0.1).

    Returns
    -------
    float or (...) ndarray
        MMP as a fraction of frames in [0, 1].

    Examples
    --------
    >>> float(mmp([0.85, 1.0, 1.1, 1.3], x_ref_on=1.0, delta=0.1))
    0.5
    """
    arr = _signal(x)
    d = check_non_negative("delta", delta)
    ref = _reference("x_ref_on", x_ref_on, arr.shape[1:])
    with np.errstate(invalid="ignore"):
        dev = arr - ref
        np.abs(dev, out=dev)
        hit = dev <= d * ref
    return _finish(np.count_nonzero(hit, axis=0) / hit.shape[0], arr)
