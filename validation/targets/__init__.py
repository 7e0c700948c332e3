"""The simulator's side of each target, beside :data:`catchplan.targets.TARGETS`.

``catchplan validate``, ``sweep``, the replay of logs and the success maps read
:data:`SIM_TARGETS` (each entry a :class:`.simtarget.SimTarget`); none of them names a
target. Each registered target's simulator side is the ``SIM_TARGET`` of the module
``catchplan.validation.<name>``, found here by that name: a new target writes that
module and registers itself in :data:`catchplan.targets.TARGETS`, nothing else.
"""

from __future__ import annotations

import importlib

from catchplan.registry import Registry
from catchplan.targets import TARGETS

from .base import SimTarget

SIM_TARGETS: Registry[SimTarget] = Registry("target")
for _t in TARGETS:
    SIM_TARGETS.register(importlib.import_module(f"{__package__}.{_t.name}").SIM_TARGET)
del _t
