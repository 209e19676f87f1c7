"""Figures of a measurement: the ROI time series, the metrics per ROI, a frame with its ROIs.

Exports :func:`timeseries_figure`, :func:`metrics_figure` and :func:`rois_image`. Matplotlib
figures are built without pyplot's global state; the ROI overlay is drawn with OpenCV.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from ..errors import InputError
from ..isp.display import to_display
from ..metrics.roi import ROI

if TYPE_CHECKING:
    from .core import MeasureResult

__all__ = ["metrics_figure", "rois_image", "timeseries_figure"]

_MAX_LINES = 12


def timeseries_figure(result: MeasureResult) -> Figure:
    """The mean of each ROI over the frames, the measured stretch and the reference stretches."""
    s = result.series
    opts = result.options
    fig = Figure(figsize=(10, 4.8), layout="constrained")
    ax = fig.subplots()
    k = np.arange(s.mean.shape[0])
    labels = [r["name"] for r in result.rois]  # ROIs, or ROI/plane on a raw mosaic
    for j, name in enumerate(labels[:_MAX_LINES]):
        ax.plot(k, s.mean[:, j], lw=0.9, label=name)
    for ab, colour, label in (
        (opts.reference_off_frames, "0.3", "off reference frames"),
        (opts.reference_on_frames, "tab:green", "on reference frames"),
    ):
        if ab is not None:
            ax.axvspan(ab[0] - 0.5, ab[1] - 0.5, color=colour, alpha=0.12, label=label)
    if opts.start_frame:
        ax.axvline(opts.start_frame - 0.5, color="k", lw=0.8, ls="--", label="start of metrics")
    ax.set_xlabel("frame")
    ax.set_ylabel(f"ROI mean ({result.source.get('channel') or 'signal'})")
    more = "" if len(labels) <= _MAX_LINES else f" (first {_MAX_LINES} of {len(labels)} series)"
    ax.set_title(
        f"ROI time series{more}: {os.path.basename(str(result.source['input']))}", fontsize="medium"
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize="x-small", ncols=2, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return fig


def metrics_figure(result: MeasureResult) -> Figure:
    """FMI, FDI and MMP of every ROI as grouped bars (FDI and MMP missing where undefined)."""
    rois = result.rois
    n = len(rois)
    fig = Figure(figsize=(max(6.0, 0.45 * n + 2.5), 4.5), layout="constrained")
    ax = fig.subplots()
    x = np.arange(n)
    width = 0.27
    for i, (key, label) in enumerate((("fmi", "FMI"), ("fdi", "FDI"), ("mmp", "MMP"))):
        vals = [np.nan if r[key] is None else r[key] for r in rois]
        ax.bar(x + (i - 1) * width, vals, width, label=label)
    ax.set_xticks(x, [r["name"] for r in rois], rotation=60, ha="right", fontsize="x-small")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("metric (fraction)")
    ax.set_title(
        f"FDI: X_ref,off = {result.source['x_ref_off'] or 'none'}\n"
        f"MMP: X_ref,on = {result.source['x_ref_on']}",
        fontsize="small",
    )
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize="small")
    return fig


def rois_image(frame: npt.ArrayLike, rois: Sequence[ROI], *, path: str | os.PathLike[str]) -> None:
    """Write a PNG of one frame with every ROI drawn and named, for visual inspection.

    Float frames are shown with the sRGB curve, white at their 99.9th percentile.
    """
    import cv2

    img = np.asarray(frame, dtype=np.float64)
    if img.ndim == 3:
        img = img.mean(axis=2)
    finite = img[np.isfinite(img)]
    white = float(np.percentile(finite, 99.9)) if finite.size else 1.0
    grey = to_display(img, white=white if white > 0 else 1.0, transfer="srgb")
    canvas = cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR)
    scale = max(0.35, min(canvas.shape[:2]) / 1500)
    for i, r in enumerate(rois):
        colour = _COLOURS[i % len(_COLOURS)]
        cv2.rectangle(canvas, (r.x, r.y), (r.x + r.width - 1, r.y + r.height - 1), colour, 1)
        cv2.putText(
            canvas,
            r.name,
            (r.x, max(r.y - 3, 10)),
            cv2.FONT_HERSHEY_SIMPLEX,
            scale,
            colour,
            1,
            cv2.LINE_AA,
        )
    if not cv2.imwrite(os.fspath(path), canvas):
        raise InputError(f"{path}: cannot write the ROI image")


_COLOURS = [
    (0, 200, 255),
    (80, 255, 80),
    (255, 120, 60),
    (255, 80, 255),
    (60, 220, 220),
    (180, 180, 255),
]
