"""Which way each metric output of a sweep points: higher is better, worse, or neither.

Exports :func:`output_directions`. A metric states its direction in the registry
(:attr:`~flickervideo.metrics.Metric.higher_is`, overridden per metric by the sweep file); a
single direction holds for every output the metric gives, so the outputs of each metric are
learnt by evaluating it alone on configuration 0. The phase-averaged columns take the direction
of the built-in they average (``fmi_phase_avg``: worse; ``fdi_phase_avg`` and
``mmp_<reference>_phase_avg``: better); ``x_min_any_phase`` and ``x_max_any_phase`` are levels,
not judgements, and have none.
"""

from __future__ import annotations

import dataclasses

from ..metrics import get_metric
from .engine import SweepPlan, evaluate_chunk

__all__ = ["output_directions"]


def output_directions(plan: SweepPlan) -> dict[str, str | None]:
    """``"better"``, ``"worse"`` or None for every metric output of the sweep's results.

    Parameters
    ----------
    plan : SweepPlan
        The sweep (its metrics carry their directions, the sweep file's overrides applied).

    Returns
    -------
    dict of str to str or None
        By results column; columns that are not metric outputs are absent.
    """
    alone = plan.sweep.model_copy(update={"phase_averaged": False})
    base = set(evaluate_chunk(dataclasses.replace(plan, sweep=alone, metrics=()), 0, 1).columns)
    out: dict[str, str | None] = {}
    for metric in plan.metrics:
        own = dataclasses.replace(plan, sweep=alone, metrics=(metric,))
        for name in evaluate_chunk(own, 0, 1).columns:
            if name not in base:
                out[name] = metric.direction(name)
    if plan.sweep.phase_averaged:
        averaged = {"fmi": "fmi", "fdi": "fdi"}
        averaged |= {f"mmp_{k}": "mmp" for k in plan.sweep.measure.references}
        out |= {f"{o}_phase_avg": get_metric(m).direction(o) for o, m in averaged.items()}
        out |= {"x_min_any_phase": None, "x_max_any_phase": None}
    return out
