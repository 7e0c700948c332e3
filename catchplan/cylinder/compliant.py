r"""The strike as contacts of finite duration: the ``compliant`` cylinder model.

The impulse models (:mod:`.models`) end the strike in an instant. Here each striker's
contact lasts about ``cylinder.duration``, and all that time the finger's own dynamics and
its servo act:

* the cylinder: a rigid body of mass m and inverse inertia :math:`W_c` (world axes), free
  in all six directions, its contact points and normals those of :func:`.geometry.geometry`
  (the posture held over the millisecond: the cylinder turns by about 1 deg in it);
* each striker (F1 = M, F2 = L facing it; :func:`.strike.striker_chains`): its joints'
  speeds :math:`\dot q` with the derived mass matrix M and contact-point Jacobian
  :math:`J_c` at the hit posture, driven by the simulator's servo :math:`\tau =
  \mathrm{clip}(K_p (q_{ref} - q) + K_d (\dot q_{ref} - \dot q), \pm\tau_{max})`,
  :math:`K_p = M_{ii}\omega_s^2`, :math:`K_d = 2 M_{ii}\omega_s` (``hand.servo_hz``,
  ``hand.torque_limit``): the root's reference moves on at the strike's root speed, the
  other joints hold. The root speed before is the one whose contact-point velocity is
  nearest the given tip velocity;
* each contact: a Kelvin--Voigt normal force :math:`F_n = \max(0, k\delta + c\dot\delta)`
  on the overlap :math:`\delta` (it pushes, never pulls), with k and c such that a contact
  of the pair's reduced normal mass lasts ``cylinder.duration`` and rebounds with
  ``cylinder.e`` (:func:`catchplan.ball.compliant.damping_ratio`, the same law as the
  ball's, a restitution below 0.01 taken as 0.01); Coulomb friction applied per step as
  the impulse that stops the contact's slip, clipped to the cone :math:`\mu P_n` (stick
  is exact, for any step).

Semi-implicit Euler with :data:`STEPS` steps per contact duration (converged to 0.5 %), the
two contacts in turn within a step, until both have separated; the step loop's arithmetic
is on Python floats (:class:`_Contact`), twice as fast as numpy's on 3-vectors. No gravity during the
contact, and the finger's velocity-product terms left out, as in the ball's model. One
frictionless contact without servo torque rebounds exactly as the rigid law through the
same mobility, ``chain``'s (a test); with two contacts, friction and the servo it differs.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..numerics.kelvin_voigt import damping_ratio
from ..params import Params
from ..numerics.small import rows
from .contact import Strike, bodies, _skew, cylinder_block, level_tips
from .geometry import check_theta
from .models import CYLINDER_MODELS, CoulombModel, _no_strike
from .strike import root_index, striker_chains

#: Integration steps per contact duration.
STEPS = 200
#: The integration stops after this many contact durations whatever the contacts do.
MAX_DURATIONS = 6.0


@dataclass
class _Striker:
    """One finger during the strike: its chain, speeds, servo and contact (the posture's
    matrices found once: it is held over the contact)."""

    n: np.ndarray  # the contact normal into the cylinder (3,)
    R: np.ndarray  # [rho]x, rho the contact point from the cylinder's centre (3, 3)
    WR: np.ndarray  # W_c [rho]x: the cylinder's turn per impulse at the contact (3, 3)
    J: np.ndarray  # contact-point Jacobian (3, k)
    G: np.ndarray  # M^-1 J^T: joint speeds per impulse at the contact (k, 3)
    Minv: np.ndarray  # inverse mass matrix (k, k)
    K: np.ndarray  # the contact's inverse inertia, cylinder and finger (3, 3)
    stop: np.ndarray  # (T K T^T)^-1 T: the tangential impulse that stops a slip (2, 3)
    T: np.ndarray  # tangent basis, rows (2, 3)
    qd: np.ndarray  # joint speeds (k,)
    drift: np.ndarray  # the given tip velocity less the root's share of it (3,)
    qd_ref: np.ndarray  # the servo's reference speeds (k,)
    err: np.ndarray  # q - q_ref (k,)
    kp: np.ndarray
    kd: np.ndarray
    k: float = 0.0  # spring [N/m]
    c: float = 0.0  # damper [N s/m]
    delta: float = 0.0  # overlap [m]
    touched: bool = False
    P: np.ndarray = field(default_factory=lambda: np.zeros(3))  # impulse on the cylinder


def _striker(M: np.ndarray, J: np.ndarray, root: int, v_tip: np.ndarray, n, rho, T,
             mass: float, Wc: np.ndarray, servo_w: float) -> _Striker:
    """A striker moving its root at the speed whose contact velocity is nearest ``v_tip``,
    its servo tracking that speed; the rest of ``v_tip`` (``drift``) moves the contact on
    unchanged, so the velocity before is ``v_tip`` exactly."""
    col = J[:, root]
    qd = np.zeros(M.shape[0])
    qd[root] = float(col @ v_tip) / float(col @ col)
    diag = np.diag(M)
    Minv = np.linalg.inv(M)
    rho = np.asarray(rho, float)
    R = _skew(rho)
    K = cylinder_block(rho, rho, Wc, mass) + J @ Minv @ J.T
    stop = np.linalg.solve(T @ K @ T.T, T)
    return _Striker(np.asarray(n, float), R, Wc @ R, J, Minv @ J.T, Minv, K, stop,
                    T, qd, np.asarray(v_tip, float) - J @ qd, qd.copy(), np.zeros_like(qd),
                    diag * servo_w ** 2,
                    2.0 * diag * servo_w)


def _springs(strikers: Sequence[_Striker], e: float, duration: float) -> None:
    """Each contact's k and c: its reduced normal mass rebounds with ``e`` after ``duration``."""
    zeta, tau = damping_ratio(e)
    wn = tau / duration
    for s in strikers:
        m_red = 1.0 / float(s.n @ s.K @ s.n)
        s.k, s.c = m_red * wn * wn, 2.0 * zeta * m_red * wn


