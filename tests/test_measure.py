"""``measure``: FMI, FDI and MMP on ROIs of renders, image sequences and camera videos.

Where the expected values come from:

- the metrics by hand from the P2020 definitions (``docs/design.md``, "Metrics"; the seed paper's
  eqs. 1-3): FMI = (max - min) / (max + min) over the measured frames, FDI = fraction of frames
  with (X - X_ref,off) / X_ref,off >= threshold, MMP = fraction with |X - X_ref,on| <= delta
  X_ref,on, X_ref,on the segment mean unless given; written out with numpy here, not with
  ``flickervideo.metrics``;
- render round trip: ``groundtruth.csv`` is the exact ROI mean per frame (float64, from the
  row integrals and the coverage weights), the EXR frames are float32, so FMI agrees to float32
  rounding of the two extremes, |dFMI| <= 2**-24 (1 + FMI) < 2**-22 (``FMI_TOL``, with margin);
  FDI and MMP are counts, equal once no frame lies within float32 rounding of a threshold (the
  test checks that margin first);
- the seed paper's study (``flickervideo.study.run_p2020_study``): the shipped
  ``p2020_validation`` scene starts 1 s early, so its frames 30.. are the study's frames 0..;
- image sequences are written with ``cv2.imwrite`` and their values are known exactly; videos
  are written with OpenCV's own ``cv2.VideoWriter`` (MPEG-4 part 2, ``mp4v``, in MP4), an
  independent writer, and decoded independently with ``cv2.VideoCapture``: measure's ROI means
  must equal those of OpenCV's decode within 1 code (both are FFmpeg's decoder and swscale;
  measured: equal), and the written grey levels within 4 codes (OpenCV's BGR -> YUV 4:2:0 ->
  BGR round trip, measured: at most 3), so FMI by hand within 0.03 (4 codes at the extremes
  220 and 60: 4 (2 x 60 + 2 x 220) / 280**2);
- the luma is OpenCV's BT.601 ``cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)``, as
  ``flickervideo.io.frames`` documents; saturation of 8-bit input is a pixel at 255;
- PNG files begin with the 8-byte signature of the PNG specification.
"""

from __future__ import annotations

import csv
import json
import re
from importlib import resources
from pathlib import Path

import cv2
import numpy as np
import pytest
from _cli import run_cli

from flickervideo.render import render
from flickervideo.scene import load_scene
from flickervideo.study import P2020Config, run_p2020_study

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FMI_TOL = 2.0**-22
#: Each ROUND_TRIP ROI's lowest light level: the LED's off level, the AC lamp's offset, the
#: constants'.
LOWEST = {"led": 0.25, "lamp": 0.1, "dc": 0.5, "background": 0.05}

ROUND_TRIP = """\
name: roundtrip
camera: {width: 64, height: 48, fps: 30, frames: 40, exposure_ms: 4}
background: {level: 0.05}
measure: {start_frame: 12, reference_off_frames: [0, 10], threshold: 0.1, delta: 0.1}
output: {formats: [exr]}
lights:
  - name: led
    rect: [4, 4, 24, 24]
    source:
      kind: schedule
      change_times_s: [0.34]
      lights:
        - {kind: constant, level: 0.25}
        - {kind: pwm, frequency_hz: 89, duty_cycle: 0.3, edge: rc, hlc: 0.01, offset: 0.25,
           contrast: 0.5}
  - name: lamp
    rect: [36.5, 4, 23.5, 24]
    source:
      kind: schedule
      change_times_s: [0.34]
      lights:
        - {kind: constant, level: 0.3}
        - {kind: ac, mains_hz: 50, rectification: full, offset: 0.1, contrast: 0.6}
  - name: dc
    rect: [4, 32, 24, 12]
    source: {kind: constant, level: 0.5}
"""


def _measure_json(argv: list[str]) -> dict:
    rc, out, err = run_cli(["measure", *argv, "--json", "-q"])
    assert rc == 0, err
    return json.loads(out)


def _hidden(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name.startswith("."))


