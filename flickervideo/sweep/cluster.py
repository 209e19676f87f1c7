"""Chunks of work on Dask: a local cluster or an existing scheduler, a bounded number in flight.

Exports :data:`WORKER_ENVIRON`, :class:`Engine`, :func:`chunk_ranges`, :func:`open_partial`,
:func:`open_engine`, :func:`map_chunks`, :func:`write_part`, :func:`write_parts` and
:func:`publish_partial`, shared by
sweeps (a chunk of configurations evaluated) and datasets (a chunk of configurations rendered).
A run is built in a partial folder beside its target, stamped with what it was made from so
that ``resume`` continues only the same run. The engine starts (a cluster, timed and announced,
since it takes seconds) before the first chunk is asked for. Results are yielded as chunks
finish, so the client writes each as its Parquet part (atomically: a part is whole or absent)
and memory holds a few chunks whatever the run's size.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import time
import uuid
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..io.atomic import hidden_name
from ..io.outdir import OutputKind, check_target, publish, remove_stale
from ..io.provenance import write_json

__all__ = [
    "WORKER_ENVIRON",
    "Chunk",
    "Engine",
    "chunk_ranges",
    "map_chunks",
    "open_engine",
    "open_partial",
    "publish_partial",
    "write_part",
    "write_parts",
]

#: A chunk: (index, first id, id after the last).
Chunk = tuple[int, int, int]

#: The local cluster's worker environment. Dask sets glibc's trim threshold to 64 KiB, which
#: also freezes the mmap threshold at 128 KiB: every batch's MB-sized temporary would then be
#: a fresh mmap, page-faulted anew, and a chunk takes 1.7x as long as in this process.
WORKER_ENVIRON = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": 256 * 2**20,
    "distributed.nanny.pre-spawn-environ.MALLOC_MMAP_THRESHOLD_": 32 * 2**20,
}


def chunk_ranges(n: int, size: int) -> list[tuple[int, int, int]]:
    """The chunks ``(index, start, stop)`` of ids ``0 .. n - 1``, ``size`` ids each."""
    return [(i, s, min(s + size, n)) for i, s in enumerate(range(0, n, size))]


def open_partial(
    target: Path,
    real: Path,
    *,
    kind: OutputKind,
    suffix: str,
    state: Mapping[str, Any],
    resume: bool,
    overwrite: bool,
    folders: Sequence[str],
    made_from: str,
    on_error: Callable[[Path, BaseException], None],
) -> Path:
    """The partial folder of a run into ``target`` (``real``: its resolved path).

    A new one (``.<name>.<suffix>``, holding ``folders`` and ``partial.json`` with ``state``),
    or with ``resume`` the killed run's, whose stamp must equal ``state``. A failure while
    making it goes to ``on_error(partial, exc)`` before it is raised.

    Raises
    ------
    InputError
        For ``resume`` without an unfinished run, or one made from other input
        (``made_from``: ``"sweep file"``, ...) or chunking.
    """
    what = kind.name
    check_target(target, kind=kind, overwrite=overwrite, target=real)
    remove_stale(real)
    partial = hidden_name(real, suffix, unique=False)
    stamp = partial / "partial.json"
    if resume and stamp.is_file():
        if json.loads(stamp.read_text(encoding="utf-8")) != state:
            raise InputError(
                f"{partial}: the unfinished {what} there was made from another {made_from} or "
                "chunking; run without --resume to start again"
            )
        return partial
    if resume:
        raise InputError(f"{target}: no unfinished {what} to resume ({partial} does not exist)")
    shutil.rmtree(partial, ignore_errors=True)
    try:
        for name in folders:
            (partial / name).mkdir(parents=True)
        write_json(stamp, dict(state))
    except OSError as exc:
        on_error(partial, exc)
        raise
    return partial


def publish_partial(
    partial: Path,
    real: Path,
    *,
    marker: str,
    record: Mapping[str, Any],
    on_error: Callable[[Path, BaseException], None],
) -> None:
    """Write the run's record into ``partial``, drop its stamp and move it into place.

    A failure goes to ``on_error(partial, exc)`` before it is raised.
    """
    try:
        write_json(partial / marker, dict(record))
        (partial / "partial.json").unlink()
        publish(partial, real)
    except OSError as exc:
        on_error(partial, exc)
        raise


@dataclass
class Engine:
    """Where a run's chunks go: its name for the record, the results' stream, its times."""

    name: str
    stream: Iterator[tuple[int, int, Any]]
    start_s: float | None  # seconds to start the cluster or reach the scheduler; None: here
    stop_s: float | None = None  # seconds to stop a local cluster (set when it has stopped)


@contextlib.contextmanager
def open_engine(
    fn: Callable[..., Any],
    todo: Sequence[Chunk],
    *,
    in_process: Callable[[Sequence[Chunk]], Iterator[tuple[int, int, Any]]],
    head: Sequence[Any] = (),
    tail: Sequence[Any] = (),
    workers: int | None,
    scheduler: str | None,
    prefix: str = "chunk",
    starting: Callable[[str], None] | None = None,
) -> Iterator[Engine]:
    """Start where the chunks run; yield it with the stream of their results; close it on exit.

    A ``scheduler``'s cluster; this process (``in_process(todo)``) for one worker or one
    chunk; else a local cluster of ``workers`` processes (default: the cores). Before a cluster
    is started or reached, and before a local cluster is stopped, ``starting`` is told what is
    being done ("starting a local Dask cluster of 2 processes", "stopping the cluster"); both
    take seconds, and are timed into the engine.
    """
    n_workers = workers or os.cpu_count() or 1
    if scheduler is None and (n_workers == 1 or len(todo) <= 1):
        yield Engine("in-process", in_process(todo), None)
        return
    if scheduler is not None:
        name, what = f"dask scheduler {scheduler}", f"connecting to the Dask scheduler {scheduler}"
    else:
        name = f"local dask cluster of {n_workers} processes"
        what = f"starting a local Dask cluster of {n_workers} processes"
    if starting is not None:
        starting(what)
    t = time.perf_counter()
    client, cluster = _client(n_workers, scheduler)
    engine = Engine(name, map_chunks(fn, todo, client=client, head=head, tail=tail,
                                     prefix=prefix), time.perf_counter() - t)  # fmt: skip
    try:
        yield engine
    finally:
        if cluster is not None and starting is not None:
            starting("stopping the cluster")
        t = time.perf_counter()
        client.close()
        if cluster is not None:
            cluster.close()
            engine.stop_s = time.perf_counter() - t


def write_parts(
    stream: Iterable[tuple[int, int, Any]],
    folder: Path,
    *,
    n: int,
    todo: Sequence[Chunk],
    progress: Callable[[int], None] | None,
) -> tuple[float, int]:
    """Write each chunk of ``stream`` as its part in ``folder``: (seconds, configurations).

    ``progress`` is called first with the configurations done before (``n`` less those of
    ``todo``), then with each chunk's as it is written.
    """
    count = sum(e - s for _, s, e in todo)
    t = time.perf_counter()
    if progress is not None:
        progress(n - count)
    for i, size, data in stream:
        write_part(folder, i, data)
        if progress is not None:
            progress(size)
    return time.perf_counter() - t, count


def write_part(folder: Path, index: int, data: bytes | Any) -> None:
    """Write chunk ``index``'s table (Arrow IPC bytes or a table) as ``part-NNNNNN.parquet``.

    Written under a hidden name and moved into place, so a part is whole or absent.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.ipc.open_stream(data).read_all() if isinstance(data, bytes) else data
    final = folder / f"part-{index:06d}.parquet"
    tmp = folder / f".part-{index:06d}.parquet.partial"
    try:
        pq.write_table(table, tmp)
        os.replace(tmp, final)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _client(workers: int, scheduler: str | None) -> tuple[Any, Any]:
    """A Dask client of a new local cluster (``scheduler`` None) or of an existing one."""
    import logging

    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler is None:
        with dask.config.set(WORKER_ENVIRON):
            cluster = LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                # no dashboard, but the scheduler's HTTP server (health routes) still starts:
                # on 8787 by default, warning and moving when that is taken (another cluster)
                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                silence_logs=logging.ERROR,
            )
        return Client(cluster), cluster
    try:
        return Client(scheduler, timeout="10s"), None
    except OSError as exc:
        raise InputError(f"{scheduler}: no Dask scheduler answers there: {exc}") from None
    except ValueError as exc:  # a malformed address: no port, an unknown scheme
        raise InputError(
            f"{scheduler}: not a Dask scheduler address (tcp://HOST:PORT): {exc}"
        ) from None


