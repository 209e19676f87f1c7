"""Loading scene files: YAML errors, schema and meaning errors, files a scene names, defaults.

Where the expected values come from:

- line numbers: the line of the offending key in the text written by the test, found with
  :func:`_line` (the 1-based index of the line that holds the key), so the expectation is "the
  line where the key is written", not whatever the loader happens to report; YAML columns are
  1-based as editors show them (a tab at the start of line 2 is line 2, column 1);
- messages: the forms documented in ``flickervideo.scene.load`` and ``STYLE.md`` item 7
  (``file:line: key.path: message``, ``duty_cycle: must be in (0, 1), got 1.2``, "did you mean";
  the kinds of ``flickervideo.light.registry.KINDS``);
- timing limits: ``docs/design.md``, "Rolling-shutter windows": a row's exposure must end before the
  next frame's begins (exposure <= 1 / fps), and the readout of all rows, height x line time, must
  fit in the frame period;
- derived line time: the schema's documentation of ``camera.line_time_us``,
  1e6 / (fps (height + vblank_rows)) us, vblank_rows defaulting to 45;
- default ROIs: the inner 60 % of each light (``rois`` documentation), worked out by hand for
  the rects used here;
- images: the sRGB EOTF of IEC 61966-2-1 written out here, L = ((V + 0.055) / 1.055) ** 2.4 for
  V > 0.04045 and V / 12.92 below, applied by hand to the code values written with OpenCV; EXR
  values are linear and read as stored.
"""

from __future__ import annotations

import json
import re

import cv2
import numpy as np
import pytest
from _cli import run_cli
from _scene_text import line_of, load_raises, replace_once, write_scene

from flickervideo.errors import FlickerVideoError, InputError, SceneError
from flickervideo.io import write_exr
from flickervideo.light.registry import KINDS
from flickervideo.scene import json_schema, load_scene, scene_from_dict

BASE = """\
name: t
camera:
  width: 64
  height: 48
  fps: 30
  frames: 10
  exposure_ms: 5
lights:
  - name: a
    rect: [10, 8, 20, 16]
    source: {kind: pwm, frequency_hz: 70, duty_cycle: 0.3}
  - name: b
    rect: [40, 8, 10, 10]
    source:
      kind: pwm
      frequency_hz: 90
      duty_cycle: 0.5
"""


def _replace(old: str, new: str, text: str = BASE) -> str:
    return replace_once(old, new, text)


# -- YAML syntax ---------------------------------------------------------------------------------


def test_base_scene_is_valid(tmp_path):
    s = load_scene(write_scene(tmp_path, BASE))
    assert s.name == "t" and [lp.name for lp in s.lights] == ["a", "b"]
    assert s.path == tmp_path / "scene.yaml"


def test_yaml_syntax_error_names_file_line_and_column(tmp_path):
    p = write_scene(tmp_path, "camera:\n\twidth: 64\n")  # the tab is line 2, column 1
    with pytest.raises(SceneError, match=re.escape(f"{p}:2:1: YAML syntax error")):
        load_scene(p)


def test_yaml_unclosed_flow_mapping_names_its_line(tmp_path):
    text = "camera: {width: 64, height: 48\nlights: []\n"
    # PyYAML reports the ':' after "lights" (line 2, column 7) where it expected ',' or '}'
    p = write_scene(tmp_path, text)
    with pytest.raises(SceneError, match=re.escape(f"{p}:2:7: YAML syntax error: expected ','")):
        load_scene(p)


def test_duplicate_key_is_a_yaml_error_at_the_second_key(tmp_path):
    text = _replace("  fps: 30\n", "  fps: 30\n  fps: 31\n")
    line = line_of(text, "fps: 31")
    p = write_scene(tmp_path, text)
    with pytest.raises(SceneError, match=re.escape(f"{p}:{line}:3: YAML syntax error: duplicate")):
        load_scene(p)


@pytest.mark.parametrize("text", ["", "- 1\n- 2\n", "just a string\n"])
def test_a_scene_must_be_a_mapping(tmp_path, text):
    load_raises(
        tmp_path, text, r"scene\.yaml: a scene file must be a mapping with a 'camera' section"
    )


def test_missing_scene_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match=r"nope\.yaml: scene file not found"):
        load_scene(tmp_path / "nope.yaml")


# -- unknown keys, types, ranges ----------------------------------------------------------------


def test_unknown_source_parameter_suggests_the_nearest_and_gives_the_line(tmp_path):
    text = _replace("duty_cycle: 0.5", "duty_cycel: 0.5")
    line = line_of(text, "duty_cycel")
    msg = load_raises(
        tmp_path,
        text,
        rf"scene\.yaml:{line}: lights\[1\]\.source\.duty_cycel: unknown parameter of a 'pwm' "
        r"source; did you mean 'duty_cycle'\?",
    )
    assert "frequency_hz" in msg and "phase_deg" in msg  # the valid names are listed


