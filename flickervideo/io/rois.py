"""ROI files: the JSON that ``measure`` reads and a render writes (``rois.json``).

Exports :func:`read_rois`, :func:`read_roi_notes` and :data:`ROI_DEFAULT_KEYS`. The file is
either a JSON list of ROIs,
``[{"name": "led", "x": 10, "y": 20, "width": 30, "height": 40}, ...]`` (integer pixels, the
region ``frame[y:y+height, x:x+width]``), or an object ``{"rois": [...], ...}`` whose other keys
are measurement defaults a render records for its scene: ``start_frame``,
``reference_off_frames`` / ``reference_on_frames`` ([A, B]), ``reference_off_roi`` /
``reference_on_roi`` (ROI names), ``threshold``, ``delta``.

Only a regular UTF-8 file of at most :data:`MAX_ROI_FILE_BYTES` is read (not a FIFO or a
device), nested at most :data:`MAX_ROI_DEPTH` deep; anything else is refused with the file's
name and what is allowed, never with its content.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

from .._files import MAX_TEXT_FILE_BYTES, read_text, show_path
from ..errors import InputError, ParameterError
from ..metrics.roi import ROI

__all__ = ["MAX_ROI_DEPTH", "MAX_ROI_FILE_BYTES", "ROI_DEFAULT_KEYS", "read_roi_notes", "read_rois"]

#: The largest ROI file read, bytes (16 MiB: some 100,000 ROIs).
MAX_ROI_FILE_BYTES = MAX_TEXT_FILE_BYTES
#: The deepest nesting of lists and objects an ROI file may have (it needs 3: {"rois": [{}]}).
MAX_ROI_DEPTH = 32
_BRACKETS = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]')

#: Measurement defaults an ROI file may carry beside its ROIs.
ROI_DEFAULT_KEYS = (
    "start_frame",
    "reference_off_frames",
    "reference_on_frames",
    "reference_off_roi",
    "reference_on_roi",
    "threshold",
    "delta",
)
_IGNORED = ("source", "scene", "notes")  # read by read_roi_notes, not defaults


def read_rois(path: str | os.PathLike[str]) -> tuple[tuple[ROI, ...], dict[str, Any]]:
    """Read an ROI file.

    Returns
    -------
    rois : tuple of ROI
    defaults : dict
        The measurement defaults found in the file (only the keys it has).

    Raises
    ------
    InputError
        When the file is missing, not JSON, or not of the documented form; the message names
        the file and the ROI (by index and name).
    """
    p = Path(show_path(path))
    data = _load(path)
    defaults: dict[str, Any] = {}
    if isinstance(data, dict):
        unknown = [k for k in data if k not in ("rois", *ROI_DEFAULT_KEYS, *_IGNORED)]
        if unknown:
            raise InputError(
                f"{p}: unknown key {unknown[0]!r} (valid: rois, {', '.join(ROI_DEFAULT_KEYS)})"
            )
        if "rois" not in data:
            raise InputError(f"{p}: an ROI file object needs a 'rois' list")
        defaults = {k: data[k] for k in ROI_DEFAULT_KEYS if k in data and data[k] is not None}
        data = data["rois"]
    if not isinstance(data, list):
        raise InputError(f"{p}: expected a JSON list of ROIs, got {type(data).__name__}")
    rois = []
    for i, entry in enumerate(data):
        label = f"ROI {i}" + (f" ({entry.get('name')!r})" if isinstance(entry, dict) else "")
        if not isinstance(entry, dict):
            raise InputError(f"{p}: {label} must be an object with name, x, y, width, height")
        missing = [k for k in ("name", "x", "y", "width", "height") if k not in entry]
        if missing:
            raise InputError(f"{p}: {label} lacks {', '.join(missing)}")
        extra = [k for k in entry if k not in ("name", "x", "y", "width", "height", "light")]
        if extra:
            raise InputError(f"{p}: {label} has unknown key {extra[0]!r}")
        try:
            rois.append(ROI(**entry))
        except ParameterError as exc:
            raise InputError(f"{p}: {label}: {exc}") from None
    return tuple(rois), defaults


def _depth(text: str) -> int:
    """The deepest nesting of lists and objects in JSON text (brackets in strings skipped)."""
    depth = deepest = 0
    for m in _BRACKETS.finditer(text):
        c = m.group()
        if c in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif c in "]}":
            depth -= 1
    return deepest


def _load(path: str | os.PathLike[str]) -> Any:
    """The JSON of an ROI file, read safely (module docstring)."""
    text = read_text(path, what="ROI file", limit=MAX_ROI_FILE_BYTES, missing="ROI file not found")
    shown = show_path(path)
    if _depth(text) > MAX_ROI_DEPTH:
        raise InputError(
            f"{shown}: the ROI file nests lists or objects more than {MAX_ROI_DEPTH} deep; an "
            "ROI file is a list of ROI objects, or an object with a 'rois' list"
        )
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{shown}:{exc.lineno}: not valid JSON: {exc.msg}") from None
    except RecursionError:  # the depth check above should make this unreachable
        raise InputError(f"{shown}: the ROI file nests too deeply") from None


def read_roi_notes(path: str | os.PathLike[str]) -> list[str]:
    """The ``notes`` of an ROI file (a render's ``rois.json``); [] for a file without any.

    Call it on a file :func:`read_rois` has read: a file it cannot read gives [].
    """
    try:
        data = _load(path)
    except InputError:
        return []
    notes = data.get("notes") if isinstance(data, dict) else None
    if not isinstance(notes, list):
        return []
    return [str(n) for n in notes]
