"""A built scene: the validated file, resolved, and the stage objects made from it.

Exports :class:`Scene`, :class:`Camera`, :class:`Background`, :class:`LightPatch` and
:class:`Sensor`. They are made by :func:`~flickervideo.scene.load_scene` and carry no defaults of
their own: every value comes from the declaration (:mod:`~flickervideo.scene.spec`), resolved;
the stage objects they hold (lights, shapes, the pixel chain's parameters, spectra) are those of
the stages themselves.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ..geometry import Shape
from ..light.base import Light
from ..metrics.roi import ROI
from ..sensor.cfa import CFA
from ..sensor.pixel import PixelParams
from ..timing import ExposureTiming
from .spec import HDRSpec, MeasureSpec, OpticsSpec, OutputSpec, SceneFile

__all__ = ["ROI", "Background", "Camera", "LightPatch", "PaperSensor", "Scene", "Sensor"]


@dataclass(frozen=True, kw_only=True)
class Camera:
    """Sensor geometry and timing, resolved.

    ``line_time_us`` is the row-to-row delay (0: a global shutter); ``exposures_ms`` and
    ``offsets_ms`` list every exposure of a frame and its start in the row's time (one exposure
    at offset 0 without HDR); ``exposure_ms`` is the first. Times are kept in the file's
    units, as given, so that what a render records is what the file says.
    """

    width: int
    height: int
    fps: float
    frames: int
    exposure_ms: float
    line_time_us: float
    start_ms: float
    vblank_rows: int
    exposures_ms: tuple[float, ...]
    offsets_ms: tuple[float, ...]

    def timing(self) -> ExposureTiming:
        """The exposure timing of this camera (every exposure of a frame)."""
        return ExposureTiming(
            fps=self.fps,
            exposures_s=tuple(e / 1000.0 for e in self.exposures_ms),
            offsets_s=tuple(o / 1000.0 for o in self.offsets_ms),
            line_time_s=self.line_time_us * 1e-6,
            start_s=self.start_ms / 1000.0,
        )

    @property
    def readout_ms(self) -> float:
        """Time from the first row's exposure start to the last row's, ms: (rows - 1) x line time.

        The sensor's readout of a whole frame, rows x line time, is what must fit in a frame
        period (:meth:`~flickervideo.timing.ExposureTiming.check_readout`).
        """
        return (self.height - 1) * self.line_time_us / 1000.0


@dataclass(frozen=True, kw_only=True)
class Background:
    """The background radiance B(row, col, t) = level x image(row, col) x source(t).

    ``image`` is the linear (H, W) pattern (``None``: uniform), already resized to the frame;
    ``source`` the light driving it (``Constant(1)`` for a steady background); ``spd`` its
    spectral radiance at level 1 in physical mode.
    """

    level: float
    source: Light
    image: npt.NDArray[np.float32] | None = field(repr=False, compare=False)
    image_path: str | None
    image_encoding: str | None
    spd: npt.NDArray[np.float64] | None = field(repr=False, compare=False)

    @property
    def light(self) -> Light:
        """The background's light model including ``level``."""
        return self.source if self.level == 1.0 else self.level * self.source


@dataclass(frozen=True, kw_only=True)
class LightPatch:
    """A named light: a shape on the image, the light model that drives it, its spectrum."""

    name: str
    shape: Shape
    source: Light
    roi: bool
    spd: npt.NDArray[np.float64] | None = field(repr=False, compare=False)


@dataclass(frozen=True, kw_only=True)
class Sensor:
    """A physical sensor: CFA, spectral response and the pixel chain of each exposure.

    ``filters`` maps each kind of the CFA to its transmittance on
    :data:`~flickervideo.spectral.WAVELENGTHS_NM`, ``qe`` is the quantum efficiency there.
    """

    cfa: CFA
    pixel_pitch_um: float
    qe: npt.NDArray[np.float64] = field(repr=False, compare=False)
    filters: dict[str, npt.NDArray[np.float64]] = field(repr=False, compare=False)
    pixels: tuple[PixelParams, ...]
    seed: int


