"""Benchmark: exact light integrals on a 300-frame x 1080-row grid of exposure windows.

Times ``light.integral(t0, t1)`` for each waveform kind on the windows of a rolling shutter
(30 fps, 11 ms exposure, 30 us line time; 324,000 windows) and prints ns per integral, beside a
straightforward scalar per-window implementation run in the same process:

- for PWM, AC and constant lights: the same closed forms written with ``math`` and evaluated
  one window at a time in a Python loop;
- for the composite kinds: the package's own ``integral`` called once per window.

The target (README, "Benchmarks"): <= 25 ns per integral for RC-edged PWM on one core. The process
is pinned to one CPU where the OS allows it. Each figure is the best of several repeats (shared,
noisy machines: the minimum is the least disturbed run). ``--check`` exits 1 when the target is
missed.

Usage: python benchmarks/bench_integral.py [--repeats N] [--scalar-windows N] [--check]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

from flickervideo.light import (
    PWM,
    Blink,
    Constant,
    RectifiedAC,
    Schedule,
    Tabulated,
)
from flickervideo.timing import ExposureTiming

TARGET_RC_NS = 25.0


# -- straightforward scalar implementations (one window at a time, math module) ----------------
def _scalar_periodic(F, p, offset, contrast, W, W1):
    def integral(t0, t1):
        u0, u1 = F * t0 - p, F * t1 - p
        n0, n1 = math.floor(u0), math.floor(u1)
        return offset * (t1 - t0) + contrast / F * ((n1 - n0) * W1 + W(u1 - n1) - W(u0 - n0))

    return integral


def scalar_pwm(light: PWM):
    d, h = light.duty_cycle, light.hlc
    shape = "step" if h == 0 else light.edge
    if shape == "step":

        def W(x):
            return min(x, d)

    elif shape == "linear":
        h2 = 2 * h

        def R(s):
            c = min(max(s, 0.0), h2)
            return c * c / (2 * h2) + max(s - h2, 0.0)

        def W(x):
            return R(x) - R(x - d)

    else:
        tau = h / math.log(2.0)
        a, b = math.exp(-(1 - d) / tau), math.exp(-d / tau)
        v0 = a * (1 - b) / (1 - a * b)
        vD = 1 - (1 - v0) * b
        WD = d - (1 - v0) * tau * (1 - b)

        def W(x):
            if x < d:
                return x - (1 - v0) * tau * (1 - math.exp(-x / tau))
            return WD + vD * tau * (1 - math.exp(-(x - d) / tau))

    F, p = light.frequency_hz, light.phase_deg / 360.0
    return _scalar_periodic(F, p - math.floor(p), light.offset, light.contrast, W, W(1.0))


def scalar_ac(light: RectifiedAC):
    c = light.dimming_cycle
    c_on = c if light.dimming == "leading" else 0.0
    c_off = 1 - c if light.dimming == "trailing" else 1.0

    def W_half(v):
        return (math.cos(math.pi * c_on) - math.cos(math.pi * min(max(v, c_on), c_off))) / math.pi

    if light.rectification == "half":

        def W(x):
            return 0.5 * W_half(min(2 * x, 1.0))

        F, cycles = light.mains_hz, 1.0
    else:
        W, F, cycles = W_half, 2 * light.mains_hz, 2.0
    p = cycles * light.phase_deg / 360.0
    return _scalar_periodic(F, p - math.floor(p), light.offset, light.contrast, W, W(1.0))


def scalar_constant(light: Constant):
    level = light.level
    return lambda t0, t1: level * (t1 - t0)


def scalar_calls(light):
    return lambda t0, t1: float(light.integral(t0, t1))


def cases():
    rc = PWM(frequency_hz=241, duty_cycle=0.5, edge="rc", hlc=0.001, offset=0.25, contrast=0.5)
    return [
        ("pwm step", PWM(frequency_hz=241, duty_cycle=0.5, offset=0.25, contrast=0.5), scalar_pwm),
        ("pwm linear", PWM(frequency_hz=241, duty_cycle=0.5, edge="linear", hlc=0.01,
                           offset=0.25, contrast=0.5), scalar_pwm),
        ("pwm rc", rc, scalar_pwm),
        ("ac full", RectifiedAC(mains_hz=50), scalar_ac),
        ("ac half, leading dimming", RectifiedAC(mains_hz=60, rectification="half",
                                                 dimming="leading", dimming_cycle=0.3), scalar_ac),
        ("constant", Constant(0.4), scalar_constant),
        ("tabulated (16 samples)", Tabulated(time_s=np.linspace(0, 0.01, 16),
                                             level=np.abs(np.sin(np.linspace(0, 3, 16)))),
         scalar_calls),
        ("sum (constant + pwm rc)", Constant(0.1) + rc, scalar_calls),
        ("schedule (constant, then pwm rc)", Schedule([Constant(0.5), rc], change_times_s=[5.0]),
         scalar_calls),
        ("blink 1.5 Hz over pwm rc", Blink(rc, frequency_hz=1.5), scalar_calls),
    ]  # fmt: skip


def best_time(fn, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument(
        "--scalar-windows",
        type=int,
        default=20000,
        help="windows timed for the scalar baseline (it is slow)",
    )
    ap.add_argument("--check", action="store_true", help="exit 1 if the rc target is missed")
    args = ap.parse_args(argv)
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
        pinned = "pinned to one CPU"
    except (AttributeError, OSError):
        pinned = "not pinned"

    timing = ExposureTiming(fps=30, exposures_s=(0.011,), line_time_s=30e-6)
    t0, t1 = timing.windows(300, 1080)
    n = t0.size
    sel = np.linspace(0, n - 1, args.scalar_windows).astype(int)
    a_s, b_s = t0.ravel()[sel].tolist(), t1.ravel()[sel].tolist()
    print(
        f"{n} windows (300 frames x 1080 rows, 11 ms, 30 us line time), numpy {np.__version__}, "
        f"{pinned}, best of {args.repeats}"
    )
    print(f"{'kind':36s} {'vectorised':>12s} {'scalar':>12s} {'speed-up':>9s} {'max |diff|':>11s}")
    rc_ns = math.nan
    for name, light, make_scalar in cases():
        light.integral(t0, t1)  # warm up
        vec = best_time(lambda light=light: light.integral(t0, t1), args.repeats) / n * 1e9
        scalar = make_scalar(light)
        sc = (
            best_time(
                lambda scalar=scalar: [scalar(a, b) for a, b in zip(a_s, b_s, strict=True)], 2
            )
            / len(a_s)
            * 1e9
        )
        ref = np.array([scalar(a, b) for a, b in zip(a_s, b_s, strict=True)])
        diff = float(np.max(np.abs(light.integral(t0, t1).ravel()[sel] - ref)))
        print(f"{name:36s} {vec:9.1f} ns {sc:9.1f} ns {sc / vec:8.0f}x {diff:11.1e}")
        if name == "pwm rc":
            rc_ns = vec
    ok = rc_ns <= TARGET_RC_NS
    print(
        f"\nRC-edged PWM: {rc_ns:.1f} ns per integral, target <= {TARGET_RC_NS:g} ns: "
        f"{'met' if ok else 'MISSED'}"
    )
    return 0 if ok or not args.check else 1


if __name__ == "__main__":
    sys.exit(main())
