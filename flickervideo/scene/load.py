"""Load and validate a scene file into a :class:`~flickervideo.scene.model.Scene`.

Exports :func:`load_scene`, :func:`scene_from_dict`, :func:`default_scene_path` and
:data:`DEFAULT_SCENE`. YAML is read with PyYAML's safe loader, keeping the line of every key so
errors point into the file: ``chart.yaml:14: lights[2].source.duty_cycle: must be in (0, 1),
got 1.2``. Checks run in this order: YAML syntax, the schema (types, bounds, unknown keys with
the nearest valid name), then the meaning (light models, shapes inside the frame, ROIs inside
the frame, timing that fits the frame period, references that exist).
"""

from __future__ import annotations

import math
import os
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from ..errors import FlickerVideoError, InputError, ParameterError, SceneError
from ..geometry import Circle, Polygon, Rect
from ..io.image import read_image_linear
from ..isp.merge import check_merge
from ..light.base import Light
from ..light.constant import Constant
from ..light.registry import KINDS
from ..light.tabulated import Tabulated
from ..sensor.adc import ADC
from ..sensor.cfa import CFA
from ..sensor.hdr import exposure_offsets
from ..sensor.pixel import PixelParams
from ..spectral import filter_transmittance, normalise, quantum_efficiency, spectrum
from .model import (
    HDR,
    ROI,
    Background,
    Camera,
    LightPatch,
    MeasureDefaults,
    Optics,
    OutputOptions,
    Scene,
    Sensor,
)
from .schema import SCENE_SPEC, Context, check_section

__all__ = ["DEFAULT_SCENE", "default_scene_path", "load_scene", "scene_from_dict"]

#: The scene rendered when none is named; it ships inside the package.
DEFAULT_SCENE = "p2020_chart.yaml"


def default_scene_path() -> Path:
    """Path of the default scene shipped with the package (``scenes/p2020_chart.yaml``)."""
    return Path(str(resources.files("flickervideo") / "scenes" / DEFAULT_SCENE))


class _LineLoader(yaml.SafeLoader):
    """Safe loader that records the line (1-based) of every mapping and key."""

    lines: dict[int, dict[str, int]]


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    loader.flatten_mapping(node)
    out: dict[Any, Any] = {}
    lines = {"": node.start_mark.line + 1}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if not isinstance(key, (str, int, float, bool)) or key is None:
            raise yaml.constructor.ConstructorError(
                None, None, f"mapping keys must be names, got {key!r}", key_node.start_mark
            )
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node, deep=True)
        lines[str(key)] = key_node.start_mark.line + 1
    loader.lines[id(out)] = lines
    return out


def _construct_sequence(loader: _LineLoader, node: yaml.SequenceNode) -> list[Any]:
    out = [loader.construct_object(child, deep=True) for child in node.value]
    loader.lines[id(out)] = {"": node.start_mark.line + 1}
    return out


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def _read_yaml(path: Path) -> tuple[Any, Context]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: scene file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read the scene file: {exc}") from None
    loader = _LineLoader(text)
    loader.lines = {}
    try:
        data = loader.get_single_data()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        problem = exc.problem or exc.context or "invalid YAML"
        raise SceneError(f"{where}: YAML syntax error: {problem}") from None
    except yaml.YAMLError as exc:
        raise SceneError(f"{path}: YAML error: {exc}") from None
    finally:
        loader.dispose()
    return data, Context(str(path), loader.lines)


def load_scene(path: str | os.PathLike[str] | None = None) -> Scene:
    """Read, validate and resolve a scene file.

    Parameters
    ----------
    path : path-like, optional
        The YAML file; default the packaged ``p2020_chart.yaml``.

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        For YAML syntax errors (with the line and column) and schema or meaning errors (with
        the line and the key path).
    InputError
        When the file (or a file it names) cannot be read.
    """
    p = default_scene_path() if path is None else Path(path)
    data, ctx = _read_yaml(p)
    if not isinstance(data, dict):
        raise ctx.error(
            "", f"a scene file must be a mapping with a 'camera' section, got {type(data).__name__}"
        )
    return _build(data, ctx, base=p.parent, default_name=p.stem, path=p)


