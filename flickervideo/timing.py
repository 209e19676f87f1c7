"""Exposure timing of a rolling- or global-shutter camera: the window [t0, t1] per pixel row.

Exports :class:`ExposureTiming`. Row r of frame k, exposure e, is exposed over

    t0 = start + k / fps + r * line_time + offset_e,    t1 = t0 + exposure_e

(``docs/design.md``, "Rolling-shutter windows"); line_time = 0 is a global shutter. The study, the
sweep and the renderer all take their windows from here. Times are float64 seconds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ._checks import check_finite, check_non_negative, check_positive, show
from .errors import ParameterError

__all__ = ["ExposureTiming", "window_start"]


def window_start(
    frame: npt.ArrayLike,
    row: npt.ArrayLike,
    *,
    fps: npt.ArrayLike,
    offset_s: npt.ArrayLike,
    line_time_s: npt.ArrayLike,
    start_s: npt.ArrayLike,
) -> npt.NDArray[np.float64]:
    """Start of the exposure window of each (frame, row, exposure), elementwise, s.

    ``(row * line_time + offset) + (start + frame / fps)``: the sub-frame terms first, the
    large frame start last, which keeps them exact in float64. Every argument broadcasts
    (numpy rules), so one formula serves one camera (:meth:`ExposureTiming.windows`) and a
    batch of cameras (the sweep). The window ends ``exposure`` later.
    """
    f = np.asarray(frame, dtype=np.float64)
    r = np.asarray(row, dtype=np.float64)
    line, offset, start = (
        np.asarray(v, dtype=np.float64) for v in (line_time_s, offset_s, start_s)
    )
    return (r * line + offset) + (start + f / np.asarray(fps, dtype=np.float64))


@dataclass(frozen=True, kw_only=True)
class ExposureTiming:
    """When each row of each frame integrates light.

    Parameters
    ----------
    fps : float
        Frame rate in frames per second, > 0.
    exposures_s : sequence of float, s
        Exposure time of each exposure of a frame (one for a plain camera, several for HDR),
        each > 0.
    offsets_s : sequence of float, s, optional
        Start of each exposure relative to the row's start; default 0 for all (the HDR timing
        modes set them). One per exposure, each >= 0.
    line_time_s : float, s
        Row-to-row delay of the rolling shutter, >= 0; 0 is a global shutter.
    start_s : float, s
        Exposure start of row 0 of frame 0.

    Raises
    ------
    ParameterError
        When an exposure ends after the next frame's exposure of the same row begins
        (offset + exposure > 1 / fps).
    """

    fps: float
    exposures_s: tuple[float, ...]
    offsets_s: tuple[float, ...] | None = None
    line_time_s: float = 0.0
    start_s: float = 0.0

    def __post_init__(self) -> None:
        fps = check_positive("fps", self.fps)
        exposures = _float_tuple("exposures_s", self.exposures_s, check_positive)
        if not exposures:
            raise ParameterError("exposures_s must hold at least one exposure, got none")
        offsets = (
            (0.0,) * len(exposures)
            if self.offsets_s is None
            else _float_tuple("offsets_s", self.offsets_s, check_non_negative)
        )
        if len(offsets) != len(exposures):
            raise ParameterError(
                f"offsets_s must hold one offset per exposure ({len(exposures)}), "
                f"got {len(offsets)}"
            )
        period = 1.0 / fps
        for i, (off, exp) in enumerate(zip(offsets, exposures, strict=True)):
            if off + exp > period * (1 + 1e-9):
                raise ParameterError.of(
                    f"exposures_s[{i}]",
                    f"ends {1e3 * (off + exp):.6g} ms after the row's start, after the next frame "
                    f"begins (frame period {1e3 * period:.6g} ms at {fps:g} fps): shorten the "
                    "exposure or lower fps",
                )
        object.__setattr__(self, "fps", fps)
        object.__setattr__(self, "exposures_s", exposures)
        object.__setattr__(self, "offsets_s", offsets)
        object.__setattr__(self, "line_time_s", check_non_negative("line_time_s", self.line_time_s))
        object.__setattr__(self, "start_s", check_finite("start_s", self.start_s))

    @property
    def n_exposures(self) -> int:
        """Number of exposures per frame."""
        return len(self.exposures_s)

    @property
    def frame_period_s(self) -> float:
        """1 / fps, in seconds."""
        return 1.0 / self.fps

    def check_readout(self, rows: int) -> None:
        """Refuse a readout of ``rows`` rows (rows x line time) that does not fit a frame period.

        Raises
        ------
        ParameterError
            About ``line_time_s``, naming the rows, the line time and the period.
        """
        period = 1.0 / self.fps
        readout = rows * self.line_time_s
        if readout > period * (1 + 1e-9):
            raise ParameterError.of(
                "line_time_s",
                f"{rows} rows x {1e6 * self.line_time_s:g} us = {1e3 * readout:.6g} ms of readout "
                f"do not fit in the frame period {1e3 * period:.6g} ms",
            )

    def frame_start(self, frames: npt.ArrayLike) -> Any:
        """Start of row 0, exposure 0 of frame(s) ``frames`` (s)."""
        k = np.asarray(frames, dtype=np.float64)
        return self.start_s + k / self.fps

    def windows(
        self, frames: int | npt.ArrayLike, rows: int | npt.ArrayLike = 1
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Return the exposure windows of the given frames and rows.

        Parameters
        ----------
        frames : int or (F,) array_like of int
            A number of frames (0 .. F-1) or the frame indices.
        rows : int or (R,) array_like of int
            A number of rows (0 .. R-1) or the row indices.

        Returns
        -------
        t0, t1 : (F, R, E) ndarray, s
            Window start and end for each frame, row and exposure.
        """
        k = _indices("frames", frames)
        r = _indices("rows", rows)
        offsets = np.asarray(self.offsets_s)
        exposures = np.asarray(self.exposures_s)
        t0 = window_start(
            k[:, None, None],
            r[None, :, None],
            fps=self.fps,
            offset_s=offsets[None, None, :],
            line_time_s=self.line_time_s,
            start_s=self.start_s,
        )
        t1 = t0 + exposures[None, None, :]
        return t0, t1


def _indices(name: str, value: int | npt.ArrayLike) -> npt.NDArray[np.float64]:
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        if value < 0:
            raise ParameterError(f"{name} must be >= 0, got {show(value)}")
        return np.arange(int(value), dtype=np.float64)
    arr = np.asarray(value)
    if arr.ndim != 1 or not np.issubdtype(arr.dtype, np.integer):
        raise ParameterError(f"{name} must be a count or a 1-d array of integer indices")
    if np.any(arr < 0):
        raise ParameterError(f"{name} indices must be >= 0, got {int(arr.min())}")
    return arr.astype(np.float64)


def _float_tuple(name: str, values: Sequence[Any], check: Any) -> tuple[float, ...]:
    if isinstance(values, (int, float)):
        values = (values,)
    return tuple(check(f"{name}[{i}]", v) for i, v in enumerate(values))
