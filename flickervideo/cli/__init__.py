"""The ``flickervideo`` command: one module per sub-command, each a thin layer over the library.

Contract: parse, call the library, print; no maths. Every error the library raises on purpose
(:class:`~flickervideo.errors.FlickerVideoError`) is printed as one line naming what is wrong,
with exit status 2. Only the chosen command's module builds its options (and imports what they
need), so ``--help`` and ``--version`` stay instant.

Commands: ``render`` (:mod:`~flickervideo.cli.render`), ``measure``
(:mod:`~flickervideo.cli.measure`), ``validate``, ``schema``, ``plot``, ``study``, ``sweep``,
``dataset``, ``report``, ``scenes``.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import sys
from collections.abc import Sequence

from .._version import __version__
from ..errors import FlickerVideoError

__all__ = ["COMMANDS", "main"]

#: The options that name files a command reads (a ``--metric`` plug-in: its ``.py`` file).
_INPUTS = ("scene", "input", "rois", "sweep", "dataset", "metric")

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
    """Run the command line; return the exit status.

    SIGINT, SIGTERM and SIGHUP stop a command as Ctrl-C does (its partial outputs removed),
    with the shell's status for that signal (130, 143, 129); a full disk is one line naming
    what could not be written.
    """
    from ..io.interrupts import handle_signals

    if getattr(sys.stdout, "errors", None) == "strict" and hasattr(sys.stdout, "reconfigure"):
        sys.stdout.reconfigure(errors="surrogateescape")  # paths that are not UTF-8, as given
    args_in = list(sys.argv[1:] if argv is None else argv)
    selected = next((a for a in args_in if not a.startswith("-")), None)
    parser = _parser(selected if selected in COMMANDS else None)
    args = parser.parse_args(args_in)
    args.command_line = ["flickervideo", *args_in]
    try:
        with handle_signals(), _protect_inputs(args):
            return int(args.run(args))
    except FlickerVideoError as exc:
        print(f"flickervideo: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        name = getattr(exc, "name", "SIGINT")
        print(f"flickervideo: interrupted ({name}); no partial output was kept", file=sys.stderr)
        return int(getattr(exc, "exit_status", 130))
    except BrokenPipeError:  # output piped into a pager or head that closed early
        sys.stderr.close()
        return 141
    except OSError as exc:
        message = _no_space(exc)
        if message is None:
            raise
        print(f"flickervideo: error: {message}", file=sys.stderr)
        return 2


def _protect_inputs(args: argparse.Namespace) -> contextlib.AbstractContextManager[None]:
    """No output of the command may replace a file it was given to read (:data:`_INPUTS`)."""
    from ..io.outdir import protect

    given: list[str] = []
    for dest in _INPUTS:
        value = getattr(args, dest, None)
        for v in value if isinstance(value, list) else [value]:
            if isinstance(v, str):
                given.append(v.rsplit(":", 1)[0] if dest == "metric" else v)
    return protect(p for p in given if os.path.isfile(p))


def _no_space(exc: OSError) -> str | None:
    """The one line for a full disk that no output folder turned into an error of its own."""
    from ..io.outdir import no_space

    full = no_space(exc)
    if full is None:
        return None
    where = f"{exc.filename}: " if exc.filename else ""
    return f"{where}not written: {full}"
