"""One chunk of a sweep: configurations ``start .. stop - 1`` evaluated into a results table.

Exports :class:`SweepPlan`, :func:`plan_sweep`, :func:`evaluate_chunk` and :data:`BATCH`.
A chunk is a pure function of the plan and its id range: the same ids give the same numbers
whatever the chunking and the machine (a configuration's values depend only on its id; its
arithmetic is elementwise; its noise stream is keyed by its id). Configurations are evaluated
in batches of :data:`BATCH`, each one batched light (array parameters) over one set of window
arrays; configurations that differ in a name (an edge shape, a timing mode) are evaluated in
separate groups.
"""

from __future__ import annotations

import copy
import functools
import json
import os
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..config.keys import set_key
from ..errors import ParameterError
from ..light.base import Light
from ..light.batch import BatchRefused
from ..light.registry import from_dict
from ..metrics import (
    Metric,
    MetricContext,
    MetricError,
    apparent_frequency,
    evaluate_metrics,
    get_metric,
)
from .checks import check_values
from .looped import looped_light
from .phase import phase_columns
from .pixel import Batch, hdr_offsets, reference_signal, saturation_level, series
from .space import Space, space_of
from .spec import SweepFile, metric_spec

__all__ = ["BATCH", "ChunkResult", "SweepPlan", "evaluate_chunk", "plan_sweep"]

#: Configurations whose windows and integrals are computed in one set of array operations.
BATCH = 1024


@dataclass(frozen=True)
class SweepPlan:
    """A validated sweep: the file, its space, its metrics."""

    sweep: SweepFile
    data: dict[str, Any]
    space: Space
    metrics: tuple[Metric, ...]

    @property
    def n(self) -> int:
        """The number of configurations."""
        return self.space.n


@dataclass(frozen=True)
class ChunkResult:
    """The columns of a chunk (name -> (n,) array) and, when asked, its series (n, F)."""

    columns: dict[str, npt.NDArray[Any]]
    series: npt.NDArray[np.float64] | None = None


def plan_sweep(sweep: SweepFile) -> SweepPlan:
    """The plan of a validated sweep file: its space and metrics checked."""
    space = space_of(sweep)
    check_values(sweep, space)
    metrics = []
    for i, item in enumerate(sweep.metrics):
        name, higher_is = metric_spec(item)
        where = f"metrics[{i}]" if isinstance(item, str) else f"metrics[{i}].metric"
        try:
            metric = get_metric(name)
        except ParameterError as exc:
            raise _at(where, str(exc)) from None
        metrics.append(metric if higher_is is None else metric.oriented(higher_is))
    if sweep.pixel.hdr is not None:
        fws = [e.full_well or sweep.pixel.full_well for e in sweep.pixel.hdr.exposures]
        if len(fws) > 1 and not all(np.isfinite(fws)):
            raise _at(
                "pixel.hdr",
                "every exposure needs a finite full well (pixel.full_well or the exposure's): "
                "the merge blends each exposure out as it nears it",
            )
    elif sweep.camera.exposure_ms is None:
        raise _at("camera.exposure_ms", "is required (or give pixel.hdr)")
    if sweep.phase_averaged and (
        sweep.pixel.hdr is not None or sweep.pixel.noise is not None
        or tuple(sweep.camera.roi_rows) != (0, 1)
    ):  # fmt: skip
        raise _at(
            "phase_averaged",
            "needs a single exposure of one row without noise (no pixel.hdr, pixel.noise or "
            "camera.roi_rows)",
        )
    data = sweep.model_dump()
    data["light"] = sweep.light.model_dump(exclude_none=True)  # as a scene builds its lights
    return SweepPlan(sweep, data, space, tuple(metrics))


def _at(param: str, detail: str) -> ParameterError:
    """An error about the sweep file's key ``param``."""
    return ParameterError(f"{param}: {detail}", param=param, detail=detail)


@functools.lru_cache(maxsize=4)
def _plan_from_json(text: str) -> SweepPlan:
    """A worker's plan, rebuilt once per process from the resolved sweep file."""
    payload = json.loads(text)
    for p in payload.get("sys_path", []):  # user metrics importable where the client found them
        if p not in sys.path:
            sys.path.append(p)  # after the worker's own: never shadows its packages
    return plan_sweep(SweepFile.model_validate(payload["sweep"]))