def map_chunks(
    fn: Callable[..., Any],
    chunks: Sequence[tuple[int, int, int]],
    *,
    client: Any,
    head: Sequence[Any] = (),
    tail: Sequence[Any] = (),
    prefix: str = "chunk",
) -> Iterator[tuple[int, int, Any]]:
    """Run ``fn(*head, start, stop, *tail)`` for every chunk on Dask; yield as they finish.

    Parameters
    ----------
    fn : callable
        Importable by the workers (a module-level function).
    chunks : sequence of (index, start, stop)
        The chunks, ids ``start .. stop - 1``.
    client : dask.distributed.Client
        The cluster's client (:func:`open_engine` starts and closes it).
    head, tail : sequence
        Arguments before and after the chunk's ids.
    prefix : str
        The tasks' key prefix (keys are unique to this call: another run on the same scheduler
        has chunks 0, 1, ... too).

    Yields
    ------
    (index, configurations, result)
        In the order the chunks finish; at most two chunks a worker are in flight.
    """
    from dask.distributed import as_completed

    n_workers = max(len(client.scheduler_info()["workers"]), 1)
    pending = list(reversed(chunks))
    size = {i: e - s for i, s, e in chunks}
    run = uuid.uuid4().hex
    futures = as_completed()

    def submit() -> None:
        i, s, e = pending.pop()
        key = f"{prefix}-{run}-{i}"
        futures.add(client.submit(fn, *head, s, e, *tail, key=key, pure=False))

    for _ in range(min(2 * n_workers, len(pending))):
        submit()
    for fut in futures:
        i = int(fut.key.rsplit("-", 1)[1])
        yield i, size[i], fut.result()
        if pending:
            submit()
