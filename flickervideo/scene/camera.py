"""The camera of a scene: geometry and the timing of every row and exposure.

Exports :func:`build_camera` and :func:`check_hdr_order`. The line time is the file's, or
1 / (fps (height + vblank_rows)); with an HDR section its exposures replace
``camera.exposure_ms`` and the timing mode places them; the timing stage checks that every
exposure and the readout fit a frame period.
"""

from __future__ import annotations

from ..config.keys import Key, parse_key
from ..config.yaml import Where
from ..errors import ParameterError
from ..isp.merge import check_merge
from ..sensor.hdr import exposure_offsets
from .model import Camera
from .spec import HDRSpec, SceneFile

__all__ = ["build_camera", "check_hdr_order"]


def build_camera(spec: SceneFile, where: Where) -> Camera:
    """The camera of a validated scene file; refusals name their key."""
    c, hdr = spec.camera, spec.hdr
    line_time = c.line_time_us
    if line_time is None:
        line_time = 1e6 / (c.fps * (c.height + c.vblank_rows))
    if hdr is not None:
        exposures = tuple(e.exposure_ms for e in hdr.exposures)
        if c.exposure_ms is not None and c.exposure_ms != exposures[0]:
            raise where.error(
                ["camera", "exposure_ms"],
                f"{c.exposure_ms:g} ms differs from the first HDR exposure ({exposures[0]:g} "
                "ms); the HDR exposures replace it: remove camera.exposure_ms or make them equal",
            )
        offsets = _hdr_offsets(hdr, exposures, where)
    elif c.exposure_ms is None:
        raise where.error(["camera", "exposure_ms"], "is required (or give an hdr section)")
    else:
        exposures, offsets = (c.exposure_ms,), (0.0,)
    cam = Camera(
        width=c.width,
        height=c.height,
        fps=c.fps,
        frames=c.frames,
        exposure_ms=exposures[0],
        line_time_us=float(line_time),
        start_ms=c.start_ms,
        vblank_rows=c.vblank_rows,
        exposures_ms=exposures,
        offsets_ms=offsets,
    )
    try:  # the timing stage checks that each exposure and the readout fit a frame period
        timing = cam.timing()
    except ParameterError as exc:
        if hdr is None:
            raise where.error(["camera", "exposure_ms"], exc.detail) from None
        i = parse_key(exc.param or "exposures_s[0]")[1]
        raise where.error(["hdr", "exposures", i], exc.detail, line=["hdr", "exposures"]) from None
    try:
        timing.check_readout(cam.height)
    except ParameterError as exc:
        raise where.error(["camera", "line_time_us"], exc.detail) from None
    return cam


def _hdr_offsets(hdr: HDRSpec, exposures: tuple[float, ...], where: Where) -> tuple[float, ...]:
    """The start of each HDR exposure in the row's time, ms; refused where it cannot be."""
    n, given = len(exposures), hdr.offsets_ms
    parts: list[Key] = ["hdr", "offsets_ms"] if given is not None else ["hdr", "timing"]
    if hdr.timing == "explicit" and given is None:
        raise where.error(
            ["hdr", "offsets_ms"],
            f"timing 'explicit' needs offsets_ms: the start of each exposure in the row's time, "
            f"ms, one per exposure ({n})",
            line=parts,
        )
    if hdr.timing == "explicit" and given is not None and len(given) != n:
        raise where.error(
            ["hdr", "offsets_ms"], f"must hold one offset per exposure ({n}), got {len(given)}"
        )
    if hdr.timing != "explicit" and given is not None:
        raise where.error(
            ["hdr", "offsets_ms"], f"applies to timing 'explicit' only, not {hdr.timing!r}"
        )
    try:
        offs = exposure_offsets(
            [e / 1000.0 for e in exposures],
            timing=hdr.timing,
            gap_s=hdr.gap_us * 1e-6,
            offsets_s=None if given is None else [o / 1000.0 for o in given],
        )
    except ParameterError as exc:
        raise where.error(["hdr"], str(exc)) from None
    return tuple(1000.0 * o for o in offs)


def check_hdr_order(hdr: HDRSpec, where: Where) -> None:
    """Exposures listed most exposed first, and a valid merge band.

    The merge is chained from the most to the least exposed (exposure x sensitivity).
    """
    sizes = [e.exposure_ms * e.sensitivity for e in hdr.exposures]
    for i in range(1, len(sizes)):
        if sizes[i] > sizes[i - 1]:
            raise where.error(
                ["hdr", "exposures", i],
                f"exposure x sensitivity {sizes[i]:g} ms exceeds the previous exposure's "
                f"{sizes[i - 1]:g} ms: list the exposures longest first",
            )
    try:
        check_merge(hdr.merge.start, hdr.merge.end)
    except ParameterError as exc:
        raise where.error(["hdr", "merge"], str(exc)) from None
