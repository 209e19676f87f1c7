"""The physical pixel chain: photo-electrons to digital numbers (DN), with noise.

Exports :class:`PixelParams`, :func:`expose`, :func:`dark_electrons`, :func:`saturation_dn`,
:func:`saturation_code`, :func:`linear_saturation`, :func:`linear_dn` and
:data:`DARK_REFERENCE_C`.

The model is the linear camera model of EMVA Standard 1288: mu_y = mu_y.dark + K mu_e and
sigma_y^2 = K^2 sigma_d^2 + sigma_q^2 + K (mu_y - mu_y.dark), in the stage order of ISETCam's
``sensorCompute``. For every pixel, with mu the mean photo-electrons through the CFA: PRNU gain
(mu_p = g mu) -> dark current (doubling every ``dark_doubling_c`` above 25 C) -> shot noise
(:func:`~flickervideo.sensor.noise.shot_noise`) -> read noise, DSNU and row noise -> full-well
clipping -> the ADC (:mod:`~flickervideo.sensor.adc`). The bottom clip is the ADC's at 0 DN, so
the black level keeps dark excursions in range; ``noise=False`` gives the mean chain (dark
current, clipping and quantisation stay). ``docs/models.md`` explains these choices.

References
----------
EMVA Standard 1288, Release 4.0 Linear (2021): the linear camera model, the photon transfer
method, DSNU and PRNU, dark current and its doubling temperature.
ISETCam (Farrell, Wandell et al., Stanford), ``sensorCompute``: the order of the pixel pipeline.
"""

from __future__ import annotations

import math
from dataclasses import KW_ONLY, dataclass

import numpy as np
import numpy.typing as npt

from .._checks import check_finite, check_interval, check_non_negative, check_positive, show
from ..errors import ParameterError
from .adc import ADC, DEFAULT_ADC
from .noise import FixedPatterns, RngLike, shot_noise
from .simple import check_full_well

__all__ = [
    "DARK_REFERENCE_C",
    "TYPICAL_PIXEL",
    "PixelParams",
    "dark_electrons",
    "expose",
    "linear_dn",
    "linear_saturation",
    "saturation_code",
    "saturation_dn",
]

#: Reference temperature of ``dark_current_e_per_s``, degrees Celsius.
DARK_REFERENCE_C = 25.0


@dataclass(frozen=True)
class PixelParams:
    """Parameters of the pixel chain (see the module docstring for the stages).

    The defaults are an ideal pixel: every noise term off until it is given (as in EMVA 1288's
    model, where each term is a parameter of its own). A scene's ``sensor:`` section starts
    from :data:`TYPICAL_PIXEL` instead, a representative automotive pixel.

    Parameters
    ----------
    full_well_e : float
        Full-well capacity, electrons, > 0 (``inf`` for a pixel that never saturates).
    read_noise_e : float
        Read (temporal dark) noise, e- rms, >= 0.
    dark_current_e_per_s : float
        Mean dark current at the reference temperature 25 C, e-/s, >= 0.
    temperature_c : float
        Sensor temperature, degrees C.
    dark_doubling_c : float
        Temperature step that doubles the dark current, C, > 0 (6.5 C by default).
    prnu : float
        Photo-response non-uniformity: rms of the per-pixel gain around 1, in [0, 1).
    dsnu_e : float
        Dark-signal non-uniformity: rms of the per-pixel offset, e-, >= 0.
    row_noise_e : float
        Temporal row noise: rms of an offset shared by a row in one frame, e-, >= 0.
    noise : bool
        False turns every random term off, the fixed patterns too (the mean chain).
    adc : ADC
        The converter; :data:`DEFAULT_ADC` by default.
    """

    full_well_e: float
    _: KW_ONLY
    read_noise_e: float = 0.0
    dark_current_e_per_s: float = 0.0
    temperature_c: float = DARK_REFERENCE_C
    dark_doubling_c: float = 6.5
    prnu: float = 0.0
    dsnu_e: float = 0.0
    row_noise_e: float = 0.0
    noise: bool = True
    adc: ADC = DEFAULT_ADC

    def __post_init__(self) -> None:
        checks = {
            "full_well_e": check_full_well,
            "read_noise_e": check_non_negative,
            "dark_current_e_per_s": check_non_negative,
            "temperature_c": check_finite,
            "dark_doubling_c": check_positive,
            "dsnu_e": check_non_negative,
            "row_noise_e": check_non_negative,
        }
        for name, check in checks.items():
            object.__setattr__(self, name, check(name, getattr(self, name)))
        prnu = check_interval("prnu", self.prnu, 0.0, 1.0, closed_low=True)
        object.__setattr__(self, "prnu", prnu)
        if not isinstance(self.noise, bool | np.bool_):
            raise ParameterError(f"noise must be True or False, got {show(self.noise)}")
        object.__setattr__(self, "noise", bool(self.noise))
        if not isinstance(self.adc, ADC):
            raise ParameterError(f"adc must be an ADC, got {show(self.adc)}")


