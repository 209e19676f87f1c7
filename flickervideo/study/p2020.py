"""The seed paper's validation study: one pixel, PWM lights, the P2020 metrics per configuration.

Exports :class:`P2020Config`, :class:`ConfigResult`, :class:`StudyResult` and
:func:`run_p2020_study`.

The default grid is the paper's Table 2: 70, 89, 241 and 415 Hz x duty cycles 10, 50 and 90 %
x exposures 5 ms (no LED flicker mitigation) and 11 ms (LFM, the exposure that covers one period
of any light >= 90 Hz); capacitance-loading (RC) edges with HLC 0.001; phase 0; 30 fps; FDI and
MMP thresholds 10 %. Levels: the paper's Fig. 13 text has 0.25 au off and 0.75 au on, so the
light is L = 0.25 + 0.5 w (offset 0.25, contrast 0.5 in the convention L = offset + contrast w).
Table 2 lists "contrast 0.75 au": that is the on level, offset + contrast, not the contrast.

Each configuration is a time series of frames k = 0 .. N-1 exposed over
[start + k / fps, start + k / fps + exposure] (timing shared with the renderer), integrated
exactly, in the paper's unit (level x ms), scaled by the sensitivity and clipped at the full well.
The study is a sweep (:func:`study_sweep`), evaluated by the sweep engine: the same numbers as
``flickervideo sweep p2020``. Its memory is estimated before it starts (:func:`memory_estimate`:
the series, and the phase-averaged metrics, which visit every edge of a light within an
exposure) and a study that cannot fit in this machine's memory is refused with the estimate.

References
----------
Wittpahl, Braun, Deegan: *An analytic-numerical image flicker study to test novel flicker
metrics*, Table 2 (study parameters), Figs. 3-13.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import (
    check_finite,
    check_interval,
    check_non_negative,
    check_positive,
    show,
    validate_choice,
)
from ..errors import ParameterError
from ..light.pwm import EDGES, PWM
from ..sensor.simple import check_full_well
from ..sweep.engine import evaluate_chunk, plan_sweep
from ..sweep.spec import SweepFile
from ..timing import ExposureTiming

__all__ = ["ConfigResult", "P2020Config", "StudyResult", "memory_estimate", "run_p2020_study"]

#: Bytes per light edge that the phase-averaged metrics hold at once (the edges, their phases
#: and the sorted nodes; 56 measured with tracemalloc at 1e6 and 1e7 Hz, rounded up).
_BYTES_PER_EDGE = 64
#: Bytes per frame of each configuration's series (the series and its exposure windows).
_BYTES_PER_FRAME = 32
#: What the interpreter and the libraries take besides, bytes.
_BASE_BYTES = 250 * 2**20


def _tuple(name: str, values: Sequence[Any], check: Callable[[str, Any], float]) -> tuple:
    if isinstance(values, (int, float)):
        values = (values,)
    out = tuple(check(f"{name}[{i}]", v) for i, v in enumerate(values))
    if not out:
        raise ParameterError(f"{name} must hold at least one value, got none")
    if len(set(out)) != len(out):
        raise ParameterError(f"{name} must not repeat values, got {list(out)}")
    return tuple(sorted(out))


def _duty_cycles(name: str, values: Any) -> tuple[float, ...]:
    """The duty cycles, fractions in (0, 1); values that look like percentages get a hint."""
    try:
        return _tuple(name, values, lambda n, v: check_interval(n, v, 0, 1))
    except ParameterError as exc:
        given = (values,) if isinstance(values, (int, float)) else tuple(values)
        nums = [float(v) for v in given if isinstance(v, int | float) and not isinstance(v, bool)]
        if len(nums) == len(given) and all(1 <= v < 100 for v in nums):
            fractions = ",".join(f"{v / 100:g}" for v in nums)
            percent = ", ".join(f"{v:g} %" for v in nums)
            raise ParameterError(
                f"{exc}; duty cycles are fractions: for {percent} give {fractions}",
                param=exc.param,
            ) from None
        raise


@dataclass(frozen=True, kw_only=True)
class P2020Config:
    """Parameters of the study; the defaults are the seed paper's Table 2.

    Parameters
    ----------
    frequencies_hz, duty_cycles, exposures_ms : sequence of float
        The grid (Hz; fractions in (0, 1); ms).
    edge, hlc : str, float
        Edge shape and half-load cycle of every PWM light.
    offset, contrast, phase_deg : float
        Light levels (L = offset + contrast w) and phase.
    fps : float
        Frame rate.
    frames : int
        Frames per time series, >= 2 (default 300: 10 s at 30 fps, ten beat cycles of the
        slowest beat in the grid, 1 Hz).
    start_ms : float
        Exposure start of frame 0.
    threshold, delta : float
        FDI Weber threshold and MMP tolerance.
    sensitivity : float
        Pixel scale factor (> 0).
    full_well_au : float
        Pixel clip level in au after sensitivity; ``inf`` for none.
    """

    frequencies_hz: tuple[float, ...] = (70.0, 89.0, 241.0, 415.0)
    duty_cycles: tuple[float, ...] = (0.1, 0.5, 0.9)
    exposures_ms: tuple[float, ...] = (5.0, 11.0)
    edge: str = "rc"
    hlc: float = 0.001
    offset: float = 0.25
    contrast: float = 0.5
    phase_deg: float = 0.0
    fps: float = 30.0
    frames: int = 300
    start_ms: float = 0.0
    threshold: float = 0.1
    delta: float = 0.1
    sensitivity: float = 1.0
    full_well_au: float = math.inf

    def __post_init__(self) -> None:
        checks: dict[str, Callable[[str, Any], Any]] = {
            "frequencies_hz": lambda n, v: _tuple(n, v, check_positive),
            "duty_cycles": _duty_cycles,
            "exposures_ms": lambda n, v: _tuple(n, v, check_positive),
            "hlc": check_non_negative,
            "fps": check_positive,
            "start_ms": check_finite,
            "threshold": check_non_negative,
            "delta": check_non_negative,
            "sensitivity": check_positive,
            "full_well_au": check_full_well,
        }
        for name, check in checks.items():
            object.__setattr__(self, name, check(name, getattr(self, name)))
        validate_choice("edge", self.edge, EDGES)
        if not isinstance(self.frames, int) or isinstance(self.frames, bool) or self.frames < 2:
            raise ParameterError(f"frames must be an integer >= 2, got {show(self.frames)}")
        # every light and every exposure must be valid before the run starts
        for f in self.frequencies_hz:
            for d in self.duty_cycles:
                self.light(f, d)
        self.timing(max(self.exposures_ms))

    def light(self, frequency_hz: float, duty_cycle: float) -> PWM:
        """The PWM light of one grid point."""
        return PWM(
            frequency_hz=frequency_hz,
            duty_cycle=duty_cycle,
            edge=self.edge,
            hlc=self.hlc,
            offset=self.offset,
            contrast=self.contrast,
            phase_deg=self.phase_deg,
        )

    def timing(self, exposure_ms: float) -> ExposureTiming:
        """The (single-pixel) exposure timing of one exposure time."""
        return ExposureTiming(
            fps=self.fps, exposures_s=(exposure_ms / 1000.0,), start_s=self.start_ms / 1000.0
        )

    def to_dict(self) -> dict[str, Any]:
        """Plain data for the provenance record."""
        return asdict(self)


@dataclass(frozen=True)
class ConfigResult:
    """One configuration's time series, references and metrics.

    ``signal`` is (frames,) in au; ``row`` is the flat record written to ``results.csv``.
    """

    frequency_hz: float
    duty_cycle: float
    exposure_ms: float
    light: PWM
    signal: npt.NDArray[np.float64] = field(repr=False)
    row: dict[str, Any] = field(repr=False)


@dataclass(frozen=True)
class StudyResult:
    """All configurations of a study, in grid order (exposure, duty cycle, frequency)."""

    config: P2020Config
    results: tuple[ConfigResult, ...]

    def find(self, frequency_hz: float, duty_cycle: float, exposure_ms: float) -> ConfigResult:
        """The result of one grid point."""
        for r in self.results:
            if (r.frequency_hz, r.duty_cycle, r.exposure_ms) == (
                frequency_hz,
                duty_cycle,
                exposure_ms,
            ):
                return r
        raise KeyError((frequency_hz, duty_cycle, exposure_ms))


def study_sweep(cfg: P2020Config) -> SweepFile:
    """The study as a sweep: the grid in the study's order (exposure, duty cycle, frequency).

    The phase-averaged columns are on; the sweep engine's table then holds every column of
    ``results.csv`` but the constant ones.
    """
    n = len(cfg.exposures_ms) * len(cfg.duty_cycles) * len(cfg.frequencies_hz)
    return SweepFile.model_validate(
        {
            "name": "p2020",
            "light": {
                "kind": "pwm",
                "frequency_hz": cfg.frequencies_hz[0],
                "duty_cycle": cfg.duty_cycles[0],
                "edge": cfg.edge,
                "hlc": cfg.hlc,
                "offset": cfg.offset,
                "contrast": cfg.contrast,
                "phase_deg": cfg.phase_deg,
            },
            "camera": {
                "fps": cfg.fps,
                "frames": cfg.frames,
                "exposure_ms": cfg.exposures_ms[0],
                "start_ms": cfg.start_ms,
            },
            "pixel": {"sensitivity": cfg.sensitivity, "full_well": cfg.full_well_au},
            "axes": {
                "camera.exposure_ms": list(cfg.exposures_ms),
                "light.duty_cycle": list(cfg.duty_cycles),
                "light.frequency_hz": list(cfg.frequencies_hz),
            },
            "metrics": ["fmi", "fdi", "mmp", "saturated"],
            "measure": {"threshold": cfg.threshold, "delta": cfg.delta},
            "phase_averaged": True,
            "chunk_size": n,
        }
    )


#: Columns of results.csv that are the configuration's fixed values, not the sweep's.
_FIXED = ("edge", "hlc", "offset", "contrast", "phase_deg", "fps", "frames")
#: Columns of a sweep's results that the study's rows leave out (results.csv keeps its columns).
_SWEEP_ONLY = ("config_id", "light_mean")


def memory_estimate(cfg: P2020Config) -> tuple[int, str]:
    """Bytes the study holds at once, and what takes most of them (for messages).

    The series of every configuration (frames x configurations), and for the phase-averaged
    metrics every edge of the fastest light within the longest exposure (2 per period, 4 with
    linear edges), one configuration at a time.
    """
    n = len(cfg.frequencies_hz) * len(cfg.duty_cycles) * len(cfg.exposures_ms)
    series = n * cfg.frames * _BYTES_PER_FRAME
    per_period = 4 if cfg.edge == "linear" else 2
    f, e_ms = max(cfg.frequencies_hz), max(cfg.exposures_ms)
    edges = per_period * (f * e_ms / 1000.0 + 2.0)
    nodes = edges * _BYTES_PER_EDGE
    if nodes >= series:
        what = (
            f"the phase-averaged metrics take every edge of the {f:g} Hz light in a {e_ms:g} ms "
            f"exposure: about {edges:.3g} edges"
        )
    else:
        what = f"the series: {n} configurations x {cfg.frames} frames"
    return int(min(series + nodes + _BASE_BYTES, 2**62)), what


def _machine_memory() -> int | None:
    """The machine's physical memory, bytes (None where the system does not say)."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def _check_size(cfg: P2020Config) -> None:
    """Refuse a study that cannot fit in this machine's memory, with the estimate."""
    need, what = memory_estimate(cfg)
    have = _machine_memory()
    if have is not None and need > have // 2:
        raise ParameterError(
            f"study p2020 needs about {need / 2**30:.3g} GiB of memory ({what}), more than half "
            f"of this machine's {have / 2**30:.3g} GiB; use lower frequencies, shorter "
            "exposures or fewer frames"
        )


