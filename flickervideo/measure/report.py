"""The measurement's output folder: the series, the metrics and figures a person can look at.

Exports :data:`MARKER` and :func:`write_measure_report`: ``timeseries.csv`` (frame x ROI),
``metrics.json`` (per ROI: the metrics, the references used, saturation, dominant frequency; for
the input: what its values are, its transfer tag and the curve it was linearized with),
and the figures ``timeseries.png``, ``metrics.png`` and ``rois.png``; the folder appears whole
or not at all.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Iterable
from pathlib import Path

from ..io.frame_source import FrameSource
from ..io.outdir import OutputKind, output_folder
from ..io.provenance import provenance, write_json
from .core import MeasureResult

__all__ = ["MARKER", "OUTPUT", "write_measure_report"]

MARKER = "metrics.json"
#: A measurement folder, as an earlier one is recognised: ``metrics.json`` of flickervideo
#: (its ``kind`` is the input's: render, video, ...), the series and figures, and the page
#: ``flickervideo report`` adds.
OUTPUT = OutputKind(
    name="measurement",
    marker=MARKER,
    keys=("rois", "notes", "input"),
    files=(
        r"timeseries\.csv",
        r"timeseries\.png",
        r"metrics\.png",
        r"rois\.png",
        r"report\.html",
    ),
)


def write_measure_report(
    result: MeasureResult,
    src: FrameSource,
    out_dir: str | os.PathLike[str],
    *,
    overwrite: bool = False,
    command: list[str] | None = None,
    inputs: Iterable[str | os.PathLike[str]] = (),
) -> Path:
    """Write ``timeseries.csv``, ``metrics.json``, the plots and a frame with the ROIs drawn.

    The folder may not hold the measured input (``src.path``) or any of ``inputs`` (the ROI
    file, ...); an earlier measurement there (:data:`OUTPUT`) is replaced, anything else only
    with ``overwrite``.
    """
    from .plots import metrics_figure, rois_image, timeseries_figure  # matplotlib: on use

    target = Path(out_dir)
    names = [r["name"] for r in result.rois]
    protected = [src.path, *inputs]
    with output_folder(target, kind=OUTPUT, overwrite=overwrite, inputs=protected) as tmp:
        with open(tmp / "timeseries.csv", "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["frame", *names])
            for k, row in enumerate(result.series.mean):
                w.writerow([k, *(repr(float(v)) for v in row)])
        write_json(
            tmp / MARKER,
            {
                **result.source,
                "start_frame": result.options.start_frame,
                "threshold": result.options.threshold,
                "delta": result.options.delta,
                "rois": result.rois,
                "notes": result.notes,
                **provenance(command=command),
            },
        )
        timeseries_figure(result).savefig(tmp / "timeseries.png", dpi=110)
        metrics_figure(result).savefig(tmp / "metrics.png", dpi=110)
        k = min(result.options.start_frame, result.series.mean.shape[0] - 1)
        rois_image(src.frame(k), result.series.rois, path=tmp / "rois.png")
    return target
