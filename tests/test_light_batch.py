"""Batches of lights: numeric parameters given as arrays that broadcast.

The rule (``docs/design.md``, "Batches of lights"): a million lights cost one set of array
operations, not a million objects, with the single lights' numbers.

Where the expected numbers come from:

- **single lights**, one object per element, built from element i of every parameter. Their
  integrals are checked against independent quadrature in test_light_exact; here a batch must
  reproduce them element by element. Bit for bit (``np.array_equal``) for PWM step and linear
  edges, rectified AC, constant lights, and sums and scaled copies of those: every element goes
  through the same float64 operations in the same order. For RC edges the derived constants
  v0, vD, W(D), W(1) come from numpy's ``exp``/``expm1`` in a batch and from ``math``'s for a
  single light, which may differ in the last bit; there the tolerance is 1e-15 x (the light's
  maximum) x (|t1 - t0| + 2 periods), the size of a one-ulp change of those constants. The AC
  maximum (sin(pi c) for c > 0.5) likewise comes from ``np.sin`` against ``math.sin``: 1e-15.
- **independent quadrature**: ``_reference_waveforms.quad_integral`` (the waveform of
  ``docs/design.md``, "Light models", in plain ``math``, integrated with ``scipy.integrate.quad``
  between the kinks it derives itself), for a few elements of each batch, with test_light_exact's
  tolerance.
- **the rules of ``docs/design.md``, "Light models", and the constructors' docstrings** for what
  each element must obey; ``ParameterError.of`` (errors.py) for the errors, whose ``param`` names
  the parameter.
- **the code before batches existed** (commit a4b989b, run on 2024-06-11) for the digest of the
  single lights' outputs, which proves them unchanged bit for bit.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import pickle
import re

import numpy as np
import pytest
from _reference_waveforms import CASES, quad_integral, reference
from hypothesis import given, settings
from hypothesis import strategies as st

from flickervideo.errors import ParameterError
from flickervideo.light import (
    PWM,
    Blink,
    Constant,
    RectifiedAC,
    Scaled,
    Schedule,
    Sum,
    Tabulated,
    from_dict,
)

N = 9  # lights per batch
F = 40  # windows per light
NAN, INF = float("nan"), float("inf")


# -- batches and their single lights -----------------------------------------------------------
def _pwm_params(rng, n, edge):
    d = rng.uniform(0.02, 0.98, n)
    if edge == "step":
        h = 0.0
    elif edge == "linear":  # 2 H <= min(D, 1 - D), up to the bound itself
        h = rng.uniform(0.0, 1.0, n) * (np.minimum(d, 1 - d) / 2)
        h[-1] = min(d[-1], 1 - d[-1]) / 2
    else:
        h = rng.uniform(0.0, 0.6, n)
    if edge != "step":  # hlc = 0 and subnormal hlc are steps, element by element
        h[0], h[1] = 0.0, 1e-310
    offset = rng.uniform(0.0, 1.0, n)
    offset[2] = 0.0
    return {
        "frequency_hz": rng.uniform(20.0, 2000.0, n),
        "duty_cycle": d,
        "edge": edge,
        "hlc": h,
        "offset": offset,
        "contrast": rng.uniform(0.0, 3.0, n),
        "phase_deg": rng.uniform(-720.0, 720.0, n),
    }


def _ac_params(rng, n, rectification, dimming):
    return {
        "mains_hz": rng.uniform(40.0, 70.0, n),
        "rectification": rectification,
        "dimming": dimming,
        "dimming_cycle": 0.0 if dimming == "none" else rng.uniform(0.0, 0.99, n),
        "offset": rng.uniform(0.0, 0.5, n),
        "contrast": rng.uniform(0.0, 2.0, n),
        "phase_deg": rng.uniform(-400.0, 400.0, n),
    }


def _column(params):
    """Array parameters as (n, 1) columns, to broadcast against (n, F) times."""
    return {k: v[:, None] if isinstance(v, np.ndarray) else v for k, v in params.items()}


def _element(params, i):
    return {k: float(v[i]) if isinstance(v, np.ndarray) else v for k, v in params.items()}


def _case(name, rng, n):
    """(batch of n lights with (n, 1) parameters, the n single lights, bit for bit?)."""
    kind, *mode = name.split("-")
    if kind == "pwm":
        p = _pwm_params(rng, n, mode[0])
        return PWM(**_column(p)), [PWM(**_element(p, i)) for i in range(n)], mode[0] != "rc"
    if kind == "ac":
        p = _ac_params(rng, n, *mode)
        return RectifiedAC(**_column(p)), [RectifiedAC(**_element(p, i)) for i in range(n)], True
    if kind == "constant":
        level = rng.uniform(0.0, 2.0, n)
        level[0] = 0.0
        return Constant(level[:, None]), [Constant(float(v)) for v in level], True
    if kind == "sum":  # ambient + PWM + AC, each a batch (the PWM's edge is mode[0])
        batches = [_case(c, rng, n) for c in ("constant", f"pwm-{mode[0]}", "ac-full-leading")]
        batch = batches[0][0] + batches[1][0] + batches[2][0]
        singles = [b[1] for b in batches]
        return batch, [Sum(parts) for parts in zip(*singles, strict=True)], mode[0] != "rc"
    if kind == "scaled":  # an array of factors over a batch of lights
        light, singles, exact = _case(f"pwm-{mode[0]}", rng, n)
        factor = rng.uniform(0.0, 3.0, n)
        batch = Scaled(light, factor=factor[:, None])
        return (
            batch,
            [Scaled(x, factor=float(k)) for x, k in zip(singles, factor, strict=True)],
            exact,
        )
    raise KeyError(name)


CASE_NAMES = [
    "pwm-step",
    "pwm-linear",
    "pwm-rc",
    *(f"ac-{r}-{d}" for r in ("full", "half") for d in ("none", "leading", "trailing")),
    "constant",
    "sum-linear",
    "sum-rc",
    "scaled-step",
    "scaled-rc",
]


def _rng(name):
    return np.random.default_rng(sum(map(ord, name)) * 7919)


def _windows(rng, n, f, period):
    """(n, f) windows of every sort, period (n,) s: short and up to 3000 periods long, negative
    times, reversed, and empty."""
    period = np.broadcast_to(period, (n,))[:, None]
    t0 = rng.uniform(-3.0, 3.0, (n, f))
    length = period * np.where(
        rng.random((n, f)) < 0.5,
        10.0 ** rng.uniform(-6, 0, (n, f)),  # up to one period
        rng.uniform(1.0, 3000.0, (n, f)),  # many periods
    )
    t0[:, :5] = rng.uniform(-8.0, -4.0, (n, 5))  # negative times only
    sign = np.where(rng.random((n, f)) < 0.3, -1.0, 1.0)  # reversed windows
    t1 = t0 + sign * length
    t1[:, -1] = t0[:, -1]  # an empty window
    return t0, t1


def _period(light):
    p = light.period_s
    return 0.01 if p is None or not math.isfinite(p) else p


def _assert_elements_equal(got, want, singles, t0, t1, exact):
    """Row i of ``got`` against the single light i; bit for bit, or the rc tolerance."""
    if exact:
        np.testing.assert_array_equal(got, want)
        return
    scale = np.array([x.maximum() for x in singles])[:, None]
    periods = np.array([_period(x) for x in singles])[:, None]
    tol = 1e-15 * scale * (np.abs(t1 - t0) + 2 * periods)
    assert np.all(np.abs(got - want) <= tol), np.max(np.abs(got - want) / tol)


# -- (a) a batch gives the single lights' integrals and levels -------------------------------
@pytest.mark.parametrize("name", CASE_NAMES)
def test_batch_integral_equals_single_lights(name):
    """(n, 1) parameters with (n, F) windows: row i is light i's integral over its windows."""
    rng = _rng(name)
    batch, singles, exact = _case(name, rng, N)
    assert batch.batch_shape == (N, 1)
    t0, t1 = _windows(rng, N, F, np.array([_period(x) for x in singles]))
    got = batch.integral(t0, t1)
    assert got.shape == (N, F) and got.dtype == np.float64
    want = np.stack([x.integral(a, b) for x, a, b in zip(singles, t0, t1, strict=True)])
    _assert_elements_equal(got, want, singles, t0, t1, exact)
    np.testing.assert_array_equal(got[:, -1], 0.0)  # the empty windows


