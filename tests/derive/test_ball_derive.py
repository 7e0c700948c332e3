"""The ball derivation against the paper's printed forms and its physical limits."""

import math

import numpy as np
import pytest
import sympy as sp

from catchplan.derive import ball as B


def test_eq7_is_the_rigid_limit_and_equals_the_printed_form():
    derived, printed = B.eq7(), B.eq7_printed()
    assert set(derived) == set(printed)
    for s in printed:
        assert sp.simplify(derived[s] - printed[s]) == 0, s


@pytest.fixture(scope="module")
def finite():
    return B.eq6_solution()


def test_finite_m_mu_zero_leaves_tangential_velocities(finite):
    assert sp.simplify(finite[B.uxp].subs(B.mu, 0) - B.ux) == 0
    assert sp.simplify(finite[B.vxp].subs(B.mu, 0) - B.vx) == 0


def test_finite_m_e_zero_is_plastic(finite):
    assert sp.simplify((finite[B.uyp] - finite[B.vyp]).subs(B.e, 0)) == 0


def test_finite_m_e_one_keeps_normal_energy(finite):
    s = {B.e: 1, B.mu: 0}
    before = B.M * B.uy**2 + B.m * B.vy**2
    after = (B.M * finite[B.uyp]**2 + B.m * finite[B.vyp]**2).subs(s)
    assert sp.simplify(after - before) == 0


def test_finite_m_conserves_momentum(finite):
    for a, b, c, d in ((B.uyp, B.uy, B.vyp, B.vy), (B.uxp, B.ux, B.vxp, B.vx)):
        assert sp.simplify(B.M * (finite[a] - b) + B.m * (finite[c] - d)) == 0


def test_eq11_at_known_postures():
    """eq 11 against postures whose tip is known without it: straight up, bent level
    toward the centre, lying flat outward."""
    vals = {B.L1: 0.067, B.L2: 0.03}
    for q1v, q2v, want in ((0, 0, (0, 0.097)), (0, sp.pi / 2, (0.03, 0.067)),
                           (-sp.pi / 2, 0, (-0.097, 0)), (sp.pi / 2, -sp.pi / 2, (0.067, 0.03))):
        got = B.eq11().subs({**vals, B.q1: q1v, B.q2: q2v})
        assert [float(x) for x in got] == pytest.approx(want, abs=1e-15)


def test_eq10_is_the_direction_from_the_contact_to_the_centre_in_every_quadrant():
    """Derived eq 10 uses atan2: the normal points at the centre wherever it is; the
    printed atan of the ratio agrees above the contact point and is off by 180 deg below."""
    for (dx, dy), want in (((0, 1), 0), ((1, 0), 90), ((0, -1), 180), ((-1, 1), -45),
                           ((1, -1), 135)):
        vals = {B.roX: dx, B.roY: dy, B.rpX: 0, B.rpY: 0}
        assert math.degrees(float(B.eq10().subs(vals))) == pytest.approx(want)
    below = {B.roX: 1, B.roY: -1, B.rpX: 0, B.rpY: 0}
    assert math.degrees(float(B.eq10_printed().subs(below))) == pytest.approx(-45)


def test_eq9_equals_printed_where_the_denominator_is_positive():
    e7 = B.eq7()
    derived = B.eq9(e7[B.uxp], e7[B.uyp])
    vals = {B.theta: 0.8, B.e: 0.7, B.mu: 0.2, B.vy: 2.0, B.uy: -3.0, B.ux: 3.3}
    assert float(derived.subs(vals)) == pytest.approx(float(B.eq9_printed().subs(vals)), abs=1e-14)


@pytest.fixture(scope="module")
def branches():
    return B.coulomb_branches()


def test_coulomb_normal_matches_eq6(branches, finite):
    for br in ("stick", "slip"):
        for s in (B.uyp, B.Jn):
            assert sp.simplify(branches[br][s] - finite[s].subs(B.m, 1 / B.lam)) == 0


