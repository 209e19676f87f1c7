"""Figures of a measurement: the ROI time series, the metrics per ROI, a frame with its ROIs.

Exports :func:`timeseries_figure`, :func:`metrics_figure` and (from
:mod:`~flickervideo.measure.overlay`) :func:`rois_figure` and :func:`rois_image`. Matplotlib
figures are built without pyplot's global state.

- ``timeseries.png``: small multiples, one panel per series (ROI, or ROI/plane on a mosaic) with
  its own vertical scale, up to :data:`MAX_PANELS` (all series are in ``timeseries.csv``); the
  reference stretches shaded and the start of the measured frames marked in every panel. One
  series per panel needs no colour key, so no colour repeats however many ROIs there are.
- ``metrics.png``: one panel per metric side by side (FMI, FDI, MMP; FDI only when it was
  computed), horizontal bars over a shared list of ROI names, so names stay horizontal and no
  legend lies over the bars. The axes show [0, 1], the metrics' range; a value outside it (FMI
  exceeds 1 when an ROI's mean goes below 0, on a linear layer with the black level removed)
  is drawn to the edge with a triangle and its value; an undefined value (NaN) is written
  ``n/a``.
"""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .overlay import rois_figure, rois_image

if TYPE_CHECKING:
    from .core import MeasureResult

__all__ = [
    "MAX_BARS",
    "MAX_PANELS",
    "metrics_figure",
    "rois_figure",
    "rois_image",
    "timeseries_figure",
    "values_label",
]

#: At most this many panels in ``timeseries.png`` (the title says when series are left out).
MAX_PANELS = 48
#: The most ROIs in the metrics figure (all are in ``metrics.json``).
MAX_BARS = 100

_METRICS = (("fmi", "FMI"), ("fdi", "FDI"), ("mmp", "MMP"))
_CURVE_NAMES = {"srgb": "sRGB", "bt709": "BT.709"}


def values_label(source: dict[str, Any]) -> str:
    """What the measured values are, for axis labels: linear, decoded, or display codes."""
    decoded = source.get("linearized")
    transfer = source.get("transfer")
    if decoded:
        return f"linear, decoded from {_CURVE_NAMES.get(decoded, decoded)} codes"
    if transfer == "linear":
        return "linear"
    if transfer:
        return f"{_CURVE_NAMES.get(transfer, transfer)} display codes"
    return "codes, transfer unknown" if source.get("saturation_level") else "values"


def _grid(n: int) -> tuple[int, int]:
    """(rows, columns) of n small multiples: about 3 columns for 2 rows, at most 8 columns."""
    cols = 1 if n <= 1 else 2 if n <= 4 else 3 if n <= 9 else 4 if n <= 16 else 6 if n <= 36 else 8
    return math.ceil(n / cols), cols


def timeseries_figure(result: MeasureResult) -> Figure:
    """Small multiples of each series' ROI mean over the frames, with the reference stretches."""
    s = result.series
    opts = result.options
    labels = [r["name"] for r in result.rois]  # ROIs, or ROI/plane on a raw mosaic
    shown = labels[:MAX_PANELS]
    rows, cols = _grid(len(shown))
    fig = Figure(figsize=(min(2.6 * cols, 20.0), 1.7 * rows + 1.1), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, sharex=True, squeeze=False)).ravel()
    k = np.arange(s.mean.shape[0])
    for j, ax in enumerate(axes):
        if j >= len(shown):
            ax.set_visible(False)
            continue
        ax.plot(k, s.mean[:, j], lw=0.9, color="C0")
        for ab, colour, label in (
            (opts.reference_off_frames, "0.3", "off reference frames"),
            (opts.reference_on_frames, "tab:green", "on reference frames"),
        ):
            if ab is not None:
                ax.axvspan(ab[0] - 0.5, ab[1] - 0.5, color=colour, alpha=0.15, label=label)
        if opts.start_frame:
            ax.axvline(opts.start_frame - 0.5, color="k", lw=0.8, ls="--", label="start of metrics")
        ax.set_title(shown[j], fontsize="small")
        ax.tick_params(labelsize="x-small")
        ax.grid(alpha=0.3)
        if j + cols >= len(shown):  # the lowest panel of its column: frame numbers under it
            ax.xaxis.set_tick_params(labelbottom=True)
            ax.set_xlabel("frame", fontsize="small")
    more = "" if len(labels) <= MAX_PANELS else (
        f" (first {MAX_PANELS} of {len(labels)} series; all in timeseries.csv)"
    )  # fmt: skip
    fig.suptitle(
        f"ROI time series{more}: {_shown_name(str(result.source['input']))}",
        fontsize="medium",
    )
    fig.supylabel(
        f"ROI mean ({result.source.get('channel') or 'signal'}; {values_label(result.source)})",
        fontsize="small",
    )
    handles, names = axes[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, names, loc="outside lower center", ncols=3, fontsize="small")
    return fig


