"""A measured periodic waveform: samples over one cycle, piecewise linear, integrated exactly.

Exports :class:`Tabulated`. The unit waveform w is the linear interpolation through the samples
(time_s, level) of one cycle; its antiderivative is piecewise quadratic (the cumulative
trapezoid plus the partial segment), so ``integral`` is exact for the interpolated waveform.
Samples typically come from an oscilloscope capture or a photodiode recording (CSV, two columns:
time in seconds, level).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_finite, check_positive, show
from .._csv import read_number_rows
from ..errors import ParameterError
from .base import FloatArray, PeriodicLight, check_level
from .batch import single

__all__ = ["Tabulated", "read_samples"]


@dataclass(frozen=True, kw_only=True)
class Tabulated(PeriodicLight):
    """A periodic light given by samples of one cycle, L(t) = offset + contrast * w(t).

    Parameters
    ----------
    time_s : (N,) array_like, s
        Sample times, strictly increasing, N >= 2.
    level : (N,) array_like
        Sample levels (light model units), finite and >= 0; w interpolates them linearly.
    cycle_s : float, optional
        Length of the cycle the samples describe, >= time_s[-1] - time_s[0]. Default: that span,
        so the last sample closes the cycle (it should repeat the first). A longer cycle wraps
        linearly from the last sample to the first one.
    frequency_hz : float, optional
        Repetition frequency at which the shape is played, > 0 (the time axis is scaled).
        Default: 1 / cycle_s, the shape as recorded.
    offset, contrast : float
        L = offset + contrast * w; both >= 0. Defaults 0 and 1 reproduce the samples.
    phase_deg : float
        Delay in degrees of the cycle; at 0 the first sample falls on t = 0.

    A tabulated light is a single light: arrays for the numbers after ``level`` (a batch) are
    refused with a ParameterError.
    """

    time_s: tuple[float, ...]
    level: tuple[float, ...]
    cycle_s: float | None = None
    frequency_hz: float | None = None
    offset: float = 0.0
    contrast: float = 1.0
    phase_deg: float = 0.0

    kind = "tabulated"

    _x: FloatArray = field(init=False, repr=False, compare=False)
    _y: FloatArray = field(init=False, repr=False, compare=False)
    _slope: FloatArray = field(init=False, repr=False, compare=False)
    _C: FloatArray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("cycle_s", "frequency_hz", "offset", "contrast", "phase_deg"):
            single(name, getattr(self, name), "a tabulated light")
        t = _vector("time_s", self.time_s)
        y = _vector("level", self.level)
        if t.size != y.size:
            raise ParameterError(
                f"time_s and level must have the same length, got {t.size} and {y.size}"
            )
        if t.size < 2:
            raise ParameterError(f"time_s must hold at least 2 samples, got {t.size}")
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise ParameterError(
                f"time_s must be strictly increasing, got time_s[{i}] = {float(t[i])!r} after "
                f"time_s[{i - 1}] = {float(t[i - 1])!r}"
            )
        neg = np.flatnonzero(y < 0)
        if neg.size:
            i = int(neg[0])
            raise ParameterError(f"level must be >= 0, got level[{i}] = {float(y[i])!r}")
        span = float(t[-1] - t[0])
        cycle = span if self.cycle_s is None else check_positive("cycle_s", self.cycle_s)
        if cycle < span * (1 - 1e-12):
            raise ParameterError(
                f"cycle_s must be >= the span of time_s ({span:g} s), got {show(self.cycle_s)}"
            )
        freq = 1.0 / cycle if self.frequency_hz is None else self.frequency_hz
        freq = check_positive("frequency_hz", freq)
        offset, contrast = check_level(self.offset, self.contrast)
        phase = check_finite("phase_deg", self.phase_deg)
        samples = tuple(float(v) for v in y)
        x = (t - t[0]) / cycle
        if x[-1] < 1.0 - 1e-12:  # wrap to the first sample one cycle later
            x = np.append(x, 1.0)
            y = np.append(y, y[0])
        x[-1] = 1.0
        slope = np.diff(y) / np.diff(x)
        C = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(x))])
        for name, v in (
            ("time_s", tuple(float(v) for v in t)),
            ("level", samples),
            ("cycle_s", None if self.cycle_s is None else cycle),
            ("frequency_hz", None if self.frequency_hz is None else freq),
            ("offset", offset),
            ("contrast", contrast),
            ("phase_deg", phase),
            ("_x", x),
            ("_y", y),
            ("_slope", slope),
            ("_C", C),
            ("_unit_breaks", tuple(float(v) for v in x)),
            ("_w_min", float(y.min())),
            ("_w_max", float(y.max())),
        ):
            object.__setattr__(self, name, v)
        self._init_periodic(F=freq, p=phase / 360.0)

    @classmethod
    def from_csv(cls, path: str | os.PathLike[str], **kwargs: Any) -> Tabulated:
        """Read the samples from a CSV file with two columns: time in seconds, level.

        A first row that is not numeric is taken as a header. Other keyword arguments are those
        of :class:`Tabulated`. Errors name the file and the line.
        """
        times, levels = read_samples(path)
        return cls(time_s=times, level=levels, **kwargs)

    # -- unit waveform --------------------------------------------------------------------------
    def _w(self, x: FloatArray, q: Any = None) -> FloatArray:  # never a batch: q is unused
        return np.interp(x, self._x, self._y)

    def _W(self, x: FloatArray, q: Any = None) -> FloatArray:
        k = np.searchsorted(self._x, x, side="right") - 1
        np.clip(k, 0, self._x.size - 2, out=k)
        dx = x - self._x[k]
        return self._C[k] + dx * (self._y[k] + 0.5 * self._slope[k] * dx)

    def to_dict(self) -> dict[str, Any]:  # noqa: D102
        return {
            "kind": self.kind,
            "time_s": list(self.time_s),
            "level": list(self.level),
            "cycle_s": self.cycle_s,
            "frequency_hz": self.frequency_hz,
            "offset": self.offset,
            "contrast": self.contrast,
            "phase_deg": self.phase_deg,
        }


def _vector(name: str, values: npt.ArrayLike) -> FloatArray:
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a sequence of numbers, got {show(values)}") from None
    if arr.ndim != 1:
        raise ParameterError(f"{name} must be one-dimensional, got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        i = int(bad[0])
        raise ParameterError(f"{name} must be finite, got {name}[{i}] = {float(arr[i])!r}")
    return arr


def read_samples(path: str | os.PathLike[str]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The (time_s, level) samples of a waveform CSV, checked row by row.

    Times must increase strictly and levels be >= 0; at least 2 samples. Errors name the file
    and the line (:func:`~flickervideo._csv.read_number_rows` for the rules of the format).
    """
    name = os.fspath(path)
    times: list[float] = []
    levels: list[float] = []
    for lineno, (tv, lv) in read_number_rows(
        name, what="waveform", columns=("time_s", "level"), extra=True, increasing="time"
    ):
        if lv < 0:
            raise ParameterError(f"{name}, line {lineno}: level must be >= 0, got {show(lv)}")
        times.append(tv)
        levels.append(lv)
    if len(times) < 2:
        raise ParameterError(f"{name}: needs at least 2 samples, got {len(times)}")
    return tuple(times), tuple(levels)
