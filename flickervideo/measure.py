"""Measure the P2020 flicker metrics on ROIs of any frame sequence or video.

Exports :class:`MeasureOptions`, :class:`MeasureResult`, :func:`measure` and
:func:`write_measure_report`. This mirrors the chart-based test protocol: the signal of an ROI in
a frame is its mean; FMI is taken over the measured frames; FDI compares each frame with an
"off" reference (the ROI's own mean over a stretch of frames with the light off, as the public
beta reference implementation's baseline does, or the mean of an off-reference patch); MMP
compares with an "on" reference (the ROI's mean over a stretch of steady-light frames, an
on-reference patch, or, without either, the segment mean of the measured frames). Every output
says which reference a number used. Frames stream: one frame is in memory at a time.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._checks import check_non_negative
from .errors import InputError, ParameterError
from .io import output_folder, provenance, write_json
from .io.frame_source import FrameSource
from .io.frames import open_frames
from .io.rois import read_rois
from .metrics import dominant_frequency, fdi, fmi, mmp
from .metrics.roi import ROI, ROISeries, check_rois
from .sensor.cfa import CFA

__all__ = ["MeasureOptions", "MeasureResult", "measure", "open_measurement", "write_measure_report"]

MARKER = "metrics.json"


@dataclass(frozen=True, kw_only=True)
class MeasureOptions:
    """How to measure.

    Parameters
    ----------
    start_frame : int
        Frames before it are not measured (they may still serve as references).
    reference_off_frames, reference_on_frames : (A, B), optional
        X_ref,off / X_ref,on of each ROI = its mean over frames A .. B-1.
    reference_off_roi, reference_on_roi : str, optional
        X_ref,off / X_ref,on = the mean of that ROI over the measured frames (a reference patch).
    threshold, delta : float
        FDI Weber threshold and MMP tolerance.
    saturation_level : float, optional
        A frame saturates an ROI when a pixel reaches it; default the code maximum of integer
        inputs (255, 65535), none for float (EXR) input.
    """

    start_frame: int = 0
    reference_off_frames: tuple[int, int] | None = None
    reference_on_frames: tuple[int, int] | None = None
    reference_off_roi: str | None = None
    reference_on_roi: str | None = None
    threshold: float = 0.1
    delta: float = 0.1
    saturation_level: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.start_frame, int) or self.start_frame < 0:
            raise ParameterError(f"start_frame must be an integer >= 0, got {self.start_frame!r}")
        for name in ("reference_off_frames", "reference_on_frames"):
            v = getattr(self, name)
            if v is not None:
                if len(v) != 2 or not all(isinstance(i, int) for i in v) or not 0 <= v[0] < v[1]:
                    raise ParameterError(f"{name} must be A:B with 0 <= A < B, got {v!r}")
                object.__setattr__(self, name, (int(v[0]), int(v[1])))
        for kind in ("off", "on"):
            if (
                getattr(self, f"reference_{kind}_frames") is not None
                and getattr(self, f"reference_{kind}_roi") is not None
            ):
                raise ParameterError(
                    f"give either reference_{kind}_frames or reference_{kind}_roi, not both"
                )
        object.__setattr__(self, "threshold", check_non_negative("threshold", self.threshold))
        object.__setattr__(self, "delta", check_non_negative("delta", self.delta))
        if self.saturation_level is not None:
            lv = float(self.saturation_level)
            if not lv > 0:
                raise ParameterError(f"saturation_level must be > 0, got {self.saturation_level!r}")
            object.__setattr__(self, "saturation_level", lv)


@dataclass(frozen=True)
class MeasureResult:
    """The ROI series and the metrics per ROI (in ROI order)."""

    source: dict[str, Any]
    options: MeasureOptions
    series: ROISeries
    rois: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def open_measurement(
    input_path: str | os.PathLike[str],
    *,
    rois_path: str | os.PathLike[str] | None = None,
    channel: str | None = None,
    overrides: dict[str, Any] | None = None,
) -> tuple[FrameSource, tuple[ROI, ...], MeasureOptions]:
    """Open the input, find its ROIs and merge the ROI file's defaults with ``overrides``.

    A render folder brings its own ``rois.json`` (with its scene's measurement defaults); any
    other input needs ``rois_path``. Keys of ``overrides`` that are None are ignored.
    """
    src = open_frames(input_path, channel=channel)
    p = Path(input_path)
    if rois_path is None:
        if p.is_dir() and (p / "rois.json").is_file():
            rois_path = p / "rois.json"
        else:
            raise InputError(
                f"{p}: no ROI file: pass --rois ROIS.json (a JSON list of "
                "{name, x, y, width, height})"
            )
    rois, defaults = read_rois(rois_path)
    check_rois(rois, height=src.height, width=src.width, source=str(rois_path))
    merged = dict(defaults)
    for k, v in (overrides or {}).items():
        if v is not None:
            merged[k] = v
    # an explicit reference of one kind replaces the file's default of the other kind
    for kind in ("off", "on"):
        if (overrides or {}).get(f"reference_{kind}_roi") is not None:
            merged.pop(f"reference_{kind}_frames", None)
        if (overrides or {}).get(f"reference_{kind}_frames") is not None:
            merged.pop(f"reference_{kind}_roi", None)
    for k in ("reference_off_frames", "reference_on_frames"):
        if k in merged and merged[k] is not None:
            merged[k] = tuple(merged[k])
    opts = MeasureOptions(**merged)
    names = {r.name for r in rois}
    for k in ("reference_off_roi", "reference_on_roi"):
        v = getattr(opts, k)
        if v is not None and v not in names:
            raise ParameterError(
                f"{k.replace('_', '-')} {v!r} names no ROI; ROIs: {', '.join(r.name for r in rois)}"
            )
    return src, rois, opts


@dataclass(frozen=True)
class _Item:
    """One measured series: an ROI, or one CFA plane of an ROI (every h-th row, w-th column)."""

    label: str
    roi: ROI
    plane: str | None = None
    row: int = 0
    col: int = 0
    step: tuple[int, int] = (1, 1)

    def region(self, frame: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        ys, xs = self.roi.slices
        if self.plane is None:
            return frame[ys, xs]
        h, w = self.step
        r0 = ys.start + (self.row - ys.start) % h
        c0 = xs.start + (self.col - xs.start) % w
        return frame[r0 : ys.stop : h, c0 : xs.stop : w]


def _items(src: FrameSource, rois: Sequence[ROI], per_plane: bool) -> list[_Item]:
    """The series to measure: whole ROIs, or each ROI's CFA planes on a raw mosaic."""
    if not per_plane:
        return [_Item(r.name, r) for r in rois]
    cfa = CFA(str(src.attributes["flickervideo.cfa"]))
    h, w = cfa.tile.shape
    out = []
    for r in rois:
        for p in cfa.planes:
            item = _Item(f"{r.name}/{p.name}", r, p.name, p.row, p.col, (h, w))
            if item.region(np.zeros((src.height, src.width))).size:
                out.append(item)
    return out


def _raw_channels(src: FrameSource) -> dict[str, float]:
    """Raw exposure channels of a physical render and the DN at which each saturates."""
    attrs = src.attributes
    out = {}
    for e in range(int(attrs.get("flickervideo.exposures", 0))):
        level = attrs.get(f"flickervideo.saturation_dn.e{e}")
        if level is not None and f"raw.e{e}" in src.channels:
            out[f"raw.e{e}"] = float(level)
    return out


def _series(
    src: FrameSource,
    items: Sequence[_Item],
    raw: dict[str, float],
    progress: Callable[[], None] | None,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_]]:
    """(F, n) means and maxima of the items, and (F, n, n_raw) raw-saturation flags."""
    means, maxima, sat = [], [], []
    for frame, extra in src.iter_channels(tuple(raw)):
        regions = [it.region(frame) for it in items]
        means.append([float(np.mean(g, dtype=np.float64)) for g in regions])
        maxima.append([float(np.max(g)) for g in regions])
        sat.append(
            [[bool(np.max(it.region(extra[c])) >= lv) for c, lv in raw.items()] for it in items]
        )
        if progress is not None:
            progress()
    if not means:
        raise InputError(f"{src.path}: holds no frames")
    flags = np.asarray(sat, dtype=bool).reshape(len(means), len(items), len(raw))
    return np.asarray(means), np.asarray(maxima), flags


