"""Scene files: the schema, loading, validation errors and defaults.

- :func:`load_scene` reads a YAML scene file into a frozen :class:`Scene` (errors give the file,
  line and key path); :func:`default_scene_path` is the packaged default scene;
- :func:`json_schema` is the scene schema as a JSON Schema, for editors.
"""

from ..io.formats import FORMATS
from .load import DEFAULT_SCENE, default_scene_path, load_scene, scene_from_dict
from .model import (
    ROI,
    Background,
    Camera,
    LightPatch,
    MeasureDefaults,
    Optics,
    OutputOptions,
    Scene,
)
from .schema import json_schema

__all__ = [
    "DEFAULT_SCENE",
    "FORMATS",
    "ROI",
    "Background",
    "Camera",
    "LightPatch",
    "MeasureDefaults",
    "Optics",
    "OutputOptions",
    "Scene",
    "default_scene_path",
    "json_schema",
    "load_scene",
    "scene_from_dict",
]
