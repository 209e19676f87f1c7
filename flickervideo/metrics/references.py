"""The reference levels the flicker metrics compare against, and the saturation flag.

Exports :data:`MMP_REFERENCES`, :func:`off_level`, :func:`on_level`, :func:`dc_equivalent`,
:func:`segment_mean`, :func:`x_ref_on`, :func:`saturated`, and :class:`Reference` with
:func:`references`, the one place where ``render``, ``measure`` and ``study`` take the
references of a set of series: from stretches of frames, from reference ROIs, from the light
model, or the segment mean; :func:`on_reference_kinds` names each series' X_ref,on by what it
is (an on-level patch, a DC-equivalent patch, another patch, a stretch, the segment mean).

The seed paper's Discussion shows that the MMP result hinges on X_ref,on. The project offers
three references side by side and names the one behind every number:

- ``"on_level"``: exposure x the light's on level, the paper's original choice. A PWM light
  is on only for part of the exposure, so its signal stays far below this (the paper's 70 Hz, 10 %
  example: 8.25 au expected, at most 3.46 au seen) and MMP is 0 unless the duty cycle is high;
- ``"dc_equivalent"``: exposure x the light's time average, what a DC light of the same
  average brightness gives (the paper's proposed fix; on a chart, a DC reference patch);
- ``"segment_mean"``: the mean of the measured frames, the choice of the public beta
  reference implementation; it needs no model of the light.

Signal units here are the paper's arbitrary unit: level x milliseconds.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_positive, show, validate_choice
from ..errors import ParameterError
from ..light.base import Light

__all__ = [
    "MMP_REFERENCES",
    "SAME_LEVEL_RTOL",
    "Reference",
    "References",
    "dc_equivalent",
    "measured_references",
    "off_level",
    "on_level",
    "on_reference_kinds",
    "references",
    "saturated",
    "segment_mean",
    "x_ref_on",
]

#: The on-references for MMP, by name, in the order outputs list them.
MMP_REFERENCES = ("on_level", "dc_equivalent", "segment_mean")


def on_level(light: Light, *, exposure_ms: float) -> float:
    """X_ref,on as the paper first took it: exposure x the light's on (maximum) level, au."""
    return check_positive("exposure_ms", exposure_ms) * light.maximum()


def dc_equivalent(light: Light, *, exposure_ms: float) -> float:
    """X_ref,on as a DC light of the same time average gives it: exposure x mean level, au."""
    return check_positive("exposure_ms", exposure_ms) * light.mean()


def off_level(light: Light, *, exposure_ms: float) -> float:
    """X_ref,off: exposure x the light's off (minimum) level, au (the paper's 0.25 au x 11 ms)."""
    return check_positive("exposure_ms", exposure_ms) * light.minimum()


def segment_mean(x: npt.ArrayLike) -> Any:
    """X_ref,on as the beta reference implementation takes it: the mean of the measured frames.

    Parameters
    ----------
    x : (F, ...) array_like
        Signal per frame.

    Returns
    -------
    float or (...) ndarray
        The mean over axis 0, in the unit of ``x``.
    """
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[0] == 0:
        raise ParameterError(f"x must hold at least one frame on axis 0, got shape {arr.shape}")
    out = np.mean(arr, axis=0)
    return out[()] if np.ndim(out) == 0 else out


def x_ref_on(
    reference: str,
    *,
    x: npt.ArrayLike | None = None,
    light: Light | None = None,
    exposure_ms: float | None = None,
) -> Any:
    """Return X_ref,on by the reference's name (one of :data:`MMP_REFERENCES`).

    ``"on_level"`` and ``"dc_equivalent"`` need ``light`` and ``exposure_ms``; ``"segment_mean"``
    needs the signal ``x``.
    """
    name = validate_choice("reference", reference, MMP_REFERENCES)
    if name == "segment_mean":
        if x is None:
            raise ParameterError("reference 'segment_mean' needs the signal x")
        return segment_mean(x)
    if light is None or exposure_ms is None:
        raise ParameterError(f"reference {name!r} needs the light and exposure_ms")
    if name == "on_level":
        return on_level(light, exposure_ms=exposure_ms)
    return dc_equivalent(light, exposure_ms=exposure_ms)


