"""The one key-path dialect (``flickervideo.config.keys``): parse, print, resolve, set.

Where the expected values come from: the dialect as its module docstring states it (names
joined by dots, ``[index]``, ``[name=NAME]``), written out here path by path; the messages are
the sweep's and the dataset's as their tests assert them (``names no parameter: light has no
'frequncy_hz'; did you mean 'frequency_hz'? (it has ...)``), built here from small documents
whose keys are listed by hand.
"""

from __future__ import annotations

import copy

import pytest

from flickervideo.config.keys import Named, format_key, parse_key, resolve_key, set_key
from flickervideo.config.yaml import Where, read_yaml
from flickervideo.errors import ParameterError

DOC = {
    "camera": {"fps": 30.0, "frames": 8},
    "lights": [
        {"name": "led", "source": {"kind": "pwm", "duty_cycle": 0.25}},
        {"name": "lamp", "source": {"kind": "constant", "level": 0.5}},
    ],
    "formats": ["exr", "mp4"],
    "pixel": None,
}


@pytest.mark.parametrize(
    ("text", "keys"),
    [
        ("camera", ["camera"]),
        ("camera.fps", ["camera", "fps"]),
        ("light.lights[1].duty_cycle", ["light", "lights", 1, "duty_cycle"]),
        ("lights[name=led].source.duty_cycle", ["lights", Named("led"), "source", "duty_cycle"]),
        ("lights[name=a b.c].rect", ["lights", Named("a b.c"), "rect"]),  # a name is any text
        ("vertices[0][1]", ["vertices", 0, 1]),
        ("camera.duty-cycle", ["camera", "duty-cycle"]),  # read, so that a hint can name the key
    ],
)
def test_parse_key_reads_the_dialect_and_format_key_writes_it_back(text, keys):
    assert parse_key(text) == keys
    assert format_key(keys) == text


@pytest.mark.parametrize(
    "text", ["", "[0].x", ".x", "x.", "x..y", "x[1", "x[-1]", "x[a]", "x y", "x[name=]", "x[0]y"]
)
def test_parse_key_refuses_text_that_is_no_key_path(text):
    with pytest.raises(ParameterError, match=r"^is not a key path such as lights\[0\]"):
        parse_key(text)


def test_format_key_quotes_and_cuts_keys_that_are_not_names():
    assert format_key(["camera", "a b"]) == "camera['a b']"
    assert format_key(["axes", "light.frequency_hz"]) == "axes.light.frequency_hz"  # dots read on
    long = format_key(["camera", "k" * 200])
    assert long.startswith("camera['kkk") and long.endswith("...]") and len(long) == 88
    assert format_key([]) == ""


def test_resolve_key_gives_the_keys_with_names_made_indices():
    assert resolve_key("lights[name=lamp].source.level", DOC) == (
        ["lights", 1, "source", "level"],
        0.5,
    )
    assert resolve_key(["formats", 1], DOC) == (["formats", 1], "mp4")


@pytest.mark.parametrize(
    ("path", "message"),
    [
        (
            "camera.fsp",
            "names no key: camera has no 'fsp'; did you mean 'fps'? (it has fps, frames)",
        ),
        ("cam", "names no key: the document has no 'cam'; did you mean 'camera'? (it has camera,"),
        ("lights[2]", "names no key: lights has no 2 (it has 2 items)"),
        ("lights.x", "names no key: lights has no 'x' (it has 2 items)"),
        (
            "lights[name=lde]",
            "names no key: lights has no item named 'lde'; did you mean 'led'? (it has led, lamp)",
        ),
        ("formats[name=exr]", "names no key: formats has no item named 'exr' (it has no named"),
        ("camera[name=x]", "names no key: camera is not a list"),
        ("camera.fps.x", "names no key: camera.fps has no 'x' (it has no keys)"),
        ("pixel.gain", "names no key: pixel has no 'gain' (it has no keys)"),
    ],
)
def test_resolve_key_says_where_the_path_leaves_the_data(path, message):
    with pytest.raises(ParameterError) as info:
        resolve_key(path, DOC)
    assert str(info.value).startswith(message)


def test_resolve_key_words_the_callers_files():
    with pytest.raises(ParameterError, match=r"^names no parameter: the sweep has no 'x' "):
        resolve_key("x", DOC, what="parameter", root="the sweep")


def test_set_key_without_defaults_sets_in_place():
    doc = copy.deepcopy(DOC)
    set_key(doc, "lights[name=lamp].source.level", 0.75)
    set_key(doc, ["camera", "fps"], 60.0)
    assert doc["lights"][1]["source"]["level"] == 0.75 and doc["camera"]["fps"] == 60.0
    assert doc["lights"][0] == DOC["lights"][0]  # nothing else changed
    with pytest.raises(KeyError):  # every section on the way must be there
        set_key(doc, "optics.f_number", 2.0)


def test_set_key_with_defaults_adds_left_out_sections_and_keeps_integers():
    resolved = {
        "camera": {"fps": 30.0, "frames": 8, "line_time_us": 10.0},
        "optics": {"f_number": 2.0},
        "rois": [{"name": "a", "rect": [0, 0, 2, 2]}, {"name": "b", "rect": [2, 2, 2, 2]}],
    }
    own = {"camera": {"fps": 30}}  # the file leaves out optics, rois, line_time_us
    set_key(own, ["optics", "f_number"], 4.0, defaults=resolved)
    set_key(own, "rois[name=b].rect", [1, 1, 1, 1], defaults=resolved)
    set_key(own, "camera.frames", 12.0, defaults=resolved)
    assert own["optics"] == {"f_number": 4.0}  # an empty section, then the key
    assert own["rois"] == [resolved["rois"][0], {"name": "b", "rect": [1, 1, 1, 1]}]  # copied
    assert own["camera"] == {"fps": 30, "frames": 12}
    assert type(own["camera"]["frames"]) is int  # the default is an integer
    assert resolved["rois"][1]["rect"] == [2, 2, 2, 2]  # the defaults are not changed


def test_where_finds_the_line_of_an_item_named_in_the_path(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "lights:\n  - name: led\n    duty: 1\n  - name: lamp\n    duty: 2\n", encoding="utf-8"
    )
    _, where = read_yaml(path)
    assert where.walk(["lights", Named("lamp"), "duty"]) == (2, 5)
    assert where.walk(["lights", Named("nope"), "duty"]) == (None, 1)  # the list's own line
    err = where.error(["lights", Named("lamp"), "duty"], "must be > 0")
    assert str(err) == f"{path}:5: lights[name=lamp].duty: must be > 0"
    assert Where(None, {}).error(["a", 0], "x").param == "a[0]"
