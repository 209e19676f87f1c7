"""``flickervideo schema [--sweep | --dataset]``: print the scene (sweep, dataset) file's schema."""

from __future__ import annotations

import argparse
import json

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "print the scene (or sweep, or dataset) file's JSON Schema"
DESCRIPTION = (
    "Print the JSON Schema (draft 2020-12) of scene files, or with --sweep of sweep files, or "
    "with --dataset of dataset files, for editors and checkers."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    which = p.add_mutually_exclusive_group()
    which.add_argument("--sweep", action="store_true", help="the sweep file's schema instead")
    which.add_argument("--dataset", action="store_true", help="the dataset file's schema instead")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the schema."""
    if args.dataset:
        from ..dataset import dataset_schema

        print(json.dumps(dataset_schema(), indent=2))
        return 0
    if args.sweep:
        from ..sweep import sweep_schema

        print(json.dumps(sweep_schema(), indent=2))
        return 0
    from ..scene import json_schema

    print(json.dumps(json_schema(), indent=2))
    return 0
