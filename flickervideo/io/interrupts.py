"""SIGINT, SIGTERM and SIGHUP as one exception, so that every signal cleans up as Ctrl-C does.

Exports :class:`Interrupted`, :func:`handle_signals`, :func:`deferred` and :func:`received`.

A command run by :func:`flickervideo.cli.main` turns each of the three signals into
:class:`Interrupted` (a :class:`KeyboardInterrupt`, so every ``except KeyboardInterrupt`` and
every ``except BaseException`` clean-up sees it) raised in the main thread: the temporary
folders and files of the outputs being written are removed on the way out, exactly as for
Ctrl-C. The exit status is 128 + the signal's number (130, 143, 129), as a shell reports a
process that signal stopped.

A signal that arrives inside :func:`deferred` (publishing a finished output, removing a
temporary one) is held until the block ends, so that the clean-up itself is not cut short.
SIGKILL cannot be caught: what it leaves is removed by the next run into the same target
(:mod:`~flickervideo.io.outdir`).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Any

__all__ = ["Interrupted", "deferred", "handle_signals", "received"]

#: The signals handled, in the order their handlers are installed.
SIGNALS = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n))


class Interrupted(KeyboardInterrupt):
    """The run was stopped by a signal; ``signum`` is its number, ``name`` e.g. ``"SIGTERM"``."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum
        self.name = signal.Signals(signum).name

    @property
    def exit_status(self) -> int:
        """128 + the signal's number, as a shell reports it."""
        return 128 + self.signum


class _State:
    def __init__(self) -> None:
        self.depth = 0  # nesting of deferred() blocks
        self.pending: int | None = None  # a signal held by deferred()
        self.first: int | None = None  # the first signal of the run


_state = _State()


def _handler(signum: int, frame: FrameType | None) -> None:
    if _state.first is None:
        _state.first = signum
    if _state.depth:
        _state.pending = _state.pending or signum
        return
    raise Interrupted(signum)


def received() -> int | None:
    """The first signal received while :func:`handle_signals` was active (``None``: none)."""
    return _state.first


@contextlib.contextmanager
def handle_signals() -> Iterator[None]:
    """Raise :class:`Interrupted` on SIGINT, SIGTERM and SIGHUP inside the block.

    Only the main thread can install signal handlers; elsewhere the block changes nothing.
    The previous handlers are restored when the block ends.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous: dict[int, Any] = {}
    _state.first = _state.pending = None
    try:
        for s in SIGNALS:
            previous[s] = signal.signal(s, _handler)
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


@contextlib.contextmanager
def deferred(*, reraise: bool = True) -> Iterator[None]:
    """Hold signals until the block ends; then raise the one held (``reraise``), if any.

    A block that runs while an exception is already on its way out (a clean-up) should pass
    ``reraise=False``: the signal then only stops what comes after.
    """
    _state.depth += 1
    try:
        yield
    except BaseException:
        _leave()  # the exception on its way out stops the run anyway
        raise
    held = _leave()
    if held is not None and reraise:
        raise Interrupted(held)


def _leave() -> int | None:
    """Leave a deferred block: the signal it held, unless an outer block holds it on."""
    _state.depth -= 1
    held, _state.pending = _state.pending, None
    if held is not None and _state.depth:
        _state.pending = held  # the outer block raises it
        return None
    return held
