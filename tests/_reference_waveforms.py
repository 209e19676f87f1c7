"""Independent reference waveforms for the light-model tests.

Every waveform here is written straight from ``docs/design.md``, "Light models" and
``docs/design.md``, "Conventions" with plain Python :mod:`math`; nothing calls into
``flickervideo``, so a mistake in the package's closed forms cannot be copied into the reference:

- L(t) = offset + contrast * w(u), u = frac(f t - phase_deg / 360) (``docs/design.md``,
  "Conventions");
- PWM step / linear / rc edges (``docs/design.md``, "PWM"); the RC steady-state levels v0, vD are
  not taken from a closed form but found by iterating the one-period map of the first-order low-pass
  until it stops changing;
- rectified AC: theta = 2 pi (f t - phase / 360), full wave |sin theta|, half wave
  max(sin theta, 0), leading dimming zeroes the first fraction c of each half cycle, trailing the
  last fraction c;
- tabulated: linear interpolation through the samples of one cycle, wrapping linearly to the
  first sample when the cycle is longer than the samples' span;
- constant, sum, scaled, schedule (segment i on [change[i-1], change[i])), blink (carrier while
  frac(f_b t - phase_b / 360) < duty, else 0).

Each reference object gives ``level(t)`` (a float) and ``kinks(t0, t1)``: the times in [t0, t1]
where L jumps, has a kink or changes monotonicity, derived here from the definitions above.
:func:`quad_integral` integrates ``level`` with scipy's adaptive Gauss-Kronrod quadrature
(``scipy.integrate.quad``) piecewise between the kinks, which is the brute-force integral the
package's closed forms are checked against.

:data:`CASES` holds the light specifications (the plain-data form ``{"kind": ..., ...}`` of
``docs/design.md``, "Light models") used across the test files; :func:`reference` builds the
reference of one.
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from scipy import integrate

__all__ = [
    "CASES",
    "ACRef",
    "BlinkRef",
    "ConstantRef",
    "PWMRef",
    "Ref",
    "ScaledRef",
    "ScheduleRef",
    "SumRef",
    "TabulatedRef",
    "quad_integral",
    "rc_steady_state",
    "reference",
    "time_scale",
]


def _frac(x: float) -> float:
    """x - floor(x) in [0, 1)."""
    u = x - math.floor(x)
    return 0.0 if u >= 1.0 else u


def _cycle_times(f: float, p: float, unit_points: Sequence[float], t0: float, t1: float):
    """Times t = (n + p + b) / f in [t0, t1] for the unit positions b of every cycle n."""
    n_lo = math.floor(min(t0, t1) * f - p) - 1
    n_hi = math.ceil(max(t0, t1) * f - p) + 1
    out = []
    for n in range(n_lo, n_hi + 1):
        for b in unit_points:
            t = (n + p + b) / f
            if t0 <= t <= t1:
                out.append(t)
    return out


class Ref:
    """A reference light: ``level(t)`` and ``kinks(t0, t1)``."""

    period: float | None = None

    def level(self, t: float) -> float:
        raise NotImplementedError

    def kinks(self, t0: float, t1: float) -> list[float]:
        return []

    def jumps(self, t0: float, t1: float) -> list[float]:
        """Times where L may be discontinuous (a subset of kinks; default: all kinks)."""
        return self.kinks(t0, t1)

    def quad_points(self, t0: float, t1: float) -> list[float]:
        """Where quadrature should split [t0, t1]: the kinks plus points that resolve any
        boundary layer (default: the kinks)."""
        return self.kinks(t0, t1)


class ConstantRef(Ref):
    def __init__(self, level: float):
        self.value = float(level)

    def level(self, t: float) -> float:
        return self.value


def rc_steady_state(duty_cycle: float, tau_u: float) -> tuple[float, float]:
    """Return (v0, vD) of the periodic steady state of the RC low-pass of a PWM drive.

    Starts from v = 0 and applies the one-period map of dv/du = (drive - v) / tau_u (u in
    periods: drive 1 for u in [0, D), 0 for u in [D, 1)) until the level at u = 0 stops changing.
    The exact solution over one constant-drive stretch of length s is
    v_end = drive + (v_start - drive) exp(-s / tau_u).
    """
    d = duty_cycle
    decay_on = math.exp(-d / tau_u)
    decay_off = math.exp(-(1.0 - d) / tau_u)
    v0 = 0.0
    for _ in range(1_000_000):
        vd = 1.0 + (v0 - 1.0) * decay_on  # charge towards 1 during the on-part
        new_v0 = vd * decay_off  # discharge towards 0 during the off-part
        if abs(new_v0 - v0) <= 1e-17:
            v0 = new_v0
            break
        v0 = new_v0
    else:  # pragma: no cover - the map is a contraction
        raise RuntimeError("RC steady state did not converge")
    vd = 1.0 + (v0 - 1.0) * decay_on
    return v0, vd


class PWMRef(Ref):
    """``docs/design.md``, "PWM": drive on for u in [0, D); step, linear or rc edge."""

    def __init__(
        self,
        frequency_hz: float,
        duty_cycle: float,
        edge: str = "step",
        hlc: float = 0.0,
        offset: float = 0.0,
        contrast: float = 1.0,
        phase_deg: float = 0.0,
    ):
        self.f = float(frequency_hz)
        self.d = float(duty_cycle)
        self.h = float(hlc)
        self.edge = edge if self.h > 0 else "step"  # hlc = 0 is the step for every edge
        self.offset = float(offset)
        self.contrast = float(contrast)
        self.p = float(phase_deg) / 360.0
        self.period = 1.0 / self.f
        if self.edge == "rc":
            self.tau_u = self.h / math.log(2.0)  # tau f, tau = H / (ln 2 f)
            self.v0, self.vd = rc_steady_state(self.d, self.tau_u)

    def unit(self, u: float) -> float:
        d, h2 = self.d, 2.0 * self.h
        if self.edge == "step":
            return 1.0 if u < d else 0.0
        if self.edge == "linear":
            if u < h2:
                return u / h2
            if u < d:
                return 1.0
            if u < d + h2:
                return 1.0 - (u - d) / h2
            return 0.0
        if u < d:
            return 1.0 - (1.0 - self.v0) * math.exp(-u / self.tau_u)
        return self.vd * math.exp(-(u - d) / self.tau_u)

    def level(self, t: float) -> float:
        return self.offset + self.contrast * self.unit(_frac(self.f * t - self.p))

    def _unit_kinks(self) -> list[float]:
        if self.edge == "linear":
            return [0.0, 2.0 * self.h, self.d, self.d + 2.0 * self.h]
        return [0.0, self.d]

    def kinks(self, t0: float, t1: float) -> list[float]:
        return _cycle_times(self.f, self.p, self._unit_kinks(), t0, t1)

    def jumps(self, t0: float, t1: float) -> list[float]:
        if self.edge == "step":
            return self.kinks(t0, t1)
        return []

    def quad_points(self, t0: float, t1: float) -> list[float]:
        if self.edge != "rc":
            return self.kinks(t0, t1)
        # the exponentials after each edge can be far narrower than the period (tau_u = 1e-6):
        # split at 1/4, 1, 4, 16, 64 time constants after every edge so quad sees them
        tau = self.tau_u
        offsets = [0.0] + [m * tau for m in (0.25, 1.0, 4.0, 16.0, 64.0)]
        unit = [
            b + o
            for b in (0.0, self.d)
            for o in offsets
            if o == 0.0 or o < (self.d if b == 0.0 else 1.0 - self.d)
        ]
        return sorted(_cycle_times(self.f, self.p, unit, t0, t1))


class ACRef(Ref):
    """``docs/design.md``, "Rectified AC": theta = 2 pi (f t - phase / 360), phase-cut dimming per
    half cycle."""

    def __init__(
        self,
        mains_hz: float,
        rectification: str = "full",
        dimming: str = "none",
        dimming_cycle: float = 0.0,
        offset: float = 0.0,
        contrast: float = 1.0,
        phase_deg: float = 0.0,
    ):
        self.f = float(mains_hz)
        self.rect = rectification
        self.dimming = dimming
        self.c = float(dimming_cycle)
        self.offset = float(offset)
        self.contrast = float(contrast)
        self.p = float(phase_deg) / 360.0
        # full wave repeats every half mains cycle, half wave every mains cycle
        self.period = 1.0 / (2.0 * self.f) if rectification == "full" else 1.0 / self.f
        # conducting part of a half cycle, as a fraction v of the half cycle
        self.v_on = self.c if dimming == "leading" else 0.0
        self.v_off = 1.0 - self.c if dimming == "trailing" else 1.0

    def level(self, t: float) -> float:
        x = self.f * t - self.p  # mains cycles
        theta = 2.0 * math.pi * x
        s = math.sin(theta)
        w = abs(s) if self.rect == "full" else max(s, 0.0)
        v = _frac(2.0 * x)  # position within the half cycle
        if not (self.v_on <= v < self.v_off):
            w = 0.0
        return self.offset + self.contrast * w

    def kinks(self, t0: float, t1: float) -> list[float]:
        # positions within one half cycle (v in [0, 1)): the zero crossing, the cuts, and the
        # peak of sin at v = 1/2 when it lies inside the conducting part
        v_points = {0.0, self.v_on, self.v_off % 1.0}
        if self.v_on < 0.5 < self.v_off:
            v_points.add(0.5)
        if self.rect == "full":
            cycle_points = sorted({v / 2.0 for v in v_points} | {(1.0 + v) / 2.0 for v in v_points})
        else:  # only the first (positive) half cycle conducts; the second is 0 throughout
            cycle_points = sorted({v / 2.0 for v in v_points} | {0.5})
        return _cycle_times(self.f, self.p, cycle_points, t0, t1)

    def jumps(self, t0: float, t1: float) -> list[float]:
        return self.kinks(t0, t1) if self.c > 0 else []


class TabulatedRef(Ref):
    """``docs/design.md``, "Constant, tabulated and combined lights": piecewise linear through the
    samples of one cycle."""

    def __init__(
        self,
        time_s: Sequence[float],
        level: Sequence[float],
        cycle_s: float | None = None,
        frequency_hz: float | None = None,
        offset: float = 0.0,
        contrast: float = 1.0,
        phase_deg: float = 0.0,
    ):
        ts = [float(v) for v in time_s]
        ys = [float(v) for v in level]
        span = ts[-1] - ts[0]
        cycle = span if cycle_s is None else float(cycle_s)
        self.f = 1.0 / cycle if frequency_hz is None else float(frequency_hz)
        self.xs = [(t - ts[0]) / cycle for t in ts]
        self.ys = ys
        if self.xs[-1] < 1.0 - 1e-12:  # a longer cycle wraps linearly to the first sample
            self.xs.append(1.0)
            self.ys.append(ys[0])
        self.xs[-1] = 1.0
        self.offset = float(offset)
        self.contrast = float(contrast)
        self.p = float(phase_deg) / 360.0
        self.period = 1.0 / self.f

    def unit(self, u: float) -> float:
        i = bisect.bisect_right(self.xs, u) - 1
        i = min(max(i, 0), len(self.xs) - 2)
        x0, x1 = self.xs[i], self.xs[i + 1]
        y0, y1 = self.ys[i], self.ys[i + 1]
        return y0 + (y1 - y0) * (u - x0) / (x1 - x0)

    def level(self, t: float) -> float:
        return self.offset + self.contrast * self.unit(_frac(self.f * t - self.p))

    def kinks(self, t0: float, t1: float) -> list[float]:
        return _cycle_times(self.f, self.p, self.xs[:-1], t0, t1)

    def jumps(self, t0: float, t1: float) -> list[float]:
        if self.ys[-1] != self.ys[0]:
            return _cycle_times(self.f, self.p, [0.0], t0, t1)
        return []


class SumRef(Ref):
    def __init__(self, parts: Sequence[Ref]):
        self.parts = list(parts)

    def level(self, t: float) -> float:
        return math.fsum(p.level(t) for p in self.parts)

    def kinks(self, t0: float, t1: float) -> list[float]:
        return sorted({k for p in self.parts for k in p.kinks(t0, t1)})

    def jumps(self, t0: float, t1: float) -> list[float]:
        return sorted({k for p in self.parts for k in p.jumps(t0, t1)})

    def quad_points(self, t0: float, t1: float) -> list[float]:
        return sorted({k for p in self.parts for k in p.quad_points(t0, t1)})


class ScaledRef(Ref):
    def __init__(self, part: Ref, factor: float):
        self.part = part
        self.factor = float(factor)
        self.period = part.period

    def level(self, t: float) -> float:
        return self.factor * self.part.level(t)

    def kinks(self, t0: float, t1: float) -> list[float]:
        return self.part.kinks(t0, t1)

    def jumps(self, t0: float, t1: float) -> list[float]:
        return self.part.jumps(t0, t1)

    def quad_points(self, t0: float, t1: float) -> list[float]:
        return self.part.quad_points(t0, t1)


class ScheduleRef(Ref):
    """Segment i holds on [change[i-1], change[i]); the first and last ones are unbounded."""

    def __init__(self, parts: Sequence[Ref], change_times_s: Sequence[float]):
        self.parts = list(parts)
        self.changes = [float(c) for c in change_times_s]

    def level(self, t: float) -> float:
        return self.parts[bisect.bisect_right(self.changes, t)].level(t)

    def _segments(self):
        bounds = [-math.inf, *self.changes, math.inf]
        return zip(self.parts, bounds[:-1], bounds[1:], strict=True)

    def _collect(self, method: str, t0: float, t1: float) -> list[float]:
        out = {c for c in self.changes if t0 <= c <= t1}
        for part, lo, hi in self._segments():
            a, b = max(lo, t0), min(hi, t1)
            if a <= b:
                out.update(getattr(part, method)(a, b))
        return sorted(out)

    def kinks(self, t0: float, t1: float) -> list[float]:
        return self._collect("kinks", t0, t1)

    def jumps(self, t0: float, t1: float) -> list[float]:
        return self._collect("jumps", t0, t1)

    def quad_points(self, t0: float, t1: float) -> list[float]:
        return self._collect("quad_points", t0, t1)


class BlinkRef(Ref):
    """The carrier while frac(f t - phase / 360) < duty, 0 otherwise."""

    def __init__(
        self,
        carrier: Ref,
        frequency_hz: float = 1.5,
        duty_cycle: float = 0.5,
        phase_deg: float = 0.0,
    ):
        self.carrier = carrier
        self.f = float(frequency_hz)
        self.d = float(duty_cycle)
        self.p = float(phase_deg) / 360.0

    def level(self, t: float) -> float:
        return self.carrier.level(t) if _frac(self.f * t - self.p) < self.d else 0.0

    def kinks(self, t0: float, t1: float) -> list[float]:
        edges = _cycle_times(self.f, self.p, [0.0, self.d], t0, t1)
        return sorted(set(edges) | set(self.carrier.kinks(t0, t1)))

    def jumps(self, t0: float, t1: float) -> list[float]:
        edges = _cycle_times(self.f, self.p, [0.0, self.d], t0, t1)
        return sorted(set(edges) | set(self.carrier.jumps(t0, t1)))

    def quad_points(self, t0: float, t1: float) -> list[float]:
        edges = _cycle_times(self.f, self.p, [0.0, self.d], t0, t1)
        return sorted(set(edges) | set(self.carrier.quad_points(t0, t1)))


_SIMPLE: dict[str, Callable[..., Ref]] = {
    "pwm": PWMRef,
    "ac": ACRef,
    "constant": ConstantRef,
    "tabulated": TabulatedRef,
}


def reference(spec: Mapping[str, Any]) -> Ref:
    """Build the reference of a light specification ``{"kind": ..., **parameters}``."""
    params = {k: v for k, v in spec.items() if k != "kind"}
    kind = spec["kind"]
    if kind in _SIMPLE:
        return _SIMPLE[kind](**params)
    if kind == "sum":
        return SumRef([reference(s) for s in params["lights"]])
    if kind == "scaled":
        return ScaledRef(reference(params["light"]), params.get("factor", 1.0))
    if kind == "schedule":
        return ScheduleRef(
            [reference(s) for s in params["lights"]], params.get("change_times_s", ())
        )
    if kind == "blink":
        carrier = reference(params.pop("carrier"))
        return BlinkRef(carrier, **params)
    raise KeyError(kind)


def time_scale(ref: Ref) -> float:
    """The shortest period among the parts of ``ref`` (0.01 s for a light with none)."""
    if isinstance(ref, (SumRef, ScheduleRef)):
        return min(time_scale(p) for p in ref.parts)
    if isinstance(ref, ScaledRef):
        return time_scale(ref.part)
    if isinstance(ref, BlinkRef):
        return min(time_scale(ref.carrier), 1.0 / ref.f)
    return ref.period if ref.period is not None else 0.01


def quad_integral(ref: Ref, t0: float, t1: float) -> tuple[float, float]:
    """Return (integral of ref.level over [t0, t1], quad's error estimate), oriented.

    Adaptive quadrature (``scipy.integrate.quad``) on each piece between consecutive kinks,
    where the level is smooth, so no piece straddles a jump; RC edges are split further at a few
    time constants so that a narrow exponential cannot fall between quad's nodes.
    """
    if t1 < t0:
        value, err = quad_integral(ref, t1, t0)
        return -value, err
    points = [t0, *(k for k in ref.quad_points(t0, t1) if t0 < k < t1), t1]
    values, errors = [], []
    for a, b in itertools.pairwise(points):
        if b <= a:
            continue
        w = b - a
        if w <= 1e-10 * (1.0 + abs(a) + abs(b)):
            # A sliver between two nearly coincident kinks: the kink times carry rounding of
            # eps |t|, so a jump may sit at either end. The midpoint rule is exact to w x (the
            # level's variation), which the interior samples estimate.
            mid = ref.level(a + 0.5 * w)
            spread = abs(ref.level(a + 0.01 * w) - ref.level(b - 0.01 * w))
            values.append(mid * w)
            errors.append(spread * w + 1e-16 * abs(mid) * w)
            continue
        v, e = integrate.quad(ref.level, a, b, epsabs=1e-15, epsrel=1e-13, limit=200)
        values.append(v)
        errors.append(e)
    return math.fsum(values), math.fsum(errors)


def _pwm(**kw: Any) -> dict[str, Any]:
    return {"kind": "pwm", **kw}


def _ac(**kw: Any) -> dict[str, Any]:
    return {"kind": "ac", **kw}


#: Light specifications covering every kind, edge, rectification and dimming mode, with nonzero
#: phase, offset and contrast, and the boundary cases 2 H = D, D + 2 H = 1, hlc = 0.
CASES: dict[str, dict[str, Any]] = {
    "pwm_step_90": _pwm(frequency_hz=90.0, duty_cycle=0.1),
    "pwm_step_1k_offset_phase": _pwm(
        frequency_hz=1000.0, duty_cycle=0.5, offset=0.2, contrast=3.0, phase_deg=37.0
    ),
    "pwm_linear": _pwm(
        frequency_hz=120.0, duty_cycle=0.3, edge="linear", hlc=0.05, phase_deg=-100.0
    ),
    "pwm_linear_full_fall": _pwm(frequency_hz=60.0, duty_cycle=0.7, edge="linear", hlc=0.15),
    "pwm_linear_full_rise": _pwm(
        frequency_hz=250.0, duty_cycle=0.2, edge="linear", hlc=0.1, offset=0.5, contrast=0.25
    ),
    "pwm_rc": _pwm(frequency_hz=90.0, duty_cycle=0.25, edge="rc", hlc=0.1),
    "pwm_rc_slow": _pwm(
        frequency_hz=400.0,
        duty_cycle=0.8,
        edge="rc",
        hlc=0.5,
        offset=0.1,
        contrast=2.0,
        phase_deg=200.0,
    ),
    "pwm_rc_fast_edge": _pwm(frequency_hz=50.0, duty_cycle=0.5, edge="rc", hlc=0.01, phase_deg=5.0),
    "pwm_rc_hlc0": _pwm(frequency_hz=75.0, duty_cycle=0.4, edge="rc", hlc=0.0),
    "pwm_linear_hlc0": _pwm(frequency_hz=75.0, duty_cycle=0.6, edge="linear", hlc=0.0),
    "ac_full": _ac(mains_hz=50.0),
    "ac_half_phase": _ac(mains_hz=60.0, rectification="half", phase_deg=30.0),
    "ac_full_leading": _ac(mains_hz=50.0, dimming="leading", dimming_cycle=0.3, offset=0.1),
    "ac_full_trailing": _ac(
        mains_hz=60.0, dimming="trailing", dimming_cycle=0.6, contrast=2.0, phase_deg=45.0
    ),
    "ac_full_leading_half": _ac(mains_hz=50.0, dimming="leading", dimming_cycle=0.5),
    "ac_half_leading": _ac(
        mains_hz=50.0, rectification="half", dimming="leading", dimming_cycle=0.7, phase_deg=-60.0
    ),
    "ac_half_trailing": _ac(
        mains_hz=60.0, rectification="half", dimming="trailing", dimming_cycle=0.25, offset=0.3
    ),
    "tab_closed": {
        "kind": "tabulated",
        "time_s": [0.0, 0.002, 0.005, 0.01],
        "level": [0.1, 1.0, 0.4, 0.1],
    },
    "tab_wrap_jump_phase": {
        "kind": "tabulated",
        "time_s": [0.001, 0.003, 0.004, 0.008],
        "level": [0.0, 2.0, 2.0, 0.5],
        "cycle_s": 0.012,
        "phase_deg": 123.0,
    },
    "tab_rescaled": {
        "kind": "tabulated",
        "time_s": [0.0, 0.25, 0.5, 0.75, 1.0],
        "level": [0.0, 1.0, 0.2, 0.9, 0.3],
        "frequency_hz": 140.0,
        "offset": 0.05,
        "contrast": 1.5,
        "phase_deg": -20.0,
    },
    "constant": {"kind": "constant", "level": 0.7},
    "sum_ambient_pwm": {
        "kind": "sum",
        "lights": [{"kind": "constant", "level": 0.2}, _pwm(frequency_hz=90.0, duty_cycle=0.3)],
    },
    "sum_pwm_ac": {
        "kind": "sum",
        "lights": [
            _pwm(frequency_hz=90.0, duty_cycle=0.3, edge="rc", hlc=0.05),
            _ac(mains_hz=50.0, dimming="trailing", dimming_cycle=0.2),
        ],
    },
    "scaled_ac": {"kind": "scaled", "light": _ac(mains_hz=60.0, phase_deg=10.0), "factor": 0.5},
    "schedule": {
        "kind": "schedule",
        "lights": [
            {"kind": "constant", "level": 0.0},
            {"kind": "constant", "level": 0.3},
            _pwm(frequency_hz=90.0, duty_cycle=0.2, edge="linear", hlc=0.05),
            _ac(mains_hz=50.0, rectification="half"),
        ],
        "change_times_s": [-0.5, 0.2, 0.7],
    },
    "blink_pwm": {
        "kind": "blink",
        "carrier": _pwm(frequency_hz=90.0, duty_cycle=0.4, offset=0.1),
        "frequency_hz": 1.5,
        "duty_cycle": 0.5,
        "phase_deg": 30.0,
    },
    "blink_constant": {
        "kind": "blink",
        "carrier": {"kind": "constant", "level": 1.0},
        "frequency_hz": 2.0,
        "duty_cycle": 0.3,
    },
    "nested": {
        "kind": "sum",
        "lights": [
            {
                "kind": "blink",
                "carrier": {
                    "kind": "sum",
                    "lights": [
                        {"kind": "constant", "level": 0.05},
                        _pwm(frequency_hz=60.0, duty_cycle=0.5, edge="rc", hlc=0.2),
                    ],
                },
                "frequency_hz": 1.2,
                "duty_cycle": 0.6,
            },
            {
                "kind": "scaled",
                "light": {
                    "kind": "schedule",
                    "lights": [_ac(mains_hz=50.0), {"kind": "constant", "level": 1.0}],
                    "change_times_s": [0.4],
                },
                "factor": 2.0,
            },
        ],
    },
}
