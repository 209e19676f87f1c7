"""The dataset stage: a campaign's configurations, each rendered whole, with an index.

Contract: a campaign file in (:mod:`~flickervideo.campaign`: a scene, formats, ``axes`` or
``sample`` over dotted scene keys, every configuration checked in its own scene), a folder out:
``renders/<config_id>/`` per configuration, exactly what ``render`` writes, and ``index/``, a
Parquet dataset of one row per configuration and ROI with the swept values and the ROI's exact
ground truth read back from that render's ``run.json``. Configurations are numbered by the
campaign's space (:mod:`~flickervideo.campaign.space`, as a sweep's) and rendered in chunks on
the sweep's Dask engine, each chunk checking its configurations before its first render; a
render depends on its configuration id alone, never on the chunking or workers.

- :class:`DatasetFile` (:mod:`~flickervideo.dataset.spec`): the campaign file;
  :func:`load_dataset` reads and checks one;
- :mod:`~flickervideo.dataset.keys`: scene keys by dotted name (the campaign's);
- :class:`DatasetPlan` (:mod:`~flickervideo.dataset.plan`): the scene of any configuration;
- :func:`render_chunk` (:mod:`~flickervideo.dataset.task`): a chunk's renders and index rows;
- :func:`run_dataset` (:mod:`~flickervideo.dataset.run`): the whole dataset into its folder.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
