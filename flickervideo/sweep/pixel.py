"""The exposure series of a batch of configurations: windows, exact integrals, the pixel.

Exports :class:`Batch` and :func:`series`. For b configurations at once, with arrays laid out
(configuration, row, exposure, frame) so that each configuration's frames are contiguous:

1. the windows of every frame k, ROI row r and exposure e (the renderer's formula,
   :func:`~flickervideo.timing.window_start`);
2. the light's exact integral over each window, in the paper's unit (level x ms), averaged over
   the ROI's rows (one row: taken as it is);
3. the pixel of each exposure: its gain (the pixel's sensitivity x the exposure's), optional shot
   and read noise (in electrons, seeded per configuration id), the full-well clip
   (:func:`~flickervideo.sensor.simple.paper_exposure`);
4. with several exposures, the alpha blend (:func:`~flickervideo.isp.merge.paper_merge`).

Steps 3 and 4 are the functions a scene's ``sensor: {model: paper}`` renders with
(:mod:`flickervideo.render.paper`): the sweep and the render are one camera.

A reference patch goes through the same pixel: :func:`references` gives the signal a DC light
of a given level makes, exposure by exposure and merged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..isp.merge import paper_merge
from ..light.base import Light
from ..sensor.hdr import sequential_offsets
from ..sensor.simple import clip_full_well, paper_noise, scale
from ..timing import window_start

__all__ = ["Batch", "hdr_offsets", "reference_signal", "saturation_level", "series"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Batch:
    """The camera and pixel of b configurations, one value (or array of b) per parameter.

    ``exposures_ms``, ``offsets_ms``, ``gains`` and ``full_wells`` hold one entry per exposure;
    ``merge`` is (start, end) of the blend; ``noise`` is (electrons per au, read noise e-,
    seed) or None; ``ids`` the configuration ids (noise streams are keyed by them).
    """

    ids: npt.NDArray[np.int64]
    fps: Any
    frames: int
    start_ms: Any
    line_time_us: Any
    rows: tuple[int, int]
    exposures_ms: tuple[Any, ...]
    offsets_ms: tuple[Any, ...]
    gains: tuple[Any, ...]
    full_wells: tuple[Any, ...]
    merge: tuple[Any, Any] | None
    noise: tuple[Any, Any, int] | None

    @property
    def size(self) -> int:
        """The number of configurations b."""
        return int(self.ids.size)

    def column(self, value: Any) -> FloatArray:
        """``value`` as a (b, 1, 1, 1) array, to broadcast over (row, exposure, frame).

        A value shared by the batch is (1, 1, 1, 1), so that what it makes is computed once.
        """
        v = np.asarray(value, dtype=np.float64)
        if v.ndim == 0:
            return v.reshape(1, 1, 1, 1)
        return np.broadcast_to(v, (self.size,)).reshape(-1, 1, 1, 1)

    def columns(self, values: tuple[Any, ...]) -> FloatArray:
        """Several values side by side on the exposure axis: (b or 1, 1, E, 1)."""
        cols = [self.column(v) for v in values]
        m = max(c.shape[0] for c in cols)
        return np.concatenate([np.broadcast_to(c, (m, 1, 1, 1)) for c in cols], axis=2)


def hdr_offsets(
    exposures_ms: tuple[Any, ...], timing: str, gap_us: Any, offsets_ms: Any
) -> tuple[Any, ...]:
    """Each exposure's start in the row's time, ms: the modes of ``sensor.hdr``, elementwise."""
    if timing == "explicit":
        return tuple(offsets_ms)
    if timing == "simultaneous":
        return tuple(0.0 * e for e in exposures_ms)
    return tuple(1000.0 * o for o in sequential_offsets([e / 1000.0 for e in exposures_ms],
                                                       np.asarray(gap_us) * 1e-6))  # fmt: skip


def _windows(batch: Batch) -> tuple[FloatArray, FloatArray]:
    """Starts (b or 1, R, E, F) and ends (b, R, E, F) of every window, s.

    The starts depend on the camera's timing alone: when the batch shares it, they are
    computed once and broadcast.
    """
    k = np.arange(batch.frames, dtype=np.float64).reshape(1, 1, 1, -1)
    r = np.arange(*batch.rows, dtype=np.float64).reshape(1, -1, 1, 1)
    exp = batch.columns(tuple(np.asarray(e) / 1000.0 for e in batch.exposures_ms))
    off = batch.columns(tuple(np.asarray(o) / 1000.0 for o in batch.offsets_ms))
    t0 = window_start(
        k,
        r,
        fps=batch.column(batch.fps),
        offset_s=off,
        line_time_s=batch.column(batch.line_time_us) * 1e-6,
        start_s=batch.column(batch.start_ms) / 1000.0,
    )
    return t0, t0 + exp


def _noisy(x: FloatArray, batch: Batch, e: int) -> FloatArray:
    """Shot (Poisson) and read (normal) noise in electrons, one generator per config id."""
    assert batch.noise is not None
    k_e, read, seed = batch.noise
    k = np.broadcast_to(np.asarray(k_e, dtype=np.float64), (batch.size,))
    sigma = np.broadcast_to(np.asarray(read, dtype=np.float64), (batch.size,))
    out = np.empty_like(x)
    for i, cid in enumerate(batch.ids):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(int(cid), e)))
        out[i] = paper_noise(x[i], electrons_per_au=k[i], read_noise_e=sigma[i], rng=rng)
    return out


def series(light: Light, batch: Batch) -> FloatArray:
    """(b, F) signal of each configuration, au after the pixel (and the merge).

    ``light`` is a batched light whose parameters have shape (b, 1, 1, 1) (or a scalar light).
    """
    t0, t1 = _windows(batch)
    au = 1000.0 * np.asarray(light.integral(t0, t1), dtype=np.float64)
    signal = au[:, 0] if au.shape[1] == 1 else au.mean(axis=1)  # (b, E, F)
    per_exposure = []
    for e in range(signal.shape[1]):
        # the steps of sensor.simple.paper_exposure, with one noise stream per configuration
        x = scale(signal[:, e], _col(batch.gains[e]))
        if batch.noise is not None:
            x = _noisy(x, batch, e)
        per_exposure.append(clip_full_well(x, _col(batch.full_wells[e])))
    return _merged(per_exposure, batch)


def _merged(per_exposure: list[FloatArray], batch: Batch) -> FloatArray:
    if len(per_exposure) == 1:
        return per_exposure[0]
    assert batch.merge is not None
    start, end = batch.merge
    return paper_merge(
        per_exposure,
        exposures_ms=[_col(t) for t in batch.exposures_ms],
        sensitivities=[_col(g) for g in batch.gains],
        full_wells=[_col(fw) for fw in batch.full_wells],
        start=_col(start),
        end=_col(end),
    )


def _col(value: Any) -> Any:
    """A per-configuration array as a column (b, 1) against (b, F); scalars stay scalars."""
    v = np.asarray(value, dtype=np.float64)
    return v.reshape(-1, 1) if v.ndim else float(v)


def reference_signal(level: Any, batch: Batch) -> FloatArray:
    """(b,) signal of a DC light at ``level`` through the same pixel and merge (no noise).

    One exposure: min(gain x exposure x level, full well); several: each so, then merged.
    """
    lv = np.broadcast_to(np.asarray(level, dtype=np.float64).reshape(-1), (batch.size,))
    per_exposure = []
    for t, g, fw in zip(batch.exposures_ms, batch.gains, batch.full_wells, strict=True):
        v = np.minimum(np.asarray(g) * np.asarray(t) * lv, fw)
        per_exposure.append(np.asarray(v, dtype=np.float64).reshape(-1, 1))
    return _merged(per_exposure, batch)[:, 0]


def saturation_level(batch: Batch) -> FloatArray:
    """(b,) the largest signal: the full well, or merged, the last exposure's times its ratio."""
    if len(batch.exposures_ms) == 1:
        return np.broadcast_to(np.asarray(batch.full_wells[0], dtype=np.float64), (batch.size,))
    ref = batch.exposures_ms[0] * np.asarray(batch.gains[0])
    ratio = ref / (batch.exposures_ms[-1] * np.asarray(batch.gains[-1]))
    top = np.asarray(batch.full_wells[-1]) * ratio
    return np.broadcast_to(np.asarray(top, dtype=np.float64), (batch.size,))