@pytest.mark.parametrize("name", CASE_NAMES)
def test_batch_value_equals_single_lights(name):
    rng = _rng(name + "value")
    batch, singles, exact = _case(name, rng, N)
    t = rng.uniform(-3.0, 3.0, (N, F))
    got = batch.value(t)
    assert got.shape == (N, F)
    want = np.stack([x.value(ti) for x, ti in zip(singles, t, strict=True)])
    if exact:
        np.testing.assert_array_equal(got, want)
    else:
        scale = np.array([x.maximum() for x in singles])[:, None]
        assert np.all(np.abs(got - want) <= 1e-15 * scale)


def test_subnormal_and_zero_hlc_elements_are_steps():
    """``docs/design.md``, "PWM": hlc = 0 is the step; below 1e-300 a single light takes the step
    too."""
    t0, t1 = _windows(np.random.default_rng(5), 1, 200, 1 / 90)
    step = PWM(frequency_hz=90.0, duty_cycle=0.3, offset=0.1, phase_deg=20.0)
    for edge in ("linear", "rc"):
        batch = PWM(
            frequency_hz=90.0,
            duty_cycle=0.3,
            edge=edge,
            hlc=[0.0, 1e-310, 1e-300, 0.01],
            offset=0.1,
            phase_deg=20.0,
        )
        got = batch.integral(t0.T, t1.T)  # (200, 4)
        for i in (0, 1):
            np.testing.assert_array_equal(got[:, i], step.integral(t0[0], t1[0]))
        single = PWM(
            frequency_hz=90.0, duty_cycle=0.3, edge=edge, hlc=1e-300, offset=0.1, phase_deg=20.0
        )
        assert np.max(np.abs(got[:, 2] - single.integral(t0[0], t1[0]))) <= 1e-15
        np.testing.assert_array_equal(batch.minimum()[:2], [0.1, 0.1])
        np.testing.assert_array_equal(batch.maximum()[:2], [1.1, 1.1])


