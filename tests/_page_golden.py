"""Render pages of two tiny scenes, normalised, against pages stored from an earlier version.

``python tests/_page_golden.py --write`` renders the scenes below and stores their normalised
pages in ``tests/data/report_pages/``; ``test_report_sources.py`` renders them again and
compares, so that a change meant for renders without EXR frames leaves the page of an EXR
render as it was. Normalised means: each inline PNG replaced by its pixel size (matplotlib's
bytes change with its version and layout work), the inline stylesheet and script left out
(shared assets, not this page's content), and the output folder, the command line, the date and
the version written as placeholders. Everything else, every number and sentence of the page, is
compared as it is. A change meant to alter the page regenerates them and says so in its commit.
"""

from __future__ import annotations

import base64
import re
import struct
import sys
from pathlib import Path
from typing import Any

import yaml

from flickervideo.render import render
from flickervideo.report.html import write_report
from flickervideo.scene import scene_from_dict

SCENES = Path(__file__).resolve().parents[1] / "flickervideo" / "scenes"
STORED = Path(__file__).parent / "data" / "report_pages"

#: An au scene (a PWM LED beside two steady reference patches), 40 x 30 px, 6 frames.
PATCH: dict[str, Any] = {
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


def hdr_scene() -> dict[str, Any]:
    """``headlamp_hdr.yaml`` (three exposures, RCCB) cut to 48 x 32 px and 6 frames."""
    data = yaml.safe_load((SCENES / "headlamp_hdr.yaml").read_text(encoding="utf-8"))
    data["camera"].update(width=48, height=32, frames=6)
    data["lights"][0]["circle"] = {"center": [24, 16], "radius": 6}
    return data


#: The stored pages: name -> (scene, formats).
CASES: dict[str, tuple[Any, list[str]]] = {
    "patch_exr_mp4": (PATCH, ["exr", "mp4"]),
    "hdr_exr": (hdr_scene, ["exr"]),
}


def scene_data(name: str) -> dict[str, Any]:
    """The scene of a case as a dict."""
    scene = CASES[name][0]
    return scene() if callable(scene) else dict(scene)


def render_case(name: str, root: Path, formats: list[str] | None = None) -> Path:
    """Render the case's scene into ``root/name`` (its formats, or ``formats``); the folder."""
    data = scene_data(name)
    scene = scene_from_dict(data, base=SCENES, name=str(data["name"]))
    fmts = CASES[name][1] if formats is None else formats
    return render(scene, root / name, formats=fmts, command=["flickervideo", "render"]).folder


def _png_size(match: re.Match[str]) -> str:
    data = base64.b64decode(match.group(1))
    w, h = struct.unpack(">II", data[16:24])  # the IHDR chunk: width, height
    return f"png:{w}x{h}"


def normalised(page: Path, folder: Path) -> str:
    """The page's text with the parts that change between machines and runs replaced."""
    text = page.read_text(encoding="utf-8")
    text = re.sub(r"data:image/png;base64,([A-Za-z0-9+/=]+)", _png_size, text)
    text = re.sub(r"<style>.*?</style>", "<style/>", text, flags=re.S)
    text = re.sub(r"<script>.*?</script>", "<script/>", text, flags=re.S)
    text = text.replace(str(folder), "FOLDER")
    text = re.sub(r"<footer>.*?</footer>", "<footer/>", text, flags=re.S)
    return text


def build(name: str, root: Path) -> str:
    """Render the case, write its page, and return the page normalised."""
    folder = render_case(name, root)
    return normalised(write_report(folder), folder)


def main(argv: list[str]) -> int:
    """``--write``: store the normalised pages of every case."""
    if argv != ["--write"]:
        print("usage: python tests/_page_golden.py --write", file=sys.stderr)
        return 2
    import tempfile

    STORED.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for name in CASES:
            (STORED / f"{name}.html").write_text(build(name, Path(tmp)), encoding="utf-8")
            print(f"wrote {STORED / name}.html")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
