"""Benchmark: how render time and peak memory grow along each axis, the others held.

Each point is one render (EXR frames) in a fresh child process, its wall time and peak memory
(max RSS) measured there. The axes, each from a held point of 640x480, 30 frames, 10 lights
with their default ROIs:

- lights: 1, 10, 100, 1000, 10,000 (a grid of small PWM patches);
- resolution: 640x480, 1920x1080, 3840x2160;
- frames: 100, 1000, 10,000 (memory only; a 64x48 frame so that the run is short);
- ROIs: 10, 100, 5000 (explicit ROIs over the frame);
- a sweep's configurations: 10^5, 10^6, 10^7 (the grid of ``bench_sweep.py``, 2 workers; the
  memory is the client's: ``bench_sweep.py`` samples the whole process tree);

and two probes against their targets: 4K with 1000 lights (<= 2 GB) and 10,000 lights at
1080p with their default ROIs (<= 1 GB). It prints a table, the log-log slope of time along
each axis (1: linear), and writes the log-log plot to ``docs/scaling.png`` (``--plot``).

Targets (README, "Benchmarks"): time linear in (covered pixels + lights x rows) and in frames;
memory flat in frames and configurations; the two probes within their budgets.

Usage: python benchmarks/bench_scaling.py [--quick] [--plot docs/scaling.png] [--threads N]
"""

from __future__ import annotations

import argparse
import math
import sys
import textwrap

from _harness import run_child, verdict, work_folder

_CHILD = textwrap.dedent(
    """
    import json, resource, sys, time
    from pathlib import Path
    kind, out = sys.argv[1], Path(sys.argv[2])
    p = json.loads(sys.argv[3])
    t = time.perf_counter()
    if kind == "render":
        from flickervideo.render import render
        from flickervideo.scene import scene_from_dict
        w, h, n, frames, rois = p["width"], p["height"], p["lights"], p["frames"], p["rois"]
        cols = max(1, math.ceil(math.sqrt(n * w / h))) if n else 1
        rows = max(1, math.ceil(n / cols))
        cw, ch = w / cols, h / rows
        def light(i):
            x, y = (i % cols) * cw + 0.1 * cw, (i // cols) * ch + 0.1 * ch
            source = {"kind": "pwm", "frequency_hz": 70 + (i % 50) * 37,
                      "duty_cycle": 0.1 + 0.8 * ((i * 7) % 10) / 10, "edge": "rc",
                      "hlc": 0.001, "offset": 0.05, "contrast": 1.0}
            return {"name": f"l{i}", "rect": [x, y, 0.8 * cw, 0.8 * ch], "source": source}
        lights = [light(i) for i in range(n)]
        data = {"name": "scale", "camera": {"width": w, "height": h, "fps": 30, "frames": frames,
                "exposure_ms": 5}, "background": {"level": 0.1}, "lights": lights,
                "output": {"formats": ["exr"]}}
        if rois is not None:
            k = max(1, math.ceil(math.sqrt(rois)))
            data["rois"] = [{"name": f"r{j}", "x": int((j % k) * w / k), "y": int((j // k) * h / k),
                             "width": max(1, int(w / k) - 1), "height": max(1, int(h / k) - 1)}
                            for j in range(rois)]
        scene = scene_from_dict(data)
        t = time.perf_counter()
        kw = {"threads": p["threads"]} if p.get("threads") else {}
        render(scene, out, overwrite=True, **kw)
    else:
        from flickervideo.sweep import run_sweep, sweep_from_dict
        phases = p["configs"] // 100000
        plan = sweep_from_dict({"name": "s", "light": {"kind": "pwm", "frequency_hz": 90,
            "duty_cycle": 0.5, "edge": "rc", "hlc": 0.001, "offset": 0.25, "contrast": 0.5},
            "camera": {"fps": 30, "frames": 300, "exposure_ms": 11},
            "axes": {"light.frequency_hz": {"linspace": [50, 2000, 10000]},
                     "light.duty_cycle": [0.1, 0.3, 0.5, 0.7, 0.9], "camera.exposure_ms": [4, 11],
                     "light.phase_deg": {"linspace": [0, 360 * (phases - 1) / phases, phases]}
                     if phases > 1 else [0]}, "metrics": ["fmi", "fdi", "mmp"]})
        t = time.perf_counter()
        run_sweep(plan, out, workers=2, overwrite=True, yes=True)
    elapsed = time.perf_counter() - t
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    rss = max(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, kids) / 1024.0
    print(json.dumps({"elapsed": elapsed, "max_rss_mb": rss}))
    """
).replace("import json, resource", "import json, math, resource")

HELD = {"width": 640, "height": 480, "lights": 10, "frames": 30, "rois": None, "threads": None}


