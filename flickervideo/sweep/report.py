"""A sweep's figures and ``summary.md``: maps of every metric, and the metric test report.

Exports :func:`write_report`. Into ``figures/``:

- for a grid of one numeric axis, a line plot of every metric over it;
- for each pair of axes (a grid's numeric axes, or a sample's ranges, binned), a heat map of
  every metric with the other axes reduced by their minimum, mean and maximum (three panels,
  named on the figure);
- for every metric that is not a built-in, its agreement with FMI, FDI and each MMP: hexbin
  scatter plots with Spearman's rank correlation, and, in ``summary.md``, the configurations
  where the two disagree most, with their parameters.

This metric test report is what the seed paper did by hand for three metrics.
"""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np

from .aggregate import (
    REFERENCE_OUTPUTS,
    Agreement,
    agreement,
    axis_scale,
    metric_columns,
    overall,
    pair_grid,
)
from .engine import SweepPlan
from .undefined import with_fdi_undefined

__all__ = ["user_outputs", "write_report"]

_MAX_PAIRS = 6
#: Outputs of the built-in metrics besides the reference ones.
BUILTIN_OUTPUTS = ("saturated", "percent_flicker", "apparent_frequency", "dominant_frequency",
                   "x_min_any_phase", "x_max_any_phase")  # fmt: skip


def _numeric_axes(plan: SweepPlan) -> list[str]:
    space = plan.space
    if space.kind != "grid":
        return list(space.paths)
    return [
        p for p, a in zip(space.paths, space.axes, strict=True) if a.dtype != object and len(a) > 1
    ]


def user_outputs(columns: list[str]) -> list[str]:
    """The outputs of the metrics that are not built in (the ones a metric test is for)."""
    known = {*REFERENCE_OUTPUTS, *BUILTIN_OUTPUTS}
    return [
        c for c in columns if c not in known and not c.startswith("mmp_") and "_phase_avg" not in c
    ]


def _line_figure(plan: SweepPlan, results: Path, axis: str, metrics: list[str]) -> Any:
    import pyarrow.dataset as ds
    from matplotlib.figure import Figure

    table = ds.dataset(results, format="parquet").to_table(columns=[axis, *metrics])
    x = table.column(axis).to_numpy()
    order = np.argsort(x, kind="stable")
    fig = Figure(figsize=(8, 4.5), layout="constrained")
    ax = fig.subplots()
    for m in metrics:
        ax.plot(x[order], table.column(m).to_numpy().astype(float)[order], label=m, lw=1.0)
    ax.set_xscale(axis_scale(plan, axis))
    ax.set_xlabel(axis)
    ax.set_ylabel("metric (fraction)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(f"{plan.sweep.name}: metrics over {axis}", fontsize="medium")
    return fig


def _map_figure(grid: Any, metric: str, reduced: str | None) -> Any:
    """Three panels (min, mean, max over ``reduced``: what each cell spans), or one."""
    from matplotlib.figure import Figure

    if reduced is None:
        panels = [("each configuration", grid.mean)]
    else:
        stats = (("minimum", grid.minimum), ("mean", grid.mean), ("maximum", grid.maximum))
        panels = [(f"{name} {reduced}", data) for name, data in stats]
    fig = Figure(figsize=(4.4 * len(panels) + 1, 4.2), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(panels), sharey=True))
    lo = np.nanmin(grid.minimum) if np.isfinite(grid.minimum).any() else 0.0
    hi = np.nanmax(grid.maximum) if np.isfinite(grid.maximum).any() else 1.0
    for ax, (name, data) in zip(axes, panels, strict=True):
        top = hi if hi > lo else lo + 1
        mesh = ax.pcolormesh(grid.x_edges, grid.y_edges, data, vmin=lo, vmax=top,
                             cmap="viridis", shading="flat")  # fmt: skip
        ax.set_xscale(grid.x_scale)
        ax.set_yscale(grid.y_scale)
        ax.set_title(name, fontsize="small")
        ax.set_xlabel(grid.x)
    axes[0].set_ylabel(grid.y)
    fig.colorbar(mesh, ax=axes, label=metric)
    fig.suptitle(f"{metric} over {grid.x} and {grid.y}", fontsize="medium")
    return fig