def run_p2020_study(
    config: P2020Config | None = None, *, progress: Callable[[], None] | None = None
) -> StudyResult:
    """Run the study over the configuration grid.

    Parameters
    ----------
    config : P2020Config, optional
        Default: the paper's Table 2.
    progress : callable, optional
        Called once after each configuration.

    Returns
    -------
    StudyResult

    Raises
    ------
    ParameterError
        When the study would need more than half of this machine's memory
        (:func:`memory_estimate`; the message gives the estimate).
    """
    cfg = P2020Config() if config is None else config
    _check_size(cfg)
    plan = plan_sweep(study_sweep(cfg))
    res = evaluate_chunk(plan, 0, plan.n, keep_series=True)
    assert res.series is not None
    cols = res.columns
    out = []
    for i in range(plan.n):
        f = float(cols["light.frequency_hz"][i])
        d = float(cols["light.duty_cycle"][i])
        e_ms = float(cols["camera.exposure_ms"][i])
        row = {c: getattr(cfg, c) for c in _FIXED}
        row |= {"frequency_hz": f, "duty_cycle": d, "exposure_ms": e_ms}
        row |= {k: v[i].item() for k, v in cols.items() if k not in _SWEEP_ONLY
                and not k.startswith(("light.", "camera."))}  # fmt: skip
        out.append(ConfigResult(f, d, e_ms, cfg.light(f, d), res.series[i], row))
        if progress is not None:
            progress()
    return StudyResult(cfg, tuple(out))
