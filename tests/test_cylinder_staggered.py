"""The ``staggered`` cylinder model: the two strikes as two impacts in their order."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from catchplan import cylinder as C
from catchplan.cylinder import CYLINDER_MODELS
from catchplan.cylinder.contact import sequential_solve
from catchplan.cylinder.models import OVERLAP


def _level_contact(th, q, i):
    """Contact ``i``'s arm from G and inward normal at the axis height, from the geometry's
    contact points alone (F1's normal turns +y by theta, F2's is its opposite)."""
    g = C.geometry(th, q)
    inward = np.array([-math.sin(th), math.cos(th), 0.0]) * (1 if i == 0 else -1)
    return np.append(g.p1 if i == 0 else g.p2, 0.0), inward


@pytest.mark.parametrize("first", [0, 1])
def test_two_frictionless_impacts_take_newtons_impulse_each_in_turn(paper_p, first):
    """No friction: the first striker's normal impulse is (1 + e) v_n / K; the second
    meets the contact point moving with the centre's velocity and the spin the first left
    (v + w x rho), and takes its own Newton impulse. omega is the two spins' sum. Written
    here from the rigid-body formulas; to 1e-5: the solver's compliance (1e-6 of K,
    :func:`catchplan.cylinder.contact._delassus`) enters each impact, and the second
    inherits the first's. The point finger: its contact is the level contact here."""
    th = math.radians(30)
    q = paper_p.replace({"cylinder.mu": 0.0})
    c = q.cylinder
    tips = (np.array([0.0, 1.7, 1.1]), np.array([0.0, -1.3, 0.9]))
    fall = np.array([0.0, 0.0, -4.2])
    m_f = C.finger_inverse_mass(q)
    ax = np.array([math.cos(th), math.sin(th), 0.0])
    W = np.outer(ax, ax) / c.axial_inertia + (np.eye(3) - np.outer(ax, ax)) / c.inertia
    v, w, J = fall.copy(), np.zeros(3), [0.0, 0.0]
    for i in (first, 1 - first):
        rho, n = _level_contact(th, q, i)
        arm = np.cross(rho, n)
        K = 1.0 / c.mass + arm @ W @ arm + m_f
        v_n = -(v + np.cross(w, rho) - tips[i]) @ n
        J[i] = (1 + c.e) * v_n / K
        v = v + J[i] * n / c.mass
        w = w + W @ (J[i] * arm)
    got = sequential_solve(th, q, tips, first, tuple(fall), inv_m_finger=m_f)
    assert got.impulse_n == pytest.approx(tuple(J), rel=1e-5)
    assert got.omega == pytest.approx(-w[2], rel=1e-5)
    assert got.v_G == pytest.approx(v - fall, rel=1e-5)
    # the order matters: the other order gives another strike
    other = sequential_solve(th, q, tips, 1 - first, tuple(fall), inv_m_finger=m_f)
    assert abs(other.impulse_n[0] / got.impulse_n[0] - 1) > 1e-3


def test_closer_than_the_overlap_or_not_both_it_is_coulomb_to_the_bit(p):
    th, tips, fall = math.radians(40), (np.array([0.0, 2.0, 1.0]), np.array([0.0, -2.1, 1.2])), 4.3
    s, co = CYLINDER_MODELS.get("staggered"), CYLINDER_MODELS.get("coulomb")
    ref = co.strike_with(th, p, *tips, fall, (0.02, -0.01))
    for dt in (0.0, 0.5 * OVERLAP, -0.99 * OVERLAP, math.nan):
        got = s.strike_with(th, p, *tips, fall, (0.02, -0.01), dt)
        assert got.omega == ref.omega and got.impulse == ref.impulse
    apart = s.strike_with(th, p, *tips, fall, (0.02, -0.01), OVERLAP)
    assert apart.omega != ref.omega
    assert co.strike_with(th, p, *tips, fall, (0.02, -0.01), OVERLAP).omega == ref.omega


def test_a_planned_strike_is_coulombs(p):
    s, co = CYLINDER_MODELS.get("staggered"), CYLINDER_MODELS.get("coulomb")
    th = math.radians(30)
    assert s.strike(th, p, 1.5).omega == co.strike(th, p, 1.5).omega
    assert s.turn(th, p) == co.turn(th, p)


@settings(max_examples=25, deadline=None)
@given(st.floats(10, 50), st.floats(0.8, 2.5), st.floats(0.8, 2.5), st.floats(0.3, 1.5),
       st.floats(0.3, 1.5), st.floats(-0.08, 0.08), st.floats(-0.08, 0.08),
       st.sampled_from([-1.0, 1.0]))
def test_turning_the_strike_half_round_swaps_the_fingers_and_the_order(
        p, theta, a, b, za, zb, ea, eb, sign):
    """F1's and F2's contacts are each other's image under half a turn about the vertical
    through G, which keeps omega: F1 first at (a, za) then F2 at (b, zb) is F1 at (b, zb)
    struck second after F2 at (a, za)."""
    s = CYLINDER_MODELS.get("staggered")
    th = math.radians(theta)
    dt = sign * 2 * OVERLAP
    one = s.strike_with(th, p, np.array([0.0, a, za]), np.array([0.0, -b, zb]), 4.3, (ea, eb), dt)
    two = s.strike_with(th, p, np.array([0.0, b, zb]), np.array([0.0, -a, za]), 4.3, (eb, ea), -dt)
    assert two.omega == pytest.approx(one.omega, rel=1e-9, abs=1e-9)
    assert two.impulse == pytest.approx(one.impulse[::-1], rel=1e-9, abs=1e-12)


def test_first_must_be_a_finger(p):
    with pytest.raises(ValueError, match="first must be 0"):
        sequential_solve(0.5, p, (np.zeros(3), np.zeros(3)), 2)
