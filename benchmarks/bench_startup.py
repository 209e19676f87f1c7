"""Benchmark: how long the command takes to start, and what ``import flickervideo`` loads.

Times, each in fresh child processes (so nothing is cached in the interpreter; the OS file cache
is warm after the first run), the best of ``--runs`` runs of:

1. ``python -c "import flickervideo"``;
2. ``flickervideo --version``;
3. ``flickervideo --help``;
4. ``flickervideo validate`` of the default chart (``p2020_chart``: YAML, the declaration, the
   scene built).

The commands run as ``python -m flickervideo ...`` with this interpreter, which is what the
installed ``flickervideo`` script does (it imports ``flickervideo.cli`` and calls ``main``).

Targets (STYLE.md 16, "import cost is part of the interface"): ``--version`` and ``--help``
<= 0.3 s, the import <= 0.4 s, validate <= 0.8 s; and none of the heavy libraries (colour,
matplotlib, av, cv2, OpenEXR, scipy, pandas, pyarrow, dask) among the modules that
``import flickervideo`` loads. Shared machines are noisy: the best of several runs is the
figure that says what the code costs; rerun to see the spread.

Usage: python benchmarks/bench_startup.py [--runs 7]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import textwrap
import time

from _harness import run_child, verdict

#: The heavy libraries ``import flickervideo`` must not load (top-level module names).
HEAVY = ("colour", "matplotlib", "av", "cv2", "OpenEXR", "scipy", "pandas", "pyarrow", "dask")

#: (label, arguments after ``python``, target in s).
CASES = (
    ("import flickervideo", ["-c", "import flickervideo"], 0.4),
    ("flickervideo --version", ["-m", "flickervideo", "--version"], 0.3),
    ("flickervideo --help", ["-m", "flickervideo", "--help"], 0.3),
    ("flickervideo validate p2020_chart", ["-m", "flickervideo", "validate", "p2020_chart"], 0.8),
)

_MODULES = textwrap.dedent(
    """
    import json, sys
    before = set(sys.modules)
    import flickervideo
    loaded = sorted(m for m in set(sys.modules) - before)
    print(json.dumps({"loaded": loaded}))
    """
)


def _time(args: list[str]) -> float:
    """Wall time of one fresh ``python ARGS`` run, s (its output discarded)."""
    t = time.perf_counter()
    out = subprocess.run([sys.executable, *args], capture_output=True, text=True, check=False)
    elapsed = time.perf_counter() - t
    if out.returncode != 0:
        sys.exit(f"{' '.join(args)} failed:\n{out.stderr}")
    return elapsed


def _heavy_loaded() -> tuple[list[str], int]:
    """The heavy libraries among what ``import flickervideo`` loads, and how many modules."""
    loaded = run_child(_MODULES, "modules")["loaded"]
    tops = {m.split(".")[0] for m in loaded}
    return [h for h in HEAVY if h in tops], len(loaded)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7, help="runs per command (the best is kept)")
    args = ap.parse_args(argv)
    print(f"start-up, best of {args.runs} fresh processes ({sys.executable})")
    for label, cmd, target in CASES:
        times = [_time(cmd) for _ in range(args.runs)]
        best, median = min(times), sorted(times)[len(times) // 2]
        print(f"  {label:36s} {best:6.3f} s (median {median:.3f})  target <= {target:g} s: "
              f"{verdict(best, target)}")  # fmt: skip
    heavy, n = _heavy_loaded()
    shown = ", ".join(heavy) if heavy else "none"
    print(f"  import flickervideo loads {n} modules; heavy among them: {shown} "
          f"(must be none of {', '.join(HEAVY)}): {'MISSED' if heavy else 'met'}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
