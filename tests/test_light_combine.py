"""Sums, scaled lights, schedules, blink envelopes and constants.

Expected numbers: closed forms (stated per test) or the piecewise quadrature of the independent
reference in ``_reference_waveforms``; where a test composes the parts' own integrals by hand
(interval arithmetic over segments and envelope on-times), it says so, and those parts are
themselves checked against quadrature in test_light_exact.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from _reference_waveforms import quad_integral, reference

from flickervideo.light import PWM, Blink, Constant, RectifiedAC, Scaled, Schedule, Sum

PWM90 = PWM(frequency_hz=90, duty_cycle=0.3, edge="rc", hlc=0.1, offset=0.05)
AC50 = RectifiedAC(mains_hz=50, dimming="leading", dimming_cycle=0.25)


def _close(got, want, scale=1.0):
    assert float(got) == pytest.approx(want, rel=1e-10, abs=1e-12 * scale)


# -- Constant ------------------------------------------------------------------------------------


def test_constant_integral_is_level_times_duration():
    """L = level: int_{t0}^{t1} = level (t1 - t0); the example of ``docs/design.md``, "Conventions",
    level 1 for 11 ms."""
    c = Constant(0.7)
    assert float(c.integral(-1.0, 2.0)) == pytest.approx(2.1, rel=1e-15)
    assert float(c.integral(2.0, -1.0)) == pytest.approx(-2.1, rel=1e-15)
    assert float(Constant(1.0).integral(0.0, 0.011)) * 1e3 == pytest.approx(11.0, rel=1e-14)
    assert float(Constant(0.0).integral(0.0, 5.0)) == 0.0
    assert float(c.value(123.4)) == 0.7
    np.testing.assert_array_equal(c.value(np.zeros((2, 3))), np.full((2, 3), 0.7))
    assert c.integral(np.zeros((2, 1)), np.ones(3)).shape == (2, 3)


# -- Sum and Scaled ----------------------------------------------------------------------------


def test_sum_is_sum_of_parts():
    """Sum integral and value: the parts' own, added."""
    s = Constant(0.2) + PWM90 + AC50
    t0 = np.linspace(-0.5, 0.5, 41)
    t1 = t0 + 0.0137
    want = 0.2 * (t1 - t0) + PWM90.integral(t0, t1) + AC50.integral(t0, t1)
    np.testing.assert_allclose(s.integral(t0, t1), want, rtol=1e-13)
    np.testing.assert_allclose(s.value(t0), 0.2 + PWM90.value(t0) + AC50.value(t0), rtol=1e-14)


def test_sum_flattens_and_builds_from_python_sum():
    """(a + b) + c keeps three parts (Sum docstring); sum([...]) starts from 0."""
    a, b, c = Constant(0.1), PWM90, AC50
    s = (a + b) + c
    assert isinstance(s, Sum)
    assert s.lights == (a, b, c)
    assert sum([a, b, c]) == s
    assert Sum((Sum((a, b)), c)).lights == (a, b, c)


def test_light_arithmetic_refuses_non_lights():
    with pytest.raises(TypeError):
        PWM90 + 1.0
    with pytest.raises(TypeError):
        PWM90 * True
    with pytest.raises(TypeError):
        PWM90 * "2"


def test_scaled_multiplies_everything():
    """factor x L: integral, value, mean, extremes; period unchanged."""
    for sc in (0.5 * AC50, AC50 * 0.5, Scaled(AC50, factor=0.5)):
        assert isinstance(sc, Scaled)
        assert sc.factor == 0.5
        t0 = np.linspace(-0.2, 0.2, 17)
        np.testing.assert_allclose(sc.integral(t0, t0 + 0.004), 0.5 * AC50.integral(t0, t0 + 0.004))
        np.testing.assert_allclose(sc.value(t0), 0.5 * AC50.value(t0))
        assert sc.mean() == pytest.approx(0.5 * AC50.mean())
        assert sc.period_s == AC50.period_s
        np.testing.assert_array_equal(sc.breakpoints(0, 0.02), AC50.breakpoints(0, 0.02))
    zero = Scaled(PWM90, factor=0)
    assert float(zero.integral(0.0, 1.0)) == 0.0


# -- Schedule ----------------------------------------------------------------------------------


