"""Frictions a new user hit with render, the shipped scenes, plot and the ground truth.

Where the expected values come from:

- ``render --frames N`` (``flickervideo.scene.with_frames``): fewer frames are the scene's first
  N; a measurement stretch that fits is kept as the scene says, a reference stretch [A, B) that
  begins before N and ends after it becomes [A, N), one that begins at or after N is dropped, and
  a start frame >= N becomes 0; every change is one note, printed on stderr, kept in run.json's
  ``notes`` and rois.json's ``notes``, and ``measure`` on the render repeats it first
  (``render: ...``). More frames than the scene's continue its video (its lights are defined at
  all times): the extra frames' exact ROI means are the light's integral over their windows,
  row r of frame k exposed over [start + k / fps + r line_time, ... + exposure] (``docs/design.md``,
  "Rolling-shutter windows"), in au = level x ms;
- shipped scenes: ``flickervideo/scenes/*.yaml``, each described by the first sentence of its
  leading comment (the files have no ``description:`` key);
- the timing diagram starts at the first measured frame (``measure.start_frame``) or at the
  first frame whose row-0 exposure starts at or after ``start_ms``; its bars are the exposure
  windows above, one per (frame, row, exposure), HDR exposures offset as the camera's
  ``offsets_ms`` say (sequential: each after the previous one's end);
- the frequencies of the ground truth: a schedule's segment over the measured stretch, and the
  apparent frequency |f - fps round(f / fps)| (``metrics.light_side``): 70 Hz at 30 fps shows
  10 Hz, 90.5 and 180.5 Hz 0.5 Hz, 145 Hz 5, 301 Hz 1, 499 Hz 11, 1003 and 1997 Hz 13 Hz.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from _cli import run_cli

from flickervideo.cli import main
from flickervideo.errors import ParameterError
from flickervideo.light import PWM, Blink, Constant, Schedule, fundamentals, pieces
from flickervideo.render import plan_render
from flickervideo.render.truth import RoiTruth
from flickervideo.report import timing_diagram
from flickervideo.scene import load_scene, scene_from_dict, shipped_scenes, with_frames

SCENE = """\
name: small
camera: {width: 64, height: 48, fps: 30, frames: 12, exposure_ms: 5, line_time_us: 0}
background: {level: 0.1}
lights:
  - name: lamp
    rect: [8, 8, 32, 24]
    source:
      kind: schedule
      change_times_s: [0.2]
      lights:
        - {kind: constant, level: 0.25}
        - {kind: pwm, frequency_hz: 70, duty_cycle: 0.3, offset: 0.25, contrast: 0.5}
