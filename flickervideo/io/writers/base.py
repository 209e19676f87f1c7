"""The writer protocol of a render: one small interface, one class per output format.

Exports :class:`FramePlanes`, :class:`WritePlan`, :class:`Writer`, :class:`Option`,
:class:`Options`, :func:`register`, :data:`PRODUCTS` and the registry :data:`WRITERS` (format
name -> writer class), whose keys are the one list of output formats. A writer is opened on a
plan (the folder and the video's geometry and settings), is handed every frame in order, and is
closed (its output appears) or aborted (its output is removed). Its class declares everything
else the package asks of a format, so that a new format is one module with one class and one
:func:`register` line: the frame products it consumes (:attr:`Writer.needs`), the scene keys it
owns (:attr:`Writer.options`, which the scene declaration turns into fields of ``output``), its
refusals (:meth:`Writer.check`), its entries in ``run.json`` (:meth:`Writer.record_entries`)
and its size (:meth:`Writer.estimate_bytes`). Nothing here imports a codec library: the classes are
read when a scene file is validated or ``--help`` printed; a writer imports its codec when it
opens.
"""

from __future__ import annotations

import abc
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar

from ...errors import ParameterError

if TYPE_CHECKING:
    import numpy as np
    import numpy.typing as npt

__all__ = [
    "PRODUCTS",
    "WRITERS",
    "FramePlanes",
    "Option",
    "Options",
    "WritePlan",
    "Writer",
    "register",
]

#: What a frame can be made into, as a writer names it in :attr:`Writer.needs`: the linear
#: planes (:attr:`FramePlanes.channels`, always made), the 8-bit display frame and the 16-bit
#: lossless frame (made only when a writer of the render needs them).
PRODUCTS = ("planes", "display", "lossless")


@dataclass(frozen=True)
class FramePlanes:
    """One frame, as the writers receive it.

    ``channels`` are the linear planes (name -> (R, C) float32; EXR channels); ``display`` the
    8-bit display frame ((R, C) or (R, C, 3)), ``lossless`` the 16-bit frame of the lossless
    video, when a writer needs them; ``truth`` the exact means of the ROIs, (n_roi, E);
    ``row_integrals`` what the frame was composed from (for checks).
    """

    k: int
    channels: Mapping[str, npt.NDArray[np.float32]]
    display: npt.NDArray[Any] | None = None
    lossless: npt.NDArray[np.uint16] | None = None
    truth: npt.NDArray[np.float64] | None = None
    row_integrals: tuple[npt.NDArray[np.float64], ...] = field(default=(), repr=False)


@dataclass(frozen=True)
class Option:
    """A key of a scene's ``output`` section that a writer owns.

    ``doc`` documents it (in the JSON Schema), ``default`` is its value when the scene leaves
    it out, ``kind`` is ``int``, ``float`` or the tuple of names allowed, and ``bounds`` its
    numeric bounds (``gt``, ``ge``, ``lt``, ``le``).
    """

    doc: str
    default: Any
    kind: type | tuple[str, ...]
    bounds: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Options:
    """A section of keys a writer owns (``output.video``): its documentation and keys, in order."""

    doc: str
    keys: Mapping[str, Option]


@dataclass(frozen=True, kw_only=True)
class WritePlan:
    """Where and how a render's writers write.

    ``folder`` is the (temporary) output folder; ``transfer`` the display frames' transfer
    curve (the display mapping's; a display video tags its stream with it); ``options`` the
    scene's ``output`` section as plain data, where each writer reads the keys it owns
    (:meth:`Writer.setting`); ``attributes(k)`` the EXR header attributes of frame k;
    ``contents`` what each frame product holds (by product: ``planes``, ``display``, ...),
    which the writers describe in ``run.json``.
    """

    folder: Path
    width: int
    height: int
    fps: float
    frames: int
    transfer: str | float = "srgb"
    options: Mapping[str, Any] = field(default_factory=dict)
    attributes: Callable[[int], dict[str, Any]] = field(default=lambda k: {}, repr=False)
    contents: Mapping[str, Any] = field(default_factory=dict)


