"""The optics blur: a Gaussian point-spread function, truncated at 4 sigma and renormalised.

Exports :func:`gaussian_blur`, applied by :func:`~flickervideo.optics.layer_weights` to every
coverage layer on a canvas padded by ceil(4 sigma) px (OpenCV's ``GaussianBlur``, whose kernel
``getGaussianKernel`` sums to 1).
"""

from __future__ import annotations

import cv2
import numpy as np
import numpy.typing as npt

__all__ = ["gaussian_blur"]


def gaussian_blur(
    image: npt.NDArray[np.float64], sigma: float, pad: int
) -> npt.NDArray[np.float64]:
    """Gaussian blur with a kernel of radius ``pad`` (renormalised), zeros outside ``image``.

    Parameters
    ----------
    image : (H, W) ndarray, float64
        A layer on its padded canvas.
    sigma : float, px
        Standard deviation of the PSF, > 0.
    pad : int, px
        Kernel radius (ceil(4 sigma)).

    Returns
    -------
    (H, W) ndarray, float64
    """
    k = 2 * pad + 1
    out = cv2.GaussianBlur(
        image, (k, k), sigmaX=sigma, sigmaY=sigma, borderType=cv2.BORDER_CONSTANT
    )
    return np.asarray(out, dtype=np.float64)
