"""The registry of flicker metrics: built-ins and plug-ins, registered and called the same way.

Exports :class:`MetricContext`, :class:`Metric`, :data:`METRICS`, :func:`register_metric`,
:func:`get_metric`, :func:`metric_names` and :func:`evaluate_metrics`.

A metric is a vectorised function ``fn(x, ctx)`` of the exposure series ``x`` (frames on axis
0, one series per configuration, ROI or plane on the other axes) and a :class:`MetricContext`
(the references, fps, exposure, the light's exact mean and apparent frequency, the measurement
settings). It returns one value per series (an array of shape ``x.shape[1:]``), or a mapping
from output names to such arrays. Users add metrics three ways, all ending here:

- ``--metric MODULE:FUNCTION`` on the command line, or ``metrics:`` in a sweep file, where
  MODULE is an importable module or a ``.py`` file path (:func:`get_metric`);
- the entry-point group ``flickervideo.metrics`` of an installed package (name = metric name,
  value = ``module:function``), found on first use;
- :func:`register_metric` in code.

A metric's name is its output's name when it returns one value; a mapping's keys are the
outputs' names (the built-in ``mmp`` gives ``mmp_on_level``, ``mmp_dc_equivalent``, ...).

A metric states which way it points, ``higher_is``: ``"worse"`` (a flicker severity: FMI,
percent flicker, saturated), ``"better"`` (FDI and every MMP: the fraction of frames that show
the light as it is) or None (not a judgement of quality: apparent and dominant frequency). A
sweep's metric test compares metrics on ranks oriented by it, so that a "better" metric and a
"worse" one that agree are seen to agree. A plug-in states it with
``register_metric(..., higher_is="better")`` or a function attribute
``fn.higher_is = "better"`` (for a metric with several outputs, optionally a mapping of output
name to direction; outputs it does not name take the default). A plug-in that states nothing
is taken as ``"worse"`` (:data:`DEFAULT_HIGHER_IS`: a flicker-severity metric, like FMI), and a
sweep file can override it per metric (``{metric: my_metrics.py:pmod, higher_is: better}``).
"""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.util
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import one_of
from ..errors import ParameterError

__all__ = [
    "DEFAULT_HIGHER_IS",
    "ENTRY_POINT_GROUP",
    "HIGHER_IS",
    "METRICS",
    "Metric",
    "MetricContext",
    "MetricError",
    "evaluate_metrics",
    "get_metric",
    "metric_names",
    "register_metric",
]

#: The entry-point group of installed metric plug-ins.
ENTRY_POINT_GROUP = "flickervideo.metrics"

MetricFunction = Callable[[npt.NDArray[np.float64], "MetricContext"], Any]
#: Which way a metric can point: higher values are better, or worse.
HIGHER_IS = ("better", "worse")
#: The direction of a plug-in that states none: a flicker severity, as FMI and percent flicker.
DEFAULT_HIGHER_IS = "worse"
#: A direction: one of :data:`HIGHER_IS`, None (no direction), or by output name.
Direction = str | None | Mapping[str, str | None]
_UNSTATED = object()  # register_metric's default: the function's attribute, else the default


class MetricError(ParameterError):
    """A metric cannot be found, imported or run, or returned the wrong shape."""


@dataclass(frozen=True)
class MetricContext:
    """What a metric may use beside the series.

    Arrays broadcast against ``x.shape[1:]`` (one value per series); scalars hold for every
    series. Units are those of the series (au, electrons, DN) for the references.

    Parameters
    ----------
    x_ref_off : array_like or None
        X_ref,off; None where no off reference is known (FDI is then NaN).
    x_ref_on : mapping of str to array_like
        X_ref,on by reference name (``on_level``, ``dc_equivalent``, ``segment_mean``; a
        measurement names its one reference ``frames``, ``roi`` or ``segment_mean``).
    fps : float or array_like
        Frame rate, frames per second.
    exposure_ms : float, array_like or None
        Exposure time, ms.
    light_mean, light_minimum, light_maximum : array_like or None
        The light's exact time average and extremes (level units), when the light is known.
    apparent_frequency_hz : array_like or None
        The light's flicker frequency aliased at the frame rate, Hz.
    threshold, delta : float
        FDI's Weber threshold and MMP's tolerance.
    saturation_level : float, array_like or None
        The level a clipped series reaches (full well), None when not known.
    x_ref_off_not_dark : bool, array_like or None
        Whether X_ref,off is brighter than each series with every light at its lowest level by
        more than the threshold (case (A) of :func:`~flickervideo.metrics.off_level_cases`),
        known only with the light model; None (or None entries): unknown.
    light_steady : bool, array_like or None
        Whether each series' light is steady (its maximum equals its minimum); None: taken from
        ``light_minimum`` and ``light_maximum`` when both are given, else unknown.
    """

    x_ref_off: Any = None
    x_ref_on: Mapping[str, Any] = field(default_factory=dict)
    fps: Any = None
    exposure_ms: Any = None
    light_mean: Any = None
    light_minimum: Any = None
    light_maximum: Any = None
    apparent_frequency_hz: Any = None
    threshold: float = 0.1
    delta: float = 0.1
    saturation_level: Any = None
    x_ref_off_not_dark: Any = None
    light_steady: Any = None


