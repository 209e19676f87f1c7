"""Tests of the seed paper's validation study (run_p2020_study, P2020Config) and its report files.

Where the expected numbers come from:

- the grid and the levels: the seed paper's Table 2 (70, 89, 241, 415 Hz x 10, 50, 90 % x 5 and
  11 ms = 24 configurations; RC edges with HLC 0.001; off 0.25 au, on 0.75 au);
- the time series: an independent computation, 1000 x the integral over
  [k/30, k/30 + E] of the RC-edged PWM level, with the level written here from the RC formulas of
  ``docs/design.md``, "PWM" (steady-state v0, vD solved by hand) and integrated numerically with
  ``scipy.integrate.quad`` piece by piece between the drive's edges;
- 70 / 30 = 7 / 3, so the exposure phase k * 7/3 mod 1 takes 3 values: the series repeats with
  period 3;
- the MMP reference of the Discussion: 11 ms x 0.75 au = 8.25 au, never reached (MMP 0);
- the paper's trend "FDI is also higher for the 11 ms use case";
- the report's figure names: the paper's figure captions (Fig. 3: 5 ms, 70 Hz, 10 %; Fig. 5:
  11 ms, 415 Hz, 50 %; Figs. 7-12: FMI, FDI, MMP at 5 and 11 ms; Fig. 13: 11 ms, 70 Hz, 10 %).
"""

from __future__ import annotations

import csv
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from flickervideo.errors import ParameterError
from flickervideo.study import (
    RESULT_COLUMNS,
    P2020Config,
    run_p2020_study,
    write_p2020_report,
)
from flickervideo.study.report import planned_files

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

# ---------------------------------------------------------------------------------------------
# an independent RC-edged PWM level and its window integral


def _rc_level(t: float, f: float, D: float, H: float, offset: float, contrast: float) -> float:
    """The RC edge of ``docs/design.md``, "PWM": tau_u = H / ln 2 (periods); on the drive's on-part
    w = 1 - (1 - v0) exp(-u / tau_u), on the off-part w = vD exp(-(u - D) / tau_u). The periodic
    steady state solves vD = 1 - (1 - v0) b, v0 = vD a (b = exp(-D/tau_u),
    a = exp(-(1 - D)/tau_u)): vD = (1 - b) / (1 - a b), v0 = a vD."""
    tau = H / math.log(2.0)
    a, b = math.exp(-(1 - D) / tau), math.exp(-D / tau)
    vD = (1 - b) / (1 - a * b)
    v0 = a * vD
    u = (f * t) % 1.0
    w = 1 - (1 - v0) * math.exp(-u / tau) if u < D else vD * math.exp(-(u - D) / tau)
    return offset + contrast * w


def _window_au(t0: float, t1: float, f: float, D: float, *, H=0.001, offset=0.25, contrast=0.5):
    """1000 x integral of the level over [t0, t1] (au = level x ms), by quadrature per piece."""
    n0, n1 = math.floor(t0 * f) - 1, math.ceil(t1 * f) + 1
    edges = sorted({t for n in range(n0, n1 + 1) for t in (n / f, (n + D) / f) if t0 < t < t1})
    pts = [t0, *edges, t1]
    total = 0.0
    for a, b in itertools.pairwise(pts):
        v, _ = quad(
            _rc_level,
            a,
            b,
            args=(f, D, H, offset, contrast),
            epsabs=1e-15,
            epsrel=1e-13,
            limit=200,
        )
        total += v
    return 1000.0 * total


@pytest.fixture(scope="module")
def default_study():
    return run_p2020_study()


# ---------------------------------------------------------------------------------------------
# the default grid


def test_defaults_are_table_2():
    cfg = P2020Config()
    assert cfg.frequencies_hz == (70.0, 89.0, 241.0, 415.0)
    assert cfg.duty_cycles == (0.1, 0.5, 0.9)
    assert cfg.exposures_ms == (5.0, 11.0)
    assert (cfg.edge, cfg.hlc, cfg.phase_deg) == ("rc", 0.001, 0.0)
    # off 0.25 au, on 0.75 au = offset + contrast
    assert cfg.offset == 0.25 and cfg.offset + cfg.contrast == 0.75
    assert (cfg.threshold, cfg.delta, cfg.fps) == (0.1, 0.1, 30.0)


def test_default_grid_has_24_rows_in_grid_order(default_study):
    res = default_study.results
    assert len(res) == 24  # "All in all, 24 configurations were simulated."
    keys = [(r.exposure_ms, r.duty_cycle, r.frequency_hz) for r in res]
    assert keys == sorted(keys)  # exposure, then duty cycle, then frequency
    assert len(set(keys)) == 24
    for r in res:
        assert set(r.row) == set(RESULT_COLUMNS)
        assert r.signal.shape == (300,)
        assert (r.row["frequency_hz"], r.row["duty_cycle"], r.row["exposure_ms"]) == (
            r.frequency_hz,
            r.duty_cycle,
            r.exposure_ms,
        )


