"""Tests of the exposure timing (flickervideo.timing.ExposureTiming).

Expected values come from ``docs/design.md``, "Rolling-shutter windows": row r of frame k, exposure
e starts at start + k/fps + r * line_time + offset_e and lasts exposure_e. The tests evaluate that
formula directly with explicit Python loops (an independent transcription), and check the error
rules of the class docstring (an exposure may not run into the next frame).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flickervideo.errors import ParameterError
from flickervideo.timing import ExposureTiming


def _formula(k: int, r: int, e: int, *, fps, line_time, offsets, exposures, start):
    t0 = start + k / fps + r * line_time + offsets[e]
    return t0, t0 + exposures[e]


def test_windows_shape_and_placement_formula():
    fps, lt, start = 30.0, 20e-6, 0.0125
    exposures, offsets = (0.008, 0.002, 0.0005), (0.0, 0.009, 0.012)
    timing = ExposureTiming(
        fps=fps, exposures_s=exposures, offsets_s=offsets, line_time_s=lt, start_s=start
    )
    t0, t1 = timing.windows(5, 7)
    assert t0.shape == t1.shape == (5, 7, 3)
    assert t0.dtype == np.float64
    for k in range(5):
        for r in range(7):
            for e in range(3):
                a, b = _formula(
                    k,
                    r,
                    e,
                    fps=fps,
                    line_time=lt,
                    offsets=offsets,
                    exposures=exposures,
                    start=start,
                )
                assert t0[k, r, e] == pytest.approx(a, rel=1e-15, abs=1e-17)
                assert t1[k, r, e] == pytest.approx(b, rel=1e-15, abs=1e-17)
    np.testing.assert_allclose(t1 - t0, np.broadcast_to(exposures, (5, 7, 3)), rtol=1e-12)


def test_windows_with_explicit_indices():
    timing = ExposureTiming(fps=25.0, exposures_s=(0.01,), line_time_s=1e-5)
    frames, rows = np.array([3, 100, 7]), np.array([0, 1079])
    t0, t1 = timing.windows(frames, rows)
    assert t0.shape == (3, 2, 1)
    # frame 100, row 1079: 100 / 25 + 1079e-5 = 4.01079 s, by hand
    assert t0[1, 1, 0] == pytest.approx(4.01079, rel=1e-15)
    assert t1[1, 1, 0] == pytest.approx(4.02079, rel=1e-15)
    assert t0[2, 0, 0] == pytest.approx(7 / 25, rel=1e-15)


def test_default_single_row_and_offsets():
    timing = ExposureTiming(fps=30.0, exposures_s=(0.005,))
    t0, t1 = timing.windows(3)
    assert t0.shape == (3, 1, 1)
    np.testing.assert_allclose(t0[:, 0, 0], [0.0, 1 / 30, 2 / 30], rtol=1e-15)
    np.testing.assert_allclose(t1[:, 0, 0], [0.005, 1 / 30 + 0.005, 2 / 30 + 0.005], rtol=1e-15)
    assert timing.offsets_s == (0.0,)
    assert timing.n_exposures == 1
    assert timing.frame_period_s == pytest.approx(1 / 30)


def test_global_shutter_rows_are_equal():
    timing = ExposureTiming(fps=60.0, exposures_s=(0.004, 0.001), offsets_s=(0.0, 0.005))
    t0, t1 = timing.windows(4, 480)
    np.testing.assert_array_equal(t0, np.broadcast_to(t0[:, :1, :], t0.shape))
    np.testing.assert_array_equal(t1, np.broadcast_to(t1[:, :1, :], t1.shape))


def test_rolling_shutter_rows_step_by_line_time():
    timing = ExposureTiming(fps=30.0, exposures_s=(0.005,), line_time_s=30e-6)
    t0, _ = timing.windows(2, 1000)
    np.testing.assert_allclose(np.diff(t0[0, :, 0]), 30e-6, rtol=1e-9)
    # the last row starts (1000 - 1) x 30 us = 29.97 ms after the first
    assert t0[0, -1, 0] - t0[0, 0, 0] == pytest.approx(0.02997, rel=1e-12)


def test_frame_start():
    timing = ExposureTiming(fps=30.0, exposures_s=(0.005,), start_s=-0.5)
    np.testing.assert_allclose(timing.frame_start([0, 15, 30]), [-0.5, 0.0, 0.5], atol=1e-15)


def test_far_frames_keep_the_exposure_length():
    # frame 10^7 (3.9 days at 30 fps): the window length is still the exposure to ~1 ulp of t0
    timing = ExposureTiming(fps=30.0, exposures_s=(0.005,))
    t0, t1 = timing.windows(np.array([10**7]))
    assert t0[0, 0, 0] == pytest.approx(10**7 / 30, rel=1e-15)
    assert abs((t1 - t0)[0, 0, 0] - 0.005) <= 4 * np.spacing(t0[0, 0, 0])


def test_exposure_equal_to_the_frame_period_is_allowed():
    timing = ExposureTiming(fps=30.0, exposures_s=(1 / 30,))
    t0, t1 = timing.windows(2)
    assert t1[0, 0, 0] == pytest.approx(t0[1, 0, 0], rel=1e-15)


def test_scalar_exposure_is_accepted():
    timing = ExposureTiming(fps=30.0, exposures_s=0.005)
    assert timing.exposures_s == (0.005,)


# ---------------------------------------------------------------------------------------------
# errors


def test_exposure_longer_than_frame_period_is_refused():
    pattern = r"exposures_s\[0\] ends 40 ms .*frame period 33\.3333 ms"
    with pytest.raises(ParameterError, match=pattern):
        ExposureTiming(fps=30.0, exposures_s=(0.040,))


def test_offset_plus_exposure_longer_than_frame_period_is_refused():
    with pytest.raises(ParameterError, match=r"exposures_s\[1\] ends 35 ms after the row's start"):
        ExposureTiming(fps=30.0, exposures_s=(0.010, 0.005), offsets_s=(0.0, 0.030))


@pytest.mark.parametrize("fps", [0.0, -30.0, math.nan, math.inf, "fast", True])
def test_bad_fps_is_refused(fps):
    with pytest.raises(ParameterError, match=r"fps must be"):
        ExposureTiming(fps=fps, exposures_s=(0.005,))


def test_offsets_count_mismatch_is_refused():
    with pytest.raises(ParameterError, match=r"offsets_s must hold one offset per exposure \(2\)"):
        ExposureTiming(fps=30.0, exposures_s=(0.004, 0.001), offsets_s=(0.0,))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"exposures_s": ()}, r"exposures_s must hold at least one exposure"),
        ({"exposures_s": (0.005, 0.0)}, r"exposures_s\[1\] must be > 0"),
        ({"exposures_s": (math.nan,)}, r"exposures_s\[0\] must be a finite number"),
        ({"exposures_s": (0.005,), "offsets_s": (-0.001,)}, r"offsets_s\[0\] must be >= 0"),
        ({"exposures_s": (0.005,), "line_time_s": -1e-6}, r"line_time_s must be >= 0"),
        ({"exposures_s": (0.005,), "start_s": math.nan}, r"start_s must be a finite number"),
    ],
)
def test_bad_parameters_are_refused(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        ExposureTiming(fps=30.0, **kwargs)


@pytest.mark.parametrize(
    ("frames", "rows", "message"),
    [
        (3, -1, r"rows must be >= 0, got -1"),
        (-2, 1, r"frames must be >= 0, got -2"),
        (np.array([0.5, 1.0]), 1, r"frames must be a count or a 1-d array of integer indices"),
        (np.zeros((2, 2), int), 1, r"frames must be a count or a 1-d array"),
        (3, True, r"rows must be a count or a 1-d array"),
    ],
)
def test_bad_indices_are_refused(frames, rows, message):
    timing = ExposureTiming(fps=30.0, exposures_s=(0.005,))
    with pytest.raises(ParameterError, match=message):
        timing.windows(frames, rows)


def test_negative_row_indices_are_refused():
    # rows are indexed 0 .. R-1 (docs/design.md, "Conventions"); the count form already refuses a
    # negative value ("rows must be >= 0"), and an index array must not silently place a row before
    # row 0
    timing = ExposureTiming(fps=30.0, exposures_s=(0.005,), line_time_s=1e-5)
    with pytest.raises(ParameterError, match=r"rows"):
        timing.windows(2, np.array([-1, 0]))


def test_zero_rows_gives_empty_windows():
    timing = ExposureTiming(fps=30.0, exposures_s=(0.005,))
    t0, _ = timing.windows(4, 0)
    assert t0.shape == (4, 0, 1)


def test_timing_is_frozen():
    timing = ExposureTiming(fps=30.0, exposures_s=(0.005,))
    with pytest.raises(AttributeError):
        timing.fps = 60.0  # type: ignore[misc]