# -- (b) against the independent quadrature -----------------------------------------------------
@pytest.mark.parametrize("name", CASE_NAMES)
def test_batch_elements_match_quadrature(name):
    """Elements 0, 3 and the last against scipy.integrate.quad of the reference waveform.

    Tolerance as test_light_exact: 1e-10 relative, plus 1e-12 x (max level) x (1 + |t0| + |t1|)
    for the float64 rounding of f t, plus 10 x quad's own error estimate.
    """
    rng = _rng(name + "quad")
    batch, singles, _ = _case(name, rng, N)
    for i in (0, 3, N - 1):
        ref = reference(singles[i].to_dict())
        T = _period(singles[i])
        starts = np.array([rng.uniform(-2.0, 2.0), rng.uniform(-6.0, -3.0), 0.0, 1.0])
        ends = starts + T * np.array([0.37, 4.6, -2.3, 1e-4])
        got = batch.integral(starts, ends)[i]
        lmax = max(1e-3, singles[i].maximum())
        for a, b, g in zip(starts, ends, got, strict=True):
            want, err = quad_integral(ref, float(a), float(b))
            tol = 1e-10 * abs(want) + 1e-12 * lmax * (1 + abs(a) + abs(b)) + 10 * err
            assert abs(g - want) <= tol, (i, a, b, g, want)


# -- (c) broadcasting ---------------------------------------------------------------------------
def test_flat_parameters_broadcast_against_trailing_axis():
    """(n,) parameters with (F, n) times give (F, n): column i is light i."""
    rng = np.random.default_rng(11)
    p = _pwm_params(rng, N, "rc")
    batch = PWM(**p)
    assert batch.batch_shape == (N,)
    t0 = rng.uniform(-1.0, 1.0, (F, N))
    t1 = t0 + rng.uniform(-0.2, 0.2, (F, N))
    got = batch.integral(t0, t1)
    assert got.shape == (F, N)
    for i in range(N):
        single = PWM(**_element(p, i))
        want = single.integral(t0[:, i], t1[:, i])
        tol = 1e-15 * single.maximum() * (np.abs(t1[:, i] - t0[:, i]) + 2 * single.period_s)
        assert np.all(np.abs(got[:, i] - want) <= tol)
        np.testing.assert_allclose(batch.value(t0)[:, i], single.value(t0[:, i]), rtol=1e-15)
    # one window for every light, and scalar times
    assert batch.integral(t0[0], t1[0]).shape == (N,)
    assert batch.integral(0.0, 0.5).shape == (N,)
    assert batch.value(0.25).shape == (N,)


