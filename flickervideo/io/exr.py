"""OpenEXR frames: float32 channels with header attributes, written whole or not at all.

Exports :func:`write_exr`, :func:`read_exr` and :data:`EXR_COMPRESSIONS`. A frame is a set of
named (R, C) channels of linear values (au, electrons or DN) stored as 32-bit FLOAT pixels, one
scanline part per file, with the lossless compressions of the OpenEXR format only. The thin layer
over the OpenEXR Python bindings (the ``OpenEXR.File`` API of OpenEXR 3.3 and later) adds
validation, atomic writes and plain Python header values.

Attribute types (``attributes=`` of :func:`write_exr`) and how they are stored:

- ``int`` -> ``int`` (32-bit signed);
- ``float`` -> ``double`` (64 bits, so a float reads back unchanged);
- ``str`` -> ``string``;
- :class:`fractions.Fraction` or a ``(numerator, denominator)`` pair of ints -> ``rational``
  (32-bit signed numerator, 32-bit unsigned denominator), read back as a ``Fraction``. The
  standard ``framesPerSecond`` attribute must be a rational (an int is taken as n/1).

References
----------
OpenEXR file layout and standard attributes: https://openexr.com/en/latest/OpenEXRFileLayout.html
and https://openexr.com/en/latest/StandardAttributes.html; the Python module:
https://openexr.com/en/latest/python.html.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections.abc import Mapping
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import OpenEXR

from .._checks import show, validate_choice
from ..errors import InputError, ParameterError
from .atomic import atomic_path
from .formats import EXR_COMPRESSIONS

__all__ = ["EXR_COMPRESSIONS", "read_exr", "write_exr"]

_COMPRESSION_CODES = {
    "none": OpenEXR.NO_COMPRESSION,
    "rle": OpenEXR.RLE_COMPRESSION,
    "zips": OpenEXR.ZIPS_COMPRESSION,
    "zip": OpenEXR.ZIP_COMPRESSION,
    "piz": OpenEXR.PIZ_COMPRESSION,
}
_COMPRESSION_NAMES = {code: name for name, code in _COMPRESSION_CODES.items()}

# Attributes the writer sets itself; a caller may not override them.
_RESERVED = frozenset(
    {
        "channels",
        "chunkCount",
        "compression",
        "dataWindow",
        "displayWindow",
        "lineOrder",
        "name",
        "pixelAspectRatio",
        "screenWindowCenter",
        "screenWindowWidth",
        "tiles",
        "type",
        "version",
    }
)
# Standard attributes with a fixed type (StandardAttributes.html) that this writer supports.
_RATIONAL_ONLY = frozenset({"framesPerSecond"})

_INT32 = (-(2**31), 2**31 - 1)
_UINT32_MAX = 2**32 - 1

PathLike = str | os.PathLike[str]


def write_exr(
    path: PathLike,
    channels: Mapping[str, npt.ArrayLike],
    *,
    attributes: Mapping[str, Any] | None = None,
    compression: str = "zip",
) -> None:
    """Write one single-part scanline EXR file of FLOAT channels.

    The file is written under a hidden temporary name in the same folder
    (``.<name>.partial-XXXXXXXX.exr``) and moved into place with :func:`os.replace`, so it
    appears whole or not at all; an earlier file of the same name is replaced.

    Parameters
    ----------
    path : path-like
        The file to write; its folder must exist.
    channels : mapping of str to (R, C) array_like
        Channel name to pixel values (linear, any unit), written as float32; at least one
        channel, all of the same shape. Names with a dot (``"hdr.Y"``) are layers, as usual in
        EXR.
    attributes : mapping of str to int, float, str, Fraction or (int, int), optional
        Extra header attributes (see the module docstring for the stored types).
    compression : {"none", "rle", "zips", "zip", "piz"}
        A lossless compression.

    Raises
    ------
    ParameterError
        For no channels, a channel that is not 2-D or not numeric, channels of different shapes,
        an attribute of an unsupported type or range (the message names the key), an attribute
        the writer sets itself, or an unknown compression.
    InputError
        When the file cannot be written (the message names the path).
    """
    method = validate_choice("compression", compression, EXR_COMPRESSIONS)
    pixels = _check_channels(channels)
    header: dict[str, Any] = {
        "compression": _COMPRESSION_CODES[method],
        "type": OpenEXR.scanlineimage,
    }
    for key, value in (attributes or {}).items():
        header[key] = _attribute_value(key, value)
    target = Path(path)
    try:
        with atomic_path(target) as tmp, OpenEXR.File(header, pixels) as f:
            if _text(tmp):
                f.write(str(tmp))
            else:  # the bindings take only UTF-8 paths: encode in memory, write from Python
                buffer = io.BytesIO()
                f.write(buffer)
                with open(tmp, "wb") as fh:
                    fh.write(buffer.getbuffer())
    except (OSError, RuntimeError) as exc:
        raise InputError(f"{target}: cannot write the EXR file: {exc}") from exc


def read_exr(path: PathLike) -> tuple[dict[str, npt.NDArray[np.float32]], dict[str, Any]]:
    """Read the channels and the header of an EXR file (its first part).

    Parameters
    ----------
    path : path-like
        An OpenEXR file. A multi-part file gives its first part.

    Returns
    -------
    channels : dict of str to (R, C) ndarray of float32
        Channel name to pixel values; HALF and UINT channels are converted to float32.
    attributes : dict of str to object
        The header, as plain Python values where possible: ints, floats (double attributes
        too), strings, :class:`fractions.Fraction` for rationals, tuples for vectors and
        matrices, ``compression`` as its name (``"zip"``), ``lineOrder`` and ``type`` as their
        names, ``channels`` as the list of channel names, ``dataWindow`` and ``displayWindow``
        as ``((x_min, y_min), (x_max, y_max))``. Other types are left as the OpenEXR module
        gives them.

    Raises
    ------
    InputError
        When the file does not exist, is not an EXR file, is truncated or damaged, or holds deep
        data (the message names the path).
    """
    source = Path(path)
    if not source.is_file():
        raise InputError(f"{source}: no such EXR file")
    # The bindings print (rather than raise) a damaged part's pixel error and then drop the
    # part: capture the message to report it. (redirect_stdout swaps sys.stdout for the whole
    # process while the file is read; reads from several threads would share the capture.)
    said = io.StringIO()
    out: dict[str, npt.NDArray[np.float32]] = {}
    try:
        with (
            contextlib.redirect_stdout(said),
            OpenEXR.File(_readable(source), separate_channels=True) as f,
        ):
            # Copy out inside the block: closing the File releases its header and pixels.
            attributes = {str(k): _plain(k, v) for k, v in f.header().items()}
            for name, channel in f.channels().items():
                data = channel.pixels
                if not isinstance(data, np.ndarray) or data.dtype.kind not in "fui":
                    raise InputError(f"{source}: channel {name!r} is not a flat image (deep data?)")
                out[str(name)] = np.array(data, dtype=np.float32, order="C")
    except (RuntimeError, ValueError, OSError) as exc:
        if isinstance(exc, InputError):
            raise
        detail = said.getvalue().strip() or str(exc)
        raise InputError(f"{source}: cannot read as an EXR file: {detail}") from None
    return out, attributes


def _text(path: Path) -> bool:
    """Whether ``path`` is valid UTF-8 (the OpenEXR bindings take no other path)."""
    try:
        os.fspath(path).encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _readable(source: Path) -> str | io.BytesIO:
    """``source`` as the bindings can open it: its path, or its bytes for a non-UTF-8 path."""
    if _text(source):
        return str(source)
    with open(source, "rb") as fh:
        return io.BytesIO(fh.read())


def _check_channels(channels: Mapping[str, npt.ArrayLike]) -> dict[str, npt.NDArray[np.float32]]:
    if not isinstance(channels, Mapping) or not channels:
        raise ParameterError(
            f"channels must be a non-empty mapping of name to (rows, cols) array, got "
            f"{show(channels) if not isinstance(channels, Mapping) else 'an empty mapping'}"
        )
    out: dict[str, npt.NDArray[np.float32]] = {}
    shape: tuple[int, ...] | None = None
    first = ""
    for name, values in channels.items():
        if not isinstance(name, str) or not name:
            raise ParameterError(f"channel names must be non-empty strings, got {show(name)}")
        try:
            a = np.ascontiguousarray(values, dtype=np.float32)
        except (TypeError, ValueError):
            raise ParameterError(f"channel {name!r} must be an array of numbers") from None
        if a.ndim != 2 or a.size == 0:
            raise ParameterError(
                f"channel {name!r} must be a non-empty 2-D (rows, cols) array, got shape {a.shape}"
            )
        if shape is None:
            shape, first = a.shape, name
        elif a.shape != shape:
            raise ParameterError(
                f"channel {name!r} has shape {a.shape}, channel {first!r} has {shape}; "
                "all channels must have the same shape"
            )
        out[name] = a
    return out


def _attribute_value(key: Any, value: Any) -> Any:
    """Return ``value`` in the form the OpenEXR bindings store as the documented type."""
    if not isinstance(key, str) or not key:
        raise ParameterError(f"attribute names must be non-empty strings, got {show(key)}")
    if key in _RESERVED:
        raise ParameterError(
            f"attributes[{key!r}] is set by write_exr itself and cannot be given"
            + (" (use compression=)" if key == "compression" else "")
        )
    if key in _RATIONAL_ONLY:
        if _is_int(value):
            value = Fraction(int(value), 1)
        if not isinstance(value, (Fraction, tuple)):
            raise ParameterError(
                f"attributes[{key!r}] must be a rational (Fraction or (numerator, denominator)), "
                f"got {show(value)}"
            )
    if isinstance(value, (Fraction, tuple)):
        return _rational(key, value)
    if isinstance(value, str):
        return value
    if _is_int(value):
        v = int(value)
        if not _INT32[0] <= v <= _INT32[1]:
            raise ParameterError(f"attributes[{key!r}] = {v} does not fit a 32-bit int attribute")
        return v
    if isinstance(value, (float, np.floating)):
        # A one-element float64 array is how the bindings write a double attribute (a Python
        # float would be stored as a 32-bit float).
        return np.array([float(value)], dtype=np.float64)
    raise ParameterError(
        f"attributes[{key!r}] has unsupported type {type(value).__name__} ({show(value)}); "
        "use int, float, str, fractions.Fraction or a (numerator, denominator) pair"
    )


def _is_int(value: Any) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def _rational(key: str, value: Fraction | tuple[Any, ...]) -> Fraction:
    if isinstance(value, tuple):
        if len(value) != 2 or not all(_is_int(v) for v in value) or int(value[1]) == 0:
            raise ParameterError(
                f"attributes[{key!r}] must be a (numerator, denominator) pair of ints with "
                f"denominator != 0, got {show(value)}"
            )
        value = Fraction(int(value[0]), int(value[1]))
    n, d = value.numerator, value.denominator  # Fraction keeps d > 0
    if not (_INT32[0] <= n <= _INT32[1] and d <= _UINT32_MAX):
        raise ParameterError(
            f"attributes[{key!r}] = {value} does not fit a rational attribute "
            "(32-bit numerator, 32-bit unsigned denominator)"
        )
    return value


def _plain(key: str, value: Any) -> Any:
    """A header value as a plain Python value where there is an obvious one."""
    if key == "compression" and isinstance(value, OpenEXR.Compression):
        return _COMPRESSION_NAMES.get(value, value.name.removesuffix("_COMPRESSION").lower())
    if isinstance(value, (OpenEXR.LineOrder, OpenEXR.Storage)):
        return value.name
    if key == "channels" and isinstance(value, list):
        return [c.name if isinstance(c, OpenEXR.Channel) else c for c in value]
    if isinstance(value, np.ndarray):
        if value.dtype == np.float64 and value.shape == (1,):
            return float(value[0])  # a double attribute
        return _tuples(value.tolist())
    if isinstance(value, tuple):
        return tuple(_plain(key, v) for v in value)
    return value


def _tuples(x: Any) -> Any:
    return tuple(_tuples(v) for v in x) if isinstance(x, list) else x
