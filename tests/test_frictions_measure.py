"""``measure`` on display-encoded video, display white, readable figures, and small truths.

Where the expected values come from:

- **exact ROI series**: ``groundtruth.csv`` of a render is the exact ROI mean per frame (float64,
  from the row integrals and coverage weights, no image involved); divided by the display white
  that ``run.json`` records (``outputs["video.mp4"]["display_white_au"]``) it is the linear
  signal relative to white that a decoded video should give;
- **the 8-bit tolerance**: the project's MP4 codes go through three roundings: the display
  mapping rounds OETF(x) to an 8-bit code (+-0.5 code), the writer's conversion to limited-range
  Y' (16 + 219 g / 255) rounds to a 219th of the range (+-0.5 x 255 / 219 = +-0.58 code), and
  the reader's Y' -> RGB conversion rounds to 8 bits again (+-0.5 code): every pixel's code is
  within C8 = 1.6 codes of the exact code (1.58 rounded up). H.264 at the project's crf 18 adds
  no error beyond that on these scenes (measured on the ROI means: at most 1.42 codes, traffic
  light and default chart). On the linear 16-bit MKV the one rounding is +-0.5 code of 65535;
- **from codes to metrics**: a code error c at linear level x (relative to white) moves the
  decoded pixel by at most up(x) = eotf(oetf(x) + c / 255) - x upwards and down(x) = x -
  eotf(oetf(x) - c / 255) downwards (sRGB by IEC 61966-2-1, written out here, neither
  colour-science nor the package); both are concave in x above the sRGB curve's linear toe, so
  the bound at an ROI's mean level bounds the error of its mean (Jensen). FMI, FDI and MMP are
  then bounded by interval arithmetic on the exact series (``_intervals``); FDI and MMP are
  counts of frames, which can change only for frames whose bound straddles a threshold;
- **the codes' metrics**: the MP4 decoded independently with OpenCV (``cv2.VideoCapture``), the
  ROI means of its BT.601 luma, FMI by hand: ``measure --linearize none`` must give those
  (within 1 code: test_measure.py measured both decoders equal);
- **the brief's numbers**: on ``scenes/traffic_light.yaml`` the red lamp has FMI 0.977 on the
  linear signal (its exact series) and 0.817 on the sRGB codes; on the default chart FDI is 1 on
  the 10 %-duty patches of 180 Hz and above (their Weber contrast, (0.25 + 0.05) / 0.25 - 1 =
  0.2 at the time average, is above the threshold 0.1) and about 0 on codes, where their mean
  is within the threshold of the off stretch's: a number, since each lamp has an off state
  (its PWM's off level, the off stretch) that the run.json beside the video records, so the
  off stretch is an off level for it (``metrics.off_level_cases``);
- **Sprague interpolation**: the quintic of Sprague (1880) with the coefficients CIE 167:2005
  tabulates (also in Westland, Ripamonti and Cheung, *Computational Colour Science using
  MATLAB*, 2nd ed., 2012, section 3.4), evaluated here by hand between tabulated nodes.
"""

from __future__ import annotations

import json
import re
import shutil
from importlib import resources
from pathlib import Path

import av
import cv2
import numpy as np
import pytest
import yaml
from _cli import run_cli
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.lines import Line2D

from flickervideo.errors import ParameterError
from flickervideo.measure import MeasureOptions, MeasureResult, measure, open_measurement
from flickervideo.measure.overlay import FONT_FRACTION, MIN_FONT_PX, rois_figure
from flickervideo.measure.plots import MAX_PANELS, metrics_figure, timeseries_figure
from flickervideo.metrics.roi import ROI, ROISeries
from flickervideo.render import render
from flickervideo.scene import load_scene, scene_from_dict
from flickervideo.spectral import WAVELENGTHS_NM, quantum_efficiency, spectrum

