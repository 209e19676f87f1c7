"""The display mapping: linear signal to display code values, and back.

Exports :func:`to_display`, :func:`from_display` and :data:`TRANSFERS`. A linear frame (au,
electrons or DN) is scaled so that ``white`` maps to 1, clipped to [0, 1], encoded with a transfer
curve (an OETF) and quantised to ``bits``-bit integer code values:

    v = clip(x / white, 0, 1),   code = round(oetf(v) * (2**bits - 1)).

The curves, by name (:data:`TRANSFERS`):

- ``"srgb"``: the sRGB encoding of IEC 61966-2-1:1999, V = 12.92 L for L <= 0.0031308, else
  V = 1.055 L^(1/2.4) - 0.055; its inverse is L = V / 12.92 for V <= 0.04045, else
  L = ((V + 0.055) / 1.055)^2.4.
- ``"bt709"``: the OETF of ITU-R BT.709-6, V = 4.5 L for L < 0.018, else V = 1.099 L^0.45 - 0.099
  (the published constants); its inverse is L = V / 4.5 for V < 4.5 * 0.018 = 0.081, else
  L = ((V + 0.099) / 1.099)^(1 / 0.45).
- ``"linear"``: V = L (for the lossless 16-bit video, where the code value is the signal).

A number instead of a name is a pure power law with that display gamma: V = L^(1/gamma) and
L = V^gamma (``2.2`` is the classic "gamma 2.2" encoding). Code values are full range: 0 is black
and 2**bits - 1 is ``white``; limited ("TV") range is the video encoder's business.

The published constants are rounded, so the two pieces of each curve miss each other by a hair at
the break; the power piece is held at or above the end of the linear piece so that both
directions are monotonic (no value away from the seam changes; see :func:`_piecewise`).

References
----------
IEC 61966-2-1:1999, *Multimedia systems and equipment - Colour measurement and management -
Part 2-1: Colour management - Default RGB colour space - sRGB*, clause 5 (the non-linear
encoding and its inverse).
ITU-R BT.709-6 (06/2015), *Parameter values for the HDTV standards for production and
international programme exchange*, section 1 (opto-electronic conversion), item 1.2.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_positive, one_of, show, validate_choice
from ..errors import ParameterError

__all__ = ["TRANSFERS", "check_transfer", "from_display", "to_display"]

#: Transfer curves by name; a positive number (a display gamma) is accepted as well.
TRANSFERS = ("srgb", "bt709", "linear")

# IEC 61966-2-1:1999, clause 5: the encoding's break point, slope, offset and exponent.
_SRGB_BREAK = 0.0031308
_SRGB_SLOPE = 12.92
_SRGB_A = 0.055
_SRGB_EXPONENT = 2.4
_SRGB_CODE_BREAK = 0.04045  # the break point on the code side, as published for the inverse

# ITU-R BT.709-6, section 1, item 1.2.
_BT709_BREAK = 0.018
_BT709_SLOPE = 4.5
_BT709_A = 0.099
_BT709_EXPONENT = 0.45


def check_transfer(transfer: Any) -> str | float:
    """Return the transfer name, or a display gamma as a float (> 0, finite)."""
    if isinstance(transfer, str):
        return validate_choice("transfer", transfer, TRANSFERS)
    if isinstance(transfer, (int, float, np.integer, np.floating)) and not isinstance(
        transfer, (bool, np.bool_)
    ):
        return check_positive("transfer gamma", transfer)
    raise one_of("transfer", transfer, TRANSFERS, more="or a gamma > 0")


def _check_bits(bits: Any) -> int:
    if (
        isinstance(bits, (bool, np.bool_))
        or not isinstance(bits, (int, np.integer))
        or not 1 <= bits <= 16
    ):
        raise ParameterError(f"bits must be an integer in [1, 16], got {show(bits)}")
    return int(bits)


def _as_float_array(name: str, x: npt.ArrayLike) -> npt.NDArray[np.float64]:
    try:
        return np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be an array of numbers, got {show(x)}") from None


def _oetf(v: npt.NDArray[np.float64], transfer: str | float) -> npt.NDArray[np.float64]:
    """Encode ``v`` in [0, 1] with the named curve (or a power law with display gamma)."""
    if transfer == "srgb":
        return _piecewise(
            v, _SRGB_BREAK, _SRGB_SLOPE, (1 + _SRGB_A) * np.power(v, 1 / _SRGB_EXPONENT) - _SRGB_A
        )
    if transfer == "bt709":
        power = (1 + _BT709_A) * np.power(v, _BT709_EXPONENT) - _BT709_A
        return _piecewise(v, _BT709_BREAK, _BT709_SLOPE, power, open_break=True)
    if transfer == "linear":
        return v
    assert isinstance(transfer, float)
    return np.power(v, 1 / transfer)


def _eotf(v: npt.NDArray[np.float64], transfer: str | float) -> npt.NDArray[np.float64]:
    """Decode ``v`` in [0, 1]: the inverse of :func:`_oetf`."""
    if transfer == "srgb":
        power = np.power((v + _SRGB_A) / (1 + _SRGB_A), _SRGB_EXPONENT)
        return _piecewise(v, _SRGB_CODE_BREAK, 1 / _SRGB_SLOPE, power, low=_SRGB_BREAK)
    if transfer == "bt709":
        power = np.power((v + _BT709_A) / (1 + _BT709_A), 1 / _BT709_EXPONENT)
        brk = _BT709_SLOPE * _BT709_BREAK
        return _piecewise(v, brk, 1 / _BT709_SLOPE, power, low=_BT709_BREAK, open_break=True)
    if transfer == "linear":
        return v
    assert isinstance(transfer, float)
    return np.power(v, transfer)


def _piecewise(
    v: npt.NDArray[np.float64],
    brk: float,
    slope: float,
    power: npt.NDArray[np.float64],
    *,
    low: float | None = None,
    open_break: bool = False,
) -> npt.NDArray[np.float64]:
    """``slope * v`` up to ``brk``, ``power`` above it, kept from dropping below the seam.

    The published constants of both standards are rounded, so the two segments miss each other
    by a hair at the break (sRGB: 3e-8; BT.709: the power segment starts at 0.08125, above the
    linear one's 0.081). Holding the power segment at or above the linear segment's end value
    (``low``, default ``slope * brk``) makes both directions monotonic and changes no value away
    from the seam; for BT.709 the codes in the gap (0.081, 0.08125), which the encoding never
    produces, decode to 0.018.
    """
    seam = slope * brk if low is None else low
    linear = v < brk if open_break else v <= brk
    return np.where(linear, slope * v, np.maximum(power, seam))


def to_display(
    x: npt.ArrayLike, *, white: float, transfer: str | float = "srgb", bits: int = 8
) -> npt.NDArray[np.unsignedinteger[Any]]:
    """Map a linear signal to display code values.

    ``code = round(oetf(clip(x / white, 0, 1)) * (2**bits - 1))``, rounding half to even.

    Parameters
    ----------
    x : (...) array_like
        Linear signal, in any unit (au, electrons, DN); any shape.
    white : float
        The signal shown as full white (code ``2**bits - 1``), in the unit of ``x``; > 0, finite.
        Larger values clip to white.
    transfer : {"srgb", "bt709", "linear"} or float
        The transfer curve (see the module docstring), or a display gamma > 0 for the pure power
        law ``v ** (1 / gamma)``.
    bits : int
        Code-value depth, 1 to 16: ``uint8`` for ``bits <= 8``, ``uint16`` above.

    Returns
    -------
    (...) ndarray of uint8 or uint16
        Code values, the shape of ``x``. NaN maps to 0, -inf to 0 and +inf to full white.

    Raises
    ------
    ParameterError
        For a ``white`` that is not a finite number > 0, an unknown transfer, a gamma <= 0 or a
        ``bits`` outside [1, 16].

    Examples
    --------
    >>> to_display([0.0, 0.5, 1.0, 7.0], white=1.0).tolist()  # sRGB: half the light is code 188
    [0, 188, 255, 255]
    """
    w = check_positive("white", white)
    curve = check_transfer(transfer)
    nbits = _check_bits(bits)
    v = _as_float_array("x", x) / w
    v = np.clip(np.where(np.isnan(v), 0.0, v), 0.0, 1.0)
    top = 2**nbits - 1
    code = np.rint(np.clip(_oetf(v, curve), 0.0, 1.0) * top)
    return code.astype(np.uint8 if nbits <= 8 else np.uint16)


def from_display(
    code: npt.ArrayLike, *, white: float, transfer: str | float = "srgb", bits: int = 8
) -> npt.NDArray[np.float64]:
    """Map display code values back to the linear signal: the inverse of :func:`to_display`.

    ``x = white * eotf(code / (2**bits - 1))``. Code values need not be integers (a mean of code
    values over an ROI is decoded the same way), but the curve is not linear, so the decoded mean
    of codes is not the mean of the decoded codes.

    Parameters
    ----------
    code : (...) array_like
        Code values in [0, 2**bits - 1]; any shape. NaN gives NaN.
    white : float
        The signal that full white stands for, in the unit wanted; > 0, finite.
    transfer : {"srgb", "bt709", "linear"} or float
        The transfer curve the codes were made with, or a display gamma > 0.
    bits : int
        Code-value depth, 1 to 16.

    Returns
    -------
    (...) ndarray of float64
        Linear signal in the unit of ``white``, in [0, white]. Clipping in :func:`to_display`
        cannot be undone: code ``2**bits - 1`` decodes to ``white``.

    Raises
    ------
    ParameterError
        For a bad ``white``, ``transfer`` or ``bits`` (as :func:`to_display`), or a code value
        outside [0, 2**bits - 1] (infinities included).

    Examples
    --------
    >>> round(float(from_display(188, white=1.0)), 4)  # sRGB: code 188 is about half the light
    0.5029
    """
    w = check_positive("white", white)
    curve = check_transfer(transfer)
    nbits = _check_bits(bits)
    top = 2**nbits - 1
    c = _as_float_array("code", code)
    bad = ~np.isnan(c) & ((c < 0) | (c > top))
    if np.any(bad):
        first = c[bad].flat[0]
        raise ParameterError(f"code values must be in [0, {top}] for bits={nbits}, got {first:g}")
    return w * _eotf(c / top, curve)
