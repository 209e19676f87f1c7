"""The exact ground truth of a render's ROIs, from the model (no image involved).

Exports :class:`RoiTruth` and :func:`roi_ground_truth`. The mean of an ROI in frame k is
sum over sources and rows of H[s, k, r] x w[s, r] / area, where w[s, r] sums source s's weight
over the ROI's columns in row r: exact, and computed from the row integrals that make the frame.
Per ROI it also records the light with most weight in it, that light's share, its fundamental
and the apparent (beat) frequency at the frame rate, and the time-averaged signal. The
frequencies are those of the segment the ROI is measured on: the light over the measured
stretch (its rows' exposures from ``measure.start_frame`` to the last frame), a schedule's
segment even when the whole schedule has no period; a stretch over segments of different
frequencies has none (None, and a note says why).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..light.segments import fundamentals
from ..metrics import apparent_frequency
from ..metrics.roi import ROI
from .plan import RenderPlan

__all__ = ["RoiTruth", "measured_span", "roi_ground_truth", "roi_row_weights"]


def roi_row_weights(plan: RenderPlan, roi: ROI) -> npt.NDArray[np.float64]:
    """(S, R) weights: the sum over the ROI's columns of each source's weight, per row."""
    ys, xs = roi.slices
    out = np.zeros((len(plan.sources), plan.shape[0]))
    out[0, ys] = plan.background[ys, xs].astype(np.float64).sum(axis=1)
    for s, layer in enumerate(plan.layers, start=1):
        r0, r1 = max(layer.r0, ys.start), min(layer.r1, ys.stop)
        c0, c1 = max(layer.c0, xs.start), min(layer.c1, xs.stop)
        if r0 < r1 and c0 < c1:
            part = layer.data[r0 - layer.r0 : r1 - layer.r0, c0 - layer.c0 : c1 - layer.c0]
            out[s, r0:r1] = part.astype(np.float64).sum(axis=1)
    return out


def roi_ground_truth(plan: RenderPlan) -> dict[str, Any]:
    """The exact expectations per ROI, by ROI name.

    Each entry holds ``weights`` (S, R) (the exact mean of a frame is ``sum(h * weights) /
    area``), ``area``, the time-averaged signal ``mean_au`` (exposure x each source's time
    average x its mean weight in the ROI), ``main_source`` (the light with most weight) and its
    ``main_source_share``, ``fundamental_hz`` and ``apparent_frequency_hz`` of the main source
    over the measured stretch, and ``frequency_note`` (None, or why there is no frequency).
    """
    cam = plan.scene.camera
    means = np.array([src.mean() for src in plan.sources])
    out: dict[str, Any] = {}
    for roi in plan.scene.rois:
        w = roi_row_weights(plan, roi)
        area = roi.width * roi.height
        share = w.sum(axis=1) / area  # mean weight of each source in the ROI
        lights = share[1:]
        main = int(np.argmax(lights)) + 1 if lights.size and np.max(lights) > 0 else 0
        f0, note = _measured_fundamental(plan, roi, main)
        out[roi.name] = {
            "weights": w,
            "area": area,
            "mean_au": float(cam.exposure_ms * np.sum(share * means)),
            "main_source": plan.names[main],
            "main_source_share": float(share[main]),
            "fundamental_hz": f0,
            "apparent_frequency_hz": None
            if f0 is None
            else float(apparent_frequency(f0, fps=cam.fps)),
            "frequency_note": note,
        }
    return out


def measured_span(plan: RenderPlan, roi: ROI) -> tuple[float, float]:
    """(start, end) s of an ROI's measured stretch.

    The span of its rows' exposure windows (every exposure) from ``measure.start_frame`` to the
    last frame.
    """
    cam = plan.scene.camera
    ys, _ = roi.slices
    frames = [plan.scene.measure.start_frame, cam.frames - 1]
    t0, t1 = cam.timing().windows(frames, [ys.start, ys.stop - 1])
    return float(t0.min()), float(t1.max())


def _measured_fundamental(
    plan: RenderPlan, roi: ROI, source: int
) -> tuple[float | None, str | None]:
    """The fundamental (Hz) of ``source`` over the ROI's measured stretch, and a note if none.

    One frequency when every segment the stretch touches has the same one; None (no note) for
    a light that is not periodic there; None and a note for segments of different frequencies.
    """
    a, b = measured_span(plan, roi)
    fs = fundamentals(plan.sources[source], a, b)
    if len(set(fs)) == 1:
        return fs[0], None
    start, last = plan.scene.measure.start_frame, plan.scene.camera.frames - 1
    shown = ", ".join("none (not periodic)" if f is None else f"{f:g} Hz" for f in fs)
    return None, (
        f"ROI {roi.name!r}: no fundamental or apparent frequency: its measured stretch (frames "
        f"{start}-{last}, {a:.6g} s to {b:.6g} s) spans {len(fs)} segments of "
        f"{plan.names[source]!r} with fundamentals {shown}"
    )


@dataclass(frozen=True)
class RoiTruth:
    """The ground truth of every ROI: per-ROI facts and the weights of the exact means.

    ``weights`` is (n_roi, S, R): the mean of ROI j in a frame is ``sum(h * weights[j])``
    (already divided by the area).
    """

    names: tuple[str, ...]
    entries: dict[str, Any]
    weights: npt.NDArray[np.float64]

    @classmethod
    def of(cls, plan: RenderPlan) -> RoiTruth:
        """The truth of the plan's scene ROIs."""
        entries = roi_ground_truth(plan)
        names = tuple(r.name for r in plan.scene.rois)
        weights = (
            np.stack([entries[n]["weights"] / entries[n]["area"] for n in names])
            if names
            else np.zeros((0, len(plan.sources), plan.shape[0]))
        )
        return cls(names, entries, weights)

    def means(
        self, h: list[npt.NDArray[np.float64]], sensitivities: tuple[float, ...]
    ) -> npt.NDArray[np.float64]:
        """(F, n_roi, E) exact ROI means of a block of frames from its row integrals (S, F, R)."""
        return np.stack(
            [
                sens * np.einsum("sfr,nsr->fn", he, self.weights)
                for he, sens in zip(h, sensitivities, strict=True)
            ],
            axis=-1,
        )
