"""The image-level renderer (flickervideo.render) and the files it writes.

Where the expected values come from:

- pixel values: ``docs/design.md``, "Rolling-shutter windows" and ``docs/design.md``,
  "Conventions" (signal units): row r of frame k is exposed over [start + k / fps + r * line_time,
  ... + exposure] and a pixel wholly inside a light holds 1000 x the integral of the light over that
  window (level x ms). The window is computed here from that formula, and the integral twice: by the
  light's own ``integral`` (for every row) and independently by ``scipy.integrate.quad`` of the
  reference waveforms of ``tests/_reference_waveforms.py`` (written from ``docs/design.md``, "Light
  models", not calling the package), between their kinks, for a few pixels. Pixels are float32,
  so the tolerance is float32 rounding, rtol = 2**-23 (two half-ulps);
- coverage and painter's order: a pixel's weight is the area of the shape inside it (worked out
  by hand for axis-aligned rects, pixel (r, c) = [c, c + 1) x [r, r + 1)); later shapes cover
  earlier ones with the "over" operator (``flickervideo.coverage`` docstring), the background
  gets the rest;
- blur: a normalised point-spread function moves light between pixels but keeps its total
  (the weights stay a partition of unity); with a global shutter and steady lights every row has
  the same integral, so the sum over the frame is kept;
- output files are read back with readers other than the package's own: ``OpenEXR.File``
  (EXR), ``cv2.VideoCapture`` and PyAV stream info (MP4), PyAV decoding (MKV); the display
  mapping is ``flickervideo.display.to_display`` with the white recorded in run.json (its
  formula is checked by hand in tests/test_display.py);
- H.264 tolerance: 3 code values, as in tests/test_io_video.py: limited-range luma
  Y' = round(16 + 219 g / 255) decoded back can be off by 1, libx264's quantisation of a flat
  region adds at most 2 more at crf 18 (measured: at most 1 here); inside the PWM patch, whose
  rows differ, the same 3 codes bound the mean error over the patch (measured: about 1.5);
- ground truth: ``light_long_run_mean_au`` is exposure x each source's time average
  (render.roi_ground_truth), ``mean_au`` the exact series' mean over the measured frames;
  when the frame windows tile a whole number of light periods the frame average of the exact
  series equals it (exposure = frame period, 10 frames of 1/30 s = 15 periods of 45 Hz).
"""

from __future__ import annotations

import csv
import json
import math
from fractions import Fraction

import av
import cv2
import numpy as np
import OpenEXR
import pytest
from _reference_waveforms import quad_integral, reference

from flickervideo import __version__
from flickervideo.io.rois import read_rois
from flickervideo.isp import to_display
from flickervideo.render import iter_frames, plan_render, render, roi_ground_truth, row_integrals
from flickervideo.scene import scene_from_dict

F32 = 2.0**-23  # float32 rounding, two half-ulps
H264_TOLERANCE = 3
W, H = 64, 48


def _scene(lights=(), *, camera=None, background=None, optics=None, output=None, rois=None,
           measure=None, base="."):  # fmt: skip
    cam = {"width": W, "height": H, "fps": 30, "frames": 6, "exposure_ms": 4,
           "line_time_us": 150, "start_ms": 2.5}  # fmt: skip
    cam = {k: v for k, v in {**cam, **(camera or {})}.items() if v is not None}  # None: derive
    d = {"camera": cam, "lights": list(lights)}
    d["background"] = {"level": 0.0} if background is None else background
    for key, value in (("optics", optics), ("output", output), ("rois", rois),
                       ("measure", measure)):  # fmt: skip
        if value is not None:
            d[key] = value
    return scene_from_dict(d, base=base, name="t")


def _light(name, rect, source):
    return {"name": name, "rect": rect, "source": source}


def _frames(scene):
    return [(f.k, f.channels["Y"]) for f in iter_frames(plan_render(scene))]


def _window(scene, k, r):
    c = scene.camera
    t0 = c.start_ms / 1000 + k / c.fps + r * c.line_time_us * 1e-6
    return t0, t0 + c.exposure_ms / 1000


