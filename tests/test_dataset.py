"""Datasets: a scene rendered over a grid of edits, on Dask, with a Parquet index.

- a 12-configuration dataset sent to a real scheduler with two worker processes started here
  (``dask scheduler`` and ``dask worker``, another working folder): its index holds one row
  per configuration and ROI, each row what that render's own ``run.json`` says, and it is
  identical (index and EXR bytes) to the same dataset rendered in this process with another
  chunking: results depend on the configuration id alone;
- a dataset whose command is killed (SIGKILL) mid-run and resumed finishes identical to an
  uninterrupted one, keeps the renders finished before the kill and renders a damaged one again;
- bad dataset files give one ``file:line: key: message`` line and exit status 2;
- ``lights[name=led]`` chooses a light by name; the shipped ``led_patch`` has 64 clips.
"""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from flickervideo.dataset import (
    MARKER,
    config_seed,
    dataset_from_dict,
    find_scene_key,
    load_dataset,
    run_dataset,
)
from flickervideo.errors import ParameterError
from tests._cli import run_cli

SCENE = {
    "name": "patch",
    "seed": 3,
    "camera": {"width": 40, "height": 30, "fps": 30, "frames": 8, "exposure_ms": 5},
    "background": {"level": 0.05},
    "measure": {"reference_off_roi": "off", "reference_on_roi": "on"},
    "lights": [
        {
            "name": "led",
            "rect": [2, 2, 20, 26],
            "source": {
                "kind": "pwm",
                "frequency_hz": 145,
                "duty_cycle": 0.25,
                "edge": "rc",
                "hlc": 0.001,
                "offset": 0.25,
                "contrast": 0.5,
            },
        },
        {"name": "off", "rect": [26, 2, 12, 12], "source": {"kind": "constant", "level": 0.25}},
        {"name": "on", "rect": [26, 16, 12, 12], "source": {"kind": "constant", "level": 0.75}},
    ],
}
AXES = {
    "lights[name=led].source.frequency_hz": [90.5, 145, 301],
    "lights[0].source.duty_cycle": [0.1, 0.5],
    "camera.exposure_ms": [1, 11],
}
DATASET = {
    "name": "d12",
    "scene": "patch.yaml",
    "formats": ["exr"],
    "chunk_size": 2,
    "metrics": ["spread.py:spread"],  # a user's plug-in, relative to the file: on the workers too
    "axes": AXES,
}
PLUGIN = "import numpy as np\n\n\ndef spread(x, ctx):\n    return np.ptp(x, axis=0)\n"
N, ROIS = 12, 3  # 3 x 2 x 2 configurations; the default ROIs of led, off and on (the
# patches leave the background no room for its own)


def write(folder: Path, dataset: dict | None = None, name: str = "d12.yaml") -> Path:
    (folder / "patch.yaml").write_text(yaml.safe_dump(SCENE), encoding="utf-8")
    (folder / "spread.py").write_text(PLUGIN, encoding="utf-8")
    file = folder / name
    file.write_text(yaml.safe_dump(dataset or DATASET, sort_keys=False), encoding="utf-8")
    return file


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "flickervideo", "dataset", *args]


def index(folder: Path) -> pd.DataFrame:
    return pd.read_parquet(folder / "index").sort_values(["config_id", "roi"], ignore_index=True)


def files(folder: Path) -> dict[str, bytes]:
    """Every frame and ground-truth table of the renders, by path."""
    found = sorted((folder / "renders").glob("*/frames/*.exr"))
    found += sorted((folder / "renders").glob("*/groundtruth.csv"))
    return {str(p.relative_to(folder)): p.read_bytes() for p in found}


