r"""The knock as a contact of finite duration: the ``compliant`` ball model.

The impulse models (:mod:`catchplan.ball.models`) end the knock in an instant. A rubber ball on a
fingertip stays in contact for about a millisecond (``contact.duration``), while the
finger, driven at 31 rad/s, turns about 1.8 deg and its servo keeps pushing. This model
integrates that millisecond:

* the ball: a sphere of mass M and inertia :math:`kMR^2`, free to move and spin in the
  finger's plane;
* the finger R: root and tip joints with the derived mass matrix M(q) and tip Jacobian
  (:mod:`catchplan.finger`; its base joint decouples in the plane), driven by the
  simulator's servo, :math:`\tau = \mathrm{clip}(K_p (q_{ref} - q) + K_d (\dot q_{ref}
  - \dot q), \pm\tau_{max})` with :math:`K_p = M_{ii}\omega_s^2`, :math:`K_d = 2 M_{ii}
  \omega_s` (``hand.servo_hz``, ``hand.torque_limit``), its root reference moving on at the
  speed of the knock;
* the contact: the line of the two sphere centres, a Kelvin--Voigt normal force
  :math:`F_n = \max(0, k\delta + c\dot\delta)` on the overlap :math:`\delta` (it pushes,
  never pulls, and the contact ends when it would pull), with k and c such that a contact
  of the reduced mass :math:`m^* = 1/(1/M + W_{nn})` lasts :math:`T` = ``contact.duration``
  and rebounds with ``contact.e`` (:func:`damping_ratio`: for a force that cannot pull the
  usual :math:`\zeta = -\ln e / \sqrt{\pi^2 + \ln^2 e}` gives too little damping; over-damped
  below :math:`e = e^{-2}`, and a restitution below :data:`E_MIN` taken as that);
  Coulomb friction applied per step as the impulse that stops the slip, clipped to the cone
  :math:`\mu P_n` (stick is exact, for any step). With a friction time constant
  :math:`\tau_f` (the model argument ``friction_time``; 0 unless given, and no parameter)
  a sticking contact's slip instead decays at the rate :math:`2/\tau_f`: each step applies
  the fraction :math:`1 - e^{-2\,dt/\tau_f}` of that impulse, within the cone. That is
  MuJoCo's soft friction constraint with ``solreffriction`` :math:`(\tau_f, 1)`, whose
  reference acceleration :math:`-b v`, :math:`b = 2/(d_{max} \tau_f)`, is reached at the
  impedance :math:`d = d_{max}` (docs/engines.md: with it ``compliant`` follows MuJoCo's
  knock).

Semi-implicit Euler with :data:`STEPS` steps per contact duration, every element of the
broadcast arrays at once (a large array in two halves on two threads, :data:`SPLIT_FROM`;
each element's integration is its own, so the values are the same). No gravity during
the contact (the impulse models have none either), and the finger's velocity-product
terms are left out: over 1 ms they change the root speed by about 0.3 %. As T goes to 0
with the servo's torque, the model becomes ``routh`` (a test).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import finger as _finger
from .. import kinematics
from .._generated import ball as _gball
from .._generated import ball_tip as _gtip
from ..numerics.kelvin_voigt import E_MIN, damping_ratio
from .models import ARGS, BALL_MODELS, CONTACT_OUTPUTS, GENERATED_ARGS, OUTPUTS, NumericBallModel

#: Integration steps per contact duration.
STEPS = 200


def _tip(q, base, l1, l2):
    """The tip point in the ball frame (the root joint at X = -base)."""
    return kinematics.tip(q[0], q[1], l1, l2, root=(-base, 0.0))


@dataclass(frozen=True)
class CompliantBallModel(NumericBallModel):
    """The ``compliant`` model (module docstring): the contact integrated over its time."""

    name: str = "compliant"
    description: str = ("the knock over its contact time (contact.duration): a Kelvin-Voigt "
                        "normal force and Coulomb friction between the spinning ball and the "
                        "finger's own dynamics, its clipped servo pushing on")

    def knock(self, *args: Any) -> Sequence[Any]:
        a = dict(zip(ARGS, args))
        g = dict(zip(CONTACT_OUTPUTS, _gball.knock_contact(*args[:len(GENERATED_ARGS)])))
        shape = np.broadcast_shapes(*(np.shape(v) for v in args), np.shape(g["theta"]))
        out = _integrate_split({k: _flat(v, shape) for k, v in a.items()},
                               np.broadcast_to(np.asarray(g["ball_y"], dtype=float), shape).ravel())
        g.update({k: v.reshape(shape) for k, v in out.items()})
        return [g[name] for name in OUTPUTS]

    def knock_tip(self, q2, q2_rate, *args: Any) -> Sequence[Any]:
        """The contact integrated from the finger as it was: the tip joint at ``q2`` [rad]
        turning at ``q2_rate`` [rad/s], the servo holding it toward 90 deg
        (:class:`.models.TipStateModel`)."""
        a = dict(zip(ARGS, args), q2=q2, q2_rate=q2_rate)
        geo = dict(zip(_gtip.OUTPUTS["tip_geometry"],
                       _gtip.tip_geometry(*(a[n] for n in _gtip.ARGS["tip_geometry"]))))
        g = {name: geo.get(name) for name in OUTPUTS}
        shape = np.broadcast_shapes(*(np.shape(v) for v in a.values()), np.shape(geo["theta"]))
        out = _integrate_split({k: _flat(v, shape) for k, v in a.items()},
                               np.broadcast_to(np.asarray(g["ball_y"], dtype=float), shape).ravel())
        g.update({k: v.reshape(shape) for k, v in out.items()})
        return [g[name] for name in OUTPUTS]


def _flat(v, shape) -> np.ndarray:
    """An argument as the integration takes it: one value as a 0-d array (shared by every
    element, so that the hand's constant terms are computed once, to the same bits),
    otherwise broadcast to ``shape`` and flattened."""
    v = np.asarray(v, dtype=float)
    return v.reshape(()) if v.size == 1 else np.broadcast_to(v, shape).ravel()


@dataclass
class _State:
    """The ball and the finger during the contact (arrays over the elements): root and tip
    angles and speeds, the ball's centre, velocity and spin, the impulses so far, which
    elements are still in contact, which stuck at their last step, and the time."""

    q: np.ndarray
    qd: np.ndarray
    b: np.ndarray
    u: np.ndarray
    spin: np.ndarray
    P_n: np.ndarray
    P_t: np.ndarray
    touching: np.ndarray
    stuck: np.ndarray
    t: Any = 0.0


@dataclass(frozen=True)
class _Frame:
    """The contact at one instant: the normal (from the tip toward the ball) and tangent,
    the overlap, the Jacobian of the finger's material contact point (rows t and n,
    columns root and tip), M^-1 of the root-tip block, and the finger's W_tt, W_tn."""

    n: tuple
    t: tuple
    delta: np.ndarray
    Jt: list
    Jn: list
    inv: tuple
    W_tt: np.ndarray
    W_tn: np.ndarray

    def minv(self, x0, x1):
        """M^-1 (x0, x1)."""
        return _apply(self.inv, x0, x1)