def _shown_name(path: str) -> str:
    """The last part of ``path`` as text a font can draw (bytes that are not UTF-8 as U+FFFD)."""
    name = os.path.basename(path)
    return name.encode("utf-8", "surrogateescape").decode("utf-8", "replace")


def _bars(ax: Axes, values: list[float | None], title: str) -> None:
    """One metric's horizontal bars, clipped to [0, 1] with a mark and the value where clipped."""
    y = np.arange(len(values))
    v = np.array([np.nan if x is None else x for x in values], dtype=np.float64)
    ax.barh(y, np.clip(np.nan_to_num(v, nan=0.0), 0.0, 1.0), height=0.7, color="C0")
    for i, x in enumerate(v):
        if np.isnan(x):
            ax.text(0.02, i, "n/a", va="center", fontsize="x-small", color="0.4", gid="nan")
        elif x > 1 or x < 0:
            edge = 1.0 if x > 1 else 0.0
            ax.plot(edge, i, marker=">" if x > 1 else "<", color="tab:red", ms=6, gid="clipped")
            ax.text(edge + 0.03, i, f"{x:.3g}", va="center",
                    fontsize="x-small", color="tab:red", gid="clipped")  # fmt: skip
    ax.set_xlim(0.0, 1.18)  # room right of 1 for the marks of clipped values
    ax.set_xticks([0.0, 0.25, 0.5, 0.75, 1.0])
    ax.axvline(1.0, color="0.5", lw=0.6)
    ax.set_title(title, fontsize="medium")
    ax.grid(alpha=0.3, axis="x")
    ax.tick_params(labelsize="x-small")


def metrics_figure(result: MeasureResult) -> Figure:
    """FMI, FDI and MMP of each ROI, one panel per metric (FDI only where it was computed).

    The first :data:`MAX_BARS` ROIs when there are more (the title says so).
    """
    rois = result.rois[:MAX_BARS]
    src = result.source
    shown = [(k, name) for k, name in _METRICS if any(r.get(k) is not None for r in rois)]
    if not shown:  # no ROI (cannot happen through measure); keep the figure valid
        shown = [("fmi", "FMI")]
    n = len(rois)
    fig = Figure(figsize=(2.4 + 2.7 * len(shown), 1.6 + 0.2 * max(n, 4)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(shown), sharey=True, squeeze=False)).ravel()
    for ax, (key, name) in zip(axes, shown, strict=True):
        _bars(ax, [r.get(key) for r in rois], name)
        ax.set_gid(key)
    axes[0].set_yticks(np.arange(n), [r["name"] for r in rois], fontsize="x-small")
    axes[0].set_ylim(n - 0.5, -0.5)  # the first ROI at the top
    off = src.get("x_ref_off")
    fdi = f"X_ref,off = {off}" if off else "not computed (no off reference)"
    more = (
        ""
        if len(result.rois) <= MAX_BARS
        else f" (first {MAX_BARS} of {len(result.rois)} ROIs; all in metrics.json)"
    )
    fig.suptitle(
        f"FDI: {fdi}\nMMP: X_ref,on = {src['x_ref_on']}\nvalues: {values_label(src)}{more}",
        fontsize="small",
    )
    return fig
