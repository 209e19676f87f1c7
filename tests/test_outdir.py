"""Tests of output folders that appear whole or not at all, and of the JSON provenance writer.

Expected behaviour comes from the docstring of flickervideo/io/outdir.py and ``docs/design.md``,
"Safety" (outputs whole or not at all): an earlier output (its record names the kind, and it holds
only the kind's files) is replaced, a folder of anything else is refused unless ``overwrite``, a
failure leaves the target as it was and no temporary folder behind.
"""

from __future__ import annotations

import json
import math
import sys
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest

from flickervideo import __version__
from flickervideo.errors import InputError
from flickervideo.io import output_folder, provenance, write_json
from flickervideo.io.outkind import OutputKind

MARKER = "run.json"
#: An output kind of these tests: its record, and any ``*.txt`` file.
KIND = OutputKind(name="test", marker=MARKER, kind="flickervideo test", files=(r"[a-z]+\.txt",))
RECORD = json.dumps({"kind": "flickervideo test", "software": {"flickervideo": __version__}})


def _leftovers(parent: Path, name: str) -> list[str]:
    """Hidden temporary folders (partial or old) of target ``name`` left in ``parent``."""
    return sorted(p.name for p in parent.iterdir() if p.name.startswith(f".{name}."))


def _write_output(target: Path, text: str, **kw) -> None:
    with output_folder(target, kind=KIND, **kw) as tmp:
        assert tmp.parent == target.parent and tmp != target
        (tmp / MARKER).write_text(RECORD)
        (tmp / "data.txt").write_text(text)


def test_new_folder_is_created(tmp_path):
    target = tmp_path / "deep" / "out"
    _write_output(target, "one")
    assert (target / "data.txt").read_text() == "one"
    assert sorted(p.name for p in target.iterdir()) == sorted([MARKER, "data.txt"])
    assert _leftovers(target.parent, "out") == []


def test_nothing_appears_until_the_block_ends(tmp_path):
    target = tmp_path / "out"
    with output_folder(target, kind=KIND) as tmp:
        (tmp / MARKER).write_text(RECORD)
        assert not target.exists()  # work goes to a hidden temporary folder beside the target
        assert tmp.parent == tmp_path and tmp.name.startswith(".out.partial-")
    assert target.is_dir() and not tmp.exists()


def test_earlier_output_is_replaced_whole(tmp_path):
    target = tmp_path / "out"
    _write_output(target, "one")
    (target / "stale.txt").write_text("from the first run")  # a file of the kind's own
    _write_output(target, "two")
    assert (target / "data.txt").read_text() == "two"
    assert not (target / "stale.txt").exists()  # replaced, not merged
    assert _leftovers(tmp_path, "out") == []


def test_empty_existing_folder_is_used(tmp_path):
    target = tmp_path / "out"
    target.mkdir()
    _write_output(target, "one")
    assert (target / "data.txt").read_text() == "one"


def test_folder_of_other_files_is_refused(tmp_path):
    target = tmp_path / "photos"
    target.mkdir()
    (target / "holiday.jpg").write_bytes(b"precious")
    with pytest.raises(InputError, match=r"photos: folder holds other files \(no run\.json"):
        _write_output(target, "one")
    assert sorted(p.name for p in target.iterdir()) == ["holiday.jpg"]
    assert (target / "holiday.jpg").read_bytes() == b"precious"
    assert _leftovers(tmp_path, "photos") == []


def test_folder_of_other_files_is_replaced_with_overwrite(tmp_path):
    target = tmp_path / "photos"
    target.mkdir()
    (target / "holiday.jpg").write_bytes(b"precious")
    _write_output(target, "one", overwrite=True)
    assert sorted(p.name for p in target.iterdir()) == sorted([MARKER, "data.txt"])


def test_marker_must_be_a_file(tmp_path):
    target = tmp_path / "out"
    (target / MARKER).mkdir(parents=True)  # a folder named like the marker is no marker
    with pytest.raises(InputError, match=r"folder holds other files"):
        _write_output(target, "one")