SCENES = Path(str(resources.files("flickervideo") / "scenes"))
C8 = 1.6  # codes: the rounding chain of the MP4 (module docstring)
C16 = 0.5  # codes of 65535: the lossless MKV's one rounding


# -- sRGB by IEC 61966-2-1:1999, clause 5, written out ----------------------------------------


def _oetf(x):
    x = np.asarray(x, dtype=np.float64)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(np.maximum(x, 0), 1 / 2.4) - 0.055)


def _eotf(v):
    v = np.clip(np.asarray(v, dtype=np.float64), 0.0, 1.0)
    return np.where(v <= 0.04045, v / 12.92, np.power((v + 0.055) / 1.055, 2.4))


def _srgb_bounds(x, c=C8):
    """(lower, upper) of a decoded 8-bit sRGB ROI mean whose exact level is x (of white)."""
    v = _oetf(x)
    return _eotf(v - c / 255), _eotf(v + c / 255)


def _linear_bounds(x, c=C16):
    return x - c / 65535, x + c / 65535


# -- metric intervals by hand (the P2020 definitions, eqs. 1-3 of the seed paper) ------------


def _fmi_interval(lo, hi):
    top_lo, top_hi, bot_lo, bot_hi = lo.max(), hi.max(), lo.min(), hi.min()
    return (top_lo - bot_hi) / (top_lo + bot_hi), (top_hi - bot_lo) / (top_hi + bot_lo)


def _fdi_interval(lo, hi, r_lo, r_hi, threshold):
    sure = np.mean(lo / r_hi - 1 >= threshold)
    possible = np.mean(hi / r_lo - 1 >= threshold)
    return sure, possible


def _mmp_interval(lo, hi, r_lo, r_hi, delta):
    sure = np.mean((hi <= (1 + delta) * r_lo) & (lo >= (1 - delta) * r_hi))
    possible = np.mean((lo <= (1 + delta) * r_hi) & (hi >= (1 - delta) * r_lo))
    return sure, possible


def _intervals(truth, white, opts, bounds):
    """Per ROI: FMI, FDI and MMP intervals a measurement with the given error bounds must hit."""
    x = truth / white
    lo, hi = bounds(x)
    s = opts.start_frame
    out = {}
    for j in range(x.shape[1]):
        res = {"fmi": _fmi_interval(lo[s:, j], hi[s:, j])}
        if opts.reference_off_frames:
            a, b = opts.reference_off_frames
            r_lo, r_hi = lo[a:b, j].mean(), hi[a:b, j].mean()
            res["fdi"] = _fdi_interval(lo[s:, j], hi[s:, j], r_lo, r_hi, opts.threshold)
            # FDI is undefined where the mean is within the threshold of X_ref,off: surely
            # (the highest mean against the lowest reference), possibly (the other way)
            thr = opts.threshold
            res["fdi_undefined"] = (
                (hi[s:, j].mean() - r_lo) / r_lo < thr,
                (lo[s:, j].mean() - r_hi) / r_hi < thr,
            )
        a, b = opts.reference_on_frames or (s, x.shape[0])  # default: the segment mean
        r_lo, r_hi = lo[a:b, j].mean(), hi[a:b, j].mean()
        res["mmp"] = _mmp_interval(lo[s:, j], hi[s:, j], r_lo, r_hi, opts.delta)
        out[j] = res
    return out


def _truth(folder: Path) -> np.ndarray:
    table = np.loadtxt(folder / "groundtruth.csv", delimiter=",", skiprows=1)
    return table[:, 1:]  # frame column dropped; ROI columns in rois.json order


def _white(folder: Path) -> float:
    return json.loads((folder / "run.json").read_text())["outputs"]["video.mp4"]["display_white_au"]


def _measure(folder: Path, video: str | None, linearize: str = "auto") -> MeasureResult:
    src, rois, opts = open_measurement(
        folder if video is None else folder / video, rois_path=folder / "rois.json",
        linearize=linearize,
    )  # fmt: skip
    return measure(src, rois, opts)


