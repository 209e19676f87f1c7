"""Tests of multi-exposure HDR (flickervideo.sensor.hdr) with the pixel chain that feeds it.

Where the expected values come from:

- exposure placement: the module docstring's formulas, evaluated by hand (sequential:
  offset_0 = 0, offset_e = offset_{e-1} + exposure_{e-1} + gap; simultaneous: all 0;
  explicit: the given offsets);
- the blend weight and the merge: the module docstring's definitions (alpha = 1 below
  start x sat, 0 above end x sat, linear between; m_0 = x_0,
  m_e = alpha_{e-1}(x_{e-1}) m_{e-1} + (1 - alpha_{e-1}) r_e x_e), evaluated by hand on numbers
  chosen so that every product is exact in binary floating point (band edges at powers of two);
- linearity of the merged signal over >= 120 dB of DC radiance: the physics of an ideal linear
  pixel, whose mean photo-electrons are rate x exposure x sensitivity, so the merged value must
  be rate x t_0 x s_0 / gain (DN of the longest exposure). The pixel chain runs with
  ``noise=False`` (the exact mean chain, quantised) and the merge is fed as
  ``PhysicalImaging.planes`` of ``flickervideo.render.imaging`` feeds it: ``linear_dn`` of each
  exposure, ratios t_0 s_0 / (t_e s_e), saturations ``linear_dn(saturation_dn(params))``. The
  error bound is the quantisation alone: exposure e carries at most q_e = 0.5 DN of rounding (plus
  half a code over the segment slope with companding), r_e q_e in the longest exposure's DN; the
  merge is a convex combination, so its error is at most max r_e q_e over the exposures with a
  non-zero weight, plus float32 rounding (2^-24 relative per float32 step: electrons, the division
  by the gain, the merged output; 4 steps allowed);
- with noise on: the mean over many pixels converges to the same line; the tolerance is 4
  standard errors of the mean plus the one bias the blend has, Cov(alpha(x), r x) =
  -r Var(x) / band for a level inside a blend band (the weight depends on the noisy long
  exposure; delta method, Var(x) = shot + read noise + 1/12 in DN^2, EMVA 1288's model);
- monotonicity across a blend band: with exact signals the blend of two proportional signals is
  the signal itself; the quantised merge can step back by at most
  (r_{e-1} + r_e) / (2 band_{e-1}) per DN step of the longer exposure (derived in
  ``test_merge_is_monotonic_across_the_blend_bands``).

Every random test uses a fixed seed, so it is deterministic.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flickervideo.errors import ParameterError
from flickervideo.isp import alpha, alpha_merge
from flickervideo.sensor import ADC, PixelParams, expose, frame_rng, linear_dn, saturation_dn
from flickervideo.sensor.hdr import HDR_TIMINGS, exposure_offsets

SEED = 20240612

# --- exposure_offsets --------------------------------------------------------------------------


def test_timing_names():
    assert HDR_TIMINGS == ("sequential", "simultaneous", "explicit")


def test_sequential_offsets_by_hand():
    # 10 ms, 1 ms, 0.1 ms, no gap: 0, 10 ms, 10 + 1 = 11 ms
    offs = exposure_offsets([10e-3, 1e-3, 0.1e-3])
    assert offs == pytest.approx((0.0, 10e-3, 11e-3), rel=1e-15, abs=0)
    assert isinstance(offs, tuple) and all(isinstance(o, float) for o in offs)
    assert offs[0] == 0.0
    # with a 50 us gap: 0, 10 + 0.05, 10.05 + 1 + 0.05 = 11.1 ms; the last exposure's length
    # does not enter
    assert exposure_offsets([10e-3, 1e-3, 0.1e-3], gap_s=50e-6) == pytest.approx(
        (0.0, 10.05e-3, 11.1e-3), rel=1e-15, abs=0
    )
    assert exposure_offsets([10e-3, 1e-3, 5.0], gap_s=50e-6) == exposure_offsets(
        [10e-3, 1e-3, 0.1e-3], gap_s=50e-6
    )
    # four exposures, in ms-friendly binary fractions so the sums are exact: 1/4, 1/8, 1/16, 1/32
    # s with a 1/64 s gap: 0, 1/4 + 1/64, + 1/8 + 1/64, + 1/16 + 1/64
    assert exposure_offsets([0.25, 0.125, 0.0625, 0.03125], gap_s=1 / 64) == (
        0.0,
        0.265625,
        0.40625,
        0.484375,
    )


def test_sequential_is_the_default_and_one_exposure_starts_at_zero():
    exp = [8e-3, 2e-3]
    assert exposure_offsets(exp) == exposure_offsets(exp, timing="sequential") == (0.0, 8e-3)
    for mode, extra in [("sequential", {}), ("simultaneous", {}), ("explicit", {"offsets_s": [0]})]:
        assert exposure_offsets([5e-3], timing=mode, gap_s=1e-3, **extra) == (0.0,)


def test_simultaneous_offsets_are_all_zero():
    assert exposure_offsets([10e-3, 1e-3, 0.1e-3], timing="simultaneous") == (0.0, 0.0, 0.0)
    # the gap is a sequential notion: it changes nothing here
    assert exposure_offsets([10e-3, 1e-3], timing="simultaneous", gap_s=2e-3) == (0.0, 0.0)


def test_explicit_offsets_are_returned_as_given():
    offs = exposure_offsets([10e-3, 1e-3, 0.1e-3], timing="explicit", offsets_s=[0, 2e-3, 1e-3])
    assert offs == (0.0, 2e-3, 1e-3)  # any order: another sensor's readout
    assert all(isinstance(o, float) for o in offs)
    # the gap does not move explicit offsets
    assert exposure_offsets([1e-3, 1e-3], timing="explicit", offsets_s=(0.0, 5e-3), gap_s=1e-3) == (
        0.0,
        5e-3,
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            {"timing": "staggered"},
            r"timing 'staggered' is invalid, it must be one of "
            r"\('sequential', 'simultaneous', 'explicit'\)",
        ),
        ({"timing": None}, r"timing None is invalid, it must be one of"),
        ({"gap_s": -1e-6}, r"gap_s must be >= 0, got -1e-06"),
        ({"gap_s": math.nan}, r"gap_s must be a finite number, got nan"),
        ({"gap_s": "1 us"}, r"gap_s must be a number, got '1 us'"),
        ({"timing": "explicit"}, r"timing 'explicit' needs offsets_s \(one per exposure\)"),
        (
            {"timing": "explicit", "offsets_s": [0.0, 1e-3]},
            r"offsets_s must hold one offset per exposure \(3\), got 2",
        ),
        (
            {"timing": "explicit", "offsets_s": [0.0, 1e-3, 2e-3, 3e-3]},
            r"offsets_s must hold one offset per exposure \(3\), got 4",
        ),
        (
            {"timing": "explicit", "offsets_s": [0.0, -1e-3, 2e-3]},
            r"offsets_s\[1\] must be >= 0, got -0.001",
        ),
        (
            {"timing": "explicit", "offsets_s": [0.0, 1e-3, math.inf]},
            r"offsets_s\[2\] must be a finite number, got inf",
        ),
        (
            {"offsets_s": [0.0, 1e-3, 2e-3]},
            r"offsets_s applies to timing 'explicit' only, not 'sequential'",
        ),
        (
            {"timing": "simultaneous", "offsets_s": [0.0, 0.0, 0.0]},
            r"offsets_s applies to timing 'explicit' only, not 'simultaneous'",
        ),
    ],
)
def test_exposure_offsets_errors(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        exposure_offsets([10e-3, 1e-3, 0.1e-3], **kwargs)


@pytest.mark.parametrize(
    ("exposures", "message"),
    [
        ([10e-3, 0.0], r"exposures_s\[1\] must be > 0, got 0.0"),
        ([-1e-3], r"exposures_s\[0\] must be > 0, got -0.001"),
        ([10e-3, 1e-3, math.nan], r"exposures_s\[2\] must be a finite number, got nan"),
        ([10e-3, "1 ms"], r"exposures_s\[1\] must be a number, got '1 ms'"),
        ([True], r"exposures_s\[0\] must be a number, got True"),
    ],
)
def test_bad_exposures_are_refused_by_index(exposures, message):
    for timing, extra in [("sequential", {}), ("explicit", {"offsets_s": [0.0] * len(exposures)})]:
        with pytest.raises(ParameterError, match=message):
            exposure_offsets(exposures, timing=timing, **extra)


@pytest.mark.parametrize("timing", ["sequential", "simultaneous"])
def test_no_exposures_are_refused(timing):
    with pytest.raises(ParameterError, match="exposures_s must hold at least one exposure"):
        exposure_offsets([], timing=timing)


# --- alpha -------------------------------------------------------------------------------------


def test_alpha_values_by_hand():
    # saturation 1024, band [0.5, 0.75] x 1024 = [512, 768], 256 DN wide: every value exact
    x = [-10.0, 0.0, 511.0, 512.0, 576.0, 640.0, 704.0, 767.0, 768.0, 769.0, 1024.0, 5000.0]
    expected = [1.0, 1.0, 1.0, 1.0, 0.75, 0.5, 0.25, 1 / 256, 0.0, 0.0, 0.0, 0.0]
    got = alpha(x, saturation=1024.0, start=0.5, end=0.75)
    np.testing.assert_array_equal(got, expected)
    assert got.dtype == np.float64


def test_alpha_with_the_default_band():
    # start 0.8, end 0.95 of 4031 DN (a 12-bit sensor, black 64): band [3224.8, 3829.45]
    sat = 4031.0
    lo, hi = 0.8 * sat, 0.95 * sat
    got = alpha([lo - 1, lo, (lo + hi) / 2, lo + 0.25 * (hi - lo), hi, hi + 1], saturation=sat,
                start=0.8, end=0.95)  # fmt: skip
    np.testing.assert_allclose(got, [1.0, 1.0, 0.5, 0.75, 0.0, 0.0], rtol=0, atol=1e-12)


def test_alpha_is_continuous_and_decreasing():
    x = np.linspace(0.0, 1200.0, 12001)
    a = alpha(x, saturation=1000.0, start=0.8, end=0.95)
    assert np.all(np.diff(a) <= 0)
    # slope -1 / 150 inside the band: steps of 0.1 DN change alpha by at most 0.1 / 150
    assert np.abs(np.diff(a)).max() == pytest.approx(0.1 / 150, rel=1e-9)


def test_alpha_n_dimensional_nan_and_infinities():
    x = np.array([[[100.0, 640.0], [700.0, 2000.0]]] * 3)  # (3, 2, 2)
    a = alpha(x, saturation=1024.0, start=0.5, end=0.75)
    assert a.shape == (3, 2, 2)
    np.testing.assert_array_equal(a[2], [[1.0, 0.5], [0.265625, 0.0]])
    special = alpha([np.nan, np.inf, -np.inf], saturation=1024.0, start=0.5, end=0.75)
    assert np.isnan(special[0])
    np.testing.assert_array_equal(special[1:], [0.0, 1.0])
    assert alpha(640.0, saturation=1024.0, start=0.5, end=0.75) == 0.5


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"start": 0.9, "end": 0.8}, r"start must be < end"),
        ({"start": 0.9, "end": 0.9}, r"start must be < end"),
        ({"start": 0.0, "end": 0.9}, r"start must be in \(0, 1\)"),
        ({"start": 0.8, "end": 1.5}, r"end must be in \(0, 1\]"),
        ({"saturation": 0.0}, r"saturation must be > 0"),
        ({"saturation": -1000.0}, r"saturation must be > 0"),
    ],
)
def test_alpha_refuses_a_bad_band(kwargs, message):
    args = {"saturation": 1000.0, "start": 0.8, "end": 0.95, **kwargs}
    with pytest.raises(ParameterError, match=message):
        alpha([0.0, 850.0, 1000.0], **args)


# --- alpha_merge by hand -----------------------------------------------------------------------

BAND = {"start": 0.5, "end": 0.75}  # of saturation 1024: [512, 768], 256 DN, exact arithmetic


def test_one_exposure_is_returned_as_float32():
    x = np.array([[0.0, 3.5], [1023.0, 2e6]])
    m = alpha_merge([x], ratios=[1.0], saturations=[1024.0])
    assert m.dtype == np.float32
    np.testing.assert_array_equal(m, x)


def test_two_exposure_merge_by_hand():
    x0 = np.array([100.0, 512.0, 640.0, 704.0, 768.0, 1024.0])
    x1 = np.array([7.0, 33.0, 41.0, 45.0, 49.0, 64.0])  # r x1 = 112, 528, 656, 720, 784, 1024
    m = alpha_merge([x0, x1], ratios=[1, 16], saturations=[1024, 1024], **BAND)
    # alpha(x0) = 1, 1, 0.5, 0.25, 0, 0
    expected = [100.0, 512.0, 0.5 * 640 + 0.5 * 656, 0.25 * 704 + 0.75 * 720, 784.0, 1024.0]
    np.testing.assert_array_equal(m, expected)  # 648, 716
    assert m.dtype == np.float32


def test_three_exposure_merge_by_hand_is_chained_on_the_raw_signals():
    # ratios 1, 16, 256; saturations 1024, 1024, 2048 (the last is never looked at)
    x0 = np.array([100.0, 640.0, 1024.0, 1024.0, 100.0])
    x1 = np.array([6.0, 41.0, 700.0, 1024.0, 1000.0])
    x2 = np.array([0.0, 3.0, 44.0, 500.0, 1.0])
    m = alpha_merge([x0, x1, x2], ratios=[1, 16, 256], saturations=[1024, 1024, 2048], **BAND)
    expected = [
        100.0,  # alpha_0 = 1, alpha_1 = 1: the long exposure
        648.0,  # alpha_0 = 0.5: 0.5 * 640 + 0.5 * 16 * 41; alpha_1(41) = 1 keeps it
        0.265625 * 11200 + 0.734375 * 11264,  # alpha_0 = 0 -> 16 * 700; alpha_1(700) = 68 / 256
        128000.0,  # both longer exposures saturated: 256 * 500
        256.0,  # alpha_1 looks at raw x1 = 1000 (>= 768), not at the merged 100: 256 * 1
    ]
    np.testing.assert_array_equal(m, expected)  # the third is 11247
    # the order is longest first: the same signals given shortest first merge otherwise
    rev = alpha_merge([x2, x1, x0], ratios=[1, 1 / 16, 1 / 256], saturations=[2048, 1024, 1024],
                      **BAND)  # fmt: skip
    assert not np.array_equal(rev * 256, m)


def test_merge_result_is_in_the_longest_exposures_dn():
    # the same scene seen by 4 ms and 1 ms at gains 1 and 1/2: ratio 4 / (1 * 1 / 2) = 8; a pixel
    # that saturates the long exposure is reported as 8 x the short exposure's DN
    x0 = np.array([200.0, 4000.0])
    x1 = np.array([25.0, 700.0])
    m = alpha_merge([x0, x1], ratios=[1, 8], saturations=[4000, 4000])
    np.testing.assert_array_equal(m, [200.0, 5600.0])


def test_merge_n_dimensional():
    rng = np.random.default_rng(SEED)
    x0 = rng.uniform(0, 1100, size=(2, 3, 4, 5))
    x1 = rng.uniform(0, 70, size=(2, 3, 4, 5))
    m = alpha_merge([x0, x1], ratios=[1, 16], saturations=[1024, 1024], **BAND)
    assert m.shape == (2, 3, 4, 5)
    a = np.clip((768 - x0) / 256, 0, 1)
    np.testing.assert_allclose(m, a * x0 + (1 - a) * 16 * x1, rtol=2**-23)
    np.testing.assert_array_equal(
        m[1, 2],
        alpha_merge([x0[1, 2], x1[1, 2]], ratios=[1, 16], saturations=[1024, 1024], **BAND),
    )


def test_merge_nan_in_the_exposure_in_use_gives_nan():
    m = alpha_merge([np.array([np.nan, 100.0, 2000.0]), np.array([5.0, 6.0, np.nan])],
                    ratios=[1, 16], saturations=[1024, 1024], **BAND)  # fmt: skip
    assert np.isnan(m[0]) and np.isnan(m[2])
    assert m[1] == 100.0


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"start": 0.9, "end": 0.8}, r"merge start must be < end, got start 0.9 and end 0.8"),
        ({"start": 0.8, "end": 0.8}, r"merge start must be < end, got start 0.8 and end 0.8"),
        ({"start": 0.0}, r"start must be in \(0, 1\), got 0.0"),
        ({"start": 1.0, "end": 1.0}, r"start must be in \(0, 1\), got 1.0"),
        ({"start": math.nan}, r"start must be a finite number, got nan"),
        ({"end": 0.0}, r"end must be in \(0, 1\], got 0.0"),
        ({"end": 1.05}, r"end must be in \(0, 1\], got 1.05"),
        ({"end": "high"}, r"end must be a number, got 'high'"),
    ],
)
def test_merge_band_errors(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        alpha_merge([[1.0], [2.0]], ratios=[1, 16], saturations=[1024, 1024], **kwargs)


def test_merge_band_may_end_at_saturation():
    m = alpha_merge([[896.0, 1024.0], [60.0, 60.0]], ratios=[1, 16], saturations=[1024, 1024],
                    start=0.75, end=1.0)  # fmt: skip
    np.testing.assert_array_equal(m, [0.5 * 896 + 0.5 * 960, 960.0])


@pytest.mark.parametrize(
    ("signals", "ratios", "saturations", "message"),
    [
        ([], [], [], r"signals must hold at least one exposure"),
        (
            [[1.0], [2.0]],
            [1],
            [1024, 1024],
            r"signals, ratios and saturations must have one entry per exposure, got 2, 1 and 2",
        ),
        (
            [[1.0], [2.0]],
            [1, 16],
            [1024],
            r"signals, ratios and saturations must have one entry per exposure, got 2, 2 and 1",
        ),
        (
            [[1.0]],
            [1, 16, 256],
            [1024, 1024, 1024],
            r"signals, ratios and saturations must have one entry per exposure, got 1, 3 and 3",
        ),
    ],
)
def test_merge_length_errors(signals, ratios, saturations, message):
    with pytest.raises(ParameterError, match=message):
        alpha_merge(signals, ratios=ratios, saturations=saturations)


@pytest.mark.parametrize("short_shape", [(3,), (4, 5), (1, 3)])
def test_merge_shape_mismatch_is_refused(short_shape):
    with pytest.raises(ParameterError, match=r"signals"):
        alpha_merge([np.ones((2, 3)), np.ones(short_shape)], ratios=[1, 16],
                    saturations=[1024, 1024])  # fmt: skip


# --- the pixel chain and the merge: linearity over >= 120 dB -----------------------------------

# 16-bit linear into 12-bit codes (the companding curve of test_sensor_pixel.py)
KNEES = ((0, 0), (1024, 1024), (8192, 2048), (65535, 4095))


@dataclasses.dataclass(frozen=True)
class HDRCamera:
    """Exposures (s), sensitivities and one PixelParams per exposure (one ADC), longest first."""

    exposures_s: tuple[float, ...]
    sensitivities: tuple[float, ...]
    pixels: tuple[PixelParams, ...]
    start: float = 0.8
    end: float = 0.95

    @property
    def ratios(self) -> list[float]:  # as PhysicalImaging.planes: t_0 s_0 / (t_e s_e)
        ref = self.exposures_s[0] * self.sensitivities[0]
        return [ref / (t * s) for t, s in zip(self.exposures_s, self.sensitivities, strict=True)]

    @property
    def saturations(self) -> list[float]:
        # linear DN above black, as saturation_dn documents: saturation_dn - black_level_dn
        # (PhysicalImaging.planes once decompanded this linear value a second time; see
        # test_render_merge_falls_back_with_a_companding_adc)
        return [saturation_dn(p) - p.adc.black_level_dn for p in self.pixels]

    @property
    def gain(self) -> float:
        return self.pixels[0].adc.gain_e_per_dn

    def electrons(self, rate_e_per_s: np.ndarray, e: int) -> np.ndarray:
        return rate_e_per_s * self.exposures_s[e] * self.sensitivities[e]

    def top_dn(self) -> float:
        """The highest level (longest exposure's DN) the shortest exposure still resolves."""
        return 0.9 * self.end * self.saturations[-1] * self.ratios[-1]


def _cam(exposures_ms, sensitivities, wells, adc, **kw) -> HDRCamera:
    return HDRCamera(
        tuple(t / 1000 for t in exposures_ms),
        tuple(sensitivities),
        tuple(PixelParams(w, noise=False, adc=adc) for w in wells),
        **kw,
    )


CAMERAS = {
    # staggered DOL, ratios 16 and 256, 60 000 e- well at 1 e-/DN: 1 .. 1.3e7 DN, 142 dB
    "staggered": _cam((16, 1, 1 / 16), (1, 1, 1), (60000,) * 3, ADC(16, 1.0, black_level_dn=64)),
    # split pixel (large and small photodiode read together, the small one also shorter):
    # ratios 16 and 160, 2 e-/DN, small wells of 20 000 e-: 1 .. 1.4e6 DN, 123 dB
    "split_pixel": _cam(
        (10, 10, 1), (1, 1 / 16, 1 / 16), (60000, 20000, 20000), ADC(16, 2.0, black_level_dn=64)
    ),
    # staggered into a companding ADC (16-bit linear, 12-bit codes), 50 000 e- well, a narrower
    # band: 1 .. 1.1e7 DN, 141 dB
    "companded": _cam(
        (16, 1, 1 / 16),
        (1, 1, 1),
        (50000,) * 3,
        ADC(16, 1.0, black_level_dn=64, companding=KNEES),
        start=0.7,
        end=0.9,
    ),
}


def _merge(cam: HDRCamera, rate, *, ratios=None, saturations=None, noise_rng=None, shape=None):
    """Expose every exposure of a DC rate (e-/s at sensitivity 1) and merge as the renderer."""
    lin = []
    for e, params in enumerate(cam.pixels):
        mu = cam.electrons(np.asarray(rate, dtype=np.float64), e)
        if shape is not None:
            mu = np.broadcast_to(mu, shape)
        else:
            mu = mu[None, :]
        p = (
            params
            if noise_rng is None
            else dataclasses.replace(params, noise=True, read_noise_e=2.0)
        )
        rng = None if noise_rng is None else frame_rng(SEED, noise_rng, e)
        dn = expose(mu, exposure_s=cam.exposures_s[e], params=p, fixed=None, rng=rng)
        lin.append(linear_dn(dn, p))
    return alpha_merge(
        lin,
        ratios=cam.ratios if ratios is None else ratios,
        saturations=cam.saturations if saturations is None else saturations,
        start=cam.start,
        end=cam.end,
    )


def _quantisation_dn(cam: HDRCamera, dn: np.ndarray, e: int) -> np.ndarray:
    """Rounding error bound of exposure e's linear DN at true level dn (its own DN)."""
    adc = cam.pixels[e].adc
    q = np.full_like(dn, 0.5)  # the ADC's rounding to whole DN
    if adc.companding is not None:
        # half a code over the slope of the segment; 30 DN of look-ahead past a knee
        # (more than half a code over the flattest slope, 0.5 * 57343 / 2047 = 14 DN)
        xs, ys = np.array(adc.companding).T
        seg = np.clip(np.searchsorted(xs, dn + adc.black_level_dn + 30) - 1, 0, len(xs) - 2)
        q += 0.5 * (xs[seg + 1] - xs[seg]) / (ys[seg + 1] - ys[seg])
    return q


def _error_bound(cam: HDRCamera, expected_dn: np.ndarray) -> np.ndarray:
    """max r_e q_e over the exposures that can carry weight, + float32 rounding (4 steps)."""
    ratios, sats = cam.ratios, cam.saturations
    bound = _quantisation_dn(cam, expected_dn, 0)
    for e in range(1, len(ratios)):
        prev = expected_dn / ratios[e - 1]  # true level of exposure e - 1, its own DN
        # exposure e has weight only if the raw x_{e-1} is above start x sat_{e-1}
        used = prev + _quantisation_dn(cam, prev, e - 1) > cam.start * sats[e - 1]
        q = ratios[e] * _quantisation_dn(cam, expected_dn / ratios[e], e)
        bound = np.where(used, np.maximum(bound, q), bound)
    return bound + 4 * 2.0**-24 * expected_dn


def _levels(cam: HDRCamera, n: int = 1500) -> np.ndarray:
    """A logarithmic sweep in the longest exposure's DN, from 1 DN to ``top_dn``."""
    return np.geomspace(1.0, cam.top_dn(), n)


@pytest.mark.parametrize("name", list(CAMERAS))
def test_merge_is_linear_over_120_db_of_dc_radiance(name):
    cam = CAMERAS[name]
    dn = _levels(cam)
    assert dn[-1] / dn[0] >= 1e6  # >= 120 dB of radiance
    rate = dn * cam.gain / (cam.exposures_s[0] * cam.sensitivities[0])  # e-/s
    merged = _merge(cam, rate)[0].astype(np.float64)
    expected = rate * cam.exposures_s[0] * cam.sensitivities[0] / cam.gain
    np.testing.assert_allclose(expected, dn, rtol=1e-12)
    err = np.abs(merged - expected)
    bound = _error_bound(cam, expected)
    assert np.all(err <= bound), (
        f"worst error {np.max(err / bound):.3g} x the quantisation bound at "
        f"{expected[np.argmax(err / bound)]:.6g} DN"
    )
    # at the bottom (up to 900 DN, below the first companding knee) the long exposure alone:
    # half a DN absolute, a relative error of 0.5 / signal
    low = expected < 900
    assert np.all(err[low] <= 0.5 + 1e-9)
    # above 1e4 DN the relative error is at most bound / signal, largest where a shorter
    # exposure takes over, r_e q_e / (start sat_{e-1} r_{e-1}): staggered 8 / 48 000 and
    # 128 / 768 000 (1.7e-4); split pixel 8 / 24 000 and 80 / 128 000 (6.3e-4); companded
    # 16 x 4 / 35 000 and 256 x 4 / 560 000, half a code of slope 1/7 being 3.5 DN (1.9e-3)
    rel_max = {"staggered": 1.7e-4, "split_pixel": 6.3e-4, "companded": 1.9e-3}[name]
    assert np.max(err[expected > 1e4] / expected[expected > 1e4]) <= rel_max
    # the bound is sharp (the sweep comes within a factor 2 of it), so an error of twice the
    # quantisation would fail
    assert np.max(err / bound) > 0.5
    # the sweep reaches the shortest exposure: the longest alone saturates 40 x below the top
    assert expected[-1] > 40 * cam.saturations[0]
    top_only = np.minimum(expected, cam.saturations[0])
    assert np.abs(top_only[-1] - expected[-1]) > 1e3 * bound[-1]


@pytest.mark.parametrize("name", list(CAMERAS))
def test_linearity_check_can_fail(name):
    # the same sweep, merged with a wrong ratio or with the ADC's top as the saturation level
    cam = CAMERAS[name]
    dn = _levels(cam, 400)
    rate = dn * cam.gain / (cam.exposures_s[0] * cam.sensitivities[0])
    bound = _error_bound(cam, dn)

    def worst(**kw):
        return float(np.max(np.abs(_merge(cam, rate, **kw)[0] - dn) / bound))

    assert worst() <= 1.0
    # exposure-time ratios only (ignoring sensitivity), or each ratio 1/16 (6 %) too high
    times_only = [cam.exposures_s[0] / t for t in cam.exposures_s]
    wrong = times_only if times_only != cam.ratios else [r * (1 + 1 / 16) for r in cam.ratios]
    wrong[0] = 1.0
    assert worst(ratios=wrong) > 10
    # saturations at the ADC's top rather than the full well's DN (saturation_dn): what
    # the render had under companding (test_render_merge_falls_back_with_a_companding_adc)
    adc = cam.pixels[0].adc
    assert worst(saturations=[adc.max_dn - adc.black_level_dn] * 3) > 10


def test_saturated_long_exposure_has_weight_zero_and_the_dark_one_weight_one():
    # with the real pixel chain: a pixel at full well gives linear_dn == the saturation level
    # (companded too, within half a code over the slope), so alpha = 0 exactly and the merge is
    # r_e x_e of the shorter exposure; below start x sat the merge is the long exposure itself
    for cam in CAMERAS.values():
        sats = cam.saturations
        x_sat = linear_dn(expose(np.array([[1e9]]), exposure_s=0.0, params=cam.pixels[0],
                                 fixed=None, rng=None), cam.pixels[0])  # fmt: skip
        assert x_sat[0, 0] >= cam.end * sats[0]
        assert alpha(x_sat, saturation=sats[0], start=cam.start, end=cam.end)[0, 0] == 0.0
        dn = np.array([10.0, 0.5 * cam.start * sats[0], 3 * sats[0]])
        rate = dn * cam.gain / (cam.exposures_s[0] * cam.sensitivities[0])
        lin = [
            linear_dn(expose(cam.electrons(rate, e)[None], exposure_s=cam.exposures_s[e],
                             params=p, fixed=None, rng=None), p)[0]
            for e, p in enumerate(cam.pixels)
        ]  # fmt: skip
        merged = _merge(cam, rate)[0]
        assert lin[0][2] == pytest.approx(sats[0], abs=15)  # saturated
        np.testing.assert_array_equal(merged[:2], lin[0][:2])
        assert merged[2] == np.float32(cam.ratios[1] * lin[1][2])


def test_pixel_saturation_levels_used_by_the_merge():
    cams = CAMERAS
    assert cams["staggered"].saturations == [60000.0] * 3
    assert cams["split_pixel"].saturations == [30000.0, 10000.0, 10000.0]  # wells / 2 e-/DN
    assert cams["companded"].saturations == [50000.0] * 3  # linear DN, not the companded code
    assert cams["staggered"].ratios == [1.0, 16.0, 256.0]
    assert cams["split_pixel"].ratios == pytest.approx([1.0, 16.0, 160.0], rel=1e-15)
    # the ADC clips first when the well exceeds it: 2^16 - 1 - 64
    big = PixelParams(1e6, noise=False, adc=ADC(16, 1.0, black_level_dn=64))
    assert float(linear_dn(saturation_dn(big), big)) == 65535.0 - 64


@pytest.mark.parametrize("name", ["staggered", "split_pixel"])
def test_merge_with_noise_is_linear_in_the_mean(name):
    # read noise 2 e- and shot noise on, every exposure with its own frame generator; 128 x 128
    # pixels per level, 24 levels over the whole range
    cam = CAMERAS[name]
    shape = (128, 128)
    levels = np.geomspace(20.0, cam.top_dn(), 24)
    g = cam.gain
    sats, ratios = cam.saturations, cam.ratios
    for i, dn in enumerate(levels):
        rate = dn * g / (cam.exposures_s[0] * cam.sensitivities[0])
        m = _merge(cam, np.array([rate]), noise_rng=i, shape=shape).astype(np.float64)
        se = m.std() / math.sqrt(m.size)
        # the blend's bias where the level is inside a band: r Var(x) / band (see the docstring)
        bias = 0.0
        for e in range(len(ratios) - 1):
            x = dn / ratios[e]  # exposure e's level, its own DN
            var = x / g + (2.0 / g) ** 2 + 1 / 12
            lo, hi = cam.start * sats[e], cam.end * sats[e]
            if lo - 5 * math.sqrt(var) < x < hi + 5 * math.sqrt(var):
                bias += ratios[e] * var / (hi - lo)
        assert abs(m.mean() - dn) <= 4 * se + bias, (i, dn, m.mean(), se, bias)
        # and the noise is that of the exposure in use, not more: var(m) <= max r^2 Var(x_e)
        var_max = max(r**2 * (dn / r / g + (2.0 / g) ** 2 + 1 / 12) for r in ratios)
        assert m.var() <= 1.1 * var_max


def test_noisy_mean_check_can_fail():
    # a ratio 1/16 (6 %) too high shifts the mean above the first band by dn / 16: many standard
    # errors
    cam = CAMERAS["staggered"]
    dn = 3 * cam.saturations[0]
    rate = dn / cam.exposures_s[0]
    wrong = [1.0, 16 * (1 + 1 / 16), 256.0]
    m = _merge(cam, np.array([rate]), noise_rng=0, shape=(128, 128), ratios=wrong)
    m = m.astype(np.float64)
    assert abs(m.mean() - dn) > 50 * m.std() / math.sqrt(m.size)


def test_merge_is_monotonic_across_the_blend_bands():
    # Dense DC sweeps through both blend bands, noise off. With exact signals the blend of
    # proportional signals is the signal itself. Quantised: when x_{e-1} steps from X to X + 1
    # with x_e fixed at n, the merge changes by r_{e-1} alpha(X + 1) + (r_e n - r_{e-1} X) / band
    # (alpha falls by 1 / band), and |r_e n - r_{e-1} X| <= (r_{e-1} + r_e) / 2 (each within
    # half its DN of the level): the merge may step back by at most (r_{e-1} + r_e) / (2 band);
    # a step of x_e only adds (1 - alpha) r_e >= 0.
    cam = CAMERAS["staggered"]
    sats, ratios = cam.saturations, cam.ratios
    for e in (1, 2):
        band = (cam.end - cam.start) * sats[e - 1]
        tol = (ratios[e - 1] + ratios[e]) / (2 * band)
        centre = sats[e - 1] * ratios[e - 1]  # the longer exposure's saturation, longest DN
        dn = np.linspace(0.7 * centre, 1.05 * centre, 200_001)
        rate = dn / cam.exposures_s[0]
        m = _merge(cam, rate)[0].astype(np.float64)
        steps = np.diff(m)
        assert steps.min() >= -tol, (e, steps.min(), tol)
        assert m[-1] - m[0] == pytest.approx(dn[-1] - dn[0], abs=ratios[e])
        # the check can fail: a ratio half the right one makes the merge fall in the band
        wrong = list(ratios)
        wrong[e] /= 2
        bad = np.diff(_merge(cam, rate, ratios=wrong)[0].astype(np.float64))
        assert bad.min() < -100 * tol


# --- the renderer's merge with a companding ADC ------------------------------------------------


def _render_lamp_hdr(companding):
    """Merged HDR of frame 0 of the shipped headlamp scene, shrunk, a DC lamp, noise off."""
    import yaml

    from flickervideo.render import plan_render, row_integrals
    from flickervideo.scene.load import default_scene_path, scene_from_dict

    with open(default_scene_path().parent / "headlamp_hdr.yaml") as f:
        data = yaml.safe_load(f)
    data["camera"].update(frames=1, width=48, height=32)
    data["sensor"]["noise"] = False
    data["sensor"]["adc"] = {"bits": 16, "gain_e_per_dn": 1.0, "black_level_dn": 64}
    if companding is not None:
        data["sensor"]["adc"]["companding"] = [list(k) for k in companding]
    data["lights"][0]["circle"] = {"center": [24, 16], "radius": 8}
    data["lights"][0]["source"] = {"kind": "constant", "level": 1.0}
    plan = plan_render(scene_from_dict(data))
    h = [row_integrals(plan, [0], exposure=e)[:, 0, :] for e in range(3)]
    return plan.imaging.planes(plan, 0, h)["hdr"]


def test_render_merge_falls_back_with_a_companding_adc():
    # the 10 000 e- well saturates the 11 ms exposure (10 000 DN at 1 e-/DN); the lamp is taken
    # from the 0.043 ms one, about 1 400 DN, which companding codes to within half a code over
    # the slope 1/7 (3.5 DN, 0.3 %)
    linear = _render_lamp_hdr(None)[16, 24]
    assert linear > 30 * 10000  # the linear ADC's merge reaches far above the well (350 720)
    companded = _render_lamp_hdr(KNEES)[16, 24]
    assert companded == pytest.approx(linear, rel=3e-3)
