r"""Turning a falling cylinder into the grasp (paper sec. IV), in numbers.

F1 and F2 strike the cylinder at the same instant from opposite sides (cylinder frame of
DESIGN.md: F1 on x = -D/2 pushing +y, F2 on x = +D/2 pushing -y, D =
``hand.finger_interval``); the couple turns its axis clockwise, from :math:`\theta > 0`
toward the grasp orientation :math:`\theta = 0` (the axis along the F1-F2 line, both side
fingers on its long sides, F3 closing against them). For :math:`\theta < 0` the strategy
is mirrored (F1 and F2 swap sides) and every number is that of :math:`|\theta|`.

Impact models, registered by name in :data:`CYLINDER_MODELS`:

* ``paper``, ``push``, ``normal`` -- the angular impulse of given impulses P1, P2 under the
  three forms derived in :mod:`catchplan.derive.cylinder` (generated code);
* ``coulomb`` -- both contacts solved together: Newton restitution on each normal,
  Coulomb friction in each tangent plane (along the axis and vertical) opposing the
  contact point's full 3-D slip, sticking where the cone allows, the cylinder's six
  degrees of freedom (and so its rotation during the strike) coupling the two contacts
  through its inverse inertia. The two contacts are solved together as a small
  complementarity problem: each contact's exact Coulomb impulse given the other's
  (:func:`_single_contact`: none, sticking inside the cone, or slipping on the cone
  against the slip that remains), iterated to the common fixed point (relaxed sweeps, then
  a quasi-Newton root of J = sweep(J)). Both contacts are updated from the same previous
  iterate, so the answer does not depend on their order (a test swaps them). Where the
  squeeze between the contacts lies inside both cones, rigid fingers wedge the cylinder
  and :class:`Jammed` is raised: the impulses then depend on the fingers' compliance.

Omega is :math:`-\dot\theta` [rad/s], positive toward the grasp for :math:`\theta > 0`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._generated import cylinder as _g
from .errors import CatchplanError
from .models import Registry
from .params import Params


class BadAngle(CatchplanError):
    """An axis angle at or beyond +-90 deg."""


class Jammed(CatchplanError):
    """Rigid fingers wedge the cylinder: the squeeze between the contacts lies inside both
    friction cones, so the impulses are not determined by rigid-body mechanics."""


def squeeze_angle(theta: float, p: Params, D: float | None = None, g=(0.0, 0.0)) -> float:
    """Angle [rad] between the line joining the two contact points and their normals."""
    geo = geometry(theta, p, D, g)
    d = geo.p2 - geo.p1
    nn = np.array([-math.sin(geo.theta), math.cos(geo.theta)])
    return math.acos(min(1.0, abs(d @ nn) / np.linalg.norm(d)))


def check_theta(theta: float) -> float:
    if not math.isfinite(theta) or abs(theta) >= math.pi / 2:
        raise BadAngle(f"theta={math.degrees(theta):g} deg is out of range; valid range (-90, 90) deg")
    return theta


# --- geometry ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Geometry:
    """Contact geometry at axis angle theta (>= 0 after mirroring) [m]."""

    theta: float
    a: float  # F1's contact from G along the axis
    b: float  # F2's contact from G along the axis
    p1: np.ndarray  # contact points (x, y) in the cylinder frame
    p2: np.ndarray
    on_cylinder: bool  # both contacts on the side surface (|s| <= L/2)


def geometry(theta: float, p: Params, D: float | None = None, g=(0.0, 0.0)) -> Geometry:
    th = abs(check_theta(theta))
    c = p.cylinder
    D = p.hand.finger_interval if D is None else D
    out = dict(zip(_g.OUTPUTS["strike_normal"],
                   _g.strike_normal(th, D, c.radius, p.finger.tip_radius, c.length, c.mass,
                                    g[0], g[1], 0.0, 0.0)))
    a, b = float(out["a"]), float(out["b"])
    return Geometry(th, a, b, np.array([out["p1_x"], out["p1_y"]], float),
                    np.array([out["p2_x"], out["p2_y"]], float),
                    bool(max(a, b) <= c.length / 2 and min(a, b) >= -c.length / 2))


# --- strikes ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Strike:
    """Outcome of one simultaneous strike by F1 and F2."""

    model: str
    omega: float  # rad/s toward the grasp
    impulse: tuple[float, float]  # |J| of F1 and F2 [N s]
    impulse_n: tuple[float, float]  # normal components [N s]
    v_G: np.ndarray  # change of the centre's velocity (x, y, z) [m/s]
    mode: tuple[str, ...] = ()  # coulomb: stick/slip per contact

    @property
    def omega_per_impulse(self) -> float:
        """omega / mean |J| [rad/s per N s]."""
        m = 0.5 * (self.impulse[0] + self.impulse[1])
        return self.omega / m if m > 0 else math.nan


def effective_mass(theta: float, p: Params, D: float | None = None) -> float:
    """The mass [kg] that turns the normal approach speed at each contact into the normal
    impulse of a symmetric, frictionless two-finger strike: J_n = (1 + e) m_eff v_n.

    It includes the cylinder's rotation (both impulses turn it the same way).
    """
    s = _contact_solve(theta, p, speeds=(1.0, 1.0), fall=0.0, mu=0.0, e=0.0, D=D,
                       inv_m_finger=_inv_mass(p))
    return s.impulse_n[0] / (1.0 * math.cos(abs(theta)))


@dataclass(frozen=True)
class ImpulseModel:
    """A model that gives omega from the impulses alone (generated from the derivation)."""

    name: str
    description: str
    function: object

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


@dataclass(frozen=True)
class CoulombModel:
    name: str
    description: str

    def strike(self, theta: float, p: Params, speed: float, fall: float | None = None,
               D: float | None = None) -> Strike:
        fall = p.drop.speed if fall is None else fall
        return _contact_solve(theta, p, (speed, speed), fall, p.cylinder.mu, p.cylinder.e, D,
                              inv_m_finger=_inv_mass(p))

    def omega_per_impulse(self, theta: float, p: Params, D: float | None = None,
                          speed: float | None = None, fall: float | None = None) -> float:
        """omega / |J| for a strike at ``speed`` (default: the finger's top tip speed)."""
        speed = tip_speed_max(p) if speed is None else speed
        return self.strike(theta, p, speed, fall, D).omega_per_impulse


CYLINDER_MODELS: Registry = Registry("cylinder impact model")
CYLINDER_MODELS.register(CoulombModel(
    "coulomb", "restitution on each normal, Coulomb friction against the 3-D slip, both "
               "contacts solved together with the cylinder's rotation"))
CYLINDER_MODELS.register(ImpulseModel(
    "paper", "eq 14-15 as printed: push impulse with arm a cos(theta)", _g.strike_paper))
CYLINDER_MODELS.register(ImpulseModel(
    "normal", "frictionless: impulse along the contact normal, arm a", _g.strike_normal))
CYLINDER_MODELS.register(ImpulseModel(
    "push", "push impulse at the true contact point, arm D/2 + r sin(theta)", _g.strike_push))
DEFAULT_CYLINDER_MODEL = "coulomb"


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def contact_solve(theta: float, p: Params, tip_velocities: Sequence[np.ndarray | None],
                  v_cyl=(0.0, 0.0, 0.0), mu: float | None = None, e: float | None = None,
                  D: float | None = None, g=(0.0, 0.0), inv_m_finger: float = 0.0) -> Strike:
    """The ``coulomb`` strike for arbitrary 3-D tip velocities (None: that finger absent).

    ``tip_velocities[i]`` is finger i's velocity (x, y, z) at its contact [m/s];
    ``v_cyl`` the cylinder's velocity before (it is not spinning). The cylinder frame of
    DESIGN.md with z up. Returns omega toward the grasp, the impulses and the mode.
    """
    th = abs(check_theta(theta))
    c = p.cylinder
    mu = c.mu if mu is None else mu
    e = c.e if e is None else e
    geo = geometry(th, p, D, g)
    ax = np.array([math.cos(th), math.sin(th), 0.0])
    nn = np.array([-math.sin(th), math.cos(th), 0.0])
    zz = np.array([0.0, 0.0, 1.0])
    Iax = 0.5 * c.mass * c.radius**2
    It = c.inertia
    W = np.outer(ax, ax) / Iax + (np.outer(nn, nn) + np.outer(zz, zz)) / It
    G3 = np.array([g[0], g[1], 0.0])
    rho = [np.append(geo.p1, 0.0) - G3, np.append(geo.p2, 0.0) - G3]
    normals = [nn, -nn]  # into the cylinder
    active = [i for i, v in enumerate(tip_velocities) if v is not None]
    u0 = {}
    for i in active:
        u0[i] = np.asarray(v_cyl, float) - np.asarray(tip_velocities[i], float)
    active = [i for i in active if normals[i] @ u0[i] < 0]  # approaching only
    if len(active) == 2 and inv_m_finger == 0 and mu > 0:
        ang = squeeze_angle(th, p, D, g)
        if math.tan(ang) <= mu * (1 + 1e-6):
            raise Jammed(f"theta={math.degrees(th):g} deg, mu={mu:g}: rigid fingers wedge the "
                         f"cylinder (the squeeze between the contacts is {math.degrees(ang):.1f} "
                         f"deg off their normals, inside the {math.degrees(math.atan(mu)):.1f} "
                         f"deg friction cone); give finger.effective_mass a finite value")
    if not active:
        return Strike("coulomb", 0.0, (0.0, 0.0), (0.0, 0.0), np.zeros(3), ())
    n = len(active)
    K = np.zeros((3 * n, 3 * n))
    for a_, i in enumerate(active):
        for b_, j in enumerate(active):
            blk = np.eye(3) / c.mass - _skew(rho[i]) @ W @ _skew(rho[j])
            if i == j:
                blk = blk + inv_m_finger * np.eye(3)
            K[3 * a_:3 * a_ + 3, 3 * b_:3 * b_ + 3] = blk
    basis = {i: np.array([normals[i], ax, zz]) for i in active}  # rows: n, t_axis, t_z
    u = np.concatenate([u0[i] for i in active])
    # Two rigid contacts can squeeze the cylinder between them without moving it: where
    # that squeeze lies inside both friction cones the impulses are indeterminate. A
    # compliance of 1e-6 of the stiffest contact's (as if the fingers were 1e6 times as
    # heavy as the cylinder feels) picks the least-squeezing answer and changes nothing else
    # measurably.
    cfm = 1e-6 * max(K[k, k] for k in range(3 * n))
    K = K + cfm * np.eye(3 * n)
    # block Jacobi over the contacts: each contact's exact Coulomb impulse given the
    # others' from the previous sweep, half a step at a time (symmetric in the contacts)
    Kl = {(a_, b_): basis[i] @ K[3 * a_:3 * a_ + 3, 3 * b_:3 * b_ + 3] @ basis[j].T
          for a_, i in enumerate(active) for b_, j in enumerate(active)}
    ul = [basis[i] @ u[3 * a_:3 * a_ + 3] for a_, i in enumerate(active)]
    scale = max(1e-12, max(abs(x[0]) for x in ul) / max(Kl[(k, k)][0, 0] for k in range(n)))

    def sweep(flat):
        Jl = flat.reshape(n, 3)
        out = []
        for a_ in range(n):
            w = ul[a_] + sum(Kl[(a_, b_)] @ Jl[b_] for b_ in range(n) if b_ != a_)
            out.append(_single_contact(Kl[(a_, a_)], w, -e * ul[a_][0], mu))
        return np.concatenate(out)

    # a few relaxed sweeps, then the fixed point J = sweep(J) by a quasi-Newton root
    # (the residual is piecewise smooth); the relaxed sweeps again if that fails
    flat = np.zeros(3 * n)
    for _ in range(10):
        flat = flat + 0.5 * (sweep(flat) - flat)
    if n > 1:
        from scipy.optimize import root

        sol = root(lambda x: (sweep(x) - x) / scale, flat, method="hybr", options={"xtol": 1e-14})
        if np.linalg.norm(sweep(sol.x) - sol.x) < 1e-11 * scale:
            flat = sol.x
        else:
            for _ in range(20000):
                nxt = sweep(flat)
                change = np.linalg.norm(nxt - flat)
                flat = flat + 0.2 * (nxt - flat)
                if change < 1e-12 * scale:
                    break
            else:
                raise RuntimeError("the cylinder strike's contact impulses did not converge")
    else:
        flat = sweep(flat)
    Jl = list(flat.reshape(n, 3))
    J = np.concatenate([basis[i].T @ Jl[a_] for a_, i in enumerate(active)])
    mode = []
    for a_ in range(n):
        jn, jt = Jl[a_][0], Jl[a_][1:]
        mode.append("stick" if jn > 0 and np.linalg.norm(jt) < mu * jn * (1 - 1e-7) else "slip")
    dv = sum(J[3 * a_:3 * a_ + 3] for a_ in range(n)) / c.mass
    dw = W @ sum(np.cross(rho[i], J[3 * a_:3 * a_ + 3]) for a_, i in enumerate(active))
    mags = [0.0, 0.0]
    norms = [0.0, 0.0]
    modes = ["none", "none"]
    for a_, i in enumerate(active):
        Jl = basis[i] @ J[3 * a_:3 * a_ + 3]
        mags[i] = float(np.linalg.norm(Jl))
        norms[i] = float(Jl[0])
        modes[i] = mode[a_]
    return Strike("coulomb", float(-dw[2]), tuple(mags), tuple(norms), dv, tuple(modes))


def _single_contact(K: np.ndarray, w: np.ndarray, b_n: float, mu: float) -> np.ndarray:
    """Exact Coulomb impulse at one contact, in its basis (n, t1, t2).

    ``K`` is the contact's 3x3 inverse inertia, ``w`` its relative velocity before this
    impulse, ``b_n`` the normal velocity restitution asks for. Either no impulse (already
    separating), a sticking impulse inside the cone, or a slipping one on the cone whose
    tangential part opposes the slip that remains after it (found by scanning the slip
    direction and bisecting where it agrees with the resulting slip).
    """
    if w[0] >= b_n:
        return np.zeros(3)
    J = np.linalg.solve(K, np.array([b_n - w[0], -w[1], -w[2]]))
    if J[0] >= 0 and np.hypot(J[1], J[2]) <= mu * J[0]:
        return J
    if mu == 0:
        return np.array([(b_n - w[0]) / K[0, 0], 0.0, 0.0])

    def at(phi):
        """Slip direction(s) phi -> normal impulse, impulse, remaining slip (vectorized)."""
        phi = np.asarray(phi, dtype=float)
        d = np.stack([np.cos(phi), np.sin(phi)], -1)
        jn = (b_n - w[0]) / (K[0, 0] - mu * d @ K[0, 1:])
        Jc = np.concatenate([jn[..., None], -mu * jn[..., None] * d], -1)
        ut = w[1:] + Jc @ K[1:].T
        return d, jn, Jc, ut

    def mismatch(phi):
        d, _, _, ut = at(phi)
        return d[..., 0] * ut[..., 1] - d[..., 1] * ut[..., 0]

    phis = np.linspace(0.0, 2 * math.pi, 361)
    g = mismatch(phis)
    best = None
    for k in np.flatnonzero((g[:-1] == 0) | (g[:-1] * g[1:] < 0)):
        lo, hi = phis[k], phis[k + 1]
        glo = g[k]
        for _ in range(52):
            mid = 0.5 * (lo + hi)
            gm = float(mismatch(mid))
            if glo * gm <= 0:
                hi = mid
            else:
                lo, glo = mid, gm
        d, jn, Jc, ut = (x[()] if np.ndim(x) == 0 else x for x in at(0.5 * (lo + hi)))
        if True:
            if jn >= 0 and d @ ut > 0:
                energy = Jc @ K @ Jc + 2 * Jc @ w
                if best is None or energy < best[0]:
                    best = (energy, Jc)
    if best is None:
        raise RuntimeError("no consistent slipping impulse at a cylinder contact")
    return best[1]


def _inv_mass(p: Params) -> float:
    m = p.finger.effective_mass
    return 0.0 if math.isinf(m) else 1.0 / m


def _contact_solve(theta, p, speeds, fall, mu, e, D=None, inv_m_finger=0.0):
    """Both tips pushing horizontally at ``speeds`` (F1 +y, F2 -y), cylinder falling at ``fall``."""
    v1 = None if speeds[0] is None else np.array([0.0, speeds[0], 0.0])
    v2 = None if speeds[1] is None else np.array([0.0, -speeds[1], 0.0])
    return contact_solve(theta, p, (v1, v2), (0.0, 0.0, -fall), mu, e, D, inv_m_finger=inv_m_finger)


# --- the strategy in numbers ------------------------------------------------------------


def tip_speed_max(p: Params) -> float:
    """Top fingertip speed [m/s]: the root joint at ``finger.speed`` with q2 = 90 deg."""
    f = p.finger
    return f.speed * math.hypot(f.l1, f.l2)


def time_in_reach(p: Params, dv_up: float = 0.0) -> float:
    """How long [s] the falling cylinder stays in the hand's reach: the time to fall one
    finger length (l1 + l2) past the strike height, at the drop speed less ``dv_up`` [m/s]
    (the upward velocity the strikes' vertical friction gives it; inf if it stops)."""
    speed = p.drop.speed - dv_up
    return (p.finger.l1 + p.finger.l2) / speed if speed > 1e-9 else math.inf


@dataclass(frozen=True)
class Plan:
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
    """The strike that turns the cylinder from theta to 0 while it is in the hand's reach.

    omega_needed = |theta| / :func:`time_in_reach`; under ``coulomb`` the strikes' vertical
    friction slows the fall and lengthens that time, so the tip speed solves
    omega(v) * time_in_reach(v) = |theta|. Then the impulse P per finger and every model's
    omega for that same strike.
    """
    th = abs(check_theta(theta))
    m = CYLINDER_MODELS.get(model)
    geo = geometry(th, p)
    vmax = tip_speed_max(p)
    meff = effective_mass(th, p)
    if isinstance(m, ImpulseModel):
        t_reach = time_in_reach(p)
        w_need = th / t_reach
        k = m.omega_per_impulse(th, p)
        P = w_need / k if k > 0 else math.inf
        v = P / ((1 + p.cylinder.e) * meff * math.cos(th))
    else:
        v = _speed_for_turn(m, th, p, vmax)
        s = m.strike(th, p, v if math.isfinite(v) else vmax)
        t_reach = time_in_reach(p, float(s.v_G[2]))
        w_need = th / t_reach
        P = 0.5 * sum(s.impulse) if math.isfinite(v) else math.nan
    v_eval = v if math.isfinite(v) else vmax
    per = {name: CYLINDER_MODELS.get(name).omega_per_impulse(th, p) for name in CYLINDER_MODELS.names()}
    at = {name: CYLINDER_MODELS.get(name).strike(th, p, v_eval).omega for name in CYLINDER_MODELS.names()}
    return Plan(th, geo, model, w_need, P, v, vmax, per, at, meff, t_reach)


def _speed_for_turn(m, th, p, vmax) -> float:
    """Tip speed whose strike turns the cylinder by th while it is in reach (Brent on
    [0, 3 vmax]); inf if even 3 vmax does not."""
    from scipy.optimize import brentq

    if th <= 0:
        return 0.0

    def turn(speed):
        s = m.strike(th, p, speed)
        return min(s.omega * time_in_reach(p, float(s.v_G[2])), 10.0) - th

    hi = 3.0 * vmax
    if turn(hi) < 0:
        return math.inf
    return brentq(turn, 1e-9, hi, xtol=1e-9, rtol=1e-12)
