"""mean, minimum, maximum, period_s, fundamental_hz, breakpoints and to_dict of every light.

Expected values are closed forms from ``docs/design.md``, "Light models" (stated per test), the
steady-state levels of the independent RC reference in ``_reference_waveforms``, or the kink
sets that reference derives from the definitions.
"""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from _reference_waveforms import CASES, reference, time_scale
from _reference_waveforms import rc_steady_state as ref_rc_steady_state

from flickervideo.light import (
    KINDS,
    PWM,
    Blink,
    Constant,
    Light,
    RectifiedAC,
    Scaled,
    Schedule,
    Sum,
    Tabulated,
    from_dict,
)

# -- mean ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    # linear 0.09: the largest ramp that fits D = 0.8 with margin (the exact fit 2H = 1 - D is
    # tested in test_light_errors)
    ("edge", "hlc"),
    [("step", 0.0), ("linear", 0.05), ("linear", 0.09), ("rc", 0.02), ("rc", 0.7)],
)
@pytest.mark.parametrize("duty", [0.2, 0.5, 0.8])
def test_pwm_mean_is_offset_plus_contrast_duty(edge, hlc, duty):
    """``docs/design.md``, "PWM", and the pwm docstring: every edge keeps the time average offset +
    contrast D."""
    light = PWM(
        frequency_hz=90,
        duty_cycle=duty,
        edge=edge,
        hlc=hlc,
        offset=0.3,
        contrast=2.0,
        phase_deg=12.0,
    )
    assert light.mean() == pytest.approx(0.3 + 2.0 * duty, rel=1e-13)


@pytest.mark.parametrize(
    ("rect", "dimming", "c", "unit_mean"),
    [
        # closed forms: mean of |sin| = 2/pi; each half cycle keeps int_c^1 sin(pi v) dv =
        # (1 + cos(pi c))/pi under leading or trailing cuts; half wave conducts half the time
        ("full", "none", 0.0, 2 / math.pi),
        ("half", "none", 0.0, 1 / math.pi),
        ("full", "leading", 0.3, (1 + math.cos(0.3 * math.pi)) / math.pi),
        ("full", "trailing", 0.3, (1 + math.cos(0.3 * math.pi)) / math.pi),
        ("full", "leading", 0.8, (1 + math.cos(0.8 * math.pi)) / math.pi),
        ("half", "leading", 0.5, 1 / (2 * math.pi)),
        ("half", "trailing", 0.9, (1 + math.cos(0.9 * math.pi)) / (2 * math.pi)),
    ],
)
def test_ac_mean_closed_form(rect, dimming, c, unit_mean):
    light = RectifiedAC(
        mains_hz=50,
        rectification=rect,
        dimming=dimming,
        dimming_cycle=c,
        offset=0.1,
        contrast=3.0,
        phase_deg=77.0,
    )
    assert light.mean() == pytest.approx(0.1 + 3.0 * unit_mean, rel=1e-13)


def test_tabulated_mean_is_trapezoid_area_over_cycle():
    """Piecewise linear samples (0,0) (1,2) (3,2) (4,0) over a 4 s cycle: area 6, mean 1.5.

    With cycle_s = 8 the shape is followed by 4 s at 0 (wrap from 0 back to 0): mean 0.75.
    """
    t, y = (0.0, 1.0, 3.0, 4.0), (0.0, 2.0, 2.0, 0.0)
    assert Tabulated(time_s=t, level=y).mean() == pytest.approx(1.5, rel=1e-14)
    assert Tabulated(time_s=t, level=y, cycle_s=8.0).mean() == pytest.approx(0.75, rel=1e-14)
    # offset + contrast and frequency rescaling: 0.5 + 2 * 1.5; the time scale does not matter
    tab = Tabulated(time_s=t, level=y, frequency_hz=300.0, offset=0.5, contrast=2.0)
    assert tab.mean() == pytest.approx(3.5, rel=1e-14)