def _agreement_figure(items: list[Agreement]) -> Any:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4.2 * len(items), 4.0), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(items)))
    for ax, a in zip(axes, items, strict=True):
        x, y = a.sample[a.other], a.sample[a.metric]
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.any():
            ax.hexbin(x[ok], y[ok], gridsize=40, bins="log", mincnt=1, cmap="viridis")
        ax.set_xlabel(a.other)
        ax.set_ylabel(a.metric)
        ax.set_title(f"Spearman rho {a.rho:.3f} ({a.rows} configurations)", fontsize="small")
    return fig


def write_report(plan: SweepPlan, folder: Path) -> list[str]:
    """Write ``figures/`` and ``summary.md`` of the sweep whose results are in ``folder``."""
    results = folder / "results"
    figures = folder / "figures"
    figures.mkdir(exist_ok=True)
    metrics = metric_columns(plan, results)
    written: list[str] = []

    def save(fig: Any, name: str) -> None:
        fig.savefig(figures / name, dpi=100)
        written.append(f"figures/{name}")

    axes = _numeric_axes(plan)
    if plan.space.kind == "grid" and len(plan.space.paths) == 1 and axes:
        save(_line_figure(plan, results, axes[0], metrics), f"metrics_over_{axes[0]}.png")
    more = len(plan.space.paths) > 2
    reduced = "over the other axes" if more else None
    if plan.space.kind != "grid":
        reduced = "in each bin" + (" and over the other axes" if more else "")
    for x, y in list(itertools.combinations(axes, 2))[:_MAX_PAIRS]:
        for m in metrics:
            grid = pair_grid(plan, results, m, x, y)
            save(_map_figure(grid, m, reduced), f"map_{m}_{x}_{y}.png")
    tests = []
    for u in user_outputs(metrics):
        others = [o for o in REFERENCE_OUTPUTS if o in metrics]
        items = agreement(plan, results, u, others)
        if items:
            save(_agreement_figure(items), f"agreement_{u}.png")
            tests.append(items)
    text = _summary(plan, overall(results, metrics), tests, written)
    text = with_fdi_undefined(text, plan, results)  # how many configurations, and why
    (folder / "summary.md").write_text(text, encoding="utf-8")
    return [*written, "summary.md"]


def _summary(plan: SweepPlan, stats: dict[str, Any], tests: list[list[Agreement]],
             figures: list[str]) -> str:  # fmt: skip
    s = plan.sweep
    lines = [f"# Sweep {s.name}: summary\n"]
    if s.description:
        lines.append(f"{s.description}\n")
    lines.append(
        f"{plan.n} configurations ({plan.space.kind} over {', '.join(plan.space.paths)}); light "
        f"{s.light.kind}; {s.camera.frames} frames; metrics {', '.join(s.metrics)}.\n"
    )
    lines += ["## Metrics over all configurations\n", "| output | min | mean | max |",
              "| --- | --- | --- | --- |"]  # fmt: skip
    for name, (lo, mean, hi) in stats.items():
        lines.append(f"| {name} | {lo:.4g} | {mean:.4g} | {hi:.4g} |")
    lines.append("")
    for items in tests:
        lines += _test_section(plan, items)
    lines.append("## Files\n")
    lines.append("- `results/`: Parquet, one row per configuration.")
    lines += [f"- `{f}`" for f in figures]
    return "\n".join(lines) + "\n"


def _test_section(plan: SweepPlan, items: list[Agreement]) -> list[str]:
    u = items[0].metric
    lines = [f"## Metric test: {u}\n",
             f"Rank agreement with the built-in metrics (Spearman's rho over {items[0].rows} "
             "configurations; 1: the same order, 0: unrelated, -1: reversed):\n",
             "| against | rho |", "| --- | --- |"]  # fmt: skip
    lines += [f"| {a.other} | {a.rho:.3f} |" for a in items]
    lines.append("")
    for a in items:
        if not a.worst:
            continue
        lines.append(f"Where {u} and {a.other} disagree most (largest difference of ranks):\n")
        cols = ["config_id", *plan.space.paths, u, a.other]
        lines.append("| " + " | ".join(cols) + " |")
        lines.append("|" + " --- |" * len(cols))
        for row in a.worst:
            lines.append("| " + " | ".join(_fmt(row[c]) for c in cols) + " |")
        lines.append("")
    return lines


def _fmt(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)
