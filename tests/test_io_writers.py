"""Tests of the writer protocol's declarations (flickervideo.io.writers).

Expected values and where they come from:

- the formats and their order: the registry (``exr``, ``mp4``, ``mkv``), which the scene file's
  ``output.formats`` (read back from the JSON Schema) and the dataset file's ``formats`` allow;
- the scene keys the writers own and their defaults: the README's scene keys
  (``output.compression: zip``, ``output.video.crf: 18``, ``output.video.preset: medium``);
- the size estimates: the figures the dataset used before the writers declared them (EXR
  float32 RGB with raw layers, zip-compressed: 24 bytes a pixel and frame; H.264 0.5; FFV1 of
  16-bit codes 4);
- libx264's largest frame side, 16384 pixels (x264's ``X264_MAX_WIDTH``/``HEIGHT``; probed with
  PyAV in ``test_limits.py``);
- what is imported: ``sys.modules`` of a fresh interpreter.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from flickervideo.dataset import DatasetFile
from flickervideo.errors import ParameterError
from flickervideo.io.writers import (
    MAX_VIDEO_SIDE,
    PRODUCTS,
    WRITERS,
    ExrWriter,
    MkvWriter,
    Mp4Writer,
    Option,
    WritePlan,
    Writer,
    register,
)
from flickervideo.render import render
from flickervideo.scene import json_schema, scene_from_dict


def test_the_registry_is_the_one_list_of_formats():
    assert list(WRITERS) == ["exr", "mp4", "mkv"]
    formats = json_schema()["properties"]["output"]["properties"]["formats"]
    assert formats["items"]["enum"] == list(WRITERS)
    assert formats["default"] == ["exr", "mp4"]  # the writers that say default
    assert [c.format for c in WRITERS.values() if c.default] == ["exr", "mp4"]
    assert formats["description"] == (
        "what to write: exr frames, mp4 display video, mkv lossless 16-bit video"
    )
    dataset = DatasetFile.model_json_schema()["properties"]["formats"]["anyOf"][0]
    assert dataset["items"]["enum"] == list(WRITERS)


def test_each_writer_declares_its_products_and_keys():
    assert {f: sorted(c.needs) for f, c in WRITERS.items()} == {
        "exr": ["planes"],
        "mp4": ["display"],
        "mkv": ["lossless"],
    }
    assert all(c.needs <= set(PRODUCTS) for c in WRITERS.values())
    assert {f: sorted(c.options) for f, c in WRITERS.items()} == {
        "exr": ["compression"],
        "mp4": ["video"],
        "mkv": [],
    }
    scene = scene_from_dict(
        {"camera": {"width": 8, "height": 4, "fps": 30, "frames": 1, "exposure_ms": 5},
         "output": {"compression": "piz", "video": {"crf": 23}}},
    )  # fmt: skip
    plan = WritePlan(folder=Path("."), width=8, height=4, fps=30.0, frames=1,
                     options=scene.output.model_dump())  # fmt: skip
    assert ExrWriter.setting(plan, "compression") == "piz"
    assert Mp4Writer.setting(plan, "video.crf") == 23
    assert Mp4Writer.setting(plan, "video.preset") == "medium"  # the scene's default
    bare = WritePlan(folder=Path("."), width=8, height=4, fps=30.0, frames=1)
    assert (ExrWriter.setting(bare, "compression"), Mp4Writer.setting(bare, "video.crf")) == (
        "zip",
        18,
    )


def test_size_estimates_are_per_pixel_and_frame():
    camera = SimpleNamespace(width=64, height=48, frames=10, exposures_ms=(5.0,))
    pixels = 64 * 48 * 10
    assert ExrWriter.estimate_bytes(camera) == 24.0 * pixels
    assert Mp4Writer.estimate_bytes(camera) == 0.5 * pixels
    assert MkvWriter.estimate_bytes(camera) == 4.0 * pixels


def test_the_writers_own_their_refusals():
    wide = SimpleNamespace(width=MAX_VIDEO_SIDE + 1, height=2)
    with pytest.raises(ParameterError, match=r"a 16385x2 frame is too large for H\.264 \(mp4\)"):
        Mp4Writer.check(camera=wide, sensor=None)
    Mp4Writer.check(camera=SimpleNamespace(width=MAX_VIDEO_SIDE, height=2), sensor=None)
    ExrWriter.check(camera=wide, sensor=None)  # EXR frames have no such limit
    adc = SimpleNamespace(pixels=[SimpleNamespace(adc=SimpleNamespace(bits=17))])
    with pytest.raises(ParameterError, match=r"format 'mkv' .* the ADC has 17 bits: use exr"):
        MkvWriter.check(camera=wide, sensor=adc)
    MkvWriter.check(camera=wide, sensor=None)  # au: the lossless frame is scaled to 16 bits


def test_a_render_asked_for_mp4_refuses_a_frame_too_wide_before_writing(tmp_path):
    # the scene writes EXR only, so building it passes; asking the render for mp4 used to get
    # as far as libx264, which failed on the temporary folder's file with an FFmpeg error
    scene = scene_from_dict(
        {"camera": {"width": 20000, "height": 2, "fps": 30, "frames": 2, "exposure_ms": 5},
         "background": {"level": 0.2}, "output": {"formats": ["exr"]}},
    )  # fmt: skip
    with pytest.raises(ParameterError) as info:
        render(scene, tmp_path / "out", formats=["mp4"], threads=1)
    assert str(info.value) == (
        "a 20000x2 frame is too large for H.264 (mp4): libx264 encodes at most 16384 pixels "
        "on either side; write exr or mkv only"
    )
    assert list(tmp_path.iterdir()) == []


class _Toy(Writer):
    format = "toy"
    output = "toy.txt"
    record_key = "toy.txt"
    needs = frozenset({"planes"})

    def open(self, plan): ...
    def write(self, k, planes): ...
    def close(self): ...
    def abort(self): ...


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"format": "exr"}, r"writer 'exr' is already registered"),
        ({"needs": frozenset({"raw"})}, r"writer 'toy': needs must name some of planes, display, "
                                        r"lossless, got \['raw'\]"),
        ({"needs": frozenset()}, r"writer 'toy': needs must name some of .*, got \[\]"),
        ({"options": {"compression": Option("mine", "x", ("x",))}},
         r"writer 'toy': output\.compression is already owned by writer 'exr'"),
    ],
)  # fmt: skip
def test_register_refuses_a_declaration_that_cannot_work(changes, message):
    toy = type("Toy", (_Toy,), dict(changes))
    before = dict(WRITERS)
    with pytest.raises(ParameterError, match=message):
        register(toy)
    assert WRITERS == before


def test_the_registry_loads_no_codec_nor_numpy():
    """The registry (``--help`` reads it) loads no codec nor numpy; a scene validates without one.

    (The scene declaration loads OpenCV through the optics stage's blur, which it composes.)
    """
    code = (
        "import sys\n"
        "import flickervideo.io.writers\n"
        "light = [m for m in ('numpy', 'OpenEXR', 'av', 'cv2') if m in sys.modules]\n"
        "import flickervideo.scene.spec\n"
        "print(light, [m for m in ('OpenEXR', 'av') if m in sys.modules])\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    ).stdout
    assert out == "[] []\n"
