"""A fast chunk's Arrow table built from columns is the table of its row dicts, cell for cell.

Source: :func:`~flickervideo.sweep.campaign.rows_table` of the row dicts is the table the sweep
wrote before the fast path handed columns (the same columns, order, types and values), and the
row dicts are held to render + measure in ``tests/test_sweep_campaign.py``. Here both tables
come from one chunk: every column's type and every cell (NaN/None as null) must be equal.
"""

from __future__ import annotations

import copy

import numpy as np
import pyarrow as pa
import pytest
from test_sweep_campaign import SCENE  # a PWM lamp and a DC patch with their ROIs

from flickervideo.campaign.load import campaign_from_dict
from flickervideo.sweep.campaign import (
    campaign_sweep,
    chunk_rows,
    chunk_table,
    config_rows,
    rows_table,
)

#: A plug-in with a mapping output: a float that is NaN for a steady light, a flag, a count.
PLUGIN = '''\
import numpy as np


def band(x, ctx):
    """The series' range over its mean (NaN where flat), whether it is flat, its length."""
    width = np.max(x, axis=0) - np.min(x, axis=0)
    mean = np.mean(x, axis=0)
    flat = width <= 1e-9 * mean
    rel = np.where(flat, np.nan, width / mean)
    return {"band.rel": rel, "band.flat": flat,
            "band.frames": np.full(x.shape[1], x.shape[0])}
'''


def _sweep(tmp_path, metrics):
    (tmp_path / "band.py").write_text(PLUGIN, encoding="utf-8")
    data = {
        "scene": copy.deepcopy(SCENE),
        "axes": {
            "lights[name=led].source.edge": ["rc", "linear"],
            "lights[name=led].source.frequency_hz": [70, 241, 600],
            "camera.exposure_ms": [5, 11],
        },
        "metrics": [*metrics, f"{tmp_path / 'band.py'}:band"],
    }
    return campaign_sweep(campaign_from_dict(data, name="c", base=tmp_path))


@pytest.mark.parametrize(
    "metrics", [["fmi", "mmp"], ["fmi", "percent_flicker", "dominant_frequency"]]
)
def test_the_column_table_is_the_row_table(tmp_path, metrics):
    sw = _sweep(tmp_path, metrics)
    assert sw.fast is not None, sw.path_note
    new = chunk_table(sw, 1, sw.n)
    old = rows_table(chunk_rows(sw, 1, sw.n), sw)
    assert new.schema.equals(old.schema), (new.schema, old.schema)
    assert new.to_pylist() == old.to_pylist()
    # the cells the test is about are there: nulls (FDI, a steady light's band.rel), strings,
    # flags and a mapping's outputs
    assert new.column("fdi").null_count == new.num_rows
    rel = new.column("band.rel").to_pylist()
    assert None in rel and any(v is not None and v > 0 for v in rel)
    assert new.schema.field("band.flat").type == pa.bool_()
    assert new.schema.field("lights[name=led].source.edge").type == pa.string()
    assert set(new.column("lights[name=led].source.edge").to_pylist()) == {"rc", "linear"}
    assert new.column("config_id").to_pylist()[:4] == [1, 1, 2, 2]
    assert new.column("roi").to_pylist()[:2] == ["led", "dc"]
    assert ("dominant_frequency_hz" in new.column_names) == ("dominant_frequency" in metrics)


def test_dominant_frequency_only_where_named_on_both_paths(tmp_path):
    """Both paths give the column exactly when the metrics name it, with the same values."""
    for metrics in (["fmi"], ["fmi", "dominant_frequency"]):
        sw = _sweep(tmp_path, metrics)
        fast = chunk_rows(sw, 0, 3)
        slow = [r for i in range(3) for r in config_rows(sw, i)]
        assert [list(r) for r in fast] == [list(r) for r in slow]
        named = "dominant_frequency" in metrics
        assert all(("dominant_frequency_hz" in r) == named for r in fast)
        if named:
            got = np.array([r["dominant_frequency_hz"] for r in fast], dtype=float)
            want = np.array([r["dominant_frequency_hz"] for r in slow], dtype=float)
            # a steady light: 0 Hz; the PWM's beat is where both find it (float32 frames)
            np.testing.assert_allclose(got, want, atol=1e-6)
            assert got.max() > 0
