"""The ball models with the finger's own dynamics (``routh``, ``stronge``): the mobility
they use is the simulator's, and in their limits they are the derived ``coulomb``."""

from __future__ import annotations

import math

import numpy as np
import pytest

from catchplan import ball, finger
from catchplan.params import load
from catchplan.validation import hand as H
from catchplan.validation.engines.bullet_world import BulletWorld as World


@pytest.fixture(scope="module")
def p():
    base = load()
    return base.replace({"finger.tip_radius": base.hand.link_radius})


def _contact_mobility_pybullet(w, q1, theta, r):
    """W at the material point of R's tip link at r n from the tip point, in Sigma_C, from
    pybullet's Jacobian of that point and its mass matrix."""
    q = {n: 0.0 for n in H.JOINTS}
    q.update({"R_root": q1, "R_tip": math.pi / 2})
    w.reset_joints(q)
    qs = [q[n] for n in H.JOINTS]
    link = w.link["R_link2"]
    ls = w.pb.getLinkState(w.hand, link, computeForwardKinematics=True,
                           physicsClientId=w.client)
    Rl = np.array(w.pb.getMatrixFromQuaternion(ls[5])).reshape(3, 3)
    n = np.array([math.sin(theta), 0.0, math.cos(theta)])
    local = np.array([0.0, 0.0, w.spec.l2]) + Rl.T @ (r * n)
    zeros = [0.0] * len(qs)
    lin, _ = w.pb.calculateJacobian(w.hand, link, local.tolist(), qs, zeros, zeros,
                                    physicsClientId=w.client)
    J = np.array(lin)
    M = w.mass_matrix(qs)
    W = J @ np.linalg.solve(M, J.T)
    t = np.array([math.cos(theta), 0.0, -math.sin(theta)])
    return t @ W @ t, t @ W @ n, n @ W @ n


def test_the_contact_mobility_is_the_simulators(p):
    with World(p) as w:
        for q1, th in ((-0.4, 0.9), (-0.8, 1.2), (-1.3, 0.7), (-0.2, 0.3)):
            want = _contact_mobility_pybullet(w, q1, th, p.finger.tip_radius)
            got = finger.knock_mobility(q1, th, p.finger.tip_radius, p.finger.l1,
                                        p.finger.l2, *finger.hand_args(p).values())
            # to pybullet's own 6e-9 m in the tip point (test_world), i.e. 1e-8 relative
            assert [float(g) for g in got] == pytest.approx(want, rel=1e-7, abs=1e-12)


def _W(p, q1, th):
    return finger.knock_mobility(q1, th, p.finger.tip_radius, p.finger.l1, p.finger.l2,
                                 *finger.hand_args(p).values())


@pytest.mark.parametrize("model", ["routh", "stronge"])
def test_without_friction_the_chain_acts_through_its_normal_mass_only(p, model):
    """mu = 0: the impulse is normal, so only W_nn matters -- ``coulomb`` (generated from
    the sympy derivation) with the mass 1 / W_nn gives the same U_alpha."""
    q = p.replace({"contact.mu": 0.0})
    for D in (0.02, 0.05, 0.08):
        q1 = ball.q1d(0.0, D, q, "coulomb").q1d + np.linspace(-0.05, 0.05, 5)
        th = ball.knock(q1, D, q, "coulomb").theta
        got = ball.alpha(q1, D, q, model)
        W_nn = _W(q, q1, th)[2]
        want = ball.alpha(q1, D, q, "coulomb", inv_m=W_nn)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_a_heavy_chain_is_the_rigid_finger(p):
    """Links and rotors 1e9 times heavier: ``routh`` and ``stronge`` become ``coulomb``
    with the rigid finger (inv_m = 0), friction and spin included."""
    heavy = {k: getattr(p.hand, k) * 1e9 for k in (
        "housing_mass", "housing_inertia", "root_link_mass", "tip_link_mass", "rotor_inertia")}
    rigid = p.replace({"finger.effective_mass": math.inf})
    for D in (0.03, 0.06):
        q1 = ball.q1d(math.radians(-10), D, rigid, "coulomb").q1d + np.linspace(-0.04, 0.04, 5)
        want = ball.alpha(q1, D, rigid, "coulomb")
        for model in ("routh", "stronge"):
            np.testing.assert_allclose(ball.alpha(q1, D, rigid, model, **heavy), want, atol=1e-8)


