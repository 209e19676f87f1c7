"""Names the io stage's codecs and readers accept, without importing any codec library.

Exports :data:`EXR_COMPRESSIONS`, :data:`VIDEO_CODECS`, :data:`X264_PRESETS`,
:data:`READ_FORMATS`, :data:`FRAME_KINDS`, :data:`SEQUENCE_EXTENSIONS` and
:data:`VIDEO_EXTENSIONS`: the one place each list is written, so that a scene file can be
validated (and ``--help`` printed) without loading OpenEXR, PyAV or OpenCV. The output formats
of a render are the keys of the writer registry (:data:`~flickervideo.io.writers.WRITERS`).
"""

from __future__ import annotations

__all__ = [
    "EXR_COMPRESSIONS",
    "FRAME_KINDS",
    "READ_FORMATS",
    "SEQUENCE_EXTENSIONS",
    "VIDEO_CODECS",
    "VIDEO_EXTENSIONS",
    "X264_PRESETS",
]

#: The lossless OpenEXR compressions, by name (``"zip"`` is the default of ``write_exr``).
EXR_COMPRESSIONS = ("none", "rle", "zips", "zip", "piz")
#: Codecs of ``VideoWriter``: the H.264 display video and the FFV1 lossless video.
VIDEO_CODECS = ("h264", "ffv1")
#: libx264 presets, fastest first.
X264_PRESETS = (
    "ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow", "slower",
    "veryslow",
)  # fmt: skip
#: Pixel layouts ``read_video`` can deliver: 8-bit RGB or BGR (R, C, 3), 8-bit grey (R, C),
#: 16-bit grey (R, C), 16-bit RGB or BGR (R, C, 3).
READ_FORMATS = ("rgb24", "bgr24", "gray", "gray16le", "rgb48le", "bgr48le")
#: Kinds of frame source, by name.
FRAME_KINDS = ("render", "exr-sequence", "image-sequence", "video")
#: File extensions of frame sequences (one family per sequence: EXR, PNG or TIFF).
SEQUENCE_EXTENSIONS = (".exr", ".png", ".tif", ".tiff")
#: File extensions opened as videos.
VIDEO_EXTENSIONS = (".mp4", ".mkv", ".avi", ".mov", ".webm")