def measure(
    src: FrameSource,
    rois: Sequence[ROI],
    options: MeasureOptions,
    *,
    progress: Callable[[], None] | None = None,
    per_plane: bool | None = None,
) -> MeasureResult:
    """Read the frames, take the ROI means and compute FMI, FDI and MMP per ROI.

    On a raw mosaic channel of a physical render (``raw.e0``, ``hdr``, ... with the CFA in the
    frames' header) each ROI is measured per CFA plane (``led/R``, ``led/Gr``, ...), unless
    ``per_plane`` is False. For every render with raw exposures, each ROI is also flagged when
    a raw exposure saturates in it (``raw_saturated``).

    Raises
    ------
    ParameterError
        When the input has fewer frames than the options need (start frame, reference
        stretches), naming the option.
    """
    n = src.n_frames
    _check_frames(options, n, str(src.path))
    mosaic = "flickervideo.cfa" in src.attributes and (
        src.channel == "hdr" or src.channel.startswith("raw.")
    )
    if per_plane is None:
        per_plane = mosaic
    elif per_plane and not mosaic:
        raise ParameterError(
            f"{src.path}: per-plane measurement needs a raw mosaic channel (raw.e0, hdr, ...) "
            f"of a physical render, not channel {src.channel!r}"
        )
    items = _items(src, rois, per_plane)
    raw = _raw_channels(src)
    means, maxima, raw_sat = _series(src, items, raw, progress)
    series = ROISeries(tuple(rois), means, maxima)
    n = means.shape[0]
    _check_frames(options, n, str(src.path))
    x = means[options.start_frame :]
    notes: list[str] = []

    def stretch(ab: tuple[int, int]) -> npt.NDArray[np.float64]:
        return means[ab[0] : ab[1]].mean(axis=0)

    def ref_roi(name: str) -> npt.NDArray[np.float64]:
        # the reference patch's mean, plane by plane when measuring planes
        col = {(it.roi.name, it.plane): j for j, it in enumerate(items)}
        return np.array([x[:, col[(name, it.plane)]].mean() for it in items])

    if options.reference_off_frames is not None:
        off = stretch(options.reference_off_frames)
        a, b = options.reference_off_frames
        off_src = f"mean of each ROI over frames {a}..{b - 1}"
    elif options.reference_off_roi is not None:
        off = ref_roi(options.reference_off_roi)
        off_src = f"mean of ROI {options.reference_off_roi!r} over the measured frames"
    else:
        off = None
        off_src = None
        notes.append(
            "FDI not computed: no off reference (give --reference-off-frames A:B or "
            "--reference-off-roi NAME)"
        )
    if options.reference_on_frames is not None:
        on = stretch(options.reference_on_frames)
        a, b = options.reference_on_frames
        on_src = f"mean of each ROI over frames {a}..{b - 1}"
    elif options.reference_on_roi is not None:
        on = ref_roi(options.reference_on_roi)
        on_src = f"mean of ROI {options.reference_on_roi!r} over the measured frames"
    else:
        on = x.mean(axis=0)
        on_src = "segment mean (mean of each ROI over the measured frames)"
        notes.append("MMP uses the segment mean as X_ref,on (no on reference given)")
    level = options.saturation_level
    if level is None:
        level = raw.get(src.channel, src.saturation_level)
    if level is None and not raw:
        notes.append(
            "saturation not checked: no saturation level for float input (give --saturation-level)"
        )
    negative = [items[j].label for j in np.flatnonzero(x.min(axis=0, initial=np.inf) < 0)]
    if negative:
        shown = ", ".join(negative[:4]) + (f" and {len(negative) - 4} more" if negative[4:] else "")
        notes.append(
            f"ROI means below 0 in {shown}: a linear layer with the black level removed (hdr, "
            "R, ...) goes negative where it is dark and noisy, and FMI = (max - min) / (max + "
            "min) then exceeds 1; raw.e0 (black level included) stays positive"
        )
    fps = src.fps
    out = []
    for j, it in enumerate(items):
        r = it.roi
        xj = x[:, j]
        entry: dict[str, Any] = {
            "name": it.label,
            "roi": r.name,
            "plane": it.plane,
            "x": r.x,
            "y": r.y,
            "width": r.width,
            "height": r.height,
            "frames": int(xj.size),
            "mean": float(np.mean(xj)),
            "min": float(np.min(xj)),
            "max": float(np.max(xj)),
            "fmi": float(fmi(xj)),
            "fdi": None,
            "x_ref_off": None,
            "mmp": None,
            "x_ref_on": None,
            "saturated": None,
            "dominant_frequency_hz": None,
        }
        if off is not None:
            entry["x_ref_off"] = float(off[j])
            entry["fdi"] = float(
                fdi(xj, x_ref_off=max(float(off[j]), 0.0), threshold=options.threshold)
            )
        entry["x_ref_on"] = float(on[j])
        entry["mmp"] = float(mmp(xj, x_ref_on=max(float(on[j]), 0.0), delta=options.delta))
        if level is not None:
            entry["saturated"] = bool(np.any(maxima[options.start_frame :, j] >= level))
        if raw:
            flags = raw_sat[options.start_frame :, j, :]
            entry["raw_saturated"] = {c: bool(np.any(flags[:, i])) for i, c in enumerate(raw)}
            entry["raw_saturated_fraction"] = {
                c: float(np.mean(flags[:, i])) for i, c in enumerate(raw)
            }
            if entry["saturated"] is None:
                entry["saturated"] = any(entry["raw_saturated"].values())
        if fps is not None and xj.size >= 4:
            entry["dominant_frequency_hz"] = float(dominant_frequency(xj, fps=fps))
        out.append(entry)
    source = {
        "input": str(src.path),
        "kind": src.kind,
        "channel": src.channel,
        "per_plane": per_plane,
        "frames": n,
        "fps": fps,
        "height": src.height,
        "width": src.width,
        "saturation_level": level,
        "raw_saturation_dn": raw or None,
        "x_ref_off": off_src,
        "x_ref_on": on_src,
    }
    return MeasureResult(source, replace(options, saturation_level=level), series, out, notes)


