"""Luminance: the ``Y`` output of a camera, and the Rec. 709 weights of R, G and B.

Exports :data:`REC709_WEIGHTS`, :func:`rec709_luma` and :func:`luminance_plane`. The weights are
those of ITU-R BT.709-6, item 3.2 (Y = 0.2126 R + 0.7152 G + 0.0722 B); applied to camera RGB
they are a luminance-like channel, not colorimetry (the camera's primaries are not BT.709's).

References
----------
ITU-R BT.709-6 (06/2015), item 3.2 (derivation of the luminance signal).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["REC709_WEIGHTS", "luminance_plane", "rec709_luma"]

#: Weights of R, G and B in Y (ITU-R BT.709-6, item 3.2).
REC709_WEIGHTS = (0.2126, 0.7152, 0.0722)


def rec709_luma(r: npt.ArrayLike, g: npt.ArrayLike, b: npt.ArrayLike) -> npt.NDArray[Any]:
    """0.2126 R + 0.7152 G + 0.0722 B, in the dtype of the planes (float32 stays float32).

    Parameters
    ----------
    r, g, b : (...) array_like
        Linear planes of one shape.
    """
    wr, wg, wb = REC709_WEIGHTS
    return np.asarray(wr * np.asarray(r) + wg * np.asarray(g) + wb * np.asarray(b))


def luminance_plane(planes: Mapping[str, npt.NDArray[np.float32]]) -> npt.NDArray[np.float32]:
    """The ``Y`` output plane of demosaiced planes (by CFA kind).

    The clear plane ``C`` if there is one, else the Rec. 709 weights of R, G and B (camera RGB),
    else the mean of the planes.

    Parameters
    ----------
    planes : mapping of kind -> (R, C) float32 ndarray

    Returns
    -------
    (R, C) float32 ndarray
    """
    if "C" in planes:
        return planes["C"]
    if {"R", "G", "B"} <= set(planes):
        return rec709_luma(planes["R"], planes["G"], planes["B"]).astype(np.float32)
    return np.mean(np.stack(list(planes.values())), axis=0).astype(np.float32)
