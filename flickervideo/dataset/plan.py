"""A checked dataset: a campaign's plan (:class:`~flickervideo.campaign.plan.CampaignPlan`).

Exports :class:`DatasetPlan`, :func:`config_seed`, :func:`plain` and :func:`plan_payload` /
:func:`plan_of_payload` (what a worker receives), the campaign's by the dataset's names: the
scene of any configuration, its seed, and the payload a worker rebuilds the plan from.
"""

from __future__ import annotations

from ..campaign.plan import CampaignPlan, config_seed, plain, plan_of_payload, plan_payload

__all__ = ["DatasetPlan", "config_seed", "plain", "plan_of_payload", "plan_payload"]

#: A dataset's plan is a campaign's.
DatasetPlan = CampaignPlan