def test_coulomb_stick_ends_the_slip(branches):
    st = branches["stick"]
    after = B.slip(before=False).subs(st)
    assert sp.simplify(after) == 0


def test_coulomb_mu_zero_is_frictionless_under_both_models(branches):
    sl = branches["slip"]
    assert sp.simplify(sl[B.uxp].subs(B.mu, 0) - B.ux) == 0
    assert sp.simplify(B.eq7()[B.uxp].subs(B.mu, 0) - B.ux) == 0
    assert sl[B.wbp].subs(B.mu, 0) == 0


def test_coulomb_large_mu_sticks(branches):
    cond = branches["condition"][sp.Symbol("stick")]
    vals = {B.M: 0.035, B.k: 0.4, B.lam: 0, B.e: 0.7, B.vy: 2.0, B.uy: -3.0, B.ux: 3.3, B.vcx: 0.4}
    assert bool(cond.subs({**vals, B.mu: 10.0}))
    assert not bool(cond.subs({**vals, B.mu: 0.01}))


def test_coulomb_stick_rigid_solid_ball_keeps_five_sevenths():
    # a solid ball (k = 2/5) sticking on a rigid surface keeps 5/7 of its tangential
    # slip speed relative to the surface: the textbook rolling result
    st = B.coulomb_branches()["stick"]
    ux_after = st[B.uxp].subs({B.k: sp.Rational(2, 5), B.lam: 0, B.vcx: 0})
    assert sp.simplify(ux_after - sp.Rational(5, 7) * B.ux) == 0


def test_friction_opposes_the_slip_in_the_knocking_geometry(p):
    """The paper's eq 6 pushes +x_C; the falling ball slips faster than the tip along x_C, so
    coulomb's friction on the ball is -x_C there."""
    from catchplan import ball

    k_c = ball.knock(math.radians(-54.7), 0.06, p, "coulomb")
    k_p = ball.knock(math.radians(-54.7), 0.06, p, "paper")
    assert float(k_c.impulse_t) < 0 < float(k_p.impulse_t)
    assert float(k_c.alpha) > float(k_p.alpha) + math.radians(10)


def test_eq12_is_one_expression_in_q1_and_roX():
    expr = B.eq12("paper")
    assert B.roX in expr.free_symbols and B.q1 in expr.free_symbols
    assert B.D not in expr.free_symbols and B.theta not in expr.free_symbols


def test_generated_equals_fresh_lambdify_and_the_hand_written_scalar(p):
    """Three routes to one number: the committed module, a fresh lambdify of the
    derivation, and the hand-written math implementation."""
    from catchplan import ball
    from catchplan.ball import scalar as ball_scalar
    from catchplan._generated import ball as G

    rng = np.random.default_rng(7)
    for model in ("paper", "coulomb"):
        exprs = B.knock(model)
        fresh = sp.lambdify(B.ARGS, exprs["alpha"], modules="numpy")
        n = 0
        while n < 60:
            q1 = rng.uniform(-1.4, 0.6)
            D = rng.uniform(0.0, 0.12)
            over = dict(tip_radius=rng.uniform(0, 0.006), mu=rng.uniform(0, 1),
                        e=rng.uniform(0, 1), inv_m=rng.choice([0.0, rng.uniform(0, 50)]))
            k = ball.knock(q1, D, p, model, **over)
            if not bool(k.valid):
                continue
            n += 1
            args = ball.model_args(p, **over)
            args = {k: args[k] for k in ball.GENERATED_ARGS[2:]}  # the derived functions'
            gen = getattr(G, f"knock_{model}")(q1, D, *args.values())[-1]
            assert gen == pytest.approx(float(fresh(q1, D, *args.values())), abs=1e-12)
            assert gen == pytest.approx(ball_scalar.alpha(q1, D, *args.values(), model=model),
                                        abs=1e-12)
