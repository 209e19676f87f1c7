"""The renderer: a scene becomes frames, every row integrated exactly over its own exposure.

Exports :class:`RenderPlan`, :func:`plan_render`, :func:`row_integrals`, :func:`compose`,
:func:`iter_frames`, :func:`roi_ground_truth` and :func:`render`.

The stages, in the order :func:`render` calls them:

1. :func:`plan_render`, once per run: the coverage weight of every light (exact fractional
   pixel coverage, opaque shapes in painter's order, optional Gaussian optics blur) and of the
   background, each stored over its bounding box only;
2. :func:`row_integrals`, per block of frames: H[source, frame, row] = 1000 * integral of the
   source over row r's exposure window of frame k (au: level x ms), from the shared timing
   code. The integral depends on the row and the frame, never on the column or the light's
   frequency, so a frame costs S x rows integrals whatever the lights do;
3. :func:`compose`, per frame: frame[r, c] = H_bg[r] x background[r, c] + sum_s H_s[r] x
   weight_s[r, c], each light only over its own box;
4. the writers: EXR frames, the H.264 display video, the FFV1 lossless video, and the manifest
   (``run.json``, ``rois.json``, ``groundtruth.csv``).

Frames stream: memory holds one block of row integrals and one frame, whatever the video's
length. With no sensor model the pixel value is the seed paper's unit, the integral of the
level over the exposure in ms times the coverage (a DC level of 1 seen for 11 ms gives 11.0).
"""

from __future__ import annotations

import contextlib
import csv
import os
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._version import __version__
from .errors import ParameterError
from .io import output_folder, provenance, write_json
from .io.exr import write_exr
from .io.formats import FORMATS
from .io.video_writer import VideoWriter, frame_rate
from .isp.demosaic import demosaic
from .isp.display import to_display
from .isp.merge import alpha_merge
from .isp.tonemap import tonemap_codes
from .light.base import Light
from .metrics import apparent_frequency, fdi, fmi, mmp
from .optics import channel_weights, layer_weights
from .scene.model import ROI, Scene
from .sensor.noise import FixedPatterns, fixed_patterns, fixed_rng, frame_rng
from .sensor.pixel import (
    expose,
    linear_dn,
    linear_saturation,
    saturation_code,
    saturation_dn,
)
from .spectral import normalise, spectrum

__all__ = [
    "RenderPlan",
    "RenderResult",
    "compose",
    "iter_frames",
    "plan_render",
    "render",
    "roi_ground_truth",
    "row_integrals",
]

MARKER = "run.json"
_BLOCK_FRAMES = 8  # frames whose row integrals are computed in one call


@dataclass(frozen=True)
class _Layer:
    """One source's weight over its box: rows [r0, r1), cols [c0, c1)."""

    name: str
    light: Light
    r0: int
    c0: int
    data: npt.NDArray[np.float32]

    @property
    def r1(self) -> int:
        return self.r0 + self.data.shape[0]

    @property
    def c1(self) -> int:
        return self.c0 + self.data.shape[1]


