"""Multi-exposure HDR: where each exposure sits in a row's time.

Exports :data:`HDR_TIMINGS` and :func:`exposure_offsets`.

Timing (the start of each exposure relative to the row's start):

- ``sequential`` (staggered, "DOL"): a row's exposures follow one another, each ``gap`` after
  the previous one ends: offset_0 = 0, offset_e = offset_{e-1} + exposure_{e-1} + gap;
- ``simultaneous`` (split pixel: a large and a small photodiode side by side): all start
  together, offset_e = 0;
- ``explicit``: the offsets are given, for other sensors.

The merge of the exposures is the ISP's (:mod:`flickervideo.isp.merge`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from .._checks import check_non_negative, check_positive, validate_choice
from ..errors import ParameterError

__all__ = ["HDR_TIMINGS", "exposure_offsets", "sequential_offsets"]

#: HDR exposure placements, by name.
HDR_TIMINGS = ("sequential", "simultaneous", "explicit")


def exposure_offsets(
    exposures_s: Sequence[float],
    *,
    timing: str = "sequential",
    gap_s: float = 0.0,
    offsets_s: Sequence[float] | None = None,
) -> tuple[float, ...]:
    """Start of each exposure relative to the row's start (s).

    Parameters
    ----------
    exposures_s : sequence of float, s
        Exposure times in the order the sensor reads them (longest first, usually).
    timing : {"sequential", "simultaneous", "explicit"}
    gap_s : float, s
        Dead time between consecutive sequential exposures, >= 0.
    offsets_s : sequence of float, s
        The offsets, for ``timing="explicit"`` only (one per exposure, each >= 0).

    Returns
    -------
    tuple of float, s
    """
    mode = validate_choice("timing", timing, HDR_TIMINGS)
    exp = [check_positive(f"exposures_s[{i}]", e) for i, e in enumerate(exposures_s)]
    if not exp:
        raise ParameterError("exposures_s must hold at least one exposure")
    gap = check_non_negative("gap_s", gap_s)
    if mode == "explicit":
        if offsets_s is None:
            raise ParameterError("timing 'explicit' needs offsets_s (one per exposure)")
        offs = [check_non_negative(f"offsets_s[{i}]", o) for i, o in enumerate(offsets_s)]
        if len(offs) != len(exp):
            raise ParameterError(
                f"offsets_s must hold one offset per exposure ({len(exp)}), got {len(offs)}"
            )
        return tuple(offs)
    if offsets_s is not None:
        raise ParameterError(f"offsets_s applies to timing 'explicit' only, not {mode!r}")
    if mode == "simultaneous":
        return (0.0,) * len(exp)
    return tuple(sequential_offsets(exp, gap))


def sequential_offsets(exposures: Sequence[Any], gap: Any) -> list[Any]:
    """Offsets of exposures that follow one another: 0, then the previous end plus the gap.

    Works on numbers and, elementwise, on arrays (a batch of cameras).
    """
    out: list[Any] = [0.0 * exposures[0]]
    for e in exposures[:-1]:
        out.append(out[-1] + e + gap)
    return out
