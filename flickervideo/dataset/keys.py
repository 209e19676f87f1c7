"""The scene keys a dataset sweeps: the campaign's (:mod:`~flickervideo.campaign.keys`).

Exports :func:`find_scene_key`, kept here for the code that imports it from the dataset.
"""

from __future__ import annotations

from ..campaign.keys import find_scene_key

__all__ = ["find_scene_key"]
