"""Read a still image as a linear light pattern (a scene's background image).

Exports :func:`read_image_linear`. PNG and TIFF files (8 or 16 bit, grey or colour) are read
with OpenCV; their code values are decoded with the sRGB EOTF (IEC 61966-2-1) unless the scene
says they are linear. EXR files are linear already (channel ``Y``, or the Rec. 709 luminance of
``R``, ``G``, ``B``). Colour becomes Rec. 709 luminance of the linear values,
Y = 0.2126 R + 0.7152 G + 0.0722 B (ITU-R BT.709-6, item 3.2). An image of another size is
resized to the frame with OpenCV's area interpolation.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..isp.display import from_display
from ..isp.luminance import rec709_luma
from .exr import read_exr

__all__ = ["read_image_linear"]


def read_image_linear(
    path: str | os.PathLike[str],
    *,
    encoding: str | None = None,
    shape: tuple[int, int] | None = None,
) -> tuple[npt.NDArray[np.float32], str]:
    """Return the image as linear values in [0, 1] (EXR: as stored) and the encoding used.

    Parameters
    ----------
    path : path-like
        A .png, .tif, .tiff or .exr file.
    encoding : {"srgb", "linear"}, optional
        How integer code values encode light; default "srgb" for PNG/TIFF. EXR is always linear.
    shape : (rows, cols), optional
        Resize to this frame size.

    Returns
    -------
    image : (rows, cols) float32 ndarray
    encoding : str
    """
    import cv2

    p = Path(path)
    ext = p.suffix.lower()
    if not p.is_file():
        raise InputError(f"{p}: image file not found")
    if ext == ".exr":
        channels, _ = read_exr(p)
        if "Y" in channels:
            img = channels["Y"].astype(np.float64)
        elif all(c in channels for c in "RGB"):
            r, g, b = (channels[c].astype(np.float64) for c in "RGB")
            img = rec709_luma(r, g, b)
        else:
            img = next(iter(channels.values())).astype(np.float64)
        enc = "linear"
    elif ext in (".png", ".tif", ".tiff"):
        # decoded from bytes read by Python: OpenCV's own reader takes only some paths
        data = np.fromfile(p, dtype=np.uint8)
        raw = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
        if raw is None:
            raise InputError(f"{p}: cannot decode the image")
        if raw.dtype == np.uint8:
            bits = 8
        elif raw.dtype == np.uint16:
            bits = 16
        else:
            raise InputError(
                f"{p}: only 8- and 16-bit PNG/TIFF images are supported, got {raw.dtype}"
            )
        enc = encoding or "srgb"
        if enc == "srgb":
            lin = np.asarray(from_display(raw, white=1.0, transfer="srgb", bits=bits))
        else:
            lin = raw.astype(np.float64) / (2**bits - 1)
        if lin.ndim == 3:
            b, g, r = (lin[..., i] for i in range(3))  # OpenCV order; alpha ignored
            lin = rec709_luma(r, g, b)
        img = lin
    else:
        raise InputError(f"{p}: unsupported image type {ext!r} (use .png, .tif, .tiff or .exr)")
    if not np.all(np.isfinite(img)) or np.any(img < 0):
        raise InputError(f"{p}: image values must be finite and >= 0")
    if shape is not None and img.shape != tuple(shape):
        img = np.asarray(
            cv2.resize(img, (shape[1], shape[0]), interpolation=cv2.INTER_AREA), dtype=np.float64
        )
    return np.ascontiguousarray(img, dtype=np.float32), enc
