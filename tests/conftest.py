"""Fixtures shared by the test modules: a real Dask cluster of separate processes.

``cluster`` starts a ``dask scheduler`` and two single-threaded ``dask worker`` processes
(once per module that asks for it) and yields the scheduler's address; the sweep and dataset
tests send their chunks there, as a user's own cluster would get them. Before anything imports
numpy, the kernels are pinned (``tests/_pins.py``) so that the digests hold on any x86-64-v3.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest
from _pins import pin_kernels
from _ports import free_port

# before numpy is imported (by a test module or a plug-in): it reads them when it loads
assert "numpy" not in sys.modules, "numpy was imported before tests/conftest.py"
pin_kernels(os.environ)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """The address of a scheduler with two single-threaded workers (another working folder)."""
    from distributed import Client

    here = tmp_path_factory.mktemp("dask")
    port = free_port()
    addr = f"tcp://127.0.0.1:{port}"
    scheduler = f"-m distributed.cli.dask_scheduler --host 127.0.0.1 --port {port} --no-dashboard"
    worker = f"-m distributed.cli.dask_worker {addr} --nworkers 1 --nthreads 1 --no-dashboard"
    commands = [[sys.executable, *c.split()] for c in (scheduler, worker, worker)]
    procs: list[subprocess.Popen[bytes]] = []
    logs = []
    try:
        for i, command in enumerate(commands):
            log = open(here / f"log{i}.txt", "wb")  # closed in the finally
            logs.append(log)
            procs.append(subprocess.Popen(command, cwd=here, stdout=log, stderr=log))
        deadline = time.monotonic() + 60
        workers = 0
        while workers < 2:
            dead = [p.args for p in procs if p.poll() is not None]
            if dead or time.monotonic() > deadline:
                text = "\n".join((here / f"log{i}.txt").read_text() for i in range(len(procs)))
                pytest.fail(
                    f"the Dask cluster did not start ({workers} workers; dead: {dead}):\n"
                    f"{text[-3000:]}"
                )
            try:
                with Client(addr, timeout="5s") as client:
                    workers = len(client.scheduler_info()["workers"])
            except OSError:
                pass
            if workers < 2:
                time.sleep(0.2)
        yield addr
    finally:  # the workers first: with their scheduler gone they wait to reconnect
        for group in (procs[1:], procs[:1]):
            for p in group:
                p.terminate()
            for p in group:
                try:
                    p.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait(timeout=15)
        for log in logs:
            log.close()
