"""The cylinder target's analytic home (paper sec. IV): geometry, models, strategy.

* :mod:`.geometry` -- the contacts of F1 and F2 (eq 14's a and b), the squeeze angle;
* :mod:`.models` -- the :class:`~.models.CylinderImpactModel` contract and
  :data:`CYLINDER_MODELS` (``coulomb``, ``chain``, ``paper``, ``normal``, ``push``; eq 14-15);
* :mod:`.contact` -- the ``coulomb`` strike, both contacts solved together;
* :mod:`.compliant` -- the ``compliant`` strike, both contacts over their duration with the
  strikers' chains and servos;
* :mod:`.reach` -- time in the hand's reach, top tip speed;
* :mod:`.strategy` -- the strike that turns the cylinder into the grasp (:func:`plan`), and
  the one that also carries G (:func:`turn_and_carry`, eq 15c);
* :mod:`.strike` -- the same strike in the simulated three-fingered hand: roles, catch
  centre, each striker's contact angle;
* :mod:`.table` -- the design table's rows.

The names below are re-exported, so ``from catchplan import cylinder; cylinder.plan(...)``
works.
"""

from .contact import Jammed, Strike, contact_solve, effective_mass, finger_inverse_mass, push_strike
from .geometry import BadAngle, Geometry, check_theta, geometry, squeeze_angle
from .models import (CYLINDER_MODELS, DEFAULT_CYLINDER_MODEL, CoulombModel, CylinderImpactModel,
                     ImpulseModel, Turn)
from .reach import time_in_reach, tip_speed_max
from .strategy import Plan, carry_limits, plan, turn_and_carry
from . import compliant  # noqa: E402,F401  (registers the ``compliant`` model)

__all__ = [
    "CYLINDER_MODELS", "DEFAULT_CYLINDER_MODEL", "BadAngle", "CoulombModel",
    "CylinderImpactModel", "Geometry", "ImpulseModel", "Jammed", "Plan", "Strike", "Turn",
    "check_theta", "contact_solve", "effective_mass", "finger_inverse_mass", "geometry",
    "carry_limits", "plan", "push_strike", "squeeze_angle", "time_in_reach", "tip_speed_max",
    "turn_and_carry",
]