@dataclass(frozen=True)
class RenderPlan:
    """What a render computes once: the timing, the sources and their weights.

    ``sources`` lists the background first, then the lights (their names are ``background``
    and the lights' names). ``background`` is the background's (H, W) weight x image. In
    physical mode every layer already carries the channel weight of each pixel's CFA site
    (electrons per au: e-/s per unit level x 1e-3), so compositing the row integrals gives mean
    photo-electrons; ``weights`` (S, K) are those channel weights per source and CFA kind,
    ``fixed`` the per-exposure fixed patterns and ``white_balance`` the display gains.
    """

    scene: Scene
    sources: tuple[Light, ...]
    names: tuple[str, ...]
    background: npt.NDArray[np.float32]
    layers: tuple[_Layer, ...]
    weights: npt.NDArray[np.float64] | None = None
    fixed: tuple[FixedPatterns, ...] = ()
    white_balance: dict[str, float] | None = None

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of a frame."""
        return self.scene.camera.height, self.scene.camera.width


def plan_render(scene: Scene) -> RenderPlan:
    """Compute the per-run part of a render: coverage weights of the background and lights."""
    cam = scene.camera
    layers = layer_weights(
        [lp.shape for lp in scene.lights],
        height=cam.height,
        width=cam.width,
        blur_sigma_px=scene.optics.blur_sigma_px,
        background=scene.background.image,
    )
    kept: list[_Layer] = []
    for lp, patch in zip(scene.lights, layers.patches, strict=True):
        data = np.asarray(patch.data, dtype=np.float32)
        if data.size == 0 or not np.any(data):
            continue  # hidden by later lights or outside the frame
        kept.append(_Layer(lp.name, lp.source, int(patch.row0), int(patch.col0), data))
    bg = np.ascontiguousarray(layers.background, dtype=np.float32)
    plan = RenderPlan(
        scene=scene,
        sources=(scene.background.light, *(layer.light for layer in kept)),
        names=("background", *(layer.name for layer in kept)),
        background=bg,
        layers=tuple(kept),
    )
    return _physical_plan(plan) if scene.sensor is not None else plan


def _physical_plan(plan: RenderPlan) -> RenderPlan:
    """Fold the spectral channel weights into the layers and draw the fixed patterns."""
    scene = plan.scene
    sensor = scene.sensor
    assert sensor is not None
    cam = scene.camera
    kinds = sensor.cfa.kinds
    filters = np.stack([sensor.filters[k] for k in kinds])
    spd_by_name = {lp.name: lp.spd for lp in scene.lights}
    spds = [scene.background.spd] + [spd_by_name[n] for n in plan.names[1:]]
    grid_zero = np.zeros_like(sensor.qe)
    weights = channel_weights(
        np.stack([grid_zero if s is None else s for s in spds]),
        filters,
        sensor.qe,
        pixel_pitch_um=sensor.pixel_pitch_um,
        f_number=scene.optics.f_number,
        transmittance=scene.optics.transmittance,
    )  # (S, K) e-/s per unit level
    per_au = weights * 1e-3  # the row integrals are in au = level x ms
    index = sensor.cfa.index_map(cam.height, cam.width)
    bg = (plan.background * per_au[0][index]).astype(np.float32)
    layers = []
    for s, layer in enumerate(plan.layers, start=1):
        site = index[layer.r0 : layer.r1, layer.c0 : layer.c1]
        layers.append(
            _Layer(
                layer.name,
                layer.light,
                layer.r0,
                layer.c0,
                (layer.data * per_au[s][site]).astype(np.float32),
            )
        )
    fixed = tuple(
        fixed_patterns((cam.height, cam.width), params, fixed_rng(sensor.seed, e))
        for e, params in enumerate(sensor.pixels)
    )
    wb = None
    if {"R", "G", "B"} <= set(kinds):
        d65 = normalise(spectrum("D65"), luminance_cd_m2=1.0)
        w = channel_weights(d65[None, :], filters, sensor.qe, pixel_pitch_um=1.0, f_number=1.0)[0]
        g = w[kinds.index("G")]
        wb = {k: float(g / w[kinds.index(k)]) for k in ("R", "G", "B")}
    return RenderPlan(
        scene=scene,
        sources=plan.sources,
        names=plan.names,
        background=bg,
        layers=tuple(layers),
        weights=weights,
        fixed=fixed,
        white_balance=wb,
    )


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
    (R, C) float32 ndarray, au
    """
    rows = h.astype(np.float32)
    frame = plan.background * rows[0][:, None]
    for s, layer in enumerate(plan.layers, start=1):
        region = frame[layer.r0 : layer.r1, layer.c0 : layer.c1]
        region += layer.data * rows[s, layer.r0 : layer.r1, None]
    return frame


def iter_frames(
    plan: RenderPlan, frames: Sequence[int] | None = None
) -> Iterator[tuple[int, npt.NDArray[np.float32], npt.NDArray[np.float64]]]:
    """Yield ``(k, frame, h)`` for each frame: the image (R, C) and its row integrals (S, R)."""
    ks = np.arange(plan.scene.camera.frames) if frames is None else np.asarray(frames)
    for start in range(0, ks.size, _BLOCK_FRAMES):
        block = ks[start : start + _BLOCK_FRAMES]
        hb = row_integrals(plan, block)
        for j, k in enumerate(block):
            yield int(k), compose(plan, hb[:, j, :]), hb[:, j, :]


