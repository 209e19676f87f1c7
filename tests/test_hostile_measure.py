"""Hostile inputs to ``measure``, and the two absurd sizes of plot and study.

The rule of every case (``docs/design.md``, "Safety"): a one-line error naming the file, frame or
ROI and what is allowed, exit status 2, no traceback, nothing left behind; or a correct result.

Where the expected numbers come from:

- **truncated videos**: the traffic light rendered to 30 frames (MKV, FFV1; MP4, H.264), its
  bytes cut to 25, 50, 75, 90 and 99 %. The frame where the stream ends is counted here with
  PyAV directly (frames that decode before the end or the first error), not by the package; the
  declared count is the render's 30 frames;
- **summed-area tables**: the ROI means against ``np.mean`` of each slice (the method they
  replace), on random frames. Integer codes: equal (every partial sum is an integer below 2**53).
  Float frames: within 1e-10 relative (measured 1.3e-12 on 480 x 640 frames of values in
  [0, 1000): the cancellation of a table's large corner sums); maxima equal;
- **study size**: at 1e12 Hz the phase-averaged metrics would hold both edges of every period
  within an 11 ms exposure, 2.2e10 edges (64 bytes each, measured with tracemalloc at 1e6 and
  1e7 Hz: 56).
"""

from __future__ import annotations

import json
import os
import re
import stat
from pathlib import Path

import av
import numpy as np
import pytest
from _cli import run_cli

from flickervideo.errors import ParameterError
from flickervideo.io.exr import write_exr
from flickervideo.io.rois import MAX_ROI_FILE_BYTES
from flickervideo.measure import measure, open_measurement
from flickervideo.metrics.roi import RegionStats, region_stats
from flickervideo.report.diagram_limits import MAX_DIAGRAM_FRAMES, check_diagram_frames
from flickervideo.study import P2020Config, memory_estimate

FRAMES = 30
ROIS = [{"name": "led", "x": 4, "y": 4, "width": 8, "height": 8},
        {"name": "bg", "x": 16, "y": 8, "width": 8, "height": 8}]  # fmt: skip


def _one_error_line(rc: int, out: str, err: str) -> str:
    """The error line of a refused command: exit status 2, one line, no traceback."""
    assert rc == 2, (rc, out, err)
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("flickervideo: error: "), err
    return lines[0]


def _entries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


# -- 1: truncated videos -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def videos(tmp_path_factory):
    """The traffic light's 30 frames as MKV (FFV1) and MP4 (H.264), copied away from run.json."""
    root = tmp_path_factory.mktemp("hostile")
    rc, _, err = run_cli(["render", "traffic_light", "--frames", str(FRAMES), "--format",
                          "mp4,mkv", "-o", str(root / "render"), "-q"])  # fmt: skip
    assert rc == 0, err
    cut = root / "videos"
    cut.mkdir()
    for name, ext in (("video_lossless.mkv", "mkv"), ("video.mp4", "mp4")):
        (cut / f"whole.{ext}").write_bytes((root / "render" / name).read_bytes())
    (cut / "rois.json").write_bytes((root / "render" / "rois.json").read_bytes())
    return cut


