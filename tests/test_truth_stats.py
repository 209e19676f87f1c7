"""run.json's truth statistics are those of the ROI's exact series over the measured frames.

Where the numbers come from: ``groundtruth.csv``, read back with the :mod:`csv` module (the
exact ROI mean per frame the render wrote, float64 by ``repr``), over the frames
``measure.start_frame`` .. last that the metrics count. The light-side long-run average is
checked against exposure x the light's level by hand: the traffic light's red lamp ends its
schedule on a constant 0.04, seen for 1 ms, over an ROI inside the lamp (weight 1).

Every shipped scene is rendered cut to a few frames (as ``tests/_render_digest.py`` cuts them;
the chart from 2.1 s, where its lamps flicker) with its first measured frame moved to 2, so
that the frames before it must be left out; the traffic light whole (6 s), where the lamps'
schedules change inside the measured stretch.
"""

from __future__ import annotations

import csv
import json
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import yaml

from flickervideo.render import render
from flickervideo.scene import scene_from_dict

SCENES = Path(str(resources.files("flickervideo") / "scenes"))
SHIPPED = sorted(p.stem for p in SCENES.glob("*.yaml"))
#: Exposure start of the cut scene, ms (where the scene's lights do something).
START_MS = {"p2020_chart": 2100.0}


def _scene(name: str, **measure):
    """The shipped scene cut to 5 frames, measured from frame 2 (EXR only)."""
    data = yaml.safe_load((SCENES / f"{name}.yaml").read_text(encoding="utf-8"))
    data["camera"]["frames"] = 5
    data["camera"]["start_ms"] = START_MS.get(name, data["camera"].get("start_ms", 0.0))
    m = data.setdefault("measure", {})
    for key in ("reference_off_frames", "reference_on_frames"):
        m.pop(key, None)
    m.update({"start_frame": 2, **measure})
    data.setdefault("output", {})["formats"] = ["exr"]
    return scene_from_dict(data, base=SCENES, name=name)


def _groundtruth(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    values = np.array([[float(v) for v in row] for row in rows[1:]])
    return {name: values[:, i] for i, name in enumerate(rows[0])}


def _truth(out: Path) -> dict[str, dict]:
    run = json.loads((out / "run.json").read_text(encoding="utf-8"))
    return {e["name"]: e for e in run["ground_truth"]["rois"]}


@pytest.mark.parametrize("name", SHIPPED)
def test_truth_statistics_are_the_groundtruth_series_over_the_measured_frames(name, tmp_path):
    scene = _scene(name)
    render(scene, tmp_path / "out")
    table = _groundtruth(tmp_path / "out" / "groundtruth.csv")
    truth = _truth(tmp_path / "out")
    n_exp = len(scene.camera.exposures_ms)
    for roi in scene.rois:
        e = truth[roi.name]
        if scene.physical:  # electrons, one column per exposure
            columns = [table[f"{roi.name}.e{k}"][2:] for k in range(n_exp)]
            got = list(zip(e["mean_electrons"], e["min_electrons"], e["max_electrons"],
                           strict=True))  # fmt: skip
        else:
            columns = [table[roi.name][2:]]
            got = [(e["mean_au"], e["min_au"], e["max_au"])]
        for x, (mean, lo, hi) in zip(columns, got, strict=True):
            assert x.size == 3
            assert mean == pytest.approx(x.mean(), rel=1e-12), roi.name
            assert (lo, hi) == (x.min(), x.max()), roi.name
        # the segment mean the metrics used is the same number
        if e["x_ref_on_kind"] == "segment_mean":
            assert e["x_ref_on"] == (e["mean_electrons"][0] if scene.physical else e["mean_au"])


def test_traffic_light_means_are_the_stretch_means_not_the_lamps_last_level(tmp_path):
    # the whole scene: 180 frames (6 s) over which each lamp's schedule changes
    data = yaml.safe_load((SCENES / "traffic_light.yaml").read_text(encoding="utf-8"))
    data["output"] = {"formats": ["exr"]}
    render(scene_from_dict(data, base=SCENES, name="traffic_light"), tmp_path / "out")
    table = _groundtruth(tmp_path / "out" / "groundtruth.csv")
    truth = _truth(tmp_path / "out")
    assert table["frame"].tolist() == list(range(180))
    for lamp in ("red", "amber", "green", "background"):
        x = table[lamp]  # frames 0-179: measure.start_frame is 0
        assert truth[lamp]["mean_au"] == pytest.approx(x.mean(), rel=1e-12)
        assert (truth[lamp]["min_au"], truth[lamp]["max_au"]) == (x.min(), x.max())
    # the red lamp flickers for 3 s, then shows 0.04 for 3 s: its mean is neither value
    assert truth["red"]["mean_au"] == pytest.approx(0.836, abs=5e-4)
    assert truth["amber"]["mean_au"] == pytest.approx(1.093, abs=5e-4)
    # the light side: 1 ms x the level each schedule ends on (red and green 0.04, amber its
    # PWM: 4 x 35 % = 1.4), what run.json called mean_au before
    assert truth["red"]["light_long_run_mean_au"] == pytest.approx(0.04, rel=1e-12)
    assert truth["green"]["light_long_run_mean_au"] == pytest.approx(0.04, rel=1e-12)
    assert truth["amber"]["light_long_run_mean_au"] == pytest.approx(1.4, rel=1e-12)


def test_a_later_start_frame_leaves_the_lit_frames_out(tmp_path):
    # measured from frame 90 (3.0 s): every row of the red ROI exposes after the red lamp's
    # change at 3 s, so its series is 1 ms x 0.04 in every measured frame
    data = yaml.safe_load((SCENES / "traffic_light.yaml").read_text(encoding="utf-8"))
    data["output"] = {"formats": ["exr"]}
    data["measure"] = {"start_frame": 90}
    render(scene_from_dict(data, base=SCENES, name="traffic_light"), tmp_path / "out")
    table = _groundtruth(tmp_path / "out" / "groundtruth.csv")
    red = _truth(tmp_path / "out")["red"]
    assert table["red"][:90].max() > 1.0  # lit before
    for key in ("mean_au", "min_au", "max_au"):
        assert red[key] == pytest.approx(0.04, rel=1e-9), key
    assert red["mean_au"] == pytest.approx(table["red"][90:].mean(), rel=1e-12)
