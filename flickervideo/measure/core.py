"""The measurement itself: ROI means per frame of any frames or video, then the metrics.

Exports :class:`MeasureResult` and :func:`measure`. This mirrors the chart-based P2020 test
protocol: the signal of an ROI in a frame is its mean; FMI is taken over the measured frames;
FDI compares each frame with an "off" reference, MMP with an "on" reference
(:func:`~flickervideo.metrics.references`: a stretch of frames, a reference patch, or the segment
mean), and every output says which reference a number used. Frames stream: one frame is in
memory at a time.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from .._files import show_path
from ..errors import InputError, ParameterError
from ..io.frame_source import FrameSource
from ..io.video_reader import TruncatedVideo
from ..metrics import Metric, MetricContext, Reference, evaluate_metrics, get_metric
from ..metrics.roi import ROI, RegionStats, ROISeries
from ..sensor.cfa import CFA
from .encoding import MeasuredSource
from .options import MeasureOptions, check_frames
from .reference_kinds import MeasuredReferences, measured_references_of

__all__ = ["MeasureResult", "measure"]

_Arrays = tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.bool_]]


@dataclass(frozen=True)
class MeasureResult:
    """The ROI series and the metrics per ROI (in ROI order)."""

    source: dict[str, Any]
    options: MeasureOptions
    series: ROISeries
    rois: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class _Item:
    """One measured series: an ROI, or one CFA plane of an ROI (every h-th row, w-th column)."""

    label: str
    roi: ROI
    plane: str | None = None
    row: int = 0
    col: int = 0
    step: tuple[int, int] = (1, 1)

    @property
    def slices(self) -> tuple[slice, slice]:
        """(rows, cols) of the region; stepped through the tile for a CFA plane."""
        ys, xs = self.roi.slices
        if self.plane is None:
            return ys, xs
        h, w = self.step
        r0 = ys.start + (self.row - ys.start) % h
        c0 = xs.start + (self.col - xs.start) % w
        return slice(r0, ys.stop, h), slice(c0, xs.stop, w)


def _items(src: FrameSource, rois: Sequence[ROI], per_plane: bool) -> list[_Item]:
    """The series to measure: whole ROIs, or each ROI's CFA planes on a raw mosaic."""
    if not per_plane:
        return [_Item(r.name, r) for r in rois]
    cfa = CFA(str(src.attributes["flickervideo.cfa"]))
    h, w = cfa.tile.shape
    out = []
    blank = np.zeros((src.height, src.width))
    for r in rois:
        for p in cfa.planes:
            item = _Item(f"{r.name}/{p.name}", r, p.name, p.row, p.col, (h, w))
            if blank[item.slices].size:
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
    allow_truncated: bool,
) -> tuple[_Arrays, TruncatedVideo | None]:
    """(F, n) means and maxima of the items, (F, n, n_raw) raw-saturation flags; truncation.

    A video that ends before its container says is refused, or with ``allow_truncated``
    measured on the frames that decoded (the error is returned to be recorded).
    """
    stats = RegionStats([it.slices for it in items])
    means, maxima, sat = [], [], []
    truncated = None
    try:
        for k, (frame, extra) in enumerate(src.iter_channels(tuple(raw))):
            mean, top = stats(_finite(src, k, frame, items))
            means.append(mean)
            maxima.append(top)
            sat.append(np.stack([stats(_finite(src, k, extra[c], items, c))[1] >= lv
                                 for c, lv in raw.items()], -1)
                       if raw else np.zeros((len(items), 0), bool))  # fmt: skip
            if progress is not None:
                progress()
    except TruncatedVideo as exc:
        if not allow_truncated or not means:
            raise
        truncated = exc
    if not means:
        raise InputError(f"{src.path}: holds no frames")
    return (np.asarray(means), np.asarray(maxima), np.asarray(sat, dtype=bool)), truncated


