"""The sweep engine against independent references.

Sources of the expected values:
- every configuration's series against the scalar light models of :mod:`flickervideo.light`
  through a pixel written out here (windows of :class:`ExposureTiming`, offsets of
  ``sensor.hdr.exposure_offsets``, the merge's ``alpha`` weights), and a few frames against
  scipy quadrature of the light waveforms (``tests/_reference_waveforms.py``);
- the metrics against their definitions (eqs. 1-3 of the seed paper) applied to those series;
- ``study p2020`` (whose ``results.csv`` is pinned bit for bit in ``test_render_digests``)
  for the shipped ``p2020.yaml``;
- grid numbering against ``numpy.unravel_index``; noise against Poisson statistics.
"""

from __future__ import annotations

import copy
import itertools
import textwrap
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
import yaml
from _old_sweeps import OLD
from _reference_waveforms import quad_integral, reference

from flickervideo.campaign import campaign_schema
from flickervideo.config.keys import set_key
from flickervideo.errors import FlickerVideoError, ParameterError, SceneError
from flickervideo.isp.merge import alpha
from flickervideo.light.registry import from_dict
from flickervideo.metrics import MetricError, fdi, fmi, get_metric, mmp
from flickervideo.sensor.hdr import exposure_offsets
from flickervideo.study import run_p2020_study
from flickervideo.sweep import (
    SHIPPED,
    evaluate_chunk,
    load_sweep,
    shipped_sweep,
    sweep_from_dict,
    sweep_schema,
)
from flickervideo.sweep.campaign import chunk_rows, load_campaign_sweep
from flickervideo.timing import ExposureTiming

PWM = {
    "kind": "pwm",
    "frequency_hz": 90,
    "duty_cycle": 0.5,
    "edge": "rc",
    "hlc": 0.001,
    "offset": 0.25,
    "contrast": 0.5,
}


def sweep(**over: Any) -> dict[str, Any]:
    """A small sweep over light and camera axes, with ``over`` replacing top-level keys."""
    data: dict[str, Any] = {
        "name": "t",
        "light": dict(PWM),
        "camera": {"fps": 30, "frames": 40, "exposure_ms": 11},
        "axes": {
            "light.frequency_hz": {"linspace": [50, 2000, 9]},
            "light.duty_cycle": [0.1, 0.5, 0.9],
            "camera.exposure_ms": [4, 11],
        },
    }
    data.update(over)
    return data


# -- an independent pixel: scalar lights, ExposureTiming windows, the merge written out --------
def config(plan: Any, cid: int) -> dict[str, Any]:
    """The plain data of configuration ``cid``: the file's with its swept values put in."""
    data = copy.deepcopy(plan.data)
    for path, v in plan.space.values(cid, cid + 1).items():
        set_key(data, path, v[0].item() if v.dtype != object else v[0])
    return data


def _exposures(data: dict[str, Any]) -> tuple[list[tuple[float, float, float]], tuple[float, ...]]:
    """(exposure ms, gain, full well) of each exposure, and their offsets in s."""
    pix, cam = data["pixel"], data["camera"]
    hdr = pix["hdr"]
    if hdr is None:
        return [(cam["exposure_ms"], pix["sensitivity"], pix["full_well"])], (0.0,)
    exps = [
        (
            e["exposure_ms"],
            pix["sensitivity"] * e["sensitivity"],
            pix["full_well"] if e["full_well"] is None else e["full_well"],
        )
        for e in hdr["exposures"]
    ]
    offsets = exposure_offsets(
        [e[0] / 1000.0 for e in exps],
        timing=hdr["timing"],
        gap_s=hdr["gap_us"] * 1e-6,
        offsets_s=None if hdr["offsets_ms"] is None else [o / 1000 for o in hdr["offsets_ms"]],
    )
    return exps, offsets


