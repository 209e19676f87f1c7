"""The timing diagram of a scene: why bands and dark frames appear.

Exports :func:`timing_diagram`. The upper panels show each light's waveform over the first
frames, with the exposure windows of a few rows shaded; the lower panel draws the exposure
window of a selection of rows as bars over time (rows on the vertical axis, top row at the top),
so the rolling shutter's slant, the frame period and the exposure are seen against the light.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from ..errors import ParameterError
from ..light.base import Light, plot_times
from ..scene.model import Scene

__all__ = ["timing_diagram"]


def timing_diagram(
    scene: Scene,
    *,
    frames: int = 3,
    lights: Sequence[str] | None = None,
    rows: int = 9,
    max_lights: int = 6,
) -> Figure:
    """Draw the scene's timing diagram.

    Parameters
    ----------
    scene : Scene
    frames : int
        Number of frame periods shown, >= 1.
    lights : sequence of str, optional
        Names of the lights to draw (default: the first ``max_lights``; the background when it
        flickers).
    rows : int
        Number of rows whose exposure windows are drawn, >= 2.
    max_lights : int
        Most light panels drawn when ``lights`` is not given.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if frames < 1:
        raise ParameterError(f"frames must be >= 1, got {frames}")
    if rows < 2:
        raise ParameterError(f"rows must be >= 2, got {rows}")
    cam = scene.camera
    panels = _panels(scene, lights, max_lights)
    sel_rows = np.unique(np.linspace(0, cam.height - 1, rows).round().astype(int))
    t0, t1 = cam.timing().windows(frames, sel_rows)
    t0, t1 = t0[..., 0], t1[..., 0]  # (F, rows)
    a = float(t0.min())
    b = float(t1.max())
    pad = 0.03 * (b - a)
    a, b = a - pad, b + pad
    n_panels = len(panels)
    fig = Figure(figsize=(11, 2.0 * n_panels + 3.6), layout="constrained")
    axes = fig.subplots(n_panels + 1, 1, sharex=True, height_ratios=[1.0] * n_panels + [1.8])
    axes = np.atleast_1d(axes)
    labels = (f"row {sel_rows[0]}", f"row {sel_rows[-1]}")
    for ax, (name, light) in zip(axes[:-1], panels, strict=True):
        _light_panel(ax, name, light, (a, b), t0, t1, labels)
    if n_panels:
        axes[0].legend(loc="upper right", fontsize="small", title="exposure of", ncols=2)
    _rows_panel(axes[-1], scene, sel_rows, (a, b), t0, t1)
    fig.suptitle(f"timing diagram: {scene.name}")
    return fig


def _panels(scene: Scene, lights: Sequence[str] | None, max_lights: int) -> list[tuple[str, Light]]:
    """The lights drawn, by name: those asked for, or the first few and a flickering background."""
    panels: list[tuple[str, Light]] = []
    if lights is None:
        bg = scene.background.light
        if bg.maximum() != bg.minimum():
            panels.append(("background", bg))
        panels += [(lp.name, lp.source) for lp in scene.lights[: max(0, max_lights - len(panels))]]
        return panels
    names = {lp.name: lp for lp in scene.lights}
    for n in lights:
        if n == "background":
            panels.append((n, scene.background.light))
        elif n in names:
            panels.append((n, names[n].source))
        else:
            raise ParameterError(f"no light is named {n!r}; lights: {', '.join(names) or 'none'}")
    return panels


def _light_panel(
    ax: Any,
    name: str,
    light: Light,
    span: tuple[float, float],
    t0: npt.NDArray[np.float64],
    t1: npt.NDArray[np.float64],
    labels: tuple[str, str],
) -> None:
    """One light's waveform with the exposure windows of the first and last rows shaded."""
    t = plot_times(light, *span)
    ax.plot(1e3 * t, light.value(t), color="tab:orange", lw=0.9)
    for k in range(t0.shape[0]):
        for j, colour, label in ((0, "tab:blue", labels[0]), (-1, "tab:green", labels[1])):
            ax.axvspan(
                1e3 * t0[k, j],
                1e3 * t1[k, j],
                color=colour,
                alpha=0.15,
                label=label if k == 0 else None,
            )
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
) -> None:
    """The exposure window of each selected row as a bar over time, top row at the top."""
    cam = scene.camera
    timing = cam.timing()
    for k in range(t0.shape[0]):
        for j, r in enumerate(sel_rows):
            ax.barh(
                r,
                1e3 * (t1[k, j] - t0[k, j]),
                left=1e3 * t0[k, j],
                height=0.6 * (cam.height / max(len(sel_rows), 1)),
                color=f"C{k % 10}",
                alpha=0.6,
            )
        ax.axvline(1e3 * timing.frame_start(k), color="0.4", lw=0.8, ls="--")
    ax.invert_yaxis()
    ax.set_ylabel("row")
    ax.set_xlabel("time (ms)")
    ax.set_xlim(1e3 * span[0], 1e3 * span[1])
    ax.grid(alpha=0.3)
    period = 1000.0 / cam.fps
    kind = "global shutter" if cam.line_time_us == 0 else "rolling shutter"
    ax.set_title(
        f"{kind}: line time {cam.line_time_us:.3g} us, readout {cam.readout_ms:.3g} ms, "
        f"frame period {period:.4g} ms ({cam.fps:g} fps), exposure {cam.exposure_ms:g} ms",
        fontsize="medium",
        loc="left",
    )
