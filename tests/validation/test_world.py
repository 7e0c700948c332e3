"""The simulator's hand and contact pairs do what the model assumes
(docs/engines.md, "Simulator facts")."""

import math

import numpy as np
import sympy as sp
import pytest

from catchplan.params import GRAVITY
from catchplan.validation import hand as H
from catchplan.validation.engines.bullet_world import BulletWorld as World
from catchplan.validation.engines.world import TICK, ContactTally
from catchplan.validation.targets.ball import body as ball_body


@pytest.fixture
def world(p):
    w = World(p)
    yield w
    w.close()


def test_hand_has_eight_joints_and_weighs_about_0_8_kg(world, p):
    assert list(world.joint) == list(H.JOINTS)
    assert 0.7 < H.spec_from(p).mass < 0.9
    total = sum(world.pb.getDynamicsInfo(world.hand, j, physicsClientId=world.client)[0]
                for j in world.joint_indices)
    assert total == pytest.approx(H.spec_from(p).mass - p.hand.palm_mass, rel=1e-6)


def test_fingertip_is_eq_11(world, p):
    """eq 11 -- the derived expression and the numbers' (catchplan.kinematics) -- against
    the simulator's own forward kinematics of the generated hand, at random postures
    (pybullet's link states agree to ~6e-9 m here, hence 1e-7)."""
    from catchplan import kinematics
    from catchplan.derive import ball as B

    f = p.finger
    eq11 = sp.lambdify((B.q1, B.q2, B.L1, B.L2), list(B.eq11()))
    rng = np.random.default_rng(3)
    for q1, q2 in rng.uniform(-1.3, 1.3, size=(8, 2)):
        world.reset_joints({"R_root": q1, "R_tip": q2})
        tip = world.tip_point("R")
        assert tip[1] == pytest.approx(0.0, abs=1e-7)
        for x, z in (eq11(q1, q2, f.l1, f.l2), kinematics.finger_points(q1, q2, f.l1, f.l2)[2]):
            assert (-f.base + x, z) == pytest.approx((tip[0], tip[2]), abs=1e-7)
    for q1 in (-1.2, 0.0, 0.5):
        world.reset_joints({"R_root": q1, "R_tip": math.pi / 2})
        x, z = kinematics.bent_tip(q1, f.l1, f.l2)
        assert world.tip_point("R") == pytest.approx([-f.base + x, 0.0, z], abs=1e-7)
    # the mirrored finger is the same finger seen from the other side
    world.reset_joints({"L_root": 0.3, "L_tip": math.pi / 2})
    assert world.tip_point("L")[0] == pytest.approx(f.base - kinematics.bent_tip(0.3, f.l1, f.l2)[0],
                                                    abs=1e-7)


def test_inertia_from_file_includes_the_rotor(world, p):
    """Loaded with URDF_USE_INERTIA_FROM_FILE and a valid tensor (Bullet zeroes an
    invalid one silently): the root joint feels at least the rotor inertia."""
    M = np.array(world.pb.calculateMassMatrix(world.hand, [0.0] * 8, physicsClientId=world.client))
    i = H.JOINTS.index("R_root")
    assert M[i, i] > p.hand.rotor_inertia
    inertia = world.pb.getDynamicsInfo(world.hand, world.joint["R_tip"], physicsClientId=world.client)[2]
    assert min(inertia) >= p.hand.rotor_inertia


def test_motor_torque_limit_is_the_stated_torque(world, p):
    """Full-torque start from rest: the angular acceleration is tau / M_ii (with pybullet's
    numSubSteps the motor acted ~10x too strong; we step sub-steps ourselves)."""
    pb, c = world.pb, world.client
    for name, q in {"R_root": -1.0, "R_tip": math.pi / 2}.items():
        world.set_joint(name, q)  # put there without our servo: pybullet's motor drives it
    M = np.array(pb.calculateMassMatrix(world.hand, list(world.joint_state()[0]), physicsClientId=c))
    i = H.JOINTS.index("R_root")
    I_root = M[i, i]  # with the tip joint held still, the root joint feels M_ii
    world.drive({"R_tip": math.pi / 2})
    pb.setJointMotorControl2(world.hand, world.joint["R_root"], pb.VELOCITY_CONTROL,
                             targetVelocity=100.0, force=p.hand.torque_limit, physicsClientId=c)
    pb.setJointMotorControl2(world.hand, world.joint["R_tip"], pb.POSITION_CONTROL,
                             targetPosition=math.pi / 2, force=100.0, physicsClientId=c)
    world.step()
    _, v = world.joint_state(["R_root"])
    # gravity on the leaning finger adds a little; allow 15 %
    assert v[0] / TICK == pytest.approx(p.hand.torque_limit / I_root, rel=0.15)


def test_full_torque_close_is_about_a_tenth_of_a_second(p):
    assert 0.09 < H.full_torque_close_time(H.spec_from(p)) < 0.12


def _bounce(world, body, v_in):
    pb, c = world.pb, world.client
    pb.resetBaseVelocity(body, list(v_in), [0, 0, 0], physicsClientId=c)
    before = None
    for _ in range(200):
        pos, _, lin, _ = world.body_state(body)
        touched = world.step(watch=None) or pb.getContactPoints(bodyA=body, physicsClientId=c)
        if touched and before is None:
            before = lin
        if before is not None and not pb.getContactPoints(bodyA=body, physicsClientId=c):
            return before, world.body_state(body)[2]
    raise AssertionError("no bounce")


