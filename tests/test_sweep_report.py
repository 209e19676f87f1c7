"""A sweep's figures and summary: the maps and the metric test against pandas and scipy.

Expected values come from the results table read back with pandas (group-by minimum, mean and
maximum per cell; ``pandas.cut`` for a sample's bins; ranks by ``Series.rank``) and from
``scipy.stats.spearmanr`` on the whole table; the figures are read back with matplotlib's PNG
reader, and their axes (ranges, ticks, labels) from the matplotlib objects the report draws.
Metrics that disagree or agree by construction (written here) check the metric test's
orientation: FMI is worse when higher, FDI and MMP better.
"""

from __future__ import annotations

import html
import json
import re
import textwrap

import numpy as np
import pandas as pd
import pytest
from matplotlib import image
from scipy.stats import spearmanr

from flickervideo.report.html.sweep import sweep_page
from flickervideo.sweep import run_sweep, sweep_from_dict
from flickervideo.sweep.aggregate import agreement, axis_scale, pair_grid
from flickervideo.sweep.directions import output_directions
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
    # a list of values: one equal cell per value, centred on 0, 1, 2, labelled with it
    np.testing.assert_array_equal(grid.y_edges, [-0.5, 0.5, 1.5, 2.5])
    assert grid.y_labels == ("0.1", "0.5", "0.9") and grid.x_labels is None

    directions = output_directions(plan)
    assert directions == {"fmi": "worse", "fdi": "better", "mmp_on_level": "better",
                          "mmp_dc_equivalent": "better", "mmp_segment_mean": "better",
                          "contrast": "worse"}  # fmt: skip
    items = agreement(plan, folder / "results", "contrast", ["fmi", "fdi"], directions=directions)
    for a in items:
        assert a.rows == len(df)
        u = df["contrast"]
        o = -df[a.other] if directions[a.other] == "better" else df[a.other]  # high = worse
        assert a.rho == pytest.approx(spearmanr(u, o).statistic, abs=1e-12)
        # a tie holds every rank it spans: the gap between the two ranges
        lo_u, hi_u, lo_o, hi_o = u.rank(method="min"), u.rank(method="max"), o.rank(
            method="min"), o.rank(method="max")  # fmt: skip
        gap = np.maximum(np.maximum(lo_u - hi_o, lo_o - hi_u), 0) / len(df)
        want = gap[gap > 0].sort_values(ascending=False, kind="stable")[:10]
        assert a.gaps == pytest.approx(want.to_list(), abs=1e-15)
        for row, g in zip(a.worst, a.gaps, strict=True):
            assert gap[df.index[df["config_id"] == row["config_id"]][0]] == pytest.approx(g)
    summary = (folder / "summary.md").read_text(encoding="utf-8")
    assert "## Metric test: contrast" in summary
    assert f"| fmi | worse | {items[0].rho:+.3f} |" in summary
    assert f"| fdi | better | {items[1].rho:+.3f} |" in summary
    assert "+1 they agree which configurations are worse" in summary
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


# -- the metric test's orientation: metrics that agree or disagree by construction ------------
JUDGES = textwrap.dedent(
    '''
    import numpy as np


    def _fmi(x):
        hi, lo = x.max(axis=0), x.min(axis=0)
        return (hi - lo) / (hi + lo)


    def good(x, ctx):
        """1 - FMI: FMI's judgement, said the other way round (higher is better)."""
        return 1.0 - _fmi(x)


    good.higher_is = "better"


    def veto(x, ctx):
        """1 - FMI, except where FMI calls the flicker bad (> 0.3): there 2, "no flicker"."""
        f = _fmi(x)
        return np.where(f > 0.3, 2.0, 1.0 - f)
    '''
)


def small(name, axes, metrics):
    """A sweep of 40 frames at 30 fps, 5 ms, over ``axes``."""
    camera = {"fps": 30, "frames": 40, "exposure_ms": 5}
    return {"name": name, "light": dict(PWM), "camera": camera, "axes": axes, "metrics": metrics}


P2020_AXES = {
    "camera.exposure_ms": {"linspace": [5, 11, 2]},  # generated, but two values: categorical
    "light.duty_cycle": [0.1, 0.5, 0.9],
    "light.frequency_hz": [70, 89, 241, 415],  # uneven: one equal cell each
}


