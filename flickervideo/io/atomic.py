"""Files and folders that appear whole or not at all: a hidden temporary name, then a rename.

Exports :func:`hidden_name`, :func:`hidden_pattern`, :func:`temporary_name`, :func:`name_max`
and :func:`atomic_path`. Work is written under a hidden name beside the target
(``.<name>.partial-XXXXXXXX<suffix>``, the suffix kept so that libraries choosing a format by
extension still do) and moved into place with :func:`os.replace`, which is atomic on one file
system; a failure removes the temporary file and leaves the target as it was.

A hidden name is never longer than the file system allows (``NAME_MAX``, 255 bytes on most):
when ``.<name>.<kind>...`` would be, or when the name is not valid UTF-8 (some of the libraries
that write the files take only UTF-8 paths), it becomes ``.<start of name>~<hash>.<kind>...``,
the hash (8 hex digits of the name's SHA-1) keeping names of different targets apart. The same
target always gets the same hidden stem, so a later run finds what an earlier one left
(:func:`hidden_pattern`).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import re
import uuid
from collections.abc import Iterator
from pathlib import Path

__all__ = ["atomic_path", "hidden_name", "hidden_pattern", "name_max", "temporary_name"]

#: The longest suffix kept on a hidden name (bytes); a longer one is left off.
_MAX_SUFFIX = 16
_UNIQUE = 8  # hex digits of the unique part


def name_max(folder: str | os.PathLike[str]) -> int:
    """The longest file name (bytes) on the file system of ``folder`` (or its nearest ancestor)."""
    p = Path(os.path.abspath(folder))
    for q in (p, *p.parents):
        try:
            return int(os.pathconf(q, "PC_NAME_MAX"))
        except (OSError, ValueError):
            continue
    return 255


def _utf8(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _stem(target: Path, tail_bytes: int) -> str:
    """``.<name>``, or ``.<start>~<hash>`` when that with a tail of ``tail_bytes`` is too long."""
    name = target.name
    head = "." + name
    limit = name_max(target.parent)
    if _utf8(name) and len(os.fsencode(head)) + tail_bytes <= limit:
        return head
    digest = hashlib.sha1(os.fsencode(name)).hexdigest()[:8]
    room = max(limit - tail_bytes - 2 - len(digest), 0)
    start = os.fsencode(name)[:room].decode("utf-8", "ignore")
    return f".{start}~{digest}"


def _suffix(target: Path) -> str:
    s = target.suffix
    return s if _utf8(s) and len(s.encode()) <= _MAX_SUFFIX else ""


def hidden_name(target: str | os.PathLike[str], kind: str, *, unique: bool = True) -> Path:
    """A hidden name beside ``target``: ``.<name>.<kind>-XXXXXXXX<suffix>`` (shortened to fit).

    Parameters
    ----------
    target : path-like
        The file or folder the name belongs to.
    kind : str
        What the name is for: ``"partial"`` (work in progress), ``"old"`` (an earlier output
        being replaced), ``"lock"``, ``"sweep-partial"``.
    unique : bool
        Add 8 random hex digits and the target's suffix (a new name each call); without them
        the name is the same for every call (``.<name>.lock``).
    """
    t = Path(target)
    tail = f".{kind}-{uuid.uuid4().hex[:_UNIQUE]}{_suffix(t)}" if unique else f".{kind}"
    return t.parent / (_stem(t, len(tail.encode())) + tail)


def hidden_pattern(target: str | os.PathLike[str], kinds: tuple[str, ...]) -> re.Pattern[str]:
    """The names :func:`hidden_name` gives ``target`` (``unique=True``) for any of ``kinds``."""
    t = Path(target)
    suffix = _suffix(t)
    alternatives = []
    for kind in kinds:
        tail_bytes = len(f".{kind}-{'0' * _UNIQUE}{suffix}".encode())
        stem = _stem(t, tail_bytes)
        alternatives.append(
            f"{re.escape(stem)}\\.{re.escape(kind)}-[0-9a-f]{{{_UNIQUE}}}{re.escape(suffix)}"
        )
    return re.compile("(?:" + "|".join(alternatives) + ")\\Z")


def temporary_name(target: str | os.PathLike[str], *, kind: str = "partial") -> Path:
    """A new hidden name beside ``target``: ``.<name>.<kind>-XXXXXXXX<suffix>``."""
    return hidden_name(target, kind)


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