def _assert_within(result: MeasureResult, intervals: dict, eps: float = 1e-12) -> None:
    for j, entry in enumerate(result.rois):
        undefined = intervals[j].pop("fdi_undefined", (False, False))
        if "fdi" in intervals[j] and entry["fdi"] is None:  # only where the bounds allow it
            assert undefined[1], (entry["name"], "fdi undefined")
            intervals[j].pop("fdi", None)
        else:
            assert not undefined[0], (entry["name"], "fdi defined", entry["fdi"])
        for key, (lo, hi) in intervals[j].items():
            got = entry[key]
            assert lo - eps <= got <= hi + eps, (entry["name"], key, lo, got, hi)


# -- renders ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def traffic(tmp_path_factory):
    """The shipped traffic light, whole (180 frames), in EXR, MP4 and MKV."""
    out = tmp_path_factory.mktemp("traffic") / "render"
    render(load_scene(SCENES / "traffic_light.yaml"), out, formats=["exr", "mp4", "mkv"])
    return out


def _small_chart() -> dict:
    """The shipped chart at a quarter of its size (480x270), every level and schedule kept."""
    data = yaml.safe_load((SCENES / "p2020_chart.yaml").read_text())
    data["camera"].update(width=480, height=270)
    for light in data["lights"]:
        light["rect"] = [v / 4 for v in light["rect"]]
    return data


@pytest.fixture(scope="module")
def chart(tmp_path_factory):
    out = tmp_path_factory.mktemp("chart") / "render"
    scene = scene_from_dict(_small_chart(), base=SCENES, name="p2020_chart_small")
    render(scene, out, formats=["exr", "mp4", "mkv"])
    return out


# -- 6: measuring a display-encoded video -----------------------------------------------------


def test_the_mp4_is_tagged_srgb_with_bt709_primaries_and_matrix(traffic):
    """What the README must say: the transfer tag is sRGB (H.273 code 13), not BT.709 (1)."""
    with av.open(str(traffic / "video.mp4")) as c:
        ctx = c.streams.video[0].codec_context
        assert (ctx.color_trc, ctx.color_primaries, ctx.colorspace) == (13, 1, 1)
        assert ctx.color_range == 1  # MPEG, limited range
    with av.open(str(traffic / "video_lossless.mkv")) as c:
        assert c.streams.video[0].codec_context.color_trc == 2  # unspecified: run.json says


def test_traffic_light_mp4_linearized_gives_the_linear_metrics(traffic):
    truth = _truth(traffic)
    exr = _measure(traffic, None)
    red = exr.rois[0]
    assert red["name"] == "red" and red["fmi"] == pytest.approx(0.9772475, abs=1e-6)
    mp4 = _measure(traffic, "video.mp4")
    assert mp4.source["linearized"] == "srgb" and mp4.source["transfer_from"] == "tag"
    assert mp4.source["transfer_tag"] == "iec61966_2_1"
    _assert_within(mp4, _intervals(truth, _white(traffic), mp4.options, _srgb_bounds))
    for a, b in zip(exr.rois, mp4.rois, strict=True):  # and so near the EXR's numbers
        assert b["fmi"] == pytest.approx(a["fmi"], abs=0.01)
    assert mp4.notes[0].startswith("linearized: sRGB codes decoded to linear light")


