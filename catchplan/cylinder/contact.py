r"""The ``coulomb`` strike: both contacts solved together (paper sec. IV-A, with friction).

Newton restitution on each normal, Coulomb friction in each tangent plane (along the axis
and vertical) opposing the contact point's full 3-D slip, sticking where the cone allows,
the cylinder's six degrees of freedom (and so its rotation during the strike) coupling the
two contacts through its inverse inertia. The two contacts are solved together as a small
complementarity problem: each contact's exact Coulomb impulse given the other's
(:func:`single_contact`: none, sticking inside the cone, or slipping on the cone against
the slip that remains -- the slip direction a root of a quartic, :func:`_slip_directions`),
and the common fixed point J = sweep(J) found by Newton's method with each contact's exact
slope (:func:`_impulse_slope`). Both contacts are updated from the same previous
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
from ..numerics import small as _small
from .geometry import check_theta, geometry, squeeze_angle


class Jammed(CatchplanError):
    """Rigid fingers wedge the cylinder: the squeeze between the contacts lies inside both
    friction cones, so the impulses are not determined by rigid-body mechanics."""


@dataclass(frozen=True)
class Strike:
    """Outcome of one strike by F1 and F2.

    Parameters
    ----------
    model : str
        The model that gave it.
    omega : float
        The cylinder's spin toward the grasp [rad/s].
    impulse : tuple of float
        :math:`|J|` of F1 and F2 [N s].
    impulse_n : tuple of float
        Their normal components [N s].
    v_G : numpy.ndarray
        The change of the centre's velocity (x, y, z) [m/s], shape (3,).
    mode : tuple of str
        ``coulomb``: stick or slip per contact.
    w_G : numpy.ndarray, optional
        ``coulomb``: the change of the angular velocity (world) [rad/s], shape (3,).
    """

    model: str
    omega: float  # rad/s toward the grasp
    impulse: tuple[float, float]  # |J| of F1 and F2 [N s]
    impulse_n: tuple[float, float]  # normal components [N s]
    v_G: np.ndarray  # change of the centre's velocity (x, y, z) [m/s]
    mode: tuple[str, ...] = ()  # coulomb: stick/slip per contact
    w_G: np.ndarray | None = None  # coulomb: change of the angular velocity (world) [rad/s]

    @property
    def omega_per_impulse(self) -> float:
        """Omega per mean :math:`|J|` [rad/s per N s] (float; NaN without an impulse)."""
        m = 0.5 * (self.impulse[0] + self.impulse[1])
        return self.omega / m if m > 0 else math.nan


def finger_inverse_mass(p: Params) -> float:
    """The paper's finger's inverse mass at its tip.

    Parameters
    ----------
    p : Params
        The parameter set (``finger.effective_mass``).

    Returns
    -------
    float
        :math:`1 / m_{eff}` [1/kg]; 0 for the rigid finger.
    """
    m = p.finger.effective_mass
    return 0.0 if math.isinf(m) else 1.0 / m


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True)
class _Bodies:
    """The strike's mechanics: the cylinder's inverse inertia W (world), each contact's
    arm rho from G, inward normal and tangent round the axis (``tz``: up at an elevation
    of 0), the axis, and the approaching contacts with their relative velocity before."""

    W: np.ndarray
    rho: list
    normals: list
    ax: np.ndarray
    tz: list
    active: list
    u0: dict

    def basis(self, i: int) -> np.ndarray:
        """Contact ``i``'s orthonormal basis, rows: the normal, the axis, ``tz``."""
        return np.array([self.normals[i], self.ax, self.tz[i]])


def bodies(th, p, tip_velocities, v_cyl, D, g, elevation=(0.0, 0.0)) -> _Bodies:
    W, rho, normals, ax, tz = _frames(th, p, D, tuple(float(x) for x in g),
                                      tuple(float(x) for x in elevation))
    active = [i for i, v in enumerate(tip_velocities) if v is not None]
    u0 = {}
    for i in active:
        u0[i] = np.asarray(v_cyl, float) - np.asarray(tip_velocities[i], float)
    active = [i for i in active if normals[i] @ u0[i] < 0]  # approaching only
    return _Bodies(W, list(rho), list(normals), ax, list(tz), active, u0)


