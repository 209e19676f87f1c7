"""Tests of the exact table Poisson sampler (flickervideo.sensor.poisson_table).

Where the expected values come from:

- the distribution: scipy.stats.poisson (pmf, cdf), an implementation independent of the
  sampler's tables; goodness of fit by Pearson's chi-square (bins merged until each expects
  >= 5 counts, the tail above the last bin in the last one) and, for many different means at
  once, by the randomised probability integral transform, U = F(X - 1) + W p(X) with W
  uniform, which is exactly uniform on [0, 1) for a Poisson(lam) sample X (Brockwell 2007,
  "Universal residuals"), tested by Kolmogorov-Smirnov;
- power: the same tests on samples of Poisson(1.02 lam) (1.2 lam at lam = 0.01, where 2 % is
  not visible in 4e5 samples) must reject, so the tests can fail;
- the tables: the guide-table definition (Devroye 1986, III.2.4), checked row by row against
  scipy.special.pdtr.

Every random test uses a fixed seed, so it is deterministic. The acceptance level is 1e-4 and
the rejection level for the power checks 1e-6.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest
from scipy import special, stats

from flickervideo.errors import ParameterError
from flickervideo.sensor import POISSON_TABLE_LIMIT, poisson, shot_noise
from flickervideo.sensor.poisson_table import _Band, _bands

SEED = 20261216
N = 400_000

#: Means across both table bands, their edges (16, 256) and numpy's PTRS range above.
MEANS = (0.01, 0.3, 1.0, 3.7, 10.0, 15.99, 16.0, 29.0, 30.5, 100.0, 255.9, 256.0, 1e4)


def chi_square_p(x: np.ndarray, lam: float) -> float:
    """Pearson's chi-square p-value of counts ``x`` against Poisson(lam)."""
    ks = np.arange(int(x.max()) + 1)
    observed = np.bincount(x.astype(np.int64), minlength=ks.size).astype(float)
    expected = stats.poisson.pmf(ks, lam) * x.size
    expected[-1] += stats.poisson.sf(ks[-1], lam) * x.size  # the tail beyond the largest count
    lo = int(stats.poisson.ppf(1e-9, lam))  # counts below: expected < 5 in 4e5, merged up
    obs, exp, o, e = [], [], observed[:lo].sum(), stats.poisson.cdf(lo - 1, lam) * x.size
    for oo, ee in zip(observed[lo:], expected[lo:], strict=True):
        o, e = o + oo, e + ee
        if e >= 5:
            obs.append(o)
            exp.append(e)
            o = e = 0.0
    obs[-1] += o
    exp[-1] += e
    chi = float(np.sum((np.array(obs) - np.array(exp)) ** 2 / np.array(exp)))
    return float(stats.chi2.sf(chi, len(obs) - 1))


def pit_p(x: np.ndarray, lam: np.ndarray, seed: int) -> float:
    """Kolmogorov-Smirnov p-value of the randomised PIT of ``x`` against Poisson(lam)."""
    w = np.random.default_rng(seed).random(x.size)
    lam64 = lam.astype(np.float64)
    u = stats.poisson.cdf(x - 1, lam64) + w * stats.poisson.pmf(x, lam64)
    return float(stats.kstest(u, "uniform").pvalue)


@pytest.mark.parametrize("lam", MEANS)
def test_chi_square_per_mean(lam: float) -> None:
    x = poisson(np.full(N, lam, dtype=np.float32), np.random.default_rng(SEED))
    assert x.dtype == np.float32
    assert chi_square_p(x, float(np.float32(lam))) > 1e-4


@pytest.mark.parametrize("lam", MEANS)
def test_chi_square_rejects_a_slightly_wrong_mean(lam: float) -> None:
    shift = 1.2 if lam < 0.1 else 1.02
    x = poisson(np.full(N, lam * shift, dtype=np.float32), np.random.default_rng(SEED + 1))
    assert chi_square_p(x, float(np.float32(lam))) < 1e-6


def test_the_chi_square_accepts_numpy_and_rejects_a_rounded_normal() -> None:
    rng = np.random.default_rng(SEED)
    assert chi_square_p(rng.poisson(3.7, N).astype(np.float32), 3.7) > 1e-4
    normal = np.maximum(np.rint(rng.normal(3.7, np.sqrt(3.7), N)), 0)
    assert chi_square_p(normal, 3.7) < 1e-6


def _mixed_means(n: int, seed: int) -> np.ndarray:
    """Means log-uniform over 1e-3 .. 2 POISSON_TABLE_LIMIT, shuffled: every band in a block."""
    rng = np.random.default_rng(seed)
    return np.exp(rng.uniform(np.log(1e-3), np.log(2 * POISSON_TABLE_LIMIT), n)).astype(np.float32)


