"""Light models by name: build a light from plain data (a scene file's ``source`` mapping).

Exports :data:`KINDS` and :func:`from_dict`, the inverse of every light's ``to_dict``. The keys
are the constructors' parameter names (``{"kind": "pwm", "frequency_hz": 90, ...}``); composite
kinds nest (``{"kind": "sum", "lights": [...]}``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .._checks import validate_choice
from ..errors import InputError, ParameterError
from .ac import RectifiedAC
from .base import Light
from .combine import Blink, Scaled, Schedule, Sum
from .constant import Constant
from .pwm import PWM
from .tabulated import Tabulated, read_samples

__all__ = ["KINDS", "NESTED", "NESTED_LISTS", "from_dict"]

#: Light kinds by name, as ``to_dict`` writes them and scene files use them.
KINDS: dict[str, type[Light]] = {
    "pwm": PWM,
    "ac": RectifiedAC,
    "constant": Constant,
    "tabulated": Tabulated,
    "sum": Sum,
    "scaled": Scaled,
    "schedule": Schedule,
    "blink": Blink,
}


#: Parameters that hold one light, and parameters that hold a list of lights.
NESTED = ("light", "carrier")
NESTED_LISTS = ("lights",)


def from_dict(spec: Mapping[str, Any], *, base: str | os.PathLike[str] | None = None) -> Light:
    """Build a light from ``{"kind": name, **parameters}``.

    Parameters
    ----------
    spec : mapping
        ``kind`` is one of :data:`KINDS`; the other keys are the constructor's parameters.
        Nested lights (``lights``, ``light``, ``carrier``) are mappings of the same form. A
        ``tabulated`` light may give ``csv`` (a file of time_s, level rows) instead of its
        samples.
    base : path-like, optional
        The folder a relative ``csv`` path is taken from (a scene file's folder); default the
        current folder.

    Raises
    ------
    ParameterError
        For an unknown kind, an unknown or missing parameter, or a value the model refuses; its
        ``param`` is the key path of the parameter from ``spec`` (``"lights[1].duty_cycle"``).
    InputError
        When a ``csv`` file cannot be read (``param`` ends in ``csv``).
    """
    if not isinstance(spec, Mapping):
        raise ParameterError(f"a light must be a mapping with a 'kind' key, got {spec!r}")
    if "kind" not in spec:
        raise ParameterError(f"a light needs a 'kind' key (one of {', '.join(KINDS)})")
    kind = validate_choice("kind", spec["kind"], KINDS)
    params = {k: v for k, v in spec.items() if k != "kind"}
    for key in NESTED_LISTS:
        if key in params:
            params[key] = [_nested(x, f"{key}[{i}]", base) for i, x in enumerate(params[key])]
    for key in NESTED:
        if key in params:
            params[key] = _nested(params[key], key, base)
    cls = KINDS[kind]
    try:
        if kind == "tabulated" and "csv" in params:
            try:
                samples = read_samples(Path(base or ".") / params.pop("csv"))
            except (ParameterError, InputError) as exc:
                raise exc.within("csv") from None
            params["time_s"], params["level"] = samples
        return cls(**params)
    except TypeError as exc:
        raise ParameterError(f"light of kind {kind!r}: {exc}") from None


def _nested(spec: Any, where: str, base: str | os.PathLike[str] | None) -> Light:
    """A light inside another, its errors named by their path from the outer light."""
    try:
        return from_dict(spec, base=base)
    except (ParameterError, InputError) as exc:
        raise exc.within(where) from None
