"""Regions of interest and the ROI signal: the mean of each region in each frame.

Exports :class:`ROI`, :func:`check_rois`, :func:`region_stats`, :func:`roi_stats` and
:class:`ROISeries`. An ROI is the
integer rectangle ``frame[y:y+height, x:x+width]`` (``DESIGN.md`` conventions: x is the column of
the left edge, y the row of the top edge). The P2020 chart protocol measures a light by the mean
of its ROI in every frame; the maximum is kept too, to flag saturation.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError

__all__ = ["ROI", "ROISeries", "check_rois", "region_stats", "roi_stats"]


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


def region_stats(
    frame: npt.ArrayLike, regions: Sequence[tuple[slice, slice]]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Mean and maximum of each region of one frame.

    Parameters
    ----------
    frame : (R, C) array_like
        One frame (one channel).
    regions : sequence of (rows, cols) slices
        ``ROI.slices``, or stepped slices (one CFA plane of an ROI).

    Returns
    -------
    mean, maximum : (n,) ndarray
        In the frame's unit; the mean is accumulated in float64.
    """
    img = np.asarray(frame)
    means = np.empty(len(regions))
    maxima = np.empty(len(regions))
    for i, (ys, xs) in enumerate(regions):
        region = img[ys, xs]
        means[i] = np.mean(region, dtype=np.float64)
        maxima[i] = np.max(region)
    return means, maxima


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