@dataclass(frozen=True)
class Metric:
    """A registered metric: its name, function, documentation, origin and direction.

    ``higher_is`` is ``"better"``, ``"worse"``, None (no direction: left out of comparisons),
    or a mapping of output name to one of those (outputs it does not name: ``"worse"``).
    """

    name: str
    function: MetricFunction = field(repr=False)
    doc: str = ""
    origin: str = "builtin"
    higher_is: Direction = DEFAULT_HIGHER_IS

    def direction(self, output: str) -> str | None:
        """Which way the output ``output`` of this metric points: better, worse or None."""
        if isinstance(self.higher_is, Mapping):
            return self.higher_is.get(output, DEFAULT_HIGHER_IS)
        return self.higher_is

    def oriented(self, higher_is: Direction) -> Metric:
        """The same metric with another direction (a sweep file's override), checked."""
        return replace(self, higher_is=_direction(higher_is, self.name, self.origin))

    def __call__(self, x: npt.ArrayLike, ctx: MetricContext) -> dict[str, npt.NDArray[np.float64]]:
        """The metric's outputs by name, each of shape ``x.shape[1:]``.

        Raises
        ------
        MetricError
            Naming the metric, when it raises or returns something of the wrong shape.
        """
        arr = np.asarray(x, dtype=np.float64)
        want = arr.shape[1:]
        try:
            out = self.function(arr, ctx)
        except MetricError:
            raise
        except Exception as exc:
            raise MetricError(
                f"metric {self.name!r} ({self.origin}) failed: {type(exc).__name__}: {exc}"
            ) from exc
        values = dict(out) if isinstance(out, Mapping) else {self.name: out}
        result = {}
        for key, value in values.items():
            try:
                v = np.asarray(value)
                if v.dtype.kind not in "biuf":
                    raise TypeError(f"values of type {v.dtype}")
                v = np.broadcast_to(v, want) if v.ndim == 0 else v
            except (TypeError, ValueError) as exc:
                raise MetricError(
                    f"metric {self.name!r} ({self.origin}) returned {key!r} that is not numeric "
                    f"({exc})"
                ) from None
            if v.shape != want:
                raise MetricError(
                    f"metric {self.name!r} ({self.origin}) returned {key!r} of shape {v.shape}; "
                    f"it must return one value per series, shape {want} (the series' shape "
                    f"{arr.shape} without the frames axis)"
                )
            result[str(key)] = v
        return result


#: Metrics by name: the built-ins (:mod:`~flickervideo.metrics.builtin`) and those registered.
METRICS: dict[str, Metric] = {}
_ENTRY_POINTS_LOADED = False


def register_metric(
    name: str | None = None,
    *,
    doc: str | None = None,
    origin: str = "builtin",
    higher_is: Any = _UNSTATED,
) -> Callable[[MetricFunction], MetricFunction]:
    """Register ``fn(x, ctx)`` as a metric (a decorator); the name defaults to the function's.

    Parameters
    ----------
    name : str, optional
        The metric's name (and its output's, when it returns one value).
    doc : str, optional
        One line; default the function's docstring's first line.
    origin : str
        Where it comes from, for messages.
    higher_is : {"better", "worse"}, None or mapping, optional
        Which way it points (see the module's docstring); default the function's attribute
        ``higher_is``, else :data:`DEFAULT_HIGHER_IS`.

    Raises
    ------
    MetricError
        For a direction that is none of those.
    """

    def add(fn: MetricFunction) -> MetricFunction:
        key = name or fn.__name__
        stated = _stated(fn) if higher_is is _UNSTATED else higher_is
        first = doc or (fn.__doc__ or "").strip().split("\n")[0]
        METRICS[key] = Metric(key, fn, first, origin, _direction(stated, key, origin))
        return fn

    return add


def _stated(fn: Any) -> Any:
    """The direction a function states by its attribute ``higher_is``, else the default."""
    return getattr(fn, "higher_is", DEFAULT_HIGHER_IS)