def _pixel(au: np.ndarray, data: dict[str, Any]) -> np.ndarray:
    """(F, E) au of each exposure -> (F,) signal: gain, clip, and the merge (eq. of isp.merge)."""
    exps, _ = _exposures(data)
    xs = [np.minimum(g * au[:, e], fw) for e, (_, g, fw) in enumerate(exps)]
    merged = xs[0]
    if len(xs) > 1:
        m = data["pixel"]["hdr"]["merge"]
        for i in range(1, len(xs)):
            ratio = (exps[0][0] * exps[0][1]) / (exps[i][0] * exps[i][1])
            a = alpha(xs[i - 1], saturation=exps[i - 1][2], start=m["start"], end=m["end"])
            merged = a * merged + (1.0 - a) * ratio * xs[i]
    return merged


def windows(data: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """(F, R, E) windows of the ROI's rows."""
    cam = data["camera"]
    exps, offsets = _exposures(data)
    timing = ExposureTiming(
        fps=cam["fps"],
        exposures_s=tuple(e[0] / 1000.0 for e in exps),
        offsets_s=offsets,
        line_time_s=cam["line_time_us"] * 1e-6,
        start_s=cam["start_ms"] / 1000.0,
    )
    a, b = cam["roi_rows"]
    t0, t1 = timing.windows(cam["frames"], b)
    return t0[:, a:b], t1[:, a:b]


def reference_series(data: dict[str, Any]) -> np.ndarray:
    """(F,) signal of one configuration through the scalar light model."""
    t0, t1 = windows(data)
    au = 1000.0 * from_dict(data["light"]).integral(t0, t1).mean(axis=1)
    return _pixel(au, data)


def dc_signal(level: float, data: dict[str, Any]) -> float:
    """The signal of a steady light at ``level`` through the same pixel."""
    exps, _ = _exposures(data)
    au = np.array([[e[0] * level for e in exps]])
    return float(_pixel(au, data)[0])


# -- the shipped sweeps --------------------------------------------------------------------------
def test_p2020_sweep_reproduces_the_study():
    """The shipped campaign p2020 (its rows, by the fast path) is the study, row for row.

    The study's own columns beyond these (the other MMP references, the phase averages) are
    the engine's, checked against the old file here and byte for byte in results.csv by
    tests/test_render_digests.py.
    """
    rows = chunk_rows(load_campaign_sweep("p2020"), 0, 24)
    study = run_p2020_study()
    assert len(rows) == len(study.results) == 24
    for row, r in zip(rows, study.results, strict=True):
        assert row["lights[name=led].source.frequency_hz"] == r.frequency_hz
        assert row["lights[name=led].source.duty_cycle"] == r.duty_cycle
        assert row["camera.exposure_ms"] == r.exposure_ms
        for k, o in {"fmi": "fmi", "fdi_x_dark": "fdi", "mmp": "mmp_segment_mean",
                     "truth_min_au": "x_min", "truth_max_au": "x_max"}.items():  # fmt: skip
            assert abs(row[k] - r.row[o]) <= 1e-12, (k, row[k], r.row[o])
    old = sweep_from_dict(dict(OLD["p2020"], phase_averaged=True), name="p2020")
    cols = evaluate_chunk(old, 0, 24).columns
    for i, r in enumerate(study.results):
        for k in ("mmp_on_level", "mmp_dc_equivalent", "fmi_phase_avg", "fdi_phase_avg",
                  "mmp_on_level_phase_avg"):  # fmt: skip
            assert abs(cols[k][i] - r.row[k]) <= 1e-12, (k, i)


def _old(name: str) -> Any:
    """The engine's plan of a shipped sweep's old file (the fast path's input)."""
    return sweep_from_dict(copy.deepcopy(OLD[name]), name=name)


@pytest.mark.parametrize("name", sorted(OLD))
def test_shipped_sweeps_against_the_scalar_models(name):
    plan = _old(name)
    rng = np.random.default_rng(8)
    ids = sorted({0, plan.n - 1, *rng.integers(0, plan.n, 4).tolist()})
    for cid in ids:
        res = evaluate_chunk(plan, cid, cid + 1, keep_series=True)
        data = config(plan, cid)
        want = reference_series(data)
        got = res.series[0]
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-15 * np.max(np.abs(want)))
        light = from_dict(data["light"])
        cols = res.columns
        m = data["measure"]
        x_off = dc_signal(light.minimum(), data)
        assert cols["fmi"][0] == pytest.approx(fmi(want), abs=1e-12)
        # FDI's off-level rule (README, "Which X_ref,off"): X_ref,off is the light's own off
        # level, so FDI is undefined (NaN) only for a steady light, whose one level that is
        steady = light.maximum() == light.minimum()
        want_fdi = np.nan if steady else fdi(want, x_ref_off=x_off, threshold=m["threshold"])
        assert cols["fdi"][0] == pytest.approx(want_fdi, abs=1e-12, nan_ok=True)
        refs = {
            "on_level": dc_signal(light.maximum(), data),
            "dc_equivalent": dc_signal(light.mean(), data),
            "segment_mean": want.mean(),
        }
        for k in m["references"]:
            assert cols[f"x_ref_{k}"][0] == pytest.approx(refs[k], rel=1e-13)
            assert cols[f"mmp_{k}"][0] == pytest.approx(
                mmp(want, x_ref_on=refs[k], delta=m["delta"]), abs=1e-12
            )
        assert cols["light_mean"][0] == pytest.approx(light.mean(), rel=1e-14)
        assert cols["x_max"][0] == pytest.approx(want.max(), rel=1e-13)


