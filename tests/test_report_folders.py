"""The pages of a study folder and of a dataset folder, as files.

Where the expected values come from:

- **the study page**: the folder ``flickervideo study p2020`` wrote, read here independently:
  ``results.csv`` with :mod:`csv` (every row and value must be in the page's table),
  ``study.json``'s list of figures (each PNG inlined byte for byte), ``summary.md``'s headings
  and tables (each heading and each table cell must be on the page, as HTML);
- **the dataset page**: ``index/`` read with ``pyarrow.parquet`` (every row and value in the
  table); each configuration's link must resolve, relative to the page, to its render's
  ``report.html`` where one is made and to its render folder otherwise (the page's docstring);
- **the metric maps**: a grid's cells are the metric of the configuration with those values
  (checked against each render's own ``run.json``), a map's cells the mean over the other keys
  (computed here by hand from rows made up for the test), NaN and missing values hatched
  ``n/a``;
- **the Markdown**: CommonMark's rules for ATX headings, emphasis, code spans and GitHub's pipe
  tables, on the constructs ``summary.md`` uses.
"""

from __future__ import annotations

import base64
import csv
import html
import itertools
import json
import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml
from _cli import run_cli

from flickervideo.report.html import folder_kind, write_report
from flickervideo.report.html.maps import axis_values, map_figure, metric_grid
from flickervideo.report.html.markdown import markdown_html

STUDY_ARGS = ["--frequencies", "70,415", "--duty-cycles", "0.1,0.5", "--exposures-ms", "5,11",
              "--frames", "30"]  # fmt: skip
SCENE = {
    "name": "patch",
    "seed": 3,
    "camera": {"width": 40, "height": 30, "fps": 30, "frames": 6, "exposure_ms": 5},
    "background": {"level": 0.05},
    "measure": {"reference_off_roi": "off", "reference_on_roi": "on"},
    "lights": [
        {"name": "led", "rect": [2, 2, 20, 26],
         "source": {"kind": "pwm", "frequency_hz": 145, "duty_cycle": 0.25, "edge": "rc",
                    "hlc": 0.001, "offset": 0.25, "contrast": 0.5}},
        {"name": "off", "rect": [26, 2, 12, 12], "source": {"kind": "constant", "level": 0.25}},
        {"name": "on", "rect": [26, 16, 12, 12], "source": {"kind": "constant", "level": 0.75}},
    ],
}  # fmt: skip
AXES = {"lights[name=led].source.frequency_hz": [90.5, 301], "camera.exposure_ms": [11, 1]}
PLUGIN = "import numpy as np\n\n\ndef spread(x, ctx):\n    return np.ptp(x, axis=0)\n"


