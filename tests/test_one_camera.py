"""One camera: a sweep of a campaign gives what ``dataset`` + ``measure`` of the same campaign give.

For every shipped scene (au, the paper pixel with HDR, RGGB and RCCB mosaics, DOL HDR, the
split pixel, companding, blur), a campaign of three axes is run twice from its file: as
``flickervideo sweep`` (each ROI's series computed for the configuration, no frames written)
and as ``flickervideo dataset`` (each configuration rendered whole, EXR). Each render is then
measured by ``flickervideo measure``'s own functions, and every (configuration, ROI[, plane])
row of the sweep must equal that measurement: 1e-6 relative on what is read from float32 EXR
frames, 1e-12 on the exact truth (run.json's ground truth), with noise off. With noise on, the
ROI means of 200 configurations that differ only by their noise must agree in distribution
between the two (a two-sample KS test with its power check).
"""

from __future__ import annotations

import json
import math
import shutil
from importlib import resources
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml
from _cli import run_cli

from flickervideo.measure import measure, open_measurement

SCENES = Path(str(resources.files("flickervideo") / "scenes"))
FRAMES = 4

#: Three axes per shipped scene, two values each, over keys of different stages: the light, the
#: exposure timing, and the sensor or HDR where the scene has one.
AXES = {
    "banding_ac50": {
        "background.source.mains_hz": [50, 60],
        "camera.exposure_ms": [7, 4],
        "camera.start_ms": [0, 3],
    },
    "headlamp_hdr": {
        "lights[name=headlamp].source.frequency_hz": [197, 90],
        "hdr.exposures[1].exposure_ms": [0.6875, 1.0],
        "camera.start_ms": [0, 2],
    },
    "lfm_split_pixel": {
        "lights[name=headlamp].source.frequency_hz": [197, 90],
        "lights[name=headlamp].source.duty_cycle": [0.2, 0.5],
        "camera.start_ms": [0, 2],
    },
    "p2020_chart": {
        "lights[name=led_70hz_d10].source.lights[2].frequency_hz": [70, 100],
        "camera.exposure_ms": [5, 11],
        "camera.start_ms": [2100],
    },
    "p2020_validation": {
        "lights[0].source.lights[1].frequency_hz": [70, 90],
        "camera.exposure_ms": [11, 5],
        "camera.start_ms": [-1000, -990],
    },
    "paper_hdr": {
        "lights[name=lamp].source.frequency_hz": [197, 90],
        "hdr.exposures[1].exposure_ms": [0.6875, 1.0],
        "camera.start_ms": [0, 2],
    },
    "traffic_light": {
        "lights[name=red].source.lights[0].frequency_hz": [200, 150],
        "camera.exposure_ms": [1, 2],
        "camera.start_ms": [0, 5],
    },
    "traffic_light_rggb": {
        "lights[name=red].source.lights[0].frequency_hz": [200, 150],
        "camera.exposure_ms": [0.5, 1],
        "camera.start_ms": [0, 5],
    },
}

#: Columns of a sweep row and of measure's metrics.json entry that must agree.
MEASURED = ("x_mean", "x_min", "x_max", "fmi", "fdi", "mmp", "x_ref_off", "x_ref_on")
#: The ground truth's entries (run.json) a sweep row carries as ``truth_<key>``.
TRUTH = ("mean_au", "min_au", "max_au", "fmi", "mmp")


def test_every_shipped_scene_has_its_campaign():
    assert sorted(AXES) == sorted(p.stem for p in SCENES.glob("*.yaml"))


def _noiseless(name: str, folder: Path) -> str:
    """The shipped scene copied beside its files with every noise term off; its file name."""
    for p in SCENES.iterdir():
        if p.is_file():
            shutil.copy(p, folder / p.name)
    data = yaml.safe_load((SCENES / f"{name}.yaml").read_text(encoding="utf-8"))
    sensor = data.get("sensor")
    if isinstance(sensor, dict):
        if sensor.get("model") == "paper":
            sensor.pop("noise", None)
        else:
            sensor["noise"] = False
    (folder / f"{name}.yaml").write_text(yaml.safe_dump(data), encoding="utf-8")
    return f"{name}.yaml"


def _close(got: object, want: object, rel: float, where: str) -> None:
    """Equal within ``rel`` (relative, absolute near 0); None, NaN and null all mean undefined."""
    g = None if got is None or (isinstance(got, float) and math.isnan(got)) else got
    w = None if want is None or (isinstance(want, float) and math.isnan(want)) else want
    if isinstance(g, bool) or isinstance(w, bool) or g is None or w is None:
        assert g == w, where
        return
    assert float(g) == pytest.approx(float(w), rel=rel, abs=rel * 1e-3), where


