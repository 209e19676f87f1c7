"""A sweep over a campaign file: per configuration and ROI, the series statistics and metrics.

Exports :class:`CampaignSweep`, :func:`load_campaign_sweep`, :func:`campaign_sweep`,
:func:`chunk_rows`, :func:`chunk_table`, :func:`rows_ipc`, :func:`rows_table`, :data:`ROW_FORM`
and :data:`OLD_FORM`. A campaign sweep builds each configuration's scene (the campaign's
builder, with its checks) and evaluates
:func:`~flickervideo.sweep.scene_series.measure_scene`: one row per (configuration, ROI[,
plane]), ``config_id``, ``roi``, ``plane``, the swept keys by their dotted names, the measured
series' statistics and metrics (the entries of ``metrics.json``'s ``rois``), ``fdi_x_dark``
(FDI against the ROI's exact dark level, the old sweeps' FDI) and the exact truth
(``truth_*``). Where the scene allows (:mod:`~flickervideo.sweep.fast`), the batched engine
computes the same rows.

Noise: configuration ``i`` renders with the seed drawn from (campaign seed, ``i``)
(:func:`~flickervideo.campaign.plan.config_seed`), and the render keys each frame's and
exposure's noise stream by that seed; a row therefore depends on its configuration id alone,
never on the chunking, the workers or the threads.
"""

from __future__ import annotations

import functools
import json
import math
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..campaign.load import absolute_metric, campaign_from_dict, load_campaign
from ..campaign.plan import CampaignPlan, plan_of_payload, plan_payload
from ..config.yaml import read_yaml
from ..errors import FlickerVideoError, ParameterError
from ..metrics import Metric, MetricContext, get_metric
from ..scene.shipped import given_or_shipped
from .fast import FastPath, fast_columns, fast_path, fast_python, fast_rows
from .load import SHIPPED
from .scene_series import measure_scene

__all__ = [
    "OLD_FORM",
    "ROW_FORM",
    "CampaignSweep",
    "campaign_record",
    "campaign_sweep",
    "chunk_rows",
    "chunk_table",
    "load_campaign_sweep",
    "rows_ipc",
    "rows_table",
]

#: The one line for a file of the old sweep form.
OLD_FORM = (
    "{file}: this is the old sweep form (light:, camera:, pixel:); a sweep is now a campaign "
    "file: scene: (a scene with that light as a rectangle and sensor: {{model: paper}}) and "
    "axes: over its dotted keys (lights[name=led].source.frequency_hz, camera.exposure_ms); "
    "see README 'Sweeps' and flickervideo/sweeps/p2020.yaml"
)
#: The columns of every row after the swept keys, in order (then the plug-ins' outputs, then
#: ``fdi_x_dark`` and the truth); ``dominant_frequency_hz`` only where the campaign's
#: ``metrics`` name ``dominant_frequency`` (its FFT is the costliest metric of a fast chunk).
ROW_FORM = ("x_mean", "x_min", "x_max", "fmi", "fdi", "mmp", "x_ref_off", "x_ref_on",
            "saturated", "dominant_frequency_hz")  # fmt: skip
_TRUTH = ("mean_au", "min_au", "max_au", "fmi", "mmp")
_ENTRY_OWN = {"name", "roi", "plane", "x", "y", "width", "height", "frames", "mean", "min",
              "max", "fdi_note", "mmp_note", "x_ref_on_kind", "raw_saturated",
              *ROW_FORM}  # fmt: skip
_ALWAYS = ("fmi", "fdi", "mmp", "saturated")
#: Configurations per chunk: the engine's chunks are large, renders small.
_CHUNK_FAST, _CHUNK_SLOW = 20000, 4