def _read_only(*arrays: np.ndarray) -> None:
    for x in arrays:
        x.flags.writeable = False


@functools.lru_cache(maxsize=256)
def _frames(th: float, p: Params, D, g: tuple, elevation: tuple) -> tuple:
    """The strike's geometry, which the velocities do not change (remembered: a plan
    solves a dozen strikes at one theta): the cylinder's inverse inertia W (world), each
    contact's arm rho from G, inward normal and tangent round the axis, and the axis.
    The arrays are read-only."""
    c = p.cylinder
    geo = geometry(th, p, D, g)
    ax = np.array([math.cos(th), math.sin(th), 0.0])
    nn = np.array([-math.sin(th), math.cos(th), 0.0])
    zz = np.array([0.0, 0.0, 1.0])
    Iax = c.axial_inertia
    It = c.inertia
    W = np.outer(ax, ax) / Iax + (np.outer(nn, nn) + np.outer(zz, zz)) / It
    G3 = np.array([g[0], g[1], 0.0])
    rho, normals, tz = [], [], []
    for point, inward, phi in zip((geo.p1, geo.p2), (nn, -nn), elevation):
        # the contact ``phi`` round the axis from the horizontal, upward: the surface
        # point, its inward normal and its tangent round the axis turn together (phi = 0
        # is the geometry's, to the bit)
        cp, sp = math.cos(phi), math.sin(phi)
        radial = -cp * inward + sp * zz  # outward, unit
        # from the geometry's point round to this one (exactly nothing at phi = 0)
        rho.append(np.append(point, 0.0) + c.radius * (inward + radial) - G3)
        normals.append(-radial)  # into the cylinder
        tz.append(sp * inward + cp * zz)
    _read_only(W, ax, *rho, *normals, *tz)
    return W, tuple(rho), tuple(normals), ax, tuple(tz)


def _refuse_jam(th, p, D, g, mu) -> None:
    ang = squeeze_angle(th, p, D, g)
    if math.tan(ang) <= mu * (1 + 1e-6):
        raise Jammed(f"theta={math.degrees(th):g} deg, mu={mu:g}: rigid fingers wedge the "
                     f"cylinder (the squeeze between the contacts is {math.degrees(ang):.1f} "
                     f"deg off their normals, inside the {math.degrees(math.atan(mu)):.1f} "
                     f"deg friction cone); give finger.effective_mass a finite value")


def cylinder_block(rho_i: np.ndarray, rho_j: np.ndarray, W: np.ndarray, mass: float) -> np.ndarray:
    """The cylinder's share of the contacts' inverse inertia (3 x 3, world axes): the
    velocity at the point ``rho_i`` from G per unit impulse at ``rho_j``, for the inverse
    inertia ``W`` and ``mass``."""
    return np.eye(3) / mass - _skew(rho_i) @ W @ _skew(rho_j)


def _delassus(b: _Bodies, mass: float, inv_m_finger: float,
              finger_W: Sequence[np.ndarray] | None = None) -> np.ndarray:
    """The contacts' inverse inertia K (3n x 3n, world axes), softened by a compliance.

    Each finger adds its own mobility at its contact: ``finger_W[i]`` (3 x 3, world) where
    given, else ``inv_m_finger`` in every direction.

    Two rigid contacts can squeeze the cylinder between them without moving it: where that
    squeeze lies inside both friction cones the impulses are indeterminate. A compliance of
    1e-6 of the stiffest contact's (as if the fingers were 1e6 times as heavy as the
    cylinder feels) picks the least-squeezing answer and changes nothing else measurably.
    """
    n = len(b.active)
    K = np.zeros((3 * n, 3 * n))
    for a_, i in enumerate(b.active):
        for b_, j in enumerate(b.active):
            blk = cylinder_block(b.rho[i], b.rho[j], b.W, mass)
            if i == j:
                blk = blk + (inv_m_finger * np.eye(3) if finger_W is None
                             else np.asarray(finger_W[i], dtype=float))
            K[3 * a_:3 * a_ + 3, 3 * b_:3 * b_ + 3] = blk
    cfm = 1e-6 * max(K[k, k] for k in range(3 * n))
    return K + cfm * np.eye(3 * n)