def saturated(x: npt.ArrayLike, *, level: float) -> Any:
    """Flag series that reach the saturation level (full well or ADC maximum) in any frame.

    A saturated series is clipped, so its flicker metrics understate the light's modulation.

    Parameters
    ----------
    x : (F, ...) array_like
        Signal per frame.
    level : float
        Saturation level in the unit of ``x``; ``inf`` never saturates.

    Returns
    -------
    bool or (...) ndarray of bool
    """
    try:
        lv = float(level)
    except (TypeError, ValueError):
        lv = float("nan")
    if np.isnan(lv):
        raise ParameterError(f"level must be a number or inf, got {show(level)}")
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[0] == 0:
        raise ParameterError(f"x must hold at least one frame on axis 0, got shape {arr.shape}")
    out = np.any(arr >= lv, axis=0)
    return bool(out) if np.ndim(out) == 0 else out


@dataclass(frozen=True)
class Reference:
    """A reference level per series, what it is, and how it was taken.

    ``kind`` is ``"frames"`` (a stretch of frames of each series), ``"roi"`` (a reference
    series over the measured frames), ``"segment_mean"`` (each series over the measured frames)
    or the name of a model reference (``"off_level"``, ``"on_level"``, ``"dc_equivalent"``);
    ``source`` says it in words, for outputs; ``label`` names it as ``x_ref_on_kind`` does
    (``"frames A:B"``, ``"patch NAME"``, ``"segment_mean"``, or the model reference's name).
    """

    values: npt.NDArray[np.float64]
    kind: str
    source: str
    label: str = ""


@dataclass(frozen=True)
class References:
    """The references of a set of series.

    ``off`` is X_ref,off (None without a stretch or a patch: FDI is then not defined); ``on`` the
    X_ref,on the series give (a stretch, a patch, or else the segment mean); ``model`` the
    references a light model gives through the pixel (``off_level``, ``on_level``,
    ``dc_equivalent``), when a light is given.
    """

    off: Reference | None
    on: Reference
    model: dict[str, Reference]


def references(
    series: npt.ArrayLike,
    *,
    start_frame: int = 0,
    off_frames: Sequence[int] | None = None,
    off_columns: Sequence[int] | None = None,
    off_name: str | None = None,
    on_frames: Sequence[int] | None = None,
    on_columns: Sequence[int] | None = None,
    on_name: str | None = None,
    light: Light | None = None,
    exposure_ms: float | None = None,
    scale: float = 1.0,
    ceiling: float = float("inf"),
) -> References:
    """X_ref,off and X_ref,on of a set of series: from the series, and from the light model.

    Parameters
    ----------
    series : (F, n) or (F,) array_like
        Every frame of each series (the references may come from frames before
        ``start_frame``); a single series may be 1-D (the values are then scalars).
    start_frame : int
        The first measured frame.
    off_frames, on_frames : (A, B), optional
        The reference is each series' mean over frames A .. B-1.
    off_columns, on_columns : sequence of int, optional
        The reference of series j is the mean over the measured frames of series
        ``columns[j]`` (a reference patch; on a CFA, the patch's plane of the same kind).
    off_name, on_name : str, optional
        The reference patch's name, for the description.
    light : Light, optional
        A light model: its off (minimum), on (maximum) and mean levels seen for
        ``exposure_ms`` through a pixel of sensitivity ``scale`` clipped at ``ceiling`` (au)
        give the model references, one value for every series.
    exposure_ms : float, optional
        With ``light``.

    Returns
    -------
    refs : References
        ``off``, ``on`` and, with a light, ``model``.
    """
    x_all = np.asarray(series, dtype=np.float64)
    x = x_all[start_frame:]
    n = x_all.shape[1] if x_all.ndim > 1 else 1

    def stretch(ab: Sequence[int], what: str) -> Reference:
        a, b = int(ab[0]), int(ab[1])
        return Reference(
            x_all[a:b].mean(axis=0),
            what,
            f"mean of each ROI over frames {a}..{b - 1}",
            f"frames {a}:{b}",
        )

    def patch(cols: Sequence[int], name: str | None) -> Reference:
        values = np.array([x[:, c].mean() for c in cols])
        return Reference(
            values, "roi", f"mean of ROI {name!r} over the measured frames", f"patch {name}"
        )

    off = None
    if off_frames is not None:
        off = stretch(off_frames, "frames")
    elif off_columns is not None:
        off = patch(off_columns, off_name)
    if on_frames is not None:
        on = stretch(on_frames, "frames")
    elif on_columns is not None:
        on = patch(on_columns, on_name)
    else:
        on = Reference(
            x.mean(axis=0),
            "segment_mean",
            "segment mean (mean of each ROI over the measured frames)",
            "segment_mean",
        )
    model = {} if light is None else _model_references(light, exposure_ms, scale, ceiling, n)
    return References(off, on, model)


