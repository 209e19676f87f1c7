"""The light-model interface and the exact periodic integral (the seed paper's eq. 4).

Exports :class:`Light`, the interface every light model implements, and :class:`PeriodicLight`,
the shared machinery of the periodic waveforms. A light is a level L(t) >= 0 in the light model's
units, t in seconds. Every model provides

- ``value(t)``: L(t), right-continuous at jumps;
- ``integral(t0, t1)``: the exact oriented integral of L over [t0, t1] (seconds x level),
  broadcasting over any shapes of ``t0`` and ``t1``;
- ``mean()``, ``minimum()``, ``maximum()``: the time average and the extremes of L;
- ``period_s``: the period, or ``None`` for a light that is not periodic;
- ``breakpoints(t_start, t_end)``: the times where L is not smooth (for a single waveform,
  also where it turns between rising and falling);
- ``batch_shape``: ``()`` for a single light; for a batch of lights (numeric parameters given as
  arrays, :mod:`~flickervideo.light.batch`) the broadcast shape of the parameters. A batch's
  ``value`` and ``integral`` broadcast the times against that shape, and ``mean``, ``minimum``,
  ``maximum``, ``period_s`` and ``fundamental_hz`` are float64 arrays of that shape.

Periodic lights are L(t) = offset + contrast * w(u), u = frac(F t - p), with w a unit waveform on
[0, 1), F its frequency and p its phase in cycles. With W(x) = int_0^x w, n = floor(u), the
seed paper's identity (eq. 4) gives, never sampling w,

    int_{t0}^{t1} L dt = offset (t1 - t0)
                         + contrast / F * ((n1 - n0) W(1) + W(x1) - W(x0)),   x = u - n.

References
----------
Wittpahl, Braun, Deegan: *An analytic-numerical image flicker study to test novel flicker
metrics*, Electronic Imaging (Autonomous Vehicles and Machines), eq. 4 and Table 1.
"""

from __future__ import annotations

import abc
import functools
import math
from collections.abc import Callable, Iterable
from typing import Any, ClassVar, TypeVar

import numpy as np
import numpy.typing as npt

from .._checks import check_non_negative
from ..errors import ParameterError
from .batch import BLOCK, Params, not_for_batch, periodic_integral, periodic_value

__all__ = ["FloatArray", "Light", "PeriodicLight", "check_lights", "combiner", "plot_times"]

FloatArray = npt.NDArray[np.float64]
_F = TypeVar("_F", bound=Callable[..., Any])
_T = TypeVar("_T", bound=type)

# Elements processed per block in the periodic integral (batch.BLOCK, shared with the batch path).
_BLOCK = BLOCK


def quiet_nonfinite(fn: _F) -> _F:
    """Run a light's ``value`` or ``integral`` with numpy's invalid-value warnings off.

    NaN and inf times give NaN results by design; the arithmetic on them must not warn.
    """

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        with np.errstate(invalid="ignore"):
            return fn(*args, **kwargs)

    return wrapper  # type: ignore[return-value]


