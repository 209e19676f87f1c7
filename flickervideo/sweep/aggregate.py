"""Summaries of a sweep's results, streamed over its Parquet parts (memory stays flat).

Exports :func:`metric_columns`, :func:`statistics`, :func:`overall`, :func:`axis_scale`,
:func:`is_categorical`, :func:`value_label`, :func:`pair_grid` and :func:`agreement`. Maps of a
metric over two axes accumulate the minimum, sum and count of every cell part by part: a grid's
axis given as a list of values, or of one or two values, has one equal cell per value (labelled
with it); an even axis (linspace, arange, logspace on a log scale) has cells whose edges are the
midpoints of its values. The agreement of two metrics uses a deterministic subsample of at most
:data:`AGREEMENT_ROWS` configurations (every k-th id), which the outputs state, and compares
their ranks oriented by each metric's direction (high = worse for both).
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from .engine import SweepPlan
from .spec import AxisSpec

__all__ = [
    "AGREEMENT_ROWS",
    "CONSTANT_REL",
    "Agreement",
    "PairGrid",
    "Stats",
    "agreement",
    "axis_scale",
    "column_names",
    "is_categorical",
    "metric_columns",
    "overall",
    "pair_grid",
    "read_columns",
    "statistics",
    "value_label",
]

#: Most configurations used to compare two metrics (rank correlation, scatter, disagreements).
AGREEMENT_ROWS = 200_000
#: A metric whose range over the sweep is at most this fraction of its magnitude is constant
#: (values that differ only by rounding, 1e-14 of themselves): the report's axes use the same
#: (``report.html.figures.CONSTANT_REL``, a later stage, so it is not imported here).
CONSTANT_REL = 1e-9
_BINS = 40  # cells per axis of a sampled space's maps
#: The built-in outputs a user metric is compared with.
REFERENCE_OUTPUTS = ("fmi", "fdi", "mmp_on_level", "mmp_dc_equivalent", "mmp_segment_mean")
_NOT_METRICS = ("config_id", "light_mean", "apparent_frequency_hz", "x_min", "x_max", "x_mean")


#: Rows per batch of a table held in memory: as many as a Parquet dataset reads at a time, so
#: that per-batch sums are the same as when the table is read from its part.
_BATCH_ROWS = 131072


def _batches(results: Any, columns: Sequence[str]) -> Iterator[dict[str, npt.NDArray[Any]]]:
    """The columns, batch by batch, of a results folder or of its table already in memory."""
    if isinstance(results, str | os.PathLike):
        import pyarrow.dataset as ds  # heavy: loaded on first use

        batches = ds.dataset(results, format="parquet").to_batches(columns=list(columns))
    else:
        batches = results.select(list(columns)).to_batches(max_chunksize=_BATCH_ROWS)
    for batch in batches:
        yield {c: batch.column(c).to_numpy(zero_copy_only=False) for c in columns}


def read_columns(results: Any, columns: Sequence[str]) -> dict[str, npt.NDArray[Any]]:
    """Whole columns of a results folder or table, as numpy arrays (null as NaN, None)."""
    parts: dict[str, list[npt.NDArray[Any]]] = {c: [] for c in columns}
    for batch in _batches(results, columns):
        for c in columns:
            parts[c].append(batch[c])
    return {c: np.concatenate(v) if v else np.array([]) for c, v in parts.items()}


def column_names(results: Any) -> list[str]:
    """The columns of a results folder (Parquet parts) or of an Arrow table."""
    if isinstance(results, str | os.PathLike):
        import pyarrow.dataset as ds

        return list(ds.dataset(results, format="parquet").schema.names)
    return list(results.column_names)


def metric_columns(plan: SweepPlan, results: Any) -> list[str]:
    """The metric outputs among the results' columns (a folder or a table), in their order."""
    names = column_names(results)
    skip = set(_NOT_METRICS) | set(plan.space.paths)
    return [c for c in names if c not in skip and not c.startswith("x_ref_")]