def scene_from_dict(
    data: dict[str, Any], *, base: str | os.PathLike[str] = ".", name: str = "scene"
) -> Scene:
    """Validate and resolve a scene given as plain data (the parsed YAML).

    Relative file names (background image, waveform CSV) resolve against ``base``.
    """
    return _build(data, Context(None), base=Path(base), default_name=name, path=None)


# -- building ---------------------------------------------------------------------------------
def _build(data: Any, ctx: Context, *, base: Path, default_name: str, path: Path | None) -> Scene:
    v = check_section(data, SCENE_SPEC, "", ctx, ctx.line_of(data))
    # an empty "sensor:" (YAML null) is a sensor with every default, as for any other section
    physical = "sensor" in data
    if not physical:
        v["sensor"] = None
        _refuse_physical_keys(v, ctx, data)
    cam = _camera(v["camera"], ctx, data, v["hdr"])
    o = v["optics"]
    optics = Optics(
        blur_sigma_px=o["blur_sigma_px"], f_number=o["f_number"], transmittance=o["transmittance"]
    )
    sensor = hdr = None
    if physical:
        sensor = _sensor(v["sensor"], ctx, data, base, v["hdr"], v["seed"])
        if v["hdr"] is not None:
            h = v["hdr"]
            # the merge is chained from the most to the least exposed (exposure x sensitivity)
            sizes = [e["exposure_ms"] * e["sensitivity"] for e in h["exposures"]]
            for i in range(1, len(sizes)):
                if sizes[i] > sizes[i - 1]:
                    raise ctx.error(
                        f"hdr.exposures[{i}]",
                        f"exposure x sensitivity {sizes[i]:g} ms exceeds the previous "
                        f"exposure's {sizes[i - 1]:g} ms: list the exposures longest first",
                        _line(ctx, data, "hdr", "exposures", i),
                    )
            hdr = HDR(
                sensitivities=tuple(e["sensitivity"] for e in h["exposures"]),
                timing=h["timing"],
                gap_us=h["gap_us"],
                merge_start=h["merge"]["start"],
                merge_end=h["merge"]["end"],
            )
            try:
                check_merge(hdr.merge_start, hdr.merge_end)
            except ParameterError as exc:
                raise ctx.error("hdr.merge", str(exc), _line(ctx, data, "hdr", "merge")) from None
    bg = _background(v["background"], ctx, data.get("background"), base, cam, physical)
    lights = _lights(v["lights"], ctx, data.get("lights"), base, cam, physical)
    rois = _rois(v["rois"], ctx, data.get("rois"), cam, lights)
    measure = _measure(v["measure"], ctx, data.get("measure"), cam, rois)
    output = _output(v["output"])
    resolved = dict(v)
    resolved["name"] = v["name"] or default_name
    # (every exposure's offset is in run.json's timing; the scene keeps what the file says)
    resolved["camera"] = dict(
        v["camera"], line_time_us=cam.line_time_us, exposure_ms=cam.exposure_ms
    )
    resolved["background"] = dict(v["background"], level=bg.level, source=bg.source.to_dict())
    resolved["lights"] = [
        dict(entry, source=lp.source.to_dict())
        for entry, lp in zip(v["lights"], lights, strict=True)
    ]
    resolved["background"]["image_encoding"] = bg.image_encoding
    resolved["rois"] = [r.to_dict() for r in rois]
    if not physical:  # the camera equation's keys apply only with a sensor
        resolved["optics"] = {"blur_sigma_px": optics.blur_sigma_px}
    resolved = _drop_none(resolved)
    return Scene(
        name=resolved["name"],
        seed=v["seed"],
        camera=cam,
        optics=optics,
        background=bg,
        lights=lights,
        rois=rois,
        measure=measure,
        output=output,
        resolved=resolved,
        path=path,
        sensor=sensor,
        hdr=hdr,
    )


_PHOTOMETRIC_KEYS = ("luminance_cd_m2", "radiance_w_sr_m2", "spectrum")