def test_many_different_means_at_once() -> None:
    lam = _mixed_means(N, SEED)
    x = poisson(lam, np.random.default_rng(SEED))
    assert pit_p(x, lam, SEED + 7) > 1e-4
    z = np.sum(x - lam.astype(np.float64)) / np.sqrt(np.sum(lam, dtype=np.float64))
    assert abs(z) < 4


def test_many_different_means_reject_a_slightly_wrong_mean() -> None:
    lam = _mixed_means(N, SEED)
    x = poisson(lam * np.float32(1.02), np.random.default_rng(SEED))
    assert pit_p(x, lam, SEED + 7) < 1e-6


def test_image_of_two_levels_in_one_block() -> None:
    # a headlamp-like plane: a dim background with a bright disc (two bands), 512 x 512
    rows, cols = np.mgrid[:512, :512]
    lam = np.where((rows - 256) ** 2 + (cols - 256) ** 2 < 100**2, 120.0, 0.35).astype(np.float32)
    x = poisson(lam, np.random.default_rng(SEED))
    assert x.shape == lam.shape
    for level in (0.35, 120.0):
        assert chi_square_p(x[lam == np.float32(level)], float(np.float32(level))) > 1e-4


def test_n_dimensional_zero_and_empty() -> None:
    lam = np.zeros((3, 4, 5), dtype=np.float32)
    lam[1] = 2.5
    x = poisson(lam, np.random.default_rng(SEED))
    assert x.shape == (3, 4, 5) and x.dtype == np.float32
    assert np.all(x[0] == 0) and np.all(x[2] == 0)
    np.testing.assert_array_equal(x, np.rint(x))
    assert poisson(np.zeros((0, 7)), np.random.default_rng(SEED)).shape == (0, 7)
    assert poisson(3.0, np.random.default_rng(SEED)).shape == ()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -1.0, -1e-30])
def test_nan_inf_and_negative_means_are_refused(bad: float) -> None:
    lam = np.ones(100, dtype=np.float32)
    lam[37] = bad
    with pytest.raises(ParameterError, match=r"lam must be finite and >= 0"):
        poisson(lam, np.random.default_rng(SEED))


def test_same_generator_state_same_samples_in_threads() -> None:
    lam = _mixed_means(300_000, SEED).reshape(300, 1000)
    serial = [poisson(lam, np.random.default_rng([SEED, k])) for k in range(4)]
    parallel: list[np.ndarray | None] = [None] * 4

    def run(k: int) -> None:
        parallel[k] = poisson(lam, np.random.default_rng([SEED, k]))

    threads = [threading.Thread(target=run, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, parallel, strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(serial[0], serial[1])  # the streams differ


def test_tables_built_in_threads_are_the_serial_tables() -> None:
    serial = _Band(16.0, 64.0, inv_step=8, cells=128)
    shared = _Band(16.0, 64.0, inv_step=8, cells=128)
    serial.ensure(0, serial.rows - 1)
    threads = [
        threading.Thread(target=shared.ensure, args=(first, first + 200))
        for first in (0, 50, 100, 150, 0, 183)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert shared.built.all()
    np.testing.assert_array_equal(shared.cdf, serial.cdf)
    np.testing.assert_array_equal(shared.guide, serial.guide)


@pytest.mark.parametrize("band", [0, 1])
def test_table_rows_are_the_exact_cdf_and_its_guide(band: int) -> None:
    tab = _bands()[band]
    rows = np.unique(np.linspace(0, tab.rows - 1, 9).astype(int))
    for r in rows:
        tab.ensure(r, r)
    m = tab.cells
    for r in rows:
        lam = tab.lo + r / tab.inv_step
        cdf = special.pdtr(np.arange(tab.size), lam)
        np.testing.assert_allclose(tab.cdf[r], cdf, rtol=0, atol=1e-15)
        assert tab.cdf[r, -1] == 1.0 and np.all(np.diff(tab.cdf[r]) >= 0)
        for j in range(m):
            start = int(np.argmax(tab.cdf[r] > j / m))  # the smallest k with F(k) > j / m
            pure = tab.cdf[r, start] >= (j + 1) / m
            assert tab.guide[r, j] == (start if pure else -start - 1)
        assert tab.guide[r, m] == int(np.argmax(tab.cdf[r] >= 1.0))


def test_shot_noise_keeps_the_normal_branch_above_the_threshold() -> None:
    mu = np.full((200, 500), 0.5, dtype=np.float32)
    mu[:, 250:] = 4000.0
    out = shot_noise(mu, np.random.default_rng(SEED))
    low, high = out[:, :250], out[:, 250:]
    assert np.mean(low == 0) == pytest.approx(np.exp(-0.5), abs=4 * np.sqrt(0.25 / low.size))
    assert high.mean() == pytest.approx(4000.0, abs=4 * np.sqrt(4000.0 / high.size))
    assert high.var() == pytest.approx(4000.0, rel=0.03)
