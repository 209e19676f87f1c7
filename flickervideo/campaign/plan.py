"""A checked campaign: its scene, space and settings, and the scene of any configuration.

Exports :class:`CampaignPlan`, :func:`config_seed`, :func:`plain`, :func:`put_values` and
:func:`plan_payload` / :func:`plan_of_payload` (what a worker receives). Configuration ``i`` is
the scene's own data with each swept key set to the configuration's value
(:func:`~flickervideo.config.keys.set_key`), then validated and built like the file; with
``frames`` the render is shortened or lengthened as ``render --frames`` does
(:func:`~flickervideo.scene.with_frames`).

Where keys are found: in the base scene resolved (every default filled in, and the sections
the axes' keys go through that the file leaves out added, empty: ``sensor`` for
``sensor.cfa``) when it builds; else (a light that leaves out a key an axis sets,
``{kind: pwm, edge: rc}`` with axes on ``frequency_hz`` and ``duty_cycle``) in configuration
0's scene resolved, whose data is the scene's with configuration 0's values put in
(:func:`put_values`).

Seeds: when the scene key ``seed`` is not swept, configuration ``i`` renders with the seed
``SeedSequence([seed, i]).generate_state(1)[0]`` (``seed``: the campaign's, default the
scene's), so configurations differ in their noise and each depends on its id alone, never on
the chunk or worker that renders it; a swept ``seed`` is used as given.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..config.keys import Key, Named, find_named, parse_key, set_key
from ..errors import FlickerVideoError
from ..scene import Scene, scene_from_dict, with_frames
from .checks import configuration_error
from .keys import find_scene_key
from .space import ANY_KIND, Space, build_space
from .spec import CampaignFile

__all__ = [
    "ALWAYS_RENDERED",
    "CampaignPlan",
    "build_scene",
    "config_seed",
    "plain",
    "plan_of_payload",
    "plan_payload",
    "put_values",
    "space_over",
    "where_keys",
]

#: The metrics every render records in its ground truth; a campaign may list them by name.
ALWAYS_RENDERED = ("fmi", "fdi", "mmp")


def config_seed(seed: int, config_id: int) -> int:
    """The scene seed of configuration ``config_id`` of a campaign of seed ``seed``."""
    return int(np.random.SeedSequence([seed, config_id]).generate_state(1)[0])


def plain(value: Any) -> Any:
    """A numpy scalar as the Python number, name or flag a scene file holds."""
    return value.item() if isinstance(value, np.generic) else value


def put_values(
    data: dict[str, Any], values: Mapping[str, Any], *, sections_only: bool = False
) -> None:
    """Put each ``path: value`` into a scene's own data, in place, where the data can hold it.

    A mapping the path goes through that ``data`` leaves out is added (empty: its defaults); an
    item named or indexed that is not there leaves the path out (it is put in later, with the
    resolved defaults). ``sections_only``: add the mappings, put no value.
    """
    for path, value in values.items():
        node: Any = data
        parts = parse_key(path)
        for n, step in enumerate(parts):
            key: Key | None = find_named(node, step) if isinstance(step, Named) else step
            last = n == len(parts) - 1
            if isinstance(node, dict) and isinstance(key, str):
                if not last and node.get(key) is None:
                    if not isinstance(parts[n + 1], str):
                        break  # a list the data leaves out: the defaults' (set_key's)
                    node[key] = {}
            elif not (isinstance(node, list) and isinstance(key, int) and key < len(node)):
                break
            if last:
                if not sections_only:
                    node[key] = plain(value)
            else:
                node = node[key]


def _unchecked(path: str, data: Mapping[str, Any]) -> tuple[list[Key], Any]:
    """A resolver that checks nothing (configuration 0's values, before keys are found)."""
    return [], ANY_KIND


def space_over(campaign: CampaignFile, resolved: Mapping[str, Any] | None) -> Space:
    """The campaign's space over ``resolved`` (None: kinds unchecked, configuration 0's values)."""
    if resolved is None:
        return build_space(campaign.axes, campaign.sample, {}, resolve=_unchecked, mixed=True)
    return build_space(campaign.axes, campaign.sample, resolved, resolve=find_scene_key, mixed=True)


@dataclass(frozen=True)
class CampaignPlan:
    """A campaign file checked: the scene's own data, the space, formats, metrics and seed."""

    campaign: CampaignFile
    scene: dict[str, Any]  # the scene's own data (as its file holds it)
    scene_base: str  # the folder its relative file names resolve against
    scene_name: str
    resolved: dict[str, Any] = field(repr=False)  # a scene resolved: where keys are found
    space: Space = field(repr=False)
    formats: tuple[str, ...]
    metrics: tuple[str, ...]  # as listed (plug-ins' paths absolute)
    seed: int
    chunk_size: int
    origin: str = "campaign"  # the file, for messages
    #: The line of each axis' values (an axis of generated values or a range: one line).
    lines: tuple[tuple[int | None, ...], ...] = ()

    @property
    def name(self) -> str:
        """The campaign's name."""
        assert self.campaign.name is not None
        return self.campaign.name

    @property
    def dataset(self) -> CampaignFile:
        """The campaign file (as a dataset calls it)."""
        return self.campaign

    @property
    def render_metrics(self) -> tuple[str, ...]:
        """The metrics a render records beside those it always records (FMI, FDI, MMP)."""
        return tuple(m for m in self.metrics if m not in ALWAYS_RENDERED)

    def declaration(self) -> dict[str, Any]:
        """The campaign file resolved, as plain data (an inline scene: see :attr:`scene`)."""
        given = self.campaign.scene
        scene = given if isinstance(given, str) else "inline"
        data = self.campaign.model_dump(mode="json", exclude={"scene"})
        return dict(data, scene=scene, chunk_size=self.chunk_size, metrics=data["metrics"] or [])

    @property
    def n(self) -> int:
        """The number of configurations."""
        return self.space.n

    @property
    def seed_swept(self) -> bool:
        """True when the scene key ``seed`` is an axis (then it is used as given)."""
        return "seed" in self.space.paths

    @functools.cached_property
    def keys(self) -> tuple[list[Key], ...]:
        """The key path of each axis in the scene's data (name selectors made indices)."""
        return tuple(find_scene_key(p, self.resolved)[0] for p in self.space.paths)

    def fingerprint(self) -> str:
        """A digest of what the renders depend on (the campaign file and the scene's data)."""
        payload = json.loads(plan_payload(self))
        del payload["origin"], payload["lines"]  # for messages: the file's name and layout
        return hashlib.sha256(json.dumps(payload).encode()).hexdigest()[:16]

    def edited(self, values: dict[str, Any]) -> dict[str, Any]:
        """The scene's data with the swept keys set to ``values`` (by path)."""
        data = copy.deepcopy(self.scene)
        for path, parts in zip(self.space.paths, self.keys, strict=True):
            set_key(data, parts, plain(values[path]), defaults=self.resolved)
        return data

    def build(self, data: dict[str, Any]) -> Scene:
        """Validate and build a scene's data as this campaign renders it (``frames`` applied)."""
        return build_scene(data, self.scene_base, self.scene_name, self.campaign.frames)

    def values(self, config_id: int) -> dict[str, Any]:
        """The swept values of one configuration, by path (Python numbers, names and flags)."""
        return {p: plain(v[0]) for p, v in self.space.values(config_id, config_id + 1).items()}

    def config_data(self, config_id: int) -> dict[str, Any]:
        """The scene data of configuration ``config_id`` (its values and seed put in)."""
        data = self.edited(self.values(config_id))
        if not self.seed_swept:
            data["seed"] = config_seed(self.seed, config_id)
        return data

    def config_scene(self, config_id: int) -> Scene:
        """The scene of configuration ``config_id``.

        Raises
        ------
        SceneError
            When the scene refuses the configuration: one line naming the file and line of the
            axis value at fault, the key and the configuration's values
            (:func:`~flickervideo.campaign.checks.configuration_error`).
        """
        try:
            return self.build(self.config_data(config_id))
        except FlickerVideoError as exc:
            raise configuration_error(self, config_id, exc) from None


def build_scene(data: dict[str, Any], base: str, name: str, frames: int | None) -> Scene:
    """A scene's data validated and built (``frames``: as ``render --frames``)."""
    scene = scene_from_dict(data, base=base, name=name)
    return scene if frames is None else with_frames(scene, frames)


def where_keys(
    campaign: CampaignFile, scene: dict[str, Any], base: str, name: str
) -> tuple[dict[str, Any], Space]:
    """The resolved data keys are found in, and the space (see the module's note).

    First the scene as given with the sections the axes' keys go through added (empty: a
    ``sensor`` for ``sensor.cfa``); when that is refused (a light without a key an axis sets),
    the scene with configuration 0's values put in.

    Raises
    ------
    AxisError
        For an axis that names no scene key, or values of the wrong kind for it.
    FlickerVideoError
        Configuration 0's scene's error when it is refused too.
    """
    first = {p: v[0] for p, v in space_over(campaign, None).values(0, 1).items()}
    data = copy.deepcopy(scene)
    put_values(data, first, sections_only=True)
    try:
        resolved = build_scene(data, base, name, campaign.frames).resolved
    except FlickerVideoError:
        data = copy.deepcopy(scene)
        put_values(data, first)
        resolved = build_scene(data, base, name, campaign.frames).resolved
    return resolved, space_over(campaign, resolved)


def plan_payload(plan: CampaignPlan) -> str:
    """The plan as JSON text: what a worker needs to rebuild it (:func:`plan_of_payload`)."""
    return json.dumps(
        {
            "campaign": plan.campaign.model_dump(mode="json", exclude={"scene"}),
            "scene": plan.scene,
            "scene_base": plan.scene_base,
            "scene_name": plan.scene_name,
            "formats": list(plan.formats),
            "metrics": list(plan.metrics),
            "seed": plan.seed,
            "chunk_size": plan.chunk_size,
            "origin": plan.origin,
            "lines": [list(v) for v in plan.lines],
        }
    )  # not sorted: the order of the axes numbers the configurations


@functools.lru_cache(maxsize=4)
def plan_of_payload(payload: str) -> CampaignPlan:
    """The plan :func:`plan_payload` wrote (rebuilt once per process)."""
    d = json.loads(payload)
    campaign = CampaignFile.model_validate(dict(d["campaign"], scene=d["scene"]))
    resolved, space = where_keys(campaign, d["scene"], d["scene_base"], d["scene_name"])
    return CampaignPlan(
        campaign=campaign,
        scene=d["scene"],
        scene_base=d["scene_base"],
        scene_name=d["scene_name"],
        resolved=resolved,
        space=space,
        formats=tuple(d["formats"]),
        metrics=tuple(d["metrics"]),
        seed=int(d["seed"]),
        chunk_size=int(d["chunk_size"]),
        origin=d["origin"],
        lines=tuple(tuple(v) for v in d["lines"]),
    )
