"""Every parameter error of the light models, matched on its message.

STYLE item 7: messages name the parameter, the value and what is allowed
(``duty_cycle must be in (0, 1), got 1.2``); item 3: choices by name list the valid names
(``edge 'square' is invalid, it must be one of ('step', 'linear', 'rc')``). The allowed ranges
come from ``docs/design.md``, "Light models" and the constructors' docstrings.
"""

from __future__ import annotations

import dataclasses
import re
import warnings

import numpy as np
import pytest

from flickervideo.errors import FlickerVideoError, InputError, ParameterError, SceneError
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

NAN, INF = float("nan"), float("inf")


def _raises(message):
    return pytest.raises(ParameterError, match=re.escape(message))


def test_error_hierarchy():
    """STYLE item 7: one root; ParameterError is also a ValueError, InputError an OSError."""
    assert issubclass(ParameterError, ValueError)
    assert issubclass(ParameterError, FlickerVideoError)
    assert issubclass(SceneError, FlickerVideoError)
    assert issubclass(InputError, OSError) and issubclass(InputError, FlickerVideoError)
    with pytest.raises(ValueError, match="duty_cycle"):
        PWM(frequency_hz=90, duty_cycle=2)
    with pytest.raises(FlickerVideoError, match="duty_cycle"):
        PWM(frequency_hz=90, duty_cycle=2)


# -- PWM -----------------------------------------------------------------------------------------


def _pwm(**kw):
    return PWM(**{"frequency_hz": 90.0, "duty_cycle": 0.3, **kw})


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"duty_cycle": 1.2}, "duty_cycle must be in (0, 1), got 1.2"),
        ({"duty_cycle": 1.0}, "duty_cycle must be in (0, 1), got 1.0"),
        ({"duty_cycle": 0}, "duty_cycle must be in (0, 1), got 0"),
        ({"duty_cycle": -0.5}, "duty_cycle must be in (0, 1), got -0.5"),
        ({"duty_cycle": NAN}, "duty_cycle must be a finite number, got nan"),
        ({"duty_cycle": "half"}, "duty_cycle must be a number, got 'half'"),
        ({"duty_cycle": True}, "duty_cycle must be a number, got True"),
        ({"duty_cycle": None}, "duty_cycle must be a number, got None"),
        ({"frequency_hz": 0}, "frequency_hz must be > 0, got 0"),
        ({"frequency_hz": -90}, "frequency_hz must be > 0, got -90"),
        ({"frequency_hz": INF}, "frequency_hz must be a finite number, got inf"),
        ({"frequency_hz": NAN}, "frequency_hz must be a finite number, got nan"),
        (
            {"edge": "square"},
            "edge 'square' is invalid, it must be one of ('step', 'linear', 'rc')",
        ),
        ({"edge": "RC"}, "edge 'RC' is invalid, it must be one of ('step', 'linear', 'rc')"),
        ({"edge": None}, "edge None is invalid, it must be one of ('step', 'linear', 'rc')"),
        ({"edge": "step", "hlc": 0.1}, "hlc must be 0 for edge 'step', got 0.1"),
        ({"edge": "rc", "hlc": -0.01}, "hlc must be >= 0, got -0.01"),
        ({"edge": "rc", "hlc": NAN}, "hlc must be a finite number, got nan"),
        ({"edge": "linear", "hlc": INF}, "hlc must be a finite number, got inf"),
        # docs/design.md, "PWM": linear edges need 2H <= D and D + 2H <= 1
        (
            {"edge": "linear", "hlc": 0.2},
            "hlc must be <= min(duty_cycle, 1 - duty_cycle) / 2 = 0.15",
        ),
        (
            {"edge": "linear", "hlc": 0.06, "duty_cycle": 0.9},
            "hlc must be <= min(duty_cycle, 1 - duty_cycle) / 2 = 0.05 for linear edges",
        ),
        ({"offset": -0.1}, "offset must be >= 0, got -0.1"),
        ({"contrast": -1}, "contrast must be >= 0, got -1"),
        ({"offset": INF}, "offset must be a finite number, got inf"),
        ({"contrast": NAN}, "contrast must be a finite number, got nan"),
        ({"phase_deg": NAN}, "phase_deg must be a finite number, got nan"),
        ({"phase_deg": -INF}, "phase_deg must be a finite number, got -inf"),
    ],
)
def test_pwm_errors(kwargs, message):
    with _raises(message):
        _pwm(**kwargs)


