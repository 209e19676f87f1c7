"""The metric registry: built-ins registered as plug-ins are, users' metrics three ways, errors.

Where the expected values come from:

- the built-ins: the functions they wrap (``metrics.fmi``, ``fdi``, ``mmp``), applied here by
  hand to the same series and references, and the worked examples of their docstrings;
- a user's metric: its own definition, written in the test module, applied to the same series;
- entry points: ``importlib.metadata.EntryPoint`` objects of the group
  ``flickervideo.metrics``, as an installed package declares them (faked with monkeypatch).
"""

from __future__ import annotations

import importlib.metadata
import textwrap

import numpy as np
import pytest

import flickervideo.metrics.registry as registry
from flickervideo.errors import ParameterError
from flickervideo.metrics import (
    METRICS,
    MetricContext,
    MetricError,
    evaluate_metrics,
    fdi,
    fmi,
    get_metric,
    metric_names,
    mmp,
)

X = np.array([[1.0, 2.0, 3.0], [3.0, 2.0, 1.0], [2.0, 2.5, 0.5], [1.5, 2.0, 3.5]])  # (F=4, n=3)
CTX = MetricContext(
    x_ref_off=np.array([1.0, 1.5, 0.5]),
    x_ref_on={"on_level": np.array([3.0, 2.0, 2.0]), "segment_mean": X.mean(axis=0)},
    fps=30.0,
    threshold=0.1,
    delta=0.1,
    saturation_level=3.2,
)


def test_the_builtins_are_registered_like_plugins():
    assert {"fmi", "fdi", "mmp", "saturated", "percent_flicker", "apparent_frequency",
            "dominant_frequency"} <= set(metric_names())  # fmt: skip
    assert all(METRICS[n].origin == "builtin" for n in ("fmi", "fdi", "mmp"))


def test_builtins_equal_the_functions_they_wrap():
    out = evaluate_metrics([get_metric(n) for n in ("fmi", "fdi", "mmp", "saturated")], X, CTX)
    np.testing.assert_array_equal(out["fmi"], fmi(X))
    np.testing.assert_array_equal(out["fdi"], fdi(X, x_ref_off=CTX.x_ref_off, threshold=0.1))
    for name, ref in CTX.x_ref_on.items():
        np.testing.assert_array_equal(out[f"mmp_{name}"], mmp(X, x_ref_on=ref, delta=0.1))
    np.testing.assert_array_equal(out["saturated"], [False, False, True])  # 3.5 >= 3.2
    # by hand: fmi of [1, 3, 2, 1.5] is (3 - 1) / (3 + 1)
    assert out["fmi"][0] == 0.5


def test_fdi_without_an_off_reference_is_nan():
    out = get_metric("fdi")(X, MetricContext())
    assert np.isnan(out["fdi"]).all()


def _write_module(tmp_path, name, body):
    path = tmp_path / f"{name}.py"
    path.write_text(textwrap.dedent(body), encoding="utf-8")
    return path


USER = """
import numpy as np

def peak_to_mean(x, ctx):
    '''Peak over mean of each series.'''
    return x.max(axis=0) / x.mean(axis=0)

def two(x, ctx):
    return {"spread": x.max(axis=0) - x.min(axis=0), "first": x[0]}
"""


def test_a_metric_from_a_file_path(tmp_path):
    path = _write_module(tmp_path, "mine", USER)
    m = get_metric(f"{path}:peak_to_mean")
    assert m.name == "peak_to_mean" and m.origin == f"{path}:peak_to_mean"
    assert m.doc == "Peak over mean of each series."
    np.testing.assert_array_equal(m(X, CTX)["peak_to_mean"], X.max(axis=0) / X.mean(axis=0))


def test_an_edited_plugin_file_runs_its_new_code_and_leaves_no_bytecode(tmp_path, monkeypatch):
    """Python trusts cached bytecode whose source has the same size and mtime (seconds): a
    plug-in edited within a second to the same size ran its old code once bytecode was written
    (found on a bare machine, where PYTHONDONTWRITEBYTECODE is not set)."""
    import os
    import sys

    monkeypatch.setattr(sys, "dont_write_bytecode", False)
    path = _write_module(tmp_path, "edited", "def m(x, ctx):\n    return x[0] * 0 + 12\n")
    assert get_metric(f"{path}:m")(X, CTX)["m"].tolist() == [12.0] * X.shape[1]
    stat = path.stat()
    path.write_text("def m(x, ctx):\n    return x[0] * 0 + 34\n", encoding="utf-8")  # same size
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # and the same mtime
    assert get_metric(f"{path}:m")(X, CTX)["m"].tolist() == [34.0] * X.shape[1]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["edited.py"]  # no __pycache__


def test_a_metric_from_a_module_on_sys_path_with_several_outputs(tmp_path, monkeypatch):
    _write_module(tmp_path, "flicker_user_metrics", USER)
    monkeypatch.syspath_prepend(str(tmp_path))
    out = get_metric("flicker_user_metrics:two")(X, CTX)
    np.testing.assert_array_equal(out["spread"], np.ptp(X, axis=0))
    np.testing.assert_array_equal(out["first"], X[0])