def test_parameter_grid_and_composites_broadcast():
    """A grid of frequency (n, 1) x duty cycle (1, m) is an (n, m) batch; sums and scaled
    copies broadcast their parts' shapes (numpy's rules)."""
    f = np.array([[50.0], [90.0], [400.0]])
    d = np.array([[0.1, 0.5, 0.8, 0.9]])
    grid = PWM(frequency_hz=f, duty_cycle=d, edge="linear", hlc=0.02)
    assert grid.batch_shape == (3, 4)
    t0 = np.linspace(-0.5, 0.5, 7)[:, None, None]
    out = grid.integral(t0, t0 + 0.013)
    assert out.shape == (7, 3, 4)
    for i, j in ((0, 0), (2, 3), (1, 2)):
        single = PWM(frequency_hz=f[i, 0], duty_cycle=d[0, j], edge="linear", hlc=0.02)
        np.testing.assert_array_equal(
            out[:, i, j], single.integral(t0[:, 0, 0], t0[:, 0, 0] + 0.013)
        )
    ac = RectifiedAC(mains_hz=[50.0, 55.0, 60.0, 65.0])
    both = grid + ac + Constant(0.1)
    assert both.batch_shape == (3, 4)
    np.testing.assert_array_equal(
        both.integral(t0, 1.0), grid.integral(t0, 1.0) + ac.integral(t0, 1.0) + 0.1 * (1.0 - t0)
    )
    scaled = Scaled(PWM(frequency_hz=f, duty_cycle=0.5), factor=[1.0, 2.0])
    assert scaled.batch_shape == (3, 2)
    assert scaled.integral(t0, 0.3).shape == (7, 3, 2)
    assert both.value(t0).shape == (7, 3, 4)


def test_times_that_do_not_broadcast_are_refused():
    batch = PWM(frequency_hz=[90.0, 120.0], duty_cycle=0.3)
    with pytest.raises(
        ParameterError,
        match=re.escape("t0 and t1 (shapes (3,), ()) must broadcast against the batch shape (2,)"),
    ):
        batch.integral(np.zeros(3), 1.0)
    with pytest.raises(ValueError, match="operands could not be broadcast"):
        batch.value(np.zeros(3))


def test_array_times_factor_make_one_batch():
    """``factors * light`` is one batched Scaled (numpy defers to the light), not an object
    array of lights; numpy numbers still give a single Scaled with a float factor."""
    light = PWM(frequency_hz=90.0, duty_cycle=0.3, edge="rc", hlc=0.1)
    k = np.array([0.5, 2.0, 0.0])
    t0 = np.linspace(0.0, 1.0, 11)[:, None]
    for scaled in (k * light, light * k):
        assert isinstance(scaled, Scaled) and scaled.batch_shape == (3,)
        np.testing.assert_array_equal(
            scaled.integral(t0, t0 + 0.01), k * light.integral(t0, t0 + 0.01)
        )
    for number in (np.float32(2.0), np.int64(2), np.array(2.0), 2, 2.0):
        s = number * light
        assert isinstance(s, Scaled) and type(s.factor) is float and s.factor == 2.0
    with pytest.raises(TypeError):
        True * light  # a bool is not a factor, as before


def test_empty_batch():
    batch = PWM(frequency_hz=np.empty(0), duty_cycle=0.5)
    assert batch.batch_shape == (0,)
    assert batch.integral(np.zeros((3, 1)), 1.0).shape == (3, 0)
    assert batch.mean().shape == (0,)


