"""Parameter checks shared by every model, and the one wording of each rule.

The rules :func:`check_finite`, :func:`check_positive`, :func:`check_non_negative` and
:func:`check_interval` take a scalar or an array. A number (a numpy scalar or a 0-d array too)
is returned as a ``float``; an array of one or more dimensions, a list or a tuple (a batch of
models) as a new float64 array, every element checked. A refusal is a
:class:`~flickervideo.errors.ParameterError` that names the parameter, the value and what is
allowed, with the parameter's name as its ``param``; for an array it adds the first offending
element's index, ``duty_cycle must be in (0, 1), got 1.2 at index 3`` (an index tuple for an
array of more than one dimension, no index for an array of one element).
:func:`refuse_elements` raises such a message for a rule that involves several parameters.
:func:`validate_choice` is the single registry check for choices by name (edge shapes,
rectification, dimming modes, MMP references, ...) and :func:`one_of` its message, for checks
that accept more than names.

The words of each rule are written here once: :data:`MUST_BE_A_NUMBER`, :data:`MUST_BE_FINITE`,
:func:`must_be` (``must be > 0``), :func:`must_be_in` (``must be in (0, 1]``) and
:func:`is_not_one_of` (``'x' is invalid, it must be one of ('a', 'b')``). Every message
that states a rule uses them: these checks, the value types of a file
(:mod:`flickervideo.config.fields`) and pydantic's bounds as
:mod:`flickervideo.config.messages` words them, so a bound reads the same wherever it is met.

Messages quote values with :func:`show`, which cuts them to :data:`SHOW_LIMIT` characters
(looking at no more of a container than it shows). Files a user names are read by
:mod:`flickervideo._files`.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable
from typing import Any, overload

import numpy as np
import numpy.typing as npt

from .errors import ParameterError

__all__ = [
    "MUST_BE_A_NUMBER",
    "MUST_BE_FINITE",
    "SHOW_LIMIT",
    "at_index",
    "check_finite",
    "check_interval",
    "check_non_negative",
    "check_positive",
    "integer_digits",
    "is_not_one_of",
    "must_be",
    "must_be_in",
    "nearest",
    "one_of",
    "refuse_elements",
    "show",
    "validate_choice",
]

#: The most characters of a value a message quotes (:func:`show`).
SHOW_LIMIT = 80

#: The words of the rule "a number" (not a string, a boolean, ...).
MUST_BE_A_NUMBER = "must be a number"
#: The words of the rule "a finite number" (not NaN, inf, or an integer beyond float64).
MUST_BE_FINITE = "must be a finite number"


def must_be(op: str, limit: float) -> str:
    """``must be > 0``: the words of a one-sided bound; ``op`` is ``>``, ``>=``, ``<`` or ``<=``."""
    return f"must be {op} {limit:g}"


def must_be_in(
    low: float, high: float, *, closed_low: bool = False, closed_high: bool = False
) -> str:
    """``must be in (0, 1]``: the words of a two-sided bound, a bracket for a closed end."""
    left = "[" if closed_low else "("
    right = "]" if closed_high else ")"
    return f"must be in {left}{low:g}, {high:g}{right}"


def is_not_one_of(value: Any, choices: Iterable[Any], *, more: str = "") -> str:
    """``'square' is invalid, it must be one of ('step', 'rc')``: the words of a choice by name.

    ``more`` follows, after a space (``"or a gamma > 0"``, ``"(did you mean 'rc'?)"``).
    """
    listed = ", ".join(repr(c) for c in choices)
    tail = f" {more}" if more else ""
    return f"{show(value)} is invalid, it must be one of ({listed}){tail}"


def show(value: Any, *, limit: int = SHOW_LIMIT) -> str:
    """``repr`` of a parameter value for messages, cut to ``limit`` characters (``...``).

    Numpy scalars are shown as plain numbers. Only as much of a container is looked at as the
    cut shows, so a huge or self-repeating value (a YAML alias bomb) costs no more than a small
    one; an integer too long to show whole is described by its number of digits.
    """
    if isinstance(value, np.generic):
        value = value.item()
    text = _repr_upto(value, limit + 1)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _repr_upto(value: Any, budget: int) -> str:
    """``repr(value)``, or a text longer than ``budget`` that begins as it does."""
    if isinstance(value, str):
        return repr(value if len(value) <= budget else value[:budget])
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, (list, tuple, set, frozenset, dict)):
            return _container_upto(value, budget)
        return repr(value)
    if value.bit_length() > 3 * budget + 64:  # far more digits than shown
        return f"<an integer of {integer_digits(value)} digits>"
    return repr(value)


def integer_digits(value: int) -> str:
    """The number of decimal digits of an integer, as text (``"about N"`` beyond 4000)."""
    if value.bit_length() <= 13_000:  # within Python's limit for int -> str (4300 digits)
        return str(len(str(abs(value))))
    return f"about {int(value.bit_length() * math.log10(2)) + 1}"


def _container_upto(value: Any, budget: int) -> str:
    if isinstance(value, dict):
        head, tail = "{", "}"
        items: Iterable[Any] = value.items()
    elif isinstance(value, list):
        head, tail, items = "[", "]", value
    elif isinstance(value, tuple):
        head, tail, items = "(", ",)" if len(value) == 1 else ")", value
    else:  # a set: {1, 2}; a frozenset: frozenset({1, 2})
        if not value:
            return f"{type(value).__name__}()"
        head = "{" if type(value) is set else f"{type(value).__name__}({{"
        tail, items = "}" if type(value) is set else "})", value
    text = head
    for i, item in enumerate(items):
        room = budget - len(text)
        if room <= 0:
            return text + "..."
        sep = ", " if i else ""
        if isinstance(value, dict):
            k = _repr_upto(item[0], room)
            part = f"{sep}{k}: {_repr_upto(item[1], room - len(k))}"
        else:
            part = sep + _repr_upto(item, room)
        text += part
    return text + tail


def _as_float(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise ParameterError.of(name, f"{MUST_BE_A_NUMBER}, got {show(value)}")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ParameterError.of(name, f"{MUST_BE_A_NUMBER}, got {show(value)}") from None
    except OverflowError:  # an integer beyond float64's range
        raise ParameterError.of(name, f"{MUST_BE_FINITE}, got {show(value)}") from None
    return out


def _is_array(value: Any) -> bool:
    """An array of one or more dimensions, a list or a tuple: checked element by element.

    Numbers, numpy scalars and 0-d arrays are single values, as a light's batch tells them
    (:func:`~flickervideo.light.batch.is_batch`).
    """
    if isinstance(value, (list, tuple)):
        return True
    if isinstance(value, (str, bytes)) or not hasattr(value, "__array__"):
        return False
    return bool(np.ndim(value) > 0)


def _rule(name: str, value: Any, ok: Callable[[Any], Any] | None, words: str) -> Any:
    """``value`` as a float (a scalar) or a float64 array, finite and where ``ok`` holds."""
    if _is_array(value):
        out, raw = _as_float_array(name, value)
        refuse_elements(name, ~np.isfinite(out), raw, MUST_BE_FINITE)
        if ok is not None:
            refuse_elements(name, ~ok(out), raw, words)
        return out
    x = _as_float(name, value)
    if not math.isfinite(x):
        raise ParameterError.of(name, f"{MUST_BE_FINITE}, got {show(value)}")
    if ok is not None and not ok(x):
        raise ParameterError.of(name, f"{words}, got {show(value)}")
    return x


@overload
def check_finite(name: str, value: float) -> float: ...
@overload
def check_finite(name: str, value: object) -> Any: ...
def check_finite(name: str, value: Any) -> Any:
    """``value`` as a float, or a float64 array (see the module docstring); finite."""
    return _rule(name, value, None, MUST_BE_FINITE)


@overload
def check_positive(name: str, value: float) -> float: ...
@overload
def check_positive(name: str, value: object) -> Any: ...
def check_positive(name: str, value: Any) -> Any:
    """``value`` as a float, or a float64 array; finite and > 0."""
    return _rule(name, value, lambda x: x > 0, must_be(">", 0))


@overload
def check_non_negative(name: str, value: float) -> float: ...
@overload
def check_non_negative(name: str, value: object) -> Any: ...
def check_non_negative(name: str, value: Any) -> Any:
    """``value`` as a float, or a float64 array; finite and >= 0."""
    return _rule(name, value, lambda x: x >= 0, must_be(">=", 0))


@overload
def check_interval(
    name: str,
    value: float,
    low: float,
    high: float,
    *,
    closed_low: bool = ...,
    closed_high: bool = ...,
) -> float: ...
@overload
def check_interval(
    name: str,
    value: object,
    low: float,
    high: float,
    *,
    closed_low: bool = ...,
    closed_high: bool = ...,
) -> Any: ...
def check_interval(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    closed_low: bool = False,
    closed_high: bool = False,
) -> Any:
    """``value`` as a float, or a float64 array; finite and between ``low`` and ``high``.

    The ends are open unless ``closed_low`` or ``closed_high``. The message spells the
    interval with brackets, e.g. ``duty_cycle must be in (0, 1), got 1.2`` (for an array:
    ``... got 1.2 at index 3``).
    """

    def inside(x: Any) -> Any:
        return (x >= low if closed_low else x > low) & (x <= high if closed_high else x < high)

    words = must_be_in(low, high, closed_low=closed_low, closed_high=closed_high)
    return _rule(name, value, inside, words)


# -- messages about elements of array parameters -------------------------------------------------
def at_index(shape: tuple[int, ...], flat: int) -> str:
    """`` at index i`` (or `` at index (i, j)``) of element ``flat`` of an array of ``shape``.

    Empty for an array of at most one element, whose message reads as the scalar's.
    """
    if math.prod(shape) <= 1:
        return ""
    if len(shape) == 1:
        return f" at index {flat}"
    return f" at index {tuple(int(i) for i in np.unravel_index(flat, shape))}"


def refuse_elements(
    name: str,
    bad: npt.ArrayLike,
    values: npt.ArrayLike,
    detail: str | Callable[[int], str],
    *,
    tail: str = "",
) -> None:
    """Raise ``"{name} {detail}, got {value}{at index}{tail}"`` at the first True of ``bad``.

    Parameters
    ----------
    name : str
        The parameter at fault.
    bad : array_like of bool
        Where the rule is broken.
    values : array_like
        The parameter's values, broadcastable to the shape of ``bad``; the message shows the
        offending one.
    detail : str or callable
        What is allowed (``"must be >= 0"``), or a function of the flat index that says it.
    tail : str
        Text after the value (``"; use edge 'linear'"``).
    """
    bad = np.asarray(bad)
    if not bad.any():
        return
    i = int(np.argmax(bad.reshape(-1)))
    shown = np.broadcast_to(np.asarray(values), bad.shape).reshape(-1)[i]
    what = detail(i) if callable(detail) else detail
    raise ParameterError.of(name, f"{what}, got {show(shown)}{at_index(bad.shape, i)}{tail}")


def _as_float_array(name: str, value: Any) -> tuple[npt.NDArray[np.float64], npt.NDArray[Any]]:
    """``value`` as a new float64 array, and as given (for messages); refuse non-numbers."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):  # ragged nested lists
        raise ParameterError.of(
            name, f"{MUST_BE_A_NUMBER} or an array of numbers, got {show(value)}"
        ) from None
    if raw.dtype.kind in "iuf" and not (isinstance(value, (list, tuple)) and _has_bool(value)):
        return raw.astype(np.float64), raw
    if raw.dtype.kind in "iuf":  # numbers, with True or False among them: show those as given
        raw = np.asarray(value, dtype=object)
    out = np.empty(raw.shape)
    flat = raw.reshape(-1)
    for i in range(flat.size):  # bool, complex, text or objects: element by element
        v = flat[i]
        at = at_index(raw.shape, i)
        if raw.dtype.kind in "bc" or isinstance(v, (bool, np.bool_, complex, np.complexfloating)):
            raise ParameterError.of(name, f"{MUST_BE_A_NUMBER}, got {show(v)}{at}")
        try:
            out.flat[i] = float(v)
        except (TypeError, ValueError):
            raise ParameterError.of(name, f"{MUST_BE_A_NUMBER}, got {show(v)}{at}") from None
        except OverflowError:  # an integer beyond float64's range
            raise ParameterError.of(name, f"{MUST_BE_FINITE}, got {show(v)}{at}") from None
    return out, raw