@pytest.fixture(scope="module")
def on_cluster(cluster, tmp_path_factory):
    """The 12-configuration dataset rendered by the CLI on the two-worker cluster."""
    here = tmp_path_factory.mktemp("data")
    file = write(here)
    out = here / "out"
    done = subprocess.run(
        cli(str(file), "-o", str(out), "--scheduler", cluster),
        cwd=here,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    # progress on stderr, a labelled line per phase: reaching the cluster (timed), rendering
    lines = done.stderr.splitlines()
    reach = f"dataset d12: connecting to the Dask scheduler {cluster}"
    assert lines[0] == f"{reach} ..."
    assert re.fullmatch(rf"{re.escape(reach)}: \d+\.\d s", lines[1]), lines[1]
    assert lines[2].startswith(f"dataset d12: rendering: 0/{N} configs [")
    assert lines[-1].startswith(f"dataset d12: rendering: {N}/{N} configs [")
    timing = json.loads((out / MARKER).read_text(encoding="utf-8"))["timing"]
    assert done.stdout == f"wrote {out}/ ({timing['text']}, {N * ROIS} index rows, " + (
        f"dask scheduler {cluster})\n"
    )
    assert timing["text"].startswith(f"{N} renders in {timing['total_s']:.1f} s (cluster start ")
    assert f"; rendering {timing['rendering_s']:.1f} s, " in timing["text"]
    assert timing["rendering_items"] == N and timing["report_s"] is None
    assert timing["total_s"] > timing["cluster_start_s"] + timing["rendering_s"]
    return out


def test_the_dataset_folder_holds_renders_index_and_record(on_cluster):
    renders = sorted(p.name for p in (on_cluster / "renders").iterdir())
    assert renders == [f"{i:06d}" for i in range(N)]
    parts = sorted(p.name for p in (on_cluster / "index").iterdir())
    assert parts == [f"part-{i:06d}.parquet" for i in range(N // 2)]
    record = json.loads((on_cluster / MARKER).read_text(encoding="utf-8"))
    assert record["kind"] == "flickervideo dataset" and record["configurations"] == N
    assert record["index_rows"] == N * ROIS and record["axes"] == list(AXES)
    assert record["scene"] == SCENE and "flickervideo" in record["software"]
    assert not list(on_cluster.parent.glob(".*"))  # no partial folder, lock or temporary left


def test_the_index_is_what_each_render_says(on_cluster):
    df = index(on_cluster)
    assert len(df) == N * ROIS
    grid = np.array(np.meshgrid(*AXES.values(), indexing="ij")).reshape(3, -1).T  # C order
    for config_id, rows in df.groupby("config_id"):
        path = on_cluster / rows["path"].iloc[0]
        assert rows["path"].iloc[0] == f"renders/{config_id:06d}"
        run = json.loads((path / "run.json").read_text(encoding="utf-8"))
        led = run["scene"]["lights"][0]["source"]
        expected = [led["frequency_hz"], led["duty_cycle"], run["scene"]["camera"]["exposure_ms"]]
        assert expected == list(grid[config_id])
        assert list(rows[list(AXES)].iloc[0]) == expected
        assert (rows["seed"] == run["seed"]).all() and run["seed"] == config_seed(3, config_id)
        truth = {e["name"]: e for e in run["ground_truth"]["rois"]}
        assert all(e["spread"] == e["max_au"] - e["min_au"] for e in truth.values())
        assert sorted(truth) == sorted(rows["roi"])
        for _, row in rows.iterrows():
            for key, value in truth[row["roi"]].items():
                if key != "name":
                    assert row[key] == value or (value is None and pd.isna(row[key])), key


def test_workers_and_chunking_change_nothing(on_cluster, tmp_path):
    file = write(tmp_path, dict(DATASET, chunk_size=5))
    res = run_dataset(load_dataset(file), tmp_path / "here", workers=1)
    assert (res.n, res.rows, res.engine, res.rendered) == (N, N * ROIS, "in-process", N)
    pd.testing.assert_frame_equal(index(tmp_path / "here"), index(on_cluster))
    assert files(tmp_path / "here") == files(on_cluster)


def test_a_killed_dataset_resumes_to_the_same_folder(on_cluster, tmp_path):
    file = write(tmp_path)
    target, partial = tmp_path / "out", tmp_path / ".out.dataset-partial"
    proc = subprocess.Popen(cli(str(file), "-o", str(target), "--workers", "1", "-q"))
    try:
        deadline = time.monotonic() + 60
        while not list((partial / "index").glob("part-*.parquet")):
            assert proc.poll() is None, "the dataset ended before a part was written"
            assert time.monotonic() < deadline, "no index part after 60 s"
            time.sleep(0.005)
        proc.send_signal(signal.SIGKILL)
        assert proc.wait(timeout=30) == -signal.SIGKILL
    finally:
        proc.kill()
    assert not target.exists() and (partial / "partial.json").is_file()
    renders = partial / "renders"
    kept = sorted(p.name for p in renders.iterdir() if p.name.isdigit())
    assert 0 < len(kept) < N
    # damage: a finished render loses a frame; a killed render's leftovers
    (renders / "000000" / "frames" / "000003.exr").unlink()
    (renders / ".000011.partial-0123abcd").mkdir()
    stamp = (renders / kept[-1] / "run.json").stat().st_mtime_ns if len(kept) > 1 else None

    done = subprocess.run(
        cli(str(file), "-o", str(target), "--workers", "1", "--resume", "-q"),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert (done.returncode, done.stderr) == (0, ""), done.stderr
    assert not list(tmp_path.glob(".*"))  # no partial folder, lock or temporary left
    assert sorted(p.name for p in (target / "renders").iterdir()) == [f"{i:06d}" for i in range(N)]
    if stamp is not None:  # a finished render is kept, not rendered again
        assert (target / "renders" / kept[-1] / "run.json").stat().st_mtime_ns == stamp
    pd.testing.assert_frame_equal(index(target), index(on_cluster))
    assert files(target) == files(on_cluster)


@pytest.mark.parametrize(
    ("edit", "key", "said"),
    [
        ({"framez": 4}, "framez", "framez: unknown key; did you mean 'frames'?"),
        (
            {"axes": {"lights[name=lde].source.duty_cycle": [0.1]}},
            "lights[name=lde]",
            "no item named 'lde'; did you mean 'led'?",
        ),
        ({"axes": {"camera.exposure": [1]}}, "camera.exposure", "did you mean 'exposure_ms'?"),
        (  # an item by name in a list of names: the reason, no crash
            {"axes": {"output.formats[name=exr]": [1]}},
            "output.formats",
            "output.formats has no item named 'exr' (it has no named items)",
        ),
        (  # a value the scene refuses: its own line, the configuration that holds it
            {"axes": {"camera.exposure_ms": [1, -2]}},
            "- -2",
            "-2.0 in configuration 1 (camera.exposure_ms=-2.0): camera.exposure_ms: must be > 0",
        ),
        (
            {"axes": {"lights[0].source.duty_cycle": [0.5, 1.5]}},
            "- 1.5",
            "1.5 in configuration 1 (lights[0].source.duty_cycle=1.5): lights[0].source",
        ),
        ({"axes": {"camera.exposure_ms": ["long"]}}, "- long", "camera.exposure_ms takes numbers"),
        ({"scene": "nowhere.yaml"}, "scene", "nowhere.yaml: scene file not found"),
    ],
)
def test_a_bad_dataset_file_is_one_line_with_exit_2(tmp_path, edit, key, said):
    file = write(tmp_path, DATASET | edit, name="bad.yaml")
    lines = file.read_text(encoding="utf-8").splitlines()
    line = next(i for i, text in enumerate(lines, 1) if text.lstrip().startswith(key))
    rc, stdout, stderr = run_cli(["dataset", str(file), "-o", str(tmp_path / "o"), "-q"])
    assert (rc, stdout) == (2, "")
    assert stderr.count("\n") == 1 and stderr.startswith(f"flickervideo: error: {file}:{line}: ")
    assert said in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml", "patch.yaml", "spread.py"]


def test_a_light_is_chosen_by_name(tmp_path):
    write(tmp_path)
    plan = dataset_from_dict(DATASET, base=tmp_path)
    parts, value = find_scene_key("lights[name=on].source.level", plan.resolved)
    assert (parts, value) == (["lights", 2, "source", "level"], 0.75)
    assert plan.keys[0] == ["lights", 0, "source", "frequency_hz"]
    scene = plan.config_scene(N - 1)  # the last of each axis
    assert scene.light("led").source.frequency_hz == 301
    assert scene.camera.exposure_ms == 11 and scene.seed == config_seed(3, N - 1)
    with pytest.raises(ParameterError, match=r"has no item named 'of'; did you mean 'off'\?"):
        find_scene_key("lights[name=of].rect", plan.resolved)


def test_a_swept_seed_is_used_as_given_and_keys_the_scene_leaves_out_can_be_swept(tmp_path):
    write(tmp_path)
    axes = {"seed": [5, 6], "camera.line_time_us": [0, 100]}  # the file gives no line time
    plan = dataset_from_dict(DATASET | {"axes": axes}, base=tmp_path)
    assert [plan.config_scene(i).seed for i in range(4)] == [5, 5, 6, 6]
    assert [plan.config_scene(i).camera.line_time_us for i in range(4)] == [0, 100, 0, 100]


def test_a_dataset_too_large_for_the_disk_needs_yes(tmp_path, monkeypatch):
    import shutil

    write(tmp_path)
    plan = dataset_from_dict(DATASET, base=tmp_path)
    monkeypatch.setattr(shutil, "disk_usage", lambda p: shutil._ntuple_diskusage(1, 1, 10**4))
    with pytest.raises(ParameterError, match=r"12 renders, .* pass --yes"):
        run_dataset(plan, tmp_path / "big", workers=1)
    assert not (tmp_path / "big").exists()


def test_the_shipped_led_patch_has_64_clips():
    plan = load_dataset("led_patch")
    assert plan.n == 64 and plan.formats == ("mp4",)
    assert plan.space.shape == (4, 2, 4, 2)
    shutters = {plan.config_scene(i).camera.line_time_us for i in range(2)}
    assert shutters == {0.0, 202.02}  # global and rolling
    assert plan.config_scene(0).light("led").source.frequency_hz == 90.5


def test_validate_checks_dataset_files(tmp_path):
    file = write(tmp_path, DATASET, name="ok.yaml")
    rc, out, err = run_cli(["validate", str(file)])
    assert (rc, err) == (0, "")
    assert out.startswith(f"{file}: valid campaign ") and f"{N} renders" in out
    rc, out, _ = run_cli(["validate", "led_patch"])  # a shipped one by name
    assert rc == 0 and "64 renders of its inline scene" in out
    bad = write(tmp_path, DATASET | {"formats": ["avi"]}, name="bad.yaml")
    rc, out, err = run_cli(["validate", str(bad)])
    assert (rc, out) == (2, "") and err.count("\n") == 1 and f"{bad}:" in err and "formats" in err
