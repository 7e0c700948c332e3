r"""Cylinder impact models (paper sec. IV-A, eq 14-15): the contract, the registry, four models.

F1 and F2 strike the cylinder from opposite sides; the couple turns its axis toward the
grasp orientation :math:`\theta = 0` (:mod:`.geometry` has the frame). A model is a
:class:`CylinderImpactModel`; register another with ``CYLINDER_MODELS.register(...)`` and
the table's columns, ``validate``'s records ("every model's omega") and the plots take it.

* ``paper``, ``push``, ``normal`` -- omega from given impulses P1, P2 under the three forms
  derived in :mod:`catchplan.derive.cylinder` (:class:`ImpulseModel`, generated code): eq
  14-15 as printed (arm a cos theta), the push at the true contact point (arm
  D/2 + r sin theta), frictionless along the normal (arm a). The impulse of a tip speed is
  that of a frictionless strike, P = (1 + e) m_eff v cos theta;
* ``coulomb`` -- both contacts solved together with friction (:mod:`.contact`).
* ``chain`` -- ``coulomb`` with each striker's own 3 x 3 mobility at its contact.
* ``staggered`` -- ``coulomb`` with the strikes in their measured order: two impacts where
  they are apart (:class:`StaggeredModel`).
* ``cascade`` -- the strikes in their order and every contact that closes again, the
  contacts' elevations moving as the cylinder falls past the tips (:class:`CascadeModel`,
  :mod:`.cascade`).

Omega is :math:`-\dot\theta` [rad/s], positive toward the grasp for :math:`\theta > 0`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from .._generated import cylinder as _g
from ..params import Params
from ..registry import Registry
from .contact import (Strike, contact_solve, effective_mass, finger_inverse_mass, push_strike,
                      sequential_solve)
from .cascade import cascade_solve
from .geometry import check_theta
from .strike import striker_mobility
from .reach import time_in_reach, tip_speed_max


@dataclass(frozen=True)
class Turn:
    """The strike that turns the cylinder from theta to 0 while it is in reach.

    Parameters
    ----------
    speed : float
        The horizontal tip speed [m/s]; inf where no speed does it.
    impulse : float
        The mean :math:`|J|` per finger [N s].
    time_in_reach : float
        The time the cylinder stays in reach [s].
    """

    speed: float  # horizontal tip speed [m/s]; inf where no speed does it
    impulse: float  # mean |J| per finger [N s]
    time_in_reach: float  # [s]


@runtime_checkable
class CylinderImpactModel(Protocol):
    """What a cylinder impact model provides.

    Angles [rad] (either sign: the strategy is mirrored for theta < 0), speeds [m/s], the
    cylinder frame of docs/design.md. A model is any object with these members; register it
    in :data:`CYLINDER_MODELS`.
    """

    @property
    def name(self) -> str:
        """The model's registered name (str), e.g. ``"cascade"``."""

    @property
    def description(self) -> str:
        """One line on what the model assumes (str), as ``catchplan models`` lists it."""

    @property
    def uses_friction(self) -> bool:
        """Whether omega per impulse depends on ``cylinder.mu`` (bool; plots draw a curve per mu)."""
        ...

    def strike(self, theta: float, p: Params, speed: float, fall: float | None = None,
               D: float | None = None) -> Strike:
        """Both tips pushing horizontally at ``speed``, F1 +y and F2 -y.

        Parameters
        ----------
        theta : float
            The axis angle [rad] (either sign: the strategy is mirrored for theta < 0).
        p : Params
            The parameter set.
        speed : float
            The tips' speed [m/s].
        fall : float, optional
            The cylinder's falling speed [m/s] (default ``drop.speed``).
        D : float, optional
            The distance between the fingers' lines [m] (default ``hand.finger_interval``).

        Returns
        -------
        Strike
            Omega toward the grasp, the impulses and the centre's velocity change.
        """
        ...

    def strike_with(self, theta: float, p: Params, v1: np.ndarray, v2: np.ndarray,
                    fall: float, elevation: tuple[float, float] = (0.0, 0.0),
                    stagger: float = 0.0) -> Strike:
        """The strike that happened, from the tips' measured velocities.

        Parameters
        ----------
        theta : float
            The axis angle [rad] (either sign: the strategy is mirrored for theta < 0).
        p : Params
            The parameter set.
        v1, v2 : numpy.ndarray
            F1's and F2's tip velocities (x, y, z) [m/s], shape (3,); F1 pushes +y, F2 -y.
        fall : float
            The cylinder's falling speed [m/s].
        elevation : tuple of float
            How far round the axis each contact lies above the horizontal through it [rad]
            (:func:`.contact.contact_solve`; a model in the horizontal plane takes both at 0).
        stagger : float
            F2's first touch minus F1's [s] (NaN: not both touched; a model whose contacts start
            together ignores it).

        Returns
        -------
        Strike
            As :meth:`strike`.
        """
        ...

    def omega_per_impulse(self, theta: float, p: Params, D: float | None = None) -> float:
        """Omega per unit impulse from each finger.

        Parameters
        ----------
        theta : float
            The axis angle [rad] (either sign: the strategy is mirrored for theta < 0).
        p : Params
            The parameter set.
        D : float, optional
            The distance between the fingers' lines [m].

        Returns
        -------
        float
            Omega [rad/s] per N s from each finger.
        """
        ...

    def omega_from_impulse(self, theta: float, p: Params, impulse: float) -> float | None:
        """Omega for a measured impulse per finger.

        Parameters
        ----------
        theta : float
            The axis angle [rad] (either sign: the strategy is mirrored for theta < 0).
        p : Params
            The parameter set.
        impulse : float
            The impulse per finger [N s].

        Returns
        -------
        float or None
            Omega [rad/s]; None where the model's omega does not follow from the impulse alone.
        """
        ...

    def turn(self, theta: float, p: Params) -> Turn:
        """The strike that turns the cylinder to the grasp orientation while it is in reach.

        Parameters
        ----------
        theta : float
            The axis angle [rad] (either sign: the strategy is mirrored for theta < 0).
        p : Params
            The parameter set.

        Returns
        -------
        Turn
            The tip speed, the impulse and the time in reach.
        """
        ...


