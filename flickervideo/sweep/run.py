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


def _done(results: Path, chunks: list[tuple[int, int, int]]) -> set[int]:
    """The chunks whose part is whole (its row count is the chunk's)."""
    import pyarrow.parquet as pq

    out = set()
    for i, s, e in chunks:
        part = results / f"part-{i:06d}.parquet"
        try:
            if part.is_file() and pq.read_metadata(part).num_rows == e - s:
                out.add(i)
        except Exception:  # a damaged part is evaluated again
            part.unlink(missing_ok=True)
    return out


def _fingerprint(plan: SweepPlan) -> str:
    text = json.dumps(plan.sweep.model_dump(mode="json"), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _check_size(plan: SweepPlan, target: Path, yes: bool) -> None:
    probe = evaluate_chunk(plan, 0, 1).columns
    row_bytes = 8 * len(probe) + 16
    total = plan.n * row_bytes
    parent = next(p for p in [target, *target.parents] if p.exists())
    free = shutil.disk_usage(parent).free
    if (plan.n > _MAX_CONFIGS or total > free / 4) and not yes:
        raise ParameterError(
            f"sweep {plan.sweep.name!r}: {plan.n} configurations, about {total / 1e9:.2f} GB of "
            f"results against {free / 1e9:.1f} GB free on {parent}; pass --yes to run it anyway"
        )


def _start(
    plan: SweepPlan, target: Path, real: Path, *, resume: bool, overwrite: bool
) -> tuple[Path, list[Chunk]]:
    """The partial folder (new, or the killed run's when resuming) and the chunks."""
    state = {"fingerprint": _fingerprint(plan), "chunk_size": plan.sweep.chunk_size}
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
    return partial, chunk_ranges(plan.n, plan.sweep.chunk_size)


def _in_process(plan: SweepPlan, chunks: Sequence[Chunk]) -> Iterator[tuple[int, int, Any]]:
    for i, s, e in chunks:
        yield i, e - s, _table(evaluate_chunk(plan, s, e).columns)


def run_sweep(
    plan: SweepPlan,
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
    plan : SweepPlan
        From :func:`~flickervideo.sweep.load_sweep`.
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
            record=_record(plan, len(chunks), engine, timing.finish(), files, command),
            on_error=lambda folder, exc: _keep_or_remove(folder, exc, target),
        )
    assert timing.total_s is not None
    return SweepResult(target, plan.n, timing.total_s, engine, timing.done, timing)


def _record(
    plan: SweepPlan,
    chunks: int,
    engine: str,
    timing: RunTiming,
    files: list[str],
    command: list[str] | None,
) -> dict[str, Any]:
    """The content of ``sweep.json``: the resolved file, the chunking, engine, times, versions."""
    return {
        "kind": "flickervideo sweep",
        "sweep": plan.sweep.model_dump(mode="json"),
        "configurations": plan.n,
        "space": plan.space.kind,
        "axes": list(plan.space.paths),
        "chunking": {"chunk_size": plan.sweep.chunk_size, "chunks": chunks},
        "engine": engine,
        "seconds": timing.total_s,
        "timing": timing.record(),
        "results": "results/: Parquet, one row per configuration (pyarrow.parquet.read_table)",
        "files": files,
        **provenance(command=command),
    }


def _evaluate(
    plan: SweepPlan,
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
    done = _done(results, chunks)  # once: each part's metadata read once, not once per chunk
    todo = [c for c in chunks if c[0] not in done]
    with open_engine(
        chunk_ipc,
        todo,
        in_process=functools.partial(_in_process, plan),
        head=(plan_payload(plan),),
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