SOURCES = {
    "pwm_rc": {"kind": "pwm", "frequency_hz": 123.0, "duty_cycle": 0.3, "edge": "rc",
               "hlc": 0.01, "offset": 0.2, "contrast": 1.0, "phase_deg": 40.0},
    "pwm_linear": {"kind": "pwm", "frequency_hz": 301.0, "duty_cycle": 0.4, "edge": "linear",
                   "hlc": 0.05, "offset": 0.1, "contrast": 2.0, "phase_deg": 0.0},
    "ac_leading": {"kind": "ac", "mains_hz": 50.0, "rectification": "full",
                   "dimming": "leading", "dimming_cycle": 0.3, "offset": 0.1, "contrast": 2.0,
                   "phase_deg": 10.0},
    "schedule": {"kind": "schedule", "change_times_s": [0.08],
                 "lights": [{"kind": "constant", "level": 0.5},
                            {"kind": "pwm", "frequency_hz": 89.0, "duty_cycle": 0.5,
                             "offset": 0.25, "contrast": 0.5}]},
    "blink": {"kind": "blink", "frequency_hz": 7.0, "duty_cycle": 0.5,
              "carrier": {"kind": "ac", "mains_hz": 60.0, "rectification": "half",
                          "offset": 0.3, "contrast": 1.0}},
}  # fmt: skip


# -- exactness -----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(SOURCES))
def test_pixels_inside_a_light_equal_the_exact_row_integral(name):
    spec = SOURCES[name]
    s = _scene([_light("a", [8, 4, 40, 36], spec)])
    light = s.lights[0].source
    for k, frame in _frames(s):
        inside = frame[4:40, 8:48]
        # every column of a row is the same (the integral depends on the row, not the column)
        assert np.all(inside == inside[:, :1])
        rows = np.arange(4, 40)
        t0, t1 = _window(s, k, rows)
        want = 1000.0 * light.integral(t0, t1)
        np.testing.assert_allclose(inside[:, 0], want, rtol=F32, atol=0)
        # outside the light: the background, level 0
        assert not np.any(frame[:4]) and not np.any(frame[40:])
        assert not np.any(frame[:, :8]) and not np.any(frame[:, 48:])


@pytest.mark.parametrize("name", list(SOURCES))
def test_pixels_against_an_independent_quadrature(name):
    spec = SOURCES[name]
    ref = reference(spec)
    s = _scene([_light("a", [8, 4, 40, 36], spec)])
    frames = dict(_frames(s))
    for k, r, c in ((0, 4, 8), (1, 20, 30), (3, 39, 47), (5, 11, 15)):
        t0, t1 = _window(s, k, r)
        value, err = quad_integral(ref, t0, t1)
        assert frames[k][r, c] == pytest.approx(1000 * value, rel=F32, abs=1000 * err + 1e-12)


def test_rolling_shutter_rows_differ_and_global_shutter_rows_agree():
    spec = SOURCES["pwm_rc"]
    rolling = dict(_frames(_scene([_light("a", [8, 4, 40, 36], spec)])))
    glob = _scene([_light("a", [8, 4, 40, 36], spec)], camera={"line_time_us": 0})
    for k, frame in _frames(glob):
        inside = frame[4:40, 8:48]
        assert np.all(inside == inside[0, 0])
        t0, t1 = _window(glob, k, 0)
        assert inside[0, 0] == pytest.approx(1000 * glob.lights[0].source.integral(t0, t1),
                                             rel=F32)  # fmt: skip
        # with 150 us between rows a 123 Hz PWM makes the rows of the rolling shutter differ
        assert np.ptp(rolling[k][4:40, 8]) > 0.01


def test_steady_background_is_level_times_exposure():
    s = _scene(background={"level": 0.3})
    for _, frame in _frames(s):
        np.testing.assert_allclose(frame, 0.3 * 4.0, rtol=F32)  # level x 4 ms


