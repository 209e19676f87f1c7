"""A render on several threads: the same files as on one, errors raised, nothing left.

Frames are made and EXR files written on a pool of threads (flickervideo.render.parallel);
the noise of each frame comes from its own generator, so the outputs must be bit-identical to
a one-thread render: the digests of tests/_render_digest.py (EXR pixels and headers, the codes
handed to both video encoders, groundtruth.csv, rois.json, run.json) are compared.
"""

from __future__ import annotations

import json

import pytest
from _cli import run_cli
from _render_digest import render_digest, short_scene

from flickervideo.errors import FlickerVideoError
from flickervideo.io.writers import ExrWriter
from flickervideo.render import default_threads, render


@pytest.mark.parametrize("name", ["headlamp_hdr", "p2020_chart", "traffic_light_rggb"])
def test_threads_give_the_same_files(tmp_path, name):
    one = render_digest(name, tmp_path / "one", threads=1)
    three = render_digest(name, tmp_path / "three", threads=3)
    assert one == three
    assert json.loads((tmp_path / "three" / "run.json").read_text())["threads"] == 3


def test_default_is_every_core(tmp_path):
    render(short_scene("banding_ac50"), tmp_path / "r")
    record = json.loads((tmp_path / "r" / "run.json").read_text())
    assert record["threads"] == default_threads() >= 1


def test_an_error_on_a_writer_thread_is_raised_and_leaves_nothing(tmp_path, monkeypatch):
    original = ExrWriter.write

    def failing(self, k, planes):
        if k == 2:
            raise OSError(5, "injected write error")
        original(self, k, planes)

    monkeypatch.setattr(ExrWriter, "write", failing)
    with pytest.raises(OSError, match="injected"):
        render(short_scene("p2020_chart"), tmp_path / "r", threads=2, formats=["exr"])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_threads_must_be_a_whole_number(tmp_path, bad):
    with pytest.raises(FlickerVideoError, match="threads"):
        render(short_scene("banding_ac50"), tmp_path / "r", threads=bad)
    assert list(tmp_path.iterdir()) == []


def test_cli_threads(tmp_path):
    rc, _, err = run_cli(["render", "banding_ac50", "--frames", "4", "--threads", "2",
                            "-q", "-o", str(tmp_path / "r")])  # fmt: skip
    assert rc == 0, err
    assert json.loads((tmp_path / "r" / "run.json").read_text())["threads"] == 2
    rc, _, err = run_cli(["render", "banding_ac50", "--threads", "0", "-o", str(tmp_path / "s")])
    assert rc == 2 and err.count("\n") == 1 and "threads" in err, err
    assert not (tmp_path / "s").exists()
