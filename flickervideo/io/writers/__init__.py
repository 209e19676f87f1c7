"""The writers of a render, one per output format, behind one protocol.

- :class:`Writer` (``open(plan)``, ``write(k, planes)``, ``close()``, ``abort()``, and the
  declarations of a format: the frame products it needs, the scene keys it owns
  (:class:`Option`, :class:`Options`), its refusals, its ``run.json`` entries and its size),
  :class:`WritePlan`, :class:`FramePlanes`, :data:`PRODUCTS` and the registry :data:`WRITERS`,
  whose keys are the output formats (:mod:`~flickervideo.io.writers.base`);
- the formats: ``exr`` (:class:`ExrWriter`), ``mp4`` (:class:`Mp4Writer`), ``mkv``
  (:class:`MkvWriter`); a new one is a module with a class and a ``@register`` line, imported
  here (the render, the scene's ``output`` keys, ``run.json`` and the dataset's size estimate
  then follow from the class);
- :class:`OrderedWriter`: writing in the background, in order.

No codec library is imported here: the writers import OpenEXR and PyAV when they write.
"""

from .base import PRODUCTS, WRITERS, FramePlanes, Option, Options, WritePlan, Writer, register
from .exr import ExrWriter
from .ordered import OrderedWriter
from .video import MAX_VIDEO_SIDE, MkvWriter, Mp4Writer

__all__ = [
    "MAX_VIDEO_SIDE",
    "PRODUCTS",
    "WRITERS",
    "ExrWriter",
    "FramePlanes",
    "MkvWriter",
    "Mp4Writer",
    "Option",
    "Options",
    "OrderedWriter",
    "WritePlan",
    "Writer",
    "register",
]
