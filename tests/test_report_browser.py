"""The report pages in a real browser: Debian's Chromium, headless, over the DevTools protocol.

What is checked, per page: it loads with no console error, exception or failed load; its ROI
table holds every ROI of the folder (read from ``rois.json`` / ``metrics.json``); a screenshot is
not blank. On a render's page the video reaches ``readyState`` 4, and a seek to frame k shows
frame k: the picture the browser draws (read back through a canvas) is compared, row profile by
row profile, with every frame of the MP4 as PyAV decodes it, and frame k is the nearest. Header
clicks sort the table. The README's test command installs ``chromium`` first
(``tests/install-tools.sh``); without it these tests fail (they do not skip).

A render written as MP4 only (no EXR frames: its page measures the video) loads as clean: its
video plays (a click on play starts it: ``currentTime`` advances, or it ends, with no error),
and its ROI table holds every ROI with every measured value, as ``metrics.json`` of
``flickervideo measure`` of the same video has them.

Nothing is cut off at any window width from 800 px: the page never scrolls sideways, a table
wider than the page scrolls in its own box (overflow auto) whose scroll bar is in view (the box
no taller than the window), no cell's or caption's text overflows its box (scrollWidth against
clientWidth), and every image and caption ends inside the window (bounding boxes).
"""

from __future__ import annotations

import asyncio
import io
import json
from pathlib import Path

import av
import numpy as np
import pytest
import yaml
from _browser import Browser, Page
from _cli import run_cli
from _page_golden import render_case
from matplotlib import image

from flickervideo.measure import measure, open_measurement, write_measure_report
from flickervideo.render import render
from flickervideo.report.html import write_report
from flickervideo.report.html.page import Page as HtmlPage
from flickervideo.report.html.page import table
from flickervideo.scene import load_scene, scene_from_dict
from flickervideo.sweep import run_sweep, sweep_from_dict
from flickervideo.sweep.report import write_report as write_sweep_report

SCENES = Path(__file__).resolve().parents[1] / "flickervideo" / "scenes"


@pytest.fixture(scope="module")
def browser():
    b = Browser()
    try:
        yield b
    finally:
        b.close()


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    root = tmp_path_factory.mktemp("reports")
    out = {}
    for name, frames in (("banding_ac50", 12), ("headlamp_hdr", 8)):
        data = yaml.safe_load((SCENES / f"{name}.yaml").read_text(encoding="utf-8"))
        data["camera"]["frames"] = frames
        if name == "banding_ac50":  # 94 Hz flicker at 30 fps: no two of the 12 frames alike
            data["background"]["source"]["mains_hz"] = 47
        scene = scene_from_dict(data, base=SCENES, name=name)
        out[name] = render(scene, root / name, formats=["exr", "mp4"]).folder
        write_report(out[name])
    src, rois, opts = open_measurement(
        out["banding_ac50"] / "video.mp4", rois_path=out["banding_ac50"] / "rois.json"
    )
    m = root / "measure_mp4"
    write_measure_report(measure(src, rois, opts), src, m)
    write_report(m)
    out["measure_mp4"] = m
    sweep = sweep_from_dict(
        {
            "name": "s",
            "light": {"kind": "pwm", "frequency_hz": 90, "duty_cycle": 0.5},
            "camera": {"fps": 30, "frames": 30, "exposure_ms": 5},
            "axes": {
                "light.frequency_hz": {"linspace": [50, 400, 8]},
                "light.duty_cycle": [0.2, 0.5],
            },
        }
    )
    out["sweep"] = run_sweep(sweep, root / "sweep", workers=1, report=write_sweep_report).folder
    write_report(out["sweep"])
    return out


@pytest.fixture(scope="module")
def mp4_only(tmp_path_factory):
    """The tiny patch scene (40 x 30 px, 6 frames) rendered to MP4 only, its page and measure."""
    root = tmp_path_factory.mktemp("mp4_only")
    folder = render_case("patch_exr_mp4", root, formats=["mp4"])
    write_report(folder)
    assert run_cli(["measure", str(folder / "video.mp4"), "-o", str(root / "m")])[0] == 0
    return folder, json.loads((root / "m" / "metrics.json").read_text(encoding="utf-8"))


def _run(browser: Browser, scenario):
    async def go():
        async with Page(browser.new_page()) as page:
            return await scenario(page)

    return asyncio.run(go())


async def _open(page: Page, path: Path) -> None:
    await page.goto(path)
    await page.js("new Promise(r => setTimeout(r, 300))")  # late errors (images, scripts)


def _not_blank(png: bytes) -> None:
    img = image.imread(io.BytesIO(png))
    assert img.shape[0] > 600 and img.shape[1] >= 1000
    assert float(img[..., :3].std()) > 0.05  # text, figures and a frame: far from one colour