def test_time_series_70hz_10pct_5ms_is_the_window_integral(default_study):
    r = default_study.find(70.0, 0.1, 5.0)
    x = r.signal
    expected = np.array([_window_au(k / 30, k / 30 + 0.005, 70.0, 0.1) for k in range(3)])
    # by hand: phase 0 holds the whole pulse, 1.25 + 500 / 700 au; phase 1/3 misses it, 1.25 au
    assert expected[0] == pytest.approx(1.25 + 5 / 7, rel=1e-9)
    assert expected[1] == pytest.approx(1.25, rel=1e-12)
    # 70 / 30 = 7 / 3: the phase repeats every 3 frames, so the series has 3 distinct values
    np.testing.assert_allclose(x, np.tile(expected, 100), rtol=1e-10)
    distinct = np.unique(np.round(x, 9))
    assert distinct.size == 3
    for v in distinct:
        assert np.sum(np.isclose(x, v, rtol=1e-9)) == 100


@pytest.mark.parametrize(
    ("f", "d", "e"), [(89.0, 0.5, 11.0), (415.0, 0.9, 5.0), (241.0, 0.1, 11.0)]
)
def test_other_time_series_are_window_integrals(default_study, f, d, e):
    x = default_study.find(f, d, e).signal
    ks = [0, 1, 7, 150, 299]
    expected = [_window_au(k / 30, k / 30 + e / 1000, f, d) for k in ks]
    np.testing.assert_allclose(x[ks], expected, rtol=1e-10)


def test_mmp_on_level_reference_of_the_discussion(default_study):
    row = default_study.find(70.0, 0.1, 11.0).row
    assert row["x_ref_on_level"] == pytest.approx(8.25, rel=1e-14)  # 11 ms x 0.75 au
    assert row["mmp_on_level"] == 0.0
    assert row["mmp_on_level_phase_avg"] == 0.0
    assert row["x_ref_dc_equivalent"] == pytest.approx(3.3, rel=1e-12)  # the paper's "3.4"
    assert row["x_ref_off"] == pytest.approx(2.75, rel=1e-14)
    # the signal never exceeds 2.75 + 0.5 x 1000 x 0.1 / 70 au (the whole pulse in the window)
    assert row["x_max_any_phase"] == pytest.approx(2.75 + 5 / 7, rel=1e-9)
    assert row["x_min_any_phase"] == pytest.approx(2.75, rel=1e-12)
    assert row["x_max"] <= row["x_max_any_phase"] + 1e-12


def test_references_follow_the_levels(default_study):
    for r in default_study.results:
        row, e, d = r.row, r.exposure_ms, r.duty_cycle
        assert row["x_ref_off"] == pytest.approx(0.25 * e, rel=1e-14)
        assert row["x_ref_on_level"] == pytest.approx(0.75 * e, rel=1e-12)
        assert row["x_ref_dc_equivalent"] == pytest.approx(e * (0.25 + 0.5 * d), rel=1e-12)
        assert row["x_ref_segment_mean"] == pytest.approx(float(np.mean(r.signal)), rel=1e-15)
        assert row["x_min"] == float(np.min(r.signal))
        assert row["x_max"] == float(np.max(r.signal))
        # over uniform phase the segment mean is the DC equivalent: their MMP limits agree
        assert row["mmp_segment_mean_phase_avg"] == pytest.approx(
            row["mmp_dc_equivalent_phase_avg"], abs=1e-12
        )
        assert row["saturated"] is False


def test_fdi_at_11ms_at_least_fdi_at_5ms(default_study):
    # the paper: "FDI is also higher for the 11 ms use case"
    for f in (70.0, 89.0, 241.0, 415.0):
        for d in (0.1, 0.5, 0.9):
            lo, hi = default_study.find(f, d, 5.0).row, default_study.find(f, d, 11.0).row
            assert hi["fdi"] >= lo["fdi"], (f, d)
            assert hi["fdi_phase_avg"] >= lo["fdi_phase_avg"], (f, d)


def test_apparent_frequencies(default_study):
    # by hand: |f - 30 round(f / 30)|
    expected = {70.0: 10.0, 89.0: 1.0, 241.0: 1.0, 415.0: 5.0}
    for r in default_study.results:
        assert r.row["apparent_frequency_hz"] == pytest.approx(expected[r.frequency_hz])