# -- the physical camera ---------------------------------------------------------------------------
#: EXR channel of each CFA kind's demosaiced plane ("Y" is the luminance output, so yellow is "Ye").
KIND_CHANNELS = {"R": "R", "G": "G", "B": "B", "C": "C", "Y": "Ye", "M": "M", "T": "T", "I": "I"}


def sensor_frame(
    plan: RenderPlan, k: int, h: Sequence[npt.NDArray[np.float64]]
) -> dict[str, npt.NDArray[np.float32]]:
    """The sensor's outputs for frame ``k`` from its row integrals, one (S, R) array per exposure.

    Each exposure's mean photo-electrons (composited, times its sensitivity) go through the
    pixel chain with their own noise and full well; the exposures are merged (longest first)
    with the alpha blend; the merged mosaic is demosaiced.

    Returns
    -------
    dict
        ``raw.e0``, ``raw.e1``, ... (DN, as the ADC outputs them: companded if the scene says
        so), ``hdr`` (the merged mosaic, linear, in the longest exposure's DN above black), one
        plane per CFA kind (:data:`KIND_CHANNELS`), and ``Y``.
    """
    scene = plan.scene
    sensor = scene.sensor
    assert sensor is not None
    cam = scene.camera
    sens = scene.sensitivities
    out: dict[str, npt.NDArray[np.float32]] = {}
    linear = []
    for e, params in enumerate(sensor.pixels):
        electrons = compose(plan, h[e])
        if sens[e] != 1.0:
            electrons *= np.float32(sens[e])
        dn = expose(
            electrons,
            exposure_s=cam.exposures_ms[e] / 1000.0,
            params=params,
            fixed=plan.fixed[e],
            rng=frame_rng(sensor.seed, k, e),
        )
        out[f"raw.e{e}"] = dn
        linear.append(linear_dn(dn, params))
    if len(linear) == 1:
        merged = np.asarray(linear[0], dtype=np.float32)
    else:
        assert scene.hdr is not None
        ratios, sats = _merge_levels(scene)
        merged = alpha_merge(
            linear,
            ratios=ratios,
            saturations=sats,
            start=scene.hdr.merge.start,
            end=scene.hdr.merge.end,
        )
    out["hdr"] = merged
    planes = demosaic(merged, sensor.cfa)
    for kind, plane in planes.items():
        out[KIND_CHANNELS[kind]] = plane
    out["Y"] = _luminance(planes)
    return out


def _luminance(planes: dict[str, npt.NDArray[np.float32]]) -> npt.NDArray[np.float32]:
    """The ``Y`` output plane.

    The clear plane if there is one, else Rec. 709 weights of R, G, B (camera RGB, not
    colorimetric), else the mean of the planes.
    """
    if "C" in planes:
        return planes["C"]
    if {"R", "G", "B"} <= set(planes):
        return (0.2126 * planes["R"] + 0.7152 * planes["G"] + 0.0722 * planes["B"]).astype(
            np.float32
        )
    return np.mean(np.stack(list(planes.values())), axis=0).astype(np.float32)


def _merge_levels(scene: Scene) -> tuple[list[float], list[float]]:
    """The merge's scales and levels: per exposure, a ratio and a linear saturation.

    The ratio is the first exposure's exposure x sensitivity over the exposure's own; the
    saturation is in DN above black (:func:`~flickervideo.sensor.linear_saturation`).
    """
    sensor = scene.sensor
    assert sensor is not None
    cam, sens = scene.camera, scene.sensitivities
    ref = cam.exposures_ms[0] * sens[0]
    ratios = [ref / (t * g) for t, g in zip(cam.exposures_ms, sens, strict=True)]
    return ratios, [linear_saturation(p) for p in sensor.pixels]


def _merged_ceiling(scene: Scene) -> float:
    """The largest merged signal, linear DN above black in the first exposure's scale.

    The shortest exposure's saturation times its exposure ratio.
    """
    ratios, sats = _merge_levels(scene)
    return sats[-1] * ratios[-1]


