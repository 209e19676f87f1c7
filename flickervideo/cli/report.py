"""``flickervideo report DIR [-o FILE]``: one HTML page of an output folder, any kind."""

from __future__ import annotations

import argparse

from .._progress import Progress

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "an HTML page of a render, measure, sweep, study or dataset folder"
DESCRIPTION = (
    "Write one self-contained HTML page (inline CSS, JS and figures; the video referenced beside "
    "it) of a render folder (the video with its ROIs and frame stepping, the exact truth beside "
    "what measure reads back, series, timing diagram, banding view), a measure, sweep or study "
    "output, or a dataset (its index linked to its renders' pages, its metric maps). Open it in "
    "any browser, offline."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "folder", metavar="DIR", help="a render, measure, sweep, study or dataset output folder"
    )
    p.add_argument(
        "-o", "--output", default=None, metavar="FILE", help="the page (default: DIR/report.html)"
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Write the page; print its path."""
    from pathlib import Path

    from ..report.html import folder_kind, write_report

    folder = Path(args.folder)
    kind = folder_kind(folder)
    frames = 0
    if kind == "render":
        from ..report.html.sources import read_json

        frames = 2 * int(read_json(folder / "run.json").get("timing", {}).get("frames") or 0)
    with Progress(
        frames, label=f"report {folder.name}", unit="frame", enabled=not args.quiet and frames > 0
    ) as bar:
        page = write_report(folder, out=args.output, progress=bar.update)
    print(f"wrote {page}")
    return 0