def test_flickering_background_follows_its_source():
    src = {"kind": "ac", "mains_hz": 50.0, "rectification": "full", "offset": 0.05,
           "contrast": 1.0}  # fmt: skip
    s = _scene(background={"level": 0.5, "source": src})
    ref = reference(src)
    for k, frame in _frames(s):
        assert np.all(frame == frame[:, :1])
        for r in (0, 17, 47):
            t0, t1 = _window(s, k, r)
            value, err = quad_integral(ref, t0, t1)
            assert frame[r, 5] == pytest.approx(0.5 * 1000 * value, rel=F32, abs=1e-12 + err)


def test_background_image_scales_the_background(tmp_path):
    codes = np.tile(np.arange(0, 256, 4, dtype=np.uint8), (H, 1))  # 64 columns of codes
    assert cv2.imwrite(str(tmp_path / "bg.png"), codes)
    s = _scene(background={"image": "bg.png", "level": 2.0}, base=tmp_path)
    v = codes.astype(np.float64) / 255
    linear = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)  # sRGB EOTF
    for _, frame in _frames(s):
        np.testing.assert_allclose(frame, linear * 2.0 * 4.0, rtol=2 * F32, atol=1e-12)


def test_fractional_edges_weigh_the_light_by_coverage_and_the_background_by_the_rest():
    spec = SOURCES["pwm_rc"]
    # x 8.25 .. 28.75, y 4.5 .. 14.5
    s = _scene([_light("a", [8.25, 4.5, 20.5, 10], spec)], background={"level": 0.2})
    light = s.lights[0].source
    bg = 0.2 * 4.0
    cases = {  # (row, col): coverage by hand
        (4, 8): 0.5 * 0.75,
        (4, 15): 0.5,
        (9, 8): 0.75,
        (9, 28): 0.75,
        (14, 28): 0.5 * 0.75,
        (9, 15): 1.0,
        (3, 15): 0.0,
        (9, 29): 0.0,
    }
    for k, frame in _frames(s):
        for (r, c), cov in cases.items():
            t0, t1 = _window(s, k, r)
            want = cov * 1000 * light.integral(t0, t1) + (1 - cov) * bg
            assert frame[r, c] == pytest.approx(want, rel=4 * F32), (k, r, c)


def test_painters_order_a_later_shape_hides_an_earlier_one():
    a = _light("a", [10, 10, 20, 20], {"kind": "constant", "level": 1.0})
    b = _light("b", [20, 20, 20, 20], {"kind": "constant", "level": 3.0})
    (_, ab), *_ = _frames(_scene([a, b]))
    (_, ba), *_ = _frames(_scene([b, a]))
    assert ab[15, 15] == pytest.approx(4.0) and ab[35, 35] == pytest.approx(12.0)
    assert ab[25, 25] == pytest.approx(12.0)  # b on top
    assert ba[25, 25] == pytest.approx(4.0)  # a on top
    # a later shape covering half a pixel: "over" gives it 0.5, the earlier one the other 0.5
    half = _light("h", [20.5, 20, 5, 5], {"kind": "constant", "level": 3.0})
    (_, fr), *_ = _frames(_scene([a, half]))
    assert fr[22, 20] == pytest.approx(0.5 * 12.0 + 0.5 * 4.0, rel=F32)


def test_a_wholly_hidden_light_is_dropped_from_the_plan():
    a = _light("a", [10, 10, 5, 5], {"kind": "constant", "level": 1.0})
    b = _light("b", [5, 5, 20, 20], {"kind": "constant", "level": 2.0})
    plan = plan_render(_scene([a, b]))
    assert plan.names == ("background", "b")