def _has_bool(values: list[Any] | tuple[Any, ...]) -> bool:
    """Whether a (nested) list holds True or False, which numpy would take as 1 and 0."""
    return any(
        isinstance(v, (bool, np.bool_)) or (isinstance(v, (list, tuple)) and _has_bool(v))
        for v in values
    )


def validate_choice(name: str, value: Any, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices``; otherwise raise one registry-style message.

    Examples
    --------
    >>> validate_choice("edge", "rc", ("step", "linear", "rc"))
    'rc'
    """
    options = tuple(choices)
    if not isinstance(value, str) or value not in options:
        raise one_of(name, value, options)
    return value


def nearest(value: str, options: Iterable[str], *, cutoff: float = 0.6) -> str | None:
    """The option closest to a misspelt ``value`` (for "did you mean"), or None."""
    hint = difflib.get_close_matches(str(value), [str(o) for o in options], n=1, cutoff=cutoff)
    return hint[0] if hint else None


def one_of(name: str, value: Any, choices: Iterable[Any], *, more: str = "") -> ParameterError:
    """The error for a value that is not one of ``choices``, in the registry's one wording.

    ``more`` names what else is allowed (``"or a gamma > 0"``). The error's ``param`` is
    ``name`` when that is a key path, and its ``detail`` starts with the value.

    Examples
    --------
    >>> str(one_of("edge", "square", ("step", "rc")))
    "edge 'square' is invalid, it must be one of ('step', 'rc')"
    """
    return ParameterError.of(name, is_not_one_of(value, choices, more=more))