def _csv_table(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    root = tmp_path_factory.mktemp("rt")
    (root / "roundtrip.yaml").write_text(ROUND_TRIP)
    out = root / "render"
    render(load_scene(root / "roundtrip.yaml"), out)
    return out


# -- render -> measure round trip ------------------------------------------------------------------


def test_metrics_of_a_render_equal_those_of_its_exact_ground_truth(rendered, tmp_path):
    names, table = _csv_table(rendered / "groundtruth.csv")
    assert names == ["frame", "led", "lamp", "dc", "background"]
    got = _measure_json([str(rendered), "-o", str(tmp_path / "m")])
    assert [r["name"] for r in got["rois"]] == names[1:]
    run = json.loads((rendered / "run.json").read_text())
    truth = {r["name"]: r for r in run["ground_truth"]["rois"]}
    for j, r in enumerate(got["rois"]):
        series = table[:, 1 + j]
        x = series[12:]
        off = series[0:10].mean()
        on = x.mean()
        weber = (x - off) / off
        # no frame within float32 rounding of a threshold, so the counts cannot flip
        assert np.all(np.abs(weber - 0.1) > 1e-5), r["name"]
        assert np.all(np.abs(np.abs(x - on) - 0.1 * on) > 1e-5 * on), r["name"]
        fmi = (x.max() - x.min()) / (x.max() + x.min())
        # FDI's off-level rule (README, "Which X_ref,off"): undefined (null) where the off
        # stretch is brighter than the ROI with its light at its lowest level (4 ms x the level
        # of LOWEST) by more than 10 % and the ROI's mean is within 10 % above it (the lamp's
        # 0.3 stretch is above its AC's 0.1, but the lamp's mean is told from it), or where no
        # frame is distinguishable from it and the light is steady (dc, background)
        name = r["name"]
        not_dark = off > 1.1 * 4 * LOWEST[name] and (x.mean() - off) / off < 0.1
        steady_at_it = name in ("dc", "background") and np.all(weber < 0.1)
        fdi = None if not_dark or steady_at_it else np.mean(weber >= 0.1)
        mmp = np.mean(np.abs(x - on) <= 0.1 * on)
        assert r["frames"] == 28
        assert r["fmi"] == pytest.approx(fmi, abs=FMI_TOL)
        assert r["fdi"] == fdi and r["mmp"] == mmp
        assert r["x_ref_off"] == pytest.approx(off, rel=2.0**-23)
        assert r["mean"] == pytest.approx(on, rel=2.0**-23)
        assert r["saturated"] is None  # float input: no saturation level
        # the render's own ground truth says the same
        assert truth[r["name"]]["fmi"] == pytest.approx(fmi, rel=1e-12, abs=1e-15)
        assert truth[r["name"]]["fdi"] == fdi and truth[r["name"]]["mmp"] == mmp
    by = {r["name"]: r for r in got["rois"]}
    assert by["led"]["fmi"] > 0.05 and by["lamp"]["fmi"] > 0.05  # they do flicker
    assert 0 < by["led"]["fdi"] < 1 and 0 < by["led"]["mmp"] < 1 and 0 < by["lamp"]["mmp"] < 1
    assert by["dc"]["fmi"] == pytest.approx(0.0, abs=1e-7)
    assert got["references"]["x_ref_off"] == "mean of each ROI over frames 0..9"


def test_p2020_validation_scene_measures_like_the_study(tmp_path):
    shipped = Path(str(resources.files("flickervideo") / "scenes" / "p2020_validation.yaml"))
    text = shipped.read_text()
    assert text.count("frames: 330") == 1 and text.count("formats: [exr, mp4]") == 1
    assert "start_frame: 30" in text and "reference_off_frames: [0, 30]" in text
    reduced = tmp_path / "p2020_validation.yaml"
    reduced.write_text(text.replace("frames: 330", "frames: 60").replace(
        "formats: [exr, mp4]", "formats: [exr]"))  # fmt: skip
    out = tmp_path / "render"
    rc, _, err = run_cli(["render", str(reduced), "-o", str(out), "-q"])
    assert rc == 0, err
    got = {r["name"]: r for r in _measure_json([str(out), "-o", str(tmp_path / "m")])["rois"]}
    study = run_p2020_study(P2020Config(frames=30))
    assert len(study.results) == 24 == len(got)
    for res in study.results:
        name = f"f{res.frequency_hz:g}_d{round(100 * res.duty_cycle)}_e{res.exposure_ms:g}ms"
        r = got[name]
        assert r["frames"] == 30
        assert r["fmi"] == pytest.approx(res.row["fmi"], abs=FMI_TOL), name
        assert r["fdi"] == res.row["fdi"], name
        assert r["mmp"] == res.row["mmp_segment_mean"], name
        # the scene's comment: X_ref,off = exposure x 0.25 = 2.75 au (11 ms), 1.25 au (5 ms)
        assert r["x_ref_off"] == pytest.approx(0.25 * res.exposure_ms, rel=2.0**-23)
        assert r["x_ref_off"] == pytest.approx(res.row["x_ref_off"], rel=2.0**-23)


# -- image sequences ------------------------------------------------------------------------------

GREYS = [52, 100, 54, 180, 220, 60]  # the "sq" ROI's level per frame


def _png_sequence(folder: Path, colour: bool = False) -> Path:
    folder.mkdir()
    for k, g in enumerate(GREYS):
        img = np.full((24, 32), 50, np.uint8)
        img[4:12, 4:12] = g
        img[14:20, 20:30] = 30
        if k == 2:
            img[16, 25] = 255  # one clipped pixel in the "hot" ROI
        if colour:
            img = np.dstack([img, (img // 2), np.full_like(img, 7)])  # B, G, R planes
        assert cv2.imwrite(str(folder / f"f{k}.png"), img)
    rois = [
        {"name": "sq", "x": 4, "y": 4, "width": 8, "height": 8},
        {"name": "bg", "x": 14, "y": 0, "width": 16, "height": 4},
        {"name": "hot", "x": 20, "y": 14, "width": 10, "height": 6},
    ]
    (folder.parent / "rois.json").write_text(json.dumps(rois))
    return folder


def test_png_sequence_means_and_metrics_by_hand(tmp_path):
    seq = _png_sequence(tmp_path / "seq")
    out = tmp_path / "m"
    got = _measure_json([str(seq), "--rois", str(tmp_path / "rois.json"), "-o", str(out),
                         "--reference-off-roi", "bg"])  # fmt: skip
    sq, bg, hot = got["rois"]
    assert [r["name"] for r in got["rois"]] == ["sq", "bg", "hot"]
    assert sq["mean"] == pytest.approx(np.mean(GREYS))  # 111
    assert (sq["min"], sq["max"]) == (52.0, 220.0)
    assert sq["fmi"] == pytest.approx((220 - 52) / (220 + 52))
    # Weber contrasts against the bg ROI (50): 0.04, 1, 0.08, 2.6, 3.4, 0.2 -> 4 of 6
    assert sq["x_ref_off"] == 50.0 and sq["fdi"] == pytest.approx(4 / 6)
    # segment mean 111, |x - 111| <= 11.1 only for 100
    assert sq["x_ref_on"] == pytest.approx(111.0) and sq["mmp"] == pytest.approx(1 / 6)
    # bg is its own off reference: no frame distinguishable, its mean the reference, and
    # nothing known of a PNG sequence's lamps: FDI is undefined (README, "Which X_ref,off")
    assert bg["fmi"] == 0.0 and bg["fdi"] is None and bg["mmp"] == 1.0
    assert bg["fdi_note"].startswith("FDI undefined for 'bg': X_ref,off (mean of ROI 'bg'")
    assert "this video cannot tell a lamp that never lit" in bg["fdi_note"]
    # hot: 30.6 on average, far below 50 (not within 10 % of it): a number, no frame seen
    assert sq["fdi_note"] is None and hot["fdi_note"] is None and hot["fdi"] == 0.0
    # hot: 30 everywhere except one 255 pixel in frame 2
    assert hot["max"] == pytest.approx(30 + 225 / 60)
    assert (sq["saturated"], bg["saturated"], hot["saturated"]) == (False, False, True)
    assert got["references"]["x_ref_off"] == "mean of ROI 'bg' over the measured frames"


def test_measure_output_folder(tmp_path):
    seq = _png_sequence(tmp_path / "seq")
    out = tmp_path / "m"
    rc, stdout, _ = run_cli(["measure", str(seq), "--rois", str(tmp_path / "rois.json"), "-o",
                          str(out), "-q"])  # fmt: skip
    assert rc == 0
    assert "sq" in stdout and f"wrote {out}/" in stdout
    assert sorted(p.name for p in out.iterdir()) == [
        "metrics.json", "metrics.png", "rois.png", "timeseries.csv", "timeseries.png",
    ]  # fmt: skip
    names, table = _csv_table(out / "timeseries.csv")
    assert names == ["frame", "sq", "bg", "hot"]
    assert table.shape == (6, 4)
    np.testing.assert_array_equal(table[:, 0], np.arange(6))
    np.testing.assert_array_equal(table[:, 1], GREYS)
    np.testing.assert_array_equal(table[:, 2], 50.0)
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["kind"] == "image-sequence" and metrics["frames"] == 6
    assert [r["name"] for r in metrics["rois"]] == ["sq", "bg", "hot"]
    assert metrics["saturation_level"] == 255.0
    for png in ("timeseries.png", "metrics.png", "rois.png"):
        data = (out / png).read_bytes()
        assert data[:8] == PNG_SIGNATURE, png
        img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
        assert img is not None and img.shape[0] > 10 and img.shape[1] > 10, png
    # the frame with the ROIs drawn, enlarged by a whole factor to >= 1280 px on its longer side
    # (flickervideo.measure.overlay.MIN_LONG_SIDE_PX) so that the labels are legible
    assert cv2.imread(str(out / "rois.png")).shape[:2] == (24 * 40, 32 * 40)
    assert _hidden(tmp_path) == []


def test_json_lists_rois_in_order_with_their_metrics(tmp_path):
    seq = _png_sequence(tmp_path / "seq")
    got = _measure_json([str(seq), "--rois", str(tmp_path / "rois.json"), "-o",
                         str(tmp_path / "m")])  # fmt: skip
    assert set(got) == {"rois", "references", "notes"}
    for r in got["rois"]:
        assert {"name", "fmi", "fdi", "mmp", "saturated"} <= set(r)
    assert [r["name"] for r in got["rois"]] == ["sq", "bg", "hot"]
    assert all(r["fdi"] is None for r in got["rois"])  # no off reference given
    assert any("FDI not computed" in n for n in got["notes"])


def test_colour_png_channels_and_luma(tmp_path):
    seq = _png_sequence(tmp_path / "seq", colour=True)
    rois = str(tmp_path / "rois.json")
    first = cv2.imread(str(seq / "f0.png"))
    luma = cv2.cvtColor(first, cv2.COLOR_BGR2GRAY).astype(np.float64)
    # frame 0 of "sq" is B 52, G 26, R 7 (the planes written); Y is OpenCV's BT.601 luma
    want = {"B": 52.0, "G": 26.0, "R": 7.0, "Y": luma[4:12, 4:12].mean()}
    assert want["Y"] == round(0.114 * 52 + 0.587 * 26 + 0.299 * 7)  # 23
    for ch, value in want.items():
        argv = [str(seq), "--rois", rois, "-o", str(tmp_path / f"m{ch}")]
        got = _measure_json(argv + ([] if ch == "Y" else ["--channel", ch]))
        _, table = _csv_table(tmp_path / f"m{ch}" / "timeseries.csv")
        assert table[0, 1] == value, ch
        assert got["rois"][0]["name"] == "sq"
    _, table = _csv_table(tmp_path / "mY" / "timeseries.csv")
    for k in range(len(GREYS)):
        frame = cv2.imread(str(seq / f"f{k}.png"))
        assert table[k, 1] == cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)[4:12, 4:12].mean()


# -- camera videos written by OpenCV --------------------------------------------------------------

VIDEO_GREYS = [60, 100, 140, 180, 220, 100, 60, 140, 180, 220, 60, 100]


def _cv2_video(path: Path, frames: list[np.ndarray]) -> None:
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 30, (w, h))
    assert writer.isOpened()
    for f in frames:
        writer.write(f if f.ndim == 3 else cv2.cvtColor(f, cv2.COLOR_GRAY2BGR))
    writer.release()


def _cv2_decode(path: Path) -> list[np.ndarray]:
    cap = cv2.VideoCapture(str(path))
    out = []
    try:
        while True:
            ok, bgr = cap.read()
            if not ok:
                break
            out.append(bgr)
    finally:
        cap.release()
    return out


def test_flat_grey_mp4_from_opencv(tmp_path):
    video = tmp_path / "grey.mp4"
    _cv2_video(video, [np.full((48, 64), g, np.uint8) for g in VIDEO_GREYS])
    (tmp_path / "rois.json").write_text(json.dumps([
        {"name": "centre", "x": 16, "y": 16, "width": 32, "height": 16},
        {"name": "all", "x": 0, "y": 0, "width": 64, "height": 48},
    ]))  # fmt: skip
    got = _measure_json([str(video), "--rois", str(tmp_path / "rois.json"), "-o",
                         str(tmp_path / "m")])  # fmt: skip
    centre = got["rois"][0]
    assert centre["frames"] == 12
    _, table = _csv_table(tmp_path / "m" / "timeseries.csv")
    decoded = _cv2_decode(video)
    assert len(decoded) == 12
    ref = np.array([cv2.cvtColor(f, cv2.COLOR_BGR2GRAY)[16:32, 16:48].mean() for f in decoded])
    np.testing.assert_allclose(table[:, 1], ref, atol=1.0)
    np.testing.assert_allclose(table[:, 1], VIDEO_GREYS, atol=4.0)
    assert centre["fmi"] == pytest.approx((220 - 60) / (220 + 60), abs=0.03)
    assert centre["fmi"] == pytest.approx((ref.max() - ref.min()) / (ref.max() + ref.min()),
                                          abs=0.01)  # fmt: skip
    assert centre["saturated"] is False
    assert json.loads((tmp_path / "m" / "metrics.json").read_text())["fps"] == pytest.approx(30)


def test_colour_mp4_channels_from_opencv(tmp_path):
    video = tmp_path / "colour.mp4"
    frames = []
    for k in range(8):
        img = np.zeros((48, 64, 3), np.uint8)
        img[:] = (40, 120, 200)  # B, G, R
        img[8:24, 8:24] = (90, 90 + 10 * k, 160)
        frames.append(img)
    _cv2_video(video, frames)
    (tmp_path / "rois.json").write_text(json.dumps([
        {"name": "flat", "x": 32, "y": 24, "width": 24, "height": 16},
        {"name": "sq", "x": 10, "y": 10, "width": 12, "height": 12},
    ]))  # fmt: skip
    decoded = _cv2_decode(video)
    planes = {"B": 0, "G": 1, "R": 2}
    written = {"B": 40, "G": 120, "R": 200}
    for ch in ("Y", "R", "G", "B"):
        argv = [str(video), "--rois", str(tmp_path / "rois.json"), "-o", str(tmp_path / ch)]
        got = _measure_json(argv + ([] if ch == "Y" else ["--channel", ch]))
        _, table = _csv_table(tmp_path / ch / "timeseries.csv")
        if ch == "Y":
            ref = [cv2.cvtColor(f, cv2.COLOR_BGR2GRAY)[24:40, 32:56].mean() for f in decoded]
        else:
            ref = [f[24:40, 32:56, planes[ch]].mean() for f in decoded]
            np.testing.assert_allclose(table[:, 1], written[ch], atol=5.0)
        np.testing.assert_allclose(table[:, 1], ref, atol=1.0)
        assert json.loads((tmp_path / ch / "metrics.json").read_text())["channel"] == ch
        assert got["rois"][0]["fmi"] < 0.01
    # the square's green ramps 90 .. 160: visible in G, not in R
    _, g = _csv_table(tmp_path / "G" / "timeseries.csv")
    _, r = _csv_table(tmp_path / "R" / "timeseries.csv")
    assert np.ptp(g[:, 2]) > 50 and np.ptp(r[:, 2]) < 5


def test_unknown_channel_is_refused(tmp_path):
    video = tmp_path / "grey.mp4"
    _cv2_video(video, [np.full((48, 64), 100, np.uint8)] * 3)
    (tmp_path / "rois.json").write_text('[{"name": "a", "x": 0, "y": 0, "width": 4, "height": 4}]')
    out = tmp_path / "m"
    rc, _, err = run_cli(["measure", str(video), "--rois", str(tmp_path / "rois.json"), "-o",
                       str(out), "--channel", "Q"])  # fmt: skip
    assert rc == 2 and "channel 'Q' is invalid" in err and "'R'" in err
    assert not out.exists()


# -- errors ----------------------------------------------------------------------------------


def _error_cases(root: Path, rendered: Path) -> dict[str, tuple[list[str], str]]:
    (root / "outside.json").write_text(
        '[{"name": "ok", "x": 0, "y": 0, "width": 4, "height": 4},'
        ' {"name": "big", "x": 60, "y": 0, "width": 10, "height": 4}]'
    )
    (root / "garbage.mp4").write_bytes(b"this is not a video")
    (root / "notjson.json").write_text("[{")
    rois = str(rendered / "rois.json")
    return {
        "missing ROI file": (
            [str(rendered / "frames"), "--rois", str(root / "nope.json")],
            re.escape(f"{root / 'nope.json'}: ROI file not found"),
        ),
        "ROI file not JSON": ([str(rendered), "--rois", str(root / "notjson.json")],
                              r"notjson\.json:1: not valid JSON"),
        "no ROI file": ([str(rendered / "frames")], r"no ROI file: pass --rois"),
        "ROI outside the frame": (
            [str(rendered), "--rois", str(root / "outside.json")],
            r"ROI 'big' \(x 60, y 0, width 10, height 4\) leaves the 64x48 frame",
        ),
        "unreadable video": ([str(root / "garbage.mp4"), "--rois", rois],
                             r"garbage\.mp4: cannot open as a video"),
        "missing input": ([str(root / "nothing"), "--rois", rois], r"nothing: no such file"),
        "start frame beyond the frames": (
            [str(rendered), "--start-frame", "40"],
            r"start-frame 40 needs more frames than the input holds \(40\)",
        ),
        "reference frames beyond the frames": (
            [str(rendered), "--reference-off-frames", "30:41"],
            r"reference-off-frames 30:41 needs more frames than the input holds \(40\)",
        ),
        "reference on frames beyond the frames": (
            [str(rendered), "--reference-on-frames", "38:45"],
            r"reference-on-frames 38:45 needs more frames than the input holds \(40\)",
        ),
        "unknown reference ROI": (
            [str(rendered), "--reference-on-roi", "zz"],
            r"reference-on-roi 'zz' names no ROI; ROIs: led, lamp, dc, background",
        ),
    }  # fmt: skip


CASES = [
    "missing ROI file", "ROI file not JSON", "no ROI file", "ROI outside the frame",
    "unreadable video", "missing input", "start frame beyond the frames",
    "reference frames beyond the frames", "reference on frames beyond the frames",
    "unknown reference ROI",
]  # fmt: skip


@pytest.mark.parametrize("case", CASES)
def test_measure_errors_exit_2_and_write_nothing(tmp_path, rendered, case):
    argv, pattern = _error_cases(tmp_path, rendered)[case]
    out = tmp_path / "out"
    rc, stdout, err = run_cli(["measure", *argv, "-o", str(out), "-q"])
    assert rc == 2 and stdout == ""
    assert err.startswith("flickervideo: error: ") and err.count("\n") == 1
    assert re.search(pattern, err), err
    assert not out.exists()
    assert _hidden(tmp_path) == []


def test_measure_refuses_a_folder_of_other_files(tmp_path, rendered):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    rc, _, err = run_cli(["measure", str(rendered), "-o", str(out), "-q"])
    assert rc == 2 and "folder holds other files (no metrics.json" in err
    assert [p.name for p in out.iterdir()] == ["keep.txt"]
    rc, _, _ = run_cli(["measure", str(rendered), "-o", str(out), "-q", "--overwrite"])
    assert rc == 0 and (out / "metrics.json").is_file() and not (out / "keep.txt").exists()
