"""Light-patch shapes in continuous pixel coordinates: rectangles, circles and simple polygons.

Exports :class:`Rect`, :class:`Circle`, :class:`Polygon`, the union type :data:`Shape`, the
names :data:`SHAPES` and :func:`shape_from_dict`, the inverse of every shape's ``to_dict``.

Coordinates follow ``docs/design.md``, "Conventions": x is the column axis, y the row axis, in
pixels, with the origin at the top-left corner of pixel (0, 0); pixel (row r, col c) is the unit
square [c, c + 1) x [r, r + 1). Floats are allowed everywhere, so a shape can cover pixels
fractionally (:mod:`flickervideo.coverage` computes that coverage exactly). A ``Rect`` is an ROI
rectangle in the project's ``x, y, width, height`` convention: it covers exactly the region
``frame[y:y+height, x:x+width]`` when its values are integers.

Polygons must be *simple*: closed implicitly (the last vertex joins the first), in either
orientation, with no edge crossing or touching a non-adjacent edge. Self-intersecting polygons
are refused rather than filled by a winding rule, because for them the area inside (and so the
light a patch emits) depends on the rule and is not the shoelace area; a figure made of several
overlapping parts is better written as several shapes, which the painter's order composites.

Plain-data form (scene files, manifests), one key per shape::

    {"rect": [x, y, width, height]}
    {"circle": {"center": [x, y], "radius": r}}
    {"polygon": [[x0, y0], [x1, y1], ...]}
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeAlias

import numpy as np

from ._checks import check_finite, check_positive, show, validate_choice
from .errors import ParameterError

__all__ = ["SHAPES", "Circle", "Polygon", "Rect", "Shape", "shape_from_dict", "signed_area"]

#: Shape kinds by name, as the keys of the plain-data form.
SHAPES = ("rect", "circle", "polygon")

#: Continuous bounds ``(x0, y0, x1, y1)`` in pixels: columns x0..x1, rows y0..y1.
BBox: TypeAlias = tuple[float, float, float, float]


@dataclass(frozen=True, kw_only=True)
class Rect:
    """An axis-aligned rectangle, the region [x, x + width) x [y, y + height).

    Parameters
    ----------
    x : float, px
        Column of the left edge.
    y : float, px
        Row of the top edge.
    width : float, px
        Extent along the columns, > 0.
    height : float, px
        Extent along the rows, > 0.

    Examples
    --------
    >>> Rect(x=2, y=1, width=3, height=2).bbox()
    (2.0, 1.0, 5.0, 3.0)
    """

    x: float
    y: float
    width: float
    height: float

    kind = "rect"

    def __post_init__(self) -> None:
        object.__setattr__(self, "x", check_finite("x", self.x))
        object.__setattr__(self, "y", check_finite("y", self.y))
        object.__setattr__(self, "width", check_positive("width", self.width))
        object.__setattr__(self, "height", check_positive("height", self.height))

    def bbox(self) -> BBox:
        """Continuous bounds ``(x0, y0, x1, y1)`` in px."""
        return (self.x, self.y, self.x + self.width, self.y + self.height)

    def area(self) -> float:
        """Exact area in px^2."""
        return self.width * self.height

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form ``{"rect": [x, y, width, height]}``."""
        return {"rect": [self.x, self.y, self.width, self.height]}


@dataclass(frozen=True, kw_only=True)
class Circle:
    """A disc of the given centre and radius.

    Parameters
    ----------
    center_x : float, px
        Column coordinate of the centre.
    center_y : float, px
        Row coordinate of the centre.
    radius : float, px
        Radius, > 0.
    """

    center_x: float
    center_y: float
    radius: float

    kind = "circle"

    def __post_init__(self) -> None:
        object.__setattr__(self, "center_x", check_finite("center_x", self.center_x))
        object.__setattr__(self, "center_y", check_finite("center_y", self.center_y))
        object.__setattr__(self, "radius", check_positive("radius", self.radius))

    def bbox(self) -> BBox:
        """Continuous bounds ``(x0, y0, x1, y1)`` in px."""
        cx, cy, r = self.center_x, self.center_y, self.radius
        return (cx - r, cy - r, cx + r, cy + r)

    def area(self) -> float:
        """Area pi r^2 in px^2 (the coverage of :mod:`flickervideo.coverage` is exact too)."""
        return math.pi * self.radius**2

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form ``{"circle": {"center": [x, y], "radius": r}}``."""
        return {"circle": {"center": [self.center_x, self.center_y], "radius": self.radius}}


@dataclass(frozen=True, kw_only=True)
class Polygon:
    """A simple polygon, closed implicitly, in either orientation.

    Parameters
    ----------
    vertices : sequence of (x, y) pairs, px
        At least 3 finite vertices; consecutive vertices (including the last and the first)
        must differ, the area must be > 0 and no edge may cross or touch a non-adjacent edge
        (nor fold back onto its neighbour). Stored as a tuple of float pairs.

    Raises
    ------
    ParameterError
        Naming the offending vertex or the two offending edges. The intersection test uses
        float64 orientation predicates: exact for integer and most decimal coordinates, and
        within rounding for nearly touching edges.

    Notes
    -----
    The simplicity check sorts the edges by their left end and tests only pairs whose bounding
    boxes overlap, so it costs about O(n log n + k) for k overlapping pairs (milliseconds for a
    thousand vertices).
    """

    vertices: tuple[tuple[float, float], ...]

    kind = "polygon"

    def __post_init__(self) -> None:
        vertices = _vertex_tuple(self.vertices)
        object.__setattr__(self, "vertices", vertices)
        xy = np.array(vertices, dtype=np.float64)
        _check_simple(xy)
        if signed_area(xy) == 0.0:
            raise ParameterError("vertices must enclose an area > 0, got a degenerate polygon")

    def bbox(self) -> BBox:
        """Continuous bounds ``(x0, y0, x1, y1)`` in px."""
        xs = [v[0] for v in self.vertices]
        ys = [v[1] for v in self.vertices]
        return (min(xs), min(ys), max(xs), max(ys))

    def area(self) -> float:
        """Exact area in px^2 (the shoelace formula, summed with :func:`math.fsum`)."""
        return abs(signed_area(np.array(self.vertices, dtype=np.float64)))

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form ``{"polygon": [[x, y], ...]}``."""
        return {"polygon": [[x, y] for x, y in self.vertices]}