#: A representative automotive pixel: the defaults of a scene's ``sensor:`` section (and of
#: its ``adc:``, :data:`~flickervideo.sensor.DEFAULT_ADC`).
TYPICAL_PIXEL = PixelParams(
    10000.0, read_noise_e=2.0, dark_current_e_per_s=10.0, prnu=0.005, dsnu_e=1.0, adc=DEFAULT_ADC
)


def dark_electrons(*, exposure_s: float, params: PixelParams) -> float:
    """Mean dark-current electrons of one exposure.

    ``dark_current_e_per_s * exposure_s * 2 ** ((temperature_c - 25) / dark_doubling_c)``.

    Parameters
    ----------
    exposure_s : float, s
        Exposure time, >= 0.
    params : PixelParams
    """
    t = check_non_negative("exposure_s", exposure_s)
    doublings = (params.temperature_c - DARK_REFERENCE_C) / params.dark_doubling_c
    return params.dark_current_e_per_s * t * 2.0**doublings


def _f32(x: float) -> np.float32:
    """``x`` as a float32 scalar, values beyond float32's range as inf (no overflow warning)."""
    return np.float32(x) if abs(x) < 3.4e38 else np.float32(math.copysign(math.inf, x))


def expose(
    electrons: npt.ArrayLike,
    *,
    exposure_s: float,
    params: PixelParams,
    fixed: FixedPatterns | None,
    rng: RngLike,
) -> npt.NDArray[np.float32]:
    """Run the pixel chain on one exposure: mean photo-electrons to output codes.

    Parameters
    ----------
    electrons : (..., H, W) array_like, e-
        Mean photo-electrons of every pixel (through the CFA), finite and >= 0. Rows are the
        second-last axis (row noise is shared along the last). Computed in float32.
    exposure_s : float, s
        Exposure time (for the dark current), >= 0.
    params : PixelParams
    fixed : FixedPatterns or None
        The sensor's PRNU and DSNU maps (:func:`fixed_patterns`), broadcasting to
        ``electrons``; ``None`` is allowed only when ``prnu`` and ``dsnu_e`` are 0 or
        ``noise`` is False. Unused when ``noise`` is False.
    rng : numpy.random.Generator (or a seed)
        Source of the temporal noise, usually :func:`frame_rng`; unused when ``noise`` is False.
        Shot, read and row noise draw from three children of it (``Generator.spawn``).

    Returns
    -------
    (..., H, W) ndarray of float32, DN (or companded code)
        Whole numbers in [0, 2^bits - 1]. A pixel at full well gives :func:`saturation_dn`
        (companded, with companding).

    Notes
    -----
    On one core of the development machine a 1920 x 1080 exposure takes about 0.07 s when
    every mean is above the shot-noise threshold and 0.07-0.08 s for the planes of the HD HDR
    headlamp (means around 100, 5.5 and 0.35 e-; ``benchmarks/bench_noise.py``), of which the
    shot noise takes 12-21 ns a pixel (:func:`~flickervideo.sensor.poisson_table.poisson`;
    numpy's sampler took 23-49) and the read noise's normal draws about 10; 0.003 s with
    ``noise`` False. Means scattered at random over 0-1000 e-, rather than smooth as in an
    image, cost about 0.1-0.2 s, as with numpy's sampler.
    """
    e = np.asarray(electrons, dtype=np.float32)
    if e.ndim < 2:
        raise ParameterError(f"electrons must have at least 2 axes (row, col), got {e.ndim}")
    if e.size and not (e.min() >= 0 and e.max() < np.inf):  # NaN fails both
        raise ParameterError("electrons must be finite and >= 0 (found NaN, inf or < 0)")
    dark = np.float32(dark_electrons(exposure_s=exposure_s, params=params))
    if params.noise:
        prnu_gain, dsnu = _fixed_for(fixed, params, e.shape)
        shot_rng, read_rng, row_rng = np.random.default_rng(rng).spawn(3)
        mu = e * prnu_gain if prnu_gain is not None else e
        q = shot_noise(mu + dark, shot_rng)
        if params.read_noise_e > 0:
            z = read_rng.standard_normal(e.shape, dtype=np.float32)
            z *= np.float32(params.read_noise_e)
            q += z
        if dsnu is not None:
            q += dsnu
        if params.row_noise_e > 0:
            rows = row_rng.standard_normal((*e.shape[:-1], 1), dtype=np.float32)
            q += np.float32(params.row_noise_e) * rows
    else:
        q = e + dark
    return _convert(q, params)


