"""Where a run's time went: starting the cluster, the work, the report, and in all.

Exports :class:`RunTiming`. A sweep or a dataset times its phases as they end; the command's
closing line, the sweep's ``summary.md`` and report page, and the run's record (``sweep.json``,
``dataset.json``) all state them through :meth:`RunTiming.text` and :meth:`RunTiming.record`,
so they say the same. The work's rate is the items this run did over the work's time alone
(neither the cluster's start nor the report); the total runs from the call to the end of the
report (moving the finished folder into place, which takes milliseconds, is left out).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

__all__ = ["RunTiming"]


@dataclass
class RunTiming:
    """The phases of one run, seconds (None: the phase did not happen)."""

    work: str = "evaluation"  # what the work is called: evaluation, rendering
    unit: str = "configurations"
    items: int = 0  # the run's items
    done: int = 0  # the items this run did (fewer than ``items`` when resumed)
    cluster_s: float | None = None  # starting a local cluster, or reaching a scheduler
    work_s: float = 0.0
    cluster_stop_s: float | None = None  # stopping a local cluster
    report_s: float | None = None
    total_s: float | None = None
    started: float = field(default_factory=time.perf_counter, repr=False)
    report_started: float | None = field(default=None, repr=False)

    def finish(self) -> RunTiming:
        """Stop the clock (the first call only): the report's time and the total, up to now."""
        if self.total_s is None:
            now = time.perf_counter()
            if self.report_started is not None:
                self.report_s = now - self.report_started
            self.total_s = now - self.started
        return self

    @property
    def rate(self) -> float | None:
        """Items this run did per second of work (None without work)."""
        return self.done / self.work_s if self.done and self.work_s > 0 else None

    def text(self) -> str:
        """``182,400 configurations in 21.5 s (cluster start 2.1 s; evaluation 6.3 s, ...)``."""
        parts = []
        if self.cluster_s is not None:
            parts.append(f"cluster start {self.cluster_s:.1f} s")
        work = f"{self.work} {self.work_s:.1f} s"
        if self.done != self.items:
            work += f" for the {self.done:,} not done before"
        rate = self.rate
        parts.append(work if rate is None else f"{work}, {_rate(rate)} per second")
        if self.cluster_stop_s is not None:
            parts.append(f"cluster stop {self.cluster_stop_s:.1f} s")
        if self.report_s is not None:
            parts.append(f"report {self.report_s:.1f} s")
        total = self.total_s if self.total_s is not None else time.perf_counter() - self.started
        return f"{self.items:,} {self.unit} in {total:.1f} s ({'; '.join(parts)})"

    def record(self) -> dict[str, Any]:
        """The times for a run's JSON record (seconds; null for a phase that did not happen)."""
        return {
            "total_s": self.total_s,
            "cluster_start_s": self.cluster_s,
            f"{self.work}_s": self.work_s,
            f"{self.work}_items": self.done,
            "per_second": self.rate,
            "cluster_stop_s": self.cluster_stop_s,
            "report_s": self.report_s,
            "text": self.text(),
        }


def _rate(rate: float) -> str:
    return f"{rate:,.0f}" if rate >= 100 else f"{rate:.3g}"
