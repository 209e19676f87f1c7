"""Exact fractional pixel coverage of shapes: the masks of the optics stage.

Exports :class:`MaskPatch` and :func:`shape_coverage`. Pixel (row r, col c) is the unit square
[c, c + 1) x [r, r + 1) in continuous coordinates (x = column, y = row, origin at the top-left
corner of pixel (0, 0)); shapes are those of :mod:`flickervideo.geometry`.

Coverage models
---------------
The coverage of pixel (r, c) is the area of shape ∩ pixel square, in [0, 1]; all three are
exact up to float64 rounding (about 1e-12 px^2 per pixel), none samples.

- :class:`~flickervideo.geometry.Rect`: separable, coverage = overlap of the column interval
  times overlap of the row interval.
- :class:`~flickervideo.geometry.Polygon`: the signed-area accumulation rasteriser of font-rs
  and stb_truetype. By Green's theorem the area of a region inside pixel (r, c) is
  ``sum over boundary pieces in row r of  ∫ clamp(c + 1 - x(y), 0, 1) dy``; as a function of c
  that integral is 0 left of a piece, ``dy`` right of it and linear across the one pixel the
  piece lies in. So each edge is cut at every integer row and column it crosses, each piece
  deposits two numbers into an accumulation buffer (its contribution to its own pixel and the
  rest of ``dy`` to the next), and a cumulative sum along each row gives the coverage.
- :class:`~flickervideo.geometry.Circle`: the same accumulation with the circle's boundary cut
  into arcs at integer rows and columns; an arc piece contributes its chord's trapezoid plus the
  circular segment between chord and arc, r^2 / 2 (dtheta - sin dtheta), in closed form. This is
  the exact area of disc ∩ square (no inscribed polygon, so no sagitta error).

References
----------
Porter, T., Duff, T.: *Compositing digital images*, SIGGRAPH 1984 (the "over" operator).
Levien, R.: *font-rs* (2016), and Barrett, S.: *stb_truetype.h* v2 rasteriser (signed-area
accumulation).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import show
from ..errors import ParameterError
from ..geometry import Circle, Polygon, Rect, Shape, signed_area

__all__ = ["MaskPatch", "shape_coverage"]

Float32Array = npt.NDArray[np.float32]
Float64Array = npt.NDArray[np.float64]


@dataclass(frozen=True, kw_only=True, eq=False)
class MaskPatch:
    """A mask stored only over its bounding box.

    ``data`` covers rows ``row0 .. row0 + h`` and columns ``col0 .. col0 + w`` of the frame.

    Parameters
    ----------
    row0 : int
        Frame row of ``data[0, :]``; negative when the patch starts above the frame (patches of
        :func:`shape_coverage` with ``pad > 0``).
    col0 : int
        Frame column of ``data[:, 0]``.
    data : (h, w) ndarray, float32
        The mask values (coverage or layer weight, unitless, in [0, 1]). Stored read-only.

    Notes
    -----
    ``frame[patch.slices]`` is the frame region of the patch when the patch lies inside the
    frame, which every patch of :func:`layer_weights` does; use :meth:`crop` or :meth:`to_full`
    for patches that may reach outside it.
    """

    row0: int
    col0: int
    data: Float32Array

    def __post_init__(self) -> None:
        object.__setattr__(self, "row0", _check_int("row0", self.row0))
        object.__setattr__(self, "col0", _check_int("col0", self.col0))
        data = np.asarray(self.data)
        if data.ndim != 2:
            raise ParameterError(f"data must be a 2-D array, got shape {data.shape}")
        data = np.ascontiguousarray(data, dtype=np.float32).view()
        data.flags.writeable = False  # on a view: an array the caller passed stays writable
        object.__setattr__(self, "data", data)

    @property
    def shape(self) -> tuple[int, int]:
        """``(h, w)`` of ``data``."""
        h, w = self.data.shape
        return (h, w)

    @property
    def rows(self) -> slice:
        """Frame rows of ``data``, ``slice(row0, row0 + h)``."""
        return slice(self.row0, self.row0 + self.data.shape[0])

    @property
    def cols(self) -> slice:
        """Frame columns of ``data``, ``slice(col0, col0 + w)``."""
        return slice(self.col0, self.col0 + self.data.shape[1])

    @property
    def slices(self) -> tuple[slice, slice]:
        """``(rows, cols)``, so that ``frame[patch.slices]`` is the patch's frame region."""
        return (self.rows, self.cols)

    @property
    def empty(self) -> bool:
        """True when the patch holds no pixel (for a patch cropped to a frame: no overlap)."""
        return self.data.size == 0

    def crop(self, height: int, width: int) -> MaskPatch:
        """The part of the patch inside a ``height`` x ``width`` frame (possibly empty)."""
        height = _check_size("height", height)
        width = _check_size("width", width)
        r0, r1 = max(self.row0, 0), min(self.row0 + self.data.shape[0], height)
        c0, c1 = max(self.col0, 0), min(self.col0 + self.data.shape[1], width)
        if r1 <= r0 or c1 <= c0:
            return MaskPatch(row0=r0, col0=c0, data=np.zeros((0, 0), np.float32))
        data = self.data[r0 - self.row0 : r1 - self.row0, c0 - self.col0 : c1 - self.col0]
        return MaskPatch(row0=r0, col0=c0, data=data)

    def to_full(self, height: int, width: int) -> Float32Array:
        """The mask on a whole frame: (height, width) float32, zero outside the patch."""
        height = _check_size("height", height)
        width = _check_size("width", width)
        out = np.zeros((height, width), dtype=np.float32)
        part = self.crop(height, width)
        if not part.empty:
            out[part.slices] = part.data
        return out


