"""Light-source models with exact time integrals.

Every model gives ``value(t)``, the exact ``integral(t0, t1)`` (numpy broadcasting, float64, no
sampling) and ``mean()``; see :class:`Light`.

- :class:`PWM`: pulse-width modulation with step, linear or RC edges (seed paper, Table 1);
- :class:`RectifiedAC`: full- or half-wave rectified mains with leading/trailing dimming;
- :class:`Constant`, :class:`Tabulated` (a measured waveform), :class:`Sum`, :class:`Scaled`,
  :class:`Schedule` (segments in time), :class:`Blink` (on/off envelope over a carrier);
- :func:`from_dict` builds any of them from plain data;
- :func:`pieces` and :func:`fundamentals` (:mod:`~flickervideo.light.segments`): the stretches
  of a time span over which a light follows one model (a schedule's segments), and their
  fundamentals.

``PWM``, ``RectifiedAC``, ``Constant`` and ``Scaled`` also take arrays for their numeric
parameters: one object is then a batch of lights, evaluated in one set of array operations
(:mod:`~flickervideo.light.batch`); ``Sum`` adds batches, broadcasting.
"""

from .ac import DIMMINGS, RECTIFICATIONS, RectifiedAC
from .base import Light, PeriodicLight
from .combine import Blink, Scaled, Schedule, Sum
from .constant import Constant
from .pwm import EDGES, PWM
from .registry import KINDS, from_dict
from .segments import fundamentals, pieces
from .tabulated import Tabulated

__all__ = [
    "DIMMINGS",
    "EDGES",
    "KINDS",
    "PWM",
    "RECTIFICATIONS",
    "Blink",
    "Constant",
    "Light",
    "PeriodicLight",
    "RectifiedAC",
    "Scaled",
    "Schedule",
    "Sum",
    "Tabulated",
    "from_dict",
    "fundamentals",
    "pieces",
]
