"""A render restricted to the pixels its ROIs need: windows around the ROIs, imaged as frames are.

Exports :class:`Window`, :func:`halo_px`, :func:`choose_windows`, :class:`WindowedPlan`,
:func:`window_frames`, and :class:`Canvas` (:func:`canvas_of`): the frame's rows that hold
windows, stacked, for a reader of the planes. A measurement reads only its ROIs, so a sweep over
configurations need not make whole frames: each ROI's box is grown by a halo that covers
everything the imaging does spatially, aligned to the CFA tile so that every pixel keeps its CFA
phase, and clipped to the frame; overlapping windows are merged. Per frame each window is
composited from the cropped background and layers (:func:`~flickervideo.render.compose.compose`)
over its own rows' integrals (the rows keep their absolute index, so the rolling-shutter timing
is the frame's) and imaged by the render's own imaging
(:meth:`~flickervideo.render.imaging.Imaging.planes`) with the fixed patterns cropped from the
whole frame's maps.

What reaches into an ROI (read from the imaging; ``docs/design.md``, "Coverage and blur",
"Pixel chain" and "Image processing"):

- the lens blur is already in the layer weights (:func:`~flickervideo.optics.layer_weights`);
- the sensor (shot, read, row noise, PRNU, DSNU, ADC, companding), the HDR merge, the luminance
  and the paper pixel work pixel by pixel (row noise along a row: see below);
- the demosaic's tent kernel reaches ``p - 1`` pixels with ``p`` at most the tile side
  (:mod:`~flickervideo.isp.demosaic`), so the halo of a CFA of tile side ``n`` is ``n - 1``.

Without noise a window's pixels equal the whole render's bit for bit (the same float32
operations in the same order, pixel by pixel; ``tests/test_scene_series.py`` checks every
shipped scene). With noise, each window draws its temporal noise from its own generator
(:func:`~flickervideo.sensor.noise.window_rng`, keyed by seed, frame, exposure and window): the
draws differ from the whole frame's but have the same distribution pixel by pixel; the row noise
of two windows side by side on the same rows is drawn twice (independent, where the frame shares
one value along the row), which changes only correlations between ROIs in different windows.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..metrics.roi import ROI
from ..scene.limits import block_frames
from ..sensor.noise import FixedPatterns
from .imaging import Imaging, PhysicalImaging
from .plan import Layer, RenderPlan
from .truth import RoiTruth

__all__ = [
    "Canvas",
    "Window",
    "WindowedPlan",
    "canvas_of",
    "choose_windows",
    "halo_px",
    "window_frames",
]


@dataclass(frozen=True)
class Window:
    """A rectangle of the frame: rows [r0, r1), columns [c0, c1)."""

    r0: int
    r1: int
    c0: int
    c1: int

    @property
    def slices(self) -> tuple[slice, slice]:
        """(rows, cols) of the window in the frame."""
        return slice(self.r0, self.r1), slice(self.c0, self.c1)


@dataclass(frozen=True)
class Canvas:
    """The frame's rows that hold windows, stacked: every column of the frame, fewer rows.

    ``segments`` holds (a, b, offset): frame rows [a, b) are canvas rows [offset, offset + b -
    a); each offset is a multiple of the CFA tile's rows, as each a is, so every pixel keeps
    its CFA phase, and a region keeps its shape and its row stride (the frame's width).
    """

    height: int
    width: int
    segments: tuple[tuple[int, int, int], ...]

    def row(self, r: int) -> int:
        """The canvas row of frame row ``r`` (a row of a segment)."""
        for a, b, offset in self.segments:
            if a <= r < b:
                return offset + r - a
        raise ValueError(f"row {r} is in no window")

    def slices(self, win: Window) -> tuple[slice, slice]:
        """(rows, cols) of a window on the canvas."""
        top = self.row(win.r0)
        return slice(top, top + win.r1 - win.r0), slice(win.c0, win.c1)


def canvas_of(windows: Sequence[Window], *, width: int, tile_rows: int = 1) -> Canvas:
    """The canvas of ``windows``: the union of their rows, in runs, each run tile-aligned."""
    spans: list[list[int]] = []
    for r0, r1 in sorted((w.r0, w.r1) for w in windows):
        if spans and r0 <= spans[-1][1]:
            spans[-1][1] = max(spans[-1][1], r1)
        else:
            spans.append([r0, r1])
    segments, offset = [], 0
    for a, b in spans:
        segments.append((a, b, offset))
        offset += -(-(b - a) // tile_rows) * tile_rows
    return Canvas(offset, width, tuple(segments))


def _tile(plan: RenderPlan) -> tuple[int, int]:
    """(rows, cols) of the CFA tile; (1, 1) for a plan without one (au, paper pixel)."""
    imaging = plan.imaging
    if isinstance(imaging, PhysicalImaging):
        h, w = imaging.cfa.tile.shape
        return int(h), int(w)
    return 1, 1


def halo_px(plan: RenderPlan) -> int:
    """Pixels around an ROI that reach into it through the imaging.

    The demosaic's reach, tile side - 1, for a physical sensor; 0 otherwise (every other step
    works pixel by pixel, and the lens blur is in the layer weights).
    """
    imaging = plan.imaging
    return int(imaging.cfa.size) - 1 if isinstance(imaging, PhysicalImaging) else 0


def choose_windows(plan: RenderPlan, rois: Sequence[ROI]) -> tuple[Window, ...]:
    """The windows that make ``rois`` as the whole frame does, in the order last merged.

    Each ROI's box grown by :func:`halo_px`, its start rounded down and its end up to the CFA
    tile (so every pixel keeps its CFA phase), clipped to the frame; a box that overlaps
    windows already made absorbs them (their bounding box), again until it meets none. The
    overlap test is a few array operations per box (10,000 ROIs of the HD frame: 0.5 s).
    """
    height, width = plan.shape
    th, tw = _tile(plan)
    halo = halo_px(plan)
    n = len(rois)
    box = np.zeros((n, 4), dtype=np.int64)  # r0, r1, c0, c1 of window i (made by ROI i)
    alive = np.zeros(n, dtype=bool)
    for i, roi in enumerate(rois):
        win = np.array([
            max(0, roi.y - halo) // th * th,
            min(height, -(-(roi.y + roi.height + halo) // th) * th),
            max(0, roi.x - halo) // tw * tw,
            min(width, -(-(roi.x + roi.width + halo) // tw) * tw),
        ])  # fmt: skip
        while True:  # a union can meet windows that neither part met
            hit = alive & (box[:, 0] < win[1]) & (win[0] < box[:, 1])
            hit &= (box[:, 2] < win[3]) & (win[2] < box[:, 3])
            if not hit.any():
                break
            both = np.vstack([box[hit], win])
            win = np.array([both[:, 0].min(), both[:, 1].max(), both[:, 2].min(), both[:, 3].max()])
            alive[hit] = False
        box[i], alive[i] = win, True
    return tuple(Window(*(int(v) for v in b)) for b in box[alive])


@dataclass(frozen=True)
class _Part:
    """One window's plan: its cropped sources over its rows, and the sources' indices."""

    window: Window
    plan: RenderPlan
    sources: npt.NDArray[np.int64]
    rows: npt.NDArray[np.int64]


def _crop_layer(layer: Layer, win: Window) -> Layer | None:
    """The part of a layer inside the window, placed in the window's coordinates."""
    r0, r1 = max(layer.r0, win.r0), min(layer.r1, win.r1)
    c0, c1 = max(layer.c0, win.c0), min(layer.c1, win.c1)
    if r0 >= r1 or c0 >= c1:
        return None
    data = layer.data[r0 - layer.r0 : r1 - layer.r0, c0 - layer.c0 : c1 - layer.c0]
    return Layer(layer.name, layer.light, r0 - win.r0, c0 - win.c0, data)


