"""The timing diagram (flickervideo.report.diagram) and ``flickervideo plot``.

Where the expected values come from: the exposure window of row r of frame k is
[start + k / fps + r * line_time, ... + exposure] (``DESIGN.md`` "Exposure placement"), so the
bars of the lower panel must start there and be ``exposure_ms`` long (the axis is in ms); the
rows drawn are ``rows`` evenly spaced rows from the top to the bottom one; the panels are one
per light (plus the background when it flickers) and the timing panel. PNG files begin with the
8-byte signature of the PNG specification. Errors are those the module documents (frames >= 1,
rows >= 2, known light names).
"""

from __future__ import annotations

import matplotlib.image
import numpy as np
import pytest
import yaml
from _cli import run_cli
from matplotlib.figure import Figure

from flickervideo.errors import ParameterError
from flickervideo.report import timing_diagram
from flickervideo.scene import scene_from_dict

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

SCENE = """\
name: diag
camera: {width: 64, height: 48, fps: 30, frames: 10, exposure_ms: 5, line_time_us: 300,
         start_ms: 2}
background: {level: 0.1}
lights:
  - {name: a, rect: [10, 8, 20, 16], source: {kind: pwm, frequency_hz: 70, duty_cycle: 0.3}}
  - {name: b, rect: [40, 8, 10, 10], source: {kind: ac, mains_hz: 50}}
"""


def _scene(camera=None, **background):
    d = yaml.safe_load(SCENE)
    d["camera"].update(camera or {})
    if background:
        d["background"] = background
    return scene_from_dict(d, name="diag")


def test_diagram_panels():
    fig = timing_diagram(_scene())
    assert isinstance(fig, Figure)
    axes = fig.get_axes()
    assert len(axes) == 3  # a, b and the timing panel; the steady background is not drawn
    assert [ax.get_title(loc="left") for ax in axes[:2]] == ["a", "b"]
    flicker = _scene(level=0.2, source={"kind": "ac", "mains_hz": 60})
    axes = timing_diagram(flicker).get_axes()
    assert [ax.get_title(loc="left") for ax in axes[:3]] == ["background", "a", "b"]
    only = timing_diagram(_scene(), lights=["b", "background"]).get_axes()
    assert [ax.get_title(loc="left") for ax in only[:2]] == ["b", "background"]


@pytest.mark.parametrize(("frames", "rows"), [(1, 2), (3, 9), (2, 48)])
def test_diagram_bars_are_the_exposure_windows(frames, rows):
    s = _scene()
    ax = timing_diagram(s, frames=frames, rows=rows).get_axes()[-1]
    bars = sorted(
        ((p.get_x(), p.get_width(), p.get_y() + p.get_height() / 2) for p in ax.patches),
        key=lambda b: (b[0], b[2]),
    )
    sel = np.unique(np.linspace(0, 47, rows).round().astype(int))
    want = sorted(
        ((2.0 + 1000 * k / 30 + 0.3 * r, 5.0, float(r)) for k in range(frames) for r in sel),
        key=lambda b: (b[0], b[2]),
    )
    assert len(bars) == len(want) == frames * len(sel)
    np.testing.assert_allclose(np.array(bars), np.array(want), rtol=0, atol=1e-9)
    assert "rolling shutter: line time 300 us" in ax.get_title(loc="left")
    assert "exposure 5 ms" in ax.get_title(loc="left")


def test_diagram_of_a_global_shutter():
    s = _scene(camera={"line_time_us": 0})
    ax = timing_diagram(s, frames=2, rows=3).get_axes()[-1]
    starts = sorted({round(p.get_x(), 9) for p in ax.patches})
    assert starts == [2.0, round(2.0 + 1000 / 30, 9)]  # every row starts with its frame
    assert ax.get_title(loc="left").startswith("global shutter")


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"frames": 0}, r"frames must be >= 1, got 0"),
        ({"frames": -2}, r"frames must be >= 1, got -2"),
        ({"rows": 1}, r"rows must be >= 2, got 1"),
        ({"lights": ["nope"]}, r"no light is named 'nope'; lights: a, b"),
        ({"lights": ["a", "c"]}, r"no light is named 'c'"),
    ],
)
def test_diagram_errors(kwargs, pattern):
    with pytest.raises(ParameterError, match=pattern):
        timing_diagram(_scene(), **kwargs)


def test_cli_plot_writes_a_png(tmp_path):
    scene = tmp_path / "diag.yaml"
    scene.write_text(SCENE)
    out = tmp_path / "figs" / "x.png"
    rc, stdout, err = run_cli(["plot", str(scene), "-o", str(out), "--frames", "2", "--rows", "5"])
    assert rc == 0 and err == "" and stdout == f"wrote {out}\n"
    data = out.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    img = matplotlib.image.imread(out)
    assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 600
    assert np.ptp(img[..., :3]) > 0.5  # something is drawn
    assert sorted(p.name for p in out.parent.iterdir()) == ["x.png"]  # no partial file left


def test_cli_plot_default_output(tmp_path, monkeypatch):
    scene = tmp_path / "diag.yaml"
    scene.write_text(SCENE)
    monkeypatch.chdir(tmp_path)
    rc, _, _ = run_cli(["plot", str(scene)])
    assert rc == 0
    assert (tmp_path / "outputs" / "diag_timing.png").read_bytes()[:8] == PNG_SIGNATURE


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["--lights", "zz"], "no light is named 'zz'; lights: a, b"),
        (["--frames", "0"], "frames must be >= 1, got 0"),
        (["--rows", "1"], "rows must be >= 2, got 1"),
    ],
)
def test_cli_plot_errors(tmp_path, args, pattern):
    scene = tmp_path / "diag.yaml"
    scene.write_text(SCENE)
    out = tmp_path / "x.png"
    rc, stdout, err = run_cli(["plot", str(scene), "-o", str(out), *args])
    assert rc == 2 and stdout == ""
    assert err == f"flickervideo: error: {pattern}\n"
    assert not out.exists()
