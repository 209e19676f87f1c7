"""``flickervideo plot SCENE [-o FILE.png]``: draw a scene's timing diagram."""

from __future__ import annotations

import argparse
from pathlib import Path

from ._args import names

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "draw a scene's timing diagram (PNG)"
DESCRIPTION = (
    "Draw each light's waveform over the first frames with the exposure windows of a selection "
    "of rows."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument("scene", metavar="SCENE")
    p.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="FILE.png",
        help="default: outputs/<scene name>_timing.png",
    )
    p.add_argument("--frames", type=int, default=3, help="frame periods shown (default 3)")
    p.add_argument("--lights", type=names, default=None, metavar="NAME,...", help="lights to draw")
    p.add_argument("--rows", type=int, default=9, help="rows whose windows are drawn")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Draw and write the PNG."""
    from ..io.atomic import atomic_path
    from ..report import timing_diagram
    from ..scene import load_scene

    scene = load_scene(args.scene)
    fig = timing_diagram(scene, frames=args.frames, lights=args.lights, rows=args.rows)
    out = Path(args.output) if args.output else Path("outputs") / f"{scene.name}_timing.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    print(f"wrote {out}")
    return 0