def test_nonfinite_times_give_nan_quietly():
    """Light.integral's contract, per element: NaN where an input time is NaN or inf (no
    warning: the test configuration turns warnings into errors)."""
    batch = PWM(frequency_hz=[90.0, 120.0], duty_cycle=0.3, edge="rc", hlc=[0.0, 0.1], offset=0.2)
    t = np.array([[0.0], [NAN], [INF], [-INF]])
    out = batch.integral(t, 0.5)
    assert np.all(np.isfinite(out[0])) and np.all(np.isnan(out[1:]))
    v = batch.value(t)
    assert np.all(np.isfinite(v[0])) and np.all(np.isnan(v[1:]))
    c = Constant([0.0, 1.0]).integral(t, 0.5)
    assert np.all(np.isnan(c[1:])) and np.all(np.isfinite(c[0]))


# -- (d) every error path ---------------------------------------------------------------------
def _pwm(**kw):
    return PWM(**{"frequency_hz": 90.0, "duty_cycle": 0.3, **kw})


def _ac(**kw):
    return RectifiedAC(**{"mains_hz": 50.0, **kw})


TWO = PWM(frequency_hz=[90.0, 120.0], duty_cycle=0.3)

ERRORS = [
    # PWM, one parameter at a time
    (lambda: _pwm(duty_cycle=[0.5, 1.2]), "duty_cycle",
     "duty_cycle must be in (0, 1), got 1.2 at index 1"),
    (lambda: _pwm(duty_cycle=[[0.5, 0.2], [0.3, 0.0]]), "duty_cycle",
     "duty_cycle must be in (0, 1), got 0.0 at index (1, 1)"),
    (lambda: _pwm(duty_cycle=np.array([1.2])), "duty_cycle",
     "duty_cycle must be in (0, 1), got 1.2$"),  # one element: the single light's message
    (lambda: _pwm(frequency_hz=[90, -1]), "frequency_hz",
     "frequency_hz must be > 0, got -1 at index 1"),
    (lambda: _pwm(frequency_hz=[90.0, NAN]), "frequency_hz",
     "frequency_hz must be a finite number, got nan at index 1"),
    (lambda: _pwm(frequency_hz=np.array([90.0, 10.0, INF])), "frequency_hz",
     "frequency_hz must be a finite number, got inf at index 2"),
    (lambda: _pwm(duty_cycle=["a", 0.3]), "duty_cycle",
     "duty_cycle must be a number, got 'a' at index 0"),
    (lambda: _pwm(duty_cycle=[0.3, True]), "duty_cycle",
     "duty_cycle must be a number, got True at index 1"),
    (lambda: _pwm(duty_cycle=[[0.1], [0.2, 0.3]]), "duty_cycle",
     "duty_cycle must be a number or an array of numbers, got [[0.1], [0.2, 0.3]]"),
    (lambda: _pwm(edge="rc", hlc=[0.1, -0.1]), "hlc", "hlc must be >= 0, got -0.1 at index 1"),
    (lambda: _pwm(edge="rc", hlc=[0.1, NAN]), "hlc",
     "hlc must be a finite number, got nan at index 1"),
    (lambda: _pwm(hlc=[0.0, 0.1]), "hlc",
     "hlc must be 0 for edge 'step', got 0.1 at index 1; use edge 'linear' or 'rc' for edges with "
     "a half-load cycle"),
    (lambda: _pwm(duty_cycle=[0.3, 0.1], edge="linear", hlc=0.1), "hlc",
     "hlc must be <= min(duty_cycle, 1 - duty_cycle) / 2 = 0.05 for linear edges (both ramps must "
     "fit in the period), got 0.1 at index 1"),
    (lambda: _pwm(duty_cycle=[0.5, 0.9], edge="linear", hlc=[0.05, 0.1]), "hlc",
     "hlc must be <= min(duty_cycle, 1 - duty_cycle) / 2 = 0.05 for linear edges (both ramps must "
     "fit in the period), got 0.1 at index 1"),
    (lambda: _pwm(offset=[0.0, -1.0]), "offset", "offset must be >= 0, got -1.0 at index 1"),
    (lambda: _pwm(contrast=[1.0, NAN]), "contrast",
     "contrast must be a finite number, got nan at index 1"),
    (lambda: _pwm(phase_deg=[0.0, INF]), "phase_deg",
     "phase_deg must be a finite number, got inf at index 1"),
    (lambda: _pwm(frequency_hz=[90.0, 1.0, 2.0], duty_cycle=[0.3, 0.1]), "duty_cycle",
     "duty_cycle has shape (2,), which does not broadcast against the shape (3,) of frequency_hz"),
    (lambda: _pwm(duty_cycle=[0.3, 0.4], edge="square"), "edge",
     "edge 'square' is invalid, it must be one of ('step', 'linear', 'rc')"),
    # rectified AC
    (lambda: _ac(mains_hz=[50, 0]), "mains_hz", "mains_hz must be > 0, got 0 at index 1"),
    (lambda: _ac(dimming="leading", dimming_cycle=[0.2, 1.0]), "dimming_cycle",
     "dimming_cycle must be in [0, 1), got 1.0 at index 1"),
    (lambda: _ac(dimming_cycle=[0.0, 0.3]), "dimming_cycle",
     "dimming_cycle must be 0 when dimming is 'none', got 0.3 at index 1; choose dimming 'leading' "
     "or 'trailing'"),
    (lambda: _ac(mains_hz=[50.0, 60.0], rectification="quarter"), "rectification",
     "rectification 'quarter' is invalid, it must be one of ('full', 'half')"),
    (lambda: _ac(mains_hz=[50.0, 60.0], offset=[[1.0], [-2.0]]), "offset",
     "offset must be >= 0, got -2.0 at index (1, 0)"),
    # constant, scaled, sum
    (lambda: Constant([1.0, -0.5]), "level", "level must be >= 0, got -0.5 at index 1"),
    (lambda: Constant([[1.0, 2.0], [3.0, NAN]]), "level",
     "level must be a finite number, got nan at index (1, 1)"),
    (lambda: Scaled(TWO, factor=[1.0, -2.0]), "factor", "factor must be >= 0, got -2.0 at index 1"),
    (lambda: Scaled(TWO, factor=[1.0, 2.0, 3.0]), "factor",
     "factor has shape (3,), which does not broadcast against the shape (2,) of the light"),
    (lambda: Sum([TWO, Constant([1.0, 2.0, 3.0])]), "lights[1]",
     "lights[1] has shape (3,), which does not broadcast against the shape (2,) of the lights "
     "before it"),
    (lambda: from_dict({"kind": "sum", "lights": [
        {"kind": "constant", "level": 1.0},
        {"kind": "pwm", "frequency_hz": 90, "duty_cycle": [0.5, 2]},
    ]}), "lights[1].duty_cycle", "lights[1].duty_cycle must be in (0, 1), got 2.0 at index 1"),
    # kinds that take single lights and numbers only
    (lambda: Schedule([Constant(0.0), TWO], change_times_s=[1.0]), "lights[1]",
     "lights[1] must be a single light: a schedule takes no batch of lights, got one of batch "
     "shape (2,)"),
    (lambda: Blink(TWO), "carrier",
     "carrier must be a single light: a blink envelope takes no batch of lights, got one of batch "
     "shape (2,)"),
    (lambda: Blink(Constant(1.0), duty_cycle=[0.2, 0.5]), "duty_cycle",
     "duty_cycle must be a single number: a blink envelope takes no batch of values, got an array "
     "of shape (2,)"),
    (lambda: Tabulated(time_s=[0.0, 0.01], level=[0.0, 1.0], frequency_hz=[90.0, 100.0]),
     "frequency_hz",
     "frequency_hz must be a single number: a tabulated light takes no batch of values, got an "
     "array of shape (2,)"),
    # what a batch does not offer
    (lambda: TWO.breakpoints(0.0, 1.0), None,
     "breakpoints is not defined for a batch of lights (batch shape (2,))"),
    (lambda: (TWO + Constant(0.1)).breakpoints(0.0, 1.0), None,
     "breakpoints is not defined for a batch of lights (batch shape (2,))"),
]  # fmt: skip


