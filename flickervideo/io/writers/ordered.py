"""Writing frames in the background, in order, a bounded number of frames ahead.

Exports :class:`OrderedWriter`. OpenEXR and the video encoders release the GIL, so writing frame
k on another thread overlaps the integrals and compositing of frame k + 1; the queue is bounded,
so memory stays at a few frames whatever the video's length. The thread pool's module is
imported when a writer starts, not with the writer registry.
"""

from __future__ import annotations

import contextlib
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from concurrent.futures import Future

__all__ = ["OrderedWriter"]


class OrderedWriter:
    """Run ``fn(k, frame)`` on one background thread, in order, at most ``depth`` frames ahead.

    The first error of the thread is raised in the caller.
    """

    def __init__(self, fn: Callable[[int, Any], None], *, depth: int = 2) -> None:
        from concurrent.futures import ThreadPoolExecutor

        self._fn = fn
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="flickervideo-writer")
        self._pending: deque[Future[None]] = deque()
        self._depth = depth

    def put(self, k: int, frame: Any) -> None:
        """Queue frame ``k``; wait while ``depth`` frames are pending."""
        while len(self._pending) >= self._depth:
            self._pending.popleft().result()
        self._pending.append(self._pool.submit(self._fn, k, frame))

    def finish(self) -> None:
        """Wait for every queued frame."""
        while self._pending:
            self._pending.popleft().result()

    def cancel(self) -> None:
        """Drop the queued frames (the running one ends)."""
        for f in self._pending:
            f.cancel()
        for f in self._pending:
            if not f.cancelled():
                # the caller's error is the one to report; the running write just ends
                with contextlib.suppress(BaseException):
                    f.result()
        self._pending.clear()

    def __enter__(self) -> OrderedWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self._pool.shutdown(wait=True)
