"""The scene-file schema, declared once: validation and the JSON Schema both come from it.

Exports :data:`SCENE_SPEC`, :class:`Key`, :func:`check_value`, :func:`source_spec` and
:func:`json_schema`. Each key of a scene file is a :class:`Key` with its type, bounds, default
and documentation; :func:`check_value` validates a parsed YAML value against it, and
:func:`json_schema` turns the same declarations into a JSON Schema (draft 2020-12) for editors.
A light ``source`` takes the parameter names of the light models' constructors; its keys are
read off the constructors themselves, so the schema cannot drift from the models.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..errors import SceneError
from ..io.formats import EXR_COMPRESSIONS, FORMATS, X264_PRESETS
from ..isp.display import TRANSFERS
from ..isp.tonemap import TONEMAPS
from ..light.ac import DIMMINGS, RECTIFICATIONS
from ..light.pwm import EDGES
from ..light.registry import KINDS
from ..sensor.hdr import HDR_TIMINGS

__all__ = ["FORMATS", "SCENE_SPEC", "X264_PRESETS", "Key", "check_value", "json_schema"]


@dataclass(frozen=True)
class Key:
    """One key of the schema.

    ``kind`` is "integer", "number", "string", "boolean", "section" (a mapping with ``keys``),
    "list" (of ``items``), "source" (a light model), "number_or_auto" or "spec" (a name or a
    mapping such as ``{csv: file}``, checked by the model that reads it: spectra, QE, filters).
    """

    kind: str
    doc: str = ""
    required: bool = False
    default: Any = None
    minimum: float | None = None
    exclusive_minimum: float | None = None
    maximum: float | None = None
    exclusive_maximum: float | None = None
    enum: tuple[Any, ...] | None = None
    keys: Mapping[str, Key] | None = None
    items: Key | None = None
    min_items: int | None = None
    max_items: int | None = None
    nullable: bool = False


def _n(doc: str, **kw: Any) -> Key:
    return Key("number", doc, **kw)


def _i(doc: str, **kw: Any) -> Key:
    return Key("integer", doc, **kw)


_POINT = Key(
    "list",
    "a point [x, y] in pixels (x = column, y = row)",
    items=_n("coordinate"),
    min_items=2,
    max_items=2,
)
_FRAME_RANGE = Key(
    "list",
    "frames [A, B): A included, B excluded",
    items=_i("frame", minimum=0),
    min_items=2,
    max_items=2,
    nullable=True,
)

CAMERA = {
    "width": _i("image width in columns", required=True, minimum=1),
    "height": _i("image height in rows", required=True, minimum=1),
    "fps": _n("frame rate, frames per second", required=True, exclusive_minimum=0),
    "frames": _i("number of frames to render", required=True, minimum=1),
    "exposure_ms": _n(
        "exposure time of every row, ms (with an hdr section: the first HDR exposure, or omit)",
        exclusive_minimum=0,
    ),
    "line_time_us": _n(
        "row-to-row delay of the rolling shutter, us; 0 is a global shutter; omitted: "
        "1 / (fps (height + vblank_rows))",
        minimum=0,
    ),
    "vblank_rows": _i(
        "blanking rows per frame, used to derive line_time_us when it is omitted",
        minimum=0,
        default=45,
    ),
    "start_ms": _n("exposure start of row 0 of frame 0, ms", default=0.0),
}
OPTICS = {
    "blur_sigma_px": _n(
        "Gaussian point-spread function sigma, pixels (0 = none)", minimum=0, default=0.0
    ),
    "f_number": _n(
        "lens f-number N (camera equation E = pi L T / (4 N^2))", exclusive_minimum=0, default=2.0
    ),
    "transmittance": _n("lens transmittance T", exclusive_minimum=0, maximum=1, default=0.9),
}
_PHOTOMETRY = {
    "luminance_cd_m2": _n(
        "luminance at light level 1, cd/m^2 (physical mode)", exclusive_minimum=0
    ),
    "radiance_w_sr_m2": _n(
        "radiance at light level 1, W/(sr m^2), instead of luminance", exclusive_minimum=0
    ),
    "spectrum": Key(
        "spec",
        "a colour-science SPD name, {cct_k: K}, {peak_nm: nm, fwhm_nm: nm} "
        "or {csv: file} (default D65)",
    ),
}
BACKGROUND = {
    "level": _n(
        "background level in the light model's units (default 1 with an image or a source, else 0)",
        minimum=0,
    ),
    "image": Key(
        "string",
        "PNG, TIFF or EXR file (relative to the scene file), resized to the "
        "frame; its linear values scale the level",
    ),
    "image_encoding": Key(
        "string",
        "how the image's values encode light: srgb (8/16-bit default) or linear (EXR default)",
        enum=("srgb", "linear"),
    ),
    "source": Key("source", "a light model lighting the background (default: steady)"),
    **_PHOTOMETRY,
}
CIRCLE = {
    "center": dataclasses.replace(_POINT, required=True, doc="centre [x, y], pixels"),
    "radius": _n("radius, pixels", required=True, exclusive_minimum=0),
}
LIGHT = {
    "name": Key("string", "unique name of the light", required=True),
    "rect": Key(
        "list",
        "[x, y, width, height] in pixels, x = left column, y = top row",
        items=_n("value"),
        min_items=4,
        max_items=4,
    ),
    "circle": Key("section", "a disc", keys=CIRCLE),
    "polygon": Key("list", "vertices [[x, y], ...], pixels", items=_POINT, min_items=3),
    "source": Key("source", "the light model driving the patch", required=True),
    "roi": Key("boolean", "give this light a default ROI", default=True),
    **_PHOTOMETRY,
}
ROI_KEYS = {
    "name": Key("string", "unique ROI name", required=True),
    "x": _i("left column", required=True, minimum=0),
    "y": _i("top row", required=True, minimum=0),
    "width": _i("width in columns", required=True, minimum=1),
    "height": _i("height in rows", required=True, minimum=1),
    "light": Key("string", "the light this ROI watches (informative)"),
}
MEASURE = {
    "start_frame": _i("first frame measured", minimum=0, default=0),
    "reference_off_frames": _FRAME_RANGE,
    "reference_on_frames": _FRAME_RANGE,
    "reference_off_roi": Key("string", "ROI whose mean is X_ref,off", nullable=True),
    "reference_on_roi": Key("string", "ROI whose mean is X_ref,on", nullable=True),
    "threshold": _n("FDI Weber threshold", minimum=0, default=0.1),
    "delta": _n("MMP tolerance", minimum=0, default=0.1),
}
DISPLAY = {
    "white": Key(
        "number_or_auto",
        "signal shown as full white, au, or auto (the largest reachable signal)",
        default="auto",
        exclusive_minimum=0,
    ),
    "transfer": Key("string", "display transfer curve", enum=TRANSFERS, default="srgb"),
    "tonemap": Key(
        "string",
        "global tone mapping of the merged HDR image (physical mode)",
        enum=TONEMAPS,
        default="reinhard",
    ),
    "middle": Key(
        "number_or_auto",
        "merged signal shown at mid display level, DN, or auto (the longest exposure's saturation)",
        default="auto",
        exclusive_minimum=0,
    ),
}
VIDEO = {
    "crf": _i(
        "H.264 constant rate factor (0 = lossless luma, 18 visually lossless)",
        minimum=0,
        maximum=51,
        default=18,
    ),
    "preset": Key("string", "libx264 preset", enum=X264_PRESETS, default="medium"),
}
OUTPUT = {
    "formats": Key(
        "list",
        "what to write: exr frames, mp4 display video, mkv lossless 16-bit video",
        items=Key("string", "format", enum=FORMATS),
        min_items=1,
        default=["exr", "mp4"],
    ),
    "compression": Key(
        "string", "EXR compression (lossless)", enum=tuple(EXR_COMPRESSIONS), default="zip"
    ),
    "display": Key("section", "display mapping of the MP4", keys=DISPLAY),
    "video": Key("section", "H.264 encoder settings", keys=VIDEO),
    "lossless_white": _n(
        "signal mapped to code 65535 in the lossless video, au (default: the display white)",
        exclusive_minimum=0,
    ),
}

ADC = {
    "bits": _i("ADC resolution", minimum=8, maximum=24, default=12),
    "gain_e_per_dn": _n("conversion gain, electrons per DN", exclusive_minimum=0, default=2.5),
    "black_level_dn": _n("black level (pedestal), DN", minimum=0, default=64.0),
    "companding": Key(
        "list",
        "PWL companding knee points [[in_dn, out_code], ...] from [0, 0] to [2^bits - 1, top]",
        items=Key("list", "a knee [in, out]", items=_n("value"), min_items=2, max_items=2),
        min_items=2,
        nullable=True,
    ),
}
SENSOR = {
    "pixel_pitch_um": _n("pixel pitch, um", exclusive_minimum=0, default=3.0),
    "cfa": Key(
        "string",
        "colour filter array: RGGB, GRBG, GBRG, BGGR, RCCC, RCCB, RCCG, RGBC, "
        "mono, or a custom 2x2/4x4 string such as RCCB, read row by row",
        default="RGGB",
    ),
    "qe": Key("spec", "quantum efficiency: silicon (default) or {csv: file}", default="silicon"),
    "filters": Key(
        "section",
        "measured filter curves per channel kind, {R: {csv: file}, ...}",
        keys={
            k: Key("spec", f"transmittance of the {k} filter")
            for k in ("R", "G", "B", "C", "Y", "M", "T", "I")
        },
    ),
    "full_well_e": _n("full-well capacity, electrons", exclusive_minimum=0, default=10000.0),
    "read_noise_e": _n("read noise, e- rms", minimum=0, default=2.0),
    "dark_current_e_per_s": _n("dark current at 25 C, e-/s", minimum=0, default=10.0),
    "temperature_c": _n("sensor temperature, C", default=25.0),
    "dark_doubling_c": _n(
        "temperature step that doubles the dark current, C", exclusive_minimum=0, default=6.5
    ),
    "prnu": _n(
        "photo-response non-uniformity, fraction (rms)",
        minimum=0,
        exclusive_maximum=1,
        default=0.005,
    ),
    "dsnu_e": _n("dark-signal non-uniformity, e- rms", minimum=0, default=1.0),
    "row_noise_e": _n("row noise, e- rms per row and frame", minimum=0, default=0.0),
    "noise": Key("boolean", "random terms on (false: the exact mean signal)", default=True),
    "seed": _i("seed of the sensor's random generators (default: the scene's seed)", minimum=0),
    "adc": Key("section", "analogue-to-digital conversion", keys=ADC),
}
HDR_EXPOSURE = {
    "exposure_ms": _n("exposure time, ms", required=True, exclusive_minimum=0),
    "sensitivity": _n(
        "relative sensitivity (gain) of this exposure", exclusive_minimum=0, default=1.0
    ),
    "full_well_e": _n(
        "full well of this exposure, e- (default: the sensor's)", exclusive_minimum=0
    ),
}
MERGE = {
    "method": Key("string", "merge method", enum=("alpha",), default="alpha"),
    "start": _n(
        "alpha blend starts at this fraction of the longer exposure's saturation",
        exclusive_minimum=0,
        exclusive_maximum=1,
        default=0.8,
    ),
    "end": _n(
        "alpha reaches 0 at this fraction of the longer exposure's saturation",
        exclusive_minimum=0,
        maximum=1,
        default=0.95,
    ),
}
HDR = {
    "exposures": Key(
        "list",
        "exposures, longest first",
        required=True,
        min_items=1,
        items=Key("section", "an exposure", keys=HDR_EXPOSURE),
    ),
    "timing": Key(
        "string",
        "sequential (staggered), simultaneous (split pixel) or explicit",
        enum=HDR_TIMINGS,
        default="sequential",
    ),
    "gap_us": _n("dead time between sequential exposures, us", minimum=0, default=0.0),
    "offsets_ms": Key(
        "list",
        "start of each exposure in the row's time, ms (timing explicit)",
        items=_n("offset", minimum=0),
        nullable=True,
    ),
    "merge": Key("section", "how the exposures are merged", keys=MERGE),
}

SCENE_SPEC: dict[str, Key] = {
    "name": Key("string", "scene name (default: the file name without extension)"),
    "description": Key("string", "free text"),
    "seed": _i("seed of every random generator of a run", minimum=0, default=0),
    "camera": Key("section", "sensor geometry and timing", keys=CAMERA, required=True),
    "optics": Key("section", "optics", keys=OPTICS),
    "sensor": Key(
        "section",
        "a physical sensor: spectra, CFA, noise, ADC (omit for the paper's arbitrary unit)",
        keys=SENSOR,
    ),
    "hdr": Key("section", "multi-exposure HDR (needs a sensor)", keys=HDR),
    "background": Key("section", "the background", keys=BACKGROUND),
    "lights": Key(
        "list",
        "light patches, painted in order (later ones cover earlier ones)",
        items=Key("section", "a light patch", keys=LIGHT),
        default=[],
    ),
    "rois": Key(
        "list",
        "measurement ROIs (default: the inner part of each light, plus the background)",
        items=Key("section", "an ROI", keys=ROI_KEYS),
        nullable=True,
    ),
    "measure": Key("section", "defaults for measure", keys=MEASURE),
    "output": Key("section", "what a render writes", keys=OUTPUT),
}

_ENUMS = {
    ("pwm", "edge"): EDGES,
    ("ac", "rectification"): RECTIFICATIONS,
    ("ac", "dimming"): DIMMINGS,
}


def source_spec(kind: str) -> dict[str, Key]:
    """The keys of a light source of ``kind``, read off the model's constructor."""
    cls = KINDS[kind]
    out: dict[str, Key] = {}
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if not f.init:
            continue
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        ann = str(f.type)
        enum = _ENUMS.get((kind, f.name))
        if ann in ("Light",):
            key = Key("source", "a light model", required=required)
        elif ann.startswith("tuple[Light"):
            key = Key(
                "list",
                "light models",
                items=Key("source", "a light model"),
                required=required,
                min_items=1,
            )
        elif ann.startswith("tuple[float"):
            key = Key("list", "numbers", items=_n("value"), required=required)
        elif ann == "str":
            key = Key("string", "", required=required, enum=enum)
        else:
            key = _n("", required=required, nullable="None" in ann)
        out[f.name] = key
    if kind == "tabulated":
        # samples may come from a CSV file (time_s, level), relative to the scene file
        out["time_s"] = dataclasses.replace(out["time_s"], required=False)
        out["level"] = dataclasses.replace(out["level"], required=False)
        out["csv"] = Key("string", "CSV file with columns time_s, level (relative to the scene)")
    return out


