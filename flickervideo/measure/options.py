"""How to measure: the options of ``measure``, and the ROIs and defaults an input brings.

Exports :class:`MeasureOptions`, :func:`open_measurement`, :func:`rois_beside`, and
:func:`merge_options` and :func:`check_reference_rois`, the rules it merges and checks by. A render
folder brings its own ``rois.json``, which carries its scene's measurement defaults, and so does
a video a render wrote, by the ``rois.json`` beside it; explicit options override them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._checks import check_non_negative
from ..errors import InputError, ParameterError
from ..io.frames import open_frames
from ..io.rois import read_rois
from ..metrics.roi import ROI, check_rois
from .encoding import DEFAULT_LINEARIZE, MeasuredSource, render_record

__all__ = [
    "MeasureOptions",
    "check_frames",
    "check_reference_rois",
    "merge_options",
    "open_measurement",
    "rois_beside",
]


@dataclass(frozen=True, kw_only=True)
class MeasureOptions:
    """How to measure.

    Parameters
    ----------
    start_frame : int
        Frames before it are not measured (they may still serve as references).
    reference_off_frames, reference_on_frames : (A, B), optional
        X_ref,off / X_ref,on of each ROI = its mean over frames A .. B-1.
    reference_off_roi, reference_on_roi : str, optional
        X_ref,off / X_ref,on = the mean of that ROI over the measured frames (a reference patch).
    threshold, delta : float
        FDI Weber threshold and MMP tolerance.
    saturation_level : float, optional
        A frame saturates an ROI when a pixel reaches it; default the code maximum of integer
        inputs (255, 65535), none for float (EXR) input.
    allow_truncated : bool
        Measure a video whose stream ends before its container says (a file cut short) on the
        frames there are, with a note and ``truncated`` in the source record, instead of
        refusing it (:class:`~flickervideo.io.video_reader.TruncatedVideo`).
    """

    start_frame: int = 0
    reference_off_frames: tuple[int, int] | None = None
    reference_on_frames: tuple[int, int] | None = None
    reference_off_roi: str | None = None
    reference_on_roi: str | None = None
    threshold: float = 0.1
    delta: float = 0.1
    saturation_level: float | None = None
    allow_truncated: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.allow_truncated, bool):
            raise ParameterError(
                f"allow_truncated must be True or False, got {self.allow_truncated!r}"
            )
        if not isinstance(self.start_frame, int) or self.start_frame < 0:
            raise ParameterError(f"start_frame must be an integer >= 0, got {self.start_frame!r}")
        for name in ("reference_off_frames", "reference_on_frames"):
            v = getattr(self, name)
            if v is not None:
                if len(v) != 2 or not all(isinstance(i, int) for i in v) or not 0 <= v[0] < v[1]:
                    raise ParameterError(f"{name} must be A:B with 0 <= A < B, got {v!r}")
                object.__setattr__(self, name, (int(v[0]), int(v[1])))
        for kind in ("off", "on"):
            if (
                getattr(self, f"reference_{kind}_frames") is not None
                and getattr(self, f"reference_{kind}_roi") is not None
            ):
                raise ParameterError(
                    f"give either reference_{kind}_frames or reference_{kind}_roi, not both"
                )
        object.__setattr__(self, "threshold", check_non_negative("threshold", self.threshold))
        object.__setattr__(self, "delta", check_non_negative("delta", self.delta))
        if self.saturation_level is not None:
            lv = float(self.saturation_level)
            if not lv > 0:
                raise ParameterError(f"saturation_level must be > 0, got {self.saturation_level!r}")
            object.__setattr__(self, "saturation_level", lv)


def rois_beside(input_path: str | os.PathLike[str]) -> Path | None:
    """The ROI file an input brings, or None.

    A render folder's ``rois.json``; for a video, the ``rois.json`` beside it when the
    ``run.json`` there is the record of the render that wrote that video (its ``outputs``
    name it): a render's own MP4 or MKV measures as its folder does.
    """
    p = Path(input_path)
    beside = (p if p.is_dir() else p.parent) / "rois.json"
    if not beside.is_file():
        return None
    if p.is_dir() or (p.is_file() and render_record(p) is not None):
        return beside
    return None


def open_measurement(
    input_path: str | os.PathLike[str],
    *,
    rois_path: str | os.PathLike[str] | None = None,
    channel: str | None = None,
    linearize: str = DEFAULT_LINEARIZE,
    overrides: dict[str, Any] | None = None,
) -> tuple[MeasuredSource, tuple[ROI, ...], MeasureOptions]:
    """Open the input, find its ROIs and merge the ROI file's defaults with ``overrides``.

    A render folder brings its own ``rois.json`` (with its scene's measurement defaults), and a
    video of a render the one beside it (:func:`rois_beside`; a note in ``src.notes`` says
    so); any other input needs ``rois_path``. Keys of ``overrides`` that are None are ignored.
    ``linearize`` (``"auto"``, ``"srgb"``, ``"bt709"``, ``"gamma:G"``, ``"none"``) says how
    the input's codes are decoded to linear light (:mod:`~flickervideo.measure.encoding`).
    """
    src = MeasuredSource(open_frames(input_path, channel=channel), linearize=linearize)
    p = Path(input_path)
    if rois_path is None:
        rois_path = rois_beside(p)
        if rois_path is None:
            raise InputError(
                f"{p}: no ROI file: pass --rois ROIS.json (a JSON list of "
                "{name, x, y, width, height})"
            )
        if not p.is_dir():
            src.notes.insert(0, f"ROIs from {rois_path}, the ROI file of the render that wrote "
                             f"{p.name}, with its measurement settings (--rois ROIS.json "
                             "measures others)")  # fmt: skip
    rois, defaults = read_rois(rois_path)
    check_rois(rois, height=src.height, width=src.width, source=str(rois_path))
    opts = merge_options(defaults, overrides)
    check_reference_rois(opts, rois)
    return src, rois, opts


def merge_options(
    defaults: dict[str, Any], overrides: dict[str, Any] | None = None
) -> MeasureOptions:
    """The options of an ROI file's ``defaults`` with ``overrides`` (None values ignored).

    An explicit reference of one kind (``reference_off_roi``) replaces the file's default of the
    other kind (``reference_off_frames``); ``[A, B]`` stretches become tuples.
    """
    merged = dict(defaults)
    for k, v in (overrides or {}).items():
        if v is not None:
            merged[k] = v
    for kind in ("off", "on"):
        if (overrides or {}).get(f"reference_{kind}_roi") is not None:
            merged.pop(f"reference_{kind}_frames", None)
        if (overrides or {}).get(f"reference_{kind}_frames") is not None:
            merged.pop(f"reference_{kind}_roi", None)
    for k in ("reference_off_frames", "reference_on_frames"):
        if k in merged and merged[k] is not None:
            merged[k] = tuple(merged[k])
    return MeasureOptions(**merged)


def check_reference_rois(options: MeasureOptions, rois: tuple[ROI, ...]) -> None:
    """Refuse a reference ROI (``reference_off_roi``, ``reference_on_roi``) that names none."""
    names = {r.name for r in rois}
    for k in ("reference_off_roi", "reference_on_roi"):
        v = getattr(options, k)
        if v is not None and v not in names:
            raise ParameterError(
                f"{k.replace('_', '-')} {v!r} names no ROI; ROIs: {', '.join(r.name for r in rois)}"
            )


def check_frames(options: MeasureOptions, n: int | None, where: str) -> None:
    """Refuse options that need more frames than the input's ``n`` (None: not known yet)."""
    if n is None:
        return
    if options.start_frame >= n:
        raise ParameterError(
            f"{where}: start-frame {options.start_frame} needs more frames than "
            f"the input holds ({n})"
        )
    for name in ("reference_off_frames", "reference_on_frames"):
        v = getattr(options, name)
        if v is not None and v[1] > n:
            raise ParameterError(
                f"{where}: {name.replace('_', '-')} {v[0]}:{v[1]} needs more "
                f"frames than the input holds ({n})"
            )
