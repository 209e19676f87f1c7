"""Whole sweeps into their folders: ``run_sweep`` and ``flickervideo sweep``.

Sources of the expected values:
- grid numbering against ``numpy.unravel_index`` over the axis values written out here;
- the light's exact mean (L = 0.25 + 0.5 w for a PWM of offset 0.25 and contrast 0.5), the
  references (level x exposure), the alias of f at the frame rate, and FMI's definition
  (max - min) / (max + min) applied to the table's own x_min and x_max;
- the same sweep in this process with another chunking, on a local Dask cluster and on a real
  one (a scheduler and two worker processes started here): the tables must be bit for bit equal;
- an uninterrupted run of the same file, against a run killed with SIGKILL and resumed;
- the CLI's documented behaviour: errors are one line on stderr with exit status 2, no
  traceback, and nothing is written or changed when a run is refused.
"""

from __future__ import annotations

import copy
import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections import namedtuple
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml
from _cli import run_cli
from _ports import free_port

import flickervideo
from flickervideo.campaign.load import campaign_from_dict
from flickervideo.errors import FlickerVideoError, InputError, ParameterError, SceneError
from flickervideo.sweep import run as run_module
from flickervideo.sweep import sweep_from_dict
from flickervideo.sweep.campaign import campaign_sweep
from flickervideo.sweep.run import run_sweep

PWM = {
    "kind": "pwm",
    "frequency_hz": 90,
    "duty_cycle": 0.5,
    "edge": "rc",
    "hlc": 0.001,
    "offset": 0.25,
    "contrast": 0.5,
}
SWEEP: dict[str, Any] = {
    "name": "t",
    "light": PWM,
    "camera": {"fps": 30, "frames": 60, "exposure_ms": 11},
    "axes": {
        "light.frequency_hz": {"linspace": [50, 2000, 40]},
        "light.duty_cycle": [0.1, 0.5],
        "camera.exposure_ms": [4, 11],
    },
    "metrics": ["fmi", "fdi", "mmp", "saturated"],
    "chunk_size": 37,
}
#: The axis values as written above, in the file's order (the last axis fastest).
AXES = {
    "light.frequency_hz": np.linspace(50, 2000, 40),
    "light.duty_cycle": np.array([0.1, 0.5]),
    "camera.exposure_ms": np.array([4.0, 11.0]),
}
N = 40 * 2 * 2
MARKER = "sweep.json"
COLUMNS = [
    "config_id",
    *AXES,
    "light_mean",
    "apparent_frequency_hz",
    "x_min",
    "x_max",
    "x_mean",
    "fmi",
    "fdi",
    "mmp_on_level",
    "mmp_dc_equivalent",
    "mmp_segment_mean",
    "saturated",
]
#: A small campaign of one axis for the command line (its report is one line figure): one lamp
#: through the paper's pixel, its ROI inside it (the fast path).
CLI_SWEEP: dict[str, Any] = {
    "name": "c",
    "scene": {
        "name": "lamp",
        "camera": {"width": 8, "height": 8, "fps": 30, "frames": 30, "exposure_ms": 11,
                   "line_time_us": 0},
        "sensor": {"model": "paper"},
        "lights": [{"name": "led", "rect": [0, 0, 8, 8], "source": PWM}],
        "rois": [{"name": "led", "x": 2, "y": 2, "width": 4, "height": 4, "light": "led"}],
    },
    "axes": {"lights[name=led].source.frequency_hz": {"linspace": [50, 2000, 20]}},
    "chunk_size": 6,
}  # fmt: skip
FREQUENCY = "lights[name=led].source.frequency_hz"
METRIC_SOURCE = '''\
import numpy as np


def spread(x, ctx):
    """The range of the series."""
    return np.max(x, axis=0) - np.min(x, axis=0)
'''


def sweep(base: dict[str, Any] = SWEEP, **over: Any) -> dict[str, Any]:
    data = copy.deepcopy(base)
    data.update(copy.deepcopy(over))
    return data


def campaign(data: dict[str, Any]) -> Any:
    """A campaign sweep of plain data (what the command line reads from a file)."""
    return campaign_sweep(campaign_from_dict(copy.deepcopy(data), name=data.get("name", "c")))


def with_camera(data: dict[str, Any], **camera: Any) -> dict[str, Any]:
    """A campaign whose scene's camera has ``camera`` changed."""
    out = copy.deepcopy(data)
    out["scene"]["camera"].update(camera)
    return out


def table(folder: Path) -> pd.DataFrame:
    """The results of a sweep folder as one table, sorted by config_id."""
    df = pd.read_parquet(folder / "results")
    return df.sort_values("config_id", kind="stable").reset_index(drop=True)


