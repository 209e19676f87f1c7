"""A render page measures the best output its render wrote: EXR frames, else the MKV, else the MP4.

Where the expected values come from:

- **the measured numbers**: ``flickervideo measure`` of the same file (``video.mp4``,
  ``video_lossless.mkv``) run here on the command line, its ``metrics.json`` read with
  :mod:`json`: every FMI, FDI, MMP and saturation flag of the page's ROI table must be that
  number to the last digit (the table's ``data-v``), and the measured series drawn on the page
  must be measure's ``timeseries.csv`` (read with :mod:`csv`) in run.json's unit: times the
  white ``run.json`` records (``outputs``: the MKV's codes over 65535, the MP4's decoded values
  over 1);
- **how close a video's numbers are**: the README ("Which input gives which numbers"): the MP4's
  FMI within about 0.01 of the exact one, the MKV's within 16-bit rounding;
- **the banding view**: the MP4 decoded independently here, with PyAV (bgr24), OpenCV's BT.601
  luma and colour-science's sRGB decoding (IEC 61966-2-1), each row's mean over the light's
  columns: the page's streak images must be those values;
- **an EXR render's page**: the pages stored in ``tests/data/report_pages/`` by the code before
  the page learnt to read videos (``tests/_page_golden.py``), which it must still make.
"""

from __future__ import annotations

import csv
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import av
import colour
import cv2
import numpy as np
import pytest
from _cli import run_cli
from _page_golden import CASES, STORED, build, render_case

from flickervideo.report.html import banding, figures, write_report


class _Table(HTMLParser):
    """The ROI table (rows of (text, data-v)), the overview's facts and the notes."""

    def __init__(self) -> None:
        super().__init__()
        self.rows: list[list[tuple[str, str | None]]] = []
        self.facts: dict[str, str] = {}
        self.notes: list[str] = []
        self._in: str | None = None
        self._v: str | None = None
        self._text = ""
        self._key = ""
        self._table = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._table = a.get("id") == "roi-table"
        if tag == "tr" and self._table:
            self.rows.append([])
        if tag in ("td", "dt", "dd", "li"):
            self._in, self._v, self._text = tag, a.get("data-v"), ""

    def handle_data(self, data):
        if self._in:
            self._text += data

    def handle_endtag(self, tag):
        if tag != self._in:
            return
        if tag == "td" and self._table:
            self.rows[-1].append((self._text, self._v))
        elif tag == "dt":
            self._key = self._text
        elif tag == "dd":
            self.facts[self._key] = self._text
        elif tag == "li":
            self.notes.append(self._text)
        self._in = None


def _parse(page: Path) -> _Table:
    p = _Table()
    p.feed(page.read_text(encoding="utf-8"))
    p.rows = [r for r in p.rows if r]
    return p


@pytest.fixture(scope="module")
def videos(tmp_path_factory):
    """The au patch scene rendered to MP4 only and to MKV only, with a page and measure each."""
    root = tmp_path_factory.mktemp("videos")
    out = {}
    real_png, real_streaks = figures.png, banding.streaks
    for fmt, name in (("mp4", "video.mp4"), ("mkv", "video_lossless.mkv")):
        folder = render_case("patch_exr_mp4", root / fmt, formats=[fmt])
        assert sorted(p.name for p in folder.iterdir()) == sorted(
            ["run.json", "rois.json", "groundtruth.csv", name]
        )
        drawn, streaks = [], []

        def png(fig, _drawn=drawn, **kw):
            _drawn.append(fig)
            return real_png(fig, **kw)

        def streak(src, boxes, _seen=streaks, **kw):
            got = real_streaks(src, boxes, **kw)
            _seen.append((boxes, got))
            return got

        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(figures, "png", png)
            mp.setattr(banding, "streaks", streak)
            rc, _, err = run_cli(["report", str(folder), "-q"])
        assert (rc, err) == (0, ""), err
        m = root / f"measure_{fmt}"
        rc, _, err = run_cli(["measure", str(folder / name), "-o", str(m)])
        assert rc == 0, err
        out[fmt] = {"folder": folder, "file": folder / name, "measure": m, "figures": drawn,
                    "streaks": streaks}  # fmt: skip
    return out


@pytest.mark.parametrize("fmt", ["mp4", "mkv"])
def test_a_video_only_render_page_shows_what_measure_measures(videos, fmt):
    v = videos[fmt]
    page = _parse(v["folder"] / "report.html")
    metrics = json.loads((v["measure"] / "metrics.json").read_text(encoding="utf-8"))
    got = {row[0][0]: row for row in page.rows}
    assert list(got) == [e["name"] for e in metrics["rois"]] == ["led", "off", "on"]
    for e in metrics["rois"]:
        row = got[e["name"]]
        for col, key in ((5, "fmi"), (7, "fdi"), (9, "mmp")):
            if e[key] is None:  # undefined (FDI of a steady patch): a dash, no value
                assert row[col] == ("–", None), (e["name"], key, row[col])
                continue
            assert float(row[col][1]) == e[key], (e["name"], key)  # to the last digit
        assert row[11][0] == ("yes" if e["saturated"] else "no")
    assert Path(metrics["input"]) == v["file"]


