"""The image-processing steps of one frame, in order: merge, demosaic, luminance, display.

Exports :data:`KIND_CHANNELS`, :class:`MergeLevels`, :class:`ToneMapping`, :func:`isp_planes`
and :func:`tonemapped_codes`. The renderer calls them on each frame's raw exposures, after the
sensor stage; each step is a function of its own module (:mod:`~flickervideo.isp.merge`,
:mod:`~flickervideo.isp.demosaic`, :mod:`~flickervideo.isp.luminance`,
:mod:`~flickervideo.isp.white_balance`, :mod:`~flickervideo.isp.tonemap`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ..sensor.cfa import CFA
from .demosaic import demosaic
from .luminance import luminance_plane
from .merge import alpha_merge
from .tonemap import tonemap_codes
from .white_balance import balance

__all__ = ["KIND_CHANNELS", "MergeLevels", "ToneMapping", "isp_planes", "tonemapped_codes"]

#: EXR channel of each CFA kind's demosaiced plane ("Y" is the luminance output, so yellow is "Ye").
KIND_CHANNELS = {"R": "R", "G": "G", "B": "B", "C": "C", "Y": "Ye", "M": "M", "T": "T", "I": "I"}


@dataclass(frozen=True)
class MergeLevels:
    """The alpha merge's parameters: per exposure a ratio and a linear saturation (DN above black).

    ``ratios[e]`` is the first exposure's exposure x sensitivity over exposure e's; ``start`` and
    ``end`` are the blend band (:func:`~flickervideo.isp.alpha_merge`).
    """

    ratios: tuple[float, ...]
    saturations: tuple[float, ...]
    start: float
    end: float

    @property
    def ceiling(self) -> float:
        """The largest merged signal: the shortest exposure's saturation times its ratio."""
        return self.saturations[-1] * self.ratios[-1]


@dataclass(frozen=True)
class ToneMapping:
    """How a merged frame is shown: white balance, tone map and transfer curve.

    ``gains`` are the white-balance gains of R, G, B (None: show ``Y`` in grey); ``ceiling`` the
    merged signal's maximum (:attr:`MergeLevels.ceiling`); ``middle`` the signal shown at mid
    display level; ``operator`` and ``transfer`` as :func:`~flickervideo.isp.tonemap_codes`.
    """

    gains: Mapping[str, float] | None
    ceiling: float
    middle: float
    operator: str
    transfer: str | float


def isp_planes(
    linear: Sequence[npt.NDArray[np.float32]], *, cfa: CFA, merge: MergeLevels
) -> dict[str, npt.NDArray[np.float32]]:
    """Merge a frame's exposures, demosaic the merged mosaic and make its ``Y`` plane.

    Parameters
    ----------
    linear : sequence of (R, C) float32 ndarray, DN above black
        Each exposure's linear mosaic, longest first.
    cfa : CFA
    merge : MergeLevels

    Returns
    -------
    dict
        ``hdr`` (the merged mosaic, in the longest exposure's DN), one plane per CFA kind
        (:data:`KIND_CHANNELS`), and ``Y``.
    """
    if len(linear) == 1:
        merged = np.asarray(linear[0], dtype=np.float32)
    else:
        merged = alpha_merge(
            linear,
            ratios=merge.ratios,
            saturations=merge.saturations,
            start=merge.start,
            end=merge.end,
        )
    out = {"hdr": merged}
    planes = demosaic(merged, cfa)
    for kind, plane in planes.items():
        out[KIND_CHANNELS[kind]] = plane
    out["Y"] = luminance_plane(planes)
    return out


def tonemapped_codes(
    channels: Mapping[str, npt.NDArray[np.float32]], mapping: ToneMapping
) -> npt.NDArray[np.uint8]:
    """The 8-bit display frame: RGB (R, C, 3) when white-balanced, else grey (R, C)."""
    if mapping.gains is not None:
        signal = balance(channels, mapping.gains, ceiling=mapping.ceiling)
    else:
        signal = channels["Y"]
    return tonemap_codes(
        signal, middle=mapping.middle, operator=mapping.operator, transfer=mapping.transfer
    )
