"""The renderer: a scene becomes frames, every row integrated exactly over its own exposure.

Contract: the orchestrator. It plans once (:mod:`~flickervideo.render.plan`), runs the one frame
loop (:mod:`~flickervideo.render.frames`: row integrals, sensor, ISP) and hands each frame to
the writers of the requested formats (:mod:`flickervideo.io.writers`) and to the manifest
(:mod:`~flickervideo.render.manifest`), in a folder that appears whole or not at all. With no
sensor model the pixel value is the seed paper's unit, the integral of the level over the
exposure in ms times the coverage (a DC level of 1 seen for 11 ms gives 11.0); the seed paper's
pixel (``sensor: {model: paper}``) scales, clips and merges that signal.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .._checks import one_of
from ..errors import ParameterError
from ..io.interrupts import deferred
from ..io.outdir import output_folder
from ..io.writers import WRITERS, WritePlan, Writer
from ..metrics import get_metric
from ..scene.model import Scene
from .compose import compose, row_integrals
from .frames import BLOCK_FRAMES, FrameJob, frame_planes, iter_frames, plan_blocks
from .imaging import AuImaging, Imaging, PhysicalImaging
from .manifest import MARKER, OUTPUT, ManifestWriter
from .paper import PaperImaging
from .parallel import check_threads, default_threads, run_frames
from .plan import Layer, RenderPlan, plan_render
from .truth import RoiTruth, roi_ground_truth

__all__ = [
    "BLOCK_FRAMES",
    "MARKER",
    "OUTPUT",
    "AuImaging",
    "FrameJob",
    "Imaging",
    "Layer",
    "PaperImaging",
    "PhysicalImaging",
    "RenderPlan",
    "RenderResult",
    "RoiTruth",
    "compose",
    "default_threads",
    "frame_planes",
    "iter_frames",
    "plan_blocks",
    "plan_render",
    "render",
    "roi_ground_truth",
    "row_integrals",
]


@dataclass(frozen=True)
class RenderResult:
    """What :func:`render` wrote: the folder, the files, and the exact ROI series (F, n_roi)."""

    folder: Path
    files: tuple[str, ...]
    roi_names: tuple[str, ...]
    roi_series: npt.NDArray[np.float64]


def _resolve_formats(scene: Scene, formats: Sequence[str] | None) -> tuple[str, ...]:
    """The formats to write (default the scene's), each once, refused where they cannot be."""
    chosen = tuple(scene.output.formats if formats is None else formats)
    if not chosen:
        raise ParameterError(f"formats must name at least one of {', '.join(WRITERS)}")
    for f in chosen:
        if f not in WRITERS:
            raise one_of("format", f, tuple(WRITERS))
    chosen = tuple(dict.fromkeys(chosen))
    for f in chosen:
        WRITERS[f].check(camera=scene.camera, sensor=scene.sensor)
    return chosen


def render(
    scene: Scene,
    out_dir: str | os.PathLike[str],
    *,
    formats: Sequence[str] | None = None,
    overwrite: bool = False,
    progress: Callable[[], None] | None = None,
    command: list[str] | None = None,
    metrics: Sequence[str] = (),
    threads: int | None = None,
) -> RenderResult:
    """Render a scene into a folder that appears whole or not at all.

    Parameters
    ----------
    scene : Scene
        From :func:`~flickervideo.scene.load_scene`.
    out_dir : path-like
        The output folder; an earlier render there (:data:`OUTPUT`: its ``run.json`` and only
        the files a render writes) is replaced. A symbolic link is followed. The folder is
        locked while the render runs (a second render into it refuses), and may not hold the
        scene file or a file it reads.
    formats : sequence of str, optional
        Formats of the writer registry (:data:`~flickervideo.io.writers.WRITERS`: ``exr``,
        ``mp4``, ``mkv``); default: the scene's ``output.formats``.
    overwrite : bool
        Replace a non-empty folder that is not an earlier render.
    progress : callable, optional
        Called once per frame written.
    command : list of str, optional
        The command line recorded in ``run.json``.
    metrics : sequence of str
        Metrics of the registry (or ``MODULE:FUNCTION`` plug-ins) computed on the exact ROI
        series beside FMI, FDI and MMP, in ``run.json``'s ground truth.

    Returns
    -------
    RenderResult
        ``roi_series`` is (F, n_roi) in au, or in physical mode the exact mean photo-electrons of
        the first exposure (all exposures are in ``groundtruth.csv``).
    """
    _check_name(scene)
    fmts = _resolve_formats(scene, formats)
    n_threads = check_threads(threads)
    extra = [get_metric(m) for m in metrics]
    plan = plan_render(scene)
    truth = RoiTruth.of(plan)
    manifest = ManifestWriter(plan, truth, fmts, command, extra, threads=n_threads)
    ordered = [WRITERS[f] for f in WRITERS if f in fmts]  # the registry's order
    writers: list[Writer] = [cls() for cls in ordered] + [manifest]
    needs = frozenset().union(*(cls.needs for cls in ordered))  # what the frames are made into
    target = Path(out_dir)
    inputs = _scene_files(scene)
    with output_folder(target, kind=OUTPUT, overwrite=overwrite, inputs=inputs) as tmp:
        write_plan = _write_plan(plan, tmp)
        opened: list[Writer] = []
        try:
            for w in writers:
                w.open(write_plan)
                opened.append(w)
            run_frames(
                plan,
                plan_blocks(plan, truth=truth),
                opened,
                needs=needs,
                threads=n_threads,
                progress=progress,
            )
            for w in opened:
                w.close()
        except BaseException:
            with deferred(reraise=False):  # a second signal does not cut the clean-up short
                for w in opened:
                    w.abort()
            raise
    files = (*(cls.output for cls in ordered), "run.json", "rois.json", "groundtruth.csv")
    return RenderResult(target, files, truth.names, manifest.roi_series)


def _check_name(scene: Scene) -> None:
    """Refuse a scene name that is not text (from a file name that is not valid UTF-8)."""
    try:
        scene.name.encode("utf-8")
    except UnicodeEncodeError:
        raise ParameterError(
            f"scene name {scene.name!r} (from the file name) is not valid UTF-8, which the EXR "
            "header and run.json need; give the scene a name: key"
        ) from None


def _scene_files(scene: Scene) -> list[Path]:
    """The files a render reads: the scene file and those it names (images, CSV tables)."""
    found = [] if scene.path is None else [scene.path]

    def walk(node: object) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                if key in ("image", "csv") and isinstance(value, str):
                    found.append(scene.base / value)
                else:
                    walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(scene.resolved)
    return found


def _write_plan(plan: RenderPlan, folder: Path) -> WritePlan:
    scene, imaging = plan.scene, plan.imaging
    static = imaging.exr_attributes()
    return WritePlan(
        folder=folder,
        width=scene.camera.width,
        height=scene.camera.height,
        fps=scene.camera.fps,
        frames=scene.camera.frames,
        transfer=scene.output.display.transfer,
        options=scene.output.model_dump(),
        attributes=lambda k: {**static, **imaging.frame_attributes(k)},
        contents=imaging.contents(),
    )
