"""Output folders that appear whole or not at all.

Exports :func:`output_folder`. The work is written into a hidden temporary folder beside the
target; only when it completes is the target replaced by it (two renames on one file system).
A failed or interrupted run removes its temporary folder and leaves the target as it was.
A target that holds something other than an earlier output of the same kind (recognised by its
marker file) is refused unless ``overwrite`` is set, so a mistyped ``-o`` cannot wipe a folder.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ..errors import InputError
from .atomic import temporary_name

__all__ = ["check_target", "output_folder", "publish"]


def check_target(target: Path, *, marker: str, overwrite: bool = False) -> None:
    """Refuse an output folder that cannot be (re)placed: a file, or a folder of something else.

    Raises
    ------
    InputError
        When ``target`` is a file, or a non-empty folder without ``marker`` and ``overwrite`` is
        False, or its parent cannot be created.
    """
    if target.exists() and not target.is_dir():
        raise InputError(f"{target}: exists and is not a folder; choose another output folder")
    if target.is_dir() and not overwrite:
        entries = list(target.iterdir())
        if entries and not (target / marker).is_file():
            raise InputError(
                f"{target}: folder holds other files (no {marker} of an earlier run); "
                "pass --overwrite to replace it, or choose another output folder"
            )
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{target.parent}: cannot create the output folder: {exc}") from None


def publish(tmp: Path, target: Path) -> None:
    """Move the finished folder ``tmp`` into place at ``target`` (an earlier one is replaced)."""
    old = None
    if target.exists():
        old = temporary_name(target, kind="old")
        os.replace(target, old)
    os.replace(tmp, target)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


@contextmanager
def output_folder(
    path: str | os.PathLike[str], *, marker: str, overwrite: bool = False
) -> Iterator[Path]:
    """Yield a temporary folder to write into; on success it becomes ``path``.

    Parameters
    ----------
    path : path-like
        The output folder to create or replace.
    marker : str
        File name that every output of this kind holds (``study.json``, ``run.json``); an
        existing folder with it is an earlier output and is replaced without asking.
    overwrite : bool
        Replace an existing, non-empty folder even without the marker.

    Raises
    ------
    InputError
        When ``path`` is a file, or a non-empty folder of something else and ``overwrite`` is
        False, or cannot be created.
    """
    target = Path(path)
    check_target(target, marker=marker, overwrite=overwrite)
    tmp = temporary_name(target)
    tmp.mkdir()
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    publish(tmp, target)