@pytest.mark.parametrize("sigma", [0.7, 1.5, 3.0])
def test_blur_keeps_the_total_of_an_isolated_patch(sigma):
    patch = _light("a", [20.3, 15.5, 10, 8], {"kind": "constant", "level": 2.0})
    sharp = _scene([patch], camera={"line_time_us": 0})
    blurred = _scene([patch], camera={"line_time_us": 0}, optics={"blur_sigma_px": sigma})
    (_, f0), *_ = _frames(sharp)
    (_, f1), *_ = _frames(blurred)
    total = 2.0 * 4.0 * 10 * 8  # level x exposure x area
    assert f0.sum(dtype=np.float64) == pytest.approx(total, rel=1e-6)
    assert f1.sum(dtype=np.float64) == pytest.approx(total, rel=1e-6)
    assert f1.max() <= f0.max() and np.count_nonzero(f1) > np.count_nonzero(f0)
    assert f1[15, 20] < f0[15, 20]  # a corner pixel of the patch loses light to its neighbours
    # the light stays centred where it was: its centroid does not move
    rr, cc = np.mgrid[0:H, 0:W] + 0.5
    for f in (f0, f1):
        w = f.astype(np.float64) / f.sum(dtype=np.float64)
        assert np.sum(w * cc) == pytest.approx(25.3, abs=1e-4)
        assert np.sum(w * rr) == pytest.approx(19.5, abs=1e-4)


def test_blur_keeps_the_partition_of_unity_with_a_background():
    patch = _light("a", [20, 16, 10, 8], {"kind": "constant", "level": 2.0})
    s = _scene([patch], camera={"line_time_us": 0}, optics={"blur_sigma_px": 2.0},
               background={"level": 0.25})  # fmt: skip
    (_, f), *_ = _frames(s)
    want = 2.0 * 4.0 * 80 + 0.25 * 4.0 * (W * H - 80)
    assert f.sum(dtype=np.float64) == pytest.approx(want, rel=1e-6)
    assert f[0, 0] == pytest.approx(1.0, rel=1e-6)  # far from the light: background only


def test_row_integrals_shape_and_order():
    s = _scene([_light("a", [8, 4, 40, 36], SOURCES["pwm_rc"]),
                _light("b", [50, 4, 10, 10], SOURCES["ac_leading"])],
               background={"level": 0.3})  # fmt: skip
    plan = plan_render(s)
    assert plan.names == ("background", "a", "b")
    h = row_integrals(plan, [0, 3, 5])
    assert h.shape == (3, 3, H)
    t0, t1 = _window(s, 3, np.arange(H))
    np.testing.assert_allclose(h[1, 1], 1000 * s.lights[0].source.integral(t0, t1), rtol=1e-14)
    np.testing.assert_allclose(h[0], 0.3 * 4.0, rtol=1e-12)


def test_any_frame_can_be_rendered_alone():
    s = _scene([_light("a", [8, 4, 40, 36], SOURCES["ac_leading"])], camera={"frames": 20})
    plan = plan_render(s)
    every = {f.k: f.channels["Y"] for f in iter_frames(plan)}
    for k in (0, 9, 17):
        (one,) = list(iter_frames(plan, [k]))
        k2, alone = one.k, one.channels["Y"]
        assert k2 == k
        np.testing.assert_array_equal(alone, every[k])


# -- a render with all three outputs --------------------------------------------------------------


def _output_scene(base="."):
    return _scene(
        [
            _light("dc", [4, 24, 20, 20], {"kind": "constant", "level": 0.6}),
            _light("pwm", [36, 6, 22, 34], {"kind": "pwm", "frequency_hz": 70.0,
                                            "duty_cycle": 0.3, "offset": 0.2,
                                            "contrast": 1.0}),
        ],
        camera={"frames": 12, "exposure_ms": 5, "line_time_us": None, "start_ms": 0},
        background={"level": 0.1},
        output={"formats": ["exr", "mp4", "mkv"]},
        base=base,
    )  # fmt: skip


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    scene = _output_scene()
    out = tmp_path_factory.mktemp("render") / "out"
    calls = []
    res = render(scene, out, progress=lambda: calls.append(1), command=["test"])
    frames = [f for _, f in _frames(scene)]
    return scene, res, out, frames, len(calls)


def test_render_result(rendered):
    _, res, out, _, calls = rendered
    assert res.folder == out and calls == 12
    assert res.files == ("frames/", "video.mp4", "video_lossless.mkv", "run.json", "rois.json",
                         "groundtruth.csv")  # fmt: skip
    assert sorted(p.name for p in out.iterdir()) == [
        "frames", "groundtruth.csv", "rois.json", "run.json", "video.mp4", "video_lossless.mkv",
    ]  # fmt: skip
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]
    assert res.roi_names == ("dc", "pwm", "background")
    assert res.roi_series.shape == (12, 3)