def assert_identical(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Bit for bit: the same columns, dtypes and values, NaN at the same places."""
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    for col in a.columns:
        x, y = a[col].to_numpy(), b[col].to_numpy()
        if x.dtype.kind == "f":
            assert np.array_equal(x.view(np.uint64), y.view(np.uint64)), col
        elif x.dtype == object:  # strings, and None where a row has none (plane)
            assert [None if v is None or v != v else v for v in x] == [
                None if v is None or v != v else v for v in y
            ], col
        else:
            assert np.array_equal(x, y), col


def parts(folder: Path) -> list[str]:
    return sorted(p.name for p in (folder / "results").iterdir())


def hidden(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def write_sweep(path: Path, data: dict[str, Any]) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "flickervideo", "sweep", *args]


def run_subprocess(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        cli(*args), cwd=cwd, capture_output=True, text=True, timeout=120, check=False
    )


def one_error_line(stderr: str) -> str:
    """The single line of a refused command (no traceback, no progress)."""
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("flickervideo: error: "), stderr
    return lines[0]


def strict_json(text: str) -> Any:
    def refuse(name: str) -> Any:
        raise ValueError(f"not strict JSON: {name}")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """SWEEP run in this process (chunks of 37): its folder, table, result and progress."""
    out = tmp_path_factory.mktemp("reference") / "t"
    seen: list[int] = []
    res = run_sweep(
        sweep_from_dict(SWEEP), out, workers=1, progress=seen.append, command=["pytest", "t"]
    )
    return out, table(out), res, seen


# ---------------------------------------------------------------------------------------------
# 1. the results, one table


def test_results_are_one_table_in_grid_order(reference):
    out, df, res, seen = reference
    assert res.folder == out and res.n == N and res.engine == "in-process" and res.seconds > 0
    assert sorted(p.name for p in out.iterdir()) == ["results", "sweep.json"]
    assert hidden(out.parent) == []  # the partial folder was moved into place
    assert seen == [0, 37, 37, 37, 37, 12]  # nothing done before; then each chunk's size
    raw = pd.read_parquet(out / "results")
    assert len(raw) == N
    assert set(COLUMNS) <= set(raw.columns)
    assert df["config_id"].tolist() == list(range(N))
    shape = tuple(len(v) for v in AXES.values())
    index = np.unravel_index(np.arange(N), shape)
    for (path, values), ix in zip(AXES.items(), index, strict=True):
        assert df[path].dtype == np.float64
        assert np.array_equal(df[path].to_numpy(), values[ix]), path
    assert df.loc[5, "light.frequency_hz"] == 100.0  # k = 5 -> (1, 0, 1)
    assert df.loc[5, "light.duty_cycle"] == 0.1 and df.loc[5, "camera.exposure_ms"] == 11.0


def test_results_hold_the_right_numbers(reference):
    df = reference[1]
    f, w, e = (df[p].to_numpy() for p in AXES)
    assert np.allclose(df["light_mean"], 0.25 + 0.5 * w, rtol=0, atol=1e-12)
    assert np.allclose(df["apparent_frequency_hz"], np.abs(f - 30 * np.round(f / 30)), atol=1e-9)
    # references: the off level, on level and mean times the exposure (au ms)
    assert np.allclose(df["x_ref_off"], 0.25 * e, atol=1e-12)
    assert np.allclose(df["x_ref_on_level"], 0.75 * e, atol=1e-12)
    assert np.allclose(df["x_ref_dc_equivalent"], df["light_mean"] * e, atol=1e-12)
    lo, mean, hi = df["x_min"].to_numpy(), df["x_mean"].to_numpy(), df["x_max"].to_numpy()
    assert np.all(lo <= mean + 1e-12) and np.all(mean <= hi + 1e-12)
    assert np.all(lo >= 0.25 * e - 1e-9) and np.all(hi <= 0.75 * e + 1e-9)
    assert np.array_equal(df["x_ref_segment_mean"], df["x_mean"])
    assert np.allclose(df["fmi"], (hi - lo) / (hi + lo), rtol=1e-12, atol=1e-15)
    still = f % 30 == 0  # a multiple of the frame rate: every frame the same
    assert still.sum() == 4 * 13
    assert np.allclose(lo[still], hi[still], rtol=1e-12) and np.all(df["fmi"][still] < 1e-12)
    # config 4: 100 Hz, duty 0.1 (a 1 ms pulse every 10 ms), 4 ms; frames start 10/3 ms later
    # in the period each time: windows [0, 4), [3.3, 7.3), [6.7, 10.7) ms hold 1, 0 and 2/3 ms
    # of the pulse: x = 0.25 * 4 + 0.5 * (1, 0, 2/3) au ms
    row = df.loc[4]
    assert [row[p] for p in AXES] == [100.0, 0.1, 4.0]
    assert row["x_min"] == pytest.approx(1.0, abs=5e-3)
    assert row["x_max"] == pytest.approx(1.5, abs=5e-3)
    assert row["x_mean"] == pytest.approx((1.5 + 1.0 + 4 / 3) / 3, abs=5e-3)
    assert row["fmi"] == pytest.approx(0.2, abs=5e-3)
    assert row["apparent_frequency_hz"] == pytest.approx(10.0)
    assert df["fmi"].max() > 0.4
    for col in ("fdi", "mmp_on_level", "mmp_dc_equivalent", "mmp_segment_mean"):
        v = df[col].to_numpy()
        assert np.all((v >= 0) & (v <= 1)), col
        assert np.allclose(v * 60, np.round(v * 60)), col  # fractions of 60 frames
    assert df["saturated"].dtype == bool and not df["saturated"].any()  # no full well
    assert np.isfinite(df.drop(columns="saturated").to_numpy(dtype=float)).all()


def test_a_part_reads_back_with_pyarrow(reference):
    out, df = reference[:2]
    assert parts(out) == [f"part-{i:06d}.parquet" for i in range(5)]  # ceil(160 / 37)
    first = pq.read_table(out / "results" / "part-000000.parquet")
    assert first.num_rows == 37
    assert first.schema.names == list(pd.read_parquet(out / "results").columns)
    assert str(first.schema.field("config_id").type) == "int64"
    assert str(first.schema.field("saturated").type) == "bool"
    assert first.column("config_id").to_pylist() == list(range(37))
    last = pq.read_table(out / "results" / "part-000004.parquet").to_pandas()
    assert last["config_id"].tolist() == list(range(148, 160))
    assert_identical(last.reset_index(drop=True), df.iloc[148:].reset_index(drop=True))


# ---------------------------------------------------------------------------------------------
# 2. chunking and workers change nothing


@pytest.mark.parametrize("chunk_size", [7, 1000])
def test_chunking_changes_nothing(reference, tmp_path, chunk_size):
    out = tmp_path / "t"
    res = run_sweep(sweep_from_dict(sweep(chunk_size=chunk_size)), out, workers=1)
    assert res.engine == "in-process"
    assert len(parts(out)) == math.ceil(N / chunk_size)
    assert_identical(table(out), reference[1])


def test_a_local_cluster_changes_nothing(reference, tmp_path):
    """Also when Dask's default port 8787 is taken (another cluster's dashboard)."""
    out = tmp_path / "t"
    with socket.socket() as other:
        try:
            other.bind(("127.0.0.1", 8787))
            other.listen()
        except OSError:  # taken already
            pass
        phases: list[tuple[str, int, str]] = []
        res = run_sweep(sweep_from_dict(SWEEP), out, workers=2, phase=lambda *a: phases.append(a))
    assert res.engine == "local dask cluster of 2 processes"
    # starting and stopping the cluster are announced around the evaluation, and timed apart
    assert phases == [("starting a local Dask cluster of 2 processes", 0, ""),
                      ("evaluating", N, "config"), ("stopping the cluster", 0, "")]  # fmt: skip
    t = res.timing
    assert t is not None and t.cluster_s > 0 and t.work_s > 0 and t.cluster_stop_s > 0
    assert res.seconds == t.total_s > t.cluster_s + t.work_s + t.cluster_stop_s
    assert f"; cluster stop {t.cluster_stop_s:.1f} s)" in t.text()
    assert len(parts(out)) == 5
    assert_identical(table(out), reference[1])


@pytest.mark.parametrize("method", ["random", "sobol", "latin"])
def test_sample_points_do_not_depend_on_chunking(tmp_path, method):
    data = sweep(
        axes=None,
        sample={
            "method": method,
            "n": 50,
            "seed": 3,
            "ranges": {
                "light.frequency_hz": [50, 2000],
                "camera.exposure_ms": {"min": 1, "max": 20, "scale": "log"},
            },
        },
    )
    tables = []
    for size in (7, 50):
        out = tmp_path / f"s{size}"
        run_sweep(sweep_from_dict(sweep(data, chunk_size=size)), out, workers=1)
        tables.append(table(out))
    assert_identical(*tables)
    f = tables[0]["light.frequency_hz"]
    assert f.between(50, 2000).all() and f.nunique() == 50


# ---------------------------------------------------------------------------------------------
# 3. a real Dask cluster: a scheduler and two worker processes


def test_a_real_cluster_changes_nothing(reference, cluster, tmp_path):
    out = tmp_path / "t"
    res = run_sweep(sweep_from_dict(SWEEP), out, scheduler=cluster)
    assert res.engine == f"dask scheduler {cluster}"
    assert res.n == N and len(parts(out)) == 5
    assert_identical(table(out), reference[1])
    record = strict_json((out / "sweep.json").read_text(encoding="utf-8"))
    assert record["engine"] == f"dask scheduler {cluster}"


def test_a_file_metric_runs_on_the_cluster(cluster, tmp_path):
    """A ``/path/file.py:function`` metric: the workers (in another folder) import the file."""
    source = tmp_path / "plugins" / "spread_metric.py"
    source.parent.mkdir()
    source.write_text(METRIC_SOURCE, encoding="utf-8")
    data = sweep(metrics=["fmi", f"{source}:spread"])
    there, here = tmp_path / "cluster", tmp_path / "here"
    run_sweep(sweep_from_dict(data), there, scheduler=cluster)
    run_sweep(sweep_from_dict(data), here, workers=1)
    df = table(there)
    assert_identical(df, table(here))
    assert np.array_equal(df["spread"], df["x_max"] - df["x_min"])
    assert df["spread"].max() > 0.5


def test_relative_file_metrics_run_on_the_cluster(cluster, tmp_path, monkeypatch):
    """In the sweep file: beside the file; with --metric: from the working folder."""
    (tmp_path / "sweeps").mkdir()
    (tmp_path / "sweeps" / "near.py").write_text(METRIC_SOURCE, encoding="utf-8")
    (tmp_path / "work").mkdir()
    far = METRIC_SOURCE.replace("def spread", "def spread2")
    (tmp_path / "work" / "far.py").write_text(far, encoding="utf-8")
    file = write_sweep(tmp_path / "sweeps" / "c.yaml", sweep(CLI_SWEEP, metrics=["near.py:spread"]))
    monkeypatch.chdir(tmp_path / "work")
    rc, _, stderr = run_cli(
        [
            "sweep",
            str(file),
            "-o",
            "out",
            "--scheduler",
            cluster,
            "-q",
            "--metric",
            "far.py:spread2",
        ]
    )
    assert (rc, stderr) == (0, ""), stderr
    df = table(tmp_path / "work" / "out")
    assert np.array_equal(df["spread"], df["x_max"] - df["x_min"])
    assert np.array_equal(df["spread2"], df["spread"])


def test_a_module_metric_runs_on_the_cluster(cluster, tmp_path, monkeypatch):
    """``MODULE:FUNCTION`` from the client's folder: the payload's sys_path carries it."""
    folder = tmp_path / "mods"
    folder.mkdir()
    (folder / "swept_spread_metric.py").write_text(METRIC_SOURCE, encoding="utf-8")
    monkeypatch.chdir(folder)
    monkeypatch.syspath_prepend(str(folder))
    data = sweep(metrics=["swept_spread_metric:spread"])
    run_sweep(sweep_from_dict(data), tmp_path / "cluster", scheduler=cluster)
    df = table(tmp_path / "cluster")
    assert np.array_equal(df["spread"], df["x_max"] - df["x_min"])


def test_two_sweeps_at_once_on_one_cluster_keep_their_chunks(cluster, tmp_path):
    """Two clients (two commands) on one scheduler: each sweep's chunks are its own."""
    runs = {}
    for fps in (30, 25):
        data = with_camera(sweep(CLI_SWEEP, name=f"fps{fps}"), fps=fps)
        file = write_sweep(tmp_path / f"fps{fps}.yaml", data)
        proc = subprocess.Popen(
            cli(str(file), "-o", str(tmp_path / f"c{fps}"), "--scheduler", cluster, "-q"),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            cwd=tmp_path,
        )
        runs[fps] = (data, proc)
    for fps, (data, proc) in runs.items():
        try:
            _, err = proc.communicate(timeout=120)
        finally:
            proc.kill()
        assert proc.returncode == 0, err
        run_sweep(campaign(data), tmp_path / f"r{fps}", workers=1)
        assert_identical(table(tmp_path / f"c{fps}"), table(tmp_path / f"r{fps}"))


