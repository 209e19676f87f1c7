"""Tests of the display mapping (flickervideo.isp.display).

Where the expected numbers come from:

- the curves as published: IEC 61966-2-1:1999 (sRGB: break 0.0031308, slope 12.92, 1.055 and
  exponent 2.4; inverse break 0.04045) and ITU-R BT.709-6 item 1.2 (break 0.018, slope 4.5,
  1.099, exponent 0.45), retyped here from the standards, not imported from the module;
- well-known anchor values of those curves: sRGB code 188 of 255 is half the light and 0.5 is
  code 188; sRGB code 128 is 21.6 % of the light; 18 % grey is sRGB code 118 and a BT.709 signal
  of 40.9 % (code 104);
- the definitions themselves (clip, round, full-range code values) for the rest.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from flickervideo.errors import ParameterError
from flickervideo.isp import TRANSFERS, from_display, to_display

ALL_CURVES = [*TRANSFERS, 2.2, 1.8]


def srgb_published(L: float) -> float:
    """IEC 61966-2-1 encoding, typed from the standard."""
    return 12.92 * L if L <= 0.0031308 else 1.055 * L ** (1 / 2.4) - 0.055


def bt709_published(L: float) -> float:
    """ITU-R BT.709-6 item 1.2, typed from the standard."""
    return 4.5 * L if L < 0.018 else 1.099 * L**0.45 - 0.099


# Linear levels on both sides of each curve's break, so the branch is checked too: the wrong
# branch would miss by tens of 16-bit codes there.
@pytest.mark.parametrize("L", [0.0, 0.0005, 0.002, 0.0031308, 0.004, 0.01, 0.18, 0.5, 0.9, 1.0])
def test_srgb_matches_the_published_formula(L):
    expected = round(srgb_published(L) * 65535)
    assert int(to_display(L, white=1.0, transfer="srgb", bits=16)) == expected


@pytest.mark.parametrize("L", [0.0, 0.001, 0.01, 0.0179, 0.018, 0.02, 0.18, 0.5, 0.9, 1.0])
def test_bt709_matches_the_published_formula(L):
    expected = round(bt709_published(L) * 65535)
    assert int(to_display(L, white=1.0, transfer="bt709", bits=16)) == expected


def test_branches_are_distinguishable_at_the_test_points():
    # guards the two tests above: at these levels the other branch gives another code
    assert round(12.92 * 0.002 * 65535) != round((1.055 * 0.002 ** (1 / 2.4) - 0.055) * 65535)
    assert round(4.5 * 0.01 * 65535) != round((1.099 * 0.01**0.45 - 0.099) * 65535)


def test_srgb_anchor_values():
    assert int(to_display(0.5, white=1.0)) == 188  # half the light is code 188
    assert int(to_display(0.18, white=1.0)) == 118  # 18 % grey
    assert from_display(128, white=1.0) == pytest.approx(0.2158605, abs=1e-6)  # 21.6 %
    # code 188 is 0.5 within sRGB rounding: 0.5 lies inside code 188's half-code interval
    assert from_display(187.5, white=1.0) < 0.5 < from_display(188.5, white=1.0)
    assert from_display(188, white=1.0) == pytest.approx(0.5029, abs=1e-4)


def test_bt709_anchor_values():
    assert int(to_display(0.18, white=1.0, transfer="bt709")) == 104  # 0.409 * 255 = 104.3
    assert bt709_published(0.18) == pytest.approx(0.409, abs=5e-4)


def test_srgb_inverse_matches_the_published_formula():
    codes = np.arange(256)
    v = codes / 255
    published = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)
    np.testing.assert_allclose(from_display(codes, white=1.0), published, rtol=0, atol=1e-6)


def test_bt709_inverse_matches_the_published_formula():
    codes = np.arange(256)
    v = codes / 255
    published = np.where(v < 0.081, v / 4.5, ((v + 0.099) / 1.099) ** (1 / 0.45))
    np.testing.assert_allclose(
        from_display(codes, white=1.0, transfer="bt709"), published, rtol=0, atol=1e-6
    )


def test_linear_is_scale_and_round():
    x = np.array([0.0, 0.25, 0.5, 1.0, 3.0])
    # 0.5 * 65535 = 32767.5 rounds half to even: 32768
    assert to_display(x, white=2.0, transfer="linear", bits=16).tolist() == [
        0,
        8192,
        16384,
        32768,
        65535,
    ]


def test_gamma_is_a_power_law():
    assert int(to_display(0.5, white=1.0, transfer=2.2)) == round(0.5 ** (1 / 2.2) * 255)
    assert from_display(186, white=1.0, transfer=2.2) == pytest.approx((186 / 255) ** 2.2)


def test_white_scales_the_signal():
    x = np.linspace(0, 1, 101)
    for curve in ALL_CURVES:
        np.testing.assert_array_equal(
            to_display(x * 11.0, white=11.0, transfer=curve),
            to_display(x, white=1.0, transfer=curve),
        )
    assert from_display(255, white=11.0) == pytest.approx(11.0)


@pytest.mark.parametrize("curve", ALL_CURVES)
@pytest.mark.parametrize("bits", [8, 16])
def test_encoding_is_monotonic(curve, bits):
    x = np.linspace(-0.1, 1.1, 200_001)
    code = to_display(x, white=1.0, transfer=curve, bits=bits).astype(np.int64)
    assert np.all(np.diff(code) >= 0)
    assert code[0] == 0 and code[-1] == 2**bits - 1


@pytest.mark.parametrize("curve", ALL_CURVES)
def test_decoding_is_monotonic(curve):
    lin = from_display(np.arange(65536), white=1.0, transfer=curve, bits=16)
    assert np.all(np.diff(lin) >= 0)
    assert lin[0] == 0 and lin[-1] == pytest.approx(1.0)
    if curve != "bt709":  # BT.709's rounded constants leave 16 codes the encoder never makes
        assert np.all(np.diff(lin) > 0)


@pytest.mark.parametrize("curve", ALL_CURVES)
def test_every_8_bit_code_round_trips(curve):
    codes = np.arange(256, dtype=np.uint8)
    back = to_display(from_display(codes, white=3.0, transfer=curve), white=3.0, transfer=curve)
    np.testing.assert_array_equal(back, codes)


@pytest.mark.parametrize("curve", ALL_CURVES)
@pytest.mark.parametrize("bits", [8, 16])
def test_signal_round_trips_within_half_a_code(curve, bits):
    # x is inside the half-code interval of its code: from_display(c - 1/2) <= x <= (c + 1/2)
    x = np.linspace(0, 1, 20_001)
    c = to_display(x, white=1.0, transfer=curve, bits=bits).astype(np.float64)
    top = 2**bits - 1
    lo = from_display(np.maximum(c - 0.5, 0), white=1.0, transfer=curve, bits=bits)
    hi = from_display(np.minimum(c + 0.5, top), white=1.0, transfer=curve, bits=bits)
    assert np.all(lo <= x + 1e-12) and np.all(x <= hi + 1e-12)
    back = to_display(from_display(c, white=1.0, transfer=curve, bits=bits), white=1.0,
                      transfer=curve, bits=bits)  # fmt: skip
    np.testing.assert_array_equal(back, c)


@given(
    x=st.floats(min_value=0.0, max_value=2.0, allow_nan=False),
    curve=st.sampled_from(ALL_CURVES),
    bits=st.sampled_from([8, 10, 12, 16]),
)
def test_decode_then_encode_is_identity_on_codes(x, curve, bits):
    c = to_display(x, white=1.0, transfer=curve, bits=bits)
    again = to_display(from_display(c, white=1.0, transfer=curve, bits=bits), white=1.0,
                       transfer=curve, bits=bits)  # fmt: skip
    assert int(again) == int(c)


def test_clipping_nan_and_infinities():
    x = np.array([-5.0, 0.0, 1.0, 2.0, np.nan, np.inf, -np.inf])
    assert to_display(x, white=1.0).tolist() == [0, 0, 255, 255, 0, 255, 0]
    assert to_display(x, white=1.0, bits=16).tolist() == [0, 0, 65535, 65535, 0, 65535, 0]


def test_dtypes_follow_bits():
    assert to_display([0.5], white=1.0, bits=8).dtype == np.uint8
    assert to_display([0.5], white=1.0, bits=16).dtype == np.uint16
    ten = to_display([1.0], white=1.0, bits=10)
    assert ten.dtype == np.uint16 and int(ten[0]) == 1023
    assert from_display(np.array([1, 2], dtype=np.uint8), white=1.0).dtype == np.float64


def test_n_dimensional_shapes():
    x = np.random.default_rng(1).random((2, 3, 4, 5))
    code = to_display(x, white=1.0)
    assert code.shape == (2, 3, 4, 5)
    # elementwise: the same as encoding the flattened values
    np.testing.assert_array_equal(code.ravel(), to_display(x.ravel(), white=1.0))
    assert from_display(code, white=1.0).shape == (2, 3, 4, 5)
    assert to_display(0.5, white=1.0).shape == ()


def test_nan_code_decodes_to_nan():
    out = from_display([np.nan, 255.0], white=2.0)
    assert math.isnan(out[0]) and out[1] == pytest.approx(2.0)


@pytest.mark.parametrize("white", [0.0, -1.0, math.nan, math.inf, "bright", None])
def test_bad_white_is_refused(white):
    with pytest.raises(ParameterError, match=r"white must be"):
        to_display([0.5], white=white)
    with pytest.raises(ParameterError, match=r"white must be"):
        from_display([10], white=white)


def test_unknown_transfer_uses_the_registry_message():
    msg = r"transfer 'pq' is invalid, it must be one of \('srgb', 'bt709', 'linear'\)"
    with pytest.raises(ParameterError, match=msg):
        to_display([0.5], white=1.0, transfer="pq")
    with pytest.raises(ParameterError, match=r"or a gamma > 0"):
        from_display([1], white=1.0, transfer=None)  # type: ignore[arg-type]


@pytest.mark.parametrize("gamma", [0.0, -2.2, math.nan, math.inf])
def test_bad_gamma_is_refused(gamma):
    with pytest.raises(ParameterError, match=r"transfer gamma must be"):
        to_display([0.5], white=1.0, transfer=gamma)


@pytest.mark.parametrize("bits", [0, 17, 8.0, True, "8"])
def test_bad_bits_are_refused(bits):
    with pytest.raises(ParameterError, match=r"bits must be an integer in \[1, 16\]"):
        to_display([0.5], white=1.0, bits=bits)


@pytest.mark.parametrize("code", [-1, 256, np.inf, -np.inf])
def test_codes_outside_the_range_are_refused(code):
    with pytest.raises(ParameterError, match=r"code values must be in \[0, 255\] for bits=8"):
        from_display([3, code], white=1.0)


def test_non_numeric_input_is_refused():
    with pytest.raises(ParameterError, match=r"x must be an array of numbers"):
        to_display(["a"], white=1.0)
    with pytest.raises(ParameterError, match=r"code must be an array of numbers"):
        from_display(["a"], white=1.0)