@pytest.mark.parametrize(("make", "param", "message"), ERRORS)
def test_batch_errors(make, param, message):
    """Each element obeys the single light's rules; the message names the parameter, the first
    offending value and its index (none for a one-element array)."""
    pattern = "^" + re.escape(message.removesuffix("$")) + ("$" if message.endswith("$") else "")
    with pytest.raises(ParameterError, match=pattern) as info:
        make()
    assert info.value.param == param


# -- (e) mean, extremes and periods -------------------------------------------------------------
@pytest.mark.parametrize("name", CASE_NAMES)
def test_mean_extremes_and_period_are_the_single_lights(name):
    batch, singles, exact = _case(name, _rng(name + "mean"), N)
    shape = batch.batch_shape
    for method in ("mean", "minimum", "maximum"):
        got = getattr(batch, method)()
        assert isinstance(got, np.ndarray) and got.shape == shape and got.dtype == np.float64
        want = np.array([getattr(x, method)() for x in singles])[:, None]
        # rc: numpy's exp in the constants; AC maximum: np.sin against math.sin
        if exact and not (method == "maximum" and name.startswith(("ac", "sum"))):
            np.testing.assert_array_equal(got, want)
        else:
            np.testing.assert_allclose(got, want, rtol=1e-15, atol=1e-300)
    for prop in ("period_s", "fundamental_hz"):
        got = getattr(batch, prop)
        assert isinstance(got, np.ndarray) and got.shape == shape
        want = np.array([getattr(x, prop) for x in singles], dtype=float)[:, None]  # None: NaN
        np.testing.assert_array_equal(got, want)


