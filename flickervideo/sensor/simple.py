"""The seed paper's pixel model: sensitivity as a scale factor, full well as a clip.

Exports :func:`apply_sensitivity` and :func:`apply_full_well` (checked scalars, Pyxel's
``apply_simple_full_well_capacity`` habit), and the vectorised chain that the sweep engine
(:mod:`flickervideo.sweep.pixel`) and a scene's ``sensor: {model: paper}`` render
(:mod:`flickervideo.render.paper`) share, so that both are one camera: :func:`scale`,
:func:`paper_noise`, :func:`clip_full_well` and :func:`paper_exposure`, with the merge of its
exposures, :func:`~flickervideo.isp.merge.paper_merge` (the ISP's stage).
The signal is the paper's arbitrary unit, the integral of the light over the exposure in
level x ms ("Photo-diode model": a DC level of 1 seen for 11 ms gives 11 au); sensitivity
scales it and the full well clips it, "a zero-order approximation of a full-well capacity".
Optional shot and read noise count the signal in electrons (``electrons_per_au``); several
exposures are merged by the alpha blend of :func:`~flickervideo.isp.merge.alpha_blend`
(:func:`~flickervideo.isp.merge.paper_merge`).

The chain's functions take values that broadcast against the signal (a scalar, or a column
(b, 1) per configuration of a sweep) and do no checks: their callers' declarations have
checked every value. They are float64 throughout, so that a render's exact ground truth and a
sweep's series are the same numbers.

References
----------
Wittpahl, Braun, Deegan: *An analytic-numerical image flicker study to test novel flicker
metrics*, section "Photo-diode model".
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_positive, show
from ..errors import ParameterError

__all__ = [
    "apply_full_well",
    "apply_sensitivity",
    "check_full_well",
    "clip_full_well",
    "paper_exposure",
    "paper_noise",
    "scale",
]

FloatArray = npt.NDArray[np.float64]


def check_full_well(name: str, value: object) -> float:
    """Return a full-well level as a float: > 0, ``inf`` allowed (no clipping), NaN refused."""
    try:
        out = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        out = math.nan
    if not out > 0:  # also NaN
        raise ParameterError(f"{name} must be > 0 (inf for none), got {show(value)}")
    return out


def apply_sensitivity(x: npt.ArrayLike, sensitivity: float) -> npt.NDArray[np.float64]:
    """Return ``sensitivity * x``.

    Parameters
    ----------
    x : (...) array_like, au
        Integrated signal.
    sensitivity : float
        Scale factor, > 0.
    """
    return check_positive("sensitivity", sensitivity) * np.asarray(x, dtype=np.float64)


def apply_full_well(x: npt.ArrayLike, full_well: float) -> npt.NDArray[np.float64]:
    """Return ``x`` clipped to the full well, ``min(x, full_well)``.

    Parameters
    ----------
    x : (...) array_like
        Signal, in the unit of ``full_well``.
    full_well : float
        Saturation level, > 0; ``inf`` for a pixel that never saturates.
    """
    fw = check_full_well("full_well", full_well)
    return np.minimum(np.asarray(x, dtype=np.float64), fw)


def scale(x: FloatArray, sensitivity: Any) -> FloatArray:
    """``sensitivity * x``; a sensitivity of exactly 1 returns ``x`` itself (no pass).

    Parameters
    ----------
    x : (...) float64 ndarray, au
        Integrated signal.
    sensitivity : float or array broadcasting against ``x``
        Scale factor(s), > 0.
    """
    if isinstance(sensitivity, float | int) and sensitivity == 1.0:
        return x
    return sensitivity * x


def clip_full_well(x: FloatArray, full_well: Any) -> FloatArray:
    """``min(x, full_well)``; a full well of exactly ``inf`` returns ``x`` itself (no pass).

    Parameters
    ----------
    x : (...) float64 ndarray, au after sensitivity
    full_well : float or array broadcasting against ``x``
        Clip level(s), > 0, ``inf`` for none.
    """
    if isinstance(full_well, float | int) and full_well == math.inf:
        return x
    return np.minimum(x, full_well)


def paper_noise(
    x: FloatArray, *, electrons_per_au: float, read_noise_e: float, rng: np.random.Generator
) -> FloatArray:
    """Shot and read noise of the paper pixel: ``(Poisson(k x) + sigma N(0, 1)) / k``.

    The signal counted in electrons (k = ``electrons_per_au``) is Poisson (NumPy's exact
    sampler in float64: the sensor's table sampler,
    :func:`~flickervideo.sensor.noise.shot_noise`, is float32 with a normal approximation
    from 1000 e-, which a sweep's series must not change to), plus normal read noise; the sum
    goes back to au. A negative signal counts as 0 electrons. The draws are in this order: all
    Poisson samples of ``x`` (C order), then, with ``read_noise_e > 0``, all normal ones.

    Parameters
    ----------
    x : (...) float64 ndarray, au
        Mean signal (after sensitivity).
    electrons_per_au : float
        Photo-electrons per au, > 0.
    read_noise_e : float
        Read noise, e- rms, >= 0.
    rng : numpy.random.Generator
        The stream of this signal alone (keyed by frame and exposure, or configuration and
        exposure), so that the result does not depend on what else is drawn.

    Returns
    -------
    (...) float64 ndarray, au
        Mean ``x`` (for x >= 0), variance ``x / k + (sigma / k)^2``.
    """
    electrons = rng.poisson(np.maximum(electrons_per_au * x, 0.0)).astype(np.float64)
    if read_noise_e > 0:
        electrons += read_noise_e * rng.standard_normal(x.shape)
    return electrons / electrons_per_au


def paper_exposure(
    x: FloatArray,
    *,
    sensitivity: Any,
    full_well: Any,
    noise: tuple[float, float] | None = None,
    rng: np.random.Generator | None = None,
) -> FloatArray:
    """One exposure of the paper pixel: sensitivity, then noise, then the full-well clip.

    Parameters
    ----------
    x : (...) float64 ndarray, au
        The light's integral over each exposure window (times coverage).
    sensitivity, full_well
        As :func:`scale` and :func:`clip_full_well`.
    noise : (electrons per au, read noise e-), optional
        None: noiseless (the exact expected signal below the full well).
    rng : numpy.random.Generator, optional
        Needed with ``noise``.

    Returns
    -------
    (...) float64 ndarray, au after sensitivity
    """
    y = scale(x, sensitivity)
    if noise is not None:
        assert rng is not None, "noise needs a generator"
        y = paper_noise(y, electrons_per_au=noise[0], read_noise_e=noise[1], rng=rng)
    return clip_full_well(y, full_well)
