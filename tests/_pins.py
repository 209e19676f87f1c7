"""The kernels the tests run numpy's maths on, pinned so that the digests hold on any x86-64-v3.

:func:`pin_kernels` sets, in an environment mapping (``os.environ`` before numpy is imported,
or the environment of a process to start), two choices the machine would otherwise make:

- numpy picks AVX-512 kernels (exp, log, sin, ... vectorised with SVML) where the CPU has them,
  and those round differently, by an ulp, from the kernels every x86-64-v3 machine runs: the
  AVX-512 dispatch is disabled (the names of the dispatch targets changed in numpy 2.4);
- OpenBLAS picks its kernels by the CPU (Zen, SkylakeX, ...), and they sum in other orders: on
  a bare machine an AMD EPYC's own choice gave the physical scenes' channel weights (matrix
  products of spectra) an ulp apart from the Haswell kernels the digests were recorded with.
  Every CPU with AVX2 and FMA runs the Haswell kernels, so they are asked for there.

The digest tests prove refactors bit-identical; the tests (and the commands and workers they
start, which inherit the environment) and ``tests/_render_digest.py --write`` use these pins.
Values already set are kept.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from importlib.metadata import version

__all__ = ["pin_kernels"]


def _cpu_flags() -> list[str]:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            return next((line.split() for line in fh if line.startswith("flags")), [])
    except OSError:
        return []


def pin_kernels(env: MutableMapping[str, str]) -> None:
    """Set the numpy dispatch and OpenBLAS kernel pins in ``env`` (an x86-64 machine only)."""
    if os.uname().machine not in ("x86_64", "AMD64"):
        return
    major, minor = (int(p) for p in version("numpy").split(".")[:2])
    if (major, minor) >= (2, 4):
        names = "X86_V4 AVX512_ICL AVX512_SPR"
    else:
        names = "AVX512F AVX512CD AVX512_KNL AVX512_KNM AVX512_SKX AVX512_CLX AVX512_CNL"
        names += " AVX512_ICL AVX512_SPR"
    env.setdefault("NPY_DISABLE_CPU_FEATURES", names)
    flags = _cpu_flags()
    if "avx2" in flags and "fma" in flags:
        env.setdefault("OPENBLAS_CORETYPE", "Haswell")
