"""Benchmark: ``measure`` on many ROIs, summed-area tables against the per-ROI loop they replace.

Writes an EXR sequence (float32 noise, default 30 frames of 480 x 640, the size of the shipped
``traffic_light``) and measures it with 10, 100 and 5000 ROIs of 32 x 32 pixels spread over the
frame, each run in a fresh child process (``_harness.run_child``) so its wall time and peak
memory (max RSS) are its own:

- ``tables``: the package as it is (:func:`flickervideo.metrics.roi.region_stats`: direct sums for
  a few small ROIs, summed-area tables and gathered windows for many);
- ``loop``: the method before it, measured in the same run: ``np.mean`` and ``np.max`` of each
  ROI's slice in a Python loop, patched in for ``RegionStats``.

Both time :func:`flickervideo.measure.measure` alone (the ROI series, references and metrics),
not the figures of the output folder. The largest difference between the two methods' ROI
means is printed, relative to the mean (rounding only: the tables sum in float64).

Usage: python benchmarks/bench_measure_rois.py [--frames N] [--size RxC] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from _harness import run_child, work_folder

COUNTS = (10, 100, 5000)

CHILD = r"""
import json, resource, sys, time
import numpy as np
import flickervideo.measure.core as core
from flickervideo.measure import measure, open_measurement

folder, rois_path, method, out = sys.argv[1:5]


def loop(frame, regions):  # the method before the summed-area tables
    img = np.asarray(frame)
    means, maxima = np.empty(len(regions)), np.empty(len(regions))
    for i, (ys, xs) in enumerate(regions):
        region = img[ys, xs]
        means[i] = np.mean(region, dtype=np.float64)
        maxima[i] = np.max(region)
    return means, maxima


if method == "loop":
    core.RegionStats = lambda regions: lambda frame: loop(frame, regions)
src, rois, opts = open_measurement(folder, rois_path=rois_path)
t = time.perf_counter()
result = measure(src, rois, opts)
elapsed = time.perf_counter() - t
np.save(out, result.series.mean)
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
print(json.dumps({"elapsed": elapsed, "max_rss_mb": rss}))
"""


def write_frames(folder: Path, frames: int, rows: int, cols: int) -> None:
    """An EXR sequence of float32 noise around 100 (a light's level in au)."""
    import numpy as np

    from flickervideo.io.exr import write_exr

    rng = np.random.default_rng(0)
    folder.mkdir(parents=True, exist_ok=True)
    for k in range(frames):
        y = (100 + 10 * rng.standard_normal((rows, cols))).astype(np.float32)
        write_exr(folder / f"{k:06d}.exr", {"Y": y})


def write_rois(path: Path, n: int, rows: int, cols: int) -> None:
    """``n`` ROIs of 32 x 32 pixels on a lattice over the frame (overlapping when many)."""
    side = 32
    rois = [
        {
            "name": f"r{i}",
            "x": (i * 37) % (cols - side),
            "y": (i * 53 + (i * 37) // (cols - side) * 7) % (rows - side),
            "width": side,
            "height": side,
        }
        for i in range(n)
    ]
    path.write_text(json.dumps(rois), encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--size", default="480x640", help="frame rows x cols (default 480x640)")
    ap.add_argument("--keep", default=None, metavar="DIR", help="work folder to keep")
    args = ap.parse_args(argv)
    rows, cols = (int(v) for v in args.size.lower().split("x"))
    import numpy as np

    with work_folder(args.keep, "bench_measure_rois-") as root:
        write_frames(root / "frames", args.frames, rows, cols)
        print(f"{args.frames} frames of {rows} x {cols} (EXR, float32), ROIs of 32 x 32 pixels")
        print(f"{'ROIs':>6s} {'method':>7s} {'time':>9s} {'peak RSS':>9s}  max rel. diff of means")
        for n in COUNTS:
            rois = root / f"rois{n}.json"
            write_rois(rois, n, rows, cols)
            got = {}
            for method in ("loop", "tables"):
                out = root / f"{method}{n}.npy"
                fig = run_child(CHILD, str(root / "frames"), str(rois), method, str(out))
                got[method] = np.load(out)
                diff = ""
                if method == "tables":
                    rel = np.abs(got["tables"] - got["loop"]) / np.abs(got["loop"])
                    diff = f"{float(rel.max()):.1e}"
                print(f"{n:6d} {method:>7s} {fig['elapsed']:8.2f}s {fig['max_rss_mb']:6.0f} MB  "
                      f"{diff}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
