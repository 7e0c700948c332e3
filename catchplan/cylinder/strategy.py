r"""The cylinder strategy in numbers: the strike that turns it into the grasp in time.

:math:`\omega_{needed} = |\theta| / t_{reach}` (:func:`.reach.time_in_reach`); the model
in charge gives the tip speed and impulse of that strike (:meth:`~.models.CylinderImpactModel.turn`),
and every registered model's omega for that same strike is reported beside it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

from ..params import Params
from .contact import effective_mass, level_tips
from .geometry import Geometry, check_theta, geometry
from .models import CYLINDER_MODELS, DEFAULT_CYLINDER_MODEL
from .reach import tip_speed_max


#: F2's first touch after F1's [s] at which :attr:`Plan.omega_apart` takes the planned
#: strike: far below any hand's timing (converged Bullet's strikes came 4-20 us apart),
#: and two impacts all the same.
APART = 1.0e-6


@dataclass(frozen=True)
class Plan:
    r"""The planned strike at one :math:`|\theta|`, and what every model says of it.

    The models' numbers are computed when first asked: a controller needs only the strike.

    Parameters
    ----------
    theta : float
        :math:`|\theta|` [rad].
    geometry : Geometry
        The contacts at theta.
    model : str
        The cylinder model that planned it.
    omega_needed : float
        :math:`\theta / t_{reach}` [rad/s].
    impulse_needed : float
        The impulse per finger that gives it [N s].
    tip_speed_needed : float
        The tip speed that gives it [m/s]; inf where no speed does.
    tip_speed_max : float
        The finger's top tip speed [m/s].
    effective_mass : float
        :func:`~catchplan.cylinder.effective_mass` at theta [kg].
    time_in_reach : float
        :func:`~catchplan.cylinder.time_in_reach` [s].
    params : Params
        The parameter set it was planned with.
    """

    theta: float
    geometry: Geometry
    model: str
    omega_needed: float
    impulse_needed: float
    tip_speed_needed: float
    tip_speed_max: float
    effective_mass: float
    time_in_reach: float
    params: Params = field(repr=False, compare=False)

    @property
    def feasible(self) -> bool:
        """Whether the strike is possible (bool): both contacts on the cylinder and the needed tip
        speed within the finger's.
        """
        return (self.geometry.on_cylinder and math.isfinite(self.tip_speed_needed)
                and self.tip_speed_needed <= self.tip_speed_max)

    @property
    def _speed(self) -> float:
        """The tip speed every model's omega is evaluated at (the top one where no speed
        turns the cylinder in time)."""
        v = self.tip_speed_needed
        return v if math.isfinite(v) else self.tip_speed_max

    def omega_at(self, model: str) -> float:
        """A model's omega for the planned strike.

        Parameters
        ----------
        model : str
            A registered cylinder model.

        Returns
        -------
        float
            Omega [rad/s] at the planned tip speed (the top one where none turns the cylinder
            in time).
        """
        return CYLINDER_MODELS.get(model).strike(self.theta, self.params, self._speed).omega

    @functools.cached_property
    def omega_top(self) -> float:
        """The plan's model's omega [rad/s] for the strike at the finger's top tip speed:
        what a strike can give where the needed speed is beyond it (``feasible`` False),
        and what a strategy that strikes there at full speed plans with."""
        return CYLINDER_MODELS.get(self.model).strike(self.theta, self.params,
                                                      self.tip_speed_max).omega

    @functools.cached_property
    def omega_at_plan(self) -> dict[str, float]:
        """Every registered model's omega [rad/s] for the planned strike."""
        return {name: self.omega_at(name) for name in CYLINDER_MODELS.names()}

    @functools.cached_property
    def omega_apart(self) -> float:
        """The plan's model's omega [rad/s] for the planned strike with F2's first touch
        :data:`APART` after F1's (F1 first or F2 first give the same).

        A rigid strike at two contacts is not continuous in the stagger at 0: two impacts
        any instant apart are not one simultaneous impact. For ``cascade`` this is
        13-17 % below :attr:`omega_at_plan` at 10-20 deg, 6-8 % at 30-40 deg, 3 % above
        at 50 deg; the strikes of converged Bullet, 4-20 us apart, follow it
        (docs/engines.md). A model whose contacts start together gives its own omega.
        """
        w = CYLINDER_MODELS.get(self.model).strike_with(
            self.theta, self.params, *level_tips(self._speed), self.params.drop.speed,
            stagger=APART).omega
        return w + 0.0  # no -0.0 at theta 0

    @functools.cached_property
    def omega_per_impulse(self) -> dict[str, float]:
        """Every registered model's omega per mean impulse [rad/s per N s] at the top tip
        speed."""
        return {name: m.omega_per_impulse(self.theta, self.params)
                for name, m in CYLINDER_MODELS.items()}

    @property
    def time_to_align(self) -> float:
        r"""The time the plan's own omega takes to turn the cylinder to the grasp, :math:`\theta /
        \omega` [s] (float; inf where it does not turn it).
        """
        w = self.omega_at(self.model)
        return self.theta / w if w > 0 else (0.0 if self.theta == 0 else math.inf)


