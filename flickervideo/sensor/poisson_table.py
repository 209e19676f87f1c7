"""An exact, vectorised Poisson sampler for many different means: table inversion by bands.

Exports :func:`poisson` and :data:`POISSON_TABLE_LIMIT`.

numpy's ``Generator.poisson`` runs one scalar algorithm per sample (multiplication of uniforms
below a mean of 10, Hörmann's PTRS above), 20-50 ns a sample, most of a noisy frame's pixel
chain. Here a mean lam below :data:`POISSON_TABLE_LIMIT` is split exactly as lam = lam_g +
delta, with lam_g on a grid of step h (a power of two) and 0 <= delta < h; a sum of independent
Poisson variables is Poisson with the summed mean (the superposition property), so X_g + Z is
Poisson(lam) for independent

- X_g ~ Poisson(lam_g) is drawn by inversion of the exact cumulative distribution of the grid
  mean, tabulated once (``scipy.special.pdtr``) with a guide table of M cells (Devroye 1986,
  III.2.4, "indexed search"): U uniform, cell j = floor(M U), the cell gives the smallest k
  with F(k) > j / M, and when no F(k) falls inside the cell ("pure") it is X_g itself;
  otherwise a bisection between this cell's and the next cell's k finds the first k with
  U < F(k);
- Z ~ Poisson(delta) is the number of arrivals of a unit-rate Poisson process in [0, delta]:
  Z = 0 when V < exp(-delta), V uniform (taken as V >= 1 - delta first, a squeeze that is
  true for all but a fraction delta <= h of the samples), then one standard exponential per
  further arrival. In a pure cell V is the position of U inside the cell, uniform on [0, 1) and
  independent of X_g (X_g does not depend on it); an impure cell draws a fresh V.

Two bands: [0, 16) with h = 1/64 and M = 1024, [16, 256) with h = 1/16 and M = 2048 (above
256, numpy's PTRS, about 35 ns a sample, was as fast as larger tables measured here).

The grid split is exact in floating point: lam (float32) times 1 / h, minus the band's start
over h, are float32 operations without rounding (a power of two; multiples of the ulp), whose
whole and fractional parts give lam_g and delta. So the sample is Poisson(lam) up to double
rounding: the tables hold the CDF to about 1e-16 (and 1 from where the double CDF reaches 1),
and U has 53 random bits (V at least 43). Means at or above :data:`POISSON_TABLE_LIMIT` go to
numpy's ``Generator.poisson`` (exact, PTRS). The work runs in blocks of 131,072 samples whose
arrays stay in the cache; the output depends only on ``lam`` and the generator's state (not on
threads). The tables are built on first use, the rows (grid means) a block needs at a time,
under a lock, then only read, so threads share them (at most about 35 MB, often far less).

References
----------
L. Devroye, *Non-Uniform Random Variate Generation*, Springer (1986): inversion by sequential
and indexed (guide table) search, II.2 and III.2; the Poisson process, VI.1.
W. Hörmann, "The transformed rejection method for generating Poisson random variables",
*Insurance: Mathematics and Economics* 12 (1993) 39-45: PTRS, numpy's sampler for means >= 10.
"""

from __future__ import annotations

import threading

import numpy as np
import numpy.typing as npt

from ..errors import ParameterError

__all__ = ["POISSON_TABLE_LIMIT", "poisson"]

#: Samples per block: the working arrays of a block (about 50 bytes a sample) stay near the
#: core's cache, and a plane takes few trips through the interpreter (each one a GIL handover).
_BLOCK = 1 << 17

#: Means at or above this (electrons) are drawn by numpy's ``Generator.poisson``.
POISSON_TABLE_LIMIT = 256.0