@dataclass(frozen=True)
class CampaignSweep:
    """A campaign to sweep: its plan, further metrics, and the fast path or why not."""

    plan: CampaignPlan
    metrics: tuple[Metric, ...]  # the further metrics (directions applied)
    fast: FastPath | None
    path_note: str  # "fast path (batched engine)" or "per configuration: <why>"

    @property
    def n(self) -> int:
        """The number of configurations."""
        return self.plan.n

    @property
    def name(self) -> str:
        """The campaign's name."""
        return self.plan.name

    @property
    def space(self) -> Any:
        """The configuration space (dotted scene keys)."""
        return self.plan.space

    @property
    def chunk_size(self) -> int:
        """Configurations per chunk: the file's, else 20000 (fast path) or 4."""
        given = self.plan.campaign.chunk_size
        return given or (_CHUNK_FAST if self.fast is not None else _CHUNK_SLOW)

    def fingerprint(self) -> str:
        """What the rows depend on (the campaign and its scene)."""
        return self.plan.fingerprint()

    def payload(self) -> str:
        """The plan as text for a worker, with the client's import path (plug-ins)."""
        paths = list(dict.fromkeys([os.getcwd(), *(p for p in sys.path if p)]))
        return json.dumps({"plan": plan_payload(self.plan), "sys_path": paths})


def _further(plan: CampaignPlan) -> tuple[Metric, ...]:
    """The metrics beyond those measure always gives, by their absolute names, oriented."""
    out = []
    for name, item in zip(plan.metrics, plan.campaign.metrics or [], strict=True):
        if name in _ALWAYS:
            continue
        higher_is = None if isinstance(item, str) else item.higher_is
        metric = get_metric(name)
        out.append(metric if higher_is is None else metric.oriented(higher_is))
    return tuple(out)


def campaign_sweep(plan: CampaignPlan) -> CampaignSweep:
    """The sweep of a checked campaign: its metrics and which path evaluates it."""
    metrics = _further(plan)
    fast = fast_path(plan, metrics)
    if isinstance(fast, str):
        return CampaignSweep(plan, metrics, None, f"per configuration: {fast}")
    return CampaignSweep(plan, metrics, fast, "fast path (the batched engine)")


def load_campaign_sweep(
    path: str | os.PathLike[str], *, extra_metrics: Sequence[str] = ()
) -> CampaignSweep:
    """Read and check a campaign file for a sweep (a shipped sweep by name: ``p2020``).

    ``extra_metrics`` are added to the file's ``metrics`` (``--metric``).

    Raises
    ------
    ParameterError
        For a file of the old sweep form: one line saying how to write it now.
    """
    p = given_or_shipped(path, SHIPPED)
    data, _ = read_yaml(p, what="sweep")
    if isinstance(data, dict) and "scene" not in data and {"light", "camera", "pixel"} & set(data):
        raise ParameterError(OLD_FORM.format(file=p))
    plan = load_campaign(p, what="sweep")
    if extra_metrics:
        given = data.get("metrics") or []
        named = {m if isinstance(m, str) else m.get("metric") for m in given}
        extra = [absolute_metric(m, Path.cwd()) for m in extra_metrics if m not in named]
        data = dict(data, metrics=[*given, *extra])
        if isinstance(data["scene"], str) and (p.parent / data["scene"]).exists():
            data["scene"] = str((p.parent / data["scene"]).resolve())
        try:
            plan = campaign_from_dict(data, name=plan.name, base=p.parent)
        except FlickerVideoError as exc:
            raise ParameterError(f"--metric: {exc}") from None
    return campaign_sweep(plan)


@functools.lru_cache(maxsize=4)
def _of_payload(text: str) -> CampaignSweep:
    payload = json.loads(text)
    for p in payload.get("sys_path", []):  # user metrics importable where the client found them
        if p not in sys.path:
            sys.path.append(p)  # after the worker's own: never shadows its packages
    return campaign_sweep(plan_of_payload(payload["plan"]))


def _fdi_x_dark(series: np.ndarray, truth: dict[str, Any], scene: Any) -> Any:
    """FDI of a measured series against the ROI's exact dark level (the engine's FDI).

    The truth's x_dark is the light's lowest level before the pixel's clip; one exposure of the
    paper pixel clips it at the full well, as the series is.
    """
    if truth.get("x_dark") is None or truth.get("light_steady"):
        return None  # a steady light's one level is no off level: undefined, as the engine says
    dark = float(truth["x_dark"])
    if scene.paper is not None and len(scene.paper.full_wells_au) == 1:
        dark = min(dark, scene.paper.full_wells_au[0])
    threshold = scene.measure.threshold
    ctx = MetricContext(
        x_ref_off=np.array([dark]),
        threshold=threshold,
        light_steady=np.array([bool(truth.get("light_steady", False))]),
    )
    v = float(get_metric("fdi")(series.reshape(-1, 1), ctx)["fdi"][0])
    return v if math.isfinite(v) else None