def test_the_cli_sends_chunks_to_a_scheduler(cluster, tmp_path):
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    out = tmp_path / "out"
    rc, stdout, stderr = run_cli(["sweep", str(file), "-o", str(out), "--scheduler", cluster])
    assert rc == 0
    assert stdout.startswith(f"wrote {out}/ (20 configurations in ")
    assert "(cluster start " in stdout and "; evaluation " in stdout
    assert stdout.endswith(f"), dask scheduler {cluster})\n")
    # reaching the cluster is a phase of its own, before the evaluation, with its time
    lines = stderr.splitlines()
    reached = f"sweep c: connecting to the Dask scheduler {cluster}: "
    at = next(i for i, line in enumerate(lines) if line.startswith(reached))
    assert lines[at].endswith(" s") and lines[at - 1] == reached[:-2] + " ..."
    assert lines[at + 1].startswith("sweep c: evaluating: 0/20 configs")
    run_sweep(campaign(CLI_SWEEP), tmp_path / "ref", workers=1)
    assert_identical(table(out), table(tmp_path / "ref"))


# ---------------------------------------------------------------------------------------------
# 4. kill and resume


KILL_SWEEP = sweep(
    CLI_SWEEP,
    name="k",
    axes={FREQUENCY: {"linspace": [50, 2000, 2000]}},
    chunk_size=5,
)
KILL_CHUNKS = 2000 // 5


