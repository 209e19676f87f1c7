"""The timing diagram of a scene: why bands and dark frames appear.

Exports :func:`timing_diagram` and :func:`light_rows`. The upper panels show each light's
waveform over a few frames with the exposure windows of the rows that light covers shaded: those
of its first covered row filled, those of its last one hatched (:func:`light_rows` chooses them;
each panel's right-hand title names them). The lower panel draws the exposure windows of a
selection of rows as bars over time (rows on the vertical axis, top row at the top; frames told
apart by shade and named along its top edge), so the rolling shutter's slant, the frame period
and the exposures are seen against the light.

A colour means one thing in the whole figure: one colour per exposure (the sensor's only
exposure, or each of an HDR frame's, named in the one legend below the panels, outside the
data), orange the light's level, grey dashes the frames' starts.

By default the diagram starts at the first measured frame (``measure.start_frame``), where the
scene's lights do what it is about (a chart's lamps flicker only after their reference
stretches); ``start_ms`` starts it at the first frame whose exposure starts at or after a time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .._checks import nearest
from ..errors import ParameterError
from ..light.base import Light, plot_times
from ..optics import layer_weights
from ..scene.model import Scene
from ..timing import ExposureTiming
from .diagram_limits import check_diagram_frames

__all__ = ["EXPOSURE_COLOURS", "LEVEL_COLOUR", "light_rows", "timing_diagram"]

#: The colour of each exposure of a frame, longest first (the first is the only one's colour).
EXPOSURE_COLOURS = ("tab:blue", "tab:red", "tab:purple", "tab:brown", "tab:olive", "tab:cyan")
#: The colour of the lights' waveforms (no exposure has it).
LEVEL_COLOUR = "tab:orange"
#: How the windows of a light's first and last covered rows are drawn.
_FIRST = {"alpha": 0.22, "lw": 0}
_LAST = {"facecolor": "none", "hatch": "////", "lw": 0, "alpha": 0.8}


def timing_diagram(
    scene: Scene,
    *,
    frames: int = 3,
    lights: Sequence[str] | None = None,
    rows: int | Sequence[int] = 9,
    start_ms: float | None = None,
    max_lights: int = 6,
) -> Figure:
    """Draw the scene's timing diagram.

    Parameters
    ----------
    scene : Scene
    frames : int
        Number of frame periods shown, >= 1.
    lights : sequence of str, optional
        Names of the lights to draw, ``background`` for the background (default: the first
        ``max_lights``, after the background when it flickers).
    rows : int or sequence of int
        The rows of the lower panel: a number of rows (>= 2) evenly spaced from the top row to
        the bottom one, or the rows themselves (each in 0 .. height - 1). The light panels
        shade the rows each light covers, whatever ``rows`` is.
    start_ms : float, optional
        The diagram starts with the first frame whose exposure (row 0) starts at or after this
        time, ms, on the scene's time axis (``camera.start_ms`` is frame 0's start); default
        the first measured frame, ``measure.start_frame``.
    max_lights : int
        Most light panels drawn when ``lights`` is not given (the title says how many of how
        many are drawn).

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ParameterError
        For ``frames`` outside 1 .. 100
        (:func:`~flickervideo.report.diagram_limits.check_diagram_frames`), a count of rows
        < 2, a row outside the sensor, a light name that names no light (with the nearest name
        and the list), or a ``start_ms`` after the last frame's start.
    """
    frames = check_diagram_frames(frames)
    cam = scene.camera
    timing = cam.timing()
    sel_rows = _rows(rows, cam.height)
    k0 = _first_frame(scene, start_ms)
    panels, n_candidates = _panels(scene, lights, max_lights)
    covered = light_rows(scene)
    ks = np.arange(k0, k0 + frames)
    shaded = [covered.get(name) for name, _ in panels]
    drawn = np.unique(np.concatenate([sel_rows, [r for c in shaded if c for r in c]]))
    t0, t1 = timing.windows(ks, drawn)
    a, b = float(t0.min()), float(t1.max())
    span = (a - 0.03 * (b - a), b + 0.03 * (b - a))
    n_panels = len(panels)
    fig = Figure(figsize=(11, 2.0 * n_panels + 4.0), layout="constrained")
    axes = fig.subplots(n_panels + 1, 1, sharex=True, height_ratios=[1.0] * n_panels + [1.8])
    axes = np.atleast_1d(axes)
    for ax, (name, light), cover in zip(axes[:-1], panels, shaded, strict=True):
        _light_panel(ax, name, light, span, timing, ks, cover)
    bars = np.searchsorted(drawn, sel_rows)
    _rows_panel(axes[-1], scene, sel_rows, span, t0[:, bars], t1[:, bars], ks)
    _legend(fig, cam.exposures_ms, light_panels=n_panels > 0)
    shown = "" if lights is not None or n_panels == n_candidates else (
        f"; the first {n_panels} of {n_candidates} lights"
    )  # fmt: skip
    fig.suptitle(
        f"timing diagram: {scene.name}, frames {k0}-{k0 + frames - 1} (from "
        f"{1e3 * float(timing.frame_start(k0)):.6g} ms){shown}"
    )
    return fig


def light_rows(scene: Scene) -> dict[str, tuple[int, int] | None]:
    """The first and last sensor rows each light covers, by name; None for one that shows nowhere.

    A light covers the rows where its weight on the sensor is above 0: the exact coverage of its
    shape after the lights drawn over it and the lens blur
    (:func:`~flickervideo.optics.layer_weights`, what a render integrates). ``background``
    covers the rows where the background shows (every row unless lights hide whole rows).
    """
    cam = scene.camera
    layers = layer_weights(
        [lp.shape for lp in scene.lights],
        height=cam.height,
        width=cam.width,
        blur_sigma_px=scene.optics.blur_sigma_px,
        background=scene.background.image,
    )
    out = {"background": _first_last(np.flatnonzero((layers.background > 0).any(axis=1)))}
    for lp, patch in zip(scene.lights, layers.patches, strict=True):
        data = np.asarray(patch.data)
        hit = np.flatnonzero((data > 0).any(axis=1)) if data.size else np.empty(0, dtype=int)
        out[lp.name] = _first_last(patch.row0 + hit)
    return out


def _first_last(rows: npt.NDArray[np.int_]) -> tuple[int, int] | None:
    return (int(rows[0]), int(rows[-1])) if rows.size else None


def _rows(rows: int | Sequence[int], height: int) -> npt.NDArray[np.int_]:
    """The rows drawn, sorted: a count spread from the top to the bottom, or the rows given."""
    if isinstance(rows, (int, np.integer)):
        if isinstance(rows, bool) or rows < 2:
            raise ParameterError(f"rows must be >= 2, got {rows}")
        return np.unique(np.linspace(0, height - 1, int(rows)).round().astype(int))
    sel = list(rows)
    if not sel:
        raise ParameterError("rows must name at least one row, got none")
    for r in sel:
        if not isinstance(r, (int, np.integer)) or isinstance(r, bool) or not 0 <= r < height:
            raise ParameterError(f"rows: row {r!r} is outside the sensor (rows 0-{height - 1})")
    return np.unique(np.asarray(sel, dtype=int))


def _first_frame(scene: Scene, start_ms: float | None) -> int:
    """The first frame drawn: the first measured one, or the first starting at ``start_ms``."""
    cam = scene.camera
    if start_ms is None:
        return scene.measure.start_frame
    if not math.isfinite(start_ms):
        raise ParameterError(f"start_ms must be a finite time in ms, got {start_ms!r}")
    # the first frame k with start + k / fps >= start_ms (a hair of tolerance for typed times)
    k = max(0, math.ceil((start_ms - cam.start_ms) * cam.fps / 1000.0 - 1e-6))
    if k >= cam.frames:
        last = cam.start_ms + 1000.0 * (cam.frames - 1) / cam.fps
        raise ParameterError(
            f"start_ms {start_ms:.10g} is after the last frame's start (frame {cam.frames - 1} "
            f"at {last:.6g} ms)"
        )
    return k


def _panels(
    scene: Scene, lights: Sequence[str] | None, max_lights: int
) -> tuple[list[tuple[str, Light]], int]:
    """The lights drawn, by name, and how many there were to choose from.

    Those asked for, or the first few after a flickering background.
    """
    bg = scene.background.light
    flickers = bg.maximum() != bg.minimum()
    n_candidates = len(scene.lights) + int(flickers)
    panels: list[tuple[str, Light]] = []
    if lights is None:
        if flickers:
            panels.append(("background", bg))
        panels += [(lp.name, lp.source) for lp in scene.lights[: max(0, max_lights - len(panels))]]
        return panels, n_candidates
    names = {lp.name: lp for lp in scene.lights}
    for n in lights:
        if n == "background":
            panels.append((n, bg))
        elif n in names:
            panels.append((n, names[n].source))
        else:
            raise ParameterError(
                f"no light is named {n!r}{_did_you_mean(n, [*names, 'background'])}; lights: "
                f"{', '.join(names) or 'none'}"
            )
    return panels, n_candidates


def _did_you_mean(name: str, valid: Sequence[str]) -> str:
    """`` (did you mean ...?)``: the names that start with ``name``, or the nearest one."""
    starting = [v for v in valid if v.startswith(name)] if name else []
    hint = ", ".join(starting) if starting else nearest(name, valid)
    return f" (did you mean {hint}?)" if hint else ""


def _colour(e: int) -> str:
    """Exposure ``e``'s colour, the same in every panel."""
    return EXPOSURE_COLOURS[e % len(EXPOSURE_COLOURS)]