def test_entry_points_are_found(tmp_path, monkeypatch):
    _write_module(tmp_path, "flicker_ep_pkg", USER)
    monkeypatch.syspath_prepend(str(tmp_path))
    ep = importlib.metadata.EntryPoint(
        "peak_to_mean", "flicker_ep_pkg:peak_to_mean", "flickervideo.metrics"
    )

    def entry_points(group=None):
        assert group == "flickervideo.metrics"
        return [ep]

    monkeypatch.setattr(registry.metadata, "entry_points", entry_points)
    monkeypatch.setattr(registry, "_ENTRY_POINTS_LOADED", False)
    monkeypatch.setattr(registry, "METRICS", dict(registry.METRICS))
    m = get_metric("peak_to_mean")
    assert m.origin == "entry point flicker_ep_pkg:peak_to_mean"
    assert "peak_to_mean" in registry.metric_names()


def test_a_broken_entry_point_names_itself(monkeypatch):
    ep = importlib.metadata.EntryPoint("bad", "no_such_module_xyz:f", "flickervideo.metrics")
    monkeypatch.setattr(registry.metadata, "entry_points", lambda group=None: [ep])
    monkeypatch.setattr(registry, "_ENTRY_POINTS_LOADED", False)
    monkeypatch.setattr(registry, "METRICS", dict(registry.METRICS))
    with pytest.raises(MetricError, match=r"metric 'bad' \(entry point 'no_such_module_xyz:f'"):
        get_metric("fmi")


@pytest.mark.parametrize(
    ("spec", "pattern"),
    [
        ("fmo", r"metric 'fmo' is invalid, it must be one of \('fmi'.*or MODULE:FUNCTION"),
        ("no_such_module_abc:f", r"metric 'no_such_module_abc:f': module 'no_such_module_abc' "
         r"cannot be imported: ModuleNotFoundError"),
        ("math:no_such", r"module 'math' has no function 'no_such'"),
        ("math:pi", r"module 'math' has no function 'pi'"),  # not callable
        ("/no/such/file.py:f", r"cannot be imported: FileNotFoundError"),
        ("", r"a metric must be a name or MODULE:FUNCTION"),
    ],
)  # fmt: skip
def test_metrics_that_cannot_be_found(spec, pattern):
    with pytest.raises(MetricError, match=pattern) as info:
        get_metric(spec)
    assert isinstance(info.value, ParameterError)


BAD = """
import numpy as np

def wrong_shape(x, ctx):
    return np.zeros(x.shape[0])

def raises(x, ctx):
    raise ZeroDivisionError("no light")

def text(x, ctx):
    return np.array(["a"] * x.shape[1])

def fmi(x, ctx):
    return x[0]
"""


@pytest.mark.parametrize(
    ("func", "pattern"),
    [
        ("wrong_shape", r"metric 'wrong_shape' \(.*\) returned 'wrong_shape' of shape \(4,\); it "
         r"must return one value per series, shape \(3,\)"),
        ("raises", r"metric 'raises' \(.*\) failed: ZeroDivisionError: no light"),
        ("text", r"metric 'text' \(.*\) returned 'text' that is not numeric"),
    ],
)  # fmt: skip
def test_metrics_that_misbehave(tmp_path, func, pattern):
    path = _write_module(tmp_path, "bad", BAD)
    with pytest.raises(MetricError, match=pattern):
        get_metric(f"{path}:{func}")(X, CTX)


def test_two_metrics_with_one_output_name_are_refused(tmp_path):
    path = _write_module(tmp_path, "bad", BAD)
    with pytest.raises(MetricError, match=r"metric 'fmi' gives an output 'fmi', as metric 'fmi'"):
        evaluate_metrics([get_metric("fmi"), get_metric(f"{path}:fmi")], X, CTX)


def test_a_scalar_output_broadcasts_to_every_series(tmp_path):
    path = _write_module(tmp_path, "const", "def one(x, ctx):\n    return 1.0\n")
    np.testing.assert_array_equal(get_metric(f"{path}:one")(X, CTX)["one"], [1.0, 1.0, 1.0])


