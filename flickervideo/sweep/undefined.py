"""What ``summary.md`` says about a sweep's undefined FDI.

Exports :func:`fdi_undefined_line` and :func:`with_fdi_undefined`. The built-in ``fdi`` is NaN
where X_ref,off (the light's off level through the pixel, in a sweep) is no off level for the
series (:func:`~flickervideo.metrics.off_level_cases`: in a sweep only case (B) with the light
model, a steady light); the summary says for how many configurations, and why, under its table
of the metrics.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..metrics import fdi_undefined_note

if TYPE_CHECKING:
    from .engine import SweepPlan

__all__ = ["fdi_undefined_line", "with_fdi_undefined"]

#: The section of ``summary.md`` the line goes under.
_SECTION = "## Metrics over all configurations\n"
#: Why X_ref,off of a sweep can be no off level, and what to change.
_HOW = (
    "in a sweep X_ref,off is the light's own off level (exposure x its minimum) through the "
    "pixel, so these are steady lights (a constant light, a PWM of contrast 0), whose one level "
    "is their off level; FDI needs a light with a darker state (a lamp that has an off state "
    "keeps FDI 0 where it reads as off in every frame)"
)


def fdi_undefined_line(plan: SweepPlan, results: Path) -> str | None:
    """The line for ``summary.md``: for how many configurations FDI is undefined, and why.

    None when FDI is not among the results' columns or is defined everywhere. Streams the
    Parquet parts (one column at a time in memory).
    """
    import pyarrow.dataset as ds  # heavy: loaded on first use

    data = ds.dataset(results, format="parquet")
    if "fdi" not in data.schema.names:
        return None
    undefined = 0
    for batch in data.to_batches(columns=["fdi"]):
        v = batch.column("fdi").to_numpy(zero_copy_only=False).astype(np.float64)
        undefined += int(np.count_nonzero(np.isnan(v)))
    if not undefined:
        return None
    threshold = plan.sweep.measure.threshold
    what = f"{undefined} of {plan.n} configurations"
    note = fdi_undefined_note(what, reference="the light's off level", threshold=threshold,
                              case="steady", how=_HOW)  # fmt: skip
    return f"{note}.\n"


def with_fdi_undefined(text: str, plan: SweepPlan, results: Path) -> str:
    """``summary.md``'s text with :func:`fdi_undefined_line` after the table of the metrics."""
    line = fdi_undefined_line(plan, results)
    if line is None:
        return text
    start = text.find(_SECTION)
    if start < 0:
        return text + "\n" + line
    end = text.find("\n## ", start + len(_SECTION))
    end = len(text) if end < 0 else end + 1
    return text[:end] + line + "\n" + text[end:]