class _Band:
    """The tables of one band of means [lo, hi): grid step 1 / inv_step, ``cells`` guide cells.

    ``cdf[g, k]`` is P(X <= k) for X ~ Poisson(lo + g / inv_step) (1 from where the double
    value reaches 1: the last column is 1 for every row); ``guide[g, j]`` is the smallest k
    with ``cdf[g, k] > j / cells``, or ``-k - 1`` when some ``cdf[g, k]`` falls inside cell
    j (an impure cell, where the search goes on in the table). Rows are built on first use.
    """

    def __init__(self, lo: float, hi: float, *, inv_step: int, cells: int) -> None:
        from scipy.special import pdtr

        self.lo, self.hi, self.inv_step, self.cells = lo, hi, inv_step, cells
        self.rows = int((hi - lo) * inv_step)
        size = int(hi + 12.0 * np.sqrt(hi) + 30.0)  # P(X > size - 1) < 1e-20 at the top mean
        if pdtr(size - 2, hi) != 1.0:
            raise AssertionError("the table must reach a double CDF of 1")  # pragma: no cover
        self.size = size
        self.cdf = np.zeros((self.rows, size))  # untouched pages cost no memory
        self.guide = np.zeros((self.rows, cells + 1), dtype=np.int16)  # size < 2^15
        self.built = np.zeros(self.rows, dtype=bool)
        self._lock = threading.Lock()

    def ensure(self, first: int, last: int) -> None:
        """Build the rows ``first`` to ``last`` (included) that are not built yet (thread-safe)."""
        if self.built[first : last + 1].all():
            return
        with self._lock:
            need = first + np.flatnonzero(~self.built[first : last + 1])
            for i in range(0, need.size, 256):  # bounded temporaries
                self._build(need[i : i + 256])
                self.built[need[i : i + 256]] = True

    def _build(self, rows: npt.NDArray[np.intp]) -> None:
        from scipy.special import pdtr

        lam = self.lo + rows / self.inv_step
        k = np.arange(self.size, dtype=np.float64)
        cdf = pdtr(k, lam[:, None])
        np.maximum.accumulate(cdf, axis=1, out=cdf)
        cdf[:, -1] = 1.0
        m = self.cells
        # guide[j] = #{k : cdf[k] <= j / m} = #{k : ceil(m cdf[k]) <= j} (m cdf is exact)
        c = np.minimum(np.ceil(cdf * m), m).astype(np.int64)
        c += (np.arange(rows.size) * (m + 1))[:, None]
        start = np.bincount(c.ravel(), minlength=rows.size * (m + 1)).reshape(rows.size, m + 1)
        start = np.cumsum(start, axis=1)[:, :m]
        top = np.take_along_axis(cdf, start, axis=1)
        pure = top >= np.arange(1, m + 1) / m
        self.cdf[rows] = cdf
        self.guide[rows, :m] = np.where(pure, start, -start - 1)
        self.guide[rows, m] = np.argmax(cdf >= 1.0, axis=1)  # the last cell's upper end

    def sample(
        self, lam: npt.NDArray[np.float32], rng: np.random.Generator, lowest: float, highest: float
    ) -> npt.NDArray[np.int32]:
        """Poisson samples of means ``lam`` (1-D float32 in [lowest, highest], within [lo, hi)).

        Returns int32 counts.
        """
        step = np.float32(self.inv_step)
        grid = lam * step  # exact: a power of two
        if self.lo:
            grid -= np.float32(self.lo) * step  # exact: both are multiples of grid's ulp
        g = grid.astype(np.int32)  # lam_g = lo + g h, delta = (grid - g) h
        self.ensure(*(int((x - self.lo) * self.inv_step) for x in (lowest, highest)))
        m = self.cells
        u = rng.random(lam.size)
        u *= m  # exact: a power of two
        whole = np.floor(u)
        cell = g * np.int32(m + 1)
        cell += whole.astype(np.int32)
        k = self.guide.take(cell).astype(np.int32)
        impure = np.flatnonzero(k < 0)
        if impure.size:
            k[impure] = self._search(-k[impure] - 1, cell[impure] + 1, u[impure] / m, g[impure])
        v = u - whole  # U's position in its cell: uniform on [0, 1)
        if impure.size:
            v[impure] = rng.random(impure.size)  # not independent of the count there
        # Z = 0 for sure where V < 1 - h <= 1 - delta <= exp(-delta): a fraction h to look at
        maybe = np.flatnonzero(v >= 1.0 - 1.0 / self.inv_step)
        if maybe.size:
            d = (grid[maybe] - g[maybe]) / np.float64(self.inv_step)
            k[maybe] += _arrivals(v[maybe], d, rng)
        return k

    def _search(
        self,
        lo: npt.NDArray[np.int32],
        next_cell: npt.NDArray[np.int32],
        u: npt.NDArray[np.float64],
        g: npt.NDArray[np.int32],
    ) -> npt.NDArray[np.int32]:
        """Bisection in impure cells: the first k in [lo, hi] with u < cdf[g, k].

        ``lo`` is the cell's start and hi the next cell's (for the last cell, the first k
        where the CDF is 1), so the answer lies in [lo, hi]. Every sample takes the same
        ceil(log2(max(hi - lo) + 1)) steps; one whose interval has closed stays where it is.
        """
        hi = self.guide.take(next_cell).astype(np.int32)
        hi = np.where(hi < 0, -hi - 1, hi)
        flat = self.cdf.ravel()
        base = g.astype(np.intp) * self.size
        for _ in range(int((hi - lo).max()).bit_length()):
            mid = lo + hi
            mid >>= 1
            up = u >= flat.take(base + mid)
            lo = np.where(up, mid + 1, lo)
            hi = np.where(up, hi, mid)
        return lo


