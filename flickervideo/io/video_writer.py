"""Video files written frame by frame: the H.264 display video and the FFV1 lossless video.

Exports :class:`VideoWriter` and :func:`frame_rate` (the names of the codecs and presets are in
:mod:`~flickervideo.io.formats`). PyAV (FFmpeg's libavformat and libavcodec) encodes one frame
at a time, so memory does not grow with the length of a video.

The two kinds of file the writer makes:

- ``codec="h264"``: libx264 in an MP4 container, pixel format yuv420p (4:2:0, 8 bits, limited
  "TV" range), the moov atom at the front of the file (``movflags=+faststart``) so that browsers
  start playing before the whole file is loaded. Frames are uint8 code values (see
  :mod:`flickervideo.display`), grey (R, C) or RGB (R, C, 3); they are converted to Y'CbCr with
  the BT.709 matrix, and the stream is tagged with BT.709 primaries and matrix, limited range and
  the transfer curve the codes were made with (``transfer=``; sRGB by default, as
  :func:`~flickervideo.display.to_display`). 4:2:0 needs an even width and height: a frame of odd
  size is padded by repeating its last row and/or column, so the file is up to one row and one
  column larger than the frames (the frames sit at its top-left corner, where ROI coordinates
  stay valid).
- ``codec="ffv1"``: FFV1 (version 3, with slice CRCs, every frame a key frame) in a Matroska
  (.mkv) container, lossless, 16-bit grey (gray16le, full range); frames are uint16 (R, C) and
  read back bit for bit.

A file appears whole or not at all: the writer works on a hidden temporary file beside the
target (``.<name>.partial-XXXXXXXX.<ext>``, the extension kept so the muxer is the right one) and
moves it into place on a successful :meth:`VideoWriter.close`; an exception inside the ``with``
block, or :meth:`VideoWriter.abort`, removes it.

References
----------
ITU-R BT.709-6 (Y'CbCr matrix, primaries, transfer); ISO/IEC 14496-12 (MP4, the ``moov`` box);
IETF RFC 9043 (FFV1 version 3); PyAV: https://pyav.basswood-io.com/docs/stable/.
"""

from __future__ import annotations

import contextlib
import math
import os
from fractions import Fraction
from pathlib import Path
from types import TracebackType
from typing import Any, cast

import av
import av.error
import numpy as np
import numpy.typing as npt
from av.container import OutputContainer
from av.video.reformatter import ColorPrimaries, ColorRange, Colorspace, ColorTrc, Interpolation
from av.video.stream import VideoStream

from .._checks import check_interval, one_of, show, validate_choice
from ..errors import InputError, ParameterError
from ..isp.display import TRANSFERS
from .atomic import temporary_name
from .formats import VIDEO_CODECS, X264_PRESETS

__all__ = ["VideoWriter", "frame_rate"]

# codec -> (FFmpeg encoder, container format, file extension, pixel format)
_CODECS = {
    "h264": ("libx264", "mp4", ".mp4", "yuv420p"),
    "ffv1": ("ffv1", "matroska", ".mkv", "gray16le"),
}
# Transfer curve name (flickervideo.display) -> H.264 VUI transfer_characteristics.
_TRC = {"srgb": ColorTrc.IEC61966_2_1, "bt709": ColorTrc.BT709, "linear": ColorTrc.LINEAR}
_GAMMA_TRC = {2.2: ColorTrc.GAMMA22, 2.8: ColorTrc.GAMMA28}
# RGB -> Y'CbCr with accurate rounding: a grey code g becomes Y' = round(16 + 219 g / 255).
_ENCODE_INTERPOLATION = Interpolation.BILINEAR | Interpolation.ACCURATE_RND

PathLike = str | os.PathLike[str]


def frame_rate(fps: float | Fraction) -> Fraction:
    """Return a frame rate as the exact rational a container stores.

    A :class:`~fractions.Fraction` (or an int) is kept as it is. A float within 1e-5 (relative) of
    an NTSC rate N * 1000 / 1001 becomes that rate, so 29.97 gives 30000/1001 and 23.976 gives
    24000/1001 (the labels are those rates rounded); any other float becomes the nearest
    fraction with a denominator up to 1001000 (25.0 gives 25, 12.5 gives 25/2).

    Parameters
    ----------
    fps : float or Fraction
        Frames per second, > 0 and finite.

    Raises
    ------
    ParameterError
        For a rate that is not a finite number > 0.

    Examples
    --------
    >>> frame_rate(29.97)
    Fraction(30000, 1001)
    """
    if isinstance(fps, str):
        raise ParameterError(f"fps must be a number, got {show(fps)}")
    if isinstance(fps, Fraction) or (
        isinstance(fps, (int, np.integer)) and not isinstance(fps, (bool, np.bool_))
    ):
        rate = Fraction(fps)
        if rate <= 0:
            raise ParameterError(f"fps must be > 0, got {show(fps)}")
        return rate
    x = check_interval("fps", fps, 0.0, math.inf)
    ntsc = round(x * 1.001)
    if ntsc > 0 and abs(x * 1001 / (ntsc * 1000) - 1) < 1e-5:
        return Fraction(ntsc * 1000, 1001)
    rate = Fraction(x).limit_denominator(1001000)
    if rate <= 0:
        raise ParameterError(f"fps must be at least 1/1001000, got {show(fps)}")
    return rate


