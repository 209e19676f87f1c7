"""Pulse-width-modulated light with step, linear or RC (capacitance-loading) edges.

Exports :class:`PWM` and :data:`EDGES`. The model is the seed paper's PWM model (Table 1) as
``docs/design.md``, "PWM" states it. The drive is on for u in [0, D) of each period
(u = frac(f t - phase_deg / 360)); the unit waveform w is

- *step*: w = drive;
- *linear*: w rises from 0 at u = 0 to 1 at u = 2H and falls from 1 at u = D to 0 at u = D + 2H,
  so its 50 % crossings are at H and D + H and D is the fraction of the period above 50 %;
- *rc*: the periodic steady state of a first-order low-pass of the drive with time constant
  tau = H / (ln 2 f) (the paper's HLC = ln 2 f tau): w = 1 - (1 - v0) exp(-u / tau_u) on the drive's
  on-part, w = vD exp(-(u - D) / tau_u) on its off-part, tau_u = tau f, with v0 and vD the
  steady-state levels at u = 0 and u = D.

H is the half-load cycle ``hlc``: the fraction of the period the edge needs to reach 50 %.
``hlc = 0`` gives the step for every edge kind (the limit H -> 0). All three shapes have the time
average offset + contrast D: the low-pass keeps the mean, and the linear ramps gain and lose the
same area.

The numeric parameters may be arrays that broadcast: one :class:`PWM` is then a batch of lights
(:mod:`~flickervideo.light.batch`), each element checked and integrated as a single light.

References
----------
Wittpahl, Braun, Deegan: *An analytic-numerical image flicker study to test novel flicker
metrics*, Table 1 (PWM model parameters) and Fig. 1 (linear and capacitance-loading edges).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import (
    check_finite,
    check_interval,
    check_non_negative,
    check_positive,
    refuse_elements,
    show,
    validate_choice,
)
from ..errors import ParameterError
from .base import FloatArray, PeriodicLight, check_level
from .batch import ArrayFieldsEq, Params, broadcast_params, is_batch, plain, store

__all__ = ["EDGES", "PWM"]

#: Edge shapes of :class:`PWM`, by name.
EDGES = ("step", "linear", "rc")


@dataclass(frozen=True, kw_only=True, eq=False)
class PWM(ArrayFieldsEq, PeriodicLight):
    """A PWM-driven light, L(t) = offset + contrast * w(frac(f t - phase_deg / 360)).

    Every numeric parameter is a float, or an array_like for a batch of lights: the arrays
    broadcast against each other to ``batch_shape`` and each element obeys the rules below
    (errors name the first offending index). ``edge`` is one name for the whole batch.

    Parameters
    ----------
    frequency_hz : float or array_like
        PWM frequency f in Hz, > 0.
    duty_cycle : float or array_like
        D in (0, 1): the fraction of the period the drive is on (for linear and RC edges, the
        fraction the light is above 50 %).
    edge : {"step", "linear", "rc"}
        Shape of the rising and falling edges.
    hlc : float or array_like
        Half-load cycle H >= 0, the fraction of the period an edge needs to reach 50 %. Linear
        edges need 2 H <= min(D, 1 - D); a step takes ``hlc = 0``.
    offset : float or array_like
        DC level under the pulses (level units), >= 0.
    contrast : float or array_like
        Height of the pulses above the offset (level units), >= 0: the on level is
        offset + contrast.
    phase_deg : float or array_like
        Delay of the waveform in degrees of the PWM period; at 0 the drive switches on at t = 0.

    Examples
    --------
    >>> led = PWM(frequency_hz=90, duty_cycle=0.1)
    >>> float(led.integral(0.0, 1 / 90) * 90)  # one whole period gives the mean
    0.1
    >>> leds = PWM(frequency_hz=90, duty_cycle=[0.1, 0.5])  # a batch of two lights
    >>> (leds.integral(0.0, 1 / 90) * 90).tolist()
    [0.1, 0.5]
    """

    frequency_hz: float | FloatArray
    duty_cycle: float | FloatArray
    edge: str = "step"
    hlc: float | FloatArray = 0.0
    offset: float | FloatArray = 0.0
    contrast: float | FloatArray = 1.0
    phase_deg: float | FloatArray = 0.0

    kind = "pwm"

    # cached constants of the unit waveform
    _shape: str = field(init=False, repr=False, compare=False)
    _tau: float = field(init=False, repr=False, compare=False)
    _v0: float = field(init=False, repr=False, compare=False)
    _vD: float = field(init=False, repr=False, compare=False)
    _WD: float = field(init=False, repr=False, compare=False)
    # the rc integral's coefficients, from the constants above (see _rc_coefficients)
    _ntau: float = field(init=False, default=0.0, repr=False, compare=False)
    _k_on: float = field(init=False, default=0.0, repr=False, compare=False)
    _nk_off: float = field(init=False, default=0.0, repr=False, compare=False)
    _base_off: float = field(init=False, default=0.0, repr=False, compare=False)
    # in a batch of linear or rc edges: where hlc < 1e-300 (those elements are steps); else None
    _step: Any = field(init=False, default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if is_batch(
            self.frequency_hz, self.duty_cycle, self.hlc, self.offset, self.contrast, self.phase_deg
        ):
            self._init_batch()
            return
        f = check_positive("frequency_hz", self.frequency_hz)
        d = check_interval("duty_cycle", self.duty_cycle, 0.0, 1.0)
        edge = validate_choice("edge", self.edge, EDGES)
        h = check_non_negative("hlc", self.hlc)
        if edge == "step" and h != 0:
            raise ParameterError(
                f"hlc must be 0 for edge 'step', got {show(self.hlc)}; "
                "use edge 'linear' or 'rc' for edges with a half-load cycle"
            )
        # docs/design.md, "PWM": 2H <= D, D + 2H <= 1
        if edge == "linear" and (2 * h > d or d + 2 * h > 1):
            raise ParameterError(
                f"hlc must be <= min(duty_cycle, 1 - duty_cycle) / 2 = {min(d, 1 - d) / 2:g} "
                f"for linear edges (both ramps must fit in the period), got {show(self.hlc)}"
            )
        offset, contrast = check_level(self.offset, self.contrast)
        phase = check_finite("phase_deg", self.phase_deg)
        for name, v in (
            ("frequency_hz", f),
            ("duty_cycle", d),
            ("hlc", h),
            ("offset", offset),
            ("contrast", contrast),
            ("phase_deg", phase),
        ):
            object.__setattr__(self, name, v)

        # Below ~1e-300 the edge is narrower than float64 can resolve (and 1/tau overflows):
        # it is the step, the limit hlc -> 0, to every digit an integral can hold.
        shape = "step" if h < 1e-300 else edge
        object.__setattr__(self, "_shape", shape)
        tau = v0 = vD = 0.0
        WD = d
        breaks: tuple[float, ...] = (0.0, d, 1.0)
        w_min, w_max = 0.0, 1.0
        if shape == "linear":
            breaks = tuple(sorted({0.0, 2 * h, d, d + 2 * h, 1.0}))
        elif shape == "rc":
            tau = h / math.log(2.0)  # time constant in units of the period
            b = math.exp(-d / tau)
            # steady state: v0 = vD exp(-(1 - D)/tau), vD = 1 - (1 - v0) exp(-D/tau)
            one_minus_b = -math.expm1(-d / tau)
            one_minus_ab = -math.expm1(-1.0 / tau)
            a = math.exp(-(1 - d) / tau)
            v0 = a * one_minus_b / one_minus_ab
            vD = 1.0 - (1.0 - v0) * b
            WD = d - (1.0 - v0) * tau * one_minus_b
            w_min, w_max = v0, vD
        object.__setattr__(self, "_tau", tau)
        object.__setattr__(self, "_v0", v0)
        object.__setattr__(self, "_vD", vD)
        object.__setattr__(self, "_WD", WD)
        if shape == "rc":
            for name, v in _rc_coefficients(tau, v0, vD, WD).items():
                object.__setattr__(self, name, v)
        object.__setattr__(self, "_unit_breaks", breaks)
        object.__setattr__(self, "_w_min", w_min)
        object.__setattr__(self, "_w_max", w_max)
        self._init_periodic(F=f, p=phase / 360.0)

    def _init_batch(self) -> None:
        """``__post_init__`` for a batch: the same rules and constants, element by element."""
        f = check_positive("frequency_hz", self.frequency_hz)
        d = check_interval("duty_cycle", self.duty_cycle, 0.0, 1.0)
        edge = validate_choice("edge", self.edge, EDGES)
        h = check_non_negative("hlc", self.hlc)
        h_raw = np.asarray(self.hlc)  # shown in messages as given
        if edge == "step":
            refuse_elements(
                "hlc",
                h != 0,
                h_raw,
                "must be 0 for edge 'step'",
                tail="; use edge 'linear' or 'rc' for edges with a half-load cycle",
            )
        params = {
            "frequency_hz": f,
            "duty_cycle": d,
            "hlc": h,
            "offset": check_non_negative("offset", self.offset),
            "contrast": check_non_negative("contrast", self.contrast),
            "phase_deg": check_finite("phase_deg", self.phase_deg),
        }
        shape = broadcast_params(params)
        if edge == "linear":  # docs/design.md, "PWM": 2H <= D, D + 2H <= 1
            dd, hh = np.broadcast_arrays(d, h)
            refuse_elements(
                "hlc",
                (2 * hh > dd) | (dd + 2 * hh > 1),
                h_raw,
                lambda i: (
                    f"must be <= min(duty_cycle, 1 - duty_cycle) / 2 = "
                    f"{min(dd.flat[i], 1 - dd.flat[i]) / 2:g} for linear edges (both ramps "
                    "must fit in the period)"
                ),
            )
        store(self, params)
        q, w_min, w_max = _batch_constants(
            edge, np.broadcast_to(d, shape), np.broadcast_to(h, shape)
        )
        for name in ("_shape", "_tau", "_v0", "_vD", "_WD", *_RC_COEFFICIENTS, "_step"):
            object.__setattr__(self, name, getattr(q, name))
        self._init_periodic_batch(q, F=f, p=params["phase_deg"] / 360.0, w_min=w_min, w_max=w_max)

    # -- unit waveform: parameters from q, the light itself or a batch's Params ------------------
    def _w(self, x: FloatArray, q: Any = None) -> FloatArray:
        q = self if q is None else q
        d = q.duty_cycle
        if q._shape == "step":
            return (x < d).astype(np.float64)
        if q._shape == "linear":
            h2 = 2 * q.hlc
            out = np.clip(x / h2, 0.0, 1.0) - np.clip((x - d) / h2, 0.0, 1.0)
        else:
            on = x < d
            e = np.exp(-np.where(on, x, x - d) / q._tau)
            out = np.where(on, 1.0 - (1.0 - q._v0) * e, q._vD * e)
        return out if q._step is None else np.where(q._step, x < d, out)

    def _W(self, x: FloatArray, q: Any = None) -> FloatArray:
        q = self if q is None else q
        d = q.duty_cycle
        if q._shape == "step":
            return np.minimum(x, d)
        if q._shape == "linear":
            out = _ramp_integral(x, 2 * q.hlc) - _ramp_integral(x - d, 2 * q.hlc)
        else:
            out = _rc_integral(x, q)
        return out if q._step is None else np.where(q._step, np.minimum(x, d), out)

    def to_dict(self) -> dict[str, Any]:  # noqa: D102
        return {
            "kind": self.kind,
            "frequency_hz": plain(self.frequency_hz),
            "duty_cycle": plain(self.duty_cycle),
            "edge": self.edge,
            "hlc": plain(self.hlc),
            "offset": plain(self.offset),
            "contrast": plain(self.contrast),
            "phase_deg": plain(self.phase_deg),
        }


def _rc_integral(x: FloatArray, q: Any) -> FloatArray:
    """W of the rc edge: the antiderivative of the low-pass steady state, one exp per element.

    on-part  W = x - (1 - v0) tau (1 - e),  e = exp(-x / tau)
    off-part W = W(D) + vD tau (1 - e),     e = exp(-(x - D) / tau)
    written as W = base + coef * e.
    """
    d = q.duty_cycle
    on = x < d
    s = np.where(on, x, x - d)
    s /= q._ntau
    np.exp(s, out=s)
    base = np.where(on, x - q._k_on, q._base_off)
    s *= np.where(on, q._k_on, q._nk_off)
    s += base
    return s


#: The names of the rc integral's coefficients (per element in a batch).
_RC_COEFFICIENTS = ("_ntau", "_k_on", "_nk_off", "_base_off")


def _rc_coefficients(tau: Any, v0: Any, vD: Any, WD: Any) -> dict[str, Any]:
    """-tau, k_on = (1 - v0) tau, -k_off = -vD tau and W(D) + k_off: computed once per light.

    The same operations, in the same order, whether on floats (one light) or on arrays (a
    batch), so both give the same bits; the batch's integral then reads four arrays instead
    of recomputing them for every block of times.
    """
    k_on = (1.0 - v0) * tau
    k_off = vD * tau
    return {"_ntau": -tau, "_k_on": k_on, "_nk_off": -k_off, "_base_off": WD + k_off}


def _batch_constants(edge: str, d: FloatArray, h: FloatArray) -> tuple[Params, Any, Any]:
    """The waveform's Params of a batch, and its extremes, from D and H in the batch shape.

    The formulas of the single light, with numpy in place of ``math``. Elements with
    hlc < 1e-300 are steps, as for a single light: they get the step's constants and are marked
    in ``_step`` (None when there are none, or when the whole batch is a step), and a harmless
    H = 1 in the formulas whose result ``_step`` then replaces.
    """
    tiny = h < 1e-300
    shape = "step" if edge == "step" or bool(tiny.all()) else edge
    step = tiny if shape != "step" and bool(tiny.any()) else None
    arrays: dict[str, Any] = {"duty_cycle": d}
    shared: dict[str, Any] = {"_shape": shape, "_tau": 0.0, "_v0": 0.0, "_vD": 0.0, "_WD": d}
    shared.update(dict.fromkeys(_RC_COEFFICIENTS, 0.0))
    w_min: Any = 0.0
    w_max: Any = 1.0
    hs = np.where(tiny, 1.0, h)
    if shape == "linear":
        arrays["hlc"] = hs
    elif shape == "rc":
        tau = hs / math.log(2.0)  # time constant in units of the period
        b = np.exp(-d / tau)
        # steady state: v0 = vD exp(-(1 - D)/tau), vD = 1 - (1 - v0) exp(-D/tau)
        one_minus_b = -np.expm1(-d / tau)
        one_minus_ab = -np.expm1(-1.0 / tau)
        a = np.exp(-(1 - d) / tau)
        v0 = a * one_minus_b / one_minus_ab
        vD = 1.0 - (1.0 - v0) * b
        WD = d - (1.0 - v0) * tau * one_minus_b
        # value() reads these whole; the integral's blocks read only the coefficients
        shared.update(_tau=tau, _v0=v0, _vD=vD, _WD=WD)
        arrays.update(_rc_coefficients(tau, v0, vD, WD))
        for name in _RC_COEFFICIENTS:
            del shared[name]
        w_min, w_max = (
            (v0, vD) if step is None else (np.where(tiny, 0.0, v0), np.where(tiny, 1.0, vD))
        )
    if step is not None:
        arrays["_step"] = step
    else:
        shared["_step"] = None
    return Params(d.shape, arrays, **shared), w_min, w_max


def _ramp_integral(s: FloatArray, h: float) -> FloatArray:
    """Integral from -inf to s of clip(sigma / h, 0, 1) d sigma."""
    c = np.clip(s, 0.0, h)
    return c * c / (2 * h) + np.maximum(s - h, 0.0)
