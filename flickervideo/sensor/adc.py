"""Analogue-to-digital conversion: gain, black level, resolution and PWL companding.

Exports :class:`ADC` and :data:`DEFAULT_ADC`. Electrons become DN as
DN = round(e / ``gain_e_per_dn``) + ``black_level_dn``, clipped to [0, 2^bits - 1] (round half to
even; EMVA 1288's K = 1 / ``gain_e_per_dn``); an optional piecewise-linear companding curve then
maps the linear DN to output codes (:meth:`ADC.compand`), as automotive HDR sensors do.

References
----------
EMVA Standard 1288, Release 4.0 Linear (2021): the linear camera model (conversion gain K).
"""

from __future__ import annotations

import itertools
import math
import numbers
from dataclasses import KW_ONLY, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_interval, check_positive, show
from ..errors import ParameterError

__all__ = ["ADC", "DEFAULT_ADC", "Knees"]

Knees = tuple[tuple[float, float], ...]


def _check_bits(value: Any) -> int:
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Integral)
        or not 8 <= int(value) <= 24
    ):
        raise ParameterError(f"bits must be in 8..24 (an integer), got {show(value)}")
    return int(value)


def _check_knees(value: Any, max_dn: int) -> Knees:
    """Validate companding knee points (the rules of :class:`ADC`); return them as floats."""
    try:
        knees = tuple((float(x), float(y)) for x, y in value)
    except (TypeError, ValueError):
        raise ParameterError(
            f"companding must be a sequence of (x, y) knee points, got {show(value)}"
        ) from None
    if len(knees) < 2:
        raise ParameterError(f"companding needs at least 2 knee points, got {len(knees)}")
    if not all(math.isfinite(x) and math.isfinite(y) for x, y in knees):
        raise ParameterError(f"companding knee points must be finite, got {knees}")
    if knees[0] != (0.0, 0.0):
        raise ParameterError(f"companding must start at (0, 0), got {knees[0]}")
    for i in range(1, len(knees)):
        (x0, y0), (x1, y1) = knees[i - 1], knees[i]
        if not x1 > x0:
            raise ParameterError(
                f"companding x must increase strictly: knee {i} has x {x1:g} after {x0:g}"
            )
        if y1 < y0:
            raise ParameterError(
                f"companding y must not decrease: knee {i} has y {y1:g} after {y0:g}"
            )
    slopes = [(y1 - y0) / (x1 - x0) for (x0, y0), (x1, y1) in itertools.pairwise(knees)]
    if not slopes[0] > 0:
        raise ParameterError("companding's first segment must rise (slope > 0), got slope 0")
    for i in range(1, len(slopes)):
        if slopes[i] > slopes[i - 1] * (1 + 1e-12):
            raise ParameterError(
                "companding slopes must not increase (a compressive curve): segment "
                f"{i} has slope {slopes[i]:g} after {slopes[i - 1]:g}"
            )
    if knees[-1][0] != max_dn:
        raise ParameterError(
            f"companding must end at x = 2**bits - 1 = {max_dn}, got x {knees[-1][0]:g}"
        )
    if knees[-1][1] > max_dn:
        raise ParameterError(
            f"companding output must fit the ADC (y <= {max_dn}), got y {knees[-1][1]:g}"
        )
    return knees


@dataclass(frozen=True)
class ADC:
    """Analogue-to-digital conversion: gain, black level, resolution and optional companding.

    Parameters
    ----------
    bits : int
        Resolution, 8..24; codes are 0 .. 2^bits - 1.
    gain_e_per_dn : float
        Conversion gain, electrons per DN, > 0 (EMVA 1288's 1 / K).
    black_level_dn : float
        Pedestal added to every pixel, DN: a whole number, 0 <= black < 2^bits - 1.
    companding : sequence of (x, y), optional
        Piecewise-linear companding curve from linear DN x to output code y, as knee points
        ((0, 0), (x1, y1), ..., (2^bits - 1, y_n)): x strictly increasing, y non-decreasing,
        segment slopes non-increasing (a compressive curve) with a rising first segment, the
        last knee at x = 2^bits - 1 and y_n <= 2^bits - 1. Stored as a tuple of float pairs.
        ``None`` (the default) outputs the linear DN.
    """

    bits: int
    gain_e_per_dn: float
    _: KW_ONLY
    black_level_dn: float = 0.0
    companding: Knees | None = None

    def __post_init__(self) -> None:
        bits = _check_bits(self.bits)
        object.__setattr__(self, "bits", bits)
        object.__setattr__(
            self, "gain_e_per_dn", check_positive("gain_e_per_dn", self.gain_e_per_dn)
        )
        top = 2**bits - 1
        black = check_interval(
            "black_level_dn", self.black_level_dn, 0, top, closed_low=True, closed_high=False
        )
        if not black.is_integer():
            raise ParameterError(
                f"black_level_dn must be a whole number of DN, got {show(self.black_level_dn)}"
            )
        object.__setattr__(self, "black_level_dn", black)
        if self.companding is not None:
            object.__setattr__(self, "companding", _check_knees(self.companding, top))

    @property
    def max_dn(self) -> int:
        """The largest code, 2^bits - 1."""
        return int(2**self.bits - 1)

    def compand(self, dn: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """Map linear DN to output codes on the companding curve, rounded to whole codes.

        Parameters
        ----------
        dn : (...) array_like, DN
            Linear DN (black level included), normally in [0, 2^bits - 1]; values outside take
            the end codes.

        Returns
        -------
        (...) ndarray of float32, code
            Whole numbers; the input itself (as float32) without companding. NaN stays NaN.
        """
        x = np.asarray(dn, dtype=np.float64)
        if self.companding is None:
            return x.astype(np.float32)
        xs, ys = np.array(self.companding).T
        return np.rint(np.interp(x, xs, ys)).astype(np.float32)

    def decompand(self, code: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """Map output codes back to linear DN on the same segments (the inverse of compand).

        Parameters
        ----------
        code : (...) array_like, code
            Output codes; values above the curve's top take the first x that reaches it (a flat
            last segment, if any, is a clip and has no inverse).

        Returns
        -------
        (...) ndarray of float32, DN
            Linear DN; the input itself (as float32) without companding. Rounding in
            :meth:`compand` makes ``decompand(compand(x))`` differ from x by up to half a code
            divided by the segment's slope.
        """
        y = np.asarray(code, dtype=np.float64)
        if self.companding is None:
            return y.astype(np.float32)
        knees = np.array(self.companding)
        top = int(np.argmax(knees[:, 1] >= knees[-1, 1]))  # first knee at the top code
        xs, ys = knees[: top + 1].T
        return np.interp(y, ys, xs).astype(np.float32)


#: The ADC of :class:`PixelParams` when none is given: the scene-file defaults (12 bits,
#: 2.5 e-/DN, black level 64 DN).
DEFAULT_ADC = ADC(12, 2.5, black_level_dn=64)
