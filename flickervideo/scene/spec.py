"""The scene file, declared once: validation, defaults, documentation and the JSON Schema.

Exports :class:`SceneFile` and its sections. Every key of a scene file is a field here, with its
type, bounds, default and documentation; pydantic validates a parsed YAML document against them
and writes the JSON Schema from them (:func:`~flickervideo.scene.json_schema`), and a
validated, resolved :class:`SceneFile` dumps back to the plain data that ``run.json`` records.
The defaults of the physical pixel are read off :data:`~flickervideo.sensor.TYPICAL_PIXEL` and
:data:`~flickervideo.sensor.DEFAULT_ADC`, and a light source's keys off the light models'
constructors (:mod:`~flickervideo.scene.sources`), so neither is written twice. What the keys
mean together (shapes inside the frame, timing that fits a frame period, ...) is checked when the
scene is built (:mod:`~flickervideo.scene.build`).
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import (
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    WithJsonSchema,
    create_model,
    model_validator,
)

from ..config.fields import (
    CurveSpec,
    FilePath,
    Flag,
    Integer,
    Label,
    Name,
    Number,
    NumberOrAuto,
    NumberOrInf,
    Point,
    QESpec,
    Section,
    SpectrumSpec,
    Text,
    choice,
    field,
)
from .._checks import is_not_one_of, nearest
from ..config.messages import fail
from ..config.schema import exactly_one
from ..errors import ParameterError
from ..io.writers import PRODUCTS, WRITERS, Option, Options
from ..isp.display import TRANSFERS
from ..isp.tonemap import TONEMAPS
from ..sensor.adc import DEFAULT_ADC
from ..sensor.cfa import CHANNEL_KINDS
from ..sensor.hdr import HDR_TIMINGS
from ..sensor.pixel import TYPICAL_PIXEL
from .sources import Source

__all__ = [
    "ADCSpec",
    "BackgroundSpec",
    "CameraSpec",
    "CircleSpec",
    "DisplaySpec",
    "FiltersSpec",
    "HDRExposureSpec",
    "HDRSpec",
    "LightSpec",
    "MeasureSpec",
    "MergeSpec",
    "OpticsSpec",
    "SENSOR_MODELS",
    "OutputSpec",
    "PaperNoiseSpec",
    "PaperSensorSpec",
    "RoiSpec",
    "SceneFile",
    "SensorSpec",
]

FrameRange = Annotated[list[Annotated[Integer, Field(ge=0)]], Field(min_length=2, max_length=2)]


class CameraSpec(Section):
    """Sensor geometry and timing."""

    width: Integer = field("image width in columns", ge=1)
    height: Integer = field("image height in rows", ge=1)
    fps: Number = field("frame rate, frames per second", gt=0)
    frames: Integer = field("number of frames to render", ge=1)
    exposure_ms: Number | None = field(
        "exposure time of every row, ms (with an hdr section: the first HDR exposure, or omit)",
        None,
        gt=0,
    )
    line_time_us: Number | None = field(
        "row-to-row delay of the rolling shutter, us; 0 is a global shutter; omitted: "
        "1 / (fps (height + vblank_rows))",
        None,
        ge=0,
    )
    vblank_rows: Integer = field(
        "blanking rows per frame, used to derive line_time_us when it is omitted", 45, ge=0
    )
    start_ms: Number = field("exposure start of row 0 of frame 0, ms", 0.0)


class OpticsSpec(Section):
    """The lens: a Gaussian PSF, and the camera equation's f-number and transmittance."""

    blur_sigma_px: Number = field(
        "Gaussian point-spread function sigma, pixels (0 = none)", 0.0, ge=0
    )
    f_number: Number = field("lens f-number N (camera equation E = pi L T / (4 N^2))", 2.0, gt=0)
    transmittance: Number = field("lens transmittance T", 0.9, gt=0, le=1)


