"""The swept values checked against the models before any work starts.

Exports :func:`check_values`. A grid's light values are checked all at
once (one batched light of the axis' values); a sample's ranges by their ends; camera and pixel
values (their ends, and every name) by validating the sweep file with the value put in. A value
that only fails in combination with another axis (a linear edge too wide for a duty cycle) is
reported when its batch is evaluated, with the first configuration id of that batch.
:func:`~flickervideo.campaign.space.probe_values` picks the values of an axis checked one by
one.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import numpy.typing as npt
from pydantic import ValidationError

from .._checks import show
from ..campaign.space import AxisError, Space, probe_values
from ..config.keys import set_key
from ..config.messages import validation_message
from ..config.yaml import Where
from ..errors import FlickerVideoError, ParameterError
from ..light.batch import BatchRefused
from ..light.registry import from_dict
from .spec import SweepFile

__all__ = ["check_values"]


def check_values(sweep: SweepFile, space: Space) -> None:
    """Raise :class:`AxisError` at the first axis (or range) holding a value a model refuses."""
    data = sweep.model_dump()
    data["light"] = sweep.light.model_dump(exclude_none=True)
    for j, path in enumerate(space.paths):
        if space.kind == "grid":
            where: tuple[str, ...] = ("axes", path)
            values = space.axes[j]
        else:
            where = ("sample", "ranges", path)
            values = np.asarray(space.ranges[j][:2], dtype=np.float64)
        if path.startswith("light."):
            _check_light(data["light"], path, values, where, batch=space.kind == "grid")
        else:
            _check_file(data, path, values, where)


def _check_light(
    light: dict[str, Any], path: str, values: npt.NDArray[Any], where: tuple[str, ...], *,
    batch: bool,
) -> None:  # fmt: skip
    if batch and values.dtype != object:
        wrapper = {"light": copy.deepcopy(light)}
        set_key(wrapper, path, values)
        try:
            from_dict(wrapper["light"])
            return
        except BatchRefused:
            pass  # a kind that takes single numbers: value by value below
        except FlickerVideoError as exc:
            raise AxisError(where, str(exc)) from None
    for v in probe_values(values):
        wrapper = {"light": copy.deepcopy(light)}
        set_key(wrapper, path, v)
        try:
            from_dict(wrapper["light"])
        except FlickerVideoError as exc:
            raise AxisError(where, f"{show(v)}: {exc}") from None


def _check_file(
    data: dict[str, Any], path: str, values: npt.NDArray[Any], where: tuple[str, ...]
) -> None:
    for v in probe_values(values):
        trial = copy.deepcopy(data)
        set_key(trial, path, v)
        try:
            SweepFile.model_validate(trial)
        except ValidationError as exc:
            err = validation_message(exc, Where(None, trial))
            param, said = getattr(err, "param", None), getattr(err, "detail", None) or str(err)
            if param == path:  # the message names the value: "must be > 0, got -1.0"
                raise AxisError(where, said) from None
            raise AxisError(where, f"{show(v)}: {param}: {said}") from None
        except ParameterError as exc:
            raise AxisError(where, f"{show(v)}: {exc}") from None
