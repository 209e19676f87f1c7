"""``flickervideo validate SCENE``: check a scene file; print a summary or the first error."""

from __future__ import annotations

import argparse

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "check a scene file"
DESCRIPTION = "Check a scene file; print a summary, or the first error with its line and key path."


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument("scene", metavar="SCENE")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Load the scene; print what it is."""
    from ..scene import load_scene

    scene = load_scene(args.scene)
    cam = scene.camera
    print(
        f"{args.scene}: valid scene {scene.name!r}: {cam.width}x{cam.height}, {cam.frames} "
        f"frames at {cam.fps:g} fps, exposure {cam.exposure_ms:g} ms, line time "
        f"{cam.line_time_us:.4g} us; {len(scene.lights)} lights, {len(scene.rois)} ROIs"
    )
    return 0
