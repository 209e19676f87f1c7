"""Campaign sweeps: the row form, the fast path against render + measure, the shipped sweeps.

Sources: the per-configuration path is what ``render`` then ``measure`` of each configuration's
scene give (:mod:`flickervideo.sweep.scene_series`, held to that in
``tests/test_scene_series.py`` and ``tests/test_one_camera.py``); the fast path must give the
same rows (1e-12 on the exact truth, 1e-6 on what measure reads from float32 frames). The
shipped sweeps' numbers are compared with the old sweep files' (the old form, run by the
engine directly, as they were on main before they became campaigns).
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml
from _cli import run_cli
from _old_sweeps import OLD

from flickervideo.campaign.load import campaign_from_dict
from flickervideo.errors import ParameterError
from flickervideo.sweep import evaluate_chunk, run_sweep, sweep_from_dict
from flickervideo.sweep.campaign import (
    campaign_sweep,
    chunk_rows,
    config_rows,
    load_campaign_sweep,
)

SCENE = {
    "name": "lamp",
    "seed": 3,
    "camera": {"width": 32, "height": 24, "fps": 30, "frames": 24, "exposure_ms": 5,
               "line_time_us": 40},
    "sensor": {"model": "paper", "sensitivity": 1.5},
    "lights": [
        {"name": "led", "rect": [0, 0, 16, 24], "source": {"kind": "pwm", "frequency_hz": 90,
         "duty_cycle": 0.5, "edge": "rc", "hlc": 0.001, "offset": 0.25, "contrast": 0.5}},
        {"name": "dc", "rect": [16, 0, 16, 24], "source": {"kind": "constant", "level": 0.4}},
    ],
    "rois": [{"name": "led", "x": 4, "y": 6, "width": 8, "height": 10, "light": "led"},
             {"name": "dc", "x": 20, "y": 2, "width": 8, "height": 8, "light": "dc"}],
}  # fmt: skip
CAMPAIGN = {
    "scene": SCENE,
    "axes": {
        "lights[name=led].source.frequency_hz": [70, 241],
        "camera.exposure_ms": [5, 11],
        "lights[name=dc].source.level": [0.4, 0.2],
    },
    "metrics": ["fmi", "fdi", "mmp", "saturated", "percent_flicker"],
}


def _sweep(data=CAMPAIGN):
    return campaign_sweep(campaign_from_dict(copy.deepcopy(data), name="c"))


def _close(a, b, tol):
    if isinstance(a, float) and isinstance(b, float):
        return abs(a - b) <= tol * max(1.0, abs(b))
    return a == b


def test_fast_path_equals_render_and_measure():
    sw = _sweep()
    assert sw.fast is not None, sw.path_note
    fast = chunk_rows(sw, 0, sw.n)
    slow = [r for i in range(sw.n) for r in config_rows(sw, i)]
    assert len(fast) == len(slow) == 2 * sw.n
    for a, b in zip(fast, slow, strict=True):
        assert a.keys() == b.keys()
        for k in a:
            exact = k.startswith("truth_") or k in ("config_id", "roi")
            assert _close(a[k], b[k], 1e-12 if exact else 1e-6), (k, a[k], b[k])
    # the rows vary: not a comparison of constants
    assert len({round(r["truth_fmi"], 9) for r in fast if r["roi"] == "led"}) >= 3


def test_a_background_takes_the_per_configuration_path():
    data = copy.deepcopy(CAMPAIGN)
    data["scene"]["background"] = {"level": 0.05}
    sw = _sweep(data)
    assert sw.fast is None and "background" in sw.path_note


def test_old_sweep_form_is_one_line(tmp_path):
    path = tmp_path / "old.yaml"
    path.write_text("light: {kind: constant, level: 1}\ncamera: {fps: 30, frames: 10}\n"
                    "axes: {camera.exposure_ms: [5]}\n")  # fmt: skip
    with pytest.raises(ParameterError, match="old sweep form"):
        load_campaign_sweep(path)
    rc, _, err = run_cli(["sweep", str(path), "-o", str(tmp_path / "o")])
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "old sweep form" in err


@pytest.mark.parametrize(("chunk", "workers"), [(1, 1), (7, 1), (3, 2)])
def test_noise_keys_make_rows_independent_of_chunks_and_workers(tmp_path, chunk, workers):
    """Per-configuration path with noise: rows depend on the configuration id alone."""
    data = copy.deepcopy(CAMPAIGN)
    data["scene"]["sensor"]["noise"] = {"electrons_per_au": 50, "read_noise_e": 2.0}
    data["scene"]["camera"]["frames"] = 6
    data["axes"] = {"lights[name=led].source.frequency_hz": [70, 241, 415, 90]}
    data["chunk_size"] = chunk
    sw = _sweep(data)
    assert sw.fast is None and "noise" in sw.path_note
    out = tmp_path / "s"
    run_sweep(sw, out, workers=workers)
    got = pq.read_table(out / "results").sort_by([("config_id", "ascending"), ("roi", "ascending")])
    ref = _reference_noisy(data)
    assert got.to_pylist() == ref
    assert len({r["fmi"] for r in ref}) > 2  # the noise differs between configurations


_NOISY: dict[str, list] = {}


def _reference_noisy(data):
    if "ref" not in _NOISY:
        sw = _sweep(dict(data, chunk_size=4))
        rows = [r for i in range(sw.n) for r in config_rows(sw, i)]
        _NOISY["ref"] = sorted(rows, key=lambda r: (r["config_id"], r["roi"]))
    return _NOISY["ref"]


# -- the shipped sweeps against the old files (the old form, run by the engine) ------------------
_SAME = {"fmi": "fmi", "fdi_x_dark": "fdi", "mmp": "mmp_segment_mean", "truth_mean_au": "x_mean",
         "truth_min_au": "x_min", "truth_max_au": "x_max"}  # fmt: skip


@pytest.mark.parametrize("name", sorted(OLD))
def test_shipped_sweeps_keep_the_old_files_numbers(name):
    new = load_campaign_sweep(name)
    assert new.fast is not None
    old = sweep_from_dict(dict(OLD[name], metrics=["fmi", "fdi", "mmp", "saturated"]), name=name)
    assert new.n == old.n
    rng = np.random.default_rng(5)
    for cid in sorted({0, new.n - 1, *rng.integers(0, new.n, 6).tolist()}):
        (row,) = chunk_rows(new, cid, cid + 1)
        cols = evaluate_chunk(old, cid, cid + 1).columns
        for k, o in _SAME.items():
            want = float(cols[o][0])
            got = row[k]
            if math.isnan(want):
                assert got is None, (name, cid, k)
            else:
                assert abs(got - want) <= 1e-12 * max(1.0, abs(want)), (name, cid, k, got, want)
        assert row["saturated"] == bool(cols["saturated"][0])


def test_lfm_physical_takes_the_per_configuration_path():
    sw = load_campaign_sweep("lfm_physical")
    assert sw.fast is None and "physical" in sw.path_note
    assert 100 <= sw.n <= 500


def test_the_cli_writes_rows_per_roi_and_a_report(tmp_path):
    path = tmp_path / "c.yaml"
    data = copy.deepcopy(CAMPAIGN)
    data["axes"]["lights[name=led].source.frequency_hz"] = [70, 90, 241]
    path.write_text(yaml.safe_dump(data))
    rc, _, err = run_cli(["sweep", str(path), "-o", str(tmp_path / "o"), "--workers", "1", "-q"])
    assert rc == 0, err
    table = pq.read_table(tmp_path / "o" / "results")
    assert table.num_rows == 2 * 12 and set(table.column("roi").to_pylist()) == {"led", "dc"}
    summary = (tmp_path / "o" / "summary.md").read_text()
    assert "## ROI led" in summary and "## ROI dc" in summary and "fast path" in summary
    assert any(p.name.startswith("led__map_fmi") for p in (tmp_path / "o" / "figures").iterdir())


HDR_SCENE = {
    "name": "hdr_lamp",
    "camera": {"width": 16, "height": 12, "fps": 30, "frames": 20, "line_time_us": 0},
    "sensor": {"model": "paper", "sensitivity": 1.0, "full_well_au": 4.0},
    "hdr": {"timing": "sequential", "exposures": [{"exposure_ms": 11}, {"exposure_ms": 0.6875}],
            "merge": {"start": 0.8, "end": 0.95}},
    "lights": [{"name": "lamp", "rect": [0, 0, 16, 12], "source": {
        "kind": "pwm", "frequency_hz": 197, "duty_cycle": 0.2, "edge": "rc", "hlc": 0.002,
        "offset": 0.0, "contrast": 5.0}}],
    "rois": [{"name": "lamp", "x": 4, "y": 3, "width": 8, "height": 6, "light": "lamp"}],
}  # fmt: skip


@pytest.mark.parametrize(
    "axes",
    [
        {"hdr.exposures[1].exposure_ms": [0.1, 0.6875, 3.0],
         "lights[name=lamp].source.frequency_hz": [90, 197]},
        {"lights[name=lamp].source.edge": ["rc", "linear"],
         "lights[name=lamp].source.duty_cycle": [0.2, 0.6]},
    ],
    ids=["hdr-exposures", "categorical-edge"],
)  # fmt: skip
def test_fast_path_equals_render_and_measure_with_hdr_and_names(axes):
    """The HDR merge and a name-valued axis: the engine's merge and its groups."""
    sw = _sweep({"scene": HDR_SCENE, "axes": axes, "metrics": ["fmi", "mmp"]})
    assert sw.fast is not None, sw.path_note
    fast = chunk_rows(sw, 0, sw.n)
    slow = [r for i in range(sw.n) for r in config_rows(sw, i)]
    for a, b in zip(fast, slow, strict=True):
        assert a.keys() == b.keys()
        for k in a:
            exact = k.startswith("truth_") or k in ("config_id", "roi")
            assert _close(a[k], b[k], 1e-12 if exact else 1e-6), (k, a[k], b[k])
    assert len({round(r["truth_mean_au"], 9) for r in fast}) >= 3


