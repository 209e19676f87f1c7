"""The scene file, declared once: validation, defaults, documentation and the JSON Schema.

Exports :class:`SceneFile` and its sections. Every key of a scene file is a field here, with its
type, bounds, default and documentation; pydantic validates a parsed YAML document against them
and writes the JSON Schema from them (:func:`~flickervideo.scene.json_schema`), and a
validated, resolved :class:`SceneFile` dumps back to the plain data that ``run.json`` records.
The ``sensor:`` section's models are declared in :mod:`~flickervideo.scene.sensor_spec` (and
exported here too), a light source's keys off the light models' constructors
(:mod:`~flickervideo.scene.sources`), so neither is written twice. What the keys
mean together (shapes inside the frame, timing that fits a frame period, ...) is checked when the
scene is built (:mod:`~flickervideo.scene.build`).
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import (
    ConfigDict,
    Field,
    create_model,
    model_validator,
)

from ..config.fields import (
    FilePath,
    Flag,
    Integer,
    Label,
    Name,
    Number,
    NumberOrAuto,
    NumberOrInf,
    Point,
    Section,
    SpectrumSpec,
    Text,
    choice,
    field,
)
from ..config.messages import fail
from ..config.schema import exactly_one
from ..errors import ParameterError
from ..geometry import SHAPES
from ..io.writers import PRODUCTS, WRITERS, Option, Options
from ..isp.display import TRANSFERS
from ..isp.tonemap import TONEMAPS
from ..sensor.hdr import HDR_TIMINGS
from .sensor_spec import (
    SENSOR_MODELS,
    ADCSpec,
    FiltersSpec,
    OptionalSensorModel,
    PaperNoiseSpec,
    PaperSensorSpec,
    SensorSpec,
)
from .sources import Source

__all__ = [
    "SENSOR_MODELS",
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

    @model_validator(mode="after")
    def _one_shape(self) -> LightSpec:
        # the rule the schema states (exactly_one above), so the declaration and the schema agree
        given = [k for k in SHAPES if getattr(self, k) is not None]
        if len(given) != 1:
            which = ", ".join(given) if given else "none"
            raise fail(f"needs exactly one shape: rect, circle or polygon (got {which})")
        return self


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
    sensor: OptionalSensorModel = field(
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
