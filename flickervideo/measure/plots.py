"""Figures of a measurement: the ROI time series, the metrics per ROI, a frame with its ROIs.

Exports :func:`timeseries_figure`, :func:`metrics_figure` and (from
:mod:`~flickervideo.measure.overlay`) :func:`rois_figure` and :func:`rois_image`. Matplotlib
figures are built without pyplot's global state.

- ``timeseries.png``: small multiples, one panel per series (ROI, or ROI/plane on a mosaic) with
  its own vertical scale, up to :data:`MAX_PANELS` (all series are in ``timeseries.csv``); the
  reference stretches shaded and the start of the measured frames marked in every panel. One
  series per panel needs no colour key, so no colour repeats however many ROIs there are.
- ``metrics.png``: one panel per metric side by side (FMI, FDI, MMP; FDI only when it was
  computed; then every output of the ``--metric`` plug-ins), horizontal bars over a shared
  list of ROI names, so names stay horizontal, and the key of the marks under the panels, where
  it lies over no bar. The built-ins' axes show [0, 1], their range; a value outside it (FMI
  exceeds 1 when an ROI's mean goes below 0, on a linear layer with the black level removed)
  is drawn to the edge with a triangle and its value. A plug-in's axis spans its values and 0.
  A computed value too small for a visible bar (0 itself) is a thin mark with its value; a
  missing one (not computed, or NaN) is a hatched band written ``n/a``: the two never look
  alike.
"""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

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


def _span(v: npt.NDArray[np.float64]) -> tuple[float, float]:
    """The axis range of a metric without a known range: its values' and 0, or [0, 1]."""
    finite = v[np.isfinite(v)]
    lo = min(0.0, float(finite.min())) if finite.size else 0.0
    hi = max(0.0, float(finite.max())) if finite.size else 1.0
    return (lo, hi) if hi > lo else (0.0, 1.0)


def _bars(
    ax: Axes, values: list[Any], title: str, *, span: tuple[float, float] | None = None
) -> None:
    """One metric's horizontal bars; a missing value hatched, a computed 0 marked with its value.

    ``span`` None: the metric's range [0, 1], a value outside it drawn to the edge with a mark
    and its value; else the axis range of a metric whose range is not known (its values').
    A value whose bar would be too short to see (under 1 % of the axis, 0 itself) gets a thin
    mark at its end and its value, so a computed 0 never looks like a missing one; a missing
    value (None: not computed; NaN: undefined) is a hatched band written ``n/a``.
    """
    y = np.arange(len(values))
    v = np.array([np.nan if x is None else float(x) for x in values], dtype=np.float64)
    lo, hi = (0.0, 1.0) if span is None else span
    width = hi - lo
    ax.barh(y, np.clip(np.nan_to_num(v, nan=0.0), lo, hi), height=0.7, color="C0")
    for i, x in enumerate(v):
        if np.isnan(x):
            ax.barh(i, width, left=lo, height=0.7, fill=False, hatch="////", edgecolor="0.65",
                    lw=0.0, gid="missing")  # fmt: skip
            ax.text(lo + 0.02 * width, i, "n/a", va="center", fontsize="x-small", color="0.3",
                    gid="nan", bbox={"fc": "white", "ec": "none", "pad": 0.5})  # fmt: skip
        elif x > hi or x < lo:
            edge = hi if x > hi else lo
            ax.plot(edge, i, marker=">" if x > hi else "<", color="tab:red", ms=6, gid="clipped")
            ax.text(edge + 0.03 * width, i, f"{x:.3g}", va="center",
                    fontsize="x-small", color="tab:red", gid="clipped")  # fmt: skip
        elif abs(x) < 0.01 * width:
            ax.plot(x, i, marker="|", color="C0", ms=9, mew=1.5, gid="zero")
            ax.text(x + 0.02 * width, i, f"{x:.3g}", va="center", fontsize="x-small",
                    color="C0", gid="zero")  # fmt: skip
    # room left of 0, so that the mark of a 0 stands clear of the frame, and right of the
    # axis for the marks and values of clipped ones
    ax.set_xlim(lo - 0.04 * width, hi + 0.18 * width)
    if span is None:
        ax.set_xticks([0.0, 0.25, 0.5, 0.75, 1.0])
        ax.axvline(1.0, color="0.5", lw=0.6)
    ax.axvline(0.0, color="0.5", lw=0.6)
    ax.set_title(title, fontsize="medium")
    ax.grid(alpha=0.3, axis="x")
    ax.tick_params(labelsize="x-small")


def _key(fig: Figure, clipped: bool) -> None:
    """The legend of the marks: what a hatched band, a thin mark and a triangle mean."""
    small = "computed, too small for a bar (0 included): value written"
    handles = [
        Patch(facecolor="C0", label="computed value"),
        Line2D([], [], color="C0", marker="|", ms=9, mew=1.5, ls="none", label=small),
        Patch(fill=False, hatch="////", edgecolor="0.65", label="n/a: not computed or undefined"),
    ]
    if clipped:
        edge = "outside [0, 1]: drawn to the edge, value written"
        handles.append(Line2D([], [], color="tab:red", marker=">", ls="none", label=edge))
    fig.legend(
        handles=handles, loc="outside lower center", ncols=2, fontsize="x-small", frameon=False
    )


def metrics_figure(result: MeasureResult) -> Figure:
    """FMI, FDI and MMP of each ROI, one panel per metric (FDI only where it was computed).

    The first :data:`MAX_BARS` ROIs when there are more (the title says so).
    """
    rois = result.rois[:MAX_BARS]
    src = result.source
    shown = [(k, name) for k, name in _METRICS if any(r.get(k) is not None for r in rois)]
    if not shown:  # no ROI (cannot happen through measure); keep the figure valid
        shown = [("fmi", "FMI")]
    extra = [str(k) for k in src.get("extra_metrics") or ()]  # --metric outputs: every one
    n = len(rois)
    panels = len(shown) + len(extra)
    fig = Figure(figsize=(2.4 + 2.7 * panels, 2.2 + 0.2 * max(n, 4)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, panels, sharey=True, squeeze=False)).ravel()
    clipped = False
    for ax, (key, name) in zip(axes, shown, strict=False):
        values = [r.get(key) for r in rois]
        _bars(ax, values, name)
        ax.set_gid(key)
        clipped |= any(v is not None and (v < 0 or v > 1) for v in values)  # NaN: neither
    for ax, key in zip(axes[len(shown) :], extra, strict=True):
        values = [r.get(key) for r in rois]
        _bars(ax, values, key, span=_span(np.array([np.nan if v is None else float(v)
                                                    for v in values])))  # fmt: skip
        ax.set_gid(key)
    _key(fig, clipped)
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
