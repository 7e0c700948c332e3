"""The second engine: MuJoCo simulates the hand pybullet simulates, with contacts
calibrated to the same restitution and friction, behind the same :class:`World` interface.

Independent references: pybullet's mass matrix and Jacobians of the URDF (for the MJCF
written from the same parameters), the pair's e and mu (for the calibration), the scalar
servo law of :class:`World` (for MuJoCo's vectorized one).
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from catchplan import params
from catchplan.params import load
from catchplan.validation import hand as H
from catchplan.validation.engines import mujoco_world as MW
from catchplan.validation.engines.bullet_world import BulletWorld
from catchplan.validation.engines.mujoco_world import MujocoWorld
from catchplan.validation.engines.world import ContactTally
from catchplan.validation.targets.ball import body as ball_body
from catchplan.validation.targets.cylinder import body as cylinder_body


@pytest.fixture(scope="module", params=[{}, {"hand.rotor_inertia": 3e-4, "finger.l1": 0.08,
                                            "hand.tip_link_mass": 0.05, "finger.base": 0.06}],
                ids=["preset", "another hand"])
def both(request):
    p = load(overrides=request.param)
    with BulletWorld(p) as b, MujocoWorld(p) as m:
        yield p, b, m


def test_the_engines_mass_matrices_are_one_hand_at_random_postures(both):
    """The MJCF and the URDF are written from the same parameters: the joint-space mass
    matrices agree to 1e-9 (relative to the largest entry) at random postures, and so do
    the fingertip Jacobians and, to pybullet's precision, the fingertip points."""
    p, b, m = both
    rng = np.random.default_rng(11)
    for _ in range(8):
        q = rng.uniform(-1.4, 1.4, len(H.JOINTS))
        Mb, Mm = b.mass_matrix(q), m.mass_matrix(q)
        assert np.abs(Mb - Mm).max() <= 1e-9 * np.abs(Mb).max()
        for f in H.FINGERS:
            assert m.tip_jacobian(f, q) == pytest.approx(b.tip_jacobian(f, q), abs=1e-9)
    q = dict(zip(H.JOINTS, rng.uniform(-1.0, 1.0, len(H.JOINTS))))
    b.reset_joints(q)
    m.reset_joints(q)
    for f in H.FINGERS:  # pybullet's link states are good to ~6e-9 m (test_world)
        assert m.tip_point(f) == pytest.approx(b.tip_point(f), abs=1e-7)
    assert m.effective_mass("R", q, (1.0, 0.0, 0.3)) == pytest.approx(
        b.effective_mass("R", q, (1.0, 0.0, 0.3)), rel=1e-9)


@pytest.mark.parametrize("pair", ["ball", "cylinder"])
def test_the_calibrated_contact_gives_the_pairs_e_and_mu_within_2_percent(pair):
    """A drop test gives the pair's e (averaged over where the contact starts between two
    steps) within 2 % from 0.5 to 6 m/s, and a slide test its mu within 2 %; the damping
    that does it is not the damped oscillator's (the published trap)."""
    p = params.load()
    e, mu = (p.contact.e, p.contact.mu) if pair == "ball" else (p.cylinder.e, p.cylinder.mu)
    dt = 1e-3 / MujocoWorld.default_substeps(p)
    solver = MW.Solver.of(p, dt).for_contact(p.contact.duration)
    pc = MW.pair_contact(e, mu, solver, p.contact.duration)
    for speed in (0.5, 2.0, 4.0, 6.0):
        got, lo, hi = MW.drop_restitution(pc.stiffness, pc.damping, solver, speed)
        assert got == pytest.approx(e, rel=0.02), speed
        assert lo < got < hi  # a single contact's e depends on its onset phase
    assert MW.slide_test(pc.friction, pc.stiffness, pc.damping, solver) == pytest.approx(mu, rel=0.02)
    # the oscillator's formula for this e would give another damping
    zeta = -math.log(e) / math.sqrt(math.pi**2 + math.log(e) ** 2)
    assert abs(2 * zeta * math.sqrt(pc.stiffness) - pc.damping) > 0.05 * pc.damping


