"""Load a campaign file: YAML with the line of every key and value, then every check.

Exports :func:`load_campaign`, :func:`campaign_from_dict`, :func:`campaign_schema`,
:func:`shipped_campaign`, :func:`absolute_metric`, :func:`is_campaign_file` and :data:`SHIPPED`
(the shipped campaigns are the datasets: ``flickervideo/datasets/``). Errors are one line,
``c.yaml:9: axes['lights[0].source.hlc']: ... in configuration 2 (...): ...``, in this order:
the declaration's (types, bounds, unknown keys, both or neither of ``axes`` and ``sample``),
the metrics', the space's (keys that name nothing in the scene, with the nearest that exists;
values of another kind than the key's: at the value's line), the scene's own (its ``file:line``)
and then each configuration's (:mod:`~flickervideo.campaign.checks`), before any render starts.
"""

from __future__ import annotations

import copy
import os
from dataclasses import replace
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ..config.fields import safe_name
from ..config.keys import Key, parse_key
from ..config.messages import validation_message
from ..config.schema import file_schema
from ..config.yaml import Where, check_document, read_yaml
from ..errors import FlickerVideoError, SceneError
from ..metrics import get_metric
from ..scene import load_scene, scene_from_dict
from ..scene.shipped import given_or_shipped, scene_path, shipped_in, shipped_scene
from ..scene.sources import SCHEMA_DEFS
from .checks import check_configurations, configuration_error
from .plan import CampaignPlan, space_over, where_keys
from .space import AxisError
from .spec import DEFAULT_CHUNK, AxisSpec, CampaignFile, metric_spec

__all__ = [
    "SHIPPED",
    "absolute_metric",
    "campaign_from_dict",
    "campaign_schema",
    "is_campaign_file",
    "load_campaign",
    "shipped_campaign",
]

#: The folder of the campaign (dataset) files shipped with the package.
SHIPPED = Path(str(resources.files("flickervideo") / "datasets"))


def shipped_campaign(name: str) -> Path:
    """The shipped campaign file of that name (``led_patch`` or ``led_patch.yaml``)."""
    return shipped_in(SHIPPED, name)


def load_campaign(path: str | os.PathLike[str], *, what: str = "campaign") -> CampaignPlan:
    """Read and check a campaign file; return its plan.

    A path that is not a file but names a shipped campaign (``led_patch``) loads that one.
    ``what`` names the file in messages about its shape (``dataset``).

    Raises
    ------
    SceneError
        For a file that is not valid (one line: ``file:line: key: message``).
    InputError
        When the file, or the scene it names, cannot be read.
    """
    p = given_or_shipped(path, SHIPPED)
    data, where = read_yaml(p, what=what)
    if not isinstance(data, dict):
        raise SceneError(f"{p}: a {what} file must be a mapping, got {type(data).__name__}")
    return _plan(data, where, default_name=safe_name(p.stem, fallback=what), base=p.parent)


def campaign_from_dict(
    data: dict[str, Any], *, name: str = "campaign", base: str | os.PathLike[str] = "."
) -> CampaignPlan:
    """Check a campaign given as plain data; ``base``: the folder a scene path is relative to."""
    where = Where(None, data, what="campaign")
    check_document(data, where)
    return _plan(data, where, default_name=safe_name(name, fallback="campaign"), base=Path(base))


def is_campaign_file(data: Any) -> bool:
    """Whether parsed YAML is a campaign's: a mapping with ``scene`` and ``axes``/``sample``."""
    return isinstance(data, dict) and "scene" in data and ("axes" in data or "sample" in data)


def _plan(data: Any, where: Where, *, default_name: str, base: Path) -> CampaignPlan:
    try:
        spec = CampaignFile.model_validate(data)
    except ValidationError as exc:
        raise validation_message(exc, where) from None
    if spec.name is None:
        spec = spec.model_copy(update={"name": default_name})
    metrics = _metrics(spec, where, base)
    scene, scene_base, scene_name, scene_where = _scene(data["scene"], where, base)
    plan = CampaignPlan(
        campaign=spec,
        scene=scene,
        scene_base=str(scene_base),
        scene_name=scene_name,
        resolved={},
        space=None,  # type: ignore[arg-type]  # set below
        formats=(),
        metrics=metrics,
        seed=0,
        chunk_size=spec.chunk_size or DEFAULT_CHUNK,
        origin=where.file or where.what,
        lines=_lines(spec, where),
    )
    try:
        resolved, space = where_keys(spec, scene, str(scene_base), scene_name)
    except AxisError as exc:
        at: list[Key] | None = None if exc.index is None else [*exc.where, exc.index]
        raise where.error(list(exc.where), exc.detail, line=at) from None
    except FlickerVideoError as exc:
        raise _first_refused(plan, exc, data["scene"], where, scene_where) from None
    formats = tuple(spec.formats or resolved["output"]["formats"])
    seed = int(resolved["seed"]) if spec.seed is None else spec.seed
    plan = replace(
        plan, resolved=resolved, space=space, formats=tuple(dict.fromkeys(formats)), seed=seed
    )
    check_configurations(plan)
    return plan