def _exposure_label(e: int, ms: float) -> str:
    return f"e{e}: {ms:.4g} ms"


def _light_panel(
    ax: Any,
    name: str,
    light: Light,
    span: tuple[float, float],
    timing: ExposureTiming,
    ks: npt.NDArray[np.int_],
    cover: tuple[int, int] | None,
) -> None:
    """One light's waveform, the exposure windows of its first and last covered rows shaded.

    A window too thin to see at the figure's width gets a line at its middle too (solid for the
    first row, dashed for the last).
    """
    t = plot_times(light, *span)
    ax.plot(1e3 * t, light.value(t), color=LEVEL_COLOUR, lw=0.9)
    if cover is None:
        said = "covers no row of the sensor (outside the frame or hidden): nothing shaded"
    else:
        first, last = cover
        rows = [first] if first == last else [first, last]
        t0, t1 = timing.windows(ks, rows)  # (F, 1 or 2, E)
        thin = 0.004 * (span[1] - span[0])
        for j, (style, ls) in enumerate(((_FIRST, "-"), (_LAST, "--"))[: len(rows)]):
            for e in range(t0.shape[2]):
                c = _colour(e)
                colours = {"edgecolor": c} if style is _LAST else {"color": c}
                for a, b in zip(t0[:, j, e], t1[:, j, e], strict=True):
                    ax.axvspan(1e3 * a, 1e3 * b, **colours, **style)
                    if b - a < thin:
                        ax.axvline(1e3 * 0.5 * (a + b), color=c, lw=1.2, ls=ls, alpha=0.9)
        said = (
            f"covers row {first}; shaded: its exposure windows"
            if first == last
            else f"covers rows {first}-{last}; shaded: the exposure windows of row {first} "
            f"(filled) and of row {last} (hatched)"
        )
    ax.set_ylabel("level")
    ax.set_ylim(bottom=0)
    ax.set_title(name, fontsize="medium", loc="left")
    ax.set_title(said, fontsize="small", loc="right")
    ax.grid(alpha=0.3)