class _Photometry(Section):
    """The keys that give a light physical units (with a sensor section)."""

    luminance_cd_m2: Number | None = field(
        "luminance at light level 1, cd/m^2 (physical mode)", None, gt=0
    )
    radiance_w_sr_m2: Number | None = field(
        "radiance at light level 1, W/(sr m^2), instead of luminance", None, gt=0
    )
    spectrum: SpectrumSpec | None = field(
        "a colour-science SPD name, {cct_k: K}, {peak_nm: nm, fwhm_nm: nm} or {csv: file} "
        "(default D65)",
        None,
    )


class BackgroundSpec(_Photometry):
    """The background: a level, optionally an image and a light driving it."""

    level: Number | None = field(
        "background level in the light model's units (default 1 with an image or a source, else 0)",
        None,
        ge=0,
    )
    image: FilePath | None = field(
        "PNG, TIFF or EXR file (relative to the scene file), resized to the frame; its linear "
        "values scale the level",
        None,
    )
    image_encoding: choice(("srgb", "linear")) | None = field(  # type: ignore[valid-type]
        "how the image's values encode light: srgb (8/16-bit default) or linear (EXR default)",
        None,
    )
    source: Source | None = field("a light model lighting the background (default: steady)", None)


class CircleSpec(Section):
    """A disc."""

    center: Point = field("centre [x, y], pixels")
    radius: Number = field("radius, pixels", gt=0)


class LightSpec(_Photometry):
    """A light patch: a shape on the image and the light model that drives it."""

    model_config = ConfigDict(json_schema_extra=exactly_one("rect", "circle", "polygon"))

    name: Label = field("unique name of the light")
    rect: Annotated[list[Number], Field(min_length=4, max_length=4)] | None = field(
        "[x, y, width, height] in pixels, x = left column, y = top row", None
    )
    circle: CircleSpec | None = field("a disc", None)
    polygon: Annotated[list[Point], Field(min_length=3)] | None = field(
        "vertices [[x, y], ...], pixels", None
    )
    source: Source = field("the light model driving the patch")
    roi: Flag = field("give this light a default ROI", True)


class RoiSpec(Section):
    """A measurement region ``frame[y:y+height, x:x+width]``."""

    name: Label = field("unique ROI name")
    x: Integer = field("left column", ge=0)
    y: Integer = field("top row", ge=0)
    width: Integer = field("width in columns", ge=1)
    height: Integer = field("height in rows", ge=1)
    light: Label | None = field("the light this ROI watches (informative)", None)


class MeasureSpec(Section):
    """How ``measure`` treats this scene's videos unless told otherwise."""

    start_frame: Integer = field("first frame measured", 0, ge=0)
    reference_off_frames: FrameRange | None = field(
        "frames [A, B) whose mean is X_ref,off: A included, B excluded", None
    )
    reference_on_frames: FrameRange | None = field(
        "frames [A, B) whose mean is X_ref,on: A included, B excluded", None
    )
    reference_off_roi: Label | None = field("ROI whose mean is X_ref,off", None)
    reference_on_roi: Label | None = field("ROI whose mean is X_ref,on", None)
    threshold: Number = field("FDI Weber threshold", 0.1, ge=0)
    delta: Number = field("MMP tolerance", 0.1, ge=0)


class DisplaySpec(Section):
    """The display mapping of the MP4."""

    white: NumberOrAuto = field(
        "signal shown as full white, au, or auto (the largest reachable signal)", "auto"
    )
    transfer: choice(TRANSFERS) = field("display transfer curve", "srgb")  # type: ignore[valid-type]
    tonemap: choice(TONEMAPS) = field(  # type: ignore[valid-type]
        "global tone mapping of the merged HDR image (physical mode)", "reinhard"
    )
    middle: NumberOrAuto = field(
        "merged signal shown at mid display level, DN, or auto (the longest exposure's saturation)",
        "auto",
    )

    @property
    def white_value(self) -> float | None:
        """``white`` as a number, None for auto."""
        return None if self.white == "auto" else float(self.white)

    @property
    def middle_value(self) -> float | None:
        """``middle`` as a number, None for auto."""
        return None if self.middle == "auto" else float(self.middle)


