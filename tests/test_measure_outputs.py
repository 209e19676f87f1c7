"""What ``measure`` shows and where it writes: plug-in metrics, zero against missing, names, ROIs.

Where the expected values come from:

- **a plug-in metric** (``--metric plugin.py:pmod``): its values are recomputed here from the
  measurement's own ``timeseries.csv`` (read with :mod:`csv`), (max - min) / mean of each ROI's
  measured frames, and must appear in ``metrics.json``, in the printed table (4 significant
  digits), as a panel of ``metrics.png`` (the figure's artists, by the ids the module gives
  them) and as a column of the report page (the HTML parsed with :mod:`html.parser`);
- **zero against missing**: a computed 0 must be a thin mark written ``0``, a missing value a
  hatched band written ``n/a``, and the figure must carry a key saying which is which
  (``flickervideo.measure.plots``' docstring);
- **default names**: the rule of ``flickervideo.measure.report``'s docstring (a folder by its
  name, a file by its folder's name and its stem, one safe path component); the README's
  example ``outputs/traffic_light/video.mp4`` -> ``outputs/measure/traffic_light_video``;
- **replacing**: README "Safety and limits": an earlier measurement of the same input is
  replaced without asking; one of another input needs ``--overwrite``, refused in one line
  naming both inputs, exit status 2, the folder untouched;
- **a render's video**: measured without ``--rois``, it takes the ``rois.json`` beside it (its
  ROIs and measurement settings, as the render folder itself would), with a note saying so; a
  copy of the video away from its render still needs ``--rois``.
"""

from __future__ import annotations

import csv
import json
import shutil
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from _cli import run_cli
from matplotlib.lines import Line2D

from flickervideo.measure import MeasureOptions, MeasureResult, measure, open_measurement
from flickervideo.measure.plots import metrics_figure
from flickervideo.measure.report import default_output
from flickervideo.metrics.roi import ROI, ROISeries
from flickervideo.report.html import write_report

SCENE = """\
name: {name}
camera: {{width: 32, height: 24, fps: 30, frames: 8, exposure_ms: 5}}
background: {{level: 0.1}}
lights:
  - name: a
    rect: [4, 4, 12, 10]
    source:  # at its off level over the off stretch, frames 0-1 (rows end by 50 ms)
      kind: schedule
      change_times_s: [0.06]
      lights:
        - {{kind: constant, level: 0.2}}
        - {{kind: pwm, frequency_hz: {f}, duty_cycle: 0.3, offset: 0.2, contrast: 1}}
  - name: steady
    rect: [18, 4, 10, 10]
    source: {{kind: constant, level: 0.5}}
measure: {{start_frame: 2, reference_off_frames: [0, 2]}}
output:
  formats: [exr, mp4]
  video: {{preset: ultrafast}}
"""
PLUGIN = """\
import numpy as np


def pmod(x, ctx):
    return {"pmod": (x.max(axis=0) - x.min(axis=0)) / x.mean(axis=0),
            "pzero": np.zeros(x.shape[1:])}
"""


@pytest.fixture(scope="module")
def renders(tmp_path_factory):
    """Two short renders (exr, mp4) of the same scene at two frequencies: folders a/ and b/."""
    root = tmp_path_factory.mktemp("renders")
    out = {}
    for name, f in (("a", 70), ("b", 90)):
        scene = root / f"{name}.yaml"
        scene.write_text(SCENE.format(name=name, f=f), encoding="utf-8")
        rc, _, err = run_cli(["render", str(scene), "-o", str(root / name), "-q"])
        assert rc == 0, err
        out[name] = root / name
    (root / "plugin.py").write_text(PLUGIN, encoding="utf-8")
    out["plugin"] = root / "plugin.py"
    return out


def _series(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "frame"}