@pytest.mark.parametrize("pair", ["ball", "cylinder"])
@pytest.mark.parametrize("duration", [1e-3, 2.5e-4])
def test_friction_at_the_contacts_time_gives_coulombs_impulse_in_a_sliding_impact(pair, duration):
    """With the default ``mujoco.friction_ratio`` (friction's time constant the pair's
    contact time) a sliding impact's tangential impulse is Coulomb's, mu times the normal
    one, within 5 % at 1.5 and 3 times the least slip, for both pairs at 1 and 0.25 ms.
    The control, friction on the contact's own reference (ratio 0), falls short for the
    ball at the lesser slip by more than 20 %."""
    p = params.load(overrides={"contact.duration": duration, "cylinder.duration": duration})
    e, mu = (p.contact.e, p.contact.mu) if pair == "ball" else (p.cylinder.e, p.cylinder.mu)
    solver = MW.Solver.of(p, 1e-3 / MujocoWorld.default_substeps(p))
    assert solver.friction_ratio == 1.0
    pc = MW.pair_contact(e, mu, solver, duration)
    for slip in (1.5, 3.0):
        assert MW.oblique_test(pc, solver, slip=slip)[0] == pytest.approx(mu, rel=0.05), slip
    if pair == "ball":
        plain = dataclasses.replace(solver, friction_ratio=0.0)
        slow = MW.pair_contact(e, mu, plain, duration)
        assert MW.oblique_test(slow, plain, slip=1.5)[0] < 0.8 * mu


def test_a_pairs_friction_time_is_the_ratio_times_its_contact_time():
    """Each ``<pair>`` carries ``solreffriction`` = ratio x its own target's contact time
    (the ball's and the cylinder's differ here), none at ratio 0; a probe that does not
    say its contact time is refused rather than left without one."""
    p = load(overrides={"cylinder.duration": 0.0005, "mujoco.friction_ratio": 0.5})
    with MujocoWorld(p) as w:
        ball = w._pair(ball_body(p, (0.0, 0.0, 0.3))).attributes(w.solver)
        cyl = w._pair(cylinder_body(p, (0.0, 0.0, 0.5))).attributes(w.solver)
    def tau(attrs):
        return float(re.search(r'solreffriction="(\S+) 1"', attrs).group(1))

    assert tau(ball) == 0.5 * p.contact.duration and tau(cyl) == 0.5 * 0.0005
    off = MW.Solver(1e-3 / 16)
    assert "solreffriction" not in MW.pair_contact(p.contact.e, p.contact.mu, off,
                                                   1e-3).attributes(off)
    with pytest.raises(ValueError, match="contact time"):
        MW.Solver(1e-3 / 16, friction_ratio=1.0).for_contact(math.nan)


def test_the_calibration_is_measured_not_assumed():
    """The drop test follows its damping: no damping bounces back (nearly) elastically,
    more damping less."""
    solver = MW.Solver(1e-3 / 16)
    k = (math.pi / 1e-3) ** 2
    es = [MW.drop_restitution(k, b, solver)[0] for b in (0.0, 500.0, 2000.0)]
    assert es[0] == pytest.approx(1.0, abs=0.03)
    assert es[0] > es[1] > es[2]


@pytest.mark.parametrize("engine", [0, 1], ids=["pybullet", "mujoco"])
def test_the_vectorized_servo_is_the_worlds_servo_law(both, engine):
    """Each engine's servo computes a tick's references at once (World._servo_plan); they
    are the scalar law of World._ref_position / _ref_velocity to the bit (tracking and
    posture references, moving and arrived)."""
    w = both[1 + engine]
    w.drive({"R_root": 0.4, "L_root": -0.2, "R_tip": float(w.joint_state(["R_tip"])[0][0])})
    w.drive({"M_root": 0.1}, {"M_root": 3.0}, at=w.t + 1e-3)
    plan = w._servo_plan()
    for k in range(w.substeps):
        t = plan.t + k * w.dt
        for j, n in enumerate(plan.names):
            assert plan.qr[k, j] == w._ref_position(n, t)
            assert plan.vr[k, j] == w._ref_velocity(n, t)
    assert 0.0 in plan.vr[0] and w.spec.max_speed in np.abs(plan.vr[0])  # arrived, moving


