"""Hostile scene, sweep and data files, read by the rules of ``docs/design.md``, "Safety" (files
read safely, one-line errors): each case as a named regression test.

Where the cases come from: an adversarial campaign against the loaders (a 400-digit width, NUL
bytes, nesting 1000 deep, ``name: "\\ud800"``, a billion-laughs alias bomb, ``/dev/zero`` and a FIFO
as a scene, CSV errors that printed ``/etc/passwd``, ``background: null``, names such as
``../../x``). The rule every test checks: a one-line :class:`~flickervideo.errors
.FlickerVideoError` (``ParameterError``-class ``SceneError`` or ``InputError``) naming the file,
its line where there is one, and the key; from the command line exit status 2, one stderr line
and no traceback; never a hang (each read is timed), never the file's content in a message.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import jsonschema
import pytest

from flickervideo._checks import SHOW_LIMIT, show
from flickervideo._files import MAX_TEXT_FILE_BYTES
from flickervideo.config.fields import NAME_PATTERN, safe_name
from flickervideo.config.yaml import MAX_DEPTH, MAX_NODES
from flickervideo.errors import FlickerVideoError, InputError, SceneError
from flickervideo.scene import json_schema, load_scene, scene_from_dict
from flickervideo.sweep.load import is_sweep_file, load_sweep, sweep_from_dict, sweep_schema

SCENE = """\
camera:
  width: 64
  height: 48
  fps: 30
  frames: 2
  exposure_ms: 5
lights:
  - name: lamp
    rect: [8, 8, 16, 16]
    source: {kind: pwm, frequency_hz: 90, duty_cycle: 0.5}
"""
SWEEP = """\
light: {kind: pwm, frequency_hz: 70, duty_cycle: 0.1}
camera: {fps: 30, frames: 30, exposure_ms: 5}
axes:
  light.duty_cycle: [0.1, 0.5]
metrics: [fmi]
"""
PHYSICAL = """\
camera: {width: 64, height: 48, fps: 30, frames: 2, exposure_ms: 5}
sensor: {}
lights:
  - name: lamp
    rect: [8, 8, 16, 16]
    luminance_cd_m2: 100
    spectrum: SPECTRUM
    source: SOURCE
