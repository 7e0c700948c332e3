"""The cylinder strategy: eq 14-15 derived, the impulse forms, the coulomb strike, the plan."""

import math

import numpy as np
import pytest
import sympy as sp

from catchplan import cylinder as C
from catchplan.derive import cylinder as DC


def test_a_plus_b_matches_the_geometric_condition_any_sign():
    c = DC.contacts()
    assert sp.simplify(c["a"] + c["b"] - DC.a_plus_b_printed()) == 0
    # theta < 0: the tangent term subtracts
    val = {DC.theta: -0.3, DC.D: 0.05, DC.R: 0.025, DC.r: 0.004, DC.gx: 0, DC.gy: 0}
    expected = 0.05 / math.cos(0.3) - 2 * 0.029 * math.tan(0.3)
    assert float((c["a"] + c["b"]).subs(val)) == pytest.approx(expected)


def test_eq15_derives_from_eq14():
    e, p = DC.eq15(), DC.eq15_printed()
    assert e["v"] == 0
    assert sp.simplify(e["omega"] - p["omega"]) == 0


def test_equal_impulses_give_no_translation_and_omega_free_of_G_offset():
    for form, f in DC.impulse_forms().items():
        vy = f["v_y"].subs({DC.P1: DC.P, DC.P2: DC.P})
        assert sp.simplify(vy) == 0, form
        w = f["omega"].subs({DC.P1: DC.P, DC.P2: DC.P})
        assert sp.diff(w, DC.gx) == 0 and sp.diff(w, DC.gy) == 0, form


def test_forms_at_theta_zero_agree():
    """At theta = 0 (r = 0) every form's arm is D/2."""
    for form, f in DC.impulse_forms().items():
        w = f["omega"].subs({DC.theta: 0, DC.r: 0, DC.P1: DC.P, DC.P2: DC.P, DC.gx: 0})
        assert sp.simplify(w - DC.D * DC.P / DC.I_transverse) == 0, form


def test_unequal_impulses_translate_the_centre():
    f = DC.impulse_forms()["paper"]
    assert sp.simplify(f["v_y"] - (DC.P1 - DC.P2) / DC.M) == 0


@pytest.fixture
def probe(p):
    """The issue's probe: rigid 4 mm tip, resting 12 g cylinder, D 5 cm, e 0.3, no gravity."""
    return p.replace({"cylinder.mass": 0.012, "finger.tip_radius": 0.004, "cylinder.e": 0.3,
                      "hand.finger_interval": 0.05})


def _arm(probe, theta_deg, mu):
    s = C.contact_solve(math.radians(theta_deg), probe, (np.array([0.0, 1.0, 0.0]), None),
                        (0.0, 0.0, 0.0), mu=mu)
    return probe.cylinder.inertia * s.omega / s.impulse[0] * 1000


@pytest.mark.parametrize("theta,mu,arm", [(50, 0.0, 73), (50, 0.3, 63), (50, 0.6, 50),
                                          (50, 1.0, 34), (20, 0.0, 37), (20, 1.0, 21)])
def test_normal_and_coulomb_reproduce_the_probe(probe, theta, mu, arm):
    assert _arm(probe, theta, mu) == pytest.approx(arm, abs=1.0)


def test_normal_form_arm_is_a(probe):
    w = C.CYLINDER_MODELS.get("normal").omega_per_impulse(math.radians(50), probe)
    a = C.geometry(math.radians(50), probe).a
    assert probe.cylinder.inertia * w / 2 == pytest.approx(a)
    assert a * 1000 == pytest.approx(73.5, abs=0.1)


def test_paper_form_is_the_printed_eq15(probe):
    th = math.radians(50)
    w = C.CYLINDER_MODELS.get("paper").omega_per_impulse(th, probe)
    c = probe.cylinder
    D = probe.hand.finger_interval
    assert w == pytest.approx((D + 2 * c.radius * math.sin(th)) / c.inertia)


