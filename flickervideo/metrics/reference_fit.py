"""Whether a measurement's references fit its series: FDI's off level, MMP's on level.

Exports :func:`is_off_level` with :func:`fdi_undefined_note`, :func:`on_reference_far` with
:func:`mmp_reference_note`, and :func:`fit_notes` (:class:`FitNotes`), both applied to a
measurement: the one place where ``render`` (``run.json``), ``measure`` (``metrics.json`` and
its notes), the sweeps (through the built-in ``fdi``) and the report pages decide and word
these two cases.

FDI (the seed paper's eq. 2) counts the frames distinguishable from X_ref,off by a Weber test,
(x - X_ref,off) / X_ref,off >= threshold. That presumes X_ref,off is an *off* level of the
light. It is not for a series whose mean over the measured frames is not distinguishable from
it by that same test: x_ref_off > 0 and (mean(x) - x_ref_off) / x_ref_off < threshold. This
covers an off stretch of frames where the lamp is lit, a reference patch as bright as the ROI
and an off reference equal to the signal's mean within the threshold; FDI there would read 0
(the lamp "invisible") for a reason that is the reference's, so it is undefined instead (NaN in
arrays, ``null`` in JSON). A black reference (x_ref_off <= 0) is always an off level.

MMP (eq. 3) counts the frames within delta x X_ref,on of X_ref,on. When the series' mean is
farther than that from X_ref,on, few frames can be, whatever the flicker: MMP is low because of
the reference (the seed paper's finding about the on-level reference: a PWM light's signal
stays well below exposure x its on level). MMP stays defined there; a note says why it is low.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError

if TYPE_CHECKING:
    from .references import Reference

__all__ = [
    "OFF_REFERENCE_HOW",
    "FitNotes",
    "fdi_undefined_note",
    "fit_notes",
    "is_off_level",
    "mmp_reference_note",
    "on_reference_far",
]

#: How to give FDI an off reference that is an off level (the note's advice).
OFF_REFERENCE_HOW = (
    "so is an off stretch where the lamp is lit, or a reference patch as bright as the ROI; give "
    "an off reference where the lamp is off: measure.reference_off_frames over a stretch where "
    "it is off, measure.reference_off_roi naming an off patch, or --reference-off-frames A:B / "
    "--reference-off-roi NAME on measure"
)
#: Series named in a note before "and N more".
_NAMED = 4


def _means(x: npt.ArrayLike) -> npt.NDArray[np.float64]:
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[0] == 0:
        raise ParameterError(f"x must hold at least one frame on axis 0, got shape {arr.shape}")
    return np.asarray(np.mean(arr, axis=0))


def _out(mask: npt.NDArray[np.bool_]) -> Any:
    return bool(mask) if mask.ndim == 0 else mask


def is_off_level(x: npt.ArrayLike, *, x_ref_off: npt.ArrayLike, threshold: float = 0.1) -> Any:
    """Whether X_ref,off is an off level for each series, so that FDI is defined there.

    Parameters
    ----------
    x : (F, ...) array_like
        The measured frames of each series (the frames FDI counts).
    x_ref_off : float or (...) array_like
        X_ref,off, in the unit of ``x``; broadcasts over the series.
    threshold : float
        FDI's Weber threshold (P2020 and the seed paper: 0.1).

    Returns
    -------
    bool or (...) ndarray of bool
        False where x_ref_off > 0 and (mean(x) - x_ref_off) / x_ref_off < threshold (the
        series' mean is not distinguishable from X_ref,off); True elsewhere, always where
        x_ref_off <= 0 (black), and where the mean is not finite (FDI is NaN there anyway).

    Examples
    --------
    >>> is_off_level([[2.0], [2.2]], x_ref_off=2.0, threshold=0.1)  # mean 5 % above it
    array([False])
    >>> bool(is_off_level([0.5, 3.0], x_ref_off=0.5))
    True
    """
    mean = _means(x)
    ref = np.asarray(x_ref_off, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        contrast = (mean - ref) / np.where(ref > 0, ref, 1.0)
        lit = (ref > 0) & (contrast < threshold)
    return _out(np.asarray(~lit))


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


def _named(names: Sequence[str]) -> str:
    shown = ", ".join(repr(n) for n in names[:_NAMED])
    more = len(names) - _NAMED
    return shown + (f" and {more} more" if more > 0 else "")


def fdi_undefined_note(
    series: Sequence[str] | str,
    *,
    reference: str,
    threshold: float,
    how: str = OFF_REFERENCE_HOW,
) -> str:
    """The note for series whose FDI is undefined (:func:`is_off_level` False).

    Parameters
    ----------
    series : sequence of str, or str
        The series' names (ROIs), or a description ("3 of 64 configurations").
    reference : str
        What X_ref,off is (``Reference.source``: "mean of each ROI over frames 0..29").
    threshold : float
        FDI's Weber threshold.
    how : str
        What else is no off level, and how to give one instead (:data:`OFF_REFERENCE_HOW`).
    """
    what = series if isinstance(series, str) else _named(list(series))
    return (
        f"FDI undefined for {what}: X_ref,off ({reference}) is no off level there, the series' "
        f"mean over the measured frames being less than the threshold ({100 * threshold:g} %) "
        f"above it by FDI's own Weber test ((mean - X_ref,off) / X_ref,off < {threshold:g}), "
        f"so FDI cannot tell whether the lamp is seen; {how}"
    )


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
    for j, (n, r) in enumerate(zip(names[:_NAMED], ratios, strict=False)):
        kind = f", {kinds[j]}" if kinds is not None else ""
        parts.append(f"{n!r} (X_ref,on is {r:.3g}x its mean{kind})")
    more = len(names) - _NAMED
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


@dataclass(frozen=True)
class FitNotes:
    """What the references make of a measurement's FDI and MMP.

    ``fdi`` and ``mmp`` hold each series' note (None where there is nothing to say: FDI is
    defined, MMP's reference is within delta of the series' mean); ``notes`` one note per case
    for the measurement, naming every series it concerns.
    """

    fdi: list[str | None]
    mmp: list[str | None]
    notes: list[str]


def fit_notes(
    x: npt.ArrayLike,
    names: Sequence[str],
    *,
    off: Reference | None,
    on: Reference,
    threshold: float,
    delta: float,
    kinds: Sequence[str] | None = None,
) -> FitNotes:
    """The FDI and MMP notes of n series against their references (:class:`FitNotes`).

    Parameters
    ----------
    x : (F, n) array_like
        The measured frames of each series.
    names : sequence of str
        The n series' names.
    off : Reference or None
        X_ref,off (None: FDI is not computed, nothing to say here).
    on : Reference
        X_ref,on.
    threshold, delta : float
        FDI's threshold and MMP's tolerance.
    kinds : sequence of str, optional
        Each series' ``x_ref_on_kind``, named in the MMP notes.
    """
    arr = np.asarray(x, dtype=np.float64).reshape(np.shape(x)[0], -1)
    n = len(names)
    fdi: list[str | None] = [None] * n
    mmp: list[str | None] = [None] * n
    notes = []
    if off is not None:
        defined = np.atleast_1d(is_off_level(arr, x_ref_off=off.values, threshold=threshold))
        lit: list[int] = np.flatnonzero(~defined).tolist()

        def fdi_note(cols: Sequence[int]) -> str:
            return fdi_undefined_note(
                [names[j] for j in cols], reference=off.source, threshold=threshold
            )

        for j in lit:
            fdi[j] = fdi_note([j])
        if lit:
            notes.append(fdi_note(lit))
    ref = np.maximum(np.asarray(on.values, dtype=np.float64).reshape(-1), 0.0)  # as MMP takes it
    far: list[int] = np.flatnonzero(
        np.atleast_1d(on_reference_far(arr, x_ref_on=ref, delta=delta))
    ).tolist()
    mean = arr.mean(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(mean > 0, ref / np.where(mean > 0, mean, 1.0), np.inf)

    def mmp_note(cols: Sequence[int]) -> str:
        return mmp_reference_note(
            [names[j] for j in cols],
            [float(ratio[j]) for j in cols],
            reference=on.source,
            delta=delta,
            kinds=None if kinds is None else [kinds[j] for j in cols],
        )

    for j in far:
        mmp[j] = mmp_note([j])
    if far:
        notes.append(mmp_note(far))
    return FitNotes(fdi, mmp, notes)