@pytest.mark.parametrize("name", ["p2020", "lfm_map", "hdr_merge"])
def test_shipped_sweeps_against_quadrature(name):
    plan = _old(name)
    cid = plan.n // 3
    data = config(plan, cid)
    data["camera"]["frames"] = 12  # quadrature is slow; the windows are the sweep's
    series = evaluate_chunk(plan, cid, cid + 1, keep_series=True).series[0][:12]
    ref = reference(data["light"])
    t0, t1 = windows(data)
    au = np.empty(t0.shape)
    for ix in np.ndindex(t0.shape):
        au[ix] = quad_integral(ref, t0[ix], t1[ix])[0]
    want = _pixel(1000.0 * au.mean(axis=1), data)
    np.testing.assert_allclose(series, want, rtol=1e-9, atol=1e-12)


def test_shipped_sweeps_follow_the_schema():
    """The shipped sweeps are campaign files; the old form keeps its own schema."""
    jsonschema.Draft202012Validator.check_schema(sweep_schema())
    schema = campaign_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    for path in SHIPPED.glob("*.yaml"):
        jsonschema.validate(yaml.safe_load(path.read_text(encoding="utf-8")), schema)
    bad = yaml.safe_load(shipped_sweep("p2020").read_text(encoding="utf-8")) | {"axis": {}}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, schema)


# -- grids, samples, categories, and the engine's invariances --------------------------------
def test_grid_ids_are_c_order_over_the_axes_as_listed():
    plan = sweep_from_dict(sweep())
    axes = [np.linspace(50, 2000, 9), [0.1, 0.5, 0.9], [4.0, 11.0]]
    cols = evaluate_chunk(plan, 0, plan.n).columns
    assert plan.n == 54
    for k in range(plan.n):
        i, j, e = np.unravel_index(k, (9, 3, 2))
        assert cols["config_id"][k] == k
        assert cols["light.frequency_hz"][k] == axes[0][i]
        assert cols["light.duty_cycle"][k] == axes[1][j]
        assert cols["camera.exposure_ms"][k] == axes[2][e]


