"""The value types of every file (scene, sweep, dataset), as pydantic types with one vocabulary.

Exports :class:`Section` (the base of every section of a file: a mapping whose unknown keys
are refused with the nearest valid name) and the value types :data:`Number`, :data:`Integer`,
:data:`Text`, :data:`Flag`, :func:`choice`, :data:`NumberOrAuto`, :data:`CurveSpec`,
:data:`Point` and :func:`field`. A value that does not fit raises a pydantic error whose message
is the final one (``must be a number, got a string '30'``), in the words of
:mod:`flickervideo._checks` (:mod:`~flickervideo.config.messages`); bounds are pydantic's own
constraints, so the JSON Schema carries them, worded the same (a field bounded on both sides,
``must be in (0, 1], got 1.5``).
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Callable
from typing import Annotated, Any, Literal, Union

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    GetJsonSchemaHandler,
    Tag,
    WithJsonSchema,
    model_validator,
)
from pydantic_core import PydanticCustomError

from .._checks import (
    MUST_BE_A_NUMBER,
    MUST_BE_FINITE,
    integer_digits,
    is_not_one_of,
    must_be,
    must_be_in,
    nearest,
    show,
)
from .messages import describe, fail, interval_validator
from .yaml import BAD_CHARACTERS

__all__ = [
    "LABEL_LENGTH",
    "MAX_INTEGER",
    "NAME_LENGTH",
    "NAME_PATTERN",
    "PATH_LENGTH",
    "TEXT_PATTERN",
    "CurveSpec",
    "FilePath",
    "Flag",
    "Integer",
    "Label",
    "Name",
    "Number",
    "NumberOrAuto",
    "NumberOrInf",
    "Point",
    "QESpec",
    "Section",
    "SpectrumSpec",
    "Text",
    "choice",
    "curve",
    "field",
    "one_of_shapes",
    "safe_name",
]


#: The largest magnitude of an :data:`Integer`: 2^53 - 1.
MAX_INTEGER = 2**53 - 1
#: The most characters of a :data:`Name`, and the characters it may hold: a letter or digit,
#: then letters, digits and ``._-`` (never ``.``, ``..``, a hidden name or an option ``-x``).
NAME_LENGTH = 100
NAME_PATTERN = rf"^[A-Za-z0-9][A-Za-z0-9._-]{{0,{NAME_LENGTH - 1}}}$"
#: The most characters of a :data:`Label` (a name of a light, ROI or curve, a CFA pattern).
LABEL_LENGTH = 100
#: What a string may hold, as a JSON Schema pattern: no control character but tab and line
#: breaks, no lone surrogate (which no file encoding can hold).
TEXT_PATTERN = f"^[^{BAD_CHARACTERS}]*$"
#: The most characters of a :data:`FilePath`.
PATH_LENGTH = 4096


def one_of_shapes(shapes: dict[str, Any], pick: Callable[[Any], str | None], message: str) -> Any:
    """A union whose member ``pick(value)`` names (a key of ``shapes``), or ``message``.

    Only the picked member reports errors, so a message names what is wrong with the value as
    it was meant, not with every member. The tags, ``<name>``, are left out of key paths by
    :func:`~flickervideo.config.messages.validation_message`.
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


