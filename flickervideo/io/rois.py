"""ROI files: the JSON that ``measure`` reads and a render writes (``rois.json``).

Exports :func:`read_rois`, :func:`read_roi_notes` and :data:`ROI_DEFAULT_KEYS`. The file is
either a JSON list of ROIs,
``[{"name": "led", "x": 10, "y": 20, "width": 30, "height": 40}, ...]`` (integer pixels, the
region ``frame[y:y+height, x:x+width]``), or an object ``{"rois": [...], ...}`` whose other keys
are measurement defaults a render records for its scene: ``start_frame``,
``reference_off_frames`` / ``reference_on_frames`` ([A, B]), ``reference_off_roi`` /
``reference_on_roi`` (ROI names), ``threshold``, ``delta``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from ..errors import InputError, ParameterError
from ..metrics.roi import ROI

__all__ = ["ROI_DEFAULT_KEYS", "read_roi_notes", "read_rois"]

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
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{p}: ROI file not found") from None
    except OSError as exc:
        raise InputError(f"{p}: cannot read the ROI file: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{p}:{exc.lineno}: not valid JSON: {exc.msg}") from None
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


def read_roi_notes(path: str | os.PathLike[str]) -> list[str]:
    """The ``notes`` of an ROI file (a render's ``rois.json``); [] for a file without any.

    Call it on a file :func:`read_rois` has read: a file it cannot read gives [].
    """
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    notes = data.get("notes") if isinstance(data, dict) else None
    if not isinstance(notes, list):
        return []
    return [str(n) for n in notes]
