r"""The virtual contact model of the paper's section II-C (eq 1-4), derived with sympy.

A planar finger of two links, root joint at the origin of the finger frame, angles as in
eq 11 (q1 from +Y, clockwise positive; q2 relative to link 1). :math:`e_i` is the unit
vector along link i and :math:`r_{pi} = r_{i-1} + s_i e_i` a point on its line. Premise
eq 1, :math:`e_i^T (r_o - r_{pi}) = 0`, is solved for :math:`s_i` (the foot of the
perpendicular from the target); eq 2 gives the virtual contact distance
:math:`d_i = \|r_{pi} - r_o\| - R`; eq 4's Jacobians :math:`J = \partial d/\partial q` and
:math:`G = \partial d/\partial r_o` are sympy derivatives of that.

For control of the root joint alone, with q2 held at 90 deg (both catches), the distance
is taken to the nearest point of the finger -- the foot clipped to each link -- so it has
five candidate forms: the perpendicular to link 1 or link 2, and the distance to the root
joint, the middle joint or the fingertip. Each is derived with its gradient in
(q1, r_oX, r_oY); :mod:`catchplan.virtual_contact` picks the one that applies.

A side finger's base joint turns its plane about the vertical axis through the base by
:math:`\varphi`. Its virtual contact distance is the target's offset across the catch
plane from the finger's point that meets it, :math:`d_b = r_{oy} - \rho \sin\varphi`,
where :math:`\rho` is that point's horizontal reach from the base axis in the finger's
plane (eq 11's x, toward the centre positive) and :math:`r_{oy}` the target's offset
across the plane, both in the finger's own frame. At :math:`d_b = 0` the point and the
target's centre share y, so a contact normal between them lies parallel to the catch
plane; eq 4's :math:`J_b = \partial d_b / \partial\varphi` and
:math:`G_b = \partial d_b / \partial r_o` are its derivatives (:func:`base_outputs`).
"""

from __future__ import annotations

from functools import cache

import sympy as sp

q1, q2 = sp.symbols("q_1 q_2", real=True)
rox, roy = sp.symbols("r_oX r_oY", real=True)
L1, L2, R = sp.symbols("L_1 L_2 R", positive=True)
s = sp.Symbol("s", real=True)

ARGS_FULL = (q1, q2, rox, roy, L1, L2, R)
ARG_NAMES_FULL = ("q1", "q2", "rox", "roy", "l1", "l2", "R")
ARGS_ROOT = (q1, rox, roy, L1, L2, R)
ARG_NAMES_ROOT = ("q1", "rox", "roy", "l1", "l2", "R")
phi, rho = sp.symbols("varphi rho", real=True)
rbx, rby = sp.symbols("r_ox r_oy", real=True)
ARGS_BASE = (phi, rho, rbx, rby)
ARG_NAMES_BASE = ("phi", "rho", "rox", "roy")


def links(q2_value=None):
    """Joint positions r_0, r_1, r_2 (root, middle joint, tip) and unit vectors e_1, e_2."""
    q2v = q2 if q2_value is None else q2_value
    e1 = sp.Matrix([sp.sin(q1), sp.cos(q1)])
    e2 = sp.Matrix([sp.sin(q1 + q2v), sp.cos(q1 + q2v)])
    r0 = sp.zeros(2, 1)
    r1 = L1 * e1
    r2 = r1 + L2 * e2
    return (r0, r1, r2), (e1, e2)


def eq1(i: int, q2_value=None) -> sp.Eq:
    """eq 1 for link i (1 or 2): e_i^T (r_o - r_pi) = 0 with r_pi = r_{i-1} + s e_i."""
    (r0, r1, _), es = links(q2_value)
    start = (r0, r1)[i - 1]
    e = es[i - 1]
    rp = start + s * e
    ro = sp.Matrix([rox, roy])
    return sp.Eq((e.T * (ro - rp))[0], 0)


@cache
def foot(i: int, q2_value=None) -> sp.Expr:
    """s_i solved from eq 1: the distance of the virtual contact point along link i."""
    lhs = eq1(i, q2_value).lhs  # linear in s: lhs = c0 + c1 s
    c1 = sp.trigsimp(sp.expand(sp.diff(lhs, s)))
    c0 = lhs.subs(s, 0)
    return sp.simplify(sp.trigsimp(-c0 / c1))


def contact_point(i: int, q2_value=None) -> sp.Matrix:
    (r0, r1, _), es = links(q2_value)
    return (r0, r1)[i - 1] + foot(i, q2_value) * es[i - 1]


def _norm(v: sp.Matrix) -> sp.Expr:
    return sp.sqrt(v[0] ** 2 + v[1] ** 2)


@cache
def eq2(q2_value=None) -> sp.Matrix:
    """eq 2: d_i = ||r_pi - r_o|| - R for both links (eq 3: d = d(q, r_o))."""
    ro = sp.Matrix([rox, roy])
    return sp.Matrix([_norm(contact_point(i, q2_value) - ro) - R for i in (1, 2)])


@cache
def eq4() -> dict[str, sp.Matrix]:
    """eq 4: J = dd/dq and G = dd/dr_o."""
    d = eq2()
    return {"J": d.jacobian([q1, q2]), "G": d.jacobian([rox, roy])}


def full_outputs() -> dict[str, sp.Expr]:
    d = eq2()
    j = eq4()
    out = {"s1": foot(1), "s2": foot(2), "d1": d[0], "d2": d[1]}
    for name, m in j.items():
        for a in range(2):
            for b in range(2):
                out[f"{name}{a + 1}{b + 1}"] = m[a, b]
    return out


#: The candidate forms of the root-joint distance with q2 = 90 deg.
ROOT_CANDIDATES = ("link1", "link2", "root", "joint", "tip")


@cache
def root_outputs() -> dict[str, sp.Expr]:
    """q2 = 90 deg: the feet s1, s2 and, per candidate, d and its gradient (q1, r_oX, r_oY)."""
    half = sp.pi / 2
    (r0, r1, r2), _ = links(half)
    ro = sp.Matrix([rox, roy])
    dists = {
        "link1": _norm(contact_point(1, half) - ro) - R,
        "link2": _norm(contact_point(2, half) - ro) - R,
        "root": _norm(r0 - ro) - R,
        "joint": _norm(r1 - ro) - R,
        "tip": _norm(r2 - ro) - R,
    }
    out = {"s1": foot(1, half), "s2": foot(2, half)}
    for name in ROOT_CANDIDATES:
        d = dists[name]
        out[f"d_{name}"] = d
        for var, tag in ((q1, "q1"), (rox, "rox"), (roy, "roy")):
            out[f"dd_d{tag}_{name}"] = sp.diff(d, var)
    return out


def base_point() -> sp.Matrix:
    """The finger's point of horizontal reach rho, its plane turned by phi about the base
    axis: (x toward the centre, y across the catch plane) in the finger's frame."""
    return sp.Matrix([rho * sp.cos(phi), rho * sp.sin(phi)])


@cache
def base_outputs() -> dict[str, sp.Expr]:
    """The base joint's distance d_b (the module docstring) and eq 4's J_b and G_b."""
    d = rby - base_point()[1]
    return {"d": d, "J": sp.diff(d, phi), "G_x": sp.diff(d, rbx), "G_y": sp.diff(d, rby)}
