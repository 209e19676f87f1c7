"""Load a dataset file: a campaign file (:mod:`~flickervideo.campaign.load`).

Exports :func:`load_dataset`, :func:`dataset_from_dict`, :func:`dataset_schema`,
:func:`shipped_dataset` and :data:`SHIPPED`, the campaign's loaders by the dataset's names.
Errors are the campaign's: one line, ``led_patch.yaml:9: axes['...']: 1.5 in configuration 3
(...): lights[0].source: ...``, every configuration checked in its own scene before any render
starts (:mod:`~flickervideo.campaign.checks`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..campaign.load import SHIPPED, campaign_from_dict, campaign_schema, load_campaign
from ..campaign.load import shipped_campaign as shipped_dataset
from .plan import DatasetPlan

__all__ = ["SHIPPED", "dataset_from_dict", "dataset_schema", "load_dataset", "shipped_dataset"]


def load_dataset(path: str | os.PathLike[str]) -> DatasetPlan:
    """Read and check a dataset (campaign) file; a shipped one by name (``led_patch``)."""
    return load_campaign(path, what="dataset")


def dataset_from_dict(
    data: dict[str, Any], *, name: str = "dataset", base: str | os.PathLike[str] = "."
) -> DatasetPlan:
    """Check a dataset given as plain data; ``base``: the folder a scene path is relative to."""
    return campaign_from_dict(data, name=name, base=Path(base))


def dataset_schema() -> dict[str, Any]:
    """The dataset-file schema: the campaign file's (draft 2020-12)."""
    return campaign_schema()