def _cut(videos: Path, ext: str, percent: int) -> Path:
    data = (videos / f"whole.{ext}").read_bytes()
    path = videos / f"cut{percent}.{ext}"
    path.write_bytes(data[: len(data) * percent // 100])
    return path


def _decodable(path: Path) -> int:
    """Frames PyAV decodes before the stream ends or fails (independent of the package)."""
    n = 0
    try:
        with av.open(str(path)) as c:
            for _ in c.decode(c.streams.video[0]):
                n += 1
    except av.error.FFmpegError:
        pass
    return n


def _measure(path: Path, out: Path, *more: str) -> tuple[int, str, str]:
    rois = path.parent / "rois.json"
    return run_cli(["measure", str(path), "--rois", str(rois), "-o", str(out), "-q", *more])


@pytest.mark.parametrize(("ext", "percent"), [("mkv", 25), ("mkv", 50), ("mkv", 75),
                                              ("mkv", 90), ("mkv", 99), ("mp4", 99)])  # fmt: skip
def test_a_truncated_video_is_refused_naming_the_frame_and_the_declared_count(
    videos, tmp_path, ext, percent
):
    path = _cut(videos, ext, percent)
    k = _decodable(path)
    assert 0 < k < FRAMES
    line = _one_error_line(*_measure(path, tmp_path / "m"))
    assert f"cut{percent}.{ext}: " in line
    assert f"frame {k}" in line and f"({k} frames decoded)" in line
    assert f"the container declares {FRAMES} frames" in line
    assert "--allow-truncated" in line
    assert _entries(tmp_path) == []


def test_a_decoding_error_midway_is_a_truncation_too(videos, tmp_path):
    path = _cut(videos, "mp4", 99)  # H.264: the last, partial sample fails to decode
    k = _decodable(path)
    line = _one_error_line(*_measure(path, tmp_path / "m"))
    assert f"cannot decode frame {k} (" in line and "the video stream ends there" in line
    rc, _, err = _measure(path, tmp_path / "m", "--allow-truncated")
    assert rc == 0 and "warning: truncated video" in err


@pytest.mark.parametrize("ext", ["mkv", "mp4"])
def test_allow_truncated_warns_and_records_it_in_metrics_json(videos, tmp_path, ext):
    path = _cut(videos, ext, 90 if ext == "mkv" else 99)
    k = _decodable(path)
    rc, _, err = _measure(path, tmp_path / "m", "--allow-truncated")
    assert rc == 0, err
    assert err.strip().splitlines() == [
        f"flickervideo: warning: truncated video: the stream ends at frame {k}; measured on the "
        f"{k} frames that decoded of the {FRAMES} the container declares (allow_truncated)"
    ]
    record = json.loads((tmp_path / "m" / "metrics.json").read_text())
    assert record["frames"] == k
    assert record["truncated"]["frames_read"] == k
    assert record["truncated"]["frames_declared"] == FRAMES
    assert record["notes"][0].startswith("truncated video")
    assert all(r["frames"] == k for r in record["rois"])


@pytest.mark.parametrize("ext", ["mkv", "mp4"])
def test_a_whole_video_is_not_called_truncated(videos, tmp_path, ext):
    rc, _, err = _measure(videos / f"whole.{ext}", tmp_path / "m")
    assert rc == 0, err
    record = json.loads((tmp_path / "m" / "metrics.json").read_text())
    assert record["frames"] == FRAMES and "truncated" not in record


def test_a_video_cut_before_its_first_frame_cannot_be_measured_even_if_allowed(videos, tmp_path):
    path = _cut(videos, "mkv", 1)
    for more in ((), ("--allow-truncated",)):
        line = _one_error_line(*_measure(path, tmp_path / "m", *more))
        assert "cut1.mkv" in line
    assert _entries(tmp_path) == []


# -- 2: ROI files ---------------------------------------------------------------------------------


def _roi_file(tmp_path: Path, kind: str) -> tuple[Path, str]:
    """A hostile ROI file of ``kind`` and the message expected for it."""
    path = tmp_path / f"{kind}.json"
    text = json.dumps(ROIS)
    if kind == "binary":
        path.write_bytes(bytes(range(256)) * 4)
        return path, r"binary\.json:\d+: the ROI file is not UTF-8 text \(byte 0x"
    if kind == "utf16":
        path.write_bytes(text.encode("utf-16"))
        return path, r"utf16\.json:1: the ROI file is not UTF-8 text \(byte 0xff at column 1\)"
    if kind in ("deep_list", "deep_object"):
        deep = "[" * 100_000 + "]" * 100_000
        path.write_text(deep if kind == "deep_list" else '{"rois": ' + deep + "}")
        return path, rf"{kind}\.json: the ROI file nests lists or objects more than 32 deep"
    if kind == "huge":
        with open(path, "wb") as fh:  # sparse: no 16 MB written
            fh.truncate(MAX_ROI_FILE_BYTES + 1)
        return path, r"huge\.json: cannot read the ROI file: .*more than the 16 Mi?B allowed"
    if kind == "fifo":
        os.mkfifo(path)
        return path, r"fifo\.json: cannot read the ROI file: not a regular file \(a FIFO\)"
    if kind == "folder":
        path.mkdir()
        return path, r"folder\.json: cannot read the ROI file: not a regular file \(a directory\)"
    raise AssertionError(kind)


KINDS = ["binary", "utf16", "deep_list", "deep_object", "huge", "fifo", "folder"]


@pytest.mark.parametrize("kind", KINDS)
def test_a_hostile_roi_file_is_one_line_exit_2(videos, tmp_path, kind):
    rois, message = _roi_file(tmp_path, kind)
    out = tmp_path / "out"
    rc, stdout, err = run_cli(["measure", str(videos / "whole.mp4"), "--rois", str(rois), "-o",
                               str(out), "-q"])  # fmt: skip
    line = _one_error_line(rc, stdout, err)
    assert re.search(message, line), line
    assert not out.exists()
    if kind == "fifo":
        assert stat.S_ISFIFO(os.stat(rois).st_mode)


def test_dev_zero_is_not_read_as_an_roi_file(videos, tmp_path):
    line = _one_error_line(*run_cli(["measure", str(videos / "whole.mp4"), "--rois", "/dev/zero",
                                     "-o", str(tmp_path / "m"), "-q"]))  # fmt: skip
    assert "/dev/zero: cannot read the ROI file: not a regular file (a character device)" in line


# -- 3: NaN and inf pixels ------------------------------------------------------------------------


def _exr_sequence(folder: Path, bad: dict[int, tuple[int, int, float]]) -> Path:
    """20 EXR frames of 16 x 32, with ``bad[k] = (row, col, value)`` put into frame k."""
    folder.mkdir()
    for k in range(20):
        y = np.full((16, 32), 5.0 + k % 3, np.float32)
        if k in bad:
            r, c, v = bad[k]
            y[r, c] = v
        write_exr(folder / f"f{k:03d}.exr", {"Y": y})
    (folder / "rois.json").write_text(json.dumps(ROIS))
    return folder


@pytest.mark.parametrize(("value", "shown"), [(np.nan, "nan"), (np.inf, "inf"),
                                              (-np.inf, "-inf")])  # fmt: skip
def test_a_non_finite_pixel_names_the_file_frame_and_roi(tmp_path, value, shown):
    seq = _exr_sequence(tmp_path / "seq", {12: (5, 6, value)})
    out = tmp_path / "m"
    line = _one_error_line(*run_cli(["measure", str(seq), "--rois", str(seq / "rois.json"), "-o",
                                     str(out), "-q"]))  # fmt: skip
    assert line == (
        f"flickervideo: error: {seq}: frame 12 (f012.exr): ROI 'led': pixel values are not "
        f"finite ({shown} in 1 of 64 pixels); measure needs finite values in every ROI"
    )
    assert "black level" not in line and not out.exists()


def test_non_finite_pixels_outside_every_roi_are_not_measured(tmp_path):
    seq = _exr_sequence(tmp_path / "seq", {3: (0, 31, np.inf), 7: (15, 0, np.nan)})
    rc, out, err = run_cli(["measure", str(seq), "--rois", str(seq / "rois.json"), "-o",
                            str(tmp_path / "m"), "--json", "-q"])  # fmt: skip
    assert rc == 0, err
    rois = json.loads(out)["rois"]
    assert [r["mean"] for r in rois] == pytest.approx([5.0 + 19 / 20, 5.0 + 19 / 20])
    assert not any("below 0" in n for n in json.loads(out)["notes"])


# -- 4: many ROIs: summed-area tables -----------------------------------------------------------


def _regions(rng: np.random.Generator, n: int, rows: int, cols: int) -> list[tuple[slice, slice]]:
    """Random rectangles, a third of them stepped (CFA planes), a third all 32 x 32."""
    out = []
    for i in range(n):
        h, w = (int(v) for v in rng.integers(1, 60, 2))
        y, x = int(rng.integers(0, rows - 60)), int(rng.integers(0, cols - 60))
        if i % 3 == 0:
            out.append((slice(y, y + h, 2), slice(x, x + w, 2)))
        elif i % 3 == 1:
            out.append((slice(y, y + 32), slice(x, x + 32)))
        else:
            out.append((slice(y, y + h), slice(x, x + w)))
    return out


def _direct(img: np.ndarray, regions) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([np.mean(img[s], dtype=np.float64) for s in regions]),
            np.array([np.max(img[s]) for s in regions]))  # fmt: skip


@pytest.mark.parametrize("n", [3, 2000])
def test_table_means_equal_the_direct_means(n):
    rng = np.random.default_rng(n)
    regions = _regions(rng, n, 240, 320)
    stats = RegionStats(regions)
    codes = rng.integers(0, 65536, (240, 320)).astype(np.float64)
    mean, top = stats(codes)
    want_mean, want_top = _direct(codes, regions)
    assert np.array_equal(mean, want_mean) and np.array_equal(top, want_top)
    light = rng.random((240, 320)) * 1000
    mean, top = region_stats(light, regions)
    want_mean, want_top = _direct(light, regions)
    np.testing.assert_allclose(mean, want_mean, rtol=1e-10, atol=0)
    assert np.array_equal(top, want_top)


def test_5000_rois_measure_like_the_direct_method(tmp_path):
    seq = _exr_sequence(tmp_path / "seq", {})
    rng = np.random.default_rng(5)
    rois = [{"name": f"r{i}", "x": int(rng.integers(0, 24)), "y": int(rng.integers(0, 8)),
             "width": int(rng.integers(1, 9)), "height": 8} for i in range(5000)]  # fmt: skip
    (seq / "many.json").write_text(json.dumps(rois))
    src, parsed, opts = open_measurement(seq, rois_path=seq / "many.json")
    result = measure(src, parsed, opts)  # the library: the figures of 5000 ROIs are not timed
    assert result.series.mean.shape == (20, 5000)
    for k in (0, 7, 19):
        frame = src.frame(k)
        want_mean, want_top = _direct(frame, [r.slices for r in parsed])
        assert np.array_equal(result.series.mean[k], want_mean)  # float32 levels: exact sums
        assert np.array_equal(result.series.maximum[k], want_top)


# -- 5 and 6: plot --frames, study --frequencies --------------------------------------------------


@pytest.mark.parametrize(
    ("frames", "message"),
    [
        (MAX_DIAGRAM_FRAMES + 1, r"frames must be at most 100, got 101: .*--start-ms T draws"),
        (100_000, r"frames must be at most 100, got 100000: a timing diagram shows at most 100"),
        (0, r"frames must be >= 1, got 0"),
        (2.5, r"frames must be an integer from 1 to 100, got 2\.5"),
        (True, r"frames must be an integer from 1 to 100, got True"),
    ],
)
def test_the_timing_diagram_caps_its_frames(frames, message):
    assert check_diagram_frames(MAX_DIAGRAM_FRAMES) == MAX_DIAGRAM_FRAMES
    with pytest.raises(ParameterError, match=message):
        check_diagram_frames(frames)


def test_study_with_an_absurd_frequency_is_refused_with_the_estimate(tmp_path):
    cfg = P2020Config(frequencies_hz=(1e12,))
    need, what = memory_estimate(cfg)
    assert need > 1e12 and "2.2e+10 edges" in what
    out = tmp_path / "study"
    line = _one_error_line(*run_cli(["study", "p2020", "--frequencies", "1e12", "-o", str(out)]))
    assert "study p2020 needs about 1.31e+03 GiB of memory" in line and "1e+12 Hz" in line
    assert _entries(tmp_path) == []


def test_the_default_study_fits():
    need, _ = memory_estimate(P2020Config())
    assert need < 2**30


def test_plot_with_too_many_frames_is_refused_at_once(tmp_path):
    from _cli import run_cli

    rc, out, err = run_cli(["plot", "traffic_light", "--frames", "100000",
                            "-o", str(tmp_path / "t.png")])  # fmt: skip
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert "frames must be at most 100, got 100000" in err and "--start-ms" in err
    assert not (tmp_path / "t.png").exists()
