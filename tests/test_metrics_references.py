"""Tests of the MMP / FDI references and the saturation flag.

Where the expected numbers come from: the seed paper's Discussion (Fig. 13 example: 70 Hz PWM,
10 % duty, off level 0.25 au, on level 0.75 au, 11 ms exposure):

- on level: "11 ms x 0.75 au = 8.25 au";
- the paper's expression 11 ms x 0.75 au x 0.1 + 11 ms x 0.25 au x 0.9 = 3.3 au (it prints 3.4),
  which is exposure x the time average, the DC-equivalent reference;
- off level: 11 ms x 0.25 au = 2.75 au.

In the project's convention L = offset + contrast w, that light is offset 0.25, contrast 0.5.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flickervideo.errors import ParameterError
from flickervideo.light import PWM, Constant
from flickervideo.metrics import (
    MMP_REFERENCES,
    dc_equivalent,
    off_level,
    on_level,
    saturated,
    segment_mean,
    x_ref_on,
)


@pytest.fixture(params=["step", "rc"])
def paper_light(request):
    """The Discussion's light: step edges, and the study's RC edges with HLC 0.001."""
    hlc = 0.0 if request.param == "step" else 0.001
    return PWM(
        frequency_hz=70.0,
        duty_cycle=0.1,
        edge=request.param,
        hlc=hlc,
        offset=0.25,
        contrast=0.5,
    )


def test_paper_example_on_level(paper_light):
    # 11 ms x 0.75 au (the RC edge with HLC 0.001 reaches 1 - exp(-69) of the on level)
    assert on_level(paper_light, exposure_ms=11.0) == pytest.approx(8.25, rel=1e-14)


def test_paper_example_dc_equivalent_is_the_discussion_formula(paper_light):
    formula = 11.0 * 0.75 * 0.1 + 11.0 * 0.25 * 0.9  # the paper's expression, = 3.3
    assert formula == pytest.approx(3.3, rel=1e-15)
    # both edge shapes keep the time average offset + contrast D (the low-pass keeps the mean)
    assert dc_equivalent(paper_light, exposure_ms=11.0) == pytest.approx(formula, rel=1e-12)


def test_paper_example_off_level(paper_light):
    assert off_level(paper_light, exposure_ms=11.0) == pytest.approx(2.75, rel=1e-14)


def test_levels_scale_with_exposure():
    light = PWM(frequency_hz=100.0, duty_cycle=0.5, offset=0.1, contrast=0.4)
    # by hand: on 0.5, mean 0.3, off 0.1 per ms
    assert on_level(light, exposure_ms=5.0) == pytest.approx(2.5)
    assert dc_equivalent(light, exposure_ms=5.0) == pytest.approx(1.5)
    assert off_level(light, exposure_ms=5.0) == pytest.approx(0.5)
    dc = Constant(2.0)
    assert on_level(dc, exposure_ms=3.0) == dc_equivalent(dc, exposure_ms=3.0) == 6.0


@pytest.mark.parametrize("fn", [on_level, dc_equivalent, off_level])
@pytest.mark.parametrize("e", [0.0, -1.0, math.nan, math.inf])
def test_bad_exposure_is_refused(fn, e):
    with pytest.raises(ParameterError, match=r"exposure_ms must be"):
        fn(Constant(1.0), exposure_ms=e)


def test_reference_names_in_output_order():
    assert MMP_REFERENCES == ("on_level", "dc_equivalent", "segment_mean")


def test_x_ref_on_by_name(paper_light):
    x = np.array([3.0, 3.5, 2.75, 3.25])
    assert x_ref_on("on_level", light=paper_light, exposure_ms=11.0) == pytest.approx(8.25)
    assert x_ref_on("dc_equivalent", light=paper_light, exposure_ms=11.0) == pytest.approx(3.3)
    # mean of the four frames, by hand: 12.5 / 4
    assert x_ref_on("segment_mean", x=x) == 3.125


def test_x_ref_on_unknown_name_lists_the_valid_names():
    expected = (
        r"reference 'median' is invalid, it must be one of "
        r"\('on_level', 'dc_equivalent', 'segment_mean'\)"
    )
    with pytest.raises(ParameterError, match=expected):
        x_ref_on("median", x=[1.0, 2.0])
    with pytest.raises(ParameterError, match=r"reference 3 is invalid"):
        x_ref_on(3, x=[1.0])


def test_x_ref_on_missing_inputs_are_refused(paper_light):
    with pytest.raises(ParameterError, match=r"'segment_mean' needs the signal x"):
        x_ref_on("segment_mean", light=paper_light, exposure_ms=11.0)
    with pytest.raises(ParameterError, match=r"'on_level' needs the light and exposure_ms"):
        x_ref_on("on_level", x=[1.0])
    with pytest.raises(ParameterError, match=r"'dc_equivalent' needs the light and exposure_ms"):
        x_ref_on("dc_equivalent", light=paper_light)


def test_segment_mean_broadcasts_and_propagates_nan():
    x = np.arange(24, dtype=float).reshape(4, 2, 3)
    x[2, 1, 1] = np.nan
    out = segment_mean(x)
    assert out.shape == (2, 3)
    # series (0, 0) is 0, 6, 12, 18: mean 9 by hand
    assert out[0, 0] == 9.0
    assert np.isnan(out[1, 1])
    assert np.sum(np.isnan(out)) == 1
    with pytest.raises(ParameterError, match=r"x must hold at least one frame"):
        segment_mean([])


def test_saturated_flag():
    assert saturated([1.0, 2.0, 3.0], level=3.0) is True  # reaching the level counts
    assert saturated([1.0, 2.0, 2.999], level=3.0) is False
    assert saturated([1e300, 1.0], level=math.inf) is False  # inf never saturates
    assert saturated([np.inf], level=math.inf) is True  # an infinite value reaches inf


def test_saturated_broadcasts():
    x = np.zeros((5, 2, 3))
    x[4, 1, 2] = 10.0
    x[0, 0, 0] = 9.0
    out = saturated(x, level=10.0)
    assert out.shape == (2, 3)
    assert out.dtype == bool
    np.testing.assert_array_equal(out, [[False, False, False], [False, False, True]])


@pytest.mark.parametrize("level", [math.nan, "full", None])
def test_saturated_bad_level_is_refused(level):
    with pytest.raises(ParameterError, match=r"level must be a number or inf"):
        saturated([1.0], level=level)


def test_saturated_empty_signal_is_refused():
    with pytest.raises(ParameterError, match=r"x must hold at least one frame"):
        saturated(np.empty((0, 2)), level=1.0)


# -- references(): the one helper of render, measure and study -----------------------------------


def test_references_from_stretches_patches_and_the_segment():
    # three series over 6 frames; frames 0-1 are the "off" stretch, 2-3 the "on" one
    x = np.array([[1, 2, 3], [3, 4, 5], [7, 8, 9], [9, 10, 11], [4, 4, 4], [6, 6, 6]], float)
    from flickervideo.metrics import references

    r = references(x, start_frame=4, off_frames=(0, 2), on_frames=(2, 4))
    np.testing.assert_array_equal(r.off.values, [2, 3, 4])  # by hand: means of rows 0 and 1
    np.testing.assert_array_equal(r.on.values, [8, 9, 10])
    assert (r.off.kind, r.on.kind) == ("frames", "frames")
    assert r.off.source == "mean of each ROI over frames 0..1"
    r = references(x, start_frame=4, off_columns=[2, 2, 2], off_name="bg")
    np.testing.assert_array_equal(r.off.values, [5, 5, 5])  # series 2 over frames 4, 5
    assert r.off.source == "mean of ROI 'bg' over the measured frames"
    np.testing.assert_array_equal(r.on.values, [5, 5, 5])  # the segment mean of each series
    assert r.on.kind == "segment_mean" and r.model == {}
    assert references(x).off is None


def test_references_from_a_light_go_through_the_pixel():
    from flickervideo.metrics import references

    led = PWM(frequency_hz=90, duty_cycle=0.1, offset=0.25, contrast=0.5)
    r = references(np.ones(4), light=led, exposure_ms=11, scale=2.0, ceiling=10.0)
    # the paper's levels: off 0.25, on 0.75, mean 0.3; x 11 ms x sensitivity 2, clipped at 10
    assert float(r.model["off_level"].values[0]) == pytest.approx(5.5)
    assert float(r.model["on_level"].values[0]) == 10.0  # 16.5 clipped
    assert float(r.model["dc_equivalent"].values[0]) == pytest.approx(6.6)
    assert float(r.on.values) == 1.0  # a 1-D series: scalar references
    with pytest.raises(ParameterError, match="exposure_ms"):
        references(np.ones(4), light=led)
