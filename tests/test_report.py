"""The report pages as files: self-contained, the truth in their tables, readable labels, errors.

Sources: ``run.json`` and ``rois.json`` of the render (the page must show their numbers),
OpenEXR reading the render's frames (the streak images), the band period's formula
``1 / (f x line_time)``, and Python's ``html.parser`` for the page's structure. The browser
checks are in ``test_report_browser.py``.

The figures a render's page draws are captured as matplotlib figures and their tick labels read
after drawing: none may show more than 8 significant digits (the chart's constant references
vary by ~1e-15 of themselves, floating-point rounding of their exact integrals, which an axis
fitted to the data blew up to 17-digit labels), and a series constant to 1e-9 of its magnitude
says so. Progress: each pass of the page has its own label and a total equal to the items it
then reports done (the frames of the render, once per pass over them; one per figure drawn).
"""

from __future__ import annotations

import base64
import io
import json
import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

import numpy as np
import OpenEXR
import pytest
import yaml
from _cli import run_cli

from flickervideo.io.frames import open_frames
from flickervideo.render import render
from flickervideo.report.html import figures, write_report
from flickervideo.report.html.banding import band_rows, streaks
from flickervideo.report.html.overlay import display_width, place_labels
from flickervideo.report.html.sources import read_series
from flickervideo.scene import load_scene, scene_from_dict, with_frames

SCENES = Path(__file__).resolve().parents[1] / "flickervideo" / "scenes"