def shape_coverage(shape: Shape, *, height: int, width: int, pad: int = 0) -> MaskPatch:
    """Exact fractional coverage of ``shape`` on the (padded) pixel grid of a frame.

    Parameters
    ----------
    shape : Rect, Circle or Polygon
        In pixel coordinates (x = column, y = row).
    height, width : int
        Frame size in pixels, > 0.
    pad : int
        Extra pixels on every side of the frame, >= 0: the canvas is rows
        [-pad, height + pad) x cols [-pad, width + pad) (room for a blur to see light just
        outside the frame).

    Returns
    -------
    MaskPatch
        Coverage (area of shape ∩ pixel, unitless in [0, 1]) over the shape's bounding box on
        the canvas, in frame coordinates (``row0``, ``col0`` may be negative down to ``-pad``);
        empty when the shape misses the canvas.

    Examples
    --------
    >>> from flickervideo.geometry import Rect
    >>> p = shape_coverage(Rect(x=0.5, y=0, width=1, height=1), height=2, width=3)
    >>> p.col0, p.data.tolist()
    (0, [[0.5, 0.5]])
    """
    height = _check_size("height", height)
    width = _check_size("width", width)
    pad = _check_pad(pad)
    _check_shape("shape", shape)
    r_lo, r_hi, c_lo, c_hi = _box_on_canvas(shape, height, width, pad)
    if r_hi <= r_lo or c_hi <= c_lo:
        return MaskPatch(
            row0=min(max(r_lo, -pad), height + pad),
            col0=min(max(c_lo, -pad), width + pad),
            data=np.zeros((0, 0), np.float32),
        )
    cov = _coverage(shape, r_lo, r_hi, c_lo, c_hi)
    return MaskPatch(row0=r_lo, col0=c_lo, data=cov.astype(np.float32))


# -- checks ----------------------------------------------------------------------------------------


def _check_int(name: str, value: Any) -> int:
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be an integer, got {show(value)}")
    try:
        return operator.index(value)
    except TypeError:
        raise ParameterError(f"{name} must be an integer, got {show(value)}") from None


def _check_size(name: str, value: Any) -> int:
    out = _check_int(name, value)
    if out <= 0:
        raise ParameterError(f"{name} must be a positive integer, got {show(value)}")
    return out


def _check_pad(value: Any) -> int:
    out = _check_int("pad", value)
    if out < 0:
        raise ParameterError(f"pad must be an integer >= 0, got {show(value)}")
    return out


def _check_shape(name: str, shape: Any) -> None:
    if not isinstance(shape, Rect | Circle | Polygon):
        raise ParameterError(f"{name} must be a Rect, Circle or Polygon, got {show(shape)}")


# -- rasterisers -----------------------------------------------------------------------------------


def _box_on_canvas(shape: Shape, height: int, width: int, pad: int) -> tuple[int, int, int, int]:
    """Integer pixel box ``(r_lo, r_hi, c_lo, c_hi)`` of the shape's bbox on the canvas."""
    x0, y0, x1, y1 = shape.bbox()
    r_lo = max(math.floor(y0), -pad)
    r_hi = min(math.ceil(y1), height + pad)
    c_lo = max(math.floor(x0), -pad)
    c_hi = min(math.ceil(x1), width + pad)
    return r_lo, r_hi, c_lo, c_hi