#: Any shape of this module.
Shape: TypeAlias = Rect | Circle | Polygon


def shape_from_dict(d: Mapping[str, Any]) -> Shape:
    """Build a shape from its plain-data form (the inverse of ``to_dict``).

    Parameters
    ----------
    d : mapping
        Exactly one key out of :data:`SHAPES`: ``{"rect": [x, y, width, height]}``,
        ``{"circle": {"center": [x, y], "radius": r}}`` or ``{"polygon": [[x, y], ...]}``.

    Returns
    -------
    Rect, Circle or Polygon

    Raises
    ------
    ParameterError
        For an unknown or missing kind, a malformed value, or a value the shape refuses.

    Examples
    --------
    >>> shape_from_dict({"circle": {"center": [4, 3], "radius": 2}})
    Circle(center_x=4.0, center_y=3.0, radius=2.0)
    """
    if not isinstance(d, Mapping) or len(d) != 1:
        listed = ", ".join(repr(s) for s in SHAPES)
        raise ParameterError(
            f"shape must be a mapping with exactly one key out of ({listed}), got {show(d)}"
        )
    ((kind, value),) = d.items()
    validate_choice("shape", kind, SHAPES)
    if kind == "rect":
        if not _is_sequence(value) or len(value) != 4:
            raise ParameterError(f"rect must be [x, y, width, height], got {show(value)}")
        x, y, w, h = value
        return Rect(x=x, y=y, width=w, height=h)
    if kind == "circle":
        if not isinstance(value, Mapping) or set(value) != {"center", "radius"}:
            raise ParameterError(
                f"circle must be {{'center': [x, y], 'radius': r}}, got {show(value)}"
            )
        center = value["center"]
        if not _is_sequence(center) or len(center) != 2:
            raise ParameterError(f"circle center must be [x, y], got {show(center)}")
        return Circle(center_x=center[0], center_y=center[1], radius=value["radius"])
    if not _is_sequence(value):
        raise ParameterError(f"polygon must be a list of [x, y] vertices, got {show(value)}")
    return Polygon(vertices=value)


def _is_sequence(value: Any) -> bool:
    return isinstance(value, Sequence | np.ndarray) and not isinstance(value, str | bytes)


def _vertex_tuple(vertices: Any) -> tuple[tuple[float, float], ...]:
    """Validate and convert the vertices to a tuple of float pairs."""
    if not _is_sequence(vertices):
        raise ParameterError(f"vertices must be a sequence of (x, y) pairs, got {show(vertices)}")
    out: list[tuple[float, float]] = []
    for i, v in enumerate(vertices):
        if not _is_sequence(v) or len(v) != 2:
            raise ParameterError(f"vertices[{i}] must be an (x, y) pair, got {show(v)}")
        out.append(
            (check_finite(f"vertices[{i}][0]", v[0]), check_finite(f"vertices[{i}][1]", v[1]))
        )
    n = len(out)
    if n < 3:
        raise ParameterError(f"vertices must hold at least 3 (x, y) pairs, got {n}")
    for i in range(n):
        if out[i] == out[i - 1]:
            j = (i - 1) % n
            hint = " (the polygon closes itself: do not repeat the first vertex)" if i == 0 else ""
            raise ParameterError(
                f"vertices[{i}] repeats vertices[{j}], got {show(out[i])}; consecutive vertices "
                f"must differ{hint}"
            )
    return tuple(out)


