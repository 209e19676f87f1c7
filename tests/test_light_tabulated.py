"""Tabulated (measured) waveforms: construction, CSV reading, wrap-around and rescaling.

Expected numbers are hand closed forms of piecewise linear shapes (triangle and trapezoid areas,
linear interpolation), stated per test. ``docs/design.md``, "Constant, tabulated and combined
lights" (a measured periodic waveform, piecewise linear); Tabulated docstring: the first sample
falls on t = 0 at phase 0, a cycle longer than the samples' span wraps linearly to the first sample,
frequency_hz scales the time axis.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from flickervideo.errors import FlickerVideoError, InputError, ParameterError
from flickervideo.light import Tabulated


def _write(tmp_path, text, name="wave.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


# -- shapes --------------------------------------------------------------------------------------


def test_wrap_around_when_cycle_is_longer_than_samples():
    """Samples (0 ms, 0) (4 ms, 1) with cycle_s = 10 ms: a triangle rising over 4 ms and falling
    back to the first sample over the remaining 6 ms. Areas: 2 ms rising, 3 ms falling."""
    tab = Tabulated(time_s=(0.0, 0.004), level=(0.0, 1.0), cycle_s=0.01)
    np.testing.assert_allclose(
        tab.value([0.002, 0.004, 0.007, 0.0099, 0.01, 0.012]),
        [0.5, 1.0, 0.5, 0.1 / 6, 0.0, 0.5],
        rtol=1e-12,
        atol=1e-15,
    )
    assert float(tab.integral(0.0, 0.004)) == pytest.approx(0.002, rel=1e-12)
    assert float(tab.integral(0.004, 0.01)) == pytest.approx(0.003, rel=1e-12)
    assert float(tab.integral(-0.01, 0.02)) == pytest.approx(3 * 0.005, rel=1e-12)
    assert tab.mean() == pytest.approx(0.5, rel=1e-14)
    assert tab.period_s == pytest.approx(0.01)
    np.testing.assert_allclose(tab.breakpoints(0.0, 0.0101), [0.0, 0.004, 0.01], atol=1e-15)


def test_frequency_rescales_the_time_axis():
    """The same triangle played at 200 Hz: period 5 ms, rising over 2 ms, falling over 3 ms;
    value(1 ms) = 0.5, value(3.5 ms) = 1 - (0.7 - 0.4) / 0.6 = 0.5; one period has area 2.5 ms."""
    tab = Tabulated(time_s=(0.0, 0.004), level=(0.0, 1.0), cycle_s=0.01, frequency_hz=200.0)
    assert tab.period_s == pytest.approx(0.005, rel=1e-15)
    np.testing.assert_allclose(tab.value([0.001, 0.002, 0.0035]), [0.5, 1.0, 0.5], rtol=1e-12)
    assert float(tab.integral(0.0, 0.005)) == pytest.approx(0.0025, rel=1e-12)
    assert float(tab.integral(0.0, 0.002)) == pytest.approx(0.001, rel=1e-12)


def test_first_sample_falls_on_t_zero():
    """time_s need not start at 0: (5, 0) (6, 1) (7, 0) is a 2 s triangle starting at t = 0;
    phase 90 deg delays it by half a second."""
    tab = Tabulated(time_s=(5.0, 6.0, 7.0), level=(0.0, 1.0, 0.0))
    np.testing.assert_allclose(
        tab.value([0.0, 0.5, 1.0, 1.5, 2.0]), [0, 0.5, 1, 0.5, 0], atol=1e-15
    )
    late = Tabulated(time_s=(5.0, 6.0, 7.0), level=(0.0, 1.0, 0.0), phase_deg=90.0)
    np.testing.assert_allclose(late.value([0.5, 1.0, 1.5]), [0.0, 0.5, 1.0], atol=1e-15)


def test_sawtooth_jump_is_right_continuous():
    """cycle_s = span and last level != first: a sawtooth with a jump at each cycle start."""
    tab = Tabulated(time_s=(0.0, 1.0), level=(0.0, 1.0), offset=0.5, contrast=2.0)
    assert float(tab.value(0.999)) == pytest.approx(0.5 + 2 * 0.999)
    assert float(tab.value(1.0)) == 0.5
    assert float(tab.value(3.25)) == pytest.approx(1.0)
    assert tab.mean() == pytest.approx(1.5)  # offset + contrast x 1/2
    assert (tab.minimum(), tab.maximum()) == (0.5, 2.5)


# -- CSV -----------------------------------------------------------------------------------------


def test_from_csv_header_comments_blank_lines(tmp_path):
    path = _write(
        tmp_path,
        "# photodiode capture, 10 ms\n"
        "time_s, level\n"
        "\n"
        "0.000, 0.1\n"
        "0.002,1.0\n"
        "# a comment between samples\n"
        " 0.005 , 0.4 \n"
        "\n"
        "0.010,0.1\n",
    )
    tab = Tabulated.from_csv(path)
    assert tab == Tabulated(time_s=(0.0, 0.002, 0.005, 0.01), level=(0.1, 1.0, 0.4, 0.1))
    assert tab.period_s == pytest.approx(0.01)
    # keyword arguments pass through; str paths work too
    fast = Tabulated.from_csv(str(path), frequency_hz=500.0, offset=0.2)
    assert fast.period_s == pytest.approx(0.002)
    assert fast.offset == 0.2


def test_from_csv_without_header(tmp_path):
    path = _write(tmp_path, "0,0\n1,2\n2,0\n")
    tab = Tabulated.from_csv(path)
    assert tab.time_s == (0.0, 1.0, 2.0)
    assert tab.level == (0.0, 2.0, 0.0)


def _line_error(path, lineno, rest):
    return re.escape(f"{path}, line {lineno}: {rest}")


@pytest.mark.parametrize(
    ("text", "lineno", "message"),
    [
        (
            "time,level\n0,1\n0.5,2\n0.4,1\n",
            4,
            "time must be strictly increasing, got 0.4 after 0.5",
        ),
        ("0,1\n0,2\n", 2, "time must be strictly increasing, got 0.0 after 0.0"),
        ("t,l\n# c\n0,1\n\n1,-0.5\n", 5, "level must be >= 0, got -0.5"),
        ("time,level\n0,1\n1,bright\n", 3, "time_s and level must be numbers"),
        ("0,1\nabc,2\n", 2, "time_s and level must be numbers"),
        ("0,1\n0.5\n1,1\n", 2, "expected two columns (time_s, level)"),
        ("0,1\n1,nan\n", 2, "values must be finite"),
        ("0,1\ninf,1\n", 2, "values must be finite"),
    ],
)
def test_from_csv_errors_name_file_and_line(tmp_path, text, lineno, message):
    path = _write(tmp_path, text)
    with pytest.raises(ParameterError, match=_line_error(path, lineno, message)):
        Tabulated.from_csv(path)


@pytest.mark.parametrize(
    ("text", "n"), [("time,level\n0,1\n", 1), ("time,level\n# none\n", 0), ("", 0)]
)
def test_from_csv_too_few_samples(tmp_path, text, n):
    path = _write(tmp_path, text)
    with pytest.raises(
        ParameterError, match=re.escape(f"{path}: needs at least 2 samples, got {n}")
    ):
        Tabulated.from_csv(path)


def test_from_csv_missing_file_is_input_error(tmp_path):
    path = tmp_path / "nowhere" / "wave.csv"
    with pytest.raises(
        InputError, match=re.escape(f"{path}: cannot read the waveform CSV")
    ) as info:
        Tabulated.from_csv(path)
    assert isinstance(info.value, FlickerVideoError)
    assert isinstance(info.value, OSError)


def test_from_csv_passes_parameters_to_the_model(tmp_path):
    """Parameters are checked as in the constructor: cycle_s shorter than the samples' span."""
    path = _write(tmp_path, "0,0\n1,1\n2,0\n")
    with pytest.raises(
        ParameterError, match=re.escape("cycle_s must be >= the span of time_s (2 s), got 1.5")
    ):
        Tabulated.from_csv(path, cycle_s=1.5)