def test_generated_axes():
    plan = sweep_from_dict(
        sweep(
            axes={
                "light.frequency_hz": {"logspace": [50, 2000, 4]},
                "light.phase_deg": {"arange": [0, 360, 90]},
            }
        )
    )
    cols = evaluate_chunk(plan, 0, plan.n).columns
    f = np.unique(cols["light.frequency_hz"])
    np.testing.assert_allclose(f, np.geomspace(50, 2000, 4), rtol=1e-15)
    assert f[0] == 50 and f[-1] == 2000
    assert np.unique(cols["light.phase_deg"]).tolist() == [0, 90, 180, 270]


def _equal_tables(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> None:
    assert list(a) == list(b)
    for k in a:
        assert a[k].dtype == b[k].dtype, k
        if a[k].dtype.kind == "f":
            assert np.array_equal(a[k], b[k], equal_nan=True), k
        else:
            assert np.array_equal(a[k], b[k]), k


def _pieces(plan: Any, cuts: list[int]) -> dict[str, np.ndarray]:
    cuts = sorted({min(c, plan.n) for c in cuts})
    parts = [evaluate_chunk(plan, s, e).columns for s, e in itertools.pairwise(cuts)]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


INVARIANT = {
    "grid": sweep(),
    "noise": sweep(pixel={"noise": {"electrons_per_au": 20, "read_noise_e": 3, "seed": 7}}),
    "rows": sweep(
        camera={"fps": 30, "frames": 30, "exposure_ms": 4, "line_time_us": 30, "roi_rows": [10, 50]}
    ),
    "categories": sweep(
        axes={
            "light.frequency_hz": [90, 415],
            "light.edge": ["linear", "rc"],
            "pixel.hdr.timing": ["sequential", "simultaneous"],
        },
        camera={"fps": 30, "frames": 30},
        pixel={"full_well": 3.0, "hdr": {"exposures": [{"exposure_ms": 11}, {"exposure_ms": 1.1}]}},
    ),
    "sobol": sweep(
        axes=None,
        sample={
            "method": "sobol",
            "n": 50,
            "seed": 3,
            "ranges": {
                "light.frequency_hz": {"min": 50, "max": 2000, "scale": "log"},
                "camera.exposure_ms": [1, 20],
            },
        },
    ),
    "random": sweep(
        axes=None,
        sample={
            "method": "random",
            "n": 50,
            "seed": 3,
            "ranges": {"light.duty_cycle": [0.05, 0.95]},
        },
    ),
    "latin": sweep(
        axes=None,
        sample={"method": "latin", "n": 50, "seed": 3, "ranges": {"light.phase_deg": [0, 360]}},
    ),
}


@pytest.mark.parametrize("name", list(INVARIANT))
def test_results_do_not_depend_on_the_chunking(name):
    plan = sweep_from_dict(INVARIANT[name])
    whole = evaluate_chunk(plan, 0, plan.n).columns
    for cuts in ([0, 1, 7, 30, plan.n], [0, 13, plan.n], [*range(0, plan.n, 5), plan.n]):
        _equal_tables(whole, _pieces(plan, cuts))


def test_categorical_axes_match_separate_sweeps():
    data = INVARIANT["categories"]
    cols = evaluate_chunk(sweep_from_dict(data), 0, 8).columns
    for k in range(8):
        f, edge, timing = (
            cols[p][k] for p in ("light.frequency_hz", "light.edge", "pixel.hdr.timing")
        )
        one = copy.deepcopy(data)
        one["light"] |= {"frequency_hz": float(f), "edge": edge}
        one["pixel"]["hdr"]["timing"] = timing
        one["axes"] = {"light.phase_deg": [0]}
        single = evaluate_chunk(sweep_from_dict(one), 0, 1).columns
        for key in ("fmi", "fdi", "mmp_on_level", "x_mean", "saturated"):
            assert single[key][0] == cols[key][k], (key, k)


def test_samples_lie_in_their_ranges_and_follow_the_seed():
    data = INVARIANT["sobol"]
    cols = evaluate_chunk(sweep_from_dict(data), 0, 50).columns
    f, e = cols["light.frequency_hz"], cols["camera.exposure_ms"]
    assert f.min() >= 50 and f.max() <= 2000 and e.min() >= 1 and e.max() <= 20
    # log scale: the log of the frequency is spread evenly, so half lie below the geometric mean
    assert 20 <= np.sum(f < np.sqrt(50 * 2000)) <= 30
    again = evaluate_chunk(sweep_from_dict(copy.deepcopy(data)), 0, 50).columns
    assert np.array_equal(f, again["light.frequency_hz"])
    other = copy.deepcopy(data)
    other["sample"]["seed"] = 4
    assert not np.array_equal(
        f, evaluate_chunk(sweep_from_dict(other), 0, 50).columns["light.frequency_hz"]
    )
    # a Latin hypercube puts one point in each of the n equal strata of every range
    phase = evaluate_chunk(sweep_from_dict(INVARIANT["latin"]), 0, 50).columns["light.phase_deg"]
    assert sorted(np.floor(phase / 360 * 50).astype(int).tolist()) == list(range(50))


def test_rolling_shutter_roi_is_the_mean_of_its_rows():
    plan = sweep_from_dict(INVARIANT["rows"])
    for cid in (0, 17, plan.n - 1):
        got = evaluate_chunk(plan, cid, cid + 1, keep_series=True).series[0]
        data = config(plan, cid)
        light = from_dict(data["light"])
        e = data["camera"]["exposure_ms"] / 1000.0
        rows = [
            1000.0 * light.integral(k / 30 + r * 30e-6, k / 30 + r * 30e-6 + e)
            for k in range(30)
            for r in range(10, 50)
        ]
        want = np.asarray(rows).reshape(30, 40).mean(axis=1)
        np.testing.assert_allclose(got, want, rtol=1e-13)


def test_noise_is_poisson_in_electrons_and_keyed_by_config_id():
    data = sweep(
        light={"kind": "constant", "level": 1.0},
        camera={"fps": 30, "frames": 4000, "exposure_ms": 10},
        axes={"light.level": [1.0, 1.0, 2.0]},
        pixel={"noise": {"electrons_per_au": 10, "read_noise_e": 5, "seed": 1}},
    )
    plan = sweep_from_dict(data)
    x = evaluate_chunk(plan, 0, 3, keep_series=True).series
    for i, level in enumerate([1.0, 1.0, 2.0]):
        mean = 10.0 * level  # au: level x 10 ms
        var = mean / 10 + (5 / 10) ** 2  # Poisson in electrons, plus read noise, in au^2
        assert abs(x[i].mean() - mean) < 5 * np.sqrt(var / 4000)
        assert abs(x[i].var() - var) < 5 * var * np.sqrt(2 / 4000)
    assert not np.array_equal(x[0], x[1])  # two ids, two streams
    alone = evaluate_chunk(plan, 1, 2, keep_series=True).series[0]
    assert np.array_equal(alone, x[1])
    data["pixel"]["noise"]["seed"] = 2
    assert not np.array_equal(
        evaluate_chunk(sweep_from_dict(data), 1, 2, keep_series=True).series[0], x[1]
    )


@pytest.mark.parametrize(
    "light",
    [
        {
            "kind": "tabulated",
            "frequency_hz": 120,
            "time_s": [0, 0.3, 0.5, 1],
            "level": [0, 1, 0.5, 0],
        },
        {"kind": "blink", "carrier": dict(PWM), "frequency_hz": 1.5, "duty_cycle": 0.5},
        {"kind": "sum", "lights": [dict(PWM), {"kind": "ac", "mains_hz": 50}]},
    ],
    ids=["tabulated", "blink", "sum"],
)
def test_other_light_kinds_give_the_scalar_numbers(light):
    path = "light.frequency_hz" if light["kind"] != "sum" else "light.lights[0].frequency_hz"
    plan = sweep_from_dict(sweep(light=light, axes={path: [70, 241, 415]}))
    res = evaluate_chunk(plan, 0, 3, keep_series=True)
    for cid in range(3):
        np.testing.assert_allclose(
            res.series[cid], reference_series(config(plan, cid)), rtol=1e-13, atol=1e-15
        )


# -- user metrics ----------------------------------------------------------------------------
USER_METRIC = textwrap.dedent(
    '''
    import numpy as np

    def contrast(x, ctx):
        """(max - min) / mean of the series, and the MMP window's share by hand."""
        lo, hi = x.min(axis=0), x.max(axis=0)
        on = ctx.x_ref_on["dc_equivalent"]
        return {"contrast": (hi - lo) / x.mean(axis=0),
                "near_dc": np.mean(np.abs(x - on) <= ctx.delta * on, axis=0)}

    def wrong_shape(x, ctx):
        return x

    def raises(x, ctx):
        raise RuntimeError("boom")
    '''
)


@pytest.fixture
def metric_file(tmp_path, monkeypatch):
    path = tmp_path / "my_metrics.py"
    path.write_text(USER_METRIC, encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    return path


@pytest.mark.parametrize("how", ["file", "module", "extra"])
def test_user_metric_against_its_definition(metric_file, how, tmp_path):
    spec = {"file": f"{metric_file}:contrast", "module": "my_metrics:contrast"}.get(how)
    data = sweep(metrics=["fmi", "mmp", spec] if spec else ["fmi", "mmp"])
    if how == "extra":
        path = tmp_path / "s.yaml"
        path.write_text(yaml.safe_dump(data), encoding="utf-8")
        plan = load_sweep(path, extra_metrics=["my_metrics:contrast"])
    else:
        plan = sweep_from_dict(data)
    res = evaluate_chunk(plan, 0, plan.n, keep_series=True)
    x = res.series
    want = (x.max(axis=1) - x.min(axis=1)) / x.mean(axis=1)
    assert np.array_equal(res.columns["contrast"], want)
    # the hand-made MMP against the dc-equivalent reference is the built-in's
    assert np.array_equal(res.columns["near_dc"], res.columns["mmp_dc_equivalent"])
    assert list(res.columns)[-2:] == ["contrast", "near_dc"]


def test_user_metric_errors(metric_file):
    with pytest.raises(MetricError, match=r"'wrong_shape'.*shape \(40, 54\).*one value per"):
        evaluate_chunk(sweep_from_dict(sweep(metrics=["my_metrics:wrong_shape"])), 0, 54)
    with pytest.raises(MetricError, match=r"'raises'.*RuntimeError: boom.*from config_id 20\)"):
        evaluate_chunk(sweep_from_dict(sweep(metrics=["my_metrics:raises"])), 20, 30)


def test_a_sweep_file_states_a_metrics_direction(metric_file, tmp_path):
    """``{metric, higher_is}``: the file's direction over the plug-in's default, paths kept."""
    entry = {"metric": "my_metrics.py:contrast", "higher_is": "better"}  # from the file's folder
    data = sweep(metrics=["fmi", entry, {"metric": "fdi", "higher_is": "better"}])
    jsonschema.validate(data, sweep_schema())
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    plan = load_sweep(path, extra_metrics=[f"{metric_file}:contrast", "fdi"])  # named already
    assert [m.name for m in plan.metrics] == ["fmi", "contrast", "fdi"]
    assert [m.higher_is for m in plan.metrics] == ["worse", "better", "better"]
    assert plan.sweep.metrics[1].metric == f"{metric_file}:contrast"  # absolute, for workers
    assert get_metric(f"{metric_file}:contrast").higher_is == "worse"  # the plug-in's default
    again = sweep_from_dict(plan.sweep.model_dump(mode="json"))  # as sweep.json holds it
    assert [m.higher_is for m in again.metrics] == ["worse", "better", "better"]


# -- errors in sweep files -------------------------------------------------------------------
def _load(tmp_path: Path, text: str) -> Any:
    path = tmp_path / "bad.yaml"
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return load_sweep(path)


GOOD = """\
name: t
light: {kind: pwm, frequency_hz: 90, duty_cycle: 0.5}
camera: {fps: 30, frames: 10, exposure_ms: 5}
"""


@pytest.mark.parametrize(
    ("tail", "message"),
    [
        (
            "axes:\n  light.frequncy_hz: [1, 2]\n",
            r"bad.yaml:5: axes.light.frequncy_hz: names no parameter: light has no 'frequncy_hz'; "
            r"did you mean 'frequency_hz'\?",
        ),
        ("axes:\n  camera.frames: [10, 20]\n", r"bad.yaml:5: axes.camera.frames: cannot be swept"),
        (  # a path on through a number, or through a section left null: the reason, no crash
            "axes:\n  light.frequency_hz.x: [1, 2]\n",
            r"bad.yaml:5: axes.light.frequency_hz.x: names no parameter: light.frequency_hz has "
            r"no 'x' \(it has no keys\)$",
        ),
        (
            "axes:\n  pixel.hdr.gap_us: [1, 2]\n",
            r"bad.yaml:5: axes.pixel.hdr.gap_us: names no parameter: pixel.hdr has no 'gap_us' "
            r"\(it has no keys\)$",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5, 1.5]\n",
            r"bad.yaml:5: axes.light.duty_cycle: duty_cycle must be in \(0, 1\), got 1.5 "
            r"at index 1$",
        ),
        (
            "axes:\n  camera.exposure_ms: [5, -1]\n",
            r"bad.yaml:5: axes.camera.exposure_ms: must be > 0, got -1.0$",
        ),
        (
            "axes:\n  light.duty_cycle: {linspace: [0.1, 0.9]}\n",
            r"bad.yaml:5: axes.light.duty_cycle.linspace: must hold at least 3 items, got 2$",
        ),
        (
            "axes:\n  light.frequency_hz: {logspace: [0, 10, 3]}\n",
            r"bad.yaml:5: axes.light.frequency_hz.logspace: start and stop must be > 0$",
        ),
        (
            "axes:\n  light.duty_cycle: []\n",
            r"bad.yaml:5: axes.light.duty_cycle: must hold at least 1 item, got 0$",
        ),
        (
            "axes:\n  light.duty_cycle: 0.5\n",
            r"bad.yaml:5: axes.light.duty_cycle: an axis is a list of values or one of \{linspace",
        ),
        (
            "axes:\n  light.edge: [rc, 3]\n",
            r"bad.yaml:5: axes.light.edge: values must be all numbers or all names",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5]\nsample: {n: 3, ranges: {light.phase_deg: [0, 1]}}\n",
            r"bad.yaml:1: give either axes \(a grid\) or sample \(points\), not both or neither",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5]\nmetrics: [fmi, nosuch]\n",
            r"bad.yaml:6: metrics\[1\]: metric 'nosuch' is invalid, it must be one of \('fmi'",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5]\nmetrics: ['no_such_module_x:f']\n",
            r"bad.yaml:6: metrics\[0\]: .*cannot be imported: ModuleNotFoundError",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5]\n"
            "metrics:\n  - fmi\n  - {metric: fdi, higher_is: up}\n",
            r"bad.yaml:8: metrics\[1\].higher_is: 'up' is invalid, it must be one of "
            r"\('better', 'worse'\)$",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5]\nmetrics: [{metric: fdi, higher: better}]\n",
            r"bad.yaml:6: metrics\[0\].higher: unknown key; did you mean 'higher_is'\?",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5]\nmetrics: [fmi, {metric: fdi}]\n",
            r"bad.yaml:6: metrics\[1\].higher_is: is required",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5]\n"
            "metrics: [fmi, {metric: nosuch, higher_is: worse}]\n",
            r"bad.yaml:6: metrics\[1\].metric: metric 'nosuch' is invalid",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5]\nmetrics: [fmi, 3]\n",
            r"bad.yaml:6: metrics\[1\]: a metric is a name, MODULE:FUNCTION, or \{metric: NAME, "
            r"higher_is: better \| worse\}$",
        ),
        (
            "axes:\n  light.duty_cycle: [0.5]\nchunk_sise: 10\n",
            r"bad.yaml:6: chunk_sise: unknown key; did you mean 'chunk_size'\?",
        ),
        (
            "sample: {n: 3, ranges: {light.phase_deg: [10, 1]}}\n",
            r"bad.yaml:4: sample.ranges.light.phase_deg: must be \[min, max\] with min < max",
        ),
        (
            "sample: {method: latin, n: 20000000, ranges: {light.phase_deg: [0, 1]}}\n",
            r"bad.yaml:4: sample.n: a Latin hypercube is drawn whole.*use method sobol",
        ),
        (
            "sample: {n: 3, ranges: {light.duty_cycle: [0.5, 2]}}\n",
            r"bad.yaml:4: sample.ranges.light.duty_cycle: 2.0: duty_cycle must be in \(0, 1\)",
        ),
    ],
    ids=[
        "unknown-param",
        "fixed",
        "through-a-number",
        "through-null",
        "bad-value",
        "bad-camera-value",
        "short-linspace",
        "log-zero",
        "empty",
        "scalar",
        "mixed",
        "both",
        "unknown-metric",
        "import",
        "bad-direction",
        "direction-key",
        "entry-no-direction",
        "entry-unknown-metric",
        "metric-number",
        "unknown-key",
        "reversed-range",
        "latin-too-large",
        "range-outside",
    ],
)
def test_sweep_file_errors_name_the_line_and_key(tmp_path, tail, message):
    with pytest.raises(FlickerVideoError, match=message) as info:
        _load(tmp_path, GOOD + tail)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, SceneError | ParameterError)


