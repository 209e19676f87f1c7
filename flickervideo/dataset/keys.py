"""Scene keys by dotted name: ``lights[0].source.frequency_hz``, ``lights[name=led].rect``.

Exports :func:`resolve_key` (a :data:`~flickervideo.sweep.space.Resolver`) and
:func:`put_key`. A key is found in the scene's resolved data (every default filled in), so a
key the file leaves out (``camera.line_time_us``, ``sensor.cfa``) can be swept; a value is put
into the scene's own data, which is then validated and built as the file itself would be
(derived values, such as the line time or the default ROIs, follow the edit). An item of a
list is chosen by its index or, with ``[name=NAME]``, by its ``name`` key.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Mapping
from typing import Any

from .._checks import nearest
from ..config.yaml import Key, format_path
from ..errors import ParameterError
from ..sweep.space import ANY_KIND

__all__ = ["parse_key", "put_key", "resolve_key"]

_TOKEN = re.compile(r"(?:^|\.)([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]|\[name=([^\]]+)\]")
_EXAMPLE = "such as lights[0].source.frequency_hz or lights[name=led].source.duty_cycle"


def parse_key(path: str) -> list[Key | tuple[str, str]]:
    """``"lights[name=led].rect"`` as ``["lights", ("name", "led"), "rect"]``.

    Raises
    ------
    ParameterError
        When ``path`` is not a dotted key.
    """
    out: list[Key | tuple[str, str]] = []
    pos = 0
    while pos < len(path):
        m = _TOKEN.match(path, pos)
        if m is None or (pos == 0 and m.group(1) is None):
            raise ParameterError(f"is not a scene key {_EXAMPLE}")
        name, index, label = m.groups()
        out.append(
            name if name is not None else int(index) if index is not None else ("name", label)
        )
        pos = m.end()
    if not out:
        raise ParameterError(f"is not a scene key {_EXAMPLE}")
    return out


def _step(node: Any, key: Key | tuple[str, str], here: str) -> tuple[Key, Any]:
    """The child of ``node`` at ``key`` (a name selector becomes the item's index)."""
    if isinstance(key, tuple):
        names = [i.get("name") for i in node] if isinstance(node, list) else []
        if key[1] in names:
            i = names.index(key[1])
            return i, node[i]
        if not isinstance(node, list):
            raise ParameterError(f"names no scene key: {here} is not a list")
        hint = nearest(key[1], [str(n) for n in names if n is not None])
        more = f"; did you mean {hint!r}?" if hint else ""
        listed = ", ".join(str(n) for n in names if n is not None) or "no named items"
        raise ParameterError(
            f"names no scene key: {here} has no item named {key[1]!r}{more} (it has {listed})"
        )
    if isinstance(node, dict) and isinstance(key, str) and key in node:
        return key, node[key]
    if isinstance(node, list) and isinstance(key, int) and 0 <= key < len(node):
        return key, node[key]
    if isinstance(node, dict):
        hint = nearest(str(key), list(node))
        more = f"; did you mean {hint!r}?" if hint else ""
        raise ParameterError(
            f"names no scene key: {here} has no {key!r}{more} (it has {', '.join(node)})"
        )
    what = f"{len(node)} items" if isinstance(node, list) else "no keys"
    raise ParameterError(f"names no scene key: {here} has no {key!r} (it has {what})")


def resolve_key(path: str, data: Mapping[str, Any]) -> tuple[list[Key], Any]:
    """The key path of ``path`` in a scene's resolved data, and the value there.

    A key whose value may be a number or a name (``output.display.white``), or that is unset
    (``None``), gives :data:`~flickervideo.sweep.space.ANY_KIND`: the scene's own validation
    checks the values.

    Raises
    ------
    ParameterError
        When the path names no scene key (naming the nearest that exists), or one that is not a
        single number or name.
    """
    node: Any = data
    parts: list[Key] = []
    for key in parse_key(path):
        k, node = _step(node, key, format_path(parts) or "the scene")
        parts.append(k)
    if parts[-1] in ("kind", "name") or isinstance(node, dict | list):
        raise ParameterError("cannot be swept (it is not a single number or name)")
    if node is None or parts[-1] in ("white", "middle", "cfa", "qe", "spectrum"):
        return parts, ANY_KIND
    return parts, node


def put_key(
    data: dict[str, Any], resolved: Mapping[str, Any], parts: list[Key], value: Any
) -> None:
    """Put ``value`` at the key path ``parts`` of a scene's own data (changed in place).

    A section the file leaves out is added (empty: its defaults), a list it leaves out (the
    default ROIs) is copied from the resolved data first. An integer key takes a whole number
    as an int.
    """
    node: Any = data
    ref: Any = resolved
    for key in parts[:-1]:
        ref = ref[key]
        missing = node.get(key) is None if isinstance(node, dict) else False
        if missing:
            node[key] = copy.deepcopy(ref) if isinstance(ref, list) else {}
        node = node[key]
    last = parts[-1]
    current = ref[last]
    if isinstance(current, int) and not isinstance(current, bool):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
    node[last] = value
