"""Benchmark: the physical camera at 1920x1080 against writing its frames and video alone.

The shipped HDR headlamp scene, made HD: 1920x1080, an RGGB sensor, three sequential exposures,
every noise term on, 300 frames, written as EXR (raw.e0-2, hdr, R, G, B, Y) and a tone-mapped
H.264 MP4. Each measurement runs in a fresh child process, so its peak memory is its own:

1. ``render``: the whole pipeline (spectral weights, coverage, exact row integrals for the three
   exposures, pixel chain with noise, merge, demosaic, tone map, EXR and MP4 writing), on
   every core (``threads=N``, the default) and on one;
2. ``writer-and-encoder floor``: the same EXR frames (read back from run 1, untimed) written
   with the same channels and compression by N writer threads at once (and by one), while the
   same display frames (decoded from run 1's video, untimed) are encoded with the same encoder
   settings; frames are loaded 2N at a time and only the writes and the encoding are timed;
3. peak memory (max RSS) of the render at 100 and at 300 frames.

Targets (README, "Benchmarks"): the all-core render <= 1.25 x the all-core writer-and-encoder floor;
peak memory <= 1.5 GB and independent of the frame count. The single-core figures are printed
beside them. The machine is shared and noisy: the figures come from one run, back to back.

Usage: python benchmarks/bench_sensor.py [--frames 300] [--threads N] [--keep DIR]
"""

from __future__ import annotations

import argparse
import os
import sys
import textwrap

from _harness import run_child, verdict, work_folder

TARGET_RATIO = 1.25
TARGET_MB = 1536.0

_CHILD = textwrap.dedent(
    """
    import json, resource, sys, time
    from pathlib import Path
    import yaml
    from flickervideo.scene import scene_from_dict, default_scene_path
    from concurrent.futures import ThreadPoolExecutor
    mode, out, frames, threads = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    scenes = default_scene_path().parent
    data = yaml.safe_load((scenes / "headlamp_hdr.yaml").read_text())
    data["camera"].update(width=1920, height=1080, frames=frames, line_time_us=25)
    data["sensor"]["cfa"] = "RGGB"
    data["lights"][0]["circle"] = {"center": [960, 540], "radius": 60}
    data["output"]["formats"] = ["exr", "mp4"]
    scene = scene_from_dict(data, base=scenes, name="headlamp_hdr_hd")
    if mode == "render":
        from flickervideo.render import render
        t = time.perf_counter()
        render(scene, out, overwrite=True, threads=threads)
        elapsed = time.perf_counter() - t
    else:
        import av
        from flickervideo.io.exr import read_exr, write_exr
        from flickervideo.io.video_writer import VideoWriter
        src = Path(sys.argv[5])
        out.mkdir(parents=True, exist_ok=True)
        elapsed = 0.0
        cam = scene.camera
        with av.open(str(src / "video.mp4")) as container, VideoWriter(
            out / "video.mp4", fps=cam.fps, width=cam.width, height=cam.height, codec="h264",
            crf=scene.output.video.crf, preset=scene.output.video.preset,
            transfer=scene.output.display.transfer,
        ) as writer:
            decoded = container.decode(video=0)
            def write(item):
                k, channels, attributes = item
                write_exr(out / f"{k:06d}.exr", channels, attributes=attributes,
                          compression=scene.output.compression)
            pool = ThreadPoolExecutor(threads)
            for start in range(0, frames, 2 * threads):
                batch, shown = [], []
                for k in range(start, min(start + 2 * threads, frames)):
                    channels, attributes = read_exr(src / "frames" / f"{k:06d}.exr")
                    attributes = {a: v for a, v in attributes.items()
                                  if a.startswith("flickervideo.") or a == "framesPerSecond"}
                    batch.append((k, channels, attributes))
                    rgb = next(decoded).to_ndarray(format="rgb24")
                    shown.append(rgb[: cam.height, : cam.width])
                t = time.perf_counter()
                done = [pool.submit(write, item) for item in batch]
                for frame in shown:
                    writer.write(frame)
                for f in done:
                    f.result()
                elapsed += time.perf_counter() - t
            pool.shutdown()
            t = time.perf_counter()
        elapsed += time.perf_counter() - t  # the encoder's flush on close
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
    small_n = max(n // 3, 1)
    with work_folder(args.keep, "bench_sensor_") as root:
        small = _child("render", str(root / "render_small"), str(small_n), cores)
        full = _child("render", str(root / "render"), str(n), cores)
        one = _child("render", str(root / "render_1"), str(n), "1")
        base = _child("floor", str(root / "floor"), str(n), cores, str(root / "render"))
        base1 = _child("floor", str(root / "floor_1"), str(n), "1", str(root / "render"))
    ratio = full["elapsed"] / base["elapsed"]
    print(f"HD headlamp HDR scene: 1920x1080, RGGB, 3 exposures, full noise, {n} frames, "
          "EXR (8 channels, zip) + H.264 MP4")  # fmt: skip
    print(f"  render, {cores} threads    {full['elapsed']:7.1f} s  ({n / full['elapsed']:5.2f} fps)"
          f"   1 thread: {one['elapsed']:7.1f} s")  # fmt: skip
    print(f"  writer+encoder floor  {base['elapsed']:7.1f} s  ({n / base['elapsed']:5.2f} fps)"
          f"   1 writer: {base1['elapsed']:7.1f} s")  # fmt: skip
    print(f"  ratio                 {ratio:7.2f}    target <= {TARGET_RATIO:g}: "
          f"{verdict(ratio, TARGET_RATIO)}   (1 thread: "
          f"{one['elapsed'] / base1['elapsed']:.2f})")  # fmt: skip
    print(f"  peak memory           {small['max_rss_mb']:7.0f} MB at {small_n} frames, "
          f"{full['max_rss_mb']:.0f} MB at {n} frames; target <= {TARGET_MB:g} MB: "
          f"{verdict(full['max_rss_mb'], TARGET_MB)}   (1 thread: "
          f"{one['max_rss_mb']:.0f} MB)")  # fmt: skip
    print(f"  (the floor peaks at {base['max_rss_mb']:.0f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
