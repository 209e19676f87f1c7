"""The ROIs drawn over a frame or a video: an SVG in the frame's pixel coordinates.

Exports :func:`roi_overlay`, :func:`place_labels` and :func:`display_width`. Labels are placed
greedily (above, below, inside, beside each ROI) so that they do not overlap each other or
leave the frame; their size is set in frame pixels for the width the page shows the frame at,
so they read at about 13 CSS px whatever the frame's resolution.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .page import esc

__all__ = ["Label", "display_width", "place_labels", "roi_overlay"]

#: The label size on screen, CSS px.
LABEL_PX = 13.0
#: A character's width as a fraction of the font size (a sans-serif's average, bold).
_CHAR = 0.62


def display_width(width: int) -> int:
    """The CSS width the page shows a frame of ``width`` pixels at (small ones enlarged)."""
    return int(min(max(width, 720), 1240))


@dataclass(frozen=True)
class Label:
    """A placed label: its box in frame pixels and the text's baseline."""

    name: str
    x: float
    y: float
    width: float
    height: float

    def overlap(self, other: Label) -> float:
        """The area shared with ``other``."""
        dx = min(self.x + self.width, other.x + other.width) - max(self.x, other.x)
        dy = min(self.y + self.height, other.y + other.height) - max(self.y, other.y)
        return max(dx, 0.0) * max(dy, 0.0)


def place_labels(
    rois: Sequence[tuple[str, int, int, int, int]], *, width: int, height: int, font: float
) -> list[Label]:
    """One label per ROI ``(name, x, y, w, h)``, placed where it collides least.

    Candidates, in order of preference: above the ROI's top-left corner, below its bottom-left,
    inside its top-left, right of it, left of it; each kept inside the frame. The first
    candidate that overlaps no placed label wins; else the one that overlaps least.
    """
    placed: list[Label] = []
    lh = 1.35 * font
    for name, x, y, w, h in rois:
        lw = _CHAR * font * len(name) + 0.6 * font
        candidates = [(x, y - lh), (x, y + h), (x, y), (x + w + 2, y), (x - lw - 2, y)]
        best: Label | None = None
        best_cost = float("inf")
        for cx, cy in candidates:
            cx = min(max(cx, 0.0), max(width - lw, 0.0))
            cy = min(max(cy, 0.0), max(height - lh, 0.0))
            lab = Label(name, cx, cy, lw, lh)
            cost = sum(lab.overlap(p) for p in placed)
            if cost < best_cost:
                best, best_cost = lab, cost
            if cost == 0:
                break
        assert best is not None
        placed.append(best)
    return placed


def roi_overlay(rois: Sequence[tuple[str, int, int, int, int]], *, width: int, height: int) -> str:
    """The SVG of ROI rectangles and their labels over a ``width`` x ``height`` frame."""
    font = LABEL_PX * width / display_width(width)
    labels = place_labels(rois, width=width, height=height, font=font)
    parts = [
        f'<svg viewBox="0 0 {width} {height}" preserveAspectRatio="none" '
        f'xmlns="http://www.w3.org/2000/svg" role="img" aria-label="ROIs">'
    ]
    for (name, x, y, w, h), lab in zip(rois, labels, strict=True):
        parts.append(
            f'<rect x="{x}" y="{y}" width="{w}" height="{h}"><title>{esc(name)}</title></rect>'
        )
        parts.append(
            f'<rect class="label-bg" x="{lab.x:.1f}" y="{lab.y:.1f}" width="{lab.width:.1f}" '
            f'height="{lab.height:.1f}" rx="{0.2 * font:.1f}"/>'
        )
        parts.append(
            f'<text x="{lab.x + 0.3 * font:.1f}" y="{lab.y + 1.02 * font:.1f}" '
            f'font-size="{font:.1f}">{esc(name)}</text>'
        )
    parts.append("</svg>")
    return "".join(parts)
