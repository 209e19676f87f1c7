"""One chunk of a dataset, as a worker runs it: renders, then their index rows.

Exports :func:`render_chunk`, :func:`render_config`, :func:`is_finished` and
:func:`index_rows`. Each configuration is rendered whole by :func:`~flickervideo.render.render`
into ``renders/<config_id>/`` (six digits) of the dataset's folder, which the workers reach on
a shared file system. A render that is already there is kept when its ``run.json`` is complete
and records exactly this configuration's resolved scene and formats (:func:`is_finished`); any
other (half-written, of another configuration) is rendered again. The index rows are read back
from each render's own ``run.json``, so the index and the renders cannot disagree.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..campaign.checks import check_ids
from ..io.writers import WRITERS
from ..render import render
from ..scene import Scene
from .plan import DatasetPlan, plan_of_payload

__all__ = [
    "index_rows",
    "is_finished",
    "render_chunk",
    "render_config",
    "render_folder",
    "rows_table",
]

#: The files of a render besides its formats' outputs.
_RECORDS = ("run.json", "rois.json", "groundtruth.csv")


def render_folder(config_id: int) -> str:
    """A configuration's render folder, relative to the dataset folder: ``renders/000012``."""
    return f"renders/{config_id:06d}"


def _record(folder: Path) -> dict[str, Any] | None:
    try:
        rec = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return rec if isinstance(rec, dict) else None


def is_finished(folder: Path, scene: Scene, formats: tuple[str, ...]) -> bool:
    """True when ``folder`` holds the whole render of ``scene`` in ``formats``.

    Its ``run.json`` must parse, be a render's, and record the same resolved scene and formats;
    its records and each format's output must be there (an EXR render: one file per frame).
    """
    rec = _record(folder)
    if rec is None or rec.get("kind") != "flickervideo render":
        return False
    expected = json.loads(json.dumps(scene.resolved))
    outputs = rec.get("outputs") or {}
    if rec.get("scene") != expected or outputs.get("formats") != list(formats):
        return False
    if not all((folder / name).is_file() for name in _RECORDS):
        return False
    for fmt in formats:
        out = WRITERS[fmt].output
        if out.endswith("/"):
            if len(list((folder / out).glob("*.exr"))) != scene.camera.frames:
                return False
        elif not (folder / out).is_file():
            return False
    return True


def render_config(plan: DatasetPlan, config_id: int, dataset_folder: Path) -> bool:
    """Render configuration ``config_id`` unless it is finished; True when it was rendered."""
    scene = plan.config_scene(config_id)
    folder = dataset_folder / render_folder(config_id)
    if is_finished(folder, scene, plan.formats):
        return False
    command = ["flickervideo", "dataset", plan.name, "--config", f"{config_id:06d}"]
    render(
        scene,
        folder,
        formats=plan.formats,
        overwrite=True,
        command=command,
        metrics=plan.render_metrics,
    )
    return True


def index_rows(plan: DatasetPlan, config_id: int, record: dict[str, Any]) -> list[dict[str, Any]]:
    """The index rows of one configuration: one per ROI of its render's ``run.json``.

    Columns: ``config_id``, ``roi``, the swept keys by their dotted names, ``seed`` (the
    render's, when not swept), every entry of the ROI's ground truth (``light``; ``mean_au``,
    ``min_au``, ``max_au`` of its exact series over the measured frames and the light-side
    ``light_long_run_mean_au``; ``fmi``; ``fdi``, null where X_ref,off is no off level, with
    ``fdi_note``; ``mmp`` with ``x_ref_on_kind`` and ``mmp_note``; the extra metrics, ...),
    and ``path``.
    """
    values = plan.values(config_id)
    head: dict[str, Any] = {"config_id": config_id}
    rows = []
    for entry in record["ground_truth"]["rois"]:
        row = dict(head, roi=entry["name"], **values)
        if not plan.seed_swept:
            row["seed"] = record["seed"]
        row.update((k, v) for k, v in entry.items() if k != "name" and k not in row)
        row["path"] = render_folder(config_id)
        rows.append(row)
    return rows


def _column(values: list[Any]) -> Any:
    import pyarrow as pa  # heavy: loaded on first use

    given = [v for v in values if v is not None]
    if given and all(isinstance(v, bool) for v in given):
        return pa.array(values, type=pa.bool_())
    if given and all(isinstance(v, int) and not isinstance(v, bool) for v in given):
        return pa.array(values, type=pa.int64())
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in given):
        return pa.array([None if v is None else float(v) for v in values], type=pa.float64())
    if all(isinstance(v, str) for v in given):
        return pa.array(values, type=pa.string())
    return pa.array([None if v is None else json.dumps(v) for v in values], type=pa.string())


def rows_table(rows: list[dict[str, Any]]) -> Any:
    """Index rows as an Arrow table: integers int64, other numbers float64, names strings."""
    import pyarrow as pa

    names = list(dict.fromkeys(k for r in rows for k in r))
    columns = {}
    for name in names:
        values = [r.get(name) for r in rows]
        columns[name] = _column(values)
    return pa.table(columns)


def render_chunk(payload: str, start: int, stop: int, folder: str) -> bytes:
    """Render configurations ``start .. stop - 1`` into ``folder``; their index rows as Arrow IPC.

    Parameters
    ----------
    payload : str
        The plan (:func:`~flickervideo.dataset.plan.plan_payload`).
    start, stop : int
        The configuration ids.
    folder : str
        The dataset's (partial) folder, on a file system this worker shares with the client.
    """
    import pyarrow as pa

    plan = plan_of_payload(payload)
    base = Path(folder)
    check_ids(plan, start, stop)  # every configuration of the chunk before its first render
    rows: list[dict[str, Any]] = []
    for i in range(start, stop):
        render_config(plan, i, base)
        record = _record(base / render_folder(i))
        assert record is not None
        rows.extend(index_rows(plan, i, record))
    table = rows_table(rows)
    sink = pa.BufferOutputStream()
    with pa.ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    return bytes(sink.getvalue())
