"""How a frame's row integrals become the planes a render writes, and what that means.

Exports :class:`Imaging`, :class:`LinearY` (one linear plane ``Y``, shown through the display
mapping), :class:`AuImaging`, :class:`PhysicalImaging` and :func:`physical_imaging`. A scene
without a sensor is imaged in the seed paper's arbitrary unit: one linear plane ``Y``, shown on
the display video by the display mapping (through the seed paper's pixel with ``sensor: {model:
paper}``: :class:`~flickervideo.render.paper.PaperImaging`). A scene with a physical sensor goes
through the physical camera: per exposure the sensor stage (photo-electrons to raw codes), then
the ISP (merge, demosaic, luminance, tone map). Each imaging also says what its frame products
hold (the planes, the display and lossless frames; each writer records the products it writes),
what its ground truth's columns are, and adds its part of ``run.json``, so the manifest has one
builder.
"""

from __future__ import annotations

import abc
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from .._version import __version__
from ..io.video_writer import frame_rate
from ..isp import (
    KIND_CHANNELS,
    MergeLevels,
    ToneMapping,
    d65_gains,
    isp_planes,
    to_display,
    tonemapped_codes,
)
from ..optics import channel_weights
from ..scene.model import Scene
from ..scene.spec import MergeSpec
from ..sensor.cfa import CFA
from ..sensor.noise import FixedPatterns, fixed_patterns, fixed_rng, frame_rng, window_rng
from ..sensor.pixel import expose, linear_dn, linear_saturation, saturation_code, saturation_dn
from .compose import compose

if TYPE_CHECKING:
    from .plan import RenderPlan
    from .truth import RoiTruth

__all__ = ["AuImaging", "Imaging", "LinearY", "PhysicalImaging", "physical_imaging"]

Planes = dict[str, npt.NDArray[np.float32]]


class Imaging(abc.ABC):
    """The imaging of a render's frames.

    ``unit`` names the ground truth's unit in ``groundtruth.csv``; ``signal_unit`` describes the
    signal in ``run.json``.
    """

    scene: Scene
    unit: str
    signal_unit: str
    #: The window this imaging makes (:mod:`~flickervideo.render.window`), None: whole frames.
    window: int | None = None

    def noise_rng(self, seed: int, k: int, e: int) -> np.random.Generator:
        """The generator of frame ``k``'s temporal noise in exposure ``e``.

        The whole frame's (:func:`~flickervideo.sensor.noise.frame_rng`), or, for a window of
        a windowed render, the window's own (:func:`~flickervideo.sensor.noise.window_rng`).
        """
        if self.window is None:
            return frame_rng(seed, k, e)
        return window_rng(seed, k, e, self.window)

    @abc.abstractmethod
    def planes(self, plan: RenderPlan, k: int, h: Sequence[npt.NDArray[np.float64]]) -> Planes:
        """The EXR planes of frame ``k`` from its row integrals, one (S, R) array per exposure."""

    @abc.abstractmethod
    def display(self, planes: Planes) -> npt.NDArray[np.uint8]:
        """The 8-bit display frame of the H.264 video."""

    @abc.abstractmethod
    def lossless(self, planes: Planes) -> npt.NDArray[np.uint16]:
        """The 16-bit frame of the lossless video."""

    @abc.abstractmethod
    def contents(self) -> dict[str, Any]:
        """What each frame product holds, by product (``planes``, ``display``, ``lossless``)."""

    @abc.abstractmethod
    def exr_attributes(self) -> dict[str, Any]:
        """EXR header attributes shared by every frame."""

    @abc.abstractmethod
    def truth_stats(
        self, series: npt.NDArray[np.float64], *, mean: npt.NDArray[np.float64], long_run: float
    ) -> dict[str, Any]:
        """Ground-truth statistics of one ROI: its exact series (F, E) over the measured frames.

        The mean (``mean``, (E,): taken with every ROI's over axis 0, as the segment mean of
        the metrics is, so that the two are the same float), minimum and maximum are the
        series' (frames ``measure.start_frame`` to the last, what the metrics count);
        ``long_run`` is the light-side time average through the ROI's weights (the first
        exposure's, before its sensitivity), recorded under a name that says so.
        """

    def record(self) -> dict[str, Any]:
        """The sections of ``run.json`` that only this imaging has."""
        return {}

    def truth_means(
        self, truth: RoiTruth, h: list[npt.NDArray[np.float64]]
    ) -> npt.NDArray[np.float64]:
        """(F, n_roi, C) exact ROI series of a block of frames from its row integrals (S, F, R).

        By default the exact ROI means of each exposure times its sensitivity (C = E).
        """
        return truth.means(h, self.scene.sensitivities)

    @property
    def truth_columns(self) -> int:
        """C, the columns of :meth:`truth_means` per ROI."""
        return len(self.scene.camera.exposures_ms)

    def truth_labels(self, names: Sequence[str]) -> list[str]:
        """The ``groundtruth.csv`` column of each ROI's series (:attr:`truth_columns` each)."""
        return list(names)

    @property
    def truth_series(self) -> str:
        """What ``groundtruth.csv`` holds, as ``run.json`` records it."""
        return f"groundtruth.csv: exact ROI mean per frame ({self.unit}, float64)"

    def frame_attributes(self, k: int) -> dict[str, Any]:
        """EXR header attributes of frame ``k``."""
        cam = self.scene.camera
        return {
            "flickervideo.version": __version__,
            "flickervideo.scene": self.scene.name,
            "flickervideo.frame": int(k),
            "flickervideo.frame_start_s": float(cam.start_ms / 1000.0 + k / cam.fps),
            "flickervideo.exposure_ms": float(cam.exposure_ms),
            "flickervideo.line_time_us": float(cam.line_time_us),
            "framesPerSecond": frame_rate(cam.fps),
        }