def test_exr_frames_read_back_with_openexr(rendered):
    scene, _, out, frames, _ = rendered
    files = sorted((out / "frames").iterdir())
    assert [f.name for f in files] == [f"{k:06d}.exr" for k in range(12)]
    for k, f in enumerate(files):
        # read everything inside the block: closing the file releases its header and pixels
        with OpenEXR.File(str(f), separate_channels=True) as exr:
            header = exr.header()
            channels = exr.channels()
            assert list(channels) == ["Y"]
            y = np.array(channels["Y"].pixels)
            attrs = {
                key: float(np.asarray(header[key]).ravel()[0])
                for key in ("flickervideo.exposure_ms", "flickervideo.line_time_us",
                            "flickervideo.frame_start_s")
            }  # fmt: skip
            assert header["flickervideo.frame"] == k
            assert header["flickervideo.version"] == __version__
            assert header["framesPerSecond"] == Fraction(30, 1)
            assert header["compression"] == OpenEXR.ZIP_COMPRESSION
        assert y.dtype == np.float32 and y.shape == (H, W)
        np.testing.assert_array_equal(y, frames[k])
        assert attrs["flickervideo.exposure_ms"] == 5.0
        assert attrs["flickervideo.line_time_us"] == scene.camera.line_time_us
        assert scene.camera.line_time_us == pytest.approx(1e6 / (30 * (48 + 45)))
        assert attrs["flickervideo.frame_start_s"] == pytest.approx(k / 30, abs=1e-15)


def test_mp4_read_back_with_opencv_and_pyav(rendered):
    _, _, out, frames, _ = rendered
    run = json.loads((out / "run.json").read_text())
    white = run["outputs"]["video.mp4"]["display_white_au"]
    assert white == pytest.approx(5.0 * 1.2)  # auto: exposure x the brightest level (0.2 + 1)
    with av.open(str(out / "video.mp4")) as c:
        st = c.streams.video[0]
        assert st.codec_context.name == "h264"
        assert st.codec_context.pix_fmt == "yuv420p"
        assert (st.width, st.height) == (W, H)
        assert st.average_rate == 30
        assert st.frames == 12
    cap = cv2.VideoCapture(str(out / "video.mp4"))
    try:
        assert cap.get(cv2.CAP_PROP_FRAME_WIDTH) == W and cap.get(cv2.CAP_PROP_FRAME_HEIGHT) == H
        assert cap.get(cv2.CAP_PROP_FPS) == pytest.approx(30)
        decoded = []
        while True:
            ok, bgr = cap.read()
            if not ok:
                break
            decoded.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY))
    finally:
        cap.release()
    assert len(decoded) == 12
    dc_code = int(to_display(0.6 * 5.0, white=white))  # sRGB of 3 au / 6 au: code 188
    bg_code = int(to_display(0.1 * 5.0, white=white))
    # sRGB OETF by hand: 255 (1.055 v^(1/2.4) - 0.055) = 187.52 for v = 1/2, 81.50 for v = 1/12
    assert (dc_code, bg_code) == (188, 82)
    for k, g in enumerate(decoded):
        g = g.astype(int)
        # interiors of flat regions, 2 px clear of edges (chroma and block boundaries)
        assert np.abs(g[26:42, 6:22] - dc_code).max() <= H264_TOLERANCE, k
        assert np.abs(g[2:20, 2:32] - bg_code).max() <= H264_TOLERANCE, k
        # the flickering patch varies from row to row, where libx264 errs more: on average over
        # the patch's rows the codes stay within the flat-region tolerance
        want = to_display(frames[k][8:38, 40:54], white=white).astype(int)
        assert np.abs(g[8:38, 40:54] - want).mean() <= H264_TOLERANCE, k


