"""``flickervideo sweep CAMPAIGN.yaml [-o DIR] [--workers N] [--scheduler ADDRESS] [--resume]``."""

from __future__ import annotations

import argparse
import functools
import sys
from pathlib import Path

from .._progress import Phases
from ._args import (
    add_engine,
    add_metric,
    add_output,
    add_overwrite,
    add_quiet,
    interrupt_status,
    interrupted_by,
)

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "test flicker metrics over a grid or sample of configurations"
DESCRIPTION = (
    "Run a sweep of a campaign file: a scene and a grid or sample of its keys; every "
    "configuration's ROIs are measured as render + measure would (without writing frames; the "
    "batched engine where the scene allows), in this process or on a Dask cluster, with any "
    "metric, built-in or a MODULE:FUNCTION plug-in. Writes DIR/results/ (Parquet, one row per "
    "configuration and ROI), sweep.json, figures/ and summary.md. SWEEP is a file or the name "
    "of a shipped sweep (p2020, lfm_map, hdr_merge, lfm_physical)."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument("sweep", metavar="SWEEP", help="campaign file, or a shipped sweep's name")
    add_output(p, None, "outputs/sweeps/<name>")
    add_engine(p, "sweep")
    add_metric(p, "a column of the results")
    p.add_argument("--yes", action="store_true", help="run a very large sweep anyway")
    add_overwrite(p, "a sweep")
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the sweep; print the folder and where the time went."""
    from ..sweep.campaign import load_campaign_sweep
    from ..sweep.campaign_report import write_campaign_report
    from ..sweep.run import run_sweep

    if args.workers is not None and args.workers < 1:
        print("flickervideo: error: --workers must be >= 1", file=sys.stderr)
        return 2
    plan = load_campaign_sweep(args.sweep, extra_metrics=args.metric)
    out = Path(args.output) if args.output else Path("outputs") / "sweeps" / plan.name
    with Phases(f"sweep {plan.name}", enabled=not args.quiet) as phases:
        try:
            res = run_sweep(
                plan,
                out,
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                overwrite=args.overwrite,
                yes=args.yes,
                progress=phases.update,
                phase=phases.begin,
                command=args.command_line,
                report=functools.partial(
                    write_campaign_report, phase=phases.begin, progress=phases.update
                ),
            )
        except KeyboardInterrupt as exc:
            print(
                f"\nflickervideo: sweep interrupted{interrupted_by(exc)}; finished chunks are "
                f"kept for --resume (nothing was written to {out})",
                file=sys.stderr,
            )
            return interrupt_status(exc)
    assert res.timing is not None
    print(f"wrote {res.folder}/ ({res.timing.text()}, {res.engine})")
    return 0
