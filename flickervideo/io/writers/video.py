"""The two videos of a render: H.264 MP4 (display) and FFV1 MKV (lossless 16-bit)."""

from __future__ import annotations

from typing import Any, ClassVar

from ..video_writer import VideoWriter
from .base import FramePlanes, WritePlan, Writer, register

__all__ = ["MkvWriter", "Mp4Writer"]


class _VideoFileWriter(Writer):
    """A video file written frame by frame (:class:`~flickervideo.io.VideoWriter`)."""

    codec: ClassVar[str]
    pix_fmt: ClassVar[str]
    plane: ClassVar[str]  # the FramePlanes field the video shows
    _video: VideoWriter | None = None

    def open(self, plan: WritePlan) -> None:
        options: dict[str, Any] = {}
        if self.codec == "h264":
            options = {"crf": plan.crf, "preset": plan.preset, "transfer": plan.transfer}
        self._video = VideoWriter(
            plan.folder / self.output,
            fps=plan.fps,
            width=plan.width,
            height=plan.height,
            codec=self.codec,
            **options,
        )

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
        return {"codec": cls.codec, "pix_fmt": cls.pix_fmt, **plan.contents.get(cls.record_key, {})}


@register
class Mp4Writer(_VideoFileWriter):
    """``video.mp4``: the display frames, H.264 yuv420p, browser-playable."""

    format = "mp4"
    output = "video.mp4"
    record_key = "video.mp4"
    codec, pix_fmt, plane = "h264", "yuv420p", "display"


@register
class MkvWriter(_VideoFileWriter):
    """``video_lossless.mkv``: the 16-bit frames, FFV1, lossless."""

    format = "mkv"
    output = "video_lossless.mkv"
    record_key = "video_lossless.mkv"
    codec, pix_fmt, plane = "ffv1", "gray16le", "lossless"
