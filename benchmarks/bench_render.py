"""Benchmark: render the default chart (1920x1080, 300 frames) against writing its EXR frames.

Measures, each in a fresh child process so peak memory is that run's alone:

1. ``render``: the default scene rendered to EXR frames only (the whole pipeline: coverage
   masks, exact row integrals, compositing, EXR writing, manifest), on every core
   (``threads=N``, the default) and on one (``threads=1``);
2. ``EXR-write floor``: the same frames written with OpenEXR directly (same channel, float32,
   same compression, same header attributes), by N writer threads at once and by one; the
   frames are read back from run 1's output untimed, 4N at a time, and only the writes are
   timed;
3. peak memory (max RSS) of the render at 100 and at 300 frames: it must not grow with the
   frame count;
4. the MP4-only frame rate (display video only, no EXR).

Targets (README, "Benchmarks"): the all-core render <= 1.15 x the all-core EXR-write floor; peak
memory <= 1 GB and independent of the frame count. The single-core figures are printed beside them.
Shared machines are noisy: every figure comes from one run in the same process tree, back to
back; rerun to see the spread.

Usage: python benchmarks/bench_render.py [--frames 300] [--threads N] [--keep DIR]
"""

from __future__ import annotations

import argparse
import os
import sys
import textwrap

from _harness import run_child, verdict, work_folder

TARGET_RATIO = 1.15
TARGET_MB = 1024.0

_CHILD = textwrap.dedent(
    """
    import json, resource, sys, time
    from concurrent.futures import ThreadPoolExecutor
    from pathlib import Path
    mode, out, frames, threads = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    if mode == "render" or mode == "mp4":
        from flickervideo.render import render
        from flickervideo.scene import load_scene
        from flickervideo.scene.load import with_frames
        scene = with_frames(load_scene(), frames)
        t = time.perf_counter()
        render(scene, out, formats=["exr"] if mode == "render" else ["mp4"], overwrite=True,
               threads=threads)
        elapsed = time.perf_counter() - t
    else:  # floor: rewrite the frames of a render with OpenEXR directly, writes timed
        import OpenEXR
        src = Path(sys.argv[5])
        out.mkdir(parents=True, exist_ok=True)
        def load(k):
            f = OpenEXR.File(str(src / "frames" / f"{k:06d}.exr"), separate_channels=True)
            header = {key: v for key, v in dict(f.header()).items()
                      if key.startswith("flickervideo.") or key == "framesPerSecond"}
            header["compression"] = OpenEXR.ZIP_COMPRESSION
            header["type"] = OpenEXR.scanlineimage
            return k, header, {"Y": f.channels()["Y"].pixels}
        def write(item):
            k, header, pixels = item
            OpenEXR.File(header, pixels).write(str(out / f"{k:06d}.exr"))
        elapsed = 0.0
        with ThreadPoolExecutor(threads) as pool:
            for start in range(0, frames, 4 * threads):
                batch = [load(k) for k in range(start, min(start + 4 * threads, frames))]
                t = time.perf_counter()
                list(pool.map(write, batch))
                elapsed += time.perf_counter() - t
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(json.dumps({"elapsed": elapsed, "max_rss_mb": rss}))
    """
)


def _child(*args: str) -> dict:
    return run_child(_CHILD, *args)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--threads", type=int, default=len(os.sched_getaffinity(0)))
    ap.add_argument("--keep", default=None, help="keep the outputs in this folder")
    args = ap.parse_args(argv)
    n, cores = args.frames, str(args.threads)
    with work_folder(args.keep, "bench_render_") as root:
        small = _child("render", str(root / "render_small"), str(max(n // 3, 1)), cores)
        full = _child("render", str(root / "render"), str(n), cores)
        one = _child("render", str(root / "render_1"), str(n), "1")
        floor = _child("floor", str(root / "floor"), str(n), cores, str(root / "render"))
        floor1 = _child("floor", str(root / "floor_1"), str(n), "1", str(root / "render"))
        mp4 = _child("mp4", str(root / "mp4"), str(n), cores)
    ratio = full["elapsed"] / floor["elapsed"]
    print(f"default chart 1920x1080, {n} frames, EXR (zip, float32 Y); {cores} threads")
    print(f"  render, {cores} threads      {full['elapsed']:7.2f} s  "
          f"({n / full['elapsed']:5.1f} fps)   1 thread: {one['elapsed']:7.2f} s")  # fmt: skip
    print(f"  EXR-write floor         {floor['elapsed']:7.2f} s  "
          f"({n / floor['elapsed']:5.1f} fps)   1 writer: {floor1['elapsed']:7.2f} s")  # fmt: skip
    print(f"  ratio                   {ratio:7.2f}    target <= {TARGET_RATIO:g}: "
          f"{verdict(ratio, TARGET_RATIO)}   (1 thread: "
          f"{one['elapsed'] / floor1['elapsed']:.2f})")  # fmt: skip
    print(f"  peak memory             {small['max_rss_mb']:7.0f} MB at {max(n // 3, 1)} frames, "
          f"{full['max_rss_mb']:.0f} MB at {n} frames; target <= {TARGET_MB:g} MB: "
          f"{verdict(full['max_rss_mb'], TARGET_MB)}   (1 thread: "
          f"{one['max_rss_mb']:.0f} MB)")  # fmt: skip
    print(f"  MP4 only (H.264)        {mp4['elapsed']:7.2f} s  ({n / mp4['elapsed']:5.1f} fps)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
