"""What a render can do, checked when a scene is built: time resolution, sizes, memory.

Exports :func:`check_limits`, :func:`memory_estimate` and the limits themselves. ``validate``
builds the scene, so it refuses everything a render would refuse or die on:

- **time resolution**: float64 times carry about 16 digits, so the latest exposure edge of the
  video must keep them for its shortest time scale: ``ulp(t_max) <= 1e-6 x tau``, with ``tau``
  the shortest exposure, the line time (a rolling shutter) and the period of every periodic
  light. Beyond that (``start_ms: 1e300``, ``fps: 1e-9`` over many frames) the windows lose
  their meaning and the integrals with them;
- **signal range**: the largest signal the scene can reach (exposure x the brightest level the
  lights and background add up to) must stay far inside float32, the EXR frames' type;
- **blur**: ``optics.blur_sigma_px`` at most a quarter of the frame's shorter side;
- **formats**: what each output format refuses (:meth:`~flickervideo.io.writers.Writer.check`:
  H.264 frames of at most 16384 pixels a side, 16-bit lossless codes);
- **memory**: an estimate of what a render holds at once (frame planes, the lights' coverage
  boxes, a block of row integrals, the ROI truth), which must fit in this machine's memory.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..io.writers import WRITERS

__all__ = [
    "BLOCK_BYTES",
    "BLOCK_FRAMES",
    "MAX_SIGNAL",
    "TIME_RESOLUTION",
    "block_frames",
    "check_limits",
    "memory_estimate",
]

#: The finest time step, relative to the shortest time scale, that float64 must still resolve.
TIME_RESOLUTION = 1e-6
#: The largest signal (au, or the photo-electron scale) a scene may reach: far inside float32.
MAX_SIGNAL = 1e30
#: Bytes per pixel a render holds at once: frame planes in float32 and float64 temporaries
#: (au: the frame, its display and lossless codes; physical: per exposure the electrons, noise
#: draws and codes, the merge and the demosaiced planes). Measured on the shipped scenes with
#: some margin (see benchmarks/bench_scaling.py).
_BYTES_PER_PIXEL = {"au": 48, "physical": 64, "per_exposure": 40}
#: The most frames whose row integrals the renderer computes in one call.
BLOCK_FRAMES = 8
#: The most bytes of one block of row integrals (all exposures): with many lights a block
#: holds fewer frames, down to one.
BLOCK_BYTES = 64 * 2**20
#: What the interpreter and the libraries take before the first frame, bytes.
_BASE_BYTES = 250 * 2**20


def _machine_memory() -> int | None:
    try:
        return int(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def block_frames(sources: int, rows: int, exposures: int) -> int:
    """Frames per block of row integrals.

    :data:`BLOCK_FRAMES`, or fewer when a block of ``sources x frames x rows x exposures``
    float64 would exceed :data:`BLOCK_BYTES`.
    """
    per_frame = max(sources * rows * exposures * 8, 1)
    return max(1, min(BLOCK_FRAMES, BLOCK_BYTES // per_frame))


def memory_estimate(camera: Any, lights: Sequence[Any], *, rois: int, physical: bool) -> int:
    """Bytes a render of this scene holds at once (a bound, not an exact figure).

    Frame planes per pixel, every light's coverage box (float32 weights, plus float64 while
    composited), one block of row integrals per exposure (:func:`block_frames`, float64, with
    the light models' temporaries), the ROIs' truth rows, and the ROIs' exact series
    (frames x ROIs x exposures, float64), which the ground truth's metrics need whole at the
    end (with their temporaries): the one part that grows with the frame count.
    """
    pixels = camera.width * camera.height
    n_exp = len(camera.exposures_ms)
    per_pixel = _BYTES_PER_PIXEL["physical" if physical else "au"]
    if physical:
        per_pixel += _BYTES_PER_PIXEL["per_exposure"] * n_exp
    boxes = 0
    for lp in lights:
        x0, y0, x1, y1 = lp.shape.bbox()
        w = min(math.ceil(x1), camera.width) - max(math.floor(x0), 0)
        h = min(math.ceil(y1), camera.height) - max(math.floor(y0), 0)
        boxes += max(w, 0) * max(h, 0)
    sources = len(lights) + 1
    block = block_frames(sources, camera.height, n_exp)
    integrals = sources * block * camera.height * 8 * n_exp * 3
    truth = rois * camera.height * 8 * 4
    series = camera.frames * rois * n_exp * 8 * 4
    return _BASE_BYTES + pixels * per_pixel + boxes * 12 + integrals + truth + series


def _shortest_time(camera: Any, lights: Sequence[Any]) -> tuple[float, str]:
    """The shortest time scale of the video, s, and what it is."""
    scales = [(min(camera.exposures_ms) / 1000.0, "the shortest exposure")]
    if camera.line_time_us > 0:
        scales.append((camera.line_time_us * 1e-6, "the line time"))
    for name, light in lights:
        p = light.period_s
        if p is not None and math.isfinite(p) and p > 0:
            scales.append((float(p), f"the period of {name!r}"))
    return min(scales)


def _check_time(camera: Any, lights: Sequence[Any]) -> None:
    t_max = (
        abs(camera.start_ms) / 1000.0
        + (camera.frames - 1) / camera.fps
        + (camera.height - 1) * camera.line_time_us * 1e-6
        + max(o + e for o, e in zip(camera.offsets_ms, camera.exposures_ms, strict=True)) / 1000.0
    )
    tau, what = _shortest_time(camera, lights)
    step = float(np.spacing(np.float64(t_max))) if math.isfinite(t_max) else math.inf
    if not step <= TIME_RESOLUTION * tau:
        raise ParameterError(
            f"the video's last exposure ends at t = {t_max:.6g} s, where float64 time resolves "
            f"only {step:.3g} s, more than {TIME_RESOLUTION:g} of {what} ({tau:.6g} s): the "
            "integrals would lose their exactness; start earlier (camera.start_ms), use fewer "
            "frames or a higher frame rate"
        )


def check_limits(
    camera: Any,
    *,
    background: Any,
    lights: Sequence[Any],
    rois: int,
    physical: bool,
    formats: Sequence[str],
    blur_sigma_px: float,
    sensor: Any | None,
) -> None:
    """Check the limits of the module docstring.

    ``sensor`` is the scene's physical sensor (None in the paper's unit), for the formats'
    checks.

    Raises
    ------
    ParameterError
        Whose ``param`` is the key at fault (``camera.start_ms``, ``optics.blur_sigma_px``,
        ...).
    """
    named = [("background", background.source), *((lp.name, lp.source) for lp in lights)]
    try:
        _check_time(camera, named)
    except ParameterError as exc:  # blame what makes the time large: the start or the length
        late = abs(camera.start_ms) / 1000.0 >= (camera.frames - 1) / camera.fps
        raise ParameterError.of("camera.start_ms" if late else "camera.frames", str(exc)) from None
    shorter = min(camera.width, camera.height)
    if blur_sigma_px > shorter / 4:
        raise ParameterError.of(
            "optics.blur_sigma_px",
            f"must be at most a quarter of the frame's shorter side ({shorter / 4:g} px for "
            f"{camera.width}x{camera.height}), got {blur_sigma_px:g}",
        )
    if not physical:
        top = max(camera.exposures_ms) * (
            background.level * float(background.source.maximum())
            + sum(float(lp.source.maximum()) for lp in lights)
        )
        if not top <= MAX_SIGNAL:
            raise ParameterError.of(
                "background.level",
                f"the largest signal the scene reaches, {top:.3g} au, exceeds {MAX_SIGNAL:g} "
                "(the frames are float32): lower the levels",
            )
    try:
        for f in formats:
            WRITERS[f].check(camera=camera, sensor=sensor)
    except ParameterError as exc:
        raise ParameterError.of("output.formats", str(exc)) from None
    need = memory_estimate(camera, lights, rois=rois, physical=physical)
    have = _machine_memory()
    if have is not None and need > 0.8 * have:
        series = camera.frames * rois * len(camera.exposures_ms) * 8 * 4
        raise ParameterError.of(
            "camera.frames" if series > need / 2 else "camera",
            f"a render needs about {need / 2**30:.1f} GiB of memory ({camera.width}x"
            f"{camera.height} x {camera.frames} frames, {len(lights)} lights, {rois} ROIs), more "
            f"than this machine's {have / 2**30:.1f} GiB allows; use a smaller frame, fewer "
            "lights, or fewer frames or ROIs (the ROIs' exact series grows with the frames)",
        )
