"""The messages of a file (scene, sweep, dataset): one line, ``file:line: key.path: what``.

Exports :func:`validation_message`, and what the value types of
:mod:`~flickervideo.config.fields` word their refusals with: :func:`fail` (a final message),
:func:`describe` (a value and its YAML type, ``a string '30'``) and :func:`interval_validator`
(a field bounded on both sides refused in the interval's words). The words of each rule are
:mod:`flickervideo._checks`' (``must be > 0``, ``must be in (0, 1]``), so a file's key and a
model's parameter are refused alike.

Pydantic reports where a value failed as a location tuple; :func:`validation_message` walks
the parsed document along it (dropping the tags pydantic adds for the member of a union, such
as the kind of a light source) to find the key path and its line, and words the error: bounds
as ``must be > 0, got -1`` with the value as the file wrote it, missing keys as ``is required``,
and the final messages as they are.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError, ValidatorFunctionWrapHandler, WrapValidator
from pydantic_core import PydanticCustomError

from .._checks import must_be, show
from .keys import Key
from .yaml import Where

__all__ = ["BOUND_ERRORS", "describe", "fail", "interval_validator", "validation_message"]

#: pydantic's errors for a bound, by the bound's name.
BOUND_ERRORS = {
    "greater_than": "gt",
    "greater_than_equal": "ge",
    "less_than": "lt",
    "less_than_equal": "le",
}
_OPS = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}


def describe(value: Any) -> str:
    """``a number 3``, ``a string 'x'``, ``null None``: a value and its YAML type, for messages."""
    if value is None:
        kind = "null"
    elif isinstance(value, bool):
        kind = "a boolean"
    elif isinstance(value, (int, float)):
        kind = "a number"
    elif isinstance(value, str):
        kind = "a string"
    elif isinstance(value, list):
        kind = "a list"
    elif isinstance(value, dict):
        kind = "a mapping"
    else:
        kind = type(value).__name__
    return f"{kind} {show(value)}"


def fail(message: str, *, key: str | None = None) -> PydanticCustomError:
    """A validation error with the final ``message``; ``key`` names a sub-key it is about."""
    ctx: dict[str, Any] = {"text": message}
    if key is not None:
        ctx["key"] = key
    return PydanticCustomError("flickervideo", "{text}", ctx)


def interval_validator(words: str) -> WrapValidator:
    """A field's validator that refuses its bounds in the interval's ``words``, both at once.

    ``must be in (0, 1]``, rather than pydantic's one side at a time; every other error passes
    as it is.
    """

    def check(value: Any, handler: ValidatorFunctionWrapHandler) -> Any:
        try:
            return handler(value)
        except ValidationError as exc:
            if exc.errors(include_url=False)[0]["type"] not in BOUND_ERRORS:
                raise
            ctx = {"rule": words, "got": show(value)}
            raise PydanticCustomError("bound", "{rule}, got {got}", ctx) from None

    return WrapValidator(check)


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
    if typ in BOUND_ERRORS:
        name = BOUND_ERRORS[typ]
        return where.error(parts, f"{must_be(_OPS[name], ctx[name])}, got {show(value)}")
    if typ == "bound":  # a field bounded on both sides (fields.field): the interval's words
        return where.error(parts, f"{ctx['rule']}, got {show(value)}")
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