@pytest.mark.parametrize(
    ("duty", "hlc"),
    [
        (0.2, 0.1),  # 2H = D: the rise ends where the fall starts
        (0.8, 0.1),  # D + 2H = 1 (0.8 + 0.2 == 1.0 in float64 too)
        (0.7, 0.15),  # D + 2H = 1
        (0.5, 0.25),  # both at once
    ],
)
def test_linear_hlc_that_just_fits_is_accepted(duty, hlc):
    """``docs/design.md``, "PWM": linear edges require 2H <= D and D + 2H <= 1, both inclusive. The
    ramps then meet exactly and the mean is still D."""
    light = _pwm(duty_cycle=duty, edge="linear", hlc=hlc)
    assert light.mean() == pytest.approx(duty, rel=1e-14)


def test_subnormal_hlc_is_quiet():
    """hlc >= 0 is allowed (PWM docstring), so a vanishing hlc must act as the step (the H -> 0
    limit) without numpy overflow warnings (the project's pytest turns them into errors)."""
    for edge in ("linear", "rc"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            light = _pwm(edge=edge, hlc=5e-324)
            got = float(light.integral(0.001, 0.0123))
            val = float(light.value(0.001))
        step = _pwm()
        assert got == pytest.approx(float(step.integral(0.001, 0.0123)), rel=1e-12)
        assert val == float(step.value(0.001))


def test_numpy_scalar_parameters_print_as_numbers():
    """Parameters swept with numpy (np.float64) must read like the documented message
    ``duty_cycle must be in (0, 1), got 1.2``, not like ``got np.float64(1.2)``."""
    with _raises("duty_cycle must be in (0, 1), got 1.2"):
        _pwm(duty_cycle=np.float64(1.2))
    with _raises("frequency_hz must be > 0, got -5.0"):
        _pwm(frequency_hz=np.float64(-5.0))


def test_lights_are_frozen():
    light = _pwm()
    with pytest.raises(dataclasses.FrozenInstanceError):
        light.duty_cycle = 0.5  # type: ignore[misc]


# -- RectifiedAC -----------------------------------------------------------------------------------


def _ac(**kw):
    return RectifiedAC(**{"mains_hz": 50.0, **kw})


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mains_hz": 0}, "mains_hz must be > 0, got 0"),
        ({"mains_hz": -50}, "mains_hz must be > 0, got -50"),
        ({"mains_hz": NAN}, "mains_hz must be a finite number, got nan"),
        (
            {"rectification": "quarter"},
            "rectification 'quarter' is invalid, it must be one of ('full', 'half')",
        ),
        (
            {"dimming": "middle"},
            "dimming 'middle' is invalid, it must be one of ('none', 'leading', 'trailing')",
        ),
        ({"dimming_cycle": 0.2}, "dimming_cycle must be 0 when dimming is 'none', got 0.2"),
        ({"dimming": "leading", "dimming_cycle": 1.0}, "dimming_cycle must be in [0, 1), got 1.0"),
        (
            {"dimming": "trailing", "dimming_cycle": -0.1},
            "dimming_cycle must be in [0, 1), got -0.1",
        ),
        (
            {"dimming": "leading", "dimming_cycle": NAN},
            "dimming_cycle must be a finite number, got nan",
        ),
        ({"offset": -1}, "offset must be >= 0, got -1"),
        ({"contrast": -0.5}, "contrast must be >= 0, got -0.5"),
        ({"phase_deg": INF}, "phase_deg must be a finite number, got inf"),
    ],
)
def test_ac_errors(kwargs, message):
    with _raises(message):
        _ac(**kwargs)


def test_ac_dimming_cycle_zero_is_allowed_with_any_dimming():
    """c in [0, 1): c = 0 with leading or trailing dimming is the undimmed lamp."""
    for dimming in ("leading", "trailing"):
        assert _ac(dimming=dimming, dimming_cycle=0.0).mean() == pytest.approx(_ac().mean())


