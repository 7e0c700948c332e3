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
  usual :math:`\zeta = -\ln e / \sqrt{\pi^2 + \ln^2 e}` gives too little damping);
  Coulomb friction applied per step as the impulse that stops the slip, clipped to the cone
  :math:`\mu P_n` (stick is exact, for any step).

Semi-implicit Euler with :data:`STEPS` steps per contact duration, every element of the
broadcast arrays at once. No gravity during the contact (the impulse models have none
either), and the finger's velocity-product terms are left out: over 1 ms they change the
root speed by about 0.3 %. As T goes to 0 with the servo's torque, the model becomes
``routh`` (a test).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import finger as _finger
from .._generated import ball as _gball
from .._generated import finger as _gfinger

#: Integration steps per contact duration.
STEPS = 200
#: The contact's own arguments, after the hand's in :data:`.models.ARGS`.
CONTACT_ARGS = ("duration", "torque_limit", "servo_hz")


def _no_pull_end(zeta: float) -> tuple[float, float]:
    r"""For :math:`\ddot x + 2\zeta\dot x + x = 0` from x = 0, :math:`\dot x = 1`: the
    time at which :math:`x + 2\zeta\dot x` (the force) returns to 0, and :math:`-\dot x`
    then (the restitution of a contact that cannot pull)."""
    w = math.sqrt(1.0 - zeta * zeta)
    tau = (math.pi - math.atan2(2.0 * zeta * w, 1.0 - 2.0 * zeta * zeta)) / w
    xd = math.exp(-zeta * tau) * (math.cos(w * tau) - zeta / w * math.sin(w * tau))
    return tau, -xd


@functools.lru_cache(maxsize=64)
def damping_ratio(e: float) -> tuple[float, float]:
    """The damping ratio whose no-pull contact rebounds with ``e``, and that contact's
    duration in units of 1/omega_n (Brent on zeta in (0, 0.7))."""
    from scipy.optimize import brentq  # here: a command that never asks pays no import

    if e >= 1.0:
        return 0.0, math.pi
    z = brentq(lambda z: _no_pull_end(z)[1] - e, 1e-12, 0.7, xtol=1e-15)
    return z, _no_pull_end(z)[0]


def _block(q2, l1, l2, hand):
    """The root-tip block of M (entries a, b, d of [[a, b], [b, d]]; it depends on q2 only)."""
    out = dict(zip(_gfinger.OUTPUTS["finger_side"],
                   _gfinger.finger_side(0.0, 0.0, q2, l1, l2, *_on_links(hand))))
    rotor = np.where(np.asarray(hand["rotor_armature"]) != 0.0, hand["rotor_inertia"], 0.0)
    return out["M11"] + rotor, out["M12"], out["M22"] + rotor


def _jacobian(q1, q2, l1, l2):
    """The tip point's Jacobian in the plane (eq 11 differentiated): rows X, Y, columns
    (root, tip)."""
    c1, s1 = np.cos(q1), np.sin(q1)
    c12, s12 = np.cos(q1 + q2), np.sin(q1 + q2)
    return (l1 * c1 + l2 * c12, l2 * c12), (-l1 * s1 - l2 * s12, -l2 * s12)


def _on_links(hand):
    rotor = np.where(np.asarray(hand["rotor_armature"]) != 0.0, 0.0, hand["rotor_inertia"])
    return (hand["link_radius"], hand["housing_mass"], hand["housing_inertia"],
            hand["root_link_mass"], hand["tip_link_mass"], rotor)


def _tip(q1, q2, base, l1, l2):
    return (-base + l1 * np.sin(q1) + l2 * np.sin(q1 + q2),
            l1 * np.cos(q1) + l2 * np.cos(q1 + q2))


@dataclass(frozen=True)
class CompliantBallModel:
    """The ``compliant`` model (module docstring): the contact integrated over its time."""

    name: str = "compliant"
    description: str = ("the knock over its contact time (contact.duration): a Kelvin-Voigt "
                        "normal force and Coulomb friction between the spinning ball and the "
                        "finger's own dynamics, its clipped servo pushing on")
    has_stick: bool = True

    def sensitivity(self, *args: Any) -> Sequence[Any] | None:
        return None  # not derived symbolically

    def geometry(self, *args: Any) -> Sequence[Any]:
        """The outputs that do not depend on the impact (the contact's place, the
        velocities before): the derived ones. Enough to tell a valid contact."""
        from .models import GENERATED_ARGS

        return _gball.knock_paper(*args[:len(GENERATED_ARGS)])

    def knock(self, *args: Any) -> Sequence[Any]:
        from .models import ARGS, GENERATED_ARGS, OUTPUTS

        a = dict(zip(ARGS, args))
        g = dict(zip(OUTPUTS, _gball.knock_paper(*args[:len(GENERATED_ARGS)])))
        shape = np.broadcast_shapes(*(np.shape(v) for v in args), np.shape(g["theta"]))
        out = _integrate({k: np.broadcast_to(np.asarray(v, dtype=float), shape).ravel()
                          for k, v in a.items()},
                         np.broadcast_to(np.asarray(g["ball_y"], dtype=float), shape).ravel())
        g.update({k: v.reshape(shape) for k, v in out.items()})
        return [g[name] for name in OUTPUTS]


