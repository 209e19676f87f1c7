"""What the pages read from an output folder: records, CSV series, the scene, a measurement.

Exports :func:`read_json`, :func:`read_series`, :func:`relative_url`, :func:`rebuild_scene`,
:func:`measure_folder`, :func:`player`, and :class:`RenderOutput` with :func:`render_output`
(which of a render's written outputs its page measures, :mod:`.outputs`). Each reader names the
file it could not use; a page shows what it could read and says in a note what it could not.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np
import numpy.typing as npt

from ...errors import FlickerVideoError, InputError
from .outputs import RenderOutput, render_output
from .overlay import display_width, roi_overlay

__all__ = [
    "RenderOutput",
    "measure_folder",
    "player",
    "read_json",
    "read_series",
    "rebuild_scene",
    "relative_url",
    "render_output",
]


def read_json(path: Path) -> Any:
    """A JSON record of a run; a missing or broken one is an :class:`InputError`."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{path}: not found") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: cannot be read as JSON: {exc}") from None


def read_series(path: Path) -> dict[str, npt.NDArray[np.float64]]:
    """The columns of a ``frame,<name>,...`` CSV (groundtruth.csv, timeseries.csv) by name."""
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise InputError(f"{path}: cannot be read: {exc}") from None
    if not rows or len(rows) < 2:
        return {}
    head = rows[0]
    data = np.array(
        [[float(v) if v not in ("", "null", "nan") else np.nan for v in r] for r in rows[1:]],
        dtype=np.float64,
    )
    return {name: data[:, j] for j, name in enumerate(head) if name != "frame"}


def relative_url(target: Path, page: Path) -> str:
    """The URL of ``target`` relative to the page's folder (a video referenced beside it)."""
    rel = os.path.relpath(target.resolve(), page.resolve().parent)
    return quote(Path(rel).as_posix())


def rebuild_scene(run: dict[str, Any], folder: Path) -> tuple[Any, str | None]:
    """The render's scene from its resolved copy in run.json, or None and why not."""
    from ...scene import scene_from_dict

    data = run.get("scene")
    if not isinstance(data, dict):
        return None, "run.json holds no resolved scene: no timing diagram or banding view"
    scene_file = run.get("scene_file")
    base = Path(scene_file).parent if scene_file else folder
    try:
        return scene_from_dict(data, base=base, name=str(data.get("name", "scene"))), None
    except FlickerVideoError as exc:
        return None, f"the scene could not be rebuilt from run.json ({exc}): no timing diagram"


def measure_folder(
    path: Path, *, progress: Callable[[], None] | None = None
) -> tuple[Any, str | None]:
    """``measure`` of ``path`` with its render's ROIs and defaults, or None and why.

    ``path`` is a render folder (its EXR frames) or one of its videos (the ``rois.json``
    beside it), as ``flickervideo measure PATH`` measures it.
    """
    from ...measure import measure, open_measurement

    try:
        src, rois, opts = open_measurement(path)
        return measure(src, rois, opts, progress=progress), None
    except FlickerVideoError as exc:
        return None, f"the frames could not be measured: {exc}"


#: The player's buttons: action, text, tooltip (with its key).
_BUTTONS = (
    ("first", "first", "the first frame (Home)"),
    ("prev", "&#x25C0; 1 frame", "one frame back (&#x2190;)"),
    ("play", "play / pause", "play or pause (space)"),
    ("next", "1 frame &#x25B6;", "one frame on (&#x2192;)"),
    ("last", "last", "the last frame (End)"),
)


def player(
    *,
    video: str | None,
    still: str | None,
    width: int,
    height: int,
    fps: float,
    frames: int,
    rois: Sequence[tuple[str, int, int, int, int]],
) -> str:
    """The video (or a still frame) with the ROI overlay and frame-accurate controls."""
    shown = display_width(width)
    svg = roi_overlay(rois, width=width, height=height)
    if video is not None:
        media = (
            f'<video src="{video}" width="{width}" height="{height}" preload="auto" '
            "muted playsinline></video>"
        )
        buttons = "".join(
            f'<button data-act="{act}" title="{tip}">{text}</button>' for act, text, tip in _BUTTONS
        )
        controls = (
            f'<div class="controls">{buttons}<output data-frame></output>'
            '<label><input type="checkbox" data-overlay checked> ROIs</label></div>'
            '<p class="hint">Keys (after a click on a button): &#x2190; &#x2192; one frame, '
            "space play / pause, Home / End the first / last frame.</p>"
        )
    else:
        media = f'<img src="{still}" width="{width}" height="{height}" alt="a frame">'
        controls = ""
    return (
        f'<div class="player" data-player data-fps="{fps}" data-frames="{frames}" '
        f'style="width: {shown}px">{media}{svg}</div>{controls}'
    )
