"""A whole sweep into its folder: chunks in-process, on a local Dask cluster, or on a cluster.

Exports :func:`run_sweep`, :class:`SweepResult` and :data:`MARKER`. The configurations are cut
into chunks of ids (``chunk_size``); each chunk is one vectorised evaluation
(:func:`~flickervideo.sweep.evaluate_chunk`) and one Parquet part, ``results/part-NNNNNN.parquet``,
written atomically by the client as chunks come back (the workers need no shared file system).
The folder is built under ``.<name>.sweep-partial`` beside the target and moved into place when
complete, so it appears whole or not at all; the target is locked while a sweep runs (a second
sweep into it, or onto its partial folder, refuses). A killed sweep leaves that partial folder,
which is never removed on its own: ``resume`` continues from its finished parts (the result is
identical to an uninterrupted run: a configuration's numbers depend on its id alone). With
``workers=1`` everything runs in this process; with N > 1 a local cluster of N worker processes
(``dask.distributed.LocalCluster``); with a ``scheduler`` address the chunks go to that cluster.
A full disk is one :class:`~flickervideo.errors.InputError` naming the target. The run's
phases (starting the cluster, evaluating, the report) are announced to ``phase`` as they begin
and timed (:class:`~flickervideo.sweep.clock.RunTiming`) into ``sweep.json``.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import shutil
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, ParameterError
from ..io.outdir import OutputKind, check_target, no_space, reserve
from ..io.provenance import provenance
from .campaign import CampaignSweep, campaign_record, chunk_table, rows_ipc
from .clock import RunTiming
from .cluster import (
    Chunk,
    chunk_ranges,
    open_engine,
    open_partial,
    publish_partial,
    write_parts,
)
from .engine import SweepPlan, evaluate_chunk, plan_payload

#: A sweep of a campaign file (rows per configuration and ROI), or the engine's own plan.
AnyPlan = SweepPlan | CampaignSweep

__all__ = ["MARKER", "OUTPUT", "PhaseCallback", "SweepResult", "run_sweep"]

#: The file that marks a folder as a sweep.
MARKER = "sweep.json"
#: A sweep folder, as an earlier one is recognised: its record, the Parquet parts, the figures,
#: the summary and the page ``flickervideo report`` adds.
OUTPUT = OutputKind(
    name="sweep",
    marker=MARKER,
    kind="flickervideo sweep",
    files=(r"summary\.md", r"report\.html"),
    folders={"results": r"part-\d{6}\.parquet", "figures": r"[^/]+\.png"},
)
_PARTIAL = "sweep-partial"
_RESULTS = "results/: Parquet, one row per configuration (pyarrow.parquet.read_table)"
#: Above this many configurations, or a quarter of the free disk, a sweep needs ``yes``.
_MAX_CONFIGS = 50_000_000


#: ``phase(what, total, unit)``: a phase of a run begins (``total`` items of ``unit``, then
#: counted by ``progress``; 0 for a phase without items, such as starting the cluster).
PhaseCallback = Callable[[str, int, str], None]


@dataclass(frozen=True)
class SweepResult:
    """What :func:`run_sweep` wrote: the folder, the number of configurations, the times."""

    folder: Path
    n: int
    seconds: float  # in all (:attr:`RunTiming.total_s`)
    engine: str
    evaluated: int = 0  # configurations evaluated by this run (fewer when resumed)
    timing: RunTiming | None = None


def _table(columns: dict[str, Any]) -> Any:
    import pyarrow as pa  # heavy: loaded on first use

    arrays = {}
    for name, v in columns.items():
        v = np.asarray(v)
        arrays[name] = pa.array(v.tolist() if v.dtype == object else v)
    return pa.table(arrays)


def chunk_ipc(payload: str, start: int, stop: int) -> bytes:
    """A chunk's table as Arrow IPC bytes: what a worker sends back to the client."""
    import pyarrow as pa

    table = _table(evaluate_chunk(payload, start, stop).columns)
    sink = pa.BufferOutputStream()
    with pa.ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    return bytes(sink.getvalue())


def _whole(part: Path, s: int, e: int, rows: bool) -> bool:
    """Whether a part holds its chunk: ``e - s`` rows, or with ``rows`` every id once at least."""
    import pyarrow.parquet as pq

    if not rows:
        return bool(pq.read_metadata(part).num_rows == e - s)
    ids = pq.read_table(part, columns=["config_id"]).column(0).to_numpy()
    return bool(np.array_equal(np.unique(ids), np.arange(s, e)))


