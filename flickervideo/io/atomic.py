"""Files and folders that appear whole or not at all: a hidden temporary name, then a rename.

Exports :func:`temporary_name` and :func:`atomic_path`. Work is written under a hidden name beside
the target (``.<name>.partial-XXXXXXXX<suffix>``, the suffix kept so that libraries choosing a
format by extension still do) and moved into place with :func:`os.replace`, which is atomic on
one file system; a failure removes the temporary file and leaves the target as it was.
"""

from __future__ import annotations

import contextlib
import os
import uuid
from collections.abc import Iterator
from pathlib import Path

__all__ = ["atomic_path", "temporary_name"]


def temporary_name(target: str | os.PathLike[str], *, kind: str = "partial") -> Path:
    """A new hidden name beside ``target``: ``.<name>.<kind>-XXXXXXXX<suffix>``."""
    t = Path(target)
    return t.parent / f".{t.name}.{kind}-{uuid.uuid4().hex[:8]}{t.suffix}"


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path to write ``target`` to; on success it replaces ``target``.

    An exception inside the block removes the temporary file and is raised again.
    """
    final = Path(target)
    tmp = temporary_name(final)
    try:
        yield tmp
        os.replace(tmp, final)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)
        raise
