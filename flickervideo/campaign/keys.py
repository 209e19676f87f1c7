"""The scene keys a campaign sweeps: ``lights[0].source.frequency_hz``, ``lights[name=led].rect``.

Exports :func:`find_scene_key` (a :data:`~flickervideo.campaign.space.Resolver`). A key is written
in the one key-path dialect (:mod:`~flickervideo.config.keys`: an item of a list by its index or,
with ``[name=NAME]``, by its ``name`` key) and found in the scene's resolved data (every default
filled in), so a key the file leaves out (``camera.line_time_us``, ``sensor.cfa``) can be swept.
A value is put into the scene's own data with :func:`~flickervideo.config.keys.set_key`
(``defaults=`` the resolved data: a left-out section is added), which is then validated and
built as the file itself would be (derived values, such as the line time or the default ROIs,
follow the edit). What is the campaign's own here: which keys may be swept, and which take values
of any kind.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..config.keys import Key, parse_key, resolve_key
from ..errors import ParameterError
from .space import ANY_KIND

__all__ = ["find_scene_key"]

_EXAMPLE = "such as lights[0].source.frequency_hz or lights[name=led].source.duty_cycle"
#: Keys that name or choose a model rather than hold a value to sweep.
_FIXED = ("kind", "name")
#: Keys that take a number or a name (or a mapping: a spectrum, a QE curve), which the scene's
#: own validation checks rather than the axis' kind.
_ANY_KIND = ("white", "middle", "cfa", "qe", "spectrum")


def find_scene_key(path: str, data: Mapping[str, Any]) -> tuple[list[Key], Any]:
    """The keys of ``path`` in a scene's resolved data, and the value there.

    A key whose value may be a number or a name (``output.display.white``), or that is unset
    (``None``), gives :data:`~flickervideo.campaign.space.ANY_KIND`: the scene's own validation
    checks the values.

    Raises
    ------
    ParameterError
        When the path names no scene key (naming the nearest that exists), or one that is not a
        single number or name.
    """
    try:
        parts = parse_key(path)
    except ParameterError:
        raise ParameterError(f"is not a scene key {_EXAMPLE}") from None
    keys, node = resolve_key(parts, data, what="scene key", root="the scene")
    if keys[-1] in _FIXED or isinstance(node, dict | list):
        raise ParameterError("cannot be swept (it is not a single number or name)")
    if node is None or keys[-1] in _ANY_KIND:
        return keys, ANY_KIND
    return keys, node