def _fixed_point(Kl: dict, ul: list, e: float, mu: float) -> np.ndarray:
    """Every contact's impulse (its basis) at the common fixed point J = sweep(J).

    A sweep is block Jacobi over the contacts: each contact's exact Coulomb impulse given
    the others' (both from the same iterate, so the answer is symmetric in the contacts).
    The fixed point is found by Newton's method on sweep(J) - J with each contact's exact
    slope (:func:`_impulse_slope`; the residual is piecewise smooth), from J = 0; should
    Newton stall at a change of mode, a quasi-Newton root (``hybr``) and then relaxed
    sweeps take over, from J = 0 again. ``Kl[(a, b)]``: the 3 x 3 block from contact b's
    impulse to contact a's velocity, ``ul[a]`` contact a's velocity before (their bases).
    The work is in plain floats (:mod:`._small`): the blocks are 3 x 3.
    """
    n = len(ul)
    K = {key: _small.rows(v) for key, v in Kl.items()}
    u = [tuple(float(x) for x in v) for v in ul]
    scale = max(1e-12, max(abs(x[0]) for x in u) / max(K[(k, k)][0][0] for k in range(n)))
    b_n = [-e * x[0] for x in u]

    def sweep(flat: Sequence[float], slopes: bool = False):
        out: list[float] = []
        dJ = []
        for a_ in range(n):
            w = list(u[a_])
            for b_ in range(n):
                if b_ != a_:
                    Jb = flat[3 * b_:3 * b_ + 3]
                    for r, row in enumerate(K[(a_, b_)]):
                        w[r] += row[0] * Jb[0] + row[1] * Jb[1] + row[2] * Jb[2]
            Ja = _contact_impulse_cached(K[(a_, a_)], tuple(w), b_n[a_], mu)
            out.extend(Ja)
            if slopes:
                dJ.append(_slope(K[(a_, a_)], w, mu, Ja))
        return (out, dJ) if slopes else out

    if n == 1:
        return np.array(sweep([0.0, 0.0, 0.0]))
    if n != 2:
        raise ValueError(f"{n} contacts: the strike has one or two")
    flat = [0.0] * 6
    for _ in range(30):
        out, dJ = sweep(flat, slopes=True)
        res = [o - f for o, f in zip(out, flat)]
        if math.hypot(*res) < 1e-13 * scale:
            return np.array(out)
        step = _newton_step(_small.matmul3(dJ[0], K[(0, 1)]), _small.matmul3(dJ[1], K[(1, 0)]), res)
        flat = [f - s for f, s in zip(flat, step)]
    return _fixed_point_fallback(lambda x: np.array(sweep(list(x))), np.zeros(3 * n), scale)


def _newton_step(A, B, r) -> list[float]:
    r"""x with :math:`\begin{pmatrix} -I & A \\ B & -I \end{pmatrix} x = r` (the
    Jacobian of sweep(J) - J for two contacts, 6 x 6), by its Schur complement:
    :math:`(A B - I) x_0 = r_0 + A r_1`, then :math:`x_1 = B x_0 - r_1`."""
    r0, r1 = r[:3], r[3:]
    S = _small.matmul3(A, B)
    for k in range(3):
        S[k][k] -= 1.0
    Ar1 = _small.matvec3(A, r1)
    x0 = _small.solve(S, [r0[k] + Ar1[k] for k in range(3)])
    Bx0 = _small.matvec3(B, x0)
    return x0 + [Bx0[k] - r1[k] for k in range(3)]


def _fixed_point_fallback(sweep, flat: np.ndarray, scale: float) -> np.ndarray:
    """The fixed point where Newton stalled: ``hybr``, then relaxed sweeps."""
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