def _apply(inv, x0, x1):
    """A 2 x 2 matrix (nested tuples of arrays) times (x0, x1)."""
    return inv[0][0] * x0 + inv[0][1] * x1, inv[1][0] * x0 + inv[1][1] * x1


def _block(q2, a: dict, hand: dict):
    """The root-tip block of the side finger's M (entries 11, 12, 22; they depend on q2)."""
    return _finger.side_block(q2, a["l1"], a["l2"], *hand.values())


def _frame(s: _State, a: dict, hand: dict) -> _Frame:
    m11, m12, m22 = _block(s.q[1], a, hand)
    (px, py), (jx, jz) = kinematics.tip_and_jacobian(s.q[0], s.q[1], a["l1"], a["l2"],
                                                     root=(-a["base"], 0.0))
    dx, dy = s.b[0] - px, s.b[1] - py
    dist = np.hypot(dx, dy)
    nx, ny = dx / dist, dy / dist
    tx, ty = ny, -nx
    r = a["tip_radius"]
    Jt = [tx * jx[j] + ty * jz[j] + r for j in (0, 1)]
    Jn = [nx * jx[j] + ny * jz[j] for j in (0, 1)]
    det = m11 * m22 - m12 * m12
    inv = ((m22 / det, -m12 / det), (-m12 / det, m11 / det))
    a_t, a_n = _apply(inv, Jt[0], Jt[1]), _apply(inv, Jn[0], Jn[1])
    return _Frame((nx, ny), (tx, ty), a["R"] + r - dist, Jt, Jn, inv,
                  W_tt=Jt[0] * a_t[0] + Jt[1] * a_t[1], W_tn=Jt[0] * a_n[0] + Jt[1] * a_n[1])


