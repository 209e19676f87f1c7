"""EXR frames: ``frames/NNNNNN.exr``, float32 channels with the render's header attributes."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from ..formats import EXR_COMPRESSIONS
from .base import FramePlanes, Option, Options, WritePlan, Writer, register

__all__ = ["ExrWriter"]


@register
class ExrWriter(Writer):
    """One EXR file a frame (:func:`~flickervideo.io.write_exr`), in a ``frames`` folder.

    Frames may come in any order and from several threads at once: each is its own file. It
    owns ``output.compression`` (lossless OpenEXR compressions only), recorded in ``run.json``
    as ``exr_compression``.
    """

    format = "exr"
    output = "frames/"
    folder_files = r"\d{6,}\.exr"
    record_key = "frames"
    ordered = False
    needs = frozenset({"planes"})
    summary = "frames"
    default = True
    options: ClassVar[Mapping[str, Option | Options]] = {
        "compression": Option("EXR compression (lossless)", "zip", EXR_COMPRESSIONS)
    }
    # float32 RGB (with raw layers in physical mode), zip-compressed: rarely more
    bytes_per_pixel = 24.0

    def open(self, plan: WritePlan) -> None:  # noqa: D102
        self._plan = plan
        self._compression = self.setting(plan, "compression")
        self._folder = plan.folder / "frames"
        self._folder.mkdir()

    def write(self, k: int, planes: FramePlanes) -> None:  # noqa: D102
        from ..exr import write_exr  # OpenEXR: imported when a render writes, not to validate

        write_exr(
            self._folder / f"{k:06d}.exr",
            planes.channels,
            attributes=self._plan.attributes(k),
            compression=self._compression,
        )

    def close(self) -> None:
        """Nothing to finish: each frame's file appeared whole when written."""

    def abort(self) -> None:
        """Nothing to undo here: the render's output folder is removed as a whole."""

    @classmethod
    def describe(cls, plan: WritePlan) -> Any:  # noqa: D102
        return f"frames/NNNNNN.exr: {plan.contents.get('planes')}"

    @classmethod
    def record_entries(cls, plan: WritePlan, *, written: bool) -> dict[str, Any]:
        """The compression (recorded whether or not EXR frames are written), and the frames."""
        return {
            "exr_compression": cls.setting(plan, "compression"),
            **super().record_entries(plan, written=written),
        }