def test_the_servo_the_simulator_has_is_the_one_modelled(p):
    """The simulator's servo is torque-clipped (hand.torque_limit), and Bullet resolves the
    knock within one physics step: the servo's angular impulse there is under 3 % of the
    knock's about the root, so the joints are free and the models use the chain. A stiff
    servo would lock them, the rigid finger of ``coulomb``: a different answer by degrees.
    (MuJoCo's 1 ms contact is 8 steps long: there the clipped torque is ~20 % of it.)"""
    from catchplan.validation.engines.bullet_world import BulletWorld
    from catchplan.validation.engines.world import TICK

    q = p.replace({"finger.effective_mass": math.inf})
    q1 = ball.q1d(0.0, 0.04, q, "routh").q1d
    knock_moment = float(ball.knock(q1, 0.04, q, "routh").impulse_n) * math.hypot(p.finger.l1,
                                                                                p.finger.l2)
    servo = p.hand.torque_limit * TICK / BulletWorld.default_substeps(p)
    assert servo < 0.03 * knock_moment
    for D in (0.02, 0.04, 0.06, 0.08):
        q1 = ball.q1d(0.0, D, q, "routh").q1d
        free = math.degrees(float(ball.alpha(q1, D, q, "routh")))
        stiff = math.degrees(float(ball.alpha(q1, D, q, "coulomb")))
        assert abs(free) < 1e-9 and stiff - free > 2.0


def test_newton_and_stronge_differ_only_through_the_coupling(p):
    """The finger's W couples normal and tangent (W_tn != 0), so the two laws give
    different knocks where the slip stops within the impact; small, because the ball is
    light beside the finger."""
    D, q1 = 0.04, ball.q1d(0.0, 0.04, p, "routh").q1d
    assert abs(float(_W(p, q1, ball.knock(q1, D, p, "routh").theta)[1])) > 0.1
    a, b = (float(ball.knock(q1, D, p, m).impulse_n) for m in ("routh", "stronge"))
    assert a != b and abs(a - b) < 1e-2 * a


# --- the compliant model: the knock over its contact time -------------------------------


def test_the_no_pull_contact_rebounds_with_e_in_its_time():
    """damping_ratio against scipy's integration of the linear contact x'' + 2 zeta x' + x = 0
    from x = 0, x' = 1, ended when the force x + 2 zeta x' would pull: -x' then is e, the
    time the duration. The textbook zeta (for a contact that may pull) bounces harder. Below
    e = 0.21 the damping passes 0.7 and, below exp(-2), critical damping: over-damped."""
    from scipy.integrate import solve_ivp

    from catchplan.numerics.kelvin_voigt import damping_ratio

    for e in (0.01, 0.05, 0.13, 0.15, 0.2, 0.3, 0.6925, 0.9):
        zeta, tau = damping_ratio(e)
        assert (zeta > 1.0) == (e < math.exp(-2.0))

        def force(t, y):
            return y[0] + 2 * zeta * y[1]
        force.terminal, force.direction = True, -1
        sol = solve_ivp(lambda t, y: [y[1], -2 * zeta * y[1] - y[0]], (0, 10), [0.0, 1.0],
                        events=force, rtol=1e-12, atol=1e-14)
        assert -sol.y[1, -1] == pytest.approx(e, rel=1e-9)
        assert sol.t[-1] == pytest.approx(tau, rel=1e-9)
        textbook = -math.log(e) / math.sqrt(math.pi**2 + math.log(e) ** 2)
        assert zeta > textbook
    # e = 0 would need infinite damping: the least restitution given is E_MIN's
    from catchplan.numerics.kelvin_voigt import E_MIN

    assert damping_ratio(0.0) == damping_ratio(0.005) == damping_ratio(E_MIN)


def test_a_large_knock_in_two_halves_on_two_threads_is_the_same_to_the_bit(p, monkeypatch):
    """compliant integrates a large array in two halves at once (numpy releases the GIL):
    every output equals the whole array's integration to the bit, invalid points
    included; the caller's numpy error state holds in the threads (a new thread's would
    be numpy's default, which warns)."""
    import warnings

    from catchplan.ball import compliant

    seen = []
    whole = compliant._integrate

    def recording(a, ball_y):
        seen.append(np.geterr()["invalid"])
        return whole(a, ball_y)
    monkeypatch.setattr(compliant, "_integrate", recording)

    q1, D = np.meshgrid(np.linspace(-1.6, 0.2, 61), np.linspace(0.0, 0.1, 41))
    monkeypatch.setattr(compliant, "_cores", lambda: 2)
    outs = {}
    for split_from in (10**9, 100):
        monkeypatch.setattr(compliant, "SPLIT_FROM", split_from)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # a warning in a thread would come back raised
            k = ball.knock(q1, D, p, "compliant")
        outs[split_from] = [np.asarray(getattr(k, f)).tobytes()
                            for f in ("alpha", "u_out_x", "u_out_y", "impulse_n", "impulse_t",
                                      "spin", "stick", "valid")]
    assert np.isfinite(k.alpha).sum() > 500 and (~k.valid).sum() > 500
    assert outs[100] == outs[10**9]
    assert seen == ["ignore"] * 3  # the whole once, then each half (forward's errstate)


