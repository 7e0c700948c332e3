"""Ball impact models (paper sec. III-B): the contract, the registry, the two models.

A ball model is a :class:`BallImpactModel`: a name, a one-line description, whether it
tells sticking from slipping, and two numeric functions with the signature of the
generated code -- arguments :data:`ARGS` (``q1, D, l1, l2, base, tip_radius, R, V,
speed, e, mu, M, k, inv_m``, see :func:`catchplan.ball.model_args`), broadcasting over
arrays:

* ``knock(*args)`` returns the outputs :data:`OUTPUTS` of the knock (the tip, the
  contact angle of eq 10, the velocities, impulses, spin, stick flag and U_alpha of
  eq 12), in that order;
* ``sensitivity(*args)`` returns dU_alpha/dp for the parameters of
  :data:`catchplan._generated.ball_sensitivity.OUTPUTS` (None: not derived for this model).

Register another with ``BALL_MODELS.register(GeneratedBallModel(...))`` (or any object
that satisfies the protocol); ``table --model``, ``validate --model``, ``fit``, the plots
and the validation records read the registry.

* ``paper`` -- eq 7 exactly as printed (:func:`catchplan.derive.ball.eq7`).
* ``coulomb`` -- Newton restitution on the normal, Coulomb friction opposing the slip and
  ending at sticking, the ball free to spin
  (:func:`catchplan.derive.ball.coulomb_branches`).
* ``routh``, ``stronge`` -- the finger's own dynamics (:class:`MobilityBallModel`): W of its
  chain at the contact, the impact solved in impulse space (:mod:`catchplan.impulse`), with
  Newton's or Stronge's restitution.
* ``compliant`` -- the knock over its contact time (:mod:`.compliant`, which registers it).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from .. import finger as _finger
from .. import impulse as _impulse
from .._generated import ball as _gball
from .._generated import ball_sensitivity as _gsens
from .._generated import ball_tip as _gtip
from ..registry import Registry

#: The arguments of the derived (generated) ball functions, in order.
GENERATED_ARGS: tuple[str, ...] = _gball.ARGS["knock_paper"]
#: Names of the numeric arguments of every ball model function, in order: the derived
#: functions', then the simulated hand's (:data:`catchplan.finger.HAND_ARGS`), which the
#: models with the finger's own dynamics read, then the contact's duration, the servo's
#: limit and frequency, and the time constant of a sticking contact's friction (0: it
#: sticks at once; :data:`CONTACT_ARGS`, the ``compliant`` model's).
CONTACT_ARGS: tuple[str, ...] = ("duration", "torque_limit", "servo_hz", "friction_time")
ARGS: tuple[str, ...] = GENERATED_ARGS + _finger.HAND_ARGS + CONTACT_ARGS
#: Names of the outputs of ``knock``, in order.
OUTPUTS: tuple[str, ...] = _gball.OUTPUTS["knock_paper"]
#: The outputs of ``knock`` that do not depend on the impact (``contact_fn``'s).
CONTACT_OUTPUTS: tuple[str, ...] = _gball.OUTPUTS["knock_contact"]
#: Names of the outputs of ``sensitivity``, in order.
SENSITIVITY_OUTPUTS: tuple[str, ...] = _gsens.OUTPUTS["sens_paper"]


@runtime_checkable
class BallImpactModel(Protocol):
    """What a ball impact model provides (see the module docstring).

    A model is any object with these members; register it in :data:`BALL_MODELS`.
    """

    @property
    def name(self) -> str:
        """The model's registered name (str), e.g. ``"routh"``."""

    @property
    def description(self) -> str:
        """One line on what the model assumes (str), as ``catchplan models`` lists it."""

    @property
    def has_stick(self) -> bool:
        """Whether the model tells sticking from slipping (the table's ``stick`` column)."""
        ...

    def knock(self, *args: Any) -> Sequence[Any]:
        """The knock's outputs.

        Parameters
        ----------
        *args : array_like
            The model's arguments in the order of :data:`ARGS` (q1 [rad], D [m], then
            :func:`catchplan.ball.model_args`'s values); they broadcast.

        Returns
        -------
        sequence of numpy.ndarray
            The outputs :data:`OUTPUTS` in order (tip, contact angle of eq 10, velocities,
            impulses, spin, stick flag, U_alpha of eq 12), broadcast over the arguments.
        """
        ...

    def sensitivity(self, *args: Any) -> Sequence[Any] | None:
        """The sensitivity of U_alpha to the parameters.

        Parameters
        ----------
        *args : array_like
            The model's arguments in the order of :data:`ARGS` (q1 [rad], D [m], then
            :func:`catchplan.ball.model_args`'s values); they broadcast.

        Returns
        -------
        sequence of numpy.ndarray or None
            dU_alpha/dp for :data:`SENSITIVITY_OUTPUTS`, in order; None where the model has
            none.
        """
        ...


