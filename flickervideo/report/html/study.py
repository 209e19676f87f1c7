"""The page of a study folder (``flickervideo study p2020``): its results, figures and summary.

Exports :func:`study_page`. Everything comes from the folder the study wrote: ``study.json``
(the configuration and the list of figures), ``results.csv`` (one row per configuration, a
sortable table), the paper's figures (the PNG files beside it, inlined in the order of the
paper's figure numbers) and ``summary.md`` (rendered by :mod:`~flickervideo.report.html.markdown`).
"""

from __future__ import annotations

import csv
import re
from pathlib import Path
from typing import Any

from ...errors import InputError
from .markdown import markdown_html
from .page import Page, facts, figure, notes, png_uri, table
from .sources import read_json

__all__ = ["study_page"]

_FIGURE = re.compile(r"^(?:fig(\d+)_)?(waveform|signal|fmi|fdi|mmp)_(.*)$")
_WHAT = {
    "waveform": "the light's waveform, with the exposure windows of successive frames shaded",
    "signal": "the integrated signal over the frames, with the thresholds of FDI and MMP",
    "fmi": "FMI against frequency, one curve per duty cycle (solid: this video; dashed: "
    "phase-averaged)",
    "fdi": "FDI against frequency, one curve per duty cycle (solid: this video; dashed: "
    "phase-averaged)",
    "mmp": "MMP against frequency, one curve per duty cycle and reference (solid: this video; "
    "dashed: phase-averaged)",
}


def study_page(folder: Path, out: Path) -> str:
    """The HTML page of the study in ``folder``, to be written at ``out``."""
    rec = read_json(folder / "study.json")
    cfg = rec.get("config") or {}
    head, rows = _results(folder / "results.csv")
    said: list[str] = []
    page = Page(
        "Study: the seed paper's P2020 validation",
        f"{folder}: {len(rows)} configurations, FMI, FDI and MMP for the finite video and "
        "phase-averaged",
    )
    page.add("overview", "Overview", _overview(cfg, rec, len(rows)))
    page.add(
        "results",
        "Results",
        table(
            head,
            rows,
            caption="results.csv, one row per configuration; click a header to sort. x_* in au "
            "(level x ms); metrics as fractions; *_phase_avg: over uniformly distributed exposure "
            "phase.",
            table_id="results-table",
        ),
    )
    shown = []
    for name in sorted(str(n) for n in rec.get("figures") or []):
        path = folder / name
        if not path.is_file():
            said.append(f"{name}: listed in study.json but not in the folder")
            continue
        shown.append(figure(png_uri(path.read_bytes()), _caption(name)))
    page.add("figures", "The paper's figures", "".join(shown) + notes(said))
    summary = folder / "summary.md"
    text = summary.read_text(encoding="utf-8") if summary.is_file() else ""
    page.add(
        "summary",
        "Summary",
        markdown_html(text, shift=2) if text else notes(["no summary.md in this folder"]),
    )
    return page.html(
        footer=f"flickervideo {rec.get('software', {}).get('flickervideo', '')}; "
        f"studied {rec.get('created_utc', '')}"
    )


def _value(text: str) -> Any:
    """A results.csv field as the value it stands for: a count, a number, a flag or a name."""
    if text in ("True", "False"):
        return text == "True"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            continue
    return text


def _results(path: Path) -> tuple[list[str], list[list[Any]]]:
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            lines = list(csv.reader(fh))
    except OSError as exc:
        raise InputError(f"{path}: cannot be read: {exc.strerror}") from None
    if not lines:
        raise InputError(f"{path}: empty (a study's results.csv has a header line)")
    return lines[0], [[_value(v) for v in r] for r in lines[1:]]


def _listed(values: Any, unit: str = "") -> str | None:
    if not isinstance(values, list):
        return None
    return ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in values) + unit


def _overview(cfg: dict[str, Any], rec: dict[str, Any], n: int) -> str:
    return facts(
        [
            ("configurations", n),
            ("frequencies", _listed(cfg.get("frequencies_hz"), " Hz")),
            ("duty cycles", _listed(cfg.get("duty_cycles"))),
            ("exposures", _listed(cfg.get("exposures_ms"), " ms")),
            ("edges", f"{cfg.get('edge')}, HLC {cfg.get('hlc')}"),
            (
                "light",
                f"L = {cfg.get('offset')} + {cfg.get('contrast')} w, phase "
                f"{cfg.get('phase_deg')} deg",
            ),
            ("video", f"{cfg.get('frames')} frames at {cfg.get('fps')} fps"),
            ("FDI threshold / MMP delta", f"{cfg.get('threshold')} / {cfg.get('delta')}"),
            ("command", " ".join(rec.get("command") or []) or None),
        ]
    )


def _caption(name: str) -> str:
    """``fig07_fmi_5ms.png`` as "Fig. 7 (fig07_fmi_5ms.png): FMI against frequency, ...: 5 ms"."""
    m = _FIGURE.match(Path(name).stem)
    if m is None:
        return name
    number, kind, rest = m.groups()
    lead = f"Fig. {int(number)} ({name})" if number else name
    return f"{lead}: {_WHAT[kind]}; {', '.join(_part(p) for p in rest.split('_'))}"


def _part(token: str) -> str:
    """A part of a figure's name in words: ``11ms``, ``415hz``, ``duty50``."""
    for pattern, words in ((r"([\d.]+)ms", r"exposure \1 ms"), (r"([\d.]+)hz", r"\1 Hz"),
                           (r"duty([\d.]+)", r"duty cycle \1 %")):  # fmt: skip
        if re.fullmatch(pattern, token):
            return re.sub(pattern, words, token)
    return token
