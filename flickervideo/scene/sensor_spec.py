"""The ``sensor:`` section of a scene file: the physical model or the seed paper's pixel.

Exports :class:`SensorSpec` (``model: physical``, the default: spectra, CFA, noise, ADC),
:class:`PaperSensorSpec` (``model: paper``: the seed paper's pixel, the sweep's ``pixel``),
their sections and :data:`SensorModel`, the union a scene's ``sensor:`` is validated against
(picked by ``model``). A key of the other model is refused naming both models. The defaults of
the physical pixel are read off :data:`~flickervideo.sensor.TYPICAL_PIXEL` and
:data:`~flickervideo.sensor.DEFAULT_ADC`, so that they are not written twice.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import (
    Discriminator,
    Field,
    GetJsonSchemaHandler,
    Tag,
    WithJsonSchema,
    model_validator,
)

from .._checks import is_not_one_of, nearest
from ..config.fields import (
    CurveSpec,
    Flag,
    Integer,
    Label,
    Number,
    NumberOrInf,
    QESpec,
    Section,
    choice,
    field,
)
from ..config.messages import fail
from ..sensor.adc import DEFAULT_ADC
from ..sensor.cfa import CHANNEL_KINDS
from ..sensor.pixel import TYPICAL_PIXEL

__all__ = [
    "SENSOR_MODELS",
    "ADCSpec",
    "FiltersSpec",
    "OptionalSensorModel",
    "PaperNoiseSpec",
    "PaperSensorSpec",
    "SensorModel",
    "SensorSpec",
]

_Knee = Annotated[list[Number], Field(min_length=2, max_length=2)]


class ADCSpec(Section):
    """Analogue-to-digital conversion."""

    bits: Integer = field("ADC resolution", DEFAULT_ADC.bits, ge=8, le=24)
    gain_e_per_dn: Number = field(
        "conversion gain, electrons per DN", DEFAULT_ADC.gain_e_per_dn, gt=0
    )
    black_level_dn: Number = field("black level (pedestal), DN", DEFAULT_ADC.black_level_dn, ge=0)
    companding: Annotated[list[_Knee], Field(min_length=2)] | None = field(
        "PWL companding knee points [[in_dn, out_code], ...] from [0, 0] to [2^bits - 1, top]",
        None,
    )


class FiltersSpec(Section):
    """Measured filter curves per channel kind (``{R: {csv: file}, ...}``)."""

    R: CurveSpec | None = field("transmittance of the R filter", None)
    G: CurveSpec | None = field("transmittance of the G filter", None)
    B: CurveSpec | None = field("transmittance of the B filter", None)
    C: CurveSpec | None = field("transmittance of the C filter", None)
    Y: CurveSpec | None = field("transmittance of the Y filter", None)
    M: CurveSpec | None = field("transmittance of the M filter", None)
    T: CurveSpec | None = field("transmittance of the T filter", None)
    I: CurveSpec | None = field("transmittance of the I filter", None)  # noqa: E741 - a CFA kind

    def curves(self) -> dict[str, Any]:
        """The curves given, by kind."""
        return {k: getattr(self, k) for k in CHANNEL_KINDS if getattr(self, k) is not None}


_P = TYPICAL_PIXEL

#: The sensor models of a scene's ``sensor:`` section, by ``model:`` (physical when omitted).
SENSOR_MODELS = ("physical", "paper")


def _model_key(name: str) -> Any:
    """``model:`` of one sensor model, as the JSON Schema states it (this model's name alone).

    The value's check takes any model's name (its message lists them all): the section's
    variant is picked by ``model`` before it is validated.
    """
    return Annotated[choice(SENSOR_MODELS), WithJsonSchema({"type": "string", "enum": [name]})]


def _foreign(name: str, mine: str, theirs: type[Section]) -> str | None:
    """The message for a key of the other sensor model given to model ``mine``."""
    if name not in theirs.model_fields or name == "model":
        return None
    other = next(m for m in SENSOR_MODELS if m != mine)
    return (
        f"is a key of sensor model {other!r}, not of model {mine!r} (keys of {mine!r}: "
        f"{', '.join(_KEYS[mine])})"
    )


class SensorSpec(Section):
    """A physical sensor: spectra, CFA, noise, ADC (defaults: a typical automotive pixel)."""

    model: _model_key("physical") | None = field(  # type: ignore[valid-type]
        "sensor model: physical (the default: this section) or paper (the seed paper's pixel)",
        None,
    )
    pixel_pitch_um: Number = field("pixel pitch, um", 3.0, gt=0)
    cfa: Label = field(
        "colour filter array: RGGB, GRBG, GBRG, BGGR, RCCC, RCCB, RCCG, RGBC, mono, or a custom "
        "2x2/4x4 string such as RCCB, read row by row",
        "RGGB",
    )
    qe: QESpec = field("quantum efficiency: silicon (default) or {csv: file}", "silicon")
    filters: FiltersSpec = field(
        "measured filter curves per channel kind, {R: {csv: file}, ...}", FiltersSpec
    )
    full_well_e: Number = field("full-well capacity, electrons", _P.full_well_e, gt=0)
    read_noise_e: Number = field("read noise, e- rms", _P.read_noise_e, ge=0)
    dark_current_e_per_s: Number = field(
        "dark current at 25 C, e-/s", _P.dark_current_e_per_s, ge=0
    )
    temperature_c: Number = field("sensor temperature, C", _P.temperature_c)
    dark_doubling_c: Number = field(
        "temperature step that doubles the dark current, C", _P.dark_doubling_c, gt=0
    )
    prnu: Number = field("photo-response non-uniformity, fraction (rms)", _P.prnu, ge=0, lt=1)
    dsnu_e: Number = field("dark-signal non-uniformity, e- rms", _P.dsnu_e, ge=0)
    row_noise_e: Number = field("row noise, e- rms per row and frame", _P.row_noise_e, ge=0)
    noise: Flag = field("random terms on (false: the exact mean signal)", _P.noise)
    seed: Integer | None = field(
        "seed of the sensor's random generators (default: the scene's seed)", None, ge=0
    )
    adc: ADCSpec = field("analogue-to-digital conversion", ADCSpec)

    @classmethod
    def foreign_key(cls, name: str) -> str | None:  # noqa: D102
        return _foreign(name, "physical", PaperSensorSpec)

    @model_validator(mode="before")
    @classmethod
    def _known_model(cls, data: Any) -> Any:
        # an unknown model comes here (the union's default variant): name it before its keys
        model = data.get("model") if isinstance(data, dict) else None
        if model is not None and model not in SENSOR_MODELS:
            hint = nearest(str(model), SENSOR_MODELS)
            more = f"(did you mean {hint!r}?)" if hint else ""
            raise fail(is_not_one_of(model, SENSOR_MODELS, more=more), key="model")
        return data


class PaperNoiseSpec(Section):
    """Shot and read noise of the paper pixel (the sweep's ``pixel.noise``, seeded per frame)."""

    electrons_per_au: Number = field(
        "photo-electrons per au of signal: shot noise is Poisson(x e_per_au) / e_per_au", gt=0
    )
    read_noise_e: Number = field("read noise, e- rms (normal)", 0.0, ge=0)


class PaperSensorSpec(Section):
    """The seed paper's pixel: a sensitivity and a full-well clip in au, optional noise.

    The signal is the au of a scene without a sensor (the light's integral over each row's
    exposure, level x ms, times coverage), scaled by the sensitivity, noisy, clipped.
    """

    model: _model_key("paper") = field(  # type: ignore[valid-type]
        "sensor model: paper (the seed paper's pixel)"
    )
    sensitivity: Number = field("scale of the signal, au per au", 1.0, gt=0)
    full_well_au: NumberOrInf = field(
        "clip level, au after sensitivity (.inf: none)", float("inf"), gt=0
    )
    noise: PaperNoiseSpec | None = field("shot and read noise (omit: noiseless)", None)
    seed: Integer | None = field("seed of the noise (default: the scene's seed)", None, ge=0)

    @classmethod
    def foreign_key(cls, name: str) -> str | None:  # noqa: D102
        return _foreign(name, "paper", SensorSpec)


_KEYS = {"physical": tuple(SensorSpec.model_fields), "paper": tuple(PaperSensorSpec.model_fields)}


def _sensor_model(value: Any) -> str | None:
    """The variant of a ``sensor:`` value: its ``model``, physical when omitted."""
    if isinstance(value, Section):
        return "paper" if isinstance(value, PaperSensorSpec) else "physical"
    if not isinstance(value, dict):
        return "physical"  # the physical section says what it must be
    # an unknown model goes to the physical section, whose model key lists the models
    return "paper" if value.get("model") == "paper" else "physical"


class _ModelSchema:
    """The JSON Schema of an optional :data:`SensorModel`: if model is paper, else physical.

    ``if`` a mapping gives ``model: paper`` ``then`` the paper model's section ``else`` the
    physical one's, which may be null (a section with every default): the variant the loader
    picks, so that a validator reports the errors of the model meant (a ``oneOf`` would say only
    that neither matched).
    """

    def __get_pydantic_json_schema__(self, core: Any, handler: GetJsonSchemaHandler) -> Any:
        out = handler(core)
        options = out.get("anyOf", [out])
        physical, paper = next(o["oneOf"] for o in options if "oneOf" in o)
        paper_model = {"required": ["model"], "properties": {"model": {"const": "paper"}}}
        return {
            "if": paper_model | {"not": {"type": "null"}},
            "then": paper,
            "else": physical,
        }


#: A scene's ``sensor:``: the physical model (default) or the seed paper's pixel. Every value
#: picks a variant (a bad one is the physical section's to refuse), so the union needs no
#: message of its own; the tags, ``<name>``, stay out of key paths as
#: :func:`~flickervideo.config.fields.one_of_shapes`' do.
SensorModel = Annotated[
    Annotated[SensorSpec, Tag("<physical>")] | Annotated[PaperSensorSpec, Tag("<paper>")],
    Discriminator(lambda v: f"<{_sensor_model(v)}>"),
]
#: :data:`SensorModel` or null (no sensor), with its JSON Schema (:class:`_ModelSchema`).
OptionalSensorModel = Annotated[SensorModel | None, _ModelSchema()]