@runtime_checkable
class TipStateModel(Protocol):
    """A ball model that can meet the finger as it was, not as the design assumes it.

    The tip joint at any angle and turning: the design's q2 = 90 deg at rest is eq 11's;
    the simulated servo holds it there only to a fraction of a degree, and the knock's
    direction feels it (docs/results.md).
    """

    def knock_tip(self, q2: Any, q2_rate: Any, *args: Any) -> Sequence[Any]:
        """The knock with the tip joint at ``q2`` turning at ``q2_rate``.

        Parameters
        ----------
        q2 : array_like
            The tip joint's angle at contact [rad].
        q2_rate : array_like
            Its speed [rad/s].
        *args : array_like
            The model's arguments in the order of :data:`ARGS` (q1 [rad], D [m], then
            :func:`catchplan.ball.model_args`'s values); they broadcast.

        Returns
        -------
        sequence of numpy.ndarray
            The outputs :data:`OUTPUTS`, in order.
        """
        ...


@dataclass(frozen=True)
class GeneratedBallModel:
    """A ball model made of plain functions (the generated ones, or a user's).

    Parameters
    ----------
    name : str
        The registered name.
    description : str
        One line on what it assumes.
    knock_fn : callable
        ``knock_fn(*GENERATED_ARGS)`` returning :data:`OUTPUTS`.
    sensitivity_fn : callable, optional
        ``sensitivity_fn(*GENERATED_ARGS)`` returning :data:`SENSITIVITY_OUTPUTS`; None: no
        sensitivity.
    has_stick : bool
        Whether the model tells sticking from slipping.
    contact_fn : callable, optional
        The contact alone (see :attr:`NumericBallModel.contact_fn`), where ``knock_fn``'s
        contact is that function's to the bit; None: ``knock_fn`` tells the contact.
    """

    name: str
    description: str
    knock_fn: Callable[..., Sequence[Any]]
    #: How the finger yields (:data:`catchplan.finger.DYNAMICS`): one effective mass.
    finger_dynamics: ClassVar[str] = "effective_mass"
    sensitivity_fn: Callable[..., Sequence[Any]] | None = None
    has_stick: bool = False  # whether the model distinguishes sticking from slipping
    #: The contact alone (see :attr:`NumericBallModel.contact_fn`), where ``knock_fn``'s
    #: contact is that function's to the bit; None: ``knock_fn`` tells the contact.
    contact_fn: Callable[..., Sequence[Any]] | None = None

    def knock(self, *args: Any) -> Sequence[Any]:
        """:meth:`BallImpactModel.knock`: ``knock_fn`` on the first :data:`GENERATED_ARGS`."""
        return self.knock_fn(*args[:len(GENERATED_ARGS)])

    def sensitivity(self, *args: Any) -> Sequence[Any] | None:
        """:meth:`BallImpactModel.sensitivity`: ``sensitivity_fn``, or None without one."""
        if self.sensitivity_fn is None:
            return None
        return self.sensitivity_fn(*args[:len(GENERATED_ARGS)])


#: Relative step of a numeric model's central differences (absolute where the value is 0).
FD_STEP = 1e-6


