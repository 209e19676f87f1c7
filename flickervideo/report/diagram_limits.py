"""How much a timing diagram may show: a cap on its frame periods, checked before drawing.

Exports :data:`MAX_DIAGRAM_FRAMES` and :func:`check_diagram_frames`. The diagram draws every
exposure window of every selected row in every frame period (a bar each, a shaded span per light
panel) and samples each light over the whole span, so its cost grows with the frames shown:
about 3 s for 100 frame periods of ``traffic_light``, 12 s for 300, and ``--frames 100000`` ran
for more than 90 s with no output. Beyond some tens of periods the bars are also narrower than a
pixel at the figure's 11 inches. So the frames are capped, and the message says how to see a
later stretch instead (``start_ms``).
"""

from __future__ import annotations

from typing import Any

from .._checks import show
from ..errors import ParameterError

__all__ = ["MAX_DIAGRAM_FRAMES", "check_diagram_frames"]

#: The most frame periods a timing diagram shows (about 3 s to draw and write).
MAX_DIAGRAM_FRAMES = 100


def check_diagram_frames(frames: Any) -> int:
    """Return ``frames`` as an int: an integer from 1 to :data:`MAX_DIAGRAM_FRAMES`.

    Raises
    ------
    ParameterError
        ``"frames must be >= 1, got 0"``; ``"frames must be at most 100 ..., got 100000"``,
        with the way to draw a later stretch of the scene; or, for anything but an integer,
        ``"frames must be an integer from 1 to 100, got 2.5"``.
    """
    if not isinstance(frames, int) or isinstance(frames, bool):
        raise ParameterError(
            f"frames must be an integer from 1 to {MAX_DIAGRAM_FRAMES}, got {show(frames)}"
        )
    if frames < 1:
        raise ParameterError(f"frames must be >= 1, got {frames}")
    if frames > MAX_DIAGRAM_FRAMES:
        raise ParameterError(
            f"frames must be at most {MAX_DIAGRAM_FRAMES}, got {frames}: a timing diagram "
            f"shows at most {MAX_DIAGRAM_FRAMES} frame periods (its bars are narrower than a "
            "pixel beyond that); --start-ms T draws a later stretch"
        )
    return frames
