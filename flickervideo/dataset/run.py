"""A whole dataset into its folder: chunks of renders in-process, on a local cluster, or a cluster.

Exports :func:`run_dataset`, :class:`DatasetResult`, :data:`MARKER` and :data:`OUTPUT`. The
folder holds ``renders/<config_id>/`` (what ``render`` writes, one per configuration),
``index/part-NNNNNN.parquet`` (one part per chunk, one row per configuration and ROI, written
atomically by the client from the rows the task returns) and ``dataset.json`` (the resolved
input, the engine, the counts, the versions). It is built in ``.<name>.dataset-partial`` beside
the target and moved into place when complete, so it appears whole or not at all; the target is
locked meanwhile. A killed run leaves that folder: ``resume`` keeps its index parts and every
finished render (:func:`~flickervideo.dataset.task.is_finished`) and renders the rest again,
and the result is the one an uninterrupted run gives. The engine is the sweep's
(:mod:`~flickervideo.sweep.run`): ``workers=1`` renders in this process, N > 1 on a local Dask
cluster of N processes (with its worker environment), ``scheduler`` on an existing cluster whose
workers share this file system.
"""

from __future__ import annotations

import functools
import os
import shutil
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError, ParameterError
from ..io.outdir import OutputKind, check_target, no_space, reserve
from ..io.provenance import provenance
from ..io.writers import WRITERS
from ..sweep.clock import RunTiming
from ..sweep.cluster import (
    Chunk,
    chunk_ranges,
    open_engine,
    open_partial,
    publish_partial,
    write_parts,
)
from .plan import DatasetPlan, plan_payload
from .task import is_finished, render_chunk, render_folder

__all__ = ["MARKER", "OUTPUT", "DatasetResult", "run_dataset"]

#: The file that marks a folder as a dataset.
MARKER = "dataset.json"
_PARTIAL = "dataset-partial"
#: Above this many renders, or half the free disk, a dataset needs ``yes``.
_MAX_RENDERS = 1_000_000
_RECORD_BYTES = 64 * 1024


class _DatasetKind(OutputKind):
    """A dataset folder: its record, the index parts and the render folders (not looked into)."""

    def _strangers(self, folder: Path) -> list[str]:
        renders = folder / "renders"
        if not renders.is_dir() or renders.is_symlink():
            return super()._strangers(folder)
        out = [s for s in super()._strangers(folder) if not s.startswith("renders")]
        out += [f"renders/{n}" for n in sorted(os.listdir(renders)) if not n.isdigit()]
        return out


#: A dataset folder, as an earlier one is recognised (replaced without ``overwrite``).
OUTPUT = _DatasetKind(
    name="dataset",
    marker=MARKER,
    kind="flickervideo dataset",
    files=(r"report\.html",),
    folders={"index": r"part-\d{6}\.parquet"},
)


@dataclass(frozen=True)
class DatasetResult:
    """What :func:`run_dataset` wrote: the folder, configurations, index rows, time, engine."""

    folder: Path
    n: int
    rows: int
    seconds: float  # in all (:attr:`~flickervideo.sweep.clock.RunTiming.total_s`)
    engine: str
    rendered: int = 0  # configurations rendered by this run's chunks (fewer when resumed)
    timing: RunTiming | None = None


def _estimate(plan: DatasetPlan) -> int:
    """Bytes of one render (configuration 0's size, frames and formats), an upper estimate.

    Each format's writer estimates its output
    (:meth:`~flickervideo.io.writers.Writer.estimate_bytes`).
    """
    cam = plan.config_scene(0).camera
    return int(sum(WRITERS[f].estimate_bytes(cam) for f in plan.formats)) + _RECORD_BYTES


def _check_size(plan: DatasetPlan, target: Path, yes: bool) -> None:
    total = plan.n * _estimate(plan)
    parent = next(p for p in [target, *target.parents] if p.exists())
    free = shutil.disk_usage(parent).free
    if (plan.n > _MAX_RENDERS or total > free / 2) and not yes:
        raise ParameterError(
            f"dataset {plan.name!r}: {plan.n} renders, about {total / 1e9:.2f} GB against "
            f"{free / 1e9:.1f} GB free on {parent}; pass --yes to run it anyway"
        )