def central_sensitivity(knock: Callable[..., Sequence[Any]], *args: Any) -> list[Any]:
    r""":data:`SENSITIVITY_OUTPUTS` of ``knock`` (arguments :data:`ARGS`) by central
    differences: :math:`\partial U_\alpha / \partial x \approx (U_\alpha(x + h) -
    U_\alpha(x - h)) / 2h`, :math:`h` = :data:`FD_STEP` :math:`|x|` (``FD_STEP`` where x = 0);
    the error is :math:`O(h^2)` inside a branch, one-sided across a change of stick and
    slip. ``stick`` is the knock's at ``args``."""
    alpha, stick = OUTPUTS.index("alpha"), OUTPUTS.index("stick")
    out: list[Any] = []
    for name in SENSITIVITY_OUTPUTS[:-1]:
        i = ARGS.index(name.removeprefix("dalpha_d"))
        x = np.asarray(args[i], dtype=float)
        h = FD_STEP * np.where(x != 0, np.abs(x), 1.0)
        lo, hi = list(args), list(args)
        lo[i], hi[i] = x - h, x + h
        out.append((np.asarray(knock(*hi)[alpha]) - np.asarray(knock(*lo)[alpha])) / (2 * h))
    out.append(knock(*args)[stick])
    return out


class NumericBallModel:
    """What a ball model solved numerically (not derived in sympy) shares: the contact's
    geometry and the velocities before are the derived ones, its sensitivity is by central
    differences (:func:`central_sensitivity`), and it has no C export."""

    has_stick: bool = True
    #: How the finger yields (:data:`catchplan.finger.DYNAMICS`): the hand's chain.
    finger_dynamics: ClassVar[str] = "chain"
    #: How :meth:`sensitivity` is found (the table and the figure say it).
    sensitivity_method: str = "central differences"

    def knock(self, *args: Any) -> Sequence[Any]:
        """The knock's outputs :data:`OUTPUTS` for arguments :data:`ARGS` (each model's own)."""
        raise NotImplementedError

    def sensitivity(self, *args: Any) -> Sequence[Any] | None:
        return central_sensitivity(self.knock, *args)

    #: The contact alone: a function of :data:`GENERATED_ARGS` returning
    #: :data:`CONTACT_OUTPUTS` (the generated ``knock_contact``), all that
    #: :func:`catchplan.ball.valid` needs. Models with the same one have the same valid
    #: contacts to the bit, so eq 13's validity grid and branch edges are found once for
    #: all of them (:func:`catchplan.ball.inverse.branches_many`).
    contact_fn: Callable[..., Sequence[Any]] = staticmethod(_gball.knock_contact)