def test_unknown_camera_key_suggests_fps(tmp_path):
    text = _replace("fps: 30", "fsp: 30")
    load_raises(
        tmp_path,
        text,
        rf"scene\.yaml:{line_of(text, 'fsp')}: camera\.fsp: unknown key; did you mean 'fps'\?",
    )


def test_unknown_top_level_key_suggests_lights(tmp_path):
    text = BASE.replace("lights:", "ligths:")
    load_raises(tmp_path, text, r"ligths: unknown key; did you mean 'lights'\?")


def test_unknown_key_far_from_any_name_lists_the_valid_keys(tmp_path):
    text = BASE + "zzzzzz: 1\n"
    msg = load_raises(tmp_path, text, r"zzzzzz: unknown key \(valid keys: name, description, seed")
    assert "did you mean" not in msg


@pytest.mark.parametrize(
    ("old", "new", "pattern"),
    [
        ("width: 64", "width: wide", r"camera\.width: must be an integer, got a string 'wide'"),
        ("width: 64", "width: 64.5", r"camera\.width: must be an integer, got a number 64\.5"),
        ("width: 64", "width: true", r"camera\.width: must be an integer, got a boolean True"),
        ("fps: 30", "fps: '30'", r"camera\.fps: must be a number, got a string '30'"),
        ("rect: [40, 8, 10, 10]", "rect: big", r"lights\[1\]\.rect: must be a list, got a string"),
        ("rect: [40, 8, 10, 10]", "rect: [40, 8, 10]", r"lights\[1\]\.rect: must hold at least 4"),
        ("name: b", "name: 7", r"lights\[1\]\.name: must be a non-empty string, got a number 7"),
        ("frequency_hz: 90", "frequency_hz: fast", r"frequency_hz: must be a number, got a str"),
    ],
)
def test_wrong_types_name_the_key_and_the_value(tmp_path, old, new, pattern):
    text = _replace(old, new)
    load_raises(tmp_path, text, pattern)


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("camera: 3\n", r"scene\.yaml:1: camera: must be a mapping, got a number 3"),
        (
            "camera: {width: 4, height: 4, fps: 1, frames: 1, exposure_ms: 1}\nlights: {a: 1}\n",
            r"scene\.yaml:2: lights: must be a list, got a mapping",
        ),
    ],
)
def test_wrong_section_types(tmp_path, text, pattern):
    load_raises(tmp_path, text, pattern)


def test_wrong_type_gives_the_line_of_the_key(tmp_path):
    text = _replace("height: 48", "height: tall")
    load_raises(tmp_path, text, rf"scene\.yaml:{line_of(text, 'height: tall')}: camera\.height:")


@pytest.mark.parametrize(
    ("old", "new", "pattern"),
    [
        ("fps: 30", "fps: 0", r"camera\.fps: must be > 0, got 0"),
        ("frames: 10", "frames: 0", r"camera\.frames: must be >= 1, got 0"),
        ("exposure_ms: 5", "exposure_ms: -1", r"camera\.exposure_ms: must be > 0, got -1"),
        ("fps: 30", "fps: .inf", r"camera\.fps: must be a finite number, got inf"),
        ("fps: 30", "fps: .nan", r"camera\.fps: must be a finite number, got nan"),
        ("exposure_ms: 5", "exposure_ms: 5\n  vblank_rows: -3", r"vblank_rows: must be >= 0"),
        ("exposure_ms: 5", "exposure_ms: 5\n  line_time_us: -1", r"line_time_us: must be >= 0"),
        (  # the light model's rule names its parameter: the line and key of hlc itself
            "duty_cycle: 0.5",
            "duty_cycle: 0.5\n      edge: rc\n      hlc: -0.01",
            r"scene\.yaml:19: lights\[1\]\.source\.hlc: must be >= 0, got -0\.01$",
        ),
    ],
)
def test_out_of_range_values(tmp_path, old, new, pattern):
    text = _replace(old, new)
    load_raises(tmp_path, text, pattern)


@pytest.mark.parametrize(
    ("extra", "pattern"),
    [
        ("optics: {blur_sigma_px: -1}", r"optics\.blur_sigma_px: must be >= 0, got -1"),
        ("output: {video: {crf: 52}}", r"output\.video\.crf: must be in \[0, 51\], got 52"),
        (
            "output: {formats: [exr, avi]}",
            r"output\.formats\[1\]: 'avi' is invalid, it must be one of \('exr', 'mp4', 'mkv'\)",
        ),
        ("output: {formats: []}", r"output\.formats: must hold at least 1 item, got 0"),
        ("output: {display: {white: 0}}", r"output\.display\.white: must be > 0, got 0"),
        (
            "output: {display: {transfer: srbg}}",
            r"output\.display\.transfer: 'srbg' is invalid.*did you mean 'srgb'\?",
        ),
        ("measure: {threshold: -0.1}", r"measure\.threshold: must be >= 0"),
        ("seed: -1", r"seed: must be >= 0, got -1"),
    ],
)
def test_out_of_range_values_of_optional_sections(tmp_path, extra, pattern):
    text = BASE + extra + "\n"
    line = line_of(text, extra.split(":")[0])
    load_raises(tmp_path, text, rf"scene\.yaml:{line}: {pattern}")


