"""The third engine: Drake simulates the hand pybullet simulates (the same URDF), with
point contacts calibrated to the same restitution and friction, behind the same
:class:`World` interface.

Independent references: pybullet's mass matrix, Jacobians and fingertip points of the
URDF; the hand's parameters (joint ranges, masses); the pair's e and mu and Coulomb's law
(for the calibration); the ``compliant`` model at the same contact time (for the knock).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("pydrake", reason="the drake extra is not installed (pip install 'catchplan[drake]')")

from catchplan import params  # noqa: E402
from catchplan.params import GRAVITY, load  # noqa: E402
from catchplan.validation import hand as H  # noqa: E402
from catchplan.validation.engines import drake_world as DW  # noqa: E402
from catchplan.validation.engines.bullet_world import BulletWorld  # noqa: E402
from catchplan.validation.engines.drake_world import DrakeWorld  # noqa: E402
from catchplan.validation.targets.ball import body as ball_body  # noqa: E402
from catchplan.validation.targets.cylinder import body as cylinder_body  # noqa: E402


@pytest.fixture(scope="module", params=[{}, {"hand.rotor_inertia": 3e-4, "finger.l1": 0.08,
                                            "hand.tip_link_mass": 0.05, "finger.base": 0.06}],
                ids=["preset", "another hand"])
def both(request):
    p = load(overrides=request.param)
    with BulletWorld(p) as b, DrakeWorld(p) as d:
        yield p, b, d


def test_the_engines_mass_matrices_are_one_hand_at_random_postures(both):
    """Drake parses the URDF pybullet loads: the joint-space mass matrices agree to 1e-9
    (relative) at random postures, and so do the fingertip Jacobians, points and masses."""
    p, b, d = both
    rng = np.random.default_rng(12)
    for _ in range(8):
        q = rng.uniform(-1.4, 1.4, len(H.JOINTS))
        Mb, Md = b.mass_matrix(q), d.mass_matrix(q)
        assert np.abs(Mb - Md).max() <= 1e-9 * np.abs(Mb).max()
        for f in H.FINGERS:
            assert d.tip_jacobian(f, q) == pytest.approx(b.tip_jacobian(f, q), abs=1e-9)
    q = dict(zip(H.JOINTS, rng.uniform(-1.0, 1.0, len(H.JOINTS))))
    b.reset_joints(q)
    d.reset_joints(q)
    for f in H.FINGERS:
        assert d.tip_point(f) == pytest.approx(b.tip_point(f), abs=1e-7)
    assert d.effective_mass("R", q, (1.0, 0.0, 0.3)) == pytest.approx(
        b.effective_mass("R", q, (1.0, 0.0, 0.3)), rel=1e-9)


def test_the_plant_has_the_hands_joint_ranges_masses_and_actuators(both):
    """Built from the parameters: each joint's range is the hand's, each link's mass its
    parameter, the hand's total mass the spec's, one actuator per joint."""
    p, _, d = both
    spec = H.spec_from(p)
    ranges = {"base": spec.base_range, "root": spec.root_range, "tip": spec.tip_range}
    plant = d.plant
    for n in H.JOINTS:
        j = plant.GetJointByName(n)
        lo, hi = ranges[n.split("_")[1]]
        assert (j.position_lower_limits()[0], j.position_upper_limits()[0]) == pytest.approx((lo, hi))
    h = p.hand
    masses = {"palm": h.palm_mass, "R_housing": h.housing_mass, "R_link1": h.root_link_mass,
              "M_link2": h.tip_link_mass}
    for link, m in masses.items():
        assert plant.GetBodyByName(link).default_mass() == pytest.approx(m)
    total = sum(plant.get_body(i).default_mass() for i in plant.GetBodyIndices(d._model))
    assert total == pytest.approx(spec.mass)
    assert plant.num_actuators() == len(H.JOINTS)


@pytest.mark.parametrize("pair", ["ball", "cylinder"])
def test_the_calibrated_contact_gives_the_pairs_e_and_mu_within_2_percent(pair):
    """Drop test (mean over onset phases) e and slide test mu within 2 % of the pair's; a
    sliding impact's tangential / normal impulse is Coulomb's mu within 2 %, its
    restitution the drop's within 2 %. Undamped, the contact lasts its contact time to
    within two steps."""
    p = params.load()
    body = (ball_body if pair == "ball" else cylinder_body)(p, (0.0, 0.0, 0.0))
    dt = 1e-3 / DrakeWorld.default_substeps(p)
    pc = DW.pair_contact(body.restitution, body.friction, body.mass, body.duration,
                         p.drop.speed, dt)
    mean, lo, hi = DW.drop_restitution(pc, dt)
    assert mean == pytest.approx(body.restitution, rel=0.02)
    assert lo < mean < hi  # a single contact's e depends on its onset phase
    assert DW.slide_test(pc, dt) == pytest.approx(body.friction, rel=0.02)
    for slip in (1.5, 3.0):
        mu, e = DW.oblique_test(pc, dt, slip)
        assert mu == pytest.approx(body.friction, rel=0.02), slip
        assert e == pytest.approx(body.restitution, rel=0.02), slip
    assert DW.contact_time(pc, dt, 0.0) == pytest.approx(body.duration, abs=2 * dt)


def test_the_calibration_is_measured_and_hunt_crossley_falls_with_speed():
    """More dissipation, less bounce; at one dissipation the bounce falls with the impact
    speed (Hunt and Crossley's law, which the report shows at half and twice the speed);
    d = 0 still loses energy to the implicit step, less at shorter steps."""
    pc = DW.PairContact(0.7, 0.2, 0.035, 1e-3, 4.0, DW.stiffness(0.035, 1e-3), 0.0, 0.2)
    dt = 1e-3 / 32
    es = [DW.drop_restitution(pc, dt, d)[0] for d in (0.0, 0.05, 0.2)]
    assert es[0] > es[1] > es[2]
    assert DW.drop_restitution(pc, dt, 0.05, speed=2.0)[0] > es[1] > \
        DW.drop_restitution(pc, dt, 0.05, speed=8.0)[0]
    assert es[0] < 0.95 and DW.drop_restitution(pc, dt / 2, 0.0)[0] > es[0]


def test_a_restitution_the_step_cannot_keep_is_refused_in_one_line():
    pc = DW.PairContact(0.99, 0.2, 0.035, 1e-3, 4.0, DW.stiffness(0.035, 1e-3), 0.0, 0.2)
    with pytest.raises(DW.CatchplanError, match="keeps at most e"):
        DW.calibrate_restitution(pc, 1e-3 / 32)


def _first_normals(world, elevations):
    """A short cylinder (axis along y) driven onto R's upright fingertip cap from the
    directions ``elevations`` [deg]: the elevation of its first touch's normal [deg]."""
    from catchplan.validation.engines.world import Body, ContactTally
    from catchplan.validation.targets.cylinder import contact_elevation

    world.set_gravity((0.0, 0.0, 0.0))
    world.reset_joints({"R_root": 0.0, "R_tip": 0.0, "L_root": -2.0, "M_root": -2.0})
    tip, R, r = world.tip_point("R"), 0.025, world.spec.hand.link_radius
    orn = tuple(world.quaternion_from_euler((math.pi / 2, 0.0, 0.0)))
    got = []
    for el in elevations:
        a = math.radians(-el)
        d = np.array([math.cos(a), 0.0, math.sin(a)])
        b = world.add_body(Body("cylinder", (R, 0.04), 0.0118, (1e-5, 1e-5, 4e-6), 0.3, 0.5,
                                tuple(tip + (R + r + 5e-4) * d), orn, tuple(-0.5 * d)))
        tally = ContactTally()
        for _ in range(4):
            world.step(watch=b, tally=tally)
        axis = world.rotation(world.body_state(b)[1])[:, 2]
        got.append(math.degrees(contact_elevation(tally.normals["R_link2"], axis)))
        world.set_body_state(b, (1.0, 1.0, 1.0 + len(got)), (0, 0, 0), (0, 0, 0))
    return got


def test_a_cylinder_meets_the_fingertip_cap_with_the_right_normal():
    """Drake's capsule-cylinder normals are up to 26 deg off; a cylinder meets the links'
    exact unions instead (a cylinder and two spheres), and its first touch on the cap has
    the normal the geometry gives, as in MuJoCo."""
    elevations = (-10.0, -30.0, -60.0)
    with DrakeWorld(params.load()) as w:
        assert _first_normals(w, elevations) == pytest.approx(elevations, abs=0.2)


def test_the_hand_never_meets_itself_and_each_target_one_surface(both):
    """No pair of the hand's geometries is a collision candidate; a ball is a candidate
    with the links' capsules only, a cylinder with their unions only."""
    import pydrake.all as d

    p, _, w = both
    ball = w.add_body(ball_body(p, (0.0, 0.0, 0.4)))
    cyl = w.add_body(cylinder_body(p, (0.0, 0.0, 0.6)))
    sg = next(s for s in w.sim.get_system().GetSystems() if isinstance(s, d.SceneGraph))
    insp = sg.model_inspector()
    hand = set(w._hand_geoms)
    pairs = {frozenset(c) for c in insp.GetCollisionCandidates()}
    assert not any(c <= hand for c in pairs)
    for target, meets, not_meets in ((ball, w._capsules, w._unions), (cyl, w._unions, w._capsules)):
        (g,) = w.plant.GetCollisionGeometriesForBody(w._bodies[target])
        assert all(frozenset((g, h)) in pairs for h in meets)
        assert not any(frozenset((g, h)) in pairs for h in not_meets)
    assert len(w._capsules) == 6 and len(w._unions) == 18


def test_the_pair_combines_to_the_asked_friction_and_stiffness():
    """Drake combines a pair's geometries' values; each target's own values combine with
    the hand's to the pair's exactly."""
    for mu in (0.0, 0.2, 0.5, 1.5):
        own = DW._own_friction(mu)
        assert 2 * own * DW.HAND_FRICTION / (own + DW.HAND_FRICTION or 1) == pytest.approx(mu)
    k = DW.stiffness(0.035, 1e-3)
    own = DW._own_stiffness(k)
    assert own * DW.HAND_STIFFNESS / (own + DW.HAND_STIFFNESS) == pytest.approx(k, rel=1e-12)
    with pytest.raises(DW.CatchplanError, match="below"):
        DW._own_friction(2.5)


def test_a_ball_resting_on_the_palm_is_held_by_its_weight_from_below():
    """The touch is the palm's, its normal up from the hand into the ball, its force the
    ball's weight, its point on the ball's lowest point; gravity turned sideways moves it."""
    p = params.load()
    with DrakeWorld(p) as w:
        r = p.ball.radius
        body = w.add_body(ball_body(p, (0.0, -0.02, r)))
        for _ in range(50):
            w.step()
        (touch,) = w.contacts(body)
        assert touch.link == "palm"
        assert touch.normal == pytest.approx([0.0, 0.0, 1.0], abs=1e-9)
        assert touch.force == pytest.approx(p.ball.mass * GRAVITY, rel=1e-3)
        assert touch.depth <= 0.0 and touch.point[2] == pytest.approx(0.0, abs=1e-5)
        w.set_gravity((0.0, GRAVITY, 0.0))
        pos0 = w.body_state(body)[0]
        for _ in range(20):
            w.step()
        assert w.body_state(body)[0][1] > pos0[1] + 1e-3


def test_a_target_added_later_keeps_the_hands_state():
    """Drake fixes a plant's bodies: adding a target rebuilds it, and the joints keep their
    angles and speeds, the clock its time, an earlier target its state."""
    p = params.load()
    with DrakeWorld(p) as w:
        first = w.add_body(ball_body(p, (0.1, 0.0, 0.5), (0.0, 0.0, -1.0)))
        w.reset_joints({"R_root": 0.3})
        w.drive({"R_root": 0.8})
        for _ in range(5):
            w.step()
        q, v = w.joint_state()
        s1 = w.body_state(first)
        t = w.sim.get_context().get_time()
        body = w.add_body(cylinder_body(p, (0.0, 0.0, 0.3), velocity=(0.0, 0.0, -1.0)))
        q2, v2 = w.joint_state()
        assert np.array_equal(q, q2) and np.array_equal(v, v2)
        assert w.sim.get_context().get_time() == t
        for a, b in zip(s1, w.body_state(first)):
            assert np.allclose(a, b, atol=1e-12)
        pos, orn, lin, ang = w.body_state(body)
        assert pos == pytest.approx([0.0, 0.0, 0.3]) and lin == pytest.approx([0.0, 0.0, -1.0])
        assert orn == pytest.approx([0.0, 0.0, 0.0, 1.0])


def test_a_drake_trial_is_the_same_record_twice_and_knocks():
    """Same seed, same record (a rebuilt plant, the calibration cached or not); the knock
    sends the ball where it was meant to go, within 5 deg."""
    from catchplan.validation.targets.ball import BallTrial, run_ball

    p = params.load()
    trial = BallTrial(D=0.04, alpha_d=math.radians(-10), vision="ideal", seed=3, engine="drake")
    a = run_ball(p, trial, until_acted=True).to_json()
    DW.pair_contact.cache_clear()
    b = run_ball(p, trial, until_acted=True).to_json()
    assert a == b
    assert a["contact_fingers"] is not None
    assert abs(a["alpha_meas_deg"] - (-10.0)) < 5.0


def test_a_referee_case_in_all_three_engines():
    """One knock in pybullet, MuJoCo and Drake: each measures it; Drake, a compliant
    contact of ``contact.duration``, meets the ``compliant`` model of the same duration
    within 1 deg, and the rigid ``routh`` meets pybullet's impulse within 1 deg."""
    pytest.importorskip("mujoco")
    from catchplan.validation import referee

    p = params.load()
    rows = {e: referee.run_case(p, "ball", 0.06, e, "routh", {"alpha": -10.0})
            for e in ("pybullet", "mujoco", "drake")}
    for e, row in rows.items():
        assert row["alpha_meas_deg"] is not None, e
    assert abs(rows["drake"]["error"]["compliant"]) < 1.0
    assert abs(rows["pybullet"]["error"]["routh"]) < 1.0


def test_drake_refuses_what_it_cannot_do_in_one_line():
    """Rendered vision, a window, and rotors on the joints each get one line."""
    from catchplan.errors import CatchplanError
    from catchplan.validation.engines import ENGINES

    eng = ENGINES.get("drake")
    with pytest.raises(CatchplanError, match="--vision ideal"):
        eng.refuse(params.load(), vision="render")
    with pytest.raises(CatchplanError, match="--gui"):
        eng.refuse(params.load(), gui=True)
    with pytest.raises(CatchplanError, match="rotor_armature"):
        eng.refuse(load(overrides={"hand.rotor_armature": 1}))


def test_referee_calibration_prints_each_engines_pairs():
    """``referee --calibration --engine mujoco,drake``: one row per target's pair in each
    engine, the drop test's e the pair's within 2 % in both."""
    pytest.importorskip("mujoco")
    import json

    from click.testing import CliRunner

    from catchplan.cli import cli

    r = CliRunner().invoke(cli, ["referee", "--calibration", "--engine", "mujoco,drake",
                                 "--format", "json"], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)["calibration"]
    assert [row["pair"] for row in rows] == ["ball-fingertip", "cylinder-fingertip"] * 2
    for row in rows:
        assert row["drop_e"] == pytest.approx(row["e"], rel=0.02)
    assert "dissipation" in rows[2] and "damping" in rows[0]
