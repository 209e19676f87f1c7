"""Whether MMP's X_ref,on holds it down: :func:`on_reference_far` and :func:`mmp_reference_note`.

MMP (the seed paper's eq. 3) counts the frames within delta x X_ref,on of X_ref,on. When the
series' mean is farther than that from X_ref,on, few frames can be, whatever the flicker: MMP
is low because of the reference (the seed paper's finding about the on-level reference: a PWM
light's signal stays well below exposure x its on level). MMP stays defined there; a note says
why it is low (:func:`~flickervideo.metrics.fit_notes` applies both to a measurement).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError

__all__ = ["NAMED", "mmp_reference_note", "on_reference_far"]

#: Series named in a note before "and N more".
NAMED = 4


def _means(x: npt.ArrayLike) -> npt.NDArray[np.float64]:
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[0] == 0:
        raise ParameterError(f"x must hold at least one frame on axis 0, got shape {arr.shape}")
    return np.asarray(np.mean(arr, axis=0))


def _out(mask: npt.NDArray[np.bool_]) -> Any:
    return bool(mask) if mask.ndim == 0 else mask


def on_reference_far(x: npt.ArrayLike, *, x_ref_on: npt.ArrayLike, delta: float = 0.1) -> Any:
    """Whether each series' mean is farther than delta x X_ref,on from X_ref,on.

    There MMP (the fraction of frames within delta x X_ref,on of it) is low because of the
    reference, not the flicker (:func:`mmp_reference_note` says so).

    Parameters
    ----------
    x : (F, ...) array_like
        The measured frames of each series.
    x_ref_on : float or (...) array_like
        X_ref,on, in the unit of ``x``; broadcasts over the series.
    delta : float
        MMP's relative tolerance (the seed paper: 0.1).

    Returns
    -------
    bool or (...) ndarray of bool
        |mean(x) - x_ref_on| > delta x x_ref_on (False where either is not finite).

    Examples
    --------
    >>> bool(on_reference_far([5.0, 6.0], x_ref_on=8.25, delta=0.1))  # mean 5.5
    True
    """
    mean = _means(x)
    ref = np.asarray(x_ref_on, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        return _out(np.asarray(np.abs(mean - ref) > delta * ref))


def mmp_reference_note(
    series: Sequence[str],
    ratios: Sequence[float],
    *,
    reference: str,
    delta: float,
    kinds: Sequence[str] | None = None,
) -> str:
    """The note for series whose MMP is low because of X_ref,on (:func:`on_reference_far`).

    Parameters
    ----------
    series : sequence of str
        The series' names (ROIs).
    ratios : sequence of float
        X_ref,on over each series' mean over the measured frames.
    reference : str
        What X_ref,on is (``Reference.source``).
    delta : float
        MMP's tolerance.
    kinds : sequence of str, optional
        Each series' ``x_ref_on_kind`` (``on_level_patch``, ``frames A:B``, ...).
    """
    names = list(series)
    parts = []
    for j, (n, r) in enumerate(zip(names[:NAMED], ratios, strict=False)):
        kind = f", {kinds[j]}" if kinds is not None else ""
        parts.append(f"{n!r} (X_ref,on is {r:.3g}x its mean{kind})")
    more = len(names) - NAMED
    what = ", ".join(parts) + (f" and {more} more" if more > 0 else "")
    paper = (
        "the seed paper's finding about the on-level reference (a PWM lamp's signal stays "
        "below exposure x its on level): "
        if any(r > 1 for r in ratios)
        else ""
    )
    return (
        f"MMP is low because of X_ref,on, not the flicker, for {what}: X_ref,on ({reference}) "
        f"is farther than delta ({100 * delta:g} %) from the series' mean, and MMP counts the "
        f"frames within delta x X_ref,on of X_ref,on; {paper}a DC-equivalent reference or the "
        f"segment mean measures the flicker instead; see README, 'Which X_ref,on'"
    )