def _refuse_physical_keys(v: dict[str, Any], ctx: Context, data: Any) -> None:
    """Without a sensor, physical keys would be silently ignored: refuse them by name."""
    if v["hdr"] is not None:
        raise ctx.error(
            "hdr",
            "needs a sensor section (HDR exposures are merged in DN)",
            _line(ctx, data, "hdr"),
        )
    raw_optics = data.get("optics")
    for key in ("f_number", "transmittance"):
        if isinstance(raw_optics, dict) and key in raw_optics:
            raise ctx.error(
                f"optics.{key}",
                "applies only to a scene with a sensor section (the camera equation, "
                "physical units); remove it or add sensor:",
                _line(ctx, raw_optics, key),
            )
    places = [("background", v["background"], data.get("background"))]
    raws = data.get("lights") if isinstance(data.get("lights"), list) else []
    places += [
        (f"lights[{i}]", e, raws[i] if i < len(raws) else None) for i, e in enumerate(v["lights"])
    ]
    for path, entry, raw in places:
        for key in _PHOTOMETRIC_KEYS:
            if entry.get(key) is not None:
                raise ctx.error(
                    f"{path}.{key}",
                    "applies only to a scene with a sensor section "
                    "(physical units); remove it or add sensor:",
                    _line(ctx, raw, key),
                )


def _spd(
    entry: dict[str, Any], path: str, ctx: Context, raw: Any, base: Path, needed: bool
) -> npt.NDArray[np.float64] | None:
    """The entry's spectral radiance at level 1, W/(sr m^2 nm), on the common grid."""
    lum, rad = entry.get("luminance_cd_m2"), entry.get("radiance_w_sr_m2")
    if lum is not None and rad is not None:
        raise ctx.error(
            path, "give luminance_cd_m2 or radiance_w_sr_m2, not both", ctx.line_of(raw)
        )
    if lum is None and rad is None:
        if not needed:
            return None
        raise ctx.error(
            path,
            "needs luminance_cd_m2 (or radiance_w_sr_m2): the scene has a "
            "sensor section, so its light needs physical units",
            ctx.line_of(raw),
        )
    spec = entry.get("spectrum") or "D65"
    try:
        return normalise(spectrum(spec, base=base), luminance_cd_m2=lum, radiance_w_sr_m2=rad)
    except (ParameterError, InputError) as exc:
        raise ctx.error(
            f"{path}.spectrum", str(exc), _line(ctx, raw, "spectrum") or ctx.line_of(raw)
        ) from None


def _sensor(
    s: dict[str, Any],
    ctx: Context,
    data: Any,
    base: Path,
    hdr: dict[str, Any] | None,
    scene_seed: int,
) -> Sensor:
    raw = data.get("sensor")

    def fail(key: str, exc: Exception, *sub: str) -> SceneError:
        return ctx.error(f"sensor.{key}", str(exc), _line(ctx, raw, key, *sub))

    try:
        cfa = CFA(s["cfa"])
    except ParameterError as exc:
        raise fail("cfa", exc) from None
    try:
        qe = quantum_efficiency(s["qe"], base=base)
    except (ParameterError, InputError) as exc:
        raise fail("qe", exc) from None
    for kind, curve in s["filters"].items():
        if curve is not None and kind not in cfa.kinds:
            raise ctx.error(
                f"sensor.filters.{kind}",
                f"the CFA {cfa.pattern} has no {kind} sites (its kinds: {', '.join(cfa.kinds)})",
                _line(ctx, raw, "filters", kind),
            )
    filters = {}
    for kind in cfa.kinds:
        try:
            filters[kind] = filter_transmittance(kind, curve=s["filters"].get(kind), base=base)
        except (ParameterError, InputError) as exc:
            raise ctx.error(
                f"sensor.filters.{kind}", str(exc), _line(ctx, raw, "filters", kind)
            ) from None
    a = s["adc"]
    try:
        knees = None if a["companding"] is None else tuple(tuple(k) for k in a["companding"])
        adc = ADC(
            bits=a["bits"],
            gain_e_per_dn=a["gain_e_per_dn"],
            black_level_dn=a["black_level_dn"],
            companding=knees,
        )
    except ParameterError as exc:
        raise fail("adc", exc) from None
    # the schema has checked every value; a pixel the chain still refuses is blamed on the
    # exposure's own full well if it has one, else on the sensor section
    own_wells = [None] if hdr is None else [e["full_well_e"] for e in hdr["exposures"]]
    pixels = []
    for i, own in enumerate(own_wells):
        try:
            pixels.append(
                PixelParams(
                    full_well_e=own or s["full_well_e"],
                    read_noise_e=s["read_noise_e"],
                    dark_current_e_per_s=s["dark_current_e_per_s"],
                    temperature_c=s["temperature_c"],
                    dark_doubling_c=s["dark_doubling_c"],
                    prnu=s["prnu"],
                    dsnu_e=s["dsnu_e"],
                    row_noise_e=s["row_noise_e"],
                    noise=s["noise"],
                    adc=adc,
                )
            )
        except ParameterError as exc:
            if own is None:
                raise ctx.error("sensor", str(exc), ctx.line_of(raw)) from None
            raise ctx.error(
                f"hdr.exposures[{i}].full_well_e",
                str(exc),
                _line(ctx, data.get("hdr"), "exposures", i, "full_well_e"),
            ) from None
    return Sensor(
        cfa=cfa,
        pixel_pitch_um=s["pixel_pitch_um"],
        qe=qe,
        filters=filters,
        pixels=tuple(pixels),
        seed=scene_seed if s["seed"] is None else s["seed"],
    )