@dataclass
class _Cylinder:
    v: np.ndarray  # centre's velocity (3,)
    w: np.ndarray  # angular velocity (3,)
    mass: float


def _mv(A: Sequence[Sequence[float]], x: Sequence[float]) -> list[float]:
    """A x, for any length of x."""
    return [sum(map(operator.mul, row, x)) for row in A]


class _Contact:
    """One striker's contact as the step loop runs it: its matrices as rows of floats,
    its state (joint speeds, servo error, overlap, impulse) as lists."""

    def __init__(self, s: _Striker):
        self.s = s
        self.n, self.drift = s.n.tolist(), s.drift.tolist()
        self.R, self.WR, self.J, self.G = rows(s.R), rows(s.WR), rows(s.J), rows(s.G)
        self.Minv, self.stop, self.TT = rows(s.Minv), rows(s.stop), rows(s.T.T)
        self.Kn = _mv(rows(s.K), self.n)
        self.kp, self.kd, self.qd_ref = s.kp.tolist(), s.kd.tolist(), s.qd_ref.tolist()
        self.qd, self.err, self.P = s.qd.tolist(), s.err.tolist(), s.P.tolist()
        self.delta, self.touched = s.delta, s.touched
        self.k, self.c = s.k, s.c

    def velocity(self, v: list[float], w: list[float]) -> list[float]:
        """The cylinder's material point less the finger's, at the contact."""
        w0, w1, w2 = w
        qd, mul = self.qd, operator.mul
        return [vi - (r[0] * w0 + r[1] * w1 + r[2] * w2) - sum(map(mul, j, qd)) - d
                for vi, r, j, d in zip(v, self.R, self.J, self.drift)]

    def step(self, v: list[float], w: list[float], mass: float, mu: float, dt: float) -> None:
        """One step of the contact (the spring's normal impulse, then friction's), the
        cylinder's ``v`` and ``w`` changed in place."""
        u0, u1, u2 = self.velocity(v, w)
        n0, n1, n2 = self.n
        rate = -(n0 * u0 + n1 * u1 + n2 * u2)  # the overlap's rate
        self.delta += rate * dt
        if self.delta <= 0.0:
            return
        self.touched = True
        Pn = max(0.0, self.k * self.delta + self.c * rate) * dt
        if Pn == 0.0:
            return
        # the impulse that stops the slip ... or the cone's edge
        Kn = self.Kn
        x0, x1, x2 = u0 + Kn[0] * Pn, u1 + Kn[1] * Pn, u2 + Kn[2] * Pn
        s0, s1 = self.stop
        Pt0 = -(s0[0] * x0 + s0[1] * x1 + s0[2] * x2)
        Pt1 = -(s1[0] * x0 + s1[1] * x1 + s1[2] * x2)
        size = math.hypot(Pt0, Pt1)
        if size > mu * Pn:
            f = mu * Pn / size
            Pt0, Pt1 = Pt0 * f, Pt1 * f
        # P = n Pn + T^T Pt (T^T's rows summed as sum() does, from 0)
        t0, t1, t2 = self.TT
        P0 = n0 * Pn + (0 + t0[0] * Pt0 + t0[1] * Pt1)
        P1 = n1 * Pn + (0 + t1[0] * Pt0 + t1[1] * Pt1)
        P2 = n2 * Pn + (0 + t2[0] * Pt0 + t2[1] * Pt1)
        r0, r1, r2 = self.WR
        w[0] += r0[0] * P0 + r0[1] * P1 + r0[2] * P2
        w[1] += r1[0] * P0 + r1[1] * P1 + r1[2] * P2
        w[2] += r2[0] * P0 + r2[1] * P1 + r2[2] * P2
        v[0] += P0 / mass
        v[1] += P1 / mass
        v[2] += P2 / mass
        acc = self.P
        acc[0] += P0
        acc[1] += P1
        acc[2] += P2
        self.qd = [q - (g[0] * P0 + g[1] * P1 + g[2] * P2) for q, g in zip(self.qd, self.G)]

    def servo(self, lim: float, dt: float) -> None:
        """One step of the joint servo, its torque clipped to +-``lim``."""
        tau = [min(lim, max(-lim, -kp * e + kd * (r - q)))
               for kp, e, kd, r, q in zip(self.kp, self.err, self.kd, self.qd_ref, self.qd)]
        mul = operator.mul
        self.qd = [q + sum(map(mul, m, tau)) * dt for q, m in zip(self.qd, self.Minv)]
        self.err = [e + (q - r) * dt for e, q, r in zip(self.err, self.qd, self.qd_ref)]

    def opening(self, v: list[float], w: list[float]) -> bool:
        """Whether the contact has touched, is open again and opening."""
        if not (self.touched and self.delta <= 0.0):
            return False
        u = self.velocity(v, w)
        return self.n[0] * u[0] + self.n[1] * u[1] + self.n[2] * u[2] >= 0.0

    def store(self) -> None:
        """The state back on the striker."""
        s = self.s
        s.qd, s.err, s.P = np.array(self.qd), np.array(self.err), np.array(self.P)
        s.delta, s.touched = self.delta, self.touched


