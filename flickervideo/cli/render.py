"""``flickervideo render [SCENE] [-o DIR] [--format exr,mp4,mkv] [--frames N]``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .._progress import Progress
from ..io.writers import WRITERS
from ._args import (
    add_metric,
    add_output,
    add_overwrite,
    add_quiet,
    interrupt_status,
    interrupted_by,
    names,
)

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "render a scene to EXR frames and video"
DESCRIPTION = (
    "Render a scene: every row of every frame integrated exactly over its own rolling-shutter "
    "exposure. Writes DIR/frames/NNNNNN.exr, DIR/video.mp4 (and video_lossless.mkv with "
    "--format mkv), run.json, rois.json and groundtruth.csv."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "scene",
        nargs="?",
        default=None,
        metavar="SCENE",
        help="scene file, or a shipped scene's name (flickervideo scenes lists them; default: "
        "p2020_chart)",
    )
    add_output(p, None, "outputs/<scene name>")
    p.add_argument(
        "--format",
        type=names,
        default=None,
        metavar="FMT,...",
        help=f"what to write: {', '.join(WRITERS)} (default: the scene's output.formats)",
    )
    p.add_argument(
        "--frames",
        type=int,
        default=None,
        metavar="N",
        help="render N frames instead of the scene's: the first N, or more than it has (the "
        "video goes on); the measurement stretches are kept where they fit, and what changed "
        "is said on stderr and in run.json's notes",
    )
    add_metric(p, "on each ROI's exact series, in run.json's ground truth")
    p.add_argument(
        "--threads",
        type=int,
        default=None,
        metavar="N",
        help="threads that make and write the frames (default: every core); the files are "
        "the same whatever N is",
    )
    add_overwrite(p, "a render")
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Render; print the folder and its files."""
    from ..render import render
    from ..scene import load_scene, with_frames

    scene = load_scene(args.scene)
    if args.frames is not None:
        scene = with_frames(scene, args.frames)
        for note in scene.notes:
            print(f"flickervideo: note: {note}", file=sys.stderr)
    out = Path(args.output) if args.output else Path("outputs") / scene.name
    label = f"render {scene.name}"
    with Progress(scene.camera.frames, label=label, unit="frame", enabled=not args.quiet) as bar:
        try:
            res = render(
                scene,
                out,
                formats=args.format,
                overwrite=args.overwrite,
                progress=bar.update,
                command=args.command_line,
                metrics=args.metric,
                threads=args.threads,
            )
        except KeyboardInterrupt as exc:
            print(
                f"\nflickervideo: render interrupted{interrupted_by(exc)}; nothing was written to "
                f"{out} (an earlier render there is unchanged)",
                file=sys.stderr,
            )
            return interrupt_status(exc)
    print(f"wrote {res.folder}/ ({', '.join(res.files)})")
    return 0
