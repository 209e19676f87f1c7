"""Numeric tables in CSV files: the one reader of waveform, spectrum, QE and filter curves.

Exports :func:`read_number_rows`. A row is a line of comma-separated numbers; ``#`` starts a
comment (a whole line or the rest of one); blank lines are skipped; a first content row that
is not numeric is a header. Every refusal names the file and the line, and what was expected,
never the line's content (the file may be anything a scene names).
"""

from __future__ import annotations

import csv
import math
import os

from ._files import MAX_TEXT_FILE_BYTES, read_text, show_path
from .errors import ParameterError

__all__ = ["read_number_rows"]

_WORDS = {1: "one", 2: "two", 3: "three", 4: "four"}


def read_number_rows(
    path: str | os.PathLike[str],
    *,
    what: str,
    columns: tuple[str, ...],
    extra: bool = False,
    increasing: str | None = None,
) -> list[tuple[int, tuple[float, ...]]]:
    """Read the numeric rows of a CSV file.

    Parameters
    ----------
    path : path-like
        The file.
    what : str
        What the file holds, for messages (``"waveform"``, ``"spectral radiance"``).
    columns : tuple of str
        The names of the columns read, in order (``("time_s", "level")``).
    extra : bool
        Allow (and ignore) more cells than ``columns`` in a row.
    increasing : str, optional
        The first column must increase strictly; the name it has in messages.

    Returns
    -------
    list of (line number, values)
        The rows, 1-based line numbers, values finite floats (one per column).

    Raises
    ------
    InputError
        When the file cannot be read (not a regular file, larger than 16 MiB:
        :func:`~flickervideo._files.read_text`) or is not UTF-8 text.
    ParameterError
        ``"{path}, line {n}: ..."`` for a row with too few (or, unless ``extra``, too many)
        cells, a cell that is not a number, a value that is not finite, or a first column that
        does not increase.
    """
    name = show_path(path)
    text = read_text(path, what=f"{what} CSV", limit=MAX_TEXT_FILE_BYTES)
    lines = (line.split("#", 1)[0] for line in text.split("\n"))
    try:
        rows = list(csv.reader(lines))
    except csv.Error as exc:  # its wording quotes no content: "line contains NUL"
        raise ParameterError(f"{name}: the {what} CSV cannot be parsed: {exc}") from None
    names = ", ".join(columns)
    count = _WORDS.get(len(columns), str(len(columns)))
    out: list[tuple[int, tuple[float, ...]]] = []
    seen_content = False
    for lineno, row in enumerate(rows, start=1):
        cells = [c.strip() for c in row]
        while cells and cells[-1] == "":
            cells.pop()
        if not cells:
            continue
        first, seen_content = not seen_content, True
        if first and not all(_is_number(c) for c in cells):
            continue  # a header row
        if len(cells) < len(columns) or (len(cells) > len(columns) and not extra):
            raise ParameterError(
                f"{name}, line {lineno}: expected {count} columns ({names}), got {len(cells)}"
            )
        if not all(_is_number(c) for c in cells[: len(columns)]):
            raise ParameterError(f"{name}, line {lineno}: {' and '.join(columns)} must be numbers")
        values = tuple(float(c) for c in cells[: len(columns)])
        if not all(math.isfinite(v) for v in values):
            raise ParameterError(f"{name}, line {lineno}: values must be finite")
        if increasing and out and values[0] <= out[-1][1][0]:
            raise ParameterError(
                f"{name}, line {lineno}: {increasing} must be strictly increasing, got "
                f"{values[0]!r} after {out[-1][1][0]!r}"
            )
        out.append((lineno, values))
    return out


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True