def integrate(theta: float, p: Params, tip_velocities: Sequence[np.ndarray | None],
              v_cyl=(0.0, 0.0, 0.0), D: float | None = None, chains=None,
              elevation=(0.0, 0.0), duration: float | None = None,
              torque_limit: float | None = None,
              starts: tuple[float, float] | None = None) -> Strike:
    """The ``compliant`` strike: F1's and F2's tip velocities (x, y, z) [m/s] as they touch
    (None: that finger absent), the cylinder's velocity before (not spinning); the cylinder
    frame of docs/design.md. ``chains``: :func:`.strike.striker_chains` (found if not given);
    ``elevation``: each contact's, as :func:`.contact.contact_solve` takes it.
    ``duration`` [s] and ``torque_limit`` [N m] default to ``cylinder.duration`` and
    ``hand.torque_limit`` (0: no servo); ``starts`` [s], per finger, when its contact
    begins (None: both at once, as every plan strikes)."""
    th = abs(check_theta(theta))
    c = p.cylinder
    duration = c.duration if duration is None else duration
    lim = p.hand.torque_limit if torque_limit is None else torque_limit
    b = bodies(th, p, tip_velocities, v_cyl, D, (0.0, 0.0), elevation)
    chains = striker_chains(th, p) if chains is None else chains
    w_s = 2.0 * math.pi * p.hand.servo_hz
    strikers = {i: _striker(chains[i][0], chains[i][1], root_index(i),
                            np.asarray(tip_velocities[i], float), b.normals[i], b.rho[i],
                            b.basis(i)[1:], c.mass, b.W, w_s) for i in b.active}
    cyl = _Cylinder(np.asarray(v_cyl, float), np.zeros(3), c.mass)
    _springs(list(strikers.values()), c.e, duration)
    _run(list(strikers.values()), cyl, c.mu, lim, duration / STEPS,
         None if starts is None else [starts[i] for i in strikers])
    P = [strikers[i].P if i in strikers else np.zeros(3) for i in (0, 1)]
    return Strike("compliant", float(-cyl.w[2]),
                  (float(np.linalg.norm(P[0])), float(np.linalg.norm(P[1]))),
                  (float(P[0] @ b.normals[0]), float(P[1] @ b.normals[1])),
                  cyl.v - np.asarray(v_cyl, float), ("compliant",) * len(strikers))