class _Table(HTMLParser):
    """The header and body cells of the table with id ``roi-table``."""

    def __init__(self) -> None:
        super().__init__()
        self.inside = False
        self.cell: list[str] | None = None
        self.head: list[str] = []
        self.rows: list[list[str]] = []

    def handle_starttag(self, tag, attrs):
        if tag == "table" and dict(attrs).get("id") == "roi-table":
            self.inside = True
        elif self.inside and tag == "tr":
            self.rows.append([])
        elif self.inside and tag in ("th", "td"):
            self.cell = []

    def handle_endtag(self, tag):
        if tag == "table":
            self.inside = False
        elif self.inside and tag in ("th", "td") and self.cell is not None:
            (self.head if tag == "th" else self.rows[-1]).append("".join(self.cell))
            self.cell = None

    def handle_data(self, data):
        if self.cell is not None:
            self.cell.append(data)


# ---------------------------------------------------------------------------------------------
# a plug-in metric is shown everywhere


def test_a_plugin_metric_is_in_the_table_the_figure_and_the_page(renders, tmp_path):
    out = tmp_path / "m"
    argv = ["measure", str(renders["a"]), "-o", str(out), "--metric", f"{renders['plugin']}:pmod"]
    rc, stdout, err = run_cli(argv)
    assert rc == 0, err
    rec = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert rec["extra_metrics"] == ["pmod", "pzero"]
    series = _series(out / "timeseries.csv")
    want = {}
    for r in rec["rois"]:
        x = series[r["name"]][rec["start_frame"] :]
        want[r["name"]] = (x.max() - x.min()) / x.mean()
        assert r["pmod"] == pytest.approx(want[r["name"]], rel=1e-12)
        assert r["pzero"] == 0.0
    # the printed table: a column per output, after MMP
    lines = stdout.splitlines()
    assert lines[0].split() == ["ROI", "FMI", "FDI", "MMP", "pmod", "pzero", "saturated"]
    for line, r in zip(lines[1:], rec["rois"], strict=False):
        cells = line.split()
        assert cells[0] == r["name"]
        assert float(cells[4]) == pytest.approx(want[r["name"]], rel=1e-3) and cells[5] == "0"
    # the figure: a panel per output, beside the built-ins'
    src, rois, opts = open_measurement(renders["a"])
    result = measure(src, rois, opts, metrics=[f"{renders['plugin']}:pmod"])
    fig = metrics_figure(result)
    assert [ax.get_gid() for ax in fig.axes] == ["fmi", "fdi", "mmp", "pmod", "pzero"]
    pm = fig.axes[3]
    widths = sorted(p.get_width() for p in pm.patches)
    assert widths == pytest.approx(sorted(want.values()), rel=1e-9)  # not clipped to [0, 1]
    assert pm.get_xlim()[1] >= max(want.values())
    zeros = [t.get_text() for t in fig.axes[4].texts if t.get_gid() == "zero"]
    assert zeros == ["0"] * len(rois)
    # the report page: a column per output, the values of metrics.json
    write_report(out)
    table = _Table()
    table.feed((out / "report.html").read_text(encoding="utf-8"))
    assert "pmod" in table.head and "pzero" in table.head
    at = table.head.index("pmod")
    body = [row for row in table.rows if row]
    assert [float(row[at]) for row in body] == pytest.approx([want[r["name"]] for r in
                                                               rec["rois"]], rel=1e-3)  # fmt: skip


def _result(entries, extra=None):
    names = [e["name"] for e in entries]
    rois = tuple(ROI(name=n, x=0, y=0, width=2, height=2) for n in names)
    mean = np.ones((10, len(names)))
    source = {"input": "x", "channel": "Y", "x_ref_off": "frames 0..4", "x_ref_on": "segment mean",
              "transfer": "linear", "linearized": None}  # fmt: skip
    if extra:
        source["extra_metrics"] = extra
    opts = MeasureOptions(reference_off_frames=(0, 5), start_frame=5)
    return MeasureResult(source, opts, ROISeries(rois, mean, mean), entries, [])


