"""Light sources of a scene file, declared by the light models' own constructors.

Exports :data:`Source` (the annotated union of every kind, told apart by ``kind``),
:data:`SOURCE_MODELS` (one pydantic model per kind), :data:`SCHEMA_DEFS` and
:func:`source_keys`. A source mapping takes the parameter names of its light model
(``{kind: pwm, frequency_hz: 90, ...}``); the keys, their types and defaults are read off the
model's dataclass fields, so the scene file cannot drift from :mod:`flickervideo.light`. The
ranges are the light models' own checks, run when the scene is built (their errors name the
parameter, so the loader finds its line).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Annotated, Any, Literal, Union

from pydantic import BeforeValidator, ConfigDict, Field, create_model, model_validator

from .._checks import is_not_one_of, nearest, show
from ..config.fields import FilePath, Number, Section, Text, choice
from ..config.messages import describe, fail
from ..config.schema import given
from ..light.ac import DIMMINGS, RECTIFICATIONS
from ..light.pwm import EDGES
from ..light.registry import KINDS

__all__ = ["SCHEMA_DEFS", "SOURCE_MODELS", "Source", "SourceSection", "source_keys"]

_ENUMS = {
    ("pwm", "edge"): EDGES,
    ("ac", "rectification"): RECTIFICATIONS,
    ("ac", "dimming"): DIMMINGS,
}


class SourceSection(Section):
    """A light source mapping; its unknown keys are parameters of its kind."""

    @classmethod
    def unknown_key_label(cls, data: dict[str, Any]) -> str:  # noqa: D102
        return f"unknown parameter of a {show(data.get('kind'))} source"

    @classmethod
    def valid_keys_label(cls) -> str:  # noqa: D102
        return "valid"


class _TabulatedSection(SourceSection):
    model_config = ConfigDict(
        json_schema_extra={
            "oneOf": [
                {"allOf": [given("csv"), {"not": given("time_s")}, {"not": given("level")}]},
                {"allOf": [given("time_s"), given("level"), {"not": given("csv")}]},
            ]
        }
    )

    @model_validator(mode="after")
    def _samples_or_csv(self) -> _TabulatedSection:
        has_csv = getattr(self, "csv", None) is not None
        time_s, level = getattr(self, "time_s", None), getattr(self, "level", None)
        if has_csv == (time_s is not None or level is not None):
            raise fail("a tabulated source needs either csv or both time_s and level")
        if not has_csv and (time_s is None or level is None):
            raise fail("a tabulated source needs both time_s and level")
        return self


def _annotation(kind: str, f: dataclasses.Field[Any]) -> Any:
    """The scene-file type of a light model's constructor parameter."""
    ann = str(f.type)
    if ann == "Light":
        return "Source"
    if ann.startswith("tuple[Light"):
        return Annotated[list["Source"], Field(min_length=1)]
    if ann.startswith("tuple[float"):
        return list[Number]
    if ann == "str":
        enum = _ENUMS.get((kind, f.name))
        return Text if enum is None else choice(enum)
    return Number | None if "None" in ann else Number


def _model(kind: str) -> type[SourceSection]:
    fields: dict[str, Any] = {"kind": (Literal[kind], ...)}
    for f in dataclasses.fields(KINDS[kind]):  # type: ignore[arg-type]
        if not f.init:
            continue
        annotation = _annotation(kind, f)
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        default = ... if required else f.default
        if kind == "tabulated" and f.name in ("time_s", "level"):
            annotation, default = annotation | None, None  # or read from a CSV file
        fields[f.name] = (annotation, Field(default))
    base: type[SourceSection] = SourceSection
    if kind == "tabulated":
        fields["csv"] = (
            FilePath | None,
            Field(None, description="CSV file with columns time_s, level (relative to the scene)"),
        )
        base = _TabulatedSection
    return create_model(f"{kind.capitalize()}Source", __base__=base, **fields)


#: The source model of each light kind, by kind.
SOURCE_MODELS: dict[str, type[SourceSection]] = {kind: _model(kind) for kind in KINDS}


def _head(value: Any) -> Any:
    """A source must be a mapping with a known ``kind``: say so before the kind's own checks."""
    if not isinstance(value, dict):
        raise fail(f"must be a mapping with a 'kind' key, got {describe(value)}")
    if "kind" not in value:
        raise fail(f"is required (one of {', '.join(KINDS)})", key="kind")
    kind = value["kind"]
    if not isinstance(kind, str) or kind not in KINDS:
        if not isinstance(kind, str) or not kind:
            raise fail(f"must be a non-empty string, got {describe(kind)}", key="kind")
        hint = nearest(kind, KINDS)
        more = f"(did you mean {hint!r}?)" if hint else ""
        raise fail(is_not_one_of(kind, KINDS, more=more), key="kind")
    return value


if TYPE_CHECKING:
    Source = Any
else:
    #: A light source of any kind: ``{kind: ..., parameters}``.
    Source = Annotated[
        Union[tuple(SOURCE_MODELS.values())],  # noqa: UP007 - a union built at run time
        Field(discriminator="kind"),
        BeforeValidator(_head),
    ]

for _m in SOURCE_MODELS.values():
    _m.model_rebuild(_types_namespace={"Source": Source})


#: The models a file's JSON Schema keeps under ``$defs`` rather than inline: the light sources,
#: which nest (a sum holds sources), as ``$defs/source``
#: (:func:`~flickervideo.config.schema.tidy_schema`).
SCHEMA_DEFS = {"source": tuple(SOURCE_MODELS.values())}


def source_keys(kind: str) -> tuple[str, ...]:
    """The keys a source of ``kind`` takes (``kind`` first)."""
    return tuple(SOURCE_MODELS[kind].model_fields)