SCHED = Schedule((Constant(0.3), PWM90, AC50), change_times_s=(2.0, 3.0))


def test_schedule_value_follows_segments_right_continuously():
    """Segment i holds on [change[i-1], change[i]); at a change time the next one applies."""
    assert float(SCHED.value(-1e6)) == 0.3  # the first segment extends to -inf
    assert float(SCHED.value(1.999)) == 0.3
    assert float(SCHED.value(2.0)) == float(PWM90.value(2.0))
    assert float(SCHED.value(2.5)) == float(PWM90.value(2.5))
    assert float(SCHED.value(3.0)) == float(AC50.value(3.0))
    assert float(SCHED.value(1e3 + 0.0012)) == float(AC50.value(1e3 + 0.0012))
    t = np.array([[1.0, 2.0], [2.5, 3.5]])
    np.testing.assert_array_equal(
        SCHED.value(t), [[0.3, PWM90.value(2.0)], [PWM90.value(2.5), AC50.value(3.5)]]
    )


@pytest.mark.parametrize(
    ("t0", "t1"),
    [
        (1.5, 2.5),  # across the first change
        (1.99, 3.01),  # across both
        (2.0, 3.0),  # exactly one segment
        (1.0, 2.0),  # ends on a change
        (-100.0, 10.0),  # all segments
        (2.999999999, 3.000000001),  # a sliver across a change
        (3.5, 1.25),  # reversed
    ],
)
def test_schedule_integral_is_exact_across_changes(t0, t1):
    """The sum of each segment's own integral over its share of the window (interval arithmetic
    by hand), and the independent piecewise quadrature of the reference."""
    lo, hi = min(t0, t1), max(t0, t1)
    parts = [
        0.3 * (min(hi, 2.0) - lo) if lo < 2.0 else 0.0,
        float(PWM90.integral(max(lo, 2.0), min(hi, 3.0))) if lo < 3.0 and hi > 2.0 else 0.0,
        float(AC50.integral(max(lo, 3.0), hi)) if hi > 3.0 else 0.0,
    ]
    want = math.copysign(1.0, t1 - t0) * math.fsum(parts)
    _close(SCHED.integral(t0, t1), want, 1 + abs(t0) + abs(t1))
    ref_want, err = quad_integral(reference(SCHED.to_dict()), t0, t1)
    assert float(SCHED.integral(t0, t1)) == pytest.approx(ref_want, rel=1e-10, abs=1e-11 + 10 * err)


def test_schedule_integral_arrays_and_orientation():
    t0 = np.linspace(1.0, 4.0, 301)[:, None]
    t1 = np.array([1.7, 2.0, 3.3])
    out = SCHED.integral(t0, t1)
    assert out.shape == (301, 3)
    np.testing.assert_array_equal(SCHED.integral(t1, t0), -out)
    # additivity across the change times: [a, 2] + [2, 3] + [3, b] = [a, b]
    np.testing.assert_allclose(
        SCHED.integral(1.2, 2.0) + SCHED.integral(2.0, 3.0) + SCHED.integral(3.0, 3.7),
        SCHED.integral(1.2, 3.7),
        rtol=1e-13,
    )


def test_single_segment_schedule_is_the_light():
    s = Schedule((PWM90,))
    t0 = np.linspace(-1, 1, 11)
    np.testing.assert_array_equal(s.integral(t0, t0 + 0.01), PWM90.integral(t0, t0 + 0.01))
    assert s.period_s == PWM90.period_s
    assert s.mean() == PWM90.mean()


def test_schedule_breakpoints_include_changes_and_segment_edges():
    s = Schedule((Constant(0.0), PWM(frequency_hz=100, duty_cycle=0.5)), change_times_s=(0.0123,))
    # changes at 0.0123; the PWM's edges (n + {0, 0.5}) / 100 only after it
    np.testing.assert_allclose(s.breakpoints(0.0, 0.03), [0.0123, 0.015, 0.02, 0.025, 0.03])


# -- Blink -------------------------------------------------------------------------------------


