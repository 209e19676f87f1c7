"""The report pages as files: self-contained, the truth in their tables, readable labels, errors.

Sources: ``run.json`` and ``rois.json`` of the render (the page must show their numbers),
OpenEXR reading the render's frames (the streak images), the band period's formula
``1 / (f x line_time)``, and Python's ``html.parser`` for the page's structure. The browser
checks are in ``test_report_browser.py``.
"""

from __future__ import annotations

import json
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
from flickervideo.report.html import write_report
from flickervideo.report.html.banding import band_rows, streaks
from flickervideo.report.html.overlay import display_width, place_labels
from flickervideo.scene import load_scene, scene_from_dict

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