# -- light models ---------------------------------------------------------------------------------


def test_light_model_error_on_a_block_mapping_gives_the_key_line(tmp_path):
    text = _replace("duty_cycle: 0.5", "duty_cycle: 1.2")
    line = line_of(text, "duty_cycle: 1.2")
    load_raises(
        tmp_path,
        text,
        rf"scene\.yaml:{line}: lights\[1\]\.source\.duty_cycle: must be in \(0, 1\), got 1\.2$",
    )


def test_light_model_error_on_a_flow_mapping_gives_its_line(tmp_path):
    text = _replace("duty_cycle: 0.3}", "duty_cycle: 1.2}")
    line = line_of(text, "duty_cycle: 1.2")
    load_raises(
        tmp_path,
        text,
        rf"scene\.yaml:{line}: lights\[0\]\.source\.duty_cycle: must be in \(0, 1\), got 1\.2$",
    )


def test_light_model_error_inside_a_schedule_gives_the_nested_path_and_line(tmp_path):
    text = """\
camera: {width: 64, height: 48, fps: 30, frames: 10, exposure_ms: 5}
lights:
  - name: a
    rect: [10, 8, 20, 16]
    source:
      kind: schedule
      change_times_s: [1.0]
      lights:
        - kind: constant
          level: 1
        - kind: pwm
          frequency_hz: 70
          duty_cycle: 1.5
"""
    line = line_of(text, "duty_cycle: 1.5")
    load_raises(
        tmp_path,
        text,
        rf"scene\.yaml:{line}: lights\[0\]\.source\.lights\[1\]\.duty_cycle: must be in \(0, 1\)",
    )


def test_light_model_errors_of_other_kinds(tmp_path):
    text = """\
camera: {width: 64, height: 48, fps: 30, frames: 10, exposure_ms: 5}
lights:
  - name: a
    rect: [10, 8, 20, 16]
    source:
      kind: ac
      mains_hz: 50
      dimming: leading
      dimming_cycle: 1.5
"""
    line = line_of(text, "dimming_cycle")
    load_raises(
        tmp_path, text, rf":{line}: lights\[0\]\.source\.dimming_cycle: must be in \[0, 1\)"
    )
    text2 = text.replace("dimming: leading", "dimming: lead").replace("dimming_cycle: 1.5", "")
    load_raises(
        tmp_path,
        text2,
        rf":{line_of(text2, 'dimming: lead')}: lights\[0\]\.source\.dimming: 'lead' is invalid, it "
        r"must be one of \('none', 'leading', 'trailing'\)",
    )


def test_unknown_source_kind_lists_the_kinds(tmp_path):
    text = _replace("kind: pwm\n", "kind: pwn\n")
    msg = load_raises(
        tmp_path,
        text,
        rf":{line_of(text, 'kind: pwn')}: lights\[1\]\.source\.kind: 'pwn' is invalid, it must be "
        r"one of \(",
    )
    for kind in KINDS:
        assert repr(kind) in msg
    assert "did you mean 'pwm'?" in msg


def test_source_without_kind(tmp_path):
    text = _replace("      kind: pwm\n", "")
    msg = load_raises(tmp_path, text, r"lights\[1\]\.source\.kind: is required \(one of ")
    assert all(kind in msg for kind in KINDS)


# -- required keys and shapes ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("old", "pattern"),
    [
        ("  fps: 30\n", r"camera\.fps: is required"),
        ("  exposure_ms: 5\n", r"camera\.exposure_ms: is required"),
        ("      frequency_hz: 90\n", r"lights\[1\]\.source\.frequency_hz: is required for a 'pwm'"),
        ("  - name: b\n", r"lights\[1\]\.name: is required"),
    ],
)
def test_missing_required_keys(tmp_path, old, pattern):
    text = _replace(old, "" if old != "  - name: b\n" else "  -\n")
    load_raises(tmp_path, text, pattern)


def test_missing_camera_section(tmp_path):
    load_raises(tmp_path, "name: x\nlights: []\n", r"scene\.yaml:1: camera: is required")


