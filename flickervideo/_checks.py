"""Parameter checks shared by every model, with one message style.

``check_*`` functions return the value converted to ``float`` (or the validated name) and raise
:class:`~flickervideo.errors.ParameterError` with a message that names the parameter, the value
and what is allowed, and with the parameter's name as its ``param``. :func:`validate_choice` is
the single registry check for choices by name (edge shapes, rectification, dimming modes, MMP
references, ...) and :func:`one_of` its message, for checks that accept more than names.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from .errors import ParameterError

__all__ = [
    "check_finite",
    "check_interval",
    "check_non_negative",
    "check_positive",
    "one_of",
    "validate_choice",
]


def show(value: Any) -> str:
    """``repr`` of a parameter value for messages, numpy scalars shown as plain numbers."""
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def _as_float(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise ParameterError.of(name, f"must be a number, got {show(value)}")
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ParameterError.of(name, f"must be a number, got {show(value)}") from None
    except OverflowError:  # an integer beyond float64's range
        raise ParameterError.of(name, f"must be a finite number, got {show(value)}") from None
    return out


def check_finite(name: str, value: Any) -> float:
    """Return ``value`` as a float; refuse NaN, inf and non-numbers."""
    out = _as_float(name, value)
    if not math.isfinite(out):
        raise ParameterError.of(name, f"must be a finite number, got {show(value)}")
    return out


def check_positive(name: str, value: Any) -> float:
    """Return ``value`` as a float; it must be finite and > 0."""
    out = check_finite(name, value)
    if out <= 0:
        raise ParameterError.of(name, f"must be > 0, got {show(value)}")
    return out


def check_non_negative(name: str, value: Any) -> float:
    """Return ``value`` as a float; it must be finite and >= 0."""
    out = check_finite(name, value)
    if out < 0:
        raise ParameterError.of(name, f"must be >= 0, got {show(value)}")
    return out


def check_interval(
    name: str,
    value: Any,
    low: float,
    high: float,
    *,
    closed_low: bool = False,
    closed_high: bool = False,
) -> float:
    """Return ``value`` as a float; it must lie in the interval from ``low`` to ``high``.

    The message spells the interval with brackets, e.g. ``duty_cycle must be in (0, 1), got 1.2``.
    """
    out = check_finite(name, value)
    ok_low = out >= low if closed_low else out > low
    ok_high = out <= high if closed_high else out < high
    if not (ok_low and ok_high):
        left = "[" if closed_low else "("
        right = "]" if closed_high else ")"
        raise ParameterError.of(
            name, f"must be in {left}{_fmt(low)}, {_fmt(high)}{right}, got {show(value)}"
        )
    return out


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


def one_of(name: str, value: Any, choices: Iterable[Any], *, more: str = "") -> ParameterError:
    """The error for a value that is not one of ``choices``, in the registry's one wording.

    ``more`` names what else is allowed (``"or a gamma > 0"``). The error's ``param`` is
    ``name`` when that is a key path, and its ``detail`` starts with the value.

    Examples
    --------
    >>> str(one_of("edge", "square", ("step", "rc")))
    "edge 'square' is invalid, it must be one of ('step', 'rc')"
    """
    listed = ", ".join(repr(c) for c in choices)
    tail = f" {more}" if more else ""
    return ParameterError.of(name, f"{show(value)} is invalid, it must be one of ({listed}){tail}")


def _fmt(x: float) -> str:
    return f"{x:g}"