class Stats(NamedTuple):
    """One column over every configuration: its range and mean (NaN ignored), its counts."""

    minimum: float
    mean: float
    maximum: float
    finite: int  # configurations with a finite value
    rows: int  # configurations

    @property
    def constant(self) -> bool:
        """Whether every configuration has the same finite value, to :data:`CONSTANT_REL`.

        A heat map of values that differ only by rounding would draw that rounding, with a
        colour bar ticked ``1e-14+1e-1``; the summary gives the value instead.
        """
        return self.finite == self.rows > 0 and _within_rounding(self.minimum, self.maximum)


def _within_rounding(lo: float, hi: float) -> bool:
    """Whether values from ``lo`` to ``hi`` are one constant, to :data:`CONSTANT_REL`."""
    return hi - lo <= CONSTANT_REL * max(abs(lo), abs(hi))


def _flat(v: npt.NDArray[np.float64]) -> bool:
    """Whether the (n >= 1,) values are one constant, to :data:`CONSTANT_REL`."""
    return _within_rounding(float(v.min()), float(v.max()))


def statistics(results: Path, columns: Sequence[str]) -> dict[str, Stats]:
    """The :class:`Stats` of each column (one pass over the parts)."""
    lo = {c: np.inf for c in columns}
    hi = {c: -np.inf for c in columns}
    total = dict.fromkeys(columns, 0.0)
    count = dict.fromkeys(columns, 0)
    rows = 0
    for batch in _batches(results, columns):
        for c in columns:
            v = batch[c].astype(np.float64)
            v = v[np.isfinite(v)]
            if v.size:
                lo[c], hi[c] = min(lo[c], float(v.min())), max(hi[c], float(v.max()))
                total[c] += float(v.sum())
                count[c] += v.size
        rows += len(batch[columns[0]]) if columns else 0
    return {
        c: Stats(lo[c], total[c] / count[c] if count[c] else np.nan, hi[c], count[c], rows)
        for c in columns
    }


def overall(results: Path, columns: Sequence[str]) -> dict[str, tuple[float, float, float]]:
    """(min, mean, max) of each column over every configuration (NaN ignored)."""
    return {c: (s.minimum, s.mean, s.maximum) for c, s in statistics(results, columns).items()}


def axis_scale(plan: SweepPlan, axis: str) -> str:
    """``log`` for an axis given as a logspace (or a range sampled on a log scale)."""
    space = plan.space
    if space.kind == "grid":
        spec: Any = (plan.sweep.axes or {})[axis]
        return "log" if isinstance(spec, AxisSpec) and spec.logspace is not None else "linear"
    return space.ranges[space.paths.index(axis)][2]


def is_categorical(plan: SweepPlan, axis: str) -> bool:
    """Whether a grid's axis is drawn as one equal cell per value, labelled with it.

    It is unless it is generated evenly (linspace, arange, logspace) with three values or more:
    a list of values may be uneven (70, 89, 241, 415 Hz), and one or two values make no scale.
    """
    space = plan.space
    if space.kind != "grid":
        return False
    spec: Any = (plan.sweep.axes or {})[axis]
    return not isinstance(spec, AxisSpec) or len(space.axes[space.paths.index(axis)]) < 3


def value_label(value: Any) -> str:
    """A swept value as a tick label: as written (shortest round trip), at most 8 digits."""
    if isinstance(value, str) or not np.issubdtype(type(value), np.number):
        return str(value)
    v = float(value)
    text = repr(v).removesuffix(".0")  # the shortest text that reads back as the value
    if sum(ch.isdigit() for ch in text.split("e")[0].lstrip("-0.")) > 8:
        text = f"{v:.8g}"
    return text