def test_a_killed_sweep_resumes_to_the_same_table(tmp_path):
    file = write_sweep(tmp_path / "k.yaml", KILL_SWEEP)
    ref = subprocess.Popen(
        cli(str(file), "-o", "ref", "--workers", "1", "-q"),
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    target, partial = tmp_path / "out", tmp_path / ".out.sweep-partial"
    proc = subprocess.Popen(cli(str(file), "-o", str(target), "--workers", "1", "-q"), cwd=tmp_path)
    try:
        deadline = time.monotonic() + 60
        while not list((partial / "results").glob("part-*.parquet")):
            assert proc.poll() is None, "the sweep ended before a part was written"
            assert time.monotonic() < deadline, "no part after 60 s"
            time.sleep(0.005)
        proc.send_signal(signal.SIGKILL)
        assert proc.wait(timeout=30) == -signal.SIGKILL
    finally:
        proc.kill()
    assert not target.exists()
    assert partial.is_dir() and (partial / "partial.json").is_file()
    assert not (partial / MARKER).exists()
    kept = {p.name: p.stat().st_mtime_ns for p in (partial / "results").glob("part-*.parquet")}
    assert 0 < len(kept) < KILL_CHUNKS

    # an edited file does not resume the other sweep's parts, and leaves them alone
    write_sweep(file, with_camera(KILL_SWEEP, fps=25))
    done = run_subprocess(str(file), "-o", str(target), "--workers", "1", "--resume", cwd=tmp_path)
    assert done.returncode == 2 and done.stdout == ""
    line = one_error_line(done.stderr)
    assert str(partial) in line and "--resume" in line
    assert not target.exists()
    assert {p.name: p.stat().st_mtime_ns for p in (partial / "results").glob("part-*")} == kept

    write_sweep(file, KILL_SWEEP)
    done = run_subprocess(
        str(file), "-o", str(target), "--workers", "1", "--resume", "-q", cwd=tmp_path
    )
    assert (done.returncode, done.stderr) == (0, "")
    assert done.stdout.startswith(f"wrote {target}/ (2,000 configurations in ")
    evaluated = 2000 - 5 * len(kept)  # the chunks left: the rate is of those alone
    assert "(evaluation " in done.stdout
    assert f" for the {evaluated:,} not done before, " in done.stdout
    assert not partial.exists() and hidden(tmp_path) == []
    assert parts(target) == [f"part-{i:06d}.parquet" for i in range(KILL_CHUNKS)]
    # the parts finished before the kill were kept, not evaluated again
    assert {n: (target / "results" / n).stat().st_mtime_ns for n in kept} == kept
    assert strict_json((target / MARKER).read_text(encoding="utf-8"))["configurations"] == 2000

    _, stderr = ref.communicate(timeout=120)
    assert ref.returncode == 0, stderr
    assert_identical(table(target), table(tmp_path / "ref"))

    # nothing left to resume
    again = run_subprocess(str(file), "-o", str(target), "--resume", cwd=tmp_path)
    assert again.returncode == 2
    assert "no unfinished sweep to resume" in one_error_line(again.stderr)


def test_resume_without_a_partial_folder_fails(tmp_path):
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    done = run_subprocess(str(file), "-o", "new", "--workers", "1", "--resume", cwd=tmp_path)
    assert done.returncode == 2 and done.stdout == ""
    line = one_error_line(done.stderr)
    assert "no unfinished sweep to resume" in line and ".new.sweep-partial" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]


