"""The two videos of a render: H.264 MP4 (display) and FFV1 MKV (lossless 16-bit).

Exports :class:`Mp4Writer`, :class:`MkvWriter` and :data:`MAX_VIDEO_SIDE`. PyAV is imported
when a video is opened (:class:`~flickervideo.io.VideoWriter`), not when the classes are read.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar

from ...errors import ParameterError
from ..formats import X264_PRESETS
from .base import FramePlanes, Option, Options, WritePlan, Writer, register

if TYPE_CHECKING:
    from ..video_writer import VideoWriter

__all__ = ["MAX_VIDEO_SIDE", "MkvWriter", "Mp4Writer"]

#: libx264's largest frame side, pixels.
MAX_VIDEO_SIDE = 16384


class _VideoFileWriter(Writer):
    """A video file written frame by frame (:class:`~flickervideo.io.VideoWriter`)."""

    codec: ClassVar[str]
    pix_fmt: ClassVar[str]
    plane: ClassVar[str]  # the frame product (and FramePlanes field) the video shows
    _video: VideoWriter | None = None

    def open(self, plan: WritePlan) -> None:
        from ..video_writer import VideoWriter

        self._video = VideoWriter(
            plan.folder / self.output,
            fps=plan.fps,
            width=plan.width,
            height=plan.height,
            codec=self.codec,
            **self.encoder_options(plan),
        )

    @classmethod
    def encoder_options(cls, plan: WritePlan) -> dict[str, Any]:
        """The encoder's settings beside the codec (none by default)."""
        return {}

    def write(self, k: int, planes: FramePlanes) -> None:
        assert self._video is not None
        self._video.write(getattr(planes, self.plane))

    def close(self) -> None:
        if self._video is not None:
            self._video.close()

    def abort(self) -> None:
        if self._video is not None:
            self._video.abort()

    @classmethod
    def describe(cls, plan: WritePlan) -> Any:
        return {"codec": cls.codec, "pix_fmt": cls.pix_fmt, **plan.contents.get(cls.plane, {})}


@register
class Mp4Writer(_VideoFileWriter):
    """``video.mp4``: the display frames, H.264 yuv420p, browser-playable.

    It owns ``output.video`` (crf, preset) and tags the stream with the display mapping's
    transfer curve; libx264 encodes frames of at most :data:`MAX_VIDEO_SIDE` pixels a side.
    """

    format = "mp4"
    output = "video.mp4"
    record_key = "video.mp4"
    codec, pix_fmt, plane = "h264", "yuv420p", "display"
    needs = frozenset({"display"})
    summary = "display video"
    default = True
    options: ClassVar[Mapping[str, Option | Options]] = {
        "video": Options(
            "H.264 encoder settings",
            {
                "crf": Option(
                    "H.264 constant rate factor (0 = lossless luma, 18 visually lossless)",
                    18,
                    int,
                    {"ge": 0, "le": 51},
                ),
                "preset": Option("libx264 preset", "medium", X264_PRESETS),
            },
        )
    }
    bytes_per_pixel = 0.5  # H.264 at its usual rates

    @classmethod
    def encoder_options(cls, plan: WritePlan) -> dict[str, Any]:  # noqa: D102
        return {
            "crf": cls.setting(plan, "video.crf"),
            "preset": cls.setting(plan, "video.preset"),
            "transfer": plan.transfer,
        }

    @classmethod
    def check(cls, *, camera: Any, sensor: Any | None) -> None:
        """Refuse a frame larger than libx264 encodes."""
        width, height = camera.width, camera.height
        if max(width, height) > MAX_VIDEO_SIDE:
            raise ParameterError(
                f"a {width}x{height} frame is too large for H.264 (mp4): libx264 encodes at most "
                f"{MAX_VIDEO_SIDE} pixels on either side; write exr or mkv only"
            )


@register
class MkvWriter(_VideoFileWriter):
    """``video_lossless.mkv``: the 16-bit frames, FFV1, lossless.

    A physical render's lossless frame is ``raw.e0``'s codes, so an ADC of more than 16 bits
    is refused.
    """

    format = "mkv"
    output = "video_lossless.mkv"
    record_key = "video_lossless.mkv"
    codec, pix_fmt, plane = "ffv1", "gray16le", "lossless"
    needs = frozenset({"lossless"})
    summary = "lossless 16-bit video"
    bytes_per_pixel = 4.0  # FFV1 of 16-bit codes at its usual rates

    @classmethod
    def check(cls, *, camera: Any, sensor: Any | None) -> None:
        """Refuse raw codes wider than 16 bits."""
        bits = None if sensor is None else sensor.pixels[0].adc.bits
        if bits is not None and bits > 16:
            raise ParameterError(
                f"format 'mkv' stores raw.e0 as 16-bit codes; the ADC has {bits} bits: use exr"
            )
