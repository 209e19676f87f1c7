"""The JSON Schemas (draft 2020-12) of the files, written from their declarations.

Exports :func:`tidy_schema` and :func:`file_schema`: a file model's pydantic schema made readable
for people and editors: every section inline (only the models named as shared, the recursive
light sources, stay under ``$defs``), a key that may be null typed ``[type, "null"]``, no
generated titles. A schema accepts what the declaration accepts; what the keys mean together
(shapes inside the frame, timing within a frame period) is for the loaders alone. The scene's,
the sweep's and the dataset's schemas (``flickervideo schema``, ``--sweep``, ``--dataset``) are
each declared beside their file's model, with :func:`file_schema`; :func:`given` and
:func:`exactly_one` are the rules a model adds to its own schema (a key given, exactly one of
some keys given).
"""

from __future__ import annotations

import copy
import functools
import math
import sys
from collections.abc import Iterable, Mapping
from typing import Any

from pydantic import BaseModel

from .fields import MAX_INTEGER

__all__ = ["exactly_one", "file_schema", "given", "tidy_schema"]

# pydantic writes the bounds of a nullable number under their Python names
_BOUNDS = {"gt": "exclusiveMinimum", "ge": "minimum", "lt": "exclusiveMaximum", "le": "maximum"}


def given(key: str) -> dict[str, Any]:
    """JSON Schema: ``key`` is given and not null (a null key is a key left out, to the loader)."""
    return {"required": [key], "properties": {key: {"not": {"type": "null"}}}}


def exactly_one(*keys: str) -> dict[str, Any]:
    """JSON Schema: exactly one of ``keys`` is given (not null)."""
    return {"oneOf": [given(k) for k in keys]}


def _tidy(node: Any, defs: dict[str, Any], shared: Mapping[str, str]) -> Any:
    """Inline section references, mark the shared unions, fold nullable anyOf, drop titles.

    ``shared`` gives, for each model kept under ``$defs``, the name of its entry there. Also
    names the bounds of nullable numbers as JSON Schema does, and drops null defaults (a key
    that may be left out) and infinite ones (which JSON cannot write; the description says what
    ``.inf`` means).
    """
    if isinstance(node, list):
        return [_tidy(v, defs, shared) for v in node]
    if not isinstance(node, dict):
        return node
    entry = _shared_union(node, shared)
    if entry is not None:  # a union of shared models (the light sources, by kind)
        kept = {k: v for k, v in node.items() if k in ("description", "default")}
        return {"$ref": f"#/$defs/{entry}"} | kept
    if "$ref" in node:
        name = node["$ref"].rsplit("/", 1)[-1]
        if name in shared:
            return {"$ref": f"#/$defs/{shared[name]}"}
        inner = _tidy(copy.deepcopy(defs[name]), defs, shared)
        return inner | {k: _tidy(v, defs, shared) for k, v in node.items() if k != "$ref"}
    out = {
        _BOUNDS.get(k, k): _tidy(v, defs, shared)
        for k, v in node.items()
        if k != "title" and not (k == "default" and _no_default(v)) and k not in _BOUNDS
    }
    # a field's own bound wins over the range of its type (an Integer's 2^53 - 1)
    out |= {_BOUNDS[k]: v for k, v in node.items() if k in _BOUNDS}
    for exclusive, inclusive, sign in (
        ("exclusiveMinimum", "minimum", -1),
        ("exclusiveMaximum", "maximum", 1),
    ):
        if exclusive in out and out.get(inclusive) in (
            sign * MAX_INTEGER,
            sign * sys.float_info.max,
        ):
            del out[inclusive]  # the type's range beside a field's own exclusive bound
    options = out.get("anyOf")
    if isinstance(options, list) and len(options) == 2 and {"type": "null"} in options:
        other = next(o for o in options if o != {"type": "null"})
        if isinstance(other.get("type"), str) and "anyOf" not in other:
            del out["anyOf"]
            return other | out | {"type": [other["type"], "null"]}
    return out


def _shared_union(node: dict[str, Any], shared: Mapping[str, str]) -> str | None:
    """The ``$defs`` entry of a discriminated union whose members are shared models, or None."""
    if "discriminator" not in node:
        return None
    members = {o.get("$ref", "").rsplit("/", 1)[-1] for o in node.get("oneOf", [])}
    entries = {shared[m] for m in members if m in shared}
    return entries.pop() if len(entries) == 1 else None


def _no_default(value: Any) -> bool:
    """A default JSON cannot write: none (a key left out) or inf (``full_well: .inf``)."""
    return value is None or (isinstance(value, float) and not math.isfinite(value))


def _null_is_empty(node: Any) -> None:
    """A section key given null is the section with every default: let the schema say so.

    Only sections without required keys (an empty ``camera`` is refused for its width) and
    only as a key's value, not a list item (a null light is refused for its name).
    """
    if isinstance(node, list):
        for v in node:
            _null_is_empty(v)
        return
    if not isinstance(node, dict):
        return
    for key in node.get("properties", {}).values():
        # a section with variants (``if``/``then``/``else``: a scene's sensor models) is its
        # variants: the one a null takes (the default, ``else``) may be null
        for sub in (key, key.get("else", {})):
            if sub.get("type") == "object" and "properties" in sub and "required" not in sub:
                sub["type"] = ["object", "null"]  # a section (not a free mapping: axes, ranges)
    for v in node.values():
        _null_is_empty(v)


def tidy_schema(
    model: type[BaseModel],
    *,
    title: str,
    description: str,
    id_: str,
    shared: Mapping[str, Iterable[type[BaseModel]]] | None = None,
) -> dict[str, Any]:
    """A pydantic model's JSON Schema for people and editors (see the module docstring).

    Parameters
    ----------
    model : pydantic model class
        The file's declaration.
    title, description, id_ : str
        The schema's ``title``, ``description`` and ``$id``.
    shared : mapping of str -> models, optional
        Models kept under ``$defs`` (by entry name: ``{"source": light source models}``), as
        the ``oneOf`` of their entry; a reference to one, or a union of them, becomes a
        reference to the entry. Everything else is inline.
    """
    raw = model.model_json_schema(ref_template="#/$defs/{model}")
    defs = raw.pop("$defs")
    groups = {entry: tuple(models) for entry, models in (shared or {}).items()}
    names = {m.__name__: entry for entry, models in groups.items() for m in models}
    top = _tidy(raw, defs, names)
    _null_is_empty(top)
    entries = {
        entry: {"oneOf": [_tidy(defs[m.__name__], defs, names) for m in models]}
        for entry, models in groups.items()
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": id_,
        "title": title,
        "description": description,
        **{k: v for k, v in top.items() if k != "description"},
        **({"$defs": entries} if entries else {}),
    }


def file_schema(
    model: type[BaseModel],
    *,
    title: str,
    description: str,
    id_: str,
    shared: Mapping[str, Iterable[type[BaseModel]]] | None = None,
) -> dict[str, Any]:
    """:func:`tidy_schema`, written once per process; each call returns its own copy."""
    groups = tuple((entry, tuple(models)) for entry, models in (shared or {}).items())
    return copy.deepcopy(_file_schema(model, title, description, id_, groups))


@functools.cache
def _file_schema(
    model: type[BaseModel],
    title: str,
    description: str,
    id_: str,
    groups: tuple[tuple[str, tuple[type[BaseModel], ...]], ...],
) -> dict[str, Any]:
    return tidy_schema(model, title=title, description=description, id_=id_, shared=dict(groups))