class Writer(abc.ABC):
    """A writer of one output format.

    ``format`` is its name (``"exr"``), ``output`` the file or folder it makes
    (``"frames/"``, ``"video.mp4"``; a folder's files match ``folder_files``) and ``record_key``
    its entry in ``run.json``'s outputs. ``ordered``: whether it needs the frames in order,
    from one thread (a video); a writer that writes each frame on its own (EXR files) says
    False and is handed frames from several threads at once. ``needs``: the frame products it
    consumes (:data:`PRODUCTS`). ``summary`` says what it writes (``"frames"``, in the
    documentation of ``output.formats``), ``default`` whether a scene that names no formats
    writes it, ``options`` the keys of ``output`` it owns (:class:`Option`, :class:`Options`)
    and ``bytes_per_pixel`` an upper estimate of its size per pixel and frame.
    """

    format: ClassVar[str]
    output: ClassVar[str]
    record_key: ClassVar[str]
    ordered: ClassVar[bool] = True
    needs: ClassVar[frozenset[str]] = frozenset()
    summary: ClassVar[str] = ""
    default: ClassVar[bool] = False
    options: ClassVar[Mapping[str, Option | Options]] = {}
    bytes_per_pixel: ClassVar[float] = 0.0
    folder_files: ClassVar[str] = r"[^/]+"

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

    @classmethod  # noqa: B027 - an optional hook: most formats refuse nothing
    def check(cls, *, camera: Any, sensor: Any | None) -> None:
        """Refuse (``ParameterError``) a video this format cannot hold.

        ``camera`` has ``width``, ``height``, ``frames`` and ``exposures_ms``; ``sensor`` is the
        scene's physical sensor (its ``pixels[e].adc.bits``, ...), None in the paper's
        arbitrary unit. Called when a scene naming this format is built and before a render
        in it starts.
        """

    @classmethod
    def estimate_bytes(cls, camera: Any) -> float:
        """An upper estimate of this output's size, bytes: ``bytes_per_pixel`` x pixels x frames."""
        return cls.bytes_per_pixel * camera.width * camera.height * camera.frames

    @classmethod
    def setting(cls, plan: WritePlan, key: str) -> Any:
        """The value of ``output.<key>`` (``"video.crf"``) this writer owns, default if unset."""
        from ...config.keys import parse_key  # the one key-path dialect

        head, *rest = (str(k) for k in parse_key(key))
        tail = rest[0] if rest else ""
        declared = cls.options[head]
        value = plan.options.get(head)
        if isinstance(declared, Options):
            declared = declared.keys[tail]
            value = None if value is None else value.get(tail)
        assert isinstance(declared, Option), key
        return declared.default if value is None else value

    @classmethod
    def describe(cls, plan: WritePlan) -> Any:
        """What the output holds, for ``run.json``: the plan's contents of the products used."""
        return {p: plan.contents.get(p) for p in PRODUCTS if p in cls.needs}

    @classmethod
    def record_entries(cls, plan: WritePlan, *, written: bool) -> dict[str, Any]:
        """The format's entries in ``run.json``'s outputs (its description, null if unwritten)."""
        return {cls.record_key: cls.describe(plan) if written else None}


#: Writer classes by format name: the output formats, in the order they are listed and written.
WRITERS: dict[str, type[Writer]] = {}

_W = TypeVar("_W", bound=type[Writer])


def register(cls: _W) -> _W:
    """Add a writer class to :data:`WRITERS` under its ``format``.

    Raises
    ------
    ParameterError
        For a name already registered, needs outside :data:`PRODUCTS` or none, or a key of
        ``output`` another writer owns.
    """
    name = cls.format
    if name in WRITERS:
        raise ParameterError(f"writer {name!r} is already registered")
    unknown = sorted(set(cls.needs) - set(PRODUCTS))
    if unknown or not cls.needs:
        raise ParameterError(
            f"writer {name!r}: needs must name some of {', '.join(PRODUCTS)}, got "
            f"{sorted(cls.needs)}"
        )
    for other in WRITERS.values():
        shared = sorted(set(cls.options) & set(other.options))
        if shared:
            raise ParameterError(
                f"writer {name!r}: output.{shared[0]} is already owned by writer {other.format!r}"
            )
    WRITERS[name] = cls
    return cls