def _finite(
    src: FrameSource,
    k: int,
    frame: npt.NDArray[np.float64],
    items: Sequence[_Item],
    channel: str | None = None,
) -> npt.NDArray[np.float64]:
    """The frame, refused if an item holds a NaN or inf (naming the file, frame and ROI).

    Non-finite pixels outside every item are set to 0 (in a copy): they are not measured, and
    the summed-area tables of :func:`region_stats` must not spread them.
    """
    ok = np.isfinite(frame)
    if ok.all():
        return frame
    bad = ~ok
    for it in items:
        region = bad[it.slices]
        if region.any():
            values = frame[it.slices][region]
            kinds = [n for n, hit in (("nan", np.isnan(values).any()),
                                      ("inf", (values == np.inf).any()),
                                      ("-inf", (values == -np.inf).any())) if hit]  # fmt: skip
            where = f"frame {k}" + (f" ({src.names[k]})" if src.names else "")
            layer = f" channel {channel!r}:" if channel else ""
            raise InputError(
                f"{show_path(src.path)}: {where}:{layer} ROI {it.label!r}: pixel values are not "
                f"finite ({', '.join(kinds)} in {int(region.sum())} of {region.size} pixels); "
                "measure needs finite values in every ROI"
            )
    return np.where(ok, frame, 0.0)


def _per_plane(src: FrameSource, per_plane: bool | None) -> bool:
    """Whether to measure per CFA plane: by default on a raw mosaic channel of a render."""
    mosaic = "flickervideo.cfa" in src.attributes and (
        src.channel == "hdr" or src.channel.startswith("raw.")
    )
    if per_plane and not mosaic:
        raise ParameterError(
            f"{src.path}: per-plane measurement needs a raw mosaic channel (raw.e0, hdr, ...) "
            f"of a physical render, not channel {src.channel!r}"
        )
    return mosaic if per_plane is None else per_plane


def _notes(
    src: MeasuredSource,
    off: Reference | None,
    on: Reference,
    level: float | None,
    raw: dict[str, float],
    x: npt.NDArray[np.float64],
    items: Sequence[_Item],
) -> list[str]:
    """What the reader of the numbers must know: what the values are, missing references, ..."""
    notes = list(src.notes)
    if off is None:
        notes.append(
            "FDI not computed: no off reference (give --reference-off-frames A:B or "
            "--reference-off-roi NAME)"
        )
    if on.kind == "segment_mean":
        notes.append("MMP uses the segment mean as X_ref,on (no on reference given)")
    if level is None and not raw and src.clip_free:
        notes.append(f"not saturated: {src.clip_free}")
    elif level is None and not raw:
        notes.append(
            "saturation not checked: no saturation level for float input (give --saturation-level)"
        )
    negative = [items[int(j)].label for j in np.flatnonzero(x.min(axis=0, initial=np.inf) < 0)]
    if negative:
        shown = ", ".join(negative[:4]) + (f" and {len(negative) - 4} more" if negative[4:] else "")
        notes.append(
            f"ROI means below 0 in {shown}: a linear layer with the black level removed (hdr, "
            "R, ...) goes negative where it is dark and noisy, and FMI = (max - min) / (max + "
            "min) then exceeds 1; raw.e0 (black level included) stays positive"
        )
    return notes


def _entry(it: _Item, xj: npt.NDArray[np.float64]) -> dict[str, Any]:
    """What one measured series is, and its statistics (the metrics are added by ``measure``)."""
    r = it.roi
    return {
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
        "fmi": None,
        "fdi": None,
        "fdi_note": None,
        "x_ref_off": None,
        "mmp": None,
        "mmp_note": None,
        "x_ref_on": None,
        "x_ref_on_kind": None,
        "saturated": None,
        "dominant_frequency_hz": None,
    }


