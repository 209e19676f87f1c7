"""Regions of interest and the ROI signal: the mean of each region in each frame.

Exports :class:`ROI`, :func:`check_rois`, :func:`region_stats` (and :class:`RegionStats`, the
same for many frames), :func:`roi_stats` and :class:`ROISeries`. An ROI is the
integer rectangle ``frame[y:y+height, x:x+width]`` (``docs/design.md``, "Conventions": x is the
column of the left edge, y the row of the top edge). The P2020 chart protocol measures a light by
the mean of its ROI in every frame; the maximum is kept too, to flag saturation.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError

__all__ = [
    "ROI",
    "ROISeries",
    "RegionStats",
    "check_rois",
    "region_stats",
    "roi_stats",
    "sums_directly",
]


@dataclass(frozen=True, kw_only=True)
class ROI:
    """A measurement region ``frame[y:y+height, x:x+width]`` in integer pixels.

    ``light`` optionally names the light the ROI watches (informative).
    """

    name: str
    x: int
    y: int
    width: int
    height: int
    light: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ParameterError(f"ROI name must be a non-empty string, got {self.name!r}")
        for key in ("x", "y", "width", "height"):
            v = getattr(self, key)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool):
                raise ParameterError(f"ROI {self.name!r}: {key} must be an integer, got {v!r}")
            low = 1 if key in ("width", "height") else 0
            if v < low:
                raise ParameterError(f"ROI {self.name!r}: {key} must be >= {low}, got {v!r}")
            object.__setattr__(self, key, int(v))

    @property
    def slices(self) -> tuple[slice, slice]:
        """(rows, cols) slices of the region."""
        return slice(self.y, self.y + self.height), slice(self.x, self.x + self.width)

    @property
    def area(self) -> int:
        """Number of pixels."""
        return self.width * self.height

    def to_dict(self) -> dict[str, Any]:
        """The ROI as ``{"name", "x", "y", "width", "height"[, "light"]}``."""
        d: dict[str, Any] = {
            "name": self.name,
            "x": self.x,
            "y": self.y,
            "width": self.width,
            "height": self.height,
        }
        if self.light is not None:
            d["light"] = self.light
        return d


def check_rois(rois: Sequence[ROI], *, height: int, width: int, source: str = "") -> None:
    """Refuse duplicate names and ROIs that leave a (height, width) frame, naming the ROI."""
    where = f"{source}: " if source else ""
    if not rois:
        raise ParameterError(f"{where}no ROIs to measure")
    seen: set[str] = set()
    for r in rois:
        if r.name in seen:
            raise ParameterError(f"{where}ROI name {r.name!r} is used twice")
        seen.add(r.name)
        if r.x + r.width > width or r.y + r.height > height:
            raise ParameterError(
                f"{where}ROI {r.name!r} (x {r.x}, y {r.y}, width {r.width}, height {r.height}) "
                f"leaves the {width}x{height} frame"
            )


#: Rough costs, ns, that choose the method (measured on 480 x 640 and 1080 x 1920 frames of
#: 32 x 32 regions): the direct sums take about 8 us per region (the Python loop) and 2 ns per
#: pixel of each region; the tables about 12 ns per pixel of the frame (the cumulative sums
#: and the sliding maxima), whatever the regions.
_DIRECT_NS_PER_REGION = 8000
_DIRECT_NS_PER_PIXEL = 2
_TABLE_NS_PER_PIXEL = 12
#: Elements gathered at once for the maxima of same-shaped regions (float64: 8 MiB).
_GATHER_ELEMENTS = 1 << 20

_Ints = npt.NDArray[np.intp]


@dataclass(frozen=True)
class _Grid:
    """Regions on one sampling grid, in the coordinates of its plane ``img[py::sy, px::sx]``.

    ``shapes`` holds the same regions by shape: (rows, cols, indices, first rows, first cols).
    """

    step: tuple[int, int]
    phase: tuple[int, int]
    index: _Ints
    r0: _Ints
    c0: _Ints
    h: _Ints
    w: _Ints
    shapes: tuple[tuple[int, int, _Ints, _Ints, _Ints], ...]


def _plan(regions: Sequence[tuple[slice, slice]]) -> tuple[_Grid, ...]:
    """The regions by sampling grid (row and col step and phase), then by shape."""
    found: dict[tuple[int, int, int, int], list[tuple[int, int, int, int, int]]] = {}
    for i, (ys, xs) in enumerate(regions):
        sy, sx = ys.step or 1, xs.step or 1
        key = (sy, sx, ys.start % sy, xs.start % sx)
        found.setdefault(key, []).append((i, ys.start // sy, xs.start // sx, _count(ys),
                                          _count(xs)))  # fmt: skip
    grids = []
    for (sy, sx, py, px), items in found.items():
        index, r0, c0, h, w = (np.array(v, dtype=np.intp) for v in zip(*items, strict=True))
        shapes = []
        for hw in np.unique(np.stack([h, w], axis=1), axis=0):
            sel = (h == hw[0]) & (w == hw[1])
            shapes.append((int(hw[0]), int(hw[1]), index[sel], r0[sel], c0[sel]))
        grids.append(_Grid((sy, sx), (py, px), index, r0, c0, h, w, tuple(shapes)))
    return tuple(grids)


class RegionStats:
    """Mean and maximum of fixed regions, frame after frame (:func:`region_stats`).

    The regions are sorted once by sampling grid and shape; calling the object on a frame
    returns ``(mean, maximum)``, each (n,).
    """

    def __init__(self, regions: Sequence[tuple[slice, slice]]) -> None:
        self.regions = list(regions)
        self._n = len(self.regions)
        area = sum(_count(ys) * _count(xs) for ys, xs in self.regions)
        self._area = area
        self._grids: tuple[_Grid, ...] | None = None

    def __call__(
        self, frame: npt.ArrayLike
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Mean and maximum of each region of ``frame``, (R, C)."""
        img = np.asarray(frame)
        if sums_directly(self._n, self._area, img.size):  # a few small regions: sum each
            means = np.empty(self._n)
            maxima = np.empty(self._n)
            for i, (ys, xs) in enumerate(self.regions):
                region = img[ys, xs]
                means[i] = np.mean(region, dtype=np.float64)
                maxima[i] = np.max(region)
            return means, maxima
        if self._grids is None:
            self._grids = _plan(self.regions)
        means = np.empty(self._n)
        maxima = np.empty(self._n)
        for g in self._grids:
            plane = img[g.phase[0] :: g.step[0], g.phase[1] :: g.step[1]]
            means[g.index] = _table_means(plane, g)
            for h, w, index, r0, c0 in g.shapes:
                maxima[index] = _maxima(plane, h, w, r0, c0)
        return means, maxima


