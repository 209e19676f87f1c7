"""The page of a dataset folder (``flickervideo dataset``): its index, its renders, its maps.

Exports :func:`dataset_page` and :func:`render_folders`. What it shows:

- the index (``index/``, Parquet, read with pyarrow alone) as a sortable table, one row per
  configuration and ROI; each configuration id links to its render's page,
  ``renders/<id>/report.html`` (relative to the page), or, while that page is not made, to the
  render's folder. The page does not make those pages by itself: each measures its render's
  output and draws its figures, seconds a render, so a 64-render dataset would wait minutes for
  pages nobody asked for; the page says how many are made and that ``flickervideo report DIR
  --renders`` makes them all first (each render folder, :func:`render_folders`, then this page);
- the metric maps of a grid dataset (:mod:`~flickervideo.report.html.maps`): per ROI, each
  metric (FMI, FDI, MMP and the extra metrics) over every pair of swept keys, one equal cell per
  swept value. A sampled dataset has no grid; its points are in the table.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...errors import InputError
from . import figures as fig
from .maps import axis_values, map_figure, metric_grid
from .page import Cell, Page, cell, esc, facts, figure, notes, table
from .sources import read_json, relative_url

__all__ = ["MAX_MAP_ROIS", "MAX_ROWS", "dataset_page", "render_folders"]

#: The index table shows at most this many rows (all are in ``index/``).
MAX_ROWS = 5000
#: Metric maps are drawn for at most this many ROIs (the first, in the index's order).
MAX_MAP_ROIS = 16
#: The built-in metrics of an index row; the columns after ``mmp`` are the extra metrics.
_BUILTIN = ("fmi", "fdi", "mmp")


def dataset_page(folder: Path, out: Path) -> str:
    """The HTML page of the dataset in ``folder``, to be written at ``out``."""
    rec = read_json(folder / "dataset.json")
    spec = rec.get("dataset") or {}
    columns, rows = _index(folder / "index")
    name = str(spec.get("name") or folder.name)
    page = Page(
        f"Dataset: {name}",
        f"{folder}: {rec.get('configurations')} renders of one scene over "
        f"{len(rec.get('axes') or [])} swept keys, {len(rows)} index rows",
    )
    page.add("overview", "Overview", _overview(rec, spec))
    page.add("index", "Index", _index_table(folder, out, columns, rows))
    axes = [str(k) for k in rec.get("axes") or []]
    metrics = _metrics(columns)
    page.add("maps", "Metric maps", _maps(rec, axes, metrics, rows))
    return page.html(
        footer=f"flickervideo {rec.get('software', {}).get('flickervideo', '')}; "
        f"rendered {rec.get('created_utc', '')}"
    )


def render_folders(folder: Path) -> list[Path]:
    """The render folder of each configuration of the dataset in ``folder``, by id.

    As the index names them (its ``path``, relative to the dataset); the pages of these are the
    ones the dataset page links to.
    """
    _, rows = _index(folder / "index")
    return list(_renders(folder, rows).values())


def _index(path: Path) -> tuple[list[str], list[dict[str, Any]]]:
    """The index's columns and rows (by configuration, then ROI as the render lists them)."""
    import pyarrow.parquet as pq  # heavy: only for this page

    try:
        t = pq.read_table(path)
    except (OSError, ValueError) as exc:  # pyarrow's errors are both
        raise InputError(f"{path}: the index cannot be read: {exc}") from None
    rows = t.to_pylist()
    order = {r["config_id"]: i for i, r in enumerate(rows)}  # parts hold whole configurations
    rows.sort(key=lambda r: (int(r["config_id"]), order[r["config_id"]]))
    return list(t.column_names), rows


def _metrics(columns: list[str]) -> list[str]:
    """FMI, FDI, MMP and the extra metrics: the index's columns after ``mmp`` (but ``path``)."""
    found = [c for c in _BUILTIN if c in columns]
    if "mmp" in columns:
        found += [c for c in columns[columns.index("mmp") + 1 :] if c != "path"]
    return found


def _overview(rec: dict[str, Any], spec: dict[str, Any]) -> str:
    return facts(
        [
            ("name", spec.get("name")),
            ("description", spec.get("description")),
            ("scene", (rec.get("scene_resolved") or {}).get("name")),
            (
                "configurations",
                f"{rec.get('configurations')} ({rec.get('space')} over "
                f"{', '.join(rec.get('axes') or [])})",
            ),
            ("formats", ", ".join(rec.get("formats") or [])),
            ("extra metrics", ", ".join(rec.get("metrics") or []) or None),
            ("seeds", rec.get("seeds")),
            ("engine", rec.get("engine")),
            ("time", f"{float(rec.get('seconds') or 0):.1f} s"),
            ("command", " ".join(rec.get("command") or []) or None),
        ]
    )


