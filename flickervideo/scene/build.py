"""A validated scene file made into a :class:`~flickervideo.scene.model.Scene`.

Exports :func:`build_scene`. After the declaration has checked every value
(:mod:`~flickervideo.scene.spec`), this checks what the values mean together, in this order:
physical keys need a sensor; the camera's timing fits a frame period; the sensor's CFA, curves,
ADC and pixels; HDR exposures listed most exposed first; the background and the lights (their
models, shapes inside the frame); the ROIs (inside the frame, unique); the measurement
references. Each refusal names its key path, and the file's line. The scene it returns holds the
file resolved: the derived values written out (line time, first exposure, background level,
each light's full parameters, the default ROIs), so that building it again gives the same scene.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import FlickerVideoError, InputError, ParameterError
from ..geometry import shape_from_dict
from ..isp.merge import check_merge
from ..light.base import Light
from ..light.constant import Constant
from ..light.registry import from_dict
from ..metrics.roi import ROI
from ..sensor.adc import ADC
from ..sensor.cfa import CFA
from ..sensor.hdr import exposure_offsets
from ..sensor.pixel import PixelParams
from .fields import Section
from .model import Background, Camera, LightPatch, Scene, Sensor
from .rois import background_roi, inner_roi
from .sources import SOURCE_MODELS
from .spec import HDRSpec, LightSpec, RoiSpec, SceneFile
from .yaml_source import Key, Where

__all__ = ["build_scene"]

_PHOTOMETRIC_KEYS = ("luminance_cd_m2", "radiance_w_sr_m2", "spectrum")
_SHAPES = ("rect", "circle", "polygon")


def _parts(param: str) -> list[Key]:
    """``"lights[1].duty_cycle"`` as ``["lights", 1, "duty_cycle"]``."""
    out: list[Key] = []
    for name in param.split("."):
        head, *indices = name.split("[")
        out.append(head)
        out.extend(int(i.rstrip("]")) for i in indices)
    return out


def _blame(where: Where, parts: list[Key], exc: FlickerVideoError) -> Exception:
    """``exc`` of the object at ``parts``, placed at its parameter's key when it names one."""
    if exc.param is None:
        return where.error(parts, str(exc))
    return where.error(parts + _parts(exc.param), exc.detail)


def _given(section: Section, key: str) -> bool:
    return key in section.model_fields_set


def build_scene(
    spec: SceneFile, where: Where, *, base: Path, default_name: str, path: Path | None
) -> Scene:
    """Build the scene a validated file describes (see the module docstring for the checks)."""
    physical = spec.sensor is not None
    if not physical:
        _refuse_physical_keys(spec, where)
    camera = _camera(spec, where)
    sensor = _sensor(spec, where, base) if physical else None
    if spec.hdr is not None:
        _check_hdr_order(spec.hdr, where)
    background = _background(spec, where, base, camera, physical)
    lights = _lights(spec, where, base, camera, physical)
    rois = _rois(spec, where, camera, lights)
    _check_measure(spec, where, camera, rois)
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
        base=base,
        path=path,
    )


def _source_spec(light: Light) -> Any:
    """A light's full parameters as the source declaration (what the resolved file records)."""
    d = light.to_dict()
    return SOURCE_MODELS[d["kind"]].model_validate({k: v for k, v in d.items() if v is not None})


def _refuse_physical_keys(spec: SceneFile, where: Where) -> None:
    """Without a sensor, physical keys would be silently ignored: refuse them by name."""
    if spec.hdr is not None:
        raise where.error(["hdr"], "needs a sensor section (HDR exposures are merged in DN)")
    for key in ("f_number", "transmittance"):
        if _given(spec.optics, key):
            raise where.error(
                ["optics", key],
                "applies only to a scene with a sensor section (the camera equation, "
                "physical units); remove it or add sensor:",
            )
    places: list[tuple[list[Key], Section]] = [(["background"], spec.background)]
    places += [(["lights", i], e) for i, e in enumerate(spec.lights)]
    for parts, entry in places:
        for key in _PHOTOMETRIC_KEYS:
            if getattr(entry, key) is not None:
                raise where.error(
                    [*parts, key],
                    "applies only to a scene with a sensor section (physical units); remove it "
                    "or add sensor:",
                )