def _cell_edges(values: npt.NDArray[Any], scale: str) -> npt.NDArray[np.float64]:
    """N + 1 edges around N >= 2 evenly spaced values: midpoints, ends half a step out."""
    v = np.asarray(values, dtype=np.float64)
    w = np.log(v) if scale == "log" else v
    mid = 0.5 * (w[1:] + w[:-1])
    edges = np.concatenate([[2 * w[0] - mid[0]], mid, [2 * w[-1] - mid[-1]]])
    return np.exp(edges) if scale == "log" else edges


def _cells(plan: SweepPlan, batch: dict[str, npt.NDArray[Any]], axis: str) -> tuple[Any, Any]:
    """Each row's cell along one axis, and the cells' N + 1 edges (a sample's: its bins).

    A categorical axis' cells are its values' positions, edges at -0.5, 0.5, ..., N - 0.5.
    """
    space = plan.space
    scale = axis_scale(plan, axis)
    if space.kind == "grid":
        values = space.axes[space.paths.index(axis)]
        index = np.unravel_index(batch["config_id"], space.shape)[space.paths.index(axis)]
        if is_categorical(plan, axis):
            return index, np.arange(len(values) + 1) - 0.5
        return index, _cell_edges(values, scale)
    lo, hi, _ = space.ranges[space.paths.index(axis)]
    v = batch[axis].astype(np.float64)
    if scale == "log":
        edges = np.geomspace(lo, hi, _BINS + 1)
    else:
        edges = np.linspace(lo, hi, _BINS + 1)
    return np.clip(np.searchsorted(edges, v, side="right") - 1, 0, _BINS - 1), edges


def _labels(plan: SweepPlan, axis: str) -> tuple[str, ...] | None:
    """A categorical axis' tick labels (its values), None for a continuous one."""
    if not is_categorical(plan, axis):
        return None
    return tuple(value_label(v) for v in plan.space.axes[plan.space.paths.index(axis)])


@dataclass(frozen=True)
class PairGrid:
    """A metric over two axes: per cell the minimum, mean and maximum over the other axes."""

    x: str
    y: str
    x_edges: npt.NDArray[np.float64]
    y_edges: npt.NDArray[np.float64]
    x_scale: str
    y_scale: str
    minimum: npt.NDArray[np.float64]
    mean: npt.NDArray[np.float64]
    maximum: npt.NDArray[np.float64]
    #: A categorical axis' labels, one per cell (its cells centred on 0, 1, ...); None: the
    #: axis is continuous, its edges in the axis' units.
    x_labels: tuple[str, ...] | None = None
    y_labels: tuple[str, ...] | None = None


def pair_grid(plan: SweepPlan, results: Path, metric: str, x: str, y: str) -> PairGrid:
    """The map of ``metric`` over axes ``x`` and ``y`` (streamed over the parts)."""
    cols = ["config_id", metric, x, y]
    lo = hi = total = count = None
    xl = yl = None
    for batch in _batches(results, list(dict.fromkeys(cols))):
        ix, xl = _cells(plan, batch, x)
        iy, yl = _cells(plan, batch, y)
        shape = (len(yl) - 1, len(xl) - 1)
        if lo is None or hi is None or total is None or count is None:
            lo, hi = np.full(shape, np.inf), np.full(shape, -np.inf)
            total, count = np.zeros(shape), np.zeros(shape)
        v = batch[metric].astype(np.float64)
        ok = np.isfinite(v)
        # flat cell indices: numpy's ufunc.at is some ten times faster on 1-D indices, and adds
        # in the rows' order as on (row, column) pairs (the same sums, bit for bit); the counts
        # are whole numbers, exact in any order
        cell, v = (iy * shape[1] + ix)[ok], v[ok]
        np.minimum.at(lo.reshape(-1), cell, v)
        np.maximum.at(hi.reshape(-1), cell, v)
        np.add.at(total.reshape(-1), cell, v)
        count += np.bincount(cell, minlength=count.size).reshape(shape)  # add.at(.., 1): slow
    assert lo is not None and hi is not None and total is not None and count is not None
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    lo[count == 0] = np.nan
    hi[count == 0] = np.nan
    xs, ys = (("linear" if is_categorical(plan, a) else axis_scale(plan, a)) for a in (x, y))
    return PairGrid(x, y, np.asarray(xl), np.asarray(yl), xs, ys, lo, mean, hi,
                    _labels(plan, x), _labels(plan, y))  # fmt: skip


