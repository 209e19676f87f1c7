"""The file machinery that scenes, sweeps and datasets share: one way to read and check a file.

Contract: YAML text in, plain data and the line of every key out; value types and their
messages in one vocabulary; one key-path dialect; the JSON Schemas. It knows nothing of the
physics: a scene, a sweep or a dataset declares its own fields with these types, and nothing
else restates them.

- :mod:`~flickervideo.config.yaml`: :func:`read_yaml` (the safe reader and its limits) and
  :class:`Where` (``file:line: key.path: message``);
- :mod:`~flickervideo.config.keys`: key paths, ``lights[2].source.duty_cycle`` or
  ``lights[name=led].rect``: parse, print, find in plain data, set;
- :mod:`~flickervideo.config.fields`: :class:`Section` and the value types (``Number``,
  ``Integer``, ``Name``, :func:`choice`, ...), with :func:`field`;
- :mod:`~flickervideo.config.messages`: :func:`validation_message`, pydantic's errors as one
  line in the words of :mod:`flickervideo._checks`;
- :mod:`~flickervideo.config.schema`: :func:`file_schema`, a file model's JSON Schema.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