@dataclass(frozen=True)
class MobilityBallModel(NumericBallModel):
    r"""The ball (free to spin) against the finger's own dynamics, in impulse space.

    The geometry and the velocities before the knock are the derived ones (eq 10, 11,
    :func:`catchplan.derive.ball.knock_geometry`). The impact is :func:`catchplan.impulse.solve`
    with :math:`K = W_{ball} + W_{finger}`: the ball's :math:`\mathrm{diag}((1 + 1/k)/M,
    1/M)` at its contact point, the finger's the full :math:`J_c M^{-1} J_c^T` of its
    contact point (:func:`catchplan.finger.knock_mobility`, from ``hand.*``), so normal
    and tangent couple, and the slip may stop, stick or reverse. ``finger.effective_mass``
    (``inv_m``) is not read: the finger's mass is its chain's.

    Parameters
    ----------
    name : str
        The registered name (``routh``, ``stronge``).
    description : str
        One line on what it assumes.
    law : str
        The restitution law, one of :data:`catchplan.impulse.LAWS`.
    """

    name: str
    description: str
    law: str  # one of catchplan.impulse.LAWS

    def knock(self, *args: Any) -> Sequence[Any]:
        """:meth:`BallImpactModel.knock` with the tip joint at eq 11's q2 = 90 deg, at rest."""
        a = dict(zip(ARGS, args))
        g = dict(zip(CONTACT_OUTPUTS, _gball.knock_contact(*args[:len(GENERATED_ARGS)])))
        th = np.asarray(g["theta"], dtype=float)
        c, s = np.cos(th), np.sin(th)
        v_t = g["v_x"] * c - g["v_y"] * s
        u_t = a["V"] * s
        v_ct = v_t + a["speed"] * a["tip_radius"]  # the finger's material contact point
        return self._impact(a, g, u_t, v_ct)

    def knock_tip(self, q2, q2_rate, *args: Any) -> Sequence[Any]:
        """The knock with the tip joint at ``q2`` turning at ``q2_rate`` (:class:`TipStateModel`).

        The geometry and velocities are :func:`catchplan.derive.ball.tip_geometry`'s, W the
        chain's at that posture.

        Parameters
        ----------
        q2 : array_like
            The tip joint's angle at contact [rad].
        q2_rate : array_like
            Its speed [rad/s].
        *args : array_like
            The model's arguments in the order of :data:`ARGS` (q1 [rad], D [m], then
            :func:`catchplan.ball.model_args`'s values); they broadcast.

        Returns
        -------
        sequence of numpy.ndarray
            The outputs :data:`OUTPUTS`, in order.
        """
        a = dict(zip(ARGS, args), q2=q2, q2_rate=q2_rate)
        geo = dict(zip(_gtip.OUTPUTS["tip_geometry"],
                       _gtip.tip_geometry(*(a[n] for n in _gtip.ARGS["tip_geometry"]))))
        g = {name: geo.get(name) for name in OUTPUTS}
        return self._impact(a, g, geo["u_t"], geo["v_ct"], q2=q2)

    def _impact(self, a: dict, g: dict, u_t, v_ct, **posture: Any) -> Sequence[Any]:
        """The impact on the contact geometry ``g`` (theta, u_n, v_n) with the tangential
        velocities of the ball (``u_t``) and of the finger's material point (``v_ct``);
        ``posture``: the tip joint's angle for :func:`catchplan.finger.knock_mobility`."""
        th = np.asarray(g["theta"], dtype=float)
        c, s = np.cos(th), np.sin(th)
        M, k, R = a["M"], a["k"], a["R"]
        W_tt, W_tn, W_nn = _finger.knock_mobility(
            a["q1"], th, a["tip_radius"], a["l1"], a["l2"], *(a[n] for n in _finger.HAND_ARGS),
            **posture)
        with np.errstate(divide="ignore"):
            ball_tt = (1.0 + 1.0 / np.asarray(k, dtype=float)) / M
        imp = _impulse.solve(W_tt + ball_tt, W_tn, W_nn + 1.0 / M, u_t - v_ct,
                             g["u_n"] - g["v_n"], a["mu"], a["e"], self.law)
        ut_out = u_t + imp.P_t / M
        un_out = g["u_n"] + imp.P_n / M
        with np.errstate(divide="ignore", invalid="ignore"):
            spin = imp.P_t / (k * M * R)
        g.update(u_out_x=ut_out * c + un_out * s, u_out_y=-ut_out * s + un_out * c,
                 impulse_n=imp.P_n, impulse_t=imp.P_t, spin=spin,
                 stick=imp.stick.astype(float), alpha=-th + np.arctan2(un_out, ut_out))
        return [g[name] for name in OUTPUTS]


BALL_MODELS: Registry[BallImpactModel] = Registry("ball impact model")
BALL_MODELS.register(GeneratedBallModel(
    "coulomb",
    "Newton restitution on the normal; Coulomb friction opposing the slip of the ball's "
    "contact point, ending at sticking; the ball spins (I = k M R^2)",
    _gball.knock_coulomb, _gsens.sens_coulomb, has_stick=True, contact_fn=_gball.knock_contact))
BALL_MODELS.register(GeneratedBallModel(
    "paper",
    "eq 7 as printed: friction impulse mu*N along +x_C whatever the slip; no ball spin",
    _gball.knock_paper, _gsens.sens_paper, contact_fn=_gball.knock_contact))

BALL_MODELS.register(MobilityBallModel(
    "routh",
    "the finger's own dynamics (J M^-1 J^T at the contact, from hand.*): Coulomb friction "
    "in impulse space, sliding that may stop, stick or reverse; Newton restitution; the "
    "ball spins", "newton"))
BALL_MODELS.register(MobilityBallModel(
    "stronge",
    "routh with Stronge's energetic restitution (the restitution work e^2 times the "
    "compression's)", "stronge"))

#: The model commands use unless told otherwise: it is the physics.
DEFAULT_BALL_MODEL = "routh"
