"""``flickervideo report DIR [-o FILE]``: one HTML page of an output folder, any kind."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from .._progress import Progress

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "an HTML page of a render, measure, sweep, study or dataset folder"
DESCRIPTION = (
    "Write one self-contained HTML page (inline CSS, JS and figures; the video referenced beside "
    "it) of a render folder (the video with its ROIs and frame stepping, the exact truth beside "
    "what measure reads back, series, timing diagram, banding view), a measure, sweep or study "
    "output, or a dataset (its index linked to its renders' pages, its metric maps; --renders "
    "makes those pages first). Open it in any browser, offline."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "folder", metavar="DIR", help="a render, measure, sweep, study or dataset output folder"
    )
    p.add_argument(
        "-o", "--output", default=None, metavar="FILE", help="the page (default: DIR/report.html)"
    )
    p.add_argument(
        "--renders",
        action="store_true",
        help="of a dataset folder: first the page of each of its renders (renders/<id>/"
        "report.html), then the dataset's, linked to them",
    )
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Write the page (``--renders``: its dataset's render pages first); print its path."""
    from ..report.html import write_report

    folder = Path(args.folder)
    with _Phases(f"report {folder.name}", enabled=not args.quiet) as phases:
        if args.renders:
            _render_pages(folder, phases)
        page = write_report(folder, out=args.output, progress=phases)
    print(f"wrote {page}")
    return 0


def _render_pages(folder: Path, phases: _Phases) -> None:
    """``--renders``: the page of every render of the dataset in ``folder``, one line of progress.

    Each page is written whole (a failure stops here, with the pages before it kept); the
    dataset's page is made after them, so that it links to every one.
    """
    from ..errors import ParameterError
    from ..report.html import folder_kind, write_report
    from ..report.html.dataset import render_folders

    kind = folder_kind(folder)
    if kind != "dataset":
        raise ParameterError(
            f"--renders makes the pages of a dataset's renders; {folder} is a {kind} folder "
            "(leave --renders out)"
        )
    renders = render_folders(folder)
    done = phases("render pages", len(renders), "page")
    for render in renders:
        write_report(render)
        done()


class _Phases:
    """One progress line per pass of the page's work, each with its own label and count.

    Called as ``phases(label, total, unit)`` at the start of a pass: ends the previous line and
    starts one (shown at once, at 0, so that a slow first item does not look like a stall).
    """

    def __init__(self, label: str, *, enabled: bool) -> None:
        self.label = label
        self.enabled = enabled
        self._bar: Progress | None = None

    def __call__(self, label: str, total: int, unit: str) -> Callable[[], None]:
        self.close()
        bar = Progress(
            total, label=f"{self.label}: {label}", unit=unit, enabled=self.enabled and total > 0
        )
        bar.update(0)
        self._bar = bar
        return bar.update

    def close(self) -> None:
        """End the current line."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> _Phases:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