#: The keys of the frame products' own mappings (the display and lossless frames' whites and
#: curves), which are no writer's: each is placed with the first writer that needs the product.
_PRODUCT_KEYS: dict[str, dict[str, tuple[Any, Any]]] = {
    "display": {"display": (DisplaySpec, field("display mapping of the MP4", DisplaySpec))},
    "lossless": {
        "lossless_white": (
            Number | None,
            field(
                "signal mapped to code 65535 in the lossless video, au (default: the display "
                "white)",
                None,
                gt=0,
            ),
        )
    },
}
_KINDS: dict[type, Any] = {bool: Flag, int: Integer, float: Number, str: Text}


def _option(option: Option) -> tuple[Any, Any]:
    """A writer's key as a field: its type, bounds, default and documentation."""
    kind = option.kind
    typ = choice(kind) if isinstance(kind, tuple) else _KINDS[kind]
    return typ, field(option.doc, option.default, **option.bounds)


def _options(key: str, options: Option | Options) -> tuple[Any, Any]:
    """A writer's key, or its section of keys (``video``: a section class ``VideoSpec``)."""
    if isinstance(options, Option):
        return _option(options)
    keys: dict[str, Any] = {k: _option(o) for k, o in options.keys.items()}
    section = create_model(
        f"{key.title()}Spec", __base__=Section, __doc__=f"{options.doc}.", **keys
    )
    return section, field(options.doc, section)


def _output_keys() -> dict[str, Any]:
    """The keys of ``output``, in order: ``formats``, then each writer's in the registry's order.

    ``formats`` allows the registry's names and defaults to the writers that say ``default``;
    before a writer's own keys come the mappings of the products it is the first to need
    (``display`` before the MP4's ``video``).
    """
    summary = ", ".join(f"{name} {cls.summary}" for name, cls in WRITERS.items())
    keys: dict[str, Any] = {
        "formats": (
            Annotated[list[choice(tuple(WRITERS))], Field(min_length=1)],  # type: ignore[misc]
            field(f"what to write: {summary}", [n for n, c in WRITERS.items() if c.default]),
        )
    }
    for cls in WRITERS.values():
        for product in PRODUCTS:
            if product in cls.needs:
                keys |= {k: v for k, v in _PRODUCT_KEYS.get(product, {}).items() if k not in keys}
        for key, options in cls.options.items():
            if key in keys:
                raise ParameterError(f"writer {cls.format!r}: output.{key} is already a key")
            keys[key] = _options(key, options)
    for product_keys in _PRODUCT_KEYS.values():  # the mappings no writer needs stay valid
        keys |= {k: v for k, v in product_keys.items() if k not in keys}
    return keys


class OutputSpec(create_model("_Output", __base__=Section, **_output_keys())):  # type: ignore[misc]
    """What a render writes."""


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
    """``model:`` of one sensor model: any model's name passes the check (whose message lists
    them all; the section's variant is picked before), the schema holds this one's."""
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
    seed: Integer | None = field(
        "seed of the noise (default: the scene's seed)", None, ge=0
    )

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


#: A scene's ``sensor:``: the physical model (default) or the seed paper's pixel. Every value
#: picks a variant (a bad one is the physical section's to refuse), so the union needs no
#: message of its own; the tags, ``<name>``, stay out of key paths as
#: :func:`~flickervideo.config.fields.one_of_shapes`' do.
SensorModel = Annotated[
    Annotated[SensorSpec, Tag("<physical>")] | Annotated[PaperSensorSpec, Tag("<paper>")],
    Discriminator(lambda v: f"<{_sensor_model(v)}>"),
]