def display_image(plan: RenderPlan, channels: dict[str, npt.NDArray[np.float32]]) -> Any:
    """The tone-mapped display frame of a physical render: RGB uint8, or grey without R, G, B.

    Camera RGB is white balanced for D65 with the sensor's own channel weights, then the global
    tone map (``output.display.tonemap``; ``middle`` defaults to the longest exposure's linear
    saturation) and the display transfer curve.
    """
    scene = plan.scene
    sensor = scene.sensor
    assert sensor is not None
    params = sensor.pixels[0]
    middle = scene.output.display.middle_value or linear_saturation(params)
    op, transfer = scene.output.display.tonemap, scene.output.display.transfer
    if plan.white_balance is not None:
        wb = plan.white_balance
        signal = np.stack([channels[c] * np.float32(wb[c]) for c in ("R", "G", "B")], axis=-1)
        # where every exposure saturates the channels clip at one level; white balance would
        # lift that level unequally and show clipped whites pink, so clip the balanced signal
        # at the lowest balanced ceiling (what camera ISPs do)
        ceiling = _merged_ceiling(scene) * min(wb[c] for c in ("R", "G", "B"))
        np.minimum(signal, np.float32(ceiling), out=signal)
    else:
        signal = channels["Y"]
    return tonemap_codes(signal, middle=middle, operator=op, transfer=transfer)


# -- ground truth --------------------------------------------------------------------------------
def _roi_row_weights(plan: RenderPlan, roi: ROI) -> npt.NDArray[np.float64]:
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
    """The exact expectations per ROI, from the model (no image involved).

    Returns a dict with, per ROI name, ``weights`` (S, R) (for the per-frame exact mean
    ``sum(h * weights) / area``), the exact time-averaged signal ``mean_au`` (exposure x each
    source's time average x its mean weight in the ROI), the light with most weight in the ROI
    and its predicted apparent (beat) flicker frequency at the frame rate.
    """
    cam = plan.scene.camera
    out: dict[str, Any] = {}
    for roi in plan.scene.rois:
        w = _roi_row_weights(plan, roi)
        area = roi.width * roi.height
        share = w.sum(axis=1) / area  # mean weight of each source in the ROI
        means = np.array([src.mean() for src in plan.sources])
        lights = share[1:]
        main = int(np.argmax(lights)) + 1 if lights.size and np.max(lights) > 0 else 0
        f0 = plan.sources[main].fundamental_hz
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
        }
    return out


# -- the whole render -----------------------------------------------------------------------
@dataclass(frozen=True)
class RenderResult:
    """What :func:`render` wrote: the folder, the files, and the exact ROI series (F, n_roi)."""

    folder: Path
    files: tuple[str, ...]
    roi_names: tuple[str, ...]
    roi_series: npt.NDArray[np.float64]


def _resolve_formats(scene: Scene, formats: Sequence[str] | None) -> tuple[str, ...]:
    chosen = tuple(scene.output.formats if formats is None else formats)
    if not chosen:
        raise ParameterError(f"formats must name at least one of {', '.join(FORMATS)}")
    for f in chosen:
        if f not in FORMATS:
            raise ParameterError(
                f"format {f!r} is invalid, it must be one of "
                f"({', '.join(repr(x) for x in FORMATS)})"
            )
    return tuple(dict.fromkeys(chosen))