def _with_gid(ax, gid):
    return [a for a in ax.get_children() if getattr(a, "get_gid", lambda: None)() == gid]


def test_a_computed_zero_does_not_look_like_a_missing_value():
    entries = [
        {"name": "zero", "fmi": 0.0, "fdi": 0.0, "mmp": 0.5, "q": 0.0},
        {"name": "missing", "fmi": float("nan"), "fdi": None, "mmp": 0.5, "q": None},
        {"name": "some", "fmi": 0.4, "fdi": 1.0, "mmp": 0.5, "q": 3.0},
    ]
    fig = metrics_figure(_result(entries, ["q"]))
    for ax in (fig.axes[0], fig.axes[1], fig.axes[3]):  # FMI, FDI and the plug-in's q
        zero = _with_gid(ax, "zero")
        assert any(isinstance(a, Line2D) and a.get_xdata()[0] == 0.0 for a in zero)  # a mark ...
        assert [a.get_text() for a in zero if hasattr(a, "get_text")] == ["0"]  # ... and "0"
        assert not any(a.get_gid() == "zero" for a in ax.texts if a.get_position()[1] != 0)
        missing = _with_gid(ax, "missing")  # the one missing row: a hatched band over the axis
        assert len(missing) == 1 and missing[0].get_hatch() and not missing[0].get_fill()
        assert missing[0].get_y() + missing[0].get_height() / 2 == 1
        assert [t.get_text() for t in ax.texts if t.get_gid() == "nan"] == ["n/a"]
    key = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any("0 included" in t for t in key) and any(t.startswith("n/a") for t in key)
    plain = metrics_figure(_result([{"name": "a", "fmi": 0.4, "fdi": 1.0, "mmp": 0.5}]))
    assert not any(_with_gid(ax, g) for ax in plain.axes for g in ("zero", "missing"))


def test_mmp_of_zero_on_a_steady_lamp_is_marked_not_blank(renders, tmp_path):
    """A steady lamp measured with the segment mean: FMI 0, the smallest possible flicker."""
    src, rois, opts = open_measurement(renders["a"])
    result = measure(src, rois, opts)
    steady = next(r for r in result.rois if r["name"] == "steady")
    assert steady["fmi"] == pytest.approx(0.0, abs=1e-6)
    fmi = metrics_figure(result).axes[0]
    row = [r["name"] for r in result.rois].index("steady")
    assert any(t.get_position()[1] == row for t in fmi.texts if t.get_gid() == "zero")


# ---------------------------------------------------------------------------------------------
# default names, one per input


@pytest.mark.parametrize(
    ("given", "want"),
    [
        ("outputs/traffic_light/video.mp4", "traffic_light_video"),
        ("outputs/traffic_light/video_lossless.mkv", "traffic_light_video_lossless"),
        ("shots/frame_*.png", "shots_frame"),
        ("shots/*.png", "shots"),
        ("my clips/héllo wörld.mov", "my_clips_h_llo_w_rld"),
        ("/clip.mp4", "clip"),
        ("-x/.hidden.mp4", "x_.hidden"),
    ],
)
def test_default_names_are_unique_per_input_and_one_safe_component(given, want):
    got = default_output(given)
    assert got == Path("outputs") / "measure" / want
    assert len(got.parts) == 3 and got.name[0].isalnum()


def test_a_folder_is_named_by_itself(renders, monkeypatch):
    assert default_output(renders["a"]) == Path("outputs/measure/a")
    monkeypatch.chdir(renders["a"])
    assert default_output(".") == Path("outputs/measure/a")


