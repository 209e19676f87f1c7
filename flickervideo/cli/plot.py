"""``flickervideo plot SCENE [-o FILE.png]``: draw a scene's timing diagram."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._args import names

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "draw a scene's timing diagram (PNG)"
DESCRIPTION = (
    "Draw each light's waveform over a few frames with the exposure windows (every exposure of "
    "an HDR sensor) of a selection of rows. It starts at the scene's first measured frame "
    "(measure.start_frame), where its lights flicker, unless --start-ms says otherwise."
)


def rows(text: str) -> int | tuple[int, ...]:
    """``9`` (a count of rows, spread from top to bottom) or ``0,540,1079`` (those rows)."""
    try:
        if "," not in text:
            return int(text)
        return tuple(int(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a number of rows N or the rows R1,R2,..., got {text!r}"
        ) from None


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "scene", metavar="SCENE", help="scene file, or a shipped scene's name (flickervideo scenes)"
    )
    p.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="FILE.png",
        help="default: outputs/<scene name>_timing.png",
    )
    p.add_argument("--frames", type=int, default=3, help="frame periods shown (default 3)")
    p.add_argument(
        "--start-ms",
        type=float,
        default=None,
        metavar="T",
        help="start with the first frame whose exposure starts at or after T ms, on the "
        "scene's time axis (default: the first measured frame, measure.start_frame)",
    )
    p.add_argument(
        "--lights",
        type=names,
        default=None,
        metavar="NAME,...",
        help="the lights to draw, by name, and 'background' (default: the first few; the "
        "title says how many of how many)",
    )
    p.add_argument(
        "--rows",
        type=rows,
        default=9,
        metavar="N|R1,R2,...",
        help="the rows whose exposure windows are drawn: a number of rows spread from the top "
        "to the bottom (default 9), or the rows themselves, e.g. 0,540,1079",
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Draw and write the PNG."""
    from ..io.atomic import atomic_path
    from ..report import timing_diagram
    from ..scene import load_scene

    scene = load_scene(args.scene)
    fig = timing_diagram(
        scene, frames=args.frames, lights=args.lights, rows=args.rows, start_ms=args.start_ms
    )
    out = Path(args.output) if args.output else Path("outputs") / f"{scene.name}_timing.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    print(f"wrote {out}")
    return 0
