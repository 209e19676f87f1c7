"""``flickervideo schema [--sweep | --campaign | --dataset]``: print a file form's JSON Schema.

``--dataset`` is ``--campaign`` (a dataset file is a campaign file).
"""

from __future__ import annotations

import argparse
import json

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "print the scene (or sweep, or campaign) file's JSON Schema"
DESCRIPTION = (
    "Print the JSON Schema (draft 2020-12) of scene files, or with --sweep of sweep files, or "
    "with --campaign of campaign files (which dataset takes; --dataset is the same), for "
    "editors and checkers."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    which = p.add_mutually_exclusive_group()
    which.add_argument("--sweep", action="store_true", help="the sweep file's schema instead")
    which.add_argument(
        "--campaign", action="store_true", help="the campaign (dataset) file's schema instead"
    )
    which.add_argument("--dataset", action="store_true", help="the same as --campaign")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the schema."""
    if args.campaign or args.dataset:
        from ..campaign import campaign_schema

        print(json.dumps(campaign_schema(), indent=2))
        return 0
    if args.sweep:
        from ..sweep import sweep_schema

        print(json.dumps(sweep_schema(), indent=2))
        return 0
    from ..scene import json_schema

    print(json.dumps(json_schema(), indent=2))
    return 0