def _number(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise fail(f"{MUST_BE_A_NUMBER}, got {describe(value)}")
    try:
        out = float(value)
    except OverflowError:  # an integer beyond float64
        digits = integer_digits(int(value))
        raise fail(f"{MUST_BE_FINITE}, got an integer of {digits} digits") from None
    if not math.isfinite(out):
        raise fail(f"{MUST_BE_FINITE}, got {show(value)}")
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
    if abs(value) > MAX_INTEGER:
        shown = f"an integer of {integer_digits(value)} digits" if isinstance(value, int) else ""
        raise fail(
            f"must be at most {MAX_INTEGER} (2^53 - 1) in magnitude, got {shown or show(value)}"
        )
    return int(value)


class _IntegerRange:
    """Writes the range of :data:`Integer` into the JSON Schema, beside the field's own bounds."""

    def __get_pydantic_json_schema__(self, core: Any, handler: GetJsonSchemaHandler) -> Any:
        out = handler(core)
        if not {"minimum", "exclusiveMinimum", "ge", "gt"} & set(out):
            out["minimum"] = -MAX_INTEGER
        if not {"maximum", "exclusiveMaximum", "le", "lt"} & set(out):
            out["maximum"] = MAX_INTEGER
        return out


class _NumberRange:
    """Writes the range of :data:`Number` (finite float64) into the JSON Schema.

    Beside the field's own bounds: a bound stops an integer beyond float64 (``1e400`` written
    out) and NaN, which the loader refuses too.
    """

    def __get_pydantic_json_schema__(self, core: Any, handler: GetJsonSchemaHandler) -> Any:
        out = handler(core)
        if not {"minimum", "exclusiveMinimum", "ge", "gt"} & set(out):
            out["minimum"] = -sys.float_info.max
        if not {"maximum", "exclusiveMaximum", "le", "lt"} & set(out):
            out["maximum"] = sys.float_info.max
        return out


class _TextSchema:
    """Writes into the JSON Schema that a string holds no control character (:data:`TEXT_PATTERN`).

    The loader refuses such characters in every string of a document, keys too
    (:func:`~flickervideo.config.yaml.check_document`).
    """

    def __get_pydantic_json_schema__(self, core: Any, handler: GetJsonSchemaHandler) -> Any:
        out = handler(core)
        out.setdefault("pattern", TEXT_PATTERN)
        return out


def _text(value: Any) -> str:
    if not isinstance(value, str) or not value:
        raise fail(f"must be a non-empty string, got {describe(value)}")
    return value


def _limited(most: int) -> Callable[[Any], str]:
    def check(value: Any) -> str:
        value = _text(value)
        if len(value) > most:
            raise fail(f"must be at most {most} characters, got {len(value)}")
        return value

    return check


def _name(value: Any) -> str:
    value = _limited(NAME_LENGTH)(value)
    if not re.fullmatch(NAME_PATTERN, value):
        raise fail(
            "must be one folder name: a letter or digit, then letters, digits and . _ - "
            f"(it names the output folder), got {show(value)}"
        )
    return value


def safe_name(text: str, *, fallback: str) -> str:
    """``text`` made a valid :data:`Name` (a default name: a file's name without extension).

    Characters other than letters, digits and ``._-`` become ``_``, what comes before the first
    letter or digit is dropped and the rest is cut to :data:`NAME_LENGTH` characters;
    ``fallback`` if nothing is left.
    """
    out = re.sub(r"[^A-Za-z0-9._-]", "_", str(text)).lstrip("._-")[:NAME_LENGTH]
    return out or fallback


def _flag(value: Any) -> bool:
    if not isinstance(value, bool):
        raise fail(f"must be true or false, got {show(value)}")
    return value


#: A finite number (an integer is one too); never a boolean or a string.
Number = Annotated[float, BeforeValidator(_number), _NumberRange()]
#: A finite number or +inf (YAML ``.inf``: no limit).
NumberOrInf = Annotated[float, BeforeValidator(_number_or_inf)]
#: A whole number (``3.0`` is one) from -(2^53 - 1) to 2^53 - 1, the integers JSON tools read
#: exactly (RFC 7493, I-JSON) and float64 holds.
Integer = Annotated[int, BeforeValidator(_integer), _IntegerRange()]
#: A non-empty string (of any length: free text).
Text = Annotated[str, Field(min_length=1), BeforeValidator(_text), _TextSchema()]
#: A non-empty string of at most :data:`LABEL_LENGTH` characters: the name of a light, an ROI or
#: a curve, a CFA pattern.
Label = Annotated[
    str,
    Field(min_length=1, max_length=LABEL_LENGTH),
    BeforeValidator(_limited(LABEL_LENGTH)),
    _TextSchema(),
]
#: A file path (or a metric plug-in, which may be one) of at most :data:`PATH_LENGTH` characters.
FilePath = Annotated[
    str,
    Field(min_length=1, max_length=PATH_LENGTH),
    BeforeValidator(_limited(PATH_LENGTH)),
    _TextSchema(),
]
#: A scene's or sweep's name, which names its output folder: one path component of at most
#: :data:`NAME_LENGTH` letters, digits and ``._-``, not starting with ``.``.
Name = Annotated[
    str,
    Field(min_length=1, max_length=NAME_LENGTH, pattern=NAME_PATTERN),
    BeforeValidator(_name),
]
#: ``true`` or ``false``.
Flag = Annotated[bool, BeforeValidator(_flag)]


def choice(options: tuple[str, ...]) -> Any:
    """A string out of ``options``; the message lists them and suggests the nearest."""

    def check(value: Any) -> str:
        value = _text(value)
        if value not in options:
            hint = nearest(value, options)
            more = f"(did you mean {hint!r}?)" if hint else ""
            raise fail(is_not_one_of(value, options, more=more))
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
        raise fail(f"{must_be('>', 0)}, got {show(value)}")
    return out


#: A number > 0, or ``"auto"`` (the value is then derived from the scene).
NumberOrAuto = Annotated[
    float | str,
    BeforeValidator(_number_or_auto),
    WithJsonSchema({"anyOf": [{"type": "number", "exclusiveMinimum": 0}, {"const": "auto"}]}),
]

_POSITIVE = {"type": "number", "exclusiveMinimum": 0}  # the narrower ranges: spectral's checks
#: The keys of a curve's mapping forms: how each value is checked, and its JSON Schema.
_CURVE_VALUES: dict[str, tuple[Callable[[Any], Any], dict[str, Any]]] = {
    "csv": (
        _limited(PATH_LENGTH),
        {"type": "string", "minLength": 1, "maxLength": PATH_LENGTH, "pattern": TEXT_PATTERN},
    ),
    "cct_k": (_number, _POSITIVE),
    "peak_nm": (_number, _POSITIVE),
    "fwhm_nm": (_number, _POSITIVE),
}
_FORM_TEXT = {"csv": "{csv: file}", "cct_k": "{cct_k: K}", "peak_nm": "{peak_nm: nm, fwhm_nm: nm}"}


def curve(forms: tuple[tuple[str, ...], ...], *, named: bool) -> Any:
    """A spectral curve: a name (when ``named``) or a mapping with the keys of one of ``forms``.

    The types of the values of a mapping with one form's keys are checked here (a file name,
    numbers); their ranges, the names and other sets of keys by the spectral model that reads
    them (its messages list the forms).
    """
    listed = [_FORM_TEXT[f[0]] for f in forms] + (["a name"] if named else [])
    allowed = ", ".join(listed[:-1]) + " or " + listed[-1] if len(listed) > 1 else listed[0]
    kind = "a name or a mapping such as {csv: file}" if named else f"a mapping {allowed}"

    def check(value: Any) -> str | dict[str, Any]:
        if named and isinstance(value, str):
            return _limited(LABEL_LENGTH)(value)
        if not isinstance(value, dict):
            raise fail(f"must be {kind}, got {describe(value)}")
        form = next((f for f in forms if set(value) == set(f)), None)
        if form is None:  # the spectral model refuses it, listing its forms
            return dict(value)
        for key in form:
            try:
                _CURVE_VALUES[key][0](value[key])
            except PydanticCustomError as exc:
                raise fail(exc.message(), key=key) from None
        return dict(value)

    options: list[dict[str, Any]] = [
        {
            "type": "object",
            "properties": {k: _CURVE_VALUES[k][1] for k in f},
            "required": list(f),
            "additionalProperties": False,
        }
        for f in forms
    ]
    if named:
        text = {"type": "string", "minLength": 1, "maxLength": LABEL_LENGTH}
        options.insert(0, text | {"pattern": TEXT_PATTERN})
    schema = options[0] if len(options) == 1 else {"anyOf": options}
    return Annotated[str | dict[str, Any], BeforeValidator(check), WithJsonSchema(schema)]


#: A spectrum: a colour-science SPD name, ``{cct_k: K}``, ``{peak_nm, fwhm_nm}`` or ``{csv: file}``.
SpectrumSpec = curve((("cct_k",), ("peak_nm", "fwhm_nm"), ("csv",)), named=True)
#: A quantum efficiency: a model's name (``silicon``) or ``{csv: file}``.
QESpec = curve((("csv",),), named=True)
#: A measured curve, ``{csv: file}`` (a filter's transmittance).
CurveSpec = curve((("csv",),), named=False)

#: A point [x, y] in pixels (x = column, y = row).
Point = Annotated[list[Number], Field(min_length=2, max_length=2)]


def field(doc: str, default: Any = ..., **bounds: Any) -> Any:
    """A field with its documentation, default (``...``: required) and bounds (gt, ge, lt, le).

    A section class as the default means that section with its own defaults. The bounds are
    pydantic's own constraints (the JSON Schema carries them); a field bounded on both sides
    is refused in the words of the interval, ``must be in (0, 1], got 1.5``, as
    :func:`~flickervideo._checks.check_interval` words it, not one side at a time.
    """
    if isinstance(default, type):
        info = Field(default_factory=default, description=doc, **bounds)
    else:
        info = Field(default, description=doc, **bounds)
    low = [k for k in ("gt", "ge") if k in bounds]
    high = [k for k in ("lt", "le") if k in bounds]
    if low and high:
        words = must_be_in(
            bounds[low[0]], bounds[high[0]], closed_low=low[0] == "ge", closed_high=high[0] == "le"
        )
        info.metadata.append(interval_validator(words))  # applied as Annotated metadata is
    return info


class Section(BaseModel):
    """A section of a file: a closed mapping, frozen once validated.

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
    def foreign_key(cls, name: str) -> str | None:
        """Why ``name``, not a key here, is refused when it is another variant's key, else None.

        A section with variants (a scene's sensor models) names the variant the key belongs to.
        """
        return None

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
            foreign = None if name in keys else cls.foreign_key(str(name))
            if foreign is not None:
                raise fail(foreign, key=str(name))
            if name not in keys:
                hint = nearest(str(name), keys, cutoff=0.5)
                more = f"; did you mean {hint!r}?" if hint else ""
                raise fail(
                    f"{cls.unknown_key_label(data)}{more} "
                    f"({cls.valid_keys_label()}: {', '.join(keys)})",
                    key=str(name),
                )
        return data