@dataclass(frozen=True)
class ImpulseModel:
    """Omega from the impulses alone (generated from the derivation, eq 14-15).

    Parameters
    ----------
    name : str
        The registered name (``paper``, ``normal``, ...).
    description : str
        One line on what it assumes.
    function : callable
        The generated ``strike_<name>`` function.
    uses_friction : bool
        Whether omega per impulse depends on ``cylinder.mu``.
    """

    name: str
    description: str
    function: Callable[..., Any]
    uses_friction: bool = False

    def omega_per_impulse(self, theta: float, p: Params, D: float | None = None) -> float:
        """omega [rad/s] for P1 = P2 = 1 N s."""
        th = abs(check_theta(theta))
        c = p.cylinder
        D = p.hand.finger_interval if D is None else D
        out = dict(zip(_g.OUTPUTS[f"strike_{self.name}"],
                       self.function(th, D, c.radius, p.finger.tip_radius, c.length, c.mass,
                                     0.0, 0.0, 1.0, 1.0)))
        return float(out["omega"])

    def strike(self, theta: float, p: Params, speed: float, fall: float | None = None,
               D: float | None = None) -> Strike:
        """Both tips pushing at ``speed`` [m/s]; the impulse is that of a frictionless strike,
        P = (1 + e) m_eff v cos(theta) (``fall`` does not enter these forms)."""
        th = abs(check_theta(theta))
        P = (1 + p.cylinder.e) * effective_mass(th, p, D) * speed * math.cos(th)
        w = self.omega_per_impulse(th, p, D) * P
        return Strike(self.name, w, (P, P), (P, P), np.zeros(3))

    def strike_with(self, theta, p, v1, v2, fall, elevation=(0.0, 0.0),
                    stagger=0.0) -> Strike:
        """The mean of the two push speeds (the vertical parts, the elevations and the
        stagger do not enter: the model is the horizontal plane's, both strikes at once)."""
        return self.strike(theta, p, 0.5 * (float(v1[1]) + float(-v2[1])))

    def omega_from_impulse(self, theta, p, impulse) -> float:
        return self.omega_per_impulse(abs(theta), p) * impulse

    def turn(self, theta, p) -> Turn:
        th = abs(check_theta(theta))
        t_reach = time_in_reach(p)
        k = self.omega_per_impulse(th, p)
        P = (th / t_reach) / k if k > 0 else math.inf
        v = P / ((1 + p.cylinder.e) * effective_mass(th, p) * math.cos(th))
        return Turn(v, P, t_reach)


