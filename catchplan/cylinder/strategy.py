r"""The cylinder strategy in numbers: the strike that turns it into the grasp in time.

:math:`\omega_{needed} = |\theta| / t_{reach}` (:func:`.reach.time_in_reach`); the model
in charge gives the tip speed and impulse of that strike (:meth:`~.models.CylinderImpactModel.turn`),
and every registered model's omega for that same strike is reported beside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..params import Params
from .contact import effective_mass
from .geometry import Geometry, check_theta, geometry
from .models import CYLINDER_MODELS, DEFAULT_CYLINDER_MODEL
from .reach import tip_speed_max


@dataclass(frozen=True)
class Plan:
    """The planned strike at one ``|theta|`` and what every model says of it."""

    theta: float
    geometry: Geometry
    model: str
    omega_needed: float
    impulse_needed: float
    tip_speed_needed: float
    tip_speed_max: float
    omega_per_impulse: dict[str, float]
    omega_at_plan: dict[str, float]
    effective_mass: float
    time_in_reach: float

    @property
    def feasible(self) -> bool:
        return (self.geometry.on_cylinder and math.isfinite(self.tip_speed_needed)
                and self.tip_speed_needed <= self.tip_speed_max)

    @property
    def time_to_align(self) -> float:
        w = self.omega_at_plan[self.model]
        return self.theta / w if w > 0 else (0.0 if self.theta == 0 else math.inf)


def plan(theta: float, p: Params, model: str = DEFAULT_CYLINDER_MODEL) -> Plan:
    """The strike that turns the cylinder from theta [rad] to 0 while it is in the hand's
    reach, under ``model``; then every model's omega for that same strike."""
    th = abs(check_theta(theta))
    m = CYLINDER_MODELS.get(model)
    geo = geometry(th, p)
    vmax = tip_speed_max(p)
    meff = effective_mass(th, p)
    turn = m.turn(th, p)
    v = turn.speed
    v_eval = v if math.isfinite(v) else vmax
    per = {name: m_.omega_per_impulse(th, p) for name, m_ in CYLINDER_MODELS.items()}
    at = {name: m_.strike(th, p, v_eval).omega for name, m_ in CYLINDER_MODELS.items()}
    return Plan(th, geo, model, th / turn.time_in_reach, turn.impulse, v, vmax, per, at, meff,
                turn.time_in_reach)
