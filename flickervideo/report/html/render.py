"""The page of a render folder: the video with its ROIs, the truth beside the measurement.

Exports :func:`render_page`. The render's exact ground truth (``run.json``, ``groundtruth.csv``)
is shown beside what ``measure`` reads back from its frames (the EXR frames: linear); the
scene, rebuilt from its resolved copy in ``run.json``, gives the timing diagram and the lights'
boxes for the banding view. A physical render adds each exposure's saturation and the merge.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ...io.frames import open_frames
from . import figures as fig
from .banding import banding_data, banding_section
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

    ``progress`` hears of each pass in turn, with its own count: ``measuring frames`` (every
    frame, once), ``banding images`` (every frame again, for the streak images), ``exposure
    frames`` (a physical render: the frames up to the one its exposures are shown of) and
    ``figures`` (every figure of the page).
    """
    phase = progress or _quiet
    run = read_json(folder / "run.json")
    rois_json = read_json(folder / "rois.json")
    truth = read_series(folder / "groundtruth.csv")
    said: list[str] = list(run.get("notes") or [])
    scene, why = rebuild_scene(run, folder)
    said += [why] if why else []
    n_frames = open_frames(folder).n_frames
    result, why = measure_folder(folder, progress=phase("measuring frames", n_frames, "frame"))
    said += [why] if why else []
    if result is not None:
        said += [f"measured: {n}" for n in result.notes]
    cam = run.get("scene", {}).get("camera", {})
    timing = run.get("timing", {})
    physical = any(k.endswith(".e0") for k in truth)
    banding = None if scene is None else banding_data(folder, scene, run, phase=phase)
    shown = _exposure_frame(folder, result, phase) if physical else None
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
    page.add("overview", "Overview", _overview(run, cam, timing) + notes(said))
    page.add("video", "Video and ROIs", _video(folder, out, run, rois_json, cam, timing))
    page.add("rois", "ROIs: exact and measured", _roi_table(run, result, physical))
    page.add("series", "Series", _series(run, truth, result, timing, physical, draw))
    if physical:
        page.add("exposures", "Exposures", _exposures(run, truth, shown, draw))
    if scene is not None and banding is not None:
        page.add("timing", "Timing", _timing(scene, draw))
        page.add("banding", "Banding", banding_section(banding, run, draw=draw))
    return page.html(
        footer=f"flickervideo {run.get('software', {}).get('flickervideo', '')}; "
        f"rendered {run.get('created_utc', '')}"
    )


def _overview(run: dict[str, Any], cam: dict[str, Any], timing: dict[str, Any]) -> str:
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
            ("command", " ".join(run.get("command") or [])),
        ]
    )


def _rois(rois_json: dict[str, Any]) -> list[tuple[str, int, int, int, int]]:
    return [(r["name"], r["x"], r["y"], r["width"], r["height"]) for r in rois_json.get("rois", [])]


def _video(
    folder: Path,
    out: Path,
    run: dict[str, Any],
    rois_json: dict[str, Any],
    cam: dict[str, Any],
    timing: dict[str, Any],
) -> str:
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
        ) + (
            '<p class="hint">The H.264 display video (sRGB-encoded, for the eye; the metrics '
            "are measured on the linear frames).</p>"
        )
    src = open_frames(folder)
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
        "its first measured frame, scaled to its own range.</p>"
    )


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
    merged output, where saturation and the HDR merge act.
    """
    if not physical:
        said = (
            "Exact: the light model's series (run.json); measured: measure on the written frames."
        )
        return "", "", said
    channel = "output" if result is None else str(result.source["channel"])
    said = (
        "Exact (light): the light's series as exposure 0 collects it, its exact photo-electrons "
        f"before saturation (run.json); measured (camera {channel}): measure on the written "
        "frames, the camera's merged output with saturation and the HDR merge in it. They are "
        "different signals: they part where an exposure saturates."
    )
    return " (light)", f" (camera {channel})", said


def _series(
    run: dict[str, Any],
    truth: dict[str, Any],
    result: Any,
    timing: dict[str, Any],
    physical: bool,
    draw: _Draw,
) -> str:
    names = [r["name"] for r in run.get("ground_truth", {}).get("rois", [])]
    fps = float(timing.get("fps") or 30.0)
    measured: dict[str, Any] = {}
    if result is not None:
        for j, e in enumerate(result.rois):
            measured[e["name"]] = result.series.mean[:, j]
    if physical:  # electrons of exposure 0 against DN of the merge: each over its own mean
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


def _exposure_frame(folder: Path, result: Any, phase: Phase) -> _Shown:
    """The frame where the first ROI's measured signal departs most from its median, by layer.

    Frames are read in order up to it (a video is not seeked), each counted done.
    """
    src = open_frames(folder)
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
    run: dict[str, Any], truth: dict[str, Any], shown: _Shown | None, draw: _Draw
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
