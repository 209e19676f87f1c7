"""A small terminal progress bar: items done, the rate and the time left, on stderr.

Exports :class:`Progress` (one bar) and :class:`Phases` (a command's phases, one labelled line
or bar each: starting the cluster, evaluating, drawing the report). On a terminal a bar redraws
in place; otherwise (logs, CI) it prints a line at every tenth of the work, so captured output
stays short.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Phases", "Progress"]


class Progress:
    """Report ``done / total`` items of some work under a label.

    Parameters
    ----------
    total : int
        Number of items.
    label : str
        What is being done ("study p2020", "render p2020_chart").
    unit : str
        Name of one item ("config", "frame").
    enabled : bool
        False prints nothing (``--quiet``).
    stream : file, optional
        Where to write; default ``sys.stderr``.
    """

    def __init__(
        self,
        total: int,
        *,
        label: str,
        unit: str = "item",
        enabled: bool = True,
        stream: TextIO | None = None,
    ) -> None:
        self.total = max(int(total), 0)
        self.label = label
        self.unit = unit
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        self.done = 0
        self._earlier = 0  # done before this run (a resumed sweep's parts): not in the rate
        self._t0 = time.perf_counter()
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._next_report = 0

    def update(self, n: int = 1, *, earlier: bool = False) -> None:
        """Record ``n`` more items done (``earlier``: done by an earlier run, not now)."""
        self.done += n
        if earlier:
            self._earlier += n
        if not self.enabled:
            return
        if self._tty:
            self._draw("\r")
        elif self.done >= self._next_report or self.done >= self.total:
            self._draw("")
            self.stream.write("\n")
            self._next_report = self.done + max(self.total // 10, 1)
        self.stream.flush()

    def close(self) -> None:
        """Finish the bar (a final newline on a terminal)."""
        if self.enabled and self._tty:
            self._draw("\r")
            self.stream.write("\n")
            self.stream.flush()

    def _draw(self, prefix: str) -> None:
        elapsed = max(time.perf_counter() - self._t0, 1e-9)
        rate = (self.done - self._earlier) / elapsed
        frac = self.done / self.total if self.total else 1.0
        width = 24
        filled = round(width * frac)
        bar = "#" * filled + "." * (width - filled)
        left = (self.total - self.done) / rate if rate > 0 else 0.0
        self.stream.write(
            f"{prefix}{self.label}: {self.done}/{self.total} {self.unit}s [{bar}] "
            f"{100 * frac:3.0f}%  {rate:.1f} {self.unit}/s  {_fmt_time(elapsed)} elapsed, "
            f"{_fmt_time(left)} left"
        )

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Phases:
    """The phases of a long command, each its own labelled line under one label.

    A phase with items is a :class:`Progress` bar (``label: what: 12/80 figures [...]``); its
    first :meth:`update` is what an earlier run did (a resumed run's), as the runs report it.
    A phase without items is one line when it begins and one with its time when it ends
    (``label: starting a local Dask cluster of 2 processes: 4.8 s``).

    Parameters
    ----------
    label : str
        What the command does ("sweep lfm_map").
    enabled : bool
        False prints nothing (``--quiet``).
    stream : file, optional
        Where to write; default ``sys.stderr``.
    """

    def __init__(self, label: str, *, enabled: bool = True, stream: TextIO | None = None) -> None:
        self.label = label
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        self._bar: Progress | None = None
        self._plain: tuple[str, float] | None = None  # a phase without items, and its start
        self._first = False

    def begin(self, what: str, total: int = 0, unit: str = "item") -> None:
        """End the current phase and begin ``what`` (``total`` items of ``unit``, or none)."""
        self.end()
        if total > 0:
            self._bar = Progress(total, label=f"{self.label}: {what}", unit=unit,
                                 enabled=self.enabled, stream=self.stream)  # fmt: skip
            self._first = True
            return
        self._plain = (what, time.perf_counter())
        if self.enabled:
            tty = bool(getattr(self.stream, "isatty", lambda: False)())
            self.stream.write(f"{self.label}: {what} ..." + ("" if tty else "\n"))
            self.stream.flush()

    def update(self, n: int = 1) -> None:
        """Record ``n`` more items of the current phase (its first call: an earlier run's)."""
        if self._bar is not None:
            self._bar.update(n, earlier=self._first)
        self._first = False

    def end(self) -> None:
        """End the current phase: close its bar, or print its time."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        if self._plain is not None:
            what, t0 = self._plain
            self._plain = None
            if self.enabled:
                tty = bool(getattr(self.stream, "isatty", lambda: False)())
                lead = "\r" if tty else ""
                self.stream.write(f"{lead}{self.label}: {what}: {time.perf_counter() - t0:.1f} s\n")
                self.stream.flush()

    def __enter__(self) -> Phases:
        return self

    def __exit__(self, *exc: object) -> None:
        self.end()


def _fmt_time(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 60}:{s % 60:02d}"
