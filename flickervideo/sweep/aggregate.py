"""Summaries of a sweep's results, streamed over its Parquet parts (memory stays flat).

Exports :func:`metric_columns`, :func:`overall`, :func:`pair_grid` and :func:`agreement`.
Maps of a metric over two axes accumulate the minimum, sum and count of every cell part by
part; the agreement of two metrics uses a deterministic subsample of at most
:data:`AGREEMENT_ROWS` configurations (every k-th id), which the outputs state.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .engine import SweepPlan
from .spec import AxisSpec

__all__ = ["AGREEMENT_ROWS", "Agreement", "agreement", "metric_columns", "overall", "pair_grid"]

#: Most configurations used to compare two metrics (rank correlation, scatter, disagreements).
AGREEMENT_ROWS = 200_000
_BINS = 40  # cells per axis of a sampled space's maps
#: The built-in outputs a user metric is compared with.
REFERENCE_OUTPUTS = ("fmi", "fdi", "mmp_on_level", "mmp_dc_equivalent", "mmp_segment_mean")
_NOT_METRICS = ("config_id", "light_mean", "apparent_frequency_hz", "x_min", "x_max", "x_mean")


def _batches(results: Path, columns: Sequence[str]) -> Iterator[dict[str, npt.NDArray[Any]]]:
    import pyarrow.dataset as ds  # heavy: loaded on first use

    for batch in ds.dataset(results, format="parquet").to_batches(columns=list(columns)):
        yield {c: batch.column(c).to_numpy(zero_copy_only=False) for c in columns}


def metric_columns(plan: SweepPlan, results: Path) -> list[str]:
    """The metric outputs among the results' columns, in their order."""
    import pyarrow.dataset as ds

    names = ds.dataset(results, format="parquet").schema.names
    skip = set(_NOT_METRICS) | set(plan.space.paths)
    return [c for c in names if c not in skip and not c.startswith("x_ref_")]


def overall(results: Path, columns: Sequence[str]) -> dict[str, tuple[float, float, float]]:
    """(min, mean, max) of each column over every configuration (NaN ignored)."""
    lo = {c: np.inf for c in columns}
    hi = {c: -np.inf for c in columns}
    total = dict.fromkeys(columns, 0.0)
    count = dict.fromkeys(columns, 0)
    for batch in _batches(results, columns):
        for c in columns:
            v = batch[c].astype(np.float64)
            v = v[np.isfinite(v)]
            if v.size:
                lo[c], hi[c] = min(lo[c], float(v.min())), max(hi[c], float(v.max()))
                total[c] += float(v.sum())
                count[c] += v.size
    return {c: (lo[c], total[c] / count[c] if count[c] else np.nan, hi[c]) for c in columns}


def axis_scale(plan: SweepPlan, axis: str) -> str:
    """``log`` for an axis given as a logspace (or a range sampled on a log scale)."""
    space = plan.space
    if space.kind == "grid":
        spec: Any = (plan.sweep.axes or {})[axis]
        return "log" if isinstance(spec, AxisSpec) and spec.logspace is not None else "linear"
    return space.ranges[space.paths.index(axis)][2]


def _cell_edges(values: npt.NDArray[Any], scale: str) -> npt.NDArray[np.float64]:
    """N + 1 edges around N grid values: midpoints (geometric on a log scale), ends mirrored."""
    v = np.asarray(values, dtype=np.float64)
    w = np.log(v) if scale == "log" else v
    if w.size < 2:
        w = np.array([w[0] - 0.5, w[0] + 0.5]) if scale != "log" else w[0] + np.array([-0.5, 0.5])
        return np.exp(w) if scale == "log" else w
    mid = 0.5 * (w[1:] + w[:-1])
    edges = np.concatenate([[2 * w[0] - mid[0]], mid, [2 * w[-1] - mid[-1]]])
    return np.exp(edges) if scale == "log" else edges


def _cells(plan: SweepPlan, batch: dict[str, npt.NDArray[Any]], axis: str) -> tuple[Any, Any]:
    """Each row's cell along one axis, and the cells' N + 1 edges (a sample's: its bins)."""
    space = plan.space
    scale = axis_scale(plan, axis)
    if space.kind == "grid":
        values = space.axes[space.paths.index(axis)]
        index = np.unravel_index(batch["config_id"], space.shape)[space.paths.index(axis)]
        return index, _cell_edges(values, scale)
    lo, hi, _ = space.ranges[space.paths.index(axis)]
    v = batch[axis].astype(np.float64)
    if scale == "log":
        edges = np.geomspace(lo, hi, _BINS + 1)
    else:
        edges = np.linspace(lo, hi, _BINS + 1)
    return np.clip(np.searchsorted(edges, v, side="right") - 1, 0, _BINS - 1), edges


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
        np.minimum.at(lo, (iy[ok], ix[ok]), v[ok])
        np.maximum.at(hi, (iy[ok], ix[ok]), v[ok])
        np.add.at(total, (iy[ok], ix[ok]), v[ok])
        np.add.at(count, (iy[ok], ix[ok]), 1)
    assert lo is not None and hi is not None and total is not None and count is not None
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, total / np.maximum(count, 1), np.nan)
    lo[count == 0] = np.nan
    hi[count == 0] = np.nan
    scales = axis_scale(plan, x), axis_scale(plan, y)
    return PairGrid(x, y, np.asarray(xl), np.asarray(yl), *scales, lo, mean, hi)


@dataclass(frozen=True)
class Agreement:
    """How a metric agrees with another over a subsample: Spearman's rho, and the worst rows."""

    metric: str
    other: str
    rho: float
    rows: int
    sample: dict[str, npt.NDArray[Any]]
    worst: list[dict[str, Any]]


def agreement(plan: SweepPlan, results: Path, metric: str, others: Sequence[str],
              *, worst: int = 10) -> list[Agreement]:  # fmt: skip
    """``metric`` against each of ``others``: rank correlations and the largest disagreements.

    The disagreements are the configurations whose ranks differ most, with their parameters.
    """
    from scipy.stats import rankdata, spearmanr  # heavy: loaded on first use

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
        if ok.sum() < 3 or np.ptp(a[ok]) == 0 or np.ptp(b[ok]) == 0:
            rho = float("nan")
            order = np.array([], dtype=int)
        else:
            rho = float(spearmanr(a[ok], b[ok]).statistic)
            ra, rb = rankdata(a[ok]) / ok.sum(), rankdata(b[ok]) / ok.sum()
            order = np.flatnonzero(ok)[np.argsort(-np.abs(ra - rb), kind="stable")[:worst]]
        rows = [{c: data[c][i].item() for c in cols} for i in order]
        out.append(Agreement(metric, other, rho, int(ok.sum()), {metric: a, other: b}, rows))
    return out