class LinearY(Imaging):
    """An imaging whose display and lossless frames show its one linear plane ``Y``.

    Subclasses set ``white`` (the signal shown as full white on the display video) and
    ``white16`` (the signal coded 65535 in the lossless one).
    """

    white: float
    white16: float

    def display(self, planes: Planes) -> npt.NDArray[np.uint8]:  # noqa: D102
        transfer = self.scene.output.display.transfer
        return to_display(planes["Y"], white=self.white, transfer=transfer)

    def lossless(self, planes: Planes) -> npt.NDArray[np.uint16]:  # noqa: D102
        return to_display(planes["Y"], white=self.white16, transfer="linear", bits=16)


class AuImaging(LinearY):
    """The seed paper's arbitrary unit: one linear plane ``Y`` (level x ms x coverage).

    ``white`` is the signal shown as full white on the display video (the scene's, or the
    largest it can reach), ``white16`` the signal coded 65535 in the lossless one.
    """

    unit = "au"
    signal_unit = "au: integral of the light level over the exposure, time in ms"

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.white = scene.output.display.white_value or scene.max_signal_au() or 1.0
        self.white16 = scene.output.lossless_white or self.white

    def planes(self, plan: RenderPlan, k: int, h: Sequence[npt.NDArray[np.float64]]) -> Planes:  # noqa: D102
        return {"Y": compose(plan, h[0])}

    def contents(self) -> dict[str, Any]:  # noqa: D102
        return {
            "planes": "float32 channel Y, linear, au",
            "display": {
                "display_white_au": self.white,
                "transfer": self.scene.output.display.transfer,
                "mapping": "code = round(255 * oetf(clip(x / white, 0, 1)))",
            },
            "lossless": {
                "white_au": self.white16,
                "mapping": "code = round(65535 * clip(x / white, 0, 1))",
            },
        }

    def exr_attributes(self) -> dict[str, Any]:  # noqa: D102
        return {"flickervideo.unit": "au (level x ms)"}

    def truth_stats(  # noqa: D102
        self, series: npt.NDArray[np.float64], *, mean: npt.NDArray[np.float64], long_run: float
    ) -> dict[str, Any]:
        x = series[:, 0]
        return {
            "mean_au": float(mean[0]),
            "min_au": float(np.min(x)),
            "max_au": float(np.max(x)),
            "light_long_run_mean_au": long_run,
        }


@dataclass(frozen=True)
class _Sensor:
    """What the physical imaging computes once per run."""

    weights: npt.NDArray[np.float64]
    fixed: tuple[FixedPatterns | None, ...]
    white_balance: dict[str, float] | None
    merge: MergeLevels
    tone: ToneMapping