# -- constructor errors ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"time_s": (0, 1, 2), "level": (0, 1)},
            "time_s and level must have the same length, got 3 and 2",
        ),
        ({"time_s": (0,), "level": (1,)}, "time_s must hold at least 2 samples, got 1"),
        (
            {"time_s": (0, 2, 1), "level": (0, 1, 0)},
            "time_s must be strictly increasing, got time_s[2] = 1.0 after time_s[1] = 2.0",
        ),
        (
            {"time_s": (0, 1, 1), "level": (0, 1, 0)},
            "time_s must be strictly increasing, got time_s[2] = 1.0",
        ),
        ({"time_s": (0, 1, 2), "level": (0, -1, 0)}, "level must be >= 0, got level[1] = -1.0"),
        (
            {"time_s": (float("nan"), 1), "level": (0, 1)},
            "time_s must be finite, got time_s[0] = nan",
        ),
        (
            {"time_s": (0, 1), "level": (0, float("inf"))},
            "level must be finite, got level[1] = inf",
        ),
        (
            {"time_s": ((0, 1), (2, 3)), "level": (0, 1)},
            "time_s must be one-dimensional, got shape (2, 2)",
        ),
        ({"time_s": ("a", "b"), "level": (0, 1)}, "time_s must be a sequence of numbers"),
        (
            {"time_s": (0, 2), "level": (0, 1), "cycle_s": 1.0},
            "cycle_s must be >= the span of time_s (2 s), got 1.0",
        ),
        ({"time_s": (0, 2), "level": (0, 1), "cycle_s": -3}, "cycle_s must be > 0, got -3"),
        ({"time_s": (0, 2), "level": (0, 1), "frequency_hz": 0}, "frequency_hz must be > 0, got 0"),
        (
            {"time_s": (0, 2), "level": (0, 1), "frequency_hz": float("nan")},
            "frequency_hz must be a finite number, got nan",
        ),
        ({"time_s": (0, 2), "level": (0, 1), "offset": -0.1}, "offset must be >= 0, got -0.1"),
        ({"time_s": (0, 2), "level": (0, 1), "contrast": -2}, "contrast must be >= 0, got -2"),
        (
            {"time_s": (0, 2), "level": (0, 1), "phase_deg": float("inf")},
            "phase_deg must be a finite number, got inf",
        ),
    ],
)
def test_constructor_errors(kwargs, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        Tabulated(**kwargs)