def test_traffic_light_mp4_on_codes_gives_the_code_metrics_and_says_so(traffic):
    codes = _measure(traffic, "video.mp4", linearize="none")
    assert codes.source["linearized"] is None and codes.source["transfer"] == "srgb"
    assert codes.notes[0].startswith("display-encoded (sRGB): metrics on codes")
    # the codes' FMI by hand, from OpenCV's own decoding of the file
    cap = cv2.VideoCapture(str(traffic / "video.mp4"))
    means = []
    r = codes.series.rois[0]
    while True:
        ok, bgr = cap.read()
        if not ok:
            break
        means.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)[r.slices].mean())
    cap.release()
    m = np.array(means)
    by_hand = (m.max() - m.min()) / (m.max() + m.min())
    assert codes.rois[0]["fmi"] == pytest.approx(by_hand, abs=0.01)
    assert codes.rois[0]["fmi"] == pytest.approx(0.817, abs=0.005)  # the brief's number
    # far outside what the linear signal allows: a test of linearization that can fail
    lo, _ = _intervals(_truth(traffic), _white(traffic), codes.options, _srgb_bounds)[0]["fmi"]
    assert codes.rois[0]["fmi"] < lo - 0.1


def test_lossless_mkv_reproduces_the_ground_truth_as_linear_codes(traffic):
    mkv = _measure(traffic, "video_lossless.mkv")
    assert mkv.source["linearized"] is None
    assert (mkv.source["transfer"], mkv.source["transfer_from"]) == ("linear", "run.json")
    assert not any("transfer unknown" in n for n in mkv.notes)
    white = json.loads((traffic / "run.json").read_text())["outputs"]["video_lossless.mkv"]
    # the values are codes 0 .. 65535, the bounds relative to white: the metrics are ratios
    _assert_within(mkv, _intervals(_truth(traffic), white["white_au"], mkv.options, _linear_bounds))


def test_default_chart_fdi_on_10_percent_patches(chart):
    """The friction: FDI 1 on the linear signal, about 0 on sRGB codes, 1 again decoded.

    A quarter-size chart (its levels, schedules and measurement stretches kept) for speed; the
    full-size chart gave FDI 0 on the codes of all five fast 10 % patches and a changed FDI on
    all eight 10 % patches (measured), this one at most 0.05 on the fast ones: on codes their
    mean is within the threshold of the off stretch's, which stays their off level (each lamp
    has an off state, as the render's run.json says), so FDI is the number the codes give.
    """
    truth = _truth(chart)
    exr = _measure(chart, None)
    codes = _measure(chart, "video.mp4", linearize="none")
    mp4 = _measure(chart, "video.mp4")

    def hz(name: str) -> float:
        return float(name.split("_")[1].replace("hz", "").replace("p", "."))

    fast = [j for j, e in enumerate(exr.rois) if e["name"].endswith("_d10") and hz(e["name"]) > 180]
    assert len(fast) == 5  # 180.5, 301, 499, 1003, 1997 Hz
    bounds = _intervals(truth, _white(chart), mp4.options, _srgb_bounds)
    for j in fast:
        assert exr.rois[j]["fdi"] == 1.0 and bounds[j]["fdi"] == (1.0, 1.0)
        # the friction: on the codes the patch's mean is within 10 % of the off stretch's, and
        # few frames or none reach 10 % above it: FDI about 0, a number (not undefined)
        assert codes.rois[j]["fdi"] is not None and codes.rois[j]["fdi"] <= 0.05
        assert codes.rois[j]["fdi_note"] is None
        assert mp4.rois[j]["fdi"] == 1.0
    _assert_within(mp4, bounds)
    assert mp4.rois[0]["fdi"] == exr.rois[0]["fdi"]