def plan(theta: float, p: Params, model: str = DEFAULT_CYLINDER_MODEL) -> Plan:
    r"""The strike that turns the cylinder from theta to the grasp while it is in reach.

    The needed spin is :math:`\omega = \theta / t_{reach}`, :math:`t_{reach}` the time the
    falling cylinder spends within the fingers' reach (:func:`.reach.time_in_reach`); the
    model's :meth:`~.models.CylinderImpactModel.turn` gives the impulse and the tip speed
    that produce it (eq 14, 15).

    Parameters
    ----------
    theta : float
        The axis angle in the horizontal plane [rad], :math:`|\theta| < \pi/2`; negative
        angles are the mirror image.
    p : Params
        The parameter set (``cylinder.*``, ``finger.*``, ``hand.finger_interval``).
    model : str
        A registered cylinder impact model (:data:`catchplan.cylinder.CYLINDER_MODELS`).

    Returns
    -------
    Plan
        The geometry, the needed omega [rad/s], the impulse per finger [N s], the tip speed
        [m/s] and whether it is within the finger's (``feasible``); every model's omega for
        that same strike when asked (:meth:`Plan.omega_at`).
    """
    th = abs(check_theta(theta))
    m = CYLINDER_MODELS.get(model)
    geo = geometry(th, p)
    turn = m.turn(th, p)
    return Plan(th, geo, model, th / turn.time_in_reach, turn.impulse, turn.speed,
                tip_speed_max(p), effective_mass(th, p), turn.time_in_reach, p)


def turn_and_carry(theta: float, p: Params, omega: float, v: float, D: float | None = None,
                   g=(0.0, 0.0)) -> tuple[float, float]:
    r"""eq 15c: F1's and F2's impulses that give a wanted spin and a wanted speed of G.

    Eq 14 solved the other way (:func:`catchplan.derive.cylinder.turn_and_carry`):

    .. math:: P_1 = \frac{I\omega^*/\cos\theta + b M v^*}{a + b},\quad
              P_2 = \frac{I\omega^*/\cos\theta - a M v^*}{a + b},

    with I the transverse inertia and a, b the arms of eq 14 for G at ``g``
    (:func:`~catchplan.cylinder.geometry`). At :math:`v^* = 0` both are eq 15's P: the
    paired strike turns the cylinder about G wherever G lies, and leaves G where it was.

    Parameters
    ----------
    theta : float
        The axis angle [rad] (the cylinder frame's; mirrored for theta < 0).
    p : Params
        The parameter set (``cylinder.*``, ``finger.tip_radius``, ``hand.finger_interval``).
    omega : float
        The wanted spin toward the grasp [rad/s].
    v : float
        The wanted speed of G along y (F1's push) [m/s].
    D : float, optional
        The distance between F1's and F2's lines [m] (default ``hand.finger_interval``).
    g : tuple of float, shape (2,)
        G's offset (x, y) from the catch centre, cylinder frame [m].

    Returns
    -------
    P1, P2 : float
        The impulses [N s]; one is negative where no pair of pushes gives ``v`` with
        ``omega`` (a finger only pushes: :func:`carry_limits`).
    """
    k, a, b, M = _eq14_terms(theta, p, omega, D, g)
    return (k + b * M * v) / (a + b), (k - a * M * v) / (a + b)


def carry_limits(theta: float, p: Params, omega: float, D: float | None = None,
                 g=(0.0, 0.0)) -> tuple[float, float]:
    r"""The speeds of G a strike that gives ``omega`` can give with both fingers pushing.

    Parameters
    ----------
    theta : float
        The axis angle [rad].
    p : Params
        The parameter set.
    omega : float
        The spin [rad/s], >= 0.
    D : float, optional
        The distance between F1's and F2's lines [m].
    g : tuple of float, shape (2,)
        G's offset (x, y) from the catch centre, cylinder frame [m].

    Returns
    -------
    lowest, highest : float
        :math:`-I\omega/(b M\cos\theta)` and :math:`I\omega/(a M\cos\theta)` [m/s]: P1 = 0
        and P2 = 0 of :func:`turn_and_carry`.
    """
    k, a, b, M = _eq14_terms(theta, p, omega, D, g)
    return -k / (b * M), k / (a * M)


def _eq14_terms(theta: float, p: Params, omega: float, D: float | None,
                g) -> tuple[float, float, float, float]:
    r"""Eq 14's terms for a spin ``omega``: :math:`I\omega/\cos\theta`, the arms a and b
    for G at ``g``, and the mass M."""
    th = abs(check_theta(theta))
    c = p.cylinder
    geo = geometry(th, p, D, g)
    return c.inertia * omega / math.cos(th), geo.a, geo.b, c.mass
