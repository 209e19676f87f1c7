"""The ``flickervideo`` command: one module per sub-command, each a thin layer over the library.

Contract: parse, call the library, print; no maths. Every error the library raises on purpose
(:class:`~flickervideo.errors.FlickerVideoError`) is printed as one line naming what is wrong,
with exit status 2. Only the chosen command's module builds its options (and imports what they
need), so ``--help`` and ``--version`` stay instant.

Commands: ``render`` (:mod:`~flickervideo.cli.render`), ``measure``
(:mod:`~flickervideo.cli.measure`), ``validate``, ``schema``, ``plot``, ``study``, ``sweep``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from .._version import __version__
from ..errors import FlickerVideoError

__all__ = ["COMMANDS", "main"]

#: The sub-commands, in the order ``--help`` lists them; each is the module of that name.
COMMANDS = (
    "render",
    "measure",
    "report",
    "validate",
    "schema",
    "plot",
    "study",
    "sweep",
    "dataset",
    "scenes",
)


def _parser(selected: str | None) -> argparse.ArgumentParser:
    """The parser; only the ``selected`` command gets its options."""
    p = argparse.ArgumentParser(
        prog="flickervideo",
        description="Exact rolling-shutter videos of PWM and AC lights, and P2020 flicker metrics.",
    )
    p.add_argument("--version", action="version", version=f"flickervideo {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f".{name}", __name__)
        sp = sub.add_parser(name, help=module.HELP, description=module.DESCRIPTION)
        if name == selected:
            module.add_arguments(sp)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    args_in = list(sys.argv[1:] if argv is None else argv)
    selected = next((a for a in args_in if not a.startswith("-")), None)
    parser = _parser(selected if selected in COMMANDS else None)
    args = parser.parse_args(args_in)
    args.command_line = ["flickervideo", *args_in]
    try:
        return int(args.run(args))
    except FlickerVideoError as exc:
        print(f"flickervideo: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("flickervideo: interrupted; no partial output was kept", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into a pager or head that closed early
        sys.stderr.close()
        return 141
