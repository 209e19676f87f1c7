"""Who is writing what: a lock per output target, and the owner of each temporary folder.

Exports :func:`hold`, :func:`claim`, :func:`is_stale` and :data:`OWNER`.

- :func:`hold` takes ``fcntl.flock`` on ``.<name>.lock`` beside a target for as long as a run
  writes it (exclusive) or reads it (shared): a second run into the same target refuses at
  once, naming the process that holds it; the file records that process (pid, host, start
  time, command) and is removed when the run ends. Holding is re-entrant within a process.
- :func:`claim` puts the owner record :data:`OWNER` into a new temporary folder and locks it;
  :func:`is_stale` tells a temporary folder whose owner is gone (its lock is free, or it has no
  record) from one a live process is still writing. The kernel drops a dead process's locks,
  even after SIGKILL, so a lock, not the pid, is what decides.

Where the file system has no locks (``ENOLCK``, ``EOPNOTSUPP``), the record decides: its
process is alive if it runs on this host with the same pid and start time.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import socket
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ..errors import InputError
from .atomic import hidden_name

__all__ = ["OWNER", "claim", "hold", "is_stale"]

#: The owner record inside a temporary folder (removed before the folder is published).
OWNER = ".flickervideo-owner"

_NO_LOCKS = frozenset({errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EINVAL})
_HELD: dict[str, list[Any]] = {}  # lock path -> [fd, count, shared]


def _start_time(pid: int) -> str | None:
    """The start time of process ``pid`` in clock ticks since boot (Linux), or ``None``."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text.rsplit(")", 1)[-1].split()[19]  # field 22, counted after the command's name


def _record(mode: str) -> dict[str, Any]:
    return {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "started": _start_time(os.getpid()),
        "mode": mode,
        "command": " ".join(sys.argv),
    }


def _write_record(fd: int, mode: str) -> None:
    data = json.dumps(_record(mode)).encode("utf-8", "backslashreplace")
    with contextlib.suppress(OSError):  # a full disk: the lock holds without its record
        os.ftruncate(fd, 0)
        os.pwrite(fd, data, 0)


def _read_record(fd: int) -> dict[str, Any]:
    try:
        data = os.pread(fd, 65536, 0)
        rec = json.loads(data.decode("utf-8", "replace"))
    except (OSError, ValueError):
        return {}
    return rec if isinstance(rec, dict) else {}


def _alive(rec: dict[str, Any]) -> bool:
    """Whether the process of a record still runs (unknown hosts count as alive)."""
    pid = rec.get("pid")
    if not isinstance(pid, int):
        return False
    if rec.get("host") != socket.gethostname():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    started = rec.get("started")
    return started is None or _start_time(pid) in (None, started)


def _busy(target: Path, rec: dict[str, Any]) -> InputError:
    pid = rec.get("pid")
    who = f"pid {pid}" if pid else "pid unknown"
    if rec.get("host") and rec.get("host") != socket.gethostname():
        who += f" on {rec['host']}"
    doing = "reading" if rec.get("mode") == "reading" else "writing"
    command = f" ({rec['command']})" if rec.get("command") else ""
    return InputError(
        f"{target}: another flickervideo process ({who}){command} is {doing} it; wait for it to "
        "finish, or choose another output"
    )


def _open_locked(lock: Path, target: Path, shared: bool) -> int | None:
    """An open, locked file at ``lock`` (``None``: a reader where no lock can be made)."""
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            if shared:  # a reader of a read-only place does without
                return None
            raise InputError(
                f"{target}: cannot create the lock file {lock.name}: {exc.strerror}"
            ) from None
        try:
            fcntl.flock(fd, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
        except BlockingIOError:
            rec = _read_record(fd)
            os.close(fd)
            raise _busy(target, rec) from None
        except OSError as exc:
            if exc.errno not in _NO_LOCKS:
                os.close(fd)
                raise
            rec = _read_record(fd)
            if rec.get("pid") != os.getpid() and _alive(rec):
                os.close(fd)
                raise _busy(target, rec) from None
        try:  # the file locked must still be the one at the path: a holder removes it on leaving
            same = os.stat(lock).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)


def _release(fd: int, lock: Path, shared: bool) -> None:
    if shared:  # the last reader removes the file; while others read, it stays
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            return
    with contextlib.suppress(OSError):
        os.unlink(lock)
    os.close(fd)


@contextlib.contextmanager
def hold(
    target: str | os.PathLike[str],
    *,
    shared: bool = False,
    shown: str | os.PathLike[str] | None = None,
) -> Iterator[None]:
    """Hold the lock of ``target`` (a resolved path) inside the block.

    Messages name ``shown`` (the path as the user gave it), or ``target``.

    Raises
    ------
    InputError
        When another process holds it (naming that process), or the lock file cannot be made.
    """
    lock = hidden_name(Path(target), "lock", unique=False)
    t = Path(target if shown is None else shown)
    key = os.path.abspath(lock)
    held = _HELD.get(key)
    if held is not None and (shared or not held[2]):
        held[1] += 1  # already ours (an exclusive lock covers reading too)
        try:
            yield
        finally:
            held[1] -= 1
        return
    if held is not None:
        raise InputError(f"{t}: this process reads it and cannot write it at the same time")
    fd = _open_locked(lock, t, shared)
    if fd is None:
        yield
        return
    _write_record(fd, "reading" if shared else "writing")
    _HELD[key] = [fd, 1, shared]
    try:
        yield
    finally:
        del _HELD[key]
        _release(fd, lock, shared)


def claim(folder: Path) -> int:
    """Write and lock the owner record of the new temporary ``folder``; return its descriptor.

    Close the descriptor when the folder is published or removed.
    """
    fd = os.open(folder / OWNER, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as exc:
        if exc.errno not in _NO_LOCKS:
            os.close(fd)
            raise
    _write_record(fd, "writing")
    return fd


def is_stale(folder: Path) -> bool:
    """Whether no live process owns the temporary ``folder`` (call it holding the target's lock)."""
    try:
        fd = os.open(folder / OWNER, os.O_RDWR | os.O_CLOEXEC)
    except FileNotFoundError:
        return True  # no record: its maker died before writing it, or it was being removed
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except BlockingIOError:
        return False
    except OSError:
        return not _alive(_read_record(fd))
    finally:
        os.close(fd)