@pytest.mark.parametrize("e", [0.4, 0.6925, 0.9])
def test_pair_restitution_is_the_models(p, e):
    """Bullet multiplies the pair's coefficients: hand 1.0 x ball e = e, within 5 %."""
    q = p.replace({"contact.e": e})
    with World(q) as w:
        w.pb.setGravity(0, 0, 0, physicsClientId=w.client)
        w.add_plate((0, 0.5, 0.0))
        body = w.add_body(ball_body(w.p, (0, 0.5, 0.01 + q.ball.radius + 0.004)))
        v_before, v_after = _bounce(w, body, (0, 0, -4.0))
        assert -v_after[2] / v_before[2] == pytest.approx(e, rel=0.05)


@pytest.mark.parametrize("mu", [0.2, 0.5])
def test_pair_friction_is_the_models(p, mu):
    """A sliding oblique impact: tangential over normal impulse = mu, within 5 %."""
    q = p.replace({"contact.mu": mu})
    with World(q) as w:
        w.pb.setGravity(0, 0, 0, physicsClientId=w.client)
        w.add_plate((0, 0.5, 0.0), (0.3, 0.3, 0.01))
        body = w.add_body(ball_body(w.p, (0, 0.5, 0.01 + q.ball.radius + 0.004)))
        v_before, v_after = _bounce(w, body, (6.0, 0, -2.0))
        dv = v_after - v_before
        assert -dv[0] / dv[2] == pytest.approx(mu, rel=0.05)


def test_ball_falls_freely(p):
    with World(p) as w:
        body = w.add_body(ball_body(w.p, (0.3, 0.3, 1.0)))
        for _ in range(100):
            w.step()
        pos, _, lin, _ = w.body_state(body)
        assert lin[2] == pytest.approx(-GRAVITY * 0.1, rel=1e-3)  # no damping on the ball


def test_a_resting_balls_tally_carries_its_weight_along_the_palms_normal(p):
    """A ball resting on the palm: the tallied normal impulses carry its weight, and the
    first contact normal points from the hand into the ball (straight up)."""
    with World(p) as w:
        body = w.add_body(ball_body(w.p, (0.0, -0.01, p.ball.radius + 1e-4)))
        for _ in range(200):
            w.step()
        tally = ContactTally()
        for _ in range(100):
            w.step(watch=body, tally=tally)
        assert set(tally.impulses) == {"palm"}
        assert tally.impulses["palm"] / 0.1 == pytest.approx(p.ball.mass * GRAVITY, rel=0.01)
        assert tally.normals["palm"] == pytest.approx([0.0, 0.0, 1.0], abs=1e-9)


def test_effective_mass_matches_the_mass_matrix_by_impulse(p):
    """A unit impulse at the tip, along n, gives the tip velocity 1 / m_eff along n."""
    with World(p) as w:
        q = {"R_root": -0.9, "R_tip": math.pi / 2}
        n = np.array([math.sin(0.9), 0.0, math.cos(0.9)])
        m = w.effective_mass("R", q, n)
        assert 0.05 < m < 5.0
        w.reset_joints(q)
        pb, c = w.pb, w.client
        w.pb.setGravity(0, 0, 0, physicsClientId=c)
        tip = w.tip_point("R")
        F = 1.0 / w.dt  # N for one sub-step: an impulse of 1 N s
        pb.applyExternalForce(w.hand, w.link["R_link2"], list(-F * 1e-3 * n), list(tip),
                              pb.WORLD_FRAME, physicsClientId=c)
        pb.stepSimulation(physicsClientId=c)
        lin, _ = pb.calculateJacobian(w.hand, w.link["R_link2"], [0, 0, w.spec.l2],
                                      list(w.joint_state()[0]), [0.0] * 8, [0.0] * 8,
                                      physicsClientId=c)
        v = np.array(lin) @ w.joint_state()[1]
        assert (v @ -n) == pytest.approx(1e-3 / m, rel=0.03)



class _Sent:
    """pybullet with ``setJointMotorControlArray`` recorded instead of sent."""

    def __init__(self, pb):
        self._pb, self.forces = pb, []

    def __getattr__(self, name):
        return getattr(self._pb, name)

    def setJointMotorControlArray(self, *args, **kwargs):
        self.forces.append(list(kwargs["forces"]))


def _torques(world, servo, k: int) -> list[float]:
    """The torques ``servo`` (a ``_servo`` function) hands pybullet at sub-step ``k``."""
    real, world.pb = world.pb, _Sent(world.pb)
    try:
        servo(world, k)
        return world.pb.forces[-1]
    finally:
        world.pb = real


def test_bullets_servo_on_floats_is_the_shared_law_to_the_bit(p):
    """BulletWorld._servo computes World._servo's clipped PD on Python floats: the same
    torques to the bit at every sub-step, joints tracking, moving to a posture and
    saturated. The control, gains 1 % off, gives other torques."""
    from catchplan.validation.engines.world import World as Shared

    with World(p) as w:
        w.reset_joints({"R_root": -0.6, "L_root": -0.3, "M_root": -1.0})
        for _ in range(3):
            w.step()
        w.drive({"R_root": -0.6}, {"R_root": 0.01})  # tracking: its reference moves
        w.drive({"L_root": 1.2, "M_root": -1.0})  # L far off its posture: saturated
        fast = [_torques(w, World._servo, k) for k in range(w.substeps)]
        assert fast == [_torques(w, Shared._servo, k) for k in range(w.substeps)]
        assert w.spec.hand.torque_limit in [abs(t) for t in fast[0]]
        assert len(set(map(tuple, fast))) > 1  # the references move within the tick
        w._gains = {n: (kp * 1.01, kd) for n, (kp, kd) in w._gains.items()}
        w._plan = None
        assert _torques(w, Shared._servo, 0) != fast[0]