def _axes(quick: bool) -> dict[str, list[dict]]:
    lights = [1, 10, 100, 1000] if quick else [1, 10, 100, 1000, 10000]
    res = [(640, 480), (1920, 1080)] if quick else [(640, 480), (1920, 1080), (3840, 2160)]
    frames = [100, 1000] if quick else [100, 1000, 10000]
    rois = [10, 100, 5000]
    configs = [100_000, 1_000_000] if quick else [100_000, 1_000_000, 10_000_000]
    return {
        "lights": [dict(HELD, lights=n) for n in lights],
        "pixels": [dict(HELD, width=w, height=h) for w, h in res],
        "frames": [dict(HELD, width=64, height=48, lights=1, frames=f) for f in frames],
        "rois": [dict(HELD, rois=r) for r in rois],
        "configurations": [{"configs": c} for c in configs],
    }


def _x(axis: str, p: dict) -> float:
    return {
        "lights": p.get("lights", 0),
        "pixels": p.get("width", 0) * p.get("height", 0),
        "frames": p.get("frames", 0),
        "rois": p.get("rois") or 0,
        "configurations": p.get("configs", 0),
    }[axis]


def _slope(xs: list[float], ys: list[float]) -> float:
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    den = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly, strict=True)) / den if den else 0.0


def main(argv: list[str] | None = None) -> int:
    import json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer, smaller points")
    ap.add_argument("--plot", default=None, help="write the log-log plot here")
    ap.add_argument("--threads", type=int, default=None, help="render threads (default: all)")
    ap.add_argument("--keep", default=None)
    args = ap.parse_args(argv)
    results: dict[str, list[tuple[float, dict]]] = {}
    with work_folder(args.keep, "bench_scaling_") as root:
        for axis, points in _axes(args.quick).items():
            for i, p in enumerate(points):
                p = dict(p, threads=args.threads) if "width" in p else p
                kind = "sweep" if axis == "configurations" else "render"
                got = run_child(_CHILD, kind, str(root / f"{axis}{i}"), json.dumps(p))
                results.setdefault(axis, []).append((_x(axis, p), got))
                print(f"  {axis:>15} {_x(axis, p):>12,.0f}  {got['elapsed']:8.2f} s "
                      f"{got['max_rss_mb']:8.0f} MB", flush=True)  # fmt: skip
        probes = {"4K, 1000 lights": (dict(HELD, width=3840, height=2160, lights=1000), 2048.0),
                  "1080p, 10,000 lights, default ROIs": (dict(HELD, width=1920, height=1080,
                                                              lights=10000), 1024.0)}  # fmt: skip
        probe_out = {}
        if not args.quick:
            for name, (p, budget) in probes.items():
                got = run_child(_CHILD, "render", str(root / "probe"), json.dumps(p))
                probe_out[name] = (got, budget)
    print("\n| axis | values | time (s) | peak memory (MB) | time slope (log-log) |")
    print("| --- | --- | --- | --- | --- |")
    for axis, pts in results.items():
        xs = [x for x, _ in pts]
        ts = [g["elapsed"] for _, g in pts]
        ms = [g["max_rss_mb"] for _, g in pts]
        print(f"| {axis} | {', '.join(f'{x:,.0f}' for x in xs)} | "
              f"{', '.join(f'{t:.2f}' for t in ts)} | {', '.join(f'{m:.0f}' for m in ms)} | "
              f"{_slope(xs, ts):.2f} |")  # fmt: skip
    for name, (got, budget) in probe_out.items():
        print(f"probe {name}: {got['elapsed']:.1f} s, {got['max_rss_mb']:.0f} MB; target <= "
              f"{budget:.0f} MB: {verdict(got['max_rss_mb'], budget)}")  # fmt: skip
    if args.plot:
        _plot(results, args.plot)
    return 0


def _plot(results: dict, path: str) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.2), layout="constrained")
    ax_t, ax_m = fig.subplots(1, 2)
    for axis, pts in results.items():
        xs = [x / pts[0][0] for x, _ in pts]
        ax_t.loglog(xs, [g["elapsed"] / pts[0][1]["elapsed"] for _, g in pts], "o-", label=axis)
        ax_m.semilogx(xs, [g["max_rss_mb"] for _, g in pts], "o-", label=axis)
    ax_t.loglog([1, 1e4], [1, 1e4], "k:", lw=0.8, label="linear")
    ax_t.set_xlabel("size / the axis' first size")
    ax_t.set_ylabel("time / the first point's time")
    ax_m.set_xlabel("size / the axis' first size")
    ax_m.set_ylabel("peak memory (MB)")
    for ax in (ax_t, ax_m):
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize="small")
    fig.suptitle("render and sweep cost along each axis (the others held)")
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    sys.exit(main())