def _on_intervals(f, d, phase_deg, lo, hi):
    """Envelope on-times [(m + p)/f, (m + p + d)/f) intersected with [lo, hi]."""
    p = phase_deg / 360.0
    out = []
    for m in range(math.floor(lo * f - p) - 1, math.ceil(hi * f - p) + 1):
        s, e = (m + p) / f, (m + p + d) / f
        a, b = max(s, lo), min(e, hi)
        if a < b:
            out.append((a, b))
    return out


def test_blink_of_constant_closed_form():
    """Blink(Constant(1), 1.5 Hz, duty 0.5): on 1/3 s of every 2/3 s, so
    int_0^t = n/3 + min(t - 2n/3, 1/3) with n = floor(1.5 t)."""
    b = Blink(Constant(1.0), frequency_hz=1.5, duty_cycle=0.5)
    for t in (0.1, 1 / 3, 0.5, 1.0, 2.0, 7.77, 100.05):
        n = math.floor(1.5 * t)
        want = n / 3 + min(t - 2 * n / 3, 1 / 3)
        _close(b.integral(0.0, t), want, 1 + t)
    assert float(b.value(0.2)) == 1.0 and float(b.value(0.4)) == 0.0
    assert float(b.value(2 / 3)) == 1.0  # right-continuous: on again at the next period


@pytest.mark.parametrize(
    ("t0", "t1"),
    [
        (0.30, 0.36),  # across an off edge (phase 30 deg: on [1/18, 7/18) s, ...)
        (0.05, 0.06),  # across an on edge
        (-0.3, 3.1),  # several envelope cycles
        (-2.5, -0.9),  # negative times
        (5.0, 1.0),  # reversed
        (0.5, 0.55),  # while off
    ],
)
def test_blink_integral_exact_across_envelope_edges(t0, t1):
    """The carrier's own integral over each envelope on-interval in the window (interval
    arithmetic by hand), and the independent quadrature of the reference."""
    blink = Blink(PWM90, frequency_hz=1.5, duty_cycle=0.5, phase_deg=30.0)
    lo, hi = min(t0, t1), max(t0, t1)
    parts = [float(PWM90.integral(a, b)) for a, b in _on_intervals(1.5, 0.5, 30.0, lo, hi)]
    want = math.copysign(1.0, t1 - t0) * math.fsum(parts)
    _close(blink.integral(t0, t1), want, 1 + abs(t0) + abs(t1))
    ref_want, err = quad_integral(reference(blink.to_dict()), t0, t1)
    assert float(blink.integral(t0, t1)) == pytest.approx(ref_want, rel=1e-10, abs=1e-11 + 10 * err)


def test_blink_value_is_carrier_while_on():
    blink = Blink(AC50, frequency_hz=2.0, duty_cycle=0.25, phase_deg=90.0)
    # phase 90 deg = a quarter envelope period: on for [1/8, 1/4) s of each 1/2 s
    t = np.array([0.1, 0.13, 0.2, 0.26, 0.63, 0.7])
    on = np.array([False, True, True, False, True, False])
    np.testing.assert_array_equal(blink.value(t), np.where(on, AC50.value(t), 0.0))


def test_blink_many_windows_of_different_cycle_counts():
    """An array of windows touching 1 to 8 envelope cycles: each element equals its scalar
    integral (the implementation loops over the most cycles any window touches)."""
    blink = Blink(PWM90, frequency_hz=1.5, duty_cycle=0.4)
    t0 = np.array([0.0, 0.1, 0.5, -3.0])
    t1 = np.array([0.05, 5.0, 0.6, 2.2])
    out = blink.integral(t0, t1)
    for i in range(4):
        assert out[i] == pytest.approx(float(blink.integral(t0[i], t1[i])), rel=1e-14)
    np.testing.assert_array_equal(blink.integral(t1, t0), -out)


def test_blink_whole_envelope_periods_give_mean():
    """Constant carrier: the blink is periodic with the envelope period; k periods integrate to
    k T duty level (Blink docstring: mean = duty x carrier mean)."""
    blink = Blink(Constant(0.8), frequency_hz=1.25, duty_cycle=0.3, phase_deg=-45.0)
    T = blink.period_s
    assert T == pytest.approx(0.8)
    for t0 in (-1.3, 0.0, 0.77):
        for k in (1, 3, 10):
            _close(blink.integral(t0, t0 + k * T), k * T * 0.3 * 0.8, 10)
