"""How long the falling cylinder stays in the hand's reach, and how fast a tip can strike."""

from __future__ import annotations

import math

from ..kinematics import bent_radius
from ..params import Params


def tip_speed_max(p: Params) -> float:
    """Top fingertip speed [m/s]: the root joint at ``finger.speed`` with q2 = 90 deg."""
    f = p.finger
    return f.speed * bent_radius(f.l1, f.l2)


def time_in_reach(p: Params, dv_up: float = 0.0) -> float:
    """How long [s] the falling cylinder stays in the hand's reach: the time to fall one
    finger length (l1 + l2) past the strike height, at the drop speed less ``dv_up`` [m/s]
    (the upward velocity the strikes' vertical friction gives it; inf if it stops)."""
    speed = p.drop.speed - dv_up
    return (p.finger.l1 + p.finger.l2) / speed if speed > 1e-9 else math.inf