def test_linearize_choices_and_the_curve_asked_for(traffic):
    src, rois, opts = open_measurement(traffic / "video.mp4", rois_path=traffic / "rois.json",
                                       linearize="gamma:2.2")  # fmt: skip
    res = measure(src, rois, opts)
    assert res.source["linearized"] == "gamma:2.2" and res.source["transfer_from"] == "--linearize"
    assert any("--linearize gamma:2.2 overrides the stream's transfer tag" in n for n in res.notes)
    # gamma 2.2 on codes: a pixel's value is (code / 255) ** 2.2, so the background's is known
    code = float(_measure(traffic, "video.mp4", linearize="none").rois[3]["mean"])
    assert res.rois[3]["mean"] == pytest.approx((code / 255) ** 2.2, rel=0.02)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("gamma", r"linearize 'gamma' is invalid, it must be one of \('auto', 'srgb', 'bt709', "
                  r"'none'\) or gamma:G \(G > 0\)"),
        ("gamma:0", r"linearize 'gamma:0': G of gamma:G must be a number > 0"),
        ("gamma:x", r"linearize 'gamma:x': G of gamma:G must be a number > 0"),
    ],
)  # fmt: skip
def test_bad_linearize_is_one_line_exit_2_nothing_written(traffic, tmp_path, value, message):
    out = tmp_path / "m"
    argv = [str(traffic / "video.mp4"), "--rois", str(traffic / "rois.json"), "-o", str(out)]
    rc, stdout, err = run_cli(["measure", *argv, "--linearize", value])
    assert rc == 2 and stdout == "" and err.count("\n") == 1
    assert err.startswith("flickervideo: error: ")
    assert re.search(message, err), err
    assert not out.exists()


def test_a_curve_is_refused_for_float_frames(traffic, tmp_path):
    out = tmp_path / "m"
    rc, _, err = run_cli(["measure", str(traffic), "--linearize", "srgb", "-o", str(out)])
    assert rc == 2 and "it holds float frames, not codes" in err
    assert not (tmp_path / "m").exists()


def test_untagged_codes_are_measured_as_they_are_with_a_note(tmp_path):
    seq = tmp_path / "seq"
    seq.mkdir()
    for k in range(3):
        cv2.imwrite(str(seq / f"f{k}.png"), np.full((8, 8), 60 + 40 * k, np.uint8))
    src = open_measurement(seq, rois_path=_rois(tmp_path, 8, 8))[0]
    assert src.curve is None and src.transfer is None
    assert src.notes[0].startswith("transfer unknown (no transfer tag read from the input)")
    np.testing.assert_array_equal(src.frame(1), 100.0)


def _rois(root: Path, w: int, h: int) -> Path:
    path = root / "rois.json"
    path.write_text(json.dumps([{"name": "all", "x": 0, "y": 0, "width": w, "height": h}]))
    return path


def test_metrics_json_is_strict_and_records_the_values(traffic, tmp_path):
    rc, _, err = run_cli(["measure", str(traffic / "video.mp4"), "--rois",
                          str(traffic / "rois.json"), "-o", str(tmp_path / "m"), "-q"])  # fmt: skip
    assert rc == 0, err

    def refuse(name):
        raise AssertionError(f"not RFC 8259: {name}")

    record = json.loads((tmp_path / "m" / "metrics.json").read_text(), parse_constant=refuse)
    assert record["linearized"] == "srgb" and record["transfer_tag"] == "iec61966_2_1"
    # the render's notes first (the lamps' stretches cross their schedules' segments), then
    # what measure did to the values
    render_notes = [n for n in record["notes"] if n.startswith("render: ")]
    assert record["notes"][: len(render_notes)] == render_notes and len(render_notes) == 3
    assert record["notes"][len(render_notes)].startswith("linearized: sRGB")


# -- 7: display white ---------------------------------------------------------------------------


def test_code_max_of_a_renders_own_video_is_not_saturation(traffic):
    for video, top in (("video.mp4", 255.0), ("video_lossless.mkv", 65535.0)):
        codes = _measure(traffic, video, linearize="none")
        red = codes.series.maximum[:, 0]
        assert red.max() == top  # the red lamp reaches the code maximum ...
        assert all(e["saturated"] is False for e in codes.rois)  # ... which is not clipping
        assert codes.source["saturation_level"] is None
        note = f"not saturated: code {top:.0f} is not clipping"
        assert any(n.startswith(note) for n in codes.notes)


