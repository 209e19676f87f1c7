"""How dark a render's ROIs can be: each ROI's exact signal with every light at its lowest level.

Exports :func:`floor_light` and :func:`dark_signals`. FDI's off-level rule (case (A) of
:func:`~flickervideo.metrics.off_level_cases`) compares X_ref,off with x_dark, the ROI's exact
signal with each source (the background included) at its minimum level: an off stretch or patch
brighter than that by more than the threshold was not dark. A source held at its minimum is a
constant at ``light.minimum()``, whose exposure integral is exposure x minimum, except under an
envelope that switches it (a blink): the envelope stays and only the carrier is held at its
minimum. That is what makes ``p2020_validation``'s 5 ms patches right: their frame-synchronous
gate is open for the first 5 ms of every 11 ms exposure, so the darkest such a patch can be is
5 ms x 0.25 = 1.25 au (its off stretch), not 0. x_dark is the least over the rendered frames of
the series so made, computed a block of frames at a time (memory does not grow with the video).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from ..light import Constant, Light
from ..light.combine import Blink, Scaled, Schedule, Sum
from ..scene.limits import block_frames

if TYPE_CHECKING:
    from .plan import RenderPlan
    from .truth import RoiTruth

__all__ = ["dark_signals", "floor_light"]


def floor_light(light: Light) -> Light | None:
    """The light held at its lowest level, keeping the envelopes that switch it.

    None when that is a constant at ``light.minimum()`` (no envelope inside): its exposure
    integral is then exposure x minimum, in closed form. A blink keeps its envelope with its
    carrier floored; a schedule, sum or scaled light that holds a blink floors each part.
    """
    if isinstance(light, Blink):
        carrier = floor_light(light.carrier) or Constant(level=float(light.carrier.minimum()))
        return dataclasses.replace(light, carrier=carrier)
    parts = (
        light.lights
        if isinstance(light, Schedule | Sum)
        else (light.light,)
        if isinstance(light, Scaled)
        else ()
    )
    floors = [floor_light(p) for p in parts]
    if all(f is None for f in floors):
        return None
    held = tuple(
        f or Constant(level=float(p.minimum())) for f, p in zip(floors, parts, strict=True)
    )
    if isinstance(light, Scaled):
        return dataclasses.replace(light, light=held[0])
    if isinstance(light, Schedule):
        return Schedule(lights=held, change_times_s=light.change_times_s)
    return Sum(lights=held)


def dark_signals(plan: RenderPlan, truth: RoiTruth) -> npt.NDArray[np.float64]:
    """(n_roi,) x_dark of each ROI, in the unit of its first exposure's series.

    The least over the rendered frames of the ROI's exact signal (first exposure, times its
    sensitivity: au, or electrons) with every source at its lowest level (:func:`floor_light`).
    Without an envelope anywhere every frame gives the same, exposure x the sum over sources of
    its mean weight in the ROI x its minimum, and one frame is computed.
    """
    cam = plan.scene.camera
    floors = [floor_light(src) for src in plan.sources]
    held = np.array([cam.exposure_ms * float(src.minimum()) for src in plan.sources])
    switched = [s for s, f in enumerate(floors) if f is not None]
    n_frames = cam.frames if switched else 1
    size = block_frames(len(plan.sources), plan.shape[0], 1)
    out = np.full(len(truth.names), np.inf)
    for start in range(0, n_frames, size):
        block = np.arange(start, min(start + size, n_frames))
        h = np.broadcast_to(held[:, None, None], (len(plan.sources), block.size, plan.shape[0]))
        if switched:
            h = h.copy()
            t0, t1 = cam.timing().windows(block, plan.shape[0])
            for s in switched:
                h[s] = 1000.0 * floors[s].integral(t0[:, :, 0], t1[:, :, 0])  # type: ignore[union-attr]
        means = truth.means([np.ascontiguousarray(h)], plan.scene.sensitivities[:1])
        out = np.minimum(out, means[:, :, 0].min(axis=0))
    return out
