"""Benchmark: campaign sweeps timed as a user runs them, the CLI end to end, beside a dataset.

Each measurement is one ``flickervideo`` command in a fresh process (start-up, cluster, report
included), with the peak resident memory of its whole process tree (sampled every 50 ms):

1. ``paper``: the 10^6-configuration grid of ``bench_sweep.py`` (RC PWM, 300 frames at 30 fps,
   10,000 frequencies x 5 duty cycles x 2 exposures x 10 phases; FMI, FDI, MMP) as a campaign
   over a one-lamp scene with the paper pixel (``sensor: {model: paper}``), a global shutter;
   ``flickervideo sweep FILE`` (the fast path). Target >= 3,000,000 configurations/min.
2. ``physical``: a campaign over a physical camera: one 16x16 LED ROI, RGGB, 3 DOL exposures,
   a 16-bit ADC companded to 12-bit codes, no noise; ``--physical-n`` configurations of
   frequency x duty cycle. Target >= 200,000 configurations/min on 2 cores.
3. ``physical_noise``: the same with shot and read noise. Target >= 20,000/min.
4. ``dataset``: ``flickervideo dataset`` of the physical campaign's first configurations
   (EXR), its clips per minute, beside them.

Memory target: <= 1 GB for every command, whatever the campaign's size. One run each, back to
back on the same machine (shared machines are noisy: rerun to see the spread).

Usage: python benchmarks/bench_campaign.py [--workers 2] [--physical-n 40] [--skip-paper]
       [--skip-physical] [--keep DIR]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil
import yaml
from _harness import verdict, work_folder

TARGETS = {"paper": 3_000_000, "physical": 200_000, "physical_noise": 20_000}
TARGET_MB = 1024.0

LAMP = {"kind": "pwm", "frequency_hz": 90, "duty_cycle": 0.5, "edge": "rc", "hlc": 0.001,
        "offset": 0.25, "contrast": 0.5}  # fmt: skip


def paper_campaign() -> dict:
    """The 10^6 grid over a one-lamp paper-pixel scene (global shutter: one row is the ROI)."""
    scene = {
        "name": "bench_lamp",
        "camera": {"width": 8, "height": 8, "fps": 30, "frames": 300, "exposure_ms": 11,
                   "line_time_us": 0},
        "sensor": {"model": "paper"},
        "lights": [{"name": "led", "rect": [0, 0, 8, 8], "source": LAMP}],
        "rois": [{"name": "led", "x": 2, "y": 2, "width": 4, "height": 4, "light": "led"}],
    }  # fmt: skip
    return {
        "name": "bench_paper",
        "scene": scene,
        "axes": {
            "lights[name=led].source.frequency_hz": {"linspace": [50, 2000, 10000]},
            "lights[name=led].source.duty_cycle": [0.1, 0.3, 0.5, 0.7, 0.9],
            "camera.exposure_ms": [4, 11],
            "lights[name=led].source.phase_deg": {"linspace": [0, 324, 10]},
        },
        "metrics": ["fmi", "fdi", "mmp"],
    }


def physical_campaign(n: int, *, noise: bool) -> dict:
    """A 16x16 LED ROI on an RGGB sensor with 3 DOL exposures and a companded 12-bit output."""
    scene = {
        "name": "bench_physical",
        "camera": {"width": 48, "height": 40, "fps": 30, "frames": 300, "line_time_us": 15},
        "sensor": {
            "cfa": "RGGB", "full_well_e": 10000, "read_noise_e": 2.5 if noise else 0.0,
            "noise": noise, "prnu": 0.0, "dsnu_e": 0.0, "row_noise_e": 0.0,
            "dark_current_e_per_s": 0.0,
            "adc": {"bits": 16, "gain_e_per_dn": 0.25, "black_level_dn": 64,
                    "companding": [[0, 0], [2048, 2048], [16384, 3072], [65535, 4095]]},
        },
        "hdr": {"timing": "sequential", "gap_us": 0,
                "exposures": [{"exposure_ms": 11}, {"exposure_ms": 0.6875},
                              {"exposure_ms": 0.04296875}],
                "merge": {"method": "alpha", "start": 0.8, "end": 0.95}},
        "background": {"level": 1.0, "luminance_cd_m2": 5, "spectrum": "D65"},
        "lights": [{"name": "led", "rect": [12, 10, 24, 20], "luminance_cd_m2": 20000,
                    "spectrum": "LED-B3", "source": dict(LAMP, offset=0.0, contrast=1.0)}],
        "rois": [{"name": "led", "x": 16, "y": 12, "width": 16, "height": 16, "light": "led"}],
        "output": {"formats": ["exr"]},
    }  # fmt: skip
    return {
        "name": "bench_physical_noise" if noise else "bench_physical",
        "scene": scene,
        "axes": {
            "lights[name=led].source.frequency_hz": {"linspace": [90, 400, max(1, n // 2)]},
            "lights[name=led].source.duty_cycle": [0.2, 0.5],
        },
        "metrics": ["fmi", "fdi", "mmp"],
    }


def timed(cmd: list[str]) -> dict:
    """Run ``cmd``; its wall time and the peak resident memory of its process tree, MB."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    peak = [0.0]
    done = threading.Event()

    def sample() -> None:
        root = psutil.Process(proc.pid)
        while not done.is_set():
            try:
                tree = [root, *root.children(recursive=True)]
                peak[0] = max(peak[0], sum(p.memory_info().rss for p in tree) / 2**20)
            except psutil.Error:
                pass
            done.wait(0.05)

    thread = threading.Thread(target=sample, daemon=True)
    thread.start()
    out, err = proc.communicate()
    done.set()
    thread.join()
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}): {err.strip()[-400:]}")
    return {"wall_s": wall, "peak_mb": peak[0], "line": out.strip().splitlines()[-1]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--physical-n", type=int, default=40)
    ap.add_argument("--dataset-n", type=int, default=4)
    ap.add_argument("--skip-paper", action="store_true")
    ap.add_argument("--skip-physical", action="store_true", help="the paper grid alone")
    ap.add_argument("--keep", help="keep the outputs in this folder")
    args = ap.parse_args(argv)
    fv = [sys.executable, "-m", "flickervideo"]
    runs = []
    if not args.skip_paper:
        runs.append(("paper", paper_campaign(), 10**6))
    n = 2 * max(1, args.physical_n // 2)
    if not args.skip_physical:
        runs.append(("physical", physical_campaign(n, noise=False), n))
        runs.append(("physical_noise", physical_campaign(n, noise=True), n))
    with work_folder(args.keep, "bench-campaign-") as work:
        results = {}
        for label, campaign, count in runs:
            path = Path(work) / f"{label}.yaml"
            path.write_text(yaml.safe_dump(campaign), encoding="utf-8")
            cmd = [*fv, "sweep", str(path), "-o", str(Path(work) / label), "-q",
                   "--workers", str(args.workers)]  # fmt: skip
            r = timed(cmd)
            rate = count / r["wall_s"] * 60
            results[label] = r
            print(f"{label:15s} {count:>9,d} configurations in {r['wall_s']:7.1f} s: "
                  f"{rate:12,.0f} /min (target >= {TARGETS[label]:,}: "
                  f"{verdict(TARGETS[label], rate)}), peak {r['peak_mb']:6.0f} MB "
                  f"({verdict(r['peak_mb'], TARGET_MB)})")  # fmt: skip
            print(f"{'':15s} {r['line']}")
        if args.skip_physical:
            return 0
        small = physical_campaign(args.dataset_n, noise=False)
        path = Path(work) / "dataset.yaml"
        path.write_text(yaml.safe_dump(small), encoding="utf-8")
        cmd = [*fv, "dataset", str(path), "-o", str(Path(work) / "dataset"), "-q",
               "--workers", str(args.workers)]  # fmt: skip
        d = timed(cmd)
        clips = 2 * max(1, args.dataset_n // 2)
        print(f"{'dataset':15s} {clips:>9,d} clips in {d['wall_s']:7.1f} s: "
              f"{clips / d['wall_s'] * 60:12,.1f} clips/min (the same camera, rendered whole, "
              f"EXR), peak {d['peak_mb']:6.0f} MB")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
