"""The banding view of a render: streak images of its lights and the predicted band period.

Exports :func:`light_boxes`, :func:`band_rows` and :func:`streaks`. A rolling shutter exposes
row r a line time after row r - 1, so a light flickering at f draws bands whose period is
``1 / (f x line_time)`` rows in every frame; from frame to frame they move with the beat of f
against the frame rate. The streak image of a light is the mean of each of its rows over its
columns, one column of the image per frame (rows x frames): the bands show as stripes whose
slope is the beat.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from ...io.frame_source import FrameSource

__all__ = ["band_rows", "light_boxes", "streaks"]

Box = tuple[int, int, int, int]  # rows [r0, r1), columns [c0, c1)


def light_boxes(plan: Any) -> dict[str, Box]:
    """Each source's box on the sensor: the background's is the frame, when it flickers."""
    h, w = plan.shape
    out: dict[str, Box] = {}
    for name, light in zip(plan.names, plan.sources, strict=True):
        if name == "background":
            if light is not None and light.maximum() > light.minimum():
                out[name] = (0, h, 0, w)
    for layer in plan.layers:
        out[layer.name] = (layer.r0, layer.r1, layer.c0, layer.c1)
    return out


def band_rows(frequency_hz: float | None, line_time_s: float) -> float | None:
    """The band period in rows, ``1 / (f x line_time)``; None without a frequency or a shutter."""
    if not frequency_hz or not line_time_s or not np.isfinite(frequency_hz):
        return None
    return 1.0 / (float(frequency_hz) * line_time_s)


def streaks(
    src: FrameSource, boxes: Mapping[str, Box], *, progress: Callable[[], None] | None = None
) -> dict[str, npt.NDArray[np.float64]]:
    """Each box's streak image, (rows, frames): its row means over its columns, frame by frame.

    One pass over the frames; memory is rows x frames per box.
    """
    n = src.n_frames
    out = {name: np.empty((r1 - r0, n)) for name, (r0, r1, _, _) in boxes.items()}
    for k, frame in enumerate(src):
        for name, (r0, r1, c0, c1) in boxes.items():
            out[name][:, k] = frame[r0:r1, c0:c1].mean(axis=1)
        if progress is not None:
            progress()
    return out