def test_composite_means():
    """Sum: sum of means; Scaled: factor x mean; Schedule: last segment (its docstring, the
    long-run average); Blink: duty x carrier mean (its docstring); Constant: the level."""
    pwm = PWM(frequency_hz=90, duty_cycle=0.3)  # mean 0.3
    ac = RectifiedAC(mains_hz=50)  # mean 2/pi
    assert Constant(0.7).mean() == 0.7
    assert Sum((Constant(0.2), pwm, ac)).mean() == pytest.approx(0.5 + 2 / math.pi, rel=1e-14)
    assert (0.5 * ac).mean() == pytest.approx(1 / math.pi, rel=1e-14)
    sched = Schedule((Constant(5.0), pwm), change_times_s=(1.0,))
    assert sched.mean() == pytest.approx(0.3, rel=1e-14)
    assert Blink(pwm, frequency_hz=1.5, duty_cycle=0.4).mean() == pytest.approx(0.12, rel=1e-14)


def test_schedule_and_blink_means_are_long_run_averages():
    """Over a long window the integral per second tends to mean(): the schedule's early
    segments and the blink's phase contribute O(1/span)."""
    pwm = PWM(frequency_hz=90, duty_cycle=0.3, edge="rc", hlc=0.1)
    sched = Schedule((Constant(5.0), pwm), change_times_s=(1.0,))
    span = 1e4
    assert float(sched.integral(0.0, span)) / span == pytest.approx(sched.mean(), abs=5.0 / span)
    blink = Blink(pwm, frequency_hz=1.5, duty_cycle=0.4)
    # whole envelope periods (2/3 s) at 90 Hz = 60 whole carrier periods: exact
    k = 300
    assert float(blink.integral(0.0, k / 1.5)) / (k / 1.5) == pytest.approx(blink.mean(), rel=1e-10)


# -- minimum / maximum -------------------------------------------------------------------------


@pytest.mark.parametrize(("duty", "hlc"), [(0.25, 0.1), (0.8, 0.5), (0.5, 0.01), (0.3, 1.5)])
def test_rc_extremes_are_steady_state_levels(duty, hlc):
    """``docs/design.md``, "PWM": the rc waveform is lowest at u = 0 (v0) and highest at u = D (vD);
    the reference finds v0, vD by iterating the low-pass's one-period map, not from a closed
    form."""
    v0, vd = ref_rc_steady_state(duty, hlc / math.log(2.0))
    light = PWM(frequency_hz=90, duty_cycle=duty, edge="rc", hlc=hlc, offset=0.2, contrast=1.5)
    assert light.minimum() == pytest.approx(0.2 + 1.5 * v0, rel=1e-12, abs=1e-15)
    assert light.maximum() == pytest.approx(0.2 + 1.5 * vd, rel=1e-12)
    # and the waveform passes through them: value at u = 0 and just before u = D
    assert float(light.value(0.0)) == pytest.approx(light.minimum(), rel=1e-12, abs=1e-15)
    assert float(light.value(duty / 90 * (1 - 1e-12))) == pytest.approx(light.maximum(), rel=1e-9)


@pytest.mark.parametrize("edge,hlc", [("step", 0.0), ("linear", 0.1)])
def test_pwm_step_and_linear_extremes(edge, hlc):
    """Both reach 0 and 1 (``docs/design.md``, "PWM"): minimum offset, maximum offset + contrast."""
    light = PWM(frequency_hz=90, duty_cycle=0.4, edge=edge, hlc=hlc, offset=0.2, contrast=1.5)
    assert (light.minimum(), light.maximum()) == (0.2, pytest.approx(1.7, rel=1e-15))


@pytest.mark.parametrize(
    ("dimming", "c", "peak"),
    [
        # the crest sin(pi/2) = 1 survives a cut of at most half the half cycle; a deeper cut
        # leaves the highest conducting point at sin(pi c)
        ("none", 0.0, 1.0),
        ("leading", 0.3, 1.0),
        ("leading", 0.5, 1.0),
        ("leading", 0.8, math.sin(0.8 * math.pi)),
        ("trailing", 0.7, math.sin(0.7 * math.pi)),
    ],
)
@pytest.mark.parametrize("rect", ["full", "half"])
def test_ac_extremes(rect, dimming, c, peak):
    light = RectifiedAC(
        mains_hz=60, rectification=rect, dimming=dimming, dimming_cycle=c, offset=0.1, contrast=2.0
    )
    assert light.minimum() == pytest.approx(0.1, abs=1e-15)
    assert light.maximum() == pytest.approx(0.1 + 2.0 * peak, rel=1e-14)