def test_render_and_measure_take_metric_on_the_command_line(tmp_path):
    """``--metric`` on render (run.json's ground truth) and measure (metrics.json)."""
    import csv
    import json
    import subprocess
    import sys
    from importlib import resources

    plugin = tmp_path / "spread.py"
    plugin.write_text("def spread(x, ctx):\n    return x.max(axis=0) - x.min(axis=0)\n")
    scene = resources.files("flickervideo") / "scenes" / "traffic_light.yaml"
    cli = [sys.executable, "-m", "flickervideo"]
    metric = ["--metric", f"{plugin}:spread"]
    r = tmp_path / "r"
    subprocess.run([*cli, "render", str(scene), "--frames", "6", "--format", "exr", "-o", str(r),
                    "-q", *metric], check=True, capture_output=True)  # fmt: skip
    m = tmp_path / "m"
    subprocess.run([*cli, "measure", str(r), "-o", str(m), "-q", *metric], check=True,
                   capture_output=True)  # fmt: skip

    def columns(path):
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
        return {k: np.array([float(row[k]) for row in rows]) for k in rows[0] if k != "frame"}

    truth = columns(r / "groundtruth.csv")
    for roi in json.loads((r / "run.json").read_text())["ground_truth"]["rois"]:
        x = truth[roi["name"]]
        assert roi["spread"] == pytest.approx(x.max() - x.min(), rel=1e-12, abs=1e-15)
    series = columns(m / "timeseries.csv")
    measured = json.loads((m / "metrics.json").read_text())["rois"]
    for roi in measured:
        x = series[roi["name"]]
        assert roi["spread"] == pytest.approx(x.max() - x.min(), rel=1e-6, abs=1e-7)
    bad = subprocess.run([*cli, "measure", str(r), "-o", str(tmp_path / "m2"), "--metric",
                          "nosuch_module_q:f"], capture_output=True, text=True)  # fmt: skip
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and "'nosuch_module_q:f'" in bad.stderr
    assert not (tmp_path / "m2").exists()


# -- which way a metric points ----------------------------------------------------------------
DIRECTED = """
def attribute(x, ctx):
    return x[0]

attribute.higher_is = "better"

def by_output(x, ctx):
    return {"level": x[0], "good": x[1], "bad": x[2]}

by_output.higher_is = {"level": None, "good": "better"}

def silent(x, ctx):
    return x[0]

def wrong(x, ctx):
    return x[0]

wrong.higher_is = "up"
"""


def test_the_builtins_state_their_directions():
    """FMI, percent flicker and saturation are worse when higher; FDI, MMP better."""
    want = {"fmi": "worse", "percent_flicker": "worse", "saturated": "worse", "fdi": "better",
            "apparent_frequency": None, "dominant_frequency": None}  # fmt: skip
    assert {n: METRICS[n].direction(n) for n in want} == want
    mmp_metric = METRICS["mmp"]
    assert [mmp_metric.direction(f"mmp_{r}") for r in CTX.x_ref_on] == ["better", "better"]


def test_a_plugin_states_its_direction_by_attribute_or_not_at_all(tmp_path):
    path = _write_module(tmp_path, "directed", DIRECTED)
    assert get_metric(f"{path}:attribute").direction("attribute") == "better"
    assert get_metric(f"{path}:silent").higher_is == registry.DEFAULT_HIGHER_IS == "worse"
    several = get_metric(f"{path}:by_output")
    outputs = several(X, CTX)
    assert {k: several.direction(k) for k in outputs} == {"level": None, "good": "better",
                                                           "bad": "worse"}  # fmt: skip
    with pytest.raises(MetricError, match=r"metric 'wrong' \(.*\): higher_is 'up' is invalid, "
                       r"it must be one of \('better', 'worse'\), None"):  # fmt: skip
        get_metric(f"{path}:wrong")


def test_register_metric_takes_a_direction(monkeypatch):
    monkeypatch.setattr(registry, "METRICS", dict(registry.METRICS))

    @registry.register_metric("fine_fraction", higher_is="better")
    def _fine(x, ctx):
        return x[0]

    def plain(x, ctx):
        return x[0]

    plain.higher_is = "better"  # type: ignore[attr-defined]
    registry.register_metric()(plain)
    registry.register_metric("stated", higher_is="worse")(plain)  # the call's over the function's
    assert registry.METRICS["fine_fraction"].higher_is == "better"
    assert registry.METRICS["plain"].higher_is == "better"
    assert registry.METRICS["stated"].higher_is == "worse"
    assert registry.METRICS["plain"].oriented("worse").higher_is == "worse"
    with pytest.raises(MetricError, match=r"metric 'sideways' \(builtin\): higher_is 'left'"):
        registry.register_metric("sideways", higher_is="left")(plain)
    with pytest.raises(MetricError, match=r"higher_is \{'a': 'up'\} is invalid"):
        registry.METRICS["plain"].oriented({"a": "up"})


def test_an_entry_point_states_its_direction(tmp_path, monkeypatch):
    _write_module(tmp_path, "flicker_ep_dir", DIRECTED)
    monkeypatch.syspath_prepend(str(tmp_path))
    ep = importlib.metadata.EntryPoint("attr", "flicker_ep_dir:attribute", "flickervideo.metrics")
    monkeypatch.setattr(registry.metadata, "entry_points", lambda group=None: [ep])
    monkeypatch.setattr(registry, "_ENTRY_POINTS_LOADED", False)
    monkeypatch.setattr(registry, "METRICS", dict(registry.METRICS))
    assert get_metric("attr").higher_is == "better"
