"""A validated scene file made into a :class:`~flickervideo.scene.model.Scene`.

Exports :func:`build_scene`. After the declaration has checked every value
(:mod:`~flickervideo.scene.spec`), this checks what the values mean together, in this order:
physical keys need a sensor; the camera's timing fits a frame period; the sensor's CFA, curves,
ADC and pixels; HDR exposures listed most exposed first; the background and the lights (their
models, shapes inside the frame); the ROIs (inside the frame, unique); the measurement
references; what a render can do (:mod:`~flickervideo.scene.limits`: time resolution, signal
range, blur, what the formats refuse, memory). Each refusal names its key path, and the file's
line. The scene it returns holds the file resolved: the derived values written out (line time, first
exposure, background level, each light's full parameters, the default ROIs), so that building
it again gives the same scene.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .._files import MAX_IMAGE_FILE_BYTES, check_input_file
from ..config.fields import Section
from ..config.keys import Key, parse_key
from ..config.yaml import Where
from ..errors import FlickerVideoError, InputError, ParameterError
from ..geometry import SHAPES, shape_from_dict
from ..light.base import Light
from ..light.constant import Constant
from ..light.registry import from_dict
from ..metrics.roi import ROI
from .camera import build_camera, check_hdr_order
from .limits import check_limits
from .model import Background, Camera, LightPatch, Scene
from .paper import build_paper
from .physical import build_sensor, spectral_radiance
from .rois import background_roi, inner_roi
from .sources import SOURCE_MODELS
from .spec import LightSpec, RoiSpec, SceneFile

__all__ = ["build_scene"]

_PHOTOMETRIC_KEYS = ("luminance_cd_m2", "radiance_w_sr_m2", "spectrum")


def _blame(where: Where, parts: list[Key], exc: FlickerVideoError) -> Exception:
    """``exc`` of the object at ``parts``, placed at its parameter's key when it names one."""
    if exc.param is None:
        return where.error(parts, str(exc))
    return where.error([*parts, *parse_key(exc.param)], exc.detail)


def _given(section: Section, key: str) -> bool:
    return key in section.model_fields_set


def build_scene(
    spec: SceneFile, where: Where, *, base: Path, default_name: str, path: Path | None
) -> Scene:
    """Build the scene a validated file describes (see the module docstring for the checks)."""
    physical = spec.physical
    if not physical:
        _refuse_physical_keys(spec, where)
    camera = build_camera(spec, where)
    sensor = build_sensor(spec, where, base) if physical else None
    paper = build_paper(spec, where) if spec.paper is not None else None
    if spec.hdr is not None:
        check_hdr_order(spec.hdr, where)
    background = _background(spec, where, base, camera, physical)
    lights = _lights(spec, where, base, camera, physical)
    rois = _rois(spec, where, camera, lights)
    _check_measure(spec, where, camera, rois)
    try:
        check_limits(
            camera,
            background=background,
            lights=lights,
            rois=len(rois),
            physical=physical,
            formats=spec.output.formats,
            blur_sigma_px=spec.optics.blur_sigma_px,
            sensor=sensor,
        )
    except ParameterError as exc:
        raise _blame(where, [], exc) from None
    resolved = spec.model_copy(
        update={
            "name": spec.name or default_name,
            "camera": spec.camera.model_copy(
                update={"line_time_us": camera.line_time_us, "exposure_ms": camera.exposure_ms}
            ),
            "background": spec.background.model_copy(
                update={
                    "level": background.level,
                    "source": _source_spec(background.source),
                    "image_encoding": background.image_encoding,
                }
            ),
            "lights": [
                entry.model_copy(update={"source": _source_spec(lp.source)})
                for entry, lp in zip(spec.lights, lights, strict=True)
            ],
            "rois": [RoiSpec.model_validate(r.to_dict()) for r in rois],
        }
    )
    return Scene(
        spec=resolved,
        name=resolved.name or default_name,
        camera=camera,
        background=background,
        lights=lights,
        rois=rois,
        sensor=sensor,
        paper=paper,
        base=base,
        path=path,
    )


def _source_spec(light: Light) -> Any:
    """A light's full parameters as the source declaration (what the resolved file records)."""
    d = light.to_dict()
    return SOURCE_MODELS[d["kind"]].model_validate({k: v for k, v in d.items() if v is not None})


def _refuse_physical_keys(spec: SceneFile, where: Where) -> None:
    """Without a sensor, physical keys would be silently ignored: refuse them by name."""
    if spec.hdr is not None and spec.paper is None:
        raise where.error(
            ["hdr"],
            "needs a sensor section (HDR exposures are merged in DN, or in au with sensor "
            "model: paper)",
        )
    # with the paper's pixel the scene has a sensor section, of the model with no physics
    fix = "remove it or add sensor:" if spec.paper is None else "not to sensor model 'paper'"
    for key in ("f_number", "transmittance"):
        if _given(spec.optics, key):
            raise where.error(
                ["optics", key],
                "applies only to a scene with a sensor section (the camera equation, "
                f"physical units); {fix}",
            )
    places: list[tuple[list[Key], Section]] = [(["background"], spec.background)]
    places += [(["lights", i], e) for i, e in enumerate(spec.lights)]
    for parts, entry in places:
        for key in _PHOTOMETRIC_KEYS:
            if getattr(entry, key) is not None:
                raise where.error(
                    [*parts, key],
                    f"applies only to a scene with a sensor section (physical units); {fix}",
                )


