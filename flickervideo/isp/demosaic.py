"""Demosaicing: every channel kind of a CFA interpolated to full resolution.

Exports :func:`demosaic`.

Demosaicing is normalised-convolution bilinear interpolation, which works for any pattern and on
float data (OpenCV's Bayer conversions take only 8- and 16-bit input; our HDR data are float with
up to 24 bits of range). For each kind k with site mask m_k:

    value_k = (K * (raw m_k)) / (K * m_k),   and value_k = raw at the sites of k,

with ``*`` the 2-D filter ``cv2.filter2D`` (border ``BORDER_REFLECT_101``) and K the separable
tent kernel of half-width p, K = t t^T with t[d] = (p - |d|) / p for |d| < p. For p = 2 this is
``[[1, 2, 1], [2, 4, 2], [1, 2, 1]] / 4``, which on a Bayer tile is exactly bilinear interpolation
(OpenCV's ``COLOR_Bayer**2RGB``: G at an R or B site is the mean of its four neighbours, R at a B
site the mean of its four diagonal neighbours, R at a G site the mean of its two R neighbours).
p is chosen per kind as the smallest value for which every pixel of the image has a site of the
kind within the (2p - 1) x (2p - 1) window: 1 for a kind present everywhere (mono), 2 for every
kind of every 2x2 tile, up to 4 for a sparse kind of a 4x4 tile (the window then holds every tile
position, so a value always exists). The result is a weighted mean of the nearby sites of the
kind; it reproduces a linear signal exactly where the sites lie symmetrically about the pixel
(rectangular and checkerboard site lattices: every kind of every named pattern), and shifts it by
up to a pixel for other lattices (the diagonal R and B sites of a 4x4 RGB-IR tile).

References
----------
OpenCV ``cvtColor`` documentation, "Bayer -> RGB" conversions.
"""

from __future__ import annotations

import functools

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError
from ..sensor.cfa import CFA

__all__ = ["demosaic"]


def _tent(p: int) -> npt.NDArray[np.float32]:
    t = (p - np.abs(np.arange(-p + 1, p, dtype=np.float64))) / p
    return np.outer(t, t).astype(np.float32)


@functools.lru_cache(maxsize=32)  # a windowed render images windows of many sizes
def _demosaic_setup(
    cfa: CFA, height: int, width: int
) -> tuple[tuple[npt.NDArray[np.bool_], npt.NDArray[np.float32], npt.NDArray[np.float32]], ...]:
    """Per kind: site mask, kernel and the filtered mask (the denominator). Cached, read-only."""
    import cv2  # heavy: loaded on first use

    index = cfa.index_map(height, width)
    out = []
    for i in range(len(cfa.kinds)):
        sites = index == i
        mask = sites.astype(np.float32)
        for p in range(1, cfa.size + 1):
            kernel = _tent(p)
            den = np.asarray(
                cv2.filter2D(mask, -1, kernel, borderType=cv2.BORDER_REFLECT_101), np.float32
            )
            if den.min() > 1e-6:  # every pixel sees a site; exact zeros otherwise
                break
        else:  # pragma: no cover - p = tile size always succeeds on an image >= one tile
            raise AssertionError((cfa, height, width))
        for a in (sites, kernel, den):
            a.setflags(write=False)
        out.append((sites, kernel, den))
    return tuple(out)


def demosaic(raw: npt.ArrayLike, cfa: CFA) -> dict[str, npt.NDArray[np.float32]]:
    """Interpolate every kind of the CFA to full resolution (normalised-convolution bilinear).

    Parameters
    ----------
    raw : (..., H, W) array_like
        A mosaicked frame in any linear unit (DN, electrons); H and W at least the tile side.
        Leading axes are demosaicked one image at a time.
    cfa : CFA

    Returns
    -------
    dict of kind -> (..., H, W) ndarray of float32
        One image per kind, in :attr:`CFA.kinds` order. At a kind's own sites the value is the
        raw value exactly. A NaN or inf in ``raw`` spreads to the interpolated values of its own
        kind within the kernel's window only.

    Notes
    -----
    The method is in the module docstring. It equals OpenCV's bilinear ``COLOR_Bayer**2RGB`` in
    the interior for the Bayer patterns; at the image border OpenCV uses its own rule.
    """
    arr = np.asarray(raw, dtype=np.float32)
    if arr.ndim < 2:
        raise ParameterError(f"raw must have at least 2 axes (row, col), got {arr.ndim}")
    h, w = arr.shape[-2:]
    if h < cfa.size or w < cfa.size:
        raise ParameterError(
            f"raw must be at least one CFA tile ({cfa.size}x{cfa.size}), got {h}x{w}"
        )
    import cv2  # heavy: loaded on first use

    setup = _demosaic_setup(cfa, h, w)
    out = {k: np.empty(arr.shape, dtype=np.float32) for k in cfa.kinds}
    for lead in np.ndindex(arr.shape[:-2]):
        img = arr[lead]
        for kind, (sites, kernel, den) in zip(cfa.kinds, setup, strict=True):
            num = cv2.filter2D(
                np.where(sites, img, np.float32(0)), -1, kernel, borderType=cv2.BORDER_REFLECT_101
            )
            value = out[kind][lead]
            np.divide(num, den, out=value)
            value[sites] = img[sites]
    return out
