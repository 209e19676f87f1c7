"""Frames to measure: render folders, EXR and image sequences, and camera videos, one at a time.

Exports :func:`open_frames` (the kinds and extensions are named in
:mod:`~flickervideo.io.formats`). Whatever made the frames, the measure command sees (R, C)
float64 arrays of one channel, in frame order, one in memory at a time
(:class:`~flickervideo.io.frame_source.FrameSource`).

What a path can be, and the kind of source it gives:

- ``"render"``: an output folder of ``flickervideo render``, holding ``frames/NNNNNN.exr``
  (and ``run.json``);
- ``"exr-sequence"``: a folder of ``.exr`` files, a glob pattern matching them
  (``"shots/img_*.exr"``), or a single ``.exr`` file;
- ``"image-sequence"``: the same for ``.png`` or ``.tif``/``.tiff`` files (8 or 16 bits, grey or
  colour, read with OpenCV);
- ``"video"``: a single video file (``.mp4``, ``.mkv``, ``.avi``, ``.mov``, ``.webm``), decoded
  with PyAV.

A sequence is in natural order of its file names (``frame2`` before ``frame10``). A folder holds
one kind of frame file; hidden files (a leading dot) and side files (``.json``, ``.yaml``,
``.yml``, ``.txt``, ``.md``, ``.csv``, ``.log``) are ignored, anything else is refused.

Channels. EXR: the stored float values of a channel, by default ``"Y"``, else the only channel,
else ``"G"``. Colour images and videos: code values (not normalised) of the plane ``"R"``, ``"G"``
or ``"B"``, or by default ``"Y"``, the BT.601 luma exactly as OpenCV's
``cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)`` computes it on the decoded frame (rounded to the
frame's integer type). Grey images and videos: the grey code value, channel ``"Y"``.
"""

from __future__ import annotations

import glob
import os
import re
from pathlib import Path
from typing import Any

from ..errors import InputError
from .formats import SEQUENCE_EXTENSIONS, VIDEO_EXTENSIONS
from .frame_source import FrameSource
from .sequence import SequenceSource
from .video_reader import VideoSource

__all__ = ["open_frames"]

_FAMILY = {".exr": "EXR", ".png": "PNG", ".tif": "TIFF", ".tiff": "TIFF"}
_SIDE_FILES = frozenset({".json", ".yaml", ".yml", ".txt", ".md", ".csv", ".log"})

PathLike = str | os.PathLike[str]


def _natural_key(text: str) -> tuple[tuple[Any, ...], str]:
    parts = re.split(r"(\d+)", text)
    return tuple(int(p) if i % 2 else p.casefold() for i, p in enumerate(parts)), text


def _family_of(files: list[Path], where: Path) -> str:
    families = {_FAMILY[f.suffix.lower()] for f in files}
    if len(families) > 1:
        found = ", ".join(sorted({f.suffix for f in files}))
        raise InputError(
            f"{where}: mixes frame files of different kinds ({found}); a sequence holds one kind"
        )
    return families.pop()


def _scan_folder(folder: Path) -> list[Path]:
    files, other = [], []
    for entry in folder.iterdir():
        if entry.name.startswith(".") or not entry.is_file():
            continue
        suffix = entry.suffix.lower()
        if suffix in _FAMILY:
            files.append(entry)
        elif suffix not in _SIDE_FILES:
            other.append(entry.name)
    if other:
        listed = ", ".join(sorted(other)[:5]) + (", ..." if len(other) > 5 else "")
        raise InputError(
            f"{folder}: holds files that are not frames ({listed}); supported frame files: "
            f"{', '.join(SEQUENCE_EXTENSIONS)} (a video is opened by its own file name)"
        )
    if not files:
        raise InputError(
            f"{folder}: no frames (no {', '.join(SEQUENCE_EXTENSIONS)} files in the folder)"
        )
    return sorted(files, key=lambda p: _natural_key(p.name))


def open_frames(path: PathLike, *, channel: str | None = None) -> FrameSource:
    """Open frames to measure: a render folder, a sequence of EXR/PNG/TIFF files, or a video.

    Parameters
    ----------
    path : path-like
        A render folder, a folder of frame files, a glob pattern (``"shots/img_*.png"``), a
        single frame file or a video file (see the module docstring).
    channel : str, optional
        The channel to read; the default is ``"Y"`` (for EXR: ``"Y"``, else the only channel,
        else ``"G"``).

    Returns
    -------
    FrameSource
        Iterate over it for (R, C) float64 frames; ``frame(k)`` reads one.

    Raises
    ------
    InputError
        When the path does not exist or matches nothing, a folder has no frames or files of
        several or unsupported kinds, a file cannot be decoded, or a frame differs in size from
        the first (the message names the file, or the frame index of a video). Frames after the
        first are checked as they are read.
    ParameterError
        For a channel the frames do not have (the message lists those they have).
    """
    given = Path(path)
    text = os.fspath(path)
    if given.is_dir():
        if (given / "frames").is_dir():
            return SequenceSource(
                "render", given, _exr_only(_scan_folder(given / "frames")), channel
            )
        if (given / "run.json").is_file() and not any(
            p.suffix.lower() in _FAMILY for p in given.iterdir()
        ):
            videos = sorted(p.name for p in given.iterdir() if p.suffix.lower() in VIDEO_EXTENSIONS)
            hint = f"; open one of its videos instead: {', '.join(videos)}" if videos else ""
            raise InputError(f"{given}: render folder without frames/ (no EXR frames){hint}")
        files = _scan_folder(given)
        return _sequence(given, files, channel)
    if given.is_file():
        suffix = given.suffix.lower()
        if suffix in VIDEO_EXTENSIONS:
            return VideoSource(given, channel)
        if suffix in _FAMILY:
            return _sequence(given, [given], channel)
        raise InputError(
            f"{given}: unsupported file type {given.suffix!r}; frames are "
            f"{', '.join(SEQUENCE_EXTENSIONS)} files, videos {', '.join(VIDEO_EXTENSIONS)}"
        )
    if glob.has_magic(text):
        matched = [Path(p) for p in glob.glob(text) if Path(p).is_file()]
        if not matched:
            raise InputError(f"{text}: no files match the pattern")
        bad = sorted(p.name for p in matched if p.suffix.lower() not in _FAMILY)
        if bad:
            raise InputError(
                f"{text}: matches files that are not frames ({', '.join(bad[:5])}); a pattern "
                f"must match {', '.join(SEQUENCE_EXTENSIONS)} files"
            )
        files = sorted(matched, key=lambda p: _natural_key(str(p)))
        return _sequence(given, files, channel)
    raise InputError(f"{given}: no such file or folder")


def _exr_only(files: list[Path]) -> list[Path]:
    bad = [f.name for f in files if f.suffix.lower() != ".exr"]
    if bad:
        raise InputError(
            f"{files[0].parent}: a render's frames are EXR files, found {', '.join(bad[:5])}"
        )
    return files


def _sequence(where: Path, files: list[Path], channel: str | None) -> FrameSource:
    family = _family_of(files, where)
    kind = "exr-sequence" if family == "EXR" else "image-sequence"
    return SequenceSource(kind, where, files, channel)