def make_strike(b: _Bodies, basis: dict, flat, mass: float, mu: float) -> Strike:
    """The strike's outcome from the contacts' impulses (their bases: ``basis[i]`` rows)."""
    flat = [float(x) for x in flat]
    dv = [0.0, 0.0, 0.0]
    torque = [0.0, 0.0, 0.0]
    mags = [0.0, 0.0]
    norms = [0.0, 0.0]
    modes = ["none", "none"]
    for a_, i in enumerate(b.active):
        Jc = flat[3 * a_:3 * a_ + 3]
        B = basis[i]
        J = [B[0][k] * Jc[0] + B[1][k] * Jc[1] + B[2][k] * Jc[2] for k in range(3)]  # world
        r = [float(x) for x in b.rho[i]]
        for k in range(3):
            dv[k] += J[k] / mass
        torque[0] += r[1] * J[2] - r[2] * J[1]
        torque[1] += r[2] * J[0] - r[0] * J[2]
        torque[2] += r[0] * J[1] - r[1] * J[0]
        mags[i] = math.hypot(*Jc)
        norms[i] = Jc[0]
        modes[i] = ("stick" if Jc[0] > 0 and math.hypot(Jc[1], Jc[2]) < mu * Jc[0] * (1 - 1e-7)
                    else "slip")
    dw = np.array(_small.matvec3(b.W, torque), dtype=float)
    return Strike("coulomb", float(-dw[2]), (mags[0], mags[1]), (norms[0], norms[1]),
                  np.array(dv), tuple(modes), dw)


def contact_solve(theta: float, p: Params, tip_velocities: Sequence[np.ndarray | None],
                  v_cyl=(0.0, 0.0, 0.0), mu: float | None = None, e: float | None = None,
                  D: float | None = None, g=(0.0, 0.0), inv_m_finger: float = 0.0,
                  finger_W: Sequence[np.ndarray] | None = None,
                  elevation=(0.0, 0.0)) -> Strike:
    """The ``coulomb`` strike for arbitrary 3-D tip velocities: both contacts' exact
    Coulomb impulses solved together, in the cylinder frame of docs/design.md with z up.

    Parameters
    ----------
    theta : float
        The axis angle [rad].
    p : Params
        The parameter set.
    tip_velocities : sequence of array_like or None, shape (2, 3)
        F1's and F2's velocities (x, y, z) at their contacts [m/s]; None: that finger absent.
    v_cyl : array_like, shape (3,)
        The cylinder's velocity before [m/s] (it is not spinning).
    mu, e : float, optional
        The pair's friction and restitution (``cylinder.mu``, ``cylinder.e``).
    D : float, optional
        The distance between the fingers' lines [m].
    g : tuple of float, shape (2,)
        The centre G's offset (x, y) [m].
    inv_m_finger : float
        A finger's inverse mass at its tip [1/kg] (0: rigid), unless ``finger_W`` gives
        each finger's mobility.
    finger_W : sequence of numpy.ndarray, optional
        Each finger's 3 x 3 mobility at its contact (world) [1/kg].
    elevation : tuple of float, shape (2,)
        How far round the axis each contact lies above the horizontal through it [rad]
        (its inward normal tilted down by as much; 0: at the axis height).

    Returns
    -------
    Strike
        Omega toward the grasp [rad/s], each finger's impulse and its normal part [N s],
        the centre's velocity change and each contact's mode.
    """
    th = abs(check_theta(theta))
    c = p.cylinder
    mu = c.mu if mu is None else mu
    e = c.e if e is None else e
    b = bodies(th, p, tip_velocities, v_cyl, D, g, elevation)
    if len(b.active) == 2 and inv_m_finger == 0 and finger_W is None and mu > 0:
        _refuse_jam(th, p, D, g, mu)
    if not b.active:
        return Strike("coulomb", 0.0, (0.0, 0.0), (0.0, 0.0), np.zeros(3), (), np.zeros(3))
    fkey = None if finger_W is None else tuple(_small.rows(w) for w in finger_W)
    basis, Kl = _blocks(th, p, D, tuple(float(x) for x in g),
                        tuple(float(x) for x in elevation), tuple(b.active),
                        float(inv_m_finger), fkey)
    ul = [_small.matvec3(basis[i], b.u0[i]) for i in b.active]
    return make_strike(b, basis, _fixed_point(Kl, ul, e, mu), c.mass, mu)


