"""``flickervideo schema [--sweep]``: print the scene (or sweep) file's JSON Schema."""

from __future__ import annotations

import argparse
import json

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "print the scene (or sweep) file's JSON Schema"
DESCRIPTION = (
    "Print the JSON Schema (draft 2020-12) of scene files, or with --sweep of sweep files, for "
    "editors and checkers."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument("--sweep", action="store_true", help="the sweep file's schema instead")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the schema."""
    if args.sweep:
        from ..sweep import sweep_schema

        print(json.dumps(sweep_schema(), indent=2))
        return 0
    from ..scene import json_schema

    print(json.dumps(json_schema(), indent=2))
    return 0
