"""Each configuration checked in its own scene, before any render starts where feasible.

Exports :func:`check_configurations`, :func:`check_ids`, :func:`configuration_error` and
:data:`CHECK_ALL`. A value is checked with every other axis at that configuration's value, by
building the scene of the configuration (the scene's own validation types each value by the key
it sets: ``sensor.noise`` takes true/false, ``lights[0].source.hlc`` a number the edge of that
configuration allows). Building a small scene takes well under a millisecond, so:

- a campaign of at most :data:`CHECK_ALL` configurations (20000) is checked whole when it is
  loaded (``validate`` and ``dataset`` alike), one configuration at a time;
- a larger one is checked at load on the combinations that matter, every pair of axes at their
  probe values (each name, each number's ends; the other axes at their first values), a sample
  on its first :data:`CHECK_ALL` points; then every chunk checks all its configurations before
  it renders the first of them, so a refused configuration stops the run before its chunk
  writes anything.

Memory stays that of one configuration (ids are walked, never listed). A refused configuration
is one line naming the file and line of the axis value at fault (the axis whose key is nearest
the key the scene refused), the scene key and the configuration with its axis values::

    c.yaml:9: axes['lights[0].source.hlc']: 0.001 in configuration 1
    (lights[0].source.edge='step', lights[0].source.hlc=0.001): lights[0].source: hlc must be
    0 for edge 'step', got 0.001; ...

(on one line).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import numpy as np

from .._checks import show
from ..config.keys import Key, Named, format_key, parse_key
from ..errors import FlickerVideoError, ParameterError, SceneError

if TYPE_CHECKING:
    from .plan import CampaignPlan
    from .space import Space

__all__ = ["CHECK_ALL", "check_configurations", "check_ids", "configuration_error"]

#: Campaigns of at most this many configurations are checked whole at load.
CHECK_ALL = 20000


def check_configurations(plan: CampaignPlan) -> None:
    """Build the scene of every configuration (or, above :data:`CHECK_ALL`, those that matter).

    Raises
    ------
    SceneError
        For the first configuration the scene refuses (:func:`configuration_error`).
    """
    ids = range(plan.n) if plan.n <= CHECK_ALL else _pairs(plan.space)
    for i in ids:
        plan.config_scene(i)


def check_ids(plan: CampaignPlan, start: int, stop: int) -> None:
    """Build the scenes of configurations ``start .. stop - 1`` (a chunk, before its renders)."""
    for i in range(start, stop):
        plan.config_scene(i)


def _probe_indices(values: np.ndarray[Any, Any]) -> list[int]:
    """Where an axis' probe values are: each name's first place, or a number axis' ends."""
    if values.dtype == object:
        seen: dict[Any, int] = {}
        for i, v in enumerate(values.tolist()):
            seen.setdefault(v, i)
        return list(seen.values())
    return sorted({int(np.argmin(values)), int(np.argmax(values))})


def _pairs(space: Space) -> Iterator[int]:
    """Configuration ids of every pair of axes at their probe values (a sample: its first)."""
    if space.kind != "grid":
        yield from range(min(space.n, CHECK_ALL))
        return
    probes = [_probe_indices(a) for a in space.axes]
    d = len(probes)
    if d == 1:
        yield from probes[0]
        return
    for j, k in itertools.combinations(range(d), 2):
        for a, b in itertools.product(probes[j], probes[k]):
            index = [0] * d
            index[j], index[k] = a, b
            yield int(np.ravel_multi_index(index, space.shape))


def _common(a: list[Any], b: list[Any]) -> int:
    n = 0
    for x, y in zip(a, b, strict=False):
        if x != y:
            break
        n += 1
    return n


def _axis_keys(plan: CampaignPlan) -> list[list[Key | Named]]:
    try:
        return [list(k) for k in plan.keys]
    except FlickerVideoError:  # keys not found yet (configuration 0 refused): as written
        return [list(parse_key(p)) for p in plan.space.paths]


def blame(plan: CampaignPlan, param: str | None) -> tuple[int, int]:
    """The axis nearest the refused key ``param`` and how many keys they share (ties: last)."""
    try:
        refused = list(parse_key(param)) if param else []
    except ParameterError:
        refused = []
    scores = [_common(refused, keys) for keys in _axis_keys(plan)]
    best = max(scores)
    j = max(i for i, s in enumerate(scores) if s == best)
    return j, best


def _value_place(plan: CampaignPlan, j: int, config_id: int) -> tuple[tuple[str, ...], int | None]:
    """The key path of axis ``j`` in the file, and the line of this configuration's value."""
    path = plan.space.paths[j]
    lines = plan.lines[j] if j < len(plan.lines) else ()
    if plan.space.kind == "grid":
        k = int(np.unravel_index(config_id, plan.space.shape)[j])
        line = lines[k] if len(lines) > 1 else (lines[0] if lines else None)
        return ("axes", path), line
    return ("sample", "ranges", path), lines[0] if lines else None


def _shown(value: Any) -> str:
    """A value as the file writes it: ``true``/``false``, a number, a quoted name."""
    return str(value).lower() if isinstance(value, bool) else show(value)


def configuration_error(plan: CampaignPlan, config_id: int, exc: FlickerVideoError) -> SceneError:
    """One line for a configuration the scene refuses: file:line, axis, value, configuration."""
    if isinstance(exc, SceneError) and str(exc).startswith(f"{plan.origin}:"):
        return exc  # already placed (a chunk's check seen again)
    param, detail = getattr(exc, "param", None), getattr(exc, "detail", None)
    said = f"{param}: {detail}" if param and detail else str(exc)
    values = plan.values(config_id)
    j, _ = blame(plan, param)
    at, line = _value_place(plan, j, config_id)
    given = ", ".join(f"{p}={_shown(v)}" for p, v in values.items())
    where = plan.origin if line is None else f"{plan.origin}:{line}"
    value = _shown(values[plan.space.paths[j]])
    message = f"{value} in configuration {config_id} ({given}): {said}"
    return SceneError(f"{where}: {format_key(at)}: {message}", param=format_key(at),
                      detail=message)  # fmt: skip
