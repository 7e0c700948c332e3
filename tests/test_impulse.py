"""The planar frictional impact in impulse space (catchplan.impulse), checked against
independent routes: the closed form of an uncoupled contact, and a numerical integration of
Routh's equations dc = K dP with scipy."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from catchplan import impulse


def _integrate(K, c0, mu, e, law, eps=1e-7):
    """Routh's equations integrated over the normal impulse p with a smoothed sign of the
    slip (friction ratio -mu tanh(c_t / eps)): (P_t, p_f) at the end of the impact."""
    (Ktt, Ktn), (_, Knn) = K

    def rhs(p, y):
        c_t, c_n, P_t, work = y
        r = -mu * math.tanh(c_t / eps)
        if abs(Ktn) <= mu * Ktt and abs(c_t) < 1e3 * eps:  # on the sticking manifold
            r = max(-mu, min(mu, -Ktn / Ktt - c_t / (eps * Ktt)))
        return [Ktt * r + Ktn, Ktn * r + Knn, r, c_n]

    def compressed(p, y):
        return y[1]
    compressed.terminal, compressed.direction = True, 1
    y0 = [c0[0], c0[1], 0.0, 0.0]
    a = solve_ivp(rhs, (0, 10.0), y0, events=compressed, method="LSODA", rtol=1e-10,
                  atol=1e-13, max_step=1e-3)
    p_c, y_c = a.t[-1], a.y[:, -1]
    if law == "newton":
        def end(p, y):
            return y[1] + e * c0[1]
    else:
        w_c = y_c[3]

        def end(p, y):
            return y[3] - (1 - e**2) * w_c
    end.terminal, end.direction = True, 1
    b = solve_ivp(rhs, (p_c, 10.0), y_c, events=end, method="LSODA", rtol=1e-10, atol=1e-13,
                  max_step=1e-3)
    return b.y[2, -1], b.t[-1]


# coupled contacts: slip that stops and sticks, stops and reverses, never stops
CASES = [
    (((2.0, 0.6), (0.6, 1.0)), (0.5, -1.0), 0.4, 0.6),    # stops, sticks (|Ktn| <= mu Ktt)
    (((2.0, 0.9), (0.9, 1.0)), (0.3, -1.0), 0.3, 0.8),    # stops, reverses
    (((2.0, -0.8), (-0.8, 1.0)), (-0.4, -1.0), 0.2, 0.5),  # the other sign of coupling
    (((1.5, 0.5), (0.5, 2.0)), (2.0, -1.0), 0.1, 0.7),    # slides throughout
    (((2.0, 0.6), (0.6, 1.0)), (0.0, -1.0), 0.1, 0.5),    # starts at rest: reverses at once
]


@pytest.mark.parametrize("law", impulse.LAWS)
@pytest.mark.parametrize("K,c0,mu,e", CASES)
def test_the_closed_form_is_the_integrated_one(K, c0, mu, e, law):
    got = impulse.solve(K[0][0], K[0][1], K[1][1], *c0, mu, e, law)
    P_t, p_f = _integrate(K, c0, mu, e, law)
    assert float(got.P_n) == pytest.approx(p_f, rel=1e-5, abs=1e-7)
    assert float(got.P_t) == pytest.approx(P_t, rel=1e-5, abs=1e-7)


def test_an_uncoupled_contact_is_the_coulomb_closed_form():
    """K_tn = 0: P_n = (1 + e) |c_n| / K_nn under both laws, and P_t the sticking impulse
    -c_t / K_tt clipped to the cone -- the ``coulomb`` ball model's algebra."""
    rng = np.random.default_rng(3)
    Ktt, Knn = rng.uniform(0.5, 3, 50), rng.uniform(0.5, 3, 50)
    c_t, c_n = rng.uniform(-2, 2, 50), -rng.uniform(0.1, 2, 50)
    mu, e = rng.uniform(0, 1, 50), rng.uniform(0, 1, 50)
    jn = (1 + e) * -c_n / Knn
    jt = np.clip(-c_t / Ktt, -mu * jn, mu * jn)
    for law in impulse.LAWS:
        got = impulse.solve(Ktt, 0.0, Knn, c_t, c_n, mu, e, law)
        np.testing.assert_allclose(got.P_n, jn, rtol=1e-12)
        np.testing.assert_allclose(got.P_t, jt, rtol=1e-12, atol=1e-15)
        np.testing.assert_array_equal(got.stick, np.abs(c_t / Ktt) < mu * jn)