def _light(source: Any, parts: list[Key], where: Where, base: Path) -> Light:
    """A light model from its validated source declaration; its errors name their key."""
    try:
        return from_dict(source.model_dump(exclude_none=True), base=base)
    except (ParameterError, InputError) as exc:
        raise _blame(where, parts, exc) from None


def _background(
    spec: SceneFile, where: Where, base: Path, cam: Camera, physical: bool
) -> Background:
    from ..io.image import read_image_linear  # heavy: OpenCV and OpenEXR

    b = spec.background
    source: Light = Constant(1.0)
    if b.source is not None:
        source = _light(b.source, ["background", "source"], where, base)
    level = b.level
    if level is None:
        level = 1.0 if (b.source is not None or b.image is not None) else 0.0
    image, encoding = None, None
    if b.image is not None:
        try:
            check_input_file(
                base / b.image,
                what="background image",
                limit=MAX_IMAGE_FILE_BYTES,
                missing="image file not found",
            )
            image, encoding = read_image_linear(
                base / b.image, encoding=b.image_encoding, shape=(cam.height, cam.width)
            )
        except FlickerVideoError as exc:
            raise where.error(["background", "image"], str(exc)) from None
    spd = None
    if physical:
        lit = level > 0 and source.maximum() > 0
        spd = spectral_radiance(b, ["background"], where, base, needed=lit)
    return Background(
        level=float(level),
        source=source,
        image=image,
        image_path=b.image,
        image_encoding=encoding,
        spd=spd,
    )


def _shape(entry: LightSpec, parts: list[Key], where: Where) -> Any:
    # exactly one, as the declaration checked (LightSpec)
    kind = next(k for k in SHAPES if getattr(entry, k) is not None)
    value = getattr(entry, kind)
    value = value.model_dump() if kind == "circle" else value
    try:
        return shape_from_dict({kind: value})
    except ParameterError as exc:
        raise where.error([*parts, kind], str(exc)) from None


def _lights(
    spec: SceneFile, where: Where, base: Path, cam: Camera, physical: bool
) -> tuple[LightPatch, ...]:
    out: list[LightPatch] = []
    seen: dict[str, int] = {}
    for i, e in enumerate(spec.lights):
        parts: list[Key] = ["lights", i]
        if e.name == "background":
            raise where.error(
                [*parts, "name"],
                "'background' is reserved for the background's ROI and source; choose another name",
            )
        if e.name in seen:
            raise where.error(
                [*parts, "name"], f"{e.name!r} is already the name of lights[{seen[e.name]}]"
            )
        seen[e.name] = i
        shape = _shape(e, parts, where)
        x0, y0, x1, y1 = shape.bbox()
        if x1 <= 0 or y1 <= 0 or x0 >= cam.width or y0 >= cam.height:
            raise where.error(
                parts,
                f"light {e.name!r} lies wholly outside the {cam.width}x{cam.height} frame (its "
                f"bounds are x {x0:g}..{x1:g}, y {y0:g}..{y1:g})",
                line=parts,
            )
        source = _light(e.source, [*parts, "source"], where, base)
        spd = spectral_radiance(e, parts, where, base, needed=True) if physical else None
        out.append(LightPatch(name=e.name, shape=shape, source=source, roi=e.roi, spd=spd))
    return tuple(out)


def _rois(
    spec: SceneFile, where: Where, cam: Camera, lights: tuple[LightPatch, ...]
) -> tuple[ROI, ...]:
    if spec.rois is None:
        out = []
        for lp in lights:
            box = inner_roi(lp.shape, cam) if lp.roi else None
            if box is not None:
                x, y, w, h = box
                out.append(ROI(name=lp.name, x=x, y=y, width=w, height=h, light=lp.name))
        bg = background_roi(cam, lights)
        if bg is not None and bg.name not in {r.name for r in out}:
            out.append(bg)
        return tuple(out)
    names = {lp.name for lp in lights}
    rois: list[ROI] = []
    seen: dict[str, int] = {}
    for i, e in enumerate(spec.rois):
        parts: list[Key] = ["rois", i]
        if e.name in seen:
            raise where.error(
                [*parts, "name"], f"{e.name!r} is already the name of rois[{seen[e.name]}]"
            )
        seen[e.name] = i
        if e.x + e.width > cam.width or e.y + e.height > cam.height:
            raise where.error(
                parts,
                f"ROI {e.name!r} (x {e.x}, y {e.y}, width {e.width}, height {e.height}) leaves "
                f"the {cam.width}x{cam.height} frame",
                line=parts,
            )
        if e.light is not None and e.light not in names:
            raise where.error([*parts, "light"], f"no light is named {e.light!r}")
        rois.append(ROI(**e.model_dump()))
    return tuple(rois)


def _check_measure(spec: SceneFile, where: Where, cam: Camera, rois: tuple[ROI, ...]) -> None:
    m = spec.measure
    names = {r.name for r in rois}
    for key in ("reference_off_roi", "reference_on_roi"):
        value = getattr(m, key)
        if value is not None and value not in names:
            raise where.error(
                ["measure", key],
                f"no ROI is named {value!r} (ROIs: {', '.join(sorted(names)) or 'none'})",
            )
    for key in ("reference_off_frames", "reference_on_frames"):
        fr = getattr(m, key)
        if fr is not None and not (0 <= fr[0] < fr[1] <= cam.frames):
            raise where.error(
                ["measure", key],
                f"must be [A, B) with 0 <= A < B <= frames ({cam.frames}), got {fr}",
            )
    if m.start_frame >= cam.frames:
        raise where.error(
            ["measure", "start_frame"], f"must be < frames ({cam.frames}), got {m.start_frame}"
        )
