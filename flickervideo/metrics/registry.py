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
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import one_of
from ..errors import ParameterError

__all__ = [
    "ENTRY_POINT_GROUP",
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


@dataclass(frozen=True)
class Metric:
    """A registered metric: its name, function, documentation and where it came from."""

    name: str
    function: MetricFunction = field(repr=False)
    doc: str = ""
    origin: str = "builtin"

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
    name: str | None = None, *, doc: str | None = None, origin: str = "builtin"
) -> Callable[[MetricFunction], MetricFunction]:
    """Register ``fn(x, ctx)`` as a metric (a decorator); the name defaults to the function's."""

    def add(fn: MetricFunction) -> MetricFunction:
        key = name or fn.__name__
        METRICS[key] = Metric(key, fn, doc or (fn.__doc__ or "").strip().split("\n")[0], origin)
        return fn

    return add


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
        METRICS[ep.name] = Metric(ep.name, fn, (fn.__doc__ or "").strip().split("\n")[0],
                                  f"entry point {ep.value}")  # fmt: skip


def _import(module: str) -> Any:
    """A module by name, or from a ``.py`` file path."""
    if module.endswith(".py") or "/" in module or "\\" in module:
        path = Path(module).resolve()
        if not path.is_file():
            raise FileNotFoundError(f"no such file {path}")
        name = f"_flickervideo_metric_{abs(hash(str(path)))}"
        spec = importlib.util.spec_from_file_location(name, path)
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
    return Metric(func, fn, (fn.__doc__ or "").strip().split("\n")[0], spec)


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