class HDRExposureSpec(Section):
    """One exposure of a multi-exposure row."""

    exposure_ms: Number = field("exposure time, ms", gt=0)
    sensitivity: Number = field("relative sensitivity (gain) of this exposure", 1.0, gt=0)
    full_well_e: Number | None = field(
        "full well of this exposure, e- (default: the sensor's; physical model)", None, gt=0
    )
    full_well_au: NumberOrInf | None = field(
        "clip level of this exposure, au after its sensitivity (default: the sensor's; paper "
        "model)",
        None,
        gt=0,
    )


class MergeSpec(Section):
    """How the exposures are merged."""

    method: choice(("alpha",)) = field("merge method", "alpha")  # type: ignore[valid-type]
    start: Number = field(
        "alpha blend starts at this fraction of the longer exposure's saturation", 0.8, gt=0, lt=1
    )
    end: Number = field(
        "alpha reaches 0 at this fraction of the longer exposure's saturation", 0.95, gt=0, le=1
    )


class HDRSpec(Section):
    """Multi-exposure HDR (needs a sensor: physical, merged in DN, or paper, merged in au)."""

    exposures: Annotated[list[HDRExposureSpec], Field(min_length=1)] = field(
        "exposures, longest first"
    )
    timing: choice(HDR_TIMINGS) = field(  # type: ignore[valid-type]
        "sequential (staggered), simultaneous (split pixel) or explicit", "sequential"
    )
    gap_us: Number = field("dead time between sequential exposures, us", 0.0, ge=0)
    offsets_ms: list[Annotated[Number, Field(ge=0)]] | None = field(
        "start of each exposure in the row's time, ms (timing explicit)", None
    )
    merge: MergeSpec = field("how the exposures are merged", MergeSpec)


#: A YAML null is a section with every default (:class:`~flickervideo.config.fields.Section`);
#: for the optional ``sensor`` too, so ``sensor:`` alone is a sensor with every default, while
#: ``hdr:`` alone is no HDR.


class SceneFile(Section):
    """A scene file: camera, background, light patches and ROIs."""

    name: Name | None = field(
        "scene name, and the name of its output folder: at most 100 letters, digits and . _ - "
        "starting with a letter or digit; default: the file name without extension (made one)",
        None,
    )
    description: Text | None = field("free text", None)
    seed: Integer = field("seed of every random generator of a run", 0, ge=0)
    camera: CameraSpec = field("sensor geometry and timing")
    optics: OpticsSpec = field("optics", OpticsSpec)
    sensor: SensorModel | None = field(  # type: ignore[valid-type]
        "the sensor: model physical (default: spectra, CFA, noise, ADC) or paper (the seed "
        "paper's pixel: sensitivity, full well in au, noise); omit for the paper's arbitrary "
        "unit as it is",
        None,
    )
    hdr: HDRSpec | None = field("multi-exposure HDR (needs a sensor)", None)
    background: BackgroundSpec = field("the background", BackgroundSpec)
    lights: list[LightSpec] = field(
        "light patches, painted in order (later ones cover earlier ones)", []
    )
    rois: list[RoiSpec] | None = field(
        "measurement ROIs (default: the inner part of each light, plus the background)", None
    )
    measure: MeasureSpec = field("defaults for measure", MeasureSpec)
    output: OutputSpec = field("what a render writes", OutputSpec)

    @model_validator(mode="before")
    @classmethod
    def _empty_sensor(cls, data: Any) -> Any:
        if isinstance(data, dict) and "sensor" in data and data["sensor"] is None:
            data = dict(data, sensor={})
        return data

    @property
    def physical(self) -> bool:
        """True with a physical sensor: signals in electrons and DN, not the paper's au."""
        return isinstance(self.sensor, SensorSpec)

    @property
    def paper(self) -> PaperSensorSpec | None:
        """The seed paper's pixel, when the sensor section declares ``model: paper``."""
        return self.sensor if isinstance(self.sensor, PaperSensorSpec) else None