def test_a_mujoco_trial_is_the_same_record_twice_and_knocks():
    """Same seed, same record (a rebuilt model, the calibration cached or not), and the
    knock happens: the ball leaves the fingertip in a measured direction."""
    from catchplan.validation.targets.ball import BallTrial, run_ball

    p = params.load()
    trial = BallTrial(D=0.04, alpha_d=math.radians(-10), vision="ideal", seed=3, engine="mujoco")
    a = run_ball(p, trial, until_acted=True).to_json()
    MW.pair_contact.cache_clear()
    b = run_ball(p, trial, until_acted=True).to_json()
    assert a == b
    assert a["alpha_meas_deg"] is not None and a["contact_fingers"] is not None
    assert abs(a["alpha_meas_deg"] - (-10.0)) < 20.0


def test_a_target_added_later_keeps_the_hands_state():
    """MuJoCo compiles bodies into its model: adding a target rebuilds it, and the joints
    keep their angles and speeds, the clock its time."""
    p = params.load()
    with MujocoWorld(p) as w:
        w.reset_joints({"R_root": 0.3})
        w.drive({"R_root": 0.8})
        for _ in range(5):
            w.step()
        q, v = w.joint_state()
        data_time = w.data.time
        body = w.add_body(ball_body(w.p, (0.0, 0.0, 0.3), (0.0, 0.0, -1.0)))
        q2, v2 = w.joint_state()
        assert np.array_equal(q, q2) and np.array_equal(v, v2)
        assert w.data.time == data_time
        pos, orn, lin, ang = w.body_state(body)
        assert pos == pytest.approx([0.0, 0.0, 0.3]) and lin == pytest.approx([0.0, 0.0, -1.0])
        assert orn == pytest.approx([0.0, 0.0, 0.0, 1.0])


def test_the_body_state_is_in_the_world_frame():
    """MuJoCo keeps a free body's angular velocity in its own frame; body_state turns it
    into the world frame, as pybullet reports it."""
    p = params.load()
    with MujocoWorld(p) as w:
        q = MW.World.quaternion_from_euler(w, [0.0, math.pi / 2, 0.3])
        body = w.add_body(cylinder_body(w.p, (0.0, 0.0, 0.4), q))
        qa, va = w._body_adr(body)
        w.data.qvel[va + 3:va + 6] = w.rotation(q).T @ np.array([0.0, 0.0, 5.0])
        assert w.body_state(body)[3] == pytest.approx([0.0, 0.0, 5.0], abs=1e-12)


def test_a_contact_is_reported_on_the_targets_surface():
    """A ball resting on the palm: its contact lies on the ball's surface below its
    centre, and the normal impulses the step tallies carry its weight (over 0.1 s, the
    soft contact chattering at rest)."""
    p = params.load()
    with MujocoWorld(p) as w:
        r = p.ball.radius
        body = w.add_body(ball_body(w.p, (0.0, -0.01, r - 1e-5)))
        for _ in range(200):
            w.step()
        tally = ContactTally()
        points = []
        for _ in range(100):
            w.step(watch=body, tally=tally)
            points += [(c.point, c.depth) for c in w.contacts(body) if c.link == "palm"]
        assert set(tally.impulses) == {"palm"}
        assert tally.impulses["palm"] / 0.1 == pytest.approx(p.ball.mass * params.GRAVITY, rel=0.01)
        # the normal points from the hand into the ball: straight up off the palm
        assert tally.normals["palm"] == pytest.approx([0.0, 0.0, 1.0], abs=1e-6)
        pos = w.body_state(body)[0]
        pt, dist = points[-1]
        assert dist <= 0.0 and pt[2] < pos[2]
        assert np.linalg.norm(pt - pos) == pytest.approx(r, abs=1e-6)


