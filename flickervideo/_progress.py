"""A small terminal progress bar: items done, the rate and the time left, on stderr.

On a terminal the bar redraws in place; otherwise (logs, CI) it prints a line at every tenth of
the work, so captured output stays short.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["Progress"]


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


def _fmt_time(seconds: float) -> str:
    s = round(seconds)
    return f"{s // 60}:{s % 60:02d}"