def render(
    scene: Scene,
    out_dir: str | os.PathLike[str],
    *,
    formats: Sequence[str] | None = None,
    overwrite: bool = False,
    progress: Callable[[], None] | None = None,
    command: list[str] | None = None,
) -> RenderResult:
    """Render a scene into a folder that appears whole or not at all.

    Parameters
    ----------
    scene : Scene
        From :func:`~flickervideo.scene.load_scene`.
    out_dir : path-like
        The output folder; an earlier render there (it holds ``run.json``) is replaced.
    formats : sequence of {"exr", "mp4", "mkv"}, optional
        Default: the scene's ``output.formats``.
    overwrite : bool
        Replace a non-empty folder that is not an earlier render.
    progress : callable, optional
        Called once per frame written.
    command : list of str, optional
        The command line recorded in ``run.json``.

    Returns
    -------
    RenderResult
        ``roi_series`` is (F, n_roi) in au, or in physical mode the exact mean photo-electrons of
        the first exposure (all exposures are in ``groundtruth.csv``).
    """
    fmts = _resolve_formats(scene, formats)
    cam = scene.camera
    plan = plan_render(scene)
    truth = roi_ground_truth(plan)
    physical = scene.sensor is not None
    n_exp = len(cam.exposures_ms)
    sens = scene.sensitivities
    if scene.sensor is not None and "mkv" in fmts and scene.sensor.pixels[0].adc.bits > 16:
        raise ParameterError(
            "format 'mkv' stores raw.e0 as 16-bit codes; the ADC has "
            f"{scene.sensor.pixels[0].adc.bits} bits: use exr"
        )
    white = scene.output.display.white_value or scene.max_signal_au() or 1.0
    white16 = scene.output.lossless_white or white
    roi_names = tuple(r.name for r in scene.rois)
    series = np.zeros((cam.frames, len(roi_names), n_exp))
    files: list[str] = []
    target = Path(out_dir)
    with output_folder(target, marker=MARKER, overwrite=overwrite) as tmp:
        writers: list[VideoWriter] = []
        mp4 = mkv = None
        if "mp4" in fmts:
            mp4 = VideoWriter(
                tmp / "video.mp4",
                fps=cam.fps,
                width=cam.width,
                height=cam.height,
                codec="h264",
                crf=scene.output.video.crf,
                preset=scene.output.video.preset,
                transfer=scene.output.display.transfer,
            )
            writers.append(mp4)
            files.append("video.mp4")
        if "mkv" in fmts:
            mkv = VideoWriter(
                tmp / "video_lossless.mkv",
                fps=cam.fps,
                width=cam.width,
                height=cam.height,
                codec="ffv1",
            )
            writers.append(mkv)
            files.append("video_lossless.mkv")
        if "exr" in fmts:
            (tmp / "frames").mkdir()
            files.append("frames/")
        base_attrs = _static_attributes(scene)

        def display_frame(channels: dict[str, npt.NDArray[np.float32]]) -> Any:
            if physical:
                return display_image(plan, channels)
            return to_display(channels["Y"], white=white, transfer=scene.output.display.transfer)

        def write_outputs(k: int, item: tuple[dict[str, npt.NDArray[np.float32]], Any]) -> None:
            channels, shown = item
            if "exr" in fmts:
                write_exr(
                    tmp / "frames" / f"{k:06d}.exr",
                    channels,
                    attributes={**base_attrs, **_frame_attributes(scene, k)},
                    compression=scene.output.compression,
                )
            if mp4 is not None:
                mp4.write(shown)
            if mkv is not None:
                if physical:
                    mkv.write(np.clip(channels["raw.e0"], 0, 65535).astype(np.uint16))
                else:
                    mkv.write(to_display(channels["Y"], white=white16, transfer="linear", bits=16))

        # (n_roi, S, R): the ROI mean of a frame is sum(h * weights) / area
        roi_w = (
            np.stack([truth[n]["weights"] / truth[n]["area"] for n in roi_names])
            if roi_names
            else np.zeros((0, len(plan.sources), plan.shape[0]))
        )
        # One writer thread overlaps the writing of frame k (OpenEXR and the encoders release
        # the GIL) with the integrals and compositing of frame k + 1; the queue is bounded so
        # memory stays at a few frames whatever the video's length.
        with _OrderedWriter(write_outputs, depth=2) as out_queue:
            try:
                ks = np.arange(cam.frames)
                for start in range(0, ks.size, _BLOCK_FRAMES):
                    block = ks[start : start + _BLOCK_FRAMES]
                    hb = [row_integrals(plan, block, exposure=e) for e in range(n_exp)]
                    for e in range(n_exp):
                        series[block, :, e] = sens[e] * np.einsum("sfr,nsr->fn", hb[e], roi_w)
                    for j, k in enumerate(block):
                        if physical:
                            channels = sensor_frame(plan, int(k), [x[:, j, :] for x in hb])
                        else:
                            channels = {"Y": compose(plan, hb[0][:, j, :])}
                        # the display mapping is computed here, beside the sensor, so that the
                        # writer thread only writes
                        shown = display_frame(channels) if mp4 is not None else None
                        out_queue.put(int(k), (channels, shown))
                        if progress is not None:
                            progress()
                out_queue.finish()
                for w in writers:
                    w.close()
            except BaseException:
                out_queue.cancel()
                for w in writers:
                    w.abort()
                raise
        _write_manifest(tmp, scene, plan, truth, series, roi_names, white, white16, fmts, command)
        files += ["run.json", "rois.json", "groundtruth.csv"]
    return RenderResult(target, tuple(files), roi_names, series[:, :, 0])