def test_tabulated_and_composite_extremes():
    """Tabulated: sample extremes; Sum: sum of extremes (exact for DC + one varying part);
    Scaled: factor x; Schedule: over all segments; Blink: 0 (envelope off) to carrier max."""
    tab = Tabulated(time_s=(0, 1, 2, 3), level=(0.5, 3.0, 0.2, 0.5), offset=1.0, contrast=2.0)
    assert (tab.minimum(), tab.maximum()) == (pytest.approx(1.4), pytest.approx(7.0))
    pwm = PWM(frequency_hz=90, duty_cycle=0.3, offset=0.1)
    s = Constant(0.2) + pwm
    assert (s.minimum(), s.maximum()) == (pytest.approx(0.3), pytest.approx(1.3))
    sc = 3.0 * pwm
    assert (sc.minimum(), sc.maximum()) == (pytest.approx(0.3), pytest.approx(3.3))
    sched = Schedule((Constant(0.05), pwm, Constant(2.0)), change_times_s=(0.0, 1.0))
    assert (sched.minimum(), sched.maximum()) == (0.05, 2.0)
    blink = Blink(Constant(0.2) + pwm)
    assert (blink.minimum(), blink.maximum()) == (0.0, pytest.approx(1.3))
    assert (Constant(0.4).minimum(), Constant(0.4).maximum()) == (0.4, 0.4)


# -- period and fundamental ----------------------------------------------------------------------


_PWM90 = PWM(frequency_hz=90, duty_cycle=0.3)


@pytest.mark.parametrize(
    ("light", "period"),
    [
        (_PWM90, 1 / 90),
        (PWM(frequency_hz=90, duty_cycle=0.3, edge="rc", hlc=0.2, phase_deg=50), 1 / 90),
        # docs/design.md, "Rectified AC": full wave |sin| flickers at 2 f; half wave at f
        (RectifiedAC(mains_hz=50), 1 / 100),
        (RectifiedAC(mains_hz=60, dimming="leading", dimming_cycle=0.4), 1 / 120),
        (RectifiedAC(mains_hz=50, rectification="half"), 1 / 50),
        (Tabulated(time_s=(0, 0.004, 0.01), level=(0, 1, 0)), 0.01),
        (Tabulated(time_s=(0, 0.004), level=(0, 1), cycle_s=0.02), 0.02),
        (Tabulated(time_s=(0, 0.004, 0.01), level=(0, 1, 0), frequency_hz=250), 1 / 250),
        (Constant(1.0), None),
        # a DC part does not change the period; two parts of one period keep it
        (Constant(0.2) + _PWM90, 1 / 90),
        (PWM(frequency_hz=100, duty_cycle=0.5) + RectifiedAC(mains_hz=50), 1 / 100),
        # 90 Hz and 100 Hz flicker share no period the model reports
        (_PWM90 + RectifiedAC(mains_hz=50), None),
        (0.5 * RectifiedAC(mains_hz=50), 1 / 100),
        (Schedule((_PWM90,)), 1 / 90),
        (Schedule((Constant(0.0), _PWM90), change_times_s=(1.0,)), None),
        (Blink(Constant(1.0), frequency_hz=1.5), 1 / 1.5),
        (Blink(_PWM90, frequency_hz=1.5), None),
    ],
    ids=lambda x: type(x).__name__ if isinstance(x, Light) else None,
)
def test_period_and_fundamental(light, period):
    if period is None:
        assert light.period_s is None
        assert light.fundamental_hz is None
    else:
        assert light.period_s == pytest.approx(period, rel=1e-14)
        assert light.fundamental_hz == pytest.approx(1 / period, rel=1e-14)


def test_full_wave_fundamental_is_twice_mains():
    """``docs/design.md``, "Rectified AC": full-wave rectified AC flickers at 2 x mains_hz."""
    assert RectifiedAC(mains_hz=50).fundamental_hz == pytest.approx(100.0, rel=1e-15)
    assert RectifiedAC(mains_hz=60, rectification="half").fundamental_hz == pytest.approx(60.0)


