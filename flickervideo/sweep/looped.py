"""Lights that take no array parameters, swept by looping over scalar objects.

Exports :class:`LoopedLights` and :func:`looped_light`. Tabulated waveforms, schedules and blink
envelopes are not vectorised over their parameters; a batch of them is a list of scalar lights
whose integrals are taken one configuration at a time (the configuration axis is axis 0 of the
time arrays), with the same numbers as each object alone.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import numpy.typing as npt

from ..config.keys import set_key
from ..light.base import Light
from ..light.registry import from_dict

__all__ = ["LoopedLights", "looped_light"]


class LoopedLights:
    """b scalar lights behind the part of the Light interface that a sweep uses.

    That is ``integral`` over time arrays whose axis 0 is the configuration, and the
    per-configuration ``mean``, ``minimum``, ``maximum`` and ``fundamental_hz``.
    """

    def __init__(self, lights: list[Light]) -> None:
        self.lights = lights

    def integral(self, t0: npt.ArrayLike, t1: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """The integrals of configuration i's light over windows ``t0[i], t1[i]``."""
        a, b = np.asarray(t0, dtype=np.float64), np.asarray(t1, dtype=np.float64)
        lead = (len(self.lights),) + (1,) * (max(a.ndim, b.ndim) - 1)
        shape = np.broadcast_shapes(a.shape, b.shape, lead)  # shared windows: (1, ...)
        a, b = np.broadcast_to(a, shape), np.broadcast_to(b, shape)
        out = np.empty(shape)
        for i, light in enumerate(self.lights):
            out[i] = light.integral(a[i], b[i])
        return out

    def mean(self) -> npt.NDArray[np.float64]:  # noqa: D102
        return np.array([x.mean() for x in self.lights])

    def minimum(self) -> npt.NDArray[np.float64]:  # noqa: D102
        return np.array([x.minimum() for x in self.lights])

    def maximum(self) -> npt.NDArray[np.float64]:  # noqa: D102
        return np.array([x.maximum() for x in self.lights])

    @property
    def fundamental_hz(self) -> npt.NDArray[np.float64]:
        """Each light's fundamental frequency (NaN for an aperiodic one)."""
        return np.array([np.nan if x.fundamental_hz is None else x.fundamental_hz
                         for x in self.lights])  # fmt: skip


def looped_light(base: dict[str, Any], swept: dict[str, npt.NDArray[Any]], b: int) -> Any:
    """B scalar lights: ``base`` (a light's plain data) with configuration i's swept values."""
    lights = []
    for i in range(b):
        wrapper = {"light": copy.deepcopy(base)}
        for path, values in swept.items():
            v = values[i]
            set_key(wrapper, path, v if isinstance(v, str) else float(v))
        lights.append(from_dict(wrapper["light"]))
    return LoopedLights(lights)