def _static_attributes(scene: Scene) -> dict[str, Any]:
    """Header attributes shared by every frame: in physical mode the CFA, DN scale, exposures."""
    sensor = scene.sensor
    if sensor is None:
        return {"flickervideo.unit": "au (level x ms)"}
    cam = scene.camera
    sens = scene.sensitivities
    out: dict[str, Any] = {
        "flickervideo.unit": "raw.e*: DN (ADC codes); hdr and planes: DN above black, in the "
        "first exposure's scale",
        "flickervideo.cfa": sensor.cfa.pattern,
        "flickervideo.cfa_tile": f"{sensor.cfa.tile.shape[0]}x{sensor.cfa.tile.shape[1]}",
        "flickervideo.black_level_dn": float(sensor.pixels[0].adc.black_level_dn),
        "flickervideo.adc_bits": int(sensor.pixels[0].adc.bits),
        "flickervideo.exposures": len(sensor.pixels),
    }
    for e, params in enumerate(sensor.pixels):
        out[f"flickervideo.exposure_ms.e{e}"] = float(cam.exposures_ms[e])
        out[f"flickervideo.offset_ms.e{e}"] = float(cam.offsets_ms[e])
        out[f"flickervideo.sensitivity.e{e}"] = float(sens[e])
        # the value raw.eN holds for a saturated pixel: companded, when the ADC compands
        out[f"flickervideo.saturation_dn.e{e}"] = saturation_code(params)
    return out


class _OrderedWriter:
    """Run ``fn(k, frame)`` on one background thread, in order, at most ``depth`` frames ahead.

    The first error of the thread is raised in the caller.
    """

    def __init__(self, fn: Callable[[int, Any], None], *, depth: int = 2) -> None:
        self._fn = fn
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="flickervideo-writer")
        self._pending: deque[Future[None]] = deque()
        self._depth = depth

    def put(self, k: int, frame: Any) -> None:
        while len(self._pending) >= self._depth:
            self._pending.popleft().result()
        self._pending.append(self._pool.submit(self._fn, k, frame))

    def finish(self) -> None:
        while self._pending:
            self._pending.popleft().result()

    def cancel(self) -> None:
        for f in self._pending:
            f.cancel()
        for f in self._pending:
            if not f.cancelled():
                # the caller's error is the one to report; the running write just ends
                with contextlib.suppress(BaseException):
                    f.result()
        self._pending.clear()

    def __enter__(self) -> _OrderedWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self._pool.shutdown(wait=True)


def _frame_attributes(scene: Scene, k: int) -> dict[str, Any]:
    cam = scene.camera
    return {
        "flickervideo.version": __version__,
        "flickervideo.scene": scene.name,
        "flickervideo.frame": int(k),
        "flickervideo.frame_start_s": float(cam.start_ms / 1000.0 + k / cam.fps),
        "flickervideo.exposure_ms": float(cam.exposure_ms),
        "flickervideo.line_time_us": float(cam.line_time_us),
        "framesPerSecond": frame_rate(cam.fps),
    }


