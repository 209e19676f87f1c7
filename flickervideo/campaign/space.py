"""A configuration space: a grid of axes or a sample of a box, numbered by id.

Exports :class:`Space`, :func:`build_space`, :func:`probe_values`, :class:`AxisError`,
:data:`ANY_KIND` and :data:`Resolver`. Configurations are numbered ``config_id = 0 .. n - 1``.
A grid's ids are the ravelled index in C order over the axes as listed (the last axis fastest:
``numpy.unravel_index``). A sample's point ``config_id`` depends on the seed and the id alone,
never on which chunk asks for it: uniform random points come from a generator per block of
65536 ids (``default_rng([seed, block])``), Sobol points from scipy's scrambled Sobol sequence
fast-forwarded to the chunk's first id, Latin-hypercube points from one
``scipy.stats.qmc.LatinHypercube`` draw of all n points (computed once per process).

:func:`build_space` makes a space from the declarations alone (``axes`` or ``sample``, the plain
data they sweep and how a path is found in it: a :data:`Resolver`), so campaigns (scene keys,
:mod:`~flickervideo.campaign.keys`) and sweep files (a light, a camera, a pixel,
:mod:`~flickervideo.sweep.space`) number their configurations the same way. An axis of numbers
is a float64 array; an axis of names (``lights[0].source.edge: [step, rc]``) or of true/false
(``sensor.noise: [true, false]``) is a categorical axis (an object array, values as given), and
must be of the kind of the value it replaces.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from ..config.keys import Key, format_key
from ..errors import ParameterError
from .spec import AxisSpec, RangeSpec, SampleSpec

__all__ = [
    "ANY_KIND",
    "AxisError",
    "Resolver",
    "Space",
    "build_space",
    "probe_values",
]

_RANDOM_BLOCK = 65536
#: The most numbers (points x dimensions) of a Latin hypercube: 128 MB of float64.
_LATIN_MAX = 2**24
#: At most this many values of an axis are checked one by one (a kind that takes no batch).
_ONE_BY_ONE = 256


class AxisError(ParameterError):
    """An axis or a range that cannot be swept; ``where`` is its key path in the file.

    ``index``: the place of the value at fault in an axis' list, when one is (its line).
    """

    def __init__(self, where: tuple[str, ...], detail: str, *, index: int | None = None) -> None:
        super().__init__(f"{format_key(where)}: {detail}", detail=detail)
        self.where = where
        self.index = index


def _axis_values(path: str, axis: Any, *, mixed: bool = False) -> npt.NDArray[Any]:
    if isinstance(axis, AxisSpec):
        if axis.linspace is not None:
            a, b, n = axis.linspace
            return np.linspace(a, b, _count(path, n))
        if axis.logspace is not None:
            a, b, n = axis.logspace
            if not (a > 0 and b > 0):
                raise AxisError(("axes", path, "logspace"), "start and stop must be > 0")
            return np.geomspace(a, b, _count(path, n))
        assert axis.arange is not None
        a, b, step = axis.arange
        if step == 0 or (b - a) / step < 0:
            raise AxisError(("axes", path, "arange"), "step must move from start to stop")
        return np.arange(a, b, step)
    values = list(axis)
    if all(isinstance(v, str) for v in values):
        return np.array(values, dtype=object)
    if any(isinstance(v, str | bool) for v in values):
        if not mixed and not all(isinstance(v, int | float | bool) for v in values):
            raise AxisError(("axes", path), "values must be all numbers or all names")
        return np.array(values, dtype=object)  # names or true/false (a campaign's), as given
    return np.asarray(values, dtype=np.float64)


def _count(path: str, n: float) -> int:
    if not (n >= 1 and float(n).is_integer()):
        raise AxisError(("axes", path), f"num must be a whole number >= 1, got {n:g}")
    return int(n)


@dataclass(frozen=True)
class Space:
    """The configurations of a sweep: ``n`` of them, parameter values by path for any ids."""

    paths: tuple[str, ...]
    kind: str  # "grid", "random", "sobol" or "latin"
    n: int
    axes: tuple[npt.NDArray[Any], ...] = ()
    ranges: tuple[tuple[float, float, str], ...] = ()
    seed: int = 0

    @property
    def shape(self) -> tuple[int, ...]:
        """The grid's shape (a sample: ``(n,)``)."""
        return tuple(len(a) for a in self.axes) if self.kind == "grid" else (self.n,)

    def values(self, start: int, stop: int) -> dict[str, npt.NDArray[Any]]:
        """The parameter values of configurations ``start .. stop - 1``, by path."""
        ids = np.arange(start, stop, dtype=np.int64)
        if self.kind == "grid":
            index = np.unravel_index(ids, self.shape)
            return {p: a[i] for p, a, i in zip(self.paths, self.axes, index, strict=True)}
        u = self._unit(start, stop)
        out = {}
        for j, (path, (lo, hi, scale)) in enumerate(zip(self.paths, self.ranges, strict=True)):
            if scale == "log":
                out[path] = np.exp(math.log(lo) + u[:, j] * (math.log(hi) - math.log(lo)))
            else:
                out[path] = lo + u[:, j] * (hi - lo)
        return out

    def _unit(self, start: int, stop: int) -> npt.NDArray[np.float64]:
        d = len(self.paths)
        if self.kind == "random":
            first, last = start // _RANDOM_BLOCK, (stop - 1) // _RANDOM_BLOCK
            blocks = [
                np.random.default_rng([self.seed, b]).random((_RANDOM_BLOCK, d))
                for b in range(first, last + 1)
            ]
            offset = start - first * _RANDOM_BLOCK
            return np.concatenate(blocks)[offset : offset + stop - start]
        if self.kind == "sobol":
            from scipy.stats import qmc  # heavy: loaded on first use

            engine = qmc.Sobol(d, scramble=True, seed=self.seed)
            if start:
                engine.fast_forward(start)
            with warnings.catch_warnings():  # balance needs powers of 2: the user chose n
                warnings.simplefilter("ignore", UserWarning)
                return np.asarray(engine.random(stop - start))
        return _latin(d, self.seed, self.n)[start:stop]