@functools.lru_cache(maxsize=512)
def _blocks(th: float, p: Params, D, g: tuple, elevation: tuple, active: tuple,
            inv_m_finger: float, finger_key: tuple | None) -> tuple[dict, dict]:
    """Each active contact's basis (rows: n, t_axis, t_z) and the contacts' inverse
    inertia in their bases, ``Kl[(a, b)]`` (rows), for :func:`_fixed_point`; remembered,
    since they depend on the geometry and the fingers only."""
    W, rho, normals, ax, tz = _frames(th, p, D, g, elevation)
    b = _Bodies(W, list(rho), list(normals), ax, list(tz), list(active), {})
    finger_W = None if finger_key is None else [np.array(w) for w in finger_key]
    K = _delassus(b, p.cylinder.mass, inv_m_finger, finger_W)
    basis = {i: _small.rows(b.basis(i)) for i in active}
    Kl = {(a_, b_): _small.rows(np.array(basis[i]) @ K[3 * a_:3 * a_ + 3, 3 * b_:3 * b_ + 3]
                          @ np.array(basis[j]).T)
          for a_, i in enumerate(active) for b_, j in enumerate(active)}
    return basis, Kl


def sequential_solve(theta: float, p: Params, tip_velocities: Sequence[np.ndarray],
                     first: int, v_cyl=(0.0, 0.0, 0.0), D: float | None = None, g=(0.0, 0.0),
                     elevation=(0.0, 0.0), **fingers) -> Strike:
    r"""The two strikes as two impacts in their order: finger ``first`` (0: F1, 1: F2)
    alone, then the other on the cylinder as the first left it.

    Each impact is :func:`contact_solve` with one finger. The second contact meets the
    cylinder moving with the first impact's outcome: its point's velocity is
    :math:`v_{cyl} + \Delta v_G + \Delta\omega \times \rho_2` (the centre's and the
    spin's there); the geometry is the strike's (the cylinder turns
    :math:`\omega\,\Delta t \approx 1^\circ` in the 1 ms between them). omega, the
    centre's velocity change and the spin are the two impacts' sums; each finger's
    impulse and mode are its own impact's. ``fingers``: ``inv_m_finger`` or ``finger_W``
    as :func:`contact_solve` takes them.
    """
    if first not in (0, 1):
        raise ValueError(f"first must be 0 (F1) or 1 (F2), not {first!r}")
    th = abs(check_theta(theta))
    other = 1 - first
    alone: list = [None, None]
    alone[first] = tip_velocities[first]
    s1 = contact_solve(th, p, alone, v_cyl, D=D, g=g, elevation=elevation, **fingers)
    rho = bodies(th, p, (None, None), v_cyl, D, g, elevation).rho[other]
    assert s1.w_G is not None
    v_point = np.asarray(v_cyl, float) + s1.v_G + np.cross(s1.w_G, rho)
    second: list = [None, None]
    second[other] = tip_velocities[other]
    s2 = contact_solve(th, p, second, tuple(v_point), D=D, g=g, elevation=elevation, **fingers)
    assert s2.w_G is not None
    pick = (s1, s2) if first == 0 else (s2, s1)
    mode = tuple(s.mode[i] if s.mode else "none" for i, s in enumerate(pick))
    return Strike("staggered", s1.omega + s2.omega,
                  (pick[0].impulse[0], pick[1].impulse[1]),
                  (pick[0].impulse_n[0], pick[1].impulse_n[1]),
                  s1.v_G + s2.v_G, mode, s1.w_G + s2.w_G)


def clear_caches() -> None:
    """Forget every remembered geometry, block and contact impulse (benchmarks time a
    plan from cold with it)."""
    for f in (_frames, _blocks, _contact_impulse_cached):
        f.cache_clear()


