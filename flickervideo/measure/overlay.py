"""A frame with its ROIs drawn and named, the labels placed so that they stay readable.

Exports :func:`rois_figure` and :func:`rois_image` (``rois.png``). Three rules make the labels
readable at the image's own size:

- **size**: the picture is at least :data:`MIN_LONG_SIDE_PX` pixels on its longer side (a small
  frame is enlarged by a whole factor, nearest neighbour, so pixels stay square and ROI edges
  sharp), and the text is at least :data:`MIN_FONT_PX` pixels and 1/:data:`FONT_FRACTION` of
  that side high (about 14 px at 1280, 21 px on a 1920x1080 chart): legible when the PNG is
  shown whole on a screen;
- **placement**: each label takes the first of a list of places around its ROI (above, below,
  inside, beside; left-aligned, right-aligned, centred) whose box, measured with matplotlib's
  own text renderer, overlaps no label placed before it, no other ROI's rectangle and no edge
  of the picture; a label that finds no free place takes the one that overlaps least;
- **contrast**: each label sits on a dark box, in its ROI's colour.

Drawn with matplotlib rather than OpenCV's ``putText`` because the placement needs the text's
true extent, which matplotlib's renderer reports (``Text.get_window_extent``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.text import Text

from ..errors import InputError
from ..isp.display import to_display
from ..metrics.roi import ROI

__all__ = [
    "FONT_FRACTION",
    "MAX_LABELS",
    "MIN_FONT_PX",
    "MIN_LONG_SIDE_PX",
    "rois_figure",
    "rois_image",
]

#: The picture's longer side is enlarged (by a whole factor) to at least this many pixels.
MIN_LONG_SIDE_PX = 1280
#: Smallest label text height, px (about 10 pt on a 100 dpi screen).
MIN_FONT_PX = 13.0
#: The text is at least 1/FONT_FRACTION of the picture's longer side high.
FONT_FRACTION = 90.0
#: The most ROIs named on the picture: beyond, every ROI is drawn (as one collection of
#: boxes) and the first ones are named; placing each label against every other costs
#: n^2 (5000 ROIs took minutes) and thousands of labels would cover the frame.
MAX_LABELS = 200

_DPI = 100.0
_PAD_PX = 3.0  # the dark box's margin around the text, and the gap to the ROI's rectangle
_COLOURS = ("#ffc800", "#50ff50", "#3c96ff", "#ff50ff", "#dcdc3c", "#ff9090", "#50e6e6")

Box = tuple[float, float, float, float]  # x0, y0, x1, y1 in picture pixels, y downwards


def _picture(frame: npt.ArrayLike) -> tuple[npt.NDArray[np.uint8], int]:
    """The frame as 8-bit grey (sRGB, white at its 99.9th percentile), and the enlargement."""
    img = np.asarray(frame, dtype=np.float64)
    if img.ndim == 3:
        img = img.mean(axis=2)
    finite = img[np.isfinite(img)]
    white = float(np.percentile(finite, 99.9)) if finite.size else 1.0
    grey = to_display(img, white=white if white > 0 else 1.0, transfer="srgb")
    scale = max(1, math.ceil(MIN_LONG_SIDE_PX / max(grey.shape)))
    return np.repeat(np.repeat(grey, scale, axis=0), scale, axis=1), scale


def _overlap(a: Box, b: Box) -> float:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return w * h if w > 0 and h > 0 else 0.0


def _candidates(r: Box, w: float, h: float) -> list[Box]:
    """Places for a w x h label box around the ROI rectangle r, in order of preference."""
    x0, y0, x1, y1 = r
    g = _PAD_PX
    xs = (x0, x1 - w, 0.5 * (x0 + x1 - w))  # left-aligned, right-aligned, centred
    rows = (y0 - g - h, y1 + g, y0 + g, y1 - g - h)  # above, below, inside top, inside bottom
    out = [(x, y, x + w, y + h) for y in rows for x in xs]
    mid = 0.5 * (y0 + y1 - h)
    out += [(x1 + g, mid, x1 + g + w, mid + h), (x0 - g - w, mid, x0 - g, mid + h)]
    return out


def _place(
    size: tuple[float, float], rects: Sequence[Box], extents: Sequence[tuple[float, float]]
) -> list[Box]:
    """A box per label: the first free candidate, else the one that overlaps least."""
    width, height = size
    placed: list[Box] = []
    for i, (r, (w, h)) in enumerate(zip(rects, extents, strict=True)):
        others = [b for j, b in enumerate(rects) if j != i]
        best: tuple[float, Box] | None = None
        for c in _candidates(r, w, h):
            outside = max(0.0, -c[0]) + max(0.0, -c[1]) + max(0.0, c[2] - width)
            outside += max(0.0, c[3] - height)
            cost = sum(_overlap(c, b) for b in placed) + sum(_overlap(c, b) for b in others)
            cost += outside * h * 10  # a label cut by the edge is worse than one on a rectangle
            if best is None or cost < best[0]:
                best = (cost, c)
            if cost == 0:
                break
        assert best is not None
        placed.append(best[1])
    return placed


def rois_figure(frame: npt.ArrayLike, rois: Sequence[ROI]) -> Figure:
    """One frame with every ROI drawn and named; the figure is exactly the picture's pixels.

    Parameters
    ----------
    frame : (R, C) or (R, C, 3) array_like
        The frame (any unit); shown with the sRGB curve, white at its 99.9th percentile.
    rois : sequence of ROI
        The regions, drawn in order, each with its name (the first :data:`MAX_LABELS` when
        there are more).

    Returns
    -------
    Figure
        At 100 dpi, its size the picture's (the frame enlarged to at least
        :data:`MIN_LONG_SIDE_PX` on the longer side); the labels are its axes' ``texts``, in
        ROI order.
    """
    pic, scale = _picture(frame)
    height, width = pic.shape
    fig = Figure(figsize=(width / _DPI, height / _DPI), dpi=_DPI)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_axis_off()
    # picture pixels as data units, y downwards: data coordinates are the PNG's pixels
    ax.imshow(pic, cmap="gray", vmin=0, vmax=255, interpolation="nearest",
              extent=(0, width, height, 0))  # fmt: skip
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    font_px = max(MIN_FONT_PX, max(width, height) / FONT_FRACTION)
    rects = [(r.x * scale, r.y * scale, (r.x + r.width) * scale, (r.y + r.height) * scale)
             for r in rois]  # fmt: skip
    texts: list[Text] = []
    if len(rois) > MAX_LABELS:
        ax.add_collection(_boxes(rects, linewidth=max(1.0, scale / 2)))
        rects = rects[:MAX_LABELS]
    for i, (r, box) in enumerate(zip(rois, rects, strict=False)):
        colour = _COLOURS[i % len(_COLOURS)]
        if len(rois) <= MAX_LABELS:
            ax.add_patch(Rectangle(box[:2], box[2] - box[0], box[3] - box[1], fill=False,
                                   edgecolor=colour, linewidth=max(1.0, scale / 2)))  # fmt: skip
        texts.append(ax.text(0, 0, r.name, color=colour, fontsize=font_px * 72 / _DPI,
                             ha="left", va="top"))  # fmt: skip
    renderer = FigureCanvasAgg(fig).get_renderer()  # the renderer savefig's PNG uses
    extents = []
    for t in texts:
        e = t.get_window_extent(renderer)
        extents.append((e.width + 2 * _PAD_PX, e.height + 2 * _PAD_PX))
    for t, b in zip(texts, _place((width, height), rects, extents), strict=True):
        t.set_position((b[0] + _PAD_PX, b[1] + _PAD_PX))
        # the box's pad is in units of the font size
        t.set_bbox({"boxstyle": f"square,pad={_PAD_PX / font_px:.4f}", "facecolor": "black",
                    "alpha": 0.65, "edgecolor": "none"})  # fmt: skip
    return fig


def _boxes(rects: Sequence[Box], *, linewidth: float) -> PolyCollection:
    """Every ROI's outline as one collection, in the label colours in turn."""
    verts = [[(x0, y0), (x1, y0), (x1, y1), (x0, y1)] for x0, y0, x1, y1 in rects]
    colours = [_COLOURS[i % len(_COLOURS)] for i in range(len(rects))]
    return PolyCollection(verts, facecolors="none", edgecolors=colours, linewidths=linewidth)


def rois_image(frame: npt.ArrayLike, rois: Sequence[ROI], *, path: str | os.PathLike[str]) -> None:
    """Write :func:`rois_figure` as a PNG of exactly the picture's pixels.

    Raises
    ------
    InputError
        When the file cannot be written (naming it).
    """
    fig = rois_figure(frame, rois)
    try:
        fig.savefig(os.fspath(path), dpi=_DPI, format="png")
    except OSError as exc:
        raise InputError(f"{path}: cannot write the ROI image: {exc.strerror}") from None
