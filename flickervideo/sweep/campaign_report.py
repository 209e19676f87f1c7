"""A campaign sweep's figures and ``summary.md``: the sweep report, once per ROI shown.

Exports :func:`write_campaign_report` and :data:`MAX_ROIS`. A campaign sweep has one row per
(configuration, ROI[, plane]); the maps over the axes and the oriented metric test
(:mod:`~flickervideo.sweep.report`) are drawn for each ROI's rows (the first plane of a CFA
ROI), up to :data:`MAX_ROIS` ROIs in the scene's order (the summary says which were left
out). Each ROI's figures are named ``<roi>__<figure>.png``. Measured metrics are drawn
(``fmi``, ``fdi``, ``mmp``, ``fdi_x_dark``, ``saturated`` and the plug-ins' outputs); a user
metric is tested against FMI, FDI against the dark level and MMP.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..metrics import get_metric
from .campaign import CampaignSweep
from .clock import RunTiming
from .report import Contents, _metrics_table, _test_section, draw_figures, report_contents

__all__ = ["MAX_ROIS", "write_campaign_report"]

#: The most ROIs a report draws.
MAX_ROIS = 4
#: The most bytes of ROI tables the report holds in memory (their figures are drawn after all
#: are read); the others are written to a temporary Parquet part and streamed, so that a
#: report's memory does not grow with the campaign's size.
_HELD_BYTES = 256 * 2**20
#: The row columns that are not drawn (identity, statistics, references, truth).
_NOT_DRAWN = {"roi", "plane", "x_mean", "x_min", "x_max", "x_ref_off", "x_ref_on",
              "dominant_frequency_hz"}  # fmt: skip
_REFERENCES = ("fmi", "fdi_x_dark", "mmp")
_BUILTIN = {"fmi": "fmi", "fdi": "fdi", "fdi_x_dark": "fdi", "mmp": "mmp",
            "saturated": "saturated"}  # fmt: skip


@dataclass(frozen=True)
class _Declared:
    """What the report reads of a sweep file, for one ROI's view."""

    name: str
    axes: Any
    metrics: list[Any]
    description: str | None


@dataclass(frozen=True)
class _View:
    """One ROI's rows as the sweep report reads a sweep: its space, size and declaration."""

    space: Any
    n: int
    sweep: _Declared


def _directions(sweep: CampaignSweep, columns: list[str]) -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for c in columns:
        if c in _BUILTIN:
            out[c] = get_metric(_BUILTIN[c]).direction(c if c != "fdi_x_dark" else "fdi")
    for metric in sweep.metrics:
        for c in columns:
            if c not in out:
                way = metric.direction(c)
                if way is not None:
                    out[c] = way
    return out


def _roi_table(results: Path, roi: str, keep: list[str]) -> tuple[Any, list[str]]:
    """One ROI's rows (its first plane), in memory, and the columns left out.

    Those are the columns that hold no value in any of its rows (``fdi`` without an off
    reference, ``fdi_x_dark`` of a steady light). One contiguous table: its batches are then
    those of a Parquet part (:mod:`~flickervideo.sweep.aggregate` sums per batch).
    """
    import pyarrow.compute as pc
    import pyarrow.dataset as ds

    columns = list(dict.fromkeys([*keep, "plane"]))  # not the truth nor statistics: unread
    table = ds.dataset(results, format="parquet").to_table(
        columns=columns, filter=pc.field("roi") == roi
    )
    planes = [p for p in table.column("plane").unique().to_pylist() if p is not None]
    if planes:
        table = table.filter(pc.field("plane") == planes[0])
    empty = [c for c in keep if table.column(c).null_count == table.num_rows]
    kept = [c for c in keep if c not in empty]
    return table.select(kept).combine_chunks(), empty


def _spill(table: Any, tmp: Path) -> Path:
    """An ROI's table written as a results folder of one part (read back batch by batch)."""
    import pyarrow.parquet as pq

    into = tmp / str(len(list(tmp.iterdir()))) / "results"
    into.mkdir(parents=True)
    pq.write_table(table, into / "part-000000.parquet")
    return into