class _Tags(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.cells: list[tuple[str, str | None, str]] = []  # (table id, data-v, text)
        self._table: str | None = None
        self._cell: dict[str, str | None] | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append((tag, a))
        if tag == "table":
            self._table = a.get("id")
        if tag == "td":
            self._cell = a
            self._text = ""

    def handle_data(self, data):
        if self._cell is not None:
            self._text += data

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None:
            self.cells.append((self._table or "", self._cell.get("data-v"), self._text))
            self._cell = None


def _parse(page: Path) -> _Tags:
    p = _Tags()
    p.feed(page.read_text(encoding="utf-8"))
    return p


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    root = tmp_path_factory.mktemp("r")
    data = yaml.safe_load((SCENES / "traffic_light.yaml").read_text(encoding="utf-8"))
    data["camera"]["frames"] = 10
    scene = scene_from_dict(data, base=SCENES, name="traffic_light")
    folder = render(scene, root / "tl", formats=["exr", "mp4"]).folder
    return folder


def test_the_page_is_self_contained_and_references_its_video(rendered, tmp_path):
    for page in (write_report(rendered), write_report(rendered, out=tmp_path / "elsewhere.html")):
        tags = _parse(page).tags
        assert not [t for t, a in tags if t == "link" or (t == "script" and a.get("src"))]
        for tag, a in tags:
            for key in ("src", "href"):
                v = a.get(key) or ""
                assert not v.startswith(("http:", "https:", "//")), (tag, v)
                assert not v.startswith("data:video"), "videos are never embedded"
        images = [a["src"] for t, a in tags if t == "img"]
        assert images and all(s.startswith("data:image/png;base64,") for s in images)
        videos = [a["src"] for t, a in tags if t == "video"]
        assert len(videos) == 1
        assert (page.parent / unquote(videos[0])).resolve() == (rendered / "video.mp4").resolve()


def test_the_roi_table_shows_the_ground_truth(rendered):
    page = write_report(rendered)
    run = json.loads((rendered / "run.json").read_text())
    cells = [c for c in _parse(page).cells if c[0] == "roi-table"]
    gt = run["ground_truth"]["rois"]
    width = len(cells) // len(gt)
    assert width * len(gt) == len(cells) and width == 12
    for i, roi in enumerate(gt):
        row = cells[i * width : (i + 1) * width]
        assert row[0][2] == roi["name"]
        assert float(row[4][1]) == roi["fmi"]  # FMI exact, to the last digit in data-v
        assert float(row[8][1]) == roi["mmp"]


def test_a_render_without_video_shows_a_frame(tmp_path):
    data = yaml.safe_load((SCENES / "traffic_light.yaml").read_text(encoding="utf-8"))
    data["camera"]["frames"] = 4
    folder = render(scene_from_dict(data, base=SCENES), tmp_path / "r", formats=["exr"]).folder
    tags = _parse(write_report(folder)).tags
    assert not [t for t, _ in tags if t == "video"]
    assert [a for t, a in tags if t == "div" and "data-player" in a]
    assert "no video.mp4" in (folder / "report.html").read_text(encoding="utf-8")


def test_labels_of_the_chart_do_not_collide():
    scene = load_scene(SCENES / "p2020_chart.yaml")
    rois = [(r.name, r.x, r.y, r.width, r.height) for r in scene.rois]
    w, h = scene.camera.width, scene.camera.height
    font = 13.0 * w / display_width(w)
    labels = place_labels(rois, width=w, height=h, font=font)
    assert len(labels) == len(rois) == 43
    for i, a in enumerate(labels):
        assert 0 <= a.x and a.x + a.width <= w and 0 <= a.y and a.y + a.height <= h
        for b in labels[i + 1 :]:
            assert a.overlap(b) == 0, (a, b)
    assert font * display_width(w) / w == pytest.approx(13.0)  # 13 CSS px on screen


def test_band_period_and_streaks(rendered):
    assert band_rows(100.0, 59.3e-6) == pytest.approx(1 / (100 * 59.3e-6), rel=1e-15)
    assert band_rows(None, 1e-5) is None and band_rows(90.0, 0.0) is None
    boxes = {"a": (10, 40, 30, 90), "b": (0, 5, 0, 7)}
    got = streaks(open_frames(rendered), boxes)
    frames = sorted((rendered / "frames").glob("*.exr"))
    for k, path in enumerate(frames):
        y = OpenEXR.File(str(path), separate_channels=True).channels()["Y"].pixels
        for name, (r0, r1, c0, c1) in boxes.items():
            np.testing.assert_array_equal(
                got[name][:, k], y[r0:r1, c0:c1].astype(np.float64).mean(axis=1)
            )


def test_errors_are_one_line_and_write_nothing(tmp_path, rendered):
    (tmp_path / "empty").mkdir()
    cases = [
        ([str(tmp_path / "nowhere")], "no such folder"),
        ([str(tmp_path / "empty")], "not a render, measure, sweep, study or dataset folder"),
        ([str(rendered), "-o", str(tmp_path)], "is a folder"),
        ([str(rendered), "-o", str(tmp_path / "no" / "p.html")], "no such folder for the page"),
    ]
    for argv, text in cases:
        rc, out, err = run_cli(["report", *argv, "-q"])
        assert rc == 2 and out == ""
        assert err.count("\n") == 1 and text in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty"]
    assert list((tmp_path / "empty").iterdir()) == []


def test_the_cli_writes_the_page(rendered):
    page = rendered / "report.html"
    page.unlink(missing_ok=True)
    rc, out, _ = run_cli(["report", str(rendered), "-q"])
    assert rc == 0 and out.strip() == f"wrote {page}"
    text = page.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>") and "prefers-color-scheme: dark" in text
    assert not list(rendered.glob(".report.html.*"))  # written whole, no temporary left


def _cut_chart(root: Path) -> Path:
    """The chart with three of its lamps, 460 px wide, 12 frames: its constant references."""
    data = yaml.safe_load((SCENES / "p2020_chart.yaml").read_text(encoding="utf-8"))
    keep = {"led_70hz_d10", "off_reference", "dc_on_reference"}
    data["lights"] = [lp for lp in data["lights"] if lp["name"] in keep]
    data["camera"]["width"] = 460
    scene = with_frames(scene_from_dict(data, base=SCENES, name="chart_cut"), 12)
    return render(scene, root / "chart", formats=["exr"]).folder


@pytest.fixture(scope="module")
def drawn(rendered, tmp_path_factory):
    """Per page: the figures it drew (matplotlib, after drawing) and its progress phases."""
    root = tmp_path_factory.mktemp("drawn")
    hdr = yaml.safe_load((SCENES / "headlamp_hdr.yaml").read_text(encoding="utf-8"))
    hdr["camera"]["frames"] = 8
    folders = {
        "traffic_light": rendered,
        "chart_cut": _cut_chart(root),
        "headlamp_hdr": render(
            scene_from_dict(hdr, base=SCENES, name="headlamp_hdr"), root / "hdr", formats=["exr"]
        ).folder,
    }
    out = {}
    real_png = figures.png
    for name, folder in folders.items():
        figs, phases = [], []

        def png(fig, _figs=figs, **kw):
            uri = real_png(fig, **kw)  # draws the figure: its tick labels are set
            _figs.append(fig)
            return uri

        def phase(label, total, unit, _phases=phases):
            entry = {"label": label, "total": total, "unit": unit, "done": 0}
            _phases.append(entry)
            return lambda: entry.update(done=entry["done"] + 1)

        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(figures, "png", png)
            write_report(folder, out=root / f"{name}.html", progress=phase)
        out[name] = {"folder": folder, "figures": figs, "phases": phases}
    return out


def _digits(label: str) -> int:
    """The most significant digits of a number in a tick label (0 for no number)."""
    numbers = re.findall(r"(\d*\.?\d+)(?:e[-\u2212+]?\d+)?", label.replace("\u2212", "-"))
    return max((len(n.replace(".", "").lstrip("0")) for n in numbers), default=0)


def _tick_labels(fig) -> list[str]:
    """Every tick label and offset text of a drawn figure, colour bars and secondary axes too."""
    axes = list(fig.get_axes())
    axes += [child for ax in axes for child in ax.child_axes]
    out = []
    for ax in axes:
        for axis in (ax.xaxis, ax.yaxis):
            out += [t.get_text() for t in axis.get_ticklabels() if t.get_visible()]
            out.append(axis.get_offset_text().get_text())
    return [t for t in out if t]


def test_digits_counts_what_a_label_shows():
    assert _digits("1.2500000000000") == 14 and _digits("0.0001187") == 4
    assert _digits("\u22120.5") == 1 and _digits("1e\u22125") == 1 and _digits("frame 61") == 2
    assert _digits("2000") == 4 and _digits("") == 0


@pytest.mark.parametrize("name", ["traffic_light", "chart_cut", "headlamp_hdr"])
def test_no_tick_label_of_a_render_page_has_over_8_digits(drawn, name):
    page = drawn[name]
    assert len(page["figures"]) >= 3
    for fig in page["figures"]:
        labels = _tick_labels(fig)
        assert labels, fig
        worst = max(labels, key=_digits)
        assert _digits(worst) <= 8, (fig.get_suptitle(), worst)


def test_the_chart_references_are_drawn_constant(drawn):
    folder = drawn["chart_cut"]["folder"]
    truth = read_series(folder / "groundtruth.csv")
    for name, value in (("off_reference", 1.25), ("dc_on_reference", 3.75)):
        spread = np.ptp(truth[name])
        assert 0 < spread < 1e-9 * value  # the premise: rounding, not a constant, in the file
    grid = drawn["chart_cut"]["figures"][0]
    panels = {ax.get_title(): ax for ax in grid.get_axes()}
    for name, value in (("off_reference", 1.25), ("dc_on_reference", 3.75)):
        ax = panels[name]
        assert [t.get_text() for t in ax.texts] == [f"constant, value {value:g}"]
        assert ax.get_ylim() == pytest.approx((0.95 * value, 1.05 * value), rel=1e-12)


@pytest.mark.parametrize("magnitude", [7.6e-5, 0.25, 3.75, 1.0e4])
@pytest.mark.parametrize("rel", [0.0, 1e-15, 1e-12, 1e-9, 3e-9, 1e-7, 1e-5, 1e-3, 0.3])
def test_a_series_axis_shows_at_most_8_digits(magnitude, rel):
    """A series of relative range ``rel`` about ``magnitude``: constant iff rel <= 1e-9."""
    x = magnitude * (1 + rel * np.sin(np.arange(40.0)) / 2)  # range rel x magnitude, nearly
    spread = float(np.ptp(x))
    fig = figures.series_grid(["a"], 30.0, truth={"a": x}, measured={}, unit="au")
    figures.png(fig)
    (ax,) = fig.get_axes()
    assert max(_digits(t) for t in _tick_labels(fig)) <= 8
    constant = spread <= 1e-9 * float(np.abs(x).max())
    assert [t.get_text() for t in ax.texts] == (
        [f"constant, value {float(x.mean()):.6g}"] if constant else []
    )
    lo, hi = ax.get_ylim()
    assert lo <= x.min() and x.max() <= hi  # the data inside the axis


def test_an_exact_constant_and_its_float32_reading_are_one_constant():
    """0.04 exact (with rounding noise) beside float32(0.04) = 0.039999999105930328."""
    exact = 0.04 + 1e-17 * np.sin(np.arange(30.0))
    read = np.full(30, np.float32(0.04), dtype=np.float64)
    assert 0 < abs(read[0] - 0.04) < 1e-7 * 0.04  # two constants, not one
    lo, hi, label = figures.value_limits(exact, read)
    assert (lo, hi) == pytest.approx((0.038, 0.042), rel=1e-6)
    assert label == "constant, value 0.04"
    assert figures.value_limits(np.full(4, 2.0), np.full(4, 2.5))[2] == "constant, values 2, 2.5"
    assert figures.value_limits(exact, read * (1 + 1e-3 * np.sin(np.arange(30.0))))[2] is None
    assert figures.value_limits(np.full(3, 0.0)) == (-1.0, 1.0, "constant, value 0")
    assert figures.value_limits(None, np.array([np.nan])) is None


def test_the_steady_lamps_of_the_traffic_light_are_drawn_constant(drawn):
    """amber and green are constant lamps: exact and measured (float32 frames) both flat."""
    grid = drawn["traffic_light"]["figures"][0]
    panels = {ax.get_title(): ax for ax in grid.get_axes()}
    for name in ("amber", "green"):
        (label,) = [t.get_text() for t in panels[name].texts]
        assert label.startswith("constant, value "), label
        value = float(label.removeprefix("constant, value "))
        assert panels[name].get_ylim() == pytest.approx((0.95 * value, 1.05 * value), rel=1e-6)
    assert not panels["red"].texts  # it flickers


def test_each_pass_of_the_page_has_its_own_count(drawn):
    for name, page in drawn.items():
        frames = open_frames(page["folder"]).n_frames
        phases = page["phases"]
        assert [p["done"] for p in phases] == [p["total"] for p in phases], name
        got = [(p["label"], p["total"], p["unit"]) for p in phases]
        head = [("measuring frames", frames, "frame"), ("banding images", frames, "frame")]
        assert got[:2] == head, name
        assert got[-1] == ("figures", len(page["figures"]), "figure"), name
        if name == "headlamp_hdr":  # the frames up to the one whose exposures are shown
            (label, total, unit) = got[2]
            assert label == "exposure frames" and 1 <= total <= frames and unit == "frame"
        else:
            assert len(got) == 3, name


def test_the_cli_shows_a_line_per_pass(rendered):
    rc, _, err = run_cli(["report", str(rendered)])
    assert rc == 0
    frames = open_frames(rendered).n_frames
    name = rendered.name
    for label, total, unit in (
        ("measuring frames", frames, "frames"),
        ("banding images", frames, "frames"),
        ("figures", 10, "figures"),  # series, timing, and 2 of each of the 4 lights
    ):
        lines = [ln for ln in err.splitlines() if ln.startswith(f"report {name}: {label}: ")]
        assert lines[0].startswith(f"report {name}: {label}: 0/{total} {unit} ")
        assert lines[-1].startswith(f"report {name}: {label}: {total}/{total} {unit} ")
        assert all(f"/{total} {unit} " in ln for ln in lines)  # one total per line, all along


def test_a_figure_is_drawn_once_into_the_png_savefig_makes(monkeypatch):
    """``figures.png`` draws a constrained figure once; ``savefig`` gives the same bytes.

    ``savefig`` lays a figure with a layout engine out in a draw of its own (rendering
    disabled) before the draw that makes the pixels; the page's figures need only the second.
    The streak figure has a colour bar and the series grid a legend outside the axes, the
    constrained layout's hardest cases here.
    """
    from matplotlib.figure import Figure

    streak = np.add.outer(np.sin(np.arange(24.0) / 3), np.cos(np.arange(8.0)))
    makers = [
        lambda: figures.streak_figure(streak, r0=5, fps=30.0, name="led", unit="au"),
        lambda: figures.series_grid(["a", "b"], 30.0, truth={"a": streak[0], "b": streak[1]},
                                    measured={"a": streak[2]}, unit="au"),
    ]  # fmt: skip
    real_draw = Figure.draw
    draws: list[Figure] = []

    def draw(self, renderer):
        draws.append(self)
        return real_draw(self, renderer)

    for make in makers:
        buf = io.BytesIO()
        make().savefig(buf, format="png", dpi=100, facecolor="white")
        draws.clear()
        with monkeypatch.context() as mp:
            mp.setattr(Figure, "draw", draw)
            uri = figures.png(make())
        assert len(draws) == 1
        assert base64.b64decode(uri.removeprefix("data:image/png;base64,")) == buf.getvalue()