def _camera(spec: SceneFile, where: Where) -> Camera:
    c, hdr = spec.camera, spec.hdr
    line_time = c.line_time_us
    if line_time is None:
        line_time = 1e6 / (c.fps * (c.height + c.vblank_rows))
    if hdr is not None:
        exposures = tuple(e.exposure_ms for e in hdr.exposures)
        if c.exposure_ms is not None and c.exposure_ms != exposures[0]:
            raise where.error(
                ["camera", "exposure_ms"],
                f"{c.exposure_ms:g} ms differs from the first HDR exposure ({exposures[0]:g} "
                "ms); the HDR exposures replace it: remove camera.exposure_ms or make them equal",
            )
        offsets = _hdr_offsets(hdr, exposures, where)
    elif c.exposure_ms is None:
        raise where.error(["camera", "exposure_ms"], "is required (or give an hdr section)")
    else:
        exposures, offsets = (c.exposure_ms,), (0.0,)
    cam = Camera(
        width=c.width,
        height=c.height,
        fps=c.fps,
        frames=c.frames,
        exposure_ms=exposures[0],
        line_time_us=float(line_time),
        start_ms=c.start_ms,
        vblank_rows=c.vblank_rows,
        exposures_ms=exposures,
        offsets_ms=offsets,
    )
    try:  # the timing stage checks that each exposure and the readout fit a frame period
        timing = cam.timing()
    except ParameterError as exc:
        if hdr is None:
            raise where.error(["camera", "exposure_ms"], exc.detail) from None
        i = _parts(exc.param or "exposures_s[0]")[1]
        raise where.error(["hdr", "exposures", i], exc.detail, line=["hdr", "exposures"]) from None
    try:
        timing.check_readout(cam.height)
    except ParameterError as exc:
        raise where.error(["camera", "line_time_us"], exc.detail) from None
    return cam


def _hdr_offsets(hdr: HDRSpec, exposures: tuple[float, ...], where: Where) -> tuple[float, ...]:
    """The start of each HDR exposure in the row's time, ms; refused where it cannot be."""
    n, given = len(exposures), hdr.offsets_ms
    parts: list[Key] = ["hdr", "offsets_ms"] if given is not None else ["hdr", "timing"]
    if hdr.timing == "explicit" and given is None:
        raise where.error(
            ["hdr", "offsets_ms"],
            f"timing 'explicit' needs offsets_ms: the start of each exposure in the row's time, "
            f"ms, one per exposure ({n})",
            line=parts,
        )
    if hdr.timing == "explicit" and given is not None and len(given) != n:
        raise where.error(
            ["hdr", "offsets_ms"], f"must hold one offset per exposure ({n}), got {len(given)}"
        )
    if hdr.timing != "explicit" and given is not None:
        raise where.error(
            ["hdr", "offsets_ms"], f"applies to timing 'explicit' only, not {hdr.timing!r}"
        )
    try:
        offs = exposure_offsets(
            [e / 1000.0 for e in exposures],
            timing=hdr.timing,
            gap_s=hdr.gap_us * 1e-6,
            offsets_s=None if given is None else [o / 1000.0 for o in given],
        )
    except ParameterError as exc:
        raise where.error(["hdr"], str(exc)) from None
    return tuple(1000.0 * o for o in offs)


def _check_hdr_order(hdr: HDRSpec, where: Where) -> None:
    """The merge is chained from the most to the least exposed (exposure x sensitivity)."""
    sizes = [e.exposure_ms * e.sensitivity for e in hdr.exposures]
    for i in range(1, len(sizes)):
        if sizes[i] > sizes[i - 1]:
            raise where.error(
                ["hdr", "exposures", i],
                f"exposure x sensitivity {sizes[i]:g} ms exceeds the previous exposure's "
                f"{sizes[i - 1]:g} ms: list the exposures longest first",
            )
    try:
        check_merge(hdr.merge.start, hdr.merge.end)
    except ParameterError as exc:
        raise where.error(["hdr", "merge"], str(exc)) from None


