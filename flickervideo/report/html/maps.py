"""Metric maps of a dataset: heat maps of a metric over pairs of its swept keys, for one ROI.

Exports :func:`axis_values`, :func:`metric_grid` and :func:`map_figure`. A grid dataset's
configurations are every combination of its keys' values, so a metric of one ROI is an array
with one axis per key (:func:`metric_grid`). A map shows it over two keys (every pair, one
panel each; a single key: one strip), one equal cell per swept value, labelled with the value
(a swept key's values need not be evenly spaced, or numbers at all), each cell the mean over
the other keys' values. A cell whose configurations give no value (FDI without an off
reference, NaN) is hatched and written ``n/a``, as in ``metrics.png``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["MAX_LABELLED", "axis_values", "map_figure", "metric_grid"]

#: Cells are written with their value when a panel has at most this many along each side.
MAX_LABELLED = 12


def _shown(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def axis_values(rows: Sequence[Mapping[str, Any]], keys: Sequence[str]) -> dict[str, list[Any]]:
    """Each key's values in the order configurations first take them (the dataset file's)."""
    ordered = sorted(rows, key=lambda r: int(r["config_id"]))
    return {k: list(dict.fromkeys(r[k] for r in ordered)) for k in keys}


def metric_grid(
    rows: Sequence[Mapping[str, Any]],
    metric: str,
    values: Mapping[str, Sequence[Any]],
) -> npt.NDArray[np.float64]:
    """One ROI's metric as an array with one axis per key (NaN where no row gives a value)."""
    keys = list(values)
    where = {k: {v: i for i, v in enumerate(values[k])} for k in keys}
    grid = np.full([len(values[k]) for k in keys], np.nan)
    for r in rows:
        v = r.get(metric)
        if isinstance(v, int | float):  # a flag too; None: no value
            grid[tuple(where[k][r[k]] for k in keys)] = float(v)
    return grid


def _mean_over(grid: npt.NDArray[np.float64], keep: tuple[int, ...]) -> npt.NDArray[np.float64]:
    """The mean over every axis but ``keep`` (in that order), NaN where no value is finite."""
    other = tuple(a for a in range(grid.ndim) if a not in keep)
    ok = np.isfinite(grid)
    total = np.where(ok, grid, 0.0).sum(axis=other)
    count = ok.sum(axis=other)
    mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    return mean if list(keep) == sorted(keep) else mean.T


def _panel(ax: Any, cells: npt.NDArray[np.float64], xs: list[Any], ys: list[Any],
           xkey: str, ykey: str | None, norm: Any, digits: str) -> Any:  # fmt: skip
    """One heat map: rows ``ys`` (top to bottom) x columns ``xs``; n/a cells hatched."""
    image = ax.imshow(np.ma.masked_invalid(cells), cmap="viridis", norm=norm, aspect="auto",
                      interpolation="nearest")  # fmt: skip
    ax.set_xticks(range(len(xs)), [_shown(v) for v in xs], fontsize="x-small",
                  rotation=45 if len(xs) > 6 else 0)  # fmt: skip
    if ykey:
        ax.set_yticks(range(len(ys)), [_shown(v) for v in ys], fontsize="x-small")
    else:
        ax.set_yticks([])
    ax.set_xlabel(xkey, fontsize="x-small")
    if ykey:
        ax.set_ylabel(ykey, fontsize="x-small")
    label = len(xs) <= MAX_LABELLED and len(ys) <= MAX_LABELLED
    for (i, j), v in np.ndenumerate(cells):
        if not math.isfinite(v):
            ax.add_patch(_hatched(j, i))
            ax.text(j, i, "n/a", ha="center", va="center", fontsize="x-small", color="0.3",
                    gid="nan")  # fmt: skip
        elif label:
            dark = norm(v) < 0.6  # viridis: light text on its dark lower part
            ax.text(j, i, format(v, digits), ha="center", va="center", fontsize="x-small",
                    color="white" if dark else "black", gid="value")  # fmt: skip
    return image


def _hatched(x: float, y: float) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle((x - 0.5, y - 0.5), 1, 1, fill=False, hatch="////", edgecolor="0.65",
                     lw=0, gid="missing")  # fmt: skip


def map_figure(grid: npt.NDArray[np.float64], values: Mapping[str, Sequence[Any]], *,
               metric: str, roi: str, unit_range: bool) -> Any:  # fmt: skip
    """The maps of one metric of one ROI: a panel per pair of keys (one key: a strip).

    ``unit_range``: the metric lives in [0, 1] (FMI, FDI, MMP), and every panel shares that
    colour scale (widened to a value outside it); else the scale spans the values.
    """
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    keys = list(values)
    pairs: list[tuple[int, ...]] = list(itertools.combinations(range(len(keys)), 2)) or [(0,)]
    finite = grid[np.isfinite(grid)]
    lo = float(finite.min()) if finite.size else 0.0
    hi = float(finite.max()) if finite.size else 1.0
    if unit_range:
        lo, hi = min(lo, 0.0), max(hi, 1.0)
    norm = Normalize(lo, hi if hi > lo else lo + 1.0)
    digits = ".3f" if unit_range else ".3g"  # a fraction: 0.000, never 5.37e-16
    cols = min(len(pairs), 3)
    rows = math.ceil(len(pairs) / cols)
    if len(keys) == 1:  # one strip of cells
        size = (min(max(4.0, 0.8 * len(values[keys[0]]) + 2.0), 12.0), 2.2)
    else:
        size = (3.6 * cols + 1.2, 3.1 * rows + 0.8)
    fig = Figure(figsize=size, layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    image = None
    for ax, pair in zip(axes, pairs, strict=False):
        if len(pair) == 1:
            xs, cells = list(values[keys[0]]), _mean_over(grid, (0,))[None, :]
            image = _panel(ax, cells, xs, [""], keys[0], None, norm, digits)
        else:
            i, j = pair  # rows: key i, columns: key j
            cells = _mean_over(grid, (i, j))
            image = _panel(ax, cells, list(values[keys[j]]), list(values[keys[i]]), keys[j],
                           keys[i], norm, digits)  # fmt: skip
        ax.set_gid("-".join(keys[k] for k in pair))
    for ax in axes[len(pairs) :]:
        ax.set_visible(False)
    assert image is not None  # at least one panel
    fig.colorbar(image, ax=axes[: len(pairs)].tolist(), shrink=0.8, label=metric)
    others = " (each cell: the mean over the other keys)" if len(keys) > 2 else ""
    fig.suptitle(f"{metric} of ROI {roi}{others}", fontsize="medium")
    return fig