def _cannot_clip(scene: Any) -> bool:
    """A paper pixel without a finite full well: its signal never saturates."""
    return scene.paper is not None and all(math.isinf(w) for w in scene.paper.full_wells_au)


def config_rows(sweep: CampaignSweep, config_id: int) -> list[dict[str, Any]]:
    """The rows of one configuration by the per-configuration path (render, then measure)."""
    plan = sweep.plan
    scene = plan.config_scene(config_id)
    values = plan.values(config_id)
    # measure always gives saturation and the dominant frequency (the row keeps the latter
    # where the metrics name it): asked again, it would give the output twice
    names = [m for m in plan.render_metrics if m not in ("saturated", "dominant_frequency")]
    own = _own_columns(plan)
    rows = []
    for item in _items(measure_scene(scene, metrics=names)):
        ent, truth = item["entry"], item["truth"]
        row: dict[str, Any] = {"config_id": config_id, "roi": item["roi"], "plane": item["plane"]}
        row.update(values)
        row.update(x_mean=ent["mean"], x_min=ent["min"], x_max=ent["max"])
        row.update((k, ent.get(k)) for k in ROW_FORM[3:] if k in own)
        if row["saturated"] is None and _cannot_clip(scene):  # measure cannot tell: the model can
            row["saturated"] = False
        for k, v in ent.items():  # the plug-ins' outputs; a mapping flattened (key.sub)
            if k not in _ENTRY_OWN:
                row.update({f"{k}.{s}": w for s, w in v.items()} if isinstance(v, dict) else {k: v})
        row["fdi_x_dark"] = _fdi_x_dark(item["series"], truth, scene)
        row.update((f"truth_{k}", truth.get(k)) for k in _TRUTH)
        rows.append(row)
    return rows


def _own_columns(plan: CampaignPlan) -> tuple[str, ...]:
    """The row form's own columns: ``dominant_frequency_hz`` only where the metrics name it."""
    asked = "dominant_frequency" in plan.metrics
    return ROW_FORM if asked else tuple(k for k in ROW_FORM if k != "dominant_frequency_hz")


def _items(result: Any) -> list[dict[str, Any]]:
    """Each measured series of a :class:`~flickervideo.sweep.scene_series.SceneSeries`.

    As a dict: its ROI and plane, the series over the measured frames, its metrics-table entry
    and its ROI's ground-truth entry.
    """
    start = result.options.start_frame
    truth = {e["name"]: e for e in result.truth}
    return [
        {
            "roi": entry["roi"],
            "plane": entry["plane"],
            "series": np.asarray(result.series.mean[start:, j], dtype=np.float64),
            "entry": entry,
            "truth": truth.get(entry["roi"], {}),
        }
        for j, entry in enumerate(result.rois)
    ]


def _check_range(sweep: CampaignSweep, start: int, stop: int) -> None:
    if not 0 <= start <= stop <= sweep.n:
        raise ParameterError(
            f"configurations {start} .. {stop - 1} are not within the sweep's 0 .. {sweep.n - 1}"
        )


def chunk_rows(sweep: CampaignSweep | str, start: int, stop: int) -> list[dict[str, Any]]:
    """The rows of configurations ``start .. stop - 1`` (a worker passes the payload)."""
    if isinstance(sweep, str):
        sweep = _of_payload(sweep)
    _check_range(sweep, start, stop)
    if sweep.fast is not None:
        return fast_rows(sweep.fast, sweep.plan, start, stop)
    return [row for i in range(start, stop) for row in config_rows(sweep, i)]


def rows_table(rows: list[dict[str, Any]], sweep: CampaignSweep) -> Any:
    """Rows as an Arrow table with a fixed type per column, whatever the chunk holds.

    ``roi``, ``plane`` and name-valued axes are strings, ``config_id`` int64, ``saturated``
    and the flags bool, every other column float64 (null where a metric is undefined).
    """
    import pyarrow as pa  # heavy: loaded on first use

    names = list(dict.fromkeys(k for r in rows for k in r))
    strings = _strings(sweep)
    return pa.table({k: _list_column(k, [r.get(k) for r in rows], strings) for k in names})