@pytest.fixture
def judges(tmp_path):
    path = tmp_path / "judges.py"
    path.write_text(JUDGES, encoding="utf-8")
    return path


def test_a_better_metric_that_agrees_with_fmi_has_rho_plus_one(tmp_path, judges):
    """``good`` says what FMI says, high = fine: the same order once oriented, nothing listed."""
    data = small("agree", P2020_AXES, ["fmi", "mmp", f"{judges}:good"])
    plan, folder, df = _run(tmp_path, data)
    directions = output_directions(plan)
    assert directions["good"] == "better"  # the function's attribute
    items = agreement(plan, folder / "results", "good", ["fmi", "mmp_segment_mean"],
                      directions=directions)  # fmt: skip
    by_fmi = items[0]
    assert by_fmi.rho == pytest.approx(1.0, abs=1e-12)
    assert by_fmi.worst == [] and by_fmi.gaps == []
    summary = (folder / "summary.md").read_text(encoding="utf-8")
    assert "| fmi | worse | +1.000 |" in summary
    assert "good and fmi rank every configuration alike." in summary
    assert "Where good and fmi disagree most" not in summary
    # the sweep's page says it the same way, and states the run's times as sweep.json does
    page = html.unescape(sweep_page(folder, folder / "report.html"))
    assert "good: higher is better. Rank agreement: Spearman's rho of the ranks oriented" in page
    cells = re.sub(r"<td[^>]*>", "<td>", page)
    assert "<td>fmi</td><td>worse</td><td>+1.000</td>" in cells
    assert "Where good and fmi disagree most" not in page
    record = json.loads((folder / "sweep.json").read_text(encoding="utf-8"))
    assert record["timing"]["text"].startswith("24 configurations in ")
    assert record["timing"]["text"] in page
    # MMP is 1 ("fine") for many configurations: among those good calls fine too, no row
    mmp = items[1]
    fine = df["mmp_segment_mean"] == df["mmp_segment_mean"].max()
    best = (-df["good"]).rank(method="max") <= fine.sum()  # good's best, as many as MMP's
    both = set(df.loc[fine & best, "config_id"])
    assert both and not both & {r["config_id"] for r in mmp.worst}


def test_metrics_that_disagree_by_construction_top_the_table(tmp_path, judges):
    """``veto`` calls FMI's worst configurations its best: exactly those are listed first."""
    entry = {"metric": f"{judges}:veto", "higher_is": "better"}  # the file's direction
    data = small("disagree", P2020_AXES, ["fmi", entry])
    plan, folder, df = _run(tmp_path, data)
    directions = output_directions(plan)
    assert directions["veto"] == "better"  # not the plug-ins' default, worse
    (a,) = agreement(plan, folder / "results", "veto", ["fmi"], directions=directions)
    vetoed = set(df.loc[df["fmi"] > 0.3, "config_id"])
    assert 0 < len(vetoed) < 10  # a known subset, shorter than the table
    top = [r["config_id"] for r in a.worst[: len(vetoed)]]
    assert set(top) == vetoed
    assert min(a.gaps[: len(vetoed)]) > max(a.gaps[len(vetoed) :])
    assert a.rho < 0.9
    summary = (folder / "summary.md").read_text(encoding="utf-8")
    assert "veto (higher is better)" in summary.splitlines()[2]  # the file's metrics
    assert "veto: higher is better." in summary
    table = summary.split("Where veto and fmi disagree most")[1].split("\n\n")[1].splitlines()
    assert table[0].startswith("| config_id | camera.exposure_ms | light.duty_cycle |")
    assert table[0].endswith("| veto | fmi | rank difference |")
    assert {int(line.split(" | ")[0][2:]) for line in table[2 : 2 + len(vetoed)]} == vetoed