def test_metrics_recomputed_from_the_signal(default_study):
    from flickervideo.metrics import fdi, fmi, mmp

    for r in default_study.results:
        row, x = r.row, r.signal
        assert row["fmi"] == float(fmi(x))
        assert row["fdi"] == float(fdi(x, x_ref_off=row["x_ref_off"]))
        for k in ("on_level", "dc_equivalent", "segment_mean"):
            assert row[f"mmp_{k}"] == float(mmp(x, x_ref_on=row[f"x_ref_{k}"]))


def test_phase_averaged_values_70hz_10pct_11ms(default_study):
    # step closed forms (see test_phase_average.py): FMI 10/87, FDI 0.793, MMP(DC eq.) 0.8084;
    # the RC edge with HLC 0.001 (tau 21 us) moves them by less than 1e-3
    row = default_study.find(70.0, 0.1, 11.0).row
    assert row["fmi_phase_avg"] == pytest.approx(10 / 87, abs=1e-6)
    assert row["fdi_phase_avg"] == pytest.approx(0.793, abs=1e-3)
    assert row["mmp_dc_equivalent_phase_avg"] == pytest.approx(0.8084, abs=1e-3)


def test_find_unknown_point(default_study):
    with pytest.raises(KeyError):
        default_study.find(71.0, 0.1, 5.0)


# ---------------------------------------------------------------------------------------------
# configuration options


def test_progress_is_called_once_per_configuration():
    calls = []
    cfg = P2020Config(frequencies_hz=(70, 415), duty_cycles=(0.5,), exposures_ms=(5,), frames=4)
    study = run_p2020_study(cfg, progress=lambda: calls.append(1))
    assert len(calls) == len(study.results) == 2


def test_sensitivity_and_full_well():
    base = P2020Config(
        frequencies_hz=(70.0,), duty_cycles=(0.5,), exposures_ms=(5.0, 11.0), frames=30
    )
    pix = P2020Config(
        frequencies_hz=(70.0,),
        duty_cycles=(0.5,),
        exposures_ms=(5.0, 11.0),
        frames=30,
        sensitivity=2.0,
        full_well_au=4.0,
    )
    a, b = run_p2020_study(base), run_p2020_study(pix)
    for ra, rb in zip(a.results, b.results, strict=True):
        np.testing.assert_allclose(rb.signal, np.minimum(2.0 * ra.signal, 4.0), rtol=1e-15)
        e = ra.exposure_ms
        # a reference patch goes through the same pixel: scaled, then clipped
        assert rb.row["x_ref_off"] == pytest.approx(min(2 * 0.25 * e, 4.0))
        assert rb.row["x_ref_on_level"] == pytest.approx(min(2 * 0.75 * e, 4.0))
        assert rb.row["saturated"] is bool(np.max(rb.signal) >= 4.0)
        assert rb.row["x_max_any_phase"] <= 4.0
    # 5 ms at 70 Hz, 50 %: the on-part (7.1 ms) can hold the whole window, 2 x 3.75 au > 4
    r5 = b.find(70.0, 0.5, 5.0).row
    assert r5["saturated"] is True
    assert r5["x_max_any_phase"] == 4.0


def test_values_are_sorted_and_converted():
    cfg = P2020Config(frequencies_hz=[415, 70], duty_cycles=[0.9, 0.1], exposures_ms=(11, 5))
    assert cfg.frequencies_hz == (70.0, 415.0)
    assert cfg.duty_cycles == (0.1, 0.9)
    assert cfg.exposures_ms == (5.0, 11.0)
    assert P2020Config(frequencies_hz=100).frequencies_hz == (100.0,)