def _coverage(shape: Shape, r_lo: int, r_hi: int, c_lo: int, c_hi: int) -> Float64Array:
    """Coverage (r_hi - r_lo, c_hi - c_lo) of the pixels of the box, float64 in [0, 1]."""
    if isinstance(shape, Rect):
        x0, y0, x1, y1 = shape.bbox()
        return np.outer(_overlap(y0, y1, r_lo, r_hi), _overlap(x0, x1, c_lo, c_hi))
    if isinstance(shape, Circle):
        acc = _circle_deposits(shape, r_lo, r_hi, c_lo, c_hi)
    else:
        acc = _polygon_deposits(shape, r_lo, r_hi, c_lo, c_hi)
    cov = np.cumsum(acc, axis=1)[:, : c_hi - c_lo]
    return np.clip(cov, 0.0, 1.0, out=cov)


def _overlap(a: float, b: float, lo: int, hi: int) -> Float64Array:
    """Length of [a, b] ∩ [k, k + 1] for k = lo .. hi - 1."""
    k = np.arange(lo, hi, dtype=np.float64)
    return np.clip(np.minimum(b, k + 1) - np.maximum(a, k), 0.0, 1.0)


def _polygon_deposits(shape: Polygon, r_lo: int, r_hi: int, c_lo: int, c_hi: int) -> Float64Array:
    """Accumulation buffer (h, w + 2) of a polygon; its row-wise cumsum is the coverage."""
    xy = np.asarray(shape.vertices, dtype=np.float64)
    x0, y0 = xy[:, 0], xy[:, 1]
    x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
    keep = y0 != y1  # horizontal edges contribute nothing
    x0, y0, x1, y1 = x0[keep], y0[keep], x1[keep], y1[keep]
    dx, dy = x1 - x0, y1 - y0
    ne = x0.size

    # Cut points per edge: its ends, the integer columns in [c_lo, c_hi] and the integer rows in
    # [r_lo, r_hi] strictly inside it (columns and rows outside the box need no cut: pieces left
    # of the box count fully, pieces right of it or above / below are dropped).
    kx0 = np.maximum(np.floor(np.minimum(x0, x1)) + 1, c_lo)
    kx1 = np.minimum(np.ceil(np.maximum(x0, x1)) - 1, c_hi)
    nx = np.maximum(kx1 - kx0 + 1, 0).astype(np.int64)
    ky0 = np.maximum(np.floor(np.minimum(y0, y1)) + 1, r_lo)
    ky1 = np.minimum(np.ceil(np.maximum(y0, y1)) - 1, r_hi)
    ny = np.maximum(ky1 - ky0 + 1, 0).astype(np.int64)

    edges = np.arange(ne)
    ex = np.repeat(edges, nx)
    kx = kx0[ex] + (np.arange(ex.size) - np.repeat(np.cumsum(nx) - nx, nx))
    tx = (kx - x0[ex]) / dx[ex]
    px_x, py_x = kx, y0[ex] + tx * dy[ex]
    ey = np.repeat(edges, ny)
    ky = ky0[ey] + (np.arange(ey.size) - np.repeat(np.cumsum(ny) - ny, ny))
    ty = (ky - y0[ey]) / dy[ey]
    px_y, py_y = x0[ey] + ty * dx[ey], ky

    e = np.concatenate([edges, edges, ex, ey])
    t = np.concatenate([np.zeros(ne), np.ones(ne), tx, ty])
    px = np.concatenate([x0, x1, px_x, px_y])
    py = np.concatenate([y0, y1, py_x, py_y])
    order = np.lexsort((t, e))
    e, px, py = e[order], px[order], py[order]
    same = e[1:] == e[:-1]  # consecutive points of one edge bound a piece
    xa, xb = px[:-1][same], px[1:][same]
    ya, yb = py[:-1][same], py[1:][same]
    acc = _deposit(xa, ya, xb, yb, np.zeros_like(xa), r_lo, r_hi, c_lo, c_hi)
    # sign convention of the accumulation: Green's ∮ x dy, positive when x turns towards y
    if signed_area(xy) > 0:
        acc = np.negative(acc, out=acc)
    return acc