def _metric_values(
    x: npt.NDArray[np.float64],
    refs: MeasuredReferences,
    options: MeasureOptions,
    fps: float | None,
    extra: Sequence[Metric],
) -> dict[str, npt.NDArray[np.float64]]:
    """The metrics of every series, from the registry.

    FMI, FDI (with what the render's record says of each series' off reference and light),
    MMP (with the measurement's one on-reference), the dominant frequency (with a frame rate
    and at least 4 frames), and the extra metrics.
    """
    off, on = refs.off, refs.on
    ctx = MetricContext(
        x_ref_off=None if off is None else off.values,
        x_ref_on={on.kind: on.values},
        fps=fps,
        threshold=options.threshold,
        delta=options.delta,
        saturation_level=options.saturation_level,
        x_ref_off_not_dark=refs.not_dark,
        light_steady=refs.steady,
    )
    names = ["fmi", "fdi", "mmp"] + (["dominant_frequency"] if fps and x.shape[0] >= 4 else [])
    return evaluate_metrics([get_metric(n) for n in names] + list(extra), x, ctx)


def _fill(
    entry: dict[str, Any],
    j: int,
    values: dict[str, npt.NDArray[np.float64]],
    refs: MeasuredReferences,
) -> None:
    """The metrics of series j into its entry.

    FDI only with an off reference, and null where that is no off level (``fdi_note``);
    MMP with its reference named (``x_ref_on_kind``; ``mmp_note`` when it is far from the
    series' mean).
    """
    off, on, fit = refs.off, refs.on, refs.fit
    entry["fmi"] = float(values.pop("fmi")[j])
    fdi_values = values.pop("fdi")
    if off is not None:
        entry["x_ref_off"] = float(off.values[j])
        fdi = float(fdi_values[j])
        entry["fdi"] = fdi if np.isfinite(fdi) else None  # JSON: null, never NaN
        entry["fdi_note"] = fit.fdi[j]
    entry["x_ref_on"] = float(on.values[j])
    entry["x_ref_on_kind"] = refs.kinds[j]
    entry["mmp"] = float(values.pop(f"mmp_{on.kind}")[j])
    entry["mmp_note"] = fit.mmp[j]
    if "dominant_frequency" in values:
        entry["dominant_frequency_hz"] = float(values.pop("dominant_frequency")[j])
    for key, v in values.items():  # the extra metrics, by output name
        entry[key] = v[j].item()


def _extras(values: dict[str, npt.NDArray[np.float64]], on: Reference) -> dict[str, list[str]]:
    """``{"extra_metrics": [names]}``: the outputs the extra metrics added; {} without any."""
    builtin = {"fmi", "fdi", f"mmp_{on.kind}", "dominant_frequency"}
    names = [k for k in values if k not in builtin]
    return {"extra_metrics": names} if names else {}


def _saturation(
    entry: dict[str, Any],
    maxima: npt.NDArray[np.float64],
    flags: npt.NDArray[np.bool_],
    level: float | None,
    raw: dict[str, float],
    clip_free: bool,
) -> None:
    """Flag a series that reaches the saturation level, and each raw exposure that does.

    ``clip_free``: the input cannot clip (a render's au video, whose code maximum is the largest
    signal of its scene), so no series is saturated.
    """
    if level is not None:
        entry["saturated"] = bool(np.any(maxima >= level))
    elif clip_free:
        entry["saturated"] = False
    if raw:
        entry["raw_saturated"] = {c: bool(np.any(flags[:, i])) for i, c in enumerate(raw)}
        entry["raw_saturated_fraction"] = {
            c: float(np.mean(flags[:, i])) for i, c in enumerate(raw)
        }
        if entry["saturated"] is None:
            entry["saturated"] = any(entry["raw_saturated"].values())


def _source_record(src: MeasuredSource, per_plane: bool, n: int) -> dict[str, Any]:
    """What ``metrics.json`` says of the input: its path, kind, channel, values and frames."""
    return {
        "input": str(src.path),
        "kind": src.kind,
        "channel": src.channel,
        **src.describe(),
        "per_plane": per_plane,
        "frames": n,
        "fps": src.fps,
        "height": src.height,
        "width": src.width,
    }