def plan_payload(plan: SweepPlan) -> str:
    """The plan as text for a worker: the resolved sweep file and the client's import path."""
    paths = list(dict.fromkeys([os.getcwd(), *(p for p in sys.path if p)]))
    return json.dumps({"sweep": plan.sweep.model_dump(mode="json"), "sys_path": paths})


def _light(plan: SweepPlan, values: dict[str, Any], b: int, first: int) -> Light:
    """The batch's light: array parameters of shape (b, 1, 1, 1), or scalar objects looped."""
    light = copy.deepcopy(plan.data["light"])
    swept = {p: v for p, v in values.items() if p.startswith("light.")}
    if not swept:
        return from_dict(light)
    wrapper = {"light": light}
    for path, v in swept.items():
        set_key(wrapper, path, np.asarray(v).reshape(-1, 1, 1, 1) if v.dtype != object else v[0])
    try:
        return from_dict(wrapper["light"])
    except BatchRefused:  # a kind that takes single numbers: one object per configuration
        return looped_light(plan.data["light"], swept, b)
    except ParameterError as exc:  # values each valid alone, not together (checks.py)
        raise ParameterError(f"in the configurations from config_id {first}: light.{exc}") from None


def _batch(plan: SweepPlan, values: dict[str, Any], ids: npt.NDArray[np.int64]) -> Batch:
    data = copy.deepcopy({"camera": plan.data["camera"], "pixel": plan.data["pixel"]})
    for path, v in values.items():
        if not path.startswith("light."):
            set_key(data, path, v if v.dtype != object else v[0])
    cam, pix = data["camera"], data["pixel"]
    hdr = pix["hdr"]
    if hdr is None:
        exposures = (cam["exposure_ms"],)
        offsets: tuple[Any, ...] = (0.0,)
        gains: tuple[Any, ...] = (pix["sensitivity"],)
        wells: tuple[Any, ...] = (pix["full_well"],)
        merge = None
    else:
        exposures = tuple(e["exposure_ms"] for e in hdr["exposures"])
        offsets = hdr_offsets(exposures, hdr["timing"], hdr["gap_us"], hdr["offsets_ms"])
        gains = tuple(np.asarray(pix["sensitivity"]) * e["sensitivity"] for e in hdr["exposures"])
        wells = tuple(
            pix["full_well"] if e["full_well"] is None else e["full_well"] for e in hdr["exposures"]
        )
        merge = (hdr["merge"]["start"], hdr["merge"]["end"])
    noise = pix["noise"]
    keyed = None if noise is None else (noise["electrons_per_au"], noise["read_noise_e"],
                                        int(noise["seed"]))  # fmt: skip
    return Batch(
        ids=ids,
        fps=cam["fps"],
        frames=int(cam["frames"]),
        start_ms=cam["start_ms"],
        line_time_us=cam["line_time_us"],
        rows=(int(cam["roi_rows"][0]), int(cam["roi_rows"][1])),
        exposures_ms=exposures,
        offsets_ms=offsets,
        gains=gains,
        full_wells=wells,
        merge=merge,
        noise=keyed,
    )


def _groups(values: dict[str, npt.NDArray[Any]], n: int) -> list[npt.NDArray[np.intp]]:
    """Index sets of the configurations that share every name-valued parameter."""
    names = [v for v in values.values() if v.dtype == object]
    if not names:
        return [np.arange(n)]
    keys = list(zip(*names, strict=True))
    out: dict[tuple[Any, ...], list[int]] = {}
    for i, key in enumerate(keys):
        out.setdefault(key, []).append(i)
    return [np.asarray(ix) for ix in out.values()]