def _write_manifest(
    tmp: Path,
    scene: Scene,
    plan: RenderPlan,
    truth: dict[str, Any],
    series: npt.NDArray[np.float64],
    roi_names: tuple[str, ...],
    white: float,
    white16: float,
    fmts: tuple[str, ...],
    command: list[str] | None,
) -> None:
    """Write ``rois.json``, ``run.json`` and ``groundtruth.csv``.

    ``series`` is (F, n_roi, E): the exact ROI means per exposure (au, or mean photo-electrons
    in physical mode).
    """
    cam = scene.camera
    m = scene.measure
    start = m.start_frame
    physical = scene.sensor is not None
    unit = "e" if physical else "au"
    n_exp = series.shape[2]
    sens = scene.sensitivities
    rois_json = {
        "rois": [r.to_dict() for r in scene.rois],
        **m.model_dump(),
        "source": "flickervideo render",
        "scene": scene.name,
    }
    write_json(tmp / "rois.json", rois_json)
    gt_rois = []
    for j, name in enumerate(roi_names):
        t = truth[name]
        x = series[start:, j, 0]
        entry: dict[str, Any] = {
            "name": name,
            "light": t["main_source"],
            "light_share": t["main_source_share"],
            "fundamental_hz": t["fundamental_hz"],
            "apparent_frequency_hz": t["apparent_frequency_hz"],
        }
        if physical:
            # time averages: mean_au is the first exposure's mean photo-electrons before its
            # sensitivity; exposure x sensitivity scale it to each exposure's
            entry["mean_electrons"] = [
                t["mean_au"] * cam.exposures_ms[e] * sens[e] / cam.exposures_ms[0]
                for e in range(n_exp)
            ]
            entry["min_electrons"] = [float(np.min(series[start:, j, e])) for e in range(n_exp)]
            entry["max_electrons"] = [float(np.max(series[start:, j, e])) for e in range(n_exp)]
            entry["full_well_e"] = [p.full_well_e for p in scene.sensor.pixels]  # type: ignore[union-attr]
            entry["saturates"] = [
                bool(np.max(series[start:, j, e]) >= p.full_well_e)
                for e, p in enumerate(scene.sensor.pixels)  # type: ignore[union-attr]
            ]
        else:
            entry["mean_au"] = t["mean_au"]
            entry["min_au"] = float(np.min(x))
            entry["max_au"] = float(np.max(x))
        entry["fmi"] = float(fmi(x))
        gt_rois.append(entry)
    _add_reference_metrics(gt_rois, series[:, :, 0], roi_names, scene)
    timing = cam.timing()
    row0 = timing.frame_start(np.arange(cam.frames))
    outputs: dict[str, Any] = {"formats": list(fmts), "exr_compression": scene.output.compression}
    if physical:
        sensor = scene.sensor
        assert sensor is not None
        kinds = sensor.cfa.kinds
        outputs["frames"] = (
            "frames/NNNNNN.exr: float32 channels "
            + ", ".join(f"raw.e{e}" for e in range(n_exp))
            + " (each exposure's raw mosaic, DN), hdr (merged mosaic, linear DN above black in "
            "the first exposure's scale), "
            + ", ".join(KIND_CHANNELS[k] for k in kinds)
            + " (demosaiced planes), Y"
            if "exr" in fmts
            else None
        )
        outputs["video.mp4"] = (
            {
                "codec": "h264",
                "pix_fmt": "yuv420p",
                "content": "merged HDR, tone-mapped",
                "tonemap": scene.output.display.tonemap,
                "transfer": scene.output.display.transfer,
                "white_balance": plan.white_balance,
            }
            if "mp4" in fmts
            else None
        )
        outputs["video_lossless.mkv"] = (
            {"codec": "ffv1", "pix_fmt": "gray16le", "content": "raw.e0 codes (DN)"}
            if "mkv" in fmts
            else None
        )
    else:
        outputs["frames"] = (
            "frames/NNNNNN.exr: float32 channel Y, linear, au" if "exr" in fmts else None
        )
        outputs["video.mp4"] = (
            {
                "codec": "h264",
                "pix_fmt": "yuv420p",
                "display_white_au": white,
                "transfer": scene.output.display.transfer,
                "mapping": "code = round(255 * oetf(clip(x / white, 0, 1)))",
            }
            if "mp4" in fmts
            else None
        )
        outputs["video_lossless.mkv"] = (
            {
                "codec": "ffv1",
                "pix_fmt": "gray16le",
                "white_au": white16,
                "mapping": "code = round(65535 * clip(x / white, 0, 1))",
            }
            if "mkv" in fmts
            else None
        )
    record: dict[str, Any] = {
        "kind": "flickervideo render",
        "scene": scene.resolved,
        "scene_file": None if scene.path is None else str(scene.path),
        "seed": scene.seed,
        "timing": {
            "fps": cam.fps,
            "frames": cam.frames,
            "exposure_ms": cam.exposure_ms,
            "exposures_ms": list(cam.exposures_ms),
            "offsets_ms": list(cam.offsets_ms),
            "line_time_us": cam.line_time_us,
            "readout_ms": cam.readout_ms,
            "start_ms": cam.start_ms,
            "window": "row r of frame k, exposure e: [start + k/fps + r*line_time + offset_e, "
            "... + exposure_e]",
            "row0_start_s": row0,
        },
        "signal_unit": "photo-electrons (expected) and DN (frames)"
        if physical
        else "au: integral of the light level over the exposure, time in ms",
        "outputs": outputs,
        "sources": list(plan.names),
        "ground_truth": {
            "start_frame": start,
            "rois": gt_rois,
            "series": f"groundtruth.csv: exact ROI mean per frame ({unit}, float64)",
        },
        **provenance(command=command),
    }
    if physical:
        sensor = scene.sensor
        assert sensor is not None
        record["sensor"] = {
            "cfa": sensor.cfa.pattern,
            "kinds": list(sensor.cfa.kinds),
            "channel_weights_e_per_s_per_level": {
                name: dict(zip(sensor.cfa.kinds, map(float, w), strict=True))
                for name, w in zip(plan.names, plan.weights, strict=True)  # type: ignore[arg-type]
            },
            "saturation_dn": [float(saturation_dn(p)) for p in sensor.pixels],
            "saturation_code": [saturation_code(p) for p in sensor.pixels],
            "seed": sensor.seed,
        }
    write_json(tmp / MARKER, record)
    with open(tmp / "groundtruth.csv", "w", newline="", encoding="utf-8") as fh:
        wr = csv.writer(fh)
        if physical:
            wr.writerow(["frame", *(f"{n}.e{e}" for n in roi_names for e in range(n_exp))])
            for k in range(series.shape[0]):
                wr.writerow([k, *(repr(float(v)) for v in series[k].reshape(-1))])
        else:
            wr.writerow(["frame", *roi_names])
            for k in range(series.shape[0]):
                wr.writerow([k, *(repr(float(v)) for v in series[k, :, 0])])