def test_resume_reads_each_part_once(tmp_path, monkeypatch):
    """Resuming a partial folder of many parts checks each part once."""
    plan = campaign(sweep(CLI_SWEEP, chunk_size=1))
    target = tmp_path / "out"
    run_sweep(plan, target, workers=1)
    partial = tmp_path / ".out.sweep-partial"
    shutil.copytree(target, partial)
    (partial / MARKER).unlink()
    (partial / "results" / "part-000007.parquet").unlink()
    (partial / "partial.json").write_text(
        json.dumps({"fingerprint": run_module._fingerprint(plan), "chunk_size": 1}),
        encoding="utf-8",
    )
    calls = []
    real = run_module._whole
    monkeypatch.setattr(run_module, "_whole", lambda *a, **k: calls.append(a) or real(*a, **k))
    seen: list[int] = []
    before = table(target)
    run_sweep(plan, target, workers=1, resume=True, progress=seen.append)
    assert len(calls) == 19  # the 19 finished parts, once each
    assert seen == [19, 1]  # then the one missing chunk
    assert_identical(table(target), before)


# ---------------------------------------------------------------------------------------------
# 5. whole or nothing, and overwrite


def test_a_folder_of_other_files_is_refused(tmp_path):
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    stray = tmp_path / "stray"
    stray.mkdir()
    (stray / "notes.txt").write_text("keep me\n", encoding="utf-8")
    done = run_subprocess(str(file), "-o", str(stray), "--workers", "1", cwd=tmp_path)
    assert done.returncode == 2 and done.stdout == ""
    line = one_error_line(done.stderr)
    assert str(stray) in line and "--overwrite" in line
    assert sorted(p.name for p in stray.iterdir()) == ["notes.txt"]
    assert (stray / "notes.txt").read_text(encoding="utf-8") == "keep me\n"
    assert hidden(tmp_path) == []

    rc, _, stderr = run_cli(
        ["sweep", str(file), "-o", str(stray), "--workers", "1", "-q", "--overwrite"]
    )
    assert (rc, stderr) == (0, "")
    assert not (stray / "notes.txt").exists()
    assert sorted(p.name for p in stray.iterdir()) == ["figures", "results", "summary.md", MARKER]
    assert hidden(tmp_path) == []


