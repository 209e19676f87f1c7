"""The scene file's JSON Schema (draft 2020-12), written from the declaration.

Exports :func:`json_schema`: :class:`~flickervideo.scene.spec.SceneFile`'s pydantic schema made
readable for people and editors: every section inline (only the recursive light sources stay
under ``$defs/source``), a key that may be null typed ``[type, "null"]``, no generated titles,
and the rule that a light has exactly one shape. It accepts what the declaration accepts; what
the keys mean together (shapes inside the frame, timing within a frame period) is for the
loader alone.
"""

from __future__ import annotations

import copy
import functools
import math
import sys
from typing import Any

from pydantic import BaseModel

from .fields import MAX_INTEGER
from .sources import SOURCE_MODELS
from .spec import SceneFile

__all__ = ["json_schema", "tidy_schema"]

_SOURCE_DEFS = {m.__name__ for m in SOURCE_MODELS.values()}
_SOURCE_REF = {"$ref": "#/$defs/source"}
# pydantic writes the bounds of a nullable number under their Python names
_BOUNDS = {"gt": "exclusiveMinimum", "ge": "minimum", "lt": "exclusiveMaximum", "le": "maximum"}


def _tidy(node: Any, defs: dict[str, Any]) -> Any:
    """Inline section references, mark the source union, fold nullable anyOf, drop titles.

    Also names the bounds of nullable numbers as JSON Schema does, and drops null defaults (a
    key that may be left out) and infinite ones (which JSON cannot write; the description says
    what ``.inf`` means).
    """
    if isinstance(node, list):
        return [_tidy(v, defs) for v in node]
    if not isinstance(node, dict):
        return node
    if "discriminator" in node:  # the union of light sources, by kind
        return _SOURCE_REF | {k: v for k, v in node.items() if k in ("description", "default")}
    if "$ref" in node:
        name = node["$ref"].rsplit("/", 1)[-1]
        if name in _SOURCE_DEFS:
            return dict(_SOURCE_REF)
        inner = _tidy(copy.deepcopy(defs[name]), defs)
        return inner | {k: _tidy(v, defs) for k, v in node.items() if k != "$ref"}
    out = {
        _BOUNDS.get(k, k): _tidy(v, defs)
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
    for sub in node.get("properties", {}).values():
        if sub.get("type") == "object" and "properties" in sub and "required" not in sub:
            sub["type"] = ["object", "null"]  # a section (not a free mapping: axes, ranges)
    for v in node.values():
        _null_is_empty(v)


def tidy_schema(
    model: type[BaseModel], *, title: str, description: str, id_: str
) -> dict[str, Any]:
    """A pydantic model's JSON Schema for people and editors (see the module docstring).

    The light sources stay under ``$defs/source``; everything else is inline.
    """
    raw = model.model_json_schema(ref_template="#/$defs/{model}")
    defs = raw.pop("$defs")
    top = _tidy(raw, defs)
    _null_is_empty(top)
    kinds = [_tidy(defs[m.__name__], defs) for m in SOURCE_MODELS.values()]
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": id_,
        "title": title,
        "description": description,
        **{k: v for k, v in top.items() if k != "description"},
        "$defs": {"source": {"oneOf": kinds}},
    }


@functools.cache
def _schema() -> dict[str, Any]:
    schema = tidy_schema(
        SceneFile,
        title="flickervideo scene",
        description="A scene file: camera, background, light patches and ROIs.",
        id_="https://flickervideo.example/scene.schema.json",
    )
    return schema


def json_schema() -> dict[str, Any]:
    """The scene-file schema as a JSON Schema (draft 2020-12), for editors and checkers."""
    return copy.deepcopy(_schema())
