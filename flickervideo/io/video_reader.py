"""Video files read frame by frame with PyAV, and a camera video as frames to measure.

Exports :func:`read_video`, :class:`VideoReader`, :class:`VideoInfo`, :class:`VideoSource`
(the :class:`~flickervideo.io.frame_source.FrameSource` of a video file) and
:class:`TruncatedVideo`. Frames are decoded one at a time; Y'CbCr is converted with the stream's
own matrix and range. The stream's transfer tag is read (:attr:`VideoInfo.transfer`,
``VideoSource.transfer_tag``) but not applied: the frames are the decoded code values, and
``measure`` decides whether to linearize them.

A video that ends early (a file cut short, a copy that stopped) is recognised against what its
container declares: the stream's duration (its own, Matroska's ``DURATION`` tag, or the
container's when it holds only this stream) and the frame count (MP4's sample table). The stream
ended early when decoding fails midway, when the last frame ends more than half a frame period
before the declared duration, or, without a duration to compare, when fewer frames decode than
the count (a stream that lasts its duration with fewer frames is whole: an edit list can hide
samples); iterating then raises :class:`TruncatedVideo` after the last good frame.

References
----------
PyAV: https://pyav.basswood-io.com/docs/stable/.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import av
import av.error
import numpy.typing as npt
from av.video.reformatter import ColorTrc

from .._checks import validate_choice
from .._files import show_path
from ..errors import InputError
from .formats import READ_FORMATS
from .frame_source import COLOUR_CHANNELS, FloatFrame, FrameSource, image_planes, pick_channel

__all__ = ["TruncatedVideo", "VideoInfo", "VideoReader", "VideoSource", "read_video"]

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
    duration : float or None
        The stream's declared duration in seconds: its own, else its Matroska ``DURATION`` tag,
        else the container's when the file holds only this stream; None if none is declared.
    start : float
        Presentation time of the stream's start, seconds (what ``duration`` counts from).
    """

    path: Path
    codec: str
    width: int
    height: int
    fps: float | None
    frames: int | None
    pix_fmt: str
    transfer: str = "unspecified"
    duration: float | None = None
    start: float = 0.0

    @property
    def declared_frames(self) -> int | None:
        """The frame count the container declares: ``frames``, else duration x fps."""
        if self.frames:
            return self.frames
        if self.duration and self.fps:
            return round(self.duration * self.fps)
        return None

    def declaration(self) -> str:
        """What the container declares, for messages (``"30 frames"``, ``"1.2 s at 25 fps"``)."""
        if self.frames:
            return f"{self.frames} frames"
        n = self.declared_frames
        shown = f"{self.duration:.6g} s" + (f" at {self.fps:g} fps" if self.fps else "")
        return f"{n} frames ({shown})" if n is not None else shown


class TruncatedVideo(InputError):
    """A video's stream ends before what its container declares (or fails to decode midway).

    Raised by iteration after the last frame that decoded. ``frames_read`` frames were decoded
    (frames 0 .. frames_read - 1); ``frames_declared`` is what the container declares (None when
    only a decoding failure tells).
    """

    def __init__(self, message: str, *, frames_read: int, frames_declared: int | None) -> None:
        super().__init__(message)
        self.frames_read = frames_read
        self.frames_declared = frames_declared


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
        """Return the number of frames that decode, by decoding the whole stream (slow)."""
        n = 0
        try:
            for _ in self._decode():
                n += 1
        except TruncatedVideo as exc:
            if not exc.frames_read:
                raise
            return exc.frames_read
        return n

    def _decode(self) -> Iterator[av.VideoFrame]:
        """The decoded frames; :class:`TruncatedVideo` after the last, if the stream ends early."""
        info = self.info
        k = 0
        end: float | None = 0.0  # where the last frame decoded ends, s (None: not known)
        try:
            with av.open(str(info.path)) as container:
                stream = container.streams.video[0]
                for vf in container.decode(stream):
                    end = _frame_end(vf, stream.time_base, info.fps)
                    yield vf
                    k += 1
        except (av.error.FFmpegError, OSError) as exc:
            raise _truncated(info, k, f"cannot decode frame {k} ({_reason(exc)})") from None
        if k == 0 and (info.declared_frames or info.duration):
            raise _truncated(info, k, "")
        early = None  # whether the last frame ends early by the declared duration
        if end is not None and info.duration and info.fps:
            early = info.start + info.duration - end > 0.5 / info.fps
        if early and end is not None:
            raise _truncated(info, k, "", f"its last frame ends at {end - info.start:.6g} s")
        # fewer frames than the sample table says, unless the stream still lasts its declared
        # duration (an edit list can hide samples of a whole file)
        if info.frames and k < info.frames and early is None:
            raise _truncated(info, k, "")


def _frame_end(vf: av.VideoFrame, time_base: Any, fps: float | None) -> float | None:
    """Where a decoded frame ends, s: its time plus its duration (else one frame period)."""
    if vf.pts is None or time_base is None:
        return None
    length = float(vf.duration * time_base) if vf.duration else (1.0 / fps if fps else 0.0)
    return float(vf.pts * time_base) + length


def _reason(exc: BaseException) -> str:
    """FFmpeg's reason for a failure, without the errno and the function name."""
    text = getattr(exc, "strerror", None)
    return str(text) if text else type(exc).__name__


def _truncated(info: VideoInfo, k: int, failure: str, why: str = "") -> TruncatedVideo:
    """The error of a stream that ends at frame ``k`` (``failure``: a decoding error there)."""
    declared = info.declared_frames
    said = f"; the container declares {info.declaration()}" if (declared or info.duration) else ""
    head = f"{failure}: the video stream ends there" if failure else (
        f"the video stream ends at frame {k}" + (f": {why}" if why else ""))  # fmt: skip
    remedy = f"--allow-truncated measures the {k} frames there are" if k else "no frame decodes"
    return TruncatedVideo(
        f"{show_path(info.path)}: {head} ({k} frames decoded){said}: the file is truncated or "
        f"damaged; {remedy}",
        frames_read=k,
        frames_declared=declared,
    )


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


_HMS = re.compile(r"(\d+):(\d+):(\d+(?:\.\d*)?)")


def _duration(container: Any, stream: Any) -> tuple[float | None, float]:
    """The stream's declared duration and start, s (module docstring: where they come from)."""
    tb = stream.time_base
    start = float(stream.start_time * tb) if stream.start_time is not None and tb else 0.0
    if stream.duration and tb:
        return float(stream.duration * tb), start
    tag = _HMS.fullmatch(str(stream.metadata.get("DURATION", "")).strip())
    if tag:
        h, m, sec = tag.groups()
        return int(h) * 3600 + int(m) * 60 + float(sec), start
    if container.duration and len(container.streams) == 1:
        begin = container.start_time or 0
        return container.duration / av.time_base, begin / av.time_base
    return None, start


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
            duration, start = _duration(container, stream)
            info = VideoInfo(
                path=source,
                codec=ctx.name,
                width=int(ctx.width),
                height=int(ctx.height),
                fps=float(rate) if rate else None,
                frames=int(stream.frames) if stream.frames else None,
                pix_fmt=pix_fmt,
                transfer=_transfer_name(ctx.color_trc),
                duration=duration,
                start=start,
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
