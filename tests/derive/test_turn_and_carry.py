"""The strike that turns and carries (eq 15c): eq 14 solved for P1 != P2, against the
paper's P1 = P2 case (eq 15), the impulse forms it came from, and an independent numeric
solve of eq 14 with the arms computed from the contact geometry by hand."""

import math

import numpy as np
import pytest
import sympy as sp

from catchplan.derive import cylinder as C

I_s = sp.Symbol("I", positive=True)
W = sp.Symbol("omega_star", real=True)
V = sp.Symbol("v_star", real=True)


@pytest.fixture(scope="module")
def tc():
    return C.turn_and_carry()


def test_with_no_carry_and_g_at_the_centre_both_impulses_are_eq15s(tc):
    """v* = 0, G at the centre: P1 = P2 = P, and eq 15's omega = (D + 2 R sin theta) P / I
    gives back omega*."""
    at_rest = {V: 0, C.gx: 0, C.gy: 0}
    p1, p2 = (sp.simplify(tc[k].subs(at_rest)) for k in ("P_1", "P_2"))
    assert sp.simplify(p1 - p2) == 0
    omega15 = C.eq15_printed()["omega"].subs(C.P, p1)
    assert sp.simplify(omega15 - W) == 0


def test_the_impulses_give_back_the_wanted_turn_and_carry(tc):
    """Put into eq 14's own impulse form (``paper``: v_y = (P1 - P2)/M, omega from the
    arms a cos theta, b cos theta), P1 and P2 give omega* and v* for any G."""
    form = C.impulse_forms()["paper"]
    subs = {C.P1: tc["P_1"], C.P2: tc["P_2"], I_s: C.I_transverse}
    got_w = form["omega"].subs(subs).subs(I_s, C.I_transverse)
    w_star = W.subs(I_s, C.I_transverse)
    assert sp.simplify(form["v_y"].subs(subs) - V) == 0
    assert sp.simplify((got_w - w_star).subs(I_s, C.I_transverse)) == 0


def test_at_its_bounds_one_finger_does_not_push(tc):
    for bound, idle in (("v_highest", "P_2"), ("v_lowest", "P_1")):
        assert sp.simplify(tc[idle].subs(V, tc[bound])) == 0, bound


@pytest.mark.parametrize("theta_deg,gx,v_star", [(30.0, 0.0, 0.0), (30.0, 0.012, 0.2),
                                                 (-20.0, -0.02, -0.15), (50.0, 0.005, 0.05)])
def test_against_a_numeric_solve_of_eq14(tc, theta_deg, gx, v_star):
    """Independently: the arms from the contact lines by hand (F1 meets the face at -R along
    the axis normal on x = -D/2, F2 the face at +R on x = +D/2, r = 0), eq 14 solved by
    numpy as a 2 x 2 system; the derived P1, P2 agree to 1e-12."""
    D, R, L, M = 0.05, 0.025, 0.20, 0.0118
    th = math.radians(theta_deg)
    I = M * (3 * R * R + L * L) / 12
    w_star = 25.0
    a = (D / 2 + gx + R * math.sin(th)) / math.cos(th)
    b = (D / 2 - gx + R * math.sin(th)) / math.cos(th)
    A = np.array([[1.0, -1.0], [a * math.cos(th), b * math.cos(th)]])
    want = np.linalg.solve(A, [M * v_star, I * w_star])
    vals = {C.theta: th, C.D: D, C.R: R, C.M: M, C.gx: gx, C.gy: 0.013, I_s: I, W: w_star,
            V: v_star}
    got = [float(tc[k].subs(vals)) for k in ("P_1", "P_2")]
    assert got == pytest.approx(want.tolist(), rel=1e-12, abs=1e-15)
    lo, hi = (float(tc[k].subs(vals)) for k in ("v_lowest", "v_highest"))
    assert lo == pytest.approx(-I * w_star / (b * M * math.cos(th)))
    assert hi == pytest.approx(I * w_star / (a * M * math.cos(th)))


def test_derive_prints_it_and_says_it_holds_the_papers_case():
    from catchplan.derive import report

    (eq,) = [q for q in report.cylinder_equations() if q.number == "15c"]
    assert eq.matches_printed is True
    assert set(eq.exprs) == {"P_1", "P_2", "v_lowest", "v_highest"}


@pytest.mark.parametrize("theta_deg,g,v_star", [(30.0, (0.0, 0.0), 0.0), (30.0, (0.012, 0.004), 0.2),
                                                (-20.0, (-0.02, 0.0), -0.15), (50.0, (0.005, -0.01), 0.05)])
def test_the_numbers_are_the_derivations(tc, theta_deg, g, v_star):
    """``catchplan.cylinder.turn_and_carry`` and ``carry_limits`` (eq 15c in numbers, the arms
    from the generated contact geometry) against the derived expressions evaluated at the
    same point, with the paper's point contact (r = 0) on both sides."""
    from catchplan import cylinder, params

    p = params.load(overrides={"finger.tip_radius": 0.0})
    c = p.cylinder
    th, w_star = math.radians(theta_deg), 25.0
    got = cylinder.turn_and_carry(th, p, w_star, v_star, g=g)
    vals = {C.theta: abs(th), C.D: p.hand.finger_interval, C.R: c.radius, C.M: c.mass,
            C.gx: g[0], C.gy: g[1], I_s: c.inertia, W: w_star, V: v_star}
    want = [float(tc[k].subs(vals)) for k in ("P_1", "P_2")]
    assert list(got) == pytest.approx(want, rel=1e-12)
    lims = cylinder.carry_limits(th, p, w_star, g=g)
    assert list(lims) == pytest.approx([float(tc[k].subs(vals)) for k in ("v_lowest", "v_highest")],
                                       rel=1e-12)
    if v_star == 0.0:  # the paired strike: eq 15's P for both
        assert got[0] == pytest.approx(got[1], rel=1e-14)