class _Page(HTMLParser):
    """Tables (by id: header, rows of (text, data-v, href)), images, headings, links."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, tuple[list[str], list[list[tuple[str, str | None, str | None]]]]]
        self.tables = {}
        self.images: list[str] = []
        self.headings: list[tuple[str, str]] = []
        self._table: str | None = None
        self._cell: dict[str, str | None] | None = None
        self._head: str | None = None
        self._text = ""
        self._href: str | None = None
        self._n = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._n += 1
            self._table = a.get("id") or f"table{self._n}"
            self.tables[self._table] = ([], [])
        elif tag == "tr" and self._table:
            self.tables[self._table][1].append([])
        elif tag in ("td", "th"):
            self._cell, self._text, self._href = a, "", None
        elif tag == "a" and self._cell is not None:
            self._href = a.get("href")
        elif tag == "img":
            self.images.append(a.get("src") or "")
        elif re.fullmatch(r"h[1-6]", tag):
            self._head, self._text = tag, ""

    def handle_data(self, data):
        if self._cell is not None or self._head is not None:
            self._text += data

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None and self._table:
            head, rows = self.tables[self._table]
            if tag == "th":
                head.append(self._text)
            else:
                rows[-1].append((self._text, self._cell.get("data-v"), self._href))
            self._cell = None
        elif tag == "table":
            self._table = None
        elif self._head == tag:
            self.headings.append((tag, self._text))
            self._head = None


def _parse(path: Path) -> _Page:
    p = _Page()
    p.feed(path.read_text(encoding="utf-8"))
    return p


def _body(p: _Page, ident: str) -> list[list[tuple[str, str | None, str | None]]]:
    return [r for r in p.tables[ident][1] if r]


def _number(cell: tuple[str, str | None, str | None]) -> float:
    return float(cell[1] if cell[1] else cell[0])


# ---------------------------------------------------------------------------------------------
# the study


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "p2020"
    rc, _, err = run_cli(["study", "p2020", "-o", str(out), *STUDY_ARGS, "-q"])
    assert rc == 0, err
    rc, stdout, err = run_cli(["report", str(out), "-q"])
    assert (rc, err, stdout) == (0, "", f"wrote {out / 'report.html'}\n")
    return out


def test_study_and_dataset_folders_are_kinds_of_report(study, dataset):
    assert folder_kind(study) == "study" and folder_kind(dataset) == "dataset"


def test_the_study_page_holds_every_result(study):
    with open(study / "results.csv", newline="", encoding="utf-8") as fh:
        lines = list(csv.reader(fh))
    page = _parse(study / "report.html")
    head, _ = page.tables["results-table"]
    body = _body(page, "results-table")
    assert head == lines[0] and len(body) == len(lines) - 1 == 8
    for row, want in zip(body, lines[1:], strict=True):
        for got, text in zip(row, want, strict=True):
            if text in ("True", "False"):
                assert got[0] == ("yes" if text == "True" else "no")
            elif re.fullmatch(r"[-+0-9.eE]+|inf|nan", text):
                assert _number(got) == pytest.approx(float(text), rel=1e-12, nan_ok=True)
            else:
                assert got[0] == text


def test_the_study_page_inlines_the_papers_figures(study):
    figures = json.loads((study / "study.json").read_text(encoding="utf-8"))["figures"]
    page = _parse(study / "report.html")
    inlined = [base64.b64decode(src.split(",", 1)[1]) for src in page.images]
    assert len(figures) == 11 and len(inlined) == len(figures)
    assert sorted(inlined) == sorted((study / f).read_bytes() for f in figures)
    text = (study / "report.html").read_text(encoding="utf-8")
    assert "Fig. 7 (fig07_fmi_5ms.png): FMI against frequency" in text
    assert "exposure 11 ms, 415 Hz, duty cycle 50 %" in text  # fig05's name in words


def test_the_study_page_renders_the_summary(study):
    md = (study / "summary.md").read_text(encoding="utf-8")
    page = _parse(study / "report.html")
    want = [("h" + str(len(m.group(1)) + 2), m.group(2))
            for m in re.finditer(r"^(#+) (.*)$", md, re.M)]  # fmt: skip
    got = [h for h in page.headings if h[0] not in ("h1", "h2")]
    assert got == [(t, re.sub(r"[`*]", "", s)) for t, s in want]
    tables = [t for k, t in page.tables.items() if k.startswith("table")]  # the summary's
    md_rows = [line for line in md.splitlines() if line.startswith("| ") and "---" not in line]
    assert len(tables) == len(re.findall(r"^\| --- \|", md, re.M)) == 2
    cells = [c[0] for _, rows in tables for r in rows for c in r] + [
        h for head, _ in tables for h in head
    ]
    for line in md_rows:
        for c in line.strip("| ").split(" | "):
            assert c in cells
    assert "<code>mmp_on_level</code>" in (study / "report.html").read_text(encoding="utf-8")


def test_a_study_is_run_again_over_its_folder_with_its_page(study, tmp_path):
    """The page ``report`` adds is the study's own: a re-run replaces the folder, unasked."""
    rc, _, err = run_cli(["study", "p2020", "-o", str(study), *STUDY_ARGS, "-q"])
    assert (rc, err) == (0, "")
    assert not (study / "report.html").exists()  # replaced whole, the old page with it
    assert run_cli(["report", str(study), "-q"])[0] == 0


def test_markdown_of_the_constructs_the_summaries_use():
    text = (
        "# Title `x`\n\nA *phase* and **bold** <b>tag</b>, `a*b*c` code.\nSame paragraph.\n\n"
        "- one\n  continued\n- two\n\n| a | b |\n| --- | --- |\n| 1 & 2 | x |\n"
    )
    html = markdown_html(text, shift=2)
    assert "<h3>Title <code>x</code></h3>" in html
    assert ("<p>A <em>phase</em> and <strong>bold</strong> &lt;b&gt;tag&lt;/b&gt;, "
            "<code>a*b*c</code> code. Same paragraph.</p>") in html  # fmt: skip
    assert "<ul><li>one continued</li><li>two</li></ul>" in html
    assert "<th" in html and "1 &amp; 2</td>" in html


