"""``flickervideo measure INPUT [--rois ROIS.json] [--json]``: metrics on ROIs of any video."""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

from .._progress import Progress
from ._args import add_metric, add_output, add_overwrite, add_quiet, frame_range

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "measure FMI, FDI and MMP on ROIs of frames or a video"
DESCRIPTION = (
    "Measure the P2020 flicker metrics on ROIs: of a render folder (its EXR frames and "
    "rois.json), an EXR/PNG/TIFF sequence (a folder or a glob pattern) or a video file (MP4, MKV, "
    "AVI, ...). The ROI signal of a frame is its mean; a display-encoded video is decoded to "
    "linear light first (--linearize)."
)


def _defaults() -> dict[str, Any]:
    from ..measure import MeasureOptions

    return {f.name: f.default for f in dataclasses.fields(MeasureOptions)}


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    from ..measure import DEFAULT_LINEARIZE, LINEARIZE_CHOICES

    d = _defaults()
    p.add_argument("input", metavar="INPUT", help="render folder, image folder/pattern or video")
    p.add_argument(
        "--rois",
        default=None,
        metavar="ROIS.json",
        help="ROI file (default: the rois.json of a render folder, or beside a render's video)",
    )
    add_output(
        p,
        None,
        "outputs/measure/<name>: a folder's name, or a file's folder and stem, "
        "outputs/traffic_light/video.mp4 -> traffic_light_video",
    )
    p.add_argument(
        "--channel",
        default=None,
        help="channel: Y (default; BT.601 luma of colour video), R, G, B, or an EXR channel name",
    )
    p.add_argument(
        "--linearize",
        default=DEFAULT_LINEARIZE,
        metavar="CURVE",
        help=f"decode display-encoded codes to linear light, pixel by pixel, before the ROI "
        f"means: one of {', '.join(LINEARIZE_CHOICES)} (default: {DEFAULT_LINEARIZE}, by the "
        "video's transfer tag: the project's MP4 is tagged sRGB; none: the codes as they are)",
    )
    p.add_argument(
        "--start-frame",
        type=int,
        default=None,
        metavar="N",
        help=f"first frame measured (default: {d['start_frame']}, or the render's)",
    )
    for kind in ("off", "on"):
        p.add_argument(
            f"--reference-{kind}-frames",
            type=frame_range,
            default=None,
            metavar="A:B",
            help=f"X_ref,{kind} = each ROI's mean over frames A..B-1",
        )
    p.add_argument(
        "--reference-off-roi", default=None, metavar="NAME", help="X_ref,off = the mean of ROI NAME"
    )
    p.add_argument(
        "--reference-on-roi",
        default=None,
        metavar="NAME",
        help="X_ref,on = the mean of ROI NAME (default: the segment mean)",
    )
    p.add_argument(
        "--threshold", type=float, default=None, help=f"FDI threshold (default {d['threshold']})"
    )
    p.add_argument("--delta", type=float, default=None, help=f"MMP delta (default {d['delta']})")
    p.add_argument(
        "--saturation-level",
        type=float,
        default=None,
        help="pixel value at which an ROI counts as saturated, in the values measured (after "
        "--linearize: 1 = the code maximum) (default: the code maximum of integer input)",
    )
    p.add_argument(
        "--allow-truncated",
        action="store_true",
        default=None,
        help="measure a video that ends before its container says (a file cut short) on the "
        "frames that decode, with a warning and 'truncated' in metrics.json (default: refuse it)",
    )
    add_metric(p, "on each ROI's series, in metrics.json")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON on stdout")
    add_overwrite(p, "a measurement")
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Measure; print the table (or JSON) and the folder written."""
    from ..io.outdir import check_target
    from ..io.rois import ROI_DEFAULT_KEYS, read_roi_notes
    from ..measure import measure, open_measurement, write_measure_report
    from ..measure.report import default_output, measurement_of

    # the options that override what the ROI file (a render's) says, and the saturation level
    overrides = {
        k: getattr(args, k) for k in (*ROI_DEFAULT_KEYS, "saturation_level", "allow_truncated")
    }
    src, rois, opts = open_measurement(
        args.input,
        rois_path=args.rois,
        channel=args.channel,
        linearize=args.linearize,
        overrides=overrides,
    )
    out = Path(args.output) if args.output else default_output(args.input)
    # refused before the frames are read: a folder of another kind, or another input's
    check_target(out, kind=measurement_of(src.path), overwrite=args.overwrite, inputs=[src.path])
    quiet = args.quiet or args.json
    with Progress(
        src.n_frames or 0, label=f"measure {out.name}", unit="frame", enabled=not quiet
    ) as bar:
        result = measure(src, rois, opts, progress=bar.update, metrics=args.metric)
    if result.source.get("truncated"):
        print(f"flickervideo: warning: {result.source['truncated']['note']}", file=sys.stderr)
    # what the render said about its measurement settings (a shortened render) comes first
    rois_file = _rois_path(args)
    said = read_roi_notes(rois_file) if rois_file is not None else []
    if said:
        result = dataclasses.replace(result, notes=[f"render: {n}" for n in said] + result.notes)
    write_measure_report(result, src, out, overwrite=args.overwrite, command=args.command_line)
    if args.json:
        references = {
            "x_ref_off": result.source["x_ref_off"],
            "x_ref_on": result.source["x_ref_on"],
        }
        print(json.dumps({"rois": result.rois, "references": references, "notes": result.notes},
                         indent=2))  # fmt: skip
        return 0
    _print_table(result.rois, result.source.get("extra_metrics") or [])
    _print_references(result.source)
    for note in result.notes:
        print(f"note: {note}")
    print(f"wrote {out}/ (timeseries.csv, metrics.json, timeseries.png, metrics.png, rois.png)")
    return 0


def _rois_path(args: argparse.Namespace) -> Path | None:
    """The ROI file measured: ``--rois``, or the render's ``rois.json`` (of its folder or video)."""
    from ..measure.options import rois_beside

    return Path(args.rois) if args.rois else rois_beside(args.input)


def _print_references(source: dict[str, Any]) -> None:
    """The references the FDI and MMP columns used, named as metrics.json names them."""
    off = source["x_ref_off"]
    print(f"FDI: X_ref,off = {off}" if off else "FDI: not computed (no off reference)")
    print(f"MMP: X_ref,on = {source['x_ref_on']}")


def _print_table(rois: list[dict[str, object]], extra: list[str]) -> None:
    """FMI, FDI, MMP and every output of the ``--metric`` plug-ins, per ROI; ``-``: none."""

    def f(v: object, spec: str = ".3f") -> str:
        if v is None:
            return "-"
        return format(v, spec) if isinstance(v, float) else str(v)

    width = max([len(str(r["name"])) for r in rois] + [4])
    cols = [(k, max(len(k), 6)) for k in extra]  # a plug-in's values, 4 significant digits
    head = "".join(f" {k:>{w}s}" for k, w in cols)
    print(f"{'ROI':{width}s}  {'FMI':>6s} {'FDI':>6s} {'MMP':>6s}{head}  saturated")
    for r in rois:
        more = "".join(f" {f(r.get(k), '.4g'):>{w}s}" for k, w in cols)
        print(
            f"{r['name']!s:{width}s}  {f(r['fmi']):>6s} {f(r['fdi']):>6s} {f(r['mmp']):>6s}"
            f"{more}  {f(r['saturated'])}"
        )
