"""Global tone mapping of HDR signals, and tone map plus display encoding in one fast pass.

Exports :data:`TONEMAPS`, :func:`tonemap` and :func:`tonemap_codes`.

References
----------
Reinhard, Stark, Shirley, Ferwerda: *Photographic tone reproduction for digital images*,
ACM Transactions on Graphics 21(3), 2002, eq. 3.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_positive, validate_choice
from .display import _as_float_array, _check_bits, check_transfer, to_display

__all__ = ["TONEMAPS", "tonemap", "tonemap_codes"]

#: Global tone-mapping operators of :func:`tonemap`, by name.
TONEMAPS = ("reinhard", "clip")


def tonemap(x: npt.ArrayLike, *, middle: float, operator: str = "reinhard") -> npt.NDArray[Any]:
    """Compress an HDR signal into display-linear [0, 1) with a global operator.

    ``"reinhard"`` is the global operator of Reinhard et al. (2002, eq. 3),
    y = (x / middle) / (1 + x / middle): ``middle`` maps to 0.5, everything brighter is squeezed
    into (0.5, 1) without clipping, and dark values stay linear. ``"clip"`` is y = clip(x /
    (2 middle), 0, 1), a linear map with the same mid point. Follow with :func:`to_display`
    (``white=1``) for the transfer curve and the code values.

    Parameters
    ----------
    x : array_like
        Linear HDR signal (e.g. merged DN), any shape; negative values become 0.
    middle : float
        The signal shown at display-linear 0.5, > 0.
    operator : {"reinhard", "clip"}

    Returns
    -------
    ndarray, float64, in [0, 1]

    References
    ----------
    Reinhard, Stark, Shirley, Ferwerda: *Photographic tone reproduction for digital images*,
    ACM Transactions on Graphics 21(3), 2002, eq. 3.
    """
    op = validate_choice("operator", operator, TONEMAPS)
    m = check_positive("middle", middle)
    with np.errstate(over="ignore"):  # a huge finite x / a small middle is inf: it maps to 1
        v = np.maximum(_as_float_array("x", x), 0.0) / m
    if op == "clip":
        return np.clip(0.5 * v, 0.0, 1.0)
    with np.errstate(invalid="ignore"):
        return np.where(np.isinf(v), 1.0, v / (1.0 + v))


# -- tone map and encode in one pass -------------------------------------------------------------
# A float32 value's bit pattern, read as uint32, grows with the value for +0 <= x <= +inf; the
# top bits of the pattern index a table of buckets (2**-11 wide, relative). A bucket holds at
# most one code threshold when the codes are 8-bit, so a table look-up and one comparison give
# the code. Wider codes fall back to the direct computation.
_LUT_SHIFT = 12
_F32_INF_BITS = 0x7F800000


@functools.lru_cache(maxsize=16)
def _codes_table(
    middle: float, operator: str, transfer: str | float, bits: int
) -> tuple[npt.NDArray[np.uint16], npt.NDArray[np.uint32]] | None:
    """(code at each bucket's start, the next threshold's bit pattern) or None if too coarse."""
    top = 2**bits - 1

    def codes(pattern: npt.NDArray[np.uint32]) -> npt.NDArray[Any]:
        x = pattern.view(np.float32)
        return to_display(tonemap(x, middle=middle, operator=operator), white=1.0,
                          transfer=transfer, bits=bits)  # fmt: skip

    # thresholds[c]: the smallest float32 (as bits) whose code exceeds c, by bisection on bits
    lo = np.zeros(top, dtype=np.uint32)
    hi = np.full(top, _F32_INF_BITS, dtype=np.uint32)
    target = np.arange(1, top + 1)
    while np.any(lo < hi):
        mid = lo + (hi - lo) // 2
        up = codes(mid) >= target
        hi = np.where(up, mid, hi)
        lo = np.where(up, lo, mid + np.uint32(1))
    thresholds = hi
    if np.any(np.diff(thresholds.astype(np.int64)) <= 0):
        return None  # a code skipped or not monotonic: no table
    starts = np.arange(0, (_F32_INF_BITS >> _LUT_SHIFT) + 1, dtype=np.uint32) << _LUT_SHIFT
    start_code = np.searchsorted(thresholds, starts, side="right")
    end_code = np.searchsorted(thresholds, starts + np.uint32((1 << _LUT_SHIFT) - 1), side="right")
    if np.any(end_code - start_code > 1):
        return None
    nxt = np.append(thresholds, np.uint32(0xFFFFFFFF))[start_code]
    return start_code.astype(np.uint16), nxt


def tonemap_codes(
    x: npt.ArrayLike,
    *,
    middle: float,
    operator: str = "reinhard",
    transfer: str | float = "srgb",
    bits: int = 8,
) -> npt.NDArray[np.unsignedinteger[Any]]:
    """Tone map and encode: ``to_display(tonemap(x, ...), white=1, ...)`` for float32 frames, fast.

    The composition is monotonic in ``x``, so each code value covers an interval of ``x``. The
    float32 thresholds between the codes are found once per (middle, operator, transfer, bits),
    by bisection on the composition itself; a frame is then coded by a table look-up on the top
    bits of each value and one comparison (about 8 x faster than the two steps for a 1080p RGB
    frame). The codes are those of the two-step computation on the float32 values, exactly.
    For ``bits`` > 8, or input that is not float32, it computes the two steps.

    Parameters
    ----------
    x : (...) array_like
        Linear HDR signal. NaN and values <= 0 give code 0, +inf full white.
    middle, operator
        As :func:`tonemap`.
    transfer, bits
        As :func:`to_display`.

    Returns
    -------
    (...) ndarray of uint8 (uint16 for bits > 8)
    """
    op = validate_choice("operator", operator, TONEMAPS)
    m = check_positive("middle", middle)
    curve = check_transfer(transfer)
    nbits = _check_bits(bits)
    arr = np.asarray(x)
    table = _codes_table(m, op, curve, nbits) if arr.dtype == np.float32 and nbits <= 8 else None
    if table is None:
        return to_display(tonemap(arr, middle=m, operator=op), white=1.0, transfer=curve,
                          bits=nbits)  # fmt: skip
    start_code, nxt = table
    q = np.fmax(arr, np.float32(0))  # NaN and negative values to 0
    q += np.float32(0)  # -0.0 to +0.0
    pattern = q.view(np.uint32)
    idx = pattern >> np.uint32(_LUT_SHIFT)
    code = start_code[idx]
    code += pattern >= nxt[idx]
    return code.astype(np.uint8)