ROWS = (
    "Array.from(document.querySelectorAll('#roi-table tbody tr')).map(r => r.cells[0].textContent)"
)


@pytest.mark.parametrize("name", ["banding_ac50", "headlamp_hdr"])
def test_a_render_page_loads_clean_with_every_roi(browser, folders, name):
    folder = folders[name]
    want = [r["name"] for r in json.loads((folder / "rois.json").read_text())["rois"]]

    async def check(page):
        await _open(page, folder / "report.html")
        return await page.js(ROWS), await page.screenshot(), page.errors

    rows, png, errors = _run(browser, check)
    assert errors == []
    assert rows == want
    _not_blank(png)


def _mp4_row_profiles(path: Path) -> np.ndarray:
    """(frames, rows) mean of R over each row, of every frame as PyAV decodes the MP4."""
    with av.open(str(path)) as c:
        return np.array(
            [f.to_ndarray(format="rgb24")[..., 0].mean(axis=1) for f in c.decode(video=0)]
        )


SEEK = """new Promise(r => {
  const v = document.querySelector('video');
  v.addEventListener('seeked', () => {
    const c = document.createElement('canvas');
    c.width = v.videoWidth; c.height = v.videoHeight;
    const g = c.getContext('2d');
    g.drawImage(v, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const rows = [];
    for (let y = 0; y < c.height; y++) {
      let s = 0;
      for (let x = 0; x < c.width; x++) s += d[4 * (y * c.width + x)];
      rows.push(s / c.width);
    }
    r({rows, shown: document.querySelector('[data-player]').dataset.current,
       text: document.querySelector('output[data-frame]').value});
  }, {once: true});
  flickervideoSeek(%d);
})"""
READY = """new Promise(r => {
  const v = document.querySelector('video');
  if (v.readyState >= 4) return r(v.readyState);
  v.addEventListener('canplaythrough', () => r(v.readyState), {once: true});
  setTimeout(() => r(v.readyState), 20000);
})"""


def test_the_video_is_ready_and_seeks_to_a_frame(browser, folders):
    folder = folders["banding_ac50"]
    decoded = _mp4_row_profiles(folder / "video.mp4")
    assert len(decoded) == 12

    async def check(page):
        await _open(page, folder / "report.html")
        ready = await page.js(READY)
        seen = {k: await page.js(SEEK % k) for k in (3, 7, 0, 11)}
        return ready, seen, page.errors

    ready, seen, errors = _run(browser, check)
    assert ready == 4
    for k, got in seen.items():
        rows = np.asarray(got["rows"])
        dist = np.abs(decoded - rows).mean(axis=1)  # each decoded frame against the drawn one
        assert int(np.argmin(dist)) == k, (k, dist)
        assert dist[k] < 0.5 * np.delete(dist, k).min()  # frame k, clearly: not a neighbour
        assert got["shown"] == str(k) and got["text"].startswith(f"frame {k} / 11")
    assert errors == []


def test_the_roi_table_sorts_by_a_header(browser, folders):
    async def check(page):
        await _open(page, folders["banding_ac50"] / "report.html")
        col = await page.js(
            "Array.from(document.querySelectorAll('#roi-table thead th'))"
            ".findIndex(th => th.textContent === 'FMI measured')"
        )
        values = []
        for _ in range(2):
            await page.js(f"document.querySelectorAll('#roi-table thead th')[{col}].click()")
            values.append(
                await page.js(
                    "Array.from(document.querySelectorAll('#roi-table tbody "
                    f"tr')).map(r => Number(r.cells[{col}].dataset.v))"
                )
            )
        return values

    up, down = _run(browser, check)
    assert up == sorted(up) and down == sorted(up, reverse=True) and len(up) == 3


@pytest.mark.parametrize("name", ["measure_mp4", "sweep"])
def test_measure_and_sweep_pages_load_clean(browser, folders, name):
    folder = folders[name]

    async def check(page):
        await _open(page, folder / "report.html")
        tables = await page.js("document.querySelectorAll('table.data').length")
        images = await page.js(
            "Array.from(document.images).filter(i => i.complete && i.naturalWidth > 0).length"
        )
        rows = await page.js(ROWS) if name != "sweep" else None
        return tables, images, rows, await page.screenshot(), page.errors

    tables, images, rows, png, errors = _run(browser, check)
    assert errors == []
    assert tables >= (2 if name == "sweep" else 1) and images >= 1
    if name == "measure_mp4":
        want = [r["name"] for r in json.loads((folder / "metrics.json").read_text())["rois"]]
        assert rows == want
    _not_blank(png)


