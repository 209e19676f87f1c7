"""What each command's output folder holds, so that an earlier one can be told from anything else.

Exports :class:`OutputKind`. A folder is an earlier output of a kind, replaced without
``--overwrite``, when its record (``run.json``, ``metrics.json``, ``study.json``,
``sweep.json``) is a regular file holding a JSON object written by flickervideo (its
``software`` names flickervideo) of that kind (``"kind": "flickervideo render"``, ...), and
when it holds nothing but what the command writes there (and what ``flickervideo report``
adds: ``report.html``, with its temporary and lock files). A folder with anything else, a
symbolic link included, is refused unless ``--overwrite`` is given.
"""

from __future__ import annotations

import json
import os
import re
import stat
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["OutputKind"]

#: A record larger than this is not read (no record of the tool is near it).
_MAX_RECORD = 64 * 2**20
#: The temporary and lock names beside a file the tool writes (``atomic_path``, locks).
_HIDDEN = r"\.(?:{0})\.(?:partial-[0-9a-f]{{8}}(?:\.[A-Za-z0-9]{{1,16}})?|lock)"


def _is(path: Path, kind: int) -> bool:
    try:
        return stat.S_IFMT(os.lstat(path).st_mode) == kind
    except OSError:
        return False


@dataclass(frozen=True)
class OutputKind:
    """The output folder of one command.

    Parameters
    ----------
    name : str
        What it is called in messages (``"render"``).
    marker : str
        Its record (``"run.json"``).
    kind : str, optional
        The record's ``"kind"`` (``"flickervideo render"``); ``None``: the record has none of
        its own, and ``keys`` say what it must hold.
    keys : tuple of str
        Keys the record must have.
    files : tuple of str
        Regular expressions of the files at the top of the folder (full match).
    folders : mapping of str to str
        Sub-folder name -> regular expression of the files it holds.
    """

    name: str
    marker: str
    kind: str | None = None
    keys: tuple[str, ...] = ()
    files: tuple[str, ...] = ()
    folders: Mapping[str, str] = field(default_factory=dict)

    def _file_pattern(self) -> re.Pattern[str]:
        names = "|".join((re.escape(self.marker), *self.files))
        return re.compile(f"(?:{names})|{_HIDDEN.format(names)}")

    def _record_is_ours(self, path: Path) -> bool:
        try:
            if os.lstat(path).st_size > _MAX_RECORD:
                return False
            rec: Any = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return False
        if not isinstance(rec, dict) or not isinstance(rec.get("software"), dict):
            return False
        if not isinstance(rec["software"].get("flickervideo"), str):
            return False
        if self.kind is not None and rec.get("kind") != self.kind:
            return False
        return all(k in rec for k in self.keys)

    def _strangers(self, folder: Path) -> list[str]:
        """The entries of ``folder`` the command does not write there."""
        top = self._file_pattern()
        out = []
        for entry in sorted(os.listdir(folder)):
            p = folder / entry
            if entry in self.folders and _is(p, stat.S_IFDIR):
                inner = re.compile(self.folders[entry])
                for sub in sorted(os.listdir(p)):
                    if not (inner.fullmatch(sub) and _is(p / sub, stat.S_IFREG)):
                        out.append(f"{entry}/{sub}")
            elif not (top.fullmatch(entry) and _is(p, stat.S_IFREG)):
                out.append(entry)
        return out

    def reason(self, folder: Path) -> str | None:
        """Why the non-empty ``folder`` is not an earlier output of this kind; ``None``: it is."""
        record = folder / self.marker
        if not _is(record, stat.S_IFREG):
            return f"folder holds other files (no {self.marker} of an earlier {self.name})"
        if not self._record_is_ours(record):
            return (
                f"folder holds other files (its {self.marker} is not the record of a "
                f"flickervideo {self.name})"
            )
        try:
            strangers = self._strangers(folder)
        except OSError as exc:
            return f"folder cannot be read ({exc.strerror})"
        if strangers:
            listed = ", ".join(strangers[:3]) + (", ..." if len(strangers) > 3 else "")
            return f"folder holds other files than an earlier {self.name} ({listed})"
        return None