def test_light_without_source(tmp_path):
    text = BASE.split("  - name: b")[0] + "  - name: b\n    rect: [40, 8, 10, 10]\n"
    load_raises(tmp_path, text, r"lights\[1\]\.source: is required")


def test_light_with_two_shapes(tmp_path):
    text = _replace(
        "    rect: [40, 8, 10, 10]\n",
        "    rect: [40, 8, 10, 10]\n    circle: {center: [5, 5], radius: 2}\n",
    )
    load_raises(
        tmp_path,
        text,
        rf":{line_of(text, 'name: b')}: lights\[1\]: needs exactly one shape: rect, circle or "
        r"polygon \(got rect, circle\)",
    )


def test_light_without_shape(tmp_path):
    text = _replace("    rect: [40, 8, 10, 10]\n", "")
    load_raises(tmp_path, text, r"lights\[1\]: needs exactly one shape.*\(got none\)")


@pytest.mark.parametrize(
    ("shape", "pattern"),
    [
        ("rect: [40, 8, -10, 10]", r"lights\[1\]\.rect: width must be > 0"),
        ("circle: {center: [5, 5], radius: -1}", r"lights\[1\]\.circle\.radius: must be > 0"),
        ("circle: {center: [5], radius: 2}", r"lights\[1\]\.circle\.center: must hold at least 2"),
        (
            "polygon: [[0, 0], [10, 10], [10, 0], [0, 10]]",
            r"lights\[1\]\.polygon: .*simple polygon",
        ),
    ],
)
def test_bad_shapes_name_the_shape_key(tmp_path, shape, pattern):
    text = _replace("rect: [40, 8, 10, 10]", shape)
    load_raises(tmp_path, text, pattern)


@pytest.mark.parametrize(
    "shape",
    [
        "rect: [64, 8, 10, 10]",  # starts at the right edge: no column of the frame
        "rect: [-10, 8, 10, 10]",  # ends at the left edge
        "rect: [10, 48, 10, 10]",
        "circle: {center: [-20, 20], radius: 5}",
        "polygon: [[70, 0], [80, 0], [75, 10]]",
    ],
)
def test_light_wholly_outside_the_frame_is_named(tmp_path, shape):
    text = _replace("rect: [40, 8, 10, 10]", shape)
    load_raises(
        tmp_path,
        text,
        rf":{line_of(text, 'name: b')}: lights\[1\]: light 'b' lies wholly outside the 64x48 frame",
    )


def test_light_partly_outside_the_frame_is_fine(tmp_path):
    text = _replace("rect: [40, 8, 10, 10]", "rect: [60, -5, 10, 10]")
    s = load_scene(write_scene(tmp_path, text))
    roi = next(r for r in s.rois if r.name == "b")
    # inner 60 % of x 60..70, y -5..5 is x 62..68, y -3..3, cut to the frame: x 62..64, y 0..3
    assert (roi.x, roi.y, roi.width, roi.height) == (62, 0, 2, 3)


def test_duplicate_light_names(tmp_path):
    text = _replace("name: b", "name: a")
    load_raises(
        tmp_path,
        text,
        rf":{line_of(text, 'name: a', 1)}: lights\[1\]\.name: "
        r"'a' is already the name of lights\[0\]",
    )


# -- ROIs and measurement defaults -----------------------------------------------------------------


def test_roi_leaving_the_frame_is_named(tmp_path):
    text = BASE + "rois:\n  - {name: r, x: 0, y: 0, width: 5, height: 5}\n"
    text += "  - {name: edge, x: 60, y: 0, width: 5, height: 4}\n"
    load_raises(
        tmp_path,
        text,
        rf":{line_of(text, 'name: edge')}: rois\[1\]: ROI 'edge' \(x 60, y 0, width 5, height 4\) "
        r"leaves the 64x48 frame",
    )


def test_roi_exactly_at_the_frame_edge_is_inside(tmp_path):
    text = BASE + "rois:\n  - {name: corner, x: 59, y: 43, width: 5, height: 5}\n"
    s = load_scene(write_scene(tmp_path, text))
    assert [r.name for r in s.rois] == ["corner"]


@pytest.mark.parametrize(
    ("roi", "pattern"),
    [
        ("{name: r, x: -1, y: 0, width: 5, height: 5}", r"rois\[0\]\.x: must be >= 0, got -1"),
        ("{name: r, x: 0, y: 0, width: 0, height: 5}", r"rois\[0\]\.width: must be >= 1, got 0"),
        ("{name: r, x: 0, y: 0, width: 5}", r"rois\[0\]\.height: is required"),
        ("{name: r, x: 0, y: 0, width: 5, height: 5, light: zz}", r"no light is named 'zz'"),
    ],
)
def test_bad_rois(tmp_path, roi, pattern):
    load_raises(tmp_path, BASE + f"rois:\n  - {roi}\n", pattern)