def _drop_none(d: Any) -> Any:
    """The resolved scene without keys whose value is None (absent means the same default)."""
    if isinstance(d, dict):
        return {k: _drop_none(v) for k, v in d.items() if v is not None}
    if isinstance(d, list):
        return [_drop_none(v) for v in d]
    return d


def _line(ctx: Context, raw: Any, *keys: Any) -> int | None:
    """The line of the innermost of ``keys`` found under ``raw``."""
    node, line = raw, ctx.line_of(raw)
    for k in keys:
        try:
            nxt = node[k]
        except (KeyError, IndexError, TypeError):
            break
        line = (ctx.line_of(node, k) if isinstance(node, dict) else ctx.line_of(nxt)) or line
        node = nxt
    return line


def _camera(c: dict[str, Any], ctx: Context, raw: Any, hdr: dict[str, Any] | None) -> Camera:
    line_time = c["line_time_us"]
    if line_time is None:
        line_time = 1e6 / (c["fps"] * (c["height"] + c["vblank_rows"]))
    exposures: tuple[float, ...] = ()
    offsets: tuple[float, ...] = ()
    if hdr is not None:
        exposures = tuple(e["exposure_ms"] for e in hdr["exposures"])
        if c["exposure_ms"] is not None and c["exposure_ms"] != exposures[0]:
            raise ctx.error(
                "camera.exposure_ms",
                f"{c['exposure_ms']:g} ms differs from the "
                f"first HDR exposure ({exposures[0]:g} ms); the HDR exposures "
                "replace it: remove camera.exposure_ms or make them equal",
                _line(ctx, raw, "camera", "exposure_ms"),
            )
        offsets_ms, n = hdr["offsets_ms"], len(exposures)
        where = _line(ctx, raw, "hdr", "offsets_ms") or _line(ctx, raw, "hdr", "timing")
        if hdr["timing"] == "explicit" and offsets_ms is None:
            raise ctx.error(
                "hdr.offsets_ms",
                f"timing 'explicit' needs offsets_ms: the start of each exposure in the row's "
                f"time, ms, one per exposure ({n})",
                where,
            )
        if hdr["timing"] == "explicit" and len(offsets_ms) != n:
            raise ctx.error(
                "hdr.offsets_ms",
                f"must hold one offset per exposure ({n}), got {len(offsets_ms)}",
                where,
            )
        if hdr["timing"] != "explicit" and offsets_ms is not None:
            raise ctx.error(
                "hdr.offsets_ms",
                f"applies to timing 'explicit' only, not {hdr['timing']!r}",
                where,
            )
        try:
            offs = exposure_offsets(
                [e / 1000.0 for e in exposures],
                timing=hdr["timing"],
                gap_s=hdr["gap_us"] * 1e-6,
                offsets_s=None
                if hdr["offsets_ms"] is None
                else [o / 1000.0 for o in hdr["offsets_ms"]],
            )
        except ParameterError as exc:
            raise ctx.error("hdr", str(exc), _line(ctx, raw, "hdr")) from None
        offsets = tuple(1000.0 * o for o in offs)
        period_ms = 1000.0 / c["fps"]
        for i, (o, e) in enumerate(zip(offsets, exposures, strict=True)):
            if o + e > period_ms * (1 + 1e-9):
                raise ctx.error(
                    f"hdr.exposures[{i}]",
                    f"ends {o + e:.6g} ms after the row's "
                    f"start, after the next frame begins (frame period "
                    f"{period_ms:.6g} ms at {c['fps']:g} fps)",
                    _line(ctx, raw, "hdr", "exposures"),
                )
        c = dict(c, exposure_ms=exposures[0])
    elif c["exposure_ms"] is None:
        raise ctx.error(
            "camera.exposure_ms", "is required (or give an hdr section)", _line(ctx, raw, "camera")
        )
    cam = Camera(
        width=c["width"],
        height=c["height"],
        fps=c["fps"],
        frames=c["frames"],
        exposure_ms=c["exposure_ms"],
        line_time_us=float(line_time),
        start_ms=c["start_ms"],
        vblank_rows=c["vblank_rows"],
        exposures_ms=exposures,
        offsets_ms=offsets,
    )
    period_ms = 1000.0 / cam.fps
    if cam.exposure_ms > period_ms * (1 + 1e-9):
        raise ctx.error(
            "camera.exposure_ms",
            f"{cam.exposure_ms:g} ms is longer than the frame "
            f"period {period_ms:.6g} ms at {cam.fps:g} fps",
            _line(ctx, raw, "camera", "exposure_ms"),
        )
    readout_ms = cam.height * cam.line_time_us / 1000.0
    if readout_ms > period_ms * (1 + 1e-9):
        raise ctx.error(
            "camera.line_time_us",
            f"{cam.height} rows x {cam.line_time_us:g} us = "
            f"{readout_ms:.6g} ms of readout do not fit in the frame period "
            f"{period_ms:.6g} ms",
            _line(ctx, raw, "camera", "line_time_us"),
        )
    return cam


