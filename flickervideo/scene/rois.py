"""The default ROIs of a scene: the inner part of each light, and a clear background block.

Exports :func:`inner_roi` and :func:`background_roi`. A light's default ROI is the integer
rectangle of the inner 60 % of its shape (a square inscribed in a circle or polygon, scaled),
inside the frame; the background's is a tenth of the frame at a corner or edge that no light's
bounds touch.
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry import Circle, Polygon, Rect
from ..metrics.roi import ROI
from .model import Camera, LightPatch

__all__ = ["background_roi", "inner_roi"]


def inner_roi(shape: Rect | Circle | Polygon, cam: Camera) -> tuple[int, int, int, int] | None:
    """An integer rectangle well inside the shape and the frame (the inner 60 %)."""
    if isinstance(shape, Rect):
        cx, cy = shape.x + shape.width / 2, shape.y + shape.height / 2
        hw, hh = 0.3 * shape.width, 0.3 * shape.height
    elif isinstance(shape, Circle):
        cx, cy = shape.center_x, shape.center_y
        hw = hh = 0.6 * shape.radius / math.sqrt(2.0)
    else:
        pts = np.asarray(shape.vertices)
        cx, cy = float(pts[:, 0].mean()), float(pts[:, 1].mean())
        hw = hh = _inscribed_half(shape, cx, cy) * 0.6
    x0 = max(math.ceil(cx - hw), 0)
    y0 = max(math.ceil(cy - hh), 0)
    x1 = min(math.floor(cx + hw), cam.width)
    y1 = min(math.floor(cy + hh), cam.height)
    if x1 <= x0 or y1 <= y0:
        return None
    return x0, y0, x1 - x0, y1 - y0


def _inscribed_half(shape: Polygon, cx: float, cy: float) -> float:
    """Half side of the largest square centred on (cx, cy) inside the polygon (bisection)."""
    from matplotlib.path import Path as MplPath

    poly = MplPath(np.asarray(shape.vertices))
    x0, y0, x1, y1 = shape.bbox()
    lo, hi = 0.0, max(x1 - x0, y1 - y0) / 2
    t = np.linspace(-1, 1, 33)
    for _ in range(40):
        m = 0.5 * (lo + hi)
        edge = np.concatenate(
            [
                np.c_[t * m, np.full_like(t, -m)],
                np.c_[t * m, np.full_like(t, m)],
                np.c_[np.full_like(t, -m), t * m],
                np.c_[np.full_like(t, m), t * m],
            ]
        )
        if np.all(poly.contains_points(edge + np.array([cx, cy]))):
            lo = m
        else:
            hi = m
    return lo


def background_roi(cam: Camera, lights: tuple[LightPatch, ...]) -> ROI | None:
    """A background ROI clear of every light's bounds: a corner or edge block of the frame."""
    w = max(cam.width // 10, 1)
    h = max(cam.height // 10, 1)
    m_x, m_y = max(cam.width // 40, 0), max(cam.height // 40, 0)
    candidates = [
        (m_x, m_y),
        (cam.width - w - m_x, m_y),
        (m_x, cam.height - h - m_y),
        (cam.width - w - m_x, cam.height - h - m_y),
        ((cam.width - w) // 2, m_y),
        ((cam.width - w) // 2, cam.height - h - m_y),
        (m_x, (cam.height - h) // 2),
        (cam.width - w - m_x, (cam.height - h) // 2),
    ]
    boxes = []
    for lp in lights:
        bx0, by0, bx1, by1 = lp.shape.bbox()
        boxes.append((bx0 - 1, by0 - 1, bx1 + 1, by1 + 1))
    for x, y in candidates:
        if x < 0 or y < 0:
            continue
        if all(x + w <= b[0] or x >= b[2] or y + h <= b[1] or y >= b[3] for b in boxes):
            return ROI(name="background", x=x, y=y, width=w, height=h)
    return None