def evaluate_chunk(
    plan: SweepPlan | str, start: int, stop: int, *, keep_series: bool = False
) -> ChunkResult:
    """Evaluate configurations ``start .. stop - 1``: their parameters, truth and metrics."""
    if isinstance(plan, str):
        plan = _plan_from_json(plan)
    if not 0 <= start <= stop <= plan.n:
        raise ParameterError(
            f"configurations {start} .. {stop - 1} are not within the sweep's 0 .. {plan.n - 1}"
        )
    values = plan.space.values(start, stop)
    n = stop - start
    ids = np.arange(start, stop, dtype=np.int64)
    columns: dict[str, npt.NDArray[Any]] = {"config_id": ids, **values}
    kept = np.empty((n, plan.sweep.camera.frames)) if keep_series else None
    for group in _groups(values, n):
        for lo in range(0, group.size, BATCH):
            sel = group[lo : lo + BATCH]
            x, cols = _evaluate_batch(plan, {p: v[sel] for p, v in values.items()}, ids[sel])
            _scatter(columns, cols, sel, n)
            if kept is not None:
                kept[sel] = x
    return ChunkResult(columns, kept)


def _scatter(
    columns: dict[str, npt.NDArray[Any]],
    cols: dict[str, npt.NDArray[Any]],
    sel: npt.NDArray[np.intp],
    n: int,
) -> None:
    """Put a batch's columns at its rows ``sel`` of the chunk's (allocated on first sight)."""
    for key, v in cols.items():
        v = np.asarray(v)
        col = columns.get(key)
        if col is None:
            col = columns[key] = np.empty(n, dtype=v.dtype)
        elif np.result_type(col, v) != col.dtype:  # a metric whose dtype varies by batch
            col = columns[key] = col.astype(np.result_type(col, v))
        col[sel] = v


def _evaluate_batch(
    plan: SweepPlan, sub: dict[str, npt.NDArray[Any]], ids: npt.NDArray[np.int64]
) -> tuple[npt.NDArray[np.float64], dict[str, npt.NDArray[Any]]]:
    """One batch: its (b, F) series and its columns (truth, references, metrics, phase)."""
    b = ids.size
    light = _light(plan, sub, b, int(ids[0]))
    batch = _batch(plan, sub, ids)
    x = series(light, batch)

    def flat(v: Any) -> npt.NDArray[np.float64]:
        return np.broadcast_to(np.asarray(v, dtype=np.float64).reshape(-1), (b,))

    mean, lo, hi = flat(light.mean()), flat(light.minimum()), flat(light.maximum())
    f0 = light.fundamental_hz
    fps = flat(batch.fps)
    apparent = _apparent(np.full(b, np.nan) if f0 is None else flat(f0), fps)
    m = plan.sweep.measure
    segment = x.mean(axis=1)  # the frames are contiguous: each config's mean as for one series
    refs = {"on_level": reference_signal(hi, batch), "dc_equivalent": reference_signal(mean, batch),
            "segment_mean": segment}  # fmt: skip
    x_ref_on = {k: refs[k] for k in m.references}
    x_ref_off = reference_signal(lo, batch)
    ctx = MetricContext(
        x_ref_off=x_ref_off,
        x_ref_on=x_ref_on,
        fps=fps,
        exposure_ms=flat(batch.exposures_ms[0]),
        light_mean=mean,
        light_minimum=lo,
        light_maximum=hi,
        apparent_frequency_hz=apparent,
        threshold=m.threshold,
        delta=m.delta,
        saturation_level=saturation_level(batch),
    )
    cols: dict[str, npt.NDArray[Any]] = {
        "light_mean": mean,
        "apparent_frequency_hz": apparent,
        "x_min": x.min(axis=1),
        "x_max": x.max(axis=1),
        "x_mean": segment,
        "x_ref_off": x_ref_off,
        **{f"x_ref_{k}": v for k, v in x_ref_on.items()},
    }
    try:
        cols.update(evaluate_metrics(plan.metrics, x.T, ctx))
    except MetricError as exc:  # where: the batch's first configuration, to rerun it alone
        raise MetricError(
            f"{exc} (in the chunk of configurations from config_id {int(ids[0])})"
        ) from exc.__cause__
    if plan.sweep.phase_averaged:
        cols.update(phase_columns(plan, sub, batch, x_ref_off, refs))
    return x, cols


def _apparent(f0: npt.NDArray[np.float64], fps: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """The apparent frequency of each configuration's light at its frame rate (NaN: aperiodic)."""
    out = np.full(f0.shape, np.nan)
    for rate in np.unique(fps):
        sel = (fps == rate) & np.isfinite(f0)
        out[sel] = apparent_frequency(f0[sel], fps=float(rate))
    return out