def measured_references(
    series: npt.ArrayLike, settings: Any, columns: Callable[[str], Sequence[int]]
) -> References:
    """:func:`references` with the settings of a measurement.

    Parameters
    ----------
    series : (F, n) array_like
        Every frame of each series.
    settings : object
        With ``start_frame``, ``reference_off_frames``, ``reference_off_roi``,
        ``reference_on_frames`` and ``reference_on_roi`` (a scene's ``measure`` section, or
        ``measure``'s options).
    columns : callable
        ``columns(roi)``: for each series, the column of that reference ROI's series.
    """
    off_roi, on_roi = settings.reference_off_roi, settings.reference_on_roi
    return references(
        series,
        start_frame=settings.start_frame,
        off_frames=settings.reference_off_frames,
        off_columns=None if off_roi is None else columns(off_roi),
        off_name=off_roi,
        on_frames=settings.reference_on_frames,
        on_columns=None if on_roi is None else columns(on_roi),
        on_name=on_roi,
    )


def _model_references(
    light: Light, exposure_ms: float | None, scale: float, ceiling: float, n: int
) -> dict[str, Reference]:
    """Exposure x the light's off, on and mean levels, through the pixel (scale, clip)."""
    if exposure_ms is None:
        raise ParameterError("references from a light need exposure_ms")
    e = check_positive("exposure_ms", exposure_ms)
    out = {}
    for kind, level, text in (
        ("off_level", light.minimum(), "exposure x the light's off level"),
        ("on_level", light.maximum(), "exposure x the light's on level"),
        ("dc_equivalent", light.mean(), "exposure x the light's time average"),
    ):
        value = min(scale * e * level, ceiling)  # a reference patch sees the same pixel
        out[kind] = Reference(np.full(n, value), kind, text, kind)
    return out


#: Relative tolerance of "equals" in :func:`on_reference_kinds`: a patch fully inside its
#: light, the same light, agree to float32 weights and float64 sums (about 1e-7).
SAME_LEVEL_RTOL = 1e-6


def on_reference_kinds(
    on: Reference,
    *,
    on_level: npt.ArrayLike | None = None,
    dc_equivalent: npt.ArrayLike | None = None,
) -> list[str]:
    """Each series' X_ref,on named by what it is (the ``x_ref_on_kind`` of the outputs).

    A reference patch (``on.kind == "roi"``) is ``"on_level_patch"`` for a series when its
    level equals ``on_level`` (the signal of the series' watched light at its on level, as the
    patch records it: exposure x on level in au), ``"dc_equivalent_patch"`` when it equals
    ``dc_equivalent`` (the same at the light's time average), else ``"patch NAME"``; equal
    within :data:`SAME_LEVEL_RTOL`. Any other reference is named by its label
    (``"frames A:B"``, ``"segment_mean"``).

    Parameters
    ----------
    on : Reference
        X_ref,on of n series.
    on_level, dc_equivalent : (n,) array_like, optional
        Unknown (NaN, or not given) where no light model is known: the patch keeps its name.
    """
    n = np.asarray(on.values).size
    if on.kind != "roi":
        return [on.label] * n
    out = [on.label] * n
    for kind, level in (("dc_equivalent_patch", dc_equivalent), ("on_level_patch", on_level)):
        if level is None:
            continue
        ref = np.broadcast_to(np.asarray(level, dtype=np.float64), (n,))
        same = np.isclose(np.asarray(on.values).reshape(-1), ref, rtol=SAME_LEVEL_RTOL, atol=0)
        out = [kind if hit else k for k, hit in zip(out, same, strict=True)]
    return out
