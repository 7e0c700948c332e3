r"""The cylinder's grasping phase (paper sec. IV-A, eq 14-15), derived with sympy.

Cylinder frame (docs/design.md): the horizontal plane, x along the line from F1 to F2, the
fingers' lines :math:`D` apart (F1 on x = -D/2 pushing +y, F2 on x = +D/2 pushing -y),
:math:`\theta` the axis angle from x, counter-clockwise positive. The cylinder (radius R,
length L, mass M, :math:`I = M(3R^2 + L^2)/12` about a transverse axis) lies with its
centre G at (g_x, g_y). Each fingertip is a sphere of radius r; its centre meets the
cylinder where it is R + r from the axis, on the side facing the finger.

Derived here: the contact points, their distances a (F1) and b (F2) from G along the axis
with :math:`a + b = D/\cos\theta + 2(R + r)\tan\theta` (any sign of :math:`\theta`; for
:math:`\theta < 0` the tangent term subtracts), eq 14 as printed, eq 15 from it, and the
angular impulse at the true contact points under three forms of the impulse:

* ``paper`` -- eq 14: the push impulse P_i (along y) taken at the contact's projection on
  the axis, so its arm is a cos(theta), with the paper's point contact (r = 0); with
  P1 = P2 = P this is eq 15,
  :math:`\omega = (D + 2R\sin\theta)P/I` -- the R offset of the true contact is dropped;
* ``push`` -- the push impulse at the true contact point: arm D/2 + r sin(theta) about G;
* ``normal`` -- frictionless: the impulse along the contact normal, which passes through
  the axis, arm a (resp. b).

The ``coulomb`` form (friction in the tangent plane at both contacts together) depends on
the velocities, not only on the impulse, and lives in :mod:`catchplan.cylinder`.
Angular velocities here are :math:`\omega = -\dot\theta`: positive turns the axis
clockwise, toward the grasp orientation :math:`\theta = 0` when :math:`\theta > 0`.
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from ._random import seeded

theta = sp.Symbol("theta", real=True)
D, R, L, M = sp.symbols("D R L M", positive=True)
r = sp.Symbol("r", nonnegative=True)
gx, gy = sp.symbols("g_x g_y", real=True)
P1, P2 = sp.symbols("P_1 P_2", nonnegative=True)
P = sp.Symbol("P", positive=True)
a_s, b_s = sp.symbols("a b", positive=True)
v, omega = sp.symbols("v omega", real=True)
y = sp.Symbol("y", real=True)

I_transverse = M * (3 * R**2 + L**2) / 12

ARGS = (theta, D, R, r, L, M, gx, gy, P1, P2)
ARG_NAMES = ("theta", "D", "R", "tip_radius", "L", "M", "gx", "gy", "P1", "P2")

axis = sp.Matrix([sp.cos(theta), sp.sin(theta)])
normal = sp.Matrix([-sp.sin(theta), sp.cos(theta)])  # axis turned +90 deg


def _cross(u, w):
    return u[0] * w[1] - u[1] * w[0]


@cache
@seeded
def contacts() -> dict[str, sp.Expr]:
    """Tip centres, contact points and the axial distances a, b (G at (g_x, g_y))."""
    G = sp.Matrix([gx, gy])
    out = {}
    for name, x0, side in (("1", -D / 2, -1), ("2", D / 2, 1)):
        c = sp.Matrix([x0, y])
        (yc,) = sp.solve(sp.Eq((c - G).dot(normal), side * (R + r)), y)
        c = c.subs(y, yc)
        p = c - side * r * normal  # from the tip centre toward the axis
        out[f"c{name}_y"] = sp.simplify(yc)
        out[f"p{name}_x"] = sp.simplify(p[0])
        out[f"p{name}_y"] = sp.simplify(p[1])
        out[f"s{name}"] = sp.simplify((p - G).dot(axis))  # signed axial position
    out["a"] = sp.simplify(-out["s1"])
    out["b"] = sp.simplify(out["s2"])
    return out


def a_plus_b_printed() -> sp.Expr:
    """The paper's geometric condition, with the tip radius: D/cos(theta) + 2(R + r) tan(theta)."""
    return D / sp.cos(theta) + 2 * (R + r) * sp.tan(theta)


def eq14() -> list[sp.Eq]:
    """eq 14 as printed (omega positive toward the grasp)."""
    I = sp.Symbol("I", positive=True)
    return [sp.Eq(M * v, P1 - P2), sp.Eq(I * omega, a_s * sp.cos(theta) * P1 + b_s * sp.cos(theta) * P2)]


