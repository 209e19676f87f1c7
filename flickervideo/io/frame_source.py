"""A sequence of frames of one channel, whatever made them: the interface ``measure`` reads.

Exports :class:`FrameSource`, :data:`COLOUR_CHANNELS` and the helpers the sources share
(:func:`pick_channel`, :func:`image_planes`). Channels of colour images and videos are code
values of ``R``, ``G`` or ``B``, or by default ``Y``, the BT.601 luma exactly as OpenCV's
``cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)`` computes it (rounded to the frame's integer type);
grey frames have the one channel ``Y``.
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import show
from ..errors import InputError, ParameterError

__all__ = ["COLOUR_CHANNELS", "FloatFrame", "FrameSource", "image_planes", "pick_channel"]

#: Channels of a colour image or video.
COLOUR_CHANNELS = ("Y", "R", "G", "B")
_BGR_INDEX = {"B": 0, "G": 1, "R": 2}

FloatFrame = npt.NDArray[np.float64]


class FrameSource(abc.ABC):
    """A sequence of frames of one channel, read one at a time.

    Made by :func:`open_frames`; iterate over it for the frames in order.

    Attributes
    ----------
    kind : {"render", "exr-sequence", "image-sequence", "video"}
        What the path is.
    path : Path
        The path (or glob pattern) that was opened.
    fps : float or None
        Frame rate: the video's, or an EXR sequence's ``framesPerSecond`` header attribute;
        None when unknown (PNG and TIFF carry none).
    height, width : int
        Frame size in pixels (rows, columns), that of the first frame.
    channel : str
        The channel the frames hold.
    channels : tuple of str
        The channels that could have been chosen.
    names : tuple of str or None
        The file names of a sequence, in frame order; None for a video.
    saturation_level : float or None
        The value of a clipped pixel: the largest code value of the decoded integer frames
        (255 for 8 bits; 65535 for 16 bits, and for videos of 9 to 16 bits, which are decoded
        scaled to 16 bits); None for float frames (EXR, float TIFF).
    attributes : dict
        The first frame's EXR header attributes (empty for other kinds): a render records its
        CFA pattern and the saturation of each raw exposure there.
    transfer_tag : str or None
        The transfer characteristics a video stream is tagged with, by PyAV's name in lower case
        (``"iec61966_2_1"`` is sRGB, ``"bt709"``, ``"linear"``, ``"unspecified"``, ...); None
        for frames whose files carry no such tag here (EXR, PNG and TIFF as OpenCV reads them).
    """

    attributes: dict[str, Any] = {}  # noqa: RUF012 - replaced per instance, never mutated
    transfer_tag: str | None = None

    kind: str
    path: Path
    fps: float | None
    height: int
    width: int
    channel: str
    channels: tuple[str, ...]
    names: tuple[str, ...] | None
    saturation_level: float | None

    @property
    @abc.abstractmethod
    def n_frames(self) -> int:
        """Number of frames."""

    def __len__(self) -> int:
        return self.n_frames

    @abc.abstractmethod
    def __iter__(self) -> Iterator[FloatFrame]:
        """Yield the frames in order, each a new (R, C) float64 array."""

    @abc.abstractmethod
    def frame(self, k: int) -> FloatFrame:
        """Return frame ``k`` (0-based) as an (R, C) float64 array.

        A sequence reads that one file; a video is decoded from its start up to frame ``k``.

        Raises
        ------
        ParameterError
            For ``k`` outside [0, n_frames).
        """

    def render_run(self) -> dict[str, Any] | None:
        """The ``run.json`` record of the render these frames are, when it is not a file.

        None here: a render folder's record is its ``run.json``, read by ``measure``. Frames
        made in memory (:mod:`flickervideo.sweep.scene_series`) carry their record instead,
        asked for after the frames have been read.
        """
        return None

    def iter_channels(
        self, extra: tuple[str, ...] = ()
    ) -> Iterator[tuple[FloatFrame, dict[str, FloatFrame]]]:
        """Yield each frame with the same frame's ``extra`` channels, read once per file.

        Only EXR sequences have further channels; other kinds refuse a non-empty ``extra``.
        """
        if extra:
            raise ParameterError(
                f"{self.path}: only EXR frames have further channels, asked for {list(extra)}"
            )
        for f in self:
            yield f, {}

    def __repr__(self) -> str:
        return (
            f"<{type(self).__name__} kind={self.kind!r} path={str(self.path)!r} "
            f"{self.height}x{self.width} channel={self.channel!r}>"
        )

    def _check_index(self, k: Any, n: int) -> int:
        if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)):
            raise ParameterError(f"frame index must be an integer, got {show(k)}")
        if not 0 <= k < n:
            raise ParameterError(f"frame index must be in [0, {n}), got {int(k)}")
        return int(k)


def pick_channel(channel: Any, available: tuple[str, ...], default: str, where: str) -> str:
    """``channel`` if ``available`` has it, ``default`` for None; the error names ``where``.

    A single plane is named as such (``the input has one plane, 'Y'``), not as a one-item list.
    """
    if channel is None:
        return default
    if not isinstance(channel, str) or channel not in available:
        if len(available) == 1:
            raise ParameterError(
                f"channel {show(channel)} is invalid for {where}: the input has one plane, "
                f"{available[0]!r}, so the channel must be {available[0]!r} (or left out)"
            )
        listed = ", ".join(repr(c) for c in available)
        raise ParameterError(
            f"channel {show(channel)} is invalid for {where}, it must be one of ({listed})"
        )
    return channel


class Planes:
    """The channels of one decoded frame: their names, and a function returning one of them."""

    def __init__(
        self,
        names: tuple[str, ...],
        get: Callable[[str], FloatFrame],
        saturation: float | None = None,
    ) -> None:
        self.names = names
        self.get = get
        self.saturation = saturation

    def __contains__(self, name: str) -> bool:
        return name in self.names


def image_planes(where: object, image: npt.NDArray[Any]) -> Planes:
    """The planes of a decoded grey (R, C), BGR (R, C, 3) or BGRA (R, C, 4) frame."""
    if image.ndim == 3 and image.shape[2] == 1:
        image = image[:, :, 0]
    top = float(np.iinfo(image.dtype).max) if image.dtype.kind == "u" else None
    if image.ndim == 2:
        return Planes(("Y",), lambda name: image.astype(np.float64), top)
    if image.ndim == 3 and image.shape[2] in (3, 4):
        import cv2  # heavy: loaded on first use

        code = cv2.COLOR_BGR2GRAY if image.shape[2] == 3 else cv2.COLOR_BGRA2GRAY

        def get(name: str) -> FloatFrame:
            if name == "Y":  # OpenCV's BT.601 luma, in the frame's own integer type
                return np.asarray(cv2.cvtColor(image, code), dtype=np.float64)
            return image[:, :, _BGR_INDEX[name]].astype(np.float64)

        return Planes(COLOUR_CHANNELS, get, top)
    raise InputError(f"{where}: unsupported pixel layout of shape {image.shape}")
