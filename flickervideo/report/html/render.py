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
from .banding import band_rows, light_boxes, streaks
from .page import Page, cell, esc, facts, figure, notes, table
from .sources import measure_folder, player, read_json, read_series, rebuild_scene, relative_url

__all__ = ["render_page"]

#: The most lights shown in the banding view (the most banded first).
MAX_BANDING = 12


def render_page(folder: Path, out: Path, *, progress: Callable[[], None] | None = None) -> str:
    """The HTML page of the render in ``folder``, to be written at ``out``."""
    run = read_json(folder / "run.json")
    rois_json = read_json(folder / "rois.json")
    truth = read_series(folder / "groundtruth.csv")
    said: list[str] = list(run.get("notes") or [])
    scene, why = rebuild_scene(run, folder)
    said += [why] if why else []
    result, why = measure_folder(folder, progress=progress)
    said += [why] if why else []
    if result is not None:
        said += [f"measured: {n}" for n in result.notes]
    cam = run.get("scene", {}).get("camera", {})
    timing = run.get("timing", {})
    physical = any(k.endswith(".e0") for k in truth)
    page = Page(
        f"Render: {run.get('scene', {}).get('name', folder.name)}",
        f"{folder}: what the camera recorded, its exact truth and what measure reads back",
    )
    page.add("overview", "Overview", _overview(run, cam, timing) + notes(said))
    page.add("video", "Video and ROIs", _video(folder, out, run, rois_json, cam, timing))
    page.add("rois", "ROIs: exact and measured", _roi_table(run, result))
    page.add("series", "Series", _series(run, truth, result, timing, physical))
    if physical:
        page.add("exposures", "Exposures", _exposures(folder, run, truth, result))
    if scene is not None:
        page.add("timing", "Timing", _timing(scene))
        page.add("banding", "Banding", _banding(folder, scene, run, progress))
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


def _roi_table(run: dict[str, Any], result: Any) -> str:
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
    head = [
        "ROI",
        "light",
        "f (Hz)",
        "apparent (Hz)",
        "FMI exact",
        "FMI measured",
        "FDI exact",
        "FDI measured",
        "MMP exact",
        "MMP measured",
        "X_ref,on of the truth",
        "saturated",
    ]
    return table(
        head,
        rows,
        caption="Click a header to sort. Exact: the light model's series "
        "(run.json); measured: measure on the written frames. " + refs,
        table_id="roi-table",
    )


def _series(
    run: dict[str, Any], truth: dict[str, Any], result: Any, timing: dict[str, Any], physical: bool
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
        fig.png(grid),
        "Each ROI's exact series (solid) and the measured one (dashed); "
        "grey: frames before the measured stretch.",
    )


def _relative(v: Any) -> Any:
    if v is None:
        return None
    m = float(np.nanmean(v))
    return v / m if m else v


def _exposures(folder: Path, run: dict[str, Any], truth: dict[str, Any], result: Any) -> str:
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
        fig.png(grid),
        "Each exposure's exact photo-electrons over its full well: "
        "above 1 it saturates and the merge must take the next exposure.",
    )
    src = open_frames(folder)
    k = _worst_frame(result, src.n_frames)
    channels = [c for c in src.channels if c.startswith("raw.e")] + ["hdr"]
    _, extra = next(_nth(src.iter_channels(tuple(channels)), k))
    sat = src.attributes
    images = [(c, extra[c], _saturation(sat, c)) for c in channels if c in extra]
    if images:
        body += figure(
            fig.png(fig.exposure_panels(images, frame=k)),
            f"Frame {k} (where the first ROI's measured signal departs most from its "
            "median): each raw exposure over its saturation, and the merged signal.",
        )
    return body


def _nth(it: Any, k: int) -> Any:
    for i, item in enumerate(it):
        if i == k:
            yield item
            return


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


def _timing(scene: Any) -> str:
    from ..diagram import timing_diagram

    return figure(
        fig.png(timing_diagram(scene)),
        "The exposure windows of sample rows against "
        "the lights' waveforms (the scene's timing diagram).",
    )


def _banding(
    folder: Path, scene: Any, run: dict[str, Any], progress: Callable[[], None] | None
) -> str:
    from ...render.plan import plan_render

    plan = plan_render(scene)
    boxes = light_boxes(plan)
    if not boxes:
        return notes(["no light to show: the scene has no light patch and a steady background"])
    src = open_frames(folder)
    data = streaks(src, boxes, progress=progress)
    line_s = float(run["timing"]["line_time_us"]) * 1e-6
    freq = {
        r.get("light"): r.get("fundamental_hz") for r in run.get("ground_truth", {}).get("rois", [])
    }
    lights = dict(zip(plan.names, plan.sources, strict=True))

    # each row over its own mean in time: the scene's texture divides out, the bands remain
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = {k: s / np.nanmean(s, axis=1, keepdims=True) for k, s in data.items()}
    order = sorted(rel, key=lambda k: -float(np.nanmean(np.nanstd(rel[k], axis=0))))
    order = order[:MAX_BANDING]
    options = "".join(f'<option value="{i}">{esc(n)}</option>' for i, n in enumerate(order))
    body = [f'<p><label>Light: <select data-choose="banding">{options}</select></label></p>']
    unit = "row / its mean over frames"
    fps = float(run["timing"]["fps"])
    for i, name in enumerate(order):
        s = rel[name]
        f0 = freq.get(name) or getattr(lights.get(name), "fundamental_hz", None)
        period = band_rows(f0, line_s)
        k = int(np.nanargmax(np.nanstd(s, axis=0))) if s.size else 0
        r0 = boxes[name][0]
        streak = fig.png(fig.streak_figure(s, r0=r0, fps=fps, name=name, unit=unit))
        prof = fig.png(
            fig.profile_figure(s[:, k], r0=r0, frame=k, band_rows=period, name=name, unit=unit)
        )
        body.append(
            f'<div class="choice grid2" data-choice="banding" data-value="{i}">'
            + figure(
                streak,
                f"{name}: the streak image (each row's mean over the light's "
                "columns, one column per frame)",
            )
            + figure(
                prof,
                f"{name}: frame {k}, its rows; the band period is "
                f"1 / (f x line time) = {period:.1f} rows"
                if period
                else f"{name}: frame {k}, its rows",
            )
            + "</div>"
        )
    return "".join(body)
