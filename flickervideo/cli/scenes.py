"""``flickervideo scenes``: list the shipped scenes, sweeps and datasets, one line each.

Each line is the kind (``scene``, ``sweep``, ``dataset``), the name, which the commands of that
kind take in place of a file (``render``, ``validate`` and ``plot`` a scene's, ``sweep`` and
``validate`` a sweep's, ``dataset`` and ``validate`` a dataset's), and the first sentence of the
file's comment (of a long one, what comes before its first colon).
"""

from __future__ import annotations

import argparse
import re

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "list the shipped scenes, sweeps and datasets"
DESCRIPTION = (
    "List the scenes, sweeps and datasets shipped with the package, one line each: the kind, "
    "the name, which render, plot, sweep, dataset and validate take in place of a file, and the "
    "first sentence of the file's comment."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Print the kinds, names and descriptions: the scenes, then the sweeps, then the datasets."""
    from ..campaign.load import SHIPPED as DATASETS
    from ..scene import shipped_scenes
    from ..scene.shipped import shipped_files
    from ..sweep.load import SHIPPED as SWEEPS

    listed = [
        *(("scene", s) for s in shipped_scenes()),
        *(("sweep", s) for s in shipped_files(SWEEPS)),
        *(("dataset", s) for s in shipped_files(DATASETS)),
    ]
    width = max((len(s.name) for _, s in listed), default=0)
    for kind, s in listed:
        print(f"{kind:7s}  {s.name:{width}s}  {_short(s.description)}".rstrip())
    return 0


def _short(text: str, limit: int = 100) -> str:
    """A description that fits a line: a long first sentence up to its first ``:`` or ``;``.

    The shipped sweeps and datasets open with a sentence that goes on to list their grid
    (300 characters); what comes before the list names them.
    """
    if len(text) <= limit:
        return text
    head = re.split(r"[:;]\s", text, maxsplit=1)[0]
    return head if len(head) <= limit else head[: limit - 3].rstrip() + "..."
