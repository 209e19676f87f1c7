"""The HDR merge: exposures of one frame blended into one linear image.

Exports :func:`alpha`, :func:`alpha_merge`, :func:`alpha_blend`, :func:`check_merge` and
:func:`paper_merge` (the seed paper pixel's exposures, :mod:`flickervideo.sensor.simple`).

Merge (the seed paper's announced "configurable alpha blend"), chained from the longest exposure
to the shortest. With x_e the linear signal (DN above black) of exposure e, r_e the ratio of
exposure x sensitivity of the longest exposure to that of exposure e, and sat_e the linear
saturation level of exposure e:

    m_0 = x_0
    m_e = alpha_{e-1} m_{e-1} + (1 - alpha_{e-1}) r_e x_e,
    alpha_{e-1} = 1 below start sat_{e-1}, 0 above end sat_{e-1}, linear between (in x_{e-1}).

The weight of each step looks at the raw level of the next-longer exposure, so the merge falls
back to a shorter exposure exactly where the longer one nears saturation. The result is linear,
in the longest exposure's DN. This is where the HDR flicker artefact comes from: a PWM lamp that
saturates the long exposure is taken from a short one, which may miss the pulses.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_interval, check_positive
from ..errors import ParameterError

__all__ = ["alpha", "alpha_blend", "alpha_merge", "check_merge", "paper_merge"]


def alpha(x: npt.ArrayLike, *, saturation: float, start: float, end: float) -> npt.NDArray[Any]:
    """Weight of the longer exposure in a merge step.

    1 below ``start * saturation``, 0 above ``end * saturation``, linear between.

    Parameters
    ----------
    x : array_like
        Linear signal of the longer exposure (DN above black).
    saturation : float
        Its linear saturation level, > 0.
    start, end : float
        Fractions of the saturation level, 0 < start < end <= 1.
    """
    s, e = check_merge(start, end)
    sat = check_positive("saturation", saturation)
    return _weight(np.asarray(x, dtype=np.float64), s * sat, e * sat)


def _weight(x: Any, lo: Any, hi: Any) -> Any:
    """1 below ``lo``, 0 above ``hi``, linear between."""
    return np.clip((hi - x) / (hi - lo), 0.0, 1.0)


def check_merge(start: float, end: float) -> tuple[float, float]:
    """Check the merge fractions: 0 < start < end <= 1."""
    s = check_interval("start", start, 0.0, 1.0)
    e = check_interval("end", end, 0.0, 1.0, closed_high=True)
    if s >= e:
        raise ParameterError(f"merge start must be < end, got start {start!r} and end {end!r}")
    return s, e


def alpha_merge(
    signals: Sequence[npt.ArrayLike],
    *,
    ratios: Sequence[float],
    saturations: Sequence[float],
    start: float = 0.8,
    end: float = 0.95,
) -> npt.NDArray[np.float32]:
    """Merge exposures, longest first, into one linear image in the longest exposure's DN.

    Parameters
    ----------
    signals : sequence of (H, W) array_like
        Linear signals (DN above black) of each exposure, longest first, finite, all of one
        shape (a weight of 0 does not mask a NaN).
    ratios : sequence of float
        Exposure x sensitivity of the longest exposure over that of each exposure (1 for the
        first).
    saturations : sequence of float
        Linear saturation level (DN above black) of each exposure.
    start, end : float
        Blend band as fractions of the longer exposure's saturation, 0 < start < end <= 1.

    Returns
    -------
    (H, W) float32 ndarray
        The merged signal.
    """
    s, e = check_merge(start, end)
    if not signals:
        raise ParameterError("signals must hold at least one exposure")
    if not (len(signals) == len(ratios) == len(saturations)):
        raise ParameterError(
            f"signals, ratios and saturations must have one entry per exposure, got "
            f"{len(signals)}, {len(ratios)} and {len(saturations)}"
        )
    arrays = [np.asarray(x, dtype=np.float64) for x in signals]
    shapes = {x.shape for x in arrays}
    if len(shapes) != 1:
        raise ParameterError(
            f"signals must all have one shape, got {', '.join(str(x.shape) for x in arrays)}"
        )
    r = [check_positive(f"ratios[{i}]", x) for i, x in enumerate(ratios)]
    sats = [check_positive(f"saturations[{i}]", x) for i, x in enumerate(saturations)]
    return alpha_blend(arrays, ratios=r, saturations=sats, start=s, end=e).astype(np.float32)


def alpha_blend(
    signals: Sequence[npt.NDArray[np.float64]],
    *,
    ratios: Sequence[Any],
    saturations: Sequence[Any],
    start: float,
    end: float,
) -> npt.NDArray[np.float64]:
    """The merge's arithmetic, float64, for checked inputs that broadcast (a batch of pixels).

    ``m_0 = x_0``, ``m_e = alpha(x_{e-1}) m_{e-1} + (1 - alpha(x_{e-1})) r_e x_e`` with alpha
    1 below ``start`` x sat_{e-1}, 0 above ``end`` x sat_{e-1}, linear between.
    """
    merged = signals[0]
    for i in range(1, len(signals)):
        a = _weight(signals[i - 1], start * saturations[i - 1], end * saturations[i - 1])
        merged = a * merged + (1.0 - a) * (ratios[i] * signals[i])
    return np.asarray(merged, dtype=np.float64)


def paper_merge(
    signals: Sequence[npt.NDArray[np.float64]],
    *,
    exposures_ms: Sequence[Any],
    sensitivities: Sequence[Any],
    full_wells: Sequence[Any],
    start: Any,
    end: Any,
) -> npt.NDArray[np.float64]:
    """The exposures of the seed paper's pixel, most exposed first, merged by the alpha blend.

    One exposure is returned as it is. Otherwise the ratio of exposure e is
    ``exposure_0 sensitivity_0 / (exposure_e sensitivity_e)`` and its saturation its full well
    (au after sensitivity, finite for every exposure but the last);
    :func:`alpha_blend` chains them, so the result is in the first exposure's scale.

    Parameters
    ----------
    signals : sequence of (...) float64 ndarray, au after sensitivity
        Each exposure's output of :func:`~flickervideo.sensor.simple.paper_exposure`,
        broadcasting together.
    exposures_ms, sensitivities, full_wells : sequences, one entry per exposure
        Scalars or arrays broadcasting against the signals.
    start, end : float or array
        The blend band, fractions of the longer exposure's full well, 0 < start < end <= 1.
    """
    if len(signals) == 1:
        return signals[0]
    ref = exposures_ms[0] * sensitivities[0]
    ratios = [ref / (t * g) for t, g in zip(exposures_ms, sensitivities, strict=True)]
    return alpha_blend(signals, ratios=ratios, saturations=full_wells, start=start, end=end)