def test_the_page_names_its_source_and_what_it_means(videos):
    mp4, mkv = (_parse(videos[f]["folder"] / "report.html") for f in ("mp4", "mkv"))
    assert mp4.facts["measured on"] == "video.mp4"
    assert mkv.facts["measured on"] == "video_lossless.mkv"
    (said,) = [n for n in mp4.notes if n.startswith("measured on video.mp4: ")]
    assert "8-bit sRGB display codes" in said and "decoded to linear light" in said
    assert "FMI within about 0.01" in said and "Which input gives which numbers" in said
    (said,) = [n for n in mkv.notes if n.startswith("measured on video_lossless.mkv: ")]
    assert "16-bit codes linear in the signal" in said and "white 3.75 au" in said
    assert any(n.startswith("measured: linearized: sRGB codes decoded") for n in mp4.notes)
    text = (videos["mp4"]["folder"] / "report.html").read_text(encoding="utf-8")
    assert "measured: measure on video.mp4." in text  # the table's caption


@pytest.mark.parametrize(("fmt", "tolerance"), [("mp4", 0.01), ("mkv", 1e-4)])
def test_a_video_s_fmi_is_as_close_as_the_readme_says(videos, fmt, tolerance):
    page = _parse(videos[fmt]["folder"] / "report.html")
    for row in page.rows:
        exact, measured = float(row[4][1]), float(row[5][1])
        assert abs(measured - exact) < tolerance, (row[0][0], exact, measured)


def _timeseries(path: Path) -> dict[str, np.ndarray]:
    with path.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "frame"}


@pytest.mark.parametrize(("fmt", "top"), [("mp4", 1.0), ("mkv", 65535.0)])
def test_the_measured_series_is_drawn_in_the_render_s_unit(videos, fmt, top):
    v = videos[fmt]
    run = json.loads((v["folder"] / "run.json").read_text(encoding="utf-8"))
    entry = run["outputs"][v["file"].name]
    white = entry["display_white_au" if fmt == "mp4" else "white_au"]
    series = _timeseries(v["measure"] / "timeseries.csv")
    grid = v["figures"][0]
    panels = {ax.get_title(): ax for ax in grid.get_axes() if ax.get_title()}
    assert sorted(panels) == ["led", "off", "on"]
    for name, ax in panels.items():
        (line,) = [ln for ln in ax.get_lines() if ln.get_label() == "measured"]
        np.testing.assert_allclose(line.get_ydata(), series[name] * white / top, rtol=1e-12)
    assert grid.get_axes()[0].get_ylabel() == "au"


def _decoded_rows(path: Path, box: tuple[int, int, int, int]) -> np.ndarray:
    """(rows, frames) row means over the box of the MP4, decoded here: luma, then sRGB."""
    r0, r1, c0, c1 = box
    out = []
    with av.open(str(path)) as c:
        for f in c.decode(video=0):
            luma = cv2.cvtColor(f.to_ndarray(format="bgr24"), cv2.COLOR_BGR2GRAY)
            linear = colour.models.eotf_sRGB(luma.astype(np.float64) / 255.0)
            out.append(linear[r0:r1, c0:c1].mean(axis=1))
    return np.array(out).T


def test_the_banding_view_reads_the_measured_video(videos):
    v = videos["mp4"]
    ((boxes, got),) = v["streaks"]  # one pass over the frames, of the MP4
    assert sorted(boxes) == ["led", "off", "on"]
    for name, box in boxes.items():
        np.testing.assert_allclose(got[name], _decoded_rows(v["file"], box), rtol=1e-12)


def test_a_physical_render_without_exr_says_what_needs_them(tmp_path):
    folder = render_case("hdr_exr", tmp_path, formats=["mp4"])
    page = write_report(folder)
    parsed = _parse(page)
    assert parsed.facts["measured on"] == "video.mp4"
    assert any("tone-mapped for display" in n for n in parsed.notes)
    (need,) = [n for n in parsed.notes if n.startswith("each raw exposure of a frame")]
    assert "need the EXR frames" in need and "this render holds video.mp4" in need
    text = page.read_text(encoding="utf-8")
    assert "each raw exposure over its saturation" not in text  # no panels of raw exposures
    assert [r[0][0] for r in parsed.rows] == ["headlamp", "background"]


def test_a_render_folder_without_any_output_is_refused_in_one_line(tmp_path):
    folder = render_case("patch_exr_mp4", tmp_path, formats=["mp4"])
    (folder / "video.mp4").unlink()
    rc, out, err = run_cli(["report", str(folder), "-q"])
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert "without an output to measure" in err and "video.mp4" in err
    assert not (folder / "report.html").exists()


@pytest.mark.parametrize("name", list(CASES))
def test_an_exr_render_s_page_is_the_one_stored(name, tmp_path):
    """Every word, number and figure size as the page was before it read videos."""
    got = build(name, tmp_path)
    want = (STORED / f"{name}.html").read_text(encoding="utf-8")
    assert re.findall(r"png:\d+x\d+", got) == re.findall(r"png:\d+x\d+", want)
    assert got == want