def test_duplicate_roi_names(tmp_path):
    text = BASE + "rois:\n  - {name: r, x: 0, y: 0, width: 5, height: 5}\n"
    text += "  - {name: r, x: 5, y: 0, width: 5, height: 5}\n"
    load_raises(
        tmp_path,
        text,
        rf":{line_of(text, 'name: r', 1)}: rois\[1\]\.name: 'r' is already the name of rois\[0\]",
    )


@pytest.mark.parametrize("key", ["reference_off_roi", "reference_on_roi"])
def test_measure_reference_roi_must_exist(tmp_path, key):
    text = BASE + f"measure:\n  {key}: nope\n"
    load_raises(
        tmp_path,
        text,
        rf":{line_of(text, key)}: measure\.{key}: "
        r"no ROI is named 'nope' \(ROIs: a, b, background\)",
    )


@pytest.mark.parametrize(
    ("value", "ok"),
    [
        ("[0, 10]", True),
        ("[0, 11]", False),
        ("[5, 5]", False),
        ("[9, 10]", True),
        ("[3, 2]", False),
    ],
)
@pytest.mark.parametrize("key", ["reference_off_frames", "reference_on_frames"])
def test_measure_reference_frames_within_the_frame_count(tmp_path, key, value, ok):
    text = BASE + f"measure:\n  {key}: {value}\n"
    if ok:
        s = load_scene(write_scene(tmp_path, text))
        assert getattr(s.measure, key) == json.loads(value)
    else:
        load_raises(
            tmp_path,
            text,
            rf":{line_of(text, key)}: measure\.{key}: must be \[A, B\) with 0 <= A < B <= frames "
            rf"\(10\), got {re.escape(value)}",
        )


def test_measure_start_frame_within_the_frame_count(tmp_path):
    text = BASE + "measure:\n  start_frame: 10\n"
    load_raises(tmp_path, text, r"measure\.start_frame: must be < frames \(10\), got 10")
    s = load_scene(write_scene(tmp_path, BASE + "measure:\n  start_frame: 9\n"))
    assert s.measure.start_frame == 9


# -- timing ------------------------------------------------------------------------------------


def test_exposure_longer_than_the_frame_period(tmp_path):
    text = _replace("exposure_ms: 5", "exposure_ms: 33.4")
    load_raises(
        tmp_path,
        text,
        rf":{line_of(text, 'exposure_ms')}: camera\.exposure_ms: ends 33\.4 ms after the row's "
        r"start, after the next frame begins \(frame period 33\.3333 ms at 30 fps\)",
    )


def test_exposure_of_exactly_the_frame_period_is_allowed(tmp_path):
    text = _replace("exposure_ms: 5", "exposure_ms: 33.333333333333336")  # 1000 / 30
    assert load_scene(write_scene(tmp_path, text)).camera.exposure_ms == pytest.approx(1000 / 30)


def test_readout_longer_than_the_frame_period(tmp_path):
    # 48 rows x 700 us = 33.6 ms > 33.33 ms
    text = _replace("exposure_ms: 5", "exposure_ms: 5\n  line_time_us: 700")
    load_raises(
        tmp_path,
        text,
        rf":{line_of(text, 'line_time_us')}: camera\.line_time_us: 48 rows x 700 us = 33\.6 ms of "
        r"readout do not fit in the frame period 33\.3333 ms",
    )
    # 48 x 690 us = 33.12 ms fits
    ok = _replace("exposure_ms: 5", "exposure_ms: 5\n  line_time_us: 690")
    assert load_scene(write_scene(tmp_path, ok)).camera.line_time_us == 690.0


# -- files named by the scene -----------------------------------------------------------------


def _tabulated_scene(csv: str) -> str:
    return f"""\
camera: {{width: 64, height: 48, fps: 30, frames: 3, exposure_ms: 5, line_time_us: 0}}
lights:
  - name: t
    rect: [40, 10, 10, 10]
    source: {{kind: tabulated, csv: {csv}, offset: 0.5}}
"""


def test_tabulated_csv_is_relative_to_the_scene_file(tmp_path, monkeypatch):
    (tmp_path / "scenes" / "data").mkdir(parents=True)
    # a triangle 0 -> 1 -> 0 over 10 ms (the cycle is the samples' span)
    (tmp_path / "scenes" / "data" / "wave.csv").write_text("time_s,level\n0,0\n0.005,1\n0.01,0\n")
    p = write_scene(tmp_path / "scenes", _tabulated_scene("data/wave.csv"))
    monkeypatch.chdir(tmp_path)  # not the scene's folder
    s = load_scene(p)
    src = s.lights[0].source
    assert src.to_dict()["time_s"] == [0.0, 0.005, 0.01]
    # mean of the triangle is 1/2, plus the offset: 1.0; the integral over [0, 5 ms] is
    # 0.5 * 5 ms + the rising half of the triangle, 0.5 * 5 ms * 1 = 5.0 level x ms
    assert src.mean() == pytest.approx(1.0, rel=1e-12)
    assert 1000 * src.integral(0.0, 0.005) == pytest.approx(5.0, rel=1e-12)