def test_a_file_as_target_is_refused(tmp_path):
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    rc, stdout, stderr = run_cli(["sweep", str(file), "-o", str(file), "-q"])
    assert rc == 2 and stdout == ""
    assert "is not a folder" in one_error_line(stderr)
    assert yaml.safe_load(file.read_text(encoding="utf-8")) == CLI_SWEEP


def test_an_earlier_sweep_is_replaced_whole(reference, tmp_path):
    out = tmp_path / "t"
    run_sweep(sweep_from_dict(sweep(chunk_size=7)), out, workers=1)
    assert len(parts(out)) == 23
    res = run_sweep(sweep_from_dict(sweep(chunk_size=1000)), out, workers=1)
    assert res.folder == out
    assert parts(out) == ["part-000000.parquet"]  # none of the 23 old parts is left
    assert_identical(table(out), reference[1])
    assert strict_json((out / MARKER).read_text())["chunking"] == {"chunk_size": 1000, "chunks": 1}
    assert hidden(tmp_path) == []


def test_a_failed_run_leaves_the_earlier_sweep_and_resumes(reference, tmp_path):
    """A metric that fails on the last chunk (12 configurations) only, then is mended."""
    out = tmp_path / "t"
    shutil.copytree(reference[0], out)
    before = {p.name: p.read_bytes() for p in (out / "results").iterdir()}
    plugin = tmp_path / "flaky_metric.py"
    plugin.write_text(
        "import numpy as np\n\n\ndef flaky(x, ctx):\n    if x.shape[1] == 12:\n"
        "        raise RuntimeError('boom')\n    return np.zeros(x.shape[1])\n",
        encoding="utf-8",
    )
    data = sweep(metrics=["fmi", f"{plugin}:flaky"])
    with pytest.raises(FlickerVideoError, match="boom"):
        run_sweep(sweep_from_dict(data), out, workers=1)
    assert {p.name: p.read_bytes() for p in (out / "results").iterdir()} == before
    partial = tmp_path / ".t.sweep-partial"
    assert parts(partial) == [f"part-{i:06d}.parquet" for i in range(4)]
    plugin.write_text(plugin.read_text().replace("== 12", "== -1"), encoding="utf-8")
    seen: list[int] = []
    run_sweep(sweep_from_dict(data), out, workers=1, resume=True, progress=seen.append)
    assert seen == [4 * 37, 12]
    df = table(out)
    assert np.array_equal(df["fmi"], reference[1]["fmi"]) and not df["flaky"].any()
    assert hidden(tmp_path) == []


@pytest.mark.parametrize("workers", [0, -1])
def test_workers_below_one_are_refused(tmp_path, workers):
    with pytest.raises(ParameterError, match=f"workers must be >= 1, got {workers}"):
        run_sweep(sweep_from_dict(SWEEP), tmp_path / "t", workers=workers)
    assert list(tmp_path.iterdir()) == []


def test_a_malformed_scheduler_address_is_one_line(tmp_path):
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    rc, stdout, stderr = run_cli(
        ["sweep", str(file), "-o", str(tmp_path / "o"), "--scheduler", "127.0.0.1", "-q"]
    )
    assert rc == 2 and stdout == ""
    line = one_error_line(stderr)
    assert "127.0.0.1: not a Dask scheduler address (tcp://HOST:PORT)" in line
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------------------------------------
# 6. the size check


def test_too_many_configurations_need_yes(tmp_path, monkeypatch):
    monkeypatch.setattr(run_module, "_MAX_CONFIGS", 100)
    plan = sweep_from_dict(SWEEP)
    out = tmp_path / "t"
    calls = []
    with pytest.raises(ParameterError) as info:
        run_sweep(plan, out, workers=1, progress=calls.append)
    text = str(info.value)
    assert "'t'" in text and f"{N} configurations" in text
    assert " GB of results" in text and " GB free on " in text and "--yes" in text
    assert calls == [] and sorted(tmp_path.iterdir()) == []  # no work, no folder
    res = run_sweep(plan, out, workers=1, yes=True)
    assert res.n == N and len(table(out)) == N