def _energy_change(K, c0, imp):
    """The bodies' kinetic energy change, P . c0 + P^T K P / 2 (contact-space form)."""
    P = np.array([float(imp.P_t), float(imp.P_n)])
    return float(P @ np.asarray(c0) + 0.5 * P @ np.asarray(K) @ P)


@settings(max_examples=300, deadline=None)
@given(st.floats(0.3, 3), st.floats(-0.95, 0.95), st.floats(0.3, 3), st.floats(-3, 3),
       st.floats(0.05, 3), st.floats(0, 1.5), st.floats(0, 1))
@example(0.5, 0.0, 1.0, 5e-324, 1.0, 1.0, 1.0)  # a subnormal slip: it stops at once
def test_stronge_never_makes_energy(ktt, rho, knn, c_t, c_n, mu, e):
    Ktn = rho * math.sqrt(ktt * knn)  # K stays positive definite
    imp = impulse.solve(ktt, Ktn, knn, c_t, -c_n, mu, e, "stronge")
    assume(np.isfinite(imp.P_n))  # a jam: no impact to judge
    K = [[ktt, Ktn], [Ktn, knn]]
    assert _energy_change(K, (c_t, -c_n), imp) <= 1e-9 * (c_t**2 + c_n**2) * (1 / ktt + 1 / knn)


@pytest.mark.parametrize("c_t", [5e-324, -5e-324, 1e-310, 1e-300])
@pytest.mark.parametrize("law", impulse.LAWS)
def test_a_vanishing_slip_stops_instead_of_sliding_on(c_t, law):
    """A tangential speed too small to matter (down to the smallest subnormal) ends the
    way no slip at all ends: sticking, with no tangential impulse to speak of. Found by the
    energy test above: the product of dc_t/dp and c_t underflowed to 0, the slide never
    stopped, and the contact left sliding at 1 m/s with energy made."""
    got = impulse.solve(0.5, 0.0, 1.0, c_t, -1.0, 1.0, 1.0, law)
    none = impulse.solve(0.5, 0.0, 1.0, 0.0, -1.0, 1.0, 1.0, law)
    assert bool(got.stick) and bool(none.stick)
    assert abs(float(got.c_t)) <= 1e-299 and abs(float(got.P_t)) <= 1e-299
    assert float(got.P_n) == float(none.P_n) and float(got.c_n) == float(none.c_n)


def test_newtons_law_can_make_energy_where_stronges_cannot():
    """The textbook defect of the kinematic law (Stronge ch. 5): with the slip reversing in
    restitution, Newton's coefficient adds energy; the energetic one, at the same e, does
    not, and the two differ only because K couples normal and tangent."""
    K, c0, mu, e = [[2.6, -1.5], [-1.5, 1.0]], (2.5, -2.9), 1.0, 1.0
    newton = impulse.solve(2.6, -1.5, 1.0, *c0, mu, e, "newton")
    stronge = impulse.solve(2.6, -1.5, 1.0, *c0, mu, e, "stronge")
    assert _energy_change(K, c0, newton) > 0.1
    assert _energy_change(K, c0, stronge) <= 1e-12
    uncoupled = [impulse.solve(2.6, 0.0, 1.0, *c0, mu, e, law).P_n for law in impulse.LAWS]
    assert uncoupled[0] == pytest.approx(uncoupled[1], rel=1e-14)


def test_an_unknown_law_is_refused():
    with pytest.raises(ValueError, match="restitution law"):
        impulse.solve(1.0, 0.0, 1.0, 0.0, -1.0, 0.2, 0.5, "poisson")
