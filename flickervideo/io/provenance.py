"""Provenance records: what made an output, with which software, when.

Exports :func:`provenance` and :func:`write_json`. Every output folder carries such a record
(Pyxel's habit of copying the configuration next to the results), so a result can be traced
and reproduced.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__

__all__ = ["provenance", "write_json"]

_PACKAGES = (
    "numpy",
    "OpenEXR",
    "av",
    "opencv-contrib-python-headless",
    "colour-science",
    "scikit-image",
    "matplotlib",
    "PyYAML",
)


def provenance(*, command: list[str] | None = None) -> dict[str, Any]:
    """Return the record of the software and the invocation behind an output.

    Parameters
    ----------
    command : list of str, optional
        The command line; default ``sys.argv``.
    """
    versions = {"flickervideo": __version__, "python": platform.python_version()}
    for name in _PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return {
        "software": versions,
        "platform": platform.platform(),
        "command": list(sys.argv if command is None else command),
        "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
    }


def _plain(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else str(v)  # JSON has no inf / NaN
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


def write_json(path: str | os.PathLike[str], data: Any) -> None:
    """Write ``data`` as indented JSON (numpy values converted; inf and NaN as strings)."""
    Path(path).write_text(json.dumps(_plain(data), indent=2) + "\n", encoding="utf-8")