def test_too_little_free_disk_needs_yes(tmp_path, monkeypatch):
    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(run_module.shutil, "disk_usage", lambda path: usage(10**6, 0, 10**4))
    plan = sweep_from_dict(SWEEP)
    with pytest.raises(ParameterError, match=r"0\.0 GB free on .*--yes"):
        run_sweep(plan, tmp_path / "t", workers=1)
    assert sorted(tmp_path.iterdir()) == []
    assert run_sweep(plan, tmp_path / "t", workers=1, yes=True).n == N


def test_the_cli_size_check(tmp_path, monkeypatch):
    monkeypatch.setattr(run_module, "_MAX_CONFIGS", 10)
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    rc, stdout, stderr = run_cli(["sweep", str(file), "-o", str(tmp_path / "o"), "-q"])
    assert rc == 2 and stdout == ""
    line = one_error_line(stderr)
    assert "20 configurations" in line and "pass --yes" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]
    rc, stdout, stderr = run_cli(
        ["sweep", str(file), "-o", str(tmp_path / "o"), "-q", "--yes", "--workers", "1"]
    )
    assert (rc, stderr) == (0, "") and stdout.startswith(f"wrote {tmp_path / 'o'}/ (20 conf")


# ---------------------------------------------------------------------------------------------
# 7. sweep.json


def test_sweep_json_is_strict_and_complete(reference):
    out = reference[0]
    record = strict_json((out / MARKER).read_text(encoding="utf-8"))
    assert record["kind"] == "flickervideo sweep"
    resolved = sweep_from_dict(SWEEP).sweep.model_dump(mode="json")
    resolved["pixel"]["full_well"] = "inf"  # JSON has no infinity
    assert record["sweep"] == resolved
    assert record["sweep"]["light"] == {**PWM, "frequency_hz": 90.0, "phase_deg": 0.0}
    assert record["sweep"]["axes"]["light.frequency_hz"]["linspace"] == [50.0, 2000.0, 40.0]
    assert record["configurations"] == N
    assert record["space"] == "grid" and record["axes"] == list(AXES)
    assert record["chunking"] == {"chunk_size": 37, "chunks": 5}
    assert record["engine"] == "in-process"
    assert isinstance(record["seconds"], float) and record["seconds"] > 0
    timing = record["timing"]
    assert record["seconds"] == timing["total_s"] >= timing["evaluation_s"] > 0
    assert timing["report_s"] is None and timing["cluster_start_s"] is None  # no report, here
    assert timing["text"].startswith(f"{N} configurations in ")
    rate = N / timing["evaluation_s"]
    said = f"{rate:,.0f}" if rate >= 100 else f"{rate:.3g}"  # 3 digits at least
    assert timing["text"].endswith(f"{timing['evaluation_s']:.1f} s, {said} per second)")
    assert record["command"] == ["pytest", "t"]
    assert record["software"]["flickervideo"] == flickervideo.__version__
    assert record["software"]["python"] == ".".join(map(str, sys.version_info[:3]))
    assert record["software"]["numpy"] == np.__version__
    assert record["platform"] and record["created_utc"].endswith("+00:00")
    assert record["files"] == []  # no report through the API without one


def test_sweep_json_runs_again_to_the_same_table(reference, tmp_path):
    """The resolved file is a sweep file: run again from it, it gives the same numbers."""
    record = strict_json((reference[0] / MARKER).read_text(encoding="utf-8"))
    again = run_sweep(sweep_from_dict(record["sweep"]), tmp_path / "again", workers=1).folder
    assert_identical(table(again), table(reference[0]))


def test_an_unreachable_scheduler_leaves_nothing(tmp_path):
    out = tmp_path / "o"
    with pytest.raises(InputError, match=r"no Dask scheduler answers there"):
        run_sweep(sweep_from_dict(SWEEP), out, scheduler=f"tcp://127.0.0.1:{free_port()}")
    assert list(tmp_path.iterdir()) == []


def test_messages_name_a_sweep_not_a_scene(tmp_path):
    with pytest.raises(SceneError, match=r"^sweep: camera.fps: must be > 0, got -1$"):
        sweep_from_dict(sweep(camera={"fps": -1, "frames": 10, "exposure_ms": 5}))
    done = run_subprocess(str(tmp_path / "nowhere.yaml"), cwd=tmp_path)
    assert one_error_line(done.stderr).endswith("nowhere.yaml: sweep file not found")


def test_the_cli_sweep_json_lists_its_files_and_command(tmp_path):
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    out = tmp_path / "o"
    argv = ["sweep", str(file), "-o", str(out), "--workers", "1", "-q"]
    assert run_cli(argv)[0] == 0
    record = strict_json((out / MARKER).read_text(encoding="utf-8"))
    assert record["command"] == ["flickervideo", *argv]
    assert record["chunking"] == {"chunk_size": 6, "chunks": 4}
    assert "summary.md" in record["files"]
    assert any(f.startswith("figures/") and f.endswith(".png") for f in record["files"])
    for name in record["files"]:
        assert (out / name).is_file(), name
    assert (out / "summary.md").read_text(encoding="utf-8").startswith("# Sweep c")