def test_mp4_is_tagged_with_the_scene_transfer(tmp_path):
    """The MP4's transfer characteristic is the curve its codes were made with (H.273: 1 =
    BT.709, 13 = IEC 61966-2-1 sRGB, 8 = linear), as flickervideo.io.video documents."""
    want = {"srgb": 13, "bt709": 1, "linear": 8}
    for transfer, code in want.items():
        s = _scene([_light("dc", [4, 24, 20, 20], {"kind": "constant", "level": 0.6})],
                   camera={"frames": 2},
                   output={"formats": ["mp4"], "display": {"transfer": transfer}})  # fmt: skip
        render(s, tmp_path / transfer)
        run = json.loads((tmp_path / transfer / "run.json").read_text())
        assert run["outputs"]["video.mp4"]["transfer"] == transfer
        with av.open(str(tmp_path / transfer / "video.mp4")) as c:
            trc = int(c.streams.video[0].codec_context.color_trc)
        assert trc == code, f"{transfer}: stream tagged {trc}, expected {code}"


def test_mkv_is_ffv1_16_bit_and_bit_exact(rendered):
    _, _, out, frames, _ = rendered
    run = json.loads((out / "run.json").read_text())
    info = run["outputs"]["video_lossless.mkv"]
    assert info["codec"] == "ffv1" and info["pix_fmt"] == "gray16le"
    white16 = info["white_au"]
    assert white16 == pytest.approx(6.0)  # lossless_white defaults to the display white
    got = []
    with av.open(str(out / "video_lossless.mkv")) as c:
        st = c.streams.video[0]
        assert st.codec_context.name == "ffv1"
        assert st.codec_context.pix_fmt == "gray16le"
        for vf in c.decode(st):
            got.append(vf.to_ndarray())
    assert len(got) == 12
    for k, g in enumerate(got):
        assert g.dtype == np.uint16 and g.shape == (H, W)
        np.testing.assert_array_equal(
            g, to_display(frames[k], white=white16, transfer="linear", bits=16)
        )
    # the DC patch by hand: round(65535 * 3 / 6) = 32768 (32767.5 rounds half to even)
    assert got[0][30, 10] == 32768


def test_run_json_records_scene_versions_seed_and_timing(rendered):
    scene, _, out, _, _ = rendered
    run = json.loads((out / "run.json").read_text())
    assert run["kind"] == "flickervideo render"
    assert run["scene"] == json.loads(json.dumps(scene.resolved))
    assert run["scene"]["camera"]["line_time_us"] == scene.camera.line_time_us
    assert run["seed"] == 0
    sw = run["software"]
    assert sw["flickervideo"] == __version__
    assert sw["numpy"] == np.__version__ and sw["av"] == av.__version__
    assert "OpenEXR" in sw and "python" in sw
    assert run["command"] == ["test"]
    t = run["timing"]
    assert (t["fps"], t["frames"], t["exposure_ms"]) == (30.0, 12, 5.0)
    assert t["line_time_us"] == scene.camera.line_time_us
    assert t["readout_ms"] == pytest.approx(47 * scene.camera.line_time_us / 1000)
    assert "row0_start_s" not in t  # a list as long as the video: the window formula says it
    assert t["start_ms"] == 0.0 and "k/fps" in t["window"]
    assert run["threads"] >= 1
    assert run["sources"] == ["background", "dc", "pwm"]
    assert run["outputs"]["formats"] == ["exr", "mp4", "mkv"]
    assert run["outputs"]["exr_compression"] == "zip"