def test_mujocos_cameras_follow_the_vision_pipelines_camera_model():
    """A small sphere rendered by MuJoCo's two vision heads: its centroid sits within
    0.25 px of the camera model's projection (the principal point moved to TinyRenderer's
    pixel convention), and the stereo pair puts it within 2 mm."""
    from catchplan.validation import vision as V

    p = params.load().replace({"ball.radius": 0.01})
    with MujocoWorld(p) as w:
        body = w.add_body(ball_body(w.p, (0.0, 0.0, 0.15)))
        qa, _ = w._body_adr(body)
        cams = V.default_cameras()
        for X in ([0.0, 0.0, 0.15], [0.05, 0.02, 0.25], [-0.06, -0.03, 0.05]):
            w.data.qpos[qa:qa + 3] = X
            imgs = [w.render(c) for c in cams]
            for cam, img in zip(cams, imgs):
                m = V.moments(V.ColourRule().mask(img))
                assert m.m00 > 10
                assert np.allclose(m.centroid, cam.project(X), atol=0.25)
            obs = V.measure(cams, imgs, 0.0)
            assert np.linalg.norm(obs.position - X) < 2e-3


def test_a_rendered_mujoco_knock_sees_the_ball_where_it_is():
    """The whole loop with rendered vision in MuJoCo: the controller measures D from the
    images within 1 mm and knocks."""
    from catchplan.validation.targets.ball import BallTrial, run_ball

    p = params.load()
    rec = run_ball(p, BallTrial(D=0.05, alpha_d=math.radians(-5), seed=2, engine="mujoco"),
                   until_acted=True).to_json()
    assert abs(rec["D_meas_cm"] - 5.0) < 0.1
    assert rec["alpha_meas_deg"] is not None and rec["vision_frames"] > 50


def test_the_rotor_as_armature_is_a_geared_rotor_and_mujocos_alone():
    """hand.rotor_armature = 1 puts each rotor on its joint: MuJoCo's mass matrix is then the
    links' plus I_r on the diagonal, the derived finger's too, and the root-tip coupling of
    the rotor on the link is gone; pybullet refuses it in one line."""
    from catchplan import finger
    from catchplan.errors import CatchplanError

    p = load(overrides={"hand.rotor_armature": 1.0})
    bare = load(overrides={"hand.rotor_inertia": 0.0})
    on_link = load()
    rng = np.random.default_rng(5)
    with MujocoWorld(p) as m, MujocoWorld(bare) as b, MujocoWorld(on_link) as o:
        for _ in range(4):
            q = rng.uniform(-1.2, 1.2, len(H.JOINTS))
            Ma = m.mass_matrix(q)
            assert Ma == pytest.approx(b.mass_matrix(q) + p.hand.rotor_inertia * np.eye(8),
                                       abs=1e-12)
            qd = dict(zip(H.JOINTS, q))
            for f, joints in finger.JOINTS.items():
                idx = [H.JOINTS.index(j) for j in joints]
                assert finger.mass_matrix(f, qd, p) == pytest.approx(Ma[np.ix_(idx, idx)],
                                                                     abs=1e-12)
            i, j = H.JOINTS.index("R_root"), H.JOINTS.index("R_tip")
            assert o.mass_matrix(q)[i, j] - Ma[i, j] == pytest.approx(p.hand.rotor_inertia)
    with pytest.raises(CatchplanError, match="rotor_armature=1 puts the rotors on the joints"):
        BulletWorld(p)