def _crop_imaging(imaging: Imaging, win: Window, index: int) -> Imaging:
    """The imaging of one window: the whole frame's fixed patterns cropped, its own noise."""
    out = copy.copy(imaging)
    out.window = index
    if isinstance(out, PhysicalImaging):
        ys, xs = win.slices
        out.fixed = tuple(
            None
            if f is None
            else FixedPatterns(prnu_gain=f.prnu_gain[..., ys, xs], dsnu_e=f.dsnu_e[..., ys, xs])
            for f in out.fixed
        )
    return out


@dataclass(frozen=True)
class WindowedPlan:
    """A render plan restricted to windows: per window its cropped plan, sources and rows.

    ``plan`` is the whole render's plan; ``windows`` the windows (:func:`choose_windows`).
    """

    plan: RenderPlan
    windows: tuple[Window, ...]
    parts: tuple[_Part, ...]

    @classmethod
    def of(cls, plan: RenderPlan, rois: Sequence[ROI] | None = None) -> WindowedPlan:
        """The windows of ``rois`` (default the scene's) and each window's plan."""
        chosen = choose_windows(plan, plan.scene.rois if rois is None else rois)
        parts = []
        for i, win in enumerate(chosen):
            ys, xs = win.slices
            kept, index = [], [0]
            for s, layer in enumerate(plan.layers, start=1):
                cropped = _crop_layer(layer, win)
                if cropped is not None:
                    kept.append(cropped)
                    index.append(s)
            sub = RenderPlan(
                plan.scene,
                tuple(plan.sources[s] for s in index),
                tuple(plan.names[s] for s in index),
                plan.background[ys, xs],
                tuple(kept),
                _crop_imaging(plan.imaging, win, i),
            )
            rows = np.arange(win.r0, win.r1, dtype=np.int64)
            parts.append(_Part(win, sub, np.asarray(index, dtype=np.int64), rows))
        return cls(plan, chosen, tuple(parts))

    def row_integrals(
        self, part: _Part, frames: npt.NDArray[np.int64]
    ) -> list[npt.NDArray[np.float64]]:
        """Per exposure, (S_w, F, R_w) row integrals of a window's sources over its rows, au.

        The same computation as :func:`~flickervideo.render.compose.row_integrals`, element by
        element, on the window's rows only (their absolute indices: the frame's timing).
        """
        t0, t1 = self.plan.scene.camera.timing().windows(frames, part.rows)
        out = []
        for e in range(t0.shape[2]):
            a, b = t0[:, :, e], t1[:, :, e]
            h = np.empty((len(part.plan.sources), frames.size, part.rows.size))
            for j, light in enumerate(part.plan.sources):
                h[j] = light.integral(a, b)
            h *= 1000.0
            out.append(h)
        return out