def _empty_line(empty: list[str]) -> list[str]:
    """The line about an ROI's columns without any value."""
    if not empty:
        return []
    why = {"fdi": "fdi: measure has no off reference for this ROI",
           "fdi_x_dark": "fdi_x_dark: a steady light has no off level"}  # fmt: skip
    said = "; ".join(why[c] for c in empty if c in why)
    why_text = f" ({said})" if said else ""
    return [f"No value in any row (no table, no figure): {', '.join(empty)}{why_text}.\n"]


def write_campaign_report(
    sweep: CampaignSweep,
    folder: Path,
    *,
    timing: RunTiming | None = None,
    phase: Callable[[str, int, str], None] | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[str]:
    """Write ``figures/`` and ``summary.md`` of the campaign sweep in ``folder``.

    As :func:`~flickervideo.sweep.report.write_report`: ``phase`` and ``progress`` follow the
    summary and the figures; the files written are returned, relative to ``folder``.
    """
    import pyarrow.dataset as ds

    if phase is not None:
        phase("summarising the results", 0, "")
    results = folder / "results"
    names = ds.dataset(results, format="parquet").schema.names
    rois = list(dict.fromkeys(ds.dataset(results).to_table(columns=["roi"])["roi"].to_pylist()))
    shown = rois[:MAX_ROIS]
    keep = [c for c in names if c not in _NOT_DRAWN and not c.startswith("truth_")]
    directions = _directions(sweep, keep)
    view = _View(sweep.space, sweep.n, _Declared(sweep.name, sweep.plan.campaign.axes,
                                                 list(sweep.plan.campaign.metrics or []),
                                                 sweep.plan.campaign.description))  # fmt: skip
    figures = folder / "figures"
    figures.mkdir(exist_ok=True)
    written: list[str] = []
    sections: list[str] = []
    with tempfile.TemporaryDirectory(prefix="flickervideo-sweep-report-") as tmp:
        contents: list[Contents] = []
        empties = []
        held = 0
        for roi in shown:
            table, empty = _roi_table(results, roi, keep)
            empties.append(empty)
            held += table.nbytes
            got = report_contents(
                view,  # type: ignore[arg-type]  # what the report reads of a sweep plan
                folder,
                directions=directions,
                references=_REFERENCES,
                prefix=f"{roi}__",
                results=table if held <= _HELD_BYTES else _spill(table, Path(tmp)),
            )
            contents.append(got)
        if phase is not None:
            phase("drawing the report", sum(len(c.figures) for c in contents), "figure")
        if progress is not None:
            progress(0)
        for roi, c, empty in zip(shown, contents, empties, strict=True):
            written += draw_figures(c.figures, figures, progress)
            sections += [f"## ROI {roi}\n", *_metrics_table(c), *_empty_line(empty)]
            for items in c.tests:
                sections += _test_section(view, items)  # type: ignore[arg-type]
    if timing is not None:
        timing.finish()
    text = _summary(sweep, rois, shown, sections, written, timing)
    (folder / "summary.md").write_text(text, encoding="utf-8")
    return [*written, "summary.md"]


def _summary(
    sweep: CampaignSweep,
    rois: list[str],
    shown: list[str],
    sections: list[str],
    figures: list[str],
    timing: RunTiming | None,
) -> str:
    c = sweep.plan.campaign
    scene = sweep.plan.scene.get("name", sweep.plan.scene_name)
    lines = [f"# Sweep {sweep.name}: summary\n"]
    if c.description:
        lines.append(f"{c.description}\n")
    lines.append(
        f"{sweep.n} configurations ({sweep.space.kind} over {', '.join(sweep.space.paths)}) of "
        f"the scene {scene}; ROIs {', '.join(rois)}; evaluated {sweep.path_note}."
        "\n"
    )
    if len(shown) < len(rois):
        lines.append(
            f"The figures show the first {len(shown)} ROIs ({', '.join(shown)}); the results "
            f"hold all {len(rois)}.\n"
        )
    if timing is not None:
        lines.append(f"Time: {timing.text()}.\n")
    lines += sections
    lines.append("## Files\n")
    lines.append("- `results/`: Parquet, one row per (configuration, ROI[, CFA plane]).")
    lines += [f"- `{f}`" for f in figures]
    return "\n".join(lines) + "\n"