def _metrics(spec: CampaignFile, where: Where, base: Path) -> tuple[str, ...]:
    """The metrics' names (plug-ins' paths absolute), each checked; built-ins by name too."""
    out = []
    for i, item in enumerate(spec.metrics or []):
        name = absolute_metric(metric_spec(item)[0], base)
        try:
            get_metric(name)
        except FlickerVideoError as exc:
            raise where.error(["metrics", i], str(exc)) from None
        if name in out:
            raise where.error(["metrics", i], f"{name!r} is listed twice")
        out.append(name)
    return tuple(out)


def _lines(spec: CampaignFile, where: Where) -> tuple[tuple[int | None, ...], ...]:
    """The line of each axis value (a generated axis, a range: its key's line)."""
    out = []
    if spec.axes is not None:
        for path, axis in spec.axes.items():
            at = ["axes", path]
            if isinstance(axis, AxisSpec):
                out.append((where.walk(at)[1],))
            else:
                out.append(tuple(where.walk([*at, i])[1] for i in range(len(axis))))
    else:
        assert spec.sample is not None
        out = [(where.walk(["sample", "ranges", p])[1],) for p in spec.sample.ranges]
    return tuple(out)


def _scene(given: Any, where: Where, base: Path) -> tuple[dict[str, Any], Path, str, Where]:
    """The scene's own data, its folder, its default name and where its values sit."""
    if isinstance(given, dict):  # inline, its declaration checked with the file's
        return copy.deepcopy(given), base, "scene", where
    p = base / given
    if not p.exists():  # not beside the campaign file: a shipped scene's name, or not found
        try:
            p = shipped_scene(given) or scene_path(p)
        except FlickerVideoError as exc:
            raise where.error(["scene"], str(exc)) from None
    data, scene_where = read_yaml(p)
    if not isinstance(data, dict):
        load_scene(p)  # the scene loader's own message
    check_document(data, scene_where)
    return data, p.parent, safe_name(p.stem, fallback="scene"), scene_where


def _first_refused(
    plan: CampaignPlan, exc: FlickerVideoError, given: Any, where: Where, scene_where: Where
) -> SceneError:
    """Configuration 0 and the scene as given both refused: the scene's or the value's fault.

    The scene's own error (the same message without the values) is reported where the scene
    says it; else the configuration's.
    """
    plan = replace(plan, space=space_over(plan.campaign, None))  # configuration 0's values
    try:
        scene_from_dict(copy.deepcopy(plan.scene), base=plan.scene_base, name=plan.scene_name)
        base_refused = None
    except FlickerVideoError as base_exc:
        base_refused = str(base_exc)
    param = getattr(exc, "param", None)
    if base_refused == str(exc):  # the values change nothing: the scene's own error
        if not isinstance(given, dict):
            load_scene(str(scene_where.file))  # the scene loader's own message
        at = ["scene"] if isinstance(given, dict) else []
        detail = getattr(exc, "detail", None) or str(exc)
        return (where if isinstance(given, dict) else scene_where).error(
            [*at, *(parse_key(param) if param else [])], detail
        )
    return configuration_error(plan, 0, exc)


def absolute_metric(metric: str, base: Path) -> str:
    """A plug-in from a .py file with its path made absolute (from ``base``).

    Workers in other folders then find it; names and module plug-ins stay as they are.
    """
    module, sep, func = metric.rpartition(":")
    if sep and (module.endswith(".py") or "/" in module or "\\" in module):
        return f"{(base / module).resolve()}:{func}"
    return metric


def campaign_schema() -> dict[str, Any]:
    """The campaign-file schema as a JSON Schema (draft 2020-12).

    The inline scene's keys are all optional but the ones that pick a branch (a ``const``, as a
    light's ``kind``): a key an axis sets may be left out of the base scene.
    """
    schema = _campaign_file_schema()
    scene = schema["properties"]["scene"]["oneOf"]
    for branch in scene:
        _keys_optional(branch)
    for shared in schema.get("$defs", {}).values():  # the light sources, used by the scene only
        _keys_optional(shared)
    return schema


def _keys_optional(node: Any) -> None:
    """Drop from the objects below ``node`` the required keys that are not a branch's ``const``."""
    if isinstance(node, list):
        for item in node:
            _keys_optional(item)
        return
    if not isinstance(node, dict):
        return
    kind = node.get("type")
    is_object = kind == "object" or (isinstance(kind, list) and "object" in kind)
    if "required" in node and is_object:
        # an object's own keys; a bare branch's required (exactly one of rect, circle, polygon)
        # says which key is there, and stays
        props = node.get("properties", {})
        kept = [k for k in node["required"] if "const" in props.get(k, {})]
        if kept:
            node["required"] = kept
        else:
            del node["required"]
    for key, value in node.items():
        if key != "if":  # an if's required keys decide which branch applies: kept
            _keys_optional(value)


def _campaign_file_schema() -> dict[str, Any]:
    return file_schema(
        CampaignFile,
        title="flickervideo campaign",
        description=(
            "A campaign file: a scene, a grid or sample of edits of its keys, the metrics, seed, "
            "chunk size, frames and formats."
        ),
        id_="https://flickervideo.example/campaign.schema.json",
        shared=SCHEMA_DEFS,
    )
