"""The page of a render folder: the video with its ROIs, the truth beside the measurement.

Exports :func:`render_page`. The render's exact ground truth (``run.json``, ``groundtruth.csv``)
is shown beside what ``measure`` reads back from its written output: the EXR frames (linear),
else ``video_lossless.mkv``, else ``video.mp4`` (:mod:`.outputs`, which says what the values
then are); the scene, rebuilt from its resolved copy in ``run.json``, gives the timing diagram
and the lights' boxes for the banding view. A physical render adds each exposure's saturation
and the merge (its raw exposures only from the EXR frames, which alone hold them).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ...io.frame_source import FrameSource
from . import figures as fig
from .banding import banding_data, banding_section
from .outputs import RenderOutput, render_output
from .page import Page, cell, facts, figure, notes, table
from .sources import measure_folder, player, read_json, read_series, rebuild_scene, relative_url

__all__ = ["Phase", "render_page"]

#: How a page reports its work: ``phase(label, total, unit)`` starts a phase of ``total`` items
#: (``unit`` names one) and returns the callable that records one item done.
Phase = Callable[[str, int, str], Callable[[], None]]
#: Draws a figure as a ``data:`` URI and records it done.
_Draw = Callable[[Any], str]


def _quiet(label: str, total: int, unit: str) -> Callable[[], None]:
    return lambda: None


def render_page(folder: Path, out: Path, *, progress: Phase | None = None) -> str:
    """The HTML page of the render in ``folder``, to be written at ``out``.

    The frames measured are those of the best output the folder holds (:mod:`.outputs`):
    every pass reads that one. ``progress`` hears of each pass in turn, with its own count:
    ``measuring frames`` (every frame, once), ``banding images`` (every frame again, for the
    streak images), ``exposure frames`` (a physical render with EXR frames: the frames up to
    the one its exposures are shown of) and ``figures`` (every figure of the page).
    """
    phase = progress or _quiet
    run = read_json(folder / "run.json")
    rois_json = read_json(folder / "rois.json")
    truth = read_series(folder / "groundtruth.csv")
    # a paper-sensor render's <roi>.au.eN columns are its light's au: its signal is au
    paper = (run.get("sensor") or {}).get("model") == "paper"
    physical = not paper and any(k.endswith(".e0") for k in truth)
    output = render_output(folder, run, physical=physical)
    said: list[str] = [output.about] if output.about else []
    said += list(run.get("notes") or [])
    scene, why = rebuild_scene(run, folder)
    said += [why] if why else []
    src = output.open()
    n_frames = src.n_frames
    result, why = measure_folder(output.path, progress=phase("measuring frames", n_frames, "frame"))
    said += [why] if why else []
    if result is not None:
        said += [f"measured: {n}" for n in result.notes]
    cam = run.get("scene", {}).get("camera", {})
    timing = run.get("timing", {})
    banding = None if scene is None else banding_data(src, scene, run, phase=phase)
    shown = _exposure_frame(src, result, phase) if physical and output.exr else None
    n_figures = (
        1
        + (1 + bool(shown and shown[1]) if physical else 0)
        + (1 + 2 * len(banding.order) if banding is not None else 0)
    )
    tick = phase("figures", n_figures, "figure")

    def draw(figure: Any) -> str:
        uri = fig.png(figure)
        tick()
        return uri

    page = Page(
        f"Render: {run.get('scene', {}).get('name', folder.name)}",
        f"{folder}: what the camera recorded, its exact truth and what measure reads back",
    )
    page.add("overview", "Overview", _overview(run, cam, timing, output) + notes(said))
    page.add("video", "Video and ROIs", _video(folder, out, src, output, rois_json, cam, timing))
    page.add("rois", "ROIs: exact and measured", _roi_table(run, result, physical))
    scale = output.scale(src)
    page.add("series", "Series", _series(run, truth, result, timing, physical, scale, draw))
    if physical:
        page.add("exposures", "Exposures", _exposures(run, truth, shown, output, draw))
    if scene is not None and banding is not None:
        page.add("timing", "Timing", _timing(scene, draw))
        page.add("banding", "Banding", banding_section(banding, run, draw=draw))
    return page.html(
        footer=f"flickervideo {run.get('software', {}).get('flickervideo', '')}; "
        f"rendered {run.get('created_utc', '')}"
    )


def _overview(
    run: dict[str, Any], cam: dict[str, Any], timing: dict[str, Any], output: RenderOutput
) -> str:
    exposures = timing.get("exposures_ms") or [timing.get("exposure_ms")]
    return facts(
        [
            ("scene", run.get("scene", {}).get("name")),
            ("scene file", run.get("scene_file")),
            ("frame", f"{cam.get('width')} x {cam.get('height')} px"),
            (
                "frames",
                f"{timing.get('frames')} at {timing.get('fps')} fps, from "
                f"{timing.get('start_ms', 0)} ms",
            ),
            ("exposure", ", ".join(f"{e:g} ms" for e in exposures if e is not None)),
            (
                "line time",
                f"{timing.get('line_time_us', 0):.4g} us (readout "
                f"{timing.get('readout_ms', 0):.4g} ms)",
            ),
            ("signal", run.get("signal_unit")),
            ("outputs", ", ".join(run.get("outputs", {}).get("formats", []))),
            ("measured on", None if output.exr else output.name),
            ("command", " ".join(run.get("command") or [])),
        ]
    )


def _rois(rois_json: dict[str, Any]) -> list[tuple[str, int, int, int, int]]:
    return [(r["name"], r["x"], r["y"], r["width"], r["height"]) for r in rois_json.get("rois", [])]


def _video(
    folder: Path,
    out: Path,
    src: FrameSource,
    output: RenderOutput,
    rois_json: dict[str, Any],
    cam: dict[str, Any],
    timing: dict[str, Any],
) -> str:
    """The display video with the ROIs, or without one the first measured frame of ``src``."""
    w, h = int(cam.get("width", 0)), int(cam.get("height", 0))
    fps, n = float(timing.get("fps") or 30.0), int(timing.get("frames") or 1)
    video = folder / "video.mp4"
    if video.is_file():
        return player(
            video=relative_url(video, out),
            still=None,
            width=w,
            height=h,
            fps=fps,
            frames=n,
            rois=_rois(rois_json),
        ) + _video_hint(output)
    frame = src.frame(min(int(rois_json.get("start_frame") or 0), src.n_frames - 1))
    return player(
        video=None,
        still=fig.still(frame),
        width=w,
        height=h,
        fps=fps,
        frames=n,
        rois=_rois(rois_json),
    ) + (
        '<p class="hint">This render has no video.mp4 (render with --format mp4 for one): '
        f"its first measured frame{_of(output)}, scaled to its own range.</p>"
    )


def _video_hint(output: RenderOutput) -> str:
    """What the display video is for, and what the metrics are measured on."""
    if output.exr:
        on = "on the linear frames"
    elif output.name == "video.mp4":
        on = "on this video, its codes decoded to linear light: see the notes above"
    else:
        on = f"on {output.name}: see the notes above"
    return (
        '<p class="hint">The H.264 display video (sRGB-encoded, for the eye; the metrics '
        f"are measured {on}).</p>"
    )


def _of(output: RenderOutput) -> str:
    return "" if output.exr else f" (of {output.name})"


def _measured(result: Any) -> dict[str, dict[str, Any]]:
    return {} if result is None else {e["name"]: e for e in result.rois}


def _roi_table(run: dict[str, Any], result: Any, physical: bool) -> str:
    gt = run.get("ground_truth", {}).get("rois", [])
    got = _measured(result)
    rows = []
    for r in gt:
        m = got.get(r["name"], {})
        rows.append(
            [
                r["name"],
                r.get("light"),
                r.get("fundamental_hz"),
                r.get("apparent_frequency_hz"),
                cell(r.get("fmi"), classes="truth"),
                m.get("fmi"),
                cell(r.get("fdi"), classes="truth"),
                m.get("fdi"),
                cell(r.get("mmp"), classes="truth"),
                m.get("mmp"),
                r.get("x_ref_on_kind"),
                m.get("saturated", r.get("saturated")),
            ]
        )
    refs = ""
    if result is not None:
        refs = (
            f"measured: channel {result.source['channel']} of the {result.source['kind']} "
            f"frames; X_ref,off: {result.source['x_ref_off'] or 'none (no FDI)'}; X_ref,on: "
            f"{result.source['x_ref_on']}"
        )
    exact, measured, signals = _signals(result, physical)
    head = [
        "ROI",
        "light",
        "f (Hz)",
        "apparent (Hz)",
        f"FMI exact{exact}",
        f"FMI measured{measured}",
        f"FDI exact{exact}",
        f"FDI measured{measured}",
        f"MMP exact{exact}",
        f"MMP measured{measured}",
        "X_ref,on of the truth",
        "saturated",
    ]
    return table(
        head, rows, caption=f"Click a header to sort. {signals} {refs}", table_id="roi-table"
    )


def _signals(result: Any, physical: bool) -> tuple[str, str, str]:
    """What the exact and the measured columns are taken on: header suffixes and a sentence.

    In a physical render they are different signals: the light as the longest exposure
    collects it (the exact photo-electrons, before any saturation) against the camera's
    merged output, where saturation and the HDR merge act (its MP4: tone-mapped too; its MKV:
    exposure 0's raw codes, without the merge).
    """
    video = None
    if result is not None and result.source.get("kind") == "video":
        video = Path(str(result.source["input"])).name
    if not physical:
        on = "the written frames" if video is None else video
        said = f"Exact: the light model's series (run.json); measured: measure on {on}."
        return "", "", said
    channel = "output" if result is None else str(result.source["channel"])
    what = {
        None: "the written frames, the camera's merged output with saturation and the HDR "
        "merge in it",
        "video.mp4": "video.mp4, the camera's merged output with saturation and the HDR merge "
        "in it, tone-mapped for display",
        "video_lossless.mkv": "video_lossless.mkv, exposure 0's raw codes, with its saturation "
        "and without the HDR merge",
    }.get(video, f"{video}")
    said = (
        "Exact (light): the light's series as exposure 0 collects it, its exact photo-electrons "
        f"before saturation (run.json); measured (camera {channel}): measure on {what}. They "
        "are different signals: they part where an exposure saturates."
    )
    return " (light)", f" (camera {channel})", said


def _series(
    run: dict[str, Any],
    truth: dict[str, Any],
    result: Any,
    timing: dict[str, Any],
    physical: bool,
    scale: float | None,
    draw: _Draw,
) -> str:
    """Each ROI's exact and measured series; the measured in run.json's unit (times ``scale``).

    Without a known ``scale`` (codes of a video whose white is not recorded) both are drawn
    over their own means, as in a physical render.
    """
    names = [r["name"] for r in run.get("ground_truth", {}).get("rois", [])]
    fps = float(timing.get("fps") or 30.0)
    measured: dict[str, Any] = {}
    if result is not None:
        for j, e in enumerate(result.rois):
            x = result.series.mean[:, j]
            measured[e["name"]] = x if scale in (1.0, None) else x * scale
    if physical or scale is None:  # electrons against DN, or codes: each over its own mean
        exact = {n: _relative(truth.get(f"{n}.e0")) for n in names}
        measured = {n: _relative(v) for n, v in measured.items()}
        unit = "signal / its mean"
    else:
        exact = {n: truth.get(n) for n in names}
        unit = "au"
    start = int(run.get("ground_truth", {}).get("start_frame") or 0)
    grid = fig.series_grid(
        names,
        fps,
        truth={k: v for k, v in exact.items() if v is not None},
        measured=measured,
        unit=unit,
        start_frame=start,
    )
    return figure(
        draw(grid),
        "Each ROI's exact series (solid) and the measured one (dashed); "
        "grey: frames before the measured stretch.",
    )


def _relative(v: Any) -> Any:
    if v is None:
        return None
    m = float(np.nanmean(v))
    return v / m if m else v


#: A physical render's frame shown by exposure: its index and (channel, image, saturation DN).
_Shown = tuple[int, list[tuple[str, Any, float | None]]]


def _exposure_frame(src: FrameSource, result: Any, phase: Phase) -> _Shown:
    """The frame where the first ROI's measured signal departs most from its median, by layer.

    ``src``: the EXR frames (they alone hold the raw exposures). Frames are read in order up
    to it, each counted done.
    """
    k = _worst_frame(result, src.n_frames)
    channels = [c for c in src.channels if c.startswith("raw.e")] + ["hdr"]
    done = phase("exposure frames", k + 1, "frame")
    extra: dict[str, Any] = {}
    for i, (_, layers) in enumerate(src.iter_channels(tuple(channels))):
        done()
        if i == k:
            extra = layers
            break
    sat = src.attributes
    return k, [(c, extra[c], _saturation(sat, c)) for c in channels if c in extra]


def _exposures(
    run: dict[str, Any],
    truth: dict[str, Any],
    shown: _Shown | None,
    output: RenderOutput,
    draw: _Draw,
) -> str:
    names = [r["name"] for r in run.get("ground_truth", {}).get("rois", [])]
    gt = {r["name"]: r for r in run.get("ground_truth", {}).get("rois", [])}
    series = {}
    for n in names:
        wells = gt[n].get("full_well_e") or []
        for e, fw in enumerate(wells):
            col = truth.get(f"{n}.e{e}")
            if col is not None and fw:
                series[f"{n}.e{e}"] = col / fw
    grid = fig.series_grid(
        list(series),
        float(run["timing"]["fps"]),
        truth=series,
        measured={},
        unit="electrons / full well",
    )
    body = figure(
        draw(grid),
        "Each exposure's exact photo-electrons over its full well: "
        "above 1 it saturates and the merge must take the next exposure.",
    )
    if shown is not None and shown[1]:
        k, images = shown
        body += figure(
            draw(fig.exposure_panels(images, frame=k)),
            f"Frame {k} (where the first ROI's measured signal departs most from its "
            "median): each raw exposure over its saturation, and the merged signal.",
        )
    if not output.exr:
        body += notes(
            [
                "each raw exposure of a frame with its saturated pixels, and the merge, need "
                f"the EXR frames (raw.e0, raw.e1, ..., hdr), which alone hold them; this render "
                f"holds {output.name} (render with --format exr for them)"
            ]
        )
    return body


def _saturation(attrs: dict[str, Any], channel: str) -> float | None:
    if not channel.startswith("raw.e"):
        return None
    v = attrs.get(f"flickervideo.saturation_dn.{channel[4:]}")
    return None if v is None else float(np.asarray(v).ravel()[0])


def _worst_frame(result: Any, n: int) -> int:
    if result is None or not result.series.mean.size:
        return 0
    x = result.series.mean[:, 0]
    return int(np.nanargmax(np.abs(x - np.nanmedian(x)))) if np.isfinite(x).any() else 0


def _timing(scene: Any, draw: _Draw) -> str:
    from ..diagram import timing_diagram

    return figure(
        draw(timing_diagram(scene)),
        "The exposure windows of sample rows against the lights' waveforms, each light's "
        "first and last rows shaded (the scene's timing diagram, flickervideo plot).",
    )
