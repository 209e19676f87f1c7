"""One configuration's ROI series and metrics, the slow way: render it, then measure it.

Exports :func:`measure_scene` and :data:`TRUTH_KEYS`. This is correct by definition: the scene
is rendered by :func:`~flickervideo.render.render` into a temporary folder (EXR frames only)
and measured by :func:`~flickervideo.measure.measure` with the render's ``rois.json`` and
measurement settings, as ``flickervideo render`` then ``flickervideo measure`` would. It stands
for :func:`flickervideo.sweep.scene_series.measure_scene` (the same signature and return form),
which computes the same without writing frames; a sweep takes that one when it is there.

The result is a list with one entry per measured series (per ROI, or per CFA plane of an ROI
where measure splits it), each a dict: ``roi`` and ``plane`` (None for a whole ROI), ``series``
((F,) float64: the measured series), ``entry`` (the keys of metrics.json's ``rois`` entries:
``fmi``, ``fdi``, ``mmp``, ``x_ref_off``, ``saturated``, the plug-in outputs, ...) and ``truth``
(the ROI's ground-truth entry of ``run.json``: its exact series statistics and metrics).
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..scene import Scene, with_frames

__all__ = ["TRUTH_KEYS", "measure_scene"]

#: The ground-truth entries a sweep row carries (as ``truth_<key>``): numbers and flags.
TRUTH_KEYS = ("mean_au", "min_au", "max_au", "fmi", "fdi", "mmp", "x_dark", "saturated")


def measure_scene(
    scene: Scene,
    *,
    metrics: Sequence[str] | None = None,
    frames: int | None = None,
    options: dict[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """The measured series, metrics-table entries and exact truth of every ROI of ``scene``.

    Parameters
    ----------
    scene : Scene
        One configuration's scene (its seed set: the render's noise is keyed by it).
    metrics : sequence of str, optional
        Further metrics of the registry or ``MODULE:FUNCTION`` plug-ins (``measure --metric``).
    frames : int, optional
        Render this many frames instead of the scene's (``render --frames``).
    options : dict, optional
        Overrides of the measurement settings (``measure``'s options by name).

    Returns
    -------
    list of dict
        One per measured series, in measure's order (see the module's note).
    """
    from ..measure import measure, open_measurement
    from ..render import render

    names = list(metrics or ())
    if frames is not None:
        scene = with_frames(scene, frames)
    with tempfile.TemporaryDirectory(prefix="flickervideo-sweep-") as tmp:
        folder = Path(tmp) / "render"
        render(scene, folder, formats=["exr"], metrics=names)
        record = json.loads((folder / "run.json").read_text(encoding="utf-8"))
        src, rois, opts = open_measurement(folder, overrides=options)
        result = measure(src, rois, opts, metrics=names)
    truth = {e["name"]: e for e in record["ground_truth"]["rois"]}
    out = []
    for j, entry in enumerate(result.rois):
        out.append(
            {
                "roi": entry["roi"],
                "plane": entry["plane"],
                "series": np.asarray(result.series.mean[opts.start_frame :, j], dtype=np.float64),
                "entry": entry,
                "truth": truth.get(entry["roi"], {}),
            }
        )
    return out
