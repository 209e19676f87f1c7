"""A heat map drawn into the figure before it is the heat map drawn afresh, pixel for pixel.

Source: :func:`~flickervideo.sweep.figures.map_figure` without ``reuse`` (a new figure: the
figures ``tests/test_sweep_report.py`` checks axis by axis); the report draws the maps of one
pair of axes into one figure, which must change nothing that is seen.
"""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from flickervideo.sweep.aggregate import PairGrid
from flickervideo.sweep.figures import map_figure


def _grid(seed, x_scale):
    rng = np.random.default_rng(seed)
    mean = rng.random((3, 40)) * (seed + 1)
    mean[0, :5] = np.nan  # cells without a finite value
    x = np.geomspace(50, 2000, 41) if x_scale == "log" else np.linspace(50, 2000, 41)
    return PairGrid("f", "duty", x, np.arange(4) - 0.5, x_scale, "linear", mean - 0.1, mean,
                    mean + 0.2, None, ("0.1", "0.5", "0.9"))  # fmt: skip


def _pixels(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba()).copy()


@pytest.mark.parametrize("x_scale", ["linear", "log"])  # an image; a mesh
def test_a_reused_map_is_the_fresh_map(x_scale):
    first = map_figure(_grid(0, x_scale), "fmi", "over the other axes")
    fresh = _pixels(map_figure(_grid(1, x_scale), "mmp", "over the other axes"))
    again = map_figure(_grid(1, x_scale), "mmp", "over the other axes", reuse=first)
    assert again is first
    assert bool(first.axes[0].images) == (x_scale == "linear")
    np.testing.assert_array_equal(_pixels(again), fresh)
    # another pair of axes is a new figure
    other = _grid(1, x_scale)
    other = PairGrid("g", *[getattr(other, f) for f in PairGrid.__dataclass_fields__][1:])
    assert map_figure(other, "mmp", "over the other axes", reuse=first) is not first


def test_a_report_from_memory_is_the_report_from_parts(tmp_path, monkeypatch):
    """The ROIs' tables held in memory or spilled to Parquet (a large campaign): same files.

    Source: the spilled report reads each ROI's rows back from a Parquet part, as the report
    did before it held them; summary and figures must be byte-identical.
    """
    import copy
    import shutil

    from test_sweep_columns import SCENE

    from flickervideo.campaign.load import campaign_from_dict
    from flickervideo.sweep import campaign_report, run_sweep
    from flickervideo.sweep.campaign import campaign_sweep

    data = {"scene": copy.deepcopy(SCENE),
            "axes": {"lights[name=led].source.frequency_hz": {"linspace": [60, 400, 7]},
                     "lights[name=led].source.duty_cycle": [0.2, 0.5, 0.8],
                     "camera.exposure_ms": [5, 11]},
            "metrics": ["fmi", "fdi", "mmp", "percent_flicker"]}  # fmt: skip
    sw = campaign_sweep(campaign_from_dict(data, name="c"))
    folder = run_sweep(sw, tmp_path / "held", workers=1).folder
    spilled = tmp_path / "spilled"
    shutil.copytree(folder, spilled)
    files = campaign_report.write_campaign_report(sw, folder)
    monkeypatch.setattr(campaign_report, "_HELD_BYTES", 0)
    assert campaign_report.write_campaign_report(sw, spilled) == files
    assert len([f for f in files if f.endswith(".png")]) >= 2 * 3  # two ROIs' maps
    for f in files:
        assert (folder / f).read_bytes() == (spilled / f).read_bytes(), f