def single_contact(K: np.ndarray, w: np.ndarray, b_n: float, mu: float) -> np.ndarray:
    """Exact Coulomb impulse at one contact, in its basis (n, t1, t2).

    ``K`` is the contact's 3x3 inverse inertia, ``w`` its relative velocity before this
    impulse, ``b_n`` the normal velocity restitution asks for. Either no impulse (already
    separating), a sticking impulse inside the cone, or a slipping one on the cone whose
    tangential part opposes the slip that remains after it (:func:`_slip_directions`; of
    several, the one that leaves the least kinetic energy).
    """
    return np.array(_contact_impulse(_small.rows(K), tuple(float(x) for x in w), float(b_n),
                                     float(mu)))


def _contact_impulse(k: tuple, v: tuple, b_n: float, mu: float) -> tuple[float, float, float]:
    """:func:`single_contact` in plain floats: ``k`` rows, ``v`` and the impulse tuples."""
    if v[0] >= b_n:
        return (0.0, 0.0, 0.0)
    approach = b_n - v[0]
    J = _small.solve3(k, (approach, -v[1], -v[2]))
    if J[0] >= 0 and math.hypot(J[1], J[2]) <= mu * J[0]:
        return (J[0], J[1], J[2])
    if mu == 0:
        return (approach / k[0][0], 0.0, 0.0)
    best = None
    for phi in _slip_directions(k, v, approach, mu):
        c, s = math.cos(phi), math.sin(phi)
        jn = approach / (k[0][0] - mu * (c * k[0][1] + s * k[0][2]))
        Jc = (jn, -mu * jn * c, -mu * jn * s)
        Kj = [row[0] * Jc[0] + row[1] * Jc[1] + row[2] * Jc[2] for row in k]
        if jn >= 0 and c * (v[1] + Kj[1]) + s * (v[2] + Kj[2]) > 0:
            energy = sum(Jc[i] * (Kj[i] + 2 * v[i]) for i in range(3))
            if best is None or energy < best[0]:
                best = (energy, Jc)
    if best is None:
        raise RuntimeError("no consistent slipping impulse at a cylinder contact")
    return best[1]


#: :func:`_contact_impulse`, remembered for inputs equal to the bit (a table or a plan asks
#: for the same contact several times: 55 % of the calls of ``table --target cylinder
#: --theta 0:60:10`` repeat one); its impulses are tuples, which no caller can change.
_contact_impulse_cached = functools.lru_cache(maxsize=4096)(_contact_impulse)


def _impulse_slope(K: np.ndarray, w: np.ndarray, b_n: float, mu: float,
                   J: np.ndarray) -> np.ndarray:
    r"""dJ/dw (3x3) of :func:`single_contact`'s impulse ``J`` at ``w``, in its mode.

    None: 0. Sticking: :math:`-K^{-1}`. Frictionless: the normal row only. Slipping
    (:math:`J = j_n (1, -\mu c, -\mu s)`): implicit differentiation of the two conditions
    that fix :math:`(j_n, \phi)` -- the normal velocity after is ``b_n``, the slip after
    is parallel to :math:`(c, s)`. (``b_n`` fixes ``J``, and so enters through it.)
    """
    return np.array(_slope(_small.rows(K), [float(x) for x in w], float(mu),
                           tuple(float(x) for x in J)))


def _slope(k: tuple, v: Sequence[float], mu: float, J: Sequence[float]) -> list[list[float]]:
    """:func:`_impulse_slope` in plain floats (rows)."""
    if J[0] <= 0:
        return [[0.0] * 3 for _ in range(3)]
    if mu == 0:
        return [[-1.0 / k[0][0], 0.0, 0.0], [0.0] * 3, [0.0] * 3]
    if math.hypot(J[1], J[2]) < mu * J[0] * (1 - 1e-9):
        return [[-x for x in row] for row in _small.inverse(k)]
    jn = J[0]
    phi = math.atan2(-J[2], -J[1])
    c, s = math.cos(phi), math.sin(phi)
    dJ_djn = (1.0, -mu * c, -mu * s)
    dJ_dphi = (0.0, jn * mu * s, -jn * mu * c)
    ut = [v[r] + k[r][0] * J[0] + k[r][1] * J[1] + k[r][2] * J[2] for r in (1, 2)]
    KdJn = [row[0] * dJ_djn[0] + row[1] * dJ_djn[1] + row[2] * dJ_djn[2] for row in k]
    KdJp = [row[0] * dJ_dphi[0] + row[1] * dJ_dphi[1] + row[2] * dJ_dphi[2] for row in k]
    # dG/dx (2 x 2) for x = (jn, phi); dG/dw = [[1, 0, 0], [0, -s, c]]
    g00, g01 = KdJn[0], KdJp[0]
    g10 = c * KdJn[2] - s * KdJn[1]
    g11 = -s * ut[1] - c * ut[0] + c * KdJp[2] - s * KdJp[1]
    det = g00 * g11 - g01 * g10
    # dx/dw = -(dG/dx)^-1 dG/dw, column by column
    dG_dw = ((1.0, 0.0, 0.0), (0.0, -s, c))
    dx_dw = [[-(g11 * dG_dw[0][j] - g01 * dG_dw[1][j]) / det for j in range(3)],
             [-(-g10 * dG_dw[0][j] + g00 * dG_dw[1][j]) / det for j in range(3)]]
    return [[dJ_djn[r] * dx_dw[0][j] + dJ_dphi[r] * dx_dw[1][j] for j in range(3)]
            for r in range(3)]


