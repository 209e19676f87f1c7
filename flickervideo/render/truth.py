"""The exact ground truth of a render's ROIs, from the model (no image involved).

Exports :class:`RoiTruth` and :func:`roi_ground_truth`. The mean of an ROI in frame k is
sum over sources and rows of H[s, k, r] x w[s, r] / area, where w[s, r] sums source s's weight
over the ROI's columns in row r: exact, and computed from the row integrals that make the frame.
Per ROI it also records the light with most weight in it, that light's share, its fundamental
and the apparent (beat) frequency at the frame rate, and the light's long-run time-averaged
signal through the ROI (not the video's mean: the manifest takes that from the exact series). The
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
from ..metrics import apparent_frequency, light_steady
from ..metrics.roi import ROI
from .plan import RenderPlan

__all__ = ["RoiTruth", "measured_span", "roi_ground_truth", "roi_row_weights"]


def _boxes(plan: RenderPlan) -> npt.NDArray[np.int64]:
    """(L, 4) rows [r0, r1) and columns [c0, c1) of each light's box."""
    return np.array([(ly.r0, ly.r1, ly.c0, ly.c1) for ly in plan.layers], dtype=np.int64).reshape(
        -1, 4
    )


def roi_row_weights(
    plan: RenderPlan, roi: ROI, boxes: npt.NDArray[np.int64] | None = None
) -> list[tuple[int, npt.NDArray[np.float64]]]:
    """Each source with weight in the ROI, and its (R,) weights: the sums over the ROI's columns.

    Only the sources whose box meets the ROI are listed (the background first, when it has
    weight there), so that many lights cost only those over each ROI.
    """
    ys, xs = roi.slices
    n_rows = plan.shape[0]
    out: list[tuple[int, npt.NDArray[np.float64]]] = []
    bg = np.zeros(n_rows)
    bg[ys] = plan.background[ys, xs].astype(np.float64).sum(axis=1)
    if bg.any():
        out.append((0, bg))
    b = _boxes(plan) if boxes is None else boxes
    meets = (b[:, 0] < ys.stop) & (b[:, 1] > ys.start) & (b[:, 2] < xs.stop) & (b[:, 3] > xs.start)
    for i in np.flatnonzero(meets):
        layer = plan.layers[i]
        r0, r1 = max(layer.r0, ys.start), min(layer.r1, ys.stop)
        c0, c1 = max(layer.c0, xs.start), min(layer.c1, xs.stop)
        w = np.zeros(n_rows)
        part = layer.data[r0 - layer.r0 : r1 - layer.r0, c0 - layer.c0 : c1 - layer.c0]
        w[r0:r1] = part.astype(np.float64).sum(axis=1)
        if w.any():
            out.append((int(i) + 1, w))
    return out


def roi_ground_truth(plan: RenderPlan) -> dict[str, Any]:
    """The exact expectations per ROI, by ROI name.

    Each entry holds ``weights`` (the sources with weight in the ROI and their (R,) row
    weights: the exact mean of a frame is ``sum(h[s] . w for s, w in weights) / area``),
    ``area``, ``light_long_run_mean`` (exposure x each source's long-run time average x its
    mean weight in the ROI: au, or the first exposure's electrons before its sensitivity; a
    schedule's time average is its last segment's, so this is not the mean of the video),
    ``main_source`` (the light with most weight), ``light_steady`` (whether its maximum equals
    its minimum: a constant lamp, with no darker state) and its
    ``main_source_share``, ``fundamental_hz`` and ``apparent_frequency_hz`` of the main source
    over the measured stretch, and ``frequency_note`` (None, or why there is no frequency).
    """
    cam = plan.scene.camera
    means = np.array([src.mean() for src in plan.sources])
    boxes = _boxes(plan)
    out: dict[str, Any] = {}
    for roi in plan.scene.rois:
        w = roi_row_weights(plan, roi, boxes)
        area = roi.width * roi.height
        share = np.zeros(len(plan.sources))  # mean weight of each source in the ROI
        for s, row in w:
            share[s] = row.sum() / area
        lights = share[1:]
        main = int(np.argmax(lights)) + 1 if lights.size and np.max(lights) > 0 else 0
        f0, note = _measured_fundamental(plan, roi, main)
        out[roi.name] = {
            "weights": w,
            "area": area,
            "light_long_run_mean": float(cam.exposure_ms * np.sum(share * means)),
            "main_source": plan.names[main],
            "light_steady": bool(
                light_steady(plan.sources[main].minimum(), plan.sources[main].maximum())
            ),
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
        f"{plan.names[source]!r} with fundamentals {shown}, so its FMI, FDI and MMP measure the "
        "changes between them (the schedule switching the light) as well as any flicker within "
        "one; measure within one segment (measure.start_frame, --start-frame) for its flicker"
    )


@dataclass(frozen=True)
class RoiTruth:
    """The ground truth of every ROI: per-ROI facts and the weights of the exact means.

    ``weights`` is a sparse (n_roi, S x R) matrix: the mean of ROI j in a frame is the dot of
    its row with the frame's row integrals (S, R) flattened, already divided by the area. Only
    the sources over an ROI hold weights in its row, so 10,000 lights with their default ROIs
    cost 10,000 short rows, not 10,000 x 10,000 x R numbers.
    """

    names: tuple[str, ...]
    entries: dict[str, Any]
    weights: Any  # scipy.sparse.csr_matrix, (n_roi, S * R)

    @classmethod
    def of(cls, plan: RenderPlan) -> RoiTruth:
        """The truth of the plan's scene ROIs."""
        from scipy import sparse  # heavy: loaded on first use

        entries = roi_ground_truth(plan)
        names = tuple(r.name for r in plan.scene.rois)
        n_src, n_rows = len(plan.sources), plan.shape[0]
        rows, cols, vals = [], [], []
        for j, n in enumerate(names):
            area = entries[n]["area"]
            for src, w in entries[n].pop("weights"):
                (r_idx,) = np.nonzero(w)
                rows.append(np.full(r_idx.size, j))
                cols.append(src * n_rows + r_idx)
                vals.append(w[r_idx] / area)
        shape = (len(names), n_src * n_rows)
        if vals:
            data = (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols)))
            weights = sparse.csr_matrix(data, shape=shape)
        else:
            weights = sparse.csr_matrix(shape)
        return cls(names, entries, weights)

    def means(
        self, h: list[npt.NDArray[np.float64]], sensitivities: tuple[float, ...]
    ) -> npt.NDArray[np.float64]:
        """(F, n_roi, E) exact ROI means of a block of frames from its row integrals (S, F, R)."""
        out = []
        for he, sens in zip(h, sensitivities, strict=True):
            s, f, r = he.shape
            flat = np.ascontiguousarray(he.transpose(1, 0, 2)).reshape(f, s * r)
            out.append(sens * np.asarray(self.weights @ flat.T).T)
        return np.stack(out, axis=-1)
