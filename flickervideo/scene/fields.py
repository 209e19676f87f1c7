"""The value types of a scene file, as pydantic annotated types with the project's messages.

Exports :class:`Section` (the base of every scene-file section: a mapping whose unknown keys
are refused with the nearest valid name) and the value types :data:`Number`, :data:`Integer`,
:data:`Text`, :data:`Flag`, :func:`choice`, :data:`NumberOrAuto`, :data:`CurveSpec`,
:data:`Point` and :func:`field`. A value that does not fit raises a pydantic error whose message
is the final one (``must be a number, got a string '30'``); bounds are pydantic's own
constraints, so the JSON Schema carries them, and :mod:`~flickervideo.scene.messages` words
them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    WithJsonSchema,
    model_validator,
)
from pydantic_core import PydanticCustomError

from .._checks import nearest, show

__all__ = [
    "CurveSpec",
    "Flag",
    "Integer",
    "Number",
    "NumberOrAuto",
    "NumberOrInf",
    "Point",
    "Section",
    "Text",
    "choice",
    "describe",
    "fail",
    "field",
    "one_of_shapes",
]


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


def one_of_shapes(shapes: dict[str, Any], pick: Callable[[Any], str | None], message: str) -> Any:
    """A union whose member ``pick(value)`` names (a key of ``shapes``), or ``message``.

    Only the picked member reports errors, so a message names what is wrong with the value as
    it was meant, not with every member. The tags, ``<name>``, are left out of key paths by
    :func:`~flickervideo.scene.messages.validation_message`.
    """
    members = tuple(Annotated[t, Tag(f"<{name}>")] for name, t in shapes.items())

    def tag(value: Any) -> str | None:
        name = pick(value)
        return None if name is None else f"<{name}>"

    return Annotated[
        Union[members],  # noqa: UP007 - a tuple of members needs the subscript form
        Discriminator(
            tag,
            custom_error_type="flickervideo",
            custom_error_message="{text}",
            custom_error_context={"text": message},
        ),
    ]


def fail(message: str, *, key: str | None = None) -> PydanticCustomError:
    """A validation error with the final ``message``; ``key`` names a sub-key it is about."""
    ctx: dict[str, Any] = {"text": message}
    if key is not None:
        ctx["key"] = key
    return PydanticCustomError("flickervideo", "{text}", ctx)


def _number(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise fail(f"must be a number, got {describe(value)}")
    try:
        out = float(value)
    except OverflowError:  # an integer beyond float64
        raise fail(f"must be finite, got an integer of {len(str(abs(value)))} digits") from None
    if not math.isfinite(out):
        raise fail(f"must be finite, got {show(value)}")
    return out


def _number_or_inf(value: Any) -> float:
    if isinstance(value, float) and value == math.inf:
        return value
    if isinstance(value, str) and value.strip().lower() in ("inf", ".inf", "infinity"):
        return math.inf  # as a resolved file (sweep.json, run.json) writes it: JSON has no inf
    return _number(value)


def _integer(value: Any) -> int:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if ok and isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
        ok = False
    if not ok:
        raise fail(f"must be an integer, got {describe(value)}")
    return int(value)


def _text(value: Any) -> str:
    if not isinstance(value, str) or not value:
        raise fail(f"must be a non-empty string, got {describe(value)}")
    return value


def _flag(value: Any) -> bool:
    if not isinstance(value, bool):
        raise fail(f"must be true or false, got {show(value)}")
    return value


#: A finite number (an integer is one too); never a boolean or a string.
Number = Annotated[float, BeforeValidator(_number)]
#: A finite number or +inf (YAML ``.inf``: no limit).
NumberOrInf = Annotated[float, BeforeValidator(_number_or_inf)]
#: A whole number (``3.0`` is one).
Integer = Annotated[int, BeforeValidator(_integer)]
#: A non-empty string.
Text = Annotated[str, Field(min_length=1), BeforeValidator(_text)]
#: ``true`` or ``false``.
Flag = Annotated[bool, BeforeValidator(_flag)]


def choice(options: tuple[str, ...]) -> Any:
    """A string out of ``options``; the message lists them and suggests the nearest."""

    def check(value: Any) -> str:
        value = _text(value)
        if value not in options:
            listed = ", ".join(repr(o) for o in options)
            hint = nearest(value, options)
            more = f" (did you mean {hint!r}?)" if hint else ""
            raise fail(f"{show(value)} is invalid, it must be one of ({listed}){more}")
        return value

    return Annotated[
        Literal[options],
        BeforeValidator(check),
        WithJsonSchema({"type": "string", "enum": list(options)}),
    ]


def _number_or_auto(value: Any) -> float | str:
    if value == "auto":
        return "auto"
    out = _number(value)
    if not out > 0:
        raise fail(f"must be > 0, got {show(value)}")
    return out


#: A number > 0, or ``"auto"`` (the value is then derived from the scene).
NumberOrAuto = Annotated[
    float | str,
    BeforeValidator(_number_or_auto),
    WithJsonSchema({"anyOf": [{"type": "number", "exclusiveMinimum": 0}, {"const": "auto"}]}),
]

_CURVE_FORMS = {
    "csv": {"type": "string"},
    "cct_k": {"type": "number", "exclusiveMinimum": 0},
    "peak_nm": {"type": "number", "exclusiveMinimum": 0},
    "fwhm_nm": {"type": "number", "exclusiveMinimum": 0},
}


def _curve(value: Any) -> str | dict[str, Any]:
    if isinstance(value, str) and value:
        return value
    if isinstance(value, dict):
        return dict(value)
    raise fail(f"must be a name or a mapping such as {{csv: file}}, got {describe(value)}")


#: A spectrum, QE or filter curve: a name, or a mapping such as ``{csv: file}`` (checked by the
#: spectral model that reads it).
CurveSpec = Annotated[
    str | dict[str, Any],
    BeforeValidator(_curve),
    WithJsonSchema(
        {
            "anyOf": [
                {"type": "string"},
                {"type": "object", "properties": _CURVE_FORMS, "additionalProperties": False},
            ]
        }
    ),
]

#: A point [x, y] in pixels (x = column, y = row).
Point = Annotated[list[Number], Field(min_length=2, max_length=2)]


def field(doc: str, default: Any = ..., **bounds: Any) -> Any:
    """A field with its documentation, default (``...``: required) and bounds (gt, ge, lt, le).

    A section class as the default means that section with its own defaults.
    """
    if isinstance(default, type):
        return Field(default_factory=default, description=doc, **bounds)
    return Field(default, description=doc, **bounds)


class Section(BaseModel):
    """A section of a scene file: a closed mapping, frozen once validated.

    A YAML null is the empty section (every default). An unknown key is refused naming the
    nearest valid one; :attr:`kind_label` words the refusal (``unknown key`` or, for a light
    source, ``unknown parameter of a 'pwm' source``).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=False)

    @classmethod
    def unknown_key_label(cls, data: dict[str, Any]) -> str:
        """How an unknown key of this section is named in messages."""
        return "unknown key"

    @classmethod
    def valid_keys_label(cls) -> str:
        """How the list of valid keys is introduced in messages."""
        return "valid keys"

    @model_validator(mode="before")
    @classmethod
    def _mapping_with_known_keys(cls, data: Any) -> Any:
        if data is None:
            return {}
        if not isinstance(data, dict):
            raise fail(f"must be a mapping, got {describe(data)}")
        keys = list(cls.model_fields)
        for name in data:
            if name not in keys:
                hint = nearest(str(name), keys, cutoff=0.5)
                more = f"; did you mean {hint!r}?" if hint else ""
                raise fail(
                    f"{cls.unknown_key_label(data)}{more} "
                    f"({cls.valid_keys_label()}: {', '.join(keys)})",
                    key=str(name),
                )
        return data