def _strings(sweep: CampaignSweep) -> set[str]:
    """The string columns: ``roi``, ``plane`` and the name-valued axes."""
    kinds = zip(sweep.space.paths, _kinds(sweep), strict=True)
    return {"roi", "plane"} | {p for p, a in kinds if a == "str"}


def _list_column(name: str, values: list[Any], strings: set[str]) -> Any:
    """One column of Python values as Arrow, with the type :func:`rows_table` gives it."""
    import pyarrow as pa

    if name == "config_id":
        return pa.array(values, type=pa.int64())
    if name in strings:
        return pa.array(values, type=pa.string())
    if any(isinstance(v, bool) for v in values):
        return pa.array(values, type=pa.bool_())
    return pa.array([None if v is None else float(v) for v in values], type=pa.float64())


def _array_column(name: str, v: np.ndarray, nullable: bool, strings: set[str]) -> Any:
    """One numpy column as Arrow, typed as :func:`rows_table` types its Python values.

    Numbers and flags go to Arrow as arrays (a nullable float column's non-finite values as
    null, by a mask); anything else as the Python values it holds.
    """
    import pyarrow as pa

    if name in strings or v.dtype.kind not in "biuf" or name == "config_id":
        return _list_column(name, fast_python(v, nullable), strings)
    if v.dtype.kind == "b":
        return pa.array(v, type=pa.bool_())
    v = v.astype(np.float64, copy=False)
    return pa.array(v, type=pa.float64(), mask=~np.isfinite(v) if nullable else None)


def chunk_table(sweep: CampaignSweep | str, start: int, stop: int) -> Any:
    """The rows of configurations ``start .. stop - 1`` as an Arrow table.

    The table :func:`rows_table` makes of :func:`chunk_rows`; the fast path builds it from its
    columns (numpy arrays), never from row dicts.
    """
    if isinstance(sweep, str):
        sweep = _of_payload(sweep)
    if sweep.fast is None:
        return rows_table(chunk_rows(sweep, start, stop), sweep)
    import pyarrow as pa

    _check_range(sweep, start, stop)
    got = fast_columns(sweep.fast, sweep.plan, start, stop)
    strings = _strings(sweep)
    return pa.table(
        {k: _array_column(k, v, k in got.nullable, strings) for k, v in got.columns.items()}
    )


def _kinds(sweep: CampaignSweep) -> list[str]:
    """Each axis' value kind: ``str``, ``bool`` or ``float``."""
    first = sweep.space.values(0, 1)
    out = []
    for p in sweep.space.paths:
        v = first[p][0]
        out.append("str" if isinstance(v, str) else "bool" if isinstance(v, bool | np.bool_)
                   else "float")  # fmt: skip
    return out


def campaign_record(sweep: CampaignSweep, results: Path | None) -> dict[str, Any]:
    """``sweep.json``'s part on the campaign: resolved, its scene, the path, the rows' schema."""
    out: dict[str, Any] = {
        "campaign": sweep.plan.declaration(),
        "scene": sweep.plan.scene,
        "seed": sweep.plan.seed,
        "path": sweep.path_note,
        "results": "results/: Parquet, one row per (configuration, ROI[, CFA plane]): "
        "pyarrow.parquet.read_table(folder / 'results').to_pandas()",
    }
    if results is not None and any(results.glob("part-*.parquet")):
        import pyarrow.dataset as ds

        schema = ds.dataset(results, format="parquet").schema
        out["schema"] = {f.name: str(f.type) for f in schema}
    return out


def rows_ipc(payload: str, start: int, stop: int) -> bytes:
    """A chunk's rows as Arrow IPC bytes: what a worker sends back to the client."""
    import pyarrow as pa

    sweep = _of_payload(payload)
    table = chunk_table(sweep, start, stop)
    sink = pa.BufferOutputStream()
    with pa.ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    return bytes(sink.getvalue())