def test_tabulated_missing_csv_names_the_scene_key_and_file(tmp_path):
    """A missing CSV should be reported like a missing background image: scene file, line,
    key path and the CSV path (see test_missing_background_image)."""
    text = _tabulated_scene("nope.csv")
    p = write_scene(tmp_path, text)
    with pytest.raises(FlickerVideoError) as info:
        load_scene(p)
    msg = str(info.value)
    assert "nope.csv" in msg
    assert re.search(rf"scene\.yaml:{line_of(text, 'csv')}: lights\[0\]\.source\.csv: ", msg), msg


def test_tabulated_bad_csv_names_the_csv_line(tmp_path):
    (tmp_path / "wave.csv").write_text("time_s,level\n0,0\n0.005,1\n0.004,0\n")
    text = _tabulated_scene("wave.csv")
    load_raises(
        tmp_path,
        text,
        rf"scene\.yaml:{line_of(text, 'wave.csv')}: lights\[0\]\.source\.csv: .*wave\.csv, line 4: "
        r"time must be strictly increasing",
    )


def test_tabulated_needs_csv_or_samples(tmp_path):
    text = _tabulated_scene("x.csv").replace("csv: x.csv, ", "")
    load_raises(tmp_path, text, r"lights\[0\]\.source: a tabulated source needs either csv or both")


def _srgb_eotf(code: np.ndarray, bits: int = 8) -> np.ndarray:
    v = np.asarray(code, dtype=np.float64) / (2**bits - 1)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def _image_scene(image: str, extra: str = "") -> str:
    return f"""\
camera: {{width: 64, height: 48, fps: 30, frames: 3, exposure_ms: 5, line_time_us: 0}}
background: {{image: {image}{extra}}}
"""


def test_background_png_is_decoded_with_the_srgb_eotf(tmp_path, monkeypatch):
    (tmp_path / "img").mkdir()
    codes = np.zeros((48, 64), np.uint8)
    codes[:, :20] = 128
    codes[:, 20:40] = 10  # below the 0.04045 break: linear segment
    codes[:, 40:] = 255
    assert cv2.imwrite(str(tmp_path / "img" / "bg.png"), codes)
    p = write_scene(tmp_path, _image_scene("img/bg.png", ", level: 2"))
    monkeypatch.chdir("/")
    s = load_scene(p)
    assert s.background.image_encoding == "srgb"
    assert s.background.level == 2.0
    # by hand: ((128/255 + 0.055) / 1.055) ** 2.4 = 0.2158605, 10/255/12.92 = 0.0030353
    assert s.background.image[0, 0] == pytest.approx(0.2158605, abs=1e-7)
    assert s.background.image[0, 30] == pytest.approx(0.0030353, abs=1e-7)
    np.testing.assert_allclose(s.background.image, _srgb_eotf(codes), rtol=2**-23)


def test_background_colour_png_becomes_rec709_luminance(tmp_path):
    bgr = np.zeros((48, 64, 3), np.uint8)
    bgr[:] = (30, 120, 200)  # B, G, R as OpenCV stores them
    assert cv2.imwrite(str(tmp_path / "bg.png"), bgr)
    s = load_scene(write_scene(tmp_path, _image_scene("bg.png")))
    b, g, r = _srgb_eotf(np.array([30, 120, 200]))
    assert s.background.image[5, 5] == pytest.approx(0.2126 * r + 0.7152 * g + 0.0722 * b, rel=1e-6)


def test_background_png_declared_linear(tmp_path):
    assert cv2.imwrite(str(tmp_path / "bg.png"), np.full((48, 64), 51, np.uint8))
    s = load_scene(write_scene(tmp_path, _image_scene("bg.png", ", image_encoding: linear")))
    assert s.background.image_encoding == "linear"
    np.testing.assert_allclose(s.background.image, 51 / 255, rtol=1e-7)  # 0.2


def test_background_exr_is_linear(tmp_path):
    values = np.linspace(0.0, 3.5, 48 * 64, dtype=np.float32).reshape(48, 64)
    write_exr(tmp_path / "bg.exr", {"Y": values})
    s = load_scene(write_scene(tmp_path, _image_scene("bg.exr")))
    assert s.background.image_encoding == "linear"
    assert s.background.level == 1.0  # default with an image
    np.testing.assert_array_equal(s.background.image, values)