def signed_area(xy: np.ndarray) -> float:
    """Shoelace area of the closed ring ``xy`` (n, 2), positive when x turns towards y."""
    rel = xy - xy[0]  # shifting to the first vertex keeps the products small
    x, y = rel[:, 0], rel[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    return 0.5 * math.fsum(cross.tolist())


def _orient(
    ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray, px: np.ndarray, py: np.ndarray
) -> np.ndarray:
    """Sign of the cross product (b - a) x (p - a): +1, 0 or -1 (elementwise)."""
    return np.sign((bx - ax) * (py - ay) - (by - ay) * (px - ax))


def _within(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Whether p lies in the closed interval between a and b (elementwise)."""
    return (np.minimum(a, b) <= p) & (p <= np.maximum(a, b))


def _check_simple(xy: np.ndarray) -> None:
    """Refuse edges that cross or touch a non-adjacent edge, or fold back onto a neighbour."""
    n = len(xy)
    ax, ay = xy[:, 0], xy[:, 1]
    bx, by = np.roll(ax, -1), np.roll(ay, -1)
    # Adjacent edges i and i+1 share vertex i+1; they overlap beyond it only when the next
    # vertex lies on edge i's line and the direction reverses.
    cx, cy = np.roll(bx, -1), np.roll(by, -1)
    cross = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    dot = (bx - ax) * (cx - bx) + (by - ay) * (cy - by)
    fold = np.flatnonzero((cross == 0) & (dot < 0))
    if fold.size:
        i = int(fold[0])
        raise ParameterError(
            f"vertices must form a simple polygon, but edge {i} and edge {(i + 1) % n} fold "
            f"back onto each other at vertices[{(i + 1) % n}] = {show(tuple(xy[(i + 1) % n]))}"
        )
    if n == 3:
        return  # three edges are pairwise adjacent
    # Sweep: edges sorted by left end; pair i with every later edge whose left end is not right
    # of edge i's right end, then keep pairs whose row ranges overlap too.
    x_lo, x_hi = np.minimum(ax, bx), np.maximum(ax, bx)
    y_lo, y_hi = np.minimum(ay, by), np.maximum(ay, by)
    order = np.argsort(x_lo, kind="stable")
    stop = np.searchsorted(x_lo[order], x_hi[order], side="right")
    counts = stop - np.arange(1, n + 1)
    starts = np.arange(n)
    block = 1 << 20  # at most about this many candidate pairs in memory at once
    first = 0
    cum = np.concatenate([[0], np.cumsum(counts)])
    while first < n:
        last = int(np.searchsorted(cum, cum[first] + block, side="right")) - 1
        last = min(max(last, first + 1), n)
        c = counts[first:last]
        total = int(c.sum())
        if total:
            si = np.repeat(starts[first:last], c)
            offset = np.arange(total) - np.repeat(np.cumsum(c) - c, c)
            _check_pairs(order[si], order[si + 1 + offset], n, ax, ay, bx, by, y_lo, y_hi, xy)
        first = last


def _check_pairs(
    i: np.ndarray,
    j: np.ndarray,
    n: int,
    ax: np.ndarray,
    ay: np.ndarray,
    bx: np.ndarray,
    by: np.ndarray,
    y_lo: np.ndarray,
    y_hi: np.ndarray,
    xy: np.ndarray,
) -> None:
    """Raise when a candidate pair (i, j) of non-adjacent edges intersects (closed segments)."""
    keep = (y_lo[i] <= y_hi[j]) & (y_lo[j] <= y_hi[i])
    d = np.abs(i - j)
    keep &= (d != 1) & (d != n - 1)
    i, j = i[keep], j[keep]
    if not i.size:
        return
    o1 = _orient(ax[i], ay[i], bx[i], by[i], ax[j], ay[j])
    o2 = _orient(ax[i], ay[i], bx[i], by[i], bx[j], by[j])
    o3 = _orient(ax[j], ay[j], bx[j], by[j], ax[i], ay[i])
    o4 = _orient(ax[j], ay[j], bx[j], by[j], bx[i], by[i])
    hit = (o1 * o2 < 0) & (o3 * o4 < 0)
    # touching: an end point lies on the other (closed) segment
    hit |= (o1 == 0) & _within(ax[i], bx[i], ax[j]) & _within(ay[i], by[i], ay[j])
    hit |= (o2 == 0) & _within(ax[i], bx[i], bx[j]) & _within(ay[i], by[i], by[j])
    hit |= (o3 == 0) & _within(ax[j], bx[j], ax[i]) & _within(ay[j], by[j], ay[i])
    hit |= (o4 == 0) & _within(ax[j], bx[j], bx[i]) & _within(ay[j], by[j], by[i])
    if hit.any():
        k = int(np.flatnonzero(hit)[0])
        e1, e2 = sorted((int(i[k]), int(j[k])))

        def edge(e: int) -> str:
            return f"{show(tuple(xy[e].tolist()))}-{show(tuple(xy[(e + 1) % n].tolist()))}"

        raise ParameterError(
            f"vertices must form a simple polygon (no self-intersection), but edge {e1} "
            f"{edge(e1)} meets edge {e2} {edge(e2)}; split the figure into several shapes"
        )
