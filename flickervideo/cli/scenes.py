"""``flickervideo scenes``: list the shipped scenes, one line each (name and description)."""

from __future__ import annotations

import argparse

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "list the shipped scenes"
DESCRIPTION = (
    "List the scenes shipped with the package, one line each: the name, which render, validate "
    "and plot take in place of a scene file, and the first sentence of the file's comment."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the names and descriptions."""
    from ..scene import shipped_scenes

    scenes = shipped_scenes()
    width = max((len(s.name) for s in scenes), default=0)
    for s in scenes:
        print(f"{s.name:{width}s}  {s.description}".rstrip())
    return 0