# cases with a period: not schedules, blinks of a flickering carrier, the constant, the 90 Hz +
# 100 Hz sum, or the nested case (a blink inside); test_period_and_fundamental covers None
_PERIODIC = [
    n
    for n in CASES
    if CASES[n]["kind"] not in ("schedule", "blink", "constant")
    and n not in ("sum_pwm_ac", "nested")
]


@pytest.mark.parametrize("name", _PERIODIC)
def test_period_is_a_period_of_the_reference(name):
    """L(t + period_s) = L(t) for the reference waveform."""
    light, ref = from_dict(CASES[name]), reference(CASES[name])
    T = light.period_s
    assert T is not None
    for t in np.linspace(-1.0, 1.0, 97) + 1.234e-5:
        t = float(t)
        if ref.jumps(t - 1e-9, t + T + 1e-9):
            continue
        assert ref.level(t + T) == pytest.approx(ref.level(t), rel=1e-9, abs=1e-12)
    # and no shorter period: the reference differs half a period later somewhere
    diffs = [abs(ref.level(t + T / 2) - ref.level(t)) for t in np.linspace(0, T, 50)]
    assert max(diffs) > 1e-3


# -- breakpoints -------------------------------------------------------------------------------


def _covered(xs, ys, tol):
    ys = np.asarray(ys)
    return all(ys.size and np.min(np.abs(ys - x)) <= tol for x in xs)


@pytest.mark.parametrize("name", list(CASES))
def test_breakpoints_match_reference_kinks(name):
    """breakpoints(a, b) is the set of kinks the reference derives from ``docs/design.md``, "Light
    models": edges (0, D; linear also 2H, D + 2H), AC zero crossings, cuts and crests, tabulated
    samples, schedule changes, blink envelope edges; sorted and inside [a, b]."""
    light, ref = from_dict(CASES[name]), reference(CASES[name])
    T = time_scale(ref)
    for a in (-0.3137, 0.00123, 0.6543, 2.5):
        b = a + 5 * T
        bp = light.breakpoints(a, b)
        assert isinstance(bp, np.ndarray)
        assert np.all(np.diff(bp) > 0)
        assert np.all((bp >= a) & (bp <= b))
        want = ref.kinks(a, b)
        tol = 1e-12 * (1 + abs(b))
        assert _covered(bp, want, tol) or (bp.size == 0 and not want), (bp, want)
        assert _covered(want, bp, tol) or not want, (bp, want)


# Sums of two varying waveforms are smooth between breakpoints but may turn inside an interval
# (a rising RC edge plus a falling AC half wave); Light.breakpoints promises monotonic pieces
# for single waveforms only.
_SUMS_OF_WAVEFORMS = ("sum_pwm_ac", "nested")


@pytest.mark.parametrize("name", [n for n in CASES if n not in _SUMS_OF_WAVEFORMS])
def test_light_is_monotonic_between_breakpoints(name):
    """Light.breakpoints docstring: between two consecutive breakpoints a single waveform is
    smooth and monotonic. Checked on 200 reference samples inside each interval."""
    light, ref = from_dict(CASES[name]), reference(CASES[name])
    T = time_scale(ref)
    bad = []
    # windows before, across and after the schedule's change times (-0.5, 0.2, 0.7)
    for a in (-0.5137, -0.3137, 0.18, 0.69):
        b = a + 6 * T
        pts = np.concatenate([[a], light.breakpoints(a, b), [b]])
        for lo, hi in itertools.pairwise(pts):
            if hi - lo < 1e-12:
                continue
            ts = np.linspace(lo, hi, 202)[1:-1]
            dv = np.diff([ref.level(float(t)) for t in ts])
            if np.any(dv > 1e-12) and np.any(dv < -1e-12):
                bad.append((lo, hi))
    assert not bad, f"L not monotonic on {bad}"


def test_breakpoints_of_pwm_by_hand():
    """PWM 100 Hz, D = 0.25, phase 90 deg (a quarter-period delay): edges at
    (n + 1/4 + {0, D}) / f = 2.5 ms, 5 ms, 12.5 ms, 15 ms in [0, 16 ms]."""
    light = PWM(frequency_hz=100, duty_cycle=0.25, phase_deg=90)
    np.testing.assert_allclose(light.breakpoints(0.0, 0.016), [0.0025, 0.005, 0.0125, 0.015])
    assert light.breakpoints(0.02, 0.01).size == 0  # an empty range
    assert Constant(1.0).breakpoints(0.0, 1.0).size == 0