def as_time(t: npt.ArrayLike, name: str = "t") -> FloatArray:
    """Return ``t`` as a float64 array (no copy when it already is one)."""
    try:
        return np.asarray(t, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be an array of times in seconds, got {t!r}") from None


def _scalar_or_array(out: FloatArray) -> Any:
    """Return a 0-d result as a numpy float64 scalar, other shapes unchanged."""
    return out[()] if out.ndim == 0 else out


# Sum and Scaled live in light/combine.py, which builds on this module; they register here so
# that ``a + b`` and ``k * a`` can make them without an import cycle.
_COMBINERS: dict[str, Callable[..., Any]] = {}


def combiner(name: str) -> Callable[[_T], _T]:
    """Register the class that ``+`` (``"sum"``) or ``*`` (``"scaled"``) on lights builds."""

    def register(cls: _T) -> _T:
        _COMBINERS[name] = cls
        return cls

    return register


class Light(abc.ABC):
    """A light level L(t) in the light model's units, t in seconds.

    Lights add (``ambient + pwm``) and scale by non-negative numbers (``0.5 * pwm``, or an array
    of them: a batch); the results are lights with the same exact ``integral``.
    """

    kind: ClassVar[str] = "light"
    # numpy leaves ``array * light`` (and ``numpy_number * light``) to Light.__rmul__: an array
    # of factors makes one batched Scaled, not an object array of lights
    __array_ufunc__ = None

    @abc.abstractmethod
    def value(self, t: npt.ArrayLike) -> Any:
        """Return the level L(t).

        Parameters
        ----------
        t : array_like, s
            Times, any shape.

        Returns
        -------
        ndarray or float64, level units
            L(t), the shape of ``t``; right-continuous at jumps.
        """

    @abc.abstractmethod
    def integral(self, t0: npt.ArrayLike, t1: npt.ArrayLike) -> Any:
        """Return the exact integral of L over [t0, t1].

        Parameters
        ----------
        t0, t1 : array_like, s
            Window starts and ends; they broadcast against each other. ``t1 < t0`` gives the
            negative of the integral over [t1, t0] (the integral is oriented), so integrals add
            over adjacent windows.

        Returns
        -------
        ndarray or float64, s x level units
            The integral, float64, in the broadcast shape of ``t0`` and ``t1``; NaN where an
            input time is NaN or infinite.
        """

    @abc.abstractmethod
    def mean(self) -> Any:
        """Return the time average of L (level units): a float, for a batch an array."""

    @abc.abstractmethod
    def minimum(self) -> Any:
        """Return the smallest level L takes (level units): a float, for a batch an array."""

    @abc.abstractmethod
    def maximum(self) -> Any:
        """Return the largest level L takes (level units): a float, for a batch an array."""

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """The shape of a batch of lights, ``()`` for a single light."""
        return ()

    @property
    def period_s(self) -> Any:
        """The period of L in seconds, or ``None`` when L is not periodic.

        For a batch, a float64 array of ``batch_shape``, NaN where an element is not periodic.
        """
        return None

    @property
    def fundamental_hz(self) -> Any:
        """The fundamental frequency 1 / period in Hz, or ``None`` when L is not periodic.

        For a batch, a float64 array of ``batch_shape``, NaN where an element is not periodic.
        """
        p = self.period_s
        return None if p is None else 1.0 / p

    def breakpoints(self, t_start: float, t_end: float) -> FloatArray:
        """Return the sorted times in [t_start, t_end] where L is not smooth.

        Between two consecutive breakpoints L is smooth; for a single waveform it is also
        monotonic there (a sum of waveforms need not be). Meant for plotting and for checks;
        the integral never needs them. A batch of varying lights raises ParameterError.
        """
        return np.empty(0)

    @abc.abstractmethod
    def to_dict(self) -> dict[str, Any]:
        """Return the parameters as plain data, ``{"kind": ..., ...}``, for provenance records."""

    def __add__(self, other: object) -> Light:
        if not isinstance(other, Light):
            return NotImplemented
        return _COMBINERS["sum"]((self, other))

    def __radd__(self, other: object) -> Light:
        if isinstance(other, (int, float)) and other == 0:  # sum([...]) starts from 0
            return self
        if not isinstance(other, Light):
            return NotImplemented
        return _COMBINERS["sum"]((other, self))

    def __mul__(self, factor: object) -> Light:
        if isinstance(factor, np.ndarray) and factor.dtype.kind in "iuf":
            # an array of factors is a batch; a 0-d array is one number
            return _COMBINERS["scaled"](self, factor=factor if factor.ndim else float(factor))
        if isinstance(factor, bool) or not isinstance(
            factor, (int, float, np.integer, np.floating)
        ):
            return NotImplemented
        return _COMBINERS["scaled"](self, factor=float(factor))

    __rmul__ = __mul__


class PeriodicLight(Light):
    """Shared machinery of L(t) = offset + contrast * w(frac(F t - p)).

    Subclasses give the unit waveform ``_w(x, q)`` on [0, 1), its antiderivative ``_W(x, q)`` on
    [0, 1] (with ``_W(0) == 0``), the breakpoints ``_unit_breaks`` (0 and 1 included, ``w``
    monotonic between them), the extremes ``_w_min``, ``_w_max``, and the unit frequency ``_F``
    (Hz) and phase ``_p`` (cycles). They call :meth:`_init_periodic` once their parameters are
    checked.

    The waveform functions read their parameters from ``q``: the light itself (``q=None``) for a
    single light, a :class:`~flickervideo.light.batch.Params` of per-element arrays for a batch,
    which a subclass builds and hands to :meth:`_init_periodic_batch`; both share one formula.
    """

    # floats for a single light; for a batch, arrays (the parameters in their own shapes, the
    # derived constants in the batch shape)
    offset: float | FloatArray
    contrast: float | FloatArray
    _F: float | FloatArray
    _p: float | FloatArray
    _W1: float | FloatArray
    _w_min: float | FloatArray
    _w_max: float | FloatArray
    _unit_breaks: tuple[float, ...]
    #: The per-element parameters of a batch of lights; None for a single light.
    _batch: Params | None = None

    def _init_periodic(self, *, F: float, p: float) -> None:
        object.__setattr__(self, "_F", F)
        object.__setattr__(self, "_p", p - math.floor(p))
        object.__setattr__(self, "_W1", float(self._W(np.ones(1))[0]))

    def _init_periodic_batch(
        self, q: Params, *, F: float | FloatArray, p: float | FloatArray, w_min: Any, w_max: Any
    ) -> None:
        """:meth:`_init_periodic` for a batch: the same constants, element by element.

        ``q`` holds the waveform's per-element arrays; ``F`` (Hz), ``p`` (cycles) and the
        extremes broadcast to ``q.shape``; ``offset`` and ``contrast`` are read from ``self``.
        """
        shape = q.shape
        F = np.broadcast_to(F, shape)
        p = np.broadcast_to(p - np.floor(p), shape)
        W1 = self._W(np.ones(shape), q)
        offset = np.broadcast_to(np.asarray(self.offset, dtype=np.float64), shape)
        contrast = np.broadcast_to(np.asarray(self.contrast, dtype=np.float64), shape)
        q.F, q.p, q.W1, q.offset, q.contrast = F, p, W1, offset, contrast
        q.scale = contrast / F
        q.has_offset = bool(np.any(offset != 0))
        for name, v in (
            ("_F", F),
            ("_p", p),
            ("_W1", W1),
            ("_w_min", np.broadcast_to(w_min, shape)),
            ("_w_max", np.broadcast_to(w_max, shape)),
            ("_unit_breaks", ()),
            ("_batch", q),
        ):
            object.__setattr__(self, name, v)

    @abc.abstractmethod
    def _w(self, x: FloatArray, q: Any = None) -> FloatArray:
        """Unit waveform on [0, 1); parameters from ``q`` (default: the light itself)."""

    @abc.abstractmethod
    def _W(self, x: FloatArray, q: Any = None) -> FloatArray:
        """Antiderivative of the unit waveform on [0, 1], W(0) = 0; parameters from ``q``."""

    @property
    def batch_shape(self) -> tuple[int, ...]:  # noqa: D102 - documented on Light
        return () if self._batch is None else self._batch.shape

    # -- the Light interface ------------------------------------------------------------------
    @quiet_nonfinite
    def value(self, t: npt.ArrayLike) -> Any:  # noqa: D102 - documented on Light
        t = as_time(t)
        if self._batch is not None:
            return periodic_value(t, self._batch, self._w)
        u = t * self._F - self._p
        x = u - np.floor(u)
        # u - floor(u) can round up to exactly 1.0 for tiny negative u; it is the next cycle's 0.
        x = np.where(x >= 1.0, 0.0, x)
        out = self.offset + self.contrast * self._w(x)
        return _scalar_or_array(np.where(np.isfinite(t), out, np.nan))

    @quiet_nonfinite
    def integral(self, t0: npt.ArrayLike, t1: npt.ArrayLike) -> Any:  # noqa: D102
        if self._batch is not None:
            return periodic_integral(as_time(t0, "t0"), as_time(t1, "t1"), self._batch, self._W)
        a, b = np.broadcast_arrays(as_time(t0, "t0"), as_time(t1, "t1"))
        shape = a.shape
        a = np.ascontiguousarray(a).reshape(-1)
        b = np.ascontiguousarray(b).reshape(-1)
        out = np.empty(a.size)
        F, p, W1 = self._F, self._p, self._W1
        scale = self.contrast / F
        for start in range(0, a.size, _BLOCK):
            sl = slice(start, start + _BLOCK)
            u0 = a[sl] * F
            u0 -= p
            u1 = b[sl] * F
            u1 -= p
            n0 = np.floor(u0)
            n1 = np.floor(u1)
            u0 -= n0  # now the phase x0 in [0, 1]
            u1 -= n1
            n1 -= n0  # whole periods between the two ends
            r = self._W(u1)
            r -= self._W(u0)
            n1 *= W1
            r += n1
            r *= scale
            if self.offset:
                d = b[sl] - a[sl]
                d *= self.offset
                r += d
            out[sl] = r
        return _scalar_or_array(out.reshape(shape))

    # For a batch, _W1, _w_min, _w_max and _F are arrays of the batch shape, so these are too.
    def mean(self) -> Any:  # noqa: D102
        return self.offset + self.contrast * self._W1

    def minimum(self) -> Any:  # noqa: D102
        return self.offset + self.contrast * self._w_min

    def maximum(self) -> Any:  # noqa: D102
        return self.offset + self.contrast * self._w_max

    @property
    def period_s(self) -> Any:  # noqa: D102
        return 1.0 / self._F

    @property
    def fundamental_hz(self) -> Any:  # noqa: D102 - F itself: 1 / (1 / F) may differ in the last bit
        return self._F

    def breakpoints(self, t_start: float, t_end: float) -> FloatArray:  # noqa: D102
        if self._batch is not None:
            raise not_for_batch("breakpoints", self._batch.shape)
        if not t_end >= t_start:
            return np.empty(0)
        n_lo = math.floor(t_start * self._F - self._p) - 1
        n_hi = math.ceil(t_end * self._F - self._p) + 1
        cycles = np.arange(n_lo, n_hi + 1, dtype=np.float64)
        unit = np.asarray(self._unit_breaks[:-1])
        t = ((cycles[:, None] + unit[None, :] + self._p) / self._F).ravel()
        return np.unique(t[(t >= t_start) & (t <= t_end)])

    def _level_params(self) -> dict[str, Any]:
        return {"offset": self.offset, "contrast": self.contrast}


def check_level(offset: Any, contrast: Any) -> tuple[float, float]:
    """Check the level parameters shared by the periodic models: both finite and >= 0."""
    return check_non_negative("offset", offset), check_non_negative("contrast", contrast)


def check_lights(lights: Iterable[Any], name: str) -> tuple[Light, ...]:
    """Return ``lights`` as a tuple, refusing anything that is not a :class:`Light`."""
    out = tuple(lights)
    for i, light in enumerate(out):
        if not isinstance(light, Light):
            raise ParameterError.of(f"{name}[{i}]", f"must be a Light, got {light!r}")
    return out


def plot_times(light: Light, t_start: float, t_end: float, *, n: int = 4000) -> FloatArray:
    """Times at which to draw a light: a uniform grid plus each breakpoint and a point before it.

    The point just before a breakpoint makes jumps vertical. A light with more than 20 n
    breakpoints in the span (a very fast one) is drawn on the grid alone, which shows its
    envelope. For drawing only: integrals never sample.
    """
    bp = light.breakpoints(t_start, t_end)
    if bp.size > 20 * n:
        bp = np.empty(0)
    eps = 1e-9 * (t_end - t_start)
    t = np.concatenate([np.linspace(t_start, t_end, n), bp, bp - eps])
    return np.unique(t[(t >= t_start) & (t <= t_end)])
