"""Video files read frame by frame with PyAV, and a camera video as frames to measure.

Exports :func:`read_video`, :class:`VideoReader`, :class:`VideoInfo` and :class:`VideoSource`
(the :class:`~flickervideo.io.frame_source.FrameSource` of a video file). Frames are decoded one
at a time; Y'CbCr is converted with the stream's own matrix and range. The stream's transfer
tag is read (:attr:`VideoInfo.transfer`, ``VideoSource.transfer_tag``) but not applied: the
frames are the decoded code values, and ``measure`` decides whether to linearize them.

References
----------
PyAV: https://pyav.basswood-io.com/docs/stable/.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import av
import av.error
import numpy.typing as npt
from av.video.reformatter import ColorTrc

from .._checks import validate_choice
from ..errors import InputError
from .formats import READ_FORMATS
from .frame_source import COLOUR_CHANNELS, FloatFrame, FrameSource, image_planes, pick_channel

__all__ = ["VideoInfo", "VideoReader", "VideoSource", "read_video"]

PathLike = str | os.PathLike[str]


@dataclass(frozen=True)
class VideoInfo:
    """What a video file's first video stream says about itself.

    Attributes
    ----------
    path : Path
        The file.
    codec : str
        FFmpeg's name of the codec (``"h264"``, ``"ffv1"``, ``"mjpeg"``, ...).
    width, height : int
        Frame size in pixels (columns, rows).
    fps : float or None
        Average frame rate in frames per second, None if the container does not say.
    frames : int or None
        Number of frames if the container records it (MP4, AVI), None if not (Matroska).
    pix_fmt : str
        FFmpeg's pixel format of the decoded frames (``"yuv420p"``, ``"gray16le"``, ...).
    transfer : str
        The stream's transfer characteristics tag (ITU-T H.273 ``TransferCharacteristics``, as
        the codec context's ``color_trc``), by PyAV's :class:`~av.video.reformatter.ColorTrc`
        name in lower case: ``"iec61966_2_1"`` (sRGB), ``"bt709"``, ``"gamma22"``,
        ``"linear"``, ...; ``"unspecified"`` when the stream does not say (or says a reserved
        value).
    """

    path: Path
    codec: str
    width: int
    height: int
    fps: float | None
    frames: int | None
    pix_fmt: str
    transfer: str = "unspecified"


class VideoReader:
    """A video file's stream info and its frames, decoded one at a time.

    Made by :func:`read_video`. Iterating opens the file, yields one ndarray per frame and
    closes the file at the end (or when the iteration is abandoned and collected); each
    iteration starts again from the first frame. No file stays open between iterations.

    Attributes
    ----------
    info : VideoInfo
        The stream info.
    format : str
        The pixel layout of the frames (:data:`READ_FORMATS`).
    """

    def __init__(self, info: VideoInfo, format: str) -> None:
        self.info = info
        self.format = format

    def __iter__(self) -> Iterator[npt.NDArray[Any]]:
        """Yield the frames: (R, C, 3) for RGB/BGR layouts, (R, C) for grey; uint8 or uint16."""
        for k, vf in enumerate(self._decode()):
            try:
                image = _frame_array(vf, self.format)
            except (av.error.FFmpegError, ValueError) as exc:
                path = self.info.path
                raise InputError(
                    f"{path}: cannot convert frame {k} to {self.format}: {exc}"
                ) from exc
            yield image

    def count(self) -> int:
        """Return the number of frames, by decoding the whole stream (slow for long videos)."""
        return sum(1 for _ in self._decode())

    def _decode(self) -> Iterator[av.VideoFrame]:
        path = self.info.path
        k = 0
        try:
            with av.open(str(path)) as container:
                for vf in container.decode(container.streams.video[0]):
                    yield vf
                    k += 1
        except (av.error.FFmpegError, OSError) as exc:
            raise InputError(f"{path}: cannot decode frame {k}: {exc}") from exc


def _frame_array(vf: av.VideoFrame, layout: str) -> npt.NDArray[Any]:
    """The frame as an array; Y'CbCr is converted with the frame's own matrix and range."""
    if vf.format.name == layout:
        return vf.to_ndarray()
    return vf.to_ndarray(format=layout, src_color_range=vf.color_range)


def _transfer_name(code: int | None) -> str:
    """PyAV's name of a ``color_trc`` code, lower case; reserved or unknown codes: unspecified."""
    try:
        return ColorTrc(int(code or 0)).name.lower()
    except ValueError:  # 0 and 3 are reserved in H.273; PyAV's enum has no name for them
        return "unspecified"


