"""Campaigns: one file form for a scene swept over a grid or a sample of edits of its keys.

Contract: a campaign file in (a scene; ``axes`` or ``sample`` over its dotted keys, such as
``lights[name=led].source.duty_cycle``, ``sensor.cfa`` or ``sensor.noise``; the metrics, seed,
chunk size, frames and formats), a checked plan out: the scene of every configuration, numbered
by id. ``flickervideo dataset`` renders a campaign (:mod:`~flickervideo.dataset`); the sweep's
configuration space is this package's too.

- :class:`CampaignFile` (:mod:`~flickervideo.campaign.spec`): the file, declared once, and the
  space's declarations a sweep file shares (:class:`AxisSpec`, :class:`SampleSpec`, ...);
- :mod:`~flickervideo.campaign.space`: configurations by id (grid in C order, or sample);
- :mod:`~flickervideo.campaign.keys`: scene keys by dotted name;
- :class:`CampaignPlan` (:mod:`~flickervideo.campaign.plan`): the scene of any configuration;
- :mod:`~flickervideo.campaign.checks`: every configuration checked in its own scene;
- :func:`load_campaign` (:mod:`~flickervideo.campaign.load`): read and check a file.
"""

import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