def _integrate(a: dict, ball_y: np.ndarray) -> dict:
    """The contact for flat arrays of the model's arguments (``a``) and the ball's height at
    first touch; the outputs that differ from the geometry's."""
    n = ball_y.size
    hand = {k: a[k] for k in _finger.HAND_ARGS}
    M, R, kk, r, mu, e = a["M"], a["R"], a["k"], a["tip_radius"], a["mu"], a["e"]
    l1, l2, base = a["l1"], a["l2"], a["base"]
    q = np.stack([a["q1"], np.full(n, math.pi / 2)])
    qd = np.stack([a["speed"], np.zeros(n)])
    b = np.stack([-a["D"], ball_y])
    u = np.stack([np.zeros(n), -a["V"]])
    spin = np.zeros(n)
    ok = np.isfinite(ball_y)
    b = np.where(ok, b, 0.0)
    # the servo: gains from the contact posture, the root's reference moving on
    m11, m12, m22 = _block(q[1], l1, l2, hand)
    w_s = 2.0 * math.pi * a["servo_hz"]
    kp = np.stack([m11, m22]) * w_s**2
    kd = 2.0 * np.stack([m11, m22]) * w_s
    q_ref0, qd_ref = q.copy(), qd.copy()
    # the spring-damper from the reduced mass along the first normal
    th = np.arctan2(b[0] - _tip(q[0], q[1], base, l1, l2)[0],
                    b[1] - _tip(q[0], q[1], base, l1, l2)[1])
    W_nn = _finger.knock_mobility(q[0], th, r, l1, l2, *hand.values())[2]
    m_star = 1.0 / (1.0 / M + W_nn)
    values, which = np.unique(np.clip(e, 0.01, 1.0), return_inverse=True)
    zt = np.array([damping_ratio(float(x)) for x in values])
    zeta, tau = zt[which, 0], zt[which, 1]
    w_n = tau / a["duration"]
    k_c, c_c = m_star * w_n**2, 2.0 * zeta * m_star * w_n
    dt = a["duration"] / STEPS
    P_n, P_t = np.zeros(n), np.zeros(n)
    touching = ok.copy()
    stuck = np.zeros(n, dtype=bool)
    t = 0.0
    for step in range(20 * STEPS):
        if not touching.any():
            break
        m11, m12, m22 = _block(q[1], l1, l2, hand)
        jx, jz = _jacobian(q[0], q[1], l1, l2)
        px, py = _tip(q[0], q[1], base, l1, l2)
        dx, dy = b[0] - px, b[1] - py
        dist = np.hypot(dx, dy)
        nx, ny = dx / dist, dy / dist
        tx, ty = ny, -nx
        delta = R + r - dist
        # Jacobian of the finger's material contact point, rows (t, n), columns (root, tip)
        Jt = [tx * jx[j] + ty * jz[j] + r for j in (0, 1)]
        Jn = [nx * jx[j] + ny * jz[j] for j in (0, 1)]
        det = m11 * m22 - m12 * m12
        inv = ((m22 / det, -m12 / det), (-m12 / det, m11 / det))

        def minv(x0, x1):
            return inv[0][0] * x0 + inv[0][1] * x1, inv[1][0] * x0 + inv[1][1] * x1

        a_t, a_n = minv(Jt[0], Jt[1]), minv(Jn[0], Jn[1])
        W_tt = Jt[0] * a_t[0] + Jt[1] * a_t[1]
        W_tn = Jt[0] * a_n[0] + Jt[1] * a_n[1]
        vf_t = Jt[0] * qd[0] + Jt[1] * qd[1]
        vf_n = Jn[0] * qd[0] + Jn[1] * qd[1]
        c_n = u[0] * nx + u[1] * ny - vf_n
        c_t = u[0] * tx + u[1] * ty + R * spin - vf_t
        # the servo's torque over the step moves the contact point too
        tau = np.clip(kp * (q_ref0 + qd_ref * t - q) + kd * (qd_ref - qd),
                      -a["torque_limit"], a["torque_limit"])
        ds = minv(tau[0] * dt, tau[1] * dt)
        c_t_servo = -(Jt[0] * ds[0] + Jt[1] * ds[1])
        force = k_c * np.maximum(delta, 0.0) - c_c * c_n
        active = touching & ((force > 0.0) | (step == 0))
        p_n = np.where(active, np.maximum(force, 0.0) * dt, 0.0)
        K_tt = W_tt + (1.0 + 1.0 / kk) / M
        p_stick = -(c_t + c_t_servo + W_tn * p_n) / K_tt
        cone = mu * np.abs(p_n)
        p_t = np.where(active, np.clip(p_stick, -cone, cone), 0.0)
        stuck = np.where(active, np.abs(p_stick) <= cone, stuck)
        # the impulse on the ball (p_t along t, p_n along n); the finger gets its opposite
        u = u + np.where(active, np.stack([p_n * nx + p_t * tx, p_n * ny + p_t * ty]) / M, 0.0)
        spin = spin + np.where(active, p_t / (kk * M * R), 0.0)
        gen = (tau[0] * dt - Jt[0] * p_t - Jn[0] * p_n, tau[1] * dt - Jt[1] * p_t - Jn[1] * p_n)
        dq = minv(*gen)
        qd = qd + np.where(touching, np.stack(dq), 0.0)
        b = b + np.where(touching, u * dt, 0.0)
        q = q + np.where(touching, qd * dt, 0.0)
        P_n, P_t = P_n + p_n, P_t + p_t
        touching = active
        t += dt
    nan = np.where(ok, 1.0, np.nan)
    return {"u_out_x": u[0] * nan, "u_out_y": u[1] * nan, "impulse_n": P_n * nan,
            "impulse_t": P_t * nan, "spin": spin * nan, "stick": stuck.astype(float),
            "alpha": np.arctan2(u[1], u[0]) * nan}
