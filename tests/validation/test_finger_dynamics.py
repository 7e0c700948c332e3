"""The derived finger (catchplan.derive.finger, sympy.physics.mechanics) is the simulated
one: its mass matrix is pybullet's calculateMassMatrix of the generated URDF, and the mass
it feels at the tip is the one validation reads from the simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from catchplan import finger
from catchplan.params import load
from catchplan.validation import hand as H
from catchplan.validation.engines.bullet_world import BulletWorld as World


@pytest.fixture(scope="module", params=[{}, {"hand.rotor_inertia": 3e-4, "finger.l1": 0.08,
                                            "hand.tip_link_mass": 0.05}],
                ids=["preset", "another hand"])
def setup(request):
    p = load(overrides=request.param)
    with World(p) as w:
        yield p, w


def _pybullet_M(w, q):
    return np.array(w.pb.calculateMassMatrix(w.hand, [q[n] for n in H.JOINTS],
                                             physicsClientId=w.client))


def test_mass_matrix_is_pybullets_at_random_postures(setup):
    p, w = setup
    rng = np.random.default_rng(4)
    for _ in range(6):
        q = dict(zip(H.JOINTS, rng.uniform(-1.4, 1.4, len(H.JOINTS))))
        full = _pybullet_M(w, q)
        for name, joints in finger.JOINTS.items():
            idx = [H.JOINTS.index(j) for j in joints]
            assert finger.mass_matrix(name, q, p) == pytest.approx(full[np.ix_(idx, idx)],
                                                                   abs=1e-9)
        # the chains hang from the fixed palm apart: no coupling between fingers
        for a, b in (("R", "L"), ("R", "M"), ("L", "M")):
            ia = [H.JOINTS.index(j) for j in finger.JOINTS[a]]
            ib = [H.JOINTS.index(j) for j in finger.JOINTS[b]]
            assert np.abs(full[np.ix_(ia, ib)]).max() < 1e-12


def test_the_mass_felt_at_the_tip_is_the_simulators(setup):
    p, w = setup
    rng = np.random.default_rng(5)
    for _ in range(6):
        q = dict(zip(H.JOINTS, rng.uniform(-1.4, 1.4, len(H.JOINTS))))
        w.reset_joints(q)
        for name in finger.JOINTS:
            n = rng.normal(size=3)
            got = finger.effective_mass(name, q, n, p)
            assert got == pytest.approx(w.effective_mass(name, q, n), rel=1e-6)


@pytest.mark.parametrize("model", ["coulomb", "routh"])
def test_the_knock_normal_mass_validation_uses_is_the_simulators(model):
    """sim_params takes the mass along the knock's normal from the derived finger (two
    passes: the normal depends on q1d, which may depend on the mass); the simulator's mass
    matrix, in the same two passes, gives the same to 1e-6 at D = 2, 4, 6, 8 cm."""
    from catchplan import ball
    from catchplan.validation.targets.ball import sim_params

    p = load()
    with World(p) as w:
        for D in (0.02, 0.04, 0.06, 0.08):
            got = sim_params(p, D, 0.0, model).finger.effective_mass
            q = p.replace({"finger.tip_radius": p.hand.link_radius})
            m = math.inf
            for _ in range(2):
                q = q.replace({"finger.effective_mass": m})
                inv = ball.q1d(0.0, D, q, model)
                th = float(ball.knock(inv.q1d, D, q, model).theta)
                m = w.effective_mass("R", {"R_base": 0.0, "R_root": inv.q1d, "R_tip": math.pi / 2},
                                     [math.sin(th), 0.0, math.cos(th)])
            assert got == pytest.approx(m, rel=1e-6)


def test_a_contact_points_mobility_is_the_simulators(setup):
    """finger.point_mobility (the tip point's Jacobian plus the link's turn about it)
    against pybullet's Jacobian of the same material point and its mass matrix."""
    p, w = setup
    rng = np.random.default_rng(6)
    for _ in range(4):
        q = dict(zip(H.JOINTS, rng.uniform(-1.4, 1.4, len(H.JOINTS))))
        w.reset_joints(q)
        qs = [q[n] for n in H.JOINTS]
        M = _pybullet_M(w, q)
        for name in finger.JOINTS:
            link = w.link[f"{name}_link2"]
            ls = w.pb.getLinkState(w.hand, link, computeForwardKinematics=True,
                                   physicsClientId=w.client)
            Rl = np.array(w.pb.getMatrixFromQuaternion(ls[5])).reshape(3, 3)
            d = rng.normal(size=3) * 0.005
            local = np.array([0.0, 0.0, w.spec.l2]) + Rl.T @ d
            zeros = [0.0] * len(qs)
            lin, _ = w.pb.calculateJacobian(w.hand, link, local.tolist(), qs, zeros, zeros,
                                            physicsClientId=w.client)
            J = np.array(lin)
            want = J @ np.linalg.solve(M, J.T)
            got = finger.point_mobility(name, q, d, p)
            np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-9 * np.abs(want).max())


@pytest.mark.parametrize("armature", [0.0, 1.0])
def test_the_root_tip_block_alone_is_side_entries_to_the_bit(armature):
    """finger.side_block (the compliant knock's per-step M) against side_entries' M11, M12,
    M22 at random tip angles, the hand's values shared or one per element."""
    rng = np.random.default_rng(7)
    p = load(overrides={"hand.rotor_armature": armature})
    q2 = rng.uniform(0.5, 2.5, 400)
    shared = list(finger.hand_args(p).values())
    each = [np.full(400, v) * rng.uniform(0.5, 1.5, 400) for v in shared]
    for hand in (shared, each):
        e = finger.side_entries(0.0, 0.0, q2, p.finger.l1, p.finger.l2, *hand)
        got = finger.side_block(q2, p.finger.l1, p.finger.l2, *hand)
        for name, v in zip(("M11", "M12", "M22"), got):
            want = np.broadcast_to(e[name], np.shape(v))
            assert np.asarray(v).tobytes() == np.ascontiguousarray(want).tobytes()
