"""The campaign file, declared once: a scene, a space of edits of its keys, metrics, settings.

Exports :class:`CampaignFile` and the declarations of a configuration space that sweep files
share (:class:`AxisSpec`, :class:`SampleSpec`, :class:`RangeSpec`, :class:`SpaceFile`,
:class:`MetricEntry`, :func:`metric_spec`). A campaign file is YAML validated like a scene file
(``file:line: key: message``, unknown keys refused with the nearest valid name, a JSON Schema:
:func:`~flickervideo.campaign.campaign_schema`). It names a scene (a file relative to the
campaign file, a shipped scene by name, or the scene itself inline) and either ``axes`` (a
grid, numbered in C order, the last axis fastest) or ``sample`` (random, Sobol or
Latin-hypercube points) over dotted scene keys such as ``lights[name=led].source.duty_cycle``
(:mod:`~flickervideo.campaign.keys`), with the metrics, seed, chunk size, frames and formats of
the stage that evaluates it (``dataset`` renders every configuration in ``formats``).

An axis lists numbers, names or ``true``/``false`` (:data:`Scalar`); what a value may be is the
scene key's own rule, checked when the configurations are
(:mod:`~flickervideo.campaign.checks`), not here.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Annotated, Any, Self

from pydantic import BeforeValidator, ConfigDict, Field, SkipValidation, model_validator

from ..config.fields import (
    LABEL_LENGTH,
    FilePath,
    Integer,
    Label,
    Name,
    Number,
    Section,
    Text,
    choice,
    field,
    one_of_shapes,
)
from ..config.messages import describe, fail
from ..config.schema import exactly_one
from ..io.writers import WRITERS
from ..metrics.registry import HIGHER_IS
from ..scene.spec import SceneFile

__all__ = [
    "DEFAULT_CHUNK",
    "AxisSpec",
    "AxisValues",
    "CampaignAxisValues",
    "CampaignFile",
    "MetricEntry",
    "MetricItem",
    "RangeSpec",
    "SampleSpec",
    "Scalar",
    "SceneValue",
    "SpaceFile",
    "metric_spec",
]

#: Configurations per chunk of a dataset (one task, one index part) when the file says none.
DEFAULT_CHUNK = 4
_AXIS_SHAPES = (
    "an axis is a list of values or one of {linspace: [start, stop, num]}, "
    "{logspace: [start, stop, num]}, {arange: [start, stop, step]}"
)


class AxisSpec(Section):
    """A generated axis: exactly one of linspace, logspace, arange."""

    model_config = ConfigDict(json_schema_extra=exactly_one("linspace", "logspace", "arange"))

    linspace: Annotated[list[Number], Field(min_length=3, max_length=3)] | None = field(
        "[start, stop, num]: num values, evenly spaced, stop included", None
    )
    logspace: Annotated[list[Number], Field(min_length=3, max_length=3)] | None = field(
        "[start, stop, num]: num values from start to stop evenly on a log scale", None
    )
    arange: Annotated[list[Number], Field(min_length=3, max_length=3)] | None = field(
        "[start, stop, step]: start, start + step, ... below stop", None
    )

    @model_validator(mode="after")
    def _one(self) -> AxisSpec:
        given = [k for k in ("linspace", "logspace", "arange") if getattr(self, k) is not None]
        if len(given) != 1:
            raise fail(
                "an axis is a list of values or one of {linspace: [start, stop, num]}, "
                f"{{logspace: [...]}}, {{arange: [start, stop, step]}} (got {given or 'none'})"
            )
        return self


#: A sweep file's axis: numbers or names (a campaign's also takes true/false: :data:`Scalar`).
AxisValues = one_of_shapes(
    {"values": Annotated[list[Number | Label], Field(min_length=1)], "spec": AxisSpec},
    lambda v: (
        "values" if isinstance(v, list) else "spec" if isinstance(v, dict | AxisSpec) else None
    ),
    _AXIS_SHAPES,
)


class RangeSpec(Section):
    """A sampled range with its scale."""

    min: Number = field("lowest value")
    max: Number = field("highest value")
    scale: choice(("linear", "log")) = field("how values spread", "linear")  # type: ignore[valid-type]


class SampleSpec(Section):
    """Points in a box instead of a grid."""

    method: choice(("random", "sobol", "latin")) = field(  # type: ignore[valid-type]
        "uniform random, scrambled Sobol, or Latin hypercube (scipy.stats.qmc)", "sobol"
    )
    n: Integer = field("number of configurations", ge=1)
    seed: Integer = field("seed of the points", 0, ge=0)
    ranges: dict[str, Annotated[list[Number], Field(min_length=2, max_length=2)] | RangeSpec] = (
        field("parameter path -> [min, max] or {min, max, scale: log}")
    )


def _scalar(value: Any) -> bool | float | str:
    """A value an axis may list: ``true``/``false``, a finite number, or a name."""
    if isinstance(value, bool):
        return value
    if isinstance(value, int | float):
        out = float(value) if math.isfinite(value) else math.nan
        if math.isfinite(out):
            return out
    elif isinstance(value, str) and 0 < len(value) <= LABEL_LENGTH:
        return value
    raise fail(
        f"an axis lists numbers, names (of 1 to {LABEL_LENGTH} characters) or true/false, "
        f"got {describe(value)}"
    )


#: A value of a campaign axis; its type is checked against the scene key it sets.
Scalar = Annotated[bool | float | str, BeforeValidator(_scalar)]

CampaignAxisValues = one_of_shapes(
    {"values": Annotated[list[Scalar], Field(min_length=1)], "spec": AxisSpec},
    lambda v: (
        "values" if isinstance(v, list) else "spec" if isinstance(v, dict | AxisSpec) else None
    ),
    _AXIS_SHAPES,
)

#: A scene file's path or name, or the scene inline: a mapping checked when the configurations
#: are (a key an axis sets may be left out of it), described by the scene file's schema.
SceneValue = one_of_shapes(
    {"path": FilePath, "scene": SkipValidation[SceneFile]},
    lambda v: (
        "path" if isinstance(v, str) else "scene" if isinstance(v, dict | SceneFile) else None
    ),
    "must be a scene file's path, a shipped scene's name, or a scene (a mapping)",
)


class MetricEntry(Section):
    """A metric of the sweep with its direction stated here (over the metric's own)."""

    metric: FilePath = field("a built-in name or a MODULE:FUNCTION plug-in")
    higher_is: choice(HIGHER_IS) = field(  # type: ignore[valid-type]
        "which way it points, over what the metric states (a plug-in that states nothing is "
        "taken as worse: a flicker severity)"
    )


MetricItem = one_of_shapes(
    {"name": FilePath, "entry": MetricEntry},
    lambda v: (
        "name" if isinstance(v, str) else "entry" if isinstance(v, dict | MetricEntry) else None
    ),
    "a metric is a name, MODULE:FUNCTION, or {metric: NAME, higher_is: better | worse}",
)


def metric_spec(item: str | MetricEntry) -> tuple[str, str | None]:
    """A ``metrics:`` item as (name or MODULE:FUNCTION, the direction the file states, or None)."""
    return (item, None) if isinstance(item, str) else (item.metric, item.higher_is)


class SpaceFile(Section):
    """A file that declares a configuration space: exactly one of ``axes`` and ``sample``.

    The base of sweep and campaign files, which declare the two keys themselves (their
    descriptions and value types differ); this checks that one is given and names the swept
    paths.
    """

    model_config = ConfigDict(json_schema_extra=exactly_one("axes", "sample"))

    if TYPE_CHECKING:
        axes: dict[str, Any] | None
        sample: SampleSpec | None

    @model_validator(mode="after")
    def _space(self) -> Self:
        if (self.axes is None) == (self.sample is None):
            raise fail("give either axes (a grid) or sample (points), not both or neither")
        return self

    @property
    def axis_paths(self) -> tuple[str, ...]:
        """The swept paths (keys), in order."""
        if self.axes is not None:
            return tuple(self.axes)
        assert self.sample is not None
        return tuple(self.sample.ranges)


class CampaignFile(SpaceFile):
    """A campaign: a scene, the configurations (edits of its keys), metrics and settings."""

    name: Name | None = field(
        "campaign name, and the name of its output folder: at most 100 letters, digits and "
        ". _ - (not starting with .); default: the file name without extension",
        None,
    )
    description: Text | None = field("free text", None)
    scene: SceneValue = field(  # type: ignore[valid-type]
        "the scene: a file (relative to the campaign file), a shipped scene's name "
        "(p2020_chart), or the scene itself as a mapping (keys the axes set may be left out)"
    )
    axes: dict[str, CampaignAxisValues] | None = field(  # type: ignore[valid-type]
        "a grid: scene key -> values (numbers, names or true/false, as the key takes), C order "
        "(the last axis fastest)",
        None,
    )
    sample: SampleSpec | None = field("points in a box of scene keys instead of a grid", None)
    metrics: list[MetricItem] | None = field(  # type: ignore[valid-type]
        "metrics: built-in names (fmi, fdi, mmp, saturated, ...), MODULE:FUNCTION or "
        "file.py:FUNCTION plug-ins, or {metric, higher_is}; a dataset records FMI, FDI and MMP "
        "always and the others beside them",
        None,
    )
    seed: Integer | None = field(
        "seed of the campaign: configuration i renders with the seed drawn from "
        "(seed, i) unless the scene key seed is swept (default: the scene's seed)",
        None,
        ge=0,
    )
    chunk_size: Integer | None = field(
        f"configurations per task (one index part); default {DEFAULT_CHUNK} for a dataset",
        None,
        ge=1,
    )
    frames: Integer | None = field(
        "frames of every render instead of the scene's camera.frames (as render --frames)",
        None,
        ge=1,
    )
    formats: Annotated[list[choice(tuple(WRITERS))], Field(min_length=1)] | None = field(  # type: ignore[valid-type]
        f"what a dataset renders each configuration in: {', '.join(WRITERS)} (default: the "
        "scene's output.formats)",
        None,
    )