def _done(results: Path, chunks: list[tuple[int, int, int]], rows: bool = False) -> set[int]:
    """The chunks whose part is whole (its row count is the chunk's, or its ids with ``rows``)."""
    out = set()
    for i, s, e in chunks:
        part = results / f"part-{i:06d}.parquet"
        try:
            if part.is_file() and _whole(part, s, e, rows):
                out.add(i)
        except Exception:  # a damaged part is evaluated again
            part.unlink(missing_ok=True)
    return out


def _fingerprint(plan: AnyPlan) -> str:
    if isinstance(plan, CampaignSweep):
        return plan.fingerprint()
    text = json.dumps(plan.sweep.model_dump(mode="json"), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _name(plan: AnyPlan) -> str:
    return plan.name if isinstance(plan, CampaignSweep) else str(plan.sweep.name)


def _chunk_size(plan: AnyPlan) -> int:
    return plan.chunk_size if isinstance(plan, CampaignSweep) else plan.sweep.chunk_size


def _check_size(plan: AnyPlan, target: Path, yes: bool) -> None:
    if isinstance(plan, CampaignSweep):  # no probe (it would render): rows of ~40 numbers
        row_bytes = (8 * 40 + 16) * max(len(plan.fast.rois) if plan.fast else 2, 1)
    else:
        row_bytes = 8 * len(evaluate_chunk(plan, 0, 1).columns) + 16
    total = plan.n * row_bytes
    parent = next(p for p in [target, *target.parents] if p.exists())
    free = shutil.disk_usage(parent).free
    if (plan.n > _MAX_CONFIGS or total > free / 4) and not yes:
        raise ParameterError(
            f"sweep {_name(plan)!r}: {plan.n} configurations, about {total / 1e9:.2f} GB of "
            f"results against {free / 1e9:.1f} GB free on {parent}; pass --yes to run it anyway"
        )


def _start(
    plan: AnyPlan, target: Path, real: Path, *, resume: bool, overwrite: bool
) -> tuple[Path, list[Chunk]]:
    """The partial folder (new, or the killed run's when resuming) and the chunks."""
    state = {"fingerprint": _fingerprint(plan), "chunk_size": _chunk_size(plan)}
    partial = open_partial(
        target,
        real,
        kind=OUTPUT,
        suffix=_PARTIAL,
        state=state,
        resume=resume,
        overwrite=overwrite,
        folders=("results",),
        made_from="sweep file",
        on_error=lambda folder, exc: _keep_or_remove(folder, exc, target),
    )
    return partial, chunk_ranges(plan.n, _chunk_size(plan))


def _in_process(plan: AnyPlan, chunks: Sequence[Chunk]) -> Iterator[tuple[int, int, Any]]:
    for i, s, e in chunks:
        if isinstance(plan, CampaignSweep):
            yield i, e - s, chunk_table(plan, s, e)
        else:
            yield i, e - s, _table(evaluate_chunk(plan, s, e).columns)


def run_sweep(
    plan: AnyPlan,
    out_dir: str | os.PathLike[str],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    overwrite: bool = False,
    yes: bool = False,
    progress: Callable[[int], None] | None = None,
    phase: PhaseCallback | None = None,
    command: list[str] | None = None,
    report: Callable[..., list[str]] | None = None,
) -> SweepResult:
    """Run a sweep into ``out_dir``: results, ``sweep.json`` and, with ``report``, its figures.

    Parameters
    ----------
    plan : CampaignSweep or SweepPlan
        From :func:`~flickervideo.sweep.load_campaign_sweep` (rows per configuration and ROI),
        or the engine's own plan (:func:`~flickervideo.sweep.load_sweep`: one row per
        configuration).
    out_dir : path-like
        The folder; an earlier sweep there is replaced, anything else needs ``overwrite``.
    workers : int, optional
        1: in this process; N > 1: a local cluster of N processes; default the number of cores.
    scheduler : str, optional
        The address of an existing Dask scheduler (``tcp://host:port``) instead.
    resume : bool
        Continue the unfinished sweep of the same file in ``.<name>.sweep-partial``.
    yes : bool
        Run a sweep whose results would be very large (see the error without it).
    progress : callable, optional
        Called first with the number of configurations an earlier, killed run finished (0 for
        a fresh sweep), then with that of each chunk as it finishes.
    phase : callable, optional
        ``phase(what, total, unit)`` as each phase begins: starting a cluster (``total`` 0),
        ``"evaluating"`` (the configurations, counted by ``progress``).
    report : callable, optional
        ``report(plan, folder, timing=timing)`` writes the figures and ``summary.md`` into the
        folder before it is moved into place, and returns the files it wrote; ``timing`` (a
        :class:`~flickervideo.sweep.clock.RunTiming`) is stopped by it before the summary is
        written (:meth:`~flickervideo.sweep.clock.RunTiming.finish`), so the summary can state
        it.
    """
    timing = RunTiming(items=plan.n)
    if workers is not None and workers < 1:  # 0 would mean all cores, -1 a cluster of none
        raise ParameterError(f"workers must be >= 1, got {workers}")
    target = Path(out_dir)
    _check_size(plan, target, yes)
    check_target(target, kind=OUTPUT, overwrite=overwrite)  # refused before any lock or folder
    with reserve(target) as real:
        partial, chunks = _start(plan, target, real, resume=resume, overwrite=overwrite)
        try:
            engine = _evaluate(plan, partial, chunks, workers, scheduler, progress, phase, timing)
            files = []
            if report is not None:
                timing.report_started = time.perf_counter()
                files = report(plan, partial, timing=timing)
        except BaseException as exc:
            _keep_or_remove(partial, exc, target)
            raise
        publish_partial(
            partial,
            real,
            marker=MARKER,
            record=_record(
                plan, len(chunks), engine, timing.finish(), files, command, partial / "results"
            ),
            on_error=lambda folder, exc: _keep_or_remove(folder, exc, target),
        )
    assert timing.total_s is not None
    return SweepResult(target, plan.n, timing.total_s, engine, timing.done, timing)


def _record(
    plan: AnyPlan,
    chunks: int,
    engine: str,
    timing: RunTiming,
    files: list[str],
    command: list[str] | None,
    results: Path | None = None,
) -> dict[str, Any]:
    """The content of ``sweep.json``: the resolved file, the chunking, engine, times, versions."""
    if isinstance(plan, CampaignSweep):
        head = campaign_record(plan, results)
    else:
        head = {"sweep": plan.sweep.model_dump(mode="json"), "results": _RESULTS}
    return {
        "kind": "flickervideo sweep",
        **head,
        "configurations": plan.n,
        "space": plan.space.kind,
        "axes": list(plan.space.paths),
        "chunking": {"chunk_size": _chunk_size(plan), "chunks": chunks},
        "engine": engine,
        "seconds": timing.total_s,
        "timing": timing.record(),
        "files": files,
        **provenance(command=command),
    }


def _evaluate(
    plan: AnyPlan,
    partial: Path,
    chunks: list[Chunk],
    workers: int | None,
    scheduler: str | None,
    progress: Callable[[int], None] | None,
    phase: PhaseCallback | None,
    timing: RunTiming,
) -> str:
    """Evaluate the chunks without a part into ``partial``, timed into ``timing``: the engine."""
    results = partial / "results"
    campaign = isinstance(plan, CampaignSweep)
    done = _done(results, chunks, campaign)  # once: each part read once, not once per chunk
    todo = [c for c in chunks if c[0] not in done]
    with open_engine(
        rows_ipc if campaign else chunk_ipc,
        todo,
        in_process=functools.partial(_in_process, plan),
        head=(plan.payload() if isinstance(plan, CampaignSweep) else plan_payload(plan),),
        workers=workers,
        scheduler=scheduler,
        starting=None if phase is None else lambda what: phase(what, 0, ""),
    ) as engine:
        if phase is not None:
            phase("evaluating", plan.n, "config")
        timing.cluster_s = engine.start_s
        timing.work_s, timing.done = write_parts(
            engine.stream, results, n=plan.n, todo=todo, progress=progress
        )
    timing.cluster_stop_s = engine.stop_s
    return engine.name


def _keep_or_remove(partial: Path, exc: BaseException, target: Path) -> None:
    """After a failure: keep the partial folder when it has parts to resume from, else remove it.

    A full disk is reported as such (an :class:`InputError` naming the target).
    """
    parts = len(list((partial / "results").glob("part-*.parquet")))
    if not parts:  # nothing to resume from: leave nothing
        shutil.rmtree(partial, ignore_errors=True)
    full = no_space(exc)
    if full is not None:
        kept = (
            f"the {parts} finished chunks are kept in {partial} for --resume"
            if parts
            else ("nothing was left behind")
        )
        raise InputError(f"{target}: not written: {full}; {kept}") from None
