"""The dataset file, declared once: a scene, its formats, and the space of scene edits.

Exports :class:`DatasetFile`. A dataset file is YAML validated like a sweep file
(``file:line: key: message``, unknown keys refused with the nearest valid name, a JSON Schema:
:func:`~flickervideo.dataset.dataset_schema`). It names a scene (a file relative to the
dataset file, a shipped scene by name, or the scene itself inline), the formats each
configuration is rendered in, and either ``axes`` (a grid, numbered in C order, the last axis
fastest) or ``sample`` (random, Sobol or Latin-hypercube points), with the sweep file's own
declarations (:class:`~flickervideo.sweep.spec.AxisSpec`,
:class:`~flickervideo.sweep.spec.SampleSpec`), over dotted scene keys such as
``lights[name=led].source.duty_cycle`` (:mod:`~flickervideo.dataset.keys`).
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from ..config.fields import (
    FilePath,
    Integer,
    Name,
    Text,
    choice,
    field,
    one_of_shapes,
)
from ..io.writers import WRITERS
from ..scene.spec import SceneFile
from ..sweep.spec import AxisValues, SampleSpec, SpaceFile

__all__ = ["DEFAULT_CHUNK", "DatasetFile"]

SceneValue = one_of_shapes(
    {"path": FilePath, "scene": SceneFile},
    lambda v: (
        "path" if isinstance(v, str) else "scene" if isinstance(v, dict | SceneFile) else None
    ),
    "must be a scene file's path, a shipped scene's name, or a scene (a mapping)",
)

#: Configurations per chunk (one task, one index part) when the file says none.
DEFAULT_CHUNK = 4


class DatasetFile(SpaceFile):
    """A dataset: a scene, the formats, the configurations (scene edits), the extra metrics."""

    name: Name | None = field(
        "dataset name, and the name of its output folder: at most 100 letters, digits and . _ - "
        "(not starting with .); default: the file name without extension",
        None,
    )
    description: Text | None = field("free text", None)
    scene: SceneValue = field(  # type: ignore[valid-type]
        "the scene: a file (relative to the dataset file), a shipped scene's name "
        "(p2020_chart), or the scene itself as a mapping"
    )
    formats: Annotated[list[choice(tuple(WRITERS))], Field(min_length=1)] | None = field(  # type: ignore[valid-type]
        f"what each configuration is rendered in: {', '.join(WRITERS)} (default: the scene's "
        "output.formats)",
        None,
    )
    frames: Integer | None = field(
        "frames of every render instead of the scene's camera.frames (as render --frames)",
        None,
        ge=1,
    )
    seed: Integer | None = field(
        "seed of the dataset: configuration i renders with the seed drawn from "
        "(seed, i) unless the scene key seed is swept (default: the scene's seed)",
        None,
        ge=0,
    )
    axes: dict[str, AxisValues] | None = field(
        "a grid: scene key -> values, C order (the last axis fastest)", None
    )
    sample: SampleSpec | None = field("points in a box of scene keys instead of a grid", None)
    metrics: list[FilePath] = field(
        "metrics beside FMI, FDI and MMP in each render's ground truth: registered names and "
        "MODULE:FUNCTION plug-ins",
        [],
    )
    chunk_size: Integer = field("configurations per task (one index part)", DEFAULT_CHUNK, ge=1)
