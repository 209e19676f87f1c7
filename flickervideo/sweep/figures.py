"""The figures of a sweep's report, as matplotlib figures: lines, heat maps, agreement plots.

Exports :func:`line_figure`, :func:`map_figure` and :func:`agreement_figure`. Axes are drawn
as the swept values are: a categorical axis (a list of values, or one or two values:
:func:`~flickervideo.sweep.aggregate.is_categorical`) has one equal cell, or point, per value,
ticked with exactly those values; an even axis is continuous (log for a logspace) and spans
exactly its cells, whose edges are the midpoints of the values. No figure is drawn here of a
metric that is constant over the sweep (the summary says its value instead).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .aggregate import (
    Agreement,
    PairGrid,
    axis_scale,
    is_categorical,
    read_columns,
    value_label,
)
from .engine import SweepPlan

__all__ = ["ORIENTATION", "agreement_figure", "line_figure", "map_figure", "rho_text"]

#: How an agreement's rank correlation reads, in every place it is shown.
ORIENTATION = (
    "Spearman's rho of the ranks oriented so that high = worse for both metrics: +1 they agree "
    "which configurations are worse, 0 unrelated, -1 they judge them in reverse"
)
_MAX_TICKS = 24  # a categorical axis with more values labels every k-th


def rho_text(rho: float) -> str:
    """A rank correlation as shown: signed, 3 decimals; "undefined" for NaN.

    It is NaN for fewer than 3 configurations, or a metric constant over them
    (:func:`~flickervideo.sweep.aggregate.agreement`).
    """
    return f"{rho:+.3f}" if np.isfinite(rho) else "undefined"


def _categories(ax: Any, which: str, labels: tuple[str, ...]) -> None:
    """Tick a categorical axis with its values, one at each cell's centre (0, 1, ...)."""
    k = -(-len(labels) // _MAX_TICKS)
    ticks = np.arange(0, len(labels), k)
    shown = [labels[i] for i in ticks]
    turn = 45 if which == "x" and sum(map(len, shown)) > 48 else 0
    if which == "x":
        ax.set_xticks(ticks, shown, rotation=turn)
        ax.set_xlim(-0.5, len(labels) - 0.5)
    else:
        ax.set_yticks(ticks, shown)
        ax.set_ylim(-0.5, len(labels) - 0.5)


def line_figure(plan: SweepPlan, results: Any, axis: str, metrics: list[str]) -> Any:
    """Every metric over a one-axis grid (categorical: one point per value, equally spaced).

    ``results``: the results folder, or its table in memory.
    """
    from matplotlib.figure import Figure

    table = read_columns(results, ["config_id", *metrics])
    ids = table["config_id"]
    values = plan.space.axes[0]
    categorical = is_categorical(plan, axis)
    x = ids if categorical else values[ids].astype(np.float64)  # a 1-axis grid: id = index
    order = np.argsort(x, kind="stable")
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    for m in metrics:
        y = table[m].astype(float)[order]
        ax.plot(x[order], y, label=m, lw=1.0, marker="o" if categorical else None, ms=3)
    if categorical:
        _categories(ax, "x", tuple(value_label(v) for v in values))
    else:
        ax.set_xscale(axis_scale(plan, axis))
        ax.set_xlim(float(values.min()), float(values.max()))
    ax.set_xlabel(axis)
    ax.set_ylabel("metric (fraction)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(f"{plan.sweep.name}: metrics over {axis}", fontsize="medium")
    return fig


def _map_axes(ax: Any, grid: PairGrid) -> None:
    """Scales, ranges (exactly the cells' span) and ticks of one heat-map panel."""
    if grid.x_labels is not None:
        _categories(ax, "x", grid.x_labels)
    else:
        ax.set_xscale(grid.x_scale)
        ax.set_xlim(float(grid.x_edges[0]), float(grid.x_edges[-1]))
    if grid.y_labels is not None:
        _categories(ax, "y", grid.y_labels)
    else:
        ax.set_yscale(grid.y_scale)
        ax.set_ylim(float(grid.y_edges[0]), float(grid.y_edges[-1]))


#: A heat map's margins, inches: left (y ticks and label), right (colour bar), bottom (x ticks,
#: turned ones, label), top (titles), between panels. Fixed: a layout engine measuring every
#: text of 18 figures was a third of a 10^6 sweep's report.
_LEFT, _RIGHT, _BOTTOM, _TOP, _GAP, _BAR = 1.0, 1.05, 0.95, 0.6, 0.2, 0.15


def _even(edges: npt.NDArray[np.float64]) -> bool:
    """Whether cell edges are evenly spaced (an image then draws the cells exactly)."""
    d = np.diff(edges)
    return bool(np.allclose(d, d[0], rtol=1e-9, atol=0.0))


def _cells(ax: Any, grid: PairGrid, data: npt.NDArray[np.float64], lo: float, hi: float) -> Any:
    """One panel's cells: an image where both axes are linear and even, else a mesh.

    An image draws 10^5 cells in a fraction of a mesh's time; a log axis needs the mesh.
    """
    style = {"vmin": lo, "vmax": hi, "cmap": "viridis"}
    linear = grid.x_scale == grid.y_scale == "linear"
    if not (linear and _even(grid.x_edges) and _even(grid.y_edges)):
        return ax.pcolormesh(grid.x_edges, grid.y_edges, data, shading="flat", **style)
    box = (grid.x_edges[0], grid.x_edges[-1], grid.y_edges[0], grid.y_edges[-1])
    # nearest: a cell is one colour, never blended with its neighbours (a smoothing filter
    # would smear a categorical axis' cells); more cells than pixels are sampled, as a mesh is
    return ax.imshow(data, extent=tuple(float(e) for e in box), origin="lower", aspect="auto",
                     interpolation="nearest", **style)  # fmt: skip


def map_figure(grid: PairGrid, metric: str, reduced: str | None, *, reuse: Any = None) -> Any:
    """Three panels (min, mean, max over ``reduced``: what each cell spans), or one.

    ``reuse``: the figure last drawn; a map over the same axes is drawn into it (its panels,
    ticks and colour bar kept, the cells, range and labels replaced), which saves most of a
    figure's making. Anything else draws a new figure.
    """
    from matplotlib.figure import Figure

    if reduced is None:
        panels = [("each configuration", grid.mean)]
    else:
        stats = (("minimum", grid.minimum), ("mean", grid.mean), ("maximum", grid.maximum))
        panels = [(f"{name} {reduced}", data) for name, data in stats]
    lo = np.nanmin(grid.minimum) if np.isfinite(grid.minimum).any() else 0.0
    hi = np.nanmax(grid.maximum) if np.isfinite(grid.maximum).any() else 1.0
    lo, hi = float(lo), float(hi if hi > lo else lo + 1)
    key = (grid.x, grid.y, reduced, grid.minimum.shape)
    if getattr(reuse, "flickervideo_map", (None,))[0] == key:
        _, cells, bar = reuse.flickervideo_map
        for c, (_, data) in zip(cells, panels, strict=True):
            if hasattr(c, "set_data"):  # an image
                c.set_data(data)
            else:
                c.set_array(data)
            c.set_clim(lo, hi)
        bar.set_label(metric)
        reuse.suptitle(f"{metric} over {grid.x} and {grid.y}", fontsize="medium")
        return reuse
    width, height = 4.4 * len(panels) + 1, 4.2
    fig = Figure(figsize=(width, height))
    panel = (width - _LEFT - _RIGHT - _GAP * (len(panels) - 1)) / len(panels)
    fig.subplots_adjust(left=_LEFT / width, right=1 - _RIGHT / width, bottom=_BOTTOM / height,
                        top=1 - _TOP / height, wspace=_GAP / panel)  # fmt: skip
    axes = np.atleast_1d(fig.subplots(1, len(panels), sharey=True))
    cells = []
    for ax, (name, data) in zip(axes, panels, strict=True):
        cells.append(_cells(ax, grid, data, lo, hi))
        _map_axes(ax, grid)
        ax.set_title(name, fontsize="small")
        ax.set_xlabel(grid.x)
    axes[0].set_ylabel(grid.y)
    left = 1 - (_RIGHT - 0.15) / width
    cax = fig.add_axes((left, _BOTTOM / height, _BAR / width, 1 - (_BOTTOM + _TOP) / height),
                       label="<colorbar>")  # fmt: skip
    bar = fig.colorbar(cells[0], cax=cax, label=metric)
    fig.suptitle(f"{metric} over {grid.x} and {grid.y}", fontsize="medium")
    fig.flickervideo_map = (key, cells, bar)  # type: ignore[attr-defined]  # for reuse
    return fig


def agreement_figure(items: list[Agreement]) -> Any:
    """Hexbin plots of a metric against each other one (counts on a log colour scale)."""
    from matplotlib.figure import Figure
    from matplotlib.ticker import LogFormatter

    fig = Figure(figsize=(5.0 * len(items), 4.3), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(items)))
    for ax, a in zip(axes, items, strict=True):
        x, y = a.sample[a.other], a.sample[a.metric]
        ok: npt.NDArray[np.bool_] = np.isfinite(x) & np.isfinite(y)
        if ok.any():
            cells = ax.hexbin(x[ok], y[ok], gridsize=40, bins="log", mincnt=1, cmap="viridis")
            cells.set_clim(1, max(float(np.max(cells.get_array())), 10.0))  # counts from 1
            label = "configurations per hexagon (log scale)"
            bar = fig.colorbar(cells, ax=ax, label=label)
            for axis in (bar.ax.yaxis.set_major_formatter, bar.ax.yaxis.set_minor_formatter):
                axis(LogFormatter(labelOnlyBase=False))  # plain counts (2, 5, 20), not 2 x 10^0
        ax.set_xlabel(f"{a.other} (higher is {a.other_higher_is})")
        ax.set_ylabel(f"{a.metric} (higher is {a.metric_higher_is})")
        ax.set_title(f"oriented Spearman rho {rho_text(a.rho)} ({a.rows} configurations)",
                     fontsize="small")  # fmt: skip
    fig.suptitle(
        "rho on ranks oriented high = worse: +1 the two agree which configurations are worse",
        fontsize="small",
    )
    return fig
