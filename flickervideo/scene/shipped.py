"""The scenes shipped inside the package (``flickervideo/scenes/*.yaml``), found by name.

Exports :data:`SHIPPED`, :class:`ShippedScene`, :func:`shipped_scenes`, :func:`shipped_files`,
:func:`shipped_scene` and :func:`scene_path`. Every command that takes a scene file takes a
shipped scene's name as well (``banding_ac50``, ``banding_ac50.yaml``, or
``scenes/banding_ac50.yaml``, the path inside a clone of the repository) when no file of that
name exists, as ``sweep`` does for the shipped sweeps; a name that is neither is refused with
the nearest shipped name. A scene's description is the first sentence of the comment its file
opens with, and so is a shipped sweep's or dataset's (:func:`shipped_files` reads any folder of
them).
"""

from __future__ import annotations

import functools
import os
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from .._checks import nearest
from ..errors import InputError

__all__ = [
    "SHIPPED",
    "ShippedScene",
    "given_or_shipped",
    "scene_path",
    "shipped_files",
    "shipped_in",
    "shipped_scene",
    "shipped_scenes",
]

#: The folder of the scene files shipped with the package.
SHIPPED = Path(str(resources.files("flickervideo") / "scenes"))


@dataclass(frozen=True)
class ShippedScene:
    """A shipped scene: its ``name`` (the file name without ``.yaml``), file and description."""

    name: str
    path: Path
    description: str


def _description(path: Path) -> str:
    """The first sentence of the file's leading comment ('' when it opens with none)."""
    lines: list[str] = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        text = line.lstrip("#").strip()
        if not text:
            if lines:
                break
            continue
        lines.append(text)
    paragraph = " ".join(lines)
    return re.split(r"(?<=[.!?])\s+", paragraph, maxsplit=1)[0]


def shipped_files(folder: Path) -> tuple[ShippedScene, ...]:
    """The YAML files of a shipped ``folder`` (scenes, sweeps, datasets), sorted by name."""
    files = sorted(folder.glob("*.yaml"))
    return tuple(ShippedScene(p.stem, p, _description(p)) for p in files)


@functools.cache
def shipped_scenes() -> tuple[ShippedScene, ...]:
    """The shipped scenes, sorted by name."""
    return shipped_files(SHIPPED)


def shipped_in(folder: Path, name: str) -> Path:
    """The shipped file of ``folder`` called ``name`` (with or without ``.yaml``)."""
    return folder / (name if name.endswith(".yaml") else f"{name}.yaml")


def given_or_shipped(path: str | os.PathLike[str], folder: Path) -> Path:
    """``path`` where it is a file, else ``folder``'s shipped file of that name if there is one.

    Otherwise ``path`` itself, for its reader to say that it is missing.
    """
    p = Path(path)
    if not p.is_file() and shipped_in(folder, str(path)).is_file():
        return shipped_in(folder, str(path))
    return p


def shipped_scene(name: str | os.PathLike[str]) -> Path | None:
    """The shipped scene file called ``name``, or None.

    ``name`` is a scene's name, with or without ``.yaml``, alone or under a folder named
    ``scenes`` (``scenes/banding_ac50.yaml``, the path the README's examples use).
    """
    p = Path(name)
    if p.parent not in (Path("."), Path("scenes")):
        return None
    found = SHIPPED / f"{p.name.removesuffix('.yaml')}.yaml"
    return found if p.name and found.is_file() else None


def scene_path(path: str | os.PathLike[str]) -> Path:
    """The scene file that ``path`` names: the path itself if it exists, else a shipped scene.

    Raises
    ------
    InputError
        When neither exists: ``x: scene file not found``, with the nearest shipped name.
    """
    p = Path(path)
    if p.exists():
        return p
    found = shipped_scene(path)
    if found is not None:
        return found
    hint = nearest(p.name.removesuffix(".yaml"), [s.name for s in shipped_scenes()])
    tail = f"; did you mean the shipped scene {hint!r}?" if hint else ""
    raise InputError(
        f"{p}: scene file not found{tail} (`flickervideo scenes` lists the shipped scenes)"
    )