class PhysicalImaging(Imaging):
    """A physical camera: the sensor stage per exposure, then the ISP.

    ``weights`` (S, K) are the channel weights of each source and CFA kind (e-/s per unit
    level), ``fixed`` the fixed patterns of each exposure (None without noise: the mean chain
    uses none), ``white_balance`` the display gains (None without R, G and B), ``merge`` and
    ``tone`` the ISP's parameters.
    """

    unit = "e"
    signal_unit = "photo-electrons (expected) and DN (frames)"

    def __init__(self, scene: Scene, names: tuple[str, ...], state: _Sensor) -> None:
        assert scene.sensor is not None
        self.scene = scene
        self.names = names
        self.sensor = scene.sensor
        self.cfa: CFA = scene.sensor.cfa
        self.weights = state.weights
        self.fixed = state.fixed
        self.white_balance = state.white_balance
        self.merge = state.merge
        self.tone = state.tone

    def planes(self, plan: RenderPlan, k: int, h: Sequence[npt.NDArray[np.float64]]) -> Planes:
        """The sensor's outputs for frame ``k``.

        Each exposure's mean photo-electrons (composited, times its sensitivity) go through the
        pixel chain with their own noise and full well; the ISP merges the exposures (longest
        first), demosaics the merged mosaic and makes ``Y``.

        Returns
        -------
        dict
            ``raw.e0``, ``raw.e1``, ... (DN, as the ADC outputs them: companded if the scene
            says so), ``hdr`` (the merged mosaic, linear, in the longest exposure's DN above
            black), one plane per CFA kind (:data:`~flickervideo.isp.KIND_CHANNELS`), ``Y``.
        """
        cam, sens = self.scene.camera, self.scene.sensitivities
        out: Planes = {}
        linear = []
        for e, params in enumerate(self.sensor.pixels):
            electrons = compose(plan, h[e])
            if sens[e] != 1.0:
                electrons *= np.float32(sens[e])
            dn = expose(
                electrons,
                exposure_s=cam.exposures_ms[e] / 1000.0,
                params=params,
                fixed=self.fixed[e],
                # a noiseless pixel draws nothing: no stream made (0.03 ms an exposure and frame)
                rng=self.noise_rng(self.sensor.seed, k, e) if params.noise else None,
            )
            out[f"raw.e{e}"] = dn
            linear.append(linear_dn(dn, params))
        out.update(isp_planes(linear, cfa=self.cfa, merge=self.merge))
        return out

    def display(self, planes: Planes) -> npt.NDArray[np.uint8]:
        """The tone-mapped display frame: RGB uint8, or grey without R, G, B."""
        return tonemapped_codes(planes, self.tone)

    def lossless(self, planes: Planes) -> npt.NDArray[np.uint16]:  # noqa: D102
        return np.clip(planes["raw.e0"], 0, 65535).astype(np.uint16)

    def contents(self) -> dict[str, Any]:  # noqa: D102
        n_exp = len(self.sensor.pixels)
        return {
            "planes": "float32 channels "
            + ", ".join(f"raw.e{e}" for e in range(n_exp))
            + " (each exposure's raw mosaic, DN), hdr (merged mosaic, linear DN above black in "
            "the first exposure's scale), "
            + ", ".join(KIND_CHANNELS[k] for k in self.cfa.kinds)
            + " (demosaiced planes), Y",
            "display": {
                "content": "merged HDR, tone-mapped",
                "tonemap": self.scene.output.display.tonemap,
                "transfer": self.scene.output.display.transfer,
                "white_balance": self.white_balance,
            },
            "lossless": {"content": "raw.e0 codes (DN)"},
        }

    def exr_attributes(self) -> dict[str, Any]:  # noqa: D102
        cam, sens, pixels = self.scene.camera, self.scene.sensitivities, self.sensor.pixels
        out: dict[str, Any] = {
            "flickervideo.unit": "raw.e*: DN (ADC codes); hdr and planes: DN above black, in the "
            "first exposure's scale",
            "flickervideo.cfa": self.cfa.pattern,
            "flickervideo.cfa_tile": f"{self.cfa.tile.shape[0]}x{self.cfa.tile.shape[1]}",
            "flickervideo.black_level_dn": float(pixels[0].adc.black_level_dn),
            "flickervideo.adc_bits": int(pixels[0].adc.bits),
            "flickervideo.exposures": len(pixels),
        }
        for e, params in enumerate(pixels):
            out[f"flickervideo.exposure_ms.e{e}"] = float(cam.exposures_ms[e])
            out[f"flickervideo.offset_ms.e{e}"] = float(cam.offsets_ms[e])
            out[f"flickervideo.sensitivity.e{e}"] = float(sens[e])
            # the value raw.eN holds for a saturated pixel: companded, when the ADC compands
            out[f"flickervideo.saturation_dn.e{e}"] = saturation_code(params)
        return out

    def truth_stats(
        self, series: npt.NDArray[np.float64], *, mean: npt.NDArray[np.float64], long_run: float
    ) -> dict[str, Any]:
        """Per exposure: mean, minimum and maximum electrons of the series; full well; clipping.

        ``long_run`` is the first exposure's long-run mean photo-electrons before its
        sensitivity; exposure x sensitivity scale it to each exposure's
        (``light_long_run_mean_electrons``).
        """
        cam, sens, pixels = self.scene.camera, self.scene.sensitivities, self.sensor.pixels
        n = len(pixels)
        return {
            "mean_electrons": [float(v) for v in mean],
            "min_electrons": [float(np.min(series[:, e])) for e in range(n)],
            "max_electrons": [float(np.max(series[:, e])) for e in range(n)],
            "light_long_run_mean_electrons": [
                long_run * cam.exposures_ms[e] * sens[e] / cam.exposures_ms[0] for e in range(n)
            ],
            "full_well_e": [p.full_well_e for p in pixels],
            "saturates": [
                bool(np.max(series[:, e]) >= p.full_well_e) for e, p in enumerate(pixels)
            ],
        }

    def truth_labels(self, names: Sequence[str]) -> list[str]:
        """Each exposure's column, even with one exposure: ``<roi>.e<N>``."""
        return [f"{n}.e{e}" for n in names for e in range(len(self.sensor.pixels))]

    def record(self) -> dict[str, Any]:  # noqa: D102
        s = self.sensor
        return {
            "sensor": {
                "cfa": s.cfa.pattern,
                "kinds": list(s.cfa.kinds),
                "channel_weights_e_per_s_per_level": {
                    name: dict(zip(s.cfa.kinds, map(float, w), strict=True))
                    for name, w in zip(self.names, self.weights, strict=True)
                },
                "saturation_dn": [float(saturation_dn(p)) for p in s.pixels],
                "saturation_code": [saturation_code(p) for p in s.pixels],
                "seed": s.seed,
            }
        }


