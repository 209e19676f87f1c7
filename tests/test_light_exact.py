"""Closed-form integrals and values of every light against an independent brute force.

The expected numbers come from ``_reference_waveforms``: each waveform written from
``docs/design.md``, "Light models", with plain ``math`` and integrated with ``scipy.integrate.quad``
(adaptive Gauss-Kronrod) piecewise between the kinks the reference derives itself. Nothing here
reuses the package's ``_w``/``_W``.

Tolerance: relative 1e-10, plus an absolute floor of 1e-12 x (max level) x (1 + |t0| + |t1|) s:
float64 rounding of f t alone shifts a window end by about eps |t| seconds, in the package and in
the reference alike, plus quad's own error estimate.
"""

from __future__ import annotations

import math
import zlib

import numpy as np
import pytest
from _reference_waveforms import (
    CASES,
    Ref,
    ScaledRef,
    SumRef,
    quad_integral,
    reference,
    time_scale,
)
from scipy import integrate

from flickervideo.light import from_dict

RTOL = 1e-10


def _rng(name: str) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(name.encode()))


def _level_bound(ref: Ref, scale: float) -> float:
    """Largest sampled level over a few periods (a scale for the absolute tolerance)."""
    ts = np.linspace(-2.0, 2.0, 4001)
    ts2 = np.linspace(0.0, 3 * scale, 3001)
    return max(1e-3, max(ref.level(float(t)) for t in np.concatenate([ts, ts2])))


def _windows(name: str, ref: Ref) -> list[tuple[float, float]]:
    """Random windows of every sort for one case (seeded by the case name)."""
    rng = _rng(name)
    T = time_scale(ref)
    out: list[tuple[float, float]] = []
    # short windows anywhere in [-3, 3] s, from 1e-6 to 1 period, some reversed
    for _ in range(14):
        t0 = rng.uniform(-3.0, 3.0)
        d = T * 10 ** rng.uniform(-6, 0)
        out.append((t0, t0 + d) if rng.random() < 0.7 else (t0 + d, t0))
    # windows straddling a kink (an edge, a cut, a segment change) by 1e-9 .. 0.1 periods
    for _ in range(14):
        c = rng.uniform(-2.0, 2.0)
        ks = ref.kinks(c, c + 3 * T)
        k = ks[int(rng.integers(len(ks)))] if ks else c
        out.append((k - T * 10 ** rng.uniform(-9, -1), k + T * 10 ** rng.uniform(-9, -1)))
    # windows that start and end exactly on kinks
    for _ in range(4):
        c = rng.uniform(-2.0, 2.0)
        ks = ref.kinks(c, c + 4 * T)
        if len(ks) >= 3:
            out.append((ks[0], ks[int(rng.integers(1, len(ks)))]))
    # windows spanning 1 to 60 periods, with fractional ends
    for _ in range(5):
        t0 = rng.uniform(-2.0, 2.0)
        out.append((t0, t0 + T * rng.uniform(1.0, 60.0)))
    # windows at negative times only
    for _ in range(5):
        t0 = rng.uniform(-5.0, -1.0)
        out.append((t0, t0 + T * rng.uniform(0.01, 3.0)))
    # an empty window
    out.append((0.123, 0.123))
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_integral_matches_piecewise_quadrature(name):
    """integral(t0, t1) equals scipy.integrate.quad of the reference waveform, window by window."""
    spec = CASES[name]
    light, ref = from_dict(spec), reference(spec)
    lmax = _level_bound(ref, time_scale(ref))
    windows = _windows(name, ref)
    t0 = np.array([w[0] for w in windows])
    t1 = np.array([w[1] for w in windows])
    got_vec = light.integral(t0, t1)
    failures = []
    for i, (a, b) in enumerate(windows):
        want, err = quad_integral(ref, a, b)
        got = float(light.integral(a, b))
        tol = RTOL * abs(want) + 1e-12 * lmax * (1 + abs(a) + abs(b)) + 10 * err
        if not abs(got - want) <= tol or not abs(got_vec[i] - want) <= tol:
            failures.append((a, b, got, float(got_vec[i]), want, tol))
    assert not failures, failures


@pytest.mark.parametrize("name", list(CASES))
def test_value_matches_reference_away_from_jumps(name):
    """value(t) equals the reference waveform wherever t is not within 1e-9 periods of a jump."""
    spec = CASES[name]
    light, ref = from_dict(spec), reference(spec)
    T = time_scale(ref)
    lmax = _level_bound(ref, T)
    rng = _rng(name + "value")
    ts = np.concatenate([rng.uniform(-3.0, 3.0, 300), rng.uniform(-T, 2 * T, 100)])
    got = light.value(ts)
    assert got.shape == ts.shape
    checked = 0
    for t, g in zip(ts, got, strict=True):
        t = float(t)
        if ref.jumps(t - 1e-9 * T, t + 1e-9 * T):
            continue
        # 1e-9 relative: steep exponential and linear edges amplify the eps |f t| phase rounding
        assert g == pytest.approx(ref.level(t), rel=1e-9, abs=1e-9 * lmax), t
        assert float(light.value(t)) == g  # scalar and vector paths agree
        checked += 1
    assert checked > 350


# Schedules, blinks and the nested case are not periodic on their own: their means are checked
# over long windows in test_light_combine.
_MEAN_CASES = [
    n for n, s in CASES.items() if s["kind"] not in ("schedule", "blink") and n != "nested"
]


