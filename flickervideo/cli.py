"""The ``flickervideo`` command: thin sub-commands over the library.

- ``render [SCENE] [-o DIR] [--format exr,mp4,mkv]``: render a scene (default: the packaged
  P2020 chart) into a folder of EXR frames, videos and the manifest;
- ``measure INPUT [--rois ROIS.json] [--json]``: FMI, FDI and MMP on ROIs of a render, an image
  sequence or any video;
- ``validate SCENE``, ``schema``, ``plot SCENE``: check a scene file, print the scene JSON
  Schema, draw a scene's timing diagram;
- ``study p2020 [-o DIR]``: the seed paper's validation study.

The CLI only parses arguments and calls the library; every error the library raises on purpose
(:class:`~flickervideo.errors.FlickerVideoError`) is printed as one line naming what is wrong,
with exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from . import __version__
from ._progress import Progress
from .errors import FlickerVideoError

__all__ = ["main"]


def _floats(text: str) -> tuple[float, ...]:
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}"
        ) from None


def _build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="flickervideo",
        description="Exact rolling-shutter videos of PWM and AC lights, and P2020 flicker metrics.",
    )
    p.add_argument("--version", action="version", version=f"flickervideo {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    study = sub.add_parser("study", help="reproduce a study (the seed paper's validation study)")
    study_sub = study.add_subparsers(dest="study", required=True, metavar="STUDY")
    s = study_sub.add_parser(
        "p2020",
        help="the seed paper's P2020 validation study (Table 2, Figs. 3-13)",
        description="Run the seed paper's validation study: PWM lights over a grid of "
        "frequencies, duty cycles and exposures; FMI, FDI and MMP (three references) per "
        "configuration, for the finite video and phase-averaged. Writes results.csv, the "
        "figures and summary.md.",
    )
    s.add_argument(
        "-o",
        "--output",
        default="outputs/p2020",
        metavar="DIR",
        help="output folder (default: outputs/p2020)",
    )
    s.add_argument(
        "--frequencies",
        type=_floats,
        default=(70.0, 89.0, 241.0, 415.0),
        metavar="HZ,...",
        help="PWM frequencies (default: 70,89,241,415)",
    )
    s.add_argument(
        "--duty-cycles",
        type=_floats,
        default=(0.1, 0.5, 0.9),
        metavar="D,...",
        help="duty cycles as fractions (default: 0.1,0.5,0.9)",
    )
    s.add_argument(
        "--exposures-ms",
        type=_floats,
        default=(5.0, 11.0),
        metavar="MS,...",
        help="exposure times (default: 5,11)",
    )
    s.add_argument("--edge", default="rc", help="edge shape: step, linear or rc (default: rc)")
    s.add_argument("--hlc", type=float, default=0.001, help="half-load cycle (default: 0.001)")
    s.add_argument("--offset", type=float, default=0.25, help="off level, au (default: 0.25)")
    s.add_argument(
        "--contrast",
        type=float,
        default=0.5,
        help="on level minus off level, au (default: 0.5; on level 0.75)",
    )
    s.add_argument("--phase-deg", type=float, default=0.0, help="light phase (default: 0)")
    s.add_argument("--fps", type=float, default=30.0, help="frame rate (default: 30)")
    s.add_argument("--frames", type=int, default=300, help="frames per series (default: 300)")
    s.add_argument("--threshold", type=float, default=0.1, help="FDI threshold (default: 0.1)")
    s.add_argument("--delta", type=float, default=0.1, help="MMP delta (default: 0.1)")
    s.add_argument("--sensitivity", type=float, default=1.0, help="pixel scale (default: 1)")
    s.add_argument(
        "--full-well-au",
        type=float,
        default=math.inf,
        help="pixel clip level in au (default: none)",
    )
    s.add_argument(
        "--overwrite",
        action="store_true",
        help="replace DIR even if it holds something other than a study",
    )
    s.add_argument("-q", "--quiet", action="store_true", help="no progress output")
    s.set_defaults(func=_cmd_study_p2020)

    r = sub.add_parser(
        "render",
        help="render a scene to EXR frames and video",
        description="Render a scene: every row of every frame integrated exactly over its own "
        "rolling-shutter exposure. Writes DIR/frames/NNNNNN.exr, DIR/video.mp4 (and "
        "video_lossless.mkv with --format mkv), run.json, rois.json and groundtruth.csv.",
    )
    r.add_argument(
        "scene",
        nargs="?",
        default=None,
        metavar="SCENE",
        help="scene file (default: the packaged scenes/p2020_chart.yaml)",
    )
    r.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="DIR",
        help="output folder (default: outputs/<scene name>)",
    )
    r.add_argument(
        "--format",
        default=None,
        metavar="FMT,...",
        help="what to write: exr, mp4, mkv (default: the scene's output.formats)",
    )
    r.add_argument(
        "--frames", type=int, default=None, metavar="N", help="render only the first N frames"
    )
    r.add_argument(
        "--overwrite",
        action="store_true",
        help="replace DIR even if it holds something other than a render",
    )
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=_cmd_render)

    m = sub.add_parser(
        "measure",
        help="measure FMI, FDI and MMP on ROIs of frames or a video",
        description="Measure the P2020 flicker metrics on ROIs: of a render folder (its EXR "
        "frames and rois.json), an EXR/PNG/TIFF sequence (a folder or a glob pattern) or a "
        "video file (MP4, MKV, AVI, ...). The ROI signal of a frame is its mean.",
    )
    m.add_argument("input", metavar="INPUT", help="render folder, image folder/pattern or video")
    m.add_argument(
        "--rois",
        default=None,
        metavar="ROIS.json",
        help="ROI file (default: INPUT/rois.json of a render folder)",
    )
    m.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="DIR",
        help="output folder (default: outputs/measure/<input name>)",
    )
    m.add_argument(
        "--channel",
        default=None,
        help="channel: Y (default; BT.601 luma of colour video), R, G, B, or an EXR channel name",
    )
    m.add_argument(
        "--start-frame", type=int, default=None, metavar="N", help="first frame measured"
    )
    m.add_argument(
        "--reference-off-frames",
        type=_frame_range,
        default=None,
        metavar="A:B",
        help="X_ref,off = each ROI's mean over frames A..B-1",
    )
    m.add_argument(
        "--reference-on-frames",
        type=_frame_range,
        default=None,
        metavar="A:B",
        help="X_ref,on = each ROI's mean over frames A..B-1",
    )
    m.add_argument(
        "--reference-off-roi", default=None, metavar="NAME", help="X_ref,off = the mean of ROI NAME"
    )
    m.add_argument(
        "--reference-on-roi",
        default=None,
        metavar="NAME",
        help="X_ref,on = the mean of ROI NAME (default: the segment mean)",
    )
    m.add_argument("--threshold", type=float, default=None, help="FDI threshold (default 0.1)")
    m.add_argument("--delta", type=float, default=None, help="MMP delta (default 0.1)")
    m.add_argument(
        "--saturation-level",
        type=float,
        default=None,
        help="pixel value at which an ROI counts as saturated (default: the code "
        "maximum of integer input)",
    )
    m.add_argument("--json", action="store_true", help="print the metrics as JSON on stdout")
    m.add_argument(
        "--overwrite",
        action="store_true",
        help="replace DIR even if it holds something other than a measurement",
    )
    m.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    m.set_defaults(func=_cmd_measure)

    v = sub.add_parser(
        "validate",
        help="check a scene file",
        description="Check a scene file; print a summary, or the first error "
        "with its line and key path.",
    )
    v.add_argument("scene", metavar="SCENE")
    v.set_defaults(func=_cmd_validate)

    sc = sub.add_parser("schema", help="print the scene file's JSON Schema")
    sc.set_defaults(func=_cmd_schema)

    pl = sub.add_parser(
        "plot",
        help="draw a scene's timing diagram (PNG)",
        description="Draw each light's waveform over the first frames with the "
        "exposure windows of a selection of rows.",
    )
    pl.add_argument("scene", metavar="SCENE")
    pl.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="FILE.png",
        help="default: outputs/<scene name>_timing.png",
    )
    pl.add_argument("--frames", type=int, default=3, help="frame periods shown (default 3)")
    pl.add_argument("--lights", default=None, metavar="NAME,...", help="lights to draw")
    pl.add_argument("--rows", type=int, default=9, help="rows whose windows are drawn")
    pl.set_defaults(func=_cmd_plot)
    return p


def _frame_range(text: str) -> tuple[int, int]:
    try:
        a, b = (int(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected A:B (frames A..B-1), got {text!r}") from None
    if not 0 <= a < b:
        raise argparse.ArgumentTypeError(f"expected A:B with 0 <= A < B, got {text!r}")
    return a, b


def _cmd_render(args: argparse.Namespace) -> int:
    from .render import render
    from .scene import load_scene

    scene = load_scene(args.scene)
    if args.frames is not None:
        from .scene.load import with_frames

        scene = with_frames(scene, args.frames)
    out = Path(args.output) if args.output else Path("outputs") / scene.name
    fmts = None if args.format is None else [f.strip() for f in args.format.split(",") if f]
    with Progress(
        scene.camera.frames, label=f"render {scene.name}", unit="frame", enabled=not args.quiet
    ) as bar:
        try:
            res = render(
                scene,
                out,
                formats=fmts,
                overwrite=args.overwrite,
                progress=bar.update,
                command=args.command_line,
            )
        except KeyboardInterrupt:
            print(
                f"\nflickervideo: render interrupted; nothing was written to {out} (an earlier "
                "render there is unchanged)",
                file=sys.stderr,
            )
            return 130
    print(f"wrote {res.folder}/ ({', '.join(res.files)})")
    return 0


def _cmd_measure(args: argparse.Namespace) -> int:
    from .measure import measure, open_measurement, write_measure_report

    overrides = {
        "start_frame": args.start_frame,
        "reference_off_frames": args.reference_off_frames,
        "reference_on_frames": args.reference_on_frames,
        "reference_off_roi": args.reference_off_roi,
        "reference_on_roi": args.reference_on_roi,
        "threshold": args.threshold,
        "delta": args.delta,
        "saturation_level": args.saturation_level,
    }
    src, rois, opts = open_measurement(
        args.input, rois_path=args.rois, channel=args.channel, overrides=overrides
    )
    name = Path(args.input.rstrip("/")).name or "input"
    for ch in "*?[":
        name = name.replace(ch, "_")
    out = Path(args.output) if args.output else Path("outputs") / "measure" / name
    total = src.n_frames or 0
    with Progress(
        total, label=f"measure {name}", unit="frame", enabled=not (args.quiet or args.json)
    ) as bar:
        result = measure(src, rois, opts, progress=bar.update)
    write_measure_report(result, src, out, overwrite=args.overwrite, command=args.command_line)
    if args.json:
        print(
            json.dumps(
                {
                    "rois": result.rois,
                    "references": {
                        "x_ref_off": result.source["x_ref_off"],
                        "x_ref_on": result.source["x_ref_on"],
                    },
                    "notes": result.notes,
                },
                indent=2,
            )
        )
    else:
        _print_table(result.rois)
        for note in result.notes:
            print(f"note: {note}")
        print(f"wrote {out}/ (timeseries.csv, metrics.json, timeseries.png, metrics.png, rois.png)")
    return 0


def _print_table(rois: list[dict[str, object]]) -> None:
    def f(v: object) -> str:
        return "-" if v is None else f"{v:.3f}" if isinstance(v, float) else str(v)

    width = max([len(str(r["name"])) for r in rois] + [4])
    print(f"{'ROI':{width}s}  {'FMI':>6s} {'FDI':>6s} {'MMP':>6s}  saturated")
    for r in rois:
        print(
            f"{r['name']!s:{width}s}  {f(r['fmi']):>6s} {f(r['fdi']):>6s} {f(r['mmp']):>6s}  "
            f"{f(r['saturated'])}"
        )


def _cmd_validate(args: argparse.Namespace) -> int:
    from .scene import load_scene

    scene = load_scene(args.scene)
    cam = scene.camera
    print(
        f"{args.scene}: valid scene {scene.name!r}: {cam.width}x{cam.height}, {cam.frames} "
        f"frames at {cam.fps:g} fps, exposure {cam.exposure_ms:g} ms, line time "
        f"{cam.line_time_us:.4g} us; {len(scene.lights)} lights, {len(scene.rois)} ROIs"
    )
    return 0


def _cmd_schema(args: argparse.Namespace) -> int:
    from .scene import json_schema

    print(json.dumps(json_schema(), indent=2))
    return 0


def _cmd_plot(args: argparse.Namespace) -> int:
    from .report import timing_diagram
    from .scene import load_scene

    scene = load_scene(args.scene)
    lights = None if args.lights is None else [n for n in args.lights.split(",") if n]
    fig = timing_diagram(scene, frames=args.frames, lights=lights, rows=args.rows)
    out = Path(args.output) if args.output else Path("outputs") / f"{scene.name}_timing.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.partial.png")
    try:
        fig.savefig(tmp, dpi=110)
        tmp.replace(out)
    finally:
        tmp.unlink(missing_ok=True)
    print(f"wrote {out}")
    return 0


def _cmd_study_p2020(args: argparse.Namespace) -> int:
    from .study import P2020Config, run_p2020_study, write_p2020_report
    from .study.report import planned_files

    cfg = P2020Config(
        frequencies_hz=args.frequencies,
        duty_cycles=args.duty_cycles,
        exposures_ms=args.exposures_ms,
        edge=args.edge,
        hlc=args.hlc,
        offset=args.offset,
        contrast=args.contrast,
        phase_deg=args.phase_deg,
        fps=args.fps,
        frames=args.frames,
        threshold=args.threshold,
        delta=args.delta,
        sensitivity=args.sensitivity,
        full_well_au=args.full_well_au,
    )
    n = len(cfg.frequencies_hz) * len(cfg.duty_cycles) * len(cfg.exposures_ms)
    with Progress(n, label="study p2020", unit="config", enabled=not args.quiet) as bar:
        study = run_p2020_study(cfg, progress=bar.update)
    n_files = planned_files(study)
    with Progress(n_files, label="writing report", unit="file", enabled=not args.quiet) as bar:
        out = write_p2020_report(study, args.output, overwrite=args.overwrite, progress=bar.update)
    print(f"wrote {out}/ (results.csv, summary.md, figures)")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = _build_parser()
    args = parser.parse_args(argv)
    args.command_line = ["flickervideo", *(sys.argv[1:] if argv is None else argv)]
    try:
        return int(args.func(args))
    except FlickerVideoError as exc:
        print(f"flickervideo: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("flickervideo: interrupted; no partial output was kept", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into a pager or head that closed early
        sys.stderr.close()
        return 141


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