def test_a_copy_without_its_record_and_an_explicit_white_are_flagged(traffic, tmp_path):
    shutil.copy(traffic / "video.mp4", tmp_path / "copy.mp4")
    copy = measure(*open_measurement(tmp_path / "copy.mp4", rois_path=traffic / "rois.json")[:2],
                   MeasureOptions())  # fmt: skip
    assert copy.rois[0]["saturated"] is True  # code 255 may be clipping: nothing says otherwise
    data = yaml.safe_load((SCENES / "traffic_light.yaml").read_text())
    data["camera"]["frames"] = 40
    data["output"] = {"display": {"white": 2.0}}  # below the red lamp's 4 au: it clips
    out = tmp_path / "white2"
    render(scene_from_dict(data, base=SCENES, name="white2"), out, formats=["mp4"])
    clipped = _measure(out, "video.mp4")
    assert clipped.rois[0]["saturated"] is True and clipped.source["saturation_level"] == 1.0
    assert not any(n.startswith("not saturated") for n in clipped.notes)


# -- 8: figures ---------------------------------------------------------------------------------


def _label_boxes(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()  # lays out the labels' box patches
    renderer = canvas.get_renderer()
    ax = fig.axes[0]
    boxes = []
    for t in ax.texts:
        e = t.get_bbox_patch().get_window_extent(renderer)
        boxes.append((e.x0, e.y0, e.x1, e.y1, t.get_window_extent(renderer).height))
    return boxes, renderer


def _overlaps(a, b):
    return min(a[2], b[2]) - max(a[0], b[0]) > 1e-6 and min(a[3], b[3]) - max(a[1], b[1]) > 1e-6


@pytest.mark.parametrize("scene", ["p2020_chart", "traffic_light"])
def test_roi_labels_do_not_collide_and_are_legible(scene):
    sc = load_scene(SCENES / f"{scene}.yaml")
    fig = rois_figure(np.zeros((sc.camera.height, sc.camera.width)), sc.rois)
    width, height = fig.bbox.width, fig.bbox.height
    assert max(width, height) >= 1280 and width % sc.camera.width == 0
    scale = width / sc.camera.width
    boxes, _ = _label_boxes(fig)
    assert len(boxes) == len(sc.rois)
    for i, a in enumerate(boxes):
        assert a[4] >= MIN_FONT_PX * 0.99 and a[4] >= max(width, height) / FONT_FRACTION * 0.9
        assert a[0] >= 0 and a[1] >= 0 and a[2] <= width and a[3] <= height  # inside the picture
        for b in boxes[i + 1 :]:
            assert not _overlaps(a, b), (sc.rois[i].name, a, b)
        for j, r in enumerate(sc.rois):  # display coordinates: y upwards from the bottom
            rect = (r.x * scale, height - (r.y + r.height) * scale, (r.x + r.width) * scale,
                    height - r.y * scale)  # fmt: skip
            assert j == i or not _overlaps(a, rect), (sc.rois[i].name, r.name)


def test_small_frames_are_enlarged_so_labels_are_not_8_px(tmp_path):
    rois = [ROI(name="led", x=4, y=4, width=24, height=24),
            ROI(name="background", x=36, y=30, width=20, height=12)]  # fmt: skip
    fig = rois_figure(np.ones((48, 64)), rois)
    assert (fig.bbox.width, fig.bbox.height) == (64 * 20, 48 * 20)
    boxes, _ = _label_boxes(fig)
    assert min(b[4] for b in boxes) >= MIN_FONT_PX * 0.99


def _result(names, fmi, fdi, mmp, n_frames=20, off=(0, 5)):
    rois = tuple(ROI(name=n, x=0, y=0, width=2, height=2) for n in names)
    rng = np.random.default_rng(0)
    mean = rng.uniform(1, 2, (n_frames, len(names)))
    series = ROISeries(rois, mean, mean)
    entries = [{"name": n, "fmi": a, "fdi": b, "mmp": c}
               for n, a, b, c in zip(names, fmi, fdi, mmp, strict=True)]  # fmt: skip
    source = {"input": "x", "channel": "Y", "x_ref_off": "frames 0..4" if off else None,
              "x_ref_on": "segment mean", "transfer": "linear", "linearized": None}  # fmt: skip
    opts = MeasureOptions(reference_off_frames=off, start_frame=5)
    return MeasureResult(source, opts, series, entries, [])


def test_metrics_figure_without_fdi_has_no_fdi_artists():
    res = _result(["a", "b"], [0.5, 0.2], [None, None], [1.0, 0.5], off=None)
    fig = metrics_figure(res)
    assert [ax.get_gid() for ax in fig.axes] == ["fmi", "mmp"]
    assert all(ax.get_title() != "FDI" for ax in fig.axes)
    assert "FDI: not computed" in fig.get_suptitle()
    with_fdi = metrics_figure(_result(["a", "b"], [0.5, 0.2], [1.0, 0.0], [1.0, 0.5]))
    assert [ax.get_gid() for ax in with_fdi.axes] == ["fmi", "fdi", "mmp"]


def test_metrics_figure_marks_clipped_and_undefined_values():
    res = _result(["neg", "ok", "nan"], [1.37, 0.4, float("nan")], [1, 1, 1], [0.5, 0.5, 0.5])
    fig = metrics_figure(res)
    fmi = fig.axes[0]
    assert max(p.get_width() for p in fmi.patches) == 1.0  # drawn to the edge ...
    marks = [a for a in fmi.get_children() if getattr(a, "get_gid", lambda: None)() == "clipped"]
    assert any(isinstance(a, Line2D) and a.get_xdata()[0] == 1.0 for a in marks)  # ... marked
    assert any(getattr(a, "get_text", lambda: "")() == "1.37" for a in marks)  # ... with its value
    assert [t.get_text() for t in fmi.texts if t.get_gid() == "nan"] == ["n/a"]
    assert fmi.get_xlim()[1] > 1.0  # room for the marks
    clean = metrics_figure(_result(["ok"], [0.4], [1], [0.5]))
    assert not [a for a in clean.axes[0].get_children()
                if getattr(a, "get_gid", lambda: None)() == "clipped"]  # fmt: skip


def test_timeseries_are_small_multiples_one_series_each():
    names = [f"led_{i}" for i in range(43)]
    res = _result(names, [0.1] * 43, [1] * 43, [1] * 43)
    fig = timeseries_figure(res)
    shown = [ax for ax in fig.axes if ax.get_visible()]
    assert len(shown) == 43 and [ax.get_title() for ax in shown] == names
    for ax in shown:
        data = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 20]
        assert len(data) == 1  # one series per panel: no colour to tell apart
    assert "first" not in fig.get_suptitle()
    many = timeseries_figure(_result([f"r{i}" for i in range(60)], [0] * 60, [1] * 60, [1] * 60))
    assert sum(ax.get_visible() for ax in many.axes) == MAX_PANELS
    assert f"first {MAX_PANELS} of 60 series; all in timeseries.csv" in many.get_suptitle()