def test_sum_period_is_nan_where_parts_disagree():
    """The single Sum's rule per element: the varying parts' common period, NaN (a single Sum's
    None) where they have none; constant parts take any period."""
    f = [90.0, 100.0, 45.0]
    pwm = PWM(frequency_hz=f, duty_cycle=0.3)
    ac = RectifiedAC(mains_hz=45.0)  # full wave: period 1 / 90 s
    batch = Sum([pwm, ac, Constant([0.1, 0.2, 0.3])])
    singles = [Sum([PWM(frequency_hz=x, duty_cycle=0.3), ac, Constant(0.1)]) for x in f]
    assert [x.period_s for x in singles] == [1 / 90, None, None]
    np.testing.assert_array_equal(batch.period_s, [1 / 90, NAN, NAN])
    np.testing.assert_array_equal(batch.fundamental_hz, [90.0, NAN, NAN])
    assert np.all(np.isnan(Sum([Constant([0.1, 0.2]), Constant(1.0)]).period_s))
    scaled = Scaled(Constant(1.0), factor=[1.0, 2.0])  # a batch of constants: not periodic
    assert np.all(np.isnan(scaled.period_s))
    assert scaled.mean().tolist() == [1.0, 2.0] and scaled.batch_shape == (2,)
    scaled = Scaled(PWM(frequency_hz=90.0, duty_cycle=0.3), factor=[1.0, 2.0])
    np.testing.assert_array_equal(scaled.period_s, [1 / 90, 1 / 90])


# -- (f) single lights are unchanged ------------------------------------------------------------
def _outputs_digest():
    rng = np.random.default_rng(20240611)
    t0 = rng.uniform(-3.0, 3.0, 512)
    t1 = t0 + rng.uniform(-1.0, 1.0, 512) * 10.0 ** rng.integers(-6, 1, 512)
    h = hashlib.sha256()
    for name in sorted(CASES):
        light = from_dict(CASES[name])
        outs = (
            light.integral(t0, t1),
            light.value(t0),
            [light.mean(), light.minimum(), light.maximum()],
        )
        for out in outs:
            h.update(np.asarray(out, dtype="<f8").tobytes())
    return h.hexdigest()


def test_single_light_outputs_are_bit_identical_to_before_batches():
    """Integrals, levels, means and extremes of every shared test case, as the code before
    batches computed them (first taken with commit a4b989b; re-taken, same code, on numpy's
    x86-64-v3 code paths, which tests/conftest.py pins: AVX-512 kernels round exp and sin
    otherwise)."""
    assert _outputs_digest() == "a69ac57eeba6b3866940f099b6d536212a59e6405626dac53b228a440a563a54"


