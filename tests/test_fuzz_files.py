"""Fuzzed scene and sweep files: every mutant is refused with one named line, or works.

Where the cases come from: the shipped scenes (``flickervideo/scenes/*.yaml``) and the sweep
engine's input form (the old sweep files, ``tests/_old_sweeps.py``), mutated by hypothesis
(``derandomize=True``: the same mutants on every run). A mutation replaces a value with a
hostile one (an integer of 400 digits, NaN, inf, negative numbers, strings with control
characters or lone surrogates, nulls, lists, mappings, nesting 1000 deep, long and non-ASCII
text), drops a key or adds one. Each mutant is written out as YAML and read back by the loader,
as a user's file is.

What is asserted (the one-line errors of ``docs/design.md``, "Safety"):

- the loader raises a :class:`~flickervideo.errors.FlickerVideoError` whose message is one line
  of at most 300 characters besides the file's path, quoting no long value whole, or it loads;
- a scene that loads renders two frames (frames 0 and 1 of the scene cut to two frames);
- the loader and the published JSON Schema agree (checked by ``jsonschema``, an implementation
  independent of pydantic, which wrote the schema): the schema accepts a mutant exactly when the
  declaration does, so a mutant the loader accepts is valid, and a valid mutant loads or fails
  on a rule the schema cannot state (:func:`_declared` lists them, with the reason).
"""

from __future__ import annotations

import copy
import math
import re
import shutil
import tempfile
from collections.abc import Iterator
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml
from _old_sweeps import OLD
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from flickervideo.config.fields import Section
from flickervideo.config.yaml import read_yaml
from flickervideo.errors import FlickerVideoError
from flickervideo.render import iter_frames, plan_render
from flickervideo.scene import SceneFile, json_schema, load_scene
from flickervideo.scene.load import with_frames
from flickervideo.sweep.load import load_sweep, sweep_schema
from flickervideo.sweep.spec import SweepFile

PACKAGE = Path(str(resources.files("flickervideo")))
SCENES = {p.stem: yaml.safe_load(p.read_text("utf-8")) for p in (PACKAGE / "scenes").glob("*.yaml")}
#: The engine's input form (the old sweep files, read internally by the fast path and the study);
#: the shipped sweeps are campaign files now, whose loader is the campaign's (test_campaign.py).
SWEEPS = {name: dict(copy.deepcopy(doc), name=name) for name, doc in OLD.items()}
SCENE_SCHEMA = jsonschema.Draft202012Validator(json_schema())
SWEEP_SCHEMA = jsonschema.Draft202012Validator(sweep_schema())


class Deep:
    """A list nested ``n`` deep, written into the YAML text as ``[[...1]]`` by :func:`_write`.

    The document holds a placeholder (hypothesis prints it, PyYAML dumps it, neither recursing
    1000 deep); the loader reads the real nesting.
    """

    def __init__(self, n: int):
        self.n = n

    def __repr__(self) -> str:
        return f"Deep({self.n})"

    def make(self) -> str:
        return f"DEEP_{self.n}_DEEP"


HOSTILE: list[Any] = [
    10**400, -(10**400), 2**63, 2**53, -1, 0, 1, 3, 1000000, -0.5, 0.5, 1e308, -1e308, 1e-300,
    math.nan, math.inf, -math.inf, True, None, "", "x", "auto", "\ud800", "a\x00b", "a\x1bb",
    "../../x", "/tmp/x", ".", "x" * 300, "été 中文 🚦", [], [1, 2], [None], ["a", 1], {},
    {"a": 1}, {"kind": "pwm"}, Deep(5), Deep(1000),
]  # fmt: skip
KEYS = ["name", "kind", "frequency_hz", "csv", "image", "x", "width", "level", "zzz", "é"]

#: One mutation: where (a key path), what ("replace", "drop", "add" a key or an item, "scale" a
#: number), the key added (the factor of "scale") and the value.
Edit = tuple[tuple[Any, ...], str, Any, Any]