def test_a_short_contact_without_the_servo_is_routh(p):
    """contact.duration -> 0 and no servo torque: the integrated knock is the impulse one,
    ``routh``, to within its steps (0.1 deg), with friction and without."""
    for mu in (0.0, 0.2):
        q = p.replace({"contact.duration": 1e-6, "hand.torque_limit": 1e-9, "contact.mu": mu})
        for D in (0.02, 0.05, 0.08):
            q1 = ball.q1d(0.0, D, q, "routh").q1d + np.array([-0.03, 0.0, 0.03])
            got = ball.alpha(q1, D, q, "compliant")
            np.testing.assert_allclose(got, ball.alpha(q1, D, q, "routh"), atol=math.radians(0.1))


def test_a_millisecond_contact_sends_the_ball_lower(p):
    """Over 1 ms the finger turns on (1.8 deg at 31 rad/s) and its servo pushes: the ball
    leaves lower than in an instant, by more at larger D; the servo's share is measurable."""
    q = p.replace({"contact.mu": 0.0})
    drops = []
    for D in (0.02, 0.08):
        q1 = ball.q1d(0.0, D, q, "routh").q1d
        drops.append(math.degrees(float(ball.alpha(q1, D, q, "routh")
                                        - ball.alpha(q1, D, q, "compliant"))))
        no_servo = float(ball.alpha(q1, D, q.replace({"hand.torque_limit": 1e-9}), "compliant"))
        assert abs(math.degrees(no_servo - float(ball.alpha(q1, D, q, "compliant")))) > 0.1
    assert 0.5 < drops[0] < drops[1]


# --- the cylinder's strikers: their own mobility (the ``chain`` model) ------------------


def test_the_mirrored_striker_is_the_mirror_image():
    """R facing the middle is L mirrored in x: its W at the mirrored contact point is
    diag(-1, 1, 1) W_L diag(-1, 1, 1)."""
    from catchplan.cylinder.strike import FACE_MIDDLE

    p = load()
    Mx = np.diag([-1.0, 1.0, 1.0])
    d = np.array([0.002, -0.004, 0.001])
    for q1 in (-0.3, -0.7):
        w_l = finger.point_mobility("L", {"L_base": FACE_MIDDLE["L"], "L_root": q1,
                                          "L_tip": math.pi / 2}, d, p)
        w_r = finger.point_mobility("R", {"R_base": FACE_MIDDLE["R"], "R_root": q1,
                                          "R_tip": math.pi / 2}, Mx @ d, p)
        np.testing.assert_allclose(w_r, Mx @ w_l @ Mx, atol=1e-12)


def test_without_friction_a_striker_acts_through_its_normal_mass_only():
    """mu = 0: the strike's impulses are normal, so only n^T W n of each striker matters --
    ``chain`` equals the coulomb solve with each W cut to its normal part."""
    from catchplan.cylinder import contact
    from catchplan.cylinder.models import CYLINDER_MODELS
    from catchplan.cylinder.strike import striker_mobility
    from catchplan.validation.targets.cylinder_control import sim_params

    p = sim_params(load()).replace({"cylinder.mu": 0.0})
    for th in np.radians([10.0, 30.0, 50.0]):
        got = CYLINDER_MODELS.get("chain").strike(th, p, 2.0)
        nn = np.array([-math.sin(th), math.cos(th), 0.0])
        normal = [np.outer(n, n) * float(n @ w @ n)
                  for n, w in zip((nn, -nn), striker_mobility(th, p))]
        want = contact.push_strike(th, p, (2.0, 2.0), p.drop.speed, 0.0, p.cylinder.e,
                                   finger_W=normal)
        # to the solve's softening (a compliance of 1e-6 of K's largest diagonal entry)
        assert got.omega == pytest.approx(want.omega, rel=1e-6)
        assert got.impulse == pytest.approx(want.impulse, rel=1e-6)
    # with friction the tangents count: the full W and its normal part then differ
    q = sim_params(load())
    full = CYLINDER_MODELS.get("chain").strike(math.radians(30.0), q, 2.0).omega
    cut = contact.push_strike(math.radians(30.0), q, (2.0, 2.0), q.drop.speed, q.cylinder.mu,
                              q.cylinder.e, finger_W=[
                                  np.outer(n, n) * float(n @ w @ n) for n, w in zip(
                                      (np.array([-0.5, math.sqrt(3) / 2, 0.0]),
                                       np.array([0.5, -math.sqrt(3) / 2, 0.0])),
                                      striker_mobility(math.radians(30.0), q))]).omega
    assert abs(full - cut) > 1e-4 * abs(full)


def test_out_of_the_strikers_reach_the_chain_has_no_answer():
    from catchplan.cylinder.models import CYLINDER_MODELS

    p = load()
    s = CYLINDER_MODELS.get("chain").strike(math.radians(70.0), p, 2.0)
    assert math.isnan(s.omega) and math.isnan(CYLINDER_MODELS.get("chain").turn(
        math.radians(70.0), p).speed)