def test_single_lights_keep_float_attributes():
    lights = [
        PWM(
            frequency_hz=90, duty_cycle=np.float64(0.25), edge="rc", hlc=np.array(0.1), phase_deg=3
        ),
        RectifiedAC(mains_hz=50, dimming="leading", dimming_cycle=np.array(0.3), contrast=2),
        Constant(1),
        Scaled(Constant(1), factor=np.int64(2)),
    ]
    for light in lights:
        assert light.batch_shape == ()
        for f in dataclasses.fields(light):
            v = getattr(light, f.name)
            if f.init and f.name not in ("edge", "rectification", "dimming", "light"):
                assert type(v) is float, (light, f.name, type(v))
        for method in ("mean", "minimum", "maximum"):
            assert type(getattr(light, method)()) is float
        assert all(type(v) in (float, str, dict) for v in light.to_dict().values())
        assert type(light.integral(0.1, 0.2)) is np.float64
    pwm = lights[0]
    assert type(pwm.period_s) is float and type(pwm.fundamental_hz) is float
    assert pwm == dataclasses.replace(pwm) and hash(pwm) == hash(dataclasses.replace(pwm))
    assert pwm != dataclasses.replace(pwm, duty_cycle=0.5)


# -- plain data, equality, pickling ------------------------------------------------------------
def test_batch_to_dict_round_trips():
    batch = PWM(frequency_hz=[[90.0], [120.0]], duty_cycle=[0.3, 0.5], edge="rc", hlc=0.1)
    spec = batch.to_dict()
    assert spec["frequency_hz"] == [[90.0], [120.0]] and spec["duty_cycle"] == [0.3, 0.5]
    assert spec["hlc"] == 0.1 and type(spec["hlc"]) is float
    json.dumps(spec)
    back = from_dict(spec)
    assert back == batch and hash(back) == hash(batch)
    np.testing.assert_array_equal(back.integral(0.0, 0.37), batch.integral(0.0, 0.37))
    nested = Scaled(batch + RectifiedAC(mains_hz=[50.0, 60.0]), factor=[2.0, 3.0])
    assert from_dict(json.loads(json.dumps(nested.to_dict()))) == nested


def test_batch_equality_hash_and_pickle():
    a = RectifiedAC(mains_hz=[50.0, 60.0], dimming="trailing", dimming_cycle=0.4)
    b = RectifiedAC(mains_hz=np.array([50.0, 60.0]), dimming="trailing", dimming_cycle=0.4)
    assert a == b and hash(a) == hash(b)
    assert a != RectifiedAC(mains_hz=[50.0, 61.0], dimming="trailing", dimming_cycle=0.4)
    assert a != RectifiedAC(mains_hz=50.0, dimming="trailing", dimming_cycle=0.4)
    c = pickle.loads(pickle.dumps(a))  # sweeps ship lights to workers
    assert c == a
    t = np.linspace(-1.0, 1.0, 50)[:, None]
    np.testing.assert_array_equal(c.integral(t, t + 0.01), a.integral(t, t + 0.01))
    with pytest.raises(ValueError, match="read-only"):
        a.mains_hz[0] = 1.0  # the checked parameters cannot change behind the checks


# -- identities, for random batches -------------------------------------------------------------
@settings(max_examples=25, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.sampled_from(["pwm-step", "pwm-linear", "pwm-rc", "ac-half-leading"]),
)
def test_whole_periods_and_additivity(seed, name):
    """Per element, int over k whole periods = k T mean() (``docs/design.md``, "Light models":
    eq. 4) and int_a^b + int_b^c = int_a^c; tolerances as test_light_properties (1e-11 relative, and
    1e-12 x max x (1 + sum |t|) for the float64 rounding of f t)."""
    rng = np.random.default_rng(seed)
    batch, _, _ = _case(name, rng, 5)
    T, scale = batch.period_s, batch.maximum() + 1e-300
    a = rng.uniform(-5.0, 5.0, (5, 4))
    b = a + rng.integers(0, 500, (5, 4)) * T
    want = (b - a) * batch.mean()
    got = batch.integral(a, b)
    assert np.all(
        np.abs(got - want) <= 1e-11 * np.abs(want) + 1e-12 * scale * (1 + np.abs(a) + np.abs(b))
    )
    b = rng.uniform(-5.0, 5.0, (5, 4))
    c = rng.uniform(-5.0, 5.0, (5, 4))
    lhs = batch.integral(a, b) + batch.integral(b, c)
    rhs = batch.integral(a, c)
    tol = 1e-12 * np.abs(rhs) + 1e-12 * scale * (1 + np.abs(a) + np.abs(b) + np.abs(c))
    assert np.all(np.abs(lhs - rhs) <= tol)
