"""Figures of the study, after the seed paper's Figs. 3-13.

Exports :func:`waveform_figure` (the light with the shaded exposure windows, Figs. 3, 5, 13),
:func:`signal_figure` (the integrated signal over frames, Figs. 4, 6) and :func:`metric_figure`
(FMI, FDI or MMP versus frequency per duty cycle, Figs. 7-12). Each returns a
:class:`matplotlib.figure.Figure` built without pyplot's global state; save it with
``fig.savefig(path)``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure

from ..light.base import Light, plot_times
from ..metrics import MMP_REFERENCES
from ..timing import ExposureTiming
from .p2020 import ConfigResult, StudyResult

__all__ = ["metric_figure", "signal_figure", "waveform_figure"]

_REF_LABELS = {
    "on_level": "on level (paper's original)",
    "dc_equivalent": "DC equivalent",
    "segment_mean": "segment mean (beta ref. impl.)",
}
_REF_STYLE = {"on_level": ":", "dc_equivalent": "--", "segment_mean": "-."}


def waveform_figure(
    light: Light,
    timing: ExposureTiming,
    *,
    frames: int = 3,
    title: str = "",
    levels: Mapping[str, float] | None = None,
) -> Figure:
    """The light's waveform over the first frames, with each exposure window shaded.

    The lower panel zooms on the first exposure. ``levels`` (name -> level) draws horizontal
    reference levels, as the paper's Fig. 13 marks the 0.25 au off and 0.75 au on levels.
    """
    fig = Figure(figsize=(9, 5.5), layout="constrained")
    ax_all, ax_zoom = fig.subplots(2, 1, height_ratios=(1.2, 1))
    t0, t1 = timing.windows(frames, 1)
    t0, t1 = t0[:, 0, 0], t1[:, 0, 0]
    span = (float(t0[0]), float(t1[-1]) + 0.1 * timing.frame_period_s)
    e = float(t1[0] - t0[0])
    zoom = (float(t0[0]) - 0.25 * e, float(t1[0]) + 0.25 * e)
    for ax, (a, b) in ((ax_all, span), (ax_zoom, zoom)):
        t = plot_times(light, a, b, n=6000)
        ax.plot(1e3 * t, light.value(t), color="tab:orange", lw=1.0, label="light L(t)")
        for k, (w0, w1) in enumerate(zip(t0, t1, strict=True)):
            if w1 >= a and w0 <= b:
                ax.axvspan(
                    1e3 * w0,
                    1e3 * w1,
                    color="tab:blue",
                    alpha=0.18,
                    label="exposure" if k == 0 else None,
                )
        for i, (name, lv) in enumerate((levels or {}).items()):
            ax.axhline(lv, color=f"C{i + 2}", ls="--", lw=0.9, label=f"{name} = {lv:g}")
        ax.set_xlim(1e3 * a, 1e3 * b)
        ax.set_ylim(bottom=0)
        ax.set_xlabel("time (ms)")
        ax.set_ylabel("level (au)")
        ax.grid(alpha=0.3)
    ax_all.set_title(title)
    ax_zoom.set_title("first exposure", fontsize="small")
    ax_all.legend(loc="upper right", fontsize="small", framealpha=0.9)
    return fig


def signal_figure(
    result: ConfigResult,
    *,
    threshold: float = 0.1,
    delta: float = 0.1,
    title: str = "",
    max_frames: int = 90,
) -> Figure:
    """The integrated signal per frame with its references (the paper's Figs. 4 and 6).

    Shows the first ``max_frames`` frames; the metrics in the title are over all frames.
    """
    fig = Figure(figsize=(9, 4.6), layout="constrained")
    ax = fig.subplots()
    x = result.signal
    n = min(x.size, max_frames)
    shown = f"first {n} of {x.size} frames" if n < x.size else f"{x.size} frames"
    ax.plot(np.arange(n), x[:n], "o-", ms=3, lw=0.8, color="tab:blue", label=f"signal X ({shown})")
    row = result.row
    off = row["x_ref_off"]
    ax.axhline(off, color="0.3", lw=1.0, label=f"X_ref,off = {off:.3g} au")
    ax.axhline(
        off * (1 + threshold),
        color="0.3",
        lw=0.8,
        ls=(0, (1, 3)),
        label=f"FDI threshold (+{100 * threshold:g} %)",
    )
    for i, k in enumerate(MMP_REFERENCES):
        v = row[f"x_ref_{k}"]
        ax.axhline(
            v,
            color=f"C{i + 1}",
            ls=_REF_STYLE[k],
            lw=1.1,
            label=f"X_ref,on {_REF_LABELS[k]} = {v:.3g} au",
        )
    ax.set_xlabel("frame")
    ax.set_ylabel("signal (au = level x ms)")
    ax.set_title(
        title + f"\nFMI {row['fmi']:.3f}, FDI {row['fdi']:.3f}, "
        f"MMP (DC equivalent) {row['mmp_dc_equivalent']:.3f} over {x.size} frames",
        fontsize="medium",
    )
    ax.set_ylim(0, 1.12 * max(float(np.max(x)), row["x_ref_on_level"]))
    ax.grid(alpha=0.3)
    ax.legend(fontsize="x-small", loc="lower center", bbox_to_anchor=(0.5, 1.16), ncols=3)
    return fig


def metric_figure(
    study: StudyResult, metric: str, exposure_ms: float, *, title: str = ""
) -> Figure:
    """A metric versus frequency, one line per duty cycle, for one exposure (Figs. 7-12).

    Solid lines with markers are the finite video; dashed lines of the same colour are the
    phase-averaged values. ``metric`` is "fmi", "fdi" or "mmp" (one panel per reference).
    """
    cfg = study.config
    columns = [f"mmp_{k}" for k in MMP_REFERENCES] if metric == "mmp" else [metric]
    fig = Figure(figsize=(4.6 * len(columns) + 0.6, 4.0), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(columns), sharey=True))
    freqs = np.asarray(cfg.frequencies_hz)
    for ax, col in zip(axes, columns, strict=True):
        for i, d in enumerate(cfg.duty_cycles):
            rows = [study.find(f, d, exposure_ms).row for f in cfg.frequencies_hz]
            ax.plot(freqs, [r[col] for r in rows], "o-", color=f"C{i}", label=f"duty {100 * d:g} %")
            ax.plot(
                freqs, [r[f"{col}_phase_avg"] for r in rows], "--", color=f"C{i}", alpha=0.7, lw=1.0
            )
        ax.set_xlabel("PWM frequency (Hz)")
        ax.set_xticks(freqs)
        ax.set_ylim(-0.03, 1.03)
        ax.grid(alpha=0.3)
        if metric == "mmp":
            ax.set_title("X_ref,on: " + _REF_LABELS[col[4:]], fontsize="medium")
    axes[0].set_ylabel(metric.upper())
    axes[0].plot([], [], "k--", lw=1.0, alpha=0.7, label="phase-averaged")
    axes[0].legend(fontsize="small")
    fig.suptitle(
        title
        or f"{metric.upper()}, {exposure_ms:g} ms exposure, {cfg.frames} frames at {cfg.fps:g} fps"
    )
    return fig
