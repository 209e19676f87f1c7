"""The sensor stage: mean photo-electrons of each pixel to the raw codes an ADC outputs.

Contract: pure functions of arrays and frozen parameter objects; no scene, no files. Randomness
comes from generators keyed by (seed, frame, exposure).

- :mod:`~flickervideo.sensor.simple`: the seed paper's pixel (sensitivity as a scale, full well
  as a clip, optional shot and read noise), in the paper's arbitrary unit: what a sweep and a
  scene's ``sensor: {model: paper}`` compute;
- :mod:`~flickervideo.sensor.pixel`, :mod:`~flickervideo.sensor.noise`,
  :mod:`~flickervideo.sensor.adc`: the physical chain of EMVA 1288 (PRNU, dark current, shot,
  read, DSNU and row noise, full well, ADC and companding);
- :mod:`~flickervideo.sensor.poisson_table`: an exact vectorised Poisson sampler (shot noise);
- :mod:`~flickervideo.sensor.cfa`: colour filter arrays (tile, planes, mosaic);
- :mod:`~flickervideo.sensor.hdr`: where each exposure of a multi-exposure row sits in time.
"""

from .adc import ADC, DEFAULT_ADC
from .cfa import CFA, CFA_PATTERNS, CHANNEL_KINDS, Plane, mosaic
from .hdr import HDR_TIMINGS, exposure_offsets
from .noise import (
    SHOT_NORMAL_THRESHOLD_E,
    FixedPatterns,
    fixed_patterns,
    fixed_rng,
    frame_rng,
    shot_noise,
)
from .pixel import (
    DARK_REFERENCE_C,
    TYPICAL_PIXEL,
    PixelParams,
    dark_electrons,
    expose,
    linear_dn,
    linear_saturation,
    saturation_code,
    saturation_dn,
)
from .poisson_table import POISSON_TABLE_LIMIT, poisson
from .simple import apply_full_well, apply_sensitivity, check_full_well, paper_exposure, paper_noise

__all__ = [
    "ADC",
    "CFA",
    "CFA_PATTERNS",
    "CHANNEL_KINDS",
    "DARK_REFERENCE_C",
    "DEFAULT_ADC",
    "HDR_TIMINGS",
    "POISSON_TABLE_LIMIT",
    "SHOT_NORMAL_THRESHOLD_E",
    "TYPICAL_PIXEL",
    "FixedPatterns",
    "PixelParams",
    "Plane",
    "apply_full_well",
    "apply_sensitivity",
    "check_full_well",
    "dark_electrons",
    "expose",
    "exposure_offsets",
    "fixed_patterns",
    "fixed_rng",
    "frame_rng",
    "linear_dn",
    "linear_saturation",
    "mosaic",
    "paper_exposure",
    "paper_noise",
    "poisson",
    "saturation_code",
    "saturation_dn",
    "shot_noise",
]
