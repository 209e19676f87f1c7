"""The timing diagram (flickervideo.report.diagram) and ``flickervideo plot``.

Where the expected values come from: the exposure window of row r of frame k is
[start + k / fps + r * line_time, ... + exposure] (``docs/design.md``, "Rolling-shutter windows"),
so the bars of the lower panel must start there and be ``exposure_ms`` long (the axis is in ms); the
rows drawn are ``rows`` evenly spaced rows from the top to the bottom one; the panels are one
per light (plus the background when it flickers) and the timing panel. PNG files begin with the
8-byte signature of the PNG specification. Errors are those the module documents (frames >= 1,
rows >= 2, known light names).

The light panels shade the exposure windows of the first and last row each light covers: a
rectangle [x, y, w, h] with integer edges covers rows y .. y + h - 1, less the rows a later light
hides across its whole width (lights are opaque, painted in order); ``headlamp_hdr``'s circle of
centre y 100 and radius 16 covers rows 84 .. 115. Which rows are shaded is read back from the
spans' x extents by inverting the window formula above, not from the labels.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.colors
import matplotlib.image
import numpy as np
import pytest
import yaml
from _cli import run_cli
from matplotlib.figure import Figure

from flickervideo.errors import ParameterError
from flickervideo.report import timing_diagram
from flickervideo.report.diagram import EXPOSURE_COLOURS, LEVEL_COLOUR, light_rows
from flickervideo.scene import load_scene, scene_from_dict

SCENES = Path(__file__).resolve().parents[1] / "flickervideo" / "scenes"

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


# a (rows 8-23) has rows 18-23 hidden by c (rows 18-27, columns 5-35 over a's 10-30); b rows
# 30-39; "hidden" lies wholly under c
LAYERED = [
    {"name": "b", "rect": [40, 30, 10, 10], "source": {"kind": "ac", "mains_hz": 50}},
    {"name": "hidden", "rect": [12, 20, 4, 4], "source": {"kind": "constant", "level": 1}},
    {"name": "c", "rect": [5, 18, 30, 10], "source": {"kind": "constant", "level": 1}},
]


def _layered():
    d = yaml.safe_load(SCENE)
    d["lights"] = d["lights"][:1] + LAYERED
    return scene_from_dict(d, name="layered")


def _x_extent(patch) -> tuple[float, float]:
    """A span's x extent in data units (ms), from its path (a Rectangle or a Polygon)."""
    x = patch.get_path().transformed(patch.get_patch_transform()).vertices[:, 0]
    return float(x.min()), float(x.max())