def _servo_gains(q, a: dict, hand: dict):
    """The servo's K_p and K_d per joint, from the diagonal of M at the contact posture."""
    m11, _, m22 = _block(q[1], a, hand)
    w_s = 2.0 * math.pi * a["servo_hz"]
    m = np.stack(np.broadcast_arrays(m11, m22))  # M22 is the same at every q2
    return m * (w_s * w_s), 2.0 * m * w_s


def _spring(s: _State, a: dict, hand: dict, q2=None):
    """The contact's stiffness and damping from the reduced mass along the first normal,
    ``contact.duration`` and ``contact.e`` (:func:`damping_ratio`); ``q2`` the tip joint's
    angle where it is not eq 11's 90 deg."""
    px, py = _tip(s.q, a["base"], a["l1"], a["l2"])
    th = np.arctan2(s.b[0] - px, s.b[1] - py)
    posture = {} if q2 is None else {"q2": q2}
    W_nn = _finger.knock_mobility(s.q[0], th, a["tip_radius"], a["l1"], a["l2"],
                                  *hand.values(), **posture)[2]
    m_star = 1.0 / (1.0 / a["M"] + W_nn)
    values, which = np.unique(np.clip(a["e"], E_MIN, 1.0), return_inverse=True)
    zt = np.array([damping_ratio(float(x)) for x in values])
    which = which.reshape(np.shape(a["e"]))  # one e (a 0-d value) or one per element
    zeta, tau = zt[which, 0], zt[which, 1]
    w_n = tau / a["duration"]
    return m_star * (w_n * w_n), 2.0 * zeta * m_star * w_n


def _step(s: _State, f: _Frame, a: dict, servo, spring, dt, first: bool, relax=None) -> None:
    """One step of the contact: the servo's torque, the normal force, the friction impulse
    that stops the slip inside the cone (``relax``: the fraction of it a soft friction
    reaches in the step, :func:`_relaxation`; None: all of it), applied to the ball and
    (opposite) the finger."""
    (kp, kd, q_ref0, qd_ref), (k_c, c_c) = servo, spring
    M, R, kk, mu = a["M"], a["R"], a["k"], a["mu"]
    (nx, ny), (tx, ty), Jt, Jn = f.n, f.t, f.Jt, f.Jn
    vf_t = Jt[0] * s.qd[0] + Jt[1] * s.qd[1]
    vf_n = Jn[0] * s.qd[0] + Jn[1] * s.qd[1]
    c_n = s.u[0] * nx + s.u[1] * ny - vf_n
    c_t = s.u[0] * tx + s.u[1] * ty + R * s.spin - vf_t
    # the servo's torque over the step moves the contact point too
    tau = np.clip(kp * (q_ref0 + qd_ref * s.t - s.q) + kd * (qd_ref - s.qd),
                  -a["torque_limit"], a["torque_limit"])
    tdt = tau * dt
    ds = f.minv(tdt[0], tdt[1])
    c_t_servo = -(Jt[0] * ds[0] + Jt[1] * ds[1])
    force = k_c * np.maximum(f.delta, 0.0) - c_c * c_n
    active = s.touching & ((force > 0.0) | first)
    # while every element is in contact (most steps) the masks select everything
    on, moving = _mask(active), _mask(s.touching)
    p_n = on(np.maximum(force, 0.0) * dt)
    K_tt = f.W_tt + (1.0 + 1.0 / kk) / M
    p_stick = -(c_t + c_t_servo + f.W_tn * p_n) / K_tt
    cone = mu * np.abs(p_n)
    p_t = on(np.clip(p_stick if relax is None else relax * p_stick, -cone, cone))
    s.stuck = on(np.abs(p_stick) <= cone, s.stuck)
    # the impulse on the ball (p_t along t, p_n along n); the finger gets its opposite
    s.u = s.u + on(np.stack([p_n * nx + p_t * tx, p_n * ny + p_t * ty]) / M)
    s.spin = s.spin + on(p_t / (kk * M * R))
    gen = (tdt[0] - Jt[0] * p_t - Jn[0] * p_n, tdt[1] - Jt[1] * p_t - Jn[1] * p_n)
    dq = f.minv(*gen)
    s.qd = s.qd + moving(np.stack(dq))
    s.b = s.b + moving(s.u * dt)
    s.q = s.q + moving(s.qd * dt)
    s.P_n, s.P_t = s.P_n + p_n, s.P_t + p_t
    s.touching = active
    s.t += dt


