"""The optics stage: what reaches each pixel from each source.

Contract: from the scene's shapes and lenses, once per run, with no time and no noise in it.

- :func:`shape_coverage`, :class:`MaskPatch`: the exact fractional coverage of a shape on the
  pixel grid (:mod:`~flickervideo.optics.coverage`);
- :func:`layer_weights`, :class:`Layers`: opaque shapes painted in order over a background, the
  weight of every source at every pixel, optionally blurred by the lens's Gaussian PSF
  (:mod:`~flickervideo.optics.layers`, :mod:`~flickervideo.optics.blur`);
- :func:`channel_weights`: the camera equation, source radiance to electrons per second in each
  CFA channel (:mod:`~flickervideo.optics.camera_equation`).
"""

from .blur import gaussian_blur
from .camera_equation import channel_weights
from .coverage import MaskPatch, shape_coverage
from .layers import Layers, layer_weights

__all__ = [
    "Layers",
    "MaskPatch",
    "channel_weights",
    "gaussian_blur",
    "layer_weights",
    "shape_coverage",
]
