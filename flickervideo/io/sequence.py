"""Frames from files, one file a frame: EXR sequences, and PNG/TIFF sequences through OpenCV.

Exports :class:`SequenceSource`. EXR frames give the stored float values of a channel, by default
``Y``, else the only channel, else ``G``; PNG and TIFF give code values (8 or 16 bits).
"""

from __future__ import annotations

from collections.abc import Iterator
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..errors import InputError, ParameterError
from .exr import read_exr
from .frame_source import FloatFrame, FrameSource, Planes, image_planes, pick_channel

__all__ = ["SequenceSource"]


def _default_exr_channel(names: tuple[str, ...], file: Path) -> str:
    """``"Y"`` if present, else the only channel, else ``"G"``."""
    if "Y" in names:
        return "Y"
    if len(names) == 1:
        return names[0]
    if "G" in names:
        return "G"
    listed = ", ".join(repr(c) for c in names)
    raise ParameterError(
        f"{file}: no default channel (Y, the only one, or G); pass channel= one of ({listed})"
    )


class SequenceSource(FrameSource):
    """Frames from files, one file a frame (EXR, or PNG/TIFF through OpenCV)."""

    def __init__(
        self,
        kind: str,
        path: Path,
        files: list[Path],
        channel: str | None,
    ) -> None:
        self.kind = kind
        self.path = path
        self._files = files
        self.names = tuple(f.name for f in files)
        self._exr = kind != "image-sequence"
        planes, meta = self._planes(files[0])
        self.channels = planes.names
        self.saturation_level = planes.saturation
        default = "Y"
        if self._exr and channel is None:
            default = _default_exr_channel(planes.names, files[0])
        self.channel = pick_channel(channel, self.channels, default, str(files[0]))
        first = planes.get(self.channel)
        self.height, self.width = first.shape
        fps = meta.get("framesPerSecond")
        self.fps = float(fps) if isinstance(fps, (Fraction, int, float)) and fps > 0 else None
        self.attributes = dict(meta)

    @property
    def n_frames(self) -> int:
        """Number of frames (files)."""
        return len(self._files)

    def __iter__(self) -> Iterator[FloatFrame]:
        """Yield the frames in order, each a new (R, C) float64 array."""
        for file in self._files:
            yield self._read(file)

    def frame(self, k: int) -> FloatFrame:
        """Return frame ``k`` (0-based), read from its file, as an (R, C) float64 array."""
        return self._read(self._files[self._check_index(k, len(self._files))])

    def iter_channels(
        self, extra: tuple[str, ...] = ()
    ) -> Iterator[tuple[FloatFrame, dict[str, FloatFrame]]]:
        """Yield each frame with the same file's ``extra`` channels (EXR: one read per file)."""
        if extra and not self._exr:
            raise ParameterError(
                f"{self.path}: only EXR frames have further channels, asked for {list(extra)}"
            )
        for file in self._files:
            planes, _ = self._planes(file)
            missing = [c for c in (self.channel, *extra) if c not in planes]
            if missing:
                listed = ", ".join(repr(c) for c in planes.names)
                raise InputError(f"{file}: has no channel {missing[0]!r} (it has {listed})")
            main = planes.get(self.channel)
            if main.shape != (self.height, self.width):
                raise InputError(
                    f"{file}: frame size {main.shape[0]}x{main.shape[1]} (rows x cols) differs "
                    f"from the first frame's {self.height}x{self.width} ({self._files[0].name})"
                )
            yield main, {c: planes.get(c) for c in extra}

    def _read(self, file: Path) -> FloatFrame:
        planes, _ = self._planes(file)
        if self.channel not in planes:
            listed = ", ".join(repr(c) for c in planes.names)
            raise InputError(
                f"{file}: has no channel {self.channel!r} (it has {listed}), unlike the first "
                f"frame {self._files[0].name}"
            )
        out = planes.get(self.channel)
        if out.shape != (self.height, self.width):
            raise InputError(
                f"{file}: frame size {out.shape[0]}x{out.shape[1]} (rows x cols) differs from the "
                f"first frame's {self.height}x{self.width} ({self._files[0].name})"
            )
        return out

    def _planes(self, file: Path) -> tuple[Planes, dict[str, Any]]:
        """The file's planes by channel name, and its header attributes (EXR only)."""
        if self._exr:
            data, attributes = read_exr(file)
            return Planes(tuple(data), lambda name: data[name].astype(np.float64)), attributes
        return image_planes(file, _imread(file)), {}


def _imread(file: Path) -> npt.NDArray[Any]:
    import cv2  # heavy: loaded on first use

    image = cv2.imread(str(file), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise InputError(f"{file}: cannot decode the image (damaged, or not a PNG/TIFF)")
    return np.asarray(image)
