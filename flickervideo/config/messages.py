"""Validation errors of a file (scene, sweep, dataset) as one line: ``file:line: key.path: what``.

Exports :func:`validation_message`. Pydantic reports where a value failed as a location tuple;
this walks the parsed document along it (dropping the tags pydantic adds for the member of a
union, such as the kind of a light source) to find the key path and its line, and words the
error in the project's style: bounds as ``must be > 0, got -1`` with the value as the file wrote
it, missing keys as ``is required``, and the final messages of
:mod:`~flickervideo.config.fields` as they are.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from .._checks import show
from .fields import describe
from .keys import Key
from .yaml import Where

__all__ = ["validation_message"]

_BOUNDS = {
    "greater_than": (">", "gt"),
    "greater_than_equal": (">=", "ge"),
    "less_than": ("<", "lt"),
    "less_than_equal": ("<=", "le"),
}


def _key_path(where: Where, loc: tuple[Any, ...]) -> tuple[list[Key], str | None]:
    """The document's key path of a pydantic location, and the kind it passes through.

    A union told apart by a ``kind`` key (the light sources) puts the kind into the location:
    an item that is the mapping's own ``kind`` and not one of its keys is that tag.
    """
    node, parts, kind = where.root, [], None
    for item in loc:
        if isinstance(node, dict) and item not in node and node.get("kind") == item:
            kind = item  # the tag of a union by kind: not a key of the file
            continue
        if isinstance(item, str) and item.startswith("<") and item.endswith(">"):
            continue  # the tag of a fields.one_of_shapes union: not a key either
        parts.append(item)
        if isinstance(node, dict):
            node = node.get(item)
        elif isinstance(node, list) and isinstance(item, int) and 0 <= item < len(node):
            node = node[item]
        else:
            node = None
    return parts, kind


def _items(n: int) -> str:
    return "1 item" if n == 1 else f"{n} items"


def validation_message(exc: ValidationError, where: Where) -> Exception:
    """The :class:`~flickervideo.errors.SceneError` of the first error of ``exc``."""
    err = exc.errors(include_url=False)[0]
    parts, kind = _key_path(where, tuple(err["loc"]))
    ctx = err.get("ctx") or {}
    typ = err["type"]
    value, _ = where.walk(parts)
    if typ == "flickervideo":
        if "key" in ctx:
            parts.append(ctx["key"])
        return where.error(parts, ctx["text"])
    if typ == "missing":
        tail = f" for a {kind!r} source" if kind is not None and len(parts) > 0 else ""
        return where.error(parts, f"is required{tail}")
    if typ in _BOUNDS:
        op, name = _BOUNDS[typ]
        return where.error(parts, f"must be {op} {ctx[name]:g}, got {show(value)}")
    if typ == "too_short":
        return where.error(
            parts, f"must hold at least {_items(ctx['min_length'])}, got {ctx['actual_length']}"
        )
    if typ == "too_long":
        return where.error(
            parts, f"must hold at most {_items(ctx['max_length'])}, got {ctx['actual_length']}"
        )
    if typ == "list_type":
        return where.error(parts, f"must be a list, got {describe(value)}")
    if typ in ("model_type", "dict_type", "model_attributes_type"):
        return where.error(parts, f"must be a mapping, got {describe(value)}")
    return where.error(parts, f"{err['msg'][:1].lower()}{err['msg'][1:]}, got {describe(value)}")
