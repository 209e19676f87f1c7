"""The seed paper's pixel of a scene (``sensor: {model: paper}``), resolved per exposure.

Exports :func:`build_paper` and :func:`check_exposure_wells`. Each exposure's gain is its
sensitivity times the sensor's and its full well its own ``full_well_au`` or the sensor's, as
a sweep's ``pixel`` resolves them (:mod:`flickervideo.sweep.engine`), so that a scene and a
sweep that declare one pixel compute one signal.
"""

from __future__ import annotations

import math

from ..config.yaml import Where
from .model import PaperSensor
from .spec import PaperSensorSpec, SceneFile

__all__ = ["build_paper", "check_exposure_wells"]


def check_exposure_wells(spec: SceneFile, where: Where) -> None:
    """Refuse an HDR exposure's full well in the other sensor model's unit, naming both."""
    if spec.hdr is None:
        return
    paper = isinstance(spec.sensor, PaperSensorSpec)
    wrong, right = ("full_well_e", "full_well_au") if paper else ("full_well_au", "full_well_e")
    model, other = ("paper", "physical") if paper else ("physical", "paper")
    for i, e in enumerate(spec.hdr.exposures):
        if getattr(e, wrong) is not None:
            raise where.error(
                ["hdr", "exposures", i, wrong],
                f"is a key of sensor model {other!r}, not of model {model!r} (use {right})",
            )


def build_paper(spec: SceneFile, where: Where) -> PaperSensor:
    """The paper pixel of a validated scene file whose sensor is ``model: paper``.

    With several exposures every one but the last needs a finite full well: the merge blends
    each exposure out as it nears its full well.
    """
    s = spec.sensor
    assert isinstance(s, PaperSensorSpec)
    check_exposure_wells(spec, where)
    hdr = spec.hdr
    gains: tuple[float, ...]
    wells: tuple[float, ...]
    if hdr is None:
        gains, wells = (s.sensitivity,), (s.full_well_au,)
        merge = (0.8, 0.95)  # unused with one exposure: the HDR section's defaults
    else:
        gains = tuple(s.sensitivity * e.sensitivity for e in hdr.exposures)
        wells = tuple(
            s.full_well_au if e.full_well_au is None else e.full_well_au for e in hdr.exposures
        )
        merge = (hdr.merge.start, hdr.merge.end)
        for i, w in enumerate(wells[:-1]):
            if not math.isfinite(w):
                raise where.error(
                    ["hdr", "exposures", i],
                    "needs a finite full well (full_well_au, or the sensor's): the merge blends "
                    "each exposure but the last out as it nears its full well",
                )
    noise = None if s.noise is None else (s.noise.electrons_per_au, s.noise.read_noise_e)
    return PaperSensor(
        gains=gains,
        full_wells_au=wells,
        noise=noise,
        merge=merge,
        seed=spec.seed if s.seed is None else s.seed,
    )
