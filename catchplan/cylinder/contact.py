r"""The ``coulomb`` strike: both contacts solved together (paper sec. IV-A, with friction).

Newton restitution on each normal, Coulomb friction in each tangent plane (along the axis
and vertical) opposing the contact point's full 3-D slip, sticking where the cone allows,
the cylinder's six degrees of freedom (and so its rotation during the strike) coupling the
two contacts through its inverse inertia. The two contacts are solved together as a small
complementarity problem: each contact's exact Coulomb impulse given the other's
(:func:`_single_contact`: none, sticking inside the cone, or slipping on the cone against
the slip that remains), iterated to the common fixed point (relaxed sweeps, then a
quasi-Newton root of J = sweep(J)). Both contacts are updated from the same previous
iterate, so the answer does not depend on their order (a test swaps them). Where the
squeeze between the contacts lies inside both cones, rigid fingers wedge the cylinder and
:class:`Jammed` is raised: the impulses then depend on the fingers' compliance.

The cylinder frame of docs/design.md with z up; omega is :math:`-\dot\theta` [rad/s],
positive toward the grasp for :math:`\theta > 0`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import CatchplanError
from ..params import Params
from .geometry import check_theta, geometry, squeeze_angle


class Jammed(CatchplanError):
    """Rigid fingers wedge the cylinder: the squeeze between the contacts lies inside both
    friction cones, so the impulses are not determined by rigid-body mechanics."""


@dataclass(frozen=True)
class Strike:
    """Outcome of one strike by F1 and F2."""

    model: str
    omega: float  # rad/s toward the grasp
    impulse: tuple[float, float]  # |J| of F1 and F2 [N s]
    impulse_n: tuple[float, float]  # normal components [N s]
    v_G: np.ndarray  # change of the centre's velocity (x, y, z) [m/s]
    mode: tuple[str, ...] = ()  # coulomb: stick/slip per contact

    @property
    def omega_per_impulse(self) -> float:
        """omega / mean ``|J|`` [rad/s per N s]."""
        m = 0.5 * (self.impulse[0] + self.impulse[1])
        return self.omega / m if m > 0 else math.nan


def finger_inverse_mass(p: Params) -> float:
    """1 / ``finger.effective_mass`` [1/kg] (0 for the rigid finger)."""
    m = p.finger.effective_mass
    return 0.0 if math.isinf(m) else 1.0 / m


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True)
class _Bodies:
    """The strike's mechanics: the cylinder's inverse inertia W (world), each contact's
    arm rho from G and inward normal, the tangent axes, and the approaching contacts with
    their relative velocity before."""

    W: np.ndarray
    rho: list
    normals: list
    ax: np.ndarray
    zz: np.ndarray
    active: list
    u0: dict


def _bodies(th, p, tip_velocities, v_cyl, D, g) -> _Bodies:
    c = p.cylinder
    geo = geometry(th, p, D, g)
    ax = np.array([math.cos(th), math.sin(th), 0.0])
    nn = np.array([-math.sin(th), math.cos(th), 0.0])
    zz = np.array([0.0, 0.0, 1.0])
    Iax = c.axial_inertia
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
    return _Bodies(W, rho, normals, ax, zz, active, u0)


def _refuse_jam(th, p, D, g, mu) -> None:
    ang = squeeze_angle(th, p, D, g)
    if math.tan(ang) <= mu * (1 + 1e-6):
        raise Jammed(f"theta={math.degrees(th):g} deg, mu={mu:g}: rigid fingers wedge the "
                     f"cylinder (the squeeze between the contacts is {math.degrees(ang):.1f} "
                     f"deg off their normals, inside the {math.degrees(math.atan(mu)):.1f} "
                     f"deg friction cone); give finger.effective_mass a finite value")


def _delassus(b: _Bodies, mass: float, inv_m_finger: float) -> np.ndarray:
    """The contacts' inverse inertia K (3n x 3n, world axes), softened by a compliance.

    Two rigid contacts can squeeze the cylinder between them without moving it: where that
    squeeze lies inside both friction cones the impulses are indeterminate. A compliance of
    1e-6 of the stiffest contact's (as if the fingers were 1e6 times as heavy as the
    cylinder feels) picks the least-squeezing answer and changes nothing else measurably.
    """
    n = len(b.active)
    K = np.zeros((3 * n, 3 * n))
    for a_, i in enumerate(b.active):
        for b_, j in enumerate(b.active):
            blk = np.eye(3) / mass - _skew(b.rho[i]) @ b.W @ _skew(b.rho[j])
            if i == j:
                blk = blk + inv_m_finger * np.eye(3)
            K[3 * a_:3 * a_ + 3, 3 * b_:3 * b_ + 3] = blk
    cfm = 1e-6 * max(K[k, k] for k in range(3 * n))
    return K + cfm * np.eye(3 * n)


def _fixed_point(Kl: dict, ul: list, e: float, mu: float) -> np.ndarray:
    """Every contact's impulse (its basis) at the common fixed point J = sweep(J).

    Block Jacobi over the contacts: each contact's exact Coulomb impulse given the others'
    from the previous sweep, half a step at a time (symmetric in the contacts); a few such
    relaxed sweeps, then the fixed point by a quasi-Newton root (the residual is piecewise
    smooth); the relaxed sweeps again if that fails.
    """
    n = len(ul)
    scale = max(1e-12, max(abs(x[0]) for x in ul) / max(Kl[(k, k)][0, 0] for k in range(n)))

    def sweep(flat):
        Jl = flat.reshape(n, 3)
        out = []
        for a_ in range(n):
            w = ul[a_] + sum(Kl[(a_, b_)] @ Jl[b_] for b_ in range(n) if b_ != a_)
            out.append(_single_contact_memo(Kl[(a_, a_)], w, -e * ul[a_][0], mu))
        return np.concatenate(out)

    flat = np.zeros(3 * n)
    for _ in range(10):
        flat = flat + 0.5 * (sweep(flat) - flat)
    if n == 1:
        return sweep(flat)
    from scipy.optimize import root

    sol = root(lambda x: (sweep(x) - x) / scale, flat, method="hybr", options={"xtol": 1e-14})
    if np.linalg.norm(sweep(sol.x) - sol.x) < 1e-11 * scale:
        return sol.x
    for _ in range(20000):
        nxt = sweep(flat)
        change = np.linalg.norm(nxt - flat)
        flat = flat + 0.2 * (nxt - flat)
        if change < 1e-12 * scale:
            return flat
    raise RuntimeError("the cylinder strike's contact impulses did not converge")


def _strike(b: _Bodies, basis: dict, flat: np.ndarray, mass: float, mu: float) -> Strike:
    """The strike's outcome from the contacts' impulses (their bases)."""
    n = len(b.active)
    Jl = list(flat.reshape(n, 3))
    J = np.concatenate([basis[i].T @ Jl[a_] for a_, i in enumerate(b.active)])
    mode = []
    for a_ in range(n):
        jn, jt = Jl[a_][0], Jl[a_][1:]
        mode.append("stick" if jn > 0 and np.linalg.norm(jt) < mu * jn * (1 - 1e-7) else "slip")
    dv = sum(J[3 * a_:3 * a_ + 3] for a_ in range(n)) / mass
    dw = b.W @ sum(np.cross(b.rho[i], J[3 * a_:3 * a_ + 3]) for a_, i in enumerate(b.active))
    mags = [0.0, 0.0]
    norms = [0.0, 0.0]
    modes = ["none", "none"]
    for a_, i in enumerate(b.active):
        Jc = basis[i] @ J[3 * a_:3 * a_ + 3]
        mags[i] = float(np.linalg.norm(Jc))
        norms[i] = float(Jc[0])
        modes[i] = mode[a_]
    return Strike("coulomb", float(-dw[2]), (mags[0], mags[1]), (norms[0], norms[1]),
                  np.asarray(dv), tuple(modes))


def contact_solve(theta: float, p: Params, tip_velocities: Sequence[np.ndarray | None],
                  v_cyl=(0.0, 0.0, 0.0), mu: float | None = None, e: float | None = None,
                  D: float | None = None, g=(0.0, 0.0), inv_m_finger: float = 0.0) -> Strike:
    """The ``coulomb`` strike for arbitrary 3-D tip velocities (None: that finger absent).

    ``tip_velocities[i]`` is finger i's velocity (x, y, z) at its contact [m/s];
    ``v_cyl`` the cylinder's velocity before (it is not spinning). The cylinder frame of
    docs/design.md with z up. Returns omega toward the grasp, the impulses and the mode.
    """
    th = abs(check_theta(theta))
    c = p.cylinder
    mu = c.mu if mu is None else mu
    e = c.e if e is None else e
    b = _bodies(th, p, tip_velocities, v_cyl, D, g)
    if len(b.active) == 2 and inv_m_finger == 0 and mu > 0:
        _refuse_jam(th, p, D, g, mu)
    if not b.active:
        return Strike("coulomb", 0.0, (0.0, 0.0), (0.0, 0.0), np.zeros(3), ())
    K = _delassus(b, c.mass, inv_m_finger)
    basis = {i: np.array([b.normals[i], b.ax, b.zz]) for i in b.active}  # rows: n, t_axis, t_z
    u = np.concatenate([b.u0[i] for i in b.active])
    Kl = {(a_, b_): basis[i] @ K[3 * a_:3 * a_ + 3, 3 * b_:3 * b_ + 3] @ basis[j].T
          for a_, i in enumerate(b.active) for b_, j in enumerate(b.active)}
    ul = [basis[i] @ u[3 * a_:3 * a_ + 3] for a_, i in enumerate(b.active)]
    return _strike(b, basis, _fixed_point(Kl, ul, e, mu), c.mass, mu)


def _single_contact_memo(K: np.ndarray, w: np.ndarray, b_n: float, mu: float) -> np.ndarray:
    """:func:`_single_contact`, remembered for inputs equal to the bit (a table or a plan
    asks for the same contact several times: 55 % of the calls of ``table --target
    cylinder --theta 0:60:10`` repeat one). Returns a fresh array."""
    return np.array(_single_contact_bytes(np.ascontiguousarray(K, float).tobytes(),
                                          np.ascontiguousarray(w, float).tobytes(),
                                          float(b_n), float(mu)))


@functools.lru_cache(maxsize=4096)
def _single_contact_bytes(K: bytes, w: bytes, b_n: float, mu: float) -> tuple[float, ...]:
    J = _single_contact(np.frombuffer(K).reshape(3, 3), np.frombuffer(w), b_n, mu)
    return tuple(float(x) for x in J)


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

    # the same operands every call (views, so the arithmetic is unchanged)
    approach, K00, K0t, Ktt, wt = b_n - w[0], K[0, 0], K[0, 1:], K[1:].T, w[1:]

    def at(phi):
        """Slip direction(s) phi -> normal impulse, impulse, remaining slip (vectorized)."""
        phi = np.asarray(phi, dtype=float)
        # one direction: the same two values as np.stack gives, without its overhead
        d = (np.array([np.cos(phi), np.sin(phi)]) if phi.ndim == 0
             else np.stack([np.cos(phi), np.sin(phi)], -1))
        jn = approach / (K00 - mu * d @ K0t)
        Jc = np.concatenate([jn[..., None], -mu * jn[..., None] * d], -1)
        ut = wt + Jc @ Ktt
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
        if jn >= 0 and d @ ut > 0:
            energy = Jc @ K @ Jc + 2 * Jc @ w
            if best is None or energy < best[0]:
                best = (energy, Jc)
    if best is None:
        raise RuntimeError("no consistent slipping impulse at a cylinder contact")
    return best[1]


def push_strike(theta: float, p: Params, speeds, fall: float, mu: float, e: float,
                D: float | None = None, inv_m_finger: float = 0.0) -> Strike:
    """Both tips pushing horizontally at ``speeds`` (F1 +y, F2 -y; None: that finger
    absent) [m/s], the cylinder falling at ``fall`` [m/s]."""
    v1 = None if speeds[0] is None else np.array([0.0, speeds[0], 0.0])
    v2 = None if speeds[1] is None else np.array([0.0, -speeds[1], 0.0])
    return contact_solve(theta, p, (v1, v2), (0.0, 0.0, -fall), mu, e, D, inv_m_finger=inv_m_finger)


def effective_mass(theta: float, p: Params, D: float | None = None) -> float:
    """The mass [kg] that turns the normal approach speed at each contact into the normal
    impulse of a symmetric, frictionless two-finger strike: J_n = (1 + e) m_eff v_n.

    It includes the cylinder's rotation (both impulses turn it the same way).
    """
    s = push_strike(theta, p, speeds=(1.0, 1.0), fall=0.0, mu=0.0, e=0.0, D=D,
                    inv_m_finger=finger_inverse_mass(p))
    return s.impulse_n[0] / (1.0 * math.cos(abs(theta)))
