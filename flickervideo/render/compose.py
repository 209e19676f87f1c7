"""A frame from its row integrals: the renderer's two array steps.

Exports :func:`row_integrals` and :func:`compose`.

- :func:`row_integrals`, per block of frames: H[source, frame, row] = 1000 x the integral of the
  source over row r's exposure window of frame k (au: level x ms), from the shared timing code.
  The integral depends on the row and the frame, never on the column or the light's frequency,
  so a frame costs sources x rows integrals whatever the lights do;
- :func:`compose`, per frame: frame[r, c] = H_bg[r] x background[r, c] + sum_s H_s[r] x
  weight_s[r, c], each light only over its own box.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:
    from .plan import RenderPlan

__all__ = ["compose", "row_integrals"]


def row_integrals(
    plan: RenderPlan, frames: npt.ArrayLike, *, exposure: int = 0
) -> npt.NDArray[np.float64]:
    """Exact per-row exposure integrals of every source.

    Parameters
    ----------
    plan : RenderPlan
    frames : (F,) array_like of int
        Frame indices.
    exposure : int
        Which exposure of the frame (HDR); 0 is the first (the longest).

    Returns
    -------
    (S, F, R) ndarray, au
        1000 x the integral of source s over row r's window in frame k; source 0 is the
        background (its level included), then the lights in ``plan.names`` order.
    """
    k = np.asarray(frames, dtype=np.int64).reshape(-1)
    t0, t1 = plan.scene.camera.timing().windows(k, plan.shape[0])
    a, b = t0[:, :, exposure], t1[:, :, exposure]
    out = np.empty((len(plan.sources), k.size, plan.shape[0]))
    for s, light in enumerate(plan.sources):
        out[s] = light.integral(a, b)
    out *= 1000.0
    return out


def compose(plan: RenderPlan, h: npt.NDArray[np.float64]) -> npt.NDArray[np.float32]:
    """Composite one frame from its row integrals.

    Parameters
    ----------
    plan : RenderPlan
    h : (S, R) ndarray, au
        Row integrals of frame k (a slice of :func:`row_integrals`).

    Returns
    -------
    (R, C) float32 ndarray
        au, or mean photo-electrons when the plan's weights carry the channel weights.
    """
    rows = h.astype(np.float32)
    frame = plan.background * rows[0][:, None]
    for s, layer in enumerate(plan.layers, start=1):
        region = frame[layer.r0 : layer.r1, layer.c0 : layer.c1]
        region += layer.data * rows[s, layer.r0 : layer.r1, None]
    return frame