CLIPPED = """(() => {
  const doc = document.documentElement, vw = doc.clientWidth, vh = window.innerHeight, bad = [];
  const box = (el) => el.getBoundingClientRect();
  if (doc.scrollWidth > vw) bad.push(['page', doc.scrollWidth]);
  for (const scroll of document.querySelectorAll('.scroll')) {
    if (box(scroll).right > vw + 0.5) bad.push(['table box', box(scroll).right]);
    if (scroll.scrollWidth > scroll.clientWidth) {
      const how = getComputedStyle(scroll).overflowX;
      if (how !== 'auto' && how !== 'scroll') bad.push(['wide table, no scroll', how]);
      if (box(scroll).height > vh) bad.push(['scroll bar out of view', box(scroll).height]);
    }
  }
  for (const c of document.querySelectorAll('th, td, caption, .caption'))
    if (c.scrollWidth > c.clientWidth + 0.5) bad.push(['text cut', c.textContent]);
  const shown = 'figure img, figcaption, caption, .caption, dl.facts';
  for (const el of document.querySelectorAll(shown)) {
    const scroll = el.closest('.scroll');  // inside a scroll box: within what it shows
    const edge = scroll ? Math.min(box(scroll).right, vw) : vw;
    if (box(el).right > edge + 0.5) bad.push(['cut off', el.tagName, el.textContent.slice(0, 40)]);
  }
  return {bad, tables: document.querySelectorAll('table.data').length, width: vw};
})()"""


def _wide_table_page(path: Path) -> Path:
    """The chart's 43 ROIs in the render page's 12 columns, with a long caption."""
    scene = load_scene(SCENES / "p2020_chart.yaml")
    head = [
        "ROI",
        "light",
        "f (Hz)",
        "apparent (Hz)",
        *(
            f"{m} {k}"
            for m in ("FMI", "FDI", "MMP")
            for k in ("exact (light)", "measured (camera Y)")
        ),
        "X_ref,on of the truth",
        "saturated",
    ]
    values = [1997.5, 13.25, 0.0001187, 7.682e-05, 0.6897, 0.7586, 0.3448, 0.2069]
    rows = [[r.name, r.name, *values, "segment_mean", False] for r in scene.rois]
    page = HtmlPage("wide", "a wide table")
    page.add("rois", "ROIs", table(head, rows, caption="Exact and measured. " * 30, table_id="t"))
    path.write_text(page.html(), encoding="utf-8")
    return path


@pytest.mark.parametrize("width", [800, 1024, 1280, 1920])
def test_nothing_is_cut_off_at_any_width(browser, folders, mp4_only, tmp_path, width):
    """The render pages (au, HDR, MP4 only), a measure page and the chart's 43 ROIs in a table."""
    pages = [folders["banding_ac50"], folders["headlamp_hdr"], folders["measure_mp4"], mp4_only[0]]
    paths = [f / "report.html" for f in pages] + [_wide_table_page(tmp_path / "wide.html")]

    async def check(page):
        metrics = {"width": width, "height": 900, "deviceScaleFactor": 1, "mobile": False}
        await page.send("Emulation.setDeviceMetricsOverride", **metrics)
        seen = []
        for path in paths:
            await _open(page, path)
            seen.append((path, await page.js(CLIPPED)))
        return seen, page.errors

    seen, errors = _run(browser, check)
    assert errors == []
    for path, got in seen:
        assert got["width"] <= width and got["tables"] >= 1, path
        assert got["bad"] == [], (path, got["bad"])


PLAY = """new Promise(r => {
  const v = document.querySelector('video');
  const t0 = v.currentTime;
  const done = () => r({moved: v.currentTime > t0 || v.ended, error: v.error && v.error.code});
  v.addEventListener('ended', done, {once: true});
  document.querySelector('[data-act=play]').click();
  setTimeout(done, 1500);
})"""
TABLE = """Array.from(document.querySelectorAll('#roi-table tbody tr')).map(
  r => Array.from(r.cells).map(c => c.dataset.v === undefined ? c.textContent : c.dataset.v))"""


def test_an_mp4_only_render_page_plays_with_its_table_complete(browser, mp4_only):
    folder, metrics = mp4_only

    async def check(page):
        await _open(page, folder / "report.html")
        ready = await page.js(READY)
        played = await page.js(PLAY)
        return ready, played, await page.js(TABLE), await page.screenshot(), page.errors

    ready, played, rows, png, errors = _run(browser, check)
    assert errors == []
    assert ready == 4 and played == {"moved": True, "error": None}
    assert [r[0] for r in rows] == [e["name"] for e in metrics["rois"]] == ["led", "off", "on"]
    for row, e in zip(rows, metrics["rois"], strict=True):
        assert len(row) == 12 and row[11] == ("1" if e["saturated"] else "0"), row
        # an undefined metric (FDI of a steady patch) is the dash, its value null
        shown = [None if row[i] == "–" else float(row[i]) for i in (5, 7, 9)]
        assert shown == [e["fmi"], e["fdi"], e["mmp"]]
    _not_blank(png)