def _make_light(spec: dict[str, Any], path: str, ctx: Context, raw: Any, base: Path) -> Light:
    """Build a light from a schema-checked source mapping, errors given by key path."""
    kind = spec["kind"]
    params = {k: v for k, v in spec.items() if k != "kind"}
    line = ctx.line_of(raw) if isinstance(raw, dict) else None
    for key in ("lights",):
        if key in params:
            raws = raw.get(key) if isinstance(raw, dict) else None
            params[key] = [
                _make_light(
                    s,
                    f"{path}.{key}[{i}]",
                    ctx,
                    raws[i] if isinstance(raws, list) and i < len(raws) else None,
                    base,
                )
                for i, s in enumerate(params[key])
            ]
    for key in ("light", "carrier"):
        if key in params:
            sub_raw = raw.get(key) if isinstance(raw, dict) else None
            params[key] = _make_light(params[key], f"{path}.{key}", ctx, sub_raw, base)
    try:
        if kind == "tabulated" and "csv" in params:
            csv_path = base / params.pop("csv")
            return Tabulated.from_csv(csv_path, **params)
        return KINDS[kind](**params)
    except InputError as exc:  # a CSV named by the scene
        raise ctx.error(
            f"{path}.csv", str(exc), ctx.line_of(raw, "csv") if isinstance(raw, dict) else line
        ) from None
    except ParameterError as exc:
        msg = str(exc)
        name = msg.split(" ", 1)[0].split("[", 1)[0]
        if name in params or name in spec:
            key_line = ctx.line_of(raw, name) if isinstance(raw, dict) else None
            raise ctx.error(
                f"{path}.{name}",
                msg[len(name) :].lstrip(" ") if msg.startswith(name + " ") else msg,
                key_line or line,
            ) from None
        raise ctx.error(path, msg, line) from None


