"""Load a scene file into a :class:`~flickervideo.scene.model.Scene`.

Exports :func:`load_scene`, :func:`scene_from_dict`, :func:`with_frames`,
:func:`default_scene_path` and :data:`DEFAULT_SCENE`. Checks run in this order: YAML syntax (with
the line and column), the declaration (types, bounds, unknown keys with the nearest valid name:
:mod:`~flickervideo.scene.spec`), then the meaning (:mod:`~flickervideo.scene.build`); every
refusal is one line, ``chart.yaml:14: lights[2].source.duty_cycle: must be in (0, 1), got 1.2``.
"""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ..errors import ParameterError, SceneError
from .build import build_scene
from .messages import validation_message
from .model import Scene
from .spec import SceneFile
from .yaml_source import Where, read_yaml

__all__ = ["DEFAULT_SCENE", "default_scene_path", "load_scene", "scene_from_dict", "with_frames"]

#: The scene rendered when none is named; it ships inside the package.
DEFAULT_SCENE = "p2020_chart.yaml"


def default_scene_path() -> Path:
    """Path of the default scene shipped with the package (``scenes/p2020_chart.yaml``)."""
    return Path(str(resources.files("flickervideo") / "scenes" / DEFAULT_SCENE))


def load_scene(path: str | os.PathLike[str] | None = None) -> Scene:
    """Read, validate and resolve a scene file.

    Parameters
    ----------
    path : path-like, optional
        The YAML file; default the packaged ``p2020_chart.yaml``.

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        For YAML syntax errors (with the line and column) and schema or meaning errors (with
        the line and the key path).
    InputError
        When the file (or a file it names) cannot be read.
    """
    p = default_scene_path() if path is None else Path(path)
    data, where = read_yaml(p)
    if not isinstance(data, dict):
        raise SceneError(
            f"{p}: a scene file must be a mapping with a 'camera' section, got "
            f"{type(data).__name__}"
        )
    return _build(data, where, base=p.parent, default_name=p.stem, path=p)


def scene_from_dict(
    data: dict[str, Any], *, base: str | os.PathLike[str] = ".", name: str = "scene"
) -> Scene:
    """Validate and resolve a scene given as plain data (the parsed YAML).

    Relative file names (background image, waveform CSV) resolve against ``base``.
    """
    return _build(data, Where(None, data), base=Path(base), default_name=name, path=None)


def _build(data: Any, where: Where, *, base: Path, default_name: str, path: Path | None) -> Scene:
    try:
        spec = SceneFile.model_validate(data)
    except ValidationError as exc:
        raise validation_message(exc, where) from None
    return build_scene(spec, where, base=base, default_name=default_name, path=path)


def with_frames(scene: Scene, frames: int) -> Scene:
    """The scene with its camera cut to the first ``frames`` frames (``render --frames``).

    Measurement stretches that no longer fit are dropped (the start frame goes back to 0).
    """
    if not isinstance(frames, int) or frames < 1:
        raise ParameterError(f"frames must be an integer >= 1, got {frames!r}")
    n = min(frames, scene.camera.frames)
    data = scene.resolved  # a fresh copy: the resolved file, which builds the same scene
    data = dict(data, camera=dict(data["camera"], frames=n), measure=dict(data["measure"]))
    m = data["measure"]
    if m["start_frame"] >= n:
        m["start_frame"] = 0
    for key in ("reference_off_frames", "reference_on_frames"):
        if m.get(key) is not None and m[key][1] > n:
            del m[key]
    return _build(
        data, Where(None, data), base=scene.base, default_name=scene.name, path=scene.path
    )
