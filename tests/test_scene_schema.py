"""The scene declaration (``flickervideo.scene.spec``) and the JSON Schema written from it.

Where the expected values come from:

- the structure of the JSON Schema: JSON Schema draft 2020-12 (``type``, ``properties``,
  ``required``, ``additionalProperties``, ``items``, ``minItems``, ``maxItems``, ``enum``,
  ``const``, ``anyOf``, ``oneOf``, ``$ref``, ``minimum``, ``exclusiveMinimum``, ``maximum``,
  ``exclusiveMaximum``, ``minLength``, ``maxLength``, ``pattern``, ``allOf``, ``not``) and the
  scene keys of the README (camera requires
  width, height, fps and frames; every section is closed, ``additionalProperties: false``);
- the light kinds: ``flickervideo.light.registry.KINDS``, and each kind's parameters read here
  from the model's dataclass fields with :mod:`dataclasses` (required = no default);
- validation against the schema: the ``jsonschema`` package's Draft 2020-12 validator, an
  implementation independent of pydantic, which wrote the schema;
- the messages of the declaration's value types: the forms ``STYLE.md`` item 7 and
  ``scene.load`` document.
"""

from __future__ import annotations

import dataclasses
import json
import re
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml
from _cli import run_cli
from pydantic import ValidationError

from flickervideo.config.messages import validation_message
from flickervideo.config.yaml import Where
from flickervideo.errors import SceneError
from flickervideo.light.registry import KINDS
from flickervideo.scene import SceneFile, json_schema, scene_from_dict
from flickervideo.scene.sources import SOURCE_MODELS, source_keys

SHIPPED = sorted(
    Path(str(p)) for p in (resources.files("flickervideo") / "scenes").iterdir()
    if str(p).endswith(".yaml")
)  # fmt: skip
CAMERA = {"width": 64, "height": 48, "fps": 30, "frames": 10, "exposure_ms": 5}
_KNOWN = {
    "$schema", "$id", "$defs", "$ref", "title", "description", "default",
    "type", "properties", "required", "additionalProperties", "items", "minItems", "maxItems",
    "enum", "const", "anyOf", "oneOf", "minimum", "exclusiveMinimum", "maximum",
    "exclusiveMaximum", "minLength", "maxLength", "pattern", "allOf", "not", "if", "then", "else",
}  # fmt: skip


def _keywords(schema: Any, out: set[str]) -> set[str]:
    if isinstance(schema, dict):
        for k, v in schema.items():
            out.add(k)
            if k in ("properties", "$defs"):
                for sub in v.values():
                    _keywords(sub, out)
            elif k in ("items", "additionalProperties", "not", "if", "then", "else"):
                _keywords(v, out)
            elif k in ("anyOf", "oneOf", "allOf"):
                for sub in v:
                    _keywords(sub, out)
    return out


def _yaml(path: Path) -> Any:
    return yaml.safe_load(path.read_text(encoding="utf-8"))


VALIDATOR = jsonschema.Draft202012Validator(json_schema())


# -- structure of the JSON Schema --------------------------------------------------------------


def test_schema_is_a_valid_draft_2020_12_schema_with_only_standard_keywords():
    jsonschema.Draft202012Validator.check_schema(json_schema())
    used = _keywords(json_schema(), set())
    assert used <= _KNOWN, used - _KNOWN  # no pydantic or OpenAPI leftovers