# -- to_dict / from_dict -------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(CASES))
def test_to_dict_from_dict_round_trip(name):
    """from_dict(light.to_dict()) rebuilds an equal light, also through JSON (provenance)."""
    light = from_dict(CASES[name])
    d = light.to_dict()
    assert d["kind"] == CASES[name]["kind"]
    assert d["kind"] in KINDS
    again = from_dict(json.loads(json.dumps(d)))
    assert again == light
    assert again.to_dict() == d
    t0 = np.linspace(-1.0, 1.0, 33)
    np.testing.assert_array_equal(again.integral(t0, t0 + 0.0137), light.integral(t0, t0 + 0.0137))


def test_from_dict_matches_constructors():
    """The registry maps each kind to its class and passes the parameters through unchanged."""
    pwm = PWM(frequency_hz=90, duty_cycle=0.3, edge="rc", hlc=0.1, offset=0.1, phase_deg=5)
    ac = RectifiedAC(mains_hz=50, rectification="half", dimming="trailing", dimming_cycle=0.2)
    tab = Tabulated(time_s=(0, 0.001, 0.003), level=(0, 1, 0.2), cycle_s=0.005, frequency_hz=150)
    built = {
        "pwm": pwm,
        "ac": ac,
        "constant": Constant(0.4),
        "tabulated": tab,
        "sum": Sum((Constant(0.4), pwm)),
        "scaled": Scaled(ac, factor=2.5),
        "schedule": Schedule((Constant(0.0), pwm, ac), change_times_s=(0.5, 1.0)),
        "blink": Blink(Sum((pwm, ac)), frequency_hz=1.2, duty_cycle=0.6, phase_deg=10),
    }
    assert set(built) == set(KINDS)
    for kind, light in built.items():
        assert type(light) is KINDS[kind]
        spec = light.to_dict()
        assert spec["kind"] == kind
        assert from_dict(spec) == light
    assert (
        from_dict(
            {
                "kind": "pwm",
                "frequency_hz": 90,
                "duty_cycle": 0.3,
                "edge": "rc",
                "hlc": 0.1,
                "offset": 0.1,
                "phase_deg": 5,
            }
        )
        == pwm
    )
    nested = from_dict(
        {
            "kind": "schedule",
            "lights": [
                {"kind": "constant", "level": 0.0},
                {
                    "kind": "blink",
                    "carrier": {"kind": "scaled", "light": pwm.to_dict(), "factor": 2.0},
                },
            ],
            "change_times_s": [1.0],
        }
    )
    assert nested == Schedule((Constant(0.0), Blink(Scaled(pwm, 2.0))), change_times_s=(1.0,))


def test_to_dict_lists_every_parameter():
    """to_dict is the full parameter set (provenance): every constructor field, nothing else."""
    assert PWM(frequency_hz=90, duty_cycle=0.3).to_dict() == {
        "kind": "pwm",
        "frequency_hz": 90.0,
        "duty_cycle": 0.3,
        "edge": "step",
        "hlc": 0.0,
        "offset": 0.0,
        "contrast": 1.0,
        "phase_deg": 0.0,
    }
    assert RectifiedAC(mains_hz=50).to_dict() == {
        "kind": "ac",
        "mains_hz": 50.0,
        "rectification": "full",
        "dimming": "none",
        "dimming_cycle": 0.0,
        "offset": 0.0,
        "contrast": 1.0,
        "phase_deg": 0.0,
    }
    assert Tabulated(time_s=(0, 1), level=(1, 2)).to_dict() == {
        "kind": "tabulated",
        "time_s": [0.0, 1.0],
        "level": [1.0, 2.0],
        "cycle_s": None,
        "frequency_hz": None,
        "offset": 0.0,
        "contrast": 1.0,
        "phase_deg": 0.0,
    }
    assert Constant(2).to_dict() == {"kind": "constant", "level": 2.0}
