"""Load a scene file into a :class:`~flickervideo.scene.model.Scene`.

Exports :func:`load_scene`, :func:`scene_from_dict`, :func:`with_frames`,
:func:`default_scene_path`, :data:`DEFAULT_SCENE` and :func:`json_schema` (the scene file's
JSON Schema). Checks run in this order: YAML syntax (with
the line and column), the declaration (types, bounds, unknown keys with the nearest valid name:
:mod:`~flickervideo.scene.spec`), then the meaning (:mod:`~flickervideo.scene.build`); every
refusal is one line, ``chart.yaml:14: lights[2].source.duty_cycle: must be in (0, 1), got 1.2``.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ..config.fields import safe_name
from ..config.messages import validation_message
from ..config.schema import file_schema
from ..config.yaml import Where, check_document, read_yaml
from ..errors import ParameterError, SceneError
from .build import build_scene
from .model import Scene
from .shipped import SHIPPED, scene_path
from .sources import SCHEMA_DEFS
from .spec import SceneFile

__all__ = [
    "DEFAULT_SCENE",
    "default_scene_path",
    "json_schema",
    "load_scene",
    "scene_from_dict",
    "with_frames",
]

#: The scene rendered when none is named; it ships inside the package.
DEFAULT_SCENE = "p2020_chart.yaml"


def default_scene_path() -> Path:
    """Path of the default scene shipped with the package (``scenes/p2020_chart.yaml``)."""
    return SHIPPED / DEFAULT_SCENE


def load_scene(path: str | os.PathLike[str] | None = None) -> Scene:
    """Read, validate and resolve a scene file.

    Parameters
    ----------
    path : path-like, optional
        The YAML file, or the name of a shipped scene (``banding_ac50``) when no such file
        exists (:func:`~flickervideo.scene.shipped.scene_path`); default the packaged
        ``p2020_chart.yaml``.

    Returns
    -------
    Scene

    Raises
    ------
    SceneError
        For YAML syntax errors (with the line and column) and schema or meaning errors (with
        the line and the key path).
    InputError
        When the file (or a file it names) cannot be read, or is neither a file nor a shipped
        scene (the message names the nearest shipped scene).
    """
    p = default_scene_path() if path is None else scene_path(path)
    data, where = read_yaml(p)
    if not isinstance(data, dict):
        raise SceneError(
            f"{p}: a scene file must be a mapping with a 'camera' section, got "
            f"{type(data).__name__}"
        )
    name = safe_name(p.stem, fallback="scene")
    return _build(data, where, base=p.parent, default_name=name, path=p)


def scene_from_dict(
    data: dict[str, Any], *, base: str | os.PathLike[str] = ".", name: str = "scene"
) -> Scene:
    """Validate and resolve a scene given as plain data (the parsed YAML).

    Relative file names (background image, waveform CSV) resolve against ``base``. ``name`` is
    the scene's name when ``data`` gives none (made a valid name: letters, digits and ``._-``).
    """
    where = Where(None, data)
    check_document(data, where)
    default = safe_name(name, fallback="scene")
    return _build(data, where, base=Path(base), default_name=default, path=None)


def _build(data: Any, where: Where, *, base: Path, default_name: str, path: Path | None) -> Scene:
    try:
        spec = SceneFile.model_validate(data)
    except ValidationError as exc:
        raise validation_message(exc, where) from None
    return build_scene(spec, where, base=base, default_name=default_name, path=path)


def with_frames(scene: Scene, frames: int) -> Scene:
    """The scene rendered for ``frames`` frames instead of its own (``render --frames N``).

    Fewer frames are the scene's first ``frames``; its measurement stretches are kept where
    they fit: a reference stretch (``measure.reference_off_frames``, ``reference_on_frames``)
    that begins before the cut and ends after it is cut there, one that begins after it is
    dropped, and a ``measure.start_frame`` after the last frame goes back to 0. More frames
    than the scene's continue its video (its lights are defined at all times) with its settings
    unchanged. Any such change is said, in one line, in the returned scene's ``notes``, which a
    render records (``run.json``, and ``rois.json`` for ``measure``).

    Parameters
    ----------
    scene : Scene
    frames : int
        The number of frames, >= 1.

    Returns
    -------
    Scene

    Raises
    ------
    ParameterError
        When ``frames`` is not an integer >= 1.
    """
    if not isinstance(frames, int) or isinstance(frames, bool) or frames < 1:
        raise ParameterError(f"frames must be an integer >= 1, got {frames!r}")
    data = scene.resolved  # a fresh copy: the resolved file, which builds the same scene
    data = dict(data, camera=dict(data["camera"], frames=frames), measure=dict(data["measure"]))
    changes = _fit_measure(data["measure"], frames)
    had = scene.camera.frames
    note = None
    if frames > had:
        note = (
            f"rendering {frames} frames, more than the scene's {had} (camera.frames): its "
            "video goes on past its end (the lights are defined at all times); the measurement "
            "settings are unchanged"
        )
    elif changes:
        note = f"rendering {frames} of the scene's {had} frames: " + "; ".join(changes)
    built = _build(
        data, Where(None, data), base=scene.base, default_name=scene.name, path=scene.path
    )
    notes = (*scene.notes, note) if note else scene.notes
    return dataclasses.replace(built, notes=notes)


def json_schema() -> dict[str, Any]:
    """The scene-file schema as a JSON Schema (draft 2020-12), for editors and checkers."""
    return file_schema(
        SceneFile,
        title="flickervideo scene",
        description="A scene file: camera, background, light patches and ROIs.",
        id_="https://flickervideo.example/scene.schema.json",
        shared=SCHEMA_DEFS,
    )


def _fit_measure(m: dict[str, Any], n: int) -> list[str]:
    """Fit the measurement settings ``m`` (changed in place) to ``n`` frames; say what changed."""
    changes = []
    start = m["start_frame"]
    if start >= n:
        m["start_frame"] = 0
        changes.append(
            f"measure.start_frame {start} is after the last frame ({n - 1}): set to 0, so the "
            f"metrics are taken over frames 0-{n - 1}, not over the scene's measured stretch "
            f"(frames {start} on)"
        )
    for key in ("reference_off_frames", "reference_on_frames"):
        ab = m.get(key)
        if ab is None or ab[1] <= n:
            continue
        if ab[0] < n:
            m[key] = [ab[0], n]
            changes.append(f"measure.{key} {ab} ends after the last frame: cut to {m[key]}")
        else:
            del m[key]
            changes.append(f"measure.{key} {ab} begins after the last frame: dropped")
    return changes
