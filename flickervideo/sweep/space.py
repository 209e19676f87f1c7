"""The configuration space of a sweep: a campaign's space over the sweep file's parameters.

Exports :func:`find_parameter` and :func:`space_of`, and names the space's own
(:class:`~flickervideo.campaign.space.Space`, :func:`~flickervideo.campaign.space.build_space`,
...), which the campaign package holds: grids in C order, random, Sobol and Latin-hypercube
samples numbered by id, the same for every file that sweeps.

Paths name a parameter of the sweep file, in the key-path dialect of
:mod:`~flickervideo.config.keys`: ``light.frequency_hz``, ``light.lights[1].duty_cycle`` (a part
of a sum), ``camera.exposure_ms``, ``pixel.hdr.exposures[1].exposure_ms``, ...
(:func:`find_parameter`); an axis of strings (``light.edge: [step, rc]``) is a categorical axis.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..campaign.space import ANY_KIND, AxisError, Resolver, Space, build_space
from ..config.keys import Key, parse_key, resolve_key
from ..errors import ParameterError
from .spec import SweepFile

__all__ = [
    "ANY_KIND",
    "AxisError",
    "Resolver",
    "Space",
    "build_space",
    "find_parameter",
    "space_of",
]

#: Paths that cannot be swept: they set array shapes or name a model.
_FIXED = {"camera.frames", "camera.roi_rows", "pixel.noise", "pixel.hdr"}
_ROOTS = ("light", "camera", "pixel")


def find_parameter(path: str, data: Mapping[str, Any]) -> tuple[list[Key], Any]:
    """The keys of the parameter ``path`` in the sweep's plain data, and the value there.

    The sweep's own rules on top of :func:`~flickervideo.config.keys.resolve_key`: a path starts
    with ``light``, ``camera`` or ``pixel``, and names one number or name that does not set an
    array's shape or name a model (not ``camera.frames``, ``pixel.hdr``, a ``kind``, ...).

    Raises
    ------
    ParameterError
        When the path names no parameter (naming the nearest part that exists), or one that
        cannot be swept.
    """
    try:
        parts = parse_key(path)
    except ParameterError:
        raise ParameterError("is not a parameter path such as light.duty_cycle") from None
    if parts[0] not in _ROOTS:
        raise ParameterError(
            f"a swept parameter starts with {', '.join(_ROOTS)} (e.g. light.frequency_hz)"
        )
    keys, node = resolve_key(parts, data, what="parameter", root="the sweep")
    if path in _FIXED or keys[-1] == "kind" or isinstance(node, dict | list):
        raise ParameterError("cannot be swept (it is not a single number or name)")
    return keys, node


def space_of(sweep: SweepFile) -> Space:
    """The configuration space of a validated sweep file; its paths are checked.

    Raises
    ------
    ParameterError
        For a path that names no parameter, values of the wrong type, an empty axis, or a
        range with min >= max (or <= 0 on a log scale).
    """
    return build_space(sweep.axes, sweep.sample, sweep.model_dump(), resolve=find_parameter)
