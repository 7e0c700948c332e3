"""The derived equations, labelled with the paper's numbers, for ``catchplan derive``.

Each :class:`Equation` holds named expressions (left-hand side name -> sympy expression),
a sentence on how it was obtained, and -- where the paper prints the same equation -- whether
the derivation equals the printed form. Where the two disagree the entry says so and
carries the printed form beside the derived one.
"""

from __future__ import annotations

from typing import Any
from dataclasses import dataclass, field

import sympy as sp

from . import ball as B
from ._random import seeded


@dataclass(frozen=True)
class Equation:
    number: str
    title: str
    how: str
    exprs: dict[str, sp.Basic]
    printed: dict[str, sp.Basic] | None = None
    matches_printed: bool | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)


@seeded
def _equal(a: dict, b: dict) -> bool:
    return all(sp.simplify(sp.sympify(a[k]) - sp.sympify(b[k])) == 0 for k in a)


def ball_equations() -> list[Equation]:
    """eq 6-12 and the coulomb model, in the paper's order."""
    return _impact_equations() + _geometry_equations() + _coulomb_equations()


@seeded
def _impact_equations() -> list[Equation]:
    """eq 6 (premise), its finite-m solution, eq 7, 8, 9."""
    sol = B.eq6_solution()
    e7 = B.eq7()
    e7p = B.eq7_printed()
    name = {B.vxp: "v_xp", B.vyp: "v_yp", B.uxp: "u_xp", B.uyp: "u_yp", B.Jn: "J_N"}
    out = [
        Equation("6", "momentum, friction impulse and restitution at the knock (premise)",
                 "the paper's eq 6, with a finite fingertip mass m",
                 {f"eq6_{i + 1}": eq for i, eq in enumerate(B.eq6())}),
        Equation("7m", "eq 6 solved for the state after the knock, finite m",
                 "sympy.solve of eq 6 for v', u' and the impulse",
                 {name[s]: v for s, v in sol.items()}),
    ]
    same7 = _equal({name[s]: v for s, v in e7.items()}, {name[s]: v for s, v in e7p.items()})
    out.append(Equation("7", "rigid finger: the limit m -> oo of eq 6",
                        "sympy.limit of the finite-m solution", {name[s]: v for s, v in e7.items()},
                        printed={name[s]: v for s, v in e7p.items()}, matches_printed=same7))
    out.append(Equation("8", "direction of the ball after the knock in Sigma_C",
                        "atan2 of the components of u' (the paper writes tan^-1 of their ratio; "
                        "equal where u'_x > 0)", {"C_alpha": B.eq8()}))
    e9 = B.eq9(e7[B.uxp], e7[B.uyp])
    same9 = sp.simplify(sp.tan(e9 + B.theta) - sp.tan(B.eq9_printed() + B.theta)) == 0
    out.append(Equation("9", "the same direction in Sigma_U: U_alpha = -theta + C_alpha",
                        "Sigma_C is turned by -theta from Sigma_U (x_C = [cos t, -sin t])",
                        {"U_alpha": e9}, printed={"U_alpha": B.eq9_printed()},
                        matches_printed=bool(same9),
                        notes=("compared as tan(U_alpha + theta): atan2 keeps the quadrant "
                               "that tan^-1 of the ratio loses",)))
    return out


@seeded
def _geometry_equations() -> list[Equation]:
    """eq 10, 11, the fingertip velocity and eq 12 under the paper's model."""
    g = B.knock_geometry()
    out = []
    out.append(Equation("10", "contact angle from the contact point to the target centre",
                        "atan2(r_oX - r_pX, r_oY - r_pY)", {"theta": B.eq10()},
                        printed={"theta": B.eq10_printed()},
                        matches_printed=bool(sp.simplify(
                            sp.tan(B.eq10()) - (B.roX - B.rpX) / (B.roY - B.rpY)) == 0)))
    out.append(Equation("11", "fingertip position relative to the root joint",
                        "forward kinematics of the two links",
                        {"r_pX": B.eq11()[0], "r_pY": B.eq11()[1]},
                        printed={"r_pX": B.eq11_printed()[0], "r_pY": B.eq11_printed()[1]},
                        matches_printed=_equal({"x": B.eq11()[0], "y": B.eq11()[1]},
                                               {"x": B.eq11_printed()[0], "y": B.eq11_printed()[1]})))
    out.append(Equation("11v", "fingertip velocity, q2 = 90 deg, dq1/dt = omega_f",
                        "eq 11 differentiated; world frame, root joint at X = -b",
                        {"v_X": g.v[0], "v_Y": g.v[1], "r_oY": g.ball[1]}))
    out.append(Equation("12", "U_alpha = f(q1, r_oX) under eq 7 (model paper), one expression",
                        "eq 9 with eq 7, eq 10, eq 11 and the contact |r_o - r_p| = R + r substituted; "
                        "lam = 1/m (0: rigid)", {"U_alpha": B.eq12("paper")}))
    return out


