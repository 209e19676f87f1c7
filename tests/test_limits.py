"""What validate refuses because a render could not do it, and the lean ROI truth of many lights.

Sources: float64's spacing (``numpy.spacing``) for the time rule, libx264's 16384-pixel limit
(probed with PyAV here), float32's range, this machine's memory (``os.sysconf``); the ROI truth
of 10,000 lights against the rendered frame's own ROI means.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from _cli import run_cli

from flickervideo.errors import FlickerVideoError
from flickervideo.render import plan_render, render
from flickervideo.render.frames import BLOCK_FRAMES, plan_blocks
from flickervideo.render.truth import RoiTruth
from flickervideo.scene import scene_from_dict
from flickervideo.scene.limits import BLOCK_BYTES, TIME_RESOLUTION, block_frames, memory_estimate

BASE = {
    "name": "lim",
    "camera": {"width": 64, "height": 48, "fps": 30, "frames": 3, "exposure_ms": 5},
    "background": {"level": 0.2},
    "lights": [{"name": "led", "rect": [10, 10, 20, 20],
                "source": {"kind": "pwm", "frequency_hz": 90, "duty_cycle": 0.5}}],
    "output": {"formats": ["exr"]},
}  # fmt: skip


def scene(**over):
    data = copy.deepcopy(BASE)
    for path, value in over.items():
        node = data
        keys = path.split(".")
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        node[keys[-1]] = value
    return data


CASES = {
    "start": ({"camera.start_ms": 1e300}, "camera.start_ms", "float64 time resolves only"),
    "slow fps": ({"camera.fps": 1e-9}, "camera.frames", "float64 time resolves only"),
    "blur": ({"optics.blur_sigma_px": 1000}, "optics.blur_sigma_px", "a quarter of the frame"),
    "level": ({"background.level": 1e308}, "background.level", "exceeds 1e+30"),
    "mp4": (
        {"camera.width": 1000000, "camera.height": 1, "output.formats": ["mp4"], "lights": []},
        "output.formats",
        "libx264 encodes at most 16384",
    ),
    "memory": ({"camera.width": 100000, "camera.height": 100000}, "camera", "GiB of memory"),
    # 1e9 frames x 1 ROI: the exact series (x4 with the metrics' copies) needs 30 GiB
    "series": (
        {
            "camera.frames": 10**9,
            "camera.fps": 1000.0,
            "camera.exposure_ms": 0.5,
            "camera.line_time_us": 0,
            "lights": [dict(BASE["lights"][0], roi=True)] * 1,
        },
        "camera.frames",
        "the ROIs' exact series grows",
    ),
    "frames": ({"camera.frames": 10**9}, "camera.frames", "float64 time resolves only"),
}


@pytest.mark.parametrize("name", list(CASES))
def test_validate_refuses_what_a_render_cannot_do(tmp_path, monkeypatch, name):
    import flickervideo.scene.limits as limits

    monkeypatch.setattr(limits, "_machine_memory", lambda: 24 * 2**30)  # this machine's
    import yaml

    over, key, text = CASES[name]
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(scene(**over)), encoding="utf-8")
    rc, out, err = run_cli(["validate", str(path)])
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and f": {key}: " in err and text in err, err
    with pytest.raises(FlickerVideoError):
        scene_from_dict(scene(**over))


def test_the_time_rule_is_float64_spacing():
    # 90 Hz PWM: 11.1 ms; line time of 48 rows at 30 fps (no vblank): 694 us; exposure 5 ms
    ok = scene_from_dict(scene(**{"camera.start_ms": 3.0e8}))  # t = 3e5 s: spacing 5.8e-11 s
    assert np.spacing(3e5) <= TIME_RESOLUTION * ok.camera.line_time_us * 1e-6
    with pytest.raises(FlickerVideoError, match=r"camera\.start_ms"):
        scene_from_dict(scene(**{"camera.start_ms": 3.0e10}))  # spacing 3.7e-9 s > 6.9e-10 s


def test_timing_streams_a_ten_million_frame_video(tmp_path):
    # nothing but the ROIs' exact series (8 bytes a frame and ROI: the background's here) grows
    # with the frame count: the (frames, 2, 1) windows of all frames would be 160 MB more
    import tracemalloc

    data = scene(**{"camera.frames": 10**7})
    data["lights"][0]["roi"] = False

    class Stop(Exception):
        pass

    count = [0]

    def tick():
        count[0] += 1
        if count[0] == 12:
            raise Stop

    s = scene_from_dict(data)
    tracemalloc.start()
    try:
        with pytest.raises(Stop):
            render(s, tmp_path / "r", progress=tick, threads=1)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert [r.name for r in s.rois] == ["background"]
    assert peak - 10**7 * 8 < 20e6, peak
    assert list(tmp_path.iterdir()) == []


def test_a_block_of_row_integrals_is_bounded():
    assert block_frames(3, 1080, 1) == BLOCK_FRAMES == 8
    # 10,001 sources x 1080 rows x 8 bytes = 86 MB a frame: one frame a block
    assert block_frames(10_001, 1080, 1) == 1
    n = block_frames(1001, 1080, 3)  # 26 MB a frame (3 exposures): 2 frames in 64 MB
    assert n == BLOCK_BYTES // (1001 * 1080 * 3 * 8) == 2


def test_the_block_size_changes_no_number(monkeypatch):
    import flickervideo.render.frames as frames

    plan = plan_render(scene_from_dict(scene(**{"camera.frames": 7})))
    whole = [j.h[0] for j in plan_blocks(plan)]
    monkeypatch.setattr(frames, "block_frames", lambda *a: 3)
    assert [j.k for j in plan_blocks(plan)] == list(range(7))
    for a, b in zip(whole, (j.h[0] for j in plan_blocks(plan)), strict=True):
        assert np.array_equal(a, b)


def test_the_estimate_counts_the_frame_and_the_series():
    s = scene_from_dict(scene())
    small = memory_estimate(s.camera, s.lights, rois=len(s.rois), physical=False)
    big = scene_from_dict(scene(**{"camera.width": 1920, "camera.height": 1080}))
    assert (
        memory_estimate(big.camera, big.lights, rois=2, physical=False) > small + 1920 * 1080 * 40
    )
    long = scene_from_dict(scene(**{"camera.frames": 10**6}))
    # the ROIs' exact series, 8 bytes a frame, ROI and exposure (x4 with the metrics' copies)
    grown = memory_estimate(long.camera, long.lights, rois=2, physical=False) - small
    assert grown == (10**6 - s.camera.frames) * 2 * 8 * 4


def test_ten_thousand_lights_with_their_default_rois(tmp_path):
    lights = [{"name": f"l{i}", "rect": [6 * (i % 100), 6 * (i // 100), 6, 6],
               "source": {"kind": "pwm", "frequency_hz": 90 + i % 7, "duty_cycle": 0.5}}
              for i in range(10000)]  # fmt: skip
    data = scene(**{"camera.width": 600, "camera.height": 620, "camera.frames": 2})
    data["background"]["level"] = 0.0  # the ROIs see their light alone
    data["lights"] = lights
    s = scene_from_dict(data)
    assert len(s.rois) == 10000  # one per light
    plan = plan_render(s)
    truth = RoiTruth.of(plan)
    assert truth.weights.shape == (10000, 10001 * 620)
    assert truth.weights.nnz <= 10000 * 2  # each ROI: its light over its 2 rows
    out = render(s, tmp_path / "r", formats=["exr"]).folder
    import OpenEXR

    frame = OpenEXR.File(str(out / "frames" / "000001.exr"), separate_channels=True)
    y = frame.channels()["Y"].pixels.astype(np.float64)
    gt = np.loadtxt(out / "groundtruth.csv", delimiter=",", skiprows=1)
    for j in (0, 1, 5000, 9999):
        r = s.rois[j]
        got = y[r.y : r.y + r.height, r.x : r.x + r.width].mean()
        assert gt[1, 1 + j] == pytest.approx(got, rel=1e-6)