def _slip_coefficients(K, w, approach: float, mu: float) -> tuple:
    r"""(A, B, C, E, F) of the slip mismatch h(phi) = A c^2 + B cs + C s^2 + E c + F s.

    On the cone the impulse is :math:`J = j_n (1, -\mu d)` with :math:`d = (c, s) =
    (\cos\phi, \sin\phi)` and :math:`j_n = \Delta / (K_{00} - \mu\, d \cdot K_{0t})`
    (:math:`\Delta` = ``approach``, the normal velocity change restitution asks for); the
    slip after it is :math:`u_t = w_t + j_n (K_{t0} - \mu K_{tt} d)`. It must be parallel
    to d: :math:`d \times u_t = 0`, which times the positive denominator is the
    trigonometric quadratic h. ``K``: rows (an array or nested sequences).
    """
    w1, w2 = float(w[1]), float(w[2])
    K00, K01, K02 = float(K[0][0]), float(K[0][1]), float(K[0][2])
    k1, k2 = float(K[1][0]), float(K[2][0])
    T11, T12, T21, T22 = float(K[1][1]), float(K[1][2]), float(K[2][1]), float(K[2][2])
    A = -mu * (K01 * w2 + approach * T21)
    B = mu * (K01 * w1 - K02 * w2 - approach * (T22 - T11))
    C = mu * (K02 * w1 + approach * T12)
    E = K00 * w2 + approach * k2
    F = -(K00 * w1 + approach * k1)
    return A, B, C, E, F


def _slip_directions(K, w, approach: float, mu: float) -> list[float]:
    r"""Every slip direction phi [rad] with h(phi) = 0 (:func:`_slip_coefficients`).

    With :math:`z = e^{i\phi}`, :math:`z^2 h` is a quartic in z whose roots on the unit
    circle are the directions (at most four): its roots in closed form
    (:func:`._small.poly_roots`; the companion matrix's eigenvalues where those do not
    satisfy it), each polished by Newton's method on h itself (to the last bit, so a
    near-double root is not lost to the roots' :math:`\sqrt{\epsilon}` error); a root that
    does not polish to h = 0 is a complex pair's, not a direction.
    """
    A, B, C, E, F = _slip_coefficients(K, w, approach, mu)
    scale = max(abs(A), abs(B), abs(C), abs(E), abs(F))
    out: list[float] = []
    if scale == 0:
        return out
    for z in _quartic_roots(complex(A - C, -B) / 4, complex(E, -F) / 2, (A + C) / 2,
                            complex(E, F) / 2, complex(A - C, B) / 4):
        if abs(abs(z) - 1.0) > 1e-2:
            continue
        phi = _polish(math.atan2(z.imag, z.real), A, B, C, E, F)
        c, s = math.cos(phi), math.sin(phi)
        if abs(A * c * c + B * c * s + C * s * s + E * c + F * s) <= 1e-12 * scale:
            out.append(phi)
    return out


