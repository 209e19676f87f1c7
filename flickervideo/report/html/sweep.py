"""The page of a sweep: its metrics' ranges, its figures and the metric test report.

Exports :func:`sweep_page`. The sweep is rebuilt from its resolved file (``sweep.json``), the
tables are computed from ``results/`` as the sweep's own summary does (streamed over the
parts), and the figures of ``figures/`` are inlined. Every user metric with a direction is
tested against FMI, FDI and each MMP on ranks oriented by each metric's direction (high = worse
for both); a sweep of built-ins alone tests FMI against the others.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ...errors import FlickerVideoError
from ...sweep.aggregate import REFERENCE_OUTPUTS, agreement, metric_columns, overall
from ...sweep.figures import ORIENTATION, rho_text
from ...sweep.spec import MetricEntry
from ...sweep.undefined import fdi_undefined_line
from .page import Page, facts, figure, notes, png_uri, table
from .sources import read_json

__all__ = ["sweep_page"]


def sweep_page(folder: Path, out: Path) -> str:
    """The HTML page of the sweep in ``folder``, to be written at ``out``."""
    from ...sweep import sweep_from_dict
    from ...sweep.report import user_outputs

    rec = read_json(folder / "sweep.json")
    said: list[str] = []
    plan = None
    if "campaign" in rec:  # rows per (configuration, ROI): summary.md holds each ROI's tables
        rec = dict(rec, sweep=rec["campaign"])
        said.append(f"a campaign sweep ({rec.get('path')}): the tables of each ROI are in "
                    "summary.md; the figures are below")  # fmt: skip
    else:
        try:
            plan = sweep_from_dict(rec["sweep"], name=str(rec["sweep"].get("name", folder.name)))
        except (FlickerVideoError, KeyError) as exc:
            said.append(f"the sweep could not be rebuilt from sweep.json ({exc}): figures only")
    page = Page(
        f"Sweep: {rec.get('sweep', {}).get('name', folder.name)}",
        f"{folder}: {rec.get('configurations')} configurations",
    )
    page.add("overview", "Overview", _overview(rec) + notes(said))
    results = folder / "results"
    if plan is not None:
        outputs = metric_columns(plan, results)
        stats = overall(results, outputs)
        rows = [[k, lo, mean, hi] for k, (lo, mean, hi) in stats.items()]
        undefined = fdi_undefined_line(plan, results)  # as summary.md says it, under the table
        page.add(
            "metrics",
            "Metrics over all configurations",
            table(["output", "min", "mean", "max"], rows, table_id="metric-table")
            + notes([undefined.strip()] if undefined else []),
        )
        from ...sweep.directions import output_directions

        directions = output_directions(plan)
        users = user_outputs(outputs)
        subjects = users or (["fmi"] if "fmi" in outputs else [])
        for u in subjects:
            others = [o for o in REFERENCE_OUTPUTS if o in outputs and o != u]
            body = _test(plan, results, u, others, directions)
            if body:
                page.add(f"test-{u}", f"Metric test: {u}", body)
    figs = sorted((folder / "figures").glob("*.png"))
    page.add(
        "figures",
        "Figures",
        "".join(figure(png_uri(p.read_bytes()), p.stem.replace("_", " ")) for p in figs)
        or notes(["no figures in this folder (run the sweep from the command line for them)"]),
    )
    return page.html(
        footer=f"flickervideo {rec.get('software', {}).get('flickervideo', '')}; "
        f"swept {rec.get('created_utc', '')}"
    )


def _overview(rec: dict[str, Any]) -> str:
    s = rec.get("sweep", {})
    return facts(
        [
            ("name", s.get("name")),
            ("description", s.get("description")),
            (
                "configurations",
                f"{rec.get('configurations')} ({rec.get('space')} over "
                f"{', '.join(rec.get('axes', []))})",
            ),
            ("light", s.get("light", {}).get("kind")),
            ("frames", s.get("camera", {}).get("frames")),
            ("metrics", ", ".join(_metric(m) for m in s.get("metrics", []))),
            ("engine", rec.get("engine")),
            ("time", rec.get("timing", {}).get("text") or f"{rec.get('seconds', 0):.1f} s"),
            ("command", " ".join(rec.get("command") or [])),
        ]
    )


def _metric(item: Any) -> str:
    """A ``metrics:`` item of the resolved file, as the summary names it."""
    if isinstance(item, dict):
        entry = MetricEntry.model_validate(item)
        return f"{entry.metric} (higher is {entry.higher_is})"
    return str(item)


def _test(plan: Any, results: Path, metric: str, others: list[str],
          directions: dict[str, str | None]) -> str:  # fmt: skip
    items = agreement(plan, results, metric, others, directions=directions)
    if not items:
        return ""
    body = [
        table(
            ["against", "higher is", "Spearman rho", "configurations"],
            [[a.other, a.other_higher_is, rho_text(a.rho), a.rows] for a in items],
            sortable=False,
            caption=f"{metric}: higher is {items[0].metric_higher_is}. Rank agreement: "
            f"{ORIENTATION}.",
        )
    ]
    for a in items:
        if not a.worst:
            continue
        cols = ["config_id", *plan.space.paths, metric, a.other]
        body.append(f"<h3>Where {metric} and {a.other} disagree most</h3>")
        body.append(
            table(
                [*cols, "rank difference"],
                [[*(row[c] for c in cols), gap] for row, gap in zip(a.worst, a.gaps, strict=True)],
                caption="the largest differences of the oriented ranks, as fractions of the "
                "configurations",
            )
        )
    return "".join(body)
