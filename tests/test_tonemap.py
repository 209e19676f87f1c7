"""Tests of the global tone map and the one-pass tone map + encode (flickervideo.isp.tonemap).

Where the expected values come from:

- ``tonemap("reinhard")``: the global operator of Reinhard, Stark, Shirley and Ferwerda,
  "Photographic tone reproduction for digital images", ACM TOG 21(3), 2002, eq. 3,
  L_d = L / (1 + L), here with L = max(x, 0) / middle, evaluated by hand on values whose
  quotients are exact in binary floating point (so the checks are exact equalities);
- ``tonemap("clip")``: its definition in the docstring, y = clip(x / (2 middle), 0, 1);
- ``tonemap_codes``: its documented contract, that it returns exactly
  ``to_display(tonemap(x, middle=, operator=), white=1, transfer=, bits=)`` for float32 input.
  The reference is that two-step computation; the test data are a log-normal sample around
  ``middle``, uniformly drawn float32 bit patterns (every exponent, denormals included),
  special values (NaN, signed zeros, infinities, denormals, the largest float32), and, for every
  code value c, the float32 values at and next to the smallest x whose two-step code exceeds c.
  Those thresholds are located independently of the module: an estimate from the published
  inverse curves (IEC 61966-2-1:1999 and ITU-R BT.709-6, retyped here) at the code boundary
  (c + 0.5) / (2**bits - 1), inverted through the operator (x = middle y / (1 - y) for
  Reinhard, x = 2 middle y for clip), then walked ulp by ulp with ``np.nextafter`` until the
  two-step code changes; the table buckets of the module (2**12 float32 bit patterns each) that
  hold a threshold are included whole at both ends.

No randomness other than the fixed-seed generators below.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flickervideo.errors import ParameterError
from flickervideo.isp import TONEMAPS, TRANSFERS, to_display, tonemap, tonemap_codes

SEED = 20240617
CURVES = [*TRANSFERS, 2.2]
MIDDLES = [1.0, 0.18, 4031.0]  # unit, 18 % grey, a 12-bit sensor's linear saturation in DN
F32 = np.float32


def two_step(x, *, middle, operator, transfer, bits=8):
    """The reference: the documented composition of the two public steps."""
    return to_display(
        tonemap(x, middle=middle, operator=operator), white=1.0, transfer=transfer, bits=bits
    )


# --- tonemap -----------------------------------------------------------------------------------


def test_reinhard_values_by_hand():
    # middle 2: v = x / 2 = 0, 0.5, 1, 3, 9 -> v / (1 + v) = 0, 1/3, 1/2, 3/4, 9/10 (each one
    # correctly rounded division of exact operands, so equal to the Python literals)
    y = tonemap([0.0, 1.0, 2.0, 6.0, 18.0], middle=2.0)
    np.testing.assert_array_equal(y, [0.0, 1 / 3, 0.5, 0.75, 0.9])
    assert y.dtype == np.float64


def test_reinhard_is_the_default_operator():
    x = np.array([0.25, 3.0, 40.0])
    np.testing.assert_array_equal(
        tonemap(x, middle=1.0), tonemap(x, middle=1.0, operator="reinhard")
    )
    np.testing.assert_array_equal(tonemap(x, middle=1.0), x / (1 + x))


@pytest.mark.parametrize("middle", [*MIDDLES, 1e-3, 7.5e6])
def test_middle_maps_to_one_half(middle):
    assert tonemap(middle, middle=middle) == 0.5
    assert tonemap(middle, middle=middle, operator="clip") == 0.5


def test_reinhard_is_linear_in_the_dark_and_never_clips():
    m = 4031.0
    dark = np.array([1e-6, 1e-3]) * m
    # y = v - v^2 + ...: the relative deviation from v is v itself
    np.testing.assert_allclose(tonemap(dark, middle=m), dark / m, rtol=1.01e-3)
    bright = np.array([10.0, 1e3, 1e6]) * m
    y = tonemap(bright, middle=m)
    np.testing.assert_allclose(y, [10 / 11, 1e3 / 1001, 1e6 / (1e6 + 1)], rtol=1e-15)
    assert np.all(y < 1.0)
    sweep = tonemap(np.geomspace(1e-3, 1e6, 1000) * m, middle=m)
    assert np.all(np.diff(sweep) > 0)  # strictly increasing: no clipping anywhere


def test_reinhard_special_values():
    y = tonemap([math.inf, -math.inf, -1.0, -0.0, 1e308, math.nan], middle=2.0)
    np.testing.assert_array_equal(y[:5], [1.0, 0.0, 0.0, 0.0, 1.0])
    assert not np.signbit(y[3])  # -0.0 becomes +0
    assert np.isnan(y[5])  # NaN is passed on (to_display then shows it as code 0)


def test_huge_finite_values_map_to_one_without_a_warning():
    np.testing.assert_array_equal(tonemap([1e308], middle=0.18), [1.0])
    np.testing.assert_array_equal(tonemap([1e308], middle=0.18, operator="clip"), [1.0])


def test_clip_values_by_hand():
    m = 3.0
    x = [-1.0, 0.0, 1.5, 3.0, 4.5, 6.0, 9.0, math.inf, -math.inf]
    # x / 6 = -, 0, 0.25, 0.5, 0.75, 1, 1.5, inf, -inf -> clipped to [0, 1]
    y = tonemap(x, middle=m, operator="clip")
    np.testing.assert_array_equal(y, [0.0, 0.0, 0.25, 0.5, 0.75, 1.0, 1.0, 1.0, 0.0])
    assert np.isnan(tonemap(math.nan, middle=m, operator="clip"))


def test_tonemap_n_dimensional_and_float32_input():
    rng = np.random.default_rng(SEED)
    x = rng.lognormal(0.0, 2.0, size=(3, 4, 5)).astype(F32)
    for op in TONEMAPS:
        y = tonemap(x, middle=0.5, operator=op)
        assert y.shape == x.shape and y.dtype == np.float64
        flat = np.array([tonemap(float(v), middle=0.5, operator=op) for v in x.ravel()])
        np.testing.assert_array_equal(y.ravel(), flat)


def test_unknown_operator_lists_the_valid_ones():
    with pytest.raises(
        ParameterError,
        match=r"operator 'aces' is invalid, it must be one of \('reinhard', 'clip'\)",
    ):
        tonemap([1.0], middle=1.0, operator="aces")
    with pytest.raises(ParameterError, match=r"operator None is invalid"):
        tonemap([1.0], middle=1.0, operator=None)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("middle", "message"),
    [
        (0.0, r"middle must be > 0, got 0.0"),
        (-1.0, r"middle must be > 0, got -1.0"),
        (math.nan, r"middle must be a finite number, got nan"),
        (math.inf, r"middle must be a finite number, got inf"),
        ("grey", r"middle must be a number, got 'grey'"),
    ],
)
def test_bad_middle_is_refused(middle, message):
    with pytest.raises(ParameterError, match=message):
        tonemap([1.0], middle=middle)
    with pytest.raises(ParameterError, match=message):
        tonemap_codes(np.ones(2, F32), middle=middle)


def test_non_numeric_input_is_refused():
    with pytest.raises(ParameterError, match=r"x must be an array of numbers"):
        tonemap(["bright"], middle=1.0)


# --- tonemap_codes: thresholds located independently ------------------------------------------


def _eotf_published(v: np.ndarray, transfer) -> np.ndarray:
    """Display value to display-linear light, the standards' inverse formulas."""
    if transfer == "srgb":  # IEC 61966-2-1:1999 clause 5
        return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)
    if transfer == "bt709":  # ITU-R BT.709-6 item 1.2
        return np.where(v < 0.081, v / 4.5, ((v + 0.099) / 1.099) ** (1 / 0.45))
    if transfer == "linear":
        return v
    return v**transfer


