"""The imaging of a scene with the seed paper's pixel (``sensor: {model: paper}``).

Exports :class:`PaperImaging`. The row integrals and coverage are the au path's (the light's
integral over each row's exposure, level x ms, times coverage); each exposure then goes through
the paper pixel of :mod:`flickervideo.sensor.simple` (sensitivity, optional shot and read noise,
the full-well clip) and several exposures are merged by
:func:`~flickervideo.isp.merge.paper_merge`: the functions a sweep's series is made with
(:mod:`flickervideo.sweep.pixel`), so that the render and the sweep are one camera.

The noise of frame k and exposure e draws from its own generator,
:func:`~flickervideo.sensor.noise.frame_rng` (seed, k, e), as the physical render's does: a
frame does not depend on the threads or on the order in which frames are made (a window of a
windowed render, :mod:`~flickervideo.render.window`, draws from its own,
:func:`~flickervideo.sensor.noise.window_rng`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..isp.merge import paper_merge
from ..scene.model import PaperSensor, Scene
from ..sensor.simple import clip_full_well, paper_exposure, scale
from .compose import compose
from .imaging import LinearY, Planes

if TYPE_CHECKING:
    from .plan import RenderPlan
    from .truth import RoiTruth

__all__ = ["PaperImaging"]

#: What groundtruth.csv holds in a paper render, recorded in run.json.
TRUTH_SERIES = (
    "groundtruth.csv, float64: column <roi> is the model signal, au after sensitivity: the "
    "noiseless paper pixel (sensitivity, full-well clip, merge) applied to the ROI's exact mean "
    "light integral of each exposure, as a sweep's series is made (the mean of the noiseless "
    "frames where the ROI's pixels see one signal, or the pixel is linear over their values); "
    "<roi>.au.e<N> is the light's exact ROI mean of exposure N, au = level x ms x coverage, "
    "before sensitivity"
)


class PaperImaging(LinearY):
    """The seed paper's pixel: per exposure sensitivity, noise and clip, then the alpha blend.

    ``white`` is the signal shown as full white on the display video (the scene's, or the
    largest the model can give), ``white16`` the signal coded 65535 in the lossless one.
    """

    unit = "au"
    signal_unit = (
        "au after the paper pixel: the integral of the light level over the exposure (ms) times "
        "coverage, times the sensitivity, with noise, clipped at the full well (merged: in the "
        "first exposure's scale)"
    )

    def __init__(self, scene: Scene) -> None:
        assert scene.paper is not None
        self.scene = scene
        self.pixel: PaperSensor = scene.paper
        top = self._largest()
        auto = top if math.isfinite(top) and top > 0 else 1.0
        self.white = scene.output.display.white_value or auto
        self.white16 = scene.output.lossless_white or self.white

    @property
    def exposures(self) -> int:
        """The number of exposures of a frame."""
        return len(self.pixel.gains)

    def _merge(self, signals: Sequence[npt.NDArray[np.float64]]) -> npt.NDArray[np.float64]:
        p = self.pixel
        return paper_merge(
            signals,
            exposures_ms=self.scene.camera.exposures_ms,
            sensitivities=p.gains,
            full_wells=p.full_wells_au,
            start=p.merge[0],
            end=p.merge[1],
        )

    def model(self, au: Sequence[npt.NDArray[np.float64]]) -> npt.NDArray[np.float64]:
        """The noiseless model signal of each exposure's light integral ``au`` (au), merged."""
        p = self.pixel
        per = [
            clip_full_well(scale(np.asarray(x, dtype=np.float64), g), w)
            for x, g, w in zip(au, p.gains, p.full_wells_au, strict=True)
        ]
        return self._merge(per)

    def _largest(self) -> float:
        """The largest signal the model gives: the brightest level through every exposure."""
        cam = self.scene.camera
        top = self.scene.max_signal_au() / cam.exposure_ms  # the brightest level
        if not math.isfinite(top):
            return top
        au = [np.array([t * top]) for t in cam.exposures_ms]
        return float(self.model(au)[0])

    def planes(self, plan: RenderPlan, k: int, h: Sequence[npt.NDArray[np.float64]]) -> Planes:
        """The model's signal of frame ``k``.

        Returns
        -------
        dict
            ``Y``: the model signal (merged with several exposures), au after sensitivity;
            with several exposures also ``au.e0``, ``au.e1``, ...: each exposure's signal
            (sensitivity, noise, clip), float32.
        """
        p = self.pixel
        per = []
        for e in range(self.exposures):
            x = compose(plan, h[e]).astype(np.float64)
            rng = None if p.noise is None else self.noise_rng(p.seed, k, e)
            per.append(paper_exposure(x, sensitivity=p.gains[e], full_well=p.full_wells_au[e],
                                      noise=p.noise, rng=rng))  # fmt: skip
        out: Planes = {}
        if self.exposures > 1:
            out = {f"au.e{e}": x.astype(np.float32) for e, x in enumerate(per)}
        out["Y"] = self._merge(per).astype(np.float32)
        return out

    def contents(self) -> dict[str, Any]:  # noqa: D102
        each = ", ".join(f"au.e{e}" for e in range(self.exposures))
        planes = "float32 channel Y, linear: the paper pixel's signal, au after sensitivity"
        if self.exposures > 1:
            planes = (
                f"float32 channels {each} (each exposure's signal: sensitivity, noise, full-well "
                "clip, au) and Y (their alpha-blend merge, in the first exposure's scale)"
            )
        return {
            "planes": planes,
            "display": {
                "display_white_au": self.white,
                "transfer": self.scene.output.display.transfer,
                "mapping": "code = round(255 * oetf(clip(Y / white, 0, 1)))",
            },
            "lossless": {
                "white_au": self.white16,
                "mapping": "code = round(65535 * clip(Y / white, 0, 1))",
            },
        }

    def exr_attributes(self) -> dict[str, Any]:  # noqa: D102
        cam, p = self.scene.camera, self.pixel
        out: dict[str, Any] = {
            "flickervideo.unit": "au after the paper pixel (level x ms x coverage x sensitivity)",
            "flickervideo.sensor_model": "paper",
            "flickervideo.exposures": self.exposures,
        }
        for e in range(self.exposures):
            out[f"flickervideo.exposure_ms.e{e}"] = float(cam.exposures_ms[e])
            out[f"flickervideo.offset_ms.e{e}"] = float(cam.offsets_ms[e])
            out[f"flickervideo.sensitivity.e{e}"] = float(p.gains[e])
            out[f"flickervideo.full_well_au.e{e}"] = float(p.full_wells_au[e])
        # measure reads the level of the plane it measures (the sweep's "saturated" rule)
        for plane, level in self.saturation().items():
            out[f"flickervideo.saturation_au.{plane}"] = level
        return out

    def saturation(self) -> dict[str, float]:
        """The signal at which each plane saturates, au, for the planes that can.

        Each exposure's plane at its full well; ``Y`` where the last exposure reaches its full
        well: that full well times the exposure's ratio to the first (one exposure: its full
        well), as the sweep's :func:`~flickervideo.sweep.pixel.saturation_level` states it.
        """
        p, cam = self.pixel, self.scene.camera
        out: dict[str, float] = {}
        if self.exposures > 1:
            out = {f"au.e{e}": w for e, w in enumerate(p.full_wells_au) if math.isfinite(w)}
        ratio = cam.exposures_ms[0] * p.gains[0] / (cam.exposures_ms[-1] * p.gains[-1])
        top = p.full_wells_au[-1] * (ratio if self.exposures > 1 else 1.0)
        if math.isfinite(top):
            out["Y"] = float(top)
        return out

    def truth_means(
        self, truth: RoiTruth, h: list[npt.NDArray[np.float64]]
    ) -> npt.NDArray[np.float64]:
        """(F, n_roi, 1 + E): the noiseless model signal, then each exposure's light au."""
        au = truth.means(h, (1.0,) * self.exposures)  # (F, n_roi, E)
        model = self.model([au[:, :, e] for e in range(self.exposures)])
        return np.concatenate([model[:, :, None], au], axis=2)

    @property
    def truth_columns(self) -> int:  # noqa: D102
        return 1 + self.exposures

    def truth_labels(self, names: Sequence[str]) -> list[str]:  # noqa: D102
        return [x for n in names for x in (n, *(f"{n}.au.e{e}" for e in range(self.exposures)))]

    @property
    def truth_series(self) -> str:  # noqa: D102
        return TRUTH_SERIES

    def truth_stats(
        self, series: npt.NDArray[np.float64], *, mean: npt.NDArray[np.float64], long_run: float
    ) -> dict[str, Any]:
        """The model signal's mean, minimum and maximum; each exposure's light and full well.

        ``mean_au``, ``min_au`` and ``max_au`` are the model signal's (column 0: what
        ``measure`` of the render measures, noise aside); ``light_mean_au`` each exposure's
        light integral before sensitivity; ``saturates`` whether an exposure's noiseless signal
        reaches its full well in a measured frame.
        """
        x, p = series[:, 0], self.pixel
        light = series[:, 1:]
        return {
            "mean_au": float(mean[0]),
            "min_au": float(np.min(x)),
            "max_au": float(np.max(x)),
            "light_mean_au": [float(v) for v in mean[1:]],
            "light_long_run_mean_au": long_run,
            "full_well_au": [float(w) for w in p.full_wells_au],
            "saturates": [
                bool(np.max(g * light[:, e]) >= w)
                for e, (g, w) in enumerate(zip(p.gains, p.full_wells_au, strict=True))
            ],
        }

    def record(self) -> dict[str, Any]:  # noqa: D102
        p = self.pixel
        noise = None
        if p.noise is not None:
            noise = {
                "electrons_per_au": p.noise[0],
                "read_noise_e": p.noise[1],
                "model": "Poisson(x electrons_per_au) + read_noise_e N(0, 1), over "
                "electrons_per_au; frame k, exposure e drawn from SeedSequence(seed, "
                "spawn_key=(0, k, e))",
            }
        return {
            "sensor": {
                "model": "paper",
                "sensitivity": list(p.gains),
                "full_well_au": list(p.full_wells_au),
                "noise": noise,
                "merge": {"method": "alpha", "start": p.merge[0], "end": p.merge[1]},
                "seed": p.seed,
                "display_white_au": self.white,
            }
        }