def _paths(node: Any, here: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    """Every key path of ``node`` (``()`` itself), at most 8 deep (not into a Deep value)."""
    yield here
    if len(here) >= 8:
        return
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, (*here, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, (*here, i))


def _parent(doc: Any, path: tuple[Any, ...]) -> Any:
    for k in path[:-1]:
        doc = doc[k]
    return doc


def _apply(doc: Any, edit: Edit) -> None:
    path, action, key, value = edit
    value = value.make() if isinstance(value, Deep) else copy.deepcopy(value)
    parent = _parent(doc, path)
    if action == "scale":  # a plausible edit: a number halved or doubled, not a hostile one
        old = parent[path[-1]]
        if isinstance(old, int | float) and not isinstance(old, bool):
            parent[path[-1]] = type(old)(old * key)
    elif action == "replace":
        parent[path[-1]] = value
    elif action == "drop":
        del parent[path[-1]]
    elif isinstance(parent, dict):
        parent[key] = value
    else:
        parent.append(value)


def mutant(docs: dict[str, Any], name: str, edits: list[Edit]) -> Any:
    """The document ``name`` of ``docs`` with ``edits`` applied."""
    doc = copy.deepcopy(docs[name])
    for edit in edits:
        _apply(doc, edit)
    return doc


@st.composite
def _mutants(draw: st.DrawFn, docs: dict[str, Any]) -> tuple[str, list[Edit]]:
    """A shipped document's name and 1-3 edits (hypothesis shows these, short, on a failure)."""
    name = draw(st.sampled_from(sorted(docs)))
    doc = copy.deepcopy(docs[name])
    edits: list[Edit] = []
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        path = draw(st.sampled_from(paths))
        action = draw(st.sampled_from(["replace", "replace", "drop", "add", "scale"]))
        value = draw(
            st.one_of(st.sampled_from(HOSTILE), st.integers(), st.floats(), st.text(max_size=4))
        )
        key = draw(st.sampled_from([2, 3] if action == "scale" else KEYS))
        edit = (path, action, key, value)
        _apply(doc, edit)
        edits.append(edit)
    return name, edits


@pytest.fixture(scope="module")
def folder() -> Iterator[Path]:
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copy(PACKAGE / "scenes" / "street.png", tmp)  # the image banding_ac50 names
        yield Path(tmp)


def _write(folder: Path, stem: str, doc: Any) -> Path:
    path = folder / f"{stem}.yaml"
    text = yaml.safe_dump(doc, allow_unicode=False, width=10**6)
    text = re.sub(r"DEEP_(\d+)_DEEP", lambda m: "[" * int(m[1]) + "1" + "]" * int(m[1]), text)
    path.write_text(text, encoding="utf-8")
    return path


def _check_error(exc: FlickerVideoError, path: Path, doc: Any) -> None:
    message = str(exc)
    assert "\n" not in message and "\r" not in message, message
    assert len(message.replace(str(path), "")) <= 300, message
    for p in _paths(doc):
        value = _parent([doc], (0, *p))[p[-1]] if p else doc
        if isinstance(value, str) and len(value) > 80:
            assert value not in message, message  # a long value is cut, never quoted whole


def _declared(path: Path, model: type[Section], what: str) -> tuple[Any, bool]:
    """The mutant as the loader reads it, and whether the declaration alone accepts it.

    The declaration (``SceneFile``, ``SweepFile``: types, bounds, required and unknown keys,
    one shape, one form) is what the schema is written from. What the loader checks after it
    is what the schema cannot state: values against each other and against the camera (shapes
    and ROIs inside the frame, timing within a frame period, HDR order, memory and time
    limits), the light models' own ranges (a duty cycle with its edge), names looked up in a
    library (SPDs, metrics), parameter paths of a sweep's axes, and the files named (CSV,
    images), which must exist and be well formed.
    """
    try:
        data, _ = read_yaml(path, what=what)
    except FlickerVideoError:
        return None, False
    try:
        model.model_validate(data)
    except ValidationError:
        return data, False
    return data, True


def _render_two_frames(scene: Any) -> None:
    cam = scene.camera
    if cam.width * cam.height > 1920 * 1080:
        return  # large frames: rendering them is the memory check's business (scene/limits.py)
    frames = list(iter_frames(plan_render(with_frames(scene, 2)), [0, 1]))
    assert [f.k for f in frames] == [0, 1]
    for f in frames:
        for plane in f.channels.values():
            assert plane.shape[:2] == (cam.height, cam.width)


_SETTINGS = dict(  # bounded: the whole file runs in about 40 s
    max_examples=60,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@settings(**_SETTINGS)
@given(_mutants(SCENES))
# found on a bare machine: a light without a shape passed the declaration, not the schema
@example(case=("traffic_light_rggb", [(("lights", 1, "circle"), "drop", "name", 0)]))
def test_fuzzed_scenes_are_refused_by_name_or_render(folder, case):
    stem, edits = case
    doc = mutant(SCENES, stem, edits)
    path = _write(folder, stem, doc)
    data, declared = _declared(path, SceneFile, "scene")
    if data is not None:
        valid = SCENE_SCHEMA.is_valid(data)
        assert valid == declared, (
            f"schema {valid}, declaration {declared}: {_why(SCENE_SCHEMA, data)}"
        )
    try:
        scene = load_scene(path)
    except FlickerVideoError as exc:
        _check_error(exc, path, doc)
        return
    assert declared  # the loader accepts only what the declaration (and so the schema) does
    _render_two_frames(scene)


@settings(**_SETTINGS | {"max_examples": 50})
@given(_mutants(SWEEPS))
def test_fuzzed_sweeps_are_refused_by_name_or_load(folder, case):
    stem, edits = case
    doc = mutant(SWEEPS, stem, edits)
    path = _write(folder, stem, doc)
    data, declared = _declared(path, SweepFile, "sweep")
    if data is not None:
        valid = SWEEP_SCHEMA.is_valid(data)
        assert valid == declared, (
            f"schema {valid}, declaration {declared}: {_why(SWEEP_SCHEMA, data)}"
        )
    try:
        load_sweep(path)
    except FlickerVideoError as exc:
        _check_error(exc, path, doc)
        return
    assert declared


def _why(validator: Any, data: Any) -> str:
    errors = list(validator.iter_errors(data))
    return "; ".join(f"{list(e.absolute_path)}: {e.message[:200]}" for e in errors[:3]) or "valid"