def thresholds(*, middle, operator, transfer, bits=8) -> np.ndarray:
    """For c = 0 .. 2**bits - 2: the smallest float32 x whose two-step code is > c."""
    top = 2**bits - 1
    c = np.arange(top)
    y = _eotf_published((c + 0.5) / top, transfer)  # display-linear value at the code boundary
    x_est = middle * y / (1 - y) if operator == "reinhard" else 2 * middle * y
    x = x_est.astype(F32)

    def code(v):
        return two_step(v, middle=middle, operator=operator, transfer=transfer, bits=bits)

    # walk down while the value below is still above c, up while x itself is not
    for _ in range(64):
        below = np.nextafter(x, F32(0))
        down = code(below) > c
        up = code(x) <= c
        if not (down.any() or up.any()):
            break
        x = np.where(down, below, np.where(up, np.nextafter(x, F32(np.inf)), x))
    else:
        raise AssertionError("threshold walk did not converge in 64 ulps")
    # the defining property, checked: code(t) > c >= code(t - 1 ulp)
    assert np.all(code(x) > c) and np.all(code(np.nextafter(x, F32(0))) <= c)
    return x


SPECIALS = np.array(
    [
        np.nan, -np.nan, -1.0, -0.0, 0.0, np.inf, -np.inf, -1e30,
        1e-45, 1.1754942e-38, 1.1754944e-38, 2e-38,  # smallest denormal, largest, smallest normal
        3.4028235e38, 1e30, 1e-30, 1.0, 0.5, 2.0,
    ],
    dtype=F32,
)  # fmt: skip


