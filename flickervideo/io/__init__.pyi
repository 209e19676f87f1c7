from . import formats
from .atomic import atomic_path, temporary_name
from .exr import read_exr, write_exr
from .frame_source import FrameSource
from .frames import open_frames
from .image import read_image_linear
from .outdir import output_folder
from .provenance import provenance, write_json
from .rois import read_rois
from .video_reader import VideoInfo, VideoReader, read_video
from .video_writer import VideoWriter, frame_rate

__all__ = [
    "FrameSource",
    "VideoInfo",
    "VideoReader",
    "VideoWriter",
    "atomic_path",
    "formats",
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