def _background(
    b: dict[str, Any], ctx: Context, raw: Any, base: Path, cam: Camera, physical: bool = False
) -> Background:
    source: Light = Constant(1.0)
    if b["source"] is not None:
        source = _make_light(
            b["source"],
            "background.source",
            ctx,
            raw.get("source") if isinstance(raw, dict) else None,
            base,
        )
    level = b["level"]
    if level is None:
        level = 1.0 if (b["source"] is not None or b["image"] is not None) else 0.0
    image = None
    encoding = None
    if b["image"] is not None:
        img_path = base / b["image"]
        encoding = b["image_encoding"]
        try:
            image, encoding = read_image_linear(
                img_path, encoding=encoding, shape=(cam.height, cam.width)
            )
        except FlickerVideoError as exc:
            raise ctx.error("background.image", str(exc), _line(ctx, raw, "image")) from None
    spd = None
    if physical:
        lit = level > 0 and source.maximum() > 0
        spd = _spd(b, "background", ctx, raw, base, needed=lit)
    return Background(
        level=float(level),
        source=source,
        image=image,
        image_path=None if b["image"] is None else str(b["image"]),
        image_encoding=encoding,
        spd=spd,
    )


def _shape(entry: dict[str, Any], path: str, ctx: Context, raw: Any) -> Rect | Circle | Polygon:
    given = [k for k in ("rect", "circle", "polygon") if entry[k] is not None]
    line = ctx.line_of(raw)
    if len(given) != 1:
        which = ", ".join(given) if given else "none"
        raise ctx.error(
            path, f"needs exactly one shape: rect, circle or polygon (got {which})", line
        )
    kind = given[0]
    try:
        if kind == "rect":
            x, y, w, h = entry["rect"]
            return Rect(x=x, y=y, width=w, height=h)
        if kind == "circle":
            cx, cy = entry["circle"]["center"]
            return Circle(center_x=cx, center_y=cy, radius=entry["circle"]["radius"])
        return Polygon(vertices=tuple((float(p[0]), float(p[1])) for p in entry["polygon"]))
    except ParameterError as exc:
        raise ctx.error(f"{path}.{kind}", str(exc), _line(ctx, raw, kind) or line) from None


def _lights(
    entries: list[dict[str, Any]],
    ctx: Context,
    raw: Any,
    base: Path,
    cam: Camera,
    physical: bool = False,
) -> tuple[LightPatch, ...]:
    out: list[LightPatch] = []
    seen: dict[str, int] = {}
    for i, e in enumerate(entries):
        path = f"lights[{i}]"
        r = raw[i] if isinstance(raw, list) and i < len(raw) else None
        if e["name"] == "background":
            raise ctx.error(
                f"{path}.name",
                "'background' is reserved for the background's ROI and source; choose another name",
                _line(ctx, r, "name"),
            )
        if e["name"] in seen:
            raise ctx.error(
                f"{path}.name",
                f"{e['name']!r} is already the name of lights[{seen[e['name']]}]",
                _line(ctx, r, "name"),
            )
        seen[e["name"]] = i
        shape = _shape(e, path, ctx, r)
        x0, y0, x1, y1 = shape.bbox()
        if x1 <= 0 or y1 <= 0 or x0 >= cam.width or y0 >= cam.height:
            raise ctx.error(
                path,
                f"light {e['name']!r} lies wholly outside the "
                f"{cam.width}x{cam.height} frame (its bounds are x {x0:g}..{x1:g}, "
                f"y {y0:g}..{y1:g})",
                ctx.line_of(r),
            )
        source = _make_light(
            e["source"],
            f"{path}.source",
            ctx,
            r.get("source") if isinstance(r, dict) else None,
            base,
        )
        spd = _spd(e, path, ctx, r, base, needed=True) if physical else None
        out.append(LightPatch(name=e["name"], shape=shape, source=source, roi=e["roi"], spd=spd))
    return tuple(out)


