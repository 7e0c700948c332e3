r"""The ball knock of the paper's section III-B, derived with sympy from its premises.

Premises, in the paper's frames (docs/design.md, "Conventions"):

* eq 6 -- momentum along the contact normal and along the tangent (the friction impulse
  :math:`\mu\int N dt`), and Newton's restitution on the normal velocity, with a finite
  fingertip mass :math:`m` (here :math:`\lambda = 1/m`, so the rigid joint is
  :math:`\lambda = 0`);
* eq 10 -- the contact angle :math:`\theta` from the contact geometry;
* eq 11 -- the fingertip position, with :math:`q_2 = 90^\circ` and the root joint turning
  at constant speed :math:`\omega_f`.

Results derived here and compared with the paper's printed forms in the tests: eq 7 (the
limit :math:`m \to \infty` of eq 6), eq 8 and 9 (the direction of the ball after the knock
in :math:`\Sigma_C` and :math:`\Sigma_U`) and eq 12 (:math:`{}^U\alpha = f(q_1, r_{oX})` as
one expression). The ``coulomb`` impact model (friction opposing the slip of the ball's
contact point, ending at sticking, the ball free to spin) is derived here too, with its
slip and stick branches and the condition between them.

Angles use ``atan2`` (the paper writes :math:`\tan^{-1}` of a ratio); the two agree where
the denominator is positive, which the tests check.

This module imports sympy; nothing on a command's hot path imports it. The numeric
functions are generated from these expressions by :mod:`catchplan.derive.codegen`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

from ._random import seeded

# --- symbols ------------------------------------------------------------------------------
q1, q2, D = sp.symbols("q_1 q_2 D", real=True)
L1, L2, b, R, V, w, M = sp.symbols("L_1 L_2 b R V omega_f M", positive=True)
w2 = sp.Symbol("omega_2", real=True)  # the tip joint's speed (knock_geometry's free tip)
r, lam, e, mu = sp.symbols("r lam e mu", nonnegative=True)  # lam = 1/m
k = sp.Symbol("k", positive=True)  # ball inertia ratio I / (M R^2)
m = sp.Symbol("m", positive=True)  # fingertip mass (lambda = 1/m)
sigma = sp.Symbol("sigma", real=True)  # sign of the initial slip, +-1

# velocities in the contact frame Sigma_C, before (plain) and after (primed) the knock
vx, vy, ux, uy = sp.symbols("v_x v_y u_x u_y", real=True)
vxp, vyp, uxp, uyp = sp.symbols("v_xp v_yp u_xp u_yp", real=True)  # p: after (primed)
vcx = sp.Symbol("v_cx", real=True)  # tangential velocity of the finger's material contact point
Jn, Jt, wbp = sp.symbols("J_N J_T omega_bp", real=True)  # normal, tangential impulse; ball spin
theta = sp.Symbol("theta", real=True)
rpX, rpY, roX, roY = sp.symbols("r_pX r_pY r_oX r_oY", real=True)

#: Numeric argument order of every generated ball function.
ARGS = (q1, D, L1, L2, b, r, R, V, w, e, mu, M, k, lam)
#: How symbols print in LaTeX where their plain name is kept parsable.
LATEX_NAMES = {vxp: "v'_x", vyp: "v'_y", uxp: "u'_x", uyp: "u'_y", wbp: "\\omega'_b",
               lam: "\\lambda", Jn: "\\int N dt", Jt: "J_T", vcx: "v_{cx}"}

ARG_NAMES = ("q1", "D", "l1", "l2", "base", "tip_radius", "R", "V", "speed", "e", "mu",
             "M", "k", "inv_m")


# --- eq 6 and eq 7 ------------------------------------------------------------------------


def eq6() -> list[sp.Eq]:
    """The paper's eq 6 with a finite fingertip mass m, as four equations.

    ``Jn`` stands for :math:`\\int N dt`; the friction impulse on the ball is
    :math:`+\\mu J_N` along :math:`x_C`, exactly as printed.
    """
    return [
        sp.Eq(Jn, -m * (vyp - vy)),
        sp.Eq(Jn, M * (uyp - uy)),
        sp.Eq(mu * Jn, -m * (vxp - vx)),
        sp.Eq(mu * Jn, M * (uxp - ux)),
        sp.Eq(-e * (vy - uy), vyp - uyp),
    ]


@cache
@seeded
def eq6_solution() -> dict[sp.Symbol, sp.Expr]:
    """eq 6 solved for the velocities after the knock and the impulse, finite m."""
    (sol,) = sp.solve(eq6(), [vxp, vyp, uxp, uyp, Jn], dict=True)
    return {s: sp.simplify(v) for s, v in sol.items()}


@cache
@seeded
def eq7() -> dict[sp.Symbol, sp.Expr]:
    """eq 7: the limit m -> infinity of eq 6 (the finger is not moved by the knock)."""
    return {s: sp.simplify(sp.limit(v, m, sp.oo)) for s, v in eq6_solution().items()}


def eq7_printed() -> dict[sp.Symbol, sp.Expr]:
    """eq 7 exactly as the paper prints it."""
    return {
        vxp: vx,
        vyp: vy,
        uxp: ux + mu * (1 + e) * (vy - uy),
        uyp: (1 + e) * vy - e * uy,
        Jn: (1 + e) * M * (vy - uy),
    }


# --- the coulomb model ----------------------------------------------------------------------


def coulomb_equations() -> list[sp.Eq]:
    """Premises of the ``coulomb`` model in Sigma_C.

    Normal: momentum and Newton restitution as in eq 6. Tangent: the friction impulse
    ``Jt`` changes the ball's velocity, the finger's (through lambda = 1/m) and the ball's
    spin (I = k M R^2, the ball not spinning before; the contact point sits at -R n from
    the ball centre, so the angular impulse is +R Jt, counter-clockwise). The ball's
    contact point moves along x_C at u_x + R omega_b, the finger's at ``v_cx``.
    """
    return [
        sp.Eq(Jn, M * (uyp - uy)),
        sp.Eq(vyp - vy, -lam * Jn),
        sp.Eq(-e * (vy - uy), vyp - uyp),
        sp.Eq(Jt, M * (uxp - ux)),
        sp.Eq(k * M * R**2 * wbp, R * Jt),
    ]


def slip(before: bool = True) -> sp.Expr:
    """Slip of the ball's contact point over the finger's, along x_C."""
    if before:
        return ux - vcx
    return (uxp + R * wbp) - (vcx - lam * Jt)


@cache
@seeded
def coulomb_branches() -> dict[str, dict[sp.Symbol, sp.Expr]]:
    """The ``coulomb`` model's two branches, solved.

    ``stick``: the tangential impulse brings the slip to zero. ``slip``: it is
    :math:`-\\sigma\\mu J_N`, :math:`\\sigma` the sign of the slip before the knock. The
    ``condition`` entry is :math:`|J_T^{stick}| \\le \\mu J_N`: sticking happens when the
    impulse it needs stays inside the friction cone. Because the sphere's normal passes
    through its centre and the fingertip mass is the same in both directions, the normal
    and tangential problems decouple, and a contact that sticks stays stuck.
    """
    unknowns = [uxp, uyp, vyp, Jn, Jt, wbp]
    base_eqs = coulomb_equations()
    (stick,) = sp.solve(base_eqs + [sp.Eq(slip(before=False), 0)], unknowns, dict=True)
    (slipping,) = sp.solve(base_eqs + [sp.Eq(Jt, -sigma * mu * Jn)], unknowns, dict=True)
    stick = {s: sp.simplify(v) for s, v in stick.items()}
    slipping = {s: sp.simplify(v) for s, v in slipping.items()}
    cond = sp.Le(sp.Abs(stick[Jt]), mu * stick[Jn])
    return {"stick": stick, "slip": slipping, "condition": {sp.Symbol("stick"): cond}}


# --- geometry: eq 10, eq 11 ---------------------------------------------------------------


def eq11(q2_value: sp.Expr | None = None) -> sp.Matrix:
    """eq 11: fingertip position relative to the root joint."""
    q2v = q2 if q2_value is None else q2_value
    return L1 * sp.Matrix([sp.sin(q1), sp.cos(q1)]) + L2 * sp.Matrix([sp.sin(q1 + q2v), sp.cos(q1 + q2v)])


def eq11_printed() -> sp.Matrix:
    return L1 * sp.Matrix([sp.sin(q1), sp.cos(q1)]) + L2 * sp.Matrix([sp.sin(q1 + q2), sp.cos(q1 + q2)])


def eq10() -> sp.Expr:
    """eq 10: orientation of Sigma_C from the contact point to the target centre (atan2)."""
    return sp.atan2(roX - rpX, roY - rpY)


def eq10_printed() -> sp.Expr:
    return sp.atan((roX - rpX) / (roY - rpY))


@dataclass(frozen=True)
class Knock:
    """Every quantity of the knock as an expression in :data:`ARGS`."""

    tip: sp.Matrix  # fingertip point in the world frame (the centre of the tip sphere)
    radicand: sp.Expr  # (R + r)^2 - (r_oX - r_pX)^2, >= 0 where contact exists
    ball: sp.Matrix  # ball centre at contact
    theta: sp.Expr  # contact angle (eq 10)
    n: sp.Matrix  # contact normal y_C
    xc: sp.Matrix  # x_C
    v: sp.Matrix  # fingertip velocity, world
    v_c: sp.Matrix  # fingertip velocity in Sigma_C
    vcx: sp.Expr  # tangential velocity of the finger's material contact point
    u_c: sp.Matrix  # ball velocity before, Sigma_C


@cache
@seeded
def knock_geometry(free_tip: bool = False) -> Knock:
    r"""Geometry and kinematics of the knock at root angle q1 and drop offset D.

    The root joint is at X = -b, the ball falls at X = -D at speed V; the ball centre sits
    at R + r from the fingertip point, above it (eq 10 with ``|r_o - r_p| = R + r``, solved for
    r_oY on the upper root); the fingertip velocity is eq 11 differentiated at
    dq1/dt = omega_f.

    With ``free_tip`` the tip joint is where it is and turning too: eq 11 at the symbol
    q2, the fingertip velocity :math:`\partial r_p/\partial q_1\,\omega_f +
    \partial r_p/\partial q_2\,\omega_2` and the tip link turning at
    :math:`\omega_f + \omega_2` (:func:`tip_geometry`: the finger as the simulator
    had it at the contact, not as the design assumes it).
    """
    rel = eq11() if free_tip else eq11(sp.pi / 2)
    tip = sp.Matrix([-b, 0]) + rel
    y = sp.Symbol("y", real=True)
    roots = sp.solve(sp.Eq((-D - tip[0]) ** 2 + (y - tip[1]) ** 2, (R + r) ** 2), y)
    # the two roots are r_pY -+ sqrt(radicand): keep the ball above the tip
    upper = [s for s in roots if not sp.simplify(s - tip[1]).could_extract_minus_sign()]
    if len(upper) != 1:
        raise RuntimeError(f"cannot pick the upper contact root from {roots}")
    ball_y = upper[0]
    ball = sp.Matrix([-D, ball_y])
    radicand = (R + r) ** 2 - (-D - tip[0]) ** 2
    th = eq10().subs({roX: ball[0], roY: ball[1], rpX: tip[0], rpY: tip[1]})
    n = sp.Matrix([sp.sin(theta), sp.cos(theta)])
    xc = sp.Matrix([sp.cos(theta), -sp.sin(theta)])
    v = sp.diff(tip, q1) * w
    if free_tip:
        v = v + sp.diff(tip, q2) * w2
    v_c = sp.Matrix([v.dot(xc), v.dot(n)])
    # the link turns clockwise at omega_f (+ omega_2): a material point at r n from the tip
    # centre moves at v + (-omega z) x (r n)
    omega_cross = sp.Matrix([r * n[1], -r * n[0]]) * (w + w2 if free_tip else w)
    vcx_expr = (v + omega_cross).dot(xc)
    u_c = sp.Matrix([sp.Matrix([0, -V]).dot(xc), sp.Matrix([0, -V]).dot(n)])
    return Knock(tip, radicand, ball, th, n, xc, v, v_c, sp.simplify(vcx_expr), u_c)


#: Argument order of the generated :func:`tip_geometry` (the tip joint's angle q2 and
#: speed omega_2 after q1; no impact parameters).
TIP_ARGS = (q1, q2, D, L1, L2, b, r, R, V, w, w2)
TIP_ARG_NAMES = ("q1", "q2", "D", "l1", "l2", "base", "tip_radius", "R", "V", "speed", "q2_rate")


def tip_geometry() -> dict[str, sp.Expr]:
    """The knock's geometry and the velocities before it, with the tip joint free
    (:func:`knock_geometry` with ``free_tip``), in :data:`TIP_ARGS`: what a model of the
    impact needs to meet the finger as it was (the C frame's tip and ball velocities,
    the tangential velocity of the finger's material contact point)."""
    g = knock_geometry(free_tip=True)
    sub = {theta: g.theta}
    return {
        "tip_x": g.tip[0], "tip_y": g.tip[1], "ball_y": g.ball[1], "radicand": g.radicand,
        "theta": g.theta, "v_x": g.v[0], "v_y": g.v[1],
        "v_t": g.v_c[0].subs(sub), "v_n": g.v_c[1].subs(sub), "v_ct": g.vcx.subs(sub),
        "u_t": g.u_c[0].subs(sub), "u_n": g.u_c[1].subs(sub),
    }


# --- eq 8, 9, 12 and the per-model outputs --------------------------------------------------


def eq8(uxp_: sp.Expr = uxp, uyp_: sp.Expr = uyp) -> sp.Expr:
    """eq 8: argument of the ball velocity after the knock in Sigma_C (atan2)."""
    return sp.atan2(uyp_, uxp_)


def eq9(uxp_: sp.Expr = uxp, uyp_: sp.Expr = uyp) -> sp.Expr:
    """eq 9: the same direction in Sigma_U, U_alpha = -theta + C_alpha."""
    return -theta + eq8(uxp_, uyp_)


def eq9_printed() -> sp.Expr:
    return -theta + sp.atan(((1 + e) * vy - e * uy) / (ux + mu * (1 + e) * (vy - uy)))


@seeded
def _impact_paper() -> dict[sp.Symbol, sp.Expr]:
    sol = eq6_solution()
    out = {s: sp.simplify(sol[s].subs(m, 1 / lam)) for s in (uxp, uyp, Jn)}
    out[Jt] = mu * out[Jn]
    out[wbp] = sp.Integer(0)
    return out


def _impact_coulomb() -> dict[sp.Symbol, sp.Expr]:
    br = coulomb_branches()
    st, sl = br["stick"], br["slip"]
    sticks = br["condition"][sp.Symbol("stick")]
    sgn = sp.sign(slip(before=True))
    out = {}
    for s in (uxp, uyp, Jn, Jt, wbp):
        out[s] = sp.Piecewise((st[s], sticks), (sl[s].subs(sigma, sgn), True))
    out[sp.Symbol("stick")] = sp.Piecewise((1, sticks), (0, True))
    return out


#: Impact models derived here, by name. Each maps C-frame velocities before the knock to
#: the ball's velocity after it, the normal and tangential impulse and the ball's spin.
IMPACTS = {"paper": _impact_paper, "coulomb": _impact_coulomb}

#: Names of the outputs of every generated ball function, in order.
OUTPUTS = ("tip_x", "tip_y", "ball_y", "radicand", "theta", "v_x", "v_y", "v_n", "u_n",
           "u_out_x", "u_out_y", "impulse_n", "impulse_t", "spin", "stick", "alpha")
#: The outputs that do not depend on the impact: the contact's geometry and the velocities
#: before it (generated on their own as ``knock_contact``, which every model shares).
CONTACT_OUTPUTS = OUTPUTS[:9]


@cache
def knock(model: str) -> dict[str, sp.Expr]:
    """Every output of the knock under impact ``model`` as expressions in :data:`ARGS`.

    ``alpha`` is eq 12, U_alpha = f(q1, r_oX), assembled from eq 9, 10, 11 and the model.
    """
    g = knock_geometry()
    imp = IMPACTS[model]()
    sub_c = {vx: g.v_c[0], vy: g.v_c[1], ux: g.u_c[0], uy: g.u_c[1], vcx: g.vcx}
    th_sub = {theta: g.theta}

    def full(expr: sp.Expr) -> sp.Expr:
        return sp.sympify(expr).subs(sub_c).subs(th_sub)

    uxp_e, uyp_e = imp[uxp], imp[uyp]
    world = uxp_e * g.xc + uyp_e * g.n
    out = {
        "tip_x": g.tip[0],
        "tip_y": g.tip[1],
        "ball_y": g.ball[1],
        "radicand": g.radicand,
        "theta": g.theta,
        "v_x": g.v[0],
        "v_y": g.v[1],
        "v_n": full(g.v_c[1]),
        "u_n": full(g.u_c[1]),
        "u_out_x": full(world[0]),
        "u_out_y": full(world[1]),
        "impulse_n": full(imp[Jn]),
        "impulse_t": full(imp[Jt]),
        "spin": full(imp[wbp]),
        "stick": full(imp.get(sp.Symbol("stick"), sp.Integer(0))),
        "alpha": full(eq9(uxp_e, uyp_e)),
    }
    return out


def eq12(model: str = "paper") -> sp.Expr:
    """eq 12: U_alpha = f(q1, r_oX) as one expression (r_oX = -D)."""
    return knock(model)["alpha"].subs(D, -roX)


# --- sensitivity: dU_alpha/dp for the implicit derivative of eq 13 --------------------------

#: Arguments whose influence on U_alpha is derived; q1 first (the implicit function's
#: denominator: dq1d/dp = -(df/dp) / (df/dq1)).
SENS_ARGS = (q1, L1, L2, b, r, V, w, e, mu, lam)
SENS_NAMES = ("q1", "l1", "l2", "base", "tip_radius", "V", "speed", "e", "mu", "inv_m")


def _drop_sign_derivatives(expr: sp.Expr) -> sp.Expr:
    """d sign(x)/dp is zero wherever it is defined (sign is piecewise constant); sympy leaves
    it as an unevaluated Derivative, which no numeric printer takes."""
    out = expr.replace(lambda x: isinstance(x, sp.Derivative) and isinstance(x.expr, sp.sign),
                       lambda x: sp.Integer(0))
    left = out.atoms(sp.Derivative)
    if left:
        raise RuntimeError(f"unevaluated derivatives remain: {sorted(map(str, left))[:2]}")
    return out


@cache
def sensitivity(model: str) -> dict[str, sp.Expr]:
    """dU_alpha/dp for p in :data:`SENS_ARGS` under ``model`` (``dalpha_d<name>``), and the
    ``stick`` flag (for ``coulomb`` the derivative is that of the branch in effect; at the
    stick/slip boundary it is one-sided)."""
    a = knock(model)["alpha"]
    out = {f"dalpha_d{n}": _drop_sign_derivatives(sp.diff(a, s))
           for s, n in zip(SENS_ARGS, SENS_NAMES)}
    out["stick"] = knock(model)["stick"]
    return out
