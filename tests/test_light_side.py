"""Tests of the light-side figures: percent flicker, flicker index, apparent and dominant frequency.

Where the expected numbers come from:

- percent flicker and flicker index: closed forms derived by hand in each test's docstring
  (IES / IEEE 1789 definitions: 100 (max - min) / (max + min); area above the mean over one
  period / total area), and for the RC edge an independent brute force (the level sampled at
  10^6 uniformly spaced times of one period with ``light.value``, never the integral);
- apparent frequency: the seed paper's example (180.5 Hz at 30 fps shows as 0.5 Hz, 180.0 Hz as
  0 Hz) and the alias |f - fps round(f / fps)| by hand;
- dominant frequency: synthesized signals of known frequency.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flickervideo.errors import ParameterError
from flickervideo.light import PWM, Constant, RectifiedAC, Schedule
from flickervideo.metrics import (
    apparent_frequency,
    dominant_frequency,
    flicker_index,
    percent_flicker,
)

# ---------------------------------------------------------------------------------------------
# percent flicker


def test_percent_flicker_step_pwm():
    # max offset + contrast, min offset: 100 c / (2 o + c) = 100 * 0.5 / 0.9
    light = PWM(frequency_hz=100.0, duty_cycle=0.3, offset=0.2, contrast=0.5)
    assert percent_flicker(light) == pytest.approx(100 * 0.5 / 0.9, rel=1e-14)
    # a light that goes fully dark: 100 %
    assert percent_flicker(PWM(frequency_hz=100.0, duty_cycle=0.3)) == 100.0


def test_percent_flicker_rc_edges():
    """RC edge steady state (``docs/design.md``, "PWM"): vD = 1 - (1 - v0) b, v0 = vD a with
    b = exp(-D/tau_u), a = exp(-(1 - D)/tau_u), so vD = (1 - b) / (1 - a b), v0 = a vD;
    tau_u = H / ln 2."""
    D, H = 0.5, 0.2
    tau = H / math.log(2)
    a, b = math.exp(-(1 - D) / tau), math.exp(-D / tau)
    vD = (1 - b) / (1 - a * b)
    v0 = a * vD
    light = PWM(frequency_hz=100.0, duty_cycle=D, edge="rc", hlc=H)
    assert percent_flicker(light) == pytest.approx(100 * (vD - v0) / (vD + v0), rel=1e-12)
    assert 0 < percent_flicker(light) < 100


def test_percent_flicker_ac():
    # full wave |sin|: 0 to 1, 100 %; with offset 0.25: (1.25 - 0.25) / 1.5
    assert percent_flicker(RectifiedAC(mains_hz=50.0)) == 100.0
    assert percent_flicker(RectifiedAC(mains_hz=50.0, offset=0.25)) == pytest.approx(100 / 1.5)


def test_percent_flicker_constant_is_zero():
    assert percent_flicker(Constant(2.0)) == 0.0
    assert percent_flicker(Constant(0.0)) == 0.0  # off: 0 / 0 taken as no flicker


# ---------------------------------------------------------------------------------------------
# flicker index


@pytest.mark.parametrize("duty", [0.1, 0.3, 0.5, 0.9])
def test_flicker_index_step_pwm(duty):
    """Step PWM, offset 0: mean D, the part above the mean is the pulse, area (1 - D) D per unit
    period, total area D, so the index is 1 - D."""
    light = PWM(frequency_hz=120.0, duty_cycle=duty)
    assert flicker_index(light) == pytest.approx(1 - duty, rel=1e-12)


def test_flicker_index_step_pwm_with_offset():
    """Offset o, contrast c: mean m = o + c D; above the mean the pulse, height o + c - m =
    c (1 - D), width D: index c D (1 - D) / (o + c D) = 0.5 * 0.3 * 0.7 / 0.35 = 0.3."""
    light = PWM(frequency_hz=100.0, duty_cycle=0.3, offset=0.2, contrast=0.5, phase_deg=77.0)
    assert flicker_index(light) == pytest.approx(0.3, rel=1e-12)


def test_flicker_index_linear_pwm():
    """Linear edges, ramps of width 2H: w = u / 2H rises above the mean D at u = 2HD, so each
    ramp adds a triangle of area H (1 - D)^2 and the plateau [2H, D] adds (1 - D)(D - 2H): the
    area above the mean is (1 - D) D (1 - 2H), total D, index (1 - D)(1 - 2H)."""
    D, H = 0.4, 0.05
    light = PWM(frequency_hz=200.0, duty_cycle=D, edge="linear", hlc=H)
    assert flicker_index(light) == pytest.approx((1 - D) * (1 - 2 * H), rel=1e-10)


def test_flicker_index_full_wave_rectified_sine():
    """w = |sin theta| on a half cycle [0, pi]: mean 2/pi; sin theta >= 2/pi on
    [a, pi - a], a = arcsin(2/pi). Area above the mean: int_a^{pi-a} (sin - 2/pi) =
    2 cos a - (2/pi)(pi - 2a); total area 2. Index = cos a - 1 + 2a/pi, with
    cos a = sqrt(1 - 4/pi^2): 0.2105137."""
    a = math.asin(2 / math.pi)
    expected = math.sqrt(1 - 4 / math.pi**2) - 1 + 2 * a / math.pi
    assert expected == pytest.approx(0.2105137, abs=1e-7)
    assert flicker_index(RectifiedAC(mains_hz=50.0)) == pytest.approx(expected, rel=1e-10)
    # mains frequency and phase do not change the shape
    assert flicker_index(RectifiedAC(mains_hz=60.0, phase_deg=33.0)) == pytest.approx(
        expected, rel=1e-10
    )


def test_flicker_index_half_wave_rectified_sine():
    """w = max(sin theta, 0) on [0, 2 pi]: mean 1/pi; above it on [b, pi - b], b = arcsin(1/pi);
    area above 2 cos b - (1/pi)(pi - 2b), total 2: index cos b - 1/2 + b/pi = 0.5511020."""
    b = math.asin(1 / math.pi)
    expected = math.cos(b) - 0.5 + b / math.pi
    assert expected == pytest.approx(0.5511020, abs=1e-7)
    light = RectifiedAC(mains_hz=50.0, rectification="half")
    assert flicker_index(light) == pytest.approx(expected, rel=1e-10)


def test_flicker_index_full_wave_with_offset():
    """Offset o under c |sin|: the crossing with the mean o + 2c/pi is unchanged, so the area
    above the mean is c (2 cos a - (2/pi)(pi - 2a)) over a half cycle of length pi; the total
    is o pi + 2 c."""
    o, c = 0.3, 1.0
    a = math.asin(2 / math.pi)
    above = c * (2 * math.cos(a) - (2 / math.pi) * (math.pi - 2 * a))
    expected = above / (o * math.pi + 2 * c)
    light = RectifiedAC(mains_hz=50.0, offset=o, contrast=c)
    assert flicker_index(light) == pytest.approx(expected, rel=1e-10)


def _brute_flicker_index(light, n: int = 1_000_000) -> float:
    t = (np.arange(n) + 0.5) / n * light.period_s
    v = np.asarray(light.value(t))
    m = v.mean()
    return float(np.sum(np.maximum(v - m, 0.0)) / np.sum(v))


@pytest.mark.parametrize(
    "light",
    [
        PWM(frequency_hz=89.0, duty_cycle=0.5, edge="rc", hlc=0.05, offset=0.25, contrast=0.5),
        PWM(frequency_hz=415.0, duty_cycle=0.9, edge="rc", hlc=0.01),
        RectifiedAC(mains_hz=50.0, dimming="leading", dimming_cycle=0.3),
        RectifiedAC(mains_hz=60.0, rectification="half", dimming="trailing", dimming_cycle=0.6),
    ],
    ids=["rc50", "rc90", "ac_leading", "ac_half_trailing"],
)
def test_flicker_index_matches_sampled_brute_force(light):
    assert flicker_index(light) == pytest.approx(_brute_flicker_index(light), abs=2e-6)


def test_flicker_index_constant_is_zero():
    assert flicker_index(Constant(1.0)) == 0.0
    assert flicker_index(Constant(0.0)) == 0.0
    # a PWM light with no contrast is steady
    assert flicker_index(PWM(frequency_hz=100.0, duty_cycle=0.5, offset=1, contrast=0)) == 0.0


def test_flicker_index_needs_a_periodic_light():
    light = Schedule([Constant(0.3), PWM(frequency_hz=90.0, duty_cycle=0.5)], change_times_s=[1.0])
    with pytest.raises(ParameterError, match=r"flicker_index needs a periodic light"):
        flicker_index(light)


# ---------------------------------------------------------------------------------------------
# apparent frequency


def test_apparent_frequency_paper_example():
    # the seed paper: 180.5 Hz at 30 fps beats at 0.5 Hz, 180.0 Hz at 0 Hz
    assert float(apparent_frequency(180.5, fps=30.0)) == pytest.approx(0.5, abs=1e-12)
    assert float(apparent_frequency(180.0, fps=30.0)) == 0.0


def test_apparent_frequency_broadcasts():
    # by hand: |f - 30 round(f / 30)|; 15 and 45 Hz sit at the Nyquist frequency 15 Hz
    f = np.array([[70.0, 89.0, 241.0], [415.0, 15.0, 45.0]])
    out = apparent_frequency(f, fps=30.0)
    assert out.shape == (2, 3)
    np.testing.assert_allclose(out, [[10.0, 1.0, 1.0], [5.0, 15.0, 15.0]], atol=1e-12)
    assert np.all((out >= 0) & (out <= 15.0))
    assert float(apparent_frequency(0.0, fps=30.0)) == 0.0


def test_apparent_frequency_nan_gives_nan():
    out = apparent_frequency([30.5, np.nan], fps=30.0)
    assert out[0] == pytest.approx(0.5) and np.isnan(out[1])


def test_apparent_frequency_inf_is_refused_or_nan():
    # an infinite frequency has no alias: either an error or NaN, but no numpy warning
    try:
        out = apparent_frequency([30.5, np.inf], fps=30.0)
    except ParameterError:
        return
    assert out[0] == pytest.approx(0.5) and np.isnan(out[1])


@pytest.mark.parametrize("fps", [0.0, -30.0, math.nan, math.inf])
def test_apparent_frequency_bad_fps(fps):
    with pytest.raises(ParameterError, match=r"fps must be"):
        apparent_frequency(100.0, fps=fps)


def test_apparent_frequency_negative_frequency():
    with pytest.raises(ParameterError, match=r"frequency_hz must be >= 0"):
        apparent_frequency([100.0, -1.0], fps=30.0)


# ---------------------------------------------------------------------------------------------
# dominant frequency


@pytest.mark.parametrize(("duty", "exposure_s"), [(0.1, 0.005), (0.5, 0.005), (0.5, 0.011)])
def test_dominant_frequency_of_a_pwm_beat(duty, exposure_s):
    # the paper's example: 180.5 Hz at 30 fps beats at 0.5 Hz; 300 frames hold 5 beat periods
    light = PWM(frequency_hz=180.5, duty_cycle=duty, offset=0.25, contrast=0.5)
    k = np.arange(300)
    x = 1000.0 * light.integral(k / 30.0, k / 30.0 + exposure_s)
    assert float(dominant_frequency(x, fps=30.0)) == pytest.approx(0.5, abs=0.02)


@pytest.mark.parametrize("f", [0.9, 3.7, 11.3, 14.2])
def test_dominant_frequency_of_a_cosine(f):
    k = np.arange(200)
    x = 1.0 + 0.3 * np.cos(2 * np.pi * f * k / 30.0 + 0.4)
    assert float(dominant_frequency(x, fps=30.0)) == pytest.approx(f, abs=0.01)


def test_dominant_frequency_broadcasts_and_nan():
    k = np.arange(200)
    freqs = np.array([[2.0, 5.0, 7.5], [1.25, 9.0, 12.0]])
    x = 2.0 + np.cos(2 * np.pi * freqs[None, :, :] * k[:, None, None] / 30.0)
    x[:, 1, 2] = 4.0  # steady series
    x[17, 0, 1] = np.nan
    out = dominant_frequency(x, fps=30.0)
    assert out.shape == (2, 3)
    assert np.isnan(out[0, 1])
    assert out[1, 2] == 0.0
    mask = np.ones((2, 3), bool)
    mask[0, 1] = mask[1, 2] = False
    np.testing.assert_allclose(out[mask], freqs[mask], atol=0.01)


def test_dominant_frequency_steady_inf_and_short():
    assert float(dominant_frequency(np.full(50, 3.0), fps=30.0)) == 0.0
    assert float(dominant_frequency(np.zeros(50), fps=30.0)) == 0.0
    assert math.isnan(float(dominant_frequency([1.0, 2.0, np.inf, 1.0, 2.0], fps=30.0)))
    with pytest.raises(ParameterError, match=r"x must hold at least 4 frames on axis 0"):
        dominant_frequency([1.0, 2.0, 3.0], fps=30.0)
    with pytest.raises(ParameterError, match=r"x must hold at least 4 frames"):
        dominant_frequency(5.0, fps=30.0)
    with pytest.raises(ParameterError, match=r"fps must be > 0"):
        dominant_frequency(np.arange(10.0), fps=0.0)
