"""The dataset file: a campaign file (:class:`~flickervideo.campaign.spec.CampaignFile`).

Exports :class:`DatasetFile` (the campaign file, by the name the dataset stage gave it first)
and :data:`DEFAULT_CHUNK`. A dataset renders every configuration of a campaign in the file's
``formats``; its keys are the campaign's (``README.md``, "Campaigns").
"""

from __future__ import annotations

from ..campaign.spec import DEFAULT_CHUNK, CampaignFile

__all__ = ["DEFAULT_CHUNK", "DatasetFile"]

#: A dataset file is a campaign file.
DatasetFile = CampaignFile
