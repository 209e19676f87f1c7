"""Rectified-AC light (mains-driven lamps), full or half wave, with phase-cut dimming.

Exports :class:`RectifiedAC`, :data:`RECTIFICATIONS` and :data:`DIMMINGS`. The model is the seed
paper's AC model (Table 1, Fig. 2) as ``docs/design.md``, "Rectified AC" states it: theta = 2 pi (f
t - phase_deg / 360); full wave w = |sin theta| (it flickers at 2 f), half wave w = max(sin theta,
0) (at f). Leading-edge (phase-cut) dimming sets w = 0 for the first fraction c of each half cycle,
trailing-edge dimming for the last fraction c. The antiderivative of sin is closed form, so the
integral is exact.

The numeric parameters may be arrays that broadcast: one :class:`RectifiedAC` is then a batch of
lights (:mod:`~flickervideo.light.batch`), each element checked and integrated as a single light.

References
----------
Wittpahl, Braun, Deegan: *An analytic-numerical image flicker study to test novel flicker
metrics*, Table 1 (AC model parameters) and Fig. 2 (rectified AC waveforms).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import (
    check_finite,
    check_interval,
    check_non_negative,
    check_positive,
    refuse_elements,
    show,
    validate_choice,
)
from ..errors import ParameterError
from .base import FloatArray, PeriodicLight, check_level
from .batch import ArrayFieldsEq, Params, broadcast_params, is_batch, plain, store

__all__ = ["DIMMINGS", "RECTIFICATIONS", "RectifiedAC"]

#: Rectification modes of :class:`RectifiedAC`.
RECTIFICATIONS = ("full", "half")
#: Dimming modes of :class:`RectifiedAC`.
DIMMINGS = ("none", "leading", "trailing")


@dataclass(frozen=True, kw_only=True, eq=False)
class RectifiedAC(ArrayFieldsEq, PeriodicLight):
    """A mains-driven light, L(t) = offset + contrast * w(t).

    Every numeric parameter is a float, or an array_like for a batch of lights: the arrays
    broadcast against each other to ``batch_shape`` and each element obeys the rules below
    (errors name the first offending index). ``rectification`` and ``dimming`` are one name
    each for the whole batch.

    Parameters
    ----------
    mains_hz : float or array_like
        Mains frequency f in Hz (50 or 60 in practice), > 0.
    rectification : {"full", "half"}
        Full wave |sin| (flicker at 2 f) or half wave max(sin, 0) (flicker at f).
    dimming : {"none", "leading", "trailing"}
        Phase-cut dimming mode.
    dimming_cycle : float or array_like
        c in [0, 1): the fraction of each half cycle that dimming sets to 0. Must be 0 when
        ``dimming`` is "none".
    offset, contrast : float or array_like
        DC level and peak height above it (level units), both >= 0.
    phase_deg : float or array_like
        Delay in degrees of the mains cycle.
    """

    mains_hz: float | FloatArray
    rectification: str = "full"
    dimming: str = "none"
    dimming_cycle: float | FloatArray = 0.0
    offset: float | FloatArray = 0.0
    contrast: float | FloatArray = 1.0
    phase_deg: float | FloatArray = 0.0

    kind = "ac"

    _c_on: float = field(init=False, repr=False, compare=False)
    _c_off: float = field(init=False, repr=False, compare=False)
    _cos_on: float = field(init=False, repr=False, compare=False)
    _half: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if is_batch(self.mains_hz, self.dimming_cycle, self.offset, self.contrast, self.phase_deg):
            self._init_batch()
            return
        f = check_positive("mains_hz", self.mains_hz)
        rect = validate_choice("rectification", self.rectification, RECTIFICATIONS)
        dim = validate_choice("dimming", self.dimming, DIMMINGS)
        c = check_interval("dimming_cycle", self.dimming_cycle, 0.0, 1.0, closed_low=True)
        if dim == "none" and c != 0:
            raise ParameterError(
                f"dimming_cycle must be 0 when dimming is 'none', got {show(self.dimming_cycle)}; "
                "choose dimming 'leading' or 'trailing'"
            )
        offset, contrast = check_level(self.offset, self.contrast)
        phase = check_finite("phase_deg", self.phase_deg)
        for name, v in (
            ("mains_hz", f),
            ("dimming_cycle", c),
            ("offset", offset),
            ("contrast", contrast),
            ("phase_deg", phase),
        ):
            object.__setattr__(self, name, v)
        # Within one half cycle, v in [0, 1), the lamp conducts for v in [c_on, c_off).
        c_on = c if dim == "leading" else 0.0
        c_off = 1.0 - c if dim == "trailing" else 1.0
        object.__setattr__(self, "_c_on", c_on)
        object.__setattr__(self, "_c_off", c_off)
        object.__setattr__(self, "_cos_on", float(np.cos(np.pi * c_on)))
        half = rect == "half"
        object.__setattr__(self, "_half", half)
        breaks = sorted({0.0, c_on, min(max(c_on, 0.5), c_off), c_off, 1.0})
        if half:  # the conducting half cycle is the first half of the unit period
            breaks = sorted({b / 2 for b in breaks} | {1.0})
        object.__setattr__(self, "_unit_breaks", tuple(breaks))
        object.__setattr__(self, "_w_min", 0.0)
        object.__setattr__(self, "_w_max", 1.0 if c <= 0.5 else math.sin(math.pi * c))
        # Unit period: one half cycle (full wave, F = 2 f) or one mains cycle (half wave, F = f).
        cycles = 1.0 if half else 2.0
        self._init_periodic(F=cycles * f, p=cycles * phase / 360.0)

    def _init_batch(self) -> None:
        """``__post_init__`` for a batch: the same rules and constants, element by element."""
        f = check_positive("mains_hz", self.mains_hz)
        rect = validate_choice("rectification", self.rectification, RECTIFICATIONS)
        dim = validate_choice("dimming", self.dimming, DIMMINGS)
        c = check_interval("dimming_cycle", self.dimming_cycle, 0.0, 1.0, closed_low=True)
        if dim == "none":
            refuse_elements(
                "dimming_cycle",
                c != 0,
                np.asarray(self.dimming_cycle),
                "must be 0 when dimming is 'none'",
                tail="; choose dimming 'leading' or 'trailing'",
            )
        params = {
            "mains_hz": f,
            "dimming_cycle": c,
            "offset": check_non_negative("offset", self.offset),
            "contrast": check_non_negative("contrast", self.contrast),
            "phase_deg": check_finite("phase_deg", self.phase_deg),
        }
        shape = broadcast_params(params)
        store(self, params)
        c = np.broadcast_to(c, shape)
        # within one half cycle, v in [0, 1), the lamp conducts for v in [c_on, c_off)
        c_on = c if dim == "leading" else np.zeros(shape)
        c_off = 1.0 - c if dim == "trailing" else np.ones(shape)
        half = rect == "half"
        arrays = {"_c_on": c_on, "_c_off": c_off, "_cos_on": np.cos(np.pi * c_on)}
        q = Params(shape, arrays, _half=half)
        for name in ("_c_on", "_c_off", "_cos_on", "_half"):
            object.__setattr__(self, name, getattr(q, name))
        w_max = np.where(c <= 0.5, 1.0, np.sin(np.pi * c))
        cycles = 1.0 if half else 2.0
        phase = params["phase_deg"]
        self._init_periodic_batch(q, F=cycles * f, p=cycles * phase / 360.0, w_min=0.0, w_max=w_max)

    # -- unit waveform: per half cycle v in [0, 1), w = sin(pi v) where the lamp conducts -------
    # parameters from q: the light itself, or a batch's Params
    def _w_half(self, v: FloatArray, q: Any) -> FloatArray:
        return np.where((v >= q._c_on) & (v < q._c_off), np.sin(np.pi * v), 0.0)

    def _W_half(self, v: FloatArray, q: Any) -> FloatArray:
        # int_0^v sin(pi s) [c_on <= s < c_off] ds = (cos(pi a) - cos(pi b)) / pi
        b = np.cos(np.pi * np.clip(v, q._c_on, q._c_off))
        return (q._cos_on - b) / np.pi

    def _w(self, x: FloatArray, q: Any = None) -> FloatArray:
        q = self if q is None else q
        if q._half:
            return np.where(x < 0.5, self._w_half(2 * x, q), 0.0)
        return self._w_half(x, q)

    def _W(self, x: FloatArray, q: Any = None) -> FloatArray:
        q = self if q is None else q
        if q._half:
            return 0.5 * self._W_half(np.minimum(2 * x, 1.0), q)
        return self._W_half(x, q)

    def to_dict(self) -> dict[str, Any]:  # noqa: D102
        return {
            "kind": self.kind,
            "mains_hz": plain(self.mains_hz),
            "rectification": self.rectification,
            "dimming": self.dimming,
            "dimming_cycle": plain(self.dimming_cycle),
            "offset": plain(self.offset),
            "contrast": plain(self.contrast),
            "phase_deg": plain(self.phase_deg),
        }