def test_values_valid_alone_but_not_together_name_their_configurations():
    data = sweep(
        light=dict(PWM, edge="linear"),
        axes={"light.duty_cycle": [0.5, 0.05], "light.hlc": [0.01, 0.2]},
    )
    plan = sweep_from_dict(data)  # each value is valid with the file's other parameters
    with pytest.raises(
        ParameterError,
        match=r"^in the configurations from config_id 0: "
        r"light\.hlc must be <= min\(duty_cycle, 1 - duty_cycle\) / 2",
    ):
        evaluate_chunk(plan, 0, 4)
    assert evaluate_chunk(plan, 0, 2).columns["fmi"].shape == (2,)  # duty 0.5: both valid


def test_a_tabulated_light_from_csv_is_read_beside_the_sweep_file(tmp_path):
    (tmp_path / "wave.csv").write_text("time_s,level\n0,0\n0.3,1\n0.5,0.5\n1,0\n", encoding="utf-8")
    data = sweep(
        light={"kind": "tabulated", "frequency_hz": 120, "csv": "wave.csv"},
        axes={"light.phase_deg": [0, 90]},
    )
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    plan = load_sweep(path)
    assert plan.data["light"]["level"] == [0.0, 1.0, 0.5, 0.0]  # inlined: workers need no file
    res = evaluate_chunk(plan, 0, 2, keep_series=True)
    for cid in range(2):
        np.testing.assert_allclose(res.series[cid], reference_series(config(plan, cid)), rtol=1e-13)
    (tmp_path / "wave.csv").write_text("time_s,level\n0,0\n", encoding="utf-8")
    with pytest.raises(FlickerVideoError, match=r"s.yaml:\d+: light.csv: .*wave.csv"):
        load_sweep(path)