def _check_size(name: str, value: Any) -> int:
    if (
        isinstance(value, (bool, np.bool_))
        or not isinstance(value, (int, np.integer))
        or not value > 0
    ):
        raise ParameterError(f"{name} must be a positive integer, got {show(value)}")
    return int(value)


def _trc(transfer: Any) -> ColorTrc:
    if isinstance(transfer, str):
        return _TRC[validate_choice("transfer", transfer, TRANSFERS)]
    if isinstance(transfer, (int, float, np.integer, np.floating)) and not isinstance(
        transfer, (bool, np.bool_)
    ):
        gamma = check_interval("transfer gamma", transfer, 0.0, math.inf)
        return _GAMMA_TRC.get(gamma, ColorTrc.UNSPECIFIED)
    raise one_of("transfer", transfer, TRANSFERS, more="or a gamma > 0")


class VideoWriter:
    """Write a video frame by frame; the file appears when the writer is closed.

    Use it as a context manager (``with VideoWriter(...) as w: w.write(frame)``), or call
    :meth:`close` (keep the file) or :meth:`abort` (discard it) yourself.

    Parameters
    ----------
    path : path-like
        The video file to write: ``.mp4`` for ``codec="h264"``, ``.mkv`` for ``codec="ffv1"``.
        Its folder must exist; an earlier file of that name is replaced on :meth:`close`.
    fps : float or Fraction
        Frame rate in frames per second, > 0; stored as the exact rational :func:`frame_rate`
        gives (29.97 -> 30000/1001). Frame k has the time stamp k / fps.
    width, height : int
        Frame size in pixels (columns, rows), > 0.
    codec : {"h264", "ffv1"}
        The display video (8-bit, lossy) or the lossless 16-bit grey video.
    crf : float
        libx264 constant rate factor in [0, 51]: 0 is lossless (but not browser-playable), 18
        visually lossless, +6 halves the bit rate. H.264 only.
    preset : str
        libx264 preset (:data:`X264_PRESETS`), trading encoding time for file size. H.264 only.
    transfer : {"srgb", "bt709", "linear"} or float
        The transfer curve the code values were made with, written as the stream's transfer tag
        (a gamma of 2.2 or 2.8 has a tag of its own, other gammas are left unspecified). H.264
        only: the FFV1 file carries no transfer tag.

    Attributes
    ----------
    path : Path
        The final file.
    fps : Fraction
        The exact frame rate.
    frames : int
        Frames written so far.

    Raises
    ------
    ParameterError
        For a bad argument, including a file extension that does not fit the codec.
    InputError
        When the temporary file cannot be created or written.
    """

    def __init__(
        self,
        path: PathLike,
        *,
        fps: float | Fraction,
        width: int,
        height: int,
        codec: str = "h264",
        crf: float = 18,
        preset: str = "medium",
        transfer: str | float = "srgb",
    ) -> None:
        self.codec = validate_choice("codec", codec, VIDEO_CODECS)
        encoder, container_format, ext, pix_fmt = _CODECS[self.codec]
        self.path = Path(path)
        if self.path.suffix.lower() != ext:
            raise ParameterError(
                f"{self.path}: a {self.codec} video must be written to a {ext} file, "
                f"got the extension {self.path.suffix!r}"
            )
        self.fps = frame_rate(fps)
        self.width = _check_size("width", width)
        self.height = _check_size("height", height)
        crf_value = check_interval("crf", crf, 0.0, 51.0, closed_low=True, closed_high=True)
        validate_choice("preset", preset, X264_PRESETS)
        trc = _trc(transfer)
        self.frames = 0
        if self.codec == "h264":
            # 4:2:0 chroma needs even sizes; odd frames are padded (see the module docstring).
            self._coded = (self.height + self.height % 2, self.width + self.width % 2)
        else:
            self._coded = (self.height, self.width)
        self._tmp = temporary_name(self.path)
        self._time_base = 1 / self.fps
        self._done = False
        try:
            # Claim the temporary name now: an unwritable folder fails here, not at the first
            # packet (the muxer opens its file only when it writes the header).
            self._tmp.touch(exist_ok=False)
        except OSError as exc:
            raise InputError(f"{self.path}: cannot create the video file: {exc}") from exc
        try:
            options = {"movflags": "+faststart"} if self.codec == "h264" else {}
            self._container: OutputContainer = av.open(
                str(self._tmp), mode="w", format=container_format, container_options=options
            )
            stream = cast(VideoStream, self._container.add_stream(encoder, rate=self.fps))
            stream.height, stream.width = self._coded
            stream.pix_fmt = pix_fmt
            ctx = stream.codec_context
            ctx.time_base = self._time_base
            if self.codec == "h264":
                stream.options = {"crf": f"{crf_value:g}", "preset": preset}
                ctx.color_primaries = ColorPrimaries.BT709
                ctx.colorspace = Colorspace.ITU709
                ctx.color_trc = trc
                ctx.color_range = ColorRange.MPEG
            else:
                stream.options = {"level": "3", "slicecrc": "1"}
                ctx.gop_size = 1  # every frame intra: independent frames, as archives want
                ctx.color_range = ColorRange.JPEG
            self._stream = stream
        except BaseException as exc:
            self._discard()
            if isinstance(exc, (av.error.FFmpegError, OSError, ValueError)):  # e.g. no encoder
                raise InputError(f"{self.path}: cannot create the video file: {exc}") from exc
            raise

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def write(self, frame: npt.ArrayLike) -> None:
        """Encode one frame.

        Parameters
        ----------
        frame : ndarray
            ``codec="h264"``: uint8 code values, (height, width) grey or (height, width, 3) RGB.
            ``codec="ffv1"``: uint16 code values, (height, width).

        Raises
        ------
        ParameterError
            For a frame of another shape or dtype (the message says what is expected), or a
            writer that is already closed.
        InputError
            When encoding or writing fails.
        """
        if self._done:
            raise ParameterError(f"{self.path}: the video writer is closed")
        a = np.asarray(frame)
        if self.codec == "h264":
            shapes = f"({self.height}, {self.width}) or ({self.height}, {self.width}, 3)"
            ok_shape = a.shape in ((self.height, self.width), (self.height, self.width, 3))
            dtype: type[np.unsignedinteger[Any]] = np.uint8
        else:
            shapes = f"({self.height}, {self.width})"
            ok_shape = a.shape == (self.height, self.width)
            dtype = np.uint16
        if a.dtype != dtype or not ok_shape:
            raise ParameterError(
                f"frame {self.frames} must be a {np.dtype(dtype).name} array of shape {shapes} "
                f"for a {self.codec} video, got {a.dtype.name} of shape {a.shape}"
            )
        try:
            vf = self._to_video_frame(a)
            vf.pts = self.frames
            vf.time_base = self._time_base
            for packet in self._stream.encode(vf):
                self._container.mux(packet)
        except (av.error.FFmpegError, OSError) as exc:
            raise InputError(f"{self.path}: cannot write frame {self.frames}: {exc}") from exc
        self.frames += 1

    def _to_video_frame(self, a: npt.NDArray[Any]) -> av.VideoFrame:
        if self.codec == "ffv1":
            return av.VideoFrame.from_ndarray(np.ascontiguousarray(a), format="gray16le")
        pad_rows, pad_cols = self._coded[0] - self.height, self._coded[1] - self.width
        if pad_rows or pad_cols:
            widths = ((0, pad_rows), (0, pad_cols)) + (((0, 0),) if a.ndim == 3 else ())
            a = np.pad(a, widths, mode="edge")
        vf = av.VideoFrame.from_ndarray(
            np.ascontiguousarray(a), format="gray" if a.ndim == 2 else "rgb24"
        )
        return vf.reformat(
            format="yuv420p",
            dst_colorspace=Colorspace.ITU709,
            dst_color_range=ColorRange.MPEG,
            interpolation=_ENCODE_INTERPOLATION,
        )

    def close(self) -> None:
        """Flush the encoder, finish the file and move it into place. Closing twice is harmless.

        Raises
        ------
        InputError
            When the file cannot be finished or moved; the temporary file is removed.
        """
        if self._done:
            return
        try:
            for packet in self._stream.encode(None):
                self._container.mux(packet)
            self._container.close()
            os.replace(self._tmp, self.path)
        except (av.error.FFmpegError, OSError) as exc:
            self._discard()
            raise InputError(f"{self.path}: cannot finish the video file: {exc}") from exc
        except BaseException:
            self._discard()
            raise
        self._done = True

    def abort(self) -> None:
        """Stop writing and remove the temporary file; the target is left as it was."""
        self._discard()

    def _discard(self) -> None:
        self._done = True
        container = getattr(self, "_container", None)
        if container is not None:
            with contextlib.suppress(Exception):
                container.close()
        with contextlib.suppress(OSError):
            self._tmp.unlink(missing_ok=True)
