"""The simulator's side of each target, registered by name beside :data:`catchplan.targets.TARGETS`.

``catchplan validate``, ``sweep``, the replay of logs and the success maps read
:data:`SIM_TARGETS` (each entry a :class:`.simtarget.SimTarget`); none of them names a
target. A new target defines its ``SIM_TARGET`` in its own module and is registered here.
"""

from __future__ import annotations

from catchplan.registry import Registry

from . import ball, cylinder
from .simtarget import SimTarget

SIM_TARGETS: Registry[SimTarget] = Registry("target")
SIM_TARGETS.register(ball.SIM_TARGET)
SIM_TARGETS.register(cylinder.SIM_TARGET)