def physical_imaging(scene: Scene, names: tuple[str, ...]) -> PhysicalImaging:
    """The physical imaging of a scene whose visible sources are ``names`` (background first).

    Computes once per run: the channel weights (the camera equation through the CFA's filters
    and QE), the fixed patterns of each exposure (with noise), the D65 white balance, and the
    ISP's merge levels and tone mapping.
    """
    sensor = scene.sensor
    assert sensor is not None
    cam, sens = scene.camera, scene.sensitivities
    kinds = sensor.cfa.kinds
    filters = np.stack([sensor.filters[k] for k in kinds])
    spd_by_name = {lp.name: lp.spd for lp in scene.lights}
    spds = [scene.background.spd] + [spd_by_name[n] for n in names[1:]]
    zero = np.zeros_like(sensor.qe)
    weights = channel_weights(
        np.stack([zero if s is None else s for s in spds]),
        filters,
        sensor.qe,
        pixel_pitch_um=sensor.pixel_pitch_um,
        f_number=scene.optics.f_number,
        transmittance=scene.optics.transmittance,
    )  # (S, K) e-/s per unit level
    # without noise the pixel chain uses no fixed patterns (the mean chain): none are drawn,
    # which saves a configuration of an HD sweep some 0.05 s an exposure
    fixed = tuple(
        fixed_patterns((cam.height, cam.width), params, fixed_rng(sensor.seed, e))
        if params.noise
        else None
        for e, params in enumerate(sensor.pixels)
    )
    gains = d65_gains(filters, kinds, sensor.qe)
    # the merge's scales: the first exposure's exposure x sensitivity over each exposure's own
    ref = cam.exposures_ms[0] * sens[0]
    band = MergeSpec() if scene.hdr is None else scene.hdr.merge  # unused with one exposure
    merge = MergeLevels(
        ratios=tuple(ref / (t * g) for t, g in zip(cam.exposures_ms, sens, strict=True)),
        saturations=tuple(linear_saturation(p) for p in sensor.pixels),
        start=band.start,
        end=band.end,
    )
    display = scene.output.display
    tone = ToneMapping(
        gains=gains,
        ceiling=merge.ceiling,
        middle=display.middle_value or linear_saturation(sensor.pixels[0]),
        operator=display.tonemap,
        transfer=display.transfer,
    )
    return PhysicalImaging(scene, names, _Sensor(weights, fixed, gains, merge, tone))