@dataclass(frozen=True)
class WindowFrame:
    """One frame of a windowed render: the windows' planes, and the ROIs' exact means.

    ``planes`` holds one entry per window, in window order (each a dict of the imaging's
    planes over the window); ``truth`` the exact ROI series of the frame, (n_roi, C), as the
    whole render's (:meth:`~flickervideo.render.imaging.Imaging.truth_means`), or None.
    """

    k: int
    planes: tuple[dict[str, npt.NDArray[np.float32]], ...]
    truth: npt.NDArray[np.float64] | None


def window_frames(
    wplan: WindowedPlan, frames: Sequence[int] | None = None, *, truth: RoiTruth | None = None
) -> Iterator[WindowFrame]:
    """Yield each frame of the windowed render (default all frames, in order).

    The row integrals are computed a block of frames at a time, as the whole render's are
    (:func:`~flickervideo.render.frames.plan_blocks`). The exact ROI means come from the
    frame's row integrals laid out as the whole frame's, (S, F, R), filled on the windows'
    sources and rows and 0 elsewhere: an ROI's weights lie on its own rows and on the sources
    that meet it, all inside its window, so its means are the whole render's, bit for bit.
    """
    plan = wplan.plan
    cam = plan.scene.camera
    chosen = np.arange(cam.frames) if frames is None else np.asarray(frames, dtype=np.int64)
    n_exp = len(cam.exposures_ms)
    size = block_frames(len(plan.sources), plan.shape[0], n_exp)
    n_src, n_rows = len(plan.sources), plan.shape[0]
    for start in range(0, chosen.size, size):
        block = chosen[start : start + size]
        per_part = [wplan.row_integrals(part, block) for part in wplan.parts]
        means = None
        if truth is not None:
            whole = [np.zeros((n_src, block.size, n_rows)) for _ in range(n_exp)]
            for part, hs in zip(wplan.parts, per_part, strict=True):
                at = np.ix_(part.sources, np.arange(block.size), part.rows)
                for e in range(n_exp):
                    whole[e][at] = hs[e]
            means = plan.imaging.truth_means(truth, whole)
        for j, k in enumerate(block):
            planes = tuple(
                part.plan.imaging.planes(part.plan, int(k), [x[:, j, :] for x in hs])
                for part, hs in zip(wplan.parts, per_part, strict=True)
            )
            yield WindowFrame(int(k), planes, None if means is None else means[j])