def sums_directly(n: int, area: int, size: int) -> bool:
    """Whether :class:`RegionStats` sums ``n`` regions of ``area`` pixels in all one by one.

    On a frame of ``size`` pixels; else it takes summed-area tables of the frame. The direct
    sums of a region depend on its pixels and their layout alone, not on the rest of the frame.
    """
    return n * _DIRECT_NS_PER_REGION + area * _DIRECT_NS_PER_PIXEL <= _TABLE_NS_PER_PIXEL * size


def _count(s: slice) -> int:
    return len(range(s.start, s.stop, s.step or 1))


def region_stats(
    frame: npt.ArrayLike, regions: Sequence[tuple[slice, slice]]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Mean and maximum of each region of one frame.

    Few small regions are summed directly (``np.mean`` of each); many, or large ones, through
    a summed-area table per sampling grid (Crow 1984: the sum over a rectangle is four
    look-ups in the table of cumulative sums, so each mean costs O(1) after one O(R C) pass).
    Both sum in float64; they agree to rounding (integer codes, and float32 values of a narrow
    range: exactly, while the sums stay below 2**53 ulps; otherwise within about
    ``1e-16 x`` the sum of ``|frame|`` up to the region's far corner, divided by its area).
    Maxima are exact: per shape, a sliding-window maximum (log-step doubling) when that is
    cheaper than gathering each region's pixels, else the regions' windows gathered a chunk at
    a time; no Python loop runs per region. For a video, build :class:`RegionStats` once.

    Parameters
    ----------
    frame : (R, C) array_like
        One frame (one channel), finite values (NaN or inf spread through a summed-area table:
        the caller checks first).
    regions : sequence of (rows, cols) slices
        ``ROI.slices``, or stepped slices (one CFA plane of an ROI); inside the frame.

    Returns
    -------
    mean, maximum : (n,) ndarray
        In the frame's unit; the mean is accumulated in float64.

    References
    ----------
    F. C. Crow, "Summed-area tables for texture mapping", SIGGRAPH 1984, 207-212.
    """
    return RegionStats(regions)(frame)


def _table_means(plane: npt.NDArray[Any], g: _Grid) -> npt.NDArray[np.float64]:
    """Means of one grid's regions from the summed-area table of its plane (float64)."""
    table = np.zeros((plane.shape[0] + 1, plane.shape[1] + 1))
    np.cumsum(plane, axis=0, dtype=np.float64, out=table[1:, 1:])
    np.cumsum(table[1:, 1:], axis=1, out=table[1:, 1:])
    r1, c1 = g.r0 + g.h, g.c0 + g.w
    total = table[r1, c1] - table[g.r0, c1] - table[r1, g.c0] + table[g.r0, g.c0]
    return total / (g.h * g.w)


def _sliding_max(a: npt.NDArray[Any], size: int, axis: int) -> npt.NDArray[Any]:
    """Maximum over every window of ``size`` along ``axis`` (output shorter by size - 1).

    Windows of 1, 2, 4, ... by doubling; a window of any size is the maximum of two windows of
    the largest power of two not above it, overlapping (the maximum does not mind).
    """
    out = np.moveaxis(a, axis, 0)
    width = 1
    while 2 * width <= size:
        out = np.maximum(out[:-width], out[width:])
        width *= 2
    if width < size:
        shift = size - width
        out = np.maximum(out[:-shift], out[shift:])
    return np.moveaxis(out, 0, axis)


def _maxima(
    plane: npt.NDArray[Any], h: int, w: int, r0: _Ints, c0: _Ints
) -> npt.NDArray[np.float64]:
    """Maxima of the h x w regions at (r0, c0) of the plane."""
    passes = max(1, int(h).bit_length() + int(w).bit_length())
    # gathering costs about 2.5 times a doubling pass per element (480 x 640, 32 x 32 windows)
    if 2 * r0.size * h * w > passes * plane.size:
        return _sliding_max(_sliding_max(plane, h, 0), w, 1)[r0, c0].astype(np.float64)
    windows = np.lib.stride_tricks.sliding_window_view(plane, (h, w))
    out = np.empty(r0.size)
    step = max(1, _GATHER_ELEMENTS // (h * w))
    for a in range(0, r0.size, step):
        out[a : a + step] = windows[r0[a : a + step], c0[a : a + step]].max(axis=(1, 2))
    return out


def roi_stats(
    frame: npt.ArrayLike, rois: Iterable[ROI]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Mean and maximum of each ROI in one frame (:func:`region_stats` of their slices)."""
    return region_stats(frame, [r.slices for r in rois])


@dataclass(frozen=True)
class ROISeries:
    """ROI signals of a video: ``mean`` and ``maximum`` of shape (F, n_roi)."""

    rois: tuple[ROI, ...]
    mean: npt.NDArray[np.float64]
    maximum: npt.NDArray[np.float64]
