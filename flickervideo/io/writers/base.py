"""The writer protocol of a render: one small interface, one class per output format.

Exports :class:`FramePlanes`, :class:`WritePlan`, :class:`Writer` and :func:`register`, and the
registry :data:`WRITERS` (format name -> writer class). A writer is opened on a plan (the
folder and the video's geometry and settings), is handed every frame in order, and is closed
(its output appears) or aborted (its output is removed). A new format is one module with one
class and one :func:`register` line.
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import numpy as np
import numpy.typing as npt

__all__ = ["WRITERS", "FramePlanes", "WritePlan", "Writer", "register"]


@dataclass(frozen=True)
class FramePlanes:
    """One frame, as the writers receive it.

    ``channels`` are the linear planes (name -> (R, C) float32; EXR channels); ``display`` the
    8-bit display frame ((R, C) or (R, C, 3)), ``lossless`` the 16-bit frame of the lossless
    video, when made; ``truth`` the exact means of the ROIs, (n_roi, E); ``row_integrals``
    what the frame was composed from (for checks).
    """

    k: int
    channels: Mapping[str, npt.NDArray[np.float32]]
    display: npt.NDArray[Any] | None = None
    lossless: npt.NDArray[np.uint16] | None = None
    truth: npt.NDArray[np.float64] | None = None
    row_integrals: tuple[npt.NDArray[np.float64], ...] = field(default=(), repr=False)


@dataclass(frozen=True, kw_only=True)
class WritePlan:
    """Where and how a render's writers write.

    ``folder`` is the (temporary) output folder; ``attributes(k)`` the EXR header attributes
    of frame k; ``contents`` what each output holds (by output name: ``frames``,
    ``video.mp4``, ...), recorded in ``run.json``.
    """

    folder: Path
    width: int
    height: int
    fps: float
    frames: int
    compression: str = "zip"
    crf: int = 18
    preset: str = "medium"
    transfer: str | float = "srgb"
    attributes: Callable[[int], dict[str, Any]] = field(default=lambda k: {}, repr=False)
    contents: Mapping[str, Any] = field(default_factory=dict)


class Writer(abc.ABC):
    """A writer of one output format.

    ``format`` is its name (``"exr"``), ``output`` the file or folder it makes
    (``"frames/"``, ``"video.mp4"``) and ``record_key`` its entry in ``run.json``'s outputs.
    ``ordered``: whether it needs the frames in order, from one thread (a video); a writer
    that writes each frame on its own (EXR files) says False and is handed frames from several
    threads at once.
    """

    format: ClassVar[str]
    output: ClassVar[str]
    record_key: ClassVar[str]
    ordered: ClassVar[bool] = True

    @abc.abstractmethod
    def open(self, plan: WritePlan) -> None:
        """Start writing into ``plan.folder``."""

    @abc.abstractmethod
    def write(self, k: int, planes: FramePlanes) -> None:
        """Write frame ``k`` (in order, unless the class says ``ordered = False``)."""

    @abc.abstractmethod
    def close(self) -> None:
        """Finish: the output appears whole."""

    @abc.abstractmethod
    def abort(self) -> None:
        """Stop and remove what was written."""

    @classmethod
    def describe(cls, plan: WritePlan) -> Any:
        """What the output holds, for ``run.json`` (the plan's content of this output)."""
        return plan.contents.get(cls.record_key)


#: Writer classes by format name.
WRITERS: dict[str, type[Writer]] = {}

_W = TypeVar("_W", bound=type[Writer])


def register(cls: _W) -> _W:
    """Add a writer class to :data:`WRITERS` under its ``format``."""
    WRITERS[cls.format] = cls
    return cls
