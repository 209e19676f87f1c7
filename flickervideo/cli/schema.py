"""``flickervideo schema [--sweep | --campaign | --dataset]``: print a file form's JSON Schema.

``--dataset`` and ``--sweep`` are ``--campaign``: dataset and sweep files are campaign files.
``--engine`` prints the batched engine's input form (the old sweep form, read internally).
"""

from __future__ import annotations

import argparse
import json

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "print the scene (or campaign) file's JSON Schema"
DESCRIPTION = (
    "Print the JSON Schema (draft 2020-12) of scene files, or with --campaign of campaign "
    "files (which sweep and dataset take; --sweep and --dataset are the same), for editors and "
    "checkers; --engine prints the old sweep form, the batched engine's input."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    which = p.add_mutually_exclusive_group()
    which.add_argument(
        "--campaign", action="store_true", help="the campaign (sweep, dataset) file's schema"
    )
    which.add_argument("--sweep", action="store_true", help="the same as --campaign")
    which.add_argument("--dataset", action="store_true", help="the same as --campaign")
    which.add_argument(
        "--engine", action="store_true", help="the old sweep form (the batched engine's input)"
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the schema."""
    if args.campaign or args.dataset or args.sweep:
        from ..campaign import campaign_schema

        print(json.dumps(campaign_schema(), indent=2))
        return 0
    if args.engine:
        from ..sweep import sweep_schema

        print(json.dumps(sweep_schema(), indent=2))
        return 0
    from ..scene import json_schema

    print(json.dumps(json_schema(), indent=2))
    return 0