"""
# a: 9 strings; b: 9 a's; ... i: 9^9 (387 million) strings once expanded
BOMB = 'a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]\n' + "".join(
    f"{n}: &{n} [{', '.join([f'*{p}'] * 9)}]\n" for p, n in zip("abcdefgh", "bcdefghi", strict=True)
)


def _write(tmp_path: Path, text: str | bytes, name: str = "scene.yaml") -> Path:
    p = tmp_path / name
    p.write_bytes(text.encode("utf-8") if isinstance(text, str) else text)
    return p


def _refused(load, path: Path, pattern: str, exc: type[Exception] = FlickerVideoError) -> str:
    """``load(path)`` raises ``exc`` within 5 s with one line that matches ``pattern``."""
    start = time.monotonic()
    with pytest.raises(exc, match=pattern) as info:
        load(path)
    assert time.monotonic() - start < 5, "too slow: a hostile file must be refused at once"
    message = str(info.value)
    assert isinstance(info.value, FlickerVideoError)
    assert "\n" not in message and "\r" not in message, message
    assert len(message.replace(str(path), "")) <= 300, message
    return message


def _cli(args: list[str], cwd: Path, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    """``flickervideo ARGS`` in a subprocess (a hang, a crash or a signal would show)."""
    return subprocess.run(
        [sys.executable, "-m", "flickervideo", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def _one_error_line(proc: subprocess.CompletedProcess[str]) -> str:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("flickervideo: error: "), proc.stderr
    assert "Traceback" not in proc.stderr
    return lines[0]


# -- 1. integers beyond any range ------------------------------------------------------------


@pytest.mark.parametrize("key", ["width", "height", "fps", "frames", "exposure_ms"])
def test_400_digit_integer_is_refused_by_name_not_overflow(tmp_path, key):
    text = SCENE.replace(f"  {key}: ", f"  {key}: {'9' * 400} #", 1)
    msg = _refused(load_scene, _write(tmp_path, text), rf"scene\.yaml:\d+: camera\.{key}: ")
    assert "400 digits" in msg and "9999999999" not in msg


def test_integer_beyond_pythons_digit_limit_is_refused_with_its_line(tmp_path):
    text = SCENE.replace("  fps: 30", f"  fps: {'9' * 5000}")
    _refused(load_scene, _write(tmp_path, text), r"scene\.yaml:4:8: an integer of 5000 char")


def test_400_digit_integers_in_a_sweep_and_as_seed(tmp_path):
    p = _write(tmp_path, SWEEP.replace("frames: 30", f"frames: {'9' * 400}"), "s.yaml")
    _refused(load_sweep, p, r"s\.yaml:2: camera\.frames: must be at most 9007199254740991")
    p = _write(tmp_path, f"seed: {'9' * 400}\n" + SCENE)
    _refused(load_scene, p, r"scene\.yaml:1: seed: .*an integer of 400 digits")


# -- 2. NUL and control bytes ------------------------------------------------------------------


@pytest.mark.parametrize("byte", ["\x00", "\x01", "\x1b", "\x7f"])
def test_control_byte_in_a_scene_names_the_file_line_and_character(tmp_path, byte):
    text = SCENE.replace("name: lamp", f"name: la{byte}mp")
    code = re.escape(f"U+{ord(byte):04X}")
    _refused(load_scene, _write(tmp_path, text), rf"scene\.yaml:8:\d+: .*{code}", SceneError)


def test_control_byte_in_a_sweep_names_the_file_and_line(tmp_path):
    p = _write(tmp_path, SWEEP.replace("[fmi]", "[fmi\x00]"), "s.yaml")
    _refused(load_sweep, p, r"s\.yaml:5:\d+: .*U\+0000", SceneError)


def test_escaped_control_character_is_refused_with_its_key(tmp_path):
    # "\0" and "\e" in a double-quoted string: the raw file is clean, the value is not
    text = SCENE.replace("name: lamp", 'name: "la\\0mp"')
    _refused(load_scene, _write(tmp_path, text), r"scene\.yaml:8: lights\[0\]\.name: .*U\+0000")
    with pytest.raises(SceneError, match=r"description: the text holds U\+001B"):
        scene_from_dict({"camera": {"width": 8}, "description": "a\x1bb"})


# -- 3. nesting ---------------------------------------------------------------------------------


@pytest.mark.parametrize("depth", [MAX_DEPTH + 1, 1000, 100_000])
@pytest.mark.parametrize("brackets", ["[]", "{}"])
def test_deep_nesting_is_refused_while_composing_not_recursion_error(tmp_path, depth, brackets):
    open_, close = brackets
    inner = "1" if brackets == "[]" else "a: 1"
    body = (open_ if brackets == "[]" else "{a: ") * depth + inner + close * depth
    p = _write(tmp_path, SCENE + f"description: {body}\n")
    _refused(load_scene, p, rf"scene\.yaml:11:\d+: lists and mappings nested more than {MAX_DEPTH}")


def test_nesting_at_the_limit_is_read_then_refused_as_a_value(tmp_path):
    p = _write(tmp_path, SCENE + "description: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1))
    _refused(load_scene, p, r"scene\.yaml:11: description: must be a non-empty string")


def test_deep_nesting_built_in_code_is_refused():
    value: object = 1
    for _ in range(5000):
        value = [value]
    with pytest.raises(SceneError, match=rf"nested more than {MAX_DEPTH} deep"):
        scene_from_dict({"camera": {"width": 8}, "description": value})
    with pytest.raises(SceneError, match=rf"nested more than {MAX_DEPTH} deep"):
        sweep_from_dict({"light": {"kind": "pwm"}, "description": value})


# -- 4. lone surrogates ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("old", "new", "where"),
    [
        ("name: lamp", 'name: "\\ud800"', r"scene\.yaml:8: lights\[0\]\.name"),
        ("camera:", 'name: "a\\udfffb"\ncamera:', r"scene\.yaml:1: name"),
        ("camera:", 'description: "\\ud83d"\ncamera:', r"scene\.yaml:1: description"),
    ],
)
def test_lone_surrogate_is_refused_at_validate(tmp_path, old, new, where):
    p = _write(tmp_path, SCENE.replace(old, new, 1))
    _refused(load_scene, p, where + r": the text holds U\+D[89A-F][0-9A-F]{2} .*lone surrogate")


def test_lone_surrogate_from_code_is_refused():
    with pytest.raises(SceneError, match=r"name: the text holds U\+D800"):
        scene_from_dict({"name": "\ud800", "camera": {"width": 8}})


def test_a_real_astral_character_is_text_not_a_surrogate(tmp_path):
    p = _write(tmp_path, SCENE.replace("camera:", 'description: "\\U0001F6A6 🚦"\ncamera:'))
    assert load_scene(p).camera.width == 64  # an astral character is one character


# -- 5. alias bombs and long values ---------------------------------------------------------------


@pytest.mark.parametrize("key", ["name", "camera", "seed", "description"])
def test_alias_bomb_is_refused_at_once_with_a_short_message(tmp_path, key):
    p = _write(tmp_path, BOMB + f"{key}: *i\n" + ("" if key == "camera" else SCENE))
    msg = _refused(load_scene, p, r"scene\.yaml:\d+:\d+: an alias repeating \d+ values")
    assert "lol" not in msg


def test_alias_bomb_in_a_sweep(tmp_path):
    p = _write(tmp_path, BOMB + "name: *i\n" + SWEEP, "s.yaml")
    _refused(load_sweep, p, r"s\.yaml:\d+:\d+: an alias repeating")


def test_many_small_aliases_stop_at_the_node_budget(tmp_path):
    # each alias repeats 1000 nodes (within the per-alias limit); 200 of them exceed the budget
    head = "x: &x [" + ", ".join(["1"] * 999) + "]\n"
    p = _write(tmp_path, head + "y: [" + ", ".join(["*x"] * 200) + "]\n" + SCENE)
    _refused(load_scene, p, rf"aliases repeat values to more than {MAX_NODES} values")


def test_a_few_aliases_are_fine(tmp_path):
    text = SCENE.replace("rect: [8, 8, 16, 16]", "rect: &r [8, 8, 16, 16]")
    text += "  - name: lamp2\n    rect: *r\n    source: {kind: constant, level: 1}\n"
    assert len(load_scene(_write(tmp_path, text)).lights) == 2


def test_every_quoted_value_is_cut():
    assert len(show("x" * 10**6)) == SHOW_LIMIT
    assert show(10**400) == "<an integer of 401 digits>"
    level = ["lol"] * 9
    for _ in range(8):
        level = [level] * 9  # shared, as an alias bomb's lists are: 9^9 strings
    start = time.monotonic()
    assert len(show(level)) == SHOW_LIMIT and show(level).endswith("...")
    assert len(show({"k" * 200: level})) == SHOW_LIMIT
    assert time.monotonic() - start < 1


def test_long_values_and_keys_are_cut_in_messages(tmp_path):
    text = SCENE.replace("kind: pwm", "kind: " + "p" * 5000)
    msg = _refused(load_scene, _write(tmp_path, text), r"lights\[0\]\.source\.kind: 'ppp")
    assert "p" * 100 not in msg
    text = SCENE.replace("  fps: 30", "  fps: 30\n  " + "k" * 500 + "x: 1")
    msg = _refused(load_scene, _write(tmp_path, text), r"camera\['k+\.\.\.\]: unknown key")
    assert "k" * 100 not in msg


# -- 6. only regular files, of limited size --------------------------------------------------------


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "fifo.yaml"
    os.mkfifo(path)
    return path


def test_dev_zero_is_refused_at_once():
    why = r"not a regular file \(a character device\)"
    _refused(load_scene, Path("/dev/zero"), rf"/dev/zero: cannot read the scene file: {why}")
    _refused(load_sweep, Path("/dev/zero"), rf"/dev/zero: cannot read the sweep file: {why}")


def test_fifo_is_refused_without_blocking(fifo):
    _refused(load_scene, fifo, r"fifo\.yaml: cannot read the scene file: .*\(a FIFO\)", InputError)
    _refused(load_sweep, fifo, r"fifo\.yaml: cannot read the sweep file: .*\(a FIFO\)", InputError)
    assert not is_sweep_file(fifo)  # what the validate command asks first


def test_directory_is_refused(tmp_path):
    (tmp_path / "d.yaml").mkdir()
    _refused(load_scene, tmp_path / "d.yaml", r"d\.yaml: .*not a regular file \(a directory\)")


def test_file_beyond_the_size_cap_is_refused_before_reading(tmp_path):
    p = tmp_path / "big.yaml"
    with open(p, "wb") as fh:
        fh.truncate(MAX_TEXT_FILE_BYTES + 1)  # sparse: costs no disk
    _refused(
        load_scene,
        p,
        r"big\.yaml: cannot read the scene file: 16777217 bytes, more than the 16 MiB allowed",
    )


def _physical(
    tmp_path: Path, *, spectrum: str = "D65", source: str = "{kind: constant, level: 1}"
) -> Path:
    return _write(tmp_path, PHYSICAL.replace("SPECTRUM", spectrum).replace("SOURCE", source))


@pytest.mark.parametrize("what", ["waveform", "spectrum"])
@pytest.mark.parametrize("kind", ["fifo", "dev", "big"])
def test_referenced_csv_files_are_read_only_if_regular_and_small(tmp_path, what, kind):
    if kind == "fifo":
        os.mkfifo(tmp_path / "data.csv")
        target, why = "data.csv", r"\(a FIFO\)"
    elif kind == "dev":
        target, why = "/dev/zero", r"\(a character device\)"
    else:
        with open(tmp_path / "data.csv", "wb") as fh:
            fh.truncate(MAX_TEXT_FILE_BYTES + 1)
        target, why = "data.csv", r"16777217 bytes, more than the 16 MiB allowed"
    if what == "waveform":
        p = _physical(tmp_path, source=f"{{kind: tabulated, csv: {target}}}")
    else:
        p = _physical(tmp_path, spectrum=f"{{csv: {target}}}")
    csv = "waveform CSV" if what == "waveform" else "spectral radiance CSV"
    _refused(load_scene, p, rf"scene\.yaml:\d+: lights\[0\]\..*cannot read the {csv}: .*{why}")


def test_background_image_must_be_a_regular_file(tmp_path, fifo):
    text = SCENE + f"background: {{image: {fifo.name}}}\n"
    _refused(load_scene, _write(tmp_path, text), r"background\.image: .*\(a FIFO\)")
    text = SCENE + "background: {image: /dev/zero}\n"
    _refused(load_scene, _write(tmp_path, text), r"background\.image: .*character device")


def test_cli_render_of_dev_zero_and_fifo_exits_2_with_one_line(tmp_path, fifo):
    line = _one_error_line(_cli(["render", "/dev/zero", "-o", "out"], tmp_path))
    assert "/dev/zero: cannot read the scene file: not a regular file" in line
    line = _one_error_line(_cli(["render", fifo.name, "-o", "out"], tmp_path, timeout=30))
    assert "(a FIFO)" in line
    assert not (tmp_path / "out").exists()


def test_cli_validate_of_a_fifo_and_deep_nesting_exits_2(tmp_path, fifo):
    deep = _write(tmp_path, SCENE + "description: " + "[" * 5000 + "]" * 5000 + "\n", "deep.yaml")
    _one_error_line(_cli(["validate", deep.name], tmp_path))
    _one_error_line(_cli(["validate", fifo.name], tmp_path, timeout=10))


# -- 7. CSV messages name the file and line, never the content ------------------------------------

SECRET = "root:x:0:0:SECRET-TOKEN:/root:/bin/bash"  # the first line of /etc/passwd
SECRET_CELLS = "root,SECRET-TOKEN"


@pytest.mark.parametrize(
    ("body", "line", "expected"),
    [
        ("time_s,level\n0,0\n" + SECRET + "\n", 3, r"expected two columns \(time_s, lev"),
        ("time_s,level\n0,0\n" + SECRET_CELLS + "\n", 3, r"time_s and level must be numbers"),
        ("0,0\n0.001,1\n0.002\n", 3, r"expected two columns \(time_s, level\), got 1"),
        (SECRET_CELLS + "\n" + SECRET_CELLS + "\n", 2, r"time_s and level must be numbers"),
        ("0,0\n0.001,nan\n", 2, r"values must be finite"),
    ],
)
def test_waveform_csv_message_names_file_line_and_expectation_not_content(
    tmp_path, body, line, expected
):
    (tmp_path / "w.csv").write_text(body, encoding="utf-8")
    p = _physical(tmp_path, source="{kind: tabulated, csv: w.csv}")
    msg = _refused(load_scene, p, rf"w\.csv, line {line}: {expected}")
    assert "SECRET" not in msg and "/bin/bash" not in msg


@pytest.mark.parametrize("where", ["spectrum", "qe", "filter"])
def test_spectral_csv_message_never_quotes_a_line(tmp_path, where):
    text = f"wavelength_nm,value\n400,0.1\n{SECRET_CELLS}\n"
    (tmp_path / "c.csv").write_text(text, encoding="utf-8")
    if where == "spectrum":
        p = _physical(tmp_path, spectrum="{csv: c.csv}")
    else:
        key = "qe: {csv: c.csv}" if where == "qe" else "filters: {R: {csv: c.csv}}"
        text = PHYSICAL.replace("sensor: {}", f"sensor: {{{key}}}")
        p = _write(
            tmp_path,
            text.replace("SPECTRUM", "D65").replace("SOURCE", "{kind: constant, level: 1}"),
        )
    msg = _refused(load_scene, p, r"c\.csv, line 3: wavelength_nm and .* must be numbers")
    assert "SECRET" not in msg


@pytest.mark.parametrize("data", [b"\xff\xfe0\x001\x00", bytes(range(256)), b"0,0\n1,\xc3(\n"])
def test_binary_csv_is_a_clean_error(tmp_path, data):
    (tmp_path / "w.csv").write_bytes(data)
    p = _physical(tmp_path, source="{kind: tabulated, csv: w.csv}")
    _refused(load_scene, p, r"w\.csv:\d+: the waveform CSV is not UTF-8 text \(byte 0x[0-9a-f]{2}")


def test_binary_scene_is_a_clean_error(tmp_path):
    p = _write(tmp_path, b"camera:\n  width: \xff\xfe\n")
    _refused(
        load_scene, p, r"scene\.yaml:2: the scene file is not UTF-8 text \(byte 0xff", InputError
    )


def test_sweep_waveform_csv_is_read_the_same_way(tmp_path):
    (tmp_path / "w.csv").write_text(f"0,0\n{SECRET_CELLS}\n", encoding="utf-8")
    text = SWEEP.replace(
        "kind: pwm, frequency_hz: 70, duty_cycle: 0.1", "kind: tabulated, csv: w.csv"
    )
    p = _write(tmp_path, text.replace("light.duty_cycle", "light.offset"), "s.yaml")
    msg = _refused(load_sweep, p, r"s\.yaml:1: light\.csv: .*w\.csv, line 2: time_s and level")
    assert "SECRET" not in msg


# -- 8. background: null, and loader and schema agree on null sections ---------------------------

SCENE_VALIDATOR = jsonschema.Draft202012Validator(json_schema())


@pytest.mark.parametrize(
    "key", ["background", "optics", "sensor", "hdr", "measure", "output", "lights", "rois",
            "seed", "name", "description"],
)  # fmt: skip
def test_null_sections_the_loader_and_the_schema_agree(key):
    doc = json.loads(json.dumps({"camera": {"width": 64, "height": 48, "fps": 30, "frames": 2,
                                            "exposure_ms": 5}, key: None}))  # fmt: skip
    schema_ok = SCENE_VALIDATOR.is_valid(doc)
    try:
        scene_from_dict(doc)
        loader_ok = True
    except FlickerVideoError:
        loader_ok = False
    assert schema_ok == loader_ok, (key, schema_ok, loader_ok)


def test_background_null_is_the_default_background(tmp_path):
    scene = load_scene(_write(tmp_path, SCENE + "background: null\n"))
    assert scene.background.level == 0.0 and scene.background.image is None
    assert SCENE_VALIDATOR.is_valid({"camera": {"width": 8, "height": 8, "fps": 1, "frames": 1},
                                     "background": None})  # fmt: skip


# -- 9. names: one safe path component ----------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("../../x", "must be one folder name"),
        ("/tmp/abs", "must be one folder name"),
        (".", "must be one folder name"),
        ("..", "must be one folder name"),
        (".hidden", "must be one folder name"),
        ("-rf", "must be one folder name"),
        ("a/b", "must be one folder name"),
        ("a b", "must be one folder name"),
        ("x" * 300, "must be at most 100 characters, got 300"),
        ("a\\0b", r"the text holds U\+0000"),
        ("", "must be a non-empty string"),
    ],
)
def test_unsafe_scene_names_are_refused(tmp_path, name, why):
    p = _write(tmp_path, f'name: "{name}"\n' + SCENE)
    msg = _refused(load_scene, p, rf"scene\.yaml:1: name: {why}")
    assert "x" * 100 not in msg
    p = _write(tmp_path, f'name: "{name}"\n' + SWEEP, "s.yaml")
    _refused(load_sweep, p, rf"s\.yaml:1: name: {why}")


@pytest.mark.parametrize("name", ["a", "traffic_light", "p2020.v2", "A-1_b.c", "9" * 100])
def test_safe_names_are_kept(tmp_path, name):
    assert load_scene(_write(tmp_path, f"name: {name!r}\n" + SCENE)).name == name


def test_the_schema_states_the_name_rule():
    for schema in (json_schema(), sweep_schema()):
        name = schema["properties"]["name"]
        assert name["pattern"] == NAME_PATTERN and name["maxLength"] == 100
        v = jsonschema.Draft202012Validator(name)
        for bad in ("../../x", "/abs", ".", "..", "x" * 101, "a\x00b", ".x", "-x"):
            assert not v.is_valid(bad), bad
        assert v.is_valid("x" * 100) and v.is_valid("p2020.v2")


@pytest.mark.parametrize(
    ("stem", "name"),
    [("my scene (1)", "my_scene__1_"), (".hidden", "hidden"), ("...", "scene"),
     ("été", "t_"), ("x" * 200, "x" * 100), ("-x", "x")],
)  # fmt: skip
def test_names_from_a_file_stem_are_made_safe(tmp_path, stem, name):
    assert safe_name(stem, fallback="scene") == name
    p = _write(tmp_path, SCENE, f"{stem}.yaml")
    assert load_scene(p).name == name


def test_cli_render_refuses_an_escaping_name_and_writes_nothing(tmp_path):
    (tmp_path / "work").mkdir()
    _write(tmp_path / "work", 'name: "../../x"\n' + SCENE)
    line = _one_error_line(_cli(["render", "scene.yaml"], tmp_path / "work"))
    assert "scene.yaml:1: name: must be one folder name" in line
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["scene.yaml", "work"]


def test_published_schemas_are_strict_json():
    # no Infinity or NaN (a sweep's full_well defaults to .inf): JSON tools must read them
    for schema in (json_schema(), sweep_schema()):
        assert json.loads(json.dumps(schema, allow_nan=False)) == schema