@dataclass(frozen=True)
class Agreement:
    """How a metric agrees with another over a subsample, on ranks oriented high = worse.

    ``rho`` is Spearman's rank correlation of the oriented values: +1 when the two order the
    configurations the same way from fine to worst, whichever way each points. ``worst`` are
    the configurations whose oriented ranks differ most (only those that differ), with their
    parameters; ``gaps`` their rank differences as fractions of the configurations. A tied
    value holds every rank its ties span, so the difference is the gap between the two ranges
    (0 where they overlap).
    """

    metric: str
    other: str
    rho: float
    rows: int
    sample: dict[str, npt.NDArray[Any]]
    worst: list[dict[str, Any]]
    gaps: list[float]
    metric_higher_is: str
    other_higher_is: str


def agreement(
    plan: SweepPlan,
    results: Path,
    metric: str,
    others: Sequence[str],
    *,
    directions: Mapping[str, str | None],
    worst: int = 10,
) -> list[Agreement]:
    """``metric`` against each of ``others``: rank correlations and the largest disagreements.

    Parameters
    ----------
    directions : mapping of str to {"better", "worse"} or None
        Which way each output points (:func:`~flickervideo.sweep.directions.output_directions`);
        values are negated where higher is better, so that high = worse for both. Outputs
        without a direction are left out.
    worst : int
        The most disagreements listed.
    """
    from scipy.stats import rankdata, spearmanr  # heavy: loaded on first use

    others = [o for o in others if directions.get(o) is not None]
    if directions.get(metric) is None or not others:
        return []
    sign = {c: -1.0 if directions[c] == "better" else 1.0 for c in [metric, *others]}
    step = max(plan.n // AGREEMENT_ROWS, 1)
    cols = list(dict.fromkeys(["config_id", metric, *others, *plan.space.paths]))
    parts: dict[str, list[Any]] = {c: [] for c in cols}
    for batch in _batches(results, cols):
        keep = batch["config_id"] % step == 0
        for c in cols:
            parts[c].append(batch[c][keep])
    data = {c: np.concatenate(v) for c, v in parts.items()}
    out = []
    for other in others:
        a, b = data[metric].astype(np.float64), data[other].astype(np.float64)
        ok = np.isfinite(a) & np.isfinite(b)
        gaps = np.array([])
        order = np.array([], dtype=int)
        if ok.sum() < 3 or _flat(a[ok]) or _flat(b[ok]):  # ranks of rounding say nothing
            rho = float("nan")
        else:
            oa, ob = sign[metric] * a[ok], sign[other] * b[ok]
            rho = float(spearmanr(oa, ob).statistic)
            # a tied value holds every rank its ties span: two metrics that both put a
            # configuration among their tied best (MMP 1 for most) do not disagree about it
            lo_a, hi_a = rankdata(oa, method="min"), rankdata(oa, method="max")
            lo_b, hi_b = rankdata(ob, method="min"), rankdata(ob, method="max")
            gap = np.maximum.reduce([lo_a - hi_b, lo_b - hi_a, np.zeros(ok.sum())]) / ok.sum()
            top = np.argsort(-gap, kind="stable")[:worst]
            top = top[gap[top] > 0]  # where they agree there is nothing to list
            order, gaps = np.flatnonzero(ok)[top], gap[top]
        rows = [{c: data[c][i].item() for c in cols} for i in order]
        out.append(Agreement(metric, other, rho, int(ok.sum()), {metric: a, other: b}, rows,
                             [float(g) for g in gaps], str(directions[metric]),
                             str(directions[other])))  # fmt: skip
    return out
