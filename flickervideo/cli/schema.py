"""``flickervideo schema``: print the scene file's JSON Schema (for editors)."""

from __future__ import annotations

import argparse
import json

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "print the scene file's JSON Schema"
DESCRIPTION = "Print the JSON Schema (draft 2020-12) of scene files, for editors and checkers."


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options (none)."""
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the schema."""
    from ..scene import json_schema

    print(json.dumps(json_schema(), indent=2))
    return 0
