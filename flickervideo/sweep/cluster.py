"""Chunks of work on Dask: a local cluster or an existing scheduler, a bounded number in flight.

Exports :data:`WORKER_ENVIRON`, :func:`chunk_ranges`, :func:`map_chunks` and
:func:`write_part`, shared by sweeps (a chunk of configurations evaluated) and datasets (a
chunk of configurations rendered). Results are yielded as chunks finish, so the client writes
each as its Parquet part (atomically: a part is whole or absent) and memory holds a few chunks
whatever the run's size.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = ["WORKER_ENVIRON", "chunk_ranges", "map_chunks", "write_part"]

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
    head: Sequence[Any] = (),
    tail: Sequence[Any] = (),
    workers: int = 0,
    scheduler: str | None = None,
    prefix: str = "chunk",
) -> Iterator[tuple[int, int, Any]]:
    """Run ``fn(*head, start, stop, *tail)`` for every chunk on Dask; yield as they finish.

    Parameters
    ----------
    fn : callable
        Importable by the workers (a module-level function).
    chunks : sequence of (index, start, stop)
        The chunks, ids ``start .. stop - 1``.
    head, tail : sequence
        Arguments before and after the chunk's ids.
    workers : int
        Processes of a new local cluster (ignored with ``scheduler``).
    scheduler : str, optional
        An existing scheduler's address (``tcp://HOST:PORT``).
    prefix : str
        The tasks' key prefix (keys are unique to this call: another run on the same scheduler
        has chunks 0, 1, ... too).

    Yields
    ------
    (index, configurations, result)
        In the order the chunks finish; at most two chunks a worker are in flight.
    """
    from dask.distributed import as_completed

    client, cluster = _client(workers, scheduler)
    try:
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
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
