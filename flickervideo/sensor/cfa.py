"""Colour filter arrays: geometry, per-position planes and the mosaic.

Exports :data:`CFA_PATTERNS`, :data:`CHANNEL_KINDS`, :class:`CFA`, :class:`Plane` and
:func:`mosaic` (interpolating the mosaic back is the ISP's :func:`~flickervideo.isp.demosaic`).

A CFA is a square tile of channel kinds repeated over the sensor, written as a string read row
by row: ``"RGGB"`` is the 2x2 tile R G / G B whose top-left pixel, row 0 col 0, is red. The
kinds are single letters (:data:`CHANNEL_KINDS`): R, G, B, C (clear, no filter), Y (yellow),
M (magenta), T (cyan) and I (near-infrared). The named patterns are the four Bayer phases, the
automotive clear-pixel patterns RCCC, RCCB and RCCG, the RGBW-type RGBC (R G / B C) and
``"mono"`` (a 1x1 tile ``"C"``: no colour filter); any other 2x2 or 4x4 tile can be given as a
custom string of 4 or 16 letters.

Each tile position is a *plane* (every h-th row and w-th column), the unit EMVA 1288 measures
for a colour sensor; :attr:`CFA.planes` names them (Gr and Gb for Bayer's greens, Cr and Cb for
RCCB's clears, numbers where no neighbour tells them apart; the rule is in ``docs/models.md``).

References
----------
EMVA Standard 1288, Release 4.0 Linear (2021): colour and multi-channel sensors are
characterised per channel.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from .._checks import show, validate_choice
from ..errors import ParameterError
from ..spectral.filters import CHANNEL_KINDS as _KIND_NAMES

__all__ = ["CFA", "CFA_PATTERNS", "CHANNEL_KINDS", "Plane", "mosaic"]

#: Channel kinds, one letter each: red, green, blue, clear, yellow, magenta, cyan (T), near-IR
#: (the filter curves of :data:`flickervideo.spectral.CHANNEL_KINDS`, in their order).
CHANNEL_KINDS = tuple(_KIND_NAMES)

#: Named CFA patterns: the tile's letters read row by row over the square repeating tile.
CFA_PATTERNS: Mapping[str, str] = MappingProxyType(
    {
        "RGGB": "RGGB",
        "GRBG": "GRBG",
        "GBRG": "GBRG",
        "BGGR": "BGGR",
        "RCCC": "RCCC",
        "RCCB": "RCCB",
        "RCCG": "RCCG",
        "RGBC": "RGBC",
        "mono": "C",
    }
)

_CUSTOM_SIZES = {4: 2, 16: 4}  # letters -> tile side


class Plane(NamedTuple):
    """One tile position of a CFA: its name and its place (row, col) in the tile."""

    name: str
    row: int
    col: int


def _resolve(pattern: object) -> tuple[str, str]:
    """Return (letters, name) of a pattern name or custom string; raise ParameterError."""
    if not isinstance(pattern, str):
        raise ParameterError(f"cfa pattern must be a string, got {show(pattern)}")
    if pattern in CFA_PATTERNS:
        return CFA_PATTERNS[pattern], pattern
    kinds = ", ".join(CHANNEL_KINDS)
    if len(pattern) in _CUSTOM_SIZES:
        for i, letter in enumerate(pattern):
            if letter not in CHANNEL_KINDS:
                names = ", ".join(repr(n) for n in CFA_PATTERNS)
                raise ParameterError(
                    f"cfa pattern {pattern!r}: letter {letter!r} at position {i} is not a "
                    f"channel kind, it must be one of {kinds} (or use a named pattern: {names})"
                )
        return pattern, pattern
    if pattern and all(letter in CHANNEL_KINDS for letter in pattern):
        raise ParameterError(
            f"cfa pattern {pattern!r} has {len(pattern)} letters, a custom pattern must have "
            "4 (2x2 tile) or 16 (4x4 tile)"
        )
    try:
        validate_choice("cfa pattern", pattern, CFA_PATTERNS)
    except ParameterError as err:
        raise ParameterError(
            f"{err}, or a custom string of 4 (2x2) or 16 (4x4) letters from {kinds}"
        ) from None
    raise AssertionError(pattern)  # pragma: no cover


def _plane_names(tile: npt.NDArray[np.str_]) -> list[str]:
    """Names of the tile positions in reading order (the rule of the module docstring)."""
    w = tile.shape[1]
    letters: list[str] = tile.ravel().tolist()
    names = [""] * len(letters)
    for kind in dict.fromkeys(letters):
        where = [i for i, letter in enumerate(letters) if letter == kind]
        if len(where) == 1:
            names[where[0]] = kind
            continue
        suffixes: list[str | None] = []
        for i in where:
            others = set(tile[i // w].tolist()) - {kind}
            suffixes.append(others.pop().lower() if len(others) == 1 else None)
        if None not in suffixes and len(set(suffixes)) == len(suffixes):
            for i, s in zip(where, suffixes, strict=True):
                names[i] = f"{kind}{s}"
        else:
            for n, i in enumerate(where, start=1):
                names[i] = f"{kind}{n}"
    return names


def _check_size(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ParameterError(f"{name} must be an integer >= 1, got {show(value)}")
    return int(value)


@dataclass(frozen=True, repr=False)
class CFA:
    """A colour filter array: a square tile of channel kinds repeated over the sensor.

    Parameters
    ----------
    pattern : str
        A name from :data:`CFA_PATTERNS` or a custom tile of 4 (2x2) or 16 (4x4) letters from
        :data:`CHANNEL_KINDS`, read row by row. After construction ``pattern`` holds the letters
        (``CFA("mono").pattern == "C"``) and ``name`` the name given.

    Examples
    --------
    >>> cfa = CFA("RCCB")
    >>> cfa.kinds
    ('R', 'C', 'B')
    >>> [p.name for p in cfa.planes]
    ['R', 'Cr', 'Cb', 'B']
    """

    pattern: str
    name: str = field(init=False, compare=False)

    def __post_init__(self) -> None:
        letters, name = _resolve(self.pattern)
        object.__setattr__(self, "pattern", letters)
        object.__setattr__(self, "name", name)

    def __repr__(self) -> str:
        return f"CFA({self.name!r})"

    @property
    def size(self) -> int:
        """Side of the square tile, pixels (1, 2 or 4)."""
        return _CUSTOM_SIZES.get(len(self.pattern), 1)

    @property
    def tile(self) -> npt.NDArray[np.str_]:
        """(h, w) array of the tile's letters (a new array on each call)."""
        n = self.size
        return np.array(list(self.pattern)).reshape(n, n)

    @property
    def kinds(self) -> tuple[str, ...]:
        """The kinds of the tile, each once, in order of first appearance (reading order)."""
        return tuple(dict.fromkeys(self.pattern))

    @property
    def planes(self) -> list[Plane]:
        """Every tile position in reading order, named by the rule of the module docstring."""
        n = self.size
        names = _plane_names(self.tile)
        return [Plane(name, i // n, i % n) for i, name in enumerate(names)]

    def index_map(self, height: int, width: int) -> npt.NDArray[np.intp]:
        """Index into :attr:`kinds` of every pixel.

        Parameters
        ----------
        height, width : int
            Image size in rows and columns, >= 1 (need not be multiples of the tile).

        Returns
        -------
        (height, width) ndarray of int
        """
        h = _check_size("height", height)
        w = _check_size("width", width)
        n = self.size
        lookup = {k: i for i, k in enumerate(self.kinds)}
        tile = np.array([lookup[c] for c in self.pattern], dtype=np.intp).reshape(n, n)
        reps = (-(-h // n), -(-w // n))
        return np.ascontiguousarray(np.tile(tile, reps)[:h, :w])

    def kind_map(self, height: int, width: int) -> npt.NDArray[np.str_]:
        """The kind letter of every pixel, a (height, width) array of one-letter strings."""
        return np.array(self.kinds)[self.index_map(height, width)]

    def plane(self, frame: npt.ArrayLike, name: str) -> npt.NDArray[Any]:
        """The sub-image of one tile position: ``frame[..., row::h, col::w]``.

        Parameters
        ----------
        frame : (..., H, W) array_like
            A raw (mosaicked) frame; leading axes are kept.
        name : str
            A plane name from :attr:`planes`.

        Returns
        -------
        (..., ceil((H - row) / h), ceil((W - col) / w)) ndarray
            A view of ``frame`` when it is an ndarray; (..., H / h, W / w) when the tile divides
            the frame.
        """
        planes = {p.name: p for p in self.planes}
        validate_choice("plane", name, planes)
        p = planes[name]
        arr = np.asarray(frame)
        if arr.ndim < 2:
            raise ParameterError(f"frame must have at least 2 axes (row, col), got {arr.ndim}")
        n = self.size
        return arr[..., p.row :: n, p.col :: n]


def mosaic(planes: Mapping[str, npt.ArrayLike], cfa: CFA) -> npt.NDArray[Any]:
    """Sample full-resolution channel images through the CFA: each pixel from its kind's image.

    Parameters
    ----------
    planes : mapping of kind -> (..., H, W) array_like
        An image per kind of ``cfa`` (extra kinds are ignored); the images broadcast together.
    cfa : CFA

    Returns
    -------
    (..., H, W) ndarray
        In the images' common dtype.
    """
    missing = [k for k in cfa.kinds if k not in planes]
    if missing:
        raise ParameterError(
            f"mosaic needs an image for every kind of {cfa!r}, missing {', '.join(missing)}"
        )
    arrays = [np.asarray(planes[k]) for k in cfa.kinds]
    shape = np.broadcast_shapes(*(a.shape for a in arrays))
    if len(shape) < 2:
        raise ParameterError(f"mosaic images must have at least 2 axes (row, col), got {shape}")
    index = cfa.index_map(shape[-2], shape[-1])
    out = np.empty(shape, dtype=np.result_type(*arrays))
    for i, a in enumerate(arrays):
        sites = index == i
        out[..., sites] = np.broadcast_to(a, shape)[..., sites]
    return out
