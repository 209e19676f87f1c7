"""The pieces of a light over a time span: the stretches over which it follows one model.

Exports :func:`pieces` and :func:`fundamentals`. A :class:`~flickervideo.light.combine.Schedule`
switches from one light to the next at its change times (a chart lamp that is off, then steady,
then PWM); sums, scaled copies and blink envelopes of schedules switch with them. Over one piece
the light is a single model, so its period and fundamental are defined there even when the whole
schedule has none (``Schedule.period_s`` is ``None`` for mixed segments): the fundamental of the
segment a measurement sees is that of its piece. Every other light is one piece, itself.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

from .base import Light
from .combine import Blink, Scaled, Schedule, Sum

__all__ = ["Piece", "fundamentals", "pieces"]

#: One piece: (start s, end s, the light that applies there).
Piece = tuple[float, float, Light]


def pieces(light: Light, t_start: float, t_end: float) -> list[Piece]:
    """The stretches of [t_start, t_end] over which ``light`` follows one model, in time order.

    Parameters
    ----------
    light : Light
        A single light (not a batch).
    t_start, t_end : float, s
        The span, ``t_start <= t_end``; an empty span (a point) gives the piece at that time.

    Returns
    -------
    list of (start, end, Light)
        Consecutive pieces covering the span; the light of a piece equals ``light`` there (a
        schedule's segment, or the sum, scaled copy or blink of the parts' segments).
    """
    if isinstance(light, Schedule):
        return _schedule(light, t_start, t_end)
    if isinstance(light, Scaled):
        parts = pieces(light.light, t_start, t_end)
        if len(parts) == 1 and parts[0][2] is light.light:
            return [(t_start, t_end, light)]
        return [(a, b, Scaled(p, light.factor)) for a, b, p in parts]
    if isinstance(light, Blink):
        parts = pieces(light.carrier, t_start, t_end)
        if len(parts) == 1 and parts[0][2] is light.carrier:
            return [(t_start, t_end, light)]
        return [(a, b, dataclasses.replace(light, carrier=p)) for a, b, p in parts]
    if isinstance(light, Sum):
        return _sum(light, t_start, t_end)
    return [(t_start, t_end, light)]


def fundamentals(light: Light, t_start: float, t_end: float) -> list[float | None]:
    """The fundamental frequency (Hz, None: not periodic) of each piece of [t_start, t_end]."""
    out = []
    for _, _, p in pieces(light, t_start, t_end):
        f = p.fundamental_hz
        out.append(None if f is None or not math.isfinite(f) else float(f))
    return out


def _schedule(light: Schedule, t_start: float, t_end: float) -> list[Piece]:
    bounds = [-math.inf, *light.change_times_s, math.inf]
    out: list[Piece] = []
    for part, (lo, hi) in zip(light.lights, itertools.pairwise(bounds), strict=True):
        a, b = max(lo, t_start), min(hi, t_end)
        if a < b or (t_start == t_end and lo <= t_start < hi):
            out.extend(pieces(part, a, b))
    return out


def _sum(light: Sum, t_start: float, t_end: float) -> list[Piece]:
    parts = [pieces(x, t_start, t_end) for x in light.lights]
    if all(len(p) == 1 and p[0][2] is x for p, x in zip(parts, light.lights, strict=True)):
        return [(t_start, t_end, light)]
    edges = sorted({t for p in parts for a, b, _ in p for t in (a, b)})
    out: list[Piece] = []
    for a, b in itertools.pairwise(edges):
        mid = 0.5 * (a + b)
        chosen = [next(x for lo, hi, x in p if lo <= mid <= hi) for p in parts]
        out.append((a, b, Sum(tuple(chosen))))
    return out