# -- validation ---------------------------------------------------------------------------------
class Context:
    """Where a value sits: the file and the line of each key (for error messages)."""

    def __init__(self, file: str | None, lines: Mapping[int, Mapping[str, int]] | None = None):
        self.file = file
        self._lines = lines or {}

    def line_of(self, mapping: Any, key: Any = None) -> int | None:
        """The line of ``key`` in ``mapping`` (or of the mapping itself), if known."""
        entry = self._lines.get(id(mapping))
        if entry is None:
            return None
        return entry.get(key if key is not None else "", entry.get(""))

    def error(self, path: str, message: str, line: int | None = None) -> SceneError:
        """A SceneError ``file:line: path: message``."""
        where = self.file or "scene"
        if line is not None:
            where += f":{line}"
        return SceneError(f"{where}: {path}: {message}" if path else f"{where}: {message}")


def _join(path: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else key


def _type_name(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return "a number"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, list):
        return "a list"
    if isinstance(v, dict):
        return "a mapping"
    return type(v).__name__


def check_value(value: Any, key: Key, path: str, ctx: Context, line: int | None = None) -> Any:
    """Validate ``value`` against ``key``; return it with section defaults filled in.

    Raises
    ------
    SceneError
        ``file:line: path: message`` naming what is wrong and what is allowed.
    """
    if value is None and key.nullable:
        return None
    k = key.kind
    if k == "number_or_auto":
        if value == "auto":
            return "auto"
        k = "number"
    if k in ("integer", "number"):
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if k == "integer" and ok and not (isinstance(value, int) or float(value).is_integer()):
            ok = False
        if not ok:
            want = "an integer" if k == "integer" else "a number"
            raise ctx.error(path, f"must be {want}, got {_type_name(value)} {value!r}", line)
        if not math.isfinite(float(value)):
            raise ctx.error(path, f"must be finite, got {value!r}", line)
        v = int(value) if k == "integer" else float(value)
        if key.minimum is not None and v < key.minimum:
            raise ctx.error(path, f"must be >= {key.minimum:g}, got {value!r}", line)
        if key.exclusive_minimum is not None and v <= key.exclusive_minimum:
            raise ctx.error(path, f"must be > {key.exclusive_minimum:g}, got {value!r}", line)
        if key.maximum is not None and v > key.maximum:
            raise ctx.error(path, f"must be <= {key.maximum:g}, got {value!r}", line)
        if key.exclusive_maximum is not None and v >= key.exclusive_maximum:
            raise ctx.error(path, f"must be < {key.exclusive_maximum:g}, got {value!r}", line)
        return v
    if k == "string":
        if not isinstance(value, str) or not value:
            raise ctx.error(
                path, f"must be a non-empty string, got {_type_name(value)} {value!r}", line
            )
        if key.enum is not None and value not in key.enum:
            listed = ", ".join(repr(e) for e in key.enum)
            hint = difflib.get_close_matches(value, [str(e) for e in key.enum], n=1)
            more = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise ctx.error(path, f"{value!r} is invalid, it must be one of ({listed}){more}", line)
        return value
    if k == "boolean":
        if not isinstance(value, bool):
            raise ctx.error(path, f"must be true or false, got {value!r}", line)
        return value
    if k == "list":
        if not isinstance(value, list):
            raise ctx.error(path, f"must be a list, got {_type_name(value)} {value!r}", line)
        if key.min_items is not None and len(value) < key.min_items:
            raise ctx.error(
                path, f"must hold at least {key.min_items} items, got {len(value)}", line
            )
        if key.max_items is not None and len(value) > key.max_items:
            raise ctx.error(
                path, f"must hold at most {key.max_items} items, got {len(value)}", line
            )
        assert key.items is not None
        return [
            check_value(v, key.items, _join(path, i), ctx, ctx.line_of(v) or line)
            for i, v in enumerate(value)
        ]
    if k == "section":
        assert key.keys is not None
        return check_section(value, key.keys, path, ctx, line)
    if k == "source":
        return check_source(value, path, ctx, line)
    if k == "spec":
        if isinstance(value, str) and value:
            return value
        if isinstance(value, dict):
            return dict(value)
        raise ctx.error(
            path,
            f"must be a name or a mapping such as {{csv: file}}, got {_type_name(value)} {value!r}",
            line,
        )
    raise AssertionError(k)  # pragma: no cover


def check_section(
    value: Any, keys: Mapping[str, Key], path: str, ctx: Context, line: int | None = None
) -> dict[str, Any]:
    """Validate a mapping: unknown keys (with the nearest valid name), required keys, values."""
    if value is None:
        value = {}
    if not isinstance(value, dict):
        raise ctx.error(path, f"must be a mapping, got {_type_name(value)} {value!r}", line)
    here = ctx.line_of(value) or line
    for name in value:
        if name not in keys:
            hint = difflib.get_close_matches(str(name), list(keys), n=1, cutoff=0.5)
            more = f"; did you mean {hint[0]!r}?" if hint else ""
            raise ctx.error(
                _join(path, str(name)),
                f"unknown key{more} (valid keys: {', '.join(keys)})",
                ctx.line_of(value, name) or here,
            )
    out: dict[str, Any] = {}
    for name, key in keys.items():
        if name in value:
            out[name] = check_value(
                value[name], key, _join(path, name), ctx, ctx.line_of(value, name) or here
            )
        elif key.required:
            raise ctx.error(_join(path, name), "is required", here)
        elif key.kind == "section" and not any(k.required for k in (key.keys or {}).values()):
            # an optional section with no required keys: all its defaults
            out[name] = check_section({}, key.keys or {}, _join(path, name), ctx, here)
        else:
            out[name] = key.default
    return out


def check_source(value: Any, path: str, ctx: Context, line: int | None = None) -> dict[str, Any]:
    """Validate a light source mapping ``{kind: ..., parameters}`` (keys and types only)."""
    if not isinstance(value, dict):
        raise ctx.error(
            path, f"must be a mapping with a 'kind' key, got {_type_name(value)} {value!r}", line
        )
    here = ctx.line_of(value) or line
    if "kind" not in value:
        raise ctx.error(_join(path, "kind"), f"is required (one of {', '.join(KINDS)})", here)
    kind = value["kind"]
    kind_line = ctx.line_of(value, "kind") or here
    check_value(kind, Key("string", enum=tuple(KINDS)), _join(path, "kind"), ctx, kind_line)
    keys = source_spec(kind)
    rest = {k: v for k, v in value.items() if k != "kind"}
    for name in rest:
        if name not in keys:
            hint = difflib.get_close_matches(str(name), list(keys), n=1, cutoff=0.5)
            more = f"; did you mean {hint[0]!r}?" if hint else ""
            raise ctx.error(
                _join(path, str(name)),
                f"unknown parameter of a {kind!r} source{more} (valid: {', '.join(keys)})",
                ctx.line_of(value, name) or here,
            )
    out: dict[str, Any] = {"kind": kind}
    for name, key in keys.items():
        if name in rest:
            out[name] = check_value(
                rest[name], key, _join(path, name), ctx, ctx.line_of(value, name) or here
            )
        elif key.required:
            raise ctx.error(_join(path, name), f"is required for a {kind!r} source", here)
    if kind == "tabulated":
        has_csv = "csv" in out
        has_samples = "time_s" in out or "level" in out
        if has_csv == has_samples:
            raise ctx.error(
                path, "a tabulated source needs either csv or both time_s and level", here
            )
        if has_samples and not ("time_s" in out and "level" in out):
            raise ctx.error(path, "a tabulated source needs both time_s and level", here)
    return out


# -- JSON Schema ----------------------------------------------------------------------------
def _json(key: Key) -> dict[str, Any]:
    k = key.kind
    out: dict[str, Any]
    if k == "section":
        props = {name: _json(sub) for name, sub in (key.keys or {}).items()}
        out = {"type": "object", "properties": props, "additionalProperties": False}
        req = [name for name, sub in (key.keys or {}).items() if sub.required]
        if req:
            out["required"] = req
    elif k == "list":
        out = {"type": "array", "items": _json(key.items) if key.items else {}}
        if key.min_items is not None:
            out["minItems"] = key.min_items
        if key.max_items is not None:
            out["maxItems"] = key.max_items
    elif k == "source":
        out = {"$ref": "#/$defs/source"}
    elif k == "spec":  # a name, or one of the mapping forms the spectral models read
        forms = {
            "csv": {"type": "string"},
            "cct_k": {"type": "number", "exclusiveMinimum": 0},
            "peak_nm": {"type": "number", "exclusiveMinimum": 0},
            "fwhm_nm": {"type": "number", "exclusiveMinimum": 0},
        }
        out = {
            "anyOf": [
                {"type": "string"},
                {"type": "object", "properties": forms, "additionalProperties": False},
            ]
        }
    elif k == "number_or_auto":
        num: dict[str, Any] = {"type": "number"}
        if key.exclusive_minimum is not None:
            num["exclusiveMinimum"] = key.exclusive_minimum
        out = {"anyOf": [num, {"const": "auto"}]}
    else:
        out = {"type": k}
        for attr, name in (
            ("minimum", "minimum"),
            ("exclusive_minimum", "exclusiveMinimum"),
            ("maximum", "maximum"),
            ("exclusive_maximum", "exclusiveMaximum"),
        ):
            v = getattr(key, attr)
            if v is not None:
                out[name] = v
        if key.enum is not None:
            out["enum"] = list(key.enum)
    if key.nullable:
        out = {"anyOf": [out, {"type": "null"}]}
    if key.doc:
        out["description"] = key.doc
    if key.default is not None and k not in ("section", "source"):
        out["default"] = key.default
    return out


def json_schema() -> dict[str, Any]:
    """The scene-file schema as a JSON Schema (draft 2020-12), for editors and checkers."""
    top = _json(Key("section", keys=SCENE_SPEC))
    kinds = []
    for kind in KINDS:
        spec = source_spec(kind)
        props = {"kind": {"const": kind}} | {n: _json(k) for n, k in spec.items()}
        entry: dict[str, Any] = {
            "type": "object",
            "properties": props,
            "required": ["kind"] + [n for n, k in spec.items() if k.required],
            "additionalProperties": False,
        }
        kinds.append(entry)
    light_item = top["properties"]["lights"]["items"]
    light_item["oneOf"] = [{"required": [s]} for s in ("rect", "circle", "polygon")]
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://flickervideo.example/scene.schema.json",
        "title": "flickervideo scene",
        "description": "A scene file: camera, background, light patches and ROIs.",
        **top,
        "$defs": {"source": {"oneOf": kinds}},
    }
