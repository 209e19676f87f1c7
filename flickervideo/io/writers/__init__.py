"""The writers of a render, one per output format, behind one protocol.

- :class:`Writer` (``open(plan)``, ``write(k, planes)``, ``close()``, ``abort()``),
  :class:`WritePlan`, :class:`FramePlanes` and the registry :data:`WRITERS`
  (:mod:`~flickervideo.io.writers.base`);
- the formats: ``exr`` (:class:`ExrWriter`), ``mp4`` (:class:`Mp4Writer`), ``mkv``
  (:class:`MkvWriter`); a new one is a module with a class and a ``@register`` line, imported
  here;
- :class:`OrderedWriter`: writing in the background, in order.
"""

from .base import WRITERS, FramePlanes, WritePlan, Writer, register
from .exr import ExrWriter
from .ordered import OrderedWriter
from .video import MkvWriter, Mp4Writer

__all__ = [
    "WRITERS",
    "ExrWriter",
    "FramePlanes",
    "MkvWriter",
    "Mp4Writer",
    "OrderedWriter",
    "WritePlan",
    "Writer",
    "register",
]