# ---------------------------------------------------------------------------------------------
# the dataset


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    here = tmp_path_factory.mktemp("dataset")
    (here / "spread.py").write_text(PLUGIN, encoding="utf-8")
    spec = {"name": "tiny", "scene": SCENE, "formats": ["exr"], "metrics": ["spread.py:spread"],
            "axes": AXES}  # fmt: skip
    (here / "tiny.yaml").write_text(yaml.safe_dump(spec, sort_keys=False), encoding="utf-8")
    out = here / "tiny"
    rc, _, err = run_cli(["dataset", str(here / "tiny.yaml"), "-o", str(out), "--workers", "1",
                          "-q"])  # fmt: skip
    assert rc == 0, err
    write_report(out / "renders" / "000002")  # one render's page, the others not made
    rc, stdout, err = run_cli(["report", str(out), "-q"])
    assert (rc, err, stdout) == (0, "", f"wrote {out / 'report.html'}\n")
    return out


def _index(folder: Path) -> list[dict]:
    rows = pq.read_table(folder / "index").to_pylist()
    return sorted(rows, key=lambda r: (r["config_id"], ["led", "off", "on"].index(r["roi"])))


def test_the_dataset_page_holds_every_index_row(dataset):
    rows = _index(dataset)
    columns = pq.read_table(dataset / "index").column_names
    page = _parse(dataset / "report.html")
    head, _ = page.tables["index-table"]
    body = _body(page, "index-table")
    assert head == columns and len(body) == len(rows) == 4 * 3
    for got, want in zip(body, rows, strict=True):
        for c, cell in zip(columns, got, strict=True):
            v = want[c]
            if v is None:
                assert cell[0] == "\u2013"
            elif isinstance(v, bool):  # light_steady, x_ref_off_not_dark: as flags are shown
                assert cell[0] == ("yes" if v else "no")
            elif isinstance(v, float):
                assert _number(cell) == pytest.approx(v, rel=1e-12)
            else:
                assert cell[0] == str(v)
    assert "spread" in head  # the user's metric, from the renders' ground truth


def test_the_dataset_page_links_each_render(dataset, tmp_path):
    for page_path in (dataset / "report.html", write_report(dataset, out=tmp_path / "d.html")):
        page = _parse(page_path)
        links = {int(r[0][0]): r[0][2] for r in _body(page, "index-table")}
        assert sorted(links) == [0, 1, 2, 3]
        for i, href in links.items():
            target = (page_path.parent / unquote(href)).resolve()
            render = (dataset / "renders" / f"{i:06d}").resolve()
            if i == 2:  # its page is made: the link opens it
                assert target == render / "report.html" and target.is_file()
            else:  # not made: the link opens the folder
                assert target == render and href.endswith("/") and target.is_dir()
    text = (dataset / "report.html").read_text(encoding="utf-8")
    assert "1 of 4 render pages are made" in text
    assert f"flickervideo report {dataset}/renders/&lt;id&gt;</code> makes one" in text


def test_the_dataset_maps_are_the_renders_metrics(dataset):
    rows = _index(dataset)
    keys = list(AXES)
    values = axis_values(rows, keys)
    assert values == AXES  # the file's order, 11 before 1 included
    for roi, metric in itertools.product(("led", "off", "on"), ("fmi", "fdi", "mmp", "spread")):
        grid = metric_grid([r for r in rows if r["roi"] == roi], metric, values)
        for (i, j), v in np.ndenumerate(grid):
            config = i * len(AXES[keys[1]]) + j  # C order, the last key fastest
            run = json.loads((dataset / "renders" / f"{config:06d}" / "run.json").read_text())
            truth = next(t for t in run["ground_truth"]["rois"] if t["name"] == roi)
            # a null of run.json (FDI of the off patch against itself) is a hatched NaN cell
            np.testing.assert_equal(v, np.nan if truth[metric] is None else truth[metric])
    page = _parse(dataset / "report.html")
    maps = [s for s in page.images if s.startswith("data:image/png")]
    assert len(maps) == 3 * 4 - 1  # every ROI, every metric, but FDI of the off patch: null
    text = html.unescape((dataset / "report.html").read_text(encoding="utf-8"))
    note = next(r["fdi_note"] for r in rows if r["roi"] == "off")
    assert f"fdi of off: null, as its fdi_note says: {note} in every configuration" in text


