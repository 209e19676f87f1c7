"""White balance: per-channel gains that make a D65 white neutral, from the sensor's own response.

Exports :func:`d65_gains` and :func:`balance`. The gain of channel k is w_G / w_k, with w the
electrons per second that a D65 illuminant of unit luminance gives each channel through the
sensor's filters and QE (the camera equation of :func:`~flickervideo.optics.channel_weights` at a
unit pixel and f-number: only the ratios matter). Where every exposure saturates, the channels
clip at one level; gains would lift that level unequally and show clipped whites pink, so the
balanced signal is clipped at the lowest balanced ceiling, as camera ISPs do.

References
----------
CIE 15:2018, *Colorimetry*: illuminant D65.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from ..optics.camera_equation import channel_weights

__all__ = ["balance", "d65_gains"]

_RGB = ("R", "G", "B")


def d65_gains(
    filters: npt.ArrayLike, kinds: Sequence[str], qe: npt.ArrayLike
) -> dict[str, float] | None:
    """Gains of R, G and B that balance D65, or None for a CFA without all three kinds.

    Parameters
    ----------
    filters : (K, N) array_like
        Transmittance of each CFA kind on the wavelength grid, in ``kinds`` order.
    kinds : sequence of str
        The CFA's kinds.
    qe : (N,) array_like
        The quantum efficiency.
    """
    if not set(_RGB) <= set(kinds):
        return None
    from ..spectral import normalise, spectrum  # heavy (colour-science): loaded on first use

    d65 = normalise(spectrum("D65"), luminance_cd_m2=1.0)
    w = channel_weights(d65[None, :], filters, qe, pixel_pitch_um=1.0, f_number=1.0)[0]
    kinds = list(kinds)
    g = w[kinds.index("G")]
    return {k: float(g / w[kinds.index(k)]) for k in _RGB}


def balance(
    channels: Mapping[str, npt.NDArray[np.float32]], gains: Mapping[str, float], *, ceiling: float
) -> npt.NDArray[np.float32]:
    """Camera RGB times the gains, clipped at ``ceiling`` x the smallest gain.

    Parameters
    ----------
    channels : mapping with ``R``, ``G``, ``B`` (R, C) float32 planes
        Linear demosaiced planes.
    gains : mapping of ``R``, ``G``, ``B`` to float
        From :func:`d65_gains`.
    ceiling : float
        The largest signal the planes can hold (the merged saturation), in their unit.

    Returns
    -------
    (R, C, 3) float32 ndarray
    """
    signal = np.stack([channels[c] * np.float32(gains[c]) for c in _RGB], axis=-1)
    top = ceiling * min(gains[c] for c in _RGB)
    np.minimum(signal, np.float32(top), out=signal)
    return signal