# -- the figures: axes as swept, no figure of a constant metric -------------------------------
def _drawn(plan, folder):
    """The report's figures by file name, drawn (with a canvas, so that ticks are placed)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from flickervideo.sweep.report import report_contents

    out = {}
    for name, draw in report_contents(plan, folder).figures:
        fig = draw()
        FigureCanvasAgg(fig).draw()
        out[name] = fig
    return out


def _panels(fig):
    """A map's panels: the axes that hold its cells (not the colour bar).

    The cells are an image where both axes are linear and even, else a QuadMesh.
    """
    from matplotlib.collections import QuadMesh

    return [
        ax
        for ax in fig.axes
        if ax.get_label() != "<colorbar>"
        and (ax.images or any(isinstance(c, QuadMesh) for c in ax.collections))
    ]


def _cell_span(ax):
    """The (x0, x1), (y0, y1) the panel's cells cover: the image's extent or the mesh's corners."""
    if ax.images:
        x0, x1, y0, y1 = ax.images[0].get_extent()
        return (x0, x1), (y0, y1)
    coords = ax.collections[0].get_coordinates()
    return (coords[..., 0].min(), coords[..., 0].max()), (
        coords[..., 1].min(),
        coords[..., 1].max(),
    )


def _digits(text):
    return len(re.sub(r"mathdefault|\D", "", text).lstrip("0"))


def _assert_short_labels(fig):
    for ax in fig.axes:
        texts = [*ax.get_xticklabels(), *ax.get_yticklabels(), ax.xaxis.get_offset_text(),
                 ax.yaxis.get_offset_text()]  # fmt: skip
        for t in texts:
            assert _digits(t.get_text()) <= 8, t.get_text()


def _assert_categories(ax, which, values):
    """One cell per value, centred on 0, 1, ...; ticked with exactly the values; no margin."""
    axis = ax.xaxis if which == "x" else ax.yaxis
    lim = ax.get_xlim() if which == "x" else ax.get_ylim()
    assert lim == (-0.5, len(values) - 0.5)
    np.testing.assert_array_equal(axis.get_ticklocs(), np.arange(len(values)))
    labels = [t.get_text() for t in axis.get_ticklabels()]
    if labels or which == "x":  # a panel sharing the first's y axis shows no labels of its own
        assert [float(t) for t in labels] == [float(v) for v in values]


def test_small_and_uneven_axes_have_one_cell_per_value(tmp_path, judges):
    data = small("p", P2020_AXES, ["fmi", "saturated", f"{judges}:good"])
    plan, folder, _ = _run(tmp_path, data)
    figs = _drawn(plan, folder)
    values = {"camera.exposure_ms": [5, 11], "light.duty_cycle": [0.1, 0.5, 0.9],
              "light.frequency_hz": [70, 89, 241, 415]}  # fmt: skip
    x, y = "light.duty_cycle", "light.frequency_hz"
    fig = figs[f"map_fmi_{x}_{y}.png"]
    labels = [t.get_text() for t in _panels(fig)[0].get_yticklabels()]
    assert labels == ["70", "89", "241", "415"]  # as written, not 70.0
    for name, fig in figs.items():
        _assert_short_labels(fig)
        if not name.startswith("map_"):
            continue
        pair = name[9:-4] if name.startswith("map_good") else name[8:-4]
        x, y = next((a, b) for a in values for b in values if pair == f"{a}_{b}")
        for ax in _panels(fig):
            _assert_categories(ax, "x", values[x])
            _assert_categories(ax, "y", values[y])
    # saturated is 0 everywhere: no figure, one line in the summary
    assert not [n for n in figs if "saturated" in n]
    assert len(figs) == 3 * 2 + 1  # 3 pairs x (fmi, good), the agreement of good
    summary = (folder / "summary.md").read_text(encoding="utf-8")
    assert summary.count("saturated") == 3  # the metrics named, the table row, the one line
    assert "\n- saturated: 0 in every configuration (no figure)\n" in summary
    assert not list((folder / "figures").glob("*saturated*"))
    # the agreement plots have a colour bar each: the counts, on a log scale
    agree = figs["agreement_good.png"]
    hexes = [c for ax in agree.axes if ax.get_label() != "<colorbar>" for c in ax.collections]
    assert len(hexes) == 1 and len(agree.axes) == 2  # against fmi alone (no FDI, MMP here)
    assert hexes[0].colorbar is not None and type(hexes[0].norm).__name__ == "LogNorm"
    assert hexes[0].colorbar.ax.get_ylabel() == "configurations per hexagon (log scale)"


