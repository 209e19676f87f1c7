"""``flickervideo validate FILE``: check a scene, sweep or campaign file; a summary or an error."""

from __future__ import annotations

import argparse

from ..errors import InputError

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "check a scene, sweep or campaign (dataset) file"
DESCRIPTION = (
    "Check a scene file, a sweep file (one with axes: or sample:) or a campaign file, which "
    "dataset takes (one with scene: and axes: or sample:; every configuration is checked in "
    "its own scene); print a summary, or the first error with its line and key path. FILE may "
    "be the name of a shipped scene, sweep or campaign (flickervideo scenes lists them)."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "scene", metavar="FILE", help="scene, sweep or campaign file, or a shipped one's name"
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Load the scene or sweep; print what it is."""
    from pathlib import Path

    from ..scene import load_scene, shipped_scene

    if Path(args.scene).exists():
        kind = _file_kind(args.scene)
        if kind == "sweep":
            return _validate_sweep(args.scene)
        if kind == "campaign":
            return _validate_campaign(args.scene)
    elif shipped_scene(args.scene) is None and Path(args.scene).parent == Path("."):
        if _shipped_sweep(args.scene):
            return _validate_sweep(args.scene)  # shipped sweeps are found by name
        if _shipped_campaign(args.scene):
            return _validate_campaign(args.scene)
        raise _not_found(args.scene)
    scene = load_scene(args.scene)
    cam = scene.camera
    print(
        f"{args.scene}: valid scene {scene.name!r}: {cam.width}x{cam.height}, {cam.frames} "
        f"frames at {cam.fps:g} fps, exposure {cam.exposure_ms:g} ms, line time "
        f"{cam.line_time_us:.4g} us; {len(scene.lights)} lights, {len(scene.rois)} ROIs"
    )
    return 0


def _not_found(name: str) -> InputError:
    """The error for a name that is no file, shipped scene or shipped sweep: the nearest one."""
    from pathlib import Path

    from .._checks import nearest
    from ..scene import shipped_scenes
    from ..sweep.load import SHIPPED

    scenes = [s.name for s in shipped_scenes()]
    sweeps = sorted(p.stem for p in SHIPPED.glob("*.yaml"))
    hint = nearest(Path(name).name.removesuffix(".yaml"), scenes + sweeps)
    what = "shipped scene" if hint in scenes else "shipped sweep"
    tail = f"; did you mean the {what} {hint!r}?" if hint else ""
    return InputError(
        f"{name}: scene file not found, nor a shipped scene or sweep of that name{tail} "
        f"(`flickervideo scenes` lists the shipped scenes; shipped sweeps: {', '.join(sweeps)})"
    )


def _shipped_sweep(name: str) -> bool:
    """Whether ``name`` names a shipped sweep (``lfm_map``)."""
    from ..sweep.load import shipped_sweep

    return shipped_sweep(name).is_file()


def _shipped_campaign(name: str) -> bool:
    """Whether ``name`` names a shipped campaign (dataset: ``led_patch``)."""
    from ..campaign.load import shipped_campaign

    return shipped_campaign(name).is_file()


def _file_kind(path: str) -> str | None:
    """``"sweep"``, ``"campaign"`` (a mapping with ``axes`` or ``sample``, and ``scene``) or None.

    Asked as the loaders read (never blocking on a FIFO, nor failing on a hostile file: such a
    file is a scene, whose loader then says what is wrong with it).
    """
    from pathlib import Path

    from ..campaign.load import is_campaign_file
    from ..config.yaml import read_yaml
    from ..errors import FlickerVideoError

    try:
        data, _ = read_yaml(Path(path), what="sweep")
    except FlickerVideoError:
        return None
    if not isinstance(data, dict) or not ("axes" in data or "sample" in data):
        return None
    return "campaign" if is_campaign_file(data) else "sweep"


def _validate_campaign(path: str) -> int:
    from ..campaign import CHECK_ALL, load_campaign

    plan = load_campaign(path)
    given = plan.campaign.scene
    scene = f"scene {given!r}" if isinstance(given, str) else "its inline scene"
    checked = "each checked" if plan.n <= CHECK_ALL else "pairs of axes checked"
    metrics = f"; metrics {', '.join(plan.metrics)}" if plan.metrics else ""
    print(
        f"{path}: valid campaign {plan.name!r}: {plan.space.n} renders of {scene} "
        f"({plan.space.kind} over {', '.join(plan.space.paths)}; {checked}), formats "
        f"{', '.join(plan.formats)}{metrics}"
    )
    return 0


def _validate_sweep(path: str) -> int:
    """A shipped sweep (a campaign file) by name, or a file of the old sweep form (refused)."""
    from ..sweep.campaign import load_campaign_sweep

    sweep = load_campaign_sweep(path)
    plan = sweep.plan
    metrics = f"; metrics {', '.join(plan.metrics)}" if plan.metrics else ""
    scene = plan.scene.get("name", plan.scene_name)
    print(
        f"{path}: valid sweep {sweep.name!r}: {plan.n} configurations of the scene "
        f"{scene!r} ({plan.space.kind} over {', '.join(plan.space.paths)}), "
        f"evaluated {sweep.path_note}{metrics}"
    )
    return 0
