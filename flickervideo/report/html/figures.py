"""The report's figures, drawn with matplotlib and inlined as PNG.

Exports :func:`png`, :func:`series_grid`, :func:`streak_figure`, :func:`profile_figure`,
:func:`frame_figure`, :func:`exposure_panels` and :func:`value_limits`. Figures have a white
background (they sit on a white card in dark mode too), labelled axes with units, and small
multiples rather than a dozen colours in one plot.

An axis never magnifies rounding (:func:`value_limits`): series whose range is below
:data:`CONSTANT_REL` of their magnitude are drawn as the constants they are, mid-axis, with a
label giving the value (a constant lamp's exact series varies by 1e-13 of itself from the
floating-point arithmetic of its integrals), and no axis spans less than :data:`MIN_SPAN_REL` of
its values' magnitude, so that no tick label needs more than 8 significant digits.
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from .page import png_uri

__all__ = [
    "CONSTANT_REL",
    "MIN_SPAN_REL",
    "exposure_panels",
    "frame_figure",
    "png",
    "profile_figure",
    "series_grid",
    "still",
    "streak_figure",
    "value_limits",
]

FloatArray = npt.NDArray[np.float64]
TRUTH = "#1f77b4"
MEASURED = "#d62728"
#: Values whose range is at most this fraction of their magnitude are drawn as a constant.
CONSTANT_REL = 1e-9
#: The narrowest span of an axis, as a fraction of its values' magnitude: its ticks, about a
#: fifth of it apart, then need at most 8 significant digits (1.2500025 for a step of 2.5e-6).
MIN_SPAN_REL = 1e-5


def value_limits(*series: npt.ArrayLike | None) -> tuple[float, float, str | None] | None:
    """Axis limits for the ``series`` of one axis (None skipped): (low, high, label or None).

    None when no value is finite (matplotlib's own limits then). When every series is constant
    (its range at most :data:`CONSTANT_REL` of its magnitude; an exact series and the same
    constant read back from float32 frames differ by 2e-8 of it, and are both constant) the
    limits are 5 % of their mean either side (+-1 about 0, and wider to hold them all) and the
    label gives the value, ``constant, value 0.04`` (each distinct one, to 6 digits). Otherwise
    the values' range, widened to at least :data:`MIN_SPAN_REL` of their magnitude, plus
    matplotlib's usual 5 % margins, and no label.
    """
    arrays = [np.asarray(v, dtype=np.float64).ravel() for v in series if v is not None]
    arrays = [a[np.isfinite(a)] for a in arrays]
    arrays = [a for a in arrays if a.size]
    if not arrays:
        return None
    v = np.concatenate(arrays)
    lo, hi = float(v.min()), float(v.max())
    magnitude = max(abs(lo), abs(hi))
    if all(np.ptp(a) <= CONSTANT_REL * float(np.abs(a).max()) for a in arrays):
        value = float(v.mean())
        half = 0.05 * abs(value) or 1.0
        shown = list(dict.fromkeys(f"{float(a.mean()):.6g}" for a in arrays))
        label = f"constant, value{'s' if len(shown) > 1 else ''} {', '.join(shown)}"
        return min(lo, value - half), max(hi, value + half), label
    mid, half = 0.5 * (lo + hi), 0.5 * max(hi - lo, MIN_SPAN_REL * magnitude)
    return mid - 1.1 * half, mid + 1.1 * half, None


def _limit_y(ax: Any, *series: npt.ArrayLike | None) -> None:
    """Set the y limits of ``ax`` for its ``series`` (:func:`value_limits`); label a constant."""
    limits = value_limits(*series)
    if limits is None:
        return
    lo, hi, label = limits
    ax.set_ylim(lo, hi)
    ax.ticklabel_format(axis="y", useOffset=False)
    if label is not None:
        ax.text(0.98, 0.94, label, transform=ax.transAxes, ha="right", va="top", fontsize=7,
                bbox={"facecolor": "white", "edgecolor": "0.7", "pad": 1.5})  # fmt: skip


def png(fig: Any, *, dpi: int = 100) -> str:
    """The figure as a ``data:`` URI (PNG), at ``dpi`` on white.

    Drawn by the Agg canvas itself, not ``savefig``: with a layout engine (every figure here
    is constrained), ``savefig`` draws the figure once with rendering disabled to lay it out
    and then again for the pixels, where the canvas lays it out within its one draw; the PNG
    is byte for byte the same, in about three quarters of the time.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig.set_dpi(dpi)
    fig.patch.set_facecolor("white")
    buf = io.BytesIO()
    FigureCanvasAgg(fig).print_png(buf)
    return png_uri(buf.getvalue())


def series_grid(
    names: Sequence[str],
    fps: float,
    *,
    truth: Mapping[str, FloatArray],
    measured: Mapping[str, FloatArray],
    unit: str,
    start_frame: int = 0,
) -> Any:
    """Small multiples, one per ROI: the exact series and the measured one, over time."""
    from matplotlib.figure import Figure

    n = len(names)
    cols = min(n, 4 if n > 6 else 3 if n > 2 else n) or 1
    rows = math.ceil(n / cols) if n else 1
    fig = Figure(figsize=(3.3 * cols, 2.1 * rows + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    for ax, name in zip(axes, names, strict=False):
        for series, colour, label, style in (
            (truth.get(name), TRUTH, "exact", "-"),
            (measured.get(name), MEASURED, "measured", "--"),
        ):
            if series is not None and len(series):
                t = np.arange(len(series)) / fps
                ax.plot(t, series, style, color=colour, lw=1.1, label=label)
        if start_frame > 0:
            ax.axvspan(0, start_frame / fps, color="0.85", lw=0)
        ax.set_title(name, fontsize=9)
        ax.tick_params(labelsize=7)
        _limit_y(ax, truth.get(name), measured.get(name))
        ax.grid(alpha=0.3)
    for ax in axes[n:]:
        ax.set_visible(False)
    for ax in axes[(rows - 1) * cols : n]:
        ax.set_xlabel("time (s)", fontsize=8)
    for ax in axes[:n:cols]:
        ax.set_ylabel(unit, fontsize=8)
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside upper right", ncols=2, fontsize=8)
    return fig


def streak_figure(streak: FloatArray, *, r0: int, fps: float, name: str, unit: str) -> Any:
    """The streak image: each row's mean over the light's columns, rows x frames."""
    from matplotlib.figure import Figure

    rows, frames = streak.shape
    fig = Figure(figsize=(7.5, 4.0), layout="constrained")
    ax = fig.subplots()
    extent = (-0.5 / fps, (frames - 0.5) / fps, r0 + rows - 0.5, r0 - 0.5)
    limits = value_limits(streak)
    lo, hi, said = limits if limits is not None else (None, None, None)
    im = ax.imshow(streak, aspect="auto", extent=extent, cmap="magma", interpolation="nearest",
                   vmin=lo, vmax=hi)  # fmt: skip
    ax.set_xlabel("time of the frame (s)")
    ax.set_ylabel("sensor row")
    ax.set_title(f"{name}: row means over frames (bands move with the beat)", fontsize=10)
    label = unit if said is None else f"{unit}: {said}"
    bar = fig.colorbar(im, ax=ax, label=label)
    bar.ax.ticklabel_format(axis="y", useOffset=False)
    return fig


def profile_figure(
    profile: FloatArray, *, r0: int, frame: int, band_rows: float | None, name: str, unit: str
) -> Any:
    """One frame's row profile, with the predicted band period marked."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 3.2), layout="constrained")
    ax = fig.subplots()
    rows = np.arange(r0, r0 + len(profile))
    ax.plot(rows, profile, color=TRUTH, lw=1.1)
    if band_rows is not None and np.isfinite(band_rows) and band_rows > 0:
        k = int(np.nanargmax(profile)) + r0
        marks = np.arange(
            k - band_rows * math.ceil((k - r0) / band_rows), r0 + len(profile), band_rows
        )
        for m in marks[(marks >= r0)]:
            ax.axvline(m, color=MEASURED, lw=0.8, ls=":")
        ax.set_title(
            f"{name}, frame {frame}: row profile; dotted: the predicted band period "
            f"{band_rows:.1f} rows",
            fontsize=10,
        )
    else:
        ax.set_title(
            f"{name}, frame {frame}: row profile (no band period: the light does not "
            "flicker periodically)",
            fontsize=10,
        )
    ax.set_xlabel("sensor row")
    ax.set_ylabel(unit)
    _limit_y(ax, profile)
    ax.grid(alpha=0.3)
    return fig


def frame_figure(image: FloatArray, *, title: str) -> Any:
    """A frame as a grey image scaled to its own range (for a page without a video)."""
    from matplotlib.figure import Figure

    h, w = image.shape
    scale = 8.0 / max(w, 1)
    fig = Figure(figsize=(8.0, max(h * scale, 1.5)), layout="constrained")
    ax = fig.subplots()
    lo, hi = np.nanpercentile(image, [0.5, 99.5]) if image.size else (0.0, 1.0)
    ax.imshow(image, cmap="gray", vmin=lo, vmax=hi if hi > lo else lo + 1)
    ax.set_axis_off()
    ax.set_title(title, fontsize=10)
    return fig


def exposure_panels(images: Sequence[tuple[str, FloatArray, float | None]], *, frame: int) -> Any:
    """Each exposure's raw frame over its own full scale, saturated pixels in red; then merged.

    ``images`` holds (name, image, saturation DN or None for the merged signal).
    """
    from matplotlib.figure import Figure

    n = len(images)
    h, w = images[0][1].shape
    fig = Figure(figsize=(3.6 * n, 3.6 * h / w + 0.9), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, n))
    for ax, (name, img, sat) in zip(axes, images, strict=True):
        top = sat if sat else float(np.nanmax(img)) or 1.0
        rgb = np.repeat(np.clip(img / top, 0.0, 1.0)[..., None], 3, axis=2)
        if sat:
            clipped = img >= sat
            rgb[clipped] = (0.9, 0.1, 0.1)
            share = f"{100 * clipped.mean():.1f} % saturated"
        else:
            share = "merged (linear, own scale)"
        ax.imshow(rgb, interpolation="nearest")
        ax.set_title(f"{name}: {share}", fontsize=9)
        ax.set_axis_off()
    fig.suptitle(
        f"frame {frame}: each exposure (red: at its saturation) and the merge", fontsize=10
    )
    return fig


def still(image: FloatArray) -> str:
    """A frame as a grey PNG at its own size (pixels align with the ROI overlay), as a URI."""
    from matplotlib import image as mpimg

    lo, hi = np.nanpercentile(image, [0.5, 99.5]) if image.size else (0.0, 1.0)
    grey = np.clip((image - lo) / (hi - lo if hi > lo else 1.0), 0.0, 1.0)
    buf = io.BytesIO()
    mpimg.imsave(buf, grey, cmap="gray", vmin=0.0, vmax=1.0, format="png")
    return png_uri(buf.getvalue())
