"""The targets in the simulator: one class each, registered once in :data:`SIM_TARGETS`.

Each entry is a :class:`.base.SimTarget`, the simulator's side of the target of the same
name in :data:`catchplan.targets.TARGETS` (its axis, its models, its design table).
``catchplan validate``, ``sweep``, ``design``, ``referee``, the replay of logs and the
success maps read the registry; none of them names a target. A new target writes its
module (a :class:`.base.TargetBase` subclass: its trial, episode, judgement, body,
controls and strategy) and registers itself here and in :data:`catchplan.targets.TARGETS`
(``tests/validation/test_toy_target.py`` does so from a test file).
"""

from __future__ import annotations

from catchplan.registry import Registry

from .base import Control, RefereeSpec, SimTarget, StrategySchema, TargetBase
from .ball import BallTarget
from .cylinder import CylinderTarget

SIM_TARGETS: Registry[SimTarget] = Registry("target")
SIM_TARGETS.register(BallTarget())
SIM_TARGETS.register(CylinderTarget())


def sim_target(name: str) -> SimTarget:
    """The simulator's side of a target.

    Parameters
    ----------
    name : str
        A registered target (:data:`SIM_TARGETS`).

    Returns
    -------
    SimTarget
        Its registered object.

    Raises
    ------
    catchplan.registry.UnknownName
        Where there is none, listing them.
    """
    return SIM_TARGETS.get(name)


__all__ = ["SIM_TARGETS", "Control", "RefereeSpec", "SimTarget", "StrategySchema",
           "TargetBase", "sim_target"]