def pix_fmt_bits(pix_fmt: str) -> int:
    try:
        return max(c.bits for c in av.VideoFormat(pix_fmt).components)
    except (ValueError, av.error.FFmpegError):  # an unknown format: assume 8 bits
        return 8


def is_grey(pix_fmt: str) -> bool:
    return pix_fmt.startswith(("gray", "ya"))


def read_video(path: PathLike, *, format: str | None = None) -> VideoReader:
    """Open a video file for frame-by-frame decoding with PyAV.

    Parameters
    ----------
    path : path-like
        Any video FFmpeg can read (MP4, MKV, AVI, MOV, WebM, ...); its first video stream is
        used.
    format : {"rgb24", "bgr24", "gray", "gray16le", "rgb48le", "bgr48le"}, optional
        The pixel layout of the frames. Default: ``"gray16le"`` (uint16 (R, C)) for grey
        streams of more than 8 bits, ``"rgb48le"`` (uint16 (R, C, 3)) for colour streams of
        more than 8 bits, ``"rgb24"`` (uint8 (R, C, 3)) for everything else.

    Returns
    -------
    VideoReader
        ``.info`` (:class:`VideoInfo`) and iteration over the frames.

    Raises
    ------
    InputError
        When the file does not exist, cannot be opened as a video, or has no video stream
        (the message names the path).
    ParameterError
        For an unknown ``format``.
    """
    if format is not None:
        validate_choice("format", format, READ_FORMATS)
    source = Path(path)
    if not source.is_file():
        raise InputError(f"{source}: no such video file")
    try:
        with av.open(str(source)) as container:
            if not container.streams.video:
                raise InputError(f"{source}: the file has no video stream")
            stream = container.streams.video[0]
            ctx = stream.codec_context
            rate = stream.average_rate or stream.guessed_rate or stream.base_rate
            pix_fmt = ctx.pix_fmt or ""
            info = VideoInfo(
                path=source,
                codec=ctx.name,
                width=int(ctx.width),
                height=int(ctx.height),
                fps=float(rate) if rate else None,
                frames=int(stream.frames) if stream.frames else None,
                pix_fmt=pix_fmt,
                transfer=_transfer_name(ctx.color_trc),
            )
    except (av.error.FFmpegError, OSError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{source}: cannot open as a video: {exc}") from exc
    if format is None:
        deep = pix_fmt_bits(pix_fmt) > 8
        format = ("gray16le" if is_grey(pix_fmt) else "rgb48le") if deep else "rgb24"
    return VideoReader(info, format)


class VideoSource(FrameSource):
    """Frames decoded from a video file with PyAV."""

    def __init__(self, path: Path, channel: str | None) -> None:
        self.kind = "video"
        self.path = path
        self.names = None
        info = read_video(path).info
        self.info = info
        self.transfer_tag = info.transfer
        grey = is_grey(info.pix_fmt)
        deep = pix_fmt_bits(info.pix_fmt) > 8
        if grey:
            layout = "gray16le" if deep else "gray"
            self.channels = ("Y",)
        else:
            layout = "bgr48le" if deep else "bgr24"
            self.channels = COLOUR_CHANNELS
        self.channel = pick_channel(channel, self.channels, "Y", str(path))
        self.saturation_level = 65535.0 if deep else 255.0
        self._reader = VideoReader(info, layout)
        self.height, self.width = info.height, info.width
        self.fps = info.fps
        self._n_frames = info.frames

    @property
    def n_frames(self) -> int:
        """Number of frames: as the container records it, else counted by decoding (once)."""
        if self._n_frames is None:
            self._n_frames = self._reader.count()
        return self._n_frames

    def __iter__(self) -> Iterator[FloatFrame]:
        """Yield the frames in order, each a new (R, C) float64 array."""
        for k, image in enumerate(self._reader):
            yield self._plane(k, image)

    def frame(self, k: int) -> FloatFrame:
        """Return frame ``k`` (0-based), decoding the video from its start."""
        k = self._check_index(k, self.n_frames)
        for j, image in enumerate(self._reader):
            if j == k:
                return self._plane(k, image)
        raise InputError(f"{self.path}: the video ends before frame {k}")

    def _plane(self, k: int, image: npt.NDArray[Any]) -> FloatFrame:
        if image.shape[:2] != (self.height, self.width):
            raise InputError(
                f"{self.path}: frame {k} is {image.shape[0]}x{image.shape[1]} (rows x cols), "
                f"the stream is {self.height}x{self.width}"
            )
        return image_planes(f"{self.path}: frame {k}", image).get(self.channel)