def _add_reference_metrics(
    entries: list[dict[str, Any]],
    series: npt.NDArray[np.float64],
    names: tuple[str, ...],
    scene: Scene,
) -> None:
    """FDI and MMP of the exact series with the scene's measure defaults, where defined."""
    m = scene.measure
    x = series[m.start_frame :]
    off = on = None
    if m.reference_off_roi is not None:
        off = float(np.mean(x[:, names.index(m.reference_off_roi)]))
    elif m.reference_off_frames is not None:
        a, b = m.reference_off_frames
        off = series[a:b].mean(axis=0)
    if m.reference_on_roi is not None:
        on = float(np.mean(x[:, names.index(m.reference_on_roi)]))
    elif m.reference_on_frames is not None:
        a, b = m.reference_on_frames
        on = series[a:b].mean(axis=0)
    on_name = "segment_mean" if on is None else "reference"
    on_vals = x.mean(axis=0) if on is None else np.broadcast_to(on, (x.shape[1],))
    for j, e in enumerate(entries):
        if off is not None:
            ref = float(np.broadcast_to(off, (x.shape[1],))[j])
            e["x_ref_off"] = ref
            e["fdi"] = float(fdi(x[:, j], x_ref_off=ref, threshold=m.threshold))
        e["x_ref_on"] = float(on_vals[j])
        e["x_ref_on_kind"] = on_name
        e["mmp"] = float(mmp(x[:, j], x_ref_on=float(on_vals[j]), delta=m.delta))