@functools.lru_cache(maxsize=2)
def _latin(d: int, seed: int, n: int) -> npt.NDArray[np.float64]:
    from scipy.stats import qmc  # heavy: loaded on first use

    return np.asarray(qmc.LatinHypercube(d, seed=seed).random(n))


#: What a resolver gives as the current value of a path that takes values of any kind (names
#: or numbers): the axis is not checked against it (the data's own validation checks it).
ANY_KIND: Any = object()
#: How a path is found in the swept data: ``resolve(path, data)`` gives its key path and the
#: value there (or :data:`ANY_KIND`), or raises ParameterError.
Resolver = Callable[[str, Mapping[str, Any]], tuple[list[Key], Any]]


def _resolved(where: tuple[str, ...], path: str, data: Mapping[str, Any], resolve: Resolver) -> Any:
    try:
        return resolve(path, data)[1]
    except ParameterError as exc:
        raise AxisError(where, exc.detail) from None


def build_space(
    axes: Mapping[str, Any] | None,
    sample: SampleSpec | None,
    data: Mapping[str, Any],
    *,
    resolve: Resolver,
    mixed: bool = False,
) -> Space:
    """The configuration space of validated ``axes`` (a grid) or ``sample`` over ``data``.

    Parameters
    ----------
    axes : mapping of path -> values or AxisSpec, optional
        A grid, as a sweep file's ``axes`` (exactly one of ``axes`` and ``sample``).
    sample : SampleSpec, optional
        Points in a box, as a sweep file's ``sample``.
    data : mapping
        The plain data the paths name values of.
    resolve : callable
        ``resolve(path, data)``: the key path and the current value (:data:`ANY_KIND`: not
        checked against the axis' kind): the sweep's
        :func:`~flickervideo.sweep.space.find_parameter`, the campaign's
        :func:`~flickervideo.campaign.keys.find_scene_key`.
    mixed : bool
        Take an axis of values of several kinds (a campaign's: each value is then refused,
        at its place, unless it is of the key's kind); else such an axis is refused whole.

    Raises
    ------
    ParameterError
        For a path that names no parameter, values of the wrong type, an empty axis, or a
        range with min >= max (or <= 0 on a log scale).
    """
    if axes is not None:
        return _grid(axes, data, resolve, mixed=mixed)
    assert sample is not None
    ranges = []
    for path, r in sample.ranges.items():
        where = ("sample", "ranges", path)
        current = _resolved(where, path, data, resolve)
        if isinstance(current, str | bool):
            what = "true or false" if isinstance(current, bool) else "names"
            raise AxisError(where, f"{path} takes {what}; a sample draws numbers only")
        if isinstance(r, RangeSpec):
            lo, hi, scale = float(r.min), float(r.max), str(r.scale)
        else:
            lo, hi, scale = float(r[0]), float(r[1]), "linear"
        if not lo < hi or (scale == "log" and lo <= 0):
            raise AxisError(
                where,
                f"must be [min, max] with min < max (and min > 0 on a log scale), got "
                f"[{lo:g}, {hi:g}]",
            )
        ranges.append((lo, hi, scale))
    if not ranges:
        raise AxisError(("sample", "ranges"), "give at least one parameter path and its range")
    if sample.method == "latin" and sample.n * len(ranges) > _LATIN_MAX:
        raise AxisError(
            ("sample", "n"),
            f"a Latin hypercube is drawn whole, n x {len(ranges)} numbers in every worker's "
            f"memory: at most {_LATIN_MAX // len(ranges):,} points here; use method sobol "
            "(drawn chunk by chunk) for more",
        )
    return Space(tuple(sample.ranges), sample.method, sample.n, ranges=tuple(ranges),
                 seed=sample.seed)  # fmt: skip


