"""A steady (DC) light: ambient daylight, a DC-driven reference patch, or "off" at level 0.

Exports :class:`Constant`. L(t) = level, so the integral over [t0, t1] is level (t1 - t0). An
array of levels is a batch of constant lights (:mod:`~flickervideo.light.batch`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_non_negative
from .base import FloatArray, Light, _scalar_or_array, as_time, quiet_nonfinite
from .batch import ArrayFieldsEq, period_array, plain, store

__all__ = ["Constant"]


@dataclass(frozen=True, eq=False)
class Constant(ArrayFieldsEq, Light):
    """A constant light, L(t) = level.

    Parameters
    ----------
    level : float or array_like
        The level (light model units), finite and >= 0. ``Constant(0.0)`` is a light that is off.
        An array is a batch of lights of ``batch_shape`` its shape, every element checked.
    """

    level: float | FloatArray

    kind = "constant"

    def __post_init__(self) -> None:
        store(self, {"level": check_non_negative("level", self.level)})  # a float, or an array

    @property
    def batch_shape(self) -> tuple[int, ...]:  # noqa: D102 - documented on Light
        return np.shape(self.level)

    # value and integral broadcast an array of levels against the times as they are
    @quiet_nonfinite
    def value(self, t: npt.ArrayLike) -> Any:  # noqa: D102 - documented on Light
        t = as_time(t)
        return _scalar_or_array(np.where(np.isfinite(t), self.level, np.nan))

    @quiet_nonfinite
    def integral(self, t0: npt.ArrayLike, t1: npt.ArrayLike) -> Any:  # noqa: D102
        a, b = as_time(t0, "t0"), as_time(t1, "t1")
        # an infinite end gives NaN, as for every other light (level 0 would give 0 * inf)
        d = np.where(np.isfinite(a) & np.isfinite(b), (b - a) * self.level, np.nan)
        return _scalar_or_array(d)

    def _level(self) -> Any:
        # a float, or a new (writable) array: the stored one is read-only
        return self.level if isinstance(self.level, float) else np.array(self.level)

    def mean(self) -> Any:  # noqa: D102
        return self._level()

    def minimum(self) -> Any:  # noqa: D102
        return self._level()

    def maximum(self) -> Any:  # noqa: D102
        return self._level()

    @property
    def period_s(self) -> Any:  # noqa: D102 - not periodic: None, for a batch all NaN
        return period_array(None, self.batch_shape) if self.batch_shape else None

    def to_dict(self) -> dict[str, Any]:  # noqa: D102
        return {"kind": self.kind, "level": plain(self.level)}
