"""The study's report folder: ``results.csv``, the paper's figures, ``summary.md``, ``study.json``.

Exports :data:`RESULT_COLUMNS` and :func:`write_p2020_report`. The folder is built under a
temporary name and moved into place when complete; a re-run replaces its own earlier folder.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..io import provenance, write_json
from ..io.outdir import OutputKind, output_folder
from ..metrics import MMP_REFERENCES
from .figures import metric_figure, signal_figure, waveform_figure
from .p2020 import StudyResult
from .summary import summary_markdown

__all__ = ["OUTPUT", "RESULT_COLUMNS", "planned_files", "write_p2020_report"]

#: Columns of ``results.csv``, in order. ``x_*`` are in au (level x ms); metrics are fractions;
#: ``*_phase_avg`` are the values over uniformly distributed exposure phase.
RESULT_COLUMNS = (
    "frequency_hz",
    "duty_cycle",
    "exposure_ms",
    "edge",
    "hlc",
    "offset",
    "contrast",
    "phase_deg",
    "fps",
    "frames",
    "apparent_frequency_hz",
    "x_min",
    "x_max",
    "x_mean",
    "x_min_any_phase",
    "x_max_any_phase",
    "x_ref_off",
    *(f"x_ref_{k}" for k in MMP_REFERENCES),
    "fmi",
    "fdi",
    *(f"mmp_{k}" for k in MMP_REFERENCES),
    "saturated",
    "fmi_phase_avg",
    "fdi_phase_avg",
    *(f"mmp_{k}_phase_avg" for k in MMP_REFERENCES),
)

MARKER = "study.json"
#: A study folder, as an earlier one is recognised: its record, the table, the summary, the
#: figures, and the page ``flickervideo report`` adds.
OUTPUT = OutputKind(
    name="study",
    marker=MARKER,
    kind="flickervideo study p2020",
    files=(r"results\.csv", r"summary\.md", r"[^/]+\.png", r"report\.html"),
)

# The paper's example configurations: (frequency, duty, exposure) -> figure numbers.
_PAPER_WAVEFORMS = {
    (70.0, 0.1, 5.0): (3, 4),
    (415.0, 0.5, 11.0): (5, 6),
    (70.0, 0.1, 11.0): (13, None),
}
_PAPER_METRICS = {
    ("fmi", 5.0): 7,
    ("fmi", 11.0): 8,
    ("fdi", 5.0): 9,
    ("fdi", 11.0): 10,
    ("mmp", 5.0): 11,
    ("mmp", 11.0): 12,
}


def planned_files(study: StudyResult) -> int:
    """How many files :func:`write_p2020_report` writes (for a progress bar)."""
    n_examples = 0
    for _, (fig_wave, fig_sig) in _examples(study):
        n_examples += 1 + (fig_sig is not None or fig_wave is None)
    return 2 + n_examples + 3 * len(study.config.exposures_ms)


def _name(fig_no: int | None, stem: str) -> str:
    return f"fig{fig_no:02d}_{stem}.png" if fig_no else f"{stem}.png"


def _examples(study: StudyResult) -> list[tuple[tuple[float, float, float], tuple[Any, Any]]]:
    cfg = study.config
    grid = {
        (f, d, e) for f in cfg.frequencies_hz for d in cfg.duty_cycles for e in cfg.exposures_ms
    }
    found = [(k, v) for k, v in _PAPER_WAVEFORMS.items() if k in grid]
    if found:
        return found
    f_lo, f_hi = cfg.frequencies_hz[0], cfg.frequencies_hz[-1]
    d_lo, d_mid = cfg.duty_cycles[0], cfg.duty_cycles[len(cfg.duty_cycles) // 2]
    e_lo, e_hi = cfg.exposures_ms[0], cfg.exposures_ms[-1]
    picks = [(f_lo, d_lo, e_lo), (f_hi, d_mid, e_hi), (f_lo, d_lo, e_hi)]
    return [(k, (None, None)) for k in dict.fromkeys(picks)]


def _stem(f: float, d: float, e: float) -> str:
    return f"{e:g}ms_{f:g}hz_duty{100 * d:g}"


def _fmt(v: Any) -> Any:
    if isinstance(v, float):
        return "inf" if math.isinf(v) else repr(v)
    return v


def write_p2020_report(
    study: StudyResult,
    out_dir: str | os.PathLike[str],
    *,
    overwrite: bool = False,
    progress: Callable[[], None] | None = None,
) -> Path:
    """Write the study's folder.

    Parameters
    ----------
    study : StudyResult
        From :func:`~flickervideo.study.run_p2020_study`.
    out_dir : path-like
        Target folder; an earlier study folder there is replaced.
    overwrite : bool
        Replace a non-empty folder that is not an earlier study folder.
    progress : callable, optional
        Called once per file written.

    Returns
    -------
    Path
        The folder.
    """
    cfg = study.config
    tick = progress or (lambda: None)
    target = Path(out_dir)
    with output_folder(target, kind=OUTPUT, overwrite=overwrite) as tmp:
        with open(tmp / "results.csv", "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(RESULT_COLUMNS)
            for r in study.results:
                w.writerow([_fmt(r.row[c]) for c in RESULT_COLUMNS])
        tick()
        figures: list[str] = []
        for (f, d, e), (fig_wave, fig_sig) in _examples(study):
            res = study.find(f, d, e)
            light = res.light
            title = f"{f:g} Hz, duty {100 * d:g} %, exposure {e:g} ms"
            levels = None
            if fig_wave == 13:
                levels = {
                    "on level": light.maximum(),
                    "off level": light.minimum(),
                    "time average": light.mean(),
                }
            name = _name(fig_wave, "waveform_" + _stem(f, d, e))
            waveform_figure(light, cfg.timing(e), title=title, levels=levels).savefig(
                tmp / name, dpi=110
            )
            figures.append(name)
            tick()
            if fig_sig is not None or fig_wave is None:
                name = _name(fig_sig, "signal_" + _stem(f, d, e))
                signal_figure(res, threshold=cfg.threshold, delta=cfg.delta, title=title).savefig(
                    tmp / name, dpi=110
                )
                figures.append(name)
                tick()
        for metric in ("fmi", "fdi", "mmp"):
            for e in cfg.exposures_ms:
                name = _name(_PAPER_METRICS.get((metric, e)), f"{metric}_{e:g}ms")
                metric_figure(study, metric, e).savefig(tmp / name, dpi=110)
                figures.append(name)
                tick()
        (tmp / "summary.md").write_text(summary_markdown(study, figures), encoding="utf-8")
        write_json(
            tmp / MARKER,
            {
                "kind": "flickervideo study p2020",
                "config": cfg.to_dict(),
                "columns": list(RESULT_COLUMNS),
                "figures": figures,
                **provenance(),
            },
        )
        tick()
    return target