def _run(strikers: Sequence[_Striker], cyl: _Cylinder, mu: float, lim: float,
         dt: float, starts: Sequence[float] | None = None) -> None:
    """Step the contacts, then the servos, until every contact has separated. ``starts``
    [s]: when each striker's contact begins (a probe's staggered strikes; None: all at
    once); a striker does nothing before its start."""
    if not strikers:
        return
    contacts = [_Contact(s) for s in strikers]
    v, w = cyl.v.tolist(), cyl.w.tolist()
    late = 0 if starts is None else int(max(starts) / dt) + 1
    for k in range(int(MAX_DURATIONS * STEPS) + late):
        live = contacts if starts is None else [c for c, t0 in zip(contacts, starts)
                                                if k * dt >= t0 - 1e-12]
        for c in live:
            c.step(v, w, cyl.mass, mu, dt)
        for c in live:
            c.servo(lim, dt)
        if len(live) == len(contacts) and all(c.opening(v, w) for c in contacts):
            break
    for c in contacts:
        c.store()
    cyl.v, cyl.w = np.array(v), np.array(w)


@dataclass(frozen=True)
class CompliantModel(CoulombModel):
    """The ``compliant`` model (module docstring): both contacts integrated over their time."""

    def fingers(self, theta: float, p: Params) -> dict | None:
        """The strikers' chains (:func:`.strike.striker_chains`); None where the simulated
        finger cannot reach the strike (no chain to take it)."""
        chains = striker_chains(theta, p)
        return ({"chains": chains} if all(np.isfinite(m).all() for c in chains for m in c)
                else None)

    def strike(self, theta: float, p: Params, speed: float, fall: float | None = None,
               D: float | None = None) -> Strike:
        fingers = self.fingers(theta, p)
        if fingers is None:
            return _no_strike(self.name)
        fall = p.drop.speed if fall is None else fall
        return integrate(theta, p, level_tips(speed), (0.0, 0.0, -fall), D, **fingers)

    def strike_with(self, theta, p, v1, v2, fall, elevation=(0.0, 0.0),
                    stagger=0.0) -> Strike:
        """Both contacts from the same instant, whatever ``stagger``."""
        fingers = self.fingers(theta, p)
        if fingers is None:
            return _no_strike(self.name)
        return integrate(theta, p, (v1, v2), (0.0, 0.0, -fall), elevation=elevation,
                         **fingers)


CYLINDER_MODELS.register(CompliantModel(
    "compliant", "both contacts over their time (cylinder.duration): Kelvin-Voigt, Coulomb "
                 "friction, each striker's chain and its clipped servo pushing on"))
