"""The page of a ``measure`` output: the table, the series, the ROIs over the input, the references.

Exports :func:`measure_page`. Any camera's video works: the page references the measured video
beside it (or shows a frame of an image sequence); when the input was a render folder, its
exact ground truth stands beside each measured value.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ...errors import FlickerVideoError
from ...io.frames import open_frames
from . import figures as fig
from .page import Page, cell, facts, figure, notes, png_uri, table
from .sources import player, read_json, read_series, relative_url

__all__ = ["measure_page"]

_VIDEO = (".mp4", ".mkv", ".mov", ".avi", ".webm", ".m4v")


def measure_page(folder: Path, out: Path) -> str:
    """The HTML page of the measurement in ``folder``, to be written at ``out``."""
    rec = read_json(folder / "metrics.json")
    series = read_series(folder / "timeseries.csv")
    source = Path(str(rec.get("input", "")))
    said = list(rec.get("notes") or [])
    truth: dict[str, dict[str, Any]] = {}
    exact: dict[str, Any] = {}
    if rec.get("kind") == "render" and (source / "run.json").is_file():
        run = read_json(source / "run.json")
        truth = {r["name"]: r for r in run.get("ground_truth", {}).get("rois", [])}
        if (source / "groundtruth.csv").is_file() and "Y" == rec.get("channel"):
            exact = read_series(source / "groundtruth.csv")  # au, as the render's Y frames
    page = Page(
        f"Measurement: {source.name or folder.name}",
        f"{folder}: flicker metrics on the ROIs of {source}",
    )
    page.add("overview", "Overview", _overview(rec) + notes(said))
    media, why = _media(rec, source, out)
    page.add("input", "Input and ROIs", media + (notes([why]) if why else ""))
    page.add("rois", "ROIs", _table(rec, truth))
    if (folder / "metrics.png").is_file():
        page.add(
            "metrics",
            "Metrics",
            figure(
                png_uri((folder / "metrics.png").read_bytes()),
                "metrics.png: each metric per ROI (FDI only when computed, then the --metric "
                "outputs); a thin mark with its value is a computed value too small for a bar "
                "(0 included), a hatched n/a one not computed or undefined.",
            ),
        )
    names = [r["name"] for r in rec.get("rois", [])]
    fps = float(rec.get("fps") or 1.0)
    measured = {n: series[n] for n in names if n in series}
    grid = fig.series_grid(
        names,
        fps,
        truth={n: exact[n] for n in names if n in exact},
        measured=measured,
        unit="ROI mean (input units)",
        start_frame=int(rec.get("start_frame") or 0),
    )
    caption = (
        "Each ROI's mean per frame (dashed)"
        + (", beside the render's exact series (solid)" if exact else "")
        + ("; grey: frames before the measured stretch.")
        + ("" if rec.get("fps") else " No frame rate: time is the frame index.")
    )
    page.add("series", "Series", figure(fig.png(grid), caption))
    return page.html(
        footer=f"flickervideo {rec.get('software', {}).get('flickervideo', '')}; "
        f"measured {rec.get('created_utc', '')}"
    )


def _overview(rec: dict[str, Any]) -> str:
    return facts(
        [
            ("input", f"{rec.get('input')} ({rec.get('kind')})"),
            ("channel", rec.get("channel")),
            (
                "frames",
                f"{rec.get('frames')} at {rec.get('fps') or 'unknown'} fps, measured from "
                f"frame {rec.get('start_frame', 0)}",
            ),
            ("frame", f"{rec.get('width')} x {rec.get('height')} px"),
            ("X_ref,off", rec.get("x_ref_off") or "none (FDI not computed)"),
            ("X_ref,on", rec.get("x_ref_on")),
            ("FDI threshold / MMP delta", f"{rec.get('threshold')} / {rec.get('delta')}"),
            ("saturation level", rec.get("saturation_level")),
            ("command", " ".join(rec.get("command") or [])),
        ]
    )


def _media(rec: dict[str, Any], source: Path, out: Path) -> tuple[str, str | None]:
    rois = [
        (r["name"], r["x"], r["y"], r["width"], r["height"])
        for r in rec.get("rois", [])
        if r.get("plane") in (None, rec.get("rois", [{}])[0].get("plane"))
    ]
    rois = list({r[0].split("/")[0]: r for r in rois}.values())  # one box per ROI, not per plane
    w, h = int(rec.get("width") or 0), int(rec.get("height") or 0)
    fps, n = float(rec.get("fps") or 30.0), int(rec.get("frames") or 1)
    video = source if source.suffix.lower() in _VIDEO else source / "video.mp4"
    if video.is_file():
        return player(
            video=relative_url(video, out),
            still=None,
            width=w,
            height=h,
            fps=fps,
            frames=n,
            rois=rois,
        ), None
    try:
        frame = open_frames(source, channel=rec.get("channel")).frame(
            int(rec.get("start_frame") or 0)
        )
    except FlickerVideoError as exc:
        return "", f"the input cannot be shown ({exc}); the numbers below are the measurement's"
    return player(
        video=None, still=fig.still(frame), width=w, height=h, fps=fps, frames=n, rois=rois
    ), None


def _table(rec: dict[str, Any], truth: dict[str, dict[str, Any]]) -> str:
    """Every ROI's metrics, the ``--metric`` plug-ins' outputs included.

    The render's exact value stands beside each, when the render computed it too.
    """
    extra = [str(k) for k in rec.get("extra_metrics") or ()]
    exact = [k for k in extra if any(k in t for t in truth.values())]
    rows = []
    for r in rec.get("rois", []):
        t = truth.get(r["name"], {})
        more: list[Any] = []
        for k in extra:
            more.append(r.get(k))
            if k in exact:
                more.append(cell(t.get(k), classes="truth"))
        rows.append(
            [
                r["name"],
                r.get("plane"),
                r.get("mean"),
                r.get("fmi"),
                cell(t.get("fmi"), classes="truth"),
                r.get("fdi"),
                cell(t.get("fdi"), classes="truth"),
                r.get("mmp"),
                cell(t.get("mmp"), classes="truth"),
                *more,
                r.get("x_ref_off"),
                r.get("x_ref_on"),
                r.get("dominant_frequency_hz"),
                r.get("saturated"),
            ]
        )
    head = [
        "ROI",
        "plane",
        "mean",
        "FMI",
        "FMI exact",
        "FDI",
        "FDI exact",
        "MMP",
        "MMP exact",
        *(h for k in extra for h in ([k, f"{k} exact"] if k in exact else [k])),
        "X_ref,off",
        "X_ref,on",
        "dominant (Hz)",
        "saturated",
    ]
    cap = (
        "Click a header to sort. 'exact' columns: the render's ground truth (run.json), "
        "when the input is a render folder."
        + (f" {', '.join(extra)}: from --metric." if extra else "")
    )
    return table(head, rows, caption=cap, table_id="roi-table")
