"""Load a sweep file: YAML with the line of every key, validated like a scene file.

Exports :func:`load_sweep`, :func:`sweep_from_dict`, :func:`sweep_schema`, :func:`shipped_sweep`,
:func:`absolute_metric`, :func:`is_sweep_file` and :data:`SHIPPED`. Errors are one line,
``lfm_map.yaml:7: axes.light.frequency_hz: ...``: the declaration's (types, bounds, unknown
keys), then the space's (paths that name no parameter, values of the wrong kind), then the
metrics' (names and plug-ins that cannot be imported).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ..campaign.load import absolute_metric
from ..config.fields import safe_name
from ..config.keys import parse_key
from ..config.messages import validation_message
from ..config.schema import file_schema
from ..config.yaml import Where, check_document, read_yaml
from ..errors import FlickerVideoError, InputError, ParameterError, SceneError
from ..light.tabulated import read_samples
from ..scene.shipped import given_or_shipped, shipped_in
from ..scene.sources import SCHEMA_DEFS
from .engine import SweepPlan, plan_sweep
from .space import AxisError
from .spec import MetricEntry, SweepFile, metric_spec

__all__ = [
    "SHIPPED",
    "absolute_metric",
    "is_sweep_file",
    "load_sweep",
    "shipped_sweep",
    "sweep_from_dict",
    "sweep_schema",
]

#: The folder of the sweep files shipped with the package.
SHIPPED = Path(str(resources.files("flickervideo") / "sweeps"))


def shipped_sweep(name: str) -> Path:
    """The shipped sweep file of that name (``p2020`` or ``p2020.yaml``)."""
    return shipped_in(SHIPPED, name)


def load_sweep(path: str | os.PathLike[str], *, extra_metrics: Sequence[str] = ()) -> SweepPlan:
    """Read and check a sweep file; return its plan (the file resolved, its space, metrics).

    A path that is not a file but names a shipped sweep (``p2020``) loads that one.
    ``extra_metrics`` are added to the file's ``metrics`` (``--metric``).
    """
    p = given_or_shipped(path, SHIPPED)
    data, where = read_yaml(p, what="sweep")
    if not isinstance(data, dict):
        raise SceneError(f"{p}: a sweep file must be a mapping, got {type(data).__name__}")
    plan = _plan(data, where, default_name=safe_name(p.stem, fallback="sweep"), base=p.parent)
    if not extra_metrics:
        return plan
    extra = [absolute_metric(m, Path.cwd()) for m in extra_metrics]
    named = {metric_spec(m)[0] for m in plan.sweep.metrics}
    metrics = [*plan.sweep.metrics, *(m for m in extra if m not in named)]
    try:
        return plan_sweep(plan.sweep.model_copy(update={"metrics": metrics}))
    except ParameterError as exc:
        raise ParameterError(f"--metric: {exc.detail}") from None


def sweep_from_dict(
    data: dict[str, Any], *, name: str = "sweep", base: str | os.PathLike[str] | None = None
) -> SweepPlan:
    """Check a sweep given as plain data (the parsed YAML); ``base``: the folder of csv paths.

    ``name`` is the sweep's name when ``data`` gives none (made a valid name: letters, digits and
    ``._-``).
    """
    where = Where(None, data, what="sweep")
    check_document(data, where)
    return _plan(data, where, default_name=safe_name(name, fallback="sweep"), base=base)


def _plan(
    data: Any, where: Where, *, default_name: str, base: str | os.PathLike[str] | None = None
) -> SweepPlan:
    try:
        sweep = SweepFile.model_validate(data)
    except ValidationError as exc:
        raise validation_message(exc, where) from None
    if sweep.name is None:
        sweep = sweep.model_copy(update={"name": default_name})
    metrics = [_absolute_item(m, Path(base or ".")) for m in sweep.metrics]
    if metrics != sweep.metrics:
        sweep = sweep.model_copy(update={"metrics": metrics})
    light = sweep.light.model_dump(exclude_none=True)
    if _has_csv(light):  # the samples go into the resolved file: workers need no csv
        try:
            inlined = _inline_csv(light, Path(base or "."))
        except (ParameterError, InputError) as exc:
            at = ["light", *(parse_key(exc.param) if exc.param else [])]
            raise where.error(at, exc.detail or str(exc)) from None
        sweep = SweepFile.model_validate(sweep.model_dump() | {"light": inlined})
    try:
        return plan_sweep(sweep)
    except AxisError as exc:
        raise where.error(list(exc.where), exc.detail) from None
    except ParameterError as exc:
        if exc.param is None:
            raise where.error([], str(exc)) from None
        raise where.error(parse_key(exc.param), exc.detail) from None


def is_sweep_file(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a readable sweep file: a mapping with ``axes`` or ``sample``.

    Read as :func:`load_sweep` reads it (a regular file of at most 16 MiB, limits on nesting
    and aliases), so that asking never blocks on a FIFO nor fails on a hostile file: such a
    file is not a sweep, and the scene loader then says what is wrong with it.
    """
    try:
        data, _ = read_yaml(Path(path), what="sweep")
    except FlickerVideoError:
        return False
    return isinstance(data, dict) and ("axes" in data or "sample" in data)


def _absolute_item(item: str | MetricEntry, base: Path) -> str | MetricEntry:
    """A ``metrics:`` item with its plug-in's path made absolute (:func:`absolute_metric`)."""
    if isinstance(item, str):
        return absolute_metric(item, base)
    return item.model_copy(update={"metric": absolute_metric(item.metric, base)})


def _has_csv(spec: Any) -> bool:
    if isinstance(spec, dict):
        return "csv" in spec or any(_has_csv(v) for v in spec.values())
    return isinstance(spec, list) and any(_has_csv(v) for v in spec)


def _inline_csv(spec: Any, base: Path) -> Any:
    """A light's plain data with every ``csv`` replaced by its ``time_s`` and ``level``."""
    if isinstance(spec, list):
        return [_inline_csv(v, base) for v in spec]
    if not isinstance(spec, dict):
        return spec
    out = {k: _inline_csv(v, base) for k, v in spec.items() if k != "csv"}
    if "csv" in spec:
        try:
            out["time_s"], out["level"] = (list(v) for v in read_samples(base / spec["csv"]))
        except (ParameterError, InputError) as exc:
            raise exc.within("csv") from None
    return out


def sweep_schema() -> dict[str, Any]:
    """The sweep-file schema as a JSON Schema (draft 2020-12)."""
    return file_schema(
        SweepFile,
        title="flickervideo sweep",
        description="A sweep file: a light, a camera, a pixel, the configurations and metrics.",
        id_="https://flickervideo.example/sweep.schema.json",
        shared=SCHEMA_DEFS,
    )
