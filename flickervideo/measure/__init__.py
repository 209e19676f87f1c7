"""The measure stage: the P2020 flicker metrics on ROIs of any frame sequence or video.

Contract: frames in (a render folder, an image sequence, any camera's video), metrics out; it
knows nothing of how the frames were made.

- :func:`open_measurement`, :class:`MeasureOptions` (:mod:`~flickervideo.measure.options`): the
  input, its ROIs, and the options merged with the defaults a render recorded;
- :class:`MeasuredSource`, :data:`LINEARIZE_CHOICES` (:mod:`~flickervideo.measure.encoding`):
  what the input's values are (linear light, or display codes by their transfer tag) and their
  decoding to linear light before the ROI means;
- :func:`measure`, :class:`MeasureResult` (:mod:`~flickervideo.measure.core`): ROI means per
  frame (per CFA plane on a raw mosaic), references, FMI, FDI, MMP, saturation;
- :func:`write_measure_report` (:mod:`~flickervideo.measure.report`): the output folder, with
  the figures of :mod:`~flickervideo.measure.plots` and :mod:`~flickervideo.measure.overlay`.
"""

from .core import MeasureResult, measure
from .encoding import DEFAULT_LINEARIZE, LINEARIZE_CHOICES, MeasuredSource
from .options import MeasureOptions, open_measurement
from .report import MARKER, write_measure_report

__all__ = [
    "DEFAULT_LINEARIZE",
    "LINEARIZE_CHOICES",
    "MARKER",
    "MeasureOptions",
    "MeasureResult",
    "MeasuredSource",
    "measure",
    "open_measurement",
    "write_measure_report",
]