# -- 10: small truths ---------------------------------------------------------------------------


def test_csv_curves_of_three_rows_are_read(tmp_path):
    (tmp_path / "qe.csv").write_text("wavelength_nm,qe\n400,0.2\n550,0.6\n700,0.2\n")
    qe = quantum_efficiency({"csv": "qe.csv"}, base=tmp_path)
    assert qe[WAVELENGTHS_NM == 550][0] == 0.6
    assert qe[WAVELENGTHS_NM == 475][0] == pytest.approx(0.4)  # linear between the rows
    (tmp_path / "two.csv").write_text("400,0.2\n700,0.2\n")
    with pytest.raises(ParameterError, match=r"two\.csv: needs at least 3 samples, got 2$"):
        quantum_efficiency({"csv": "two.csv"}, base=tmp_path)


def _sprague(x: float, wl: np.ndarray, p: np.ndarray) -> float:
    """Sprague (1880) between nodes i and i+1 from the six nodes i-2 .. i+3 (CIE 167:2005)."""
    h = wl[1] - wl[0]
    i = int((x - wl[0]) // h)
    t = (x - wl[i]) / h
    m2, m1, p0, p1, p2, p3 = p[i - 2 : i + 4]
    a = (
        p0,
        (2 * m2 - 16 * m1 + 16 * p1 - 2 * p2) / 24,
        (-m2 + 16 * m1 - 30 * p0 + 16 * p1 - p2) / 24,
        (-9 * m2 + 39 * m1 - 70 * p0 + 66 * p1 - 33 * p2 + 7 * p3) / 24,
        (13 * m2 - 64 * m1 + 126 * p0 - 124 * p1 + 61 * p2 - 12 * p3) / 24,
        (-5 * m2 + 25 * m1 - 50 * p0 + 50 * p1 - 25 * p2 + 5 * p3) / 24,
    )
    return float(sum(c * t**k for k, c in enumerate(a)))


@pytest.mark.parametrize("name", ["D65", "A", "LED-B3", "FL2"])
def test_named_spds_are_sprague_interpolated_between_nodes(name):
    import colour

    sd = colour.SDS_ILLUMINANTS[name]
    wl, p = sd.wavelengths, sd.values
    got = spectrum(name)
    anchor = 560.0  # a node: spectrum() is scaled to a maximum of 1
    scale = got[WAVELENGTHS_NM == anchor][0] / sd[anchor]
    worst_linear = 0.0
    for x in (452.0, 453.0, 601.0, 604.0, 707.0):
        want = _sprague(x, wl, p) * scale
        assert got[WAVELENGTHS_NM == x][0] == pytest.approx(want, rel=1e-9), x
        worst_linear = max(worst_linear, abs(np.interp(x, wl, p) * scale - want) / want)
    assert worst_linear > 1e-6  # far beyond rel=1e-9: linear interpolation fails this test


def test_console_names_the_references(traffic, tmp_path):
    refs = ["--reference-off-frames", "0:10", "--reference-on-roi", "background"]
    rc, stdout, _ = run_cli(["measure", str(traffic), "-o", str(tmp_path / "a"), "-q", *refs])
    assert rc == 0
    assert "FDI: X_ref,off = mean of each ROI over frames 0..9" in stdout
    assert "MMP: X_ref,on = mean of ROI 'background'" in stdout
    rc, stdout, _ = run_cli(["measure", str(traffic), "-o", str(tmp_path / "b"), "-q"])
    assert "FDI: not computed (no off reference)" in stdout
    assert "MMP: X_ref,on = segment mean" in stdout


def test_duty_cycles_given_as_percentages_get_the_fractions_suggested(tmp_path):
    out = tmp_path / "study"
    rc, stdout, err = run_cli(["study", "p2020", "--duty-cycles", "10,50", "-o", str(out)])
    assert rc == 2 and stdout == "" and err.count("\n") == 1
    assert err.endswith("duty cycles are fractions: for 10 %, 50 % give 0.1,0.5\n"), err
    assert not out.exists()
    rc, _, err = run_cli(["study", "p2020", "--duty-cycles", "0.1,1.5", "-o", str(out)])
    assert rc == 2 and "fractions" not in err  # a mistake, not percentages: no hint


def test_a_single_plane_input_names_its_one_plane(traffic, tmp_path):
    mkv, rois = str(traffic / "video_lossless.mkv"), str(traffic / "rois.json")
    rc, _, err = run_cli(["measure", mkv, "--rois", rois, "--channel", "G", "-o", str(tmp_path)])
    assert rc == 2 and "('Y')" not in err
    assert "the input has one plane, 'Y', so the channel must be 'Y'" in err
