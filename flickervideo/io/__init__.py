"""The io stage: readers and writers of frames, videos and records; output folders.

Contract: files in and out, nothing of the physics. Loaded lazily (the codec libraries take a
while to import); the names it reads and writes are in :mod:`~flickervideo.io.formats`.

- :func:`output_folder` (:mod:`~flickervideo.io.outdir`): a folder that appears whole or not at
  all; :func:`atomic_path` (:mod:`~flickervideo.io.atomic`) the same for one file;
- :func:`provenance`, :func:`write_json` (:mod:`~flickervideo.io.provenance`);
- :func:`write_exr`, :func:`read_exr` (:mod:`~flickervideo.io.exr`): float32 EXR frames;
- :class:`VideoWriter` (:mod:`~flickervideo.io.video_writer`), :func:`read_video`
  (:mod:`~flickervideo.io.video_reader`): H.264 and FFV1 videos through PyAV;
- :func:`open_frames` (:mod:`~flickervideo.io.frames`): render folders, EXR/PNG/TIFF sequences
  and videos as frames to measure;
- :mod:`~flickervideo.io.writers`: the writers of a render, one per format, behind one protocol.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