def _coulomb_equations() -> list[Equation]:
    """The coulomb model's branches and its eq 12."""
    out = []
    br = B.coulomb_branches()
    stick = {f"stick_{k}": v for k, v in zip(("u_xp", "u_yp", "v_yp", "J_N", "J_T", "omega_bp"),
                                            (br["stick"][s] for s in (B.uxp, B.uyp, B.vyp, B.Jn,
                                                                      B.Jt, B.wbp)))}
    slip = {f"slip_{k}": v for k, v in zip(("u_xp", "u_yp", "v_yp", "J_N", "J_T", "omega_bp"),
                                          (br["slip"][s] for s in (B.uxp, B.uyp, B.vyp, B.Jn,
                                                                   B.Jt, B.wbp)))}
    out.append(Equation("coulomb", "model coulomb: stick and slip branches and the condition",
                        "Newton restitution on the normal, friction -sigma*mu*J_N opposing the "
                        "slip u_x - v_cx (slip) or the impulse that ends it (stick), ball spin "
                        "omega_b with I = k M R^2",
                        {**stick, **slip, "sticks_if": br["condition"][sp.Symbol("stick")]},
                        notes=("the paper's eq 6 puts +mu*J_N along x_C whatever the slip: that "
                               "is Coulomb friction only while v_cx > u_x, and in the knocking "
                               "geometry u_x = V sin(theta) exceeds v_cx",)))
    out.append(Equation("12c", "U_alpha = f(q1, r_oX) under model coulomb, one expression",
                        "as eq 12 with the coulomb branches", {"U_alpha": B.eq12("coulomb")}))
    return out


def virtual_contact_equations() -> list[Equation]:
    from . import virtual_contact as V

    d = V.eq2()
    j = V.eq4()
    out = [
        Equation("1", "virtual contact point on each link (premise)",
                 "e_i^T (r_o - r_pi) = 0 with r_pi = r_(i-1) + s_i e_i",
                 {"eq1_1": V.eq1(1), "eq1_2": V.eq1(2)}),
        Equation("1s", "eq 1 solved: the foot s_i of the perpendicular from the target",
                 "sympy, linear in s_i", {"s_1": V.foot(1), "s_2": V.foot(2)}),
        Equation("2", "virtual contact distance d_i = ||r_pi - r_o|| - R", "eq 1s substituted",
                 {"d_1": d[0], "d_2": d[1]}),
    ]
    exprs = {f"{n}_{a + 1}{b + 1}": j[n][a, b] for n in ("J", "G") for a in range(2) for b in range(2)}
    out.append(Equation("4", "Jacobians J = dd/dq and G = dd/dr_o of eq 3, d = d(q, r_o)",
                        "sympy derivatives of eq 2", exprs))
    q1d, d_s, g_s = sp.symbols("q_d Delta_d Delta_r_o")
    out.append(Equation("5", "update law q_d = q + J^-1 (Delta d - G Delta r_o)",
                        "eq 4 solved for the joint step; damped least squares near a singular J "
                        "(catchplan.virtual_contact)",
                        {"q_d": sp.Symbol("q") + sp.Symbol("J")**-1 * (d_s - sp.Symbol("G") * g_s)}))
    root = V.root_outputs()
    out.append(Equation("5r", "root joint only, q2 = 90 deg: d and dd/dq1 per candidate",
                        "the foot clipped to each link: perpendicular to link 1 or 2, or the "
                        "distance to the root, the middle joint or the tip",
                        {k: v for k, v in root.items() if k.startswith(("d_", "dd_dq1_"))}))
    return out


