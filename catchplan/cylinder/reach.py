"""How long the falling cylinder stays in the hand's reach, and how fast a tip can strike."""

from __future__ import annotations

import math

from ..kinematics import bent_radius
from ..params import Params


def tip_speed_max(p: Params) -> float:
    r"""The top fingertip speed: the root joint at ``finger.speed`` with q2 = 90 deg.

    Parameters
    ----------
    p : Params
        The parameter set (``finger.speed``, ``finger.l1``, ``finger.l2``).

    Returns
    -------
    float
        :math:`\dot q_{max} \sqrt{l_1^2 + l_2^2}` [m/s].
    """
    f = p.finger
    return f.speed * bent_radius(f.l1, f.l2)


def time_in_reach(p: Params, dv_up: float = 0.0) -> float:
    r"""How long the falling cylinder stays in the hand's reach.

    It is the time to fall one finger length (l1 + l2) past the strike height.

    Parameters
    ----------
    p : Params
        The parameter set (``drop.speed``, ``finger.l1``, ``finger.l2``).
    dv_up : float
        The upward velocity the strikes' vertical friction gives the cylinder [m/s].

    Returns
    -------
    float
        :math:`(l_1 + l_2) / (V - \Delta v_{up})` [s]; inf if the cylinder stops.
    """
    speed = p.drop.speed - dv_up
    return (p.finger.l1 + p.finger.l2) / speed if speed > 1e-9 else math.inf