@pytest.mark.parametrize("exc", [RuntimeError("boom"), KeyboardInterrupt()])
def test_failure_inside_the_block_leaves_no_partial_folder(tmp_path, exc):
    target = tmp_path / "out"
    with pytest.raises(type(exc)), output_folder(target, kind=KIND) as tmp:
        (tmp / "half.txt").write_text("half")
        raise exc
    assert not target.exists()
    assert not tmp.exists()
    assert _leftovers(tmp_path, "out") == []


def test_failure_leaves_the_old_folder_intact(tmp_path):
    target = tmp_path / "out"
    _write_output(target, "one")
    before = {p.name: p.read_bytes() for p in target.iterdir()}
    with pytest.raises(ValueError, match="boom"), output_folder(target, kind=KIND) as tmp:
        (tmp / MARKER).write_text(RECORD)
        (tmp / "data.txt").write_text("two")
        raise ValueError("boom")
    assert {p.name: p.read_bytes() for p in target.iterdir()} == before
    assert _leftovers(tmp_path, "out") == []


def test_path_that_is_a_file_is_refused(tmp_path):
    target = tmp_path / "results.csv"
    target.write_text("a,b\n")
    for overwrite in (False, True):
        with pytest.raises(InputError, match=r"results\.csv: exists and is not a folder"):
            _write_output(target, "one", overwrite=overwrite)
    assert target.read_text() == "a,b\n"
    assert _leftovers(tmp_path, "results.csv") == []


def test_input_error_is_an_os_error_and_package_error(tmp_path):
    from flickervideo.errors import FlickerVideoError

    target = tmp_path / "f"
    target.write_text("x")
    with pytest.raises(OSError), output_folder(target, kind=KIND):
        pass
    with pytest.raises(FlickerVideoError), output_folder(target, kind=KIND):
        pass


# ---------------------------------------------------------------------------------------------
# write_json and provenance


def test_write_json_converts_numpy_types_and_non_finite(tmp_path):
    data = {
        "f32": np.float32(1.5),
        "f64": np.float64(0.1),
        "i64": np.int64(7),
        "b": np.bool_(True),
        "arr": np.array([[1, 2], [3, 4]]),
        "arr_f": np.array([0.5, np.inf]),
        "scalar_arr": np.array(2.5),
        "inf": math.inf,
        "ninf": -np.inf,
        "nan": float("nan"),
        "tuple": (1, np.float64(2.0)),
        "path": tmp_path / "x.txt",
        3: "int key",
        "nested": {"deep": [np.int32(1), {"x": np.float64(-0.0)}]},
        "plain": [None, True, "s"],
    }
    path = tmp_path / "out.json"
    write_json(path, data)
    text = path.read_text(encoding="utf-8")
    assert text.endswith("\n")
    back = json.loads(text)  # strict JSON: no bare Infinity / NaN tokens
    assert "Infinity" not in text and "NaN" not in text
    assert back["f32"] == 1.5 and back["f64"] == 0.1 and back["i64"] == 7
    assert back["b"] is True
    assert back["arr"] == [[1, 2], [3, 4]]
    assert back["arr_f"] == [0.5, "inf"]
    assert back["scalar_arr"] == 2.5
    assert back["inf"] == "inf" and back["ninf"] == "-inf" and back["nan"] == "nan"
    assert back["tuple"] == [1, 2.0]
    assert back["path"] == str(tmp_path / "x.txt")
    assert back["3"] == "int key"
    assert back["nested"] == {"deep": [1, {"x": -0.0}]}
    assert back["plain"] == [None, True, "s"]


def test_provenance_record():
    rec = provenance(command=["flickervideo", "study", "p2020"])
    assert rec["software"]["flickervideo"] == __version__
    assert rec["software"]["numpy"] == np.__version__
    assert rec["software"]["python"] == ".".join(map(str, sys.version_info[:3]))
    assert rec["command"] == ["flickervideo", "study", "p2020"]
    created = datetime.fromisoformat(rec["created_utc"])
    assert created.utcoffset() is not None and created.utcoffset().total_seconds() == 0
    assert provenance()["command"] == list(sys.argv)