def sample(*, middle, operator, transfer, bits=8) -> np.ndarray:
    """Log-normal sample, random bit patterns, specials, and every threshold's neighbourhood."""
    rng = np.random.default_rng(SEED)
    lognormal = rng.lognormal(math.log(middle), 5.0, size=100_000).astype(F32)
    patterns = rng.integers(0, 0x7F800000, size=50_000, dtype=np.uint32).view(F32)
    t = thresholds(middle=middle, operator=operator, transfer=transfer, bits=bits)
    near = [t]
    lo, hi = t, t
    for _ in range(3):  # 3 ulps on either side
        lo, hi = np.nextafter(lo, F32(0)), np.nextafter(hi, F32(np.inf))
        near += [lo, hi]
    bits_t = t.view(np.uint32)
    bucket_ends = [(bits_t & ~np.uint32(0xFFF)).view(F32), (bits_t | np.uint32(0xFFF)).view(F32)]
    extra = np.array([middle, 2 * middle, -middle], dtype=F32)
    return np.concatenate([SPECIALS, extra, lognormal, patterns, *near, *bucket_ends])


@pytest.mark.parametrize("middle", MIDDLES)
@pytest.mark.parametrize("transfer", CURVES)
@pytest.mark.parametrize("operator", TONEMAPS)
def test_codes_equal_the_two_steps_exactly(operator, transfer, middle):
    x = sample(middle=middle, operator=operator, transfer=transfer)
    expected = two_step(x, middle=middle, operator=operator, transfer=transfer)
    assert np.unique(expected).size == 256  # every code value is exercised, each edge too
    got = tonemap_codes(x, middle=middle, operator=operator, transfer=transfer)
    assert got.dtype == np.uint8 and got.shape == x.shape
    np.testing.assert_array_equal(got, expected)


def test_special_values_give_the_documented_codes():
    x = np.array([np.nan, -1.0, -0.0, 0.0, 1e-45, np.inf, -np.inf], dtype=F32)
    for op in TONEMAPS:
        for curve in CURVES:
            got = tonemap_codes(x, middle=0.18, operator=op, transfer=curve)
            # NaN and values <= 0 give 0, the smallest denormal too (far below half a code),
            # +inf full white
            np.testing.assert_array_equal(got, [0, 0, 0, 0, 0, 255, 0])


def test_codes_at_a_threshold_by_hand():
    # linear transfer, clip, middle 0.5: y = x, code = round(255 y) (half to even);
    # code 1 starts just above x = 0.5 / 255 (0.5 rounds to 0), code 2 at 1.5 / 255 (to even)
    x1 = F32(0.5 / 255)
    x2 = F32(1.5 / 255)
    vals = np.array(
        [np.nextafter(x1, F32(0)), x1, np.nextafter(x1, F32(1)), np.nextafter(x2, F32(0)), x2],
        dtype=F32,
    )
    expected = np.rint(255 * vals.astype(np.float64)).astype(np.uint8)
    got = tonemap_codes(vals, middle=0.5, operator="clip", transfer="linear")
    np.testing.assert_array_equal(got, expected)
    assert got[0] == 0 and got[2] == 1 and got[4] == 2


@pytest.mark.parametrize("bits", [1, 2, 5, 7])
def test_fewer_bits_use_the_table_and_agree(bits):
    for op, curve in [("reinhard", "srgb"), ("clip", 2.2), ("reinhard", "bt709")]:
        x = sample(middle=0.18, operator=op, transfer=curve, bits=bits)
        got = tonemap_codes(x, middle=0.18, operator=op, transfer=curve, bits=bits)
        assert got.dtype == np.uint8
        assert got.max() == 2**bits - 1
        np.testing.assert_array_equal(
            got, two_step(x, middle=0.18, operator=op, transfer=curve, bits=bits)
        )


@pytest.mark.parametrize("bits", [9, 10, 12, 16])
def test_more_bits_take_the_two_steps_and_give_uint16(bits):
    rng = np.random.default_rng(SEED + bits)
    x = np.concatenate([SPECIALS, rng.lognormal(0.0, 4.0, 20_000).astype(F32)])
    for op in TONEMAPS:
        for curve in CURVES:
            got = tonemap_codes(x, middle=1.0, operator=op, transfer=curve, bits=bits)
            assert got.dtype == np.uint16
            assert got.max() == 2**bits - 1
            np.testing.assert_array_equal(
                got, two_step(x, middle=1.0, operator=op, transfer=curve, bits=bits)
            )