def test_coulomb_answer_does_not_depend_on_finger_order(p):
    th = math.radians(35)
    v1 = np.array([0.0, 1.8, 0.4])
    v2 = np.array([0.0, -1.5, 0.2])
    fall = (0.0, 0.0, -4.4)
    a = C.contact_solve(th, p, (v1, v2), fall)
    # the same strike with the fingers' roles exchanged: rotate the world by 180 deg about z
    rot = np.diag([-1.0, -1.0, 1.0])
    b = C.contact_solve(th, p, (rot @ v2, rot @ v1), fall)
    assert a.omega == pytest.approx(b.omega, rel=1e-8)
    assert a.impulse == pytest.approx(b.impulse[::-1], rel=1e-8)
    assert a.mode == b.mode[::-1]


def test_vertical_friction_slows_the_fall_symmetric_strike_does_not_translate(p):
    s = C.CYLINDER_MODELS.get("coulomb").strike(math.radians(30), p, 1.5)
    assert s.v_G[2] > 0.5  # the strikes' friction pushes up against the fall
    assert abs(s.v_G[0]) < 1e-9 and abs(s.v_G[1]) < 1e-9


def test_rigid_fingers_jam_where_the_squeeze_is_inside_the_cone(p):
    q = p.replace({"cylinder.mu": 2.0})
    with pytest.raises(C.Jammed, match="wedge"):
        C.CYLINDER_MODELS.get("coulomb").strike(0.0, q, 1.0)
    soft = q.replace({"finger.effective_mass": 0.3})
    s = C.CYLINDER_MODELS.get("coulomb").strike(0.0, soft, 1.0)
    assert math.isfinite(s.omega)


def test_plan_turns_the_cylinder_in_time(p):
    pl = C.plan(math.radians(30), p)
    assert pl.feasible
    s = C.CYLINDER_MODELS.get("coulomb").strike(math.radians(30), p, pl.tip_speed_needed)
    assert s.omega * pl.time_in_reach == pytest.approx(math.radians(30), rel=1e-6)
    assert pl.time_to_align == pytest.approx(pl.time_in_reach, rel=1e-6)


def test_plan_reports_infeasible_beyond_the_fingers(p):
    pl = C.plan(math.radians(70), p)
    assert not pl.geometry.on_cylinder and not pl.feasible


def test_theta_at_90_is_rejected(p):
    with pytest.raises(C.BadAngle, match="valid range"):
        C.plan(math.radians(90), p)


def test_remembered_contact_impulse_is_the_computed_one_and_cannot_be_changed():
    from catchplan.cylinder import contact
    from catchplan.numerics import small as _small

    rng = np.random.default_rng(3)
    contact.clear_caches()
    for _ in range(20):
        A = rng.normal(size=(3, 3))
        K = A @ A.T + 3 * np.eye(3)  # an inverse inertia: symmetric positive definite
        w = rng.normal(size=3) - np.array([2.0, 0, 0])  # approaching
        b_n, mu = float(rng.uniform(0, 1)), float(rng.uniform(0.05, 1))
        want = contact.single_contact(K, w, b_n, mu)
        args = (_small.rows(K), tuple(float(x) for x in w), b_n, mu)
        got = contact._contact_impulse_cached(*args)
        assert np.array(got).tobytes() == want.tobytes()
        hits = contact._contact_impulse_cached.cache_info().hits
        again = contact._contact_impulse_cached(*args)  # remembered, and a tuple: unchangeable
        assert contact._contact_impulse_cached.cache_info().hits == hits + 1
        assert isinstance(again, tuple) and np.array(again).tobytes() == want.tobytes()