def _rows_panel(
    ax: Any,
    scene: Scene,
    sel_rows: npt.NDArray[np.int_],
    span: tuple[float, float],
    t0: npt.NDArray[np.float64],
    t1: npt.NDArray[np.float64],
    ks: npt.NDArray[np.int_],
) -> None:
    """Each selected row's exposure windows as bars over time, top row at the top.

    Bars take their exposure's colour; frames are told apart by shade (alternating) and named
    on the panel's top edge. Bars have an edge, so that a very short exposure still shows.
    """
    cam = scene.camera
    timing = cam.timing()
    gaps = np.diff(sel_rows)
    height = 0.6 * float(gaps.min()) if gaps.size else 0.06 * cam.height
    for i in range(len(ks)):
        alpha = 0.75 if i % 2 == 0 else 0.45
        for e in range(t0.shape[2]):
            c = _colour(e)
            ax.barh(sel_rows, 1e3 * (t1[i, :, e] - t0[i, :, e]), left=1e3 * t0[i, :, e],
                    height=height, color=c, alpha=alpha, edgecolor=c, lw=0.8)  # fmt: skip
    starts = 1e3 * timing.frame_start(ks)
    for x in starts:
        ax.axvline(x, color="0.4", lw=0.8, ls="--")
    top = ax.secondary_xaxis("top")
    top.set_xticks(starts, [f"frame {k}" for k in ks] if len(ks) <= 12 else [])
    top.tick_params(labelsize="small", length=3)
    ax.invert_yaxis()
    ax.set_ylabel("row")
    ax.set_xlabel("time (ms)")
    ax.set_xlim(1e3 * span[0], 1e3 * span[1])
    ax.grid(alpha=0.3)
    ax.set_title(_camera_title(scene), fontsize="medium", loc="left")


def _camera_title(scene: Scene) -> str:
    cam = scene.camera
    kind = "global shutter" if cam.line_time_us == 0 else "rolling shutter"
    if len(cam.exposures_ms) == 1:
        exposure = f"exposure {cam.exposure_ms:g} ms"
    else:
        timing_mode = f" ({scene.hdr.timing})" if scene.hdr is not None else ""
        listed = ", ".join(f"{ms:.4g}" for ms in cam.exposures_ms)
        exposure = f"exposures {listed} ms{timing_mode}"
    return (
        f"{kind}: line time {cam.line_time_us:.3g} us, readout {cam.readout_ms:.3g} ms, "
        f"frame period {1000.0 / cam.fps:.4g} ms ({cam.fps:g} fps), {exposure}"
    )


def _legend(fig: Figure, exposures_ms: Sequence[float], *, light_panels: bool) -> None:
    """The figure's one legend, below the panels (outside the data): what each colour means.

    Below rather than above: constrained layout would set a legend above on the suptitle.
    """
    one = len(exposures_ms) == 1
    handles: list[Any] = [
        Patch(
            color=_colour(e),
            alpha=0.6,
            label=f"exposure ({ms:.4g} ms)" if one else _exposure_label(e, ms),
        )
        for e, ms in enumerate(exposures_ms)
    ]
    if light_panels:
        handles += [
            Line2D([], [], color=LEVEL_COLOUR, lw=1.2, label="light level"),
            Patch(facecolor="0.5", alpha=0.3, lw=0, label="a light's first row"),
            Patch(facecolor="none", edgecolor="0.35", hatch="////", lw=0, label="its last row"),
        ]
    handles.append(Line2D([], [], color="0.4", lw=0.8, ls="--", label="frame start"))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize="small")