def _convert(q: npt.NDArray[np.float32], params: PixelParams) -> npt.NDArray[np.float32]:
    """Full well, gain, black level, ADC range and companding, in place on float32 electrons."""
    adc = params.adc
    _to_linear_dn(q, params)
    if adc.companding is not None:
        return adc.compand(q)
    return q


def _to_linear_dn(q: npt.NDArray[np.float32], params: PixelParams) -> None:
    """Full well, gain, black level and ADC range, in place on float32 electrons."""
    adc = params.adc
    np.minimum(q, _f32(params.full_well_e), out=q)
    q /= np.float32(adc.gain_e_per_dn)
    np.rint(q, out=q)
    q += np.float32(adc.black_level_dn)
    np.clip(q, np.float32(0), np.float32(adc.max_dn), out=q)


def _fixed_for(
    fixed: FixedPatterns | None, params: PixelParams, shape: tuple[int, ...]
) -> tuple[npt.NDArray[np.float32] | None, npt.NDArray[np.float32] | None]:
    """The PRNU gain and DSNU maps to apply (None for a term that is off)."""
    if fixed is None:
        if params.prnu > 0 or params.dsnu_e > 0:
            raise ParameterError(
                f"fixed is None but prnu = {params.prnu:g} and dsnu_e = {params.dsnu_e:g}: "
                "draw the maps with fixed_patterns()"
            )
        return None, None
    try:
        ok = np.broadcast_shapes(fixed.shape, shape) == shape
    except ValueError:
        ok = False
    if not ok:
        raise ParameterError(
            f"fixed patterns of shape {fixed.shape} do not fit electrons of shape {shape}"
        )
    gain = fixed.prnu_gain if params.prnu > 0 else None
    dsnu = fixed.dsnu_e if params.dsnu_e > 0 else None
    return gain, dsnu


def saturation_dn(params: PixelParams) -> float:
    """The linear DN of a saturated pixel (black level included), the same with and without noise.

    ``min(round(full_well_e / gain_e_per_dn) + black_level_dn, 2^bits - 1)``: the smaller of
    the full well's DN and the ADC's maximum. Without companding it is exactly what
    :func:`expose` returns for a pixel at full well (clipping comes after every noise term; the
    same float32 steps are used). With companding :func:`expose` returns
    ``adc.compand(saturation_dn(params))`` for it; this function stays in linear DN, so that
    ``saturation_dn(params) - black_level_dn`` is the linear saturation level that
    :func:`linear_dn` values are compared with.
    """
    well = np.array([_f32(params.full_well_e)], dtype=np.float32)
    _to_linear_dn(well, params)
    return float(well[0])


def saturation_code(params: PixelParams) -> float:
    """What :func:`expose` outputs for a saturated pixel, the value a raw frame holds there.

    :func:`saturation_dn`, companded when the ADC compands.
    """
    return float(params.adc.compand(saturation_dn(params)))


def linear_saturation(params: PixelParams) -> float:
    """The linear signal of a saturated pixel, DN above black.

    What :func:`linear_dn` values reach at full well: ``saturation_dn(params) -
    black_level_dn``.
    """
    return saturation_dn(params) - params.adc.black_level_dn


def linear_dn(dn: npt.ArrayLike, params: PixelParams) -> npt.NDArray[np.float32]:
    """Linear signal above black: ``decompand(dn) - black_level_dn``.

    Parameters
    ----------
    dn : (...) array_like, DN (or companded code)
        Output of :func:`expose`.
    params : PixelParams

    Returns
    -------
    (...) ndarray of float32, DN
        Exact for whole DN below 2^24 (float32 holds them exactly).
    """
    adc = params.adc
    return adc.decompand(dn) - np.float32(adc.black_level_dn)
