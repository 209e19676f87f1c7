"""The frame loop of a render on every core: frames made and EXR files written in parallel.

Exports :func:`check_threads`, :func:`default_threads` and :func:`run_frames`. With N threads,
a pool of N threads makes the frames (the sensor chain, compositing, display and lossless
codes: numpy, OpenCV and the random generators release the GIL) and writes the writers that
take frames in any order (EXR: one file a frame, compressed by OpenEXR outside the GIL); the
writers that need the frames in order (the videos, the manifest) get them on one more thread,
in order. A frame depends on its index and row integrals alone (its noise comes from its own
generator), so the files are bit-identical whatever N is. A bounded number of frames is in
flight, so memory does not grow with the video's length. With one thread, frames are made on
the calling thread and written on one background thread, as before. Every thread has ended
when :func:`run_frames` returns or raises, so the caller may remove the folder at once.
"""

from __future__ import annotations

import functools
import os
from collections import deque
from collections.abc import Callable, Collection, Iterable, Sequence
from concurrent.futures import Future, ThreadPoolExecutor

from ..errors import ParameterError
from ..io.writers import FramePlanes, OrderedWriter, Writer
from .frames import FrameJob, frame_planes
from .plan import RenderPlan

__all__ = ["check_threads", "default_threads", "run_frames"]


def default_threads() -> int:
    """The cores this process may run on."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not on Linux
        return max(os.cpu_count() or 1, 1)


def check_threads(threads: int | None) -> int:
    """``threads``, or all cores for None; refuses anything below 1."""
    if threads is None:
        return default_threads()
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ParameterError.of("threads", f"must be a whole number >= 1, got {threads!r}")
    return threads


def run_frames(
    plan: RenderPlan,
    jobs: Iterable[FrameJob],
    writers: Sequence[Writer],
    *,
    needs: Collection[str],
    threads: int,
    progress: Callable[[], None] | None = None,
) -> None:
    """Make every frame of ``jobs`` and hand it to every writer, on ``threads`` threads.

    Writers whose ``ordered`` is False (EXR) may be handed frames out of order and from
    several threads at once; the others get every frame in order, from one thread. ``needs``
    names the products each frame is made into (:func:`~flickervideo.render.frames.frame_planes`).
    The first error of any thread is raised here, after the frames in flight have ended.
    """
    make = functools.partial(frame_planes, plan, needs=needs)
    tick = progress or (lambda: None)
    if threads == 1:
        _run_serial(make, jobs, writers, tick)
        return
    anywhere = [w for w in writers if not w.ordered]
    in_order = [w for w in writers if w.ordered]

    def write_in_order(k: int, frame: FramePlanes) -> None:
        for w in in_order:
            w.write(k, frame)

    made: deque[Future[FramePlanes]] = deque()
    written: deque[Future[None]] = deque()
    pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="flickervideo-frame")

    def hand_on() -> None:
        frame = made.popleft().result()
        for w in anywhere:
            written.append(pool.submit(w.write, frame.k, frame))
        queue.put(frame.k, frame)
        while len(written) > threads * max(len(anywhere), 1):
            written.popleft().result()
        tick()

    with OrderedWriter(write_in_order, depth=2) as queue:
        try:
            for job in jobs:
                made.append(pool.submit(make, job))
                if len(made) >= threads:
                    hand_on()
            while made:
                hand_on()
            while written:
                written.popleft().result()
            queue.finish()
        except BaseException:
            for fut in made:
                fut.cancel()
            for done in written:
                done.cancel()
            queue.cancel()
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _run_serial(
    make: Callable[[FrameJob], FramePlanes],
    jobs: Iterable[FrameJob],
    writers: Sequence[Writer],
    tick: Callable[[], None],
) -> None:
    """Frames made on this thread, written in order on one background thread."""

    def write(k: int, frame: FramePlanes) -> None:
        for w in writers:
            w.write(k, frame)

    with OrderedWriter(write, depth=2) as queue:
        try:
            for job in jobs:
                frame = make(job)
                queue.put(frame.k, frame)
                tick()
            queue.finish()
        except BaseException:
            queue.cancel()
            raise
