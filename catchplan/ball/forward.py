r"""The knock of a falling ball by the finger's tip, forward (paper sec. III, eq 6-12).

:func:`knock`: for arrays of root angles ``q1`` [rad] and drop offsets ``D`` [m], where the
finger meets the ball, the contact angle :math:`\theta`, the fingertip velocity, the
ball's velocity :math:`{}^U u'` after the knock, the impulses, and :math:`{}^U\alpha` in
(-pi, pi], under a registered impact model (:mod:`catchplan.ball.models`). The inverse,
eq 13, is :mod:`catchplan.ball.inverse`.

A contact is *valid* where the ball meets the fingertip (the ball centre at R + r from the
tip point, above it), the two approach each other along the normal, and the ball is clear
of both links (so it is the tip, not a link, that it meets). The functions evaluated here
are generated from the sympy derivation in :mod:`catchplan.derive.ball`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..finger import hand_args
from ..kinematics import joint_point
from ..params import Params
from ..errors import CatchplanError
from .models import (BALL_MODELS, CONTACT_OUTPUTS, DEFAULT_BALL_MODEL, GENERATED_ARGS, OUTPUTS,
                     TipStateModel)

TWO_PI = 2.0 * math.pi


def wrap(a):
    r"""Wrap angles into :math:`(-\pi, \pi]`.

    Parameters
    ----------
    a : array_like
        Angles [rad], any shape.

    Returns
    -------
    numpy.ndarray
        The same angles modulo :math:`2\pi`, in :math:`(-\pi, \pi]`, shape of ``a``.
    """
    return math.pi - np.mod(math.pi - np.asarray(a, dtype=float), TWO_PI)


def model_args(p: Params, **arrays) -> dict[str, Any]:
    """The numeric arguments of the generated model functions (after q1 and D), from ``p``.

    Parameters
    ----------
    p : Params
        The parameter set.
    **arrays
        Replacements of single entries by arrays, for sweeps over a parameter. Keys as in
        the generated ``ARGS``: ``l1``, ``l2``, ``base``, ``tip_radius``, ``R``, ``V``,
        ``speed``, ``e``, ``mu``, ``M``, ``k``, ``inv_m``, then the hand's
        :data:`catchplan.finger.HAND_ARGS` and ``duration``, ``torque_limit``, ``servo_hz``,
        ``friction_time`` (no parameter: 0, friction that sticks at once, unless given;
        :mod:`catchplan.ball.compliant`).

    Returns
    -------
    dict of str to float or numpy.ndarray
        The arguments in the order of :data:`catchplan.ball.ARGS` (SI units).

    Raises
    ------
    KeyError
        A key of ``arrays`` that is no model argument.
    """
    f, b = p.finger, p.ball
    args = {
        "l1": f.l1, "l2": f.l2, "base": f.base, "tip_radius": f.tip_radius, "R": b.radius,
        "V": p.drop.speed, "speed": f.speed, "e": p.contact.e, "mu": p.contact.mu,
        "M": b.mass, "k": b.inertia_ratio,
        "inv_m": 0.0 if math.isinf(f.effective_mass) else 1.0 / f.effective_mass,
        **hand_args(p),
        "duration": p.contact.duration, "torque_limit": p.hand.torque_limit,
        "servo_hz": p.hand.servo_hz, "friction_time": 0.0,
    }
    unknown = set(arrays) - set(args)
    if unknown:
        raise KeyError(f"unknown model argument(s): {sorted(unknown)}")
    args.update(arrays)
    return args


@dataclass(frozen=True)
class KnockState:
    r"""Everything about a knock, as arrays broadcast over (q1, D). SI units, radians.

    Positions are in the ball frame of docs/design.md (X toward the hand centre, Y up, the
    knocking finger's root joint at X = -base). Every array has the broadcast shape of
    ``q1`` and ``D``.

    Parameters
    ----------
    model : str
        The impact model that gave the knock.
    q1, D : numpy.ndarray
        Root-joint angle at contact [rad] and drop offset [m].
    tip_x, tip_y : numpy.ndarray
        The fingertip's centre at contact (eq 11) [m].
    ball_y : numpy.ndarray
        Height of the ball's centre at contact [m].
    theta : numpy.ndarray
        Contact angle of eq 10 [rad]: the normal from the tip to the ball, from +Y.
    v_x, v_y : numpy.ndarray
        The tip's velocity at contact [m/s].
    u_out_x, u_out_y : numpy.ndarray
        The ball's velocity after the knock [m/s].
    impulse_n, impulse_t : numpy.ndarray
        Normal and tangential impulse on the ball [N s].
    spin : numpy.ndarray
        The ball's angular velocity after the knock [rad/s].
    stick : numpy.ndarray of bool
        Whether the contact ends sticking (no slip at separation).
    alpha : numpy.ndarray
        U_alpha of eq 12 in :math:`(-\pi, \pi]` [rad]; NaN where ``valid`` is False.
    valid : numpy.ndarray of bool
        Where the knock is a valid tip contact (the ball meets the tip sphere, approaching,
        clear of the links).
    approach_speed : numpy.ndarray
        Normal approach speed of tip and ball at contact [m/s].
    model_alpha : numpy.ndarray
        U_alpha as the model gives it, before wrapping and at invalid points too: the value
        eq 13's root finder solves on (:func:`catchplan.ball.solve`).
    """

    model: str
    q1: np.ndarray
    D: np.ndarray
    tip_x: np.ndarray
    tip_y: np.ndarray
    ball_y: np.ndarray
    theta: np.ndarray
    v_x: np.ndarray
    v_y: np.ndarray
    u_out_x: np.ndarray
    u_out_y: np.ndarray
    impulse_n: np.ndarray
    impulse_t: np.ndarray
    spin: np.ndarray
    stick: np.ndarray
    alpha: np.ndarray
    valid: np.ndarray
    approach_speed: np.ndarray = field(repr=False)
    #: U_alpha as the model gives it, before wrapping into (-pi, pi] and at invalid points
    #: too: the value eq 13's root finder solves on (:func:`catchplan.ball.solve`).
    model_alpha: np.ndarray = field(repr=False)

    @property
    def tip_speed(self) -> np.ndarray:
        """The tip's speed at contact, :math:`|v|` [m/s] (array)."""
        return np.hypot(self.v_x, self.v_y)

    @property
    def u_out_speed(self) -> np.ndarray:
        """The ball's speed after the knock, :math:`|u_{out}|` [m/s] (array)."""
        return np.hypot(self.u_out_x, self.u_out_y)

    def contact_point(self, tip_radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Where the ball touches the tip sphere: the tip point plus r n.

        Parameters
        ----------
        tip_radius : float
            The tip sphere's radius r [m].

        Returns
        -------
        x, y : numpy.ndarray
            The contact point's coordinates [m], broadcast shape.
        """
        return (self.tip_x + tip_radius * np.sin(self.theta),
                self.tip_y + tip_radius * np.cos(self.theta))


def _segment_distance(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    t = ((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy)
    t = np.clip(t, 0.0, 1.0)
    return np.hypot(px - ax - t * dx, py - ay - t * dy)


def _evaluate(q1, D, model: str, args: dict, tip=None) -> dict[str, np.ndarray]:
    m = BALL_MODELS.get(model)
    with np.errstate(invalid="ignore", divide="ignore"):
        if tip is None:
            out = m.knock(q1, D, *args.values())
        elif isinstance(m, TipStateModel):
            out = m.knock_tip(*tip, q1, D, *args.values())
        else:
            raise CatchplanError(f"ball model {model} is derived with the tip joint at 90 deg "
                                 f"and at rest: it takes no tip state (models that do: "
                                 f"{', '.join(tip_state_models())})")
    shape = np.broadcast_shapes(np.shape(q1), np.shape(D), *(np.shape(v) for v in args.values()),
                                *(np.shape(v) for v in (tip or ())))
    return {k: np.broadcast_to(np.asarray(v, dtype=float), shape) for k, v in zip(OUTPUTS, out)}


def _validity(q1, D, d: dict, args: dict) -> np.ndarray:
    contact = args["R"] + args["tip_radius"]
    with np.errstate(invalid="ignore"):
        geometric = d["radicand"] >= 0.0
        approaching = (d["v_n"] - d["u_n"]) > 0.0
        base = np.asarray(args["base"], dtype=float)
        jx, jy = joint_point(q1, args["l1"])
        jx = -base + jx
        bx = -np.asarray(D, dtype=float)
        by = d["ball_y"]
        tol = contact * (1.0 - 1e-9)
        clear = ((_segment_distance(bx, by, -base, 0.0, jx, jy) >= tol)
                 & (_segment_distance(bx, by, jx, jy, d["tip_x"], d["tip_y"]) >= tol))
    return geometric & approaching & clear


def tip_state_models() -> list[str]:
    """The registered ball models that take the tip joint's state.

    Returns
    -------
    list of str
        Names in :data:`catchplan.ball.BALL_MODELS` whose model is a
        :class:`~catchplan.ball.models.TipStateModel`.
    """
    return [n for n in BALL_MODELS.names() if isinstance(BALL_MODELS.get(n), TipStateModel)]


def knock(q1, D, p: Params, model: str = DEFAULT_BALL_MODEL, tip=None, **arrays) -> KnockState:
    """The knock at root angle ``q1`` [rad] and drop offset ``D`` [m] (arrays broadcast).

    Parameters
    ----------
    q1, D : array_like
        Root-joint angle at contact (eq 11; 0 vertical, negative leaning out) and the
        horizontal distance of the fall line from the hand centre, toward the finger.
    p : Params
        Parameter set.
    model : str
        Name of a registered impact model (:data:`catchplan.ball.BALL_MODELS`).
    tip : (array_like, array_like), optional
        The tip joint's angle q2 [rad] and speed [rad/s] at the contact, for a model that
        takes them (:func:`tip_state_models`; the finger as the simulator had it). None:
        eq 11's q2 = 90 deg at rest, as every model is designed with.
    **arrays
        Per-element replacements of model arguments; see :func:`model_args`.

    Returns
    -------
    KnockState
        The knock's geometry, velocities, impulses and U_alpha, broadcast over q1 and D.
    """
    q1 = np.asarray(q1, dtype=float)
    D = np.asarray(D, dtype=float)
    args = model_args(p, **arrays)
    d = _evaluate(q1, D, model, args, tip)
    valid = _validity(q1, D, d, args)
    alpha = np.where(valid, wrap(d["alpha"]), np.nan)
    shape = valid.shape
    return KnockState(
        model=model, q1=np.broadcast_to(q1, shape), D=np.broadcast_to(D, shape),
        tip_x=d["tip_x"], tip_y=d["tip_y"], ball_y=d["ball_y"], theta=d["theta"],
        v_x=d["v_x"], v_y=d["v_y"], u_out_x=d["u_out_x"], u_out_y=d["u_out_y"],
        impulse_n=d["impulse_n"], impulse_t=d["impulse_t"], spin=d["spin"],
        stick=d["stick"] > 0.5, alpha=alpha, valid=valid,
        approach_speed=d["v_n"] - d["u_n"], model_alpha=d["alpha"],
    )


def valid(q1, D, p: Params, model: str = DEFAULT_BALL_MODEL) -> np.ndarray:
    """Where the knock at (``q1``, ``D``) is a valid tip contact.

    It is ``knock(...).valid`` without the rest of the knock (the bisection of eq 13's
    branch edges asks only this).

    Parameters
    ----------
    q1, D : array_like
        Root-joint angle at contact [rad] and drop offset [m]; they broadcast.
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.

    Returns
    -------
    numpy.ndarray of bool
        The broadcast shape of ``q1`` and ``D``.
    """
    q1 = np.asarray(q1, dtype=float)
    D = np.asarray(D, dtype=float)
    args = model_args(p)
    m = BALL_MODELS.get(model)
    # the contact alone where the model gives it: its shared function, or its geometry
    contact = getattr(m, "contact_fn", None)
    with np.errstate(invalid="ignore", divide="ignore"):
        if contact is not None:
            d = dict(zip(CONTACT_OUTPUTS,
                         contact(q1, D, *list(args.values())[:len(GENERATED_ARGS) - 2])))
        else:
            d = dict(zip(OUTPUTS, getattr(m, "geometry", m.knock)(q1, D, *args.values())))
    return np.broadcast_to(_validity(q1, D, d, args), np.broadcast_shapes(q1.shape, D.shape))


def alpha(q1, D, p: Params, model: str = DEFAULT_BALL_MODEL, **arrays) -> np.ndarray:
    r"""eq 12: :math:`U_\alpha = f(q_1, D)` in :math:`(-\pi, \pi]`.

    Parameters
    ----------
    q1, D : array_like
        Root-joint angle at contact [rad] and drop offset [m]; they broadcast.
    p : Params
        The parameter set.
    model : str
        A registered ball impact model.
    **arrays
        Parameters given per element instead of from ``p`` (``mu=``, ``e=``, ...).

    Returns
    -------
    numpy.ndarray
        U_alpha [rad], the broadcast shape of ``q1`` and ``D``; NaN where there is no
        valid contact.
    """
    return knock(q1, D, p, model, **arrays).alpha