def _start(
    plan: DatasetPlan, target: Path, real: Path, *, resume: bool, overwrite: bool
) -> tuple[Path, list[Chunk]]:
    """The partial folder (new, or the killed run's when resuming) and the chunks."""
    state = {"fingerprint": plan.fingerprint(), "chunk_size": plan.chunk_size}
    partial = open_partial(
        target,
        real,
        kind=OUTPUT,
        suffix=_PARTIAL,
        state=state,
        resume=resume,
        overwrite=overwrite,
        folders=("index", "renders"),
        made_from="campaign file, scene",
        on_error=lambda folder, exc: _keep_or_remove(folder, exc, target),
    )
    return partial, chunk_ranges(plan.n, plan.chunk_size)


def _done(index: Path, chunks: list[Chunk]) -> set[int]:
    """The chunks whose index part is whole (parts are written atomically: present is whole)."""
    import pyarrow.parquet as pq

    out = set()
    for i, _, _ in chunks:
        part = index / f"part-{i:06d}.parquet"
        try:
            if part.is_file():
                pq.read_metadata(part)
                out.add(i)
        except Exception:  # a damaged part: its chunk is done again
            part.unlink(missing_ok=True)
    return out


def _verified(plan: DatasetPlan, partial: Path, chunks: list[Chunk], done: set[int]) -> set[int]:
    """The indexed chunks whose renders are all finished; the others' parts are removed."""
    out = set()
    for i, s, e in chunks:
        if i not in done:
            continue
        if all(
            is_finished(partial / render_folder(c), plan.config_scene(c), plan.formats)
            for c in range(s, e)
        ):
            out.add(i)
        else:  # a render was damaged or removed: the chunk is done again
            (partial / "index" / f"part-{i:06d}.parquet").unlink(missing_ok=True)
    return out


def _in_process(
    payload: str, folder: str, todo: Sequence[Chunk]
) -> Iterator[tuple[int, int, bytes]]:
    for i, s, e in todo:
        yield i, e - s, render_chunk(payload, s, e, folder)


def run_dataset(
    plan: DatasetPlan,
    out_dir: str | os.PathLike[str],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    overwrite: bool = False,
    yes: bool = False,
    progress: Callable[[int], None] | None = None,
    phase: Callable[[str, int, str], None] | None = None,
    command: list[str] | None = None,
) -> DatasetResult:
    """Render a dataset into ``out_dir``: ``renders/``, ``index/`` and ``dataset.json``.

    Parameters
    ----------
    plan : DatasetPlan
        From :func:`~flickervideo.dataset.load_dataset`.
    out_dir : path-like
        The folder; an earlier dataset there is replaced, anything else needs ``overwrite``.
    workers : int, optional
        1: in this process; N > 1: a local cluster of N processes; default the number of cores.
    scheduler : str, optional
        The address of an existing Dask scheduler (``tcp://host:port``) instead; its workers
        must see ``out_dir``'s file system at the same path.
    resume : bool
        Continue the unfinished dataset of the same file in ``.<name>.dataset-partial``.
    yes : bool
        Run a dataset whose renders would not fit comfortably on the disk.
    progress : callable, optional
        Called first with the number of configurations an earlier, killed run indexed (0 for a
        fresh dataset), then with that of each chunk as it finishes.
    phase : callable, optional
        ``phase(what, total, unit)`` as each phase begins: starting a cluster (``total`` 0),
        ``"rendering"`` (the configurations, counted by ``progress``).

    Returns
    -------
    DatasetResult

    Raises
    ------
    ParameterError
        For ``workers`` < 1, a dataset too large without ``yes``, or a configuration whose
        scene is refused (naming it).
    InputError
        For a target that cannot be written, or ``resume`` without an unfinished dataset.
    """
    timing = RunTiming(work="rendering", unit="renders", items=plan.n)
    if workers is not None and workers < 1:
        raise ParameterError(f"workers must be >= 1, got {workers}")
    target = Path(out_dir)
    _check_size(plan, target, yes)
    check_target(target, kind=OUTPUT, overwrite=overwrite)  # refused before any lock or folder
    with reserve(target) as real:
        partial, chunks = _start(plan, target, real, resume=resume, overwrite=overwrite)
        try:
            engine = _evaluate(plan, partial, chunks, workers, scheduler, progress, phase, timing)
            rows = _finish(partial)
        except BaseException as exc:
            _keep_or_remove(partial, exc, target)
            raise
        record = _record(plan, len(chunks), engine, timing.finish(), rows, command)
        publish_partial(
            partial,
            real,
            marker=MARKER,
            record=record,
            on_error=lambda folder, exc: _keep_or_remove(folder, exc, target),
        )
    assert timing.total_s is not None
    return DatasetResult(target, plan.n, rows, timing.total_s, engine, timing.done, timing)