def _circle_deposits(shape: Circle, r_lo: int, r_hi: int, c_lo: int, c_hi: int) -> Float64Array:
    """Accumulation buffer (h, w + 2) of a disc; its row-wise cumsum is the coverage."""
    cx, cy, r = shape.center_x, shape.center_y, shape.radius
    # Cut points with their exact coordinates: the four extreme points, and the crossings of the
    # integer columns in [c_lo, c_hi] and rows in [r_lo, r_hi] strictly inside the disc's span.
    kx = np.arange(max(math.floor(cx - r) + 1, c_lo), min(math.ceil(cx + r) - 1, c_hi) + 1.0)
    kx = kx[np.abs(kx - cx) < r]
    hx = np.sqrt((r - (kx - cx)) * (r + (kx - cx)))
    ky = np.arange(max(math.floor(cy - r) + 1, r_lo), min(math.ceil(cy + r) - 1, r_hi) + 1.0)
    ky = ky[np.abs(ky - cy) < r]
    hy = np.sqrt((r - (ky - cy)) * (r + (ky - cy)))
    # offsets from the centre (u along x, v along y); the four extreme points bound every arc
    # piece to at most a quarter turn
    u = np.concatenate([[r, 0.0, -r, 0.0], kx - cx, kx - cx, hy, -hy])
    v = np.concatenate([[0.0, r, 0.0, -r], hx, -hx, ky - cy, ky - cy])
    theta = np.mod(np.arctan2(v, u), 2 * np.pi)
    order = np.argsort(theta, kind="stable")
    u, v = u[order], v[order]
    ua, va = u, v
    ub, vb = np.roll(u, -1), np.roll(v, -1)
    # Piece angles from the chord (consistent with the exact end points; <= pi / 2 here so
    # arcsin is well conditioned); the circular segment between chord and arc, r^2/2 (d - sin d).
    half = 0.5 * np.hypot(ub - ua, vb - va) / r
    d = 2.0 * np.arcsin(np.minimum(half, 1.0))
    small = d < 1e-2
    d2 = d * d
    seg_unit = np.where(small, d * d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)), d - np.sin(d))
    seg = 0.5 * r * r * seg_unit
    # arc mid-points, to find the pixel a piece lies in
    mid = np.mod(np.arctan2(va + vb, ua + ub), 2 * np.pi)
    mx, my = cx + r * np.cos(mid), cy + r * np.sin(mid)
    acc = _deposit(cx + ua, cy + va, cx + ub, cy + vb, seg, r_lo, r_hi, c_lo, c_hi, mx, my)
    return np.negative(acc, out=acc)  # pieces run with increasing angle: ∮ x dy > 0


def _deposit(
    xa: Float64Array,
    ya: Float64Array,
    xb: Float64Array,
    yb: Float64Array,
    seg: Float64Array,
    r_lo: int,
    r_hi: int,
    c_lo: int,
    c_hi: int,
    mx: Float64Array | None = None,
    my: Float64Array | None = None,
) -> Float64Array:
    """Accumulate boundary pieces, each inside one pixel (or left / right of the box).

    A piece from (xa, ya) to (xb, yb) inside pixel (row, col), bulging by the signed area
    ``seg`` beyond its chord (∫ x dy along the piece = chord trapezoid + seg), contributes
    ``∫ (col + 1 - x) dy = dy (col + 1 - x_mid) - seg`` to its pixel and ``dy`` to every pixel
    right of it: the first number goes to ``col``, the rest of ``dy`` to ``col + 1``. Pieces left
    of the box count ``dy`` from its first column on; pieces right of it count nowhere.
    """
    h, w = r_hi - r_lo, c_hi - c_lo
    dy = yb - ya
    xm = 0.5 * (xa + xb)
    if mx is None or my is None:
        mx, my = xm, 0.5 * (ya + yb)
    row = np.floor(my)
    col = np.floor(mx)
    keep = (dy != 0) & (row >= r_lo) & (row < r_hi) & (col < c_hi)
    dy, xm, seg, row, col = dy[keep], xm[keep], seg[keep], row[keep], col[keep]
    left = col < c_lo
    own = np.where(left, dy, dy * (col + 1.0 - xm) - seg)
    col = np.where(left, c_lo, col)
    flat = (row - r_lo).astype(np.int64) * (w + 2) + (col - c_lo).astype(np.int64)
    size = h * (w + 2)
    acc: Float64Array = np.bincount(flat, weights=own, minlength=size).astype(np.float64)
    acc += np.bincount(flat + 1, weights=dy - own, minlength=size)
    return acc.reshape(h, w + 2)