def _inner_roi(shape: Rect | Circle | Polygon, cam: Camera) -> tuple[int, int, int, int] | None:
    """An integer rectangle well inside the shape and the frame (the inner 60 %)."""
    if isinstance(shape, Rect):
        cx, cy = shape.x + shape.width / 2, shape.y + shape.height / 2
        hw, hh = 0.3 * shape.width, 0.3 * shape.height
    elif isinstance(shape, Circle):
        cx, cy = shape.center_x, shape.center_y
        hw = hh = 0.6 * shape.radius / math.sqrt(2.0)
    else:
        pts = np.asarray(shape.vertices)
        cx, cy = float(pts[:, 0].mean()), float(pts[:, 1].mean())
        hw = hh = _inscribed_half(shape, cx, cy) * 0.6
    x0 = max(math.ceil(cx - hw), 0)
    y0 = max(math.ceil(cy - hh), 0)
    x1 = min(math.floor(cx + hw), cam.width)
    y1 = min(math.floor(cy + hh), cam.height)
    if x1 <= x0 or y1 <= y0:
        return None
    return x0, y0, x1 - x0, y1 - y0


def _inscribed_half(shape: Polygon, cx: float, cy: float) -> float:
    """Half side of the largest square centred on (cx, cy) inside the polygon (bisection)."""
    from matplotlib.path import Path as MplPath

    poly = MplPath(np.asarray(shape.vertices))
    x0, y0, x1, y1 = shape.bbox()
    lo, hi = 0.0, max(x1 - x0, y1 - y0) / 2
    t = np.linspace(-1, 1, 33)
    for _ in range(40):
        m = 0.5 * (lo + hi)
        edge = np.concatenate(
            [
                np.c_[t * m, np.full_like(t, -m)],
                np.c_[t * m, np.full_like(t, m)],
                np.c_[np.full_like(t, -m), t * m],
                np.c_[np.full_like(t, m), t * m],
            ]
        )
        if np.all(poly.contains_points(edge + np.array([cx, cy]))):
            lo = m
        else:
            hi = m
    return lo


