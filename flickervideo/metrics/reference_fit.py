"""Whether a measurement's references fit its series: FDI's off level, MMP's on level.

Exports :func:`off_level_cases` (:func:`off_level_cases_from` for a series known by its mean
and maximum, :func:`is_off_level` for the verdict alone, :func:`is_not_dark` and
:func:`light_steady` for the facts a light model gives) with :func:`fdi_undefined_note`, and
:func:`fit_notes` (:class:`FitNotes`), which applies them and MMP's
(:func:`~flickervideo.metrics.mmp_reference.on_reference_far`) to a measurement: the one place
where ``render`` (``run.json``), ``measure`` (``metrics.json`` and its notes), the sweeps
(through the built-in ``fdi``) and the report pages decide and word these cases.

FDI (the seed paper's eq. 2) counts the frames distinguishable from X_ref,off by a Weber test,
(x - X_ref,off) / X_ref,off >= threshold. That presumes X_ref,off is an *off* level of the
light. It is not one for a series, and FDI is undefined there (NaN in arrays, ``null`` in
JSON) with a note saying which case holds and how to give an off reference, where

- (A) ``not_dark``: X_ref,off is brighter by more than the threshold than the series with every
  source at its lowest level, x_ref_off > (1 + threshold) x x_dark, and the series' mean is not
  distinguishable from it ((mean - x_ref_off) / x_ref_off < threshold): the off stretch or patch
  was taken while the lamp was lit. A reference above black but far below the lamp (an ambient
  patch beside a headlamp whose off state is black) is an off level: the lamp's frames are told
  from it. Only a light model knows x_dark (a render's ground truth); in a sweep X_ref,off is
  the model's off level itself, so this never holds there;
- (B) no frame is distinguishable from X_ref,off (FDI would read 0), the series' mean is within
  the threshold of it (|mean - x_ref_off| <= threshold x x_ref_off), and nothing says that the
  lamp has a darker state: with a light model the ROI's light is steady (``steady``: its
  maximum equals its minimum, a constant lamp), without one nothing is known
  (``cannot_tell``: the video cannot tell a lamp that never lit from a reference that is not
  dark).

A lamp that has an off state and reads as off in every frame against a genuine off reference
keeps FDI 0: that is the lamp vanishing (a short HDR exposure that misses every pulse). The
facts beside the frames are tri-state per series: True, False, or unknown (None, NaN).

MMP's part, whether X_ref,on holds MMP down, is :mod:`~flickervideo.metrics.mmp_reference`'s
(:func:`on_reference_far`, :func:`mmp_reference_note`); :func:`fit_notes` words both.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from .mmp_reference import NAMED, mmp_reference_note, on_reference_far

if TYPE_CHECKING:
    from .references import Reference

__all__ = [
    "OFF_LEVEL_CASES",
    "OFF_REFERENCE_HOW",
    "FitNotes",
    "fdi_undefined_note",
    "fit_notes",
    "is_not_dark",
    "is_off_level",
    "light_steady",
    "off_level_cases",
    "off_level_cases_from",
]

#: How to give FDI an off reference that is an off level (the notes' advice).
OFF_REFERENCE_HOW = (
    "give an off reference where the lamp is off: measure.reference_off_frames over a stretch "
    "where it is off, measure.reference_off_roi naming an off patch, or --reference-off-frames "
    "A:B / --reference-off-roi NAME on measure"
)
#: Why X_ref,off is no off level for a series, by the code :func:`off_level_cases` gives it
#: (1, 2, 3; 0 is an off level): (A), (B) with a light model, (B) without one.
OFF_LEVEL_CASES = ("not_dark", "steady", "cannot_tell")


def _means(x: npt.ArrayLike) -> npt.NDArray[np.float64]:
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[0] == 0:
        raise ParameterError(f"x must hold at least one frame on axis 0, got shape {arr.shape}")
    return np.asarray(np.mean(arr, axis=0))


def _out(mask: npt.NDArray[Any]) -> Any:
    return mask.item() if mask.ndim == 0 else mask


def _tristate(v: Any) -> npt.NDArray[np.float64]:
    """True/False/unknown as 1.0/0.0/NaN: None, or an array_like of bool and None (or NaN)."""
    if v is None:
        return np.asarray(np.nan)
    arr = np.asarray(v)
    if arr.dtype != object:
        return arr.astype(np.float64)
    flat = [np.nan if e is None else float(e) for e in arr.reshape(-1)]
    return np.asarray(flat, dtype=np.float64).reshape(arr.shape)


def is_not_dark(x_ref_off: npt.ArrayLike, *, x_dark: npt.ArrayLike, threshold: float) -> Any:
    """Case (A): X_ref,off brighter than the series with every source at its lowest level.

    Parameters
    ----------
    x_ref_off : float or (...) array_like
        X_ref,off, in the unit of ``x_dark``.
    x_dark : float or (...) array_like
        The ROI's exact signal with each source (the background included) at its minimum
        level: exposure x the sum over sources of its mean weight in the ROI x its minimum (a
        render's :func:`~flickervideo.render.dark.dark_signals`, which keeps a blink's envelope).
    threshold : float
        FDI's Weber threshold.

    Returns
    -------
    bool or (...) ndarray of bool
        x_ref_off > (1 + threshold) x x_dark (False where either is not finite).

    Examples
    --------
    >>> is_not_dark(3.3, x_dark=2.75, threshold=0.1)  # the README's example scene
    True
    """
    ref = np.asarray(x_ref_off, dtype=np.float64)
    dark = np.asarray(x_dark, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        return _out(np.asarray(ref > (1.0 + threshold) * dark))


def light_steady(minimum: npt.ArrayLike, maximum: npt.ArrayLike) -> Any:
    """Whether each light is steady, its maximum equal to its minimum (no darker state).

    Parameters
    ----------
    minimum, maximum : float or (...) array_like
        The light's extremes (level units).

    Returns
    -------
    bool or (...) ndarray of bool
    """
    return _out(np.asarray(np.asarray(maximum, np.float64) == np.asarray(minimum, np.float64)))


def off_level_cases_from(
    mean: npt.ArrayLike,
    maximum: npt.ArrayLike,
    *,
    x_ref_off: npt.ArrayLike,
    threshold: float = 0.1,
    not_dark: Any = None,
    steady: Any = None,
) -> Any:
    """:func:`off_level_cases` of series known by their mean and maximum (a limit over phase).

    No frame is distinguishable from X_ref,off exactly when the brightest is not, by FDI's own
    test (the Weber contrast is monotonic in x; with X_ref,off <= 0 a frame counts when x > 0).
    """
    mu = np.asarray(mean, dtype=np.float64)
    top = np.asarray(maximum, dtype=np.float64)
    ref = np.maximum(np.asarray(x_ref_off, dtype=np.float64), 0.0)  # as FDI takes it
    with np.errstate(invalid="ignore", divide="ignore"):
        safe = np.where(ref > 0, ref, 1.0)
        seen = np.where(ref > 0, (top - ref) / safe >= threshold, top > 0)
        mean_seen = np.where(ref > 0, (mu - ref) / safe >= threshold, mu > 0)
        near = np.abs(mu - ref) <= threshold * ref
    dark, still = _tristate(not_dark), _tristate(steady)
    # (A) needs both: brighter than the ROI's darkest state, and as bright as the series on
    # average (a reference above black but far below the lamp, as an ambient patch, is an off
    # level: the lamp's frames are told from it)
    a = (dark == 1.0) & ~mean_seen
    b = ~seen & near & (still != 0.0) & np.isfinite(top)
    cases = np.where(a, 1, np.where(b, np.where(still == 1.0, 2, 3), 0))
    return _out(np.asarray(cases, dtype=np.int8))


def off_level_cases(
    x: npt.ArrayLike,
    *,
    x_ref_off: npt.ArrayLike,
    threshold: float = 0.1,
    not_dark: Any = None,
    steady: Any = None,
) -> Any:
    """Whether X_ref,off is an off level for each series, and if not, which case holds.

    Parameters
    ----------
    x : (F, ...) array_like
        The measured frames of each series (the frames FDI counts).
    x_ref_off : float or (...) array_like
        X_ref,off, in the unit of ``x`` (taken as FDI takes it: below 0 as 0); broadcasts.
    threshold : float
        FDI's Weber threshold (P2020 and the seed paper: 0.1).
    not_dark : None, bool or (...) array_like of bool and None
        Case (A)'s verdict per series (:func:`is_not_dark`, known only with the light model;
        None: unknown).
    steady : None, bool or (...) array_like of bool and None
        Whether the ROI's light is steady (:func:`light_steady`; None: no light model).

    Returns
    -------
    int or (...) ndarray of int8
        0 where X_ref,off is an off level (FDI defined); else 1 + the index of the case in
        :data:`OFF_LEVEL_CASES`: 1 (A) ``not_dark``; 2 (B) ``steady``; 3 (B) ``cannot_tell``.
        A series holding NaN is 0 unless (A) holds (FDI is NaN there anyway).

    Examples
    --------
    >>> int(off_level_cases([3.3, 3.3], x_ref_off=3.3, threshold=0.1, not_dark=True))
    1
    >>> int(off_level_cases([2.75, 2.75], x_ref_off=2.75, steady=False))  # a vanished lamp
    0
    >>> int(off_level_cases([2.75, 2.75], x_ref_off=2.75))  # another camera's video
    3
    """
    arr = np.asarray(x, dtype=np.float64)
    return off_level_cases_from(
        _means(arr),
        np.max(arr, axis=0),
        x_ref_off=x_ref_off,
        threshold=threshold,
        not_dark=not_dark,
        steady=steady,
    )


def is_off_level(
    x: npt.ArrayLike,
    *,
    x_ref_off: npt.ArrayLike,
    threshold: float = 0.1,
    not_dark: Any = None,
    steady: Any = None,
) -> Any:
    """Whether X_ref,off is an off level for each series, so that FDI is defined there.

    :func:`off_level_cases` == 0, with the same parameters.

    Examples
    --------
    >>> is_off_level([[2.0], [2.05]], x_ref_off=2.0, threshold=0.1)  # nothing known: (B)
    array([False])
    >>> bool(is_off_level([0.5, 3.0], x_ref_off=0.5))
    True
    """
    cases = off_level_cases(
        x, x_ref_off=x_ref_off, threshold=threshold, not_dark=not_dark, steady=steady
    )
    return _out(np.asarray(np.asarray(cases) == 0))


def _named(names: Sequence[str]) -> str:
    shown = ", ".join(repr(n) for n in names[:NAMED])
    more = len(names) - NAMED
    return shown + (f" and {more} more" if more > 0 else "")


def fdi_undefined_note(
    series: Sequence[str] | str,
    *,
    reference: str,
    threshold: float,
    case: str,
    how: str = OFF_REFERENCE_HOW,
) -> str:
    """The note for series whose FDI is undefined, by the case (:data:`OFF_LEVEL_CASES`).

    Parameters
    ----------
    series : sequence of str, or str
        The series' names (ROIs), or a description ("3 of 64 configurations").
    reference : str
        What X_ref,off is (``Reference.source``: "mean of each ROI over frames 0..29").
    threshold : float
        FDI's Weber threshold.
    case : str
        ``not_dark`` (A), ``steady`` (B with a light model) or ``cannot_tell`` (B without).
    how : str
        How to give an off reference instead (:data:`OFF_REFERENCE_HOW`).
    """
    if case not in OFF_LEVEL_CASES:
        raise ParameterError(f"case must be one of {', '.join(OFF_LEVEL_CASES)}, got {case!r}")
    what = series if isinstance(series, str) else _named(list(series))
    pct = f"{100 * threshold:g} %"
    if case == "not_dark":
        why = (
            f"it is more than the threshold ({pct}) brighter than the series with every light "
            f"at its lowest level (X_ref,off > (1 + {threshold:g}) x x_dark, the ROI's exact "
            "signal with each source at its minimum) and the series' mean is within the "
            "threshold above it, so the off stretch or patch was taken while the lamp was lit"
        )
    else:
        seen = (
            f"no frame is distinguishable from it by FDI's Weber test ((x - X_ref,off) / "
            f"X_ref,off < {threshold:g}: FDI would read 0) and the series' mean is within the "
            f"threshold ({pct}) of it"
        )
        why = (
            f"{seen}, and the ROI's light is steady (its maximum equals its minimum: it has no "
            "darker state), so X_ref,off is that light's own level"
            if case == "steady"
            else f"{seen}, and nothing is known of the lamp: this video cannot tell a lamp that "
            "never lit from a reference that is not dark"
        )
    return f"FDI undefined for {what}: X_ref,off ({reference}) is no off level there: {why}; {how}"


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
    not_dark: Any = None,
    steady: Any = None,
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
    not_dark, steady : optional
        What the light model says of each series (:func:`off_level_cases`), as the built-in
        ``fdi`` was given them.
    """
    arr = np.asarray(x, dtype=np.float64).reshape(np.shape(x)[0], -1)
    n = len(names)
    fdi: list[str | None] = [None] * n
    mmp: list[str | None] = [None] * n
    notes = []
    if off is not None:
        found = off_level_cases(
            arr, x_ref_off=off.values, threshold=threshold, not_dark=not_dark, steady=steady
        )
        cases = np.broadcast_to(found, (n,))
        for code, case in enumerate(OFF_LEVEL_CASES, start=1):
            cols: list[int] = np.flatnonzero(cases == code).tolist()

            def note(which: Sequence[int], case: str = case) -> str:
                what = [names[j] for j in which]
                return fdi_undefined_note(what, reference=off.source, threshold=threshold,
                                          case=case)  # fmt: skip

            for j in cols:
                fdi[j] = note([j])
            if cols:
                notes.append(note(cols))
    notes += _mmp_notes(arr, names, mmp, on=on, delta=delta, kinds=kinds)
    return FitNotes(fdi, mmp, notes)


def _mmp_notes(
    arr: npt.NDArray[np.float64],
    names: Sequence[str],
    mmp: list[str | None],
    *,
    on: Reference,
    delta: float,
    kinds: Sequence[str] | None,
) -> list[str]:
    """Fill ``mmp`` with each far series' note (:func:`on_reference_far`); the one note, or none."""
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
    return [mmp_note(far)] if far else []
