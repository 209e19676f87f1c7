"""Batches of lights: one light object whose numeric parameters are arrays that broadcast.

A sweep evaluates many lights at once: a million lights cost one set of array operations, not a
million objects (``docs/design.md``, "Batches of lights"). ``PWM``, ``RectifiedAC``, ``Constant``
and ``Scaled`` accept arrays for their numeric parameters; the arrays broadcast against each other
to the light's ``batch_shape``, and against the times given to ``value(t)`` and
``integral(t0, t1)``: parameters of shape (n, 1) with times of shape (n, F) give (n, F). Element i
of a batch is the light built from element i of every parameter, to the same exact closed forms.

Exports the helpers the models share in batch mode:

- :func:`is_batch`, :func:`broadcast_params` (:func:`broadcast_against`) and :func:`store`: tell
  a batch from a single light, find the batch shape, and keep the checked parameters (floats, or
  read-only float64 arrays);
- :class:`Params`: the per-element parameter arrays that the unit waveforms read;
- :func:`periodic_integral` and :func:`periodic_value`: the seed paper's eq. 4 integral and the
  level of a batch of periodic lights, with the same operations, element by element, as the
  scalar path of :class:`~flickervideo.light.base.PeriodicLight`;
- :func:`common_period`, :func:`period_array`: periods of composite batches, NaN where an
  element is not periodic;
- :class:`ArrayFieldsEq`: ``==`` and ``hash`` for frozen dataclasses whose fields may be arrays;
- :func:`broadcast_parts`: the batch shape of a composite light's parts;
- :func:`plain`, :func:`not_for_batch`, :func:`single`, :func:`refuse_batch_light`: plain data
  for ``to_dict``, and the errors of what a batch does not offer.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import show
from ..errors import ParameterError

__all__ = [
    "BLOCK",
    "ArrayFieldsEq",
    "BatchRefused",
    "Params",
    "broadcast_against",
    "broadcast_params",
    "broadcast_parts",
    "common_period",
    "is_batch",
    "not_for_batch",
    "period_array",
    "periodic_integral",
    "periodic_value",
    "plain",
    "refuse_batch_light",
    "single",
    "store",
]

FloatArray = npt.NDArray[np.float64]
Waveform = Callable[[FloatArray, Any], FloatArray]

#: Elements per block of the periodic integral, for single lights and batches alike: small enough
#: that the temporaries of one block stay in the CPU cache, large enough that the per-call
#: overhead of numpy vanishes.
BLOCK = 8192


def is_batch(*values: Any) -> bool:
    """Whether any of ``values`` is an array (or list) of one or more dimensions.

    Numbers and 0-d arrays are single values, as they have always been.
    """
    for v in values:
        if isinstance(v, (list, tuple)):
            return True
        if hasattr(v, "__array__") and not isinstance(v, (str, bytes)) and np.ndim(v) > 0:
            return True
    return False


def broadcast_against(name: str, own: tuple[int, ...], shape: tuple[int, ...], of: str) -> Any:
    """``np.broadcast_shapes(shape, own)``; a ParameterError naming ``name`` if they do not fit.

    ``own`` is the shape of parameter ``name``, ``shape`` that of ``of`` (words: "the light").
    """
    try:
        return np.broadcast_shapes(shape, own)
    except ValueError:
        raise ParameterError.of(
            name, f"has shape {own}, which does not broadcast against the shape {shape} of {of}"
        ) from None


def broadcast_params(params: Mapping[str, float | FloatArray]) -> tuple[int, ...]:
    """The broadcast shape of checked parameters (floats or arrays); a ParameterError if none.

    The error names the first parameter whose shape does not fit the ones before it.
    """
    shape: tuple[int, ...] = ()
    seen: list[str] = []
    for name, v in params.items():
        shape = broadcast_against(name, np.shape(v), shape, ", ".join(seen))
        if np.ndim(v):
            seen.append(name)
    return shape


def broadcast_parts(lights: Sequence[Any], name: str) -> tuple[int, ...]:
    """The broadcast of the parts' batch shapes; a ParameterError names a part that does not fit.

    ``name`` is the parameter that holds the parts (``"lights"``).
    """
    shape: tuple[int, ...] = ()
    for i, light in enumerate(lights):
        shape = broadcast_against(f"{name}[{i}]", light.batch_shape, shape, "the lights before it")
    return shape


def store(obj: object, params: Mapping[str, float | FloatArray]) -> None:
    """Set checked parameters on a frozen model: floats as floats, arrays made read-only."""
    for name, v in params.items():
        if isinstance(v, np.ndarray) and v.ndim:
            v.flags.writeable = False
            object.__setattr__(obj, name, v)
        else:
            object.__setattr__(obj, name, float(v))


def plain(value: Any) -> Any:
    """A parameter as plain data for ``to_dict``: arrays as (nested) lists, the rest unchanged."""
    return value.tolist() if isinstance(value, np.ndarray) else value


class BatchRefused(ParameterError):
    """A model that takes single numbers or single lights only was given a batch.

    A sweep catches this one to fall back on one light object per configuration.
    """


def not_for_batch(what: str, shape: tuple[int, ...]) -> ParameterError:
    """The error for an operation that a batch of lights does not offer."""
    return ParameterError(f"{what} is not defined for a batch of lights (batch shape {shape})")


def single(name: str, value: Any, what: str) -> None:
    """Refuse an array where a model takes one number only (``what``: the model, in words)."""
    if is_batch(value):
        try:
            got = f"an array of shape {np.shape(value)}"
        except ValueError:
            got = show(value)
        raise BatchRefused.of(
            name, f"must be a single number: {what} takes no batch of values, got {got}"
        )


def refuse_batch_light(name: str, light: Any, what: str) -> None:
    """Refuse a batch of lights where a model (``what``, in words) takes single lights only."""
    if light.batch_shape:
        raise BatchRefused.of(
            name,
            f"must be a single light: {what} takes no batch of lights, got one of batch shape "
            f"{light.batch_shape}",
        )


class Params:
    """The parameters of a batch of lights as the unit waveforms read them.

    Attributes named in ``names`` are per-element arrays of the batch ``shape`` (broadcast,
    read-only views); the other attributes (an edge's name, a mask that is ``None``) hold for
    every element. The waveform functions ``_w(x, q)`` and ``_W(x, q)`` read the same
    attribute names from a single light (``q`` is the light itself) and from a ``Params``.

    Parameters
    ----------
    shape : tuple of int
        The batch shape.
    arrays : mapping of str to array_like
        The per-element parameters, each broadcastable to ``shape``.
    **shared
        Attributes common to every element.
    """

    shape: tuple[int, ...]
    names: tuple[str, ...]

    def __init__(
        self, shape: tuple[int, ...], arrays: Mapping[str, npt.ArrayLike], **shared: Any
    ) -> None:
        self.shape = shape
        self.names = tuple(arrays)
        for name, v in shared.items():
            setattr(self, name, v)
        for name, v in arrays.items():
            setattr(self, name, np.broadcast_to(np.asarray(v), shape))

    # The attributes are the model's: to the type checker any name reads and writes as Any.
    def __getattr__(self, name: str) -> Any:
        raise AttributeError(name)

    def __setattr__(self, name: str, value: Any) -> None:
        object.__setattr__(self, name, value)

    def arrays(self) -> list[npt.NDArray[Any]]:
        """The per-element arrays, in the order of ``names``."""
        return [getattr(self, n) for n in self.names]

    def block(self, chunk: Sequence[npt.NDArray[Any]]) -> Params:
        """A copy whose per-element arrays are ``chunk`` (one block of each, in ``names`` order)."""
        out = object.__new__(Params)
        out.__dict__.update(self.__dict__)
        out.__dict__.update(zip(self.names, chunk, strict=True))
        return out


def _iterator(ops: list[Any], n_in: int) -> np.nditer:
    """Blocks of BLOCK elements of ``n_in`` broadcast inputs and one new float64 output."""
    options: dict[str, Any] = {
        "flags": ["external_loop", "buffered", "zerosize_ok"],
        "op_flags": [["readonly"]] * n_in + [["writeonly", "allocate"]],
        "op_dtypes": [None] * n_in + [np.dtype(np.float64)],
        "order": "C",  # a C-contiguous result, as a single light's
        "buffersize": BLOCK,
    }
    try:
        return np.nditer(ops, **options)
    except ValueError:
        shapes = ", ".join(str(np.shape(x)) for x in ops[:2])
        raise ParameterError(
            f"t0 and t1 (shapes {shapes}) must broadcast against the batch shape "
            f"{np.shape(ops[2])} of the lights"
        ) from None


def periodic_integral(a: FloatArray, b: FloatArray, q: Params, W: Waveform) -> FloatArray:
    """Eq. 4 for a batch: the integral of offset + contrast w(frac(F t - p)) over [a, b].

    Parameters
    ----------
    a, b : ndarray, s
        Window starts and ends, float64, broadcastable against each other and ``q.shape``.
    q : Params
        The batch, with the per-element ``F`` (Hz), ``p`` (cycles, in [0, 1)), ``W1`` (W(1)),
        ``scale`` (contrast / F) and ``offset`` besides the waveform's own arrays.
    W : callable
        ``W(x, q_block)``, the antiderivative of the unit waveform on [0, 1].

    Returns
    -------
    ndarray, s x level units
        The integral in the broadcast shape of ``a``, ``b`` and the batch.

    Notes
    -----
    The broadcasting iterator hands out blocks of :data:`BLOCK` elements of every operand (the
    parameters repeated as the broadcast demands, never materialised at full size), and each
    block goes through the operations of ``PeriodicLight.integral``'s scalar loop in the same
    order, so an element's result is the single light's, bit for bit, when the parameters are.
    """
    level = [q.F, q.p, q.W1, q.scale] + ([q.offset] if q.has_offset else [])
    ops = [a, b, *level, *q.arrays(), None]
    it = _iterator(ops, len(ops) - 1)
    first = 2 + len(level)
    with it:
        for chunk in it:
            a_, b_, F, p, W1, scale = chunk[:6]
            qb = q.block(chunk[first:-1])
            u0 = a_ * F
            u0 -= p
            u1 = b_ * F
            u1 -= p
            n0 = np.floor(u0)
            n1 = np.floor(u1)
            u0 -= n0  # now the phase x0 in [0, 1]
            u1 -= n1
            n1 -= n0  # whole periods between the two ends
            r = W(u1, qb)
            r -= W(u0, qb)
            n1 *= W1
            r += n1
            r *= scale
            if q.has_offset:
                d = b_ - a_
                d *= chunk[6]
                r += d
            chunk[-1][...] = r
        out: FloatArray = it.operands[-1]
    return out


def periodic_value(t: FloatArray, q: Params, w: Waveform) -> FloatArray:
    """The level offset + contrast w(frac(F t - p)) of a batch at times ``t`` (s), broadcast."""
    u = t * q.F - q.p
    x = u - np.floor(u)
    # u - floor(u) can round up to exactly 1.0 for tiny negative u; it is the next cycle's 0.
    x = np.where(x >= 1.0, 0.0, x)
    out = q.offset + q.contrast * w(x, q)
    return np.where(np.isfinite(t), out, np.nan)


def period_array(period: Any, shape: tuple[int, ...]) -> FloatArray:
    """A period (float, array or ``None``) as a new float64 array of ``shape``, None as NaN."""
    p = np.nan if period is None else period
    return np.array(np.broadcast_to(np.asarray(p, dtype=np.float64), shape))


def common_period(lights: Sequence[Any], shape: tuple[int, ...]) -> FloatArray:
    """Element by element, the period shared by the parts that vary, NaN where there is none.

    The rule of the single ``Sum``: parts whose minimum equals their maximum are constant and
    take any period; the others must agree to 1e-12 relative.
    """
    out = np.full(shape, np.nan)
    have = np.zeros(shape, dtype=bool)
    agree = np.ones(shape, dtype=bool)
    for light in lights:
        vary = np.broadcast_to(np.asarray(light.maximum() != light.minimum()), shape)
        p = period_array(light.period_s, shape)
        out = np.where(vary & ~have, p, out)
        have = have | vary
        with np.errstate(invalid="ignore"):
            agree &= ~vary | (np.abs(p - out) <= 1e-12 * out)
    return np.where(have & agree, out, np.nan)


def _hashable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return ("ndarray", value.shape, (value + 0.0).tobytes())  # + 0.0: -0.0 equals 0.0
    return value


class ArrayFieldsEq:
    """``==`` and ``hash`` for a frozen dataclass whose fields may hold numpy arrays.

    The dataclass methods compare tuples of the fields, which is ambiguous for arrays; these
    compare arrays by shape and values. For fields without arrays they are the dataclass ones:
    the same tuple is compared and hashed. Use with ``@dataclass(eq=False)``.
    """

    def _fields_key(self) -> tuple[Any, ...]:
        fields = dataclasses.fields(self)  # type: ignore[arg-type]
        return tuple(_hashable(getattr(self, f.name)) for f in fields if f.compare)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        assert isinstance(other, ArrayFieldsEq)
        return self._fields_key() == other._fields_key()

    def __hash__(self) -> int:
        return hash(self._fields_key())