def _shaded(ax, *, start_ms, fps, line_ms, exposures_ms, offsets_ms):
    """{"filled"/"hatched": {(frame, row, exposure)}} read back from a light panel's spans.

    Each span must be one exposure window: a known exposure long, starting at
    start + k / fps + r x line time + offset_e for an integer frame k and row r.
    """
    out: dict[str, set[tuple[int, int, int]]] = {"filled": set(), "hatched": set()}
    for p in ax.patches:
        a, b = _x_extent(p)
        e = int(np.argmin([abs((b - a) - ms) for ms in exposures_ms]))
        assert b - a == pytest.approx(exposures_ms[e], abs=1e-9)
        since = a - start_ms - offsets_ms[e]
        k = int(since // (1000 / fps))
        r = (since - 1000 * k / fps) / line_ms
        assert r == pytest.approx(round(r), abs=1e-6), (a, b)
        out["hatched" if p.get_hatch() else "filled"].add((k, round(r), e))
    return out


def test_light_rows_are_the_rows_each_light_covers():
    assert light_rows(_layered()) == {
        "background": (0, 47),
        "a": (8, 17),
        "b": (30, 39),
        "hidden": None,
        "c": (18, 27),
    }
    assert light_rows(load_scene(SCENES / "headlamp_hdr.yaml"))["headlamp"] == (84, 115)


@pytest.mark.parametrize("rows", [9, (0, 47), (0, 20, 47)])
def test_the_light_panels_shade_the_rows_of_their_light(rows):
    """Whatever --rows says: each panel shades its light's first (filled) and last (hatched)."""
    fig = timing_diagram(_layered(), frames=2, rows=rows, lights=["a", "b", "hidden", "background"])
    axes = fig.get_axes()
    geometry = {"start_ms": 2.0, "fps": 30, "line_ms": 0.3, "exposures_ms": [5.0]}
    want = {"a": (8, 17), "b": (30, 39), "background": (0, 47)}
    for ax, name in zip(axes[:4], ["a", "b", "hidden", "background"], strict=True):
        got = _shaded(ax, offsets_ms=[0.0], **geometry)
        if name == "hidden":
            assert got == {"filled": set(), "hatched": set()}
            assert ax.get_title(loc="right").startswith("covers no row")
            continue
        first, last = want[name]
        assert got == {"filled": {(k, first, 0) for k in (0, 1)},
                       "hatched": {(k, last, 0) for k in (0, 1)}}  # fmt: skip
        assert ax.get_title(loc="right") == (
            f"covers rows {first}-{last}; shaded: the exposure windows of row {first} (filled) "
            f"and of row {last} (hatched)"
        )


def test_the_hdr_panel_shades_every_exposure_of_the_headlamp_rows():
    scene = load_scene(SCENES / "headlamp_hdr.yaml")
    cam = scene.camera
    ax = timing_diagram(scene, frames=3).get_axes()[0]
    got = _shaded(
        ax,
        start_ms=cam.start_ms,
        fps=cam.fps,
        line_ms=cam.line_time_us / 1000,
        exposures_ms=list(cam.exposures_ms),
        offsets_ms=list(cam.offsets_ms),
    )
    ks = range(scene.measure.start_frame, scene.measure.start_frame + 3)
    assert got == {
        "filled": {(k, 84, e) for k in ks for e in range(3)},
        "hatched": {(k, 115, e) for k in ks for e in range(3)},
    }


def _rgb(c) -> tuple[float, ...]:
    return tuple(round(v, 6) for v in matplotlib.colors.to_rgb(c))


@pytest.mark.parametrize("name", ["headlamp_hdr", "traffic_light", "p2020_chart"])
def test_a_colour_means_one_thing_and_the_legend_covers_no_data(name):
    """One colour per exposure in every panel, as the one legend says; the legend is outside."""
    scene = load_scene(SCENES / f"{name}.yaml")
    exposures = list(scene.camera.exposures_ms)
    fig = timing_diagram(scene)
    legends = fig.legends + [ax.get_legend() for ax in fig.get_axes() if ax.get_legend()]
    assert len(legends) == 1
    legend = {
        t.get_text(): h for t, h in zip(legends[0].texts, legends[0].legend_handles, strict=True)
    }
    names = (
        [f"e{e}: {ms:.4g} ms" for e, ms in enumerate(exposures)]
        if len(exposures) > 1
        else [f"exposure ({exposures[0]:.4g} ms)"]
    )
    colour = {e: _rgb(legend[n].get_facecolor()) for e, n in enumerate(names)}
    assert len(set(colour.values())) == len(exposures)  # one colour per exposure
    assert colour == {e: _rgb(EXPOSURE_COLOURS[e]) for e in range(len(exposures))}
    assert _rgb(legend["light level"].get_color()) == _rgb(LEVEL_COLOUR)
    *panels, bars = fig.get_axes()
    for ax in panels:  # a span has its exposure's colour (filled: face; hatched: hatch = edge)
        lines = {_rgb(line.get_color()) for line in ax.lines}
        assert lines <= {_rgb(LEVEL_COLOUR), *colour.values()}
        for p in ax.patches:
            a, b = _x_extent(p)
            e = int(np.argmin([abs((b - a) - ms) for ms in exposures]))
            seen = p.get_edgecolor() if p.get_hatch() else p.get_facecolor()
            assert _rgb(seen) == colour[e]
    for p in bars.patches:  # and so has a bar, in every frame
        e = int(np.argmin([abs(p.get_width() - ms) for ms in exposures]))
        assert _rgb(p.get_facecolor()) == _rgb(p.get_edgecolor()) == colour[e]
    fig.canvas.draw()
    box = legends[0].get_window_extent()
    for ax in fig.get_axes():
        assert not box.overlaps(ax.get_window_extent()), ax.get_title(loc="left")


def test_the_frames_are_named_on_the_rows_panel():
    scene = _scene()
    ax = timing_diagram(scene, frames=3, start_ms=40).get_axes()[-1]
    (top,) = ax.child_axes
    fig = ax.get_figure()
    fig.canvas.draw()
    assert [t.get_text() for t in top.get_xticklabels()] == ["frame 2", "frame 3", "frame 4"]
    np.testing.assert_allclose(top.get_xticks(), [2 + 1000 * k / 30 for k in (2, 3, 4)])
