"""Load a dataset file: YAML with the line of every key, validated like a sweep file.

Exports :func:`load_dataset`, :func:`dataset_from_dict`, :func:`dataset_schema`,
:func:`shipped_dataset` and :data:`SHIPPED`. Errors are one line,
``led_patch.yaml:9: axes['lights[name=led].source.duty_cycle']: 1.5: ... must be in (0, 1)``,
in this order: the declaration's (types, bounds, unknown keys), the scene's (not found, or
refused: its own ``file:line`` message), the metrics', the space's (keys that name nothing in
the scene, values of the wrong kind), then each axis' values, checked one by one by building
the scene with the value put in (every name, every number of a short axis, a long axis' or a
sample's ends: :func:`~flickervideo.sweep.checks.probe_values`), before any render starts.
"""

from __future__ import annotations

import copy
import os
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from .._checks import show
from ..config.fields import safe_name
from ..config.keys import parse_key, set_key
from ..config.messages import validation_message
from ..config.schema import file_schema
from ..config.yaml import Where, check_document, read_yaml
from ..errors import FlickerVideoError, SceneError
from ..metrics import get_metric
from ..scene import Scene, load_scene, scene_from_dict, with_frames
from ..scene.shipped import scene_path, shipped_scene
from ..scene.sources import SCHEMA_DEFS
from ..sweep.checks import probe_values
from ..sweep.load import absolute_metric
from ..sweep.space import AxisError, Space, build_space
from .keys import find_scene_key
from .plan import DatasetPlan, plain
from .spec import DatasetFile

__all__ = ["SHIPPED", "dataset_from_dict", "dataset_schema", "load_dataset", "shipped_dataset"]

#: The folder of the dataset files shipped with the package.
SHIPPED = Path(str(resources.files("flickervideo") / "datasets"))


def shipped_dataset(name: str) -> Path:
    """The shipped dataset file of that name (``led_patch`` or ``led_patch.yaml``)."""
    return SHIPPED / (name if name.endswith(".yaml") else f"{name}.yaml")


def load_dataset(path: str | os.PathLike[str]) -> DatasetPlan:
    """Read and check a dataset file; return its plan.

    A path that is not a file but names a shipped dataset (``led_patch``) loads that one.

    Raises
    ------
    SceneError
        For a file that is not valid (one line: ``file:line: key: message``).
    InputError
        When the file, or the scene it names, cannot be read.
    """
    p = Path(path)
    if not p.is_file() and shipped_dataset(str(path)).is_file():
        p = shipped_dataset(str(path))
    data, where = read_yaml(p, what="dataset")
    if not isinstance(data, dict):
        raise SceneError(f"{p}: a dataset file must be a mapping, got {type(data).__name__}")
    return _plan(data, where, default_name=safe_name(p.stem, fallback="dataset"), base=p.parent)


def dataset_from_dict(
    data: dict[str, Any], *, name: str = "dataset", base: str | os.PathLike[str] = "."
) -> DatasetPlan:
    """Check a dataset given as plain data; ``base``: the folder a scene path is relative to."""
    where = Where(None, data, what="dataset")
    check_document(data, where)
    return _plan(data, where, default_name=safe_name(name, fallback="dataset"), base=Path(base))


def _plan(data: Any, where: Where, *, default_name: str, base: Path) -> DatasetPlan:
    try:
        spec = DatasetFile.model_validate(data)
    except ValidationError as exc:
        raise validation_message(exc, where) from None
    if spec.name is None:
        spec = spec.model_copy(update={"name": default_name})
    scene_data, scene_base, scene_name, scene = _scene(data["scene"], where, base)
    if spec.frames is not None:
        scene = with_frames(scene, spec.frames)
    metrics = []
    for i, m in enumerate(spec.metrics):
        try:
            get_metric(m := absolute_metric(m, base))
        except FlickerVideoError as exc:
            raise where.error(["metrics", i], str(exc)) from None
        metrics.append(m)
    resolved = scene.resolved
    try:
        space = build_space(spec.axes, spec.sample, resolved, resolve=find_scene_key)
    except AxisError as exc:
        raise where.error(list(exc.where), exc.detail) from None
    formats = tuple(spec.formats or scene.output.formats)
    plan = DatasetPlan(
        dataset=spec,
        scene=scene_data,
        scene_base=str(scene_base),
        scene_name=scene_name,
        resolved=resolved,
        space=space,
        formats=tuple(dict.fromkeys(formats)),
        metrics=tuple(metrics),
        seed=scene.seed if spec.seed is None else spec.seed,
    )
    _check_values(plan, where)
    return plan


def _scene(given: Any, where: Where, base: Path) -> tuple[dict[str, Any], Path, str, Scene]:
    """The scene's own data, its folder, its default name and the scene built."""
    if isinstance(given, dict):  # inline, its declaration checked with the file's: its meaning
        data = copy.deepcopy(given)
        try:
            return data, base, "scene", scene_from_dict(copy.deepcopy(given), base=base)
        except SceneError as exc:
            if exc.param is None:
                raise where.error(["scene"], exc.detail or str(exc)) from None
            raise where.error(["scene", *parse_key(exc.param)], exc.detail or "") from None
    p = base / given
    if not p.exists():  # not beside the dataset file: a shipped scene's name, or not found
        try:
            p = shipped_scene(given) or scene_path(p)
        except FlickerVideoError as exc:
            raise where.error(["scene"], str(exc)) from None
    scene = load_scene(p)  # the scene file's own messages (file:line)
    data, _ = read_yaml(p)
    return data, p.parent, safe_name(p.stem, fallback="scene"), scene


def _check_values(plan: DatasetPlan, where: Where) -> None:
    """Build the scene with each probe value of each axis put in; refuse the first it refuses."""
    space: Space = plan.space
    for j, path in enumerate(space.paths):
        if space.kind == "grid":
            at: tuple[str, ...] = ("axes", path)
            values = space.axes[j]
        else:
            at = ("sample", "ranges", path)
            values = np.asarray(space.ranges[j][:2], dtype=np.float64)
        for v in probe_values(values):
            data = copy.deepcopy(plan.scene)
            set_key(data, plan.keys[j], plain(v), defaults=plan.resolved)
            try:
                plan.build(data)
            except FlickerVideoError as exc:
                said = str(exc)
                detail = getattr(exc, "detail", None)
                param = getattr(exc, "param", None)
                if detail and param:
                    said = f"{param}: {detail}"
                raise where.error(list(at), f"{show(v)}: {said}") from None


def dataset_schema() -> dict[str, Any]:
    """The dataset-file schema as a JSON Schema (draft 2020-12)."""
    return file_schema(
        DatasetFile,
        title="flickervideo dataset",
        description="A dataset file: a scene, its formats, and a grid or sample of scene edits.",
        id_="https://flickervideo.example/dataset.schema.json",
        shared=SCHEMA_DEFS,
    )