@seeded
def cylinder_equations() -> list[Equation]:
    from . import cylinder as C

    c = C.contacts()
    same_ab = sp.simplify(c["a"] + c["b"] - C.a_plus_b_printed()) == 0
    out = [
        Equation("14g", "contact geometry: axial distances a (F1) and b (F2) from G",
                 "tip centre on the finger's line at R + r from the axis",
                 {"a": c["a"], "b": c["b"], "a_plus_b": sp.simplify(c["a"] + c["b"])},
                 printed={"a_plus_b": C.a_plus_b_printed()}, matches_printed=bool(same_ab),
                 notes=("the printed form has r = 0; for theta < 0 the tangent term "
                        "subtracts",)),
        Equation("14", "momentum and angular momentum of the strike (premise, as printed)",
                 "omega positive toward the grasp", {f"eq14_{i + 1}": q for i, q in enumerate(C.eq14())}),
    ]
    e15 = C.eq15()
    p15 = C.eq15_printed()
    same15 = all(sp.simplify(e15[k] - p15[k]) == 0 for k in p15)
    out.append(Equation("15", "P1 = P2 = P: v = 0 and omega", "eq 14 solved, eq 14g substituted (r = 0)",
                        e15, printed=p15, matches_printed=bool(same15)))
    tc = C.turn_and_carry()
    I, w = sp.Symbol("I", positive=True), sp.Symbol("omega_star", real=True)
    at_rest = {sp.Symbol("v_star", real=True): 0, C.gx: 0, C.gy: 0}
    p15 = {k: sp.simplify(tc[k].subs(at_rest)) for k in ("P_1", "P_2")}
    paired = sp.simplify(I * w / (C.D + 2 * C.R * sp.sin(C.theta)))
    out.append(Equation("15c", "P1 != P2: the strike that turns (omega*) and carries G (v*)",
                        "eq 14 solved for P1, P2; eq 14g's arms with G at (g_x, g_y), r = 0",
                        tc, printed={"P_1": paired, "P_2": paired},
                        matches_printed=all(sp.simplify(p15[k] - paired) == 0 for k in p15),
                        notes=("printed: eq 15's P, the case v* = 0 with G at the centre; a "
                               "finger only pushes, so v* lies in [v_lowest, v_highest]",)))
    notes = {
        "paper": ("eq 14's arm a cos(theta) is the moment of the push impulse taken at the "
                  "contact's projection on the axis; the true contact is R off the axis, and "
                  "there the push impulse's arm is D/2 + r sin(theta) (the push form)",),
        "normal": ("frictionless: the normal passes through the axis, so the arm is a",),
        "push": ("the finger's push direction at the true contact point",),
    }
    for form, f in C.impulse_forms().items():
        out.append(Equation(f"15-{form}", f"omega from P1, P2 under the {form} form",
                            "angular impulse about G at the contact points "
                            "(G at (g_x, g_y); I = M (3 R^2 + L^2) / 12)", dict(f),
                            notes=notes[form]))
    return out


def all_equations() -> list[Equation]:
    """Every derived equation, in the paper's order."""
    return virtual_contact_equations() + ball_equations() + cylinder_equations()


def to_json(eqs: list[Equation]) -> dict:
    """An object keyed by equation number; each expression as a sympy-parsable string."""
    out = {}
    for q in eqs:
        entry: dict[str, Any] = {"title": q.title, "how": q.how,
                 "expressions": {k: sp.sstr(v) for k, v in q.exprs.items()}}
        if q.printed is not None:
            entry["printed"] = {k: sp.sstr(v) for k, v in q.printed.items()}
            entry["matches_printed"] = q.matches_printed
        if q.notes:
            entry["notes"] = list(q.notes)
        out[q.number] = entry
    return out


def to_text(eqs: list[Equation], latex: bool = False) -> str:
    lines = []
    for q in eqs:
        lines.append(f"eq {q.number}: {q.title}")
        lines.append(f"  derived: {q.how}")
        if q.matches_printed is not None:
            lines.append("  equals the paper's printed form" if q.matches_printed else
                         "  DIFFERS from the paper's printed form (both shown)")
        for k, v in q.exprs.items():
            lines.append(f"  {k} = {_show(v, latex)}")
        if q.printed is not None and not q.matches_printed:
            for k, v in q.printed.items():
                lines.append(f"  printed {k} = {_show(v, latex)}")
        for n in q.notes:
            lines.append(f"  note: {n}")
        lines.append("")
    return "\n".join(lines)


def _show(v, latex: bool) -> str:
    if latex:
        return sp.latex(v, symbol_names=B.LATEX_NAMES)
    return sp.sstr(v)
