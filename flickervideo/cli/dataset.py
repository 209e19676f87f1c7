"""``flickervideo dataset CAMPAIGN [-o DIR] [--workers N] [--scheduler ADDRESS] [--resume]``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .._progress import Phases
from ._args import add_engine, add_output, add_overwrite, add_quiet

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "render a scene over a grid or sample of edits, with a Parquet index"
DESCRIPTION = (
    "Render a dataset: a campaign file's scene over a grid or a sample of edits of its keys "
    "(lights[name=led].source.duty_cycle, camera.exposure_ms, sensor.noise, ...), each "
    "configuration checked in its own scene, then "
    "rendered whole into DIR/renders/<config_id>/ in this process or on a Dask cluster, with "
    "DIR/index/ (Parquet, one row per configuration and ROI: the swept values and the ROI's "
    "exact ground truth) and dataset.json. CAMPAIGN is a file or the name of a shipped one "
    "(led_patch)."
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options."""
    p.add_argument(
        "dataset", metavar="CAMPAIGN", help="campaign (dataset) file, or a shipped one's name"
    )
    add_output(p, None, "outputs/<name>")
    add_engine(p, "dataset", scheduler_note="; its workers must see DIR at the same path")
    p.add_argument("--yes", action="store_true", help="run a dataset too large for the disk")
    add_overwrite(p, "a dataset")
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Render the dataset; print the folder."""
    from ..dataset import load_dataset, run_dataset

    if args.workers is not None and args.workers < 1:
        print("flickervideo: error: --workers must be >= 1", file=sys.stderr)
        return 2
    plan = load_dataset(args.dataset)
    out = Path(args.output) if args.output else Path("outputs") / plan.name
    with Phases(f"dataset {plan.name}", enabled=not args.quiet) as phases:
        try:
            res = run_dataset(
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
            )
        except KeyboardInterrupt:
            print(
                f"\nflickervideo: dataset interrupted; finished renders are kept for --resume "
                f"(nothing was written to {out})",
                file=sys.stderr,
            )
            return 130
    assert res.timing is not None
    print(f"wrote {res.folder}/ ({res.timing.text()}, {res.rows} index rows, {res.engine})")
    return 0
