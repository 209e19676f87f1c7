"""The timing diagram of a scene: why bands and dark frames appear.

Exports :func:`timing_diagram`. The upper panels show each light's waveform over a few frames,
with the exposure windows of the first and last rows drawn shaded (with several exposures, an
HDR sensor: every exposure of the first row drawn, one colour each); the lower panel draws the
exposure window of a selection of rows as bars over time (rows on the vertical axis, top row at
the top; with several exposures one colour per exposure, named in a legend), so the rolling
shutter's slant, the frame period and the exposures are seen against the light.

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

from .._checks import nearest
from ..errors import ParameterError
from ..light.base import Light, plot_times
from ..scene.model import Scene
from .diagram_limits import check_diagram_frames

__all__ = ["timing_diagram"]

#: The colours of the exposures of an HDR frame, longest first.
EXPOSURE_COLOURS = ("tab:blue", "tab:red", "tab:purple", "tab:brown", "tab:olive", "tab:cyan")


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
        A number of rows (>= 2) evenly spaced from the top row to the bottom one, or the rows
        themselves (each in 0 .. height - 1), whose exposure windows are drawn.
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
    sel_rows = _rows(rows, cam.height)
    k0 = _first_frame(scene, start_ms)
    panels, n_candidates = _panels(scene, lights, max_lights)
    ks = np.arange(k0, k0 + frames)
    t0, t1 = cam.timing().windows(ks, sel_rows)  # (F, rows, E)
    a, b = float(t0.min()), float(t1.max())
    pad = 0.03 * (b - a)
    span = (a - pad, b + pad)
    n_panels = len(panels)
    fig = Figure(figsize=(11, 2.0 * n_panels + 3.6), layout="constrained")
    axes = fig.subplots(n_panels + 1, 1, sharex=True, height_ratios=[1.0] * n_panels + [1.8])
    axes = np.atleast_1d(axes)
    shades = _shades(cam.exposures_ms, sel_rows)
    for ax, (name, light) in zip(axes[:-1], panels, strict=True):
        _light_panel(ax, name, light, span, t0, t1, shades)
    if n_panels:
        title = "exposure of" if len(cam.exposures_ms) == 1 else f"exposures of row {sel_rows[0]}"
        axes[0].legend(loc="upper right", fontsize="small", title=title, ncols=2)
    _rows_panel(axes[-1], scene, sel_rows, span, t0, t1, ks)
    shown = "" if lights is not None or n_panels == n_candidates else (
        f"; the first {n_panels} of {n_candidates} lights"
    )  # fmt: skip
    fig.suptitle(
        f"timing diagram: {scene.name}, frames {k0}-{k0 + frames - 1} (from "
        f"{1e3 * float(t0[0, 0, 0]):.6g} ms){shown}"
    )
    return fig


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


#: How a light panel shades windows: (exposure index, row column, colour, label).
_Shade = tuple[int, int, str, str]


def _shades(exposures_ms: Sequence[float], sel_rows: npt.NDArray[np.int_]) -> list[_Shade]:
    """The windows a light panel shades: the first and last rows, or each HDR exposure."""
    if len(exposures_ms) == 1:
        first = [(0, 0, "tab:blue", f"row {sel_rows[0]}")]
        if len(sel_rows) == 1:
            return first
        return [*first, (0, len(sel_rows) - 1, "tab:green", f"row {sel_rows[-1]}")]
    return [
        (e, 0, EXPOSURE_COLOURS[e % len(EXPOSURE_COLOURS)], _exposure_label(e, ms))
        for e, ms in enumerate(exposures_ms)
    ]


def _exposure_label(e: int, ms: float) -> str:
    return f"e{e}: {ms:.4g} ms"


def _light_panel(
    ax: Any,
    name: str,
    light: Light,
    span: tuple[float, float],
    t0: npt.NDArray[np.float64],
    t1: npt.NDArray[np.float64],
    shades: list[_Shade],
) -> None:
    """One light's waveform with exposure windows shaded (a line marks one too thin to see)."""
    t = plot_times(light, *span)
    ax.plot(1e3 * t, light.value(t), color="tab:orange", lw=0.9)
    thin = 0.004 * (span[1] - span[0])
    for k in range(t0.shape[0]):
        for e, j, colour, label in shades:
            a, b = t0[k, j, e], t1[k, j, e]
            ax.axvspan(1e3 * a, 1e3 * b, color=colour, alpha=0.18, lw=0,
                       label=label if k == 0 else None)  # fmt: skip
            if b - a < thin:
                ax.axvline(1e3 * 0.5 * (a + b), color=colour, lw=1.2, alpha=0.9)
    ax.set_ylabel("level")
    ax.set_ylim(bottom=0)
    ax.set_title(name, fontsize="medium", loc="left")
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

    One colour per frame with one exposure; with several, one colour per exposure (in a legend)
    and frames told apart by shade. Bars have an edge, so that a very short exposure still shows.
    """
    cam = scene.camera
    timing = cam.timing()
    n_exp = len(cam.exposures_ms)
    gaps = np.diff(sel_rows)
    height = 0.6 * float(gaps.min()) if gaps.size else 0.06 * cam.height
    for i, k in enumerate(ks):
        for e in range(n_exp):
            if n_exp == 1:
                colour, alpha, label = f"C{k % 10}", 0.6, None
            else:
                colour = EXPOSURE_COLOURS[e % len(EXPOSURE_COLOURS)]
                alpha = 0.75 if i % 2 == 0 else 0.45
                label = _exposure_label(e, cam.exposures_ms[e]) if i == 0 else None
            for j, r in enumerate(sel_rows):
                ax.barh(r, 1e3 * (t1[i, j, e] - t0[i, j, e]), left=1e3 * t0[i, j, e],
                        height=height, color=colour, alpha=alpha, edgecolor=colour, lw=0.8,
                        label=label if j == 0 else None)  # fmt: skip
        ax.axvline(1e3 * timing.frame_start(k), color="0.4", lw=0.8, ls="--")
    if n_exp > 1:
        ax.legend(loc="upper right", fontsize="small", title="exposure")
    ax.invert_yaxis()
    ax.set_ylabel("row")
    ax.set_xlabel("time (ms)")
    ax.set_xlim(1e3 * span[0], 1e3 * span[1])
    ax.grid(alpha=0.3)
    period = 1000.0 / cam.fps
    kind = "global shutter" if cam.line_time_us == 0 else "rolling shutter"
    if n_exp == 1:
        exposure = f"exposure {cam.exposure_ms:g} ms"
    else:
        timing_mode = f" ({scene.hdr.timing})" if scene.hdr is not None else ""
        listed = ", ".join(f"{ms:.4g}" for ms in cam.exposures_ms)
        exposure = f"exposures {listed} ms{timing_mode}"
    ax.set_title(
        f"{kind}: line time {cam.line_time_us:.3g} us, readout {cam.readout_ms:.3g} ms, "
        f"frame period {period:.4g} ms ({cam.fps:g} fps), {exposure}",
        fontsize="medium",
        loc="left",
    )
