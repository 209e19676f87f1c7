"""The study and dataset pages in a real browser (Debian's Chromium, headless, DevTools).

What is checked, per page: it loads with no console error, exception or failed load; its table
holds every row of the folder (``results.csv`` read with :mod:`csv`; ``index/`` read with
``pyarrow.parquet``); clicking a header sorts the rows by that column, up then down; a
screenshot is not blank. On the dataset page every configuration's link, as the browser
resolves it, names a file that exists (each render's ``report.html``, made here first), and the
ROI selector shows the maps of the ROI chosen and hides the others. As in
``test_report_browser.py``, these tests fail (they do not skip) without ``chromium``.
"""

from __future__ import annotations

import asyncio
import csv
import io
from pathlib import Path
from urllib.parse import unquote, urlparse

import pyarrow.parquet as pq
import pytest
import yaml
from _browser import Browser, Page
from _cli import run_cli
from matplotlib import image

from flickervideo.report.html import write_report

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
DATASET = {
    "name": "tiny",
    "scene": SCENE,
    "formats": ["exr"],
    "axes": {"lights[name=led].source.frequency_hz": [90.5, 301]},  # one key: strips
}


@pytest.fixture(scope="module")
def browser():
    b = Browser()
    try:
        yield b
    finally:
        b.close()


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    root = tmp_path_factory.mktemp("pages")
    study = root / "p2020"
    argv = ["study", "p2020", "-o", str(study), "--frequencies", "70,415", "--duty-cycles",
            "0.1,0.5", "--exposures-ms", "5,11", "--frames", "30", "-q"]  # fmt: skip
    assert run_cli(argv)[0] == 0
    write_report(study)
    (root / "tiny.yaml").write_text(yaml.safe_dump(DATASET, sort_keys=False), encoding="utf-8")
    data = root / "tiny"
    rc, _, err = run_cli(["dataset", str(root / "tiny.yaml"), "-o", str(data), "--workers", "1",
                          "-q"])  # fmt: skip
    assert rc == 0, err
    for render in sorted((data / "renders").iterdir()):  # seconds each: two renders only
        write_report(render)  # every render's page: every link of the dataset page resolves
    write_report(data)
    return {"study": study, "dataset": data}


def _run(browser: Browser, scenario):
    async def go():
        async with Page(browser.new_page()) as page:
            return await scenario(page)

    return asyncio.run(go())


def _not_blank(png: bytes) -> None:
    img = image.imread(io.BytesIO(png))
    assert img.shape[0] > 600 and img.shape[1] >= 1000
    assert float(img[..., :3].std()) > 0.05


def _rows(table: str, col: int) -> str:
    return (f"Array.from(document.querySelectorAll('#{table} tbody tr'))"
            f".map(r => r.cells[{col}].textContent)")  # fmt: skip


def _sort(table: str, header: str) -> str:
    return (f"(() => {{ const h = Array.from(document.querySelectorAll('#{table} thead th')); "
            f"const i = h.findIndex(th => th.textContent === {header!r}); h[i].click(); "
            f"return Array.from(document.querySelectorAll('#{table} tbody tr'))"
            ".map(r => Number(r.cells[i].dataset.v)); })()")  # fmt: skip


async def _load(page: Page, path: Path):
    await page.goto(path)
    await page.js("new Promise(r => setTimeout(r, 300))")  # late errors (images, scripts)


def test_the_study_page_loads_clean_with_every_result_and_sorts(browser, folders):
    study = folders["study"]
    with open(study / "results.csv", newline="", encoding="utf-8") as fh:
        lines = list(csv.reader(fh))

    async def check(page):
        await _load(page, study / "report.html")
        freqs = await page.js(_rows("results-table", 0))
        up = await page.js(_sort("results-table", "fmi"))
        down = await page.js(_sort("results-table", "fmi"))
        images = await page.js(
            "Array.from(document.images).filter(i => i.complete && i.naturalWidth > 0).length"
        )
        return freqs, up, down, images, await page.screenshot(), page.errors

    freqs, up, down, images, png, errors = _run(browser, check)
    assert errors == []
    assert [float(f) for f in freqs] == [float(r[0]) for r in lines[1:]]  # every row, in order
    fmi = sorted(float(r[lines[0].index("fmi")]) for r in lines[1:])
    assert up == fmi and down == fmi[::-1] and len(up) == 8
    assert images == 11  # the paper's figures
    _not_blank(png)


LINKS = (
    "Array.from(document.querySelectorAll('#index-table tbody tr td:first-child a'))"
    ".map(a => a.href)"
)
SHOWN = (
    "Array.from(document.querySelectorAll('[data-choice=maps]'))"
    ".map(d => [d.dataset.value, !d.hidden, d.querySelectorAll('img').length])"
)
CHOOSE = (
    "(() => { const s = document.querySelector('select[data-choose=maps]'); s.value = '2'; "
    "s.dispatchEvent(new Event('change')); })()"
)


def test_the_dataset_page_loads_clean_links_its_renders_and_sorts(browser, folders):
    data = folders["dataset"]
    rows = pq.read_table(data / "index").to_pylist()

    async def check(page):
        await _load(page, data / "report.html")
        ids = await page.js(_rows("index-table", 0))
        rois = await page.js(_rows("index-table", 1))
        links = await page.js(LINKS)
        up = await page.js(_sort("index-table", "fmi"))
        down = await page.js(_sort("index-table", "fmi"))
        first = await page.js(SHOWN)
        await page.js(CHOOSE)
        second = await page.js(SHOWN)
        return ids, rois, links, up, down, first, second, await page.screenshot(), page.errors

    ids, rois, links, up, down, first, second, png, errors = _run(browser, check)
    assert errors == []
    want = sorted((r["config_id"], r["roi"]) for r in rows)
    assert sorted(zip(map(int, ids), rois, strict=True)) == want and len(want) == 2 * 3
    for href in links:  # as the browser resolves them: files that exist
        path = Path(unquote(urlparse(href).path))
        assert path.name == "report.html" and path.is_file(), href
        assert path.parent.parent == (data / "renders").resolve()
    assert len(set(links)) == 2
    fmi = sorted(r["fmi"] for r in rows)
    assert up == pytest.approx(fmi, rel=1e-12) and down == pytest.approx(fmi[::-1], rel=1e-12)
    # led shown: FMI, FDI, MMP; the off patch's FDI is null (its own off reference) in every
    # configuration, so a note stands for its map
    assert first == [["0", True, 3], ["1", False, 2], ["2", False, 3]]
    assert second == [["0", False, 3], ["1", False, 2], ["2", True, 3]]
    _not_blank(png)
