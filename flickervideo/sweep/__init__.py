"""The sweep stage: any metric over a grid or a sample of camera and light configurations.

Contract: a campaign file's configurations, each measured per ROI as render + measure of its
scene would (or, where the scene allows, by the batched engine, which computes the same rows:
configurations of one pixel or an ROI over rows, no image, through the renderer's timing,
integral and metric code); chunks of configuration ids, each one Parquet part, in-process or on
a Dask cluster; the result never depends on the chunking or the workers.

- :class:`CampaignSweep` (:mod:`~flickervideo.sweep.campaign`): a campaign to sweep;
  :func:`load_campaign_sweep` reads one (a shipped sweep by name), the fast path is
  :mod:`~flickervideo.sweep.fast`, the report :mod:`~flickervideo.sweep.campaign_report`;
- :class:`SweepFile` (:mod:`~flickervideo.sweep.spec`): the engine's input (the old sweep
  form, read internally by the fast path and the study), declared once; :func:`load_sweep`
  reads and checks one;
- :mod:`~flickervideo.sweep.space`: configurations by id (grid or sample: the campaign's
  space, :mod:`~flickervideo.campaign.space`);
- :func:`evaluate_chunk` (:mod:`~flickervideo.sweep.engine`): one chunk's table;
- :func:`run_sweep` (:mod:`~flickervideo.sweep.run`): the whole sweep into its folder;
- :func:`measure_scene` (:mod:`~flickervideo.sweep.scene_series`): one scene configuration's
  ROIs measured as ``render`` + ``measure`` of it would, from windows around the ROIs;
- :mod:`~flickervideo.sweep.cluster`: chunks on Dask (a local cluster or a scheduler) and
  their Parquet parts, shared with datasets.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
