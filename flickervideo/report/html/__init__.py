"""HTML reports: one self-contained page per render, measurement, sweep, study or dataset folder.

Exports :func:`write_report` and :func:`folder_kind`. The page holds its CSS, JS and images
inline; videos are referenced beside it (relative URLs), never embedded. It works offline in
any browser, light or dark.

- :func:`~flickervideo.report.html.render.render_page`: video with ROIs and frame stepping,
  exact truth beside the measured values, series, timing diagram, banding view, exposures;
- :func:`~flickervideo.report.html.measure.measure_page`: any camera's measurement;
- :func:`~flickervideo.report.html.sweep.sweep_page`: figures and the metric test report;
- :func:`~flickervideo.report.html.study.study_page`: a study's results table, the paper's
  figures and its summary;
- :func:`~flickervideo.report.html.dataset.dataset_page`: a dataset's index, with links to its
  renders' pages, and its metric maps over the swept keys.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ...errors import InputError
from ...io.atomic import atomic_path

__all__ = ["KINDS", "folder_kind", "write_report"]

#: The folders a report is made of, by the record that marks them.
KINDS = {
    "sweep.json": "sweep",
    "study.json": "study",
    "dataset.json": "dataset",
    "run.json": "render",
    "metrics.json": "measure",
}
_NAMED = "a render, measure, sweep, study or dataset folder"


def folder_kind(folder: Path) -> str:
    """``render``, ``measure``, ``sweep``, ``study`` or ``dataset``: by the folder's record."""
    if not folder.is_dir():
        raise InputError(f"{folder}: no such folder (give {_NAMED})")
    for marker, kind in KINDS.items():
        if (folder / marker).is_file():
            return kind
    raise InputError(f"{folder}: not {_NAMED} (it has none of {', '.join(KINDS)})")


def write_report(
    folder: str | os.PathLike[str],
    *,
    out: str | os.PathLike[str] | None = None,
    progress: Callable[[str, int, str], Callable[..., Any]] | None = None,
) -> Path:
    """Write the folder's report page (default ``DIR/report.html``) whole; return its path.

    ``progress(label, total, unit)`` hears of each pass of a render's page in turn and returns
    what records one item of it done (:data:`~flickervideo.report.html.render.Phase`).
    """
    src = Path(folder)
    kind = folder_kind(src)
    target = Path(out) if out is not None else src / "report.html"
    if target.is_dir():
        raise InputError(f"{target}: is a folder; give the page's file name (-o FILE.html)")
    if not target.parent.is_dir():
        raise InputError(f"{target.parent}: no such folder for the page")
    if kind == "render":
        from .render import render_page

        text = render_page(src, target, progress=progress)
    elif kind == "measure":
        from .measure import measure_page

        text = measure_page(src, target)
    elif kind == "study":
        from .study import study_page

        text = study_page(src, target)
    elif kind == "dataset":
        from .dataset import dataset_page

        text = dataset_page(src, target)
    else:
        from .sweep import sweep_page

        text = sweep_page(src, target)
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return target
