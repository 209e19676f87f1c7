"""A sweep's figures and summary: the maps and the metric test against pandas and scipy.

Expected values come from the results table read back with pandas (group-by minimum, mean and
maximum per cell; ``pandas.cut`` for a sample's bins) and from ``scipy.stats.spearmanr`` on the
whole table; the figures are read back with matplotlib's PNG reader.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pandas as pd
import pytest
from matplotlib import image
from scipy.stats import spearmanr

from flickervideo.sweep import run_sweep, sweep_from_dict
from flickervideo.sweep.aggregate import agreement, axis_scale, pair_grid
from flickervideo.sweep.report import write_report

PWM = {"kind": "pwm", "frequency_hz": 90, "duty_cycle": 0.5, "edge": "rc", "hlc": 0.001,
       "offset": 0.25, "contrast": 0.5}  # fmt: skip
METRIC = textwrap.dedent(
    '''
    def contrast(x, ctx):
        """(max - min) / mean of the series."""
        return (x.max(axis=0) - x.min(axis=0)) / x.mean(axis=0)
    '''
)


@pytest.fixture
def metric(tmp_path):
    path = tmp_path / "user_metric.py"
    path.write_text(METRIC, encoding="utf-8")
    return f"{path}:contrast"


def _run(tmp_path, data):
    plan = sweep_from_dict(data)
    folder = run_sweep(plan, tmp_path / "out", workers=1, report=write_report).folder
    return plan, folder, pd.read_parquet(folder / "results").sort_values("config_id")


def test_grid_maps_and_metric_test(tmp_path, metric):
    data = {
        "name": "g",
        "light": dict(PWM),
        "camera": {"fps": 30, "frames": 40, "exposure_ms": 11},
        "axes": {
            "light.frequency_hz": {"logspace": [50, 2000, 7]},
            "light.duty_cycle": [0.1, 0.5, 0.9],
            "camera.exposure_ms": [4, 11],
        },
        "metrics": ["fmi", "fdi", "mmp", metric],
    }
    plan, folder, df = _run(tmp_path, data)
    x, y = "light.frequency_hz", "light.duty_cycle"
    grid = pair_grid(plan, folder / "results", "fmi", x, y)
    by = df.groupby([y, x])["fmi"]
    for stat, got in (("min", grid.minimum), ("mean", grid.mean), ("max", grid.maximum)):
        want = by.agg(stat).unstack().to_numpy()
        np.testing.assert_allclose(got, want, rtol=1e-15, atol=0)
    assert axis_scale(plan, x) == "log" and axis_scale(plan, y) == "linear"
    f = np.geomspace(50, 2000, 7)
    np.testing.assert_allclose(grid.x_edges[1:-1], np.sqrt(f[1:] * f[:-1]), rtol=1e-13)
    np.testing.assert_allclose(grid.y_edges, [-0.1, 0.3, 0.7, 1.1], atol=1e-15)

    items = agreement(plan, folder / "results", "contrast", ["fmi", "fdi"])
    for a in items:
        assert a.rows == len(df)
        assert a.rho == pytest.approx(spearmanr(df["contrast"], df[a.other]).statistic, abs=1e-12)
        ranks = (df["contrast"].rank() - df[a.other].rank()).abs()
        top = set(df.loc[ranks.nlargest(10, keep="all").index, "config_id"])
        assert {r["config_id"] for r in a.worst} <= top
    summary = (folder / "summary.md").read_text(encoding="utf-8")
    assert "## Metric test: contrast" in summary
    assert f"| fmi | {items[0].rho:.3f} |" in summary
    files = [line[3:-1] for line in summary.splitlines() if line.startswith("- `figures/")]
    assert "figures/agreement_contrast.png" in files
    assert f"figures/map_fmi_{x}_{y}.png" in files
    assert len(files) == 3 * 6 + 1  # 3 pairs x (fmi, fdi, 3 mmp, contrast), the agreement
    for name in files:
        img = image.imread(folder / name)
        assert img.ndim == 3 and img.shape[0] > 200 and img.std() > 0.01


def test_sample_maps_bin_the_ranges(tmp_path):
    data = {
        "name": "s",
        "light": dict(PWM),
        "camera": {"fps": 30, "frames": 30, "exposure_ms": 11},
        "sample": {"method": "random", "n": 3000, "seed": 5, "ranges": {
            "light.frequency_hz": {"min": 50, "max": 2000, "scale": "log"},
            "camera.exposure_ms": [1, 20]}},
        "metrics": ["fmi"],
    }  # fmt: skip
    plan, folder, df = _run(tmp_path, data)
    x, y = "light.frequency_hz", "camera.exposure_ms"
    grid = pair_grid(plan, folder / "results", "fmi", x, y)
    xe, ye = np.geomspace(50, 2000, len(grid.x_edges)), np.linspace(1, 20, len(grid.y_edges))
    np.testing.assert_allclose(grid.x_edges, xe, rtol=1e-15)
    cells = df.assign(cx=pd.cut(df[x], xe, labels=False, include_lowest=True),
                      cy=pd.cut(df[y], ye, labels=False, include_lowest=True))  # fmt: skip
    want = cells.groupby(["cy", "cx"])["fmi"].max()
    for (cy, cx), v in want.items():
        assert grid.maximum[int(cy), int(cx)] == v
    assert np.isnan(grid.maximum).sum() == grid.maximum.size - len(want)
    assert (folder / f"figures/map_fmi_{x}_{y}.png").is_file()


def test_a_one_axis_grid_gets_a_line_plot(tmp_path):
    data = {
        "name": "l",
        "light": dict(PWM),
        "camera": {"fps": 30, "frames": 30, "exposure_ms": 11},
        "axes": {"light.frequency_hz": {"linspace": [50, 500, 25]}},
    }
    _, folder, df = _run(tmp_path, data)
    img = image.imread(folder / "figures/metrics_over_light.frequency_hz.png")
    assert img.shape[1] > 400
    assert len(df) == 25 and list(df["config_id"]) == list(range(25))
