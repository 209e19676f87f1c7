"""End-to-end tests of ``flickervideo study p2020`` (the CLI and the report it writes).

Expected contents come from the library itself run independently of the CLI
(``run_p2020_study`` on the same configuration), from the documented column list
(``flickervideo.study.RESULT_COLUMNS``), from the PNG specification (the 8-byte signature) and
from the CLI's documented behaviour: library errors are one line on stderr with exit status 2,
and nothing is written when a run fails.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
from _cli import run_cli

from flickervideo import __version__
from flickervideo._progress import Phases, Progress
from flickervideo.cli import main
from flickervideo.study import RESULT_COLUMNS, P2020Config, run_p2020_study

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
GRID_ARGS = [
    "--frequencies",
    "70,415",
    "--duty-cycles",
    "0.1,0.5",
    "--exposures-ms",
    "5,11",
    "--frames",
    "30",
]
GRID = {
    "frequencies_hz": (70.0, 415.0),
    "duty_cycles": (0.1, 0.5),
    "exposures_ms": (5.0, 11.0),
    "frames": 30,
}


def _leftovers(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def _tree(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def small_study():
    return run_p2020_study(P2020Config(**GRID))


@pytest.fixture(scope="module")
def cli_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "study"
    rc, stdout, stderr = run_cli(["study", "p2020", "-o", str(out), *GRID_ARGS, "-q"])
    return out, rc, stdout, stderr


# ---------------------------------------------------------------------------------------------
# a successful run


def test_run_succeeds_quietly(cli_out):
    out, rc, stdout, stderr = cli_out
    assert rc == 0
    assert stderr == ""  # -q: no progress
    assert stdout.startswith(f"wrote {out}/ (results.csv, summary.md, study.json, ")
    assert _leftovers(out.parent) == []


def test_results_csv_matches_the_library(cli_out, small_study):
    out = cli_out[0]
    with open(out / "results.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == RESULT_COLUMNS
    body = rows[1:]
    assert len(body) == len(small_study.results) == 8  # one row per configuration
    for text_row, res in zip(body, small_study.results, strict=True):
        for col, text in zip(RESULT_COLUMNS, text_row, strict=True):
            value = res.row[col]
            if isinstance(value, bool):
                assert text == str(value), col
            elif isinstance(value, float):
                parsed = float(text)
                assert parsed == value or (math.isnan(parsed) and math.isnan(value)), col
            elif isinstance(value, int):
                assert int(text) == value, col
            else:
                assert text == value, col


def test_figures_are_valid_pngs(cli_out):
    out = cli_out[0]
    record = json.loads((out / "study.json").read_text(encoding="utf-8"))
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert sorted(record["figures"]) == pngs
    # the small grid holds all three of the paper's example configurations
    assert len(pngs) == 11
    assert "fig13_waveform_11ms_70hz_duty10.png" in pngs
    for name in pngs:
        path = out / name
        assert path.read_bytes()[:8] == PNG_SIGNATURE, name
        img = matplotlib.image.imread(path)
        assert img.ndim == 3 and img.shape[2] in (3, 4), name
        assert 200 <= img.shape[0] <= 3000 and 200 <= img.shape[1] <= 3000, name
        assert np.isfinite(img).all() and img.min() >= 0.0 and img.max() <= 1.0
        assert img[..., :3].std() > 0.01, name  # not a blank canvas


def test_summary_mentions_trends_and_mmp_references(cli_out):
    text = (cli_out[0] / "summary.md").read_text(encoding="utf-8")
    assert "8 configurations" in text
    assert "## The paper's trends, checked" in text
    assert "FDI at 11 ms at least as high as at 5 ms: 4 of 4 cases" in text
    assert "FMI higher at 5 ms than at 11 ms" in text
    assert "## The MMP reference problem, and the fix" in text
    assert "11 ms x 0.75 au = 8.25 au" in text  # the Discussion's on-level reference
    assert "DC-equivalent reference 3.30 au" in text
    for name in ("`mmp_on_level`", "`mmp_dc_equivalent`", "`mmp_segment_mean`"):
        assert name in text
    for png in cli_out[0].glob("*.png"):
        assert f"`{png.name}`" in text


def test_study_json_holds_config_and_versions(cli_out):
    record = json.loads((cli_out[0] / "study.json").read_text(encoding="utf-8"))
    assert record["kind"] == "flickervideo study p2020"
    cfg = record["config"]
    assert cfg["frequencies_hz"] == [70.0, 415.0]
    assert cfg["duty_cycles"] == [0.1, 0.5]
    assert cfg["exposures_ms"] == [5.0, 11.0]
    assert cfg["frames"] == 30
    assert cfg["full_well_au"] == "inf"  # JSON has no inf
    expected = P2020Config(**GRID).to_dict()
    assert set(cfg) == set(expected)
    for key in ("edge", "hlc", "offset", "contrast", "fps", "threshold", "delta"):
        assert cfg[key] == expected[key]
    assert record["columns"] == list(RESULT_COLUMNS)
    software = record["software"]
    assert software["flickervideo"] == __version__
    assert software["numpy"] == np.__version__
    assert software["matplotlib"] == matplotlib.__version__
    assert "python" in software


def test_subprocess_run_and_clean_rerun(tmp_path, cli_out):
    out = tmp_path / "sub"
    proc = subprocess.run(
        [sys.executable, "-m", "flickervideo", "study", "p2020", "-o", str(out), *GRID_ARGS, "-q"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    assert f"wrote {out}/" in proc.stdout
    # the same numbers as the in-process run, byte for byte
    results = (out / "results.csv").read_bytes()
    assert results == (cli_out[0] / "results.csv").read_bytes()
    assert json.loads((out / "study.json").read_text())["command"][-1] == "-q"
    # a re-run replaces the earlier study folder whole: a stale file of the study's own kinds
    # (a figure of an earlier grid) does not survive
    (out / "stale.png").write_text("left from before")
    rc, _, stderr = run_cli(["study", "p2020", "-o", str(out), *GRID_ARGS, "-q"])
    assert rc == 0, stderr
    assert not (out / "stale.png").exists()
    assert (out / "results.csv").read_bytes() == results
    assert _leftovers(tmp_path) == []
    assert {p.name for p in out.iterdir()} == {p.name for p in cli_out[0].iterdir()}


def test_progress_is_reported_without_quiet(tmp_path, capsys):
    out = tmp_path / "tiny"
    argv = ["study", "p2020", "-o", str(out), "--frequencies", "90", "--duty-cycles", "0.5"]
    rc = main([*argv, "--exposures-ms", "5", "--frames", "4"])
    captured = capsys.readouterr()
    assert rc == 0
    assert "study p2020: 1/1 configs" in captured.err
    assert "writing report:" in captured.err
    assert "100%" in captured.err


# ---------------------------------------------------------------------------------------------
# refusals: exit status 2, a one-line message, nothing written


def test_folder_of_other_files_is_refused(tmp_path):
    target = tmp_path / "mine"
    target.mkdir()
    (target / "notes.txt").write_text("do not delete")
    before = _tree(target)
    rc, stdout, stderr = run_cli(["study", "p2020", "-o", str(target), *GRID_ARGS])
    assert rc == 2
    assert "wrote" not in stdout
    error_lines = [ln for ln in stderr.splitlines() if ln.startswith("flickervideo: error:")]
    assert len(error_lines) == 1
    assert str(target) in error_lines[0]
    assert "--overwrite" in error_lines[0]
    assert _tree(target) == before
    assert _leftovers(tmp_path) == []


def test_overwrite_replaces_a_folder_of_other_files(tmp_path):
    target = tmp_path / "mine"
    target.mkdir()
    (target / "notes.txt").write_text("scratch")
    argv = ["study", "p2020", "-o", str(target), "--frequencies", "90", "--duty-cycles", "0.5"]
    rc, _, stderr = run_cli([*argv, "--exposures-ms", "5", "--frames", "4", "--overwrite", "-q"])
    assert rc == 0, stderr
    assert not (target / "notes.txt").exists()
    assert (target / "study.json").is_file()


def test_bad_duty_cycle_is_refused_and_writes_nothing(tmp_path):
    target = tmp_path / "never"
    rc, stdout, stderr = run_cli(
        ["study", "p2020", "-o", str(target), "--duty-cycles", "1.5", "-q"]
    )
    assert rc == 2
    assert stdout == ""
    assert stderr.startswith("flickervideo: error: duty_cycles[0] must be in (0, 1), got 1.5")
    assert len(stderr.splitlines()) == 1
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_output_path_that_is_a_file_is_refused(tmp_path):
    target = tmp_path / "file.txt"
    target.write_text("x")
    argv = ["study", "p2020", "-o", str(target), "--frequencies", "90", "--duty-cycles", "0.5"]
    rc, _, stderr = run_cli([*argv, "--exposures-ms", "5", "--frames", "4", "-q"])
    assert rc == 2
    assert f"{target}: exists and is not a folder" in stderr
    assert target.read_text() == "x"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--frames", "many"], "invalid int value: 'many'"),
        (["--duty-cycles", "a,b"], "expected comma-separated numbers, got 'a,b'"),
        (["--fps", "fast"], "invalid float value: 'fast'"),
    ],
)
def test_unparsable_arguments_exit_2(tmp_path, capsys, args, message):
    target = tmp_path / "never"
    with pytest.raises(SystemExit) as info:
        main(["study", "p2020", "-o", str(target), *args])
    assert info.value.code == 2
    assert message in capsys.readouterr().err
    assert not target.exists()


def test_missing_command_exits_2(capsys):
    with pytest.raises(SystemExit) as info:
        main([])
    assert info.value.code == 2
    assert "COMMAND" in capsys.readouterr().err


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"flickervideo {__version__}"


# ---------------------------------------------------------------------------------------------
# the progress bar


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_on_a_log_prints_about_every_tenth():
    stream = io.StringIO()
    with Progress(100, label="work", unit="item", stream=stream) as bar:
        for _ in range(100):
            bar.update()
    lines = stream.getvalue().splitlines()
    # at 1, 11, 21, ..., 91 and the end: 11 lines, not 100
    assert len(lines) == 11
    assert lines[0].startswith("work: 1/100 items")
    assert lines[-1].startswith("work: 100/100 items [" + "#" * 24 + "] 100%")
    assert "\r" not in stream.getvalue()


def test_progress_on_a_terminal_redraws_in_place():
    stream = _Tty()
    bar = Progress(4, label="render", unit="frame", stream=stream)
    for _ in range(4):
        bar.update()
    text = stream.getvalue()
    assert text.count("\r") == 4 and "\n" not in text
    bar.close()
    assert stream.getvalue().endswith("\n")
    assert "render: 4/4 frames" in stream.getvalue()


def test_progress_disabled_prints_nothing():
    stream = _Tty()
    with Progress(10, label="x", enabled=False, stream=stream) as bar:
        bar.update(10)
    assert stream.getvalue() == ""
    assert bar.done == 10


def test_phases_have_a_line_each_on_a_log():
    stream = io.StringIO()
    with Phases("sweep s", stream=stream) as phases:
        phases.begin("starting a local Dask cluster of 2 processes")
        phases.begin("evaluating", 10, "config")
        phases.update(4)  # the first update: what an earlier run did (not in the rate)
        phases.update(6)
        phases.begin("drawing the report", 2, "figure")
        phases.update(0)
        phases.update(2)
    lines = stream.getvalue().splitlines()
    assert lines[0] == "sweep s: starting a local Dask cluster of 2 processes ..."
    assert re.fullmatch(
        r"sweep s: starting a local Dask cluster of 2 processes: \d+\.\d s", lines[1]
    )
    assert (
        lines[2].startswith("sweep s: evaluating: 4/10 configs [") and " 0.0 config/s" in lines[2]
    )
    assert lines[3].startswith("sweep s: evaluating: 10/10 configs [")
    assert lines[4].startswith("sweep s: drawing the report: 0/2 figures [")
    assert lines[5].startswith("sweep s: drawing the report: 2/2 figures [")
    assert len(lines) == 6


def test_phases_on_a_terminal_finish_each_line_and_quiet_prints_nothing():
    stream = _Tty()
    with Phases("dataset d", stream=stream) as phases:
        phases.begin("starting a local Dask cluster of 2 processes")
        assert stream.getvalue() == "dataset d: starting a local Dask cluster of 2 processes ..."
        phases.begin("rendering", 3, "config")
        phases.update(0)
        phases.update(3)
    lines = stream.getvalue().split("\n")
    assert re.fullmatch(r".* \.\.\.\rdataset d: starting a local .* processes: \d+\.\d s", lines[0])
    assert lines[1].startswith("\rdataset d: rendering: 0/3 configs") and lines[2] == ""
    assert "\rdataset d: rendering: 3/3 configs" in lines[1]
    quiet = _Tty()
    with Phases("x", enabled=False, stream=quiet) as phases:
        phases.begin("starting")
        phases.begin("work", 2)
        phases.update(2)
    assert quiet.getvalue() == ""


def test_progress_with_zero_total():
    stream = io.StringIO()
    with Progress(0, label="nothing", stream=stream) as bar:
        bar.update()
    assert "100%" in stream.getvalue()