def _direction(value: Any, name: str, origin: str) -> Direction:
    """``value`` checked as a direction of the metric ``name``."""
    if value is None or (isinstance(value, str) and value in HIGHER_IS):
        return value
    if isinstance(value, Mapping) and all(
        isinstance(k, str) and (v is None or (isinstance(v, str) and v in HIGHER_IS))
        for k, v in value.items()
    ):
        return dict(value)
    raise MetricError(
        f"metric {name!r} ({origin}): higher_is {value!r} is invalid, it must be one of "
        f"('better', 'worse'), None (no direction), or a mapping of output name to one of them"
    )


def _entry_points() -> None:
    """Register the metrics of installed packages (once)."""
    global _ENTRY_POINTS_LOADED
    if _ENTRY_POINTS_LOADED:
        return
    _ENTRY_POINTS_LOADED = True
    for ep in metadata.entry_points(group=ENTRY_POINT_GROUP):
        if ep.name in METRICS:
            continue
        try:
            fn = ep.load()
        except Exception as exc:
            raise MetricError(
                f"metric {ep.name!r} (entry point {ep.value!r} of {ENTRY_POINT_GROUP}) cannot be "
                f"imported: {type(exc).__name__}: {exc}"
            ) from None
        origin = f"entry point {ep.value}"
        METRICS[ep.name] = Metric(ep.name, fn, (fn.__doc__ or "").strip().split("\n")[0],
                                  origin, _direction(_stated(fn), ep.name, origin))  # fmt: skip


class _SourceOnly(importlib.machinery.SourceFileLoader):
    """A plug-in file's loader that compiles its source every time and caches no bytecode.

    Python's cached bytecode is trusted when the source's size and mtime (in seconds) match, so
    a plug-in edited within a second to the same size ran its old code; and a user's folder
    should not gain a ``__pycache__`` because a metric was read from it.
    """

    def get_code(self, fullname: str) -> Any:
        return compile(self.get_data(self.path), self.path, "exec", dont_inherit=True)


def _import(module: str) -> Any:
    """A module by name, or from a ``.py`` file path."""
    if module.endswith(".py") or "/" in module or "\\" in module:
        path = Path(module).resolve()
        if not path.is_file():
            raise FileNotFoundError(f"no such file {path}")
        name = f"_flickervideo_metric_{abs(hash(str(path)))}"
        spec = importlib.util.spec_from_file_location(
            name, path, loader=_SourceOnly(name, str(path))
        )
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        return mod
    if os.getcwd() not in sys.path and "" not in sys.path:  # a console script's: no cwd
        sys.path.append(os.getcwd())  # a module beside the user's files imports, as with -m
    return importlib.import_module(module)


def get_metric(spec: str) -> Metric:
    """The metric a name or a ``MODULE:FUNCTION`` string stands for.

    Parameters
    ----------
    spec : str
        A registered name (built-in or entry point), or ``module:function`` /
        ``path/to/file.py:function``.

    Raises
    ------
    MetricError
        For an unknown name (listing the known ones), a module that cannot be imported, a
        missing or non-callable function.
    """
    if not isinstance(spec, str) or not spec:
        raise MetricError(f"a metric must be a name or MODULE:FUNCTION, got {spec!r}")
    if ":" not in spec:
        _entry_points()
        if spec not in METRICS:
            raise MetricError(str(one_of("metric", spec, METRICS, more="or MODULE:FUNCTION")))
        return METRICS[spec]
    module, _, func = spec.rpartition(":")
    try:
        mod = _import(module)
    except Exception as exc:
        raise MetricError(
            f"metric {spec!r}: module {module!r} cannot be imported: {type(exc).__name__}: {exc}"
        ) from None
    fn = getattr(mod, func, None)
    if not callable(fn):
        raise MetricError(f"metric {spec!r}: module {module!r} has no function {func!r}")
    doc = (fn.__doc__ or "").strip().split("\n")[0]
    return Metric(func, fn, doc, spec, _direction(_stated(fn), func, spec))


def metric_names() -> tuple[str, ...]:
    """The names of the registered metrics (built-ins and installed plug-ins)."""
    _entry_points()
    return tuple(METRICS)


def evaluate_metrics(
    metrics: Sequence[Metric], x: npt.ArrayLike, ctx: MetricContext
) -> dict[str, npt.NDArray[np.float64]]:
    """Every metric's outputs on ``x``, by output name (in the metrics' order).

    Raises
    ------
    MetricError
        When a metric fails or two metrics give an output of the same name.
    """
    out: dict[str, npt.NDArray[np.float64]] = {}
    owner: dict[str, str] = {}
    for m in metrics:
        for key, value in m(x, ctx).items():
            if key in out:
                raise MetricError(
                    f"metric {m.name!r} gives an output {key!r}, as metric {owner[key]!r} does; "
                    "rename one"
                )
            out[key] = value
            owner[key] = m.name
    return out