measure: {start_frame: 7, reference_off_frames: [0, 6], reference_on_frames: [6, 10]}
output: {formats: [exr]}
"""

NOTE_5 = (
    "rendering 5 of the scene's 12 frames: measure.start_frame 7 is after the last frame (4): "
    "set to 0, so the metrics are taken over frames 0-4, not over the scene's measured stretch "
    "(frames 7 on); measure.reference_off_frames [0, 6] ends after the last frame: cut to [0, 5]; "
    "measure.reference_on_frames [6, 10] begins after the last frame: dropped"
)

#: The shipped scenes' descriptions: the first sentence of each file's comment.
DESCRIPTIONS = {
    "banding_ac50": "A street lit by 50 Hz mains lamps, seen by a rolling shutter: moving "
    "horizontal bands.",
    "p2020_chart": "The default scene: a flicker test chart in the spirit of the IEEE P2020 "
    "protocol.",
}


def _changes(run: dict) -> list[str]:
    """run.json's notes without those on the references (the background, steady, is its own
    off reference here: FDI undefined, tests/test_reference_fit.py)."""
    return [n for n in run["notes"] if not n.startswith(("FDI undefined", "MMP is low"))]


def _scene_file(tmp_path: Path, text: str = SCENE) -> Path:
    p = tmp_path / "small.yaml"
    p.write_text(text)
    return p


def _render(tmp_path: Path, *args: str) -> tuple[Path, str]:
    out = tmp_path / "out"
    rc, _, err = run_cli(["render", str(_scene_file(tmp_path)), "-o", str(out), "-q", *args])
    assert rc == 0, err
    return out, err


def _read(folder: Path, name: str) -> dict:
    return json.loads((folder / name).read_text())


# -- 1. render --frames N ---------------------------------------------------------------------


def test_frames_that_fit_keep_the_measurement_stretches(tmp_path):
    out, err = _render(tmp_path, "--frames", "10")
    assert err == ""
    rois = _read(out, "rois.json")
    assert (rois["start_frame"], rois["reference_off_frames"], rois["reference_on_frames"]) == (
        7, [0, 6], [6, 10],
    )  # fmt: skip
    assert "notes" not in rois
    run = _read(out, "run.json")
    assert _changes(run) == [] and run["ground_truth"]["start_frame"] == 7
    assert run["scene"]["measure"]["start_frame"] == 7


def test_frames_that_cut_a_reference_say_so(tmp_path):
    out, err = _render(tmp_path, "--frames", "8")
    note = (
        "rendering 8 of the scene's 12 frames: measure.reference_on_frames [6, 10] ends after "
        "the last frame: cut to [6, 8]"
    )
    assert err == f"flickervideo: note: {note}\n"
    rois = _read(out, "rois.json")
    assert rois["start_frame"] == 7 and rois["reference_on_frames"] == [6, 8]
    assert rois["notes"] == [note] and _changes(_read(out, "run.json")) == [note]


def test_frames_before_the_start_frame_say_what_changed_and_measure_repeats_it(tmp_path):
    out, err = _render(tmp_path, "--frames", "5")
    assert err == f"flickervideo: note: {NOTE_5}\n"  # one line
    rois = _read(out, "rois.json")
    assert rois["start_frame"] == 0 and rois["reference_off_frames"] == [0, 5]
    assert rois["reference_on_frames"] is None and rois["notes"] == [NOTE_5]
    run = _read(out, "run.json")
    assert _changes(run) == [NOTE_5] and run["scene"]["measure"]["start_frame"] == 0
    assert "reference_on_frames" not in run["scene"]["measure"]
    m = tmp_path / "m"
    rc, stdout, err = run_cli(["measure", str(out), "-o", str(m), "-q"])
    assert rc == 0 and err == ""
    assert f"note: render: {NOTE_5}\n" in stdout
    metrics = _read(m, "metrics.json")
    assert metrics["notes"][0] == f"render: {NOTE_5}" and metrics["start_frame"] == 0
    rc, stdout, _ = run_cli(["measure", str(out), "-o", str(m), "--json", "--overwrite"])
    assert rc == 0 and json.loads(stdout)["notes"][0] == f"render: {NOTE_5}"


def test_frames_on_the_validation_scene_and_the_chart():
    v = with_frames(load_scene("p2020_validation"), 30)
    assert v.measure.start_frame == 0 and v.measure.reference_off_frames == [0, 30]
    assert v.notes == (
        "rendering 30 of the scene's 330 frames: measure.start_frame 30 is after the last frame "
        "(29): set to 0, so the metrics are taken over frames 0-29, not over the scene's "
        "measured stretch (frames 30 on)",
    )
    chart = with_frames(load_scene(), 30)
    assert chart.measure.reference_off_frames == [1, 28]
    assert chart.measure.reference_on_frames is None
    assert chart.notes[0].endswith("measure.reference_on_frames [31, 58] begins after the last "
                                   "frame: dropped")  # fmt: skip
    assert with_frames(load_scene(), 200).measure == load_scene().measure


def test_frames_above_the_scene_render_more_frames_exactly(tmp_path):
    out, err = _render(tmp_path, "--frames", "15")
    note = (
        "rendering 15 frames, more than the scene's 12 (camera.frames): its video goes on past "
        "its end (the lights are defined at all times); the measurement settings are unchanged"
    )
    assert err == f"flickervideo: note: {note}\n"
    assert sorted(p.name for p in (out / "frames").iterdir())[-1] == "000014.exr"
    run = _read(out, "run.json")
    assert run["timing"]["frames"] == 15 and _changes(run) == [note]
    assert _read(out, "rois.json")["start_frame"] == 7
    lines = (out / "groundtruth.csv").read_text().splitlines()
    assert len(lines) == 16 and lines[0] == "frame,lamp,background"
    pwm = PWM(frequency_hz=70, duty_cycle=0.3, offset=0.25, contrast=0.5)
    for k in (12, 13, 14):  # global shutter: every row sees [k / 30, k / 30 + 5 ms]
        t0 = k / 30
        want = 1000 * pwm.integral(t0, t0 + 0.005)
        assert float(lines[k + 1].split(",")[1]) == pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("frames", [0, -3, 2.5, True])
def test_with_frames_refuses_bad_counts(frames):
    with pytest.raises(ParameterError, match=r"frames must be an integer >= 1, got "):
        with_frames(load_scene("banding_ac50"), frames)


# -- 2. shipped scenes by name ----------------------------------------------------------------


def test_scenes_lists_every_shipped_scene_with_its_description():
    rc, stdout, err = run_cli(["scenes"])
    assert rc == 0 and err == ""
    lines = [line.split(None, 1)[1] for line in stdout.splitlines() if line.startswith("scene ")]
    names = [line.split()[0] for line in lines]
    assert names == [
        "banding_ac50", "headlamp_hdr", "lfm_split_pixel", "p2020_chart", "p2020_validation",
        "paper_hdr", "traffic_light", "traffic_light_rggb",
    ]  # fmt: skip
    by = {line.split()[0]: line.split(None, 1)[1] for line in lines}
    for name, text in DESCRIPTIONS.items():
        assert by[name] == text
    assert all(by[n] for n in names)
    assert {s.name: s.description for s in shipped_scenes()} == by


@pytest.mark.parametrize("name", ["banding_ac50", "banding_ac50.yaml", "scenes/banding_ac50.yaml"])
def test_a_shipped_scene_by_name_anywhere(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # outside the clone: no scenes/ folder here
    rc, stdout, err = run_cli(["validate", name])
    assert rc == 0 and err == ""
    assert stdout.startswith(f"{name}: valid scene 'banding_ac50': 960x540, 90 frames")
    rc, stdout, err = run_cli(["plot", name, "--frames", "1"])
    assert rc == 0 and stdout == "wrote outputs/banding_ac50_timing.png\n"


def test_render_a_shipped_scene_by_name(tmp_path):
    out = tmp_path / "out"
    rc, _, err = run_cli(["render", "traffic_light", "--frames", "2", "-o", str(out), "-q"])
    assert rc == 0 and err == ""  # its measurement settings (start 0, no stretches) fit
    run = _read(out, "run.json")
    assert run["scene"]["name"] == "traffic_light" and run["timing"]["frames"] == 2
    assert Path(run["scene_file"]).name == "traffic_light.yaml"


def test_a_file_of_that_name_comes_first(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("banding_ac50.yaml").write_text(SCENE)
    rc, stdout, _ = run_cli(["validate", "banding_ac50.yaml"])
    assert rc == 0 and "valid scene 'small'" in stdout


@pytest.mark.parametrize("command", ["render", "plot", "validate"])
def test_an_unknown_scene_name_suggests_the_nearest(command, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc, stdout, err = run_cli([command, "bandng_ac50"])
    assert rc == 2 and stdout == ""
    if command == "validate":
        assert err == (
            "flickervideo: error: bandng_ac50: scene file not found, nor a shipped scene or "
            "sweep of that name; did you mean the shipped scene 'banding_ac50'? (`flickervideo "
            "scenes` lists the shipped scenes; shipped sweeps: hdr_merge, lfm_map, lfm_physical, "
            "p2020)\n"
        )
    else:
        assert err == (
            "flickervideo: error: bandng_ac50: scene file not found; did you mean the shipped "
            "scene 'banding_ac50'? (`flickervideo scenes` lists the shipped scenes)\n"
        )
    assert list(tmp_path.iterdir()) == []  # nothing written


def test_validate_finds_shipped_sweeps_by_name_too():
    rc, stdout, _ = run_cli(["validate", "lfm_map"])
    assert rc == 0 and stdout.startswith("lfm_map: valid sweep 'lfm_map': 182400 configurations")
    rc, _, err = run_cli(["validate", "lfm_mp"])
    assert rc == 2 and "did you mean the shipped sweep 'lfm_map'?" in err


def test_a_missing_path_is_not_taken_for_a_shipped_scene(tmp_path):
    rc, _, err = run_cli(["render", str(tmp_path / "banding_ac50.yaml")])
    assert rc == 2 and err.startswith(f"flickervideo: error: {tmp_path}/banding_ac50.yaml: scene "
                                      "file not found")  # fmt: skip


# -- 3, 4, 5. plot: start, lights, HDR exposures, rows ------------------------------------------


def _small():
    import yaml

    return scene_from_dict(yaml.safe_load(SCENE), name="small")


def _bars(ax):
    return sorted((round(p.get_x(), 9), round(p.get_width(), 9), p.get_y() + p.get_height() / 2)
                  for p in ax.patches)  # fmt: skip


def test_plot_starts_at_the_first_measured_frame_by_default():
    fig = timing_diagram(_small(), frames=2, rows=2)
    starts = sorted({b[0] for b in _bars(fig.get_axes()[-1])})
    assert starts == [round(1000 * 7 / 30, 9), round(1000 * 8 / 30, 9)]  # frames 7 and 8
    lamp = fig.get_axes()[0].lines[0].get_ydata()
    assert lamp.min() == pytest.approx(0.25) and lamp.max() == pytest.approx(0.75)  # PWM


def test_plot_of_the_chart_shows_pwm_and_says_how_many_lights():
    fig = timing_diagram(load_scene(), rows=2)
    assert "frames 61-63" in fig.get_suptitle()
    assert fig.get_suptitle().endswith("the first 6 of 42 lights")
    for ax in fig.get_axes()[:6]:
        y = ax.lines[0].get_ydata()
        assert y.min() == pytest.approx(0.25) and y.max() == pytest.approx(0.75), ax.get_title()


@pytest.mark.parametrize(("start_ms", "first"), [(100.0, 3), (101.0, 4), (-50.0, 0), (0.0, 0)])
def test_plot_start_ms(start_ms, first):
    ax = timing_diagram(_small(), frames=1, rows=2, start_ms=start_ms).get_axes()[-1]
    assert {b[0] for b in _bars(ax)} == {round(1000 * first / 30, 9)}


def test_plot_cli_start_lights_and_rows(tmp_path):
    out = tmp_path / "x.png"
    args = ["--start-ms", "100", "--lights", "background,lamp", "--rows", "0,20,47"]
    rc, stdout, err = run_cli(["plot", str(_scene_file(tmp_path)), "-o", str(out), *args])
    assert rc == 0 and err == "" and stdout == f"wrote {out}\n"
    fig = timing_diagram(_small(), lights=["background", "lamp"], rows=(47, 0, 20), start_ms=100)
    axes = fig.get_axes()
    assert [ax.get_title(loc="left") for ax in axes[:2]] == ["background", "lamp"]
    assert sorted({b[2] for b in _bars(axes[-1])}) == [0.0, 20.0, 47.0]
    assert len(axes[-1].patches) == 3 * 3  # 3 frames x 3 rows


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--rows", "0,48"], "rows: row 48 is outside the sensor (rows 0-47)"),
        (["--rows=-1,5"], "rows: row -1 is outside the sensor (rows 0-47)"),
        (["--rows", "1"], "rows must be >= 2, got 1"),
        (["--start-ms", "400"], "start_ms 400 is after the last frame's start (frame 11 at "
                                "366.667 ms)"),
        (["--lights", "lam"], "no light is named 'lam' (did you mean lamp?); lights: lamp"),
        (["--lights", "lmap"], "no light is named 'lmap' (did you mean lamp?); lights: lamp"),
    ],
)  # fmt: skip
def test_plot_errors_are_one_line(tmp_path, args, message):
    out = tmp_path / "x.png"
    rc, stdout, err = run_cli(["plot", str(_scene_file(tmp_path)), "-o", str(out), *args])
    assert (rc, stdout, err) == (2, "", f"flickervideo: error: {message}\n")
    assert not out.exists()


def test_plot_rows_that_are_not_numbers(tmp_path, capsys):
    out = tmp_path / "x.png"
    with pytest.raises(SystemExit) as info:
        main(["plot", str(_scene_file(tmp_path)), "-o", str(out), "--rows", "0,top"])
    assert info.value.code == 2 and not out.exists()
    err = capsys.readouterr().err
    assert "argument --rows: expected a number of rows N or the rows R1,R2,..., got '0,top'" in err


def test_plot_of_an_hdr_scene_draws_every_exposure():
    scene = load_scene("headlamp_hdr")
    fig = timing_diagram(scene, frames=2, rows=(0, 199))
    ax = fig.get_axes()[-1]
    bars = _bars(ax)
    assert len(bars) == 2 * 2 * 3  # frames x rows x exposures
    assert sorted({b[1] for b in bars}) == [0.04296875, 0.6875, 11.0]
    lt = 0.015  # ms
    for k in (0, 1):  # sequential: e1 starts when e0 ends, e2 when e1 ends
        for r in (0, 199):
            t = round(1000 * k / 30 + r * lt, 9)
            want = [(t, 11.0), (t + 11, 0.6875), (t + 11.6875, 0.04296875)]
            got = sorted((b[0], b[1]) for b in bars if b[2] == r and abs(b[0] - t) < 12)
            np.testing.assert_allclose(np.array(got), np.array(want), rtol=0, atol=1e-9)
    (legend,) = fig.legends  # one, for every panel (test_diagram checks its colours)
    assert [t.get_text() for t in legend.get_texts()][:3] == [
        "e0: 11 ms",
        "e1: 0.6875 ms",
        "e2: 0.04297 ms",
    ]
    colours = {tuple(p.get_facecolor()[:3]) for p in ax.patches}
    assert len(colours) == 3
    assert "exposures 11, 0.6875, 0.04297 ms (sequential)" in ax.get_title(loc="left")


# -- 9. the ground truth's frequencies ---------------------------------------------------------


def test_pieces_of_a_schedule_and_what_is_built_on_it():
    pwm = PWM(frequency_hz=90.0, duty_cycle=0.5)
    s = Schedule([Constant(0.3), pwm], change_times_s=[1.0])
    assert fundamentals(s, 0.5, 2.0) == [None, 90.0]
    assert fundamentals(s, 1.5, 2.0) == [90.0] and fundamentals(s, 0.0, 0.9) == [None]
    assert s.period_s is None  # the whole schedule has none
    for light in (s, Constant(0.05) + s, 2.0 * s, Blink(s, frequency_hz=1.5)):
        parts = pieces(light, 0.5, 2.0)
        assert [(a, b) for a, b, _ in parts] == [(0.5, 1.0), (1.0, 2.0)]
        for a, b, p in parts:  # each piece is the light there
            t = np.linspace(a, b, 101)[1:-1]
            np.testing.assert_array_equal(p.value(t), light.value(t))
            assert p.integral(a, b) == pytest.approx(light.integral(a, b), rel=1e-14)
    assert fundamentals(Constant(0.05) + s, 1.2, 2.0) == [90.0]
    assert pieces(s, 1.0, 1.0)[0][2] is pwm  # a point: the segment that holds it


def _truth(start_frame: int) -> dict:
    import yaml

    d = yaml.safe_load(SCENE)
    d["measure"] = {"start_frame": start_frame}
    return RoiTruth.of(plan_render(scene_from_dict(d, name="small"))).entries


def test_ground_truth_frequency_of_the_measured_segment():
    e = _truth(7)["lamp"]  # frames 7-11 start at 233 ms: after the change at 200 ms
    assert (e["fundamental_hz"], e["apparent_frequency_hz"]) == (70.0, 10.0)
    assert e["frequency_note"] is None
    e = _truth(0)["lamp"]  # frames 0-11: the steady segment and the PWM one
    assert e["fundamental_hz"] is None and e["apparent_frequency_hz"] is None
    assert e["frequency_note"] == (
        "ROI 'lamp': no fundamental or apparent frequency: its measured stretch (frames 0-11, "
        "0 s to 0.371667 s) spans 2 segments of 'lamp' with fundamentals none (not periodic), "
        "70 Hz, so its FMI, FDI and MMP measure the changes between them (the schedule "
        "switching the light) as well as any flicker within one; measure within one segment "
        "(measure.start_frame, --start-frame) for its flicker"
    )


def test_run_json_notes_a_stretch_over_segments(tmp_path):
    text = SCENE.replace("start_frame: 7, ", "")
    out = tmp_path / "out"
    rc, _, err = run_cli(["render", str(_scene_file(tmp_path, text)), "-o", str(out), "-q"])
    assert rc == 0 and err == ""
    run = _read(out, "run.json")
    lamp = run["ground_truth"]["rois"][0]
    assert lamp["name"] == "lamp" and lamp["apparent_frequency_hz"] is None
    assert _changes(run) == [_truth(0)["lamp"]["frequency_note"]]
    # rois.json carries it too, and measure repeats it first among its notes
    assert _read(out, "rois.json")["notes"] == [_truth(0)["lamp"]["frequency_note"]]
    rc, printed, _ = run_cli(["measure", str(out), "-o", str(tmp_path / "m"), "-q"])
    assert rc == 0
    measured = _read(tmp_path / "m", "metrics.json")["notes"]
    assert measured[0] == f"render: {_truth(0)['lamp']['frequency_note']}"
    assert f"note: render: {_truth(0)['lamp']['frequency_note']}" in printed


def test_the_chart_has_the_frequency_of_every_lamp():
    entries = RoiTruth.of(plan_render(load_scene())).entries
    apparent = {70.0: 10.0, 90.5: 0.5, 145.0: 5.0, 180.5: 0.5, 301.0: 1.0, 499.0: 11.0,
                1003.0: 13.0, 1997.0: 13.0}  # fmt: skip
    lamps = {n: e for n, e in entries.items() if n.startswith("led_")}
    assert len(lamps) == 40
    for name, e in lamps.items():
        f = float(name.split("_")[1].removesuffix("hz").replace("p", "."))
        assert e["fundamental_hz"] == f, name
        assert e["apparent_frequency_hz"] == pytest.approx(apparent[f], abs=1e-9), name
        assert e["frequency_note"] is None
    for name in ("off_reference", "dc_on_reference", "background"):
        assert entries[name]["fundamental_hz"] is None and entries[name]["frequency_note"] is None