def _scan_reference(K, w, b_n, mu):
    """The slipping impulse as it was found before the quartic (a 1-degree scan of the slip
    direction, then 52 bisections of the mismatch): an independent reference."""
    if w[0] >= b_n:
        return np.zeros(3)
    J = np.linalg.solve(K, np.array([b_n - w[0], -w[1], -w[2]]))
    if J[0] >= 0 and np.hypot(J[1], J[2]) <= mu * J[0]:
        return J

    def at(phi):
        d = np.array([math.cos(phi), math.sin(phi)])
        jn = (b_n - w[0]) / (K[0, 0] - mu * d @ K[0, 1:])
        Jc = np.concatenate([[jn], -mu * jn * d])
        return d, jn, Jc, w[1:] + K[1:] @ Jc

    def mismatch(phi):
        d, _, _, ut = at(phi)
        return d[0] * ut[1] - d[1] * ut[0]

    phis = np.linspace(0.0, 2 * math.pi, 361)
    g = [mismatch(x) for x in phis]
    best = None
    for k in range(360):
        if not (g[k] == 0 or g[k] * g[k + 1] < 0):
            continue
        lo, hi, glo = phis[k], phis[k + 1], g[k]
        for _ in range(52):
            mid = 0.5 * (lo + hi)
            gm = mismatch(mid)
            if glo * gm <= 0:
                hi = mid
            else:
                lo, glo = mid, gm
        d, jn, Jc, ut = at(0.5 * (lo + hi))
        if jn >= 0 and d @ ut > 0:
            energy = Jc @ K @ Jc + 2 * Jc @ w
            if best is None or energy < best[0]:
                best = (energy, Jc)
    return best[1]


def _random_contacts(seed, n):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        A = rng.normal(size=(3, 3))
        K = A @ A.T + rng.uniform(0.1, 3) * np.eye(3)  # symmetric positive definite
        w = rng.normal(size=3) - np.array([rng.uniform(0, 3), 0, 0])
        yield K, w, float(rng.uniform(0, 1)), float(rng.uniform(0.05, 2))


def test_slipping_impulse_from_the_quartic_equals_the_scan_to_1e9():
    from catchplan.cylinder import contact

    slipping = 0
    for K, w, b_n, mu in _random_contacts(11, 400):
        got = contact.single_contact(K, w, b_n, mu)
        with np.errstate(divide="ignore", invalid="ignore"):  # the scan crosses poles of jn
            want = _scan_reference(K, w, b_n, mu)
        assert np.max(np.abs(got - want)) <= 1e-9 * max(1.0, np.max(np.abs(want)))
        slipping += abs(np.hypot(got[1], got[2]) - mu * got[0]) < 1e-9 * got[0]
    assert slipping > 100  # the slipping branch was exercised, not only sticking


def test_slipping_impulse_obeys_coulomb():
    """On the cone, the normal velocity after is restitution's, and the slip after is
    opposite the friction impulse (Coulomb's law itself, not a reference solver)."""
    from catchplan.cylinder import contact

    for K, w, b_n, mu in _random_contacts(12, 200):
        J = contact.single_contact(K, w, b_n, mu)
        after = w + K @ J
        if J[0] > 0 and np.hypot(J[1], J[2]) > mu * J[0] * (1 - 1e-9):
            assert after[0] == pytest.approx(b_n, abs=1e-12)
            slip, jt = after[1:], J[1:]
            assert slip @ jt < 0
            assert abs(slip[0] * jt[1] - slip[1] * jt[0]) <= 1e-9 * np.linalg.norm(slip) * np.linalg.norm(jt)


def test_impulse_slope_equals_finite_differences():
    from catchplan.cylinder import contact

    h = 1e-7
    for K, w, b_n, mu in _random_contacts(13, 150):
        J = contact.single_contact(K, w, b_n, mu)
        slope = contact._impulse_slope(K, w, b_n, mu, J)
        fd = np.column_stack([(contact.single_contact(K, w + h * e, b_n, mu)
                               - contact.single_contact(K, w - h * e, b_n, mu)) / (2 * h)
                              for e in np.eye(3)])
        assert np.max(np.abs(fd - slope)) <= 1e-5 * max(1.0, np.max(np.abs(slope)))