@dataclass(frozen=True, kw_only=True)
class PaperSensor:
    """The seed paper's pixel (``sensor: {model: paper}``), resolved per exposure.

    ``gains`` are each exposure's sensitivity times the sensor's, ``full_wells_au`` each
    exposure's clip level (au after its gain, ``inf``: none), ``noise`` (electrons per au, read
    noise e-) or None, ``merge`` the (start, end) of the alpha blend (used with several
    exposures), ``seed`` the seed of the noise.
    """

    gains: tuple[float, ...]
    full_wells_au: tuple[float, ...]
    noise: tuple[float, float] | None
    merge: tuple[float, float]
    seed: int


@dataclass(frozen=True, kw_only=True)
class Scene:
    """A validated scene.

    ``spec`` is the scene file resolved (every default filled in, derived values such as the
    line time and the default ROIs written out); ``resolved`` is its plain data, what
    ``run.json`` records. ``base`` is the folder relative file names resolve against, ``path``
    the file (``None`` for a scene built in code). ``notes`` say what was changed from the file
    and why (:func:`~flickervideo.scene.with_frames`: measurement settings that did not fit);
    a render records them.
    """

    spec: SceneFile = field(repr=False, compare=False)
    name: str
    camera: Camera
    background: Background
    lights: tuple[LightPatch, ...]
    rois: tuple[ROI, ...]
    sensor: Sensor | None = None
    paper: PaperSensor | None = None
    base: Path = field(default=Path("."), repr=False, compare=False)
    path: Path | None = None
    notes: tuple[str, ...] = ()

    @property
    def seed(self) -> int:
        """The seed of every random generator of a run."""
        return self.spec.seed

    @property
    def optics(self) -> OpticsSpec:
        """The lens."""
        return self.spec.optics

    @property
    def measure(self) -> MeasureSpec:
        """How ``measure`` treats this scene's videos unless told otherwise."""
        return self.spec.measure

    @property
    def output(self) -> OutputSpec:
        """What a render writes."""
        return self.spec.output

    @property
    def hdr(self) -> HDRSpec | None:
        """The HDR section, if any."""
        return self.spec.hdr

    @property
    def physical(self) -> bool:
        """True when the scene has a physical sensor: signals in electrons and DN, not au.

        A scene with the paper's pixel (:attr:`paper`) is not physical: its signal is au.
        """
        return self.sensor is not None

    @property
    def sensitivities(self) -> tuple[float, ...]:
        """Relative sensitivity of each exposure (1 for each without an HDR section).

        With the paper's pixel, the gain of each exposure: its sensitivity times the sensor's
        (what the first exposure's exact series, and x_dark beside it, are scaled by).
        """
        if self.paper is not None:
            return self.paper.gains
        if self.hdr is not None:
            return tuple(e.sensitivity for e in self.hdr.exposures)
        return (1.0,) * len(self.camera.exposures_ms)

    @property
    def resolved(self) -> dict[str, Any]:
        """The scene as plain data with every default filled in (JSON types)."""
        exclude = None if self.physical else {"optics": {"f_number", "transmittance"}}
        return self.spec.model_dump(mode="json", exclude_none=True, exclude=exclude)

    def light(self, name: str) -> LightPatch:
        """The light of that name."""
        for lp in self.lights:
            if lp.name == name:
                return lp
        raise KeyError(name)

    def max_signal_au(self) -> float:
        """The largest signal any pixel can reach (au): exposure x the brightest level."""
        levels = [lp.source.maximum() for lp in self.lights]
        bg = self.background
        img_max = 1.0 if bg.image is None else float(np.max(bg.image))
        levels.append(bg.level * img_max * bg.source.maximum())
        top = max(levels) if levels else 0.0
        return self.camera.exposure_ms * top if np.isfinite(top) else float("inf")
