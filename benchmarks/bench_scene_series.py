"""Benchmark: ``measure_scene`` per configuration, windows around the ROIs against whole frames.

For each scene, a fresh child process (``_harness.run_child``: its wall time and peak memory are
its own) builds the scene cut to ``--frames`` frames, runs :func:`measure_scene` once to warm up
(imports, caches), then ``--repeat`` times per path and prints the mean time per configuration:

- ``plain``: whole frames (:func:`~flickervideo.render.iter_frames`), the definition;
- ``windowed``: only the windows the ROIs need (:mod:`flickervideo.render.window`).

Each configuration also pays the per-run plan (:func:`~flickervideo.render.plan_render`: the
layer weights over the whole frame, the fixed-pattern maps), the exact truth
(:class:`~flickervideo.render.RoiTruth`) and the windows (:func:`scene_frames`), printed apart
(``plan``, the windowed path's), and the frames made alone are timed too (``(frames)``: every
channel ``measure`` reads); the rest is ``measure`` and the truth's metrics.
The scenes: the chart (``p2020_chart``, 1920 x 1080, 43 ROIs, au, from 2.1 s where its lamps
flicker), ``lfm_split_pixel`` (320 x 200 RCCB split pixel, with its noise), and ``led16``: a
16 x 16 LED ROI in a 1920 x 1080 frame through RGGB, three DOL exposures (8, 1, 0.125 ms) and a
12-bit ADC with companding, noise on (made here). Numbers decide the next optimisation
(batching configurations).

Usage: python benchmarks/bench_scene_series.py [--frames N] [--repeat N]
"""

from __future__ import annotations

import argparse

from _harness import run_child

CHILD = r"""
import json, resource, sys, time
from importlib import resources
from pathlib import Path
import yaml
from flickervideo.scene import load_scene, scene_from_dict, with_frames
from flickervideo.sweep.scene_series import measure_scene, scene_frames

name, frames, repeat = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
KNEES = [[0, 0], [2048, 2048], [4095, 3000]]
if name == "led16":
    data = {
        "name": "led16", "seed": 3,
        "camera": {"width": 1920, "height": 1080, "fps": 30, "frames": frames,
                   "line_time_us": 29.0},
        "sensor": {"cfa": "RGGB", "full_well_e": 10000, "read_noise_e": 2.0, "prnu": 0.01,
                   "dsnu_e": 1.0, "row_noise_e": 0.5, "noise": True,
                   "adc": {"bits": 12, "gain_e_per_dn": 2.5, "black_level_dn": 64,
                           "companding": KNEES}},
        "hdr": {"timing": "sequential", "exposures": [
            {"exposure_ms": 8.0}, {"exposure_ms": 1.0}, {"exposure_ms": 0.125}]},
        "background": {"level": 1.0, "luminance_cd_m2": 20.0},
        "lights": [{"name": "led", "rect": [949, 531, 20, 20], "luminance_cd_m2": 2000.0,
                    "source": {"kind": "pwm", "frequency_hz": 90.0, "duty_cycle": 0.3}}],
        "rois": [{"name": "led", "x": 951, "y": 533, "width": 16, "height": 16}],
        "output": {"formats": ["exr"]},
    }
    scene = scene_from_dict(data, name="led16")
else:
    path = Path(str(resources.files("flickervideo") / "scenes" / f"{name}.yaml"))
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    if name == "p2020_chart":
        data["camera"]["start_ms"] = 2100.0
        data.pop("measure", None)
    scene = with_frames(scene_from_dict(data, base=path.parent, name=name), frames)
measure_scene(scene, windowed=False)
measure_scene(scene)
out = {}
for label, windowed in (("plain", False), ("windowed", True)):
    plan = made = 0.0
    t = time.perf_counter()
    for _ in range(repeat):
        t0 = time.perf_counter()
        src = scene_frames(scene, windowed=windowed)
        t1 = time.perf_counter()
        raw = tuple(c for c in src.channels if c.startswith("raw."))  # what measure reads too
        for _ in src.iter_channels(raw):
            pass
        plan += t1 - t0
        made += time.perf_counter() - t1
    out[f"{label}_frames"] = made / repeat
    out["plan"] = plan / repeat
    t = time.perf_counter()
    for _ in range(repeat):
        s = measure_scene(scene, windowed=windowed)
    out[label] = (time.perf_counter() - t) / repeat
win = s.windows
out["pixels"] = sum((w.r1 - w.r0) * (w.c1 - w.c0) for w in win)
out["frame_pixels"] = scene.camera.width * scene.camera.height
out["windows"] = len(win)
out["rois"] = len(scene.rois)
out["max_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
out["elapsed"] = out["windowed"]
print(json.dumps(out))
"""

SCENES = ("p2020_chart", "lfm_split_pixel", "led16")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=30, help="frames a configuration (30)")
    ap.add_argument("--repeat", type=int, default=3, help="configurations timed per path (3)")
    args = ap.parse_args(argv)
    print(f"time per configuration of {args.frames} frames (mean of {args.repeat}): the "
          "whole measure_scene, and (frames) making the frames alone; plan: plan_render, "
          "RoiTruth and the windows, paid by both paths")  # fmt: skip
    print(f"{'scene':>16s} {'ROIs':>5s} {'windows':>8s} {'pixels':>7s} {'plain':>8s} "
          f"{'(frames)':>9s} {'windowed':>9s} {'(frames)':>9s} {'speed-up':>8s} {'plan':>7s} "
          f"{'peak RSS':>9s}")  # fmt: skip
    for name in SCENES:
        r = run_child(CHILD, name, str(args.frames), str(args.repeat))
        share = r["pixels"] / r["frame_pixels"]
        print(f"{name:>16s} {r['rois']:5d} {r['windows']:8d} {share:6.1%} {r['plain']:7.3f}s "
              f"{r['plain_frames']:8.3f}s {r['windowed']:8.3f}s {r['windowed_frames']:8.3f}s "
              f"{r['plain'] / r['windowed']:7.1f}x {r['plan']:6.3f}s "
              f"{r['max_rss_mb']:6.0f} MB")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
