"""The phase-averaged columns of a sweep: each metric over uniformly distributed exposure phase.

Exports :func:`phase_columns`. They are the limits a long video converges to when its frame
rate and the light are incommensurate (:func:`~flickervideo.metrics.phase_averaged`), computed
per configuration from its scalar light, through the same pixel (sensitivity and full well).
They are an opt-in set (``phase_averaged: true``): each takes milliseconds, not nanoseconds.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..metrics import PhaseSignal, light_steady, off_level_cases_from, phase_averaged
from .looped import looped_light
from .pixel import Batch

if TYPE_CHECKING:
    from .engine import SweepPlan

__all__ = ["phase_columns"]


def phase_columns(
    plan: SweepPlan,
    sub: dict[str, npt.NDArray[Any]],
    batch: Batch,
    x_ref_off: npt.NDArray[np.float64],
    refs: dict[str, npt.NDArray[np.float64]],
) -> dict[str, npt.NDArray[np.float64]]:
    """The phase-averaged columns of every configuration of the batch.

    They are ``x_min_any_phase``, ``x_max_any_phase``, ``fmi_phase_avg``, ``fdi_phase_avg`` and
    ``mmp_<reference>_phase_avg``.

    ``x_ref_off`` and ``refs`` (``on_level``, ``dc_equivalent``) are the batch's (b,) model
    references; the segment mean's phase-averaged limit is the mean over phase.
    ``fdi_phase_avg`` is NaN where X_ref,off is no off level by the rule ``fdi`` follows on the
    frames (:func:`~flickervideo.metrics.off_level_cases_from`) on the mean and maximum over
    phase: in a sweep X_ref,off is the light's own off level, so only where the light is steady.
    """
    m = plan.sweep.measure
    b = batch.size
    swept = {p: v for p, v in sub.items() if p.startswith("light.")}
    lights = looped_light(plan.data["light"], swept, b).lights
    keys = ["x_min_any_phase", "x_max_any_phase", "fmi_phase_avg", "fdi_phase_avg"]
    keys += [f"mmp_{k}_phase_avg" for k in m.references]
    out = {k: np.empty(b) for k in keys}

    def at(v: Any, i: int) -> float:
        return float(np.broadcast_to(np.asarray(v, dtype=np.float64), (b,))[i])

    for i, light in enumerate(lights):
        e_ms = at(batch.exposures_ms[0], i)
        sig = PhaseSignal(
            light, exposure_ms=e_ms, scale=at(batch.gains[0], i), ceiling=at(batch.full_wells[0], i)
        )
        on = {
            "on_level": float(refs["on_level"][i]),
            "dc_equivalent": float(refs["dc_equivalent"][i]),
            "segment_mean": sig.mean(),  # the limit of the segment mean
        }
        pa = phase_averaged(
            light,
            exposure_ms=e_ms,
            x_ref_off=float(x_ref_off[i]),
            threshold=m.threshold,
            delta=m.delta,
            signal=sig,
        )
        out["x_min_any_phase"][i], out["x_max_any_phase"][i] = pa.x_min, pa.x_max
        # FDI's rule (metrics.off_level_cases) over phase, as the built-in's on the frames
        steady = light_steady(light.minimum(), light.maximum())
        case = off_level_cases_from(pa.x_mean, pa.x_max, x_ref_off=float(x_ref_off[i]),
                                    threshold=m.threshold, steady=steady)  # fmt: skip
        out["fmi_phase_avg"][i], out["fdi_phase_avg"][i] = pa.fmi, np.nan if case else pa.fdi
        for k in m.references:
            pk = phase_averaged(light, exposure_ms=e_ms, x_ref_on=on[k], delta=m.delta, signal=sig)
            out[f"mmp_{k}_phase_avg"][i] = pk.mmp
    return out