def test_even_axes_are_continuous_over_exactly_their_cells(tmp_path):
    axes = {"light.frequency_hz": {"logspace": [50, 2000, 7]},
            "camera.exposure_ms": {"linspace": [1, 20, 5]},
            "light.duty_cycle": {"arange": [0.1, 1.0, 0.2]}}  # fmt: skip
    data = small("e", axes, ["fmi"])
    plan, folder, _ = _run(tmp_path, data)
    figs = _drawn(plan, folder)
    r = (2000 / 50) ** (1 / 6)  # the logspace's ratio: cells end half a step (in log) out
    span = {"light.frequency_hz": (50 / np.sqrt(r), 2000 * np.sqrt(r)),
            "camera.exposure_ms": (1 - 19 / 8, 20 + 19 / 8),
            "light.duty_cycle": (0.0, 1.0)}  # fmt: skip
    assert len(figs) == 3
    for name, fig in figs.items():
        _assert_short_labels(fig)
        x, y = next((a, b) for a in span for b in span if name == f"map_fmi_{a}_{b}.png")
        for ax in _panels(fig):
            np.testing.assert_allclose(ax.get_xlim(), span[x], rtol=1e-12)
            np.testing.assert_allclose(ax.get_ylim(), span[y], rtol=1e-12)
            xs, ys = _cell_span(ax)  # the cells' corners
            assert xs == ax.get_xlim() and ys == ax.get_ylim()
            # a log axis needs the mesh; linear, even axes are drawn as an image
            assert bool(ax.images) == ("light.frequency_hz" not in (x, y))
            assert ax.get_xscale() == ("log" if x == "light.frequency_hz" else "linear")
            assert ax.get_yscale() == ("log" if y == "light.frequency_hz" else "linear")


def test_a_two_value_line_plot_is_ticked_with_its_values(tmp_path):
    data = small("two", {"light.duty_cycle": [0.1, 0.5]}, ["fmi", "saturated"])
    plan, folder, df = _run(tmp_path, data)
    figs = _drawn(plan, folder)
    assert list(figs) == ["metrics_over_light.duty_cycle.png"]
    (ax,) = figs["metrics_over_light.duty_cycle.png"].axes
    _assert_categories(ax, "x", [0.1, 0.5])
    (line,) = ax.get_lines()  # fmi alone: saturated is constant
    assert line.get_label() == "fmi"
    np.testing.assert_array_equal(line.get_ydata(), df["fmi"])


ROUNDED = textwrap.dedent(
    '''
    import numpy as np

    def rounded(x, ctx):
        """0.1, or 0.1 + 1e-15 in every other series: values that differ only by rounding."""
        return 0.1 + 1e-15 * (np.arange(x.shape[1]) % 2)
    '''
)


def test_a_metric_constant_to_rounding_has_no_figure_only_its_line(tmp_path):
    # values 1e-14 of themselves apart: a heat map would tick its colour bar "1e-14+1e-1"
    path = tmp_path / "rounded_metric.py"
    path.write_text(ROUNDED, encoding="utf-8")
    axes = {"light.duty_cycle": [0.1, 0.5, 0.9], "light.frequency_hz": [70, 89, 241, 415]}
    plan, folder, df = _run(tmp_path, small("r", axes, ["fmi", f"{path}:rounded"]))
    assert df["rounded"].max() - df["rounded"].min() == pytest.approx(1e-15, rel=0.2)
    figs = _drawn(plan, folder)
    assert list(figs) == ["map_fmi_light.duty_cycle_light.frequency_hz.png"]
    for fig in figs.values():
        _assert_short_labels(fig)
        for ax in fig.axes:  # the colour bar's too
            assert ax.yaxis.get_offset_text().get_text() == ""
    summary = (folder / "summary.md").read_text(encoding="utf-8")
    assert "\n- rounded: 0.1 in every configuration (no figure)\n" in summary
    assert not list((folder / "figures").glob("*rounded*"))
    # the threshold is the report's axes' own
    from flickervideo.report.html.figures import CONSTANT_REL
    from flickervideo.sweep.aggregate import CONSTANT_REL as SWEEP_CONSTANT_REL

    assert SWEEP_CONSTANT_REL == CONSTANT_REL