def test_run_json_ground_truth(rendered):
    _, res, out, _, _ = rendered
    run = json.loads((out / "run.json").read_text())
    gt = {r["name"]: r for r in run["ground_truth"]["rois"]}
    assert list(gt) == ["dc", "pwm", "background"]
    # the light side: DC light exposure x level exactly; background 5 ms x 0.1; PWM
    # exposure x (offset + contrast x duty cycle) = 5 x (0.2 + 0.3)
    assert gt["dc"]["light_long_run_mean_au"] == 3.0
    assert gt["background"]["light_long_run_mean_au"] == 0.5
    assert gt["pwm"]["light_long_run_mean_au"] == pytest.approx(2.5, rel=1e-14)
    # the statistics: of the exact series over the measured frames (all 12 here)
    for j, name in enumerate(("dc", "pwm", "background")):
        x = res.roi_series[:, j]
        assert gt[name]["mean_au"] == pytest.approx(x.mean(), rel=1e-14)
    assert gt["dc"]["mean_au"] == pytest.approx(3.0, rel=1e-14)
    assert gt["pwm"]["light"] == "pwm" and gt["pwm"]["light_share"] == 1.0
    assert gt["pwm"]["fundamental_hz"] == 70.0
    assert gt["pwm"]["apparent_frequency_hz"] == pytest.approx(10.0)  # 70 - 2 x 30
    assert gt["dc"]["fundamental_hz"] is None
    x = res.roi_series[:, 1]
    assert gt["pwm"]["min_au"] == x.min() and gt["pwm"]["max_au"] == x.max()
    assert gt["pwm"]["fmi"] == pytest.approx((x.max() - x.min()) / (x.max() + x.min()))
    assert gt["dc"]["fmi"] == pytest.approx(0.0, abs=1e-15)
    assert gt["pwm"]["x_ref_on_kind"] == "segment_mean"
    assert gt["pwm"]["x_ref_on"] == pytest.approx(x.mean())


