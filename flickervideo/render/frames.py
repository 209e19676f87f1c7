"""The frame loop: every frame of a plan, in order, with everything its writers need.

Exports :data:`BLOCK_FRAMES` and :func:`iter_frames`, the one loop that tests and real renders
share. Per block of frames it computes the row integrals of every exposure
(:func:`~flickervideo.render.compose.row_integrals`) and the exact ROI means from them
(:class:`~flickervideo.render.truth.RoiTruth`); per frame the planes
(:class:`~flickervideo.render.imaging.Imaging`) and, when asked for, the display and lossless
frames, computed here, beside the sensor, so that writers only write. Memory holds one block
of row integrals and one frame, whatever the video's length.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from ..io.writers import FramePlanes
from .compose import row_integrals
from .plan import RenderPlan
from .truth import RoiTruth

__all__ = ["BLOCK_FRAMES", "iter_frames"]

#: Frames whose row integrals are computed in one call.
BLOCK_FRAMES = 8


def iter_frames(
    plan: RenderPlan,
    frames: Sequence[int] | None = None,
    *,
    display: bool = False,
    lossless: bool = False,
    truth: RoiTruth | None = None,
) -> Iterator[FramePlanes]:
    """Yield each frame of ``plan`` (default all, in order).

    Parameters
    ----------
    plan : RenderPlan
    frames : sequence of int, optional
        Frame indices.
    display, lossless : bool
        Also make the 8-bit display frame and the 16-bit lossless frame.
    truth : RoiTruth, optional
        Give each frame the exact means of these ROIs, (n_roi, E).

    Yields
    ------
    FramePlanes
        ``k``, ``channels`` (the EXR planes), ``display``, ``lossless``, ``truth``, and
        ``row_integrals``: one (S, R) array per exposure, au.
    """
    ks = np.arange(plan.scene.camera.frames) if frames is None else np.asarray(frames)
    n_exp = len(plan.scene.camera.exposures_ms)
    sens = plan.scene.sensitivities
    imaging = plan.imaging
    for start in range(0, ks.size, BLOCK_FRAMES):
        block = ks[start : start + BLOCK_FRAMES]
        hb = [row_integrals(plan, block, exposure=e) for e in range(n_exp)]
        means = None if truth is None else truth.means(hb, sens)
        for j, k in enumerate(block):
            h = tuple(x[:, j, :] for x in hb)
            channels = imaging.planes(plan, int(k), h)
            yield FramePlanes(
                k=int(k),
                channels=channels,
                display=imaging.display(channels) if display else None,
                lossless=imaging.lossless(channels) if lossless else None,
                truth=None if means is None else means[j],
                row_integrals=h,
            )