@pytest.mark.parametrize("name", sorted(AXES))
def test_a_sweep_row_is_the_measurement_of_the_render(name, tmp_path):
    scene_file = _noiseless(name, tmp_path)
    campaign = {"name": f"one_{name}", "scene": scene_file, "axes": AXES[name],
                "frames": FRAMES, "formats": ["exr"]}  # fmt: skip
    path = tmp_path / "campaign.yaml"
    path.write_text(yaml.safe_dump(campaign), encoding="utf-8")
    common = ["--workers", "1", "-q"]
    rc, _, err = run_cli(["sweep", str(path), "-o", str(tmp_path / "sweep"), *common])
    assert rc == 0, err
    rc, _, err = run_cli(["dataset", str(path), "-o", str(tmp_path / "dataset"), *common])
    assert rc == 0, err
    rows = pq.read_table(tmp_path / "sweep" / "results").to_pylist()
    n = math.prod(len(v) for v in AXES[name].values())
    assert sorted({r["config_id"] for r in rows}) == list(range(n))
    renders = tmp_path / "dataset" / "renders"
    checked = 0
    for cid in range(n):
        folder = renders / f"{cid:06d}"
        src, rois, opts = open_measurement(folder)
        measured = measure(src, rois, opts).rois
        truth = {
            e["name"]: e
            for e in json.loads((folder / "run.json").read_text(encoding="utf-8"))["ground_truth"][
                "rois"
            ]
        }
        mine = {(r["roi"], r["plane"]): r for r in rows if r["config_id"] == cid}
        assert set(mine) == {(e["roi"], e["plane"]) for e in measured}, (name, cid)
        for e in measured:
            row = mine[(e["roi"], e["plane"])]
            where = f"{name} config {cid} {e['roi']}/{e['plane']}"
            for key in MEASURED:
                if key in e:
                    _close(row[key], e[key], 1e-6, f"{where} {key}")
                    checked += 1
            for key in TRUTH:
                if key in truth[e["roi"]]:
                    _close(row[f"truth_{key}"], truth[e["roi"]][key], 1e-12, f"{where} {key}")
                    checked += 1
    assert checked >= n * 4


def _campaign_rows(path: Path, out: Path) -> list[float]:
    rc, _, err = run_cli(["sweep", str(path), "-o", str(out), "--workers", "1", "-q"])
    assert rc == 0, err
    rows = pq.read_table(out / "results").to_pylist()
    return [r["x_mean"] for r in sorted(rows, key=lambda r: r["config_id"]) if r["roi"] == "lamp"]


def test_noisy_sweep_rows_agree_in_distribution_with_the_renders(tmp_path):
    """200 configurations that differ only by their noise (the noisy paper pixel of
    ``paper_hdr``): a sweep draws each window's noise from its own keyed streams, a dataset's
    render the frame's, so the draws differ; their ROI means must share one distribution
    (two-sample KS, scipy), and the same test must tell a lamp 2 % brighter (its power)."""
    from scipy.stats import ks_2samp

    n = 200
    same = {"lights[name=lamp].source.phase_deg": [0] * n}
    base = {"scene": "paper_hdr", "frames": 2, "formats": ["exr"], "seed": 5}
    path = tmp_path / "noisy.yaml"
    path.write_text(yaml.safe_dump(base | {"name": "noisy", "axes": same}), encoding="utf-8")
    brighter = tmp_path / "brighter.yaml"
    axes = same | {"lights[name=lamp].source.contrast": [5.0 * 1.02]}  # the scene's 5.0 + 2 %
    brighter.write_text(yaml.safe_dump(base | {"name": "bright", "axes": axes}), encoding="utf-8")
    swept = _campaign_rows(path, tmp_path / "sweep")
    bright = _campaign_rows(brighter, tmp_path / "bright")
    rc, _, err = run_cli(["dataset", str(path), "-o", str(tmp_path / "d"), "--workers", "1", "-q"])
    assert rc == 0, err
    rendered = []
    for cid in range(n):
        src, rois, opts = open_measurement(tmp_path / "d" / "renders" / f"{cid:06d}")
        rendered += [e["mean"] for e in measure(src, rois, opts).rois if e["roi"] == "lamp"]
    assert len(swept) == len(rendered) == n and len(set(swept)) == n  # every one its own draw
    assert ks_2samp(swept, rendered).pvalue > 0.01
    assert ks_2samp(bright, rendered).pvalue < 1e-6
