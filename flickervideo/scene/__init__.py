"""The scene stage: a scene file declared once, validated, and built into stage objects.

Contract: a file in, a frozen :class:`Scene` out (light models, shapes, timing, pixel
parameters, spectra); it knows nothing of rendering.

- :mod:`~flickervideo.scene.spec`: the declaration (pydantic) of every key, its type, bounds,
  default and documentation, in the value types of :mod:`~flickervideo.config.fields`;
  :func:`json_schema` writes it as a JSON Schema;
- :func:`load_scene`, :func:`scene_from_dict`, :func:`with_frames`: YAML (safely, with the line
  of every key) to a :class:`Scene`, errors as ``file:line: key.path: message``;
- :mod:`~flickervideo.scene.build`: what the keys mean together, and the resolved file; the
  sensor is a physical :class:`Sensor` (:mod:`~flickervideo.scene.physical`) or the seed
  paper's pixel, :class:`PaperSensor` (:mod:`~flickervideo.scene.paper`);
- :func:`shipped_scenes`, :func:`scene_path` (:mod:`~flickervideo.scene.shipped`): the scenes
  shipped in the package, found by name.
"""

from .load import (
    DEFAULT_SCENE,
    default_scene_path,
    json_schema,
    load_scene,
    scene_from_dict,
    with_frames,
)
from .model import ROI, Background, Camera, LightPatch, PaperSensor, Scene, Sensor
from .shipped import ShippedScene, scene_path, shipped_scene, shipped_scenes
from .spec import SceneFile

__all__ = [
    "DEFAULT_SCENE",
    "ROI",
    "Background",
    "Camera",
    "LightPatch",
    "PaperSensor",
    "Scene",
    "SceneFile",
    "Sensor",
    "ShippedScene",
    "default_scene_path",
    "json_schema",
    "load_scene",
    "scene_from_dict",
    "scene_path",
    "shipped_scene",
    "shipped_scenes",
    "with_frames",
]
