"""Option types and options that several commands share."""

from __future__ import annotations

import argparse

__all__ = [
    "add_engine",
    "add_metric",
    "add_output",
    "add_overwrite",
    "add_quiet",
    "floats",
    "frame_range",
    "interrupt_status",
    "interrupted_by",
    "names",
]


def floats(text: str) -> tuple[float, ...]:
    """``70,89`` as (70.0, 89.0)."""
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated numbers, got {text!r}"
        ) from None


def names(text: str) -> list[str]:
    """``a, b`` as ["a", "b"]."""
    return [n.strip() for n in text.split(",") if n.strip()]


def frame_range(text: str) -> tuple[int, int]:
    """``A:B`` as (A, B), frames A..B-1."""
    try:
        a, b = (int(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected A:B (frames A..B-1), got {text!r}") from None
    if not 0 <= a < b:
        raise argparse.ArgumentTypeError(f"expected A:B with 0 <= A < B, got {text!r}")
    return a, b


def add_output(p: argparse.ArgumentParser, default: str | None, help_default: str) -> None:
    """``-o/--output DIR``."""
    p.add_argument(
        "-o",
        "--output",
        default=default,
        metavar="DIR",
        help=f"output folder (default: {help_default})",
    )


def add_engine(p: argparse.ArgumentParser, what: str, *, scheduler_note: str = "") -> None:
    """``--workers``, ``--scheduler`` and ``--resume`` of a chunked run (``what``: "sweep")."""
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="worker processes of a local Dask cluster (default: the number of cores; 1: run "
        "in this process)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="send the chunks to an existing Dask scheduler (tcp://HOST:PORT) instead"
        + scheduler_note,
    )
    p.add_argument("--resume", action="store_true", help=f"continue a killed {what}")


def add_overwrite(p: argparse.ArgumentParser, what: str) -> None:
    """``--overwrite``."""
    p.add_argument(
        "--overwrite",
        action="store_true",
        help=f"replace DIR even if it holds something other than {what}",
    )


def add_metric(p: argparse.ArgumentParser, where: str) -> None:
    """``--metric MODULE:FUNCTION`` (repeatable): a further metric of the registry or a plug-in."""
    p.add_argument(
        "--metric",
        action="append",
        default=[],
        metavar="MODULE:FUNCTION",
        help=f"a further metric, {where}: a registered name, a module importable from here or "
        "a .py file, and its function fn(x, ctx); repeat for more",
    )


def add_quiet(p: argparse.ArgumentParser, what: str = "no progress bar") -> None:
    """``-q/--quiet``."""
    p.add_argument("-q", "--quiet", action="store_true", help=what)


def interrupted_by(exc: BaseException) -> str:
    """`` by SIGTERM`` for a run a signal stopped (``""`` for Ctrl-C or an unknown cause)."""
    name = getattr(exc, "name", None)
    return f" by {name}" if name and name != "SIGINT" else ""


def interrupt_status(exc: BaseException) -> int:
    """The exit status of a run that ``exc`` stopped: 128 + the signal's number (130: Ctrl-C)."""
    return int(getattr(exc, "exit_status", 130))