def _sensor(spec: SceneFile, where: Where, base: Path) -> Sensor:
    from ..spectral import filter_transmittance, quantum_efficiency  # heavy: colour-science

    s = spec.sensor
    assert s is not None

    def at(*keys: Key) -> list[Key]:
        return ["sensor", *keys]

    try:
        cfa = CFA(s.cfa)
    except ParameterError as exc:
        raise where.error(at("cfa"), str(exc)) from None
    try:
        qe = quantum_efficiency(s.qe, base=base)
    except (ParameterError, InputError) as exc:
        raise where.error(at("qe"), str(exc)) from None
    curves = s.filters.curves()
    for kind in curves:
        if kind not in cfa.kinds:
            raise where.error(
                at("filters", kind),
                f"the CFA {cfa.pattern} has no {kind} sites (its kinds: {', '.join(cfa.kinds)})",
            )
    filters = {}
    for kind in cfa.kinds:
        try:
            filters[kind] = filter_transmittance(kind, curve=curves.get(kind), base=base)
        except (ParameterError, InputError) as exc:
            raise where.error(at("filters", kind), str(exc)) from None
    a = s.adc
    try:
        knees = None if a.companding is None else tuple(tuple(k) for k in a.companding)
        adc = ADC(a.bits, a.gain_e_per_dn, black_level_dn=a.black_level_dn, companding=knees)  # type: ignore[arg-type]
    except ParameterError as exc:
        raise where.error(at("adc"), str(exc)) from None
    # the declaration has checked every value; a pixel the chain still refuses is blamed on the
    # exposure's own full well if it has one, else on the sensor section
    hdr = spec.hdr
    own_wells = [None] if hdr is None else [e.full_well_e for e in hdr.exposures]
    pixels = []
    for i, own in enumerate(own_wells):
        try:
            pixels.append(
                PixelParams(
                    own or s.full_well_e,
                    read_noise_e=s.read_noise_e,
                    dark_current_e_per_s=s.dark_current_e_per_s,
                    temperature_c=s.temperature_c,
                    dark_doubling_c=s.dark_doubling_c,
                    prnu=s.prnu,
                    dsnu_e=s.dsnu_e,
                    row_noise_e=s.row_noise_e,
                    noise=s.noise,
                    adc=adc,
                )
            )
        except ParameterError as exc:
            parts: list[Key] = ["sensor"] if own is None else ["hdr", "exposures", i, "full_well_e"]
            raise where.error(parts, str(exc)) from None
    return Sensor(
        cfa=cfa,
        pixel_pitch_um=s.pixel_pitch_um,
        qe=qe,
        filters=filters,
        pixels=tuple(pixels),
        seed=spec.seed if s.seed is None else s.seed,
    )


def _spd(entry: Any, parts: list[Key], where: Where, base: Path, needed: bool) -> Any:
    """The entry's spectral radiance at level 1, W/(sr m^2 nm), on the common grid."""
    from ..spectral import normalise, spectrum  # heavy: colour-science

    lum, rad = entry.luminance_cd_m2, entry.radiance_w_sr_m2
    if lum is not None and rad is not None:
        raise where.error(parts, "give luminance_cd_m2 or radiance_w_sr_m2, not both", line=parts)
    if lum is None and rad is None:
        if not needed:
            return None
        raise where.error(
            parts,
            "needs luminance_cd_m2 (or radiance_w_sr_m2): the scene has a sensor section, so its "
            "light needs physical units",
            line=parts,
        )
    try:
        return normalise(
            spectrum(entry.spectrum or "D65", base=base),
            luminance_cd_m2=lum,
            radiance_w_sr_m2=rad,
        )
    except (ParameterError, InputError) as exc:
        raise where.error([*parts, "spectrum"], str(exc)) from None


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
            image, encoding = read_image_linear(
                base / b.image, encoding=b.image_encoding, shape=(cam.height, cam.width)
            )
        except FlickerVideoError as exc:
            raise where.error(["background", "image"], str(exc)) from None
    spd = None
    if physical:
        lit = level > 0 and source.maximum() > 0
        spd = _spd(b, ["background"], where, base, needed=lit)
    return Background(
        level=float(level),
        source=source,
        image=image,
        image_path=b.image,
        image_encoding=encoding,
        spd=spd,
    )


def _shape(entry: LightSpec, parts: list[Key], where: Where) -> Any:
    given = [k for k in _SHAPES if getattr(entry, k) is not None]
    if len(given) != 1:
        which = ", ".join(given) if given else "none"
        raise where.error(
            parts, f"needs exactly one shape: rect, circle or polygon (got {which})", line=parts
        )
    kind = given[0]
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
        spd = _spd(e, parts, where, base, needed=True) if physical else None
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