def test_to_dict_round_trips():
    cfg = P2020Config(frequencies_hz=(70.0,), frames=10)
    d = cfg.to_dict()
    assert d["frequencies_hz"] == (70.0,) and d["frames"] == 10
    assert P2020Config(**d) == cfg


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"duty_cycles": (0.5, 1.5)}, r"duty_cycles\[1\] must be in \(0, 1\), got 1\.5"),
        ({"duty_cycles": (0.0,)}, r"duty_cycles\[0\] must be in \(0, 1\)"),
        ({"frames": 1}, r"frames must be an integer >= 2, got 1"),
        ({"frames": 2.5}, r"frames must be an integer >= 2"),
        ({"frames": True}, r"frames must be an integer >= 2"),
        ({"frequencies_hz": (70.0, 89.0, 70.0)}, r"frequencies_hz must not repeat values"),
        ({"exposures_ms": (5.0, 5.0)}, r"exposures_ms must not repeat values"),
        ({"frequencies_hz": ()}, r"frequencies_hz must hold at least one value"),
        ({"frequencies_hz": (0.0,)}, r"frequencies_hz\[0\] must be > 0"),
        ({"exposures_ms": (5.0, 40.0)}, r"ends 40 ms after the row's start.*frame period"),
        ({"fps": 0.0}, r"fps must be > 0"),
        ({"edge": "square"}, r"edge 'square' is invalid, it must be one of \('step'"),
        ({"hlc": -0.1}, r"hlc must be >= 0"),
        ({"threshold": -0.1}, r"threshold must be >= 0"),
        ({"delta": math.nan}, r"delta must be"),
        ({"sensitivity": 0.0}, r"sensitivity must be > 0"),
        ({"full_well_au": 0.0}, r"full_well_au must be > 0 \(inf for none\)"),
        ({"offset": -0.25}, r"offset must be >= 0"),
        ({"edge": "step"}, r"hlc must be 0 for edge 'step'"),
    ],
)
def test_config_errors(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        P2020Config(**kwargs)


def test_non_numeric_full_well_is_a_parameter_error():
    # one exception root (STYLE.md item 7), as for every other parameter of the config
    with pytest.raises(ParameterError, match=r"full_well_au"):
        P2020Config(full_well_au="lots")


def test_non_numeric_grid_value_is_a_parameter_error():
    with pytest.raises(ParameterError, match=r"frequencies_hz\[0\] must be a number, got 'lots'"):
        P2020Config(frequencies_hz=("lots",))


def test_exposure_equal_to_frame_period_is_accepted():
    cfg = P2020Config(
        frequencies_hz=(90.0,), duty_cycles=(0.5,), exposures_ms=(1000 / 30,), frames=3
    )
    r = run_p2020_study(cfg).results[0]
    # a window of one frame period holds exactly 3 periods of the 90 Hz light: the signal is
    # 1000 / 30 ms x the mean level 0.5 in every frame, and nothing flickers
    np.testing.assert_allclose(r.signal, 1000 / 30 * 0.5, rtol=1e-12)
    assert r.row["fmi"] == pytest.approx(0.0, abs=1e-12)


# ---------------------------------------------------------------------------------------------
# the report folder


def _is_png(path: Path) -> bool:
    return path.read_bytes()[:8] == PNG_SIGNATURE


@pytest.fixture(scope="module")
def default_report(tmp_path_factory, default_study):
    out = tmp_path_factory.mktemp("default_report") / "p2020"
    ticks = []
    write_p2020_report(default_study, out, progress=lambda: ticks.append(1))
    return out, len(ticks)


def test_default_report_has_the_paper_figures(default_report, default_study):
    out, ticks = default_report
    names = {p.name for p in out.iterdir()}
    expected = {
        "fig03_waveform_5ms_70hz_duty10.png",  # Fig. 3: 5 ms, 70 Hz, 10 %
        "fig04_signal_5ms_70hz_duty10.png",  # Fig. 4: its time series
        "fig05_waveform_11ms_415hz_duty50.png",  # Fig. 5: 11 ms, 415 Hz, 50 %
        "fig06_signal_11ms_415hz_duty50.png",  # Fig. 6: its time series
        "fig07_fmi_5ms.png",
        "fig08_fmi_11ms.png",
        "fig09_fdi_5ms.png",
        "fig10_fdi_11ms.png",
        "fig11_mmp_5ms.png",
        "fig12_mmp_11ms.png",
        "fig13_waveform_11ms_70hz_duty10.png",  # Fig. 13: 11 ms, 70 Hz, 10 %
    }
    assert names == expected | {"results.csv", "summary.md", "study.json"}
    for n in expected:
        assert _is_png(out / n), n
    # one progress tick per file written, as planned for the progress bar
    assert ticks == planned_files(default_study) == 13
    with open(out / "results.csv", newline="", encoding="utf-8") as fh:
        assert sum(1 for _ in csv.DictReader(fh)) == 24


def test_report_without_the_paper_examples_names_figures_by_content(tmp_path):
    cfg = P2020Config(
        frequencies_hz=(100.0, 200.0), duty_cycles=(0.3,), exposures_ms=(4.0,), frames=6
    )
    study = run_p2020_study(cfg)
    ticks = []
    out = write_p2020_report(study, tmp_path / "r", progress=lambda: ticks.append(1))
    assert out == tmp_path / "r"
    names = {p.name for p in out.iterdir()}
    figures = {
        "waveform_4ms_100hz_duty30.png",
        "signal_4ms_100hz_duty30.png",
        "waveform_4ms_200hz_duty30.png",
        "signal_4ms_200hz_duty30.png",
        "fmi_4ms.png",
        "fdi_4ms.png",
        "mmp_4ms.png",
    }
    assert names == figures | {"results.csv", "summary.md", "study.json"}
    assert all(_is_png(out / n) for n in figures)
    assert len(ticks) == planned_files(study) == len(figures) + 2
