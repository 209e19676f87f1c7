"""The frame loop: every frame of a plan, in order, with everything its writers need.

Exports :data:`BLOCK_FRAMES`, :func:`plan_blocks`, :func:`frame_planes` and :func:`iter_frames`,
the loop that tests and renders share. Per block of frames it computes the row integrals of
every exposure (:func:`~flickervideo.render.compose.row_integrals`) and the exact ROI means from
them (:class:`~flickervideo.render.truth.RoiTruth`); per frame the planes
(:class:`~flickervideo.render.imaging.Imaging`) and the products the writers need (their
``needs``: the display and lossless frames), computed here, beside the sensor, so that writers
only write. A frame depends on its
own index and row integrals alone (its noise is drawn from its own generator), so frames may be
made on several threads and come out bit-identical. Memory holds one block of row integrals
(at most :data:`~flickervideo.scene.limits.BLOCK_BYTES`: fewer frames a block with many
lights) and the frames in flight, whatever the video's length.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..io.writers import FramePlanes
from ..scene.limits import BLOCK_FRAMES, block_frames
from .compose import row_integrals
from .plan import RenderPlan
from .truth import RoiTruth

__all__ = ["BLOCK_FRAMES", "FrameJob", "frame_planes", "iter_frames", "plan_blocks"]


@dataclass(frozen=True)
class FrameJob:
    """What one frame is made from: its index, row integrals and exact ROI means.

    ``h`` is one (S, R) array per exposure (au); ``truth`` the ROI means, (n_roi, E), or None.
    """

    k: int
    h: tuple[npt.NDArray[np.float64], ...]
    truth: npt.NDArray[np.float64] | None


def plan_blocks(
    plan: RenderPlan, frames: Sequence[int] | None = None, *, truth: RoiTruth | None = None
) -> Iterator[FrameJob]:
    """Yield the :class:`FrameJob` of each frame of ``plan`` (default all, in order).

    The row integrals and ROI means are computed a block of frames at a time
    (:func:`~flickervideo.scene.limits.block_frames`).
    """
    n = plan.scene.camera.frames
    chosen = None if frames is None else np.asarray(frames)
    n_exp = len(plan.scene.camera.exposures_ms)
    size = block_frames(len(plan.sources), plan.shape[0], n_exp)
    for start in range(0, n if chosen is None else chosen.size, size):
        # blocks of frame indices made as they are needed: nothing grows with the frame count
        block = (
            np.arange(start, min(start + size, n))
            if chosen is None
            else chosen[start : start + size]
        )
        hb = [row_integrals(plan, block, exposure=e) for e in range(n_exp)]
        means = None if truth is None else plan.imaging.truth_means(truth, hb)
        for j, k in enumerate(block):
            h = tuple(x[:, j, :] for x in hb)
            yield FrameJob(int(k), h, None if means is None else means[j])


def frame_planes(
    plan: RenderPlan, job: FrameJob, *, needs: Collection[str] = ("planes",)
) -> FramePlanes:
    """Make one frame: its planes and the other products named in ``needs``.

    ``needs`` names products of :data:`~flickervideo.io.writers.PRODUCTS` (the union of the
    writers' ``needs``); the planes are always made, the display and lossless frames only when
    named.
    """
    imaging = plan.imaging
    channels = imaging.planes(plan, job.k, job.h)
    return FramePlanes(
        k=job.k,
        channels=channels,
        display=imaging.display(channels) if "display" in needs else None,
        lossless=imaging.lossless(channels) if "lossless" in needs else None,
        truth=job.truth,
        row_integrals=job.h,
    )


def iter_frames(
    plan: RenderPlan,
    frames: Sequence[int] | None = None,
    *,
    needs: Collection[str] = ("planes",),
    truth: RoiTruth | None = None,
) -> Iterator[FramePlanes]:
    """Yield each frame of ``plan`` (default all, in order), made on this thread.

    Parameters
    ----------
    plan : RenderPlan
    frames : sequence of int, optional
        Frame indices.
    needs : collection of str
        The products to make (:data:`~flickervideo.io.writers.PRODUCTS`): with ``"display"``
        and ``"lossless"`` also the 8-bit display frame and the 16-bit lossless frame.
    truth : RoiTruth, optional
        Give each frame the exact means of these ROIs, (n_roi, E).

    Yields
    ------
    FramePlanes
        ``k``, ``channels`` (the EXR planes), ``display``, ``lossless``, ``truth``, and
        ``row_integrals``: one (S, R) array per exposure, au.
    """
    for job in plan_blocks(plan, frames, truth=truth):
        yield frame_planes(plan, job, needs=needs)
