"""Tests of the seed paper's pixel model (flickervideo.sensor.simple).

The paper ("Photo-diode model"): sensitivity is a scale factor and the full well a clip. The
expected values are those two operations done by hand on small arrays.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flickervideo.errors import ParameterError
from flickervideo.isp import paper_merge
from flickervideo.sensor import apply_full_well, apply_sensitivity, paper_exposure, paper_noise


def test_sensitivity_scales():
    out = apply_sensitivity([1.0, 2.5, 0.0], 2.0)
    np.testing.assert_array_equal(out, [2.0, 5.0, 0.0])
    assert out.dtype == np.float64


def test_sensitivity_integer_input_becomes_float():
    out = apply_sensitivity(np.array([1, 2, 3]), 0.5)
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, [0.5, 1.0, 1.5])


def test_sensitivity_keeps_shape_and_propagates_nan():
    x = np.arange(24.0).reshape(2, 3, 4)
    x[1, 2, 3] = np.nan
    out = apply_sensitivity(x, 3.0)
    assert out.shape == (2, 3, 4)
    assert np.isnan(out[1, 2, 3])
    np.testing.assert_array_equal(out[0], 3.0 * np.arange(12.0).reshape(3, 4))


@pytest.mark.parametrize("s", [0.0, -1.0, math.nan, math.inf, "high"])
def test_bad_sensitivity_is_refused(s):
    with pytest.raises(ParameterError, match=r"sensitivity must be"):
        apply_sensitivity([1.0], s)


def test_full_well_clips():
    # values above the well are set to it, values at or below are kept
    out = apply_full_well([1.0, 5.0, 6.0, 10.0], 6.0)
    np.testing.assert_array_equal(out, [1.0, 5.0, 6.0, 6.0])
    assert out.dtype == np.float64


def test_full_well_inf_never_clips():
    x = np.array([1e300, 0.0, 3.0])
    np.testing.assert_array_equal(apply_full_well(x, math.inf), x)


def test_full_well_keeps_shape_and_nan():
    x = np.full((3, 2, 2), 8.0)
    x[0, 0, 0] = np.nan
    x[2, 1, 1] = 1.0
    out = apply_full_well(x, 4.0)
    assert out.shape == (3, 2, 2)
    assert np.isnan(out[0, 0, 0])  # NaN stays NaN: np.minimum propagates it
    assert out[2, 1, 1] == 1.0
    assert np.sum(out == 4.0) == 10


def test_full_well_and_sensitivity_compose_as_in_the_paper():
    # 11 ms of a DC level 1 is 11 au (paper); sensitivity 2 gives 22 au, a well of 15 clips it
    assert apply_full_well(apply_sensitivity([11.0], 2.0), 15.0)[0] == 15.0


@pytest.mark.parametrize("fw", [0.0, -1.0, math.nan, -math.inf])
def test_bad_full_well_is_refused(fw):
    with pytest.raises(ParameterError, match=r"full_well must be > 0 \(inf for none\)"):
        apply_full_well([1.0], fw)


@pytest.mark.parametrize("fw", ["lots", None])
def test_non_numeric_full_well_is_a_parameter_error(fw):
    # one exception root (STYLE.md item 7): a non-number is a ParameterError naming full_well,
    # as apply_sensitivity does for its parameter
    with pytest.raises(ParameterError, match=r"full_well"):
        apply_full_well([1.0], fw)


# -- the vectorised chain shared by sweeps and paper-sensor renders ------------------------------
def test_paper_noise_is_poisson_in_electrons_then_read_noise_from_one_stream():
    # the stream's contract (sweep results depend on it): every Poisson draw of k x (C order),
    # then, with read noise, every normal one; the sum back in au
    x = np.array([[0.5, 2.0, -1.0], [3.25, 0.0, 7.5]])
    k, sigma = 40.0, 1.5
    ref = np.random.default_rng(11)
    electrons = ref.poisson(np.maximum(k * x, 0.0)).astype(np.float64)
    electrons += sigma * ref.standard_normal(x.shape)
    got = paper_noise(x, electrons_per_au=k, read_noise_e=sigma, rng=np.random.default_rng(11))
    np.testing.assert_array_equal(got, electrons / k)
    shot = paper_noise(x, electrons_per_au=k, read_noise_e=0.0, rng=np.random.default_rng(11))
    np.testing.assert_array_equal(shot * k, np.rint(shot * k))  # whole electrons
    assert shot[0, 2] == 0.0  # a negative signal is 0 electrons


def test_paper_exposure_scales_then_clips_and_skips_identities():
    x = np.array([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(
        paper_exposure(x, sensitivity=2.0, full_well=5.0), [2.0, 4.0, 5.0]
    )
    # a gain of exactly 1 and no well change no bit and make no copy (the sweep relies on it)
    assert paper_exposure(x, sensitivity=1.0, full_well=math.inf) is x
    per_config = np.array([[1.0], [3.0]])  # (b, 1) columns against (b, F) series
    np.testing.assert_array_equal(
        paper_exposure(np.ones((2, 2)), sensitivity=per_config, full_well=2.5),
        [[1.0, 1.0], [2.5, 2.5]],
    )


def test_paper_merge_is_the_alpha_merge_with_the_exposures_ratios():
    long, short = np.array([1.0, 3.9, 4.0]), np.array([0.1, 0.35, 0.5])
    got = paper_merge([long, short], exposures_ms=[11.0, 1.0], sensitivities=[1.0, 1.0],
                      full_wells=[4.0, 4.0], start=0.8, end=0.95)  # fmt: skip
    # alpha: 1 below 3.2, 0 above 3.8: the first pixel keeps the long exposure, the others take
    # 11 x the short one
    np.testing.assert_allclose(got, [1.0, 3.85, 5.5], rtol=1e-15)
    assert paper_merge([long], exposures_ms=[11.0], sensitivities=[1.0], full_wells=[4.0],
                       start=0.8, end=0.95) is long  # fmt: skip
