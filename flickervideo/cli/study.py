"""``flickervideo study p2020 [-o DIR]``: the seed paper's validation study.

The options are :class:`~flickervideo.study.P2020Config`'s fields, with its defaults (the
paper's Table 2): nothing is restated here but each option's help.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

from .._progress import Progress
from ._args import add_output, add_overwrite, add_quiet, floats

__all__ = ["DESCRIPTION", "HELP", "add_arguments", "run"]

HELP = "reproduce a study (the seed paper's validation study)"
DESCRIPTION = "Reproduce a study: p2020, the seed paper's validation study."

#: What each field of P2020Config is, for --help (the default is read from the field).
_HELP = {
    "frequencies_hz": "PWM frequencies, Hz",
    "duty_cycles": "duty cycles as fractions",
    "exposures_ms": "exposure times, ms",
    "edge": "edge shape",
    "hlc": "half-load cycle of the edges",
    "offset": "off level, au",
    "contrast": "on level minus off level, au",
    "phase_deg": "light phase, degrees",
    "fps": "frame rate",
    "frames": "frames per series",
    "start_ms": "exposure start of frame 0, ms",
    "threshold": "FDI threshold",
    "delta": "MMP delta",
    "sensitivity": "pixel scale",
    "full_well_au": "pixel clip level, au (inf: none)",
}
#: Option names that differ from the field's.
_OPTION = {"frequencies_hz": "--frequencies"}


def _shown(value: Any) -> str:
    return ",".join(f"{v:g}" for v in value) if isinstance(value, tuple) else f"{value}"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The command's options: ``study p2020`` and the study's parameters."""
    from ..light.pwm import EDGES
    from ..study import P2020Config

    studies = p.add_subparsers(dest="study", required=True, metavar="STUDY")
    s = studies.add_parser(
        "p2020",
        help="the seed paper's P2020 validation study (Table 2, Figs. 3-13)",
        description="Run the seed paper's validation study: PWM lights over a grid of "
        "frequencies, duty cycles and exposures; FMI, FDI and MMP (three references) per "
        "configuration, for the finite video and phase-averaged. Writes results.csv, "
        "summary.md, study.json and the paper's figures as PNG files, all in the one folder.",
    )
    add_output(s, "outputs/p2020", "outputs/p2020")
    for f in dataclasses.fields(P2020Config):
        option = _OPTION.get(f.name, "--" + f.name.replace("_", "-"))
        kwargs: dict[str, Any] = {"dest": f.name, "default": None}
        if isinstance(f.default, tuple):
            kwargs |= {"type": floats, "metavar": "V,..."}
        elif f.name == "edge":
            kwargs["choices"] = EDGES
        else:
            kwargs["type"] = type(f.default)
        s.add_argument(option, help=f"{_HELP[f.name]} (default: {_shown(f.default)})", **kwargs)
    add_overwrite(s, "a study")
    add_quiet(s, "no progress output")
    s.set_defaults(run=run)


def _written(out: Path) -> str:
    """What the study folder holds: the table, the summary, the record and the figures.

    The figures are PNG files in the folder itself (there is no figures folder), named when
    there are few, else counted between the first and the last.
    """
    figures = sorted(p.name for p in out.glob("*.png"))
    if len(figures) > 3:
        shown = f"{len(figures)} PNG figures {figures[0]} ... {figures[-1]}"
    else:
        shown = ", ".join(figures) or "no figures"
    return f"results.csv, summary.md, study.json, {shown}"


def run(args: argparse.Namespace) -> int:
    """Run the study and write its folder."""
    from ..study import P2020Config, run_p2020_study, write_p2020_report
    from ..study.report import planned_files

    given = {
        f.name: getattr(args, f.name)
        for f in dataclasses.fields(P2020Config)
        if getattr(args, f.name) is not None
    }
    cfg = P2020Config(**given)
    n = len(cfg.frequencies_hz) * len(cfg.duty_cycles) * len(cfg.exposures_ms)
    with Progress(n, label="study p2020", unit="config", enabled=not args.quiet) as bar:
        study = run_p2020_study(cfg, progress=bar.update)
    n_files = planned_files(study)
    with Progress(n_files, label="writing report", unit="file", enabled=not args.quiet) as bar:
        out = write_p2020_report(study, args.output, overwrite=args.overwrite, progress=bar.update)
    print(f"wrote {out}/ ({_written(out)})")
    return 0
