"""Lights built from other lights: sums, scaled copies, schedules and blink envelopes.

Exports :class:`Sum` (DC ambient plus a PWM lamp), :class:`Scaled`, :class:`Schedule` (a light
that is off, DC or flickering in successive time segments: a chart recorded first steady, then
flickering) and :class:`Blink` (a turn signal's ~1.5 Hz on/off envelope over a PWM carrier). Each
integral is exact: it is a sum of the parts' exact integrals over the sub-windows where each
part applies, so it stays exact across segment and envelope edges.

Batches of lights (:mod:`~flickervideo.light.batch`): a :class:`Sum` of batches is the batch of
the sums (the parts' batch shapes broadcast); :class:`Scaled` takes a batch of lights and an array
of factors, broadcast. :class:`Schedule` and :class:`Blink` take single lights and numbers: they
refuse a batch with a ParameterError.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import (
    check_finite,
    check_interval,
    check_non_negative,
    check_positive,
    show,
)
from ..errors import ParameterError
from .base import (
    FloatArray,
    Light,
    _scalar_or_array,
    as_time,
    check_lights,
    combiner,
    quiet_nonfinite,
)
from .batch import (
    ArrayFieldsEq,
    broadcast_against,
    broadcast_parts,
    common_period,
    not_for_batch,
    period_array,
    plain,
    refuse_batch_light,
    single,
    store,
)

__all__ = ["Blink", "Scaled", "Schedule", "Sum"]


def _common_period(lights: Sequence[Light]) -> float | None:
    """The period shared by the non-constant lights, None when they have none in common."""
    periods = []
    for light in lights:
        if light.maximum() == light.minimum():
            continue  # constant: any period
        p = light.period_s
        if p is None:
            return None
        periods.append(p)
    if not periods:
        return None
    p0 = periods[0]
    if all(abs(p - p0) <= 1e-12 * p0 for p in periods):
        return p0
    return None


@combiner("sum")
@dataclass(frozen=True)
class Sum(Light):
    """The sum of lights, L(t) = sum_i L_i(t).

    ``minimum`` and ``maximum`` are the sums of the parts' extremes: exact when at most one part
    varies (the usual DC ambient plus one lamp), otherwise bounds.

    Parameters
    ----------
    lights : sequence of Light
        The parts, at least one. Batches of lights among them make a batch of sums, of
        ``batch_shape`` the broadcast of the parts' shapes; ``mean``, ``minimum`` and
        ``maximum`` are then arrays of it, and ``period_s`` is NaN for an element whose parts
        have no period in common.
    """

    lights: tuple[Light, ...]
    _shape: tuple[int, ...] = field(init=False, default=(), repr=False, compare=False)

    kind = "sum"

    def __post_init__(self) -> None:
        lights = check_lights(self.lights, "lights")
        if not lights:
            raise ParameterError("lights must hold at least one light, got none")
        flat: list[Light] = []
        for light in lights:  # keep sums flat: (a + b) + c has three parts
            flat.extend(light.lights if isinstance(light, Sum) else (light,))
        object.__setattr__(self, "lights", tuple(flat))
        object.__setattr__(self, "_shape", broadcast_parts(flat, "lights"))

    @property
    def batch_shape(self) -> tuple[int, ...]:  # noqa: D102 - documented on Light
        return self._shape

    @quiet_nonfinite
    def value(self, t: npt.ArrayLike) -> Any:  # noqa: D102 - documented on Light
        t = as_time(t)
        return _scalar_or_array(np.asarray(sum(np.asarray(x.value(t)) for x in self.lights)))

    @quiet_nonfinite
    def integral(self, t0: npt.ArrayLike, t1: npt.ArrayLike) -> Any:  # noqa: D102
        a, b = as_time(t0, "t0"), as_time(t1, "t1")
        if self._shape:  # the parts' results broadcast: add without writing in place
            out = np.asarray(self.lights[0].integral(a, b), dtype=np.float64)
            for light in self.lights[1:]:
                out = out + light.integral(a, b)
            return out
        total = np.asarray(self.lights[0].integral(a, b), dtype=np.float64).copy()
        for light in self.lights[1:]:
            total += light.integral(a, b)
        return _scalar_or_array(total)

    def _total(self, parts: Any) -> Any:
        # the parts' values added in order, left to right, as for a single sum
        total = sum(parts)
        return np.asarray(total, dtype=np.float64) if self._shape else float(total)

    def mean(self) -> Any:  # noqa: D102
        return self._total(x.mean() for x in self.lights)

    def minimum(self) -> Any:  # noqa: D102
        return self._total(x.minimum() for x in self.lights)

    def maximum(self) -> Any:  # noqa: D102
        return self._total(x.maximum() for x in self.lights)

    @property
    def period_s(self) -> Any:  # noqa: D102
        if self._shape:
            return common_period(self.lights, self._shape)
        return _common_period(self.lights)

    def breakpoints(self, t_start: float, t_end: float) -> FloatArray:  # noqa: D102
        if self._shape:
            raise not_for_batch("breakpoints", self._shape)
        parts = [x.breakpoints(t_start, t_end) for x in self.lights]
        return np.unique(np.concatenate(parts)) if parts else np.empty(0)

    def to_dict(self) -> dict[str, Any]:  # noqa: D102
        return {"kind": self.kind, "lights": [x.to_dict() for x in self.lights]}


@combiner("scaled")
@dataclass(frozen=True, eq=False)
class Scaled(ArrayFieldsEq, Light):
    """A light scaled by a non-negative factor, L(t) = factor * L_light(t).

    Parameters
    ----------
    light : Light
        The light to scale (a single light or a batch).
    factor : float or array_like
        Finite and >= 0; an array (every element checked) makes a batch, of ``batch_shape`` the
        broadcast of its shape and the light's.
    """

    light: Light
    factor: float | FloatArray = 1.0
    _shape: tuple[int, ...] = field(init=False, default=(), repr=False, compare=False)

    kind = "scaled"

    def __post_init__(self) -> None:
        check_lights([self.light], "light")
        factor = check_non_negative("factor", self.factor)  # a float, or an array: a batch
        shape = broadcast_against("factor", np.shape(factor), self.light.batch_shape, "the light")
        store(self, {"factor": factor})
        object.__setattr__(self, "_shape", shape)

    @property
    def batch_shape(self) -> tuple[int, ...]:  # noqa: D102 - documented on Light
        return self._shape

    @quiet_nonfinite
    def value(self, t: npt.ArrayLike) -> Any:  # noqa: D102
        return self.factor * self.light.value(t)

    @quiet_nonfinite
    def integral(self, t0: npt.ArrayLike, t1: npt.ArrayLike) -> Any:  # noqa: D102
        return self.factor * self.light.integral(t0, t1)

    # for a batch, the products broadcast to the batch shape
    def mean(self) -> Any:  # noqa: D102
        return self.factor * self.light.mean()

    def minimum(self) -> Any:  # noqa: D102
        return self.factor * self.light.minimum()

    def maximum(self) -> Any:  # noqa: D102
        return self.factor * self.light.maximum()

    @property
    def period_s(self) -> Any:  # noqa: D102
        if self._shape:
            return period_array(self.light.period_s, self._shape)
        return self.light.period_s

    def breakpoints(self, t_start: float, t_end: float) -> FloatArray:  # noqa: D102
        # the factor does not move the breakpoints; a batch of lights refuses
        return self.light.breakpoints(t_start, t_end)

    def to_dict(self) -> dict[str, Any]:  # noqa: D102
        return {"kind": self.kind, "light": self.light.to_dict(), "factor": plain(self.factor)}


@dataclass(frozen=True)
class Schedule(Light):
    """A light that follows other lights in successive time segments.

    Segment i runs from ``change_times_s[i - 1]`` to ``change_times_s[i]``; the first segment
    extends back to -inf and the last one on to +inf. A chart that is steady for 2 s and then
    flickers is ``Schedule([Constant(0.3), pwm], change_times_s=[2.0])``; an unlit stretch is
    ``Constant(0.0)``.

    ``mean`` is the long-run time average, that of the last segment; ``minimum`` and ``maximum``
    are over all segments.

    Parameters
    ----------
    lights : sequence of Light
        One light per segment, at least one; single lights (a batch is refused).
    change_times_s : sequence of float, s
        The times at which the light switches to the next segment, strictly increasing, finite,
        one fewer than ``lights``.
    """

    lights: tuple[Light, ...]
    change_times_s: tuple[float, ...] = ()

    kind = "schedule"

    def __post_init__(self) -> None:
        lights = check_lights(self.lights, "lights")
        if not lights:
            raise ParameterError("lights must hold at least one light, got none")
        for i, light in enumerate(lights):
            refuse_batch_light(f"lights[{i}]", light, "a schedule")
        times = tuple(
            check_finite(f"change_times_s[{i}]", v) for i, v in enumerate(self.change_times_s)
        )
        if len(times) != len(lights) - 1:
            raise ParameterError(
                f"change_times_s must hold one time fewer than lights ({len(lights) - 1}), "
                f"got {len(times)}"
            )
        for i in range(1, len(times)):
            if times[i] <= times[i - 1]:
                raise ParameterError(
                    f"change_times_s must be strictly increasing, got change_times_s[{i}] = "
                    f"{show(times[i])} after {show(times[i - 1])}"
                )
        object.__setattr__(self, "lights", lights)
        object.__setattr__(self, "change_times_s", times)

    def _edges(self) -> list[tuple[float, float]]:
        bounds = [-math.inf, *self.change_times_s, math.inf]
        return list(itertools.pairwise(bounds))

    @quiet_nonfinite
    def value(self, t: npt.ArrayLike) -> Any:  # noqa: D102
        t = as_time(t)
        out = np.full(t.shape, np.nan)
        for light, (lo, hi) in zip(self.lights, self._edges(), strict=True):
            sel = (t >= lo) & (t < hi)
            if np.any(sel):
                out[sel] = light.value(t[sel])
        return _scalar_or_array(out)

    @quiet_nonfinite
    def integral(self, t0: npt.ArrayLike, t1: npt.ArrayLike) -> Any:  # noqa: D102
        a, b = np.broadcast_arrays(as_time(t0, "t0"), as_time(t1, "t1"))
        total = np.zeros(a.shape)
        # Clipping both ends into each segment keeps the integral oriented and exact.
        for light, (lo, hi) in zip(self.lights, self._edges(), strict=True):
            ca, cb = np.clip(a, lo, hi), np.clip(b, lo, hi)
            part = np.asarray(light.integral(ca, cb), dtype=np.float64)
            total += np.where(ca == cb, 0.0, part)  # an empty piece adds exactly 0
        bad = ~(np.isfinite(a) & np.isfinite(b))
        if np.any(bad):
            total[bad] = np.nan
        return _scalar_or_array(total)

    def mean(self) -> float:  # noqa: D102
        return self.lights[-1].mean()

    def minimum(self) -> float:  # noqa: D102
        return min(x.minimum() for x in self.lights)

    def maximum(self) -> float:  # noqa: D102
        return max(x.maximum() for x in self.lights)

    @property
    def period_s(self) -> float | None:  # noqa: D102
        if len(self.lights) == 1:
            return self.lights[0].period_s
        return None

    def breakpoints(self, t_start: float, t_end: float) -> FloatArray:  # noqa: D102
        parts = [np.asarray([t for t in self.change_times_s if t_start <= t <= t_end])]
        for light, (lo, hi) in zip(self.lights, self._edges(), strict=True):
            a, b = max(lo, t_start), min(hi, t_end)
            if a <= b:
                parts.append(light.breakpoints(a, b))
        return np.unique(np.concatenate(parts))

    def to_dict(self) -> dict[str, Any]:  # noqa: D102
        return {
            "kind": self.kind,
            "lights": [x.to_dict() for x in self.lights],
            "change_times_s": list(self.change_times_s),
        }


@dataclass(frozen=True)
class Blink(Light):
    """A carrier light switched by a periodic on/off envelope: a turn signal, a hazard light.

    L(t) = carrier(t) while the envelope is on, 0 while it is off. The envelope is on for the
    fraction ``duty_cycle`` of each of its periods, starting at t = 0 for ``phase_deg = 0``.
    ``mean`` is the phase-averaged time average, duty_cycle x the carrier's mean.

    Parameters
    ----------
    carrier : Light
        The light seen while the envelope is on (often a PWM lamp); a single light (a batch is
        refused).
    frequency_hz : float
        Envelope frequency in Hz (turn signals: 1 to 2 Hz), > 0.
    duty_cycle : float
        Fraction of the envelope period that the light is on, in (0, 1).
    phase_deg : float
        Delay of the envelope in degrees of its period.

    The numbers are single values: arrays are refused with a ParameterError.
    """

    carrier: Light
    frequency_hz: float = 1.5
    duty_cycle: float = 0.5
    phase_deg: float = 0.0

    kind = "blink"

    def __post_init__(self) -> None:
        check_lights([self.carrier], "carrier")
        refuse_batch_light("carrier", self.carrier, "a blink envelope")
        for name in ("frequency_hz", "duty_cycle", "phase_deg"):
            single(name, getattr(self, name), "a blink envelope")
        object.__setattr__(self, "frequency_hz", check_positive("frequency_hz", self.frequency_hz))
        object.__setattr__(
            self, "duty_cycle", check_interval("duty_cycle", self.duty_cycle, 0.0, 1.0)
        )
        object.__setattr__(self, "phase_deg", check_finite("phase_deg", self.phase_deg))

    def _cycle(self, t: FloatArray) -> FloatArray:
        return t * self.frequency_hz - self.phase_deg / 360.0

    @quiet_nonfinite
    def value(self, t: npt.ArrayLike) -> Any:  # noqa: D102
        t = as_time(t)
        u = self._cycle(t)
        on = (u - np.floor(u)) < self.duty_cycle
        out = np.where(on, self.carrier.value(t), 0.0)
        return _scalar_or_array(np.where(np.isfinite(t), out, np.nan))

    @quiet_nonfinite
    def integral(self, t0: npt.ArrayLike, t1: npt.ArrayLike) -> Any:  # noqa: D102
        a, b = np.broadcast_arrays(as_time(t0, "t0"), as_time(t1, "t1"))
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        finite = np.isfinite(lo) & np.isfinite(hi)
        lo = np.where(finite, lo, 0.0)
        hi = np.where(finite, hi, 0.0)
        m0 = np.floor(self._cycle(lo))
        m1 = np.floor(self._cycle(hi))
        n_cycles = int(np.max(m1 - m0)) + 1 if lo.size else 0
        total = np.zeros(a.shape)
        fb, pb, d = self.frequency_hz, self.phase_deg / 360.0, self.duty_cycle
        # Sum over the envelope cycles each window touches: windows are exposures (ms) and
        # envelope periods are ~0.7 s, so this loop runs once or twice.
        for j in range(n_cycles):
            m = m0 + j
            s, e = (m + pb) / fb, (m + pb + d) / fb
            ca, cb = np.clip(lo, s, e), np.clip(hi, s, e)
            part = np.asarray(self.carrier.integral(ca, cb), dtype=np.float64)
            total += np.where(ca < cb, part, 0.0)
        total = np.where(b < a, -total, total)
        return _scalar_or_array(np.where(finite, total, np.nan))

    def mean(self) -> float:  # noqa: D102
        return self.duty_cycle * self.carrier.mean()

    def minimum(self) -> float:  # noqa: D102
        return 0.0

    def maximum(self) -> float:  # noqa: D102
        return self.carrier.maximum()

    @property
    def period_s(self) -> float | None:  # noqa: D102
        if self.carrier.maximum() == self.carrier.minimum():
            return 1.0 / self.frequency_hz
        return None

    def breakpoints(self, t_start: float, t_end: float) -> FloatArray:  # noqa: D102
        fb, pb = self.frequency_hz, self.phase_deg / 360.0
        m = np.arange(math.floor(t_start * fb - pb) - 1, math.ceil(t_end * fb - pb) + 1)
        edges = np.concatenate([(m + pb) / fb, (m + pb + self.duty_cycle) / fb])
        edges = edges[(edges >= t_start) & (edges <= t_end)]
        return np.unique(np.concatenate([edges, self.carrier.breakpoints(t_start, t_end)]))

    def to_dict(self) -> dict[str, Any]:  # noqa: D102
        return {
            "kind": self.kind,
            "carrier": self.carrier.to_dict(),
            "frequency_hz": self.frequency_hz,
            "duty_cycle": self.duty_cycle,
            "phase_deg": self.phase_deg,
        }
