"""The banding view of a render: streak images of its lights and the predicted band period.

Exports :func:`light_boxes`, :func:`band_rows`, :func:`streaks`, and :func:`banding_data` and
:func:`banding_section`, the render page's view (its data, then its figures). A rolling shutter
exposes row r a line time after row r - 1, so a light flickering at f draws bands whose period
is ``1 / (f x line_time)`` rows in every frame; from frame to frame they move with the beat of f
against the frame rate. The streak image of a light is the mean of each of its rows over its
columns, one column of the image per frame (rows x frames): the bands show as stripes whose
slope is the beat.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ...io.frame_source import FrameSource
from . import figures as fig
from .page import esc, figure, notes

__all__ = [
    "MAX_BANDING",
    "Banding",
    "band_rows",
    "banding_data",
    "banding_section",
    "light_boxes",
    "streaks",
]

Box = tuple[int, int, int, int]  # rows [r0, r1), columns [c0, c1)

#: The most lights shown in the banding view (the most banded first).
MAX_BANDING = 12


def light_boxes(plan: Any) -> dict[str, Box]:
    """Each source's box on the sensor: the background's is the frame, when it flickers."""
    h, w = plan.shape
    out: dict[str, Box] = {}
    for name, light in zip(plan.names, plan.sources, strict=True):
        if name == "background":
            if light is not None and light.maximum() > light.minimum():
                out[name] = (0, h, 0, w)
    for layer in plan.layers:
        out[layer.name] = (layer.r0, layer.r1, layer.c0, layer.c1)
    return out


def band_rows(frequency_hz: float | None, line_time_s: float) -> float | None:
    """The band period in rows, ``1 / (f x line_time)``; None without a frequency or a shutter."""
    if not frequency_hz or not line_time_s or not np.isfinite(frequency_hz):
        return None
    return 1.0 / (float(frequency_hz) * line_time_s)


def streaks(
    src: FrameSource, boxes: Mapping[str, Box], *, progress: Callable[[], None] | None = None
) -> dict[str, npt.NDArray[np.float64]]:
    """Each box's streak image, (rows, frames): its row means over its columns, frame by frame.

    One pass over the frames; memory is rows x frames per box.
    """
    n = src.n_frames
    out = {name: np.empty((r1 - r0, n)) for name, (r0, r1, _, _) in boxes.items()}
    for k, frame in enumerate(src):
        for name, (r0, r1, c0, c1) in boxes.items():
            out[name][:, k] = frame[r0:r1, c0:c1].mean(axis=1)
        if progress is not None:
            progress()
    return out


@dataclass(frozen=True)
class Banding:
    """The banding view's data: each light's streak image over its rows' means in time.

    ``rel`` maps a light to its (rows, frames) streak, each row over its own mean (the scene's
    texture divides out, the bands remain); ``order`` lists the lights shown, the most banded
    first (at most :data:`MAX_BANDING`; none when the scene has no light to show).
    """

    rel: dict[str, npt.NDArray[np.float64]]
    order: list[str]
    boxes: dict[str, Box]
    frequency_hz: dict[str, float | None]


def banding_data(
    src: FrameSource, scene: Any, run: dict[str, Any], *, phase: Callable[..., Callable[[], None]]
) -> Banding:
    """Read the streak images of a render from its frames ``src``: one pass over them.

    ``src`` is the output its page measures (the EXR frames, or a video decoded as ``measure``
    decodes it), so that the bands are seen in the values the metrics are taken on.
    ``phase("banding images", frames, "frame")`` hears of the pass (none without a light).
    """
    from ...render.plan import plan_render

    plan = plan_render(scene)
    boxes = light_boxes(plan)
    if not boxes:
        return Banding({}, [], {}, {})
    data = streaks(src, boxes, progress=phase("banding images", src.n_frames, "frame"))
    rois = run.get("ground_truth", {}).get("rois", [])
    freq = {r.get("light"): r.get("fundamental_hz") for r in rois}
    for name, light in zip(plan.names, plan.sources, strict=True):
        freq[name] = freq.get(name) or getattr(light, "fundamental_hz", None)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = {k: s / np.nanmean(s, axis=1, keepdims=True) for k, s in data.items()}
    order = sorted(rel, key=lambda k: -float(np.nanmean(np.nanstd(rel[k], axis=0))))
    return Banding(rel, order[:MAX_BANDING], boxes, freq)


def banding_section(view: Banding, run: dict[str, Any], *, draw: Callable[[Any], str]) -> str:
    """The view's HTML: a light selector, and per light its streak image and a row profile.

    ``draw`` turns each figure into a ``data:`` URI (two per light shown).
    """
    if not view.order:
        return notes(["no light to show: the scene has no light patch and a steady background"])
    line_s = float(run["timing"]["line_time_us"]) * 1e-6
    options = "".join(f'<option value="{i}">{esc(n)}</option>' for i, n in enumerate(view.order))
    body = [f'<p><label>Light: <select data-choose="banding">{options}</select></label></p>']
    unit = "row / its mean over frames"
    fps = float(run["timing"]["fps"])
    for i, name in enumerate(view.order):
        s = view.rel[name]
        period = band_rows(view.frequency_hz.get(name), line_s)
        k = int(np.nanargmax(np.nanstd(s, axis=0))) if s.size else 0
        r0 = view.boxes[name][0]
        streak = draw(fig.streak_figure(s, r0=r0, fps=fps, name=name, unit=unit))
        prof = draw(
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