@cache
@seeded
def eq15() -> dict[str, sp.Expr]:
    """eq 15 from eq 14 with P1 = P2 = P and the contact geometry (r = 0, G at the centre)."""
    I = sp.Symbol("I", positive=True)
    sol = sp.solve(eq14(), [v, omega], dict=True)[0]
    c = contacts()
    subs = {P1: P, P2: P, a_s: c["a"].subs({r: 0, gx: 0, gy: 0}), b_s: c["b"].subs({r: 0, gx: 0, gy: 0})}
    return {"v": sp.simplify(sol[v].subs(subs)),
            "omega": sp.simplify(sp.expand_trig(sp.simplify(sol[omega].subs(subs)))).subs(
                sp.Symbol("I", positive=True), I)}


@cache
@seeded
def turn_and_carry() -> dict[str, sp.Expr]:
    r"""eq 14 solved the other way: the impulses that give a wanted :math:`\omega^*` and a
    wanted speed :math:`v^*` of G along y together,

    .. math:: P_1 = \frac{I\omega^*/\cos\theta + b M v^*}{a + b},\quad
              P_2 = \frac{I\omega^*/\cos\theta - a M v^*}{a + b},

    the arms a and b from eq 14g with G at (g_x, g_y) and the paper's point contact (r = 0).
    With :math:`v^* = 0` both are eq 15's P. Both must be >= 0 (a finger only pushes): the
    speeds a strike can give lie between :math:`-I\omega^*/(b M \cos\theta)` and
    :math:`I\omega^*/(a M \cos\theta)` (``v_lowest``, ``v_highest``)."""
    I = sp.Symbol("I", positive=True)
    w, vs = sp.symbols("omega_star v_star", real=True)
    eqs = [q.subs({omega: w, v: vs}) for q in eq14()]
    sol = sp.solve(eqs, [P1, P2], dict=True)[0]
    c = contacts()
    arms = {a_s: c["a"].subs(r, 0), b_s: c["b"].subs(r, 0)}
    out = {"P_1": sp.simplify(sol[P1].subs(arms)), "P_2": sp.simplify(sol[P2].subs(arms))}
    out["v_lowest"] = sp.simplify(-I * w / (arms[b_s] * M * sp.cos(theta)))
    out["v_highest"] = sp.simplify(I * w / (arms[a_s] * M * sp.cos(theta)))
    return out


def eq15_printed() -> dict[str, sp.Expr]:
    I = sp.Symbol("I", positive=True)
    return {"v": sp.Integer(0), "omega": (D + 2 * R * sp.sin(theta)) * P / I}


@cache
@seeded
def impulse_forms() -> dict[str, dict[str, sp.Expr]]:
    """v (of G, along y) and omega from P1, P2 under the ``paper``, ``push`` and ``normal`` forms."""
    c = contacts()
    G = sp.Matrix([gx, gy])
    I = I_transverse
    p1 = sp.Matrix([c["p1_x"], c["p1_y"]])
    p2 = sp.Matrix([c["p2_x"], c["p2_y"]])
    forms = {}
    # paper: push impulses along +-y at the axial projections of the contact points, the
    # contact taken on the cylinder's surface as the paper's point contact (r = 0)
    ang = (c["a"].subs(r, 0) * sp.cos(theta) * P1 + c["b"].subs(r, 0) * sp.cos(theta) * P2)
    forms["paper"] = {"v_x": sp.Integer(0), "v_y": (P1 - P2) / M, "omega": ang / I}
    # push: the same impulses at the true contact points
    Lz = _cross(p1 - G, sp.Matrix([0, P1])) + _cross(p2 - G, sp.Matrix([0, -P2]))
    forms["push"] = {"v_x": sp.Integer(0), "v_y": (P1 - P2) / M, "omega": sp.simplify(-Lz / I)}
    # normal: impulses along the contact normals (+n from F1, -n from F2)
    J1, J2 = P1 * normal, -P2 * normal
    Lz = _cross(p1 - G, J1) + _cross(p2 - G, J2)
    lin = (J1 + J2) / M
    forms["normal"] = {"v_x": sp.simplify(lin[0]), "v_y": sp.simplify(lin[1]),
                       "omega": sp.simplify(-Lz / I)}
    return forms


def outputs(form: str) -> dict[str, sp.Expr]:
    """Everything a table needs under one form: contact geometry, v and omega."""
    c = contacts()
    f = impulse_forms()[form]
    return {"a": c["a"], "b": c["b"], "p1_x": c["p1_x"], "p1_y": c["p1_y"], "p2_x": c["p2_x"],
            "p2_y": c["p2_y"], "v_x": f["v_x"], "v_y": f["v_y"], "omega": f["omega"]}


FORMS = ("paper", "push", "normal")
