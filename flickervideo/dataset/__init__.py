"""The dataset stage: a scene swept over a grid or a sample of edits, each rendered whole.

Contract: a dataset file in (a scene, formats, ``axes`` or ``sample`` over dotted scene keys),
a folder out: ``renders/<config_id>/`` per configuration, exactly what ``render`` writes, and
``index/``, a Parquet dataset of one row per configuration and ROI with the swept values and
the ROI's exact ground truth read back from that render's ``run.json``. Configurations are
numbered like a sweep's (:mod:`~flickervideo.sweep.space`) and rendered in chunks on the sweep's
Dask engine; a render depends on its configuration id alone, never on the chunking or workers.

- :class:`DatasetFile` (:mod:`~flickervideo.dataset.spec`): the dataset file, declared once;
  :func:`load_dataset` reads and checks one;
- :mod:`~flickervideo.dataset.keys`: scene keys by dotted name;
- :class:`DatasetPlan` (:mod:`~flickervideo.dataset.plan`): the scene of any configuration;
- :func:`render_chunk` (:mod:`~flickervideo.dataset.task`): a chunk's renders and index rows;
- :func:`run_dataset` (:mod:`~flickervideo.dataset.run`): the whole dataset into its folder.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
