"""The built-in metrics, registered as a user's would be (:mod:`~flickervideo.metrics.registry`).

Exports nothing of its own; importing it registers ``fmi``, ``fdi``, ``mmp`` (one output per
on-reference of the context: ``mmp_on_level``, ``mmp_dc_equivalent``, ``mmp_segment_mean``,
...), ``saturated``, and the light-side figures ``percent_flicker``, ``apparent_frequency`` and
``dominant_frequency``, each with its direction (``higher_is``: FMI, percent flicker and
saturation are worse when higher, FDI and every MMP better, the frequencies neither). Each is
the function of :mod:`~flickervideo.metrics.p2020`, :mod:`~flickervideo.metrics.references` or
:mod:`~flickervideo.metrics.light_side` applied with the context's references and settings.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .light_side import dominant_frequency
from .p2020 import fdi, fmi, mmp
from .reference_fit import is_off_level, light_steady
from .registry import MetricContext, register_metric

__all__: list[str] = []

Series = npt.NDArray[np.float64]


@register_metric("fmi", higher_is="worse")
def _fmi(x: Series, ctx: MetricContext) -> Any:
    """Flicker modulation index, (max - min) / (max + min) over the frames (eq. 1)."""
    return fmi(x)


@register_metric("fdi", higher_is="better")
def _fdi(x: Series, ctx: MetricContext) -> Any:
    """Flicker detection index against X_ref,off (eq. 2); NaN where X_ref,off is no off level.

    NaN without an off reference, and where X_ref,off is no off level for the series
    (:func:`~flickervideo.metrics.reference_fit.off_level_cases`, with what the context knows of
    the light: ``x_ref_off_not_dark``, and ``light_steady`` or the light's extremes).
    """
    if ctx.x_ref_off is None:
        return np.full(x.shape[1:], np.nan)
    off = np.maximum(np.asarray(ctx.x_ref_off, dtype=np.float64), 0.0)
    value = fdi(x, x_ref_off=off, threshold=ctx.threshold)
    steady = ctx.light_steady
    if steady is None and ctx.light_minimum is not None and ctx.light_maximum is not None:
        steady = light_steady(ctx.light_minimum, ctx.light_maximum)
    ok = is_off_level(x, x_ref_off=off, threshold=ctx.threshold,
                      not_dark=ctx.x_ref_off_not_dark, steady=steady)  # fmt: skip
    return np.where(ok, value, np.nan)


@register_metric("mmp", higher_is="better")
def _mmp(x: Series, ctx: MetricContext) -> Any:
    """Modulation mitigation probability (eq. 3), one output per on-reference of the context."""
    return {
        f"mmp_{name}": mmp(
            x, x_ref_on=np.maximum(np.asarray(ref, np.float64), 0.0), delta=ctx.delta
        )
        for name, ref in ctx.x_ref_on.items()
    }


@register_metric("saturated", higher_is="worse")
def _saturated(x: Series, ctx: MetricContext) -> Any:
    """Whether the series reaches the saturation level (full well) in any frame."""
    if ctx.saturation_level is None:
        return np.zeros(x.shape[1:], dtype=bool)
    level = np.asarray(ctx.saturation_level, dtype=np.float64)
    return np.any(x >= level, axis=0)


@register_metric("percent_flicker", higher_is="worse")
def _percent_flicker(x: Series, ctx: MetricContext) -> Any:
    """The light's percent flicker, 100 (max - min) / (max + min) of L(t) (IEEE 1789)."""
    hi = np.asarray(ctx.light_maximum, dtype=np.float64)
    lo = np.asarray(ctx.light_minimum, dtype=np.float64)
    den = hi + lo
    return np.where(den > 0, 100.0 * (hi - lo) / np.where(den > 0, den, 1.0), 0.0)


@register_metric("apparent_frequency", higher_is=None)
def _apparent_frequency(x: Series, ctx: MetricContext) -> Any:
    """The light's flicker frequency aliased at the frame rate, Hz (predicted)."""
    return np.asarray(ctx.apparent_frequency_hz, dtype=np.float64)


@register_metric("dominant_frequency", higher_is=None)
def _dominant_frequency(x: Series, ctx: MetricContext) -> Any:
    """The strongest frequency of the series, Hz (measured)."""
    fps = np.asarray(ctx.fps, dtype=np.float64)
    if fps.ndim == 0:
        return dominant_frequency(x, fps=float(fps))
    fps = np.broadcast_to(fps, x.shape[1:])
    out = np.empty(x.shape[1:])
    for rate in np.unique(fps):  # one frame rate at a time: the same numbers as one series
        sel = fps == rate
        out[sel] = dominant_frequency(x[:, sel], fps=float(rate))
    return out