def _index_table(folder: Path, out: Path, columns: list[str], rows: list[dict[str, Any]]) -> str:
    """The index, its configuration ids linked to the renders' pages (or folders)."""
    renders = _renders(folder, rows)
    made = {i for i, p in renders.items() if (p / "report.html").is_file()}
    body = []
    for r in rows[:MAX_ROWS]:
        i = int(r["config_id"])
        render = renders[i]
        target = render / "report.html" if i in made else render
        link = relative_url(target, out) + ("" if i in made else "/")
        cells: list[Any] = [Cell(str(i), str(i), href=link)]
        cells += [cell(r.get(c)) for c in columns if c != "config_id"]
        body.append(cells)
    shown = "" if len(rows) <= MAX_ROWS else f" The first {MAX_ROWS} of {len(rows)} rows."
    how = (
        f"<p>{len(made)} of {len(renders)} render pages are made: a configuration id links to its "
        "render's page, <code>renders/&lt;id&gt;/report.html</code>, or while there is none to "
        f"the render's folder. <code>flickervideo report {esc(folder)} --renders</code> makes "
        "every render's page and then this one, linked to them (seconds a render: a render's "
        "page measures its output and draws its figures); <code>flickervideo report "
        f"{esc(folder)}/renders/&lt;id&gt;</code> makes one, and <code>flickervideo report "
        f"{esc(folder)}</code> then links it here.</p>"
    )
    cap = (
        "index/ (Parquet), one row per configuration and ROI: the swept keys and the ROI's exact "
        f"ground truth from its render's run.json. Click a header to sort.{shown}"
    )
    return how + table(columns, body, caption=cap, table_id="index-table")


def _renders(folder: Path, rows: list[dict[str, Any]]) -> dict[int, Path]:
    """Each configuration's render folder (the index's ``path``, relative to the dataset)."""
    out: dict[int, Path] = {}
    for r in rows:
        i = int(r["config_id"])
        out.setdefault(i, folder / str(r.get("path") or f"renders/{i:06d}"))
    return out


def _maps(rec: dict[str, Any], axes: list[str], metrics: list[str], rows: list[Any]) -> str:
    """Per ROI (a selector), a figure per metric over every pair of swept keys."""
    if rec.get("space") != "grid":
        return notes(["a sampled dataset has no grid of keys to map: its points are in the index"])
    if not axes or not metrics or not rows:
        return notes(["nothing to map: the index has no swept keys or no metrics"])
    values = axis_values(rows, axes)
    rois = list(dict.fromkeys(str(r["roi"]) for r in rows))
    said = []
    if len(rois) > MAX_MAP_ROIS:
        said.append(f"maps of the first {MAX_MAP_ROIS} of {len(rois)} ROIs (all are in the index)")
        rois = rois[:MAX_MAP_ROIS]
    wide = " grid2" if len(axes) <= 2 else ""  # one panel a figure: two figures a row
    options = "".join(f'<option value="{i}">{esc(n)}</option>' for i, n in enumerate(rois))
    body = [f'<p><label>ROI: <select data-choose="maps">{options}</select></label></p>']
    for i, roi in enumerate(rois):
        mine = [r for r in rows if str(r["roi"]) == roi]
        shown = []
        for m in metrics:
            grid = metric_grid(mine, m, values)
            if not np.isfinite(grid).any():  # no value: FDI without an off reference, or null
                why = next((str(r[f"{m}_note"]) for r in mine if r.get(f"{m}_note")), None)
                said_m = "not computed" if why is None else f"null, as its {m}_note says: {why}"
                shown.append(notes([f"{m} of {roi}: {said_m} in every configuration"]))
                continue
            image = map_figure(grid, values, metric=m, roi=roi, unit_range=m in _BUILTIN)
            shown.append(figure(fig.png(image), f"{m} of ROI {roi} over the swept keys"))
        body.append(
            f'<div class="choice{wide}" data-choice="maps" data-value="{i}">'
            + "".join(shown)
            + "</div>"
        )
    lead = (
        "<p class=hint>One panel per pair of swept keys, one equal cell per swept value "
        "(labelled with the value; keys need not be evenly spaced); with more than two keys each "
        "cell is the mean over the other keys' values. Hatched n/a: no configuration gives a "
        "value there.</p>"
    )
    return lead + notes(said) + "".join(body)