def test_groundtruth_csv_is_the_exact_roi_mean_of_the_frames(rendered):
    scene, res, out, frames, _ = rendered
    with open(out / "groundtruth.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["frame", "dc", "pwm", "background"]
    table = np.array([[float(v) for v in row] for row in rows[1:]])
    assert table.shape == (12, 4)
    np.testing.assert_array_equal(table[:, 0], np.arange(12))
    np.testing.assert_array_equal(table[:, 1:], res.roi_series)  # written with repr
    for j, roi in enumerate(scene.rois):
        measured = [f[roi.slices].mean(dtype=np.float64) for f in frames]
        np.testing.assert_allclose(measured, table[:, 1 + j], rtol=F32)
    np.testing.assert_allclose(table[:, 1], 3.0, rtol=1e-14)


def test_rois_json_is_readable_by_read_rois(rendered):
    scene, _, out, _, _ = rendered
    rois, defaults = read_rois(out / "rois.json")
    assert rois == scene.rois
    assert defaults == {"start_frame": 0, "threshold": 0.1, "delta": 0.1}


def test_mean_au_is_the_average_over_whole_light_periods(tmp_path):
    # exposure = frame period, so each row's windows tile time; 10 frames = 1/3 s = 15 periods
    # of 45 Hz, so the frame average of each row is exposure x the light's mean
    s = _scene(
        [_light("p", [8, 4, 40, 36], {"kind": "pwm", "frequency_hz": 45.0, "duty_cycle": 0.37,
                                      "edge": "rc", "hlc": 0.02, "offset": 0.1,
                                      "contrast": 0.9})],
        camera={"frames": 10, "exposure_ms": 1000 / 30, "line_time_us": None, "start_ms": 0},
        output={"formats": ["exr"]},
    )  # fmt: skip
    res = render(s, tmp_path / "out")
    run = json.loads((tmp_path / "out" / "run.json").read_text())
    gt = {r["name"]: r for r in run["ground_truth"]["rois"]}
    # by hand: 33.33 ms x (0.1 + 0.9 x 0.37); an RC filter keeps the drive's average
    assert gt["p"]["mean_au"] == pytest.approx(1000 / 30 * (0.1 + 0.9 * 0.37), rel=1e-12)
    assert gt["p"]["light_long_run_mean_au"] == pytest.approx(gt["p"]["mean_au"], rel=1e-12)
    with open(tmp_path / "out" / "groundtruth.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["frame", "p", "background"]
    series = np.array([float(r[1]) for r in rows[1:]])
    np.testing.assert_array_equal(series, res.roi_series[:, 0])
    assert series.mean() == pytest.approx(gt["p"]["mean_au"], rel=1e-12)
    assert np.ptp(series) > 1e-3  # the frames themselves do differ


def test_roi_ground_truth_weights_give_the_roi_mean():
    s = _scene([_light("a", [8.5, 4.25, 40, 36], SOURCES["ac_leading"])],
               rois=[{"name": "edge", "x": 6, "y": 2, "width": 10, "height": 8}],
               background={"level": 0.2})  # fmt: skip
    plan = plan_render(s)
    truth = roi_ground_truth(plan)["edge"]
    assert truth["area"] == 80
    for f in iter_frames(plan):
        frame, h = f.channels["Y"], f.row_integrals[0]
        exact = sum(float(h[src] @ w) for src, w in truth["weights"]) / 80
        assert frame[2:10, 6:16].mean(dtype=np.float64) == pytest.approx(exact, rel=4 * F32)
    share = truth["main_source_share"]
    # coverage of x 6..16, y 2..10 by x 8.5.., y 4.25..: 7.5 x 5.75 of 80 pixels
    assert share == pytest.approx(7.5 * 5.75 / 80, rel=1e-6)
    assert math.isfinite(truth["light_long_run_mean"])


def test_explicit_whites_and_exr_compression(tmp_path):
    s = _scene(
        [_light("dc", [4, 24, 20, 20], {"kind": "constant", "level": 0.6})],
        camera={"frames": 2, "exposure_ms": 5},
        background={"level": 0.1},
        output={
            "formats": ["exr", "mkv"],
            "compression": "piz",
            "display": {"white": 2.0},
            "lossless_white": 1.0,
        },
    )
    render(s, tmp_path / "out")
    run = json.loads((tmp_path / "out" / "run.json").read_text())
    assert run["outputs"]["video_lossless.mkv"]["white_au"] == 1.0
    assert run["outputs"]["exr_compression"] == "piz"
    with OpenEXR.File(str(tmp_path / "out" / "frames" / "000001.exr")) as exr:
        assert exr.header()["compression"] == OpenEXR.PIZ_COMPRESSION
    with av.open(str(tmp_path / "out" / "video_lossless.mkv")) as c:
        first = next(c.decode(video=0)).to_ndarray()
    # 3 au over a white of 1 au clips to 65535; the 0.5 au background is code 32768
    assert first[30, 10] == 65535
    assert first[2, 40] == 32768


def test_odd_frame_size_mp4_is_padded_and_mkv_is_not(tmp_path):
    s = _scene(
        [_light("dc", [4, 24, 20, 20], {"kind": "constant", "level": 0.6})],
        camera={"width": 63, "height": 47, "frames": 3, "exposure_ms": 5},
        background={"level": 0.1},
        output={"formats": ["mp4", "mkv"]},
    )
    render(s, tmp_path / "out")
    frames = [f for _, f in _frames(s)]
    white = json.loads((tmp_path / "out" / "run.json").read_text())["outputs"]["video.mp4"][
        "display_white_au"
    ]
    decoded = []
    cap = cv2.VideoCapture(str(tmp_path / "out" / "video.mp4"))
    try:
        while True:
            ok, bgr = cap.read()
            if not ok:
                break
            decoded.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY).astype(int))
    finally:
        cap.release()
    assert len(decoded) == 3 and decoded[0].shape == (48, 64)  # padded to even sizes
    for g, f in zip(decoded, frames, strict=True):
        want = to_display(f, white=white).astype(int)
        assert np.abs(g[26:42, 6:22] - want[26:42, 6:22]).max() <= H264_TOLERANCE
        # the padding repeats the last row and column
        assert np.abs(g[47, 30:50] - want[46, 30:50]).max() <= H264_TOLERANCE
    with av.open(str(tmp_path / "out" / "video_lossless.mkv")) as c:
        lossless = [vf.to_ndarray() for vf in c.decode(video=0)]
    assert [a.shape for a in lossless] == [(47, 63)] * 3
    for a, f in zip(lossless, frames, strict=True):
        np.testing.assert_array_equal(a, to_display(f, white=white, transfer="linear", bits=16))