def _grid(
    axes: Mapping[str, Any], data: Mapping[str, Any], resolve: Resolver, *, mixed: bool
) -> Space:
    values_of = []
    for path, axis in axes.items():
        current = _resolved(("axes", path), path, data, resolve)
        values = _axis_values(path, axis, mixed=mixed)
        if values.size == 0:
            raise AxisError(("axes", path), "the axis holds no values")
        if current is not ANY_KIND:
            _check_kind(path, values, current)
        values_of.append(values)
    n = math.prod(len(a) for a in values_of)
    return Space(tuple(axes), "grid", n, axes=tuple(values_of))


def _kind(value: Any) -> str:
    """What a value is, as messages say what a key takes."""
    if isinstance(value, bool | np.bool_):
        return "true or false"
    return "names" if isinstance(value, str) else "numbers"


def _check_kind(path: str, values: npt.NDArray[Any], current: Any) -> None:
    """Refuse the first value whose kind is not the current value's (``index``: its place)."""
    want = _kind(current)
    if values.dtype != object:
        if want != "numbers":
            raise AxisError(("axes", path), f"{path} takes {want}", index=0)
        return
    for i, v in enumerate(values.tolist()):
        if _kind(v) != want:
            raise AxisError(("axes", path), f"{path} takes {want}", index=i)


def probe_values(values: npt.NDArray[Any]) -> list[Any]:
    """The values of an axis worth checking one by one.

    Every name, and every number of a short axis (at most 256), or a longer numeric axis' ends.
    """
    if values.dtype == object:
        return list(dict.fromkeys(values.tolist()))
    if values.size <= _ONE_BY_ONE:
        return values.tolist()
    return [float(values.min()), float(values.max())]
