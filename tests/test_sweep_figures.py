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