@dataclass(frozen=True)
class CoulombModel:
    """Both contacts with friction, solved together (:func:`.contact.contact_solve`).

    Parameters
    ----------
    name : str
        The registered name.
    description : str
        One line on what it assumes.
    uses_friction : bool
        True: omega per impulse depends on ``cylinder.mu``.
    """

    name: str
    description: str
    uses_friction: bool = True

    def fingers(self, theta: float, p: Params) -> dict | None:
        """How the fingers yield at their contacts, as :func:`.contact.contact_solve` takes it.

        Parameters
        ----------
        theta : float
            The axis angle [rad] (either sign: the strategy is mirrored for theta < 0).
        p : Params
            The parameter set.

        Returns
        -------
        dict or None
            Keyword arguments of :func:`.contact.contact_solve` (here one scalar
            ``inv_m_finger`` from ``finger.effective_mass``); None: no strike to solve.
        """
        return {"inv_m_finger": finger_inverse_mass(p)}

    def strike(self, theta: float, p: Params, speed: float, fall: float | None = None,
               D: float | None = None) -> Strike:
        fingers = self.fingers(theta, p)
        if fingers is None:
            return _no_strike(self.name)
        fall = p.drop.speed if fall is None else fall
        return push_strike(theta, p, (speed, speed), fall, p.cylinder.mu, p.cylinder.e, D,
                           **fingers)

    def strike_with(self, theta, p, v1, v2, fall, elevation=(0.0, 0.0),
                    stagger=0.0) -> Strike:
        """Both contacts at once, whatever ``stagger``."""
        fingers = self.fingers(theta, p)
        if fingers is None:
            return _no_strike(self.name)
        return contact_solve(abs(theta), p, (v1, v2), (0.0, 0.0, -fall), elevation=elevation,
                             **fingers)

    def omega_per_impulse(self, theta: float, p: Params, D: float | None = None,
                          speed: float | None = None, fall: float | None = None) -> float:
        """Omega per mean impulse for a strike at ``speed``.

        Parameters
        ----------
        theta : float
            The axis angle [rad] (either sign: the strategy is mirrored for theta < 0).
        p : Params
            The parameter set.
        D : float, optional
            The distance between the fingers' lines [m].
        speed : float, optional
            The tips' speed [m/s] (default the finger's top tip speed).
        fall : float, optional
            The cylinder's falling speed [m/s] (default ``drop.speed``).

        Returns
        -------
        float
            Omega / :math:`|J|` [rad/s per N s].
        """
        speed = tip_speed_max(p) if speed is None else speed
        return self.strike(theta, p, speed, fall, D).omega_per_impulse

    def omega_from_impulse(self, theta, p, impulse) -> None:
        return None  # the friction impulses depend on the slip, not on |J| alone

    def turn(self, theta, p) -> Turn:
        """Under friction the strikes slow the fall and lengthen the time in reach, so the
        tip speed solves omega(v) * time_in_reach(v) = ``|theta|`` (Brent on [0, 3 vmax])."""
        th = abs(check_theta(theta))
        if self.fingers(th, p) is None:
            return Turn(math.nan, math.nan, time_in_reach(p))
        vmax = tip_speed_max(p)
        v, s = self._speed_for_turn(th, p, vmax)
        t_reach = time_in_reach(p, float(s.v_G[2]))
        P = 0.5 * sum(s.impulse) if math.isfinite(v) else math.nan
        return Turn(v, P, t_reach)

    def _speed_for_turn(self, th: float, p: Params, vmax: float) -> tuple[float, Strike]:
        """The tip speed that turns the cylinder by ``th`` (inf: none up to 3 ``vmax``) and
        the strike at it (at ``vmax`` where there is none); each speed's strike solved once."""
        from scipy.optimize import brentq

        strikes: dict[float, Strike] = {}

        def strike(speed: float) -> Strike:
            if speed not in strikes:
                strikes[speed] = self.strike(th, p, speed)
            return strikes[speed]

        def turn(speed):
            s = strike(speed)
            return min(s.omega * time_in_reach(p, float(s.v_G[2])), 10.0) - th

        if th <= 0:
            return 0.0, strike(0.0)
        hi = 3.0 * vmax
        if turn(hi) < 0:
            return math.inf, strike(vmax)
        v = brentq(turn, 0.0, hi, xtol=1e-9, rtol=1e-12)  # at rest the tips miss: turn(0) = -th
        return v, strike(v)


@dataclass(frozen=True)
class ChainModel(CoulombModel):
    """``coulomb`` with each striker's own mobility at its contact: W = J_c M^-1 J_c^T of
    its chain (:func:`.strike.striker_mobility`, from ``hand.*``), normal and tangents
    coupled, instead of one scalar ``finger.effective_mass`` in every direction. Where the
    simulated finger cannot reach the strike there is no chain to take it: NaN."""

    #: How the finger yields (:data:`catchplan.finger.DYNAMICS`): each striker's chain.
    finger_dynamics: ClassVar[str] = "chain"

    def fingers(self, theta: float, p: Params) -> dict | None:
        W = striker_mobility(theta, p)
        return {"finger_W": W} if all(np.isfinite(w).all() for w in W) else None