def test_newton_fixed_point_equals_the_quasi_newton_one():
    """Both contacts together: Newton with exact slopes against scipy's hybr (the fallback)
    at random in-plane strikes of both fingers on a falling cylinder."""
    from catchplan.cylinder import contact
    from catchplan.params import load

    p = load()
    rng = np.random.default_rng(14)
    for _ in range(40):
        th = math.radians(rng.uniform(5, 55))
        v1 = np.array([0.0, rng.uniform(0.2, 4), rng.uniform(-1, 1)])
        v2 = np.array([0.0, -rng.uniform(0.2, 4), rng.uniform(-1, 1)])
        b = contact.bodies(th, p, (v1, v2), (0.0, 0.0, -rng.uniform(0.5, 2.5)), None, (0.0, 0.0))
        if len(b.active) < 2:
            continue
        K = contact._delassus(b, p.cylinder.mass, contact.finger_inverse_mass(p))
        basis = [b.basis(i) for i in b.active]
        Kl = {(a, c): basis[a] @ K[3 * a:3 * a + 3, 3 * c:3 * c + 3] @ basis[c].T
              for a in range(2) for c in range(2)}
        ul = [basis[a] @ b.u0[i] for a, i in enumerate(b.active)]
        got = contact._fixed_point(Kl, ul, p.cylinder.e, p.cylinder.mu)

        def sweep(flat):
            Jl = flat.reshape(2, 3)
            return np.concatenate([contact.single_contact(
                Kl[(a, a)], ul[a] + Kl[(a, 1 - a)] @ Jl[1 - a], -p.cylinder.e * ul[a][0],
                p.cylinder.mu) for a in range(2)])

        want = contact._fixed_point_fallback(sweep, np.zeros(6), 1.0)
        assert np.max(np.abs(got - want)) <= 1e-9 * np.max(np.abs(want))


def test_strike_angles_put_each_tip_on_the_side_at_first_touch(p):
    """For centres off the catch centre: at each returned root angle the tip sphere is
    R + r from the axis (to 1e-12 m), and a hundredth of a degree earlier it is not yet."""
    from catchplan.cylinder import strike as st
    from catchplan.kinematics import bent_tip

    rng = np.random.default_rng(15)
    R = p.cylinder.radius + p.finger.tip_radius
    checked = 0
    for _ in range(60):
        th = math.radians(rng.uniform(-50, 50))
        centre_xy = st.catch_centre(p, th) + rng.normal(0, 0.005, 2)
        rl = st.roles(th)
        z_hit, q1s = st.strike_angles(th, centre_xy, p, (rl.f1, rl.f2))
        if not q1s:
            continue
        ax = np.array([math.cos(th), math.sin(th), 0.0])
        centre = np.array([centre_xy[0], centre_xy[1], z_hit])

        def gap(fg, q1):
            u, z = bent_tip(q1, p.finger.l1, p.finger.l2)
            rel = st.base_point(p, fg) + u * st.push_direction(fg) + np.array([0, 0, z]) - centre
            return np.linalg.norm(rel - (rel @ ax) * ax) - R

        for fg, q1 in q1s.items():
            assert abs(gap(fg, q1)) < 1e-12
            assert gap(fg, q1 - math.radians(0.01)) > 0
            checked += 1
    assert checked > 80


def _turn_about_axis(theta: float, beta: float) -> np.ndarray:
    """The rotation by ``beta`` about the cylinder's axis (cos theta, sin theta, 0)."""
    a = np.array([math.cos(theta), math.sin(theta), 0.0])
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(beta) * K + (1.0 - math.cos(beta)) * K @ K


@pytest.mark.parametrize("beta", [0.03, -0.05])
def test_an_elevated_strike_is_the_level_one_turned_about_the_axis(p, beta):
    """The cylinder is the same after a turn about its axis: a strike whose contacts sit
    (-beta, +beta) round it (F1's and F2's, on opposite sides) is the level strike of the
    velocities turned back, its outcome turned forward -- and it is not the level strike
    of the same velocities (the falling cylinder meets a tilted normal)."""
    th = math.radians(40)
    R = _turn_about_axis(th, beta)
    v1, v2, fall = np.array([0.0, 1.8, 1.3]), np.array([0.0, -1.7, 1.2]), np.array([0.0, 0.0, -4.4])
    m = C.finger_inverse_mass(p)
    up = C.contact_solve(th, p, (v1, v2), fall, inv_m_finger=m, elevation=(-beta, beta))
    level = C.contact_solve(th, p, (R.T @ v1, R.T @ v2), R.T @ fall, inv_m_finger=m)
    assert up.v_G == pytest.approx(R @ level.v_G, abs=1e-8)  # the fixed point's tolerance
    assert up.impulse == pytest.approx(level.impulse, rel=1e-8)
    assert up.impulse_n == pytest.approx(level.impulse_n, rel=1e-8)
    assert up.mode == level.mode
    flat = C.contact_solve(th, p, (v1, v2), fall, inv_m_finger=m)
    assert abs(up.impulse_n[0] / flat.impulse_n[0] - 1.0) > 0.05