def test_what_the_rotors_place_does_to_the_knock():
    """Where the rotor sits matters to the knock through the mass the ball meets: at
    D = 6 cm, alpha_d = 0 the tip's effective mass along the knock normal is 0.39 kg with
    the rotors on the links (the URDF's hand) and 0.23 kg with geared rotors on the joints
    (MuJoCo's armature; both from MuJoCo's own mass matrix), and coulomb's U_alpha at the
    same q1 comes out 2.7 deg lower with the lighter finger."""
    from catchplan import ball as B

    on_link, geared = load(), load(overrides={"hand.rotor_armature": 1.0})
    q = on_link.replace({"finger.tip_radius": on_link.hand.link_radius})
    inv = B.q1d(0.0, 0.06, q, "coulomb")
    th = float(B.knock(inv.q1d, 0.06, q, "coulomb").theta)
    n = [math.sin(th), 0.0, math.cos(th)]
    posture = {"R_base": 0.0, "R_root": inv.q1d, "R_tip": math.pi / 2}
    with MujocoWorld(on_link) as a, MujocoWorld(geared) as b:
        m_link, m_geared = a.effective_mass("R", posture, n), b.effective_mass("R", posture, n)
    assert m_link == pytest.approx(0.389, abs=0.002) and m_geared == pytest.approx(0.232, abs=0.002)
    alpha = [float(B.knock(inv.q1d, 0.06, q.replace({"finger.effective_mass": m}), "coulomb").alpha)
             for m in (m_link, m_geared)]
    assert math.degrees(alpha[1] - alpha[0]) == pytest.approx(-2.67, abs=0.05)


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_step_reports_its_contact_in_the_posture_it_began_in(engine):
    """Why World.step dates a touch at its sub-step's start: the first step that reports a
    falling ball touching a plate reports the penetration the ball had before that step
    (to the bit), not after it, in both engines."""
    p = load()
    W = BulletWorld if engine == "pybullet" else MujocoWorld
    top = 0.01  # the plate's half height at z = 0
    with W(p) as w:
        plate = w.add_plate((0.5, 0.0, 0.0))
        ball = w.add_body(ball_body(w.p, (0.5, 0.0, top + p.ball.radius + 0.0031), (0.0, 0.0, -3.0)))
        for _ in range(400):
            before = float(w.body_state(ball)[0][2]) - top - p.ball.radius
            w.physics_step()
            after = float(w.body_state(ball)[0][2]) - top - p.ball.radius
            depths = _depths(w, ball, plate)
            if depths and min(depths) < 0:
                break
        else:
            pytest.fail("the ball never touched the plate")
    assert min(depths) == pytest.approx(before, abs=1e-12)
    assert abs(after - before) > 1e-5  # the step moved it: before and after are told apart


def _depths(w, ball: int, plate: int) -> list[float]:
    """The engine's own signed distances of the ball's contacts with the plate [m]."""
    if isinstance(w, BulletWorld):
        return [cp[8] for cp in w.pb.getContactPoints(bodyA=ball, bodyB=plate,
                                                      physicsClientId=w.client)]
    return [float(w.data.contact.dist[i]) for i in range(w.data.ncon)]


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_target_put_somewhere_moving_reads_back_so_and_flies_on(engine):
    """``World.set_body_state`` in both engines: the state reads back (orientation kept,
    the velocities in the world frame, as body_state gives them), and one free-flight
    tick later the target has moved by the velocity and gravity, not from where it was."""
    p = load()
    W = BulletWorld if engine == "pybullet" else MujocoWorld
    with W(p) as w:
        q = w.quaternion_from_euler([0.0, math.pi / 2, 0.4])
        body = w.add_body(cylinder_body(w.p, (0.3, 0.0, 0.5), q))
        _, orn0, _, _ = w.body_state(body)
        pos, vel, ang = np.array([0.4, -0.1, 0.6]), np.array([0.2, -0.3, 1.0]), np.array([3.0, -1.0, 2.0])
        w.set_body_state(body, pos, vel, ang)
        got = w.body_state(body)
        np.testing.assert_allclose(got[0], pos, atol=1e-12)
        np.testing.assert_allclose(np.abs(got[1] @ orn0), 1.0, atol=1e-12)  # the same rotation
        np.testing.assert_allclose(got[2], vel, atol=1e-12)
        np.testing.assert_allclose(got[3], ang, atol=1e-9)
        w.set_gravity((0.0, 0.0, -9.81))
        w.step()
        dt = w.substeps * w.dt
        moved = w.body_state(body)[0] - pos
        np.testing.assert_allclose(moved[:2], vel[:2] * dt, rtol=1e-3)
        assert moved[2] == pytest.approx(vel[2] * dt - 0.5 * 9.81 * dt * dt, rel=1e-3)


def test_each_pair_lasts_its_own_targets_contact_time():
    """MuJoCo's pairs follow the targets' contact times (``contact.duration``,
    ``cylinder.duration``), and the steps the shortest: 16 in it."""
    p = load(overrides={"cylinder.duration": 0.00025})
    assert MujocoWorld.default_substeps(p) == 64
    with MujocoWorld(p) as w:
        ball = w._pair(ball_body(p, (0.0, 0.0, 0.3)))
        cyl = w._pair(cylinder_body(p, (0.0, 0.0, 0.5)))
    assert ball.stiffness == pytest.approx((math.pi / p.contact.duration) ** 2)
    assert cyl.stiffness == pytest.approx((math.pi / 0.00025) ** 2)
