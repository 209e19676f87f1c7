"""Painter's-order layer weights of opaque shapes over a background, and the optics blur.

Exports :class:`Layers` and :func:`layer_weights`: the masks of ``docs/design.md``, "Coverage and
blur" (each source's weight over its bounding box, once per run). The renderer
composes a frame as

    frame[r, c] = sum_s H_s[r] * weight_s[r, c] + H_bg[r] * background[r, c]

with H the per-row exposure integrals and the weights from the exact coverage of
:mod:`~flickervideo.optics.coverage`.

Layers
------
Opaque shapes are painted in order, later shapes over earlier ones, with fractional edges
composited by alpha "over" (Porter and Duff 1984): weight_s = cov_s prod_{j > s} (1 - cov_j) and
the background weight is prod_j (1 - cov_j), so the weights form a partition of unity. "Over"
treats the coverages of different shapes in one pixel as uncorrelated: it is exact where at most
one shape's edge crosses a pixel, and where two edges share a pixel it is the usual compositing
approximation (two shapes abutting along a fractional seam let some background through it, e.g.
halves 0.5 and 0.5 give weights 0.5, 0.25 and background 0.25); put abutting shapes on integer
pixel boundaries, or overlap them slightly, when that matters.

An optional Gaussian optics blur (a point-spread function of ``blur_sigma_px``) is applied to
every layer with OpenCV on a canvas padded by ceil(4 sigma) px, so that light just outside the
frame blurs in; the kernel is truncated at that radius and renormalised (OpenCV's
``getGaussianKernel``), which keeps the partition of unity (to rounding).

References
----------
Porter, T., Duff, T.: *Compositing digital images*, SIGGRAPH 1984 (the "over" operator).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import check_non_negative, show
from ..errors import ParameterError
from ..geometry import Circle, Polygon, Rect, Shape
from .blur import gaussian_blur
from .coverage import MaskPatch, _box_on_canvas, _check_shape, _check_size, _coverage

__all__ = ["Layers", "layer_weights"]

Float32Array = npt.NDArray[np.float32]
Float64Array = npt.NDArray[np.float64]


@dataclass(frozen=True, kw_only=True, eq=False)
class Layers:
    """Per-pixel weights of every shape and of the background, for one frame geometry.

    Parameters
    ----------
    patches : list of MaskPatch
        One per shape, in the input order, cropped to the frame (possibly empty): the weight of
        that shape's light, unitless.
    background : (H, W) ndarray, float32
        Background weight times the background image (in the image's units, relative radiance).
    """

    patches: list[MaskPatch]
    background: Float32Array

    @property
    def height(self) -> int:
        """Frame rows H."""
        return int(self.background.shape[0])

    @property
    def width(self) -> int:
        """Frame columns W."""
        return int(self.background.shape[1])


def layer_weights(
    shapes: Sequence[Shape],
    *,
    height: int,
    width: int,
    blur_sigma_px: float = 0.0,
    background: npt.ArrayLike | None = None,
) -> Layers:
    """Painter's-order weights of opaque shapes over a background, optionally blurred.

    Parameters
    ----------
    shapes : sequence of Rect, Circle or Polygon
        Painted in order: a later shape covers the earlier ones.
    height, width : int
        Frame size H x W in pixels, > 0.
    blur_sigma_px : float, px
        Standard deviation of the Gaussian point-spread function of the optics, >= 0; 0 means no
        blur.
    background : (H, W) array_like, optional
        Background radiance pattern, finite and >= 0 (relative units); default all ones.

    Returns
    -------
    Layers
        ``patches[s]`` (cropped to the frame): weight_s = cov_s prod_{j > s} (1 - cov_j),
        blurred; ``background`` (H, W) float32: prod_j (1 - cov_j) times the background image,
        blurred.

    Notes
    -----
    With the default background the layers form a partition of unity: ``background`` plus the
    sum of all patches is 1 at every pixel (to float32 rounding), with or without blur. The blur
    works on a canvas padded by ceil(4 sigma) px on every side: shapes are rasterised exactly on
    it, the background image is extended by edge replication, and each layer is convolved with
    the Gaussian kernel truncated at ceil(4 sigma) px (renormalised to sum 1) and cropped back to
    the frame. Internally everything is float64; only the results are float32.
    """
    height = _check_size("height", height)
    width = _check_size("width", width)
    sigma = check_non_negative("blur_sigma_px", blur_sigma_px)
    if isinstance(shapes, Rect | Circle | Polygon) or not isinstance(shapes, Sequence):
        raise ParameterError(f"shapes must be a sequence of shapes, got {show(shapes)}")
    for i, s in enumerate(shapes):
        _check_shape(f"shapes[{i}]", s)
    image = _check_background(background, height, width)

    pad = math.ceil(4 * sigma) if sigma > 0 else 0
    canvas_h, canvas_w = height + 2 * pad, width + 2 * pad
    # transmittance of everything painted later, on the padded canvas (index = frame + pad)
    trans = np.ones((canvas_h, canvas_w), dtype=np.float64)
    weights: list[tuple[int, int, Float64Array] | None] = [None] * len(shapes)
    for i in range(len(shapes) - 1, -1, -1):
        r_lo, r_hi, c_lo, c_hi = _box_on_canvas(shapes[i], height, width, pad)
        if r_hi <= r_lo or c_hi <= c_lo:
            continue
        cov = _coverage(shapes[i], r_lo, r_hi, c_lo, c_hi)
        region = trans[r_lo + pad : r_hi + pad, c_lo + pad : c_hi + pad]
        weights[i] = (r_lo, c_lo, cov * region)
        region *= 1.0 - cov

    if pad:
        bg_canvas = trans * np.pad(image, pad, mode="edge")
        bg = gaussian_blur(bg_canvas, sigma, pad)[pad : pad + height, pad : pad + width]
    else:
        bg = trans * image

    patches: list[MaskPatch] = []
    for w in weights:
        if w is None:
            patches.append(MaskPatch(row0=0, col0=0, data=np.zeros((0, 0), np.float32)))
            continue
        r0, c0, data = w
        if pad:
            data = gaussian_blur(np.pad(data, pad), sigma, pad)
            r0, c0 = r0 - pad, c0 - pad
        patch = MaskPatch(row0=r0, col0=c0, data=data.astype(np.float32))
        patches.append(patch.crop(height, width))
    return Layers(patches=patches, background=bg.astype(np.float32))


def _check_background(background: Any, height: int, width: int) -> Float64Array:
    if background is None:
        return np.ones((height, width), dtype=np.float64)
    try:
        image = np.asarray(background, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(
            f"background must be a ({height}, {width}) array of numbers, got {show(background)}"
        ) from None
    if image.shape != (height, width):
        raise ParameterError(
            f"background must have shape (height, width) = ({height}, {width}), got {image.shape}"
        )
    if not np.isfinite(image).all():
        raise ParameterError("background must be finite, got NaN or inf values")
    if (image < 0).any():
        raise ParameterError(f"background must be >= 0, got minimum {float(image.min()):g}")
    return image