def test_background_image_of_another_size_is_resized_to_the_frame(tmp_path):
    # 128 x 96 of two flat halves: area interpolation keeps each half's value
    codes = np.zeros((96, 128), np.uint8)
    codes[:, 64:] = 200
    assert cv2.imwrite(str(tmp_path / "bg.png"), codes)
    s = load_scene(write_scene(tmp_path, _image_scene("bg.png")))
    assert s.background.image.shape == (48, 64)
    np.testing.assert_allclose(s.background.image[:, 32:], _srgb_eotf(200), rtol=1e-6)
    np.testing.assert_array_equal(s.background.image[:, :32], 0.0)


def test_missing_background_image(tmp_path):
    text = _image_scene("nope.png")
    load_raises(
        tmp_path,
        text,
        rf"scene\.yaml:{line_of(text, 'image')}: background\.image: .*nope\.png: image file not "
        r"found",
    )


def test_background_image_of_unsupported_type(tmp_path):
    (tmp_path / "bg.jpg").write_bytes(b"not really")
    load_raises(tmp_path, _image_scene("bg.jpg"), r"background\.image: .*unsupported image type")


# -- defaults -----------------------------------------------------------------------------------


def test_line_time_derived_from_fps_height_and_vblank(tmp_path):
    s = load_scene(write_scene(tmp_path, BASE))
    assert s.camera.vblank_rows == 45
    assert s.camera.line_time_us == pytest.approx(1e6 / (30 * (48 + 45)), rel=1e-15)
    text = _replace("exposure_ms: 5", "exposure_ms: 5\n  vblank_rows: 0")
    s0 = load_scene(write_scene(tmp_path, text))
    assert s0.camera.line_time_us == pytest.approx(1e6 / (30 * 48), rel=1e-15)
    # the resolved record carries the derived value
    assert s0.resolved["camera"]["line_time_us"] == s0.camera.line_time_us


def test_explicit_line_time_wins(tmp_path):
    text = _replace("exposure_ms: 5", "exposure_ms: 5\n  line_time_us: 0")
    s = load_scene(write_scene(tmp_path, text))
    assert s.camera.line_time_us == 0.0
    assert s.camera.readout_ms == 0.0


def test_default_rois_one_per_light_inside_its_shape_and_a_background(tmp_path):
    text = (
        BASE
        + """\
  - name: disc
    circle: {center: [20, 38], radius: 8}
    source: {kind: constant, level: 1}
  - name: tri
    polygon: [[40, 30], [60, 30], [50, 46]]
    source: {kind: constant, level: 1}
  - name: hidden
    rect: [52, 2, 6, 6]
    roi: false
    source: {kind: constant, level: 1}
"""
    )
    s = load_scene(write_scene(tmp_path, text))
    names = [r.name for r in s.rois]
    assert names == ["a", "b", "disc", "tri", "background"]
    by = {r.name: r for r in s.rois}
    # inner 60 % by hand: a = x 10..30, y 8..24 -> x 14..26, y 12..20 (ceil/floor of 11.2, 20.8)
    assert (by["a"].x, by["a"].y, by["a"].width, by["a"].height) == (14, 12, 12, 8)
    # b = x 40..50, y 8..18 -> x 42..48, y 10..16
    assert (by["b"].x, by["b"].y, by["b"].width, by["b"].height) == (42, 10, 6, 6)
    assert all(by[n].light == n for n in ("a", "b", "disc", "tri"))
    for r in s.rois:
        assert r.x >= 0 and r.y >= 0 and r.x + r.width <= 64 and r.y + r.height <= 48
    # inside the disc: every corner of the ROI is within the radius
    d = by["disc"]
    for x in (d.x, d.x + d.width):
        for y in (d.y, d.y + d.height):
            assert (x - 20) ** 2 + (y - 38) ** 2 <= 8**2
    # inside the triangle: its corners satisfy the three edge inequalities
    t = by["tri"]
    for x in (t.x, t.x + t.width):
        for y in (t.y, t.y + t.height):
            assert y >= 30 and y <= 30 + 1.6 * (x - 40) and y <= 30 + 1.6 * (60 - x)
    # the background ROI is clear of every light's bounds
    bg = by["background"]
    assert bg.light is None
    for lp in s.lights:
        x0, y0, x1, y1 = lp.shape.bbox()
        assert bg.x + bg.width <= x0 or bg.x >= x1 or bg.y + bg.height <= y0 or bg.y >= y1


def test_no_background_roi_when_lights_cover_every_candidate(tmp_path):
    text = """\
camera: {width: 64, height: 48, fps: 30, frames: 3, exposure_ms: 5}
lights:
  - {name: all, rect: [0, 0, 64, 48], source: {kind: constant, level: 1}}
"""
    s = load_scene(write_scene(tmp_path, text))
    assert [r.name for r in s.rois] == ["all"]