# -- Constant, Sum, Scaled, Schedule, Blink -------------------------------------------------------


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Constant(-1), "level must be >= 0, got -1"),
        (lambda: Constant(NAN), "level must be a finite number, got nan"),
        (lambda: Constant("dim"), "level must be a number, got 'dim'"),
        (lambda: Sum(()), "lights must hold at least one light, got none"),
        (lambda: Sum((Constant(1), 3)), "lights[1] must be a Light, got 3"),
        (lambda: Scaled(Constant(1), factor=-2), "factor must be >= 0, got -2"),
        (lambda: Scaled(Constant(1), factor=INF), "factor must be a finite number, got inf"),
        (lambda: Scaled("lamp", factor=2), "must be a Light, got 'lamp'"),
        (lambda: Schedule(()), "lights must hold at least one light, got none"),
        (
            lambda: Schedule((Constant(0), Constant(1)), change_times_s=()),
            "change_times_s must hold one time fewer than lights (1), got 0",
        ),
        (
            lambda: Schedule((Constant(0), Constant(1)), change_times_s=(1.0, 2.0)),
            "change_times_s must hold one time fewer than lights (1), got 2",
        ),
        (
            lambda: Schedule((Constant(0),) * 3, change_times_s=(2.0, 1.0)),
            "change_times_s must be strictly increasing, got change_times_s[1] = 1.0 after 2.0",
        ),
        (
            lambda: Schedule((Constant(0),) * 3, change_times_s=(1.0, 1.0)),
            "change_times_s must be strictly increasing, got change_times_s[1] = 1.0 after 1.0",
        ),
        (
            lambda: Schedule((Constant(0),) * 2, change_times_s=(NAN,)),
            "change_times_s[0] must be a finite number, got nan",
        ),
        (
            lambda: Schedule((Constant(0), "x"), change_times_s=(1.0,)),
            "lights[1] must be a Light, got 'x'",
        ),
        (lambda: Blink(Constant(1), frequency_hz=0), "frequency_hz must be > 0, got 0"),
        (lambda: Blink(Constant(1), duty_cycle=1.0), "duty_cycle must be in (0, 1), got 1.0"),
        (lambda: Blink(Constant(1), duty_cycle=0.0), "duty_cycle must be in (0, 1), got 0.0"),
        (lambda: Blink(Constant(1), phase_deg=NAN), "phase_deg must be a finite number, got nan"),
        (lambda: Blink(0.5), "must be a Light, got 0.5"),
    ],
)
def test_composite_errors(build, message):
    with _raises(message):
        build()


# -- registry --------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        (
            {"kind": "laser"},
            "kind 'laser' is invalid, it must be one of ('pwm', 'ac', 'constant', 'tabulated', "
            "'sum', 'scaled', 'schedule', 'blink')",
        ),
        ({"frequency_hz": 90}, "a light needs a 'kind' key (one of pwm, ac, constant, tabulated"),
        (
            {"kind": "pwm", "frequency_hz": 90, "duty_cycle": 0.3, "freq": 1},
            "light of kind 'pwm': ",
        ),
        ({"kind": "constant", "level": 1, "colour": "red"}, "unexpected keyword argument 'colour'"),
        ({"kind": "pwm", "frequency_hz": 90}, "light of kind 'pwm': "),
        (
            {"kind": "pwm", "frequency_hz": 90, "duty_cycle": 1.2},
            "duty_cycle must be in (0, 1), got 1.2",
        ),
        (
            {"kind": "sum", "lights": [{"kind": "constant", "level": 1}, {"kind": "nope"}]},
            "kind 'nope' is invalid, it must be one of (",
        ),
        (
            {"kind": "blink", "carrier": {"kind": "ac", "mains_hz": -1}},
            "mains_hz must be > 0, got -1",
        ),
    ],
)
def test_registry_errors(spec, message):
    with _raises(message):
        from_dict(spec)


def test_registry_unknown_parameter_names_it():
    with pytest.raises(
        ParameterError, match=r"light of kind 'pwm': .*unexpected keyword argument 'freq'"
    ):
        from_dict({"kind": "pwm", "frequency_hz": 90, "duty_cycle": 0.3, "freq": 1})
    with pytest.raises(ParameterError, match=r"light of kind 'pwm': .*'duty_cycle'"):
        from_dict({"kind": "pwm", "frequency_hz": 90})


def test_registry_refuses_non_mappings():
    for spec in (3, "pwm", [("kind", "pwm")]):
        with _raises("a light must be a mapping with a 'kind' key, got"):
            from_dict(spec)  # type: ignore[arg-type]


# -- times -----------------------------------------------------------------------------------------


_ALL = [
    _pwm(),
    _ac(),
    Constant(1.0),
    Tabulated(time_s=(0, 1), level=(0, 1)),
    Constant(1.0) + _pwm(),
    Schedule((Constant(0.0), _ac()), change_times_s=(1.0,)),
    Blink(_pwm()),
]


@pytest.mark.parametrize("light", _ALL, ids=lambda x: type(x).__name__)
def test_non_numeric_times(light):
    with _raises("t0 must be an array of times in seconds, got 'noon'"):
        light.integral("noon", 1.0)
    with _raises("t1 must be an array of times in seconds, got 'later'"):
        light.integral(0.0, "later")
    with _raises("t must be an array of times in seconds, got 'x'"):
        light.value("x")


def test_integral_shapes_that_do_not_broadcast():
    """Windows whose starts and ends cannot broadcast are an error, not a silent guess."""
    for light in _ALL:
        with pytest.raises(ValueError, match="broadcast"):
            light.integral(np.zeros(3), np.ones(4))