# ---------------------------------------------------------------------------------------------
# 8. the command line


def test_workers_zero_is_one_line(tmp_path):
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    done = run_subprocess(str(file), "-o", "o", "--workers", "0", cwd=tmp_path)
    assert done.returncode == 2 and done.stdout == ""
    assert "--workers must be >= 1" in one_error_line(done.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]


def test_a_missing_sweep_file_is_one_line(tmp_path):
    done = run_subprocess(str(tmp_path / "nowhere.yaml"), "-o", "o", cwd=tmp_path)
    assert done.returncode == 2 and done.stdout == ""
    assert str(tmp_path / "nowhere.yaml") in one_error_line(done.stderr)
    assert list(tmp_path.iterdir()) == []


def test_quiet_prints_only_the_final_line(tmp_path):
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    done = run_subprocess(str(file), "-o", "o", "--workers", "1", "-q", cwd=tmp_path)
    assert done.returncode == 0 and done.stderr == ""
    lines = done.stdout.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("wrote o/ (20 configurations in ")
    assert lines[0].endswith(" per second; report " + lines[0].rsplit("; report ", 1)[1])
    assert lines[0].endswith(" s), in-process)")
    assert len(table(tmp_path / "o")) == 20


def test_progress_goes_to_stderr_and_the_folder_is_named(tmp_path, monkeypatch):
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    monkeypatch.chdir(tmp_path)
    rc, stdout, stderr = run_cli(["sweep", str(file), "--workers", "1"])
    assert rc == 0
    out = Path("outputs") / "sweeps" / "c"  # the default folder
    assert stdout.startswith(f"wrote {out}/ (20 configurations in ") and stdout.count("\n") == 1
    assert len(table(tmp_path / out)) == 20
    # every phase has its own labelled line: the evaluation, the summary, the report's figures
    lines = stderr.splitlines()
    assert lines[0].startswith("sweep c: evaluating: 0/20 configs [")
    assert lines[1].startswith("sweep c: evaluating: 6/20 configs [")  # the first chunk of 6
    assert any(line.startswith("sweep c: evaluating: 20/20 configs [") for line in lines)
    assert "sweep c: summarising the results ..." in lines
    figures = len(list((tmp_path / out / "figures").glob("*.png")))
    assert figures == 1  # the line plot of the one axis
    assert lines[-2].startswith(f"sweep c: drawing the report: 0/{figures} figures [")
    assert lines[-1].startswith(f"sweep c: drawing the report: {figures}/{figures} figures [")


def test_the_times_are_stated_alike_everywhere(tmp_path):
    """The closing line, summary.md and sweep.json: the total beside the evaluation's rate."""
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    rc, stdout, _ = run_cli(["sweep", str(file), "-o", str(tmp_path / "o"), "--workers", "1"])
    assert rc == 0
    record = strict_json((tmp_path / "o" / MARKER).read_text(encoding="utf-8"))
    timing = record["timing"]
    text = timing["text"]
    assert stdout == f"wrote {tmp_path / 'o'}/ ({text}, in-process)\n"
    summary = (tmp_path / "o" / "summary.md").read_text(encoding="utf-8")
    assert f"\nTime: {text}.\n" in summary
    assert record["seconds"] == timing["total_s"]
    assert timing["cluster_start_s"] is None  # in this process: no cluster
    assert timing["evaluation_items"] == 20
    assert timing["per_second"] == pytest.approx(20 / timing["evaluation_s"], rel=1e-12)
    assert timing["total_s"] > timing["evaluation_s"] + timing["report_s"] > 0
    rate = f"{timing['per_second']:,.0f}" if timing["per_second"] >= 100 else (
        f"{timing['per_second']:.3g}"
    )  # fmt: skip
    assert text == (
        f"20 configurations in {timing['total_s']:.1f} s (evaluation "
        f"{timing['evaluation_s']:.1f} s, {rate} per second; report {timing['report_s']:.1f} s)"
    )


def test_a_metric_option_adds_a_column(tmp_path):
    source = tmp_path / "m.py"
    source.write_text(METRIC_SOURCE, encoding="utf-8")
    file = write_sweep(tmp_path / "c.yaml", CLI_SWEEP)
    rc, _, stderr = run_cli(
        [
            "sweep",
            str(file),
            "-o",
            str(tmp_path / "o"),
            "--workers",
            "1",
            "-q",
            "--metric",
            f"{source}:spread",
        ]
    )
    assert (rc, stderr) == (0, "")
    df = table(tmp_path / "o")
    assert np.array_equal(df["spread"], df["x_max"] - df["x_min"])
    summary = (tmp_path / "o" / "summary.md").read_text(encoding="utf-8")
    assert "## Metric test: spread" in summary
    assert os.path.isfile(tmp_path / "o" / "figures" / "led__agreement_spread.png")
