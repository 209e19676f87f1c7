"""Short renders of every shipped scene against stored digests: refactors must not change output.

The digests in ``tests/data/render_digests.json`` were made by ``python tests/_render_digest.py
--write`` (see that file for what is digested and why the MP4 bytes are compared only under the
same PyAV build). A change that is meant to change an output regenerates them and says so in its
commit message.
"""

from __future__ import annotations

import json

import pytest
from _render_digest import (
    DIGESTS,
    measure_digest,
    render_digest,
    shipped,
    study_digest,
)

STORED = json.loads(DIGESTS.read_text(encoding="utf-8"))


def test_every_shipped_scene_has_a_digest():
    assert sorted(STORED["scenes"]) == shipped()


@pytest.mark.parametrize("name", shipped())
def test_short_render_is_bit_identical(name, tmp_path):
    got = render_digest(name, tmp_path / name)
    got["measure"] = measure_digest(tmp_path / name, tmp_path / "measure")
    assert got == STORED["scenes"][name]


def test_study_p2020_results_are_bit_identical(tmp_path):
    assert study_digest(tmp_path / "study") == STORED["study_p2020_results_csv"]
