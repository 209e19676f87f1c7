"""A checked dataset: its scene, space and settings, and the scene of any configuration.

Exports :class:`DatasetPlan`, :func:`config_seed` and :func:`plan_payload` /
:func:`plan_of_payload` (what a worker receives). Configuration ``i`` is the scene's own data
with each swept key set to the configuration's value (:func:`~flickervideo.config.keys.set_key`),
then validated and built like the file; with ``frames`` the render is shortened or lengthened
as ``render --frames`` does (:func:`~flickervideo.scene.with_frames`).

Seeds: when the scene key ``seed`` is not swept, configuration ``i`` renders with the seed
``SeedSequence([seed, i]).generate_state(1)[0]`` (``seed``: the dataset's, default the scene's),
so configurations differ in their noise and each depends on its id alone, never on the chunk or
worker that renders it; a swept ``seed`` is used as given.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._checks import show
from ..config.keys import Key, set_key
from ..errors import FlickerVideoError, ParameterError
from ..scene import Scene, scene_from_dict, with_frames
from ..sweep.space import Space, build_space
from .keys import find_scene_key
from .spec import DatasetFile

__all__ = ["DatasetPlan", "config_seed", "plan_of_payload", "plan_payload"]


def config_seed(seed: int, config_id: int) -> int:
    """The scene seed of configuration ``config_id`` of a dataset of seed ``seed``."""
    return int(np.random.SeedSequence([seed, config_id]).generate_state(1)[0])


def plain(value: Any) -> Any:
    """A numpy scalar as the Python number or string a scene file holds."""
    return value.item() if isinstance(value, np.generic) else value


@dataclass(frozen=True)
class DatasetPlan:
    """A dataset file checked: the scene's own data, the space, formats, metrics and seed."""

    dataset: DatasetFile
    scene: dict[str, Any]  # the scene's own data (as its file holds it)
    scene_base: str  # the folder its relative file names resolve against
    scene_name: str
    resolved: dict[str, Any] = field(repr=False)  # the scene resolved: where keys are found
    space: Space = field(repr=False)
    formats: tuple[str, ...]
    metrics: tuple[str, ...]
    seed: int

    @property
    def name(self) -> str:
        """The dataset's name."""
        assert self.dataset.name is not None
        return self.dataset.name

    def declaration(self) -> dict[str, Any]:
        """The dataset file resolved, as plain data (an inline scene: see :attr:`scene`)."""
        given = self.dataset.scene
        scene = given if isinstance(given, str) else "inline"
        return dict(self.dataset.model_dump(mode="json", exclude={"scene"}), scene=scene)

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
        """A digest of what the renders depend on (the dataset file and the scene's data)."""
        text = plan_payload(self)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def edited(self, values: dict[str, Any]) -> dict[str, Any]:
        """The scene's data with the swept keys set to ``values`` (by path)."""
        data = copy.deepcopy(self.scene)
        for path, parts in zip(self.space.paths, self.keys, strict=True):
            set_key(data, parts, plain(values[path]), defaults=self.resolved)
        return data

    def build(self, data: dict[str, Any]) -> Scene:
        """Validate and build a scene's data as this dataset renders it (``frames`` applied)."""
        scene = scene_from_dict(data, base=self.scene_base, name=self.scene_name)
        frames = self.dataset.frames
        return scene if frames is None else with_frames(scene, frames)

    def values(self, config_id: int) -> dict[str, Any]:
        """The swept values of one configuration, by path (Python numbers and names)."""
        return {p: plain(v[0]) for p, v in self.space.values(config_id, config_id + 1).items()}

    def config_scene(self, config_id: int) -> Scene:
        """The scene of configuration ``config_id``.

        Raises
        ------
        ParameterError
            When the scene refuses the combination of values (naming the configuration).
        """
        values = self.values(config_id)
        data = self.edited(values)
        if not self.seed_swept:
            data["seed"] = config_seed(self.seed, config_id)
        try:
            return self.build(data)
        except FlickerVideoError as exc:
            given = ", ".join(f"{p}={show(v)}" for p, v in values.items())
            raise ParameterError(f"configuration {config_id} ({given}): {exc}") from None


def plan_payload(plan: DatasetPlan) -> str:
    """The plan as JSON text: what a worker needs to rebuild it (:func:`plan_of_payload`)."""
    return json.dumps(
        {
            "dataset": plan.dataset.model_dump(mode="json", exclude={"scene"}),
            "scene": plan.scene,
            "scene_base": plan.scene_base,
            "scene_name": plan.scene_name,
            "formats": list(plan.formats),
            "metrics": list(plan.metrics),
            "seed": plan.seed,
        }
    )  # not sorted: the order of the axes numbers the configurations


@functools.lru_cache(maxsize=4)
def plan_of_payload(payload: str) -> DatasetPlan:
    """The plan :func:`plan_payload` wrote (rebuilt once per process)."""
    d = json.loads(payload)
    dataset = DatasetFile.model_validate(dict(d["dataset"], scene=d["scene"]))
    scene = scene_from_dict(copy.deepcopy(d["scene"]), base=d["scene_base"], name=d["scene_name"])
    if dataset.frames is not None:
        scene = with_frames(scene, dataset.frames)
    resolved = scene.resolved
    space = build_space(dataset.axes, dataset.sample, resolved, resolve=find_scene_key)
    return DatasetPlan(
        dataset=dataset,
        scene=d["scene"],
        scene_base=d["scene_base"],
        scene_name=d["scene_name"],
        resolved=resolved,
        space=space,
        formats=tuple(d["formats"]),
        metrics=tuple(d["metrics"]),
        seed=int(d["seed"]),
    )