#: The stagger [s] from which :class:`StaggeredModel` takes the strikes as two impacts: two
#: of pybullet's 1/16 ms sub-steps. Closer than that the contacts overlap in time (Bullet
#: resolves a touch over a sub-step or two), and two impacts then come out 22-24 % too
#: low. Chosen on seeds 0-7 of ``experiments/cylinder_stagger.py`` and held on seeds 8-15.
OVERLAP = 1.25e-4


@dataclass(frozen=True)
class StaggeredModel(CoulombModel):
    """``coulomb`` with the strikes in their order: where the first touches are
    ``overlap`` [s] or more apart, the earlier striker's impact alone and then the other's
    on the cylinder as it left the first (:func:`.contact.sequential_solve`); closer, both
    at once as ``coulomb``. A planned strike is simultaneous, so :meth:`strike` and
    :meth:`turn` (the tables, the plans) are ``coulomb``'s; the stagger enters only at the
    strike that happened."""

    overlap: float = OVERLAP

    def strike_with(self, theta, p, v1, v2, fall, elevation=(0.0, 0.0),
                    stagger=0.0) -> Strike:
        if not abs(stagger) >= self.overlap * (1 - 1e-6):  # NaN: not both struck
            return super().strike_with(theta, p, v1, v2, fall, elevation)
        fingers = self.fingers(theta, p)
        if fingers is None:
            return _no_strike(self.name)
        return sequential_solve(abs(theta), p, (v1, v2), 0 if stagger > 0 else 1,
                                (0.0, 0.0, -fall), elevation=elevation, **fingers)


@dataclass(frozen=True)
class CascadeModel(CoulombModel):
    """The strikes in their measured order and every contact that closes again within
    the in-step window, each an exact Coulomb impact at the contact's elevation of the
    moment (:func:`.cascade.cascade_solve`). A planned strike is both at once and level,
    so :meth:`strike` and :meth:`turn` (the tables, the plans) are ``coulomb``'s; the
    sequence enters at the strike that happened."""

    def strike_with(self, theta, p, v1, v2, fall, elevation=(0.0, 0.0),
                    stagger=0.0) -> Strike:
        if not math.isfinite(stagger):  # not both struck
            return super().strike_with(theta, p, v1, v2, fall, elevation)
        fingers = self.fingers(theta, p)
        if fingers is None:
            return _no_strike(self.name)
        return cascade_solve(abs(theta), p, (v1, v2), stagger, fall, elevation, **fingers)


def _no_strike(name: str) -> Strike:
    nan = math.nan
    return Strike(name, nan, (nan, nan), (nan, nan), np.full(3, nan))


CYLINDER_MODELS: Registry[CylinderImpactModel] = Registry("cylinder impact model")
CYLINDER_MODELS.register(CoulombModel(
    "coulomb", "restitution on each normal, Coulomb friction against the 3-D slip, both "
               "contacts solved together with the cylinder's rotation"))
CYLINDER_MODELS.register(ChainModel(
    "chain", "coulomb with each striker's own mobility at its contact (J M^-1 J^T of its "
             "chain, from hand.*) instead of one scalar effective mass"))
CYLINDER_MODELS.register(StaggeredModel(
    "staggered", "coulomb with the strikes in their measured order: two impacts where the "
                 f"first touches are {OVERLAP * 1e3:g} ms or more apart, the cylinder moving "
                 "between them; both at once where closer"))
CYLINDER_MODELS.register(CascadeModel(
    "cascade", "the strikes in their measured order and every contact that closes again, "
               "each a coulomb impact at the contact's elevation of the moment (the "
               "cylinder falling past the round tips between impacts)"))
CYLINDER_MODELS.register(ImpulseModel(
    "paper", "eq 14-15 as printed: push impulse with arm a cos(theta)", _g.strike_paper))
CYLINDER_MODELS.register(ImpulseModel(
    "normal", "frictionless: impulse along the contact normal, arm a", _g.strike_normal))
CYLINDER_MODELS.register(ImpulseModel(
    "push", "push impulse at the true contact point, arm D/2 + r sin(theta)", _g.strike_push))
DEFAULT_CYLINDER_MODEL = "cascade"