def test_two_renders_videos_measure_into_two_folders(renders, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    shutil.copytree(renders["a"], "traffic_light")
    shutil.copytree(renders["b"], "chart")
    for name in ("traffic_light", "chart"):
        rc, stdout, err = run_cli(["measure", f"{name}/video.mp4", "--rois", f"{name}/rois.json"])
        assert rc == 0, err
        wrote = f"wrote outputs/measure/{name}_video/ (timeseries.csv, metrics.json, "
        assert stdout.endswith(wrote + "timeseries.png, metrics.png, rois.png)\n")
    for name in ("traffic_light", "chart"):
        rec = json.loads(Path(f"outputs/measure/{name}_video/metrics.json").read_text())
        assert rec["input"] == f"{name}/video.mp4"
    assert sorted(p.name for p in Path("outputs/measure").iterdir()) == [
        "chart_video",
        "traffic_light_video",
    ]


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_a_measurement_of_another_input_is_replaced_only_with_overwrite(renders, tmp_path):
    out = tmp_path / "m"
    a, b = renders["a"] / "video.mp4", renders["b"] / "video.mp4"
    rois = ["--rois", str(renders["a"] / "rois.json"), "-q", "-o", str(out)]  # the same ROIs
    assert run_cli(["measure", str(a), *rois])[0] == 0
    before = _tree(out)
    assert run_cli(["measure", str(a), *rois])[0] == 0  # the same input: replaced
    assert json.loads((out / "metrics.json").read_text())["input"] == str(a)
    rc, stdout, err = run_cli(["measure", str(b), *rois])
    assert rc == 2 and stdout == ""
    assert err == (
        f"flickervideo: error: {out}: holds the measurement of {a}, not of {b}; pass "
        "--overwrite to replace it, or choose another output folder\n"
    )
    assert _tree(out).keys() == before.keys()
    assert json.loads((out / "metrics.json").read_text())["input"] == str(a)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # nothing left
    assert run_cli(["measure", str(b), *rois, "--overwrite"])[0] == 0
    assert json.loads((out / "metrics.json").read_text())["input"] == str(b)


# ---------------------------------------------------------------------------------------------
# a render's video brings its ROIs


def test_a_renders_video_is_measured_with_the_rois_beside_it(renders, tmp_path):
    r = renders["a"]
    out = tmp_path / "m"
    rc, stdout, err = run_cli(["measure", str(r / "video.mp4"), "-o", str(out)])
    assert rc == 0, err
    note = (
        f"ROIs from {r / 'rois.json'}, the ROI file of the render that wrote video.mp4, with "
        "its measurement settings (--rois ROIS.json measures others)"
    )
    assert f"note: {note}" in stdout.splitlines()
    rec = json.loads((out / "metrics.json").read_text(encoding="utf-8"))
    assert note in rec["notes"]
    said = json.loads((r / "rois.json").read_text(encoding="utf-8"))
    assert [x["name"] for x in rec["rois"]] == [x["name"] for x in said["rois"]]
    assert rec["start_frame"] == 2 and rec["x_ref_off"] == "mean of each ROI over frames 0..1"
    assert all(x["saturated"] is False for x in rec["rois"])  # run.json: code 255 is no clip
    # the folder and its video give the same ROIs and settings
    folder = json.loads(run_cli(["measure", str(r), "--json", "-o", str(tmp_path / "f")])[1])
    assert [x["name"] for x in folder["rois"]] == [x["name"] for x in rec["rois"]]
    assert folder["references"]["x_ref_off"] == rec["x_ref_off"]


def test_a_copied_video_without_its_render_still_needs_rois(renders, tmp_path):
    copy = tmp_path / "clip.mp4"
    shutil.copyfile(renders["a"] / "video.mp4", copy)
    shutil.copyfile(renders["a"] / "rois.json", tmp_path / "rois.json")  # no run.json beside it
    rc, _, err = run_cli(["measure", str(copy), "-q", "-o", str(tmp_path / "m")])
    assert rc == 2 and err.startswith(f"flickervideo: error: {copy}: no ROI file: pass --rois")
    assert not (tmp_path / "m").exists()
