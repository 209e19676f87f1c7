"""Key paths in one dialect for every file: ``lights[2].source.duty_cycle``, ``rois[name=led]``.

Exports :data:`Key`, :class:`Named`, :func:`parse_key`, :func:`format_key`, :func:`resolve_key`,
:func:`set_key` and :func:`find_named`. A key path names a value inside a document's plain data
(mappings, lists, numbers and text): names joined by dots, and an item of a list by its index,
``[2]``, or, in a list of mappings with a ``name`` key (lights, ROIs), by that name,
``[name=led]``. As data a path is a list of keys: a name (``str``), an index (``int``) or a
:class:`Named` item.

- :func:`parse_key` reads a path as a user writes it (a sweep's or a dataset's axis) and as an
  error's ``param`` holds it;
- :func:`format_key` writes one for messages (every ``file:line: key.path: ...`` of
  :class:`~flickervideo.config.yaml.Where`);
- :func:`resolve_key` finds a path in plain data, naming the nearest key where it does not;
- :func:`set_key` puts a value at a path, adding the sections a document leaves out.

Which paths a file may use (the roots of a sweep's parameters, the keys that cannot be swept)
is for each caller to say; this module is the dialect alone.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .._checks import nearest, show
from ..errors import ParameterError

__all__ = ["Key", "Named", "find_named", "format_key", "parse_key", "resolve_key", "set_key"]

#: A key of plain data: a mapping's key (a name) or a list's index.
Key = str | int

#: A name as a path may write it: letters, digits, ``_`` and ``-``.
_NAME = r"[A-Za-z0-9_][A-Za-z0-9_-]*"
#: A path's first step (a name), then each further step: ``.name``, ``[2]`` or ``[name=led]``.
_FIRST = re.compile(f"(?P<name>{_NAME})")
_STEP = re.compile(rf"\.(?P<name>{_NAME})|\[(?P<index>[0-9]+)\]|\[name=(?P<label>[^\]]+)\]")
#: A key printed as it is: a name (of at most 80 characters), dots allowed (an axis of a sweep
#: is keyed by its own path, ``axes.light.frequency_hz``). Other keys are printed quoted.
_PLAIN = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,79}")
_EXAMPLE = "lights[0].source.duty_cycle or lights[name=led].rect"


@dataclass(frozen=True, slots=True)
class Named:
    """The item of a list whose ``name`` key is ``name``: ``[name=led]`` in a path."""

    name: str


def parse_key(path: str) -> list[Key | Named]:
    """``"lights[name=led].rect"`` as ``["lights", Named("led"), "rect"]``.

    A path starts with a name; then ``.name``, ``[index]`` or ``[name=NAME]`` follow one
    another, with nothing between them.

    Raises
    ------
    ParameterError
        When ``path`` is not a key path (the caller words it for its own files).
    """
    wrong = ParameterError(f"is not a key path such as {_EXAMPLE}")
    if not isinstance(path, str) or not path:
        raise wrong
    out: list[Key | Named] = []
    pos = 0
    while pos < len(path):
        m = (_STEP if pos else _FIRST).match(path, pos)
        if m is None:
            raise wrong
        step = m.groupdict()
        if step.get("index") is not None:
            out.append(int(step["index"]))
        elif step.get("label") is not None:
            out.append(Named(step["label"]))
        else:
            out.append(step["name"])
        pos = m.end()
    return out


def format_key(parts: Iterable[Key | Named]) -> str:
    """``("lights", 2, "source")`` as ``lights[2].source``; a :class:`Named` as ``[name=led]``.

    A key that is not a plain name (one with spaces, brackets or control characters, of 80
    characters or more) is shown quoted and cut, ``camera['a b']``, so that the path stays short
    and on one line; such a path is for reading, :func:`parse_key` does not take it back.
    """
    out = ""
    for p in parts:
        if isinstance(p, Named):
            out += f"[name={p.name}]"
        elif isinstance(p, int) and not isinstance(p, bool):
            out += f"[{p}]"
        elif _PLAIN.fullmatch(str(p)):
            out += f".{p}" if out else str(p)
        else:
            out += f"[{show(p)}]"
    return out


def find_named(items: Any, key: Named) -> int | None:
    """The index of the first mapping of the list ``items`` named ``key.name``, or None."""
    if isinstance(items, list):
        for i, item in enumerate(items):
            if isinstance(item, dict) and item.get("name") == key.name:
                return i
    return None


def _step(node: Any, key: Key | Named, here: str, what: str) -> tuple[Key, Any]:
    """The child of ``node`` at ``key`` (a :class:`Named` becomes the item's index)."""
    if isinstance(key, Named):
        i = find_named(node, key)
        if i is not None:
            return i, node[i]
        if not isinstance(node, list):
            raise ParameterError(f"names no {what}: {here} is not a list")
        names = [str(v["name"]) for v in node if isinstance(v, dict) and v.get("name") is not None]
        hint = nearest(key.name, names)
        more = f"; did you mean {hint!r}?" if hint else ""
        listed = ", ".join(names) or "no named items"
        raise ParameterError(
            f"names no {what}: {here} has no item named {key.name!r}{more} (it has {listed})"
        )
    if isinstance(node, dict) and isinstance(key, str) and key in node:
        return key, node[key]
    if isinstance(node, list) and isinstance(key, int) and 0 <= key < len(node):
        return key, node[key]
    if isinstance(node, dict):
        hint = nearest(str(key), list(node))
        more = f"; did you mean {hint!r}?" if hint else ""
        keys = ", ".join(map(str, node))
        raise ParameterError(f"names no {what}: {here} has no {key!r}{more} (it has {keys})")
    has = f"{len(node)} items" if isinstance(node, list) else "no keys"
    raise ParameterError(f"names no {what}: {here} has no {key!r} (it has {has})")


def resolve_key(
    path: str | Sequence[Key | Named],
    data: Any,
    *,
    what: str = "key",
    root: str = "the document",
) -> tuple[list[Key], Any]:
    """The keys of ``path`` in the plain ``data``, and the value there.

    Parameters
    ----------
    path : str or sequence of keys
        A key path (:func:`parse_key`'s dialect) or its keys.
    data : plain data
        Mappings, lists and values, as a document parses or a model dumps.
    what : str
        What a path names, for messages (``"parameter"``, ``"scene key"``).
    root : str
        The data's name, for a path whose first key is missing (``"the sweep"``).

    Returns
    -------
    keys : list of str and int
        The path's keys, each :class:`Named` item as its index.
    value : object
        The value at the path (a mapping or a list too: what may be set is the caller's rule).

    Raises
    ------
    ParameterError
        ``names no {what}: lights[0].source has no 'duty'; did you mean 'duty_cycle'? (it has
        kind, frequency_hz, ...)`` where the path leaves the data; :func:`parse_key`'s error for
        text that is not a key path.
    """
    node = data
    keys: list[Key] = []
    for key in parse_key(path) if isinstance(path, str) else path:
        k, node = _step(node, key, format_key(keys) or root, what)
        keys.append(k)
    return keys, node


def set_key(
    data: Any,
    path: str | Sequence[Key | Named],
    value: Any,
    *,
    defaults: Mapping[str, Any] | None = None,
) -> None:
    """Put ``value`` at ``path`` of the plain ``data`` (changed in place).

    Without ``defaults``, every mapping and list on the way must be in ``data`` already (a
    path that :func:`resolve_key` found there). With ``defaults``, the same document with every
    default filled in (a file's resolved data, where the path was found): a section ``data``
    leaves out is added on the way (an empty mapping, its defaults; a list, the default ROIs, is
    copied from ``defaults`` first), and a key whose default is an integer takes a whole number
    as an ``int``.
    """
    parts = parse_key(path) if isinstance(path, str) else list(path)
    if not parts:
        raise ParameterError("set_key needs a key path of at least one key")
    node: Any = data
    ref: Any = data if defaults is None else defaults  # where a named item is looked up
    for n, step in enumerate(parts):
        key = _step(ref, step, format_key(parts[:n]), "key")[0] if isinstance(step, Named) else step
        if n == len(parts) - 1:
            break
        ref = ref[key]
        if defaults is not None and isinstance(node, dict) and node.get(key) is None:
            node[key] = copy.deepcopy(ref) if isinstance(ref, list) else {}
        node = node[key]
    if defaults is not None:
        current = ref[key]
        whole = isinstance(value, float) and value.is_integer()
        if isinstance(current, int) and not isinstance(current, bool) and whole:
            value = int(value)
    node[key] = value