def _check_frames(options: MeasureOptions, n: int | None, where: str) -> None:
    if n is None:
        return
    if options.start_frame >= n:
        raise ParameterError(
            f"{where}: start-frame {options.start_frame} needs more frames than "
            f"the input holds ({n})"
        )
    for name in ("reference_off_frames", "reference_on_frames"):
        v = getattr(options, name)
        if v is not None and v[1] > n:
            raise ParameterError(
                f"{where}: {name.replace('_', '-')} {v[0]}:{v[1]} needs more "
                f"frames than the input holds ({n})"
            )


# -- report --------------------------------------------------------------------------------------
def write_measure_report(
    result: MeasureResult,
    src: FrameSource,
    out_dir: str | os.PathLike[str],
    *,
    overwrite: bool = False,
    command: list[str] | None = None,
) -> Path:
    """Write ``timeseries.csv``, ``metrics.json``, the plots and a frame with the ROIs drawn."""
    from .measure_plots import metrics_figure, rois_image, timeseries_figure

    target = Path(out_dir)
    names = [r["name"] for r in result.rois]
    with output_folder(target, marker=MARKER, overwrite=overwrite) as tmp:
        with open(tmp / "timeseries.csv", "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(["frame", *names])
            for k, row in enumerate(result.series.mean):
                w.writerow([k, *(repr(float(v)) for v in row)])
        write_json(
            tmp / MARKER,
            {
                **result.source,
                "start_frame": result.options.start_frame,
                "threshold": result.options.threshold,
                "delta": result.options.delta,
                "rois": result.rois,
                "notes": result.notes,
                **provenance(command=command),
            },
        )
        timeseries_figure(result).savefig(tmp / "timeseries.png", dpi=110)
        metrics_figure(result).savefig(tmp / "metrics.png", dpi=110)
        k = min(result.options.start_frame, result.series.mean.shape[0] - 1)
        rois_image(src.frame(k), result.series.rois, path=tmp / "rois.png")
    return target
