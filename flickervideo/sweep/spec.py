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

from typing import Annotated

from pydantic import Field, model_validator

from ..campaign.spec import (
    AxisSpec,
    AxisValues,
    MetricEntry,
    MetricItem,
    RangeSpec,
    SampleSpec,
    SpaceFile,
    metric_spec,
)
from ..config.fields import (
    Flag,
    Integer,
    Name,
    Number,
    NumberOrInf,
    Section,
    Text,
    choice,
    field,
)
from ..config.messages import fail
from ..metrics.references import MMP_REFERENCES
from ..scene.sources import Source
from ..sensor.hdr import HDR_TIMINGS

__all__ = [  # the space's declarations are the campaign's (campaign.spec), named here too
    "AxisSpec",
    "AxisValues",
    "CameraSweepSpec",
    "ExposureSweepSpec",
    "HDRSweepSpec",
    "MeasureSweepSpec",
    "MetricEntry",
    "MetricItem",
    "NoiseSpec",
    "PixelSpec",
    "RangeSpec",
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


class MeasureSweepSpec(Section):
    """How the metrics compare: thresholds and the on-references of MMP."""

    threshold: Number = field("FDI Weber threshold", 0.1, ge=0)
    delta: Number = field("MMP tolerance", 0.1, ge=0)
    references: Annotated[list[choice(MMP_REFERENCES)], Field(min_length=1)] = field(  # type: ignore[valid-type]
        "the on-references of MMP, each a column mmp_<name>", list(MMP_REFERENCES)
    )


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
    axes: dict[str, AxisValues] | None = field(
        "a grid: parameter path -> values, C order (the last axis fastest)", None
    )
    sample: SampleSpec | None = field("points in a box instead of a grid", None)
    metrics: Annotated[list[MetricItem], Field(min_length=1)] = field(
        "metrics: built-in names and MODULE:FUNCTION plug-ins, or {metric, higher_is}",
        list(DEFAULT_METRICS),
    )
    measure: MeasureSweepSpec = field("thresholds and references", MeasureSweepSpec)
    phase_averaged: Flag = field(
        "also the phase-averaged metrics (the limit of a long video; slow)", False
    )
    chunk_size: Integer = field("configurations per chunk (one Parquet part)", 20000, ge=1)
