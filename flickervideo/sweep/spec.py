"""The sweep file, declared once: a light, a camera, a pixel, and the space of configurations.

Exports :class:`SweepFile` and its sections. A sweep file is YAML validated like a scene file
(``file:line: key: message``, unknown keys refused with the nearest valid name, a JSON Schema:
:func:`~flickervideo.sweep.sweep_schema`). It holds a fixed light of any kind (as a scene's
``source``), the camera (one pixel, or an ROI over rows of a rolling shutter), optionally a
pixel (sensitivity, full well, HDR exposures and their merge, noise), and either ``axes`` (a
grid: every combination, numbered in C order, the last axis fastest) or ``sample`` (random,
Sobol or Latin hypercube points in ranges), over dotted parameter paths such as
``light.frequency_hz`` or ``camera.exposure_ms`` (:mod:`~flickervideo.sweep.space`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, Self

from pydantic import ConfigDict, Field, model_validator

from ..config.fields import (
    FilePath,
    Flag,
    Integer,
    Label,
    Name,
    Number,
    NumberOrInf,
    Section,
    Text,
    choice,
    field,
    one_of_shapes,
)
from ..config.messages import fail
from ..config.schema import exactly_one
from ..metrics.references import MMP_REFERENCES
from ..metrics.registry import HIGHER_IS
from ..scene.sources import Source
from ..sensor.hdr import HDR_TIMINGS

__all__ = [
    "AxisSpec",
    "CameraSweepSpec",
    "ExposureSweepSpec",
    "HDRSweepSpec",
    "MeasureSweepSpec",
    "MetricEntry",
    "NoiseSpec",
    "PixelSpec",
    "SampleSpec",
    "SpaceFile",
    "SweepFile",
    "metric_spec",
]

#: The metrics of a sweep when its file names none.
DEFAULT_METRICS = ("fmi", "fdi", "mmp", "saturated")


class CameraSweepSpec(Section):
    """The camera of every configuration (any value can be an axis)."""

    fps: Number = field("frame rate, frames per second", gt=0)
    frames: Integer = field("frames of each series", ge=2)
    exposure_ms: Number | None = field(
        "exposure time, ms (with pixel.hdr: the first exposure's, or omit)", None, gt=0
    )
    start_ms: Number = field("exposure start of frame 0 (row 0), ms", 0.0)
    line_time_us: Number = field("row-to-row delay of the rolling shutter, us", 0.0, ge=0)
    roi_rows: Annotated[
        list[Annotated[Integer, Field(ge=0)]], Field(min_length=2, max_length=2)
    ] = field("rows [A, B) of the ROI whose mean is the signal (default: row 0 alone)", [0, 1])

    @model_validator(mode="after")
    def _rows(self) -> CameraSweepSpec:
        if not self.roi_rows[0] < self.roi_rows[1]:
            raise fail(f"roi_rows must be [A, B) with A < B, got {self.roi_rows}")
        return self


class ExposureSweepSpec(Section):
    """One exposure of a multi-exposure pixel."""

    exposure_ms: Number = field("exposure time, ms", gt=0)
    sensitivity: Number = field("relative sensitivity (gain) of this exposure", 1.0, gt=0)
    full_well: NumberOrInf | None = field(
        "clip level of this exposure, au after sensitivity (default: the pixel's)", None, gt=0
    )


class MergeSweepSpec(Section):
    """The alpha blend of the exposures (as ``sensor.hdr`` and the renderer's ISP)."""

    start: Number = field(
        "alpha blend starts at this fraction of the longer exposure's saturation", 0.8, gt=0, lt=1
    )
    end: Number = field(
        "alpha reaches 0 at this fraction of the longer exposure's saturation", 0.95, gt=0, le=1
    )


class HDRSweepSpec(Section):
    """Several exposures per frame, merged (the seed paper's HDR scheme axis)."""

    exposures: Annotated[list[ExposureSweepSpec], Field(min_length=1)] = field(
        "exposures, most exposed first"
    )
    timing: choice(HDR_TIMINGS) = field(  # type: ignore[valid-type]
        "sequential (staggered), simultaneous (split pixel) or explicit", "sequential"
    )
    gap_us: Number = field("dead time between sequential exposures, us", 0.0, ge=0)
    offsets_ms: list[Annotated[Number, Field(ge=0)]] | None = field(
        "start of each exposure in the row's time, ms (timing explicit)", None
    )
    merge: MergeSweepSpec = field("how the exposures are merged", MergeSweepSpec)


class NoiseSpec(Section):
    """Shot and read noise of the pixel, seeded per configuration id."""

    electrons_per_au: Number = field(
        "photo-electrons per au of signal (shot noise is Poisson in electrons)", gt=0
    )
    read_noise_e: Number = field("read noise, e- rms", 0.0, ge=0)
    seed: Integer = field("seed of the noise (with the configuration id)", 0, ge=0)


class PixelSpec(Section):
    """The seed paper's pixel: a sensitivity, a full well; optionally HDR exposures, noise."""

    sensitivity: Number = field("scale of the signal (au per au)", 1.0, gt=0)
    full_well: NumberOrInf = field(
        "clip level, au after sensitivity (.inf: none)", float("inf"), gt=0
    )
    hdr: HDRSweepSpec | None = field("several exposures per frame, merged", None)
    noise: NoiseSpec | None = field("shot and read noise", None)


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


AxisValues = one_of_shapes(
    {"values": Annotated[list[Number | Label], Field(min_length=1)], "spec": AxisSpec},
    lambda v: (
        "values" if isinstance(v, list) else "spec" if isinstance(v, dict | AxisSpec) else None
    ),
    "an axis is a list of values or one of {linspace: [start, stop, num]}, "
    "{logspace: [start, stop, num]}, {arange: [start, stop, step]}",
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


class MeasureSweepSpec(Section):
    """How the metrics compare: thresholds and the on-references of MMP."""

    threshold: Number = field("FDI Weber threshold", 0.1, ge=0)
    delta: Number = field("MMP tolerance", 0.1, ge=0)
    references: Annotated[list[choice(MMP_REFERENCES)], Field(min_length=1)] = field(  # type: ignore[valid-type]
        "the on-references of MMP, each a column mmp_<name>", list(MMP_REFERENCES)
    )


class SpaceFile(Section):
    """A file that declares a configuration space: exactly one of ``axes`` and ``sample``.

    The base of sweep and dataset files, which declare the two keys themselves (their
    descriptions differ); this checks that one is given and names the swept paths.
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


class SweepFile(SpaceFile):
    """A sweep: a light, a camera, a pixel, the configurations and the metrics."""

    name: Name | None = field(
        "sweep name, and the name of its output folder: at most 100 letters, digits and . _ - "
        "starting with a letter or digit; default: the file name without extension (made one)",
        None,
    )
    description: Text | None = field("free text", None)
    light: Source = field("the light of every configuration (kind and parameters)")
    camera: CameraSweepSpec = field("the camera of every configuration")
    pixel: PixelSpec = field("the pixel", PixelSpec)
    axes: dict[str, AxisValues] | None = field(  # type: ignore[valid-type]
        "a grid: parameter path -> values, C order (the last axis fastest)", None
    )
    sample: SampleSpec | None = field("points in a box instead of a grid", None)
    metrics: Annotated[list[MetricItem], Field(min_length=1)] = field(  # type: ignore[valid-type]
        "metrics: built-in names and MODULE:FUNCTION plug-ins, or {metric, higher_is}",
        list(DEFAULT_METRICS),
    )
    measure: MeasureSweepSpec = field("thresholds and references", MeasureSweepSpec)
    phase_averaged: Flag = field(
        "also the phase-averaged metrics (the limit of a long video; slow)", False
    )
    chunk_size: Integer = field("configurations per chunk (one Parquet part)", 20000, ge=1)