def test_float64_input_is_coded_in_float64():
    # float64 values half-way between a float32 threshold and the float32 below it: their code
    # differs from that of their float32 rounding for some of them, so a path that cast to
    # float32 first would fail here
    m, op, curve = 0.18, "reinhard", "srgb"
    t = thresholds(middle=m, operator=op, transfer=curve).astype(np.float64)
    below = np.nextafter(t.astype(F32), F32(0)).astype(np.float64)
    x64 = (t + below) / 2
    as64 = two_step(x64, middle=m, operator=op, transfer=curve)
    as32 = two_step(x64.astype(F32), middle=m, operator=op, transfer=curve)
    assert np.count_nonzero(as64 != as32) > 10
    got = tonemap_codes(x64, middle=m, operator=op, transfer=curve)
    assert got.dtype == np.uint8
    np.testing.assert_array_equal(got, as64)


@pytest.mark.parametrize(
    "make",
    [
        lambda a: a.tolist(),
        lambda a: a.astype(np.float16),
        lambda a: a.astype(">f4"),  # big-endian float32 is not the native dtype
        lambda a: np.rint(a * 1000).astype(np.int32),
    ],
    ids=["list", "float16", "big-endian", "int32"],
)
def test_other_input_types_agree_with_the_two_steps(make):
    a = np.concatenate([[-2.0, 0.0, 0.18, 1.0, 4.0], np.geomspace(1e-3, 1e3, 200)])
    x = make(a)
    for op in TONEMAPS:
        np.testing.assert_array_equal(
            tonemap_codes(x, middle=0.18, operator=op, transfer="srgb"),
            two_step(x, middle=0.18, operator=op, transfer="srgb"),
        )


def test_shapes_layouts_and_input_left_unchanged():
    rng = np.random.default_rng(SEED)
    rgb = rng.lognormal(0.0, 3.0, size=(6, 8, 3)).astype(F32)
    rgb[0, 0] = [np.nan, -0.0, -5.0]
    before = rgb.copy()
    for x in (rgb, rgb[:, ::2, ::-1], np.asfortranarray(rgb), rgb.transpose(2, 0, 1), rgb[0, 0, 1]):
        got = tonemap_codes(x, middle=1.0)
        assert np.shape(got) == np.shape(x)
        np.testing.assert_array_equal(got, two_step(x, middle=1.0, operator="reinhard",
                                                    transfer="srgb"))  # fmt: skip
    # the input is not modified (NaN, -0.0 and negatives included)
    np.testing.assert_array_equal(rgb.view(np.uint32), before.view(np.uint32))
    empty = tonemap_codes(np.zeros((0, 4), F32), middle=1.0)
    assert empty.shape == (0, 4) and empty.dtype == np.uint8


def test_gamma_given_as_an_integer_equals_the_float():
    x = sample(middle=1.0, operator="reinhard", transfer=2.0)
    np.testing.assert_array_equal(
        tonemap_codes(x, middle=1.0, transfer=2), tonemap_codes(x, middle=1.0, transfer=2.0)
    )
    np.testing.assert_array_equal(
        tonemap_codes(x, middle=1.0, transfer=2),
        two_step(x, middle=1.0, operator="reinhard", transfer=2.0),
    )


# --- tonemap_codes: errors ---------------------------------------------------------------------

X = np.array([0.1, 1.0], dtype=F32)


def test_codes_unknown_operator_lists_the_valid_ones():
    with pytest.raises(
        ParameterError,
        match=r"operator 'gamma' is invalid, it must be one of \('reinhard', 'clip'\)",
    ):
        tonemap_codes(X, middle=1.0, operator="gamma")


@pytest.mark.parametrize(
    ("transfer", "message"),
    [
        ("pq", r"transfer 'pq' is invalid, it must be one of \('srgb', 'bt709', 'linear'\)"),
        (0, r"transfer gamma must be > 0, got 0"),
        (-2.2, r"transfer gamma must be > 0, got -2.2"),
        (math.nan, r"transfer gamma must be a finite number, got nan"),
        (True, r"transfer True is invalid, it must be one of .* or a gamma > 0"),
        (None, r"transfer None is invalid"),
    ],
)
def test_codes_bad_transfer_is_refused(transfer, message):
    with pytest.raises(ParameterError, match=message):
        tonemap_codes(X, middle=1.0, transfer=transfer)


@pytest.mark.parametrize("bits", [0, 17, -8, 8.0, True, "8", None])
def test_codes_bad_bits_are_refused(bits):
    with pytest.raises(ParameterError, match=r"bits must be an integer in \[1, 16\], got"):
        tonemap_codes(X, middle=1.0, bits=bits)
