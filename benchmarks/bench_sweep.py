"""Benchmark: a sweep of 10^6 configurations against the per-object path the study used to take.

The grid (README, "Benchmarks"): RC-edged PWM (the paper's levels), 300 frames at 30 fps, 10,000
frequencies in 50-2000 Hz x 5 duty cycles x 2 exposures x 10 phases; FMI, FDI and the three MMPs,
written to Parquet. Each measurement runs in a fresh child process:

1. ``sweep``: ``flickervideo.sweep.run_sweep`` on that grid with ``--workers`` processes (a
   local Dask cluster; 1 runs in-process), results written to a Parquet dataset;
2. ``baseline``: the per-object path of the study before the sweep engine (one ``PWM`` object,
   one window array, ``references``, ``fmi``, ``fdi`` and three ``mmp`` calls per configuration,
   no phase averaging) on the first ``--baseline-n`` configurations of the same grid, on one
   core; its rate is scaled by the number of workers, as if it were perfectly parallel;
3. peak memory: the largest resident set of the whole process tree (client, nannies, workers),
   sampled every 50 ms, at 10^6 and at 10^7 configurations (100 phases); it must not grow with
   the number of configurations.

Targets: >= 3,000,000 configurations per minute on 2 cores; peak memory <= 1 GB at both sizes.
Shared machines are noisy: every figure comes from one run in the same process tree, back to
back; rerun to see the spread.

Usage: python benchmarks/bench_sweep.py [--workers 2] [--phases-big 100] [--skip-big] [--keep DIR]
"""

from __future__ import annotations

import argparse
import sys
import textwrap

from _harness import run_child, verdict, work_folder

TARGET_PER_MIN = 3_000_000
TARGET_MB = 1024.0

_CHILD = textwrap.dedent(
    """
    import json, sys, threading, time
    from pathlib import Path
    import numpy as np
    import psutil

    mode, out, phases, workers = sys.argv[1], Path(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
    sweep = {
        "name": "bench",
        "light": {"kind": "pwm", "frequency_hz": 90, "duty_cycle": 0.5, "edge": "rc",
                  "hlc": 0.001, "offset": 0.25, "contrast": 0.5},
        "camera": {"fps": 30, "frames": 300, "exposure_ms": 11},
        "axes": {
            "light.frequency_hz": {"linspace": [50, 2000, 10000]},
            "light.duty_cycle": [0.1, 0.3, 0.5, 0.7, 0.9],
            "camera.exposure_ms": [4, 11],
            "light.phase_deg": {"linspace": [0, 360 * (phases - 1) / phases, phases]},
        },
        "metrics": ["fmi", "fdi", "mmp"],
    }
    peak = [0.0]
    done = threading.Event()

    def sample():
        me = psutil.Process()
        while not done.is_set():
            total = 0
            for p in [me, *me.children(recursive=True)]:
                try:
                    total += p.memory_info().rss
                except psutil.Error:
                    pass
            peak[0] = max(peak[0], total / 2**20)
            time.sleep(0.05)

    threading.Thread(target=sample, daemon=True).start()
    if mode == "sweep":
        from flickervideo.sweep import run_sweep, sweep_from_dict
        plan = sweep_from_dict(sweep)
        t = time.perf_counter()
        result = run_sweep(plan, out, workers=workers, overwrite=True, yes=True)
        elapsed = time.perf_counter() - t
        n = result.n
    else:  # the per-object path: one light object and one set of metric calls per config
        from flickervideo.light import PWM
        from flickervideo.metrics import fdi, fmi, mmp, references
        from flickervideo.timing import ExposureTiming
        n = workers  # here: the number of configurations to time
        ax = sweep["axes"]
        freqs = np.linspace(50, 2000, 10000)
        grid = np.stack(np.meshgrid(freqs, ax["light.duty_cycle"], ax["camera.exposure_ms"],
                                    np.linspace(0, 324, 10), indexing="ij"), -1).reshape(-1, 4)
        t = time.perf_counter()
        for f, d, e, ph in grid[:n]:
            light = PWM(frequency_hz=f, duty_cycle=d, edge="rc", hlc=0.001, offset=0.25,
                        contrast=0.5, phase_deg=ph)
            timing = ExposureTiming(fps=30.0, exposures_s=(e / 1000.0,))
            t0, t1 = timing.windows(300, 1)
            x = 1000.0 * light.integral(t0[:, 0, 0], t1[:, 0, 0])
            refs = references(x, light=light, exposure_ms=e)
            off = float(refs.model["off_level"].values[0])
            row = {"fmi": float(fmi(x)), "fdi": float(fdi(x, x_ref_off=off, threshold=0.1))}
            for k in ("on_level", "dc_equivalent"):
                row[k] = float(mmp(x, x_ref_on=float(refs.model[k].values[0]), delta=0.1))
            row["segment_mean"] = float(mmp(x, x_ref_on=float(refs.on.values), delta=0.1))
        elapsed = time.perf_counter() - t
    done.set()
    print(json.dumps({"elapsed": elapsed, "n": n, "peak_mb": peak[0]}))
    """
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--baseline-n", type=int, default=3000)
    ap.add_argument("--phases-big", type=int, default=100, help="phases of the large run")
    ap.add_argument("--skip-big", action="store_true", help="skip the 10^7 memory run")
    ap.add_argument("--keep", default=None, help="keep the outputs in this folder")
    args = ap.parse_args(argv)
    w = str(args.workers)
    with work_folder(args.keep, "bench_sweep_") as root:
        base = run_child(_CHILD, "baseline", str(root / "baseline"), "10", str(args.baseline_n))
        run = run_child(_CHILD, "sweep", str(root / "sweep"), "10", w)
        big = None
        if not args.skip_big:
            big = run_child(_CHILD, "sweep", str(root / "big"), str(args.phases_big), w)
    rate = 60.0 * run["n"] / run["elapsed"]
    base_rate = 60.0 * base["n"] / base["elapsed"] * args.workers
    print(f"RC PWM, 300 frames at 30 fps; FMI, FDI, 3 MMPs to Parquet; {args.workers} workers")
    print(f"  sweep     {run['n']:>10,d} configs in {run['elapsed']:7.1f} s  "
          f"{rate:12,.0f} configs/min  target >= {TARGET_PER_MIN:,}: "
          f"{'met' if rate >= TARGET_PER_MIN else 'MISSED'}")  # fmt: skip
    print(
        f"  baseline  {base['n']:>10,d} configs in {base['elapsed']:7.1f} s  "
        f"{base_rate:12,.0f} configs/min  (per-object path, x{args.workers} as if parallel)"
    )
    print(f"  ratio     {rate / base_rate:10.1f} x the baseline")
    print(f"  peak      {run['peak_mb']:7.0f} MB at {run['n']:,} configs; target <= "
          f"{TARGET_MB:g} MB: {verdict(run['peak_mb'], TARGET_MB)}")  # fmt: skip
    if big is not None:
        big_rate = 60.0 * big["n"] / big["elapsed"]
        print(f"  peak      {big['peak_mb']:7.0f} MB at {big['n']:,} configs "
              f"({big['elapsed']:.0f} s, {big_rate:,.0f} configs/min); target <= "
              f"{TARGET_MB:g} MB: {verdict(big['peak_mb'], TARGET_MB)}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