def _relaxation(friction_time, dt):
    """The fraction of the slip-stopping friction impulse a step of ``dt`` applies where
    friction relaxes with time constant ``friction_time`` [s] (module docstring), 1 where it
    is 0; None where it is 0 everywhere (the exact stick, to the bit)."""
    tau = np.asarray(friction_time, dtype=float)
    if not np.any(tau > 0.0):
        return None
    with np.errstate(divide="ignore"):
        return np.where(tau > 0.0, -np.expm1(-2.0 * dt / tau), 1.0)


def _mask(mask: np.ndarray):
    """``np.where(mask, x, other)`` as a function of x, and x itself where the mask holds
    everywhere (the same values, without the pass over the arrays)."""
    if mask.all():
        return lambda x, other=0.0: x
    return lambda x, other=0.0: np.where(mask, x, other)


#: From this many elements on, the contact is integrated in two halves on two threads where
#: two cores are free to this process: numpy's passes over large arrays release the GIL,
#: and each element is integrated on its own, so the values are the same to the bit.
SPLIT_FROM = 8192


def _integrate_split(a: dict, ball_y: np.ndarray) -> dict:
    """:func:`_integrate`, in two halves at once for a large ``ball_y`` (:data:`SPLIT_FROM`)."""
    n = ball_y.size
    if n < SPLIT_FROM or _cores() < 2:
        return _integrate(a, ball_y)
    from concurrent.futures import ThreadPoolExecutor

    err = np.geterr()  # numpy's error state is the caller's context's, not a new thread's

    def half(part: slice) -> dict:
        with np.errstate(**err):
            return _integrate({k: v if v.ndim == 0 else v[part] for k, v in a.items()},
                              ball_y[part])
    cut = (n + 1) // 2
    with ThreadPoolExecutor(2) as pool:
        outs = list(pool.map(half, (slice(0, cut), slice(cut, n))))
    return {k: np.concatenate([o[k] for o in outs]) for k in outs[0]}


def _cores() -> int:
    """The cores this process may run on."""
    import os

    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def _integrate(a: dict, ball_y: np.ndarray) -> dict:
    """The contact for flat arrays of the model's arguments (``a``) and the ball's height at
    first touch; the outputs that differ from the geometry's."""
    n = ball_y.size
    hand = {k: a[k] for k in _finger.HAND_ARGS}
    ok = np.isfinite(ball_y)
    tip = "q2" in a  # the tip joint as it was (knock_tip), else eq 11's 90 deg at rest

    def full(name, fill=0.0):  # an element's own value, a shared one, or ``fill``
        return np.broadcast_to(a[name] if name in a else fill, (n,))

    s = _State(q=np.stack([full("q1"), full("q2", math.pi / 2)]),
               qd=np.stack([full("speed"), full("q2_rate")]),
               b=np.where(ok, np.stack([-full("D"), ball_y]), 0.0),
               u=np.stack([np.zeros(n), -full("V")]), spin=np.zeros(n), P_n=np.zeros(n),
               P_t=np.zeros(n), touching=ok.copy(), stuck=np.zeros(n, dtype=bool))
    # the servo's reference: the root moving on at the knock's speed, the tip held at 90 deg
    ref_q, ref_qd = s.q.copy(), s.qd.copy()
    if tip:
        ref_q[1], ref_qd[1] = math.pi / 2, 0.0
    servo = (*_servo_gains(s.q, a, hand), ref_q, ref_qd)
    spring = _spring(s, a, hand, s.q[1] if tip else None)
    dt = a["duration"] / STEPS
    relax = _relaxation(a.get("friction_time", 0.0), dt)
    for step in range(20 * STEPS):
        if not s.touching.any():
            break
        _step(s, _frame(s, a, hand), a, servo, spring, dt, step == 0, relax)
    nan = np.where(ok, 1.0, np.nan)
    return {"u_out_x": s.u[0] * nan, "u_out_y": s.u[1] * nan, "impulse_n": s.P_n * nan,
            "impulse_t": s.P_t * nan, "spin": s.spin * nan, "stick": s.stuck.astype(float),
            "alpha": np.arctan2(s.u[1], s.u[0]) * nan}


BALL_MODELS.register(CompliantBallModel())