@pytest.mark.parametrize("phi", [0.0, 0.04, -0.07])
def test_one_frictionless_contact_round_the_axis_takes_newtons_impulse(p, phi):
    """F1 alone, no friction, its contact ``phi`` above the axis: the normal impulse is
    (1 + e) v_n / (n K n), K = 1/m + (rho x n) W (rho x n) + 1/m_finger, with the contact
    point on the surface, R from the axis, the normal pointing at the axis (computed here
    from the level contact, not from the code's turn); to the solver's compliance (1e-6
    of K, :func:`catchplan.cylinder.contact._delassus`)."""
    th = math.radians(35)
    q = p.replace({"cylinder.mu": 0.0})
    c = q.cylinder
    v1, fall = np.array([0.0, 1.6, 1.2]), np.array([0.0, 0.0, -4.4])
    m_f = C.finger_inverse_mass(q)
    got = C.contact_solve(th, q, (v1, None), fall, inv_m_finger=m_f, elevation=(phi, 0.0))
    ax = np.array([math.cos(th), math.sin(th), 0.0])
    level = np.append(C.geometry(th, q).p1, 0.0)  # F1's contact at the axis height
    inward = np.array([-math.sin(th), math.cos(th), 0.0])
    on_axis = level + c.radius * inward
    n = np.cos(phi) * inward - np.sin(phi) * np.array([0.0, 0.0, 1.0])
    rho = on_axis - c.radius * n
    assert np.linalg.norm(np.cross(rho - on_axis, ax)) == pytest.approx(c.radius)
    W = np.outer(ax, ax) / c.axial_inertia + (np.eye(3) - np.outer(ax, ax)) / c.inertia
    arm = np.cross(rho, n)
    K = 1.0 / c.mass + arm @ W @ arm + m_f
    v_n = -(fall - v1) @ n  # approach along the normal
    assert got.impulse_n[0] == pytest.approx((1 + c.e) * v_n / K, rel=3e-6)
    assert got.v_G == pytest.approx(got.impulse_n[0] * n / c.mass, rel=1e-9)


def test_remembered_geometry_gives_the_cold_strike_to_the_bit_and_is_read_only():
    """A strike solved with the geometry and blocks remembered equals the one solved from
    cold (contact.clear_caches), and what is remembered cannot be changed by a caller."""
    from catchplan.cylinder import contact
    from catchplan.params import load

    p = load()
    rng = np.random.default_rng(21)
    cases = [(math.radians(rng.uniform(5, 55)), np.array([0.0, rng.uniform(0.2, 4), 0.3]),
              np.array([0.0, -rng.uniform(0.2, 4), -0.2]), rng.uniform(0.5, 2.5))
             for _ in range(10)]

    def solve(th, v1, v2, fall):
        s = contact.contact_solve(th, p, (v1, v2), (0.0, 0.0, -fall), elevation=(0.05, -0.1),
                                  inv_m_finger=contact.finger_inverse_mass(p))
        return (s.omega, s.impulse, s.impulse_n, s.v_G.tobytes(), s.w_G.tobytes(), s.mode)

    cold = []
    for case in cases:
        contact.clear_caches()
        cold.append(solve(*case))
    warm = [solve(*case) for case in cases]
    assert warm == cold
    b = contact.bodies(cases[0][0], p, (cases[0][1], None), (0.0, 0.0, -1.0), None, (0.0, 0.0))
    with pytest.raises(ValueError, match="read-only"):
        b.rho[0][0] = 1.0