def test_explicit_rois_replace_the_defaults(tmp_path):
    text = BASE + "rois:\n  - {name: r, x: 1, y: 2, width: 3, height: 4, light: a}\n"
    s = load_scene(write_scene(tmp_path, text))
    assert [(r.name, r.x, r.y, r.width, r.height, r.light) for r in s.rois] == [
        ("r", 1, 2, 3, 4, "a")
    ]


# keys of the camera equation: without a sensor they do not apply and are not recorded
_PHYSICAL_ONLY = {"optics.f_number", "optics.transmittance"}


def _walk_schema(schema, resolved, path="", physical=None):
    """Yield (path, schema, value) for every key of the JSON Schema ``schema`` in ``resolved``."""
    if physical is None:
        physical = "sensor" in resolved
    for name, sub in schema.get("properties", {}).items():
        p = f"{path}.{name}" if path else name
        if p in _PHYSICAL_ONLY and not physical:
            continue
        if "default" in sub:
            assert name in resolved, f"resolved scene lacks {p}"
        value = resolved.get(name)
        yield p, sub, value
        if isinstance(value, dict):
            yield from _walk_schema(sub, value, p, physical)
        if isinstance(value, list) and "properties" in sub.get("items", {}):
            for i, item in enumerate(value):
                yield from _walk_schema(sub["items"], item, f"{p}[{i}]", physical)


def test_resolved_scene_has_every_default_filled(tmp_path):
    (tmp_path / "bg.png").write_bytes(cv2.imencode(".png", np.full((48, 64), 90, np.uint8))[1])
    text = BASE + "background: {image: bg.png}\n"
    s = load_scene(write_scene(tmp_path, text))
    r = s.resolved
    seen = 0
    for path, key, value in _walk_schema(json_schema(), r):
        seen += 1
        if key.get("default") is not None:
            assert value is not None, f"{path} has a default but is null in the resolved scene"
    assert seen > 40
    # values the loader works out are recorded, not left null
    assert r["name"] == "t"
    assert r["camera"]["line_time_us"] == s.camera.line_time_us
    assert r["background"]["level"] == 1.0
    assert r["background"]["source"] == {"kind": "constant", "level": 1.0}
    assert r["background"]["image_encoding"] == "srgb"  # how bg.png was decoded
    assert [x["name"] for x in r["rois"]] == [x.name for x in s.rois]
    pwm = r["lights"][0]["source"]
    assert pwm == {
        "kind": "pwm",
        "frequency_hz": 70.0,
        "duty_cycle": 0.3,
        "edge": "step",
        "hlc": 0.0,
        "offset": 0.0,
        "contrast": 1.0,
        "phase_deg": 0.0,
    }
    assert r["output"]["formats"] == ["exr", "mp4"]
    assert r["output"]["video"] == {"crf": 18, "preset": "medium"}
    assert r["measure"]["threshold"] == 0.1 and r["measure"]["delta"] == 0.1
    json.dumps(r)  # plain data


def test_resolved_scene_is_itself_a_valid_scene(tmp_path):
    """run.json records the resolved scene for provenance; it must load back to the same scene."""
    s = load_scene(write_scene(tmp_path, BASE))
    again = scene_from_dict(json.loads(json.dumps(s.resolved)), base=tmp_path, name="t")
    assert again.camera == s.camera
    assert again.lights == s.lights
    assert again.rois == s.rois
    assert again.resolved == s.resolved


def test_scene_from_dict_errors_say_scene(tmp_path):
    with pytest.raises(SceneError, match=r"^scene: camera\.width: must be an integer"):
        scene_from_dict({"camera": {"width": "x", "height": 4, "fps": 1, "frames": 1,
                                    "exposure_ms": 1}})  # fmt: skip


# -- flickervideo validate ----------------------------------------------------------------------


def test_validate_good_file(tmp_path):
    p = write_scene(tmp_path, BASE)
    rc, out, err = run_cli(["validate", str(p)])
    assert rc == 0 and err == ""
    assert f"{p}: valid scene 't': 64x48, 10 frames at 30 fps, exposure 5 ms" in out
    assert "2 lights, 3 ROIs" in out


def test_validate_bad_file_exits_2_with_the_message(tmp_path):
    text = _replace("duty_cycle: 0.5", "duty_cycle: 1.2")
    p = write_scene(tmp_path, text)
    rc, out, err = run_cli(["validate", str(p)])
    assert rc == 2 and out == ""
    line = line_of(text, "duty_cycle: 1.2")
    assert err == (
        f"flickervideo: error: {p}:{line}: lights[1].source.duty_cycle: must be in (0, 1), "
        "got 1.2\n"
    )


def test_validate_missing_file_exits_2(tmp_path):
    rc, _, err = run_cli(["validate", str(tmp_path / "nope.yaml")])
    assert rc == 2 and "scene file not found" in err