def _background_roi(cam: Camera, lights: tuple[LightPatch, ...]) -> ROI | None:
    """A background ROI clear of every light's bounds: a corner or edge block of the frame."""
    w = max(cam.width // 10, 1)
    h = max(cam.height // 10, 1)
    m_x, m_y = max(cam.width // 40, 0), max(cam.height // 40, 0)
    candidates = [
        (m_x, m_y),
        (cam.width - w - m_x, m_y),
        (m_x, cam.height - h - m_y),
        (cam.width - w - m_x, cam.height - h - m_y),
        ((cam.width - w) // 2, m_y),
        ((cam.width - w) // 2, cam.height - h - m_y),
        (m_x, (cam.height - h) // 2),
        (cam.width - w - m_x, (cam.height - h) // 2),
    ]
    boxes = []
    for lp in lights:
        bx0, by0, bx1, by1 = lp.shape.bbox()
        boxes.append((bx0 - 1, by0 - 1, bx1 + 1, by1 + 1))
    for x, y in candidates:
        if x < 0 or y < 0:
            continue
        if all(x + w <= b[0] or x >= b[2] or y + h <= b[1] or y >= b[3] for b in boxes):
            return ROI(name="background", x=x, y=y, width=w, height=h)
    return None


def _rois(
    entries: list[dict[str, Any]] | None,
    ctx: Context,
    raw: Any,
    cam: Camera,
    lights: tuple[LightPatch, ...],
) -> tuple[ROI, ...]:
    names = {lp.name for lp in lights}
    if entries is None:
        out = []
        for lp in lights:
            if not lp.roi:
                continue
            box = _inner_roi(lp.shape, cam)
            if box is not None:
                x, y, w, h = box
                out.append(ROI(name=lp.name, x=x, y=y, width=w, height=h, light=lp.name))
        taken = {r.name for r in out}
        bg = _background_roi(cam, lights)
        if bg is not None and bg.name not in taken:
            out.append(bg)
        return tuple(out)
    rois: list[ROI] = []
    seen: dict[str, int] = {}
    for i, e in enumerate(entries):
        r = raw[i] if isinstance(raw, list) and i < len(raw) else None
        path = f"rois[{i}]"
        if e["name"] in seen:
            raise ctx.error(
                f"{path}.name",
                f"{e['name']!r} is already the name of rois[{seen[e['name']]}]",
                _line(ctx, r, "name"),
            )
        seen[e["name"]] = i
        if e["x"] + e["width"] > cam.width or e["y"] + e["height"] > cam.height:
            raise ctx.error(
                path,
                f"ROI {e['name']!r} (x {e['x']}, y {e['y']}, width "
                f"{e['width']}, height {e['height']}) leaves the {cam.width}x"
                f"{cam.height} frame",
                ctx.line_of(r),
            )
        if e["light"] is not None and e["light"] not in names:
            raise ctx.error(
                f"{path}.light", f"no light is named {e['light']!r}", _line(ctx, r, "light")
            )
        rois.append(
            ROI(
                name=e["name"],
                x=e["x"],
                y=e["y"],
                width=e["width"],
                height=e["height"],
                light=e["light"],
            )
        )
    return tuple(rois)


def _measure(
    m: dict[str, Any], ctx: Context, raw: Any, cam: Camera, rois: tuple[ROI, ...]
) -> MeasureDefaults:
    names = {r.name for r in rois}
    for key in ("reference_off_roi", "reference_on_roi"):
        if m[key] is not None and m[key] not in names:
            raise ctx.error(
                f"measure.{key}",
                f"no ROI is named {m[key]!r} (ROIs: {', '.join(sorted(names)) or 'none'})",
                _line(ctx, raw, key),
            )
    for key in ("reference_off_frames", "reference_on_frames"):
        fr = m[key]
        if fr is not None and not (0 <= fr[0] < fr[1] <= cam.frames):
            raise ctx.error(
                f"measure.{key}",
                f"must be [A, B) with 0 <= A < B <= frames ({cam.frames}), got {fr}",
                _line(ctx, raw, key),
            )
    if m["start_frame"] >= cam.frames:
        raise ctx.error(
            "measure.start_frame",
            f"must be < frames ({cam.frames}), got {m['start_frame']}",
            _line(ctx, raw, "start_frame"),
        )
    return MeasureDefaults(
        start_frame=m["start_frame"],
        reference_off_frames=None
        if m["reference_off_frames"] is None
        else tuple(m["reference_off_frames"]),
        reference_on_frames=None
        if m["reference_on_frames"] is None
        else tuple(m["reference_on_frames"]),
        reference_off_roi=m["reference_off_roi"],
        reference_on_roi=m["reference_on_roi"],
        threshold=m["threshold"],
        delta=m["delta"],
    )


def _output(o: dict[str, Any]) -> OutputOptions:
    white = o["display"]["white"]
    middle = o["display"]["middle"]
    return OutputOptions(
        tonemap=o["display"]["tonemap"],
        tonemap_middle=None if middle == "auto" else float(middle),
        formats=tuple(dict.fromkeys(o["formats"])),
        compression=o["compression"],
        display_white=None if white == "auto" else float(white),
        display_transfer=o["display"]["transfer"],
        crf=o["video"]["crf"],
        preset=o["video"]["preset"],
        lossless_white=o["lossless_white"],
    )


def with_frames(scene: Scene, frames: int) -> Scene:
    """The scene with its camera cut to the first ``frames`` frames (``render --frames``)."""
    import dataclasses

    if not isinstance(frames, int) or frames < 1:
        raise ParameterError(f"frames must be an integer >= 1, got {frames!r}")
    n = min(frames, scene.camera.frames)
    m = scene.measure
    if m.start_frame >= n:
        m = dataclasses.replace(m, start_frame=0)
    if m.reference_off_frames is not None and m.reference_off_frames[1] > n:
        m = dataclasses.replace(m, reference_off_frames=None)
    if m.reference_on_frames is not None and m.reference_on_frames[1] > n:
        m = dataclasses.replace(m, reference_on_frames=None)
    cam = dataclasses.replace(scene.camera, frames=n)
    resolved = dict(
        scene.resolved, camera=dict(scene.resolved["camera"], frames=n), measure=m.to_dict()
    )
    return dataclasses.replace(scene, camera=cam, measure=m, resolved=resolved)
