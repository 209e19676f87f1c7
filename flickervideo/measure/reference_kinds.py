"""The references of a measurement, taken from its series and named as a render names them.

Exports :class:`MeasuredReferences` and :func:`measured_references_of`: X_ref,off and X_ref,on
of every measured series (a reference patch plane by plane on a mosaic), each series' X_ref,on
by what it is (``x_ref_on_kind``, :func:`on_kinds`) and the notes on what they make of FDI and
MMP (:func:`~flickervideo.metrics.fit_notes`). A patch is an on-level or a DC-equivalent patch
only by the light it stands for, which only a render knows: a render folder, or a video inside
one, whose
``run.json`` took X_ref,on from the same patch names each ROI's reference as its ground truth
does (:func:`~flickervideo.metrics.on_reference_kinds`); any other input names the patch
(``patch NAME``), a stretch (``frames A:B``) or the segment mean.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._files import MAX_TEXT_FILE_BYTES, read_text
from ..io.frame_source import FrameSource
from ..metrics import FitNotes, Reference, fit_notes, measured_references, on_reference_kinds
from .options import MeasureOptions

__all__ = ["MeasuredReferences", "measured_references_of", "off_facts", "on_kinds"]


@dataclass(frozen=True)
class MeasuredReferences:
    """X_ref,off (None: not given), X_ref,on, each series' ``x_ref_on_kind`` and the notes.

    ``not_dark`` and ``steady`` are what the render's ``run.json`` says of each series' off
    reference and light (:func:`off_facts`; None entries: unknown), as FDI's rule takes them.
    """

    off: Reference | None
    on: Reference
    kinds: list[str]
    fit: FitNotes
    not_dark: list[bool | None]
    steady: list[bool | None]


def measured_references_of(
    src: FrameSource,
    means: npt.NDArray[np.float64],
    items: Sequence[Any],
    options: MeasureOptions,
) -> MeasuredReferences:
    """The references of every item, named, and what they make of FDI and MMP.

    ``means`` (F, n) holds every frame of the n items (the measured series, each with
    ``label``, ``roi.name`` and ``plane``); a reference patch is taken plane by plane on a
    mosaic.
    """
    col = {(it.roi.name, it.plane): j for j, it in enumerate(items)}
    refs = measured_references(means, options, lambda name: [col[(name, it.plane)] for it in items])
    kinds = on_kinds(src, refs.on, items, options)
    not_dark, steady = off_facts(src, items, options)
    fit = fit_notes(
        means[options.start_frame :],
        [it.label for it in items],
        off=refs.off,
        on=refs.on,
        threshold=options.threshold,
        delta=options.delta,
        kinds=kinds,
        not_dark=not_dark,
        steady=steady,
    )
    return MeasuredReferences(refs.off, refs.on, kinds, fit, not_dark, steady)


def off_facts(
    src: FrameSource, items: Sequence[Any], options: MeasureOptions
) -> tuple[list[bool | None], list[bool | None]]:
    """What the render's ``run.json`` says of each item for FDI's off-level rule.

    (``not_dark``, ``steady``) per item (:func:`~flickervideo.metrics.off_level_cases`): the
    ROI's ``light_steady`` from the render's ground truth; (A)'s verdict
    (``x_ref_off_not_dark``) only when the off reference is the render's own (the same
    ``reference_off_frames`` or ``reference_off_roi``, and threshold), unknown otherwise: the
    truth's x_dark is not in the unit measured. All unknown for any other input (another
    camera's video).
    """
    unknown: list[bool | None] = [None] * len(items)
    run = _render_truth(src)
    if run is None:
        return unknown, list(unknown)
    try:
        own = run["scene"]["measure"]
        truth = {e["name"]: e for e in run["ground_truth"]["rois"]}
        same = (
            _frames(own.get("reference_off_frames")) == options.reference_off_frames
            and own.get("reference_off_roi") == options.reference_off_roi
            and own.get("threshold") == options.threshold
        )
    except (KeyError, TypeError, AttributeError):
        return unknown, list(unknown)

    def fact(it: Any, key: str) -> bool | None:
        entry = truth.get(it.roi.name)
        value = entry.get(key) if isinstance(entry, dict) else None
        return value if isinstance(value, bool) else None

    steady = [fact(it, "light_steady") for it in items]
    not_dark = [fact(it, "x_ref_off_not_dark") for it in items] if same else unknown
    return not_dark, steady


def _frames(v: Any) -> tuple[int, int] | None:
    """A recorded ``[A, B]`` stretch as MeasureOptions holds it (None when not one)."""
    if isinstance(v, list | tuple) and len(v) == 2 and all(isinstance(i, int) for i in v):
        return int(v[0]), int(v[1])
    return None


def _render_truth(src: FrameSource) -> dict[str, Any] | None:
    """The ``run.json`` of the render the input is (a render folder) or lies in (its video).

    Frames made in memory carry their record
    (:meth:`~flickervideo.io.frame_source.FrameSource.render_run`).
    """
    carried = src.render_run()
    if carried is not None:
        return carried
    path = Path(src.path)
    record = path / "run.json" if src.kind == "render" else path.parent / "run.json"
    if src.kind not in ("render", "video") or not record.is_file():
        return None
    try:
        run = json.loads(read_text(record, what="render record", limit=MAX_TEXT_FILE_BYTES))
    except (OSError, ValueError, RecursionError):  # InputError is an OSError
        return None
    return run if isinstance(run, dict) and run.get("kind") == "flickervideo render" else None


def on_kinds(
    src: FrameSource, on: Reference, items: Sequence[Any], options: MeasureOptions
) -> list[str]:
    """Each item's ``x_ref_on_kind``: the render's name for the same patch, else the label."""
    kinds = on_reference_kinds(on)
    run = _render_truth(src) if on.kind == "roi" else None
    if run is None:
        return kinds
    try:
        same = run["scene"]["measure"].get("reference_on_roi") == options.reference_on_roi
        truth = {e["name"]: e.get("x_ref_on_kind") for e in run["ground_truth"]["rois"]}
    except (KeyError, TypeError, AttributeError):
        return kinds
    if not same:
        return kinds
    return [
        str(truth[it.roi.name]) if isinstance(truth.get(it.roi.name), str) else k
        for k, it in zip(kinds, items, strict=True)
    ]
