"""Benchmark: shot noise of the HD HDR headlamp, numpy's Poisson sampler against the table one.

The means are the real ones: the shipped HDR headlamp scene made HD as in ``bench_sensor.py``
(1920x1080, RGGB, three sequential exposures of 11, 0.6875 and 0.043 ms, every noise term on)
renders one frame, and the arguments of the pixel chain (:func:`flickervideo.sensor.expose`)
and of its shot noise are kept: about 2 M means a plane, around 100, 6.5 and 0.4 e-, 6.2 M
a frame. Then, in one process, round after round so that both see the same machine:

1. the sampler: numpy's ``Generator.poisson`` on the means below the normal threshold (1000
   e-; the old shot noise's call) against :func:`flickervideo.sensor.poisson` on the same;
2. the shot noise: the old :func:`~flickervideo.sensor.shot_noise` (numpy's sampler, reproduced
   here) against the new one;
3. the pixel chain, :func:`~flickervideo.sensor.expose` for the three exposures of a frame (PRNU,
   dark current, shot, read, DSNU and row noise, full well, ADC), with either shot noise;
4. the new pixel chain of ``--threads`` frames at once on a thread pool against the same frames
   one after another (and a check that both give the same codes).

Prints ms a frame (and ns a sample), best and median of ``--rounds``. Shared machines are
noisy: the best is the figure that says what the code costs.

Usage: python benchmarks/bench_noise.py [--rounds 7] [--threads 2]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import yaml

import flickervideo.render.imaging as imaging
import flickervideo.sensor.pixel as pixel
from flickervideo.render import render
from flickervideo.scene import default_scene_path, scene_from_dict
from flickervideo.sensor import SHOT_NORMAL_THRESHOLD_E, frame_rng, poisson, shot_noise


def _capture() -> tuple[list[dict[str, Any]], list[np.ndarray]]:
    """Render frame 0 of the HD headlamp; the pixel chain's arguments and shot-noise means."""
    scenes = default_scene_path().parent
    data = yaml.safe_load((scenes / "headlamp_hdr.yaml").read_text())
    data["camera"].update(width=1920, height=1080, frames=1, line_time_us=25)
    data["sensor"]["cfa"] = "RGGB"
    data["lights"][0]["circle"] = {"center": [960, 540], "radius": 60}
    data["output"]["formats"] = ["exr"]
    scene = scene_from_dict(data, base=scenes, name="headlamp_hdr_hd")
    calls: list[dict[str, Any]] = []
    means: list[np.ndarray] = []
    expose, shot = imaging.expose, pixel.shot_noise

    def keep_call(electrons: np.ndarray, **kw: Any) -> np.ndarray:
        calls.append({"electrons": electrons.copy(), **kw, "rng": None})
        return expose(electrons, **kw)

    def keep_means(mu: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        means.append(mu.copy())
        return shot(mu, rng)

    imaging.expose, pixel.shot_noise = keep_call, keep_means  # type: ignore[assignment]
    try:
        with tempfile.TemporaryDirectory(prefix="bench_noise_") as out:
            render(scene, out, overwrite=True)
    finally:
        imaging.expose, pixel.shot_noise = expose, shot  # type: ignore[assignment]
    return calls, means


def _numpy_shot_noise(mu: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The shot noise before the table sampler (numpy's Poisson), as it was."""
    big = mu >= SHOT_NORMAL_THRESHOLD_E
    n_big = int(np.count_nonzero(big))
    if n_big == 0:
        return rng.poisson(mu).astype(np.float32)
    out = np.empty_like(mu)
    small = ~big
    out[small] = rng.poisson(mu[small])
    z = rng.standard_normal(n_big, dtype=np.float32)
    out[big] = np.rint(mu[big] + z * np.sqrt(mu[big]))
    return out


def _chain(calls: list[dict[str, Any]], k: int) -> list[np.ndarray]:
    """The pixel chain of frame ``k``: every exposure through ``expose``."""
    return [pixel.expose(**{**c, "rng": frame_rng(1, k, e)}) for e, c in enumerate(calls)]


def _old_chain(calls: list[dict[str, Any]], k: int) -> list[np.ndarray]:
    pixel.shot_noise = _numpy_shot_noise  # type: ignore[assignment]
    try:
        return _chain(calls, k)
    finally:
        pixel.shot_noise = shot_noise  # type: ignore[assignment]


def _rounds(cases: dict[str, Callable[[], object]], rounds: int) -> dict[str, list[float]]:
    """Each case once a round, in turn; wall times in s."""
    times: dict[str, list[float]] = {name: [] for name in cases}
    for fn in cases.values():  # warm-up: the tables, the caches
        fn()
    for _ in range(rounds):
        for name, fn in cases.items():
            t = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t)
    return times


def _line(label: str, t: list[float], samples: int, base: list[float] | None = None) -> str:
    best, median = min(t), statistics.median(t)
    text = f"  {label:34s} {best * 1e3:7.1f} ms (median {median * 1e3:6.1f})"
    text += f"  {best / samples * 1e9:5.1f} ns/sample"
    if base is not None:
        text += f"  {min(base) / best:4.2f}x faster"
    return text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    calls, means = _capture()
    n = sum(m.size for m in means)
    small = [m[m < SHOT_NORMAL_THRESHOLD_E] for m in means]
    print(f"HD headlamp HDR frame: {len(means)} exposures, {n / 1e6:.2f} M means; median mean "
          + ", ".join(f"{np.median(m):.3g}" for m in means) + " e-")  # fmt: skip
    rng = np.random.default_rng(1)
    cases: dict[str, Callable[[], object]] = {
        "numpy Generator.poisson": lambda: [rng.poisson(m) for m in small],
        "table poisson": lambda: [poisson(m, rng) for m in small],
        "old shot noise (numpy)": lambda: [_numpy_shot_noise(m, rng) for m in means],
        "new shot noise (table)": lambda: [shot_noise(m, rng) for m in means],
        "old pixel chain": lambda: _old_chain(calls, 0),
        "new pixel chain": lambda: _chain(calls, 0),
    }
    for e, s in enumerate(small):
        cases[f"numpy, exposure {e}"] = lambda s=s: rng.poisson(s)
        cases[f"table, exposure {e}"] = lambda s=s: poisson(s, rng)
    t = _rounds(cases, args.rounds)
    print(f"per frame, best of {args.rounds} rounds (wall time, one thread):")
    pairs = [("numpy Generator.poisson", "table poisson"),
             ("old shot noise (numpy)", "new shot noise (table)"),
             ("old pixel chain", "new pixel chain")]  # fmt: skip
    pairs += [(f"numpy, exposure {e}", f"table, exposure {e}") for e in range(len(means))]
    for old, new in pairs:
        count = n if "exposure" not in old else small[int(old[-1])].size
        print(_line(old, t[old], count))
        print(_line(new, t[new], count, base=t[old]))
    frames = list(range(args.threads))
    with ThreadPoolExecutor(args.threads) as pool:
        serial = [_chain(calls, k) for k in frames]
        parallel = list(pool.map(lambda k: _chain(calls, k), frames))
        same = all(np.array_equal(a, b) for s, p in zip(serial, parallel, strict=True)
                   for a, b in zip(s, p, strict=True))  # fmt: skip
        tt = _rounds({"serial": lambda: [_chain(calls, k) for k in frames],
                      "threads": lambda: list(pool.map(lambda k: _chain(calls, k), frames))},
                     args.rounds)  # fmt: skip
    print(f"new pixel chain, {args.threads} frames: one after another "
          f"{min(tt['serial']) * 1e3:.0f} ms, on {args.threads} threads "
          f"{min(tt['threads']) * 1e3:.0f} ms ({min(tt['serial']) / min(tt['threads']):.2f}x); "
          f"same codes: {same}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