def test_a_rolling_shutter_over_a_clipping_pixel_takes_the_per_configuration_path():
    """The render applies the pixel to each row, the engine to the mean of the rows."""
    data = {"scene": copy.deepcopy(HDR_SCENE), "axes": {"hdr.exposures[1].exposure_ms": [0.1]}}
    data["scene"]["camera"]["line_time_us"] = 30
    sw = _sweep(data)
    assert sw.fast is None and "rolling shutter" in sw.path_note
    data["scene"]["rois"][0]["height"] = 1  # one row: one window, the engine's series
    assert _sweep(data).fast is not None


def test_a_sampled_campaign_sweeps_and_reports(tmp_path):
    data = copy.deepcopy(CAMPAIGN)
    del data["axes"]
    data["sample"] = {"method": "sobol", "n": 32, "seed": 1, "ranges": {
        "lights[name=led].source.frequency_hz": {"min": 50, "max": 500, "scale": "log"},
        "camera.exposure_ms": [2, 12]}}  # fmt: skip
    out = tmp_path / "s"
    run_sweep(_sweep(data), out, workers=1)
    table = pq.read_table(out / "results")
    assert table.num_rows == 64
    f = np.array(table.column("lights[name=led].source.frequency_hz").to_pylist())
    assert f.min() >= 50 and f.max() <= 500