def _record(
    plan: DatasetPlan,
    chunks: int,
    engine: str,
    timing: RunTiming,
    rows: int,
    command: list[str] | None,
) -> dict[str, object]:
    """The content of ``dataset.json``: the resolved input, the counts, engine and versions."""
    return {
        "kind": "flickervideo dataset",
        "dataset": plan.declaration(),
        "scene": plan.scene,
        "scene_resolved": plan.resolved,
        "configurations": plan.n,
        "index_rows": rows,
        "space": plan.space.kind,
        "axes": list(plan.space.paths),
        "formats": list(plan.formats),
        "metrics": list(plan.metrics),
        "seed": plan.seed,
        "seeds": "as swept" if plan.seed_swept else
                 "configuration i: SeedSequence([seed, i]).generate_state(1)[0]",
        "chunking": {"chunk_size": plan.chunk_size, "chunks": chunks},
        "engine": engine,
        "seconds": timing.total_s,
        "timing": timing.record(),
        "renders": "renders/<config_id>/: one render folder per configuration (run.json)",
        "index": "index/: Parquet, one row per configuration and ROI (pyarrow.parquet.read_table)",
        **provenance(command=command),
    }  # fmt: skip


def _evaluate(
    plan: DatasetPlan,
    partial: Path,
    chunks: list[Chunk],
    workers: int | None,
    scheduler: str | None,
    progress: Callable[[int], None] | None,
    phase: Callable[[str, int, str], None] | None,
    timing: RunTiming,
) -> str:
    """Run the chunks without an index part, timed into ``timing``: the engine's name."""
    index = partial / "index"
    done = _verified(plan, partial, chunks, _done(index, chunks))
    todo = [c for c in chunks if c[0] not in done]
    payload, where = plan_payload(plan), str(partial.resolve())
    with open_engine(
        render_chunk,
        todo,
        in_process=functools.partial(_in_process, payload, where),
        head=(payload,),
        tail=(where,),
        workers=min(workers or os.cpu_count() or 1, len(todo)),  # no more workers than chunks
        scheduler=scheduler,
        prefix="ds",
        starting=None if phase is None else lambda what: phase(what, 0, ""),
    ) as engine:
        if phase is not None:
            phase("rendering", plan.n, "config")
        timing.cluster_s = engine.start_s
        timing.work_s, timing.done = write_parts(
            engine.stream, index, n=plan.n, todo=todo, progress=progress
        )
    timing.cluster_stop_s = engine.stop_s
    return engine.name


def _finish(partial: Path) -> int:
    """Remove what killed runs left in ``renders/`` and ``index/``; return the index's rows."""
    import pyarrow.parquet as pq

    renders = partial / "renders"
    for name in os.listdir(renders):
        if not name.isdigit():  # a killed render's temporary folder or lock: all are done now
            p = renders / name
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
    index = partial / "index"
    for p in index.iterdir():  # a part a killed client was writing
        if not p.name.startswith("part-"):
            p.unlink(missing_ok=True)
    return sum(pq.read_metadata(p).num_rows for p in sorted(index.glob("part-*.parquet")))


def _keep_or_remove(partial: Path, exc: BaseException, target: Path) -> None:
    """After a failure: keep the partial folder when it has renders or parts, else remove it.

    A full disk is reported as such (an :class:`InputError` naming the target).
    """
    kept = any((partial / "index").glob("part-*.parquet")) or any(
        n.isdigit() for n in os.listdir(partial / "renders")
    ) if (partial / "renders").is_dir() else False  # fmt: skip
    if not kept:
        shutil.rmtree(partial, ignore_errors=True)
    full = no_space(exc)
    if full is not None:
        said = f"what was finished is kept in {partial} for --resume" if kept else (
            "nothing was left behind"
        )  # fmt: skip
        raise InputError(f"{target}: not written: {full}; {said}") from None
