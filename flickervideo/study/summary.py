"""The text of the study's ``summary.md``: the numbers, the paper's trends checked, and MMP.

Exports :func:`summary_markdown`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction
from typing import Any

from ..metrics import MMP_REFERENCES
from .p2020 import StudyResult

__all__ = ["summary_markdown"]


def _phases(f: float, fps: float, frames: int) -> int:
    """Distinct exposure phases a video of ``frames`` frames visits: the denominator of f/fps."""
    ratio = (Fraction(repr(f)) / Fraction(repr(fps))).limit_denominator(10**9)
    return min(ratio.denominator, frames)


def _argmax_duty(
    row: Callable[[float, float, float], dict[str, Any]],
    duties: tuple[float, ...],
    f: float,
    e: float,
    column: str,
) -> float:
    """The duty cycle at which ``column`` is largest for frequency ``f`` and exposure ``e``."""
    values = [row(f, d, e)[column] for d in duties]
    return duties[values.index(max(values))]


def _count(pairs: list[bool]) -> str:
    return f"{sum(pairs)} of {len(pairs)}"


class _Summary:
    """The sections of ``summary.md``, each a list of lines."""

    def __init__(self, study: StudyResult, figures: list[str]) -> None:
        self.study = study
        self.figures = figures
        self.cfg = study.config
        self.F, self.D, self.E = (
            self.cfg.frequencies_hz,
            self.cfg.duty_cycles,
            self.cfg.exposures_ms,
        )

    def row(self, f: float, d: float, e: float) -> dict[str, Any]:
        """The results row of one configuration."""
        return self.study.find(f, d, e).row

    @staticmethod
    def case(f: float, d: float, e: float) -> str:
        """A configuration, for lists of exceptions."""
        return f"({f:g} Hz, {100 * d:g} %, {e:g} ms)"

    @staticmethod
    def case_periods(f: float, d: float, e: float) -> str:
        """A configuration with the light periods its exposure holds."""
        return f"({f:g} Hz, {100 * d:g} %, {e:g} ms: {e * f / 1000:.2f} periods)"

    def header(self) -> list[str]:
        """The title and what was computed."""
        cfg, F, D, E = self.cfg, self.F, self.D, self.E
        study = self.study
        lines: list[str] = []
        add = lines.append
        add("# P2020 flicker-metric validation study: summary\n")
        add(
            f"{len(F)} PWM frequencies ({', '.join(f'{f:g}' for f in F)} Hz) x {len(D)} duty "
            "cycles "
            f"({', '.join(f'{100 * d:g}' for d in D)} %) x {len(E)} exposures "
            f"({', '.join(f'{e:g}' for e in E)} ms) = {len(study.results)} configurations; "
            f"{cfg.edge} edges, HLC {cfg.hlc:g}; light L = {cfg.offset:g} + {cfg.contrast:g} w "
            f"(off {cfg.offset:g} au, on {cfg.offset + cfg.contrast:g} au: the seed paper's Table "
            "2 "
            f"'contrast 0.75 au' is this on level); phase {cfg.phase_deg:g} deg; {cfg.frames} "
            f"frames at {cfg.fps:g} fps; FDI threshold {100 * cfg.threshold:g} %, MMP delta "
            f"{100 * cfg.delta:g} %. Signals are in the paper's unit, level x ms (au). Each metric "
            "is "
            "given for the finite video and, as `*_phase_avg`, over uniformly distributed exposure "
            "phase (the limit of a long video whose frame rate is incommensurate with the light).\n"
        )
        if cfg.sensitivity != 1.0 or math.isfinite(cfg.full_well_au):
            add(f"Pixel: sensitivity {cfg.sensitivity:g}, full well {cfg.full_well_au:g} au.\n")

        return lines

    def numbers(self) -> list[str]:
        """The table of every configuration per exposure."""
        cfg, F, D, E, row = self.cfg, self.F, self.D, self.E, self.row
        lines: list[str] = []
        add = lines.append
        add("## What the numbers show\n")
        for e in E:
            add(f"**{e:g} ms exposure** (finite video; phase-averaged in brackets)\n")
            add(
                "| duty | f (Hz) | phases seen | FMI | FDI | MMP on level | MMP DC equiv. "
                "| MMP segment mean |"
            )
            add("| --- | --- | --- | --- | --- | --- | --- | --- |")
            for d in D:
                for f in F:
                    r = row(f, d, e)
                    add(
                        f"| {100 * d:g} % | {f:g} | {_phases(f, cfg.fps, cfg.frames)} | "
                        f"{r['fmi']:.3f} ({r['fmi_phase_avg']:.3f}) | "
                        f"{r['fdi']:.3f} ({r['fdi_phase_avg']:.3f}) | "
                        + " | ".join(
                            f"{r[f'mmp_{k}']:.3f} ({r[f'mmp_{k}_phase_avg']:.3f})"
                            for k in MMP_REFERENCES
                        )
                        + " |"
                    )
            add("")
        add(
            "*Phases seen*: a light of frequency f filmed at fps visits only q distinct exposure "
            "phases, q the denominator of f / fps in lowest terms (70 / 30 = 7 / 3: three phases; "
            "415 / 30 = 83 / 6: six). With so few phases a finite video's FMI, FDI and MMP are set "
            "by which phases happen to be hit; the phase-averaged value is what a frequency a "
            "fraction of a hertz away would converge to.\n"
        )

        return lines

    def _checks(self, series: str) -> list[tuple[str, list[tuple[bool, str]]]]:
        """The paper's trends for the finite video (``series`` "") or phase-averaged values."""
        case_periods = self.case_periods
        F, D, E, row = self.F, self.D, self.E, self.row
        checks: list[tuple[str, list[tuple[bool, str]]]] = []
        if len(E) >= 2:
            e_lo, e_hi = E[0], E[-1]
            checks.append(
                (
                    f"FMI higher at {e_lo:g} ms than at {e_hi:g} ms",
                    [
                        (
                            row(f, d, e_lo)["fmi" + series] > row(f, d, e_hi)["fmi" + series],
                            case_periods(f, d, e_lo),
                        )
                        for d in D
                        for f in F
                    ],
                )
            )
            checks.append(
                (
                    f"FDI at {e_hi:g} ms at least as high as at {e_lo:g} ms",
                    [
                        (
                            row(f, d, e_hi)["fdi" + series] >= row(f, d, e_lo)["fdi" + series],
                            case_periods(f, d, e_hi),
                        )
                        for d in D
                        for f in F
                    ],
                )
            )
        checks += self._frequency_and_duty_checks(series)
        return checks

    def _frequency_and_duty_checks(self, series: str) -> list[tuple[str, list[tuple[bool, str]]]]:
        """The trends over frequency and duty cycle (see :meth:`_checks`)."""
        case_periods = self.case_periods
        F, D, E, row = self.F, self.D, self.E, self.row
        checks: list[tuple[str, list[tuple[bool, str]]]] = []
        if len(F) >= 2:
            checks.append(
                (
                    f"FMI higher at the lowest frequency ({F[0]:g} Hz) than at the highest "
                    f"({F[-1]:g} Hz)",
                    [
                        (
                            row(F[0], d, e)["fmi" + series] > row(F[-1], d, e)["fmi" + series],
                            case_periods(F[0], d, e),
                        )
                        for e in E
                        for d in D
                    ],
                )
            )
            checks.append(
                (
                    f"FDI at the lowest frequency ({F[0]:g} Hz) at most that at the highest "
                    f"({F[-1]:g} Hz)",
                    [
                        (
                            row(F[0], d, e)["fdi" + series] <= row(F[-1], d, e)["fdi" + series],
                            case_periods(F[0], d, e),
                        )
                        for e in E
                        for d in D
                    ],
                )
            )
        if 0.5 in D and len(D) >= 2:
            checks.append(
                (
                    "FMI highest at 50 % duty",
                    [
                        (
                            _argmax_duty(row, D, f, e, "fmi" + series) == 0.5,
                            case_periods(f, 0.5, e),
                        )
                        for e in E
                        for f in F
                    ],
                )
            )
        if len(D) >= 2:
            checks.append(
                (
                    f"FDI at {100 * D[0]:g} % duty at most that at {100 * D[-1]:g} %",
                    [
                        (
                            row(f, D[0], e)["fdi" + series] <= row(f, D[-1], e)["fdi" + series],
                            case_periods(f, D[0], e),
                        )
                        for e in E
                        for f in F
                    ],
                )
            )
        return checks

    def trends(self) -> list[str]:
        """The paper's trends, counted, with the exceptions named."""
        lines: list[str] = []
        add = lines.append
        add("## The paper's trends, checked\n")
        add(
            "Each line counts the cases where the trend the paper reports holds, and names the "
            "exceptions (f, duty, exposure).\n"
        )

        for label, series in (("finite video", ""), ("phase-averaged", "_phase_avg")):
            checks = self._checks(series)
            add(f"**{label.capitalize()}**\n")
            for text, results in checks:
                ok = [r for r, _ in results]
                misses = [c for r, c in results if not r]
                tail = "holds in every case" if not misses else "exceptions: " + ", ".join(misses)
                add(f"- {text}: {_count(ok)} cases; {tail}.")
            add("")
        add(
            "The paper explains the 50 % maximum of FMI: at 10 % duty the pulses carry little "
            "signal, at 90 % the exposure rarely misses the on-part; in between the integrated "
            "signal swings most. A longer exposure covers more of each period, so FMI falls and "
            "FDI rises with it; at 11 ms every light >= 90 Hz puts at least one whole pulse in "
            "every "
            "exposure (the paper's LFM criterion). The exceptions are properties of the model, not "
            "noise (each lists how many light periods its exposure holds): an exposure close to a "
            "whole number of periods integrates almost the same light at every phase, whatever the "
            "duty cycle, so its FMI is small; and a finite video of a commensurate frequency "
            "visits "
            "only the few phases counted in the table above, so its extremes can miss those over "
            "all phases.\n"
        )

        return lines

    def _paper_figures(self) -> list[str]:
        """MMP against the paper's Figs. 11 and 12, when the grid is the paper's."""
        case = self.case
        F, D, E, row = self.F, self.D, self.E, self.row
        lines: list[str] = []
        add = lines.append
        if set(F) == {70.0, 89.0, 241.0, 415.0} and set(D) == {0.1, 0.5, 0.9} and 5.0 in E:
            m = {d: [row(f, d, 5.0)["mmp_on_level"] for f in F] for d in D}
            p10 = all(v == 0 for v in m[0.1])
            p50 = m[0.5][-1] == 0 and m[0.5][0] >= m[0.5][-1]
            p90 = m[0.9][-1] > m[0.9][0]
            add(
                "The paper's Fig. 11 (5 ms): 'MMP is zero for all frequencies with 10 % duty cycle "
                "[here: "
                + ("yes" if p10 else "no")
                + "], trends to zero for 50 % [here: "
                + ("yes" if p50 else "no")
                + "], but increases at higher frequencies for 90 % [here: "
                + ("yes" if p90 else "no")
                + "]'. With the on-level reference this study reproduces "
                + ("that pattern." if p10 and p50 and p90 else "only part of that pattern.")
            )
            if 11.0 in E:
                n_on = sum(row(f, d, 11.0)["mmp_on_level"] == 1.0 for f in F for d in D)
                n_dc = sum(row(f, d, 11.0)["mmp_dc_equivalent"] == 1.0 for f in F for d in D)
                miss = [
                    case(f, d, 11.0)
                    for d in D
                    for f in F
                    if row(f, d, 11.0)["mmp_dc_equivalent"] != 1.0
                ]
                add(
                    f"The paper's Fig. 12 (11 ms) has MMP = 1.0 for every configuration. The "
                    f"on-level reference gives 1.0 in {n_on} of {len(F) * len(D)} here (only at 90 "
                    "% "
                    f"duty), the DC-equivalent reference in {n_dc} of {len(F) * len(D)}"
                    + (f" (not at {', '.join(miss)})" if miss else "")
                    + ": the paper's 11 ms result matches a mean-based reference, not the on-level "
                    "definition its Discussion describes.\n"
                )
        return lines

    def mmp(self) -> list[str]:
        """The MMP reference problem and its fix."""
        study = self.study
        cfg, F, D, E, row = self.cfg, self.F, self.D, self.E, self.row
        lines: list[str] = []
        add = lines.append
        add("## The MMP reference problem, and the fix\n")
        ex = (70.0, 0.1, 11.0)
        if ex[0] in F and ex[1] in D and ex[2] in E:
            r = row(*ex)
            lo, hi = cfg.offset, cfg.offset + cfg.contrast
            formula = ex[2] * hi * ex[1] + ex[2] * lo * (1 - ex[1])
            add(
                "The seed paper took X_ref,on as the signal of a DC light at the on level: at 11 "
                "ms "
                f"that is 11 ms x {hi:g} au = {r['x_ref_on_level']:.2f} au. A 70 Hz, 10 % PWM "
                "light "
                "is on for only 1.43 ms of its 14.3 ms period, so its signal at 11 ms lies "
                "between "
                f"{r['x_min_any_phase']:.2f} au (the window misses the pulse) and "
                f"{r['x_max_any_phase']:.2f} au (the whole pulse inside the window), whatever the "
                f"phase; this video's {_phases(ex[0], cfg.fps, cfg.frames)} phases give "
                + (
                    f"{r['x_min']:.2f} au in every frame. "
                    if f"{r['x_min']:.2f}" == f"{r['x_max']:.2f}"
                    else f"{r['x_min']:.2f} to {r['x_max']:.2f} au. "
                )
                + f"The paper's Discussion writes the maximum as 11 ms x {hi:g} au x 0.1 + 11 ms x "
                f"{lo:g} au x 0.9, which evaluates to {formula:.2f} au (it prints 3.4): that "
                f"expression is the time average, the DC-equivalent reference "
                f"{r['x_ref_dc_equivalent']:.2f} au, while the true maximum is "
                f"{r['x_max_any_phase']:.2f} au. Either way the signal never comes within 10 % of "
                "the on-level reference.\n"
            )
        on0 = [r.row["mmp_on_level"] == 0.0 for r in study.results]
        add(
            f"With the on-level reference MMP is 0 in {_count(on0)} configurations: it rewards "
            "only "
            "lights that are on for nearly all of the exposure (high duty cycle) and says nothing "
            "about flicker mitigation.\n"
        )
        lines += self._paper_figures()
        for e in E:
            dc = [row(f, d, e)["mmp_dc_equivalent"] for f in F for d in D]
            sm = [row(f, d, e)["mmp_segment_mean"] for f in F for d in D]
            on = [row(f, d, e)["mmp_on_level"] for f in F for d in D]
            add(
                f"- {e:g} ms: mean MMP over the grid is {sum(on) / len(on):.3f} with the on-level "
                f"reference, {sum(dc) / len(dc):.3f} with the DC-equivalent one and "
                f"{sum(sm) / len(sm):.3f} with the segment mean."
            )
        add(
            "\nThe fix: compare against what a steady light of the same average brightness gives, "
            "exposure x the light's time average (the DC-equivalent reference; on a chart, a DC "
            "reference patch), or against the mean of the measured frames (the segment mean, the "
            "choice of the public beta reference implementation). Both make MMP measure what it is "
            "meant to: how often a frame is within delta of the light's steady appearance, and it "
            "rises with exposure, frequency and duty cycle as expected. Over uniform phase the "
            "segment mean equals the DC equivalent, so their phase-averaged MMP agree. Every "
            "output "
            "names the reference behind each MMP number (`mmp_on_level`, `mmp_dc_equivalent`, "
            "`mmp_segment_mean`).\n"
        )
        return lines

    def files(self) -> list[str]:
        """The files of the folder."""
        figures = self.figures
        lines: list[str] = []
        add = lines.append
        add("## Files\n")
        add("- `results.csv`: one row per configuration (columns listed in `study.json`).")
        for name in figures:
            add(f"- `{name}`")
        return lines


def summary_markdown(study: StudyResult, figures: list[str]) -> str:
    """The text of ``summary.md``: what the numbers show, the paper's trends checked, and MMP."""
    s = _Summary(study, figures)
    lines = [*s.header(), *s.numbers(), *s.trends(), *s.mmp(), *s.files()]
    return "\n".join(lines) + "\n"