def _quad_mean(ref: Ref) -> float:
    """(1/T) int over one period of the reference; a sum averages each part over its own."""
    if isinstance(ref, SumRef):
        return math.fsum(_quad_mean(p) for p in ref.parts)
    if isinstance(ref, ScaledRef):
        return ref.factor * _quad_mean(ref.part)
    T = ref.period if ref.period is not None else 1.0
    return quad_integral(ref, 0.3, 0.3 + T)[0] / T


@pytest.mark.parametrize("name", _MEAN_CASES)
def test_mean_is_time_average_by_quadrature(name):
    """mean() equals the quadrature time average of the reference over one period."""
    spec = CASES[name]
    light, ref = from_dict(spec), reference(spec)
    assert light.mean() == pytest.approx(_quad_mean(ref), rel=1e-11, abs=1e-14)


@pytest.mark.parametrize("name", list(CASES))
def test_extremes_bound_and_are_attained(name):
    """minimum() <= L <= maximum() everywhere, and both are approached by the reference."""
    spec = CASES[name]
    light, ref = from_dict(spec), reference(spec)
    T = time_scale(ref)
    ts = np.concatenate(
        [
            np.linspace(-3.0, 3.0, 20001),
            np.linspace(0.0, T, 20001),
            np.linspace(0.75, 0.75 + T, 20001),
        ]
    )
    levels = np.array([ref.level(float(t)) for t in ts])
    lo, hi = light.minimum(), light.maximum()
    assert lo <= levels.min() + 1e-12
    assert hi >= levels.max() - 1e-12
    if spec["kind"] != "sum" or name == "sum_ambient_pwm":  # sums of varying parts: bounds only
        # dense sampling comes within slope x step of the true extremes
        assert levels.min() == pytest.approx(lo, abs=2e-3 * max(1.0, hi))
        assert levels.max() == pytest.approx(hi, abs=2e-3 * max(1.0, hi))


def test_reference_rc_steady_state_matches_ode_simulation():
    """The reference's v0, vD equal a simulation of dv/du = (drive - v)/tau_u over 80 periods.

    Independent of both closed forms: scipy's solve_ivp (DOP853) integrates the low-pass from
    v = 0, one drive stretch at a time, until the transient has died out.
    """
    from _reference_waveforms import rc_steady_state

    for d, h in ((0.25, 0.1), (0.8, 0.5), (0.5, 0.01), (0.3, 1.0)):
        tau = h / math.log(2.0)
        v = 0.0

        def charge(u, y, tau=tau):
            return (1.0 - y) / tau

        def discharge(u, y, tau=tau):
            return -y / tau

        for _ in range(80):
            opts = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14}
            vd = float(integrate.solve_ivp(charge, (0.0, d), [v], **opts).y[0, -1])
            v = float(integrate.solve_ivp(discharge, (d, 1.0), [vd], **opts).y[0, -1])
        v0_ref, vd_ref = rc_steady_state(d, tau)
        assert v == pytest.approx(v0_ref, rel=1e-8, abs=1e-12)
        assert vd == pytest.approx(vd_ref, rel=1e-8, abs=1e-12)


def test_reference_closed_form_means():
    """The reference integrates to the textbook averages (a check of the reference itself).

    PWM: offset + contrast D for every edge (the low-pass keeps the mean; the linear ramps gain
    and lose the same area). Full-wave |sin|: 2/pi; half wave: 1/pi; phase-cut dimming by c
    keeps int_c^1 sin(pi v) dv = (1 + cos(pi c)) / pi of each half cycle.
    """
    from _reference_waveforms import ACRef, PWMRef

    cases = [
        (PWMRef(90.0, 0.3, "rc", 0.2, offset=0.1, contrast=2.0), 1 / 90, 0.1 + 2 * 0.3),
        (PWMRef(90.0, 0.3, "linear", 0.1), 1 / 90, 0.3),
        (ACRef(50.0), 1 / 100, 2 / math.pi),
        (ACRef(50.0, "half"), 1 / 50, 1 / math.pi),
        (ACRef(50.0, "full", "leading", 0.3), 1 / 100, (1 + math.cos(0.3 * math.pi)) / math.pi),
        (
            ACRef(50.0, "half", "trailing", 0.6),
            1 / 50,
            (1 + math.cos(0.6 * math.pi)) / (2 * math.pi),
        ),
    ]
    for ref, T, mean in cases:
        got, _ = quad_integral(ref, -0.0123, -0.0123 + T)
        assert got / T == pytest.approx(mean, rel=1e-12)


def test_value_is_right_continuous_at_exact_edges():
    """Light.value docstring: right-continuous at jumps. At 128 Hz, D = 1/4, the edges
    n/128 and (n + 1/4)/128 are exact in binary: on from each n/128, off from (n + 1/4)/128.
    ``docs/design.md``, "Conventions": "at phase 0 a PWM drive switches on at t = 0"."""
    from flickervideo.light import PWM

    light = PWM(frequency_hz=128, duty_cycle=0.25, offset=0.5, contrast=2.0)
    t_on = np.array([0.0, 1 / 128, 5 / 128, -3 / 128])
    t_off = t_on + 0.25 / 128
    np.testing.assert_array_equal(light.value(t_on), 2.5)
    np.testing.assert_array_equal(light.value(t_off), 0.5)
    np.testing.assert_array_equal(light.value(np.nextafter(t_off, -1.0)), 2.5)
    # a quarter-period phase delays the switch-on by 1/512 s
    late = PWM(frequency_hz=128, duty_cycle=0.25, phase_deg=90.0)
    assert float(late.value(1 / 512)) == 1.0
    assert float(late.value(0.99 / 512)) == 0.0
