"""IEEE P2020 flicker metrics, their references, phase-averaged limits and light-side figures.

- :func:`fmi`, :func:`fdi`, :func:`mmp`: the metrics (seed paper eqs. 1-3), frames on axis 0;
- references for MMP side by side (:data:`MMP_REFERENCES`: on level, DC equivalent, segment
  mean), the off reference and a saturation flag; whether they fit a series
  (:func:`off_level_cases`: where FDI is undefined, and why; :func:`on_reference_far`: MMP is low
  because of X_ref,on) and the notes that say so;
- :func:`phase_averaged`: each metric's value over uniformly distributed exposure phase;
- the registry of metrics (:mod:`~flickervideo.metrics.registry`): the built-ins and users'
  plug-ins, called as ``fn(x, ctx)``; :func:`get_metric`, :func:`evaluate_metrics`;
- :func:`percent_flicker`, :func:`flicker_index`, :func:`apparent_frequency`,
  :func:`dominant_frequency`.
"""

from . import builtin as _builtin  # noqa: F401 - registers the built-in metrics
from .light_side import apparent_frequency, dominant_frequency, flicker_index, percent_flicker
from .mmp_reference import mmp_reference_note, on_reference_far
from .p2020 import fdi, fmi, mmp
from .phase_average import PhaseAveraged, PhaseSignal, phase_averaged
from .reference_fit import (
    OFF_LEVEL_CASES,
    OFF_REFERENCE_HOW,
    FitNotes,
    fdi_undefined_note,
    fit_notes,
    is_not_dark,
    is_off_level,
    light_steady,
    off_level_cases,
    off_level_cases_from,
)
from .references import (
    MMP_REFERENCES,
    Reference,
    References,
    dc_equivalent,
    measured_references,
    off_level,
    on_level,
    on_reference_kinds,
    references,
    saturated,
    segment_mean,
    x_ref_on,
)
from .registry import (
    ENTRY_POINT_GROUP,
    METRICS,
    Metric,
    MetricContext,
    MetricError,
    evaluate_metrics,
    get_metric,
    metric_names,
    register_metric,
)

__all__ = [
    "ENTRY_POINT_GROUP",
    "METRICS",
    "MMP_REFERENCES",
    "OFF_LEVEL_CASES",
    "OFF_REFERENCE_HOW",
    "FitNotes",
    "Metric",
    "MetricContext",
    "MetricError",
    "PhaseAveraged",
    "PhaseSignal",
    "Reference",
    "References",
    "apparent_frequency",
    "dc_equivalent",
    "dominant_frequency",
    "evaluate_metrics",
    "fdi",
    "fdi_undefined_note",
    "fit_notes",
    "flicker_index",
    "fmi",
    "get_metric",
    "is_not_dark",
    "is_off_level",
    "light_steady",
    "measured_references",
    "metric_names",
    "mmp",
    "mmp_reference_note",
    "off_level",
    "off_level_cases",
    "off_level_cases_from",
    "on_level",
    "on_reference_far",
    "on_reference_kinds",
    "percent_flicker",
    "phase_averaged",
    "references",
    "register_metric",
    "saturated",
    "segment_mean",
    "x_ref_on",
]