def test_a_map_cell_is_the_mean_over_the_other_keys_and_nan_is_hatched():
    keys = {"a": [1.0, 2.0], "b": ["x", "y", "z"], "c": [10, 20]}
    rows = []
    for n, (a, b, c) in enumerate(itertools.product(*keys.values())):
        v = None if (a, b) == (2.0, "z") else a * 100 + "xyz".index(b) * 10 + c / 10
        rows.append({"config_id": n, "a": a, "b": b, "c": c, "m": v})
    values = axis_values(rows, list(keys))
    grid = metric_grid(rows, "m", values)
    assert grid.shape == (2, 3, 2) and np.isnan(grid[1, 2]).all()
    fig = map_figure(grid, values, metric="m", roi="r", unit_range=False)
    panels = {ax.get_gid(): ax for ax in fig.axes if ax.get_gid()}
    assert list(panels) == ["a-b", "a-c", "b-c"]
    ab = panels["a-b"]
    texts = {(round(t.get_position()[1]), round(t.get_position()[0])): t.get_text()
             for t in ab.texts}  # fmt: skip
    for i, a in enumerate(keys["a"]):
        for j, b in enumerate(keys["b"]):
            if (a, b) == (2.0, "z"):
                assert texts[(i, j)] == "n/a"
                continue
            mean = np.mean([a * 100 + j * 10 + c / 10 for c in keys["c"]])  # by hand
            assert float(texts[(i, j)]) == pytest.approx(mean, rel=5e-3)  # 3 digits shown
    hatched = [p for p in ab.patches if p.get_gid() == "missing"]
    assert len(hatched) == 1 and hatched[0].get_hatch()
    assert [t.get_text() for t in ab.get_yticklabels()] == ["1", "2"]
    assert [t.get_text() for t in ab.get_xticklabels()] == ["x", "y", "z"]  # names, equal cells
    # a-c: the b's of a = 2 are partly missing: the mean of what there is
    ac = panels["a-c"]
    texts = {(round(t.get_position()[1]), round(t.get_position()[0])): t.get_text()
             for t in ac.texts}  # fmt: skip
    assert float(texts[(1, 0)]) == pytest.approx(np.mean([201.0, 211.0]), rel=5e-3)


def test_a_sampled_dataset_has_no_maps(dataset, tmp_path):
    import shutil

    copy = tmp_path / "sampled"
    shutil.copytree(dataset, copy)
    rec = json.loads((copy / "dataset.json").read_text(encoding="utf-8"))
    rec["space"] = "sample"
    (copy / "dataset.json").write_text(json.dumps(rec), encoding="utf-8")
    page = write_report(copy)
    text = page.read_text(encoding="utf-8")
    assert "a sampled dataset has no grid of keys to map" in text
    assert not [s for s in _parse(page).images if s.startswith("data:image/png")]


def test_report_renders_makes_every_page_of_an_mp4_dataset(tmp_path):
    """``report DIR --renders`` of a dataset rendered to MP4 only (as ``led_patch`` is)."""
    spec = {"name": "tiny_mp4", "scene": SCENE, "formats": ["mp4"],
            "axes": {"lights[name=led].source.frequency_hz": [90.5, 301]}}  # fmt: skip
    (tmp_path / "d.yaml").write_text(yaml.safe_dump(spec, sort_keys=False), encoding="utf-8")
    out = tmp_path / "tiny_mp4"
    rc, _, err = run_cli(["dataset", str(tmp_path / "d.yaml"), "-o", str(out), "--workers", "1",
                          "-q"])  # fmt: skip
    assert rc == 0, err
    rc, stdout, err = run_cli(["report", str(out), "--renders"])
    assert (rc, stdout) == (0, f"wrote {out / 'report.html'}\n"), err
    lines = [ln for ln in err.splitlines() if ln.startswith("report tiny_mp4: render pages: ")]
    assert lines[0].startswith("report tiny_mp4: render pages: 0/2 pages ")
    assert lines[-1].startswith("report tiny_mp4: render pages: 2/2 pages ")
    page = out / "report.html"
    links = {int(r[0][0]): r[0][2] for r in _body(_parse(page), "index-table")}
    assert sorted(links) == [0, 1]
    for i, href in links.items():
        target = (page.parent / unquote(href)).resolve()
        assert target == (out / "renders" / f"{i:06d}" / "report.html").resolve()
        text = target.read_text(encoding="utf-8")  # the render's page, of its MP4
        assert "<dt>measured on</dt><dd>video.mp4</dd>" in text
    text = page.read_text(encoding="utf-8")
    assert "2 of 2 render pages are made" in text
    assert f"<code>flickervideo report {out} --renders</code> makes every render's page" in text


def test_report_renders_of_another_folder_is_refused(dataset):
    render = dataset / "renders" / "000001"
    rc, out, err = run_cli(["report", str(render), "--renders", "-q"])
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert "--renders makes the pages of a dataset's renders" in err and "render folder" in err
    assert not (render / "report.html").exists()
