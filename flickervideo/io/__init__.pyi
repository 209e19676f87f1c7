from .atomic import atomic_path, temporary_name
from .exr import read_exr, write_exr
from .formats import (
    EXR_COMPRESSIONS,
    FORMATS,
    FRAME_KINDS,
    READ_FORMATS,
    SEQUENCE_EXTENSIONS,
    VIDEO_CODECS,
    VIDEO_EXTENSIONS,
    X264_PRESETS,
)
from .frame_source import FrameSource
from .frames import open_frames
from .image import read_image_linear
from .outdir import output_folder
from .provenance import provenance, write_json
from .rois import read_rois
from .video_reader import VideoInfo, VideoReader, read_video
from .video_writer import VideoWriter, frame_rate

__all__ = [
    "EXR_COMPRESSIONS",
    "FORMATS",
    "FRAME_KINDS",
    "READ_FORMATS",
    "SEQUENCE_EXTENSIONS",
    "VIDEO_CODECS",
    "VIDEO_EXTENSIONS",
    "X264_PRESETS",
    "FrameSource",
    "VideoInfo",
    "VideoReader",
    "VideoWriter",
    "atomic_path",
    "frame_rate",
    "open_frames",
    "output_folder",
    "provenance",
    "read_exr",
    "read_image_linear",
    "read_rois",
    "read_video",
    "temporary_name",
    "write_exr",
    "write_json",
]