def _truncation(exc: TruncatedVideo) -> dict[str, Any]:
    """The record of a truncated video measured with ``allow_truncated``."""
    n, declared = exc.frames_read, exc.frames_declared
    said = f" of the {declared} the container declares" if declared is not None else ""
    return {
        "frames_read": n,
        "frames_declared": declared,
        "note": f"truncated video: the stream ends at frame {n}; measured on the {n} frames "
        f"that decoded{said} (allow_truncated)",
    }


def measure(
    src: FrameSource,
    rois: Sequence[ROI],
    options: MeasureOptions,
    *,
    progress: Callable[[], None] | None = None,
    per_plane: bool | None = None,
    metrics: Sequence[str] = (),
) -> MeasureResult:
    """Read the frames, take the ROI means and compute FMI, FDI and MMP per ROI.

    The frames are read through :class:`~flickervideo.measure.encoding.MeasuredSource`: a
    display-encoded video is decoded to linear light by its transfer tag unless ``src`` already
    is one (:func:`~flickervideo.measure.open_measurement`'s ``linearize``).

    On a raw mosaic channel of a physical render (``raw.e0``, ``hdr``, ... with the CFA in the
    frames' header) each ROI is measured per CFA plane (``led/R``, ``led/Gr``, ...), unless
    ``per_plane`` is False. For every render with raw exposures, each ROI is also flagged when
    a raw exposure saturates in it (``raw_saturated``). ``metrics`` names further metrics of the
    registry (or ``MODULE:FUNCTION`` plug-ins), added to each ROI's entry by output name.

    Raises
    ------
    ParameterError
        When the input has fewer frames than the options need (start frame, reference
        stretches), naming the option.
    InputError
        When an ROI holds a NaN or inf pixel (naming the file, frame and ROI), or a video ends
        before its container says (:class:`~flickervideo.io.video_reader.TruncatedVideo`;
        ``options.allow_truncated`` measures the frames there are, recorded as ``truncated``
        in ``source`` and in the notes).
    """
    if not isinstance(src, MeasuredSource):
        src = MeasuredSource(src)
    check_frames(options, src.n_frames, str(src.path))
    extra = [get_metric(m) for m in metrics]  # an unknown metric fails before any frame is read
    per_plane = _per_plane(src, per_plane)
    items = _items(src, rois, per_plane)
    raw = _raw_channels(src)
    (means, maxima, raw_sat), truncated = _series(
        src, items, raw, progress, options.allow_truncated
    )
    n = means.shape[0]
    check_frames(options, n, str(src.path))
    start = options.start_frame
    x = means[start:]
    refs = measured_references_of(src, means, items, options)
    off, on = refs.off, refs.on
    level = options.saturation_level
    clip_free = level is None and src.channel not in raw and src.clip_free is not None
    if level is None:
        level = None if clip_free else raw.get(src.channel, src.saturation_level)
    if level is None and not clip_free:  # a paper-sensor render's plane: its full well, au
        found = src.attributes.get(f"flickervideo.saturation_au.{src.channel}")
        level = None if found is None else float(np.asarray(found).ravel()[0])
    values = _metric_values(x, refs, options, src.fps, extra)
    out = []
    for j, it in enumerate(items):
        entry = _entry(it, x[:, j])
        _fill(entry, j, dict(values), refs)
        _saturation(entry, maxima[start:, j], raw_sat[start:, j, :], level, raw, clip_free)
        out.append(entry)
    source = {
        **_source_record(src, per_plane, n),
        "saturation_level": level,
        "raw_saturation_dn": raw or None,
        "x_ref_off": None if off is None else off.source,
        "x_ref_on": on.source,
        **_extras(values, on),
    }
    notes = _notes(src, off, on, level, raw, x, items) + refs.fit.notes
    if truncated is not None:
        source["truncated"] = _truncation(truncated)
        notes.insert(0, source["truncated"]["note"])
    series = ROISeries(tuple(rois), means, maxima)
    return MeasureResult(source, replace(options, saturation_level=level), series, out, notes)