def _arrivals(
    v: npt.NDArray[np.float64], delta: npt.NDArray[np.float64], rng: np.random.Generator
) -> npt.NDArray[np.int32]:
    """Z ~ Poisson(delta): arrivals of a unit-rate Poisson process in [0, delta].

    The first arrival time is -log(V) (Z = 0 when V < exp(-delta)); each further one adds a
    standard exponential.
    """
    z = np.zeros(v.shape, dtype=np.int32)
    t = -np.log(v)
    at = np.flatnonzero(t <= delta)
    t, d = t[at], delta[at]
    while at.size:
        z[at] += 1
        t += rng.standard_exponential(at.size)
        hit = t <= d
        at, t, d = at[hit], t[hit], d[hit]
    return z


_BANDS: tuple[_Band, ...] | None = None
_BANDS_LOCK = threading.Lock()


def _bands() -> tuple[_Band, ...]:
    """The bands of means [0, 16) and [16, POISSON_TABLE_LIMIT), made on first use."""
    global _BANDS
    with _BANDS_LOCK:
        if _BANDS is None:
            _BANDS = (
                _Band(0.0, 16.0, inv_step=64, cells=1024),
                _Band(16.0, POISSON_TABLE_LIMIT, inv_step=16, cells=2048),
            )
        return _BANDS


def poisson(lam: npt.ArrayLike, rng: np.random.Generator) -> npt.NDArray[np.float32]:
    """Exact Poisson samples of many means (the module docstring says how).

    Parameters
    ----------
    lam : (...) array_like, e-
        The means, finite and >= 0; computed in float32 (the value the sample is exact for).
    rng : numpy.random.Generator
        Source of randomness. The draws depend on ``lam`` and on the generator's state alone.

    Returns
    -------
    (...) ndarray of float32, e-
        Whole numbers (exact below 2^24, the nearest float32 above).
    """
    x = np.asarray(lam, dtype=np.float32)
    flat = np.ascontiguousarray(x).ravel()
    out = np.empty(flat.shape, dtype=np.float32)
    bands = _bands()
    for i in range(0, flat.size, _BLOCK):
        _block(flat[i : i + _BLOCK], rng, bands, out[i : i + _BLOCK])
    return out.reshape(x.shape)


def _block(
    lam: npt.NDArray[np.float32],
    rng: np.random.Generator,
    bands: tuple[_Band, ...],
    out: npt.NDArray[np.float32],
) -> None:
    """Samples of one block of means into ``out``: one band's sampler, or each band's part."""
    lo, hi = lam.min(), lam.max()
    if not (lo >= 0 and hi < np.inf):  # NaN fails both
        raise ParameterError("lam must be finite and >= 0 (found NaN, inf or < 0)")
    for band in bands:
        if lo >= band.lo and hi < band.hi:
            out[...] = band.sample(lam, rng, float(lo), float(hi))
            return
    if lo >= bands[-1].hi:
        out[...] = rng.poisson(lam.astype(np.float64))
        return
    below = np.zeros(lam.shape, dtype=bool)
    for band in bands:  # the bands are consecutive from 0
        part = lam < np.float32(band.hi)
        below, part = part, part & ~below
        if part.any():
            sub = lam[part]
            out[part] = band.sample(sub, rng, float(sub.min()), float(sub.max()))
    above = ~below
    if above.any():
        out[above] = rng.poisson(lam[above].astype(np.float64))
