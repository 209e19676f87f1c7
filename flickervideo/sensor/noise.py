"""The random terms of the pixel chain: fixed patterns, shot noise and the seeded generators.

Exports :class:`FixedPatterns`, :func:`fixed_patterns`, :func:`shot_noise`, :func:`frame_rng`,
:func:`fixed_rng` and :data:`SHOT_NORMAL_THRESHOLD_E`.

PRNU (a per-pixel gain, mean 1) and DSNU (a per-pixel offset, mean 0) are drawn once per sensor
and exposure; the temporal noise of a frame draws from a generator keyed by (seed, frame,
exposure), so any frame renders alone and a run is reproducible whatever else runs
(``SeedSequence`` spawn keys). Shot noise is Poisson below :data:`SHOT_NORMAL_THRESHOLD_E`
(an exact sampler, :func:`~flickervideo.sensor.poisson_table.poisson`), the rounded normal
round(N(mu, mu)) at or above it (``docs/models.md`` says why that is enough).

References
----------
EMVA Standard 1288, Release 4.0 Linear (2021): shot noise, DSNU and PRNU.
NumPy, ``numpy.random.SeedSequence``: spawn keys for independent, reproducible streams.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .._checks import show
from ..errors import ParameterError
from .poisson_table import poisson

if TYPE_CHECKING:
    from .pixel import PixelParams

__all__ = [
    "SHOT_NORMAL_THRESHOLD_E",
    "FixedPatterns",
    "RngLike",
    "fixed_patterns",
    "fixed_rng",
    "frame_rng",
    "shot_noise",
    "window_rng",
]

#: Mean (electrons) from which shot noise uses the normal approximation instead of Poisson.
SHOT_NORMAL_THRESHOLD_E = 1000.0

#: Pixels per block of :func:`shot_noise` (the table sampler's own block).
_SHOT_BLOCK = 1 << 17

#: Root spawn keys of ``SeedSequence(seed)`` used by the sensor (children 0 and 1 of the root).
_FRAME_KEY = 0
_FIXED_KEY = 1
#: Root spawn key of the temporal noise of a windowed render (:func:`window_rng`).
_WINDOW_KEY = 2

RngLike = np.random.Generator | np.random.SeedSequence | int | None


@dataclass(frozen=True, eq=False)
class FixedPatterns:
    """The fixed-pattern noise of one sensor (and exposure): drawn once, the same every frame.

    Attributes
    ----------
    prnu_gain : (..., H, W) ndarray of float32
        Per-pixel gain of the photo-signal, mean 1 (PRNU).
    dsnu_e : (..., H, W) ndarray of float32, e-
        Per-pixel dark-signal offset, mean 0 (DSNU).
    """

    prnu_gain: npt.NDArray[np.float32]
    dsnu_e: npt.NDArray[np.float32]

    @property
    def shape(self) -> tuple[int, ...]:
        """The shape of the maps."""
        return tuple(np.broadcast_shapes(self.prnu_gain.shape, self.dsnu_e.shape))


def fixed_patterns(shape: Sequence[int], params: PixelParams, rng: RngLike) -> FixedPatterns:
    """Draw the PRNU gain and DSNU offset maps of a sensor.

    Parameters
    ----------
    shape : sequence of int
        Shape of the maps, (H, W) (or (..., H, W)).
    params : PixelParams
        ``prnu`` and ``dsnu_e`` set the rms of the maps.
    rng : numpy.random.Generator (or a seed)
        Source of randomness, usually :func:`fixed_rng`; PRNU and DSNU draw from two children of
        it (``Generator.spawn``).

    Returns
    -------
    FixedPatterns
        ``prnu_gain = max(0, 1 + prnu z1)`` and ``dsnu_e = dsnu_e z2`` with z1, z2 independent
        standard normal maps (all ones and all zeros when the rms is 0).
    """
    shp = tuple(int(s) for s in shape)
    if any(s < 0 for s in shp):
        raise ParameterError(f"shape must be non-negative, got {shp}")
    prnu_rng, dsnu_rng = np.random.default_rng(rng).spawn(2)
    gain = np.ones(shp, dtype=np.float32)
    if params.prnu > 0:
        gain += np.float32(params.prnu) * prnu_rng.standard_normal(shp, dtype=np.float32)
        np.maximum(gain, 0, out=gain)
    offset = np.zeros(shp, dtype=np.float32)
    if params.dsnu_e > 0:
        offset += np.float32(params.dsnu_e) * dsnu_rng.standard_normal(shp, dtype=np.float32)
    return FixedPatterns(prnu_gain=gain, dsnu_e=offset)


def shot_noise(mu: npt.NDArray[np.float32], rng: np.random.Generator) -> npt.NDArray[np.float32]:
    """Shot noise: Poisson(mu) below the threshold, round(N(mu, mu)) at or above it.

    Parameters
    ----------
    mu : (...) ndarray of float32, e-
        Mean electrons of every pixel, finite and >= 0.
    rng : numpy.random.Generator
        Source of randomness, drawn from block by block (131,072 pixels at a time, in C
        order): in each, the Poisson samples (exact,
        :func:`~flickervideo.sensor.poisson_table.poisson`) first, then the normal ones of the
        pixels at or above :data:`SHOT_NORMAL_THRESHOLD_E`.

    Returns
    -------
    (...) ndarray of float32, e-
        Whole numbers of electrons.
    """
    flat = np.ascontiguousarray(mu, dtype=np.float32).ravel()
    out = np.empty_like(flat)
    for i in range(0, flat.size, _SHOT_BLOCK):
        _shot_block(flat[i : i + _SHOT_BLOCK], rng, out[i : i + _SHOT_BLOCK])
    return out.reshape(np.shape(mu))


def _shot_block(
    mu: npt.NDArray[np.float32], rng: np.random.Generator, out: npt.NDArray[np.float32]
) -> None:
    """Shot noise of one block of means (1-D) into ``out``."""
    if mu.max() < SHOT_NORMAL_THRESHOLD_E:  # the usual case (NaN goes on, to be refused)
        out[...] = poisson(mu, rng)
        return
    big = mu >= SHOT_NORMAL_THRESHOLD_E
    n_big = int(np.count_nonzero(big))
    if n_big == mu.size:
        out[...] = _normal_shot(mu, rng)
        return
    if 2 * n_big > mu.size:  # mostly large means: sample the others apart
        small = ~big
        out[small] = poisson(mu[small], rng)
    else:  # a mean of 0 in place of the large ones costs the sampler nothing
        out[...] = poisson(np.where(big, np.float32(0), mu), rng)
    out[big] = _normal_shot(mu[big], rng)


def _normal_shot(mu: npt.NDArray[np.float32], rng: np.random.Generator) -> npt.NDArray[np.float32]:
    z = rng.standard_normal(mu.shape, dtype=np.float32)
    z *= np.sqrt(mu)
    z += mu
    return np.rint(z, out=z)


def _check_index(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or int(value) < 0:
        raise ParameterError(f"{name} must be an integer >= 0, got {show(value)}")
    return int(value)


def frame_rng(seed: int, frame: int, exposure: int = 0) -> np.random.Generator:
    """The generator of the temporal noise of one frame and exposure.

    ``default_rng(SeedSequence(seed, spawn_key=(0, frame, exposure)))``: the same as
    ``SeedSequence(seed).spawn(1)[0].spawn(frame + 1)[frame].spawn(exposure + 1)[exposure]``,
    so any frame can be rendered alone. Child 0 of the root is the sensor's temporal noise,
    child 1 its fixed patterns (:func:`fixed_rng`); other users of the seed take children >= 2.

    Parameters
    ----------
    seed : int
        The run's (sensor's) seed, >= 0.
    frame, exposure : int
        Frame index k >= 0 and exposure index e >= 0.
    """
    key = (_FRAME_KEY, _check_index("frame", frame), _check_index("exposure", exposure))
    return np.random.default_rng(np.random.SeedSequence(_check_index("seed", seed), spawn_key=key))


def window_rng(seed: int, frame: int, exposure: int, window: int) -> np.random.Generator:
    """The generator of the temporal noise of one window of one frame and exposure.

    ``default_rng(SeedSequence(seed, spawn_key=(2, frame, exposure, window)))``: a windowed
    render (:mod:`~flickervideo.render.window`) draws each window's noise from its own stream,
    so its draws differ from the whole frame's (:func:`frame_rng`) but have the same
    distribution, pixel by pixel; child 2 of the root keeps them apart from the frame and
    fixed-pattern streams.

    Parameters
    ----------
    seed : int
        The run's (sensor's) seed, >= 0.
    frame, exposure, window : int
        Frame index k, exposure index e and window index w, each >= 0.
    """
    key = (
        _WINDOW_KEY,
        _check_index("frame", frame),
        _check_index("exposure", exposure),
        _check_index("window", window),
    )
    return np.random.default_rng(np.random.SeedSequence(_check_index("seed", seed), spawn_key=key))


def fixed_rng(seed: int, exposure: int = 0) -> np.random.Generator:
    """The generator of the fixed patterns of one exposure: spawn key (1, exposure).

    Parameters
    ----------
    seed : int
        The run's (sensor's) seed, >= 0.
    exposure : int
        Exposure index e >= 0 (each HDR exposure has its own maps; pass 0 for all exposures to
        model one photodiode read several times).
    """
    key = (_FIXED_KEY, _check_index("exposure", exposure))
    return np.random.default_rng(np.random.SeedSequence(_check_index("seed", seed), spawn_key=key))
