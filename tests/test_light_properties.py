"""Property tests (hypothesis) of the identities every exact integral obeys.

- additivity: int_a^b + int_b^c = int_a^c (any order of a, b, c);
- orientation: integral(t1, t0) == -integral(t0, t1), exactly (the closed forms are antisymmetric
  in floating point: every step is a difference or a negation);
- whole periods: int_{t0}^{t0 + kT} L = k T mean() (``docs/design.md``, "Light models": eq. 4);
- periodicity: shifting a window by whole periods keeps its integral, and the level;
- phase: L with phase phi at t equals L with phase 0 at t - phi / (360 f) (``docs/design.md``,
  "Conventions");
- hlc -> 0: linear and rc edges approach the step within O(hlc) (``docs/design.md``, "PWM": hlc = 0
  is the step);
- random lights against the independent quadrature of ``_reference_waveforms``.

Absolute tolerances scale with 1e-12 x (offset + contrast) x (1 + sum |t|) s: float64 rounding of
f t moves each window end by about eps |t|, and eps = 2.2e-16, so this is ~500 eps per end.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from _reference_waveforms import quad_integral, reference
from hypothesis import given, settings
from hypothesis import strategies as st

from flickervideo.light import PWM, Blink, Constant, RectifiedAC, Scaled, Schedule, Sum, Tabulated

FAST = settings(max_examples=150, deadline=None)

times = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)
levels = st.floats(0.0, 3.0, allow_nan=False)
phases = st.floats(-720.0, 720.0, allow_nan=False)


@st.composite
def pwms(draw, edges=("step", "linear", "rc")):
    f = draw(st.floats(1.0, 2000.0))
    d = draw(st.floats(0.01, 0.99))
    edge = draw(st.sampled_from(edges))
    # hlc is 0 or at least 1e-9 of the period: subnormal hlc is tested on its own
    # (test_light_errors::test_subnormal_hlc_is_quiet)
    if edge == "step":
        h = 0.0
    elif edge == "linear":  # 2 H <= min(D, 1 - D), computed as the model checks it
        h = draw(st.one_of(st.just(0.0), st.floats(1e-9, 1.0))) * (min(d, 1 - d) / 2)
    else:
        h = draw(st.one_of(st.just(0.0), st.floats(1e-9, 2.0)))
    return PWM(
        frequency_hz=f,
        duty_cycle=d,
        edge=edge,
        hlc=h,
        offset=draw(levels),
        contrast=draw(levels),
        phase_deg=draw(phases),
    )


@st.composite
def acs(draw):
    dimming = draw(st.sampled_from(("none", "leading", "trailing")))
    c = 0.0 if dimming == "none" else draw(st.floats(0.0, 0.99))
    return RectifiedAC(
        mains_hz=draw(st.floats(1.0, 500.0)),
        rectification=draw(st.sampled_from(("full", "half"))),
        dimming=dimming,
        dimming_cycle=c,
        offset=draw(levels),
        contrast=draw(levels),
        phase_deg=draw(phases),
    )


@st.composite
def tabulateds(draw):
    n = draw(st.integers(2, 7))
    steps = draw(st.lists(st.floats(1e-3, 1.0), min_size=n - 1, max_size=n - 1))
    t = np.concatenate([[draw(st.floats(-1.0, 1.0))], steps]).cumsum()
    y = draw(st.lists(st.floats(0.0, 5.0), min_size=n, max_size=n))
    span = t[-1] - t[0]
    cycle = draw(st.one_of(st.none(), st.floats(1.0, 2.0).map(lambda k: k * span)))
    freq = draw(st.one_of(st.none(), st.floats(1.0, 2000.0)))
    return Tabulated(
        time_s=tuple(t),
        level=tuple(y),
        cycle_s=cycle,
        frequency_hz=freq,
        offset=draw(levels),
        contrast=draw(levels),
        phase_deg=draw(phases),
    )


periodic = st.one_of(pwms(), acs(), tabulateds())


@st.composite
def composites(draw):
    kind = draw(st.sampled_from(("sum", "scaled", "schedule", "blink", "constant")))
    if kind == "constant":
        return Constant(draw(levels))
    if kind == "sum":
        return Sum(tuple(draw(st.lists(periodic, min_size=1, max_size=3))))
    if kind == "scaled":
        return Scaled(draw(periodic), factor=draw(levels))
    if kind == "schedule":
        parts = draw(st.lists(periodic, min_size=1, max_size=4))
        changes = sorted(draw(st.sets(times, min_size=len(parts) - 1, max_size=len(parts) - 1)))
        return Schedule(tuple(parts), change_times_s=tuple(changes))
    return Blink(
        draw(periodic),
        frequency_hz=draw(st.floats(0.5, 5.0)),
        duty_cycle=draw(st.floats(0.01, 0.99)),
        phase_deg=draw(phases),
    )


any_light = st.one_of(periodic, composites())


def _scale(light) -> float:
    """offset + contrast of a periodic light, or its maximum: the level scale for tolerances."""
    if hasattr(light, "contrast"):
        return max(light.offset + light.contrast, 1e-300)
    return max(light.maximum(), 1e-300)


def _atol(light, *ts) -> float:
    return 1e-12 * _scale(light) * (1 + sum(abs(t) for t in ts))


@FAST
@given(any_light, times, times, times)
def test_additivity(light, a, b, c):
    """int_a^b + int_b^c = int_a^c, for any order of a, b, c (the integral is oriented)."""
    lhs = float(light.integral(a, b)) + float(light.integral(b, c))
    rhs = float(light.integral(a, c))
    assert lhs == pytest.approx(rhs, rel=1e-12, abs=_atol(light, a, b, c))


@FAST
@given(any_light, times, times)
def test_orientation_is_exact(light, t0, t1):
    assert light.integral(t1, t0) == -light.integral(t0, t1)
    assert light.integral(t0, t0) == 0.0


@FAST
@given(periodic, times, st.integers(0, 500))
def test_whole_periods_give_mean_times_duration(light, t0, k):
    """``docs/design.md``, "Light models" (eq. 4): k whole periods integrate to k T mean(), wherever
    they start."""
    T = light.period_s
    t1 = t0 + k * T
    assert float(light.integral(t0, t1)) == pytest.approx(
        (t1 - t0) * light.mean(), rel=1e-11, abs=_atol(light, t0, t1)
    )


@FAST
@given(periodic, times, st.floats(0.0, 0.2), st.integers(-300, 300))
def test_periodicity(light, t0, dur, k):
    """Shifting a window by k periods keeps its integral; values repeat away from jumps."""
    T = light.period_s
    t1 = t0 + dur
    shift = k * T
    assert float(light.integral(t0 + shift, t1 + shift)) == pytest.approx(
        float(light.integral(t0, t1)), rel=1e-10, abs=_atol(light, t0, t1, shift)
    )
    # away from kinks: a ramp of width 1e-9 periods turns eps |f t| of phase into 1e-7 of level
    ref = reference(light.to_dict())
    if not ref.kinks(t0 - 1e-6 * T, t0 + 1e-6 * T):
        assert float(light.value(t0 + shift)) == pytest.approx(
            float(light.value(t0)), rel=1e-8, abs=1e-8 * _scale(light)
        )


def _fundamental_unit_hz(light) -> float:
    """The f of the phase convention (``docs/design.md``, "Conventions"): the PWM or table
    frequency, the mains frequency."""
    if isinstance(light, RectifiedAC):
        return light.mains_hz
    return 1.0 / light.period_s


@FAST
@given(periodic, phases, times, st.floats(0.0, 0.1))
def test_phase_shift_translates(light, phi, t0, dur):
    """L_phi(t) = L_0(t - phi / (360 f)): u = frac(f t - phase / 360), ``docs/design.md``,
    "Conventions"."""
    f = _fundamental_unit_hz(light)
    base = dataclasses.replace(light, phase_deg=0.0)
    shifted = dataclasses.replace(light, phase_deg=phi)
    delay = phi / (360.0 * f)
    t1 = t0 + dur
    assert float(shifted.integral(t0, t1)) == pytest.approx(
        float(base.integral(t0 - delay, t1 - delay)), rel=1e-10, abs=_atol(light, t0, t1, delay)
    )
    ref = reference(shifted.to_dict())
    eps_t = 1e-6 * light.period_s  # away from kinks, as in test_periodicity
    if not ref.kinks(t0 - eps_t, t0 + eps_t):
        assert float(shifted.value(t0)) == pytest.approx(
            float(base.value(t0 - delay)), rel=1e-8, abs=1e-8 * _scale(light)
        )


@FAST
@given(pwms(edges=("linear", "rc")), st.floats(1e-12, 1e-3), times, st.floats(0.0, 0.05))
def test_small_hlc_approaches_step(light, frac, t0, dur):
    """|int L_H - int L_step| <= contrast tau_u / f with tau_u = H / ln 2 (rc) or H (linear).

    Bound: the running difference int_0^t (w_H - w_step) is periodic and stays within a band
    of width tau_u / f (rc: the charging deficit (1 - v0) tau_u (1 - e^(-D/tau_u)) <= tau_u;
    linear: each ramp is off the step by at most H of area), so any window differs by at most that.
    """
    d = light.duty_cycle
    h = frac * (min(d, 1 - d) / 2)
    small = dataclasses.replace(light, hlc=h)
    step = dataclasses.replace(light, edge="step", hlc=0.0)
    t1 = t0 + dur
    bound = light.contrast * (h / math.log(2.0)) / light.frequency_hz
    diff = abs(float(small.integral(t0, t1)) - float(step.integral(t0, t1)))
    assert diff <= bound * (1 + 1e-9) + _atol(light, t0, t1)


@settings(max_examples=120, deadline=None)
@given(periodic, times, st.floats(0.0, 3.0))
def test_random_lights_match_quadrature(light, t0, n_periods):
    """Random PWM/AC/tabulated parameters against the independent piecewise quadrature."""
    t1 = t0 + n_periods * light.period_s
    want, err = quad_integral(reference(light.to_dict()), t0, t1)
    got = float(light.integral(t0, t1))
    assert abs(got - want) <= 1e-10 * abs(want) + _atol(light, t0, t1) + 10 * err


@settings(max_examples=60, deadline=None)
@given(composites(), times, st.floats(0.0, 1.0))
def test_random_composites_match_quadrature(light, t0, dur):
    """Random sums, scaled lights, schedules and blinks against the piecewise quadrature."""
    t1 = t0 + dur
    ref = reference(light.to_dict())
    if len(ref.kinks(t0, t1)) > 3000:  # keep the brute force cheap
        t1 = t0 + dur / 100
    want, err = quad_integral(ref, t0, t1)
    got = float(light.integral(t0, t1))
    assert abs(got - want) <= 1e-10 * abs(want) + _atol(light, t0, t1) * 10 + 10 * err
