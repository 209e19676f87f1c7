"""A scene's ROIs measured as ``render`` + ``measure`` of it would, without files or whole frames.

Exports :class:`SceneSeries`, :class:`SceneFrames`, :func:`measure_scene`, :func:`scene_frames`
and :func:`default_options`. A sweep over scenes must not have a camera model of its own: for
each configuration (a :class:`~flickervideo.scene.Scene`) :func:`measure_scene` gives, per ROI
(per CFA plane on a raw channel), the series and the metrics-table entries that ``flickervideo
measure`` of the render's folder writes to ``metrics.json``, and the exact ground truth that
``run.json`` holds. It runs the render's own frame code and ``measure``'s own core:

- the frames: the whole render's (:func:`~flickervideo.render.iter_frames`, the plain path, the
  definition) or the windowed render's (:mod:`~flickervideo.render.window`: only the pixels the
  ROIs need, each window imaged as the frame is; read on a canvas of the windows' rows where
  ``measure`` takes the same sums there as on the frame), handed to
  :func:`~flickervideo.measure.measure` by :class:`SceneFrames`, a
  :class:`~flickervideo.io.frame_source.FrameSource` whose header attributes, channels and
  frame rate are those the render's EXR frames carry;
- the measurement defaults of the render's ``rois.json`` (the scene's ``measure`` section), and
  the notes ``measure`` repeats from it (``render: ...``);
- the ground truth of :class:`~flickervideo.render.manifest.ManifestWriter` (the exact series
  from the row integrals), which ``measure`` also reads for the references (each ROI's
  ``light_steady``, ``x_ref_off_not_dark``, ``x_ref_on_kind``), as it reads ``run.json``.

Without noise the windowed path gives the plain path's numbers exactly, and both give those of
the files (float32 EXR planes, float64 header attributes) exactly; with noise the windowed path's
draws differ from the render's but have the same distribution (:mod:`~flickervideo.render.window`
says which correlations differ). ``tests/test_scene_series.py`` checks both on every shipped
scene.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..campaign.plan import ALWAYS_RENDERED
from ..io.frame_source import FloatFrame, FrameSource, pick_channel
from ..io.rois import ROI_DEFAULT_KEYS
from ..isp import KIND_CHANNELS
from ..measure import MeasureOptions, MeasureResult, measure
from ..measure.options import check_reference_rois, merge_options
from ..metrics import get_metric
from ..metrics.roi import ROISeries, sums_directly
from ..render import PaperImaging, PhysicalImaging, RenderPlan, RoiTruth, iter_frames, plan_render
from ..render.manifest import ManifestWriter
from ..render.window import Canvas, Window, WindowedPlan, canvas_of, window_frames
from ..scene import Scene, with_frames

__all__ = ["SceneFrames", "SceneSeries", "default_options", "measure_scene", "scene_frames"]

#: One frame: its index, a function giving a plane of the whole frame, its exact ROI means.
Frame = tuple[int, Callable[[str], FloatFrame], npt.NDArray[np.float64] | None]


@dataclass(frozen=True)
class SceneSeries:
    """What ``render`` + ``measure`` of a scene give, per ROI.

    ``measurement`` is ``measure``'s result (``rois``: the entries of ``metrics.json``'s
    ``rois``; ``series``: the (F, n) means; ``notes``; ``source``; ``options``), ``truth`` the
    entries of ``run.json``'s ``ground_truth.rois``, ``truth_series`` the exact ROI series
    (F, n_roi, C) that ``groundtruth.csv`` holds, ``truth_notes`` ``run.json``'s ``notes``, and
    ``windows`` the windows made (None: whole frames).
    """

    measurement: MeasureResult
    truth: list[dict[str, Any]]
    truth_series: npt.NDArray[np.float64]
    truth_notes: list[str]
    windows: tuple[Window, ...] | None

    @property
    def rois(self) -> list[dict[str, Any]]:
        """The metrics-table entries, one per measured series (``metrics.json``'s ``rois``)."""
        return self.measurement.rois

    @property
    def notes(self) -> list[str]:
        """The measurement's notes, as ``metrics.json`` has them."""
        return self.measurement.notes

    @property
    def series(self) -> ROISeries:
        """The measured series: ``mean`` and ``maximum``, (F, n), one column per entry."""
        return self.measurement.series

    @property
    def source(self) -> dict[str, Any]:
        """What ``metrics.json`` says of the input (the in-memory render, its channel, ...)."""
        return self.measurement.source

    @property
    def options(self) -> MeasureOptions:
        """The options measured with (the saturation level found filled in)."""
        return self.measurement.options


def _plane_names(plan: RenderPlan) -> tuple[str, ...]:
    """The channels of the render's EXR frames, without making one."""
    imaging, n_exp = plan.imaging, len(plan.scene.camera.exposures_ms)
    if isinstance(imaging, PhysicalImaging):
        kinds = tuple(KIND_CHANNELS[k] for k in imaging.cfa.kinds)
        return (*(f"raw.e{e}" for e in range(n_exp)), "hdr", *kinds, "Y")
    if isinstance(imaging, PaperImaging) and imaging.exposures > 1:
        return (*(f"au.e{e}" for e in range(imaging.exposures)), "Y")
    return ("Y",)


class SceneFrames(FrameSource):
    """A scene's frames made in memory, as ``measure`` reads a render folder.

    Parameters
    ----------
    plan : RenderPlan
    truth : RoiTruth
    frames : callable
        Returns an iterator of (k, plane of name, exact ROI means (n_roi, C)) per frame, in
        order (the plain or the windowed path).
    channel : str, optional
        The channel measured (default ``Y``, as for a render folder).
    metrics : sequence of str
        Extra metrics of the ground truth (``render --metric``).
    windows : tuple of Window, optional
        The windows the frames are made of (None: whole frames).
    canvas : Canvas, optional
        The frames hold only the windows' rows (:class:`~flickervideo.render.window.Canvas`);
        ``rois`` are the scene's ROIs on it. None: whole frames.

    ``render_run`` is the part of ``run.json`` that ``measure`` reads (the scene, the ground
    truth), once the frames have been read. :meth:`iter_channels` reuses its arrays between
    frames (``measure`` keeps only the means); :meth:`__iter__` yields copies.
    """

    def __init__(
        self,
        plan: RenderPlan,
        truth: RoiTruth,
        frames: Callable[[], Iterator[Frame]],
        *,
        channel: str | None = None,
        metrics: Sequence[str] = (),
        windows: tuple[Window, ...] | None = None,
        canvas: Canvas | None = None,
    ) -> None:
        scene, imaging = plan.scene, plan.imaging
        self.plan = plan
        self.windows = windows
        self.canvas = canvas
        self.kind = "render"
        self.path = Path(f"<scene {scene.name}>")
        self.names = None
        self.saturation_level = None
        self.height, self.width = plan.shape if canvas is None else (canvas.height, canvas.width)
        # the scene's ROIs where the frames hold them (on a canvas: their rows moved)
        self.rois = scene.rois if canvas is None else tuple(
            dataclasses.replace(r, y=canvas.row(r.y)) for r in scene.rois
        )  # fmt: skip
        self.channels = _plane_names(plan)
        self.channel = pick_channel(channel, self.channels, "Y", str(self.path))
        # the first frame's header, as the EXR reader gives it (doubles read back unchanged)
        self.attributes = {**imaging.exr_attributes(), **imaging.frame_attributes(0)}
        fps = self.attributes.get("framesPerSecond")
        self.fps = float(fps) if isinstance(fps, (Fraction, int, float)) and fps > 0 else None
        self._frames = frames
        extra = [get_metric(m) for m in metrics]
        self.manifest = ManifestWriter(plan, truth, ("exr",), metrics=extra)
        self._run: dict[str, Any] | None = None
        self._truth: tuple[list[dict[str, Any]], list[str]] | None = None

    @property
    def n_frames(self) -> int:
        """Number of frames (the scene's camera.frames)."""
        return self.plan.scene.camera.frames

    def iter_channels(
        self, extra: tuple[str, ...] = ()
    ) -> Iterator[tuple[FloatFrame, dict[str, FloatFrame]]]:
        """Yield each frame's channel with its ``extra`` channels; the truth is kept."""
        self._run = self._truth = None
        for k, get, means in self._frames():
            if means is not None:
                self.manifest.series[k] = means
            yield get(self.channel), {c: get(c) for c in extra}

    def __iter__(self) -> Iterator[FloatFrame]:
        """Yield the frames in order, each a new (R, C) float64 array."""
        for frame, _ in self.iter_channels():
            yield frame.copy()

    def frame(self, k: int) -> FloatFrame:
        """Frame ``k``, made by running the frames up to it."""
        k = self._check_index(k, self.n_frames)
        for j, frame in enumerate(self):
            if j == k:
                return frame
        raise AssertionError(k)  # pragma: no cover - _check_index bounds k

    def ground_truth(self) -> tuple[list[dict[str, Any]], list[str]]:
        """``run.json``'s ``ground_truth.rois`` and ``notes``, once the frames have been read.

        Computed once per reading (the statistics, metrics and x_dark of the exact series).
        """
        if self._truth is None:
            rois, fit = self.manifest.truth_entries()
            self._truth = rois, [*self.manifest.notes, *fit]
        return self._truth

    def render_run(self) -> dict[str, Any]:
        """The part of ``run.json`` that ``measure`` reads: the kind, scene and ground truth."""
        if self._run is None:
            rois, _ = self.ground_truth()
            self._run = {
                "kind": "flickervideo render",
                "scene": self.plan.scene.resolved,
                "ground_truth": {"start_frame": self.plan.scene.measure.start_frame,
                                 "rois": rois},
            }  # fmt: skip
        return self._run


def _plain(plan: RenderPlan, truth: RoiTruth) -> Callable[[], Iterator[Frame]]:
    """The whole render's frames (the definition)."""

    def frames() -> Iterator[Frame]:
        for fp in iter_frames(plan, truth=truth):
            ch = fp.channels
            yield fp.k, lambda name, ch=ch: ch[name].astype(np.float64), fp.truth  # type: ignore[misc]

    return frames


def _windowed(
    wplan: WindowedPlan, truth: RoiTruth, canvas: Canvas | None
) -> Callable[[], Iterator[Frame]]:
    """The windowed render's frames, pasted into buffers (0 outside the windows).

    Whole-frame buffers, or the canvas's rows only.
    """
    shape = wplan.plan.shape if canvas is None else (canvas.height, canvas.width)
    at = [w.slices if canvas is None else canvas.slices(w) for w in wplan.windows]

    def frames() -> Iterator[Frame]:
        buffers: dict[str, FloatFrame] = {}

        def get(name: str, planes: tuple[dict[str, Any], ...]) -> FloatFrame:
            buf = buffers.get(name)
            if buf is None:
                buf = buffers[name] = np.zeros(shape)
            for where, p in zip(at, planes, strict=True):
                buf[where] = p[name]
            return buf

        for wf in window_frames(wplan, truth=truth):
            yield wf.k, lambda name, p=wf.planes: get(name, p), wf.truth  # type: ignore[misc]

    return frames


def default_options(scene: Scene, overrides: Mapping[str, Any] | None = None) -> MeasureOptions:
    """The options ``measure`` takes for the render's folder, with ``overrides``.

    The folder's ``rois.json`` defaults (the scene's ``measure`` section), merged with
    ``overrides`` (keys of :class:`~flickervideo.measure.MeasureOptions`, None ignored) as
    ``measure``'s options merge with them (:func:`~flickervideo.measure.options.merge_options`).
    """
    dump = scene.measure.model_dump()
    found = {k: dump[k] for k in ROI_DEFAULT_KEYS if dump.get(k) is not None}
    opts = merge_options(found, dict(overrides or {}))
    check_reference_rois(opts, scene.rois)
    return opts


def measure_scene(
    scene: Scene,
    *,
    metrics: Sequence[str] | None = None,
    frames: int | None = None,
    options: MeasureOptions | Mapping[str, Any] | None = None,
    channel: str | None = None,
    windowed: bool = True,
) -> SceneSeries:
    """What ``measure`` of the render of ``scene`` gives, per ROI, and the render's truth.

    Parameters
    ----------
    scene : Scene
        The configuration.
    metrics : sequence of str, optional
        Metrics of the registry (or ``MODULE:FUNCTION``) in both the measurement (``measure
        --metric``) and the truth (``render --metric``); FMI, FDI and MMP are always there
        (named here, they are not added twice, as a dataset's renders do).
    frames : int, optional
        Render this many frames instead of the scene's (``render --frames``,
        :func:`~flickervideo.scene.with_frames`).
    options : MeasureOptions or mapping, optional
        How to measure: a MeasureOptions as it is, or a mapping of its keys that overrides the
        render folder's defaults (the scene's ``measure`` section) as ``measure``'s options do
        (``{"reference_on_roi": "patch"}``); default those defaults.
    channel : str, optional
        The EXR channel measured (default ``Y``; a raw channel, ``raw.e0``, measures per CFA
        plane, as ``measure --channel raw.e0`` does).
    windowed : bool
        Make only the windows the ROIs need (:mod:`~flickervideo.render.window`); False makes
        whole frames (the definition; the same numbers without noise).

    Returns
    -------
    SceneSeries
    """
    if frames is not None:
        scene = with_frames(scene, frames)
    extra = tuple(m for m in metrics or () if m not in ALWAYS_RENDERED)
    src = scene_frames(scene, windowed=windowed, channel=channel, metrics=extra)
    opts = options if isinstance(options, MeasureOptions) else default_options(scene, options)
    result = _on_frame(measure(src, src.rois, opts, metrics=extra), scene)
    said = src.manifest.notes  # what rois.json says, which measure's command repeats first
    if said:
        result = replace(result, notes=[f"render: {n}" for n in said] + result.notes)
    rois, notes = src.ground_truth()
    return SceneSeries(result, rois, src.manifest.series.copy(), notes, src.windows)


def _on_frame(result: MeasureResult, scene: Scene) -> MeasureResult:
    """A measurement of a canvas as the frame's: each entry's ``y``, the height, the ROIs."""
    by_name = {r.name: r for r in scene.rois}
    for entry in result.rois:
        entry["y"] = by_name[entry["roi"]].y
    source = dict(result.source, height=scene.camera.height)
    return replace(result, source=source, series=replace(result.series, rois=scene.rois))


def scene_frames(
    scene: Scene,
    *,
    windowed: bool = True,
    channel: str | None = None,
    metrics: Sequence[str] = (),
) -> SceneFrames:
    """The frames of the render of ``scene`` as ``measure`` reads them, made in memory.

    The plan and the exact truth are computed here (once per configuration); the frames as
    they are read: whole (``windowed=False``) or only the windows of the scene's ROIs.
    ``metrics``: the extra metrics of the truth (``render --metric``).
    """
    plan = plan_render(scene)
    truth = RoiTruth.of(plan)
    if not windowed:
        return SceneFrames(plan, truth, _plain(plan, truth), channel=channel, metrics=metrics)
    wplan = WindowedPlan.of(plan)
    canvas = _canvas(plan, wplan.windows, channel)
    made = _windowed(wplan, truth, canvas)
    return SceneFrames(
        plan, truth, made, channel=channel, metrics=metrics, windows=wplan.windows, canvas=canvas
    )


def _canvas(plan: RenderPlan, windows: tuple[Window, ...], channel: str | None) -> Canvas | None:
    """The canvas of the windows' rows, when ``measure`` sums the ROIs there as on the frame.

    ``measure`` takes its means by direct sums of each region (the same numbers wherever the
    region lies, its shape and row stride kept) or by summed-area tables of the frame (whose
    rounding depends on the frame), by the frame's size
    (:func:`~flickervideo.metrics.roi.sums_directly`): the canvas, smaller than the frame, is
    used when the direct sums are chosen on it, so on the frame too (counting every CFA plane
    of every ROI on a mosaic channel, as ``measure`` measures them); None (whole frames)
    otherwise, or when it would not be smaller.
    """
    imaging = plan.imaging
    th, tw = imaging.cfa.tile.shape if isinstance(imaging, PhysicalImaging) else (1, 1)
    canvas = canvas_of(windows, width=plan.shape[1], tile_rows=int(th))
    rois = plan.scene.rois
    area = sum(r.width * r.height for r in rois)
    mosaic = isinstance(imaging, PhysicalImaging) and channel is not None and (
        channel == "hdr" or channel.startswith("raw.")
    )  # fmt: skip
    if canvas.height >= plan.shape[0]:
        return None
    if not sums_directly(
        len(rois) * int(th * tw if mosaic else 1), area, canvas.height * canvas.width
    ):
        return None
    return canvas