def _quartic_roots(a4: complex, a3: complex, a2: complex, a1: complex, a0: complex) -> list:
    """The roots of a4 z^4 + ... + a0: in closed form where each satisfies the quartic,
    else the companion matrix's eigenvalues (fewer where the leading coefficients vanish,
    as :func:`numpy.roots` does)."""
    coeffs = [a4, a3, a2, a1, a0]
    fast = _small.poly_roots(coeffs)
    if fast is not None:
        return fast
    while coeffs and coeffs[0] == 0:
        coeffs.pop(0)
    n = len(coeffs) - 1
    M = np.zeros((n, n), complex)
    M[0] = [-x / coeffs[0] for x in coeffs[1:]]
    M[np.arange(1, n), np.arange(n - 1)] = 1.0
    return np.linalg.eigvals(M).tolist()


def _polish(phi: float, A: float, B: float, C: float, E: float, F: float) -> float:
    """Newton's method on h(phi) from ``phi``, at most 30 steps, stopping when a step no
    longer shrinks h."""
    c, s = math.cos(phi), math.sin(phi)
    h = A * c * c + B * c * s + C * s * s + E * c + F * s
    for _ in range(30):
        dh = 2 * (C - A) * c * s + B * (c * c - s * s) - E * s + F * c
        if dh == 0:
            break
        nxt = phi - h / dh
        cn, sn = math.cos(nxt), math.sin(nxt)
        hn = A * cn * cn + B * cn * sn + C * sn * sn + E * cn + F * sn
        if abs(hn) >= abs(h):
            break
        phi, c, s, h = nxt, cn, sn, hn
    return phi


def level_tips(speed: float) -> tuple[np.ndarray, np.ndarray]:
    """F1's and F2's tip velocities (x, y, z) [m/s] of a planned strike: both horizontal
    across the catch plane at ``speed``, F1 pushing +y and F2 -y."""
    return np.array([0.0, speed, 0.0]), np.array([0.0, -speed, 0.0])


def push_strike(theta: float, p: Params, speeds, fall: float, mu: float, e: float,
                D: float | None = None, inv_m_finger: float = 0.0,
                finger_W: Sequence[np.ndarray] | None = None) -> Strike:
    """The ``coulomb`` strike of both tips pushing horizontally, F1 +y and F2 -y.

    Parameters
    ----------
    theta : float
        The axis angle [rad].
    p : Params
        The parameter set.
    speeds : (float or None, float or None)
        F1's and F2's tip speeds [m/s]; None: that finger absent.
    fall : float
        The cylinder's falling speed [m/s].
    mu, e : float
        The pair's friction and restitution.
    D : float, optional
        The distance between the fingers' lines [m].
    inv_m_finger : float
        A finger's inverse mass at its tip [1/kg] (0: rigid), unless ``finger_W`` gives it.
    finger_W : sequence of numpy.ndarray, optional
        Each finger's 3 x 3 mobility at its contact [1/kg].

    Returns
    -------
    Strike
        As :func:`contact_solve`.
    """
    v1 = None if speeds[0] is None else level_tips(speeds[0])[0]
    v2 = None if speeds[1] is None else level_tips(speeds[1])[1]
    return contact_solve(theta, p, (v1, v2), (0.0, 0.0, -fall), mu, e, D,
                         inv_m_finger=inv_m_finger, finger_W=finger_W)


def effective_mass(theta: float, p: Params, D: float | None = None) -> float:
    r"""The mass that turns each contact's normal approach speed into its normal impulse.

    For a symmetric, frictionless two-finger strike :math:`J_n = (1 + e)\, m_{eff} v_n`; it
    includes the cylinder's rotation (both impulses turn it the same way).

    Parameters
    ----------
    theta : float
        The axis angle [rad].
    p : Params
        The parameter set.
    D : float, optional
        The distance between the fingers' lines [m].

    Returns
    -------
    float
        :math:`m_{eff}` [kg].
    """
    s = push_strike(theta, p, speeds=(1.0, 1.0), fall=0.0, mu=0.0, e=0.0, D=D,
                    inv_m_finger=finger_inverse_mass(p))
    return s.impulse_n[0] / (1.0 * math.cos(abs(theta)))
