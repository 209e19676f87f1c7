"""The measurement's output folder: the series, the metrics and figures a person can look at.

Exports :data:`MARKER`, :data:`OUTPUT`, :func:`default_output`, :func:`measurement_of` and
:func:`write_measure_report`: ``timeseries.csv`` (frame x ROI), ``metrics.json`` (per ROI: the
metrics, the references used, saturation, dominant frequency; for the input: what its values
are, its transfer tag and the curve it was linearized with), and the figures
``timeseries.png``, ``metrics.png`` and ``rois.png``; the folder appears whole or not at all.

Where it goes by default (:func:`default_output`): ``outputs/measure/<name>``, one name per
input, so that measuring one input never lands on another's measurement: a folder (a render,
a folder of frames) by its own name, ``outputs/p2020_chart`` -> ``p2020_chart``; a file or a
glob pattern by the name of the folder holding it and its own name without the extension,
``outputs/traffic_light/video.mp4`` -> ``traffic_light_video`` (every render names its video
``video.mp4``, so the file's name alone would collide). The name is one safe path component,
as a scene's name is (letters, digits and ``._-``, starting with a letter or digit, at most
100 characters; anything else becomes ``_``). Names that still meet (``a/x`` and ``b/x``) are
caught by the record: an earlier measurement is replaced without ``--overwrite`` only when its
``metrics.json`` names the same input (:func:`measurement_of`).
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Iterable
from dataclasses import dataclass, fields
from pathlib import Path

from ..io.frame_source import FrameSource
from ..io.outdir import OutputKind, output_folder
from ..io.provenance import provenance, write_json
from .core import MeasureResult

__all__ = ["MARKER", "OUTPUT", "default_output", "measurement_of", "write_measure_report"]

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
#: Where measurements go by default, one folder per input (:func:`default_output`).
DEFAULT_ROOT = Path("outputs") / "measure"


def default_output(input_path: str | os.PathLike[str]) -> Path:
    """``outputs/measure/<name>``: the default folder of a measurement of ``input_path``.

    A folder gives its own name; a file or a glob pattern the name of the folder holding it,
    ``_`` and its name without the extension (the module docstring); ``input`` when nothing
    is left of them.
    """
    from ..config.fields import safe_name  # pydantic's module: only when a name is made

    text = os.fspath(input_path)
    here = Path(os.path.abspath(text))  # lexical: "." and "x/.." name the folder they mean
    if os.path.isdir(text):
        raw = here.name
    else:
        raw = f"{here.parent.name}_{Path(here.name).stem}" if here.parent.name else here.stem
    return DEFAULT_ROOT / (safe_name(raw.rstrip("._-"), fallback="input").rstrip("._-") or "input")


@dataclass(frozen=True)
class _MeasurementOf(OutputKind):
    """A measurement folder replaced without ``--overwrite`` only if it measured ``input``."""

    input: str = ""

    def reason(self, folder: Path) -> str | None:
        """Why ``folder`` is not an earlier measurement of this input; ``None``: it is."""
        why = super().reason(folder)
        if why is not None:
            return why
        try:
            said = json.loads((folder / self.marker).read_text(encoding="utf-8")).get("input")
        except (OSError, ValueError, AttributeError):
            return f"its {self.marker} cannot be read"
        if not isinstance(said, str) or os.path.realpath(said) != os.path.realpath(self.input):
            return f"holds the measurement of {said}, not of {self.input}"
        return None


def measurement_of(input_path: str | os.PathLike[str]) -> OutputKind:
    """:data:`OUTPUT`, as an earlier measurement of ``input_path`` is recognised.

    A measurement of another input (by the ``input`` its ``metrics.json`` records, compared as
    real paths) is not replaced without ``overwrite``; one of the same input is.
    """
    same = {f.name: getattr(OUTPUT, f.name) for f in fields(OUTPUT)}
    return _MeasurementOf(**same, input=os.fspath(input_path))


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
    file, ...); an earlier measurement of the same input there (:func:`measurement_of`) is
    replaced, anything else (a measurement of another input included) only with ``overwrite``.
    """
    from .plots import metrics_figure, rois_image, timeseries_figure  # matplotlib: on use

    target = Path(out_dir)
    names = [r["name"] for r in result.rois]
    protected = [src.path, *inputs]
    kind = measurement_of(src.path)
    with output_folder(target, kind=kind, overwrite=overwrite, inputs=protected) as tmp:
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
