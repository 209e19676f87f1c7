"""The parameter rules of ``flickervideo._checks``: one rule for a scalar and for an array.

Where the expected values come from: the rules as the module docstring states them (a number
gives a float, an array of one or more dimensions, a list or a tuple a new float64 array; a
refusal names the parameter, the value and what is allowed, and for an array the first
offending element's index), the interval's brackets written out by hand, and the messages of a
scene file for the same bounds (``flickervideo.config``), which must read word for word as the
model's: one wording wherever a bound is met.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flickervideo._checks import (
    check_finite,
    check_interval,
    check_non_negative,
    check_positive,
    is_not_one_of,
    must_be,
    must_be_in,
)
from flickervideo.errors import ParameterError, SceneError
from flickervideo.scene import scene_from_dict


def test_the_words_of_each_rule():
    assert must_be(">", 0) == "must be > 0"
    assert must_be("<=", 2.5e-7) == "must be <= 2.5e-07"
    assert must_be_in(0, 1) == "must be in (0, 1)"
    assert must_be_in(0, 1, closed_low=True) == "must be in [0, 1)"
    assert must_be_in(8, 24, closed_low=True, closed_high=True) == "must be in [8, 24]"
    said = "'sq' is invalid, it must be one of ('step', 'rc')"
    assert is_not_one_of("sq", ("step", "rc")) == said
    said = "3 is invalid, it must be one of ('a') or a gamma > 0"
    assert is_not_one_of(3, ("a",), more="or a gamma > 0") == said


@pytest.mark.parametrize("value", [2, 2.0, np.float32(2.0), np.int64(2), np.array(2.0)])
def test_a_scalar_gives_a_float(value):
    for out in (
        check_finite("x", value),
        check_positive("x", value),
        check_non_negative("x", value),
        check_interval("x", value, 0, 3),
    ):
        assert type(out) is float and out == 2.0


@pytest.mark.parametrize(
    "value", [[0.5, 2], (0.5, 2), np.array([0.5, 2]), np.array([[0.5], [2]], dtype=np.float32)]
)
def test_an_array_gives_a_new_float64_array_of_its_shape(value):
    out = check_positive("x", value)
    assert isinstance(out, np.ndarray) and out.dtype == np.float64
    assert out.shape == np.shape(value) and out.reshape(-1).tolist() == [0.5, 2.0]
    assert out is not value and not np.shares_memory(out, np.asarray(value))


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda v: check_positive("f", v), "f must be > 0, got {}"),
        (lambda v: check_non_negative("f", v), "f must be >= 0, got {}"),
        (lambda v: check_interval("f", v, 0, 1, closed_high=True), "f must be in (0, 1], got {}"),
    ],
)
def test_a_rule_reads_the_same_for_a_scalar_and_an_array(call, message):
    bad = -1
    with pytest.raises(ParameterError) as scalar:
        call(bad)
    assert str(scalar.value) == message.format("-1") and scalar.value.param == "f"
    with pytest.raises(ParameterError) as one:  # one element: no index, as the scalar's
        call([bad])
    assert str(one.value) == str(scalar.value)
    with pytest.raises(ParameterError) as row:
        call([1, 1, bad])  # integers: shown as given
    assert str(row.value) == message.format("-1") + " at index 2"
    with pytest.raises(ParameterError) as grid:
        call(np.array([[0.5, 0.5], [bad, 0.5]]))
    assert str(grid.value) == message.format("-1.0") + " at index (1, 0)"


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_nan_and_inf_are_refused_as_scalars_and_elements(value):
    with pytest.raises(ParameterError, match=rf"^x must be a finite number, got {value}$"):
        check_finite("x", value)
    with pytest.raises(
        ParameterError, match=rf"^x must be a finite number, got {value} at index 1"
    ):
        check_interval("x", [0.5, value], 0, 1)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("half", "x must be a number, got 'half'"),
        (True, "x must be a number, got True"),
        (None, "x must be a number, got None"),
        ([1, True], "x must be a number, got True at index 1"),
        ([1, "a"], "x must be a number, got 'a' at index 1"),
        ([[1], [2, 3]], "x must be a number or an array of numbers, got [[1], [2, 3]]"),
        (10**400, "x must be a finite number, got <an integer of 401 digits>"),
    ],
)
def test_what_is_not_a_number_is_refused(value, message):
    with pytest.raises(ParameterError) as info:
        check_positive("x", value)
    assert str(info.value) == message


@pytest.mark.parametrize(
    ("key", "value", "rule"),
    [
        (
            ("optics", "transmittance"),
            1.5,
            lambda v: check_interval("t", v, 0, 1, closed_high=True),
        ),
        (("sensor", "prnu"), 1.5, lambda v: check_interval("t", v, 0, 1, closed_low=True)),
        (("camera", "fps"), -1, lambda v: check_positive("t", v)),
        (("camera", "fps"), math.inf, lambda v: check_positive("t", v)),
        (("camera", "line_time_us"), -2, lambda v: check_non_negative("t", v)),
    ],
)
def test_a_bound_on_a_scene_key_reads_as_the_models_rule(key, value, rule):
    """The same bound, met in a file (pydantic, worded by config) or by a model (_checks)."""
    data = {"camera": {"width": 8, "height": 8, "fps": 30, "frames": 2, "exposure_ms": 1}}
    if key[0] in ("optics", "sensor"):
        data["sensor"] = {}
    data.setdefault(key[0], {})[key[1]] = value
    with pytest.raises(SceneError) as file:
        scene_from_dict(data)
    with pytest.raises(ParameterError) as model:
        rule(value)
    assert file.value.param == ".".join(key)
    assert file.value.detail == model.value.detail
