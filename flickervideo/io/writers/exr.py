"""EXR frames: ``frames/NNNNNN.exr``, float32 channels with the render's header attributes."""

from __future__ import annotations

from ..exr import write_exr
from .base import FramePlanes, WritePlan, Writer, register

__all__ = ["ExrWriter"]


@register
class ExrWriter(Writer):
    """One EXR file a frame (:func:`~flickervideo.io.write_exr`), in a ``frames`` folder.

    Frames may come in any order and from several threads at once: each is its own file.
    """

    format = "exr"
    output = "frames/"
    record_key = "frames"
    ordered = False

    def open(self, plan: WritePlan) -> None:  # noqa: D102
        self._plan = plan
        self._folder = plan.folder / "frames"
        self._folder.mkdir()

    def write(self, k: int, planes: FramePlanes) -> None:  # noqa: D102
        write_exr(
            self._folder / f"{k:06d}.exr",
            planes.channels,
            attributes=self._plan.attributes(k),
            compression=self._plan.compression,
        )

    def close(self) -> None:
        """Nothing to finish: each frame's file appeared whole when written."""

    def abort(self) -> None:
        """Nothing to undo here: the render's output folder is removed as a whole."""
