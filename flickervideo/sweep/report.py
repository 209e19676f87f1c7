"""A sweep's figures and ``summary.md``: maps of every metric, and the metric test report.

Exports :func:`report_contents`, :class:`Contents`, :func:`write_report` and
:func:`user_outputs`. Into ``figures/`` (drawn by :mod:`~flickervideo.sweep.figures`):

- for a grid of one axis, a line plot of every metric over it;
- for each pair of axes (a grid's axes of two values or more, or a sample's ranges, binned), a
  heat map of every metric with the other axes reduced by their minimum, mean and maximum
  (three panels, named on the figure);
- for every metric that is not a built-in and has a direction, its agreement with FMI, FDI and
  each MMP: hexbin scatter plots with Spearman's rank correlation of the ranks oriented by each
  metric's direction (high = worse for both), and, in ``summary.md``, the configurations where
  the two disagree most, with their parameters.

A metric that is constant over the sweep (``saturated`` in a sweep that never clips) has no
figure: ``summary.md`` says its value in one line. ``summary.md`` also states where the run's
time went (:class:`~flickervideo.sweep.clock.RunTiming`), as ``sweep.json`` and the command's
closing line do. This metric test report is what the seed paper did by hand for three metrics.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .aggregate import (
    REFERENCE_OUTPUTS,
    Agreement,
    Stats,
    agreement,
    metric_columns,
    pair_grid,
    statistics,
    value_label,
)
from .clock import RunTiming
from .directions import output_directions
from .engine import SweepPlan
from .figures import ORIENTATION, agreement_figure, line_figure, map_figure, rho_text
from .spec import metric_spec
from .undefined import with_fdi_undefined

__all__ = [
    "BUILTIN_OUTPUTS",
    "Contents",
    "draw_figures",
    "report_contents",
    "user_outputs",
    "write_report",
]

_MAX_PAIRS = 6
#: Outputs of the built-in metrics besides the reference ones.
BUILTIN_OUTPUTS = ("saturated", "percent_flicker", "apparent_frequency", "dominant_frequency",
                   "x_min_any_phase", "x_max_any_phase")  # fmt: skip
_Phase = Callable[[str, int, str], None]


def _axes(plan: SweepPlan) -> list[str]:
    """The axes the figures are drawn over: a grid's of two values or more, a sample's all."""
    space = plan.space
    if space.kind != "grid":
        return list(space.paths)
    return [p for p, a in zip(space.paths, space.axes, strict=True) if len(a) > 1]


def user_outputs(columns: list[str]) -> list[str]:
    """The outputs of the metrics that are not built in (the ones a metric test is for)."""
    known = {*REFERENCE_OUTPUTS, *BUILTIN_OUTPUTS}
    return [
        c for c in columns if c not in known and not c.startswith("mmp_") and "_phase_avg" not in c
    ]


@dataclass(frozen=True)
class Contents:
    """What a sweep's report holds, before any figure is drawn.

    ``figures`` are (file name, function drawing the matplotlib figure), in order, so that
    their number is known before the first is drawn.
    """

    stats: dict[str, Stats]
    directions: dict[str, str | None]
    tests: list[list[Agreement]]
    figures: list[tuple[str, Callable[[], Any]]]


def report_contents(
    plan: SweepPlan,
    folder: Path,
    *,
    directions: dict[str, str | None] | None = None,
    references: tuple[str, ...] = REFERENCE_OUTPUTS,
    prefix: str = "",
    results: Any = None,
) -> Contents:
    """The statistics, directions, metric tests and figures of the sweep in ``folder``.

    A campaign sweep's view of one ROI (:mod:`~flickervideo.sweep.campaign_report`) gives its
    ``directions``, the built-in outputs a user metric is tested against (``references``; the
    others in its rows are not user metrics either), a ``prefix`` of its figures' names and
    ``results``: its rows as an Arrow table already in memory, read instead of the folder's.
    """
    if results is None:
        results = folder / "results"
    metrics = metric_columns(plan, results)
    stats = statistics(results, metrics)
    if directions is None:
        directions = output_directions(plan)
    drawn = [m for m in metrics if stats[m].finite and not stats[m].constant]
    figures: list[tuple[str, Callable[[], Any]]] = []
    axes = _axes(plan)
    if plan.space.kind == "grid" and len(plan.space.paths) == 1 and axes and drawn:
        draw = functools.partial(line_figure, plan, results, axes[0], drawn)
        figures.append((f"{prefix}metrics_over_{axes[0]}.png", draw))
    more = len(plan.space.paths) > 2
    reduced = "over the other axes" if more else None
    if plan.space.kind != "grid":
        reduced = "in each bin" + (" and over the other axes" if more else "")
    for x, y in list(itertools.combinations(axes, 2))[:_MAX_PAIRS]:
        for m in drawn:
            draw = functools.partial(_map, plan, results, m, x, y, reduced)
            figures.append((f"{prefix}map_{m}_{x}_{y}.png", draw))
    tests = []
    for u in user_outputs(metrics):
        if stats[u].constant or u in references:  # no ranks to compare: its one line says so
            continue
        others = [o for o in references if o in metrics]
        items = agreement(plan, results, u, others, directions=directions)
        if items:
            draw = functools.partial(agreement_figure, items)
            figures.append((f"{prefix}agreement_{u}.png", draw))
            tests.append(items)
    return Contents(stats, directions, tests, figures)


def _map(
    plan: SweepPlan,
    results: Path,
    m: str,
    x: str,
    y: str,
    reduced: str | None,
    *,
    reuse: Any = None,
) -> Any:
    return map_figure(pair_grid(plan, results, m, x, y), m, reduced, reuse=reuse)


def draw_figures(
    figures: list[tuple[str, Callable[..., Any]]],
    into: Path,
    progress: Callable[[int], None] | None = None,
) -> list[str]:
    """Draw and save each figure into ``into`` (a folder's ``figures/``), in order.

    A heat map is drawn into the one before it where that is a map over the same axes (the
    maps of one pair come one after the other). Returns the files, as ``figures/<name>``.
    """
    written, last = [], None
    for name, draw in figures:
        maps = isinstance(draw, functools.partial) and draw.func is _map
        last = draw(reuse=last) if maps else draw()
        last.savefig(into / name, dpi=100)
        written.append(f"figures/{name}")
        if progress is not None:
            progress(1)
    return written


def write_report(
    plan: SweepPlan,
    folder: Path,
    *,
    timing: RunTiming | None = None,
    phase: _Phase | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[str]:
    """Write ``figures/`` and ``summary.md`` of the sweep whose results are in ``folder``.

    Parameters
    ----------
    timing : RunTiming, optional
        The run's times; stopped here (:meth:`~flickervideo.sweep.clock.RunTiming.finish`)
        once the figures are drawn, and stated in the summary.
    phase, progress : callable, optional
        As :func:`~flickervideo.sweep.run_sweep`'s: ``phase("summarising the results", 0,
        "")``, then ``phase("drawing the report", figures, "figure")`` and ``progress(0)``,
        ``progress(1)`` per figure drawn.

    Returns
    -------
    list of str
        The files written, relative to ``folder``.
    """
    if phase is not None:
        phase("summarising the results", 0, "")
    contents = report_contents(plan, folder)
    figures = folder / "figures"
    figures.mkdir(exist_ok=True)
    if phase is not None:
        phase("drawing the report", len(contents.figures), "figure")
    if progress is not None:
        progress(0)  # nothing drawn before (the runs' first call: what an earlier run did)
    written = draw_figures(contents.figures, figures, progress)
    if timing is not None:
        timing.finish()
    text = _summary(plan, contents, written, timing)
    text = with_fdi_undefined(text, plan, folder / "results")  # how many configurations, and why
    (folder / "summary.md").write_text(text, encoding="utf-8")
    return [*written, "summary.md"]


def _summary(
    plan: SweepPlan, contents: Contents, figures: list[str], timing: RunTiming | None
) -> str:
    s = plan.sweep
    named = ", ".join(_metric_name(m) for m in s.metrics)
    lines = [f"# Sweep {s.name}: summary\n"]
    if s.description:
        lines.append(f"{s.description}\n")
    lines.append(
        f"{plan.n} configurations ({plan.space.kind} over {', '.join(plan.space.paths)}); light "
        f"{s.light.kind}; {s.camera.frames} frames; metrics {named}.\n"
    )
    if timing is not None:
        lines.append(f"Time: {timing.text()}.\n")
    lines += _metrics_table(contents)
    for items in contents.tests:
        lines += _test_section(plan, items)
    lines.append("## Files\n")
    lines.append("- `results/`: Parquet, one row per configuration.")
    lines += [f"- `{f}`" for f in figures]
    return "\n".join(lines) + "\n"


def _metric_name(item: Any) -> str:
    name, higher_is = metric_spec(item)
    return name if higher_is is None else f"{name} (higher is {higher_is})"


def _metrics_table(contents: Contents) -> list[str]:
    """The range of every output, then one line per output that no figure shows."""
    lines = ["## Metrics over all configurations\n", "| output | higher is | min | mean | max |",
             "| --- | --- | --- | --- | --- |"]  # fmt: skip
    for name, st in contents.stats.items():
        way = contents.directions.get(name) or "-"
        lines.append(f"| {name} | {way} | {st.minimum:.4g} | {st.mean:.4g} | {st.maximum:.4g} |")
    lines.append("")
    notes = _notes(contents)
    if notes:
        lines += [*notes, ""]
    return lines


def _notes(contents: Contents) -> list[str]:
    """Lines about outputs the figures leave out: constant ones, ones never defined."""
    lines = []
    for name, st in contents.stats.items():
        if st.constant:
            lines.append(f"- {name}: {value_label(st.minimum)} in every configuration (no figure)")
        elif not st.finite:
            lines.append(f"- {name}: no value (NaN) in any configuration (no figure)")
    return lines


def _test_section(plan: SweepPlan, items: list[Agreement]) -> list[str]:
    u, way = items[0].metric, items[0].metric_higher_is
    lines = [f"## Metric test: {u}\n",
             f"{u}: higher is {way}. Rank agreement with the built-in metrics over "
             f"{items[0].rows} configurations ({ORIENTATION}):\n",
             "| against | higher is | rho |", "| --- | --- | --- |"]  # fmt: skip
    lines += [f"| {a.other} | {a.other_higher_is} | {rho_text(a.rho)} |" for a in items]
    lines.append("")
    if any(not a.worst and a.rho != a.rho for a in items):
        lines.append("(undefined: fewer than 3 configurations, or a metric constant over them)\n")
    for a in items:
        if not a.worst:
            if a.rho == a.rho:  # not NaN: there were ranks to compare
                lines.append(f"{u} and {a.other} rank every configuration alike.\n")
            continue
        lines.append(
            f"Where {u} and {a.other} disagree most (the largest differences of their oriented "
            "ranks: one calls the configuration much worse than the other does; the difference "
            "as a fraction of the configurations):\n"
        )
        cols = ["config_id", *plan.space.paths, u, a.other]
        lines.append("| " + " | ".join([*cols, "rank difference"]) + " |")
        lines.append("|" + " --- |" * (len(cols) + 1))
        for row, gap in zip(a.worst, a.gaps, strict=True):
            lines.append("| " + " | ".join([*(_fmt(row[c]) for c in cols), f"{gap:.3f}"]) + " |")
        lines.append("")
    return lines


def _fmt(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)
