"""The fast path of a campaign sweep: the batched engine, where it computes the same series.

Exports :class:`FastPath`, :func:`fast_path` and :func:`fast_rows`. This is an execution
strategy, not a model: where a campaign's scene is a paper-sensor (or au) scene whose ROIs are
each fully and uniformly covered by one light, the ROI's exact series is the light's exact
integral over each row's windows through the paper pixel, averaged over the ROI's rows, which is
what the batched engine (:mod:`~flickervideo.sweep.engine` over :mod:`~flickervideo.sweep.pixel`)
computes for many configurations at once. The campaign is translated into the engine's own
input (a sweep file of the old form: one ``light``, the ``camera`` with the ROI's rows, the
``pixel``) per ROI, and its swept scene keys into the engine's paths; the engine's columns are
then put in the campaign's row form.

The conditions (each refusal names the first that fails, recorded in ``sweep.json``): a paper
sensor without noise (or the au model without HDR); no blur; a background of level 0; every
light a rectangle of the keys ``name``, ``rect``, ``source``, ``roi``; every ROI names a light
whose rectangle holds it and meets no other light; a linear pixel (no finite full well, one
exposure) unless every ROI's rows see one window (a global shutter, or one row: the engine
applies the pixel to the mean of the rows' integrals); the measurement from frame 0 without
reference ROIs or stretches; every swept key a parameter of a light's source, of the camera's
timing, of the paper pixel or of the HDR exposures (nothing that changes the scene's
structure).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..campaign.plan import CampaignPlan, plain
from ..config.keys import Key, format_key
from ..metrics import Metric, MetricContext, evaluate_metrics
from ..scene import Scene
from .engine import BATCH, SweepPlan, _evaluate_batch, _groups, plan_sweep
from .spec import SweepFile

__all__ = ["FastColumns", "FastPath", "fast_columns", "fast_path", "fast_python", "fast_rows"]

_CAMERA = {"fps", "exposure_ms", "start_ms", "line_time_us"}
_SENSOR = {"sensitivity": "sensitivity", "full_well_au": "full_well"}
_EXPOSURE = {"exposure_ms": "exposure_ms", "sensitivity": "sensitivity",
             "full_well_au": "full_well"}  # fmt: skip
_LIGHT_KEYS = {"name", "rect", "source", "roi"}
#: The engine's own columns (the others are the further metrics' outputs).
_ENGINE = {"light_mean", "apparent_frequency_hz", "x_min", "x_max", "x_mean", "x_ref_off",
           "x_ref_segment_mean", "fmi", "fdi", "mmp_segment_mean", "saturated",
           "dominant_frequency"}  # fmt: skip


@dataclass(frozen=True)
class FastPath:
    """Per ROI: its name, the engine's plan, and each swept key's engine path (None: not its)."""

    rois: tuple[str, ...]
    plans: tuple[SweepPlan, ...]
    paths: tuple[tuple[str | None, ...], ...]
    metrics: tuple[Metric, ...] = ()  # the further metrics, evaluated as measure does


def _engine_path(keys: list[Key], light: int) -> str | bool | None:
    """The engine path of a swept scene key for the ROI of light ``light``.

    None: the key does not touch this ROI (another light's source, the seed); False: a key the
    fast path cannot take.
    """
    head = keys[0]
    if head == "lights" and len(keys) > 3 and keys[2] == "source":
        return format_key(["light", *keys[3:]]) if keys[1] == light else None
    if head == "camera" and len(keys) == 2 and keys[1] in _CAMERA:
        return f"camera.{keys[1]}"
    if head == "sensor" and len(keys) == 2 and keys[1] in _SENSOR:
        return f"pixel.{_SENSOR[str(keys[1])]}"
    if head == "hdr" and len(keys) == 4 and keys[1] == "exposures" and keys[3] in _EXPOSURE:
        return f"pixel.hdr.exposures[{keys[2]}].{_EXPOSURE[str(keys[3])]}"
    if head == "hdr" and keys[1:] in (["merge", "start"], ["merge", "end"], ["gap_us"]):
        return format_key(["pixel", *keys])
    if head == "seed":
        return None
    return False


def _refused(scene: Scene) -> str | None:
    """Why the scene itself is not for the fast path (None: it is)."""
    r = scene.resolved
    if scene.physical:
        return "a physical sensor"
    if scene.paper is None and scene.hdr is not None:
        return "the au model with HDR exposures"
    if scene.paper is not None and scene.paper.noise is not None:
        return "the paper sensor's noise"
    if any(v for k, v in r.get("optics", {}).items()):
        return "optics (blur)"
    if r["background"]["level"] != 0:
        return "a background of level > 0 (it is added in the ROIs)"
    m = r["measure"]
    if m.get("start_frame", 0) != 0 or any(k.startswith("reference_") for k in m):
        return "measure's start frame or reference ROIs or stretches"
    lights = r["lights"]
    if any(set(lp) - _LIGHT_KEYS or "rect" not in lp for lp in lights):
        return "a light that is not a plain rectangle"
    names = [lp["name"] for lp in lights]
    for roi in scene.rois:
        if roi.light not in names:
            return f"ROI {roi.name!r} is covered by no one light"
        box = (roi.x, roi.y, roi.x + roi.width, roi.y + roi.height)
        for lp in lights:
            x, y, w, h = lp["rect"]
            inside = x <= box[0] and y <= box[1] and box[2] <= x + w and box[3] <= y + h
            meets = x < box[2] and box[0] < x + w and y < box[3] and box[1] < y + h
            if (lp["name"] == roi.light and not inside) or (lp["name"] != roi.light and meets):
                return f"ROI {roi.name!r} is not covered by its light {roi.light!r} alone"
    return None


def _exposure(e: dict[str, Any]) -> dict[str, Any]:
    """An HDR exposure of the scene as the engine's pixel declares it."""
    return {"exposure_ms": e["exposure_ms"], "sensitivity": e.get("sensitivity", 1.0),
            "full_well": e.get("full_well_au")}  # fmt: skip


def _rows_differ(scene: Scene, line_time_swept: bool) -> bool:
    """Whether an ROI's rows see different windows (a rolling shutter over several rows)."""
    rolling = line_time_swept or scene.camera.line_time_us != 0
    return rolling and any(r.height > 1 for r in scene.rois)


def _linear(scene: Scene) -> bool:
    """Whether the pixel is linear in the light: one exposure, no finite full well."""
    if scene.paper is None:
        return scene.hdr is None
    return len(scene.paper.full_wells_au) == 1 and math.isinf(scene.paper.full_wells_au[0])


def _sweep_data(scene: Scene, light: int, rows: tuple[int, int]) -> dict[str, Any]:
    """The engine's sweep file (old form) of one ROI of the scene, as plain data."""
    r = scene.resolved
    cam = scene.camera
    sensor = r.get("sensor") or {}
    pixel: dict[str, Any] = {
        "sensitivity": sensor.get("sensitivity", 1.0),
        "full_well": sensor.get("full_well_au", math.inf),
    }
    if scene.hdr is not None:
        hdr = r["hdr"]
        pixel["hdr"] = {
            "timing": hdr["timing"],
            "gap_us": hdr.get("gap_us", 0.0),
            "offsets_ms": hdr.get("offsets_ms"),
            "exposures": [_exposure(e) for e in hdr["exposures"]],
            "merge": {"start": hdr["merge"]["start"], "end": hdr["merge"]["end"]},
        }
    return {
        "name": "fast",
        "light": r["lights"][light]["source"],
        "camera": {"fps": cam.fps, "frames": cam.frames, "start_ms": cam.start_ms,
                   "line_time_us": cam.line_time_us, "roi_rows": list(rows),
                   **({} if scene.hdr is not None else {"exposure_ms": cam.exposure_ms})},
        "pixel": pixel,
        "axes": {"camera.start_ms": [cam.start_ms]},  # one point: the values come per chunk
        # no dominant_frequency (its rfft was half the chunk's time): where the campaign names
        # it, it is one of the further metrics, evaluated on the series as measure does
        "metrics": ["fmi", "fdi", "mmp", "saturated"],
        "measure": {"threshold": r["measure"]["threshold"], "delta": r["measure"]["delta"],
                    "references": ["segment_mean"]},
    }  # fmt: skip


def fast_path(plan: CampaignPlan, metrics: tuple[Any, ...]) -> FastPath | str:
    """The fast path of a campaign, or why it takes the per-configuration path.

    ``metrics`` are the campaign's further metrics (registry objects, directions applied).
    """
    scene = plan.config_scene(0)
    why = _refused(scene)
    if why is not None:
        return why
    swept = {format_key(k) for k in plan.keys}
    if _rows_differ(scene, "camera.line_time_us" in swept) and not _linear(scene):
        return (
            "a rolling shutter over a clipping or merging pixel (the engine applies the pixel "
            "to the mean of the ROI's rows, the render to each row)"
        )
    names = [lp["name"] for lp in scene.resolved["lights"]]
    plans, paths = [], []
    for roi in scene.rois:
        j = names.index(roi.light)
        mapped = [_engine_path(list(k), j) for k in plan.keys]
        for path, m in zip(plan.space.paths, mapped, strict=True):
            if m is False:
                return f"the swept key {path} (not a light's, the camera's timing or the pixel's)"
            if m == "camera.exposure_ms" and scene.hdr is not None:
                return "camera.exposure_ms swept with HDR exposures"
        rows = (roi.y, roi.y + roi.height)
        if scene.camera.line_time_us == 0 and "camera.line_time_us" not in mapped:
            rows = (roi.y, roi.y + 1)  # a global shutter: every row is the same, one is enough
        sweep = SweepFile.model_validate(_sweep_data(scene, j, rows))
        plans.append(plan_sweep(sweep))
        paths.append(tuple(m if isinstance(m, str) else None for m in mapped))
    return FastPath(tuple(r.name for r in scene.rois), tuple(plans), tuple(paths), metrics)


def _measured(
    metrics: tuple[Metric, ...], x: npt.NDArray[np.float64], plan: SweepPlan, fps: Any
) -> dict[str, npt.NDArray[Any]]:
    """The further metrics on (b, F) series, with the context measure gives them.

    No light model (measure reads frames): the on-reference is the segment mean, there is no
    off-reference, the frame rate and thresholds are the measurement's.
    """
    if not metrics:
        return {}
    m = plan.sweep.measure
    ctx = MetricContext(
        x_ref_on={"segment_mean": x.mean(axis=1)},
        fps=fps,
        threshold=m.threshold,
        delta=m.delta,
    )
    return evaluate_metrics(metrics, x.T, ctx)


@dataclass(frozen=True)
class FastColumns:
    """A chunk's rows as columns (row ``i * len(rois) + r``: configuration ``i``, ROI ``r``).

    ``nullable``: the float columns whose non-finite values are null (the measured and exact
    values, as measure writes null for an undefined metric); the swept values are as given.
    """

    columns: dict[str, npt.NDArray[Any]]
    nullable: frozenset[str]

    def rows(self) -> list[dict[str, Any]]:
        """The rows as dicts of Python values (NaN and infinities as None where nullable)."""
        lists = {k: fast_python(v, k in self.nullable) for k, v in self.columns.items()}
        return [dict(zip(lists, row, strict=True)) for row in zip(*lists.values(), strict=True)]


def fast_python(v: npt.NDArray[Any], nullable: bool) -> list[Any]:
    """A column as Python values; a nullable float column with non-finite values as None."""
    if nullable and v.dtype.kind == "f":
        return [None if not math.isfinite(x) else x for x in v.tolist()]
    return [plain(x) for x in v] if v.dtype.kind == "O" else v.tolist()


def _engine_columns(
    fast: FastPath, plan: CampaignPlan, values: dict[str, Any], ids: npt.NDArray[np.int64]
) -> list[dict[str, npt.NDArray[Any]]]:
    """Per ROI, the engine's columns and the further metrics' outputs over the chunk."""
    n = len(ids)
    per_roi = []
    for plan_r, paths in zip(fast.plans, fast.paths, strict=True):
        sub = {p: values[c] for c, p in zip(plan.space.paths, paths, strict=True) if p}
        cols: dict[str, npt.NDArray[Any]] = {}
        for group in _groups(sub, n):
            for lo in range(0, group.size, BATCH):
                sel = group[lo : lo + BATCH]
                x, got = _evaluate_batch(plan_r, {p: v[sel] for p, v in sub.items()}, ids[sel])
                fps = sub["camera.fps"][sel] if "camera.fps" in sub else plan_r.sweep.camera.fps
                got.update(_measured(fast.metrics, x, plan_r, fps))
                for k, v in got.items():
                    col = cols.setdefault(k, np.empty(n, dtype=np.asarray(v).dtype))
                    col[sel] = v
        per_roi.append(cols)
    return per_roi


def fast_columns(fast: FastPath, plan: CampaignPlan, start: int, stop: int) -> FastColumns:
    """The rows of configurations ``start .. stop - 1`` by the engine, as columns.

    The row form's columns in its order; the further metrics' outputs (the engine's columns
    beyond its own) are copied as they are. ``dominant_frequency_hz`` only where the campaign
    names ``dominant_frequency`` (one of its further metrics).
    """
    values = plan.space.values(start, stop)
    ids = np.arange(start, stop, dtype=np.int64)
    per_roi = _engine_columns(fast, plan, values, ids)
    r = len(fast.rois)

    def each(get: Any) -> npt.NDArray[Any]:  # row i * r + j: ROI j of configuration i
        return np.stack([get(c) for c in per_roi], axis=1).reshape(-1)

    nan = np.full(len(ids) * r, np.nan)
    out: dict[str, npt.NDArray[Any]] = {
        "config_id": np.repeat(ids, r),
        "roi": np.tile(np.array(fast.rois, dtype=object), len(ids)),
        "plane": np.full(len(ids) * r, None, dtype=object),
    }
    out |= {p: np.repeat(values[p], r) for p in plan.space.paths}
    own = {"x_mean": "x_mean", "x_min": "x_min", "x_max": "x_max", "fmi": "fmi", "fdi": None,
           "mmp": "mmp_segment_mean", "x_ref_off": None, "x_ref_on": "x_ref_segment_mean",
           "saturated": "saturated", "dominant_frequency_hz": "dominant_frequency"}  # fmt: skip
    first = per_roi[0] if per_roi else {}
    for k, src in own.items():
        if src is None:
            out[k] = nan
        elif src in first:
            out[k] = each(lambda c, s=src: c[s])
    out["saturated"] = out["saturated"].astype(bool)
    out |= {k: each(lambda c, s=k: c[s]) for k in first if k not in _ENGINE}
    truth = {"fdi_x_dark": "fdi", "truth_mean_au": "x_mean", "truth_min_au": "x_min",
             "truth_max_au": "x_max", "truth_fmi": "fmi",
             "truth_mmp": "mmp_segment_mean"}  # fmt: skip
    out |= {k: each(lambda c, s=s: c[s]) for k, s in truth.items()}
    measured = set(own) | set(truth) | {k for k in first if k not in _ENGINE}
    return FastColumns(out, frozenset(measured))


def fast_rows(fast: FastPath, plan: CampaignPlan, start: int, stop: int) -> list[dict[str, Any]]:
    """The rows of configurations ``start .. stop - 1`` by the engine, in the row form."""
    return fast_columns(fast, plan, start, stop).rows()