def test_schema_top_level():
    s = json_schema()
    assert s["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert s["type"] == "object"
    assert s["required"] == ["camera"]
    assert s["additionalProperties"] is False
    assert set(s["properties"]) == {
        "name", "description", "seed", "camera", "optics", "sensor", "hdr", "background",
        "lights", "rois", "measure", "output",
    }  # fmt: skip


def test_schema_camera():
    cam = json_schema()["properties"]["camera"]
    assert cam["type"] == "object" and cam["additionalProperties"] is False
    # exposure_ms is optional: an hdr section's first exposure replaces it
    assert cam["required"] == ["width", "height", "fps", "frames"]
    p = cam["properties"]
    assert p["width"]["type"] == "integer" and p["width"]["minimum"] == 1
    assert p["fps"]["type"] == "number" and p["fps"]["exclusiveMinimum"] == 0
    assert p["line_time_us"]["minimum"] == 0 and "default" not in p["line_time_us"]
    assert p["line_time_us"]["type"] == ["number", "null"]  # null: derived from fps
    assert p["vblank_rows"]["default"] == 45


def _objects(schema: Any, path: str = "#"):
    if isinstance(schema, dict):
        if "object" in (
            schema.get("type") if isinstance(schema.get("type"), list) else [schema.get("type")]
        ):
            yield path, schema
        for k, v in schema.items():
            if isinstance(v, dict):
                if k in ("properties", "$defs"):
                    for name, sub in v.items():
                        yield from _objects(sub, f"{path}/{k}/{name}")
                else:
                    yield from _objects(v, f"{path}/{k}")
            elif isinstance(v, list):
                for i, sub in enumerate(v):
                    yield from _objects(sub, f"{path}/{k}/{i}")


def test_every_object_of_the_schema_is_closed():
    objs = list(_objects(json_schema()))
    # the scene, camera, optics, background, a light, its circle, an ROI, measure, output,
    # output.display, output.video; sensor, sensor.filters, sensor.adc, hdr, an hdr exposure,
    # hdr.merge; the paper sensor model and its noise; the mapping forms of the spectral specs
    # (background and light spectrum: 3 each, cct_k, peak_nm + fwhm_nm, csv; sensor qe and 8
    # filters: csv); one per light kind
    assert len(objs) == 11 + 6 + 2 + 2 * 3 + 1 + 8 + len(KINDS)
    for path, obj in objs:
        assert obj.get("additionalProperties") is False, path


def test_schema_lights_need_exactly_one_shape():
    light = json_schema()["properties"]["lights"]["items"]
    assert light["required"] == ["name", "source"]
    assert light["oneOf"] == [  # given and not null: a null shape is a shape left out
        {"required": [k], "properties": {k: {"not": {"type": "null"}}}}
        for k in ("rect", "circle", "polygon")
    ]
    assert light["properties"]["rect"]["minItems"] == light["properties"]["rect"]["maxItems"] == 4
    assert light["properties"]["source"] == {"$ref": "#/$defs/source"} | (
        {"description": light["properties"]["source"]["description"]}
    )


def test_schema_sources_follow_the_light_models():
    kinds = json_schema()["$defs"]["source"]["oneOf"]
    assert [k["properties"]["kind"] for k in kinds] == [
        {"const": n, "type": "string"} for n in KINDS
    ]
    for entry, (name, cls) in zip(kinds, KINDS.items(), strict=True):
        fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
        assert set(entry["properties"]) - {"kind", "csv"} == set(fields), name
        required = {
            n
            for n, f in fields.items()
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        }
        if name == "tabulated":  # samples may come from a csv file instead
            required -= {"time_s", "level"}
            assert "csv" in entry["properties"]
        assert set(entry["required"]) == {"kind"} | required, name
    pwm = kinds[list(KINDS).index("pwm")]
    assert pwm["required"] == ["kind", "frequency_hz", "duty_cycle"]
    assert pwm["properties"]["edge"]["enum"] == ["step", "linear", "rc"]


def test_schema_defaults_are_what_the_loader_fills_in():
    """Every ``default`` in the JSON Schema is the value a minimal scene resolves to."""
    schema = json_schema()
    resolved = scene_from_dict({"camera": dict(CAMERA)}).resolved
    physical_only = {".optics.f_number", ".optics.transmittance"}  # the camera equation's

    def walk(sch, res, path):
        checked = 0
        for name, sub in sch.get("properties", {}).items():
            if f"{path}.{name}" in physical_only and "sensor" not in resolved:
                assert name not in res, f"{path}.{name} recorded without a sensor"
                continue
            if "default" in sub:
                assert res[name] == sub["default"], f"{path}.{name}"
                checked += 1
            if "properties" in sub and isinstance(res.get(name), dict):
                checked += walk(sub, res[name], f"{path}.{name}")
        return checked

    # seed; camera vblank_rows, start_ms; optics blur (f_number and transmittance apply only
    # with a sensor); lights; measure start_frame, threshold, delta; output formats,
    # compression, display white, transfer, tonemap and middle, video crf and preset (no sensor
    # section: the arbitrary-unit scene)
    assert walk(schema, resolved, "") == 16


# -- the shipped scenes against the schema -------------------------------------------------------


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_scenes_satisfy_the_schema(path):
    VALIDATOR.validate(_yaml(path))


def _bad_scenes() -> list[tuple[str, dict[str, Any]]]:
    light = {"name": "a", "rect": [1, 1, 4, 4], "source": {"kind": "constant", "level": 1}}
    return [
        ("unknown top-level key", {"camera": CAMERA, "ligths": []}),
        ("unknown camera key", {"camera": {**CAMERA, "fsp": 30}}),
        ("missing fps", {"camera": {k: v for k, v in CAMERA.items() if k != "fps"}}),
        ("two shapes", {"camera": CAMERA, "lights": [{**light, "circle": {"center": [1, 1],
                                                                          "radius": 1}}]}),
        ("no shape", {"camera": CAMERA, "lights": [{k: v for k, v in light.items()
                                                    if k != "rect"}]}),
        ("unknown source parameter", {"camera": CAMERA, "lights": [{**light, "source": {
            "kind": "pwm", "frequency_hz": 1, "duty_cycle": 0.5, "duty_cycel": 0.5}}]}),
        ("unknown kind", {"camera": CAMERA, "lights": [{**light, "source": {"kind": "pwn"}}]}),
        ("fps 0", {"camera": {**CAMERA, "fps": 0}}),
        ("fractional width", {"camera": {**CAMERA, "width": 6.5}}),
        ("format", {"camera": CAMERA, "output": {"formats": ["gif"]}}),
    ]  # fmt: skip


@pytest.mark.parametrize(("what", "scene"), _bad_scenes(), ids=[w for w, _ in _bad_scenes()])
def test_schema_rejects_what_the_loader_rejects(what, scene):
    assert list(VALIDATOR.iter_errors(scene)), what
    with pytest.raises(SceneError):
        scene_from_dict(scene)


def test_jsonschema_rejects_an_unknown_key():
    with pytest.raises(jsonschema.ValidationError, match="fsp"):
        jsonschema.validate({"camera": {**CAMERA, "fsp": 30}}, json_schema())


@pytest.mark.parametrize("section", ["optics", "sensor", "background", "measure", "output"])
def test_a_null_section_is_every_default_in_loader_and_schema(section):
    data = {"camera": CAMERA, section: None}
    assert not list(VALIDATOR.iter_errors(data))
    s = scene_from_dict(data)
    assert s.physical == (section == "sensor")


def test_cli_schema_prints_the_json_schema():
    rc, out, err = run_cli(["schema"])
    assert rc == 0 and err == ""
    printed = json.loads(out)
    assert printed == json_schema()
    assert printed["properties"]["camera"]["required"] == ["width", "height", "fps", "frames"]
    assert printed["properties"]["camera"]["additionalProperties"] is False


# -- the value types and their messages ---------------------------------------------------------


def _error(data: dict[str, Any]) -> str:
    try:
        SceneFile.model_validate(data)
    except ValidationError as exc:
        return str(validation_message(exc, Where("f.yaml", data)))
    raise AssertionError("accepted")


@pytest.mark.parametrize(
    ("camera", "key", "want"),
    [
        ({"width": 64.0}, "width", 64),  # an integral float is an integer
        ({"fps": 30}, "fps", 30.0),
        ({"line_time_us": None}, "line_time_us", None),
        ({"vblank_rows": 10.0}, "vblank_rows", 10),
    ],
)
def test_values_accepted(camera, key, want):
    got = getattr(SceneFile.model_validate({"camera": {**CAMERA, **camera}}).camera, key)
    assert got == want and type(got) is type(want)


def _cam(**kw: Any) -> dict[str, Any]:
    return {"camera": {**CAMERA, **kw}}


def _with(**kw: Any) -> dict[str, Any]:
    return {"camera": CAMERA, **kw}


def _bg_source(**source: Any) -> dict[str, Any]:
    return _with(background={"source": source})


_LIGHT = {"name": "a", "rect": [1, 1, 2, 2], "source": {"kind": "constant", "level": 1}}


@pytest.mark.parametrize(
    ("data", "pattern"),
    [
        (_cam(width=1.5), r"^f\.yaml: camera\.width: must be an integer, got a number 1\.5$"),
        (_cam(width=True), r"must be an integer, got a boolean True"),
        (_cam(fps=[1]), r"camera\.fps: must be a number, got a list \[1\]"),
        (_cam(fps=0), r"camera\.fps: must be > 0, got 0$"),
        (_cam(fps=float("inf")), r"must be a finite number, got inf"),
        (_cam(fps=10**400), r"camera\.fps: must be a finite number, got an integer of 401 digits"),
        (_with(seed=-1), r"seed: must be >= 0, got -1"),
        (_with(output={"video": {"crf": 52}}), r"output\.video\.crf: must be in \[0, 51\], got 52"),
        (_with(optics={"transmittance": 1.5}), r"must be in \(0, 1\], got 1\.5"),
        (_with(name=""), r"name: must be a non-empty string, got a string ''"),
        (_with(output={"compression": "zipp"}), r"'zipp' is invalid.*did you mean 'zip'\?"),
        (
            _with(lights=[{**_LIGHT, "roi": "yes"}]),
            r"lights\[0\]\.roi: must be true or false, got 'yes'",
        ),
        (
            _with(lights=[{**_LIGHT, "rect": [1, 1, 2, 2, 3]}]),
            r"lights\[0\]\.rect: must hold at most 4 items, got 5",
        ),
        (
            _with(output={"display": {"white": "automatic"}}),
            r"display\.white: must be a number, got a string 'automatic'",
        ),
        (
            _with(measure={"reference_off_frames": [1, "x"]}),
            r"reference_off_frames\[1\]: must be an integer, got a string",
        ),
        (_cam(fsp=3), r"camera\.fsp: unknown key; did you mean 'fps'\?"),
        (
            {"camera": {k: v for k, v in CAMERA.items() if k != "fps"}},
            r"camera\.fps: is required$",
        ),
        (
            _with(background={"source": "pwm"}),
            r"background\.source: must be a mapping with a 'kind' key, got a string 'pwm'",
        ),
        (
            _bg_source(kind="pwm", frequency_hz=1),
            r"background\.source\.duty_cycle: is required for a 'pwm' source",
        ),
        (
            _bg_source(kind="pwm", frequency_hz=1, duty_cycle=0.5, dutycycle=1),
            r"background\.source\.dutycycle: unknown parameter of a 'pwm' source; did you mean "
            r"'duty_cycle'\?",
        ),
        (
            _bg_source(kind="sum", lights=[{"kind": "constant"}]),
            r"background\.source\.lights\[0\]\.level: is required for a 'constant' source",
        ),
    ],
)
def test_values_refused(data, pattern):
    assert re.search(pattern, _error(data)), _error(data)


def test_optional_sections_are_filled_with_their_defaults():
    v = SceneFile.model_validate({"camera": dict(CAMERA)})
    assert v.optics.model_dump() == {"blur_sigma_px": 0.0, "f_number": 2.0, "transmittance": 0.9}
    assert v.output.display.model_dump() == {
        "white": "auto",
        "transfer": "srgb",
        "tonemap": "reinhard",
        "middle": "auto",
    }
    assert v.measure.start_frame == 0
    assert v.lights == [] and v.rois is None and v.sensor is None


def test_source_keys_follow_the_constructors():
    for kind, cls in KINDS.items():
        init = [f.name for f in dataclasses.fields(cls) if f.init]  # type: ignore[arg-type]
        extra = ["csv"] if kind == "tabulated" else []
        assert list(source_keys(kind)) == ["kind", *init, *extra], kind
    assert SOURCE_MODELS["schedule"].model_fields["lights"].is_required()
    assert not SOURCE_MODELS["schedule"].model_fields["change_times_s"].is_required()
