"""The falling-cylinder catch in the simulator: vision of a cylinder, the strike geometry,
the strike profile, a seeded catch and controls that fail."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st_h


from catchplan.params import load  # noqa: E402
from catchplan.cylinder import strike as st  # noqa: E402
from catchplan.validation.targets import cylinder_control as cc  # noqa: E402
from catchplan.validation import vision  # noqa: E402
from catchplan.validation.targets import cylinder_vision  # noqa: E402
from catchplan.validation.targets.cylinder import (CylinderTrial, level_quaternion,  # noqa: E402
                                                   reachable, run_cylinder)
from catchplan.validation.engines.bullet_world import BulletWorld as World  # noqa: E402
from catchplan.cylinder import CYLINDER_MODELS  # noqa: E402
from catchplan.validation.targets.cylinder import body as cylinder_body  # noqa: E402


@pytest.fixture(scope="module")
def p():
    return load()


def _axis(theta_deg):
    th = math.radians(theta_deg)
    return np.array([math.cos(th), math.sin(th), 0.0])


def _scene(p, theta_deg, centre, hand=True):
    w = World(p)
    if not hand:
        w.pb.resetBasePositionAndOrientation(w.hand, (0, 0, -5), (0, 0, 0, 1),
                                             physicsClientId=w.client)
    w.add_body(cylinder_body(w.p, centre, level_quaternion(w, math.radians(theta_deg))))
    return w


@pytest.mark.parametrize("theta_deg", [0.0, 30.0, 50.0, -40.0])
def test_model_silhouette_is_what_the_renderer_fills(p, theta_deg):
    """The ray-cast silhouette of the known cylinder has the rendered blob's centroid
    (within 0.3 px) and area (within 6 %) in both views."""
    c = p.cylinder
    centre = np.array([0.0245, -0.0325, 0.3])
    with _scene(p, theta_deg, centre, hand=False) as w:
        for cam in vision.default_cameras():
            got = vision.moments(vision.ColourRule().mask(w.render(cam)))
            model = vision.moments(cylinder_vision.cylinder_silhouette(cam, centre, _axis(theta_deg),
                                                              c.radius, c.length))
            assert np.linalg.norm(got.centroid - model.centroid) < 0.3
            assert abs(got.m00 - model.m00) / got.m00 < 0.06


@pytest.mark.parametrize("theta_deg", [0.0, 30.0, 50.0, 70.0])
@pytest.mark.parametrize("z", [0.3, 0.15])
def test_cylinder_centre_from_rendered_images(p, theta_deg, z):
    """The centre located with the model silhouette is within 2 mm of the truth (the hand in
    view); the plain triangulated centroid is not, at theta = 0 (perspective)."""
    c = p.cylinder
    centre = np.array([0.0245, -0.0325, z])
    cams = vision.default_cameras()
    with _scene(p, theta_deg, centre) as w:
        imgs = [w.render(cam) for cam in cams]
    plain = vision.measure(cams, imgs, 0.0)
    located = vision.measure(cams, imgs, 0.0, locate=cylinder_vision.locator(c.radius, c.length))
    assert np.linalg.norm(located.position - centre) < 2e-3
    if theta_deg == 0.0:
        assert np.linalg.norm(plain.position - centre) > 5e-3
    axis = located.axis
    th = math.degrees(math.atan2(axis[1], axis[0]))
    assert abs(th - theta_deg) < 2.0


def test_a_cylinder_cut_by_the_image_edge_gives_no_observation(p):
    c = p.cylinder
    cams = vision.default_cameras()
    with _scene(p, 50.0, (0.0245, -0.0325, 0.40)) as w:
        imgs = [w.render(cam) for cam in cams]
    assert vision.measure(cams, imgs, 0.0) is not None  # the plain measurement takes it
    assert vision.measure(cams, imgs, 0.0, locate=cylinder_vision.locator(c.radius, c.length)) is None


@pytest.mark.parametrize("theta_deg", [0.0, 20.0, 50.0, -35.0])
def test_strike_geometry_puts_each_tip_on_the_cylinder_side(p, theta_deg):
    """At q1_hit each striker's tip sphere touches the side of a cylinder centred on the
    catch centre at z_hit, at the height of its axis (R + r from the axis)."""
    ps = cc.sim_params(p)
    th = math.radians(theta_deg)
    g = st.strike_geometry(th, ps)
    assert g.reachable
    rl = st.roles(th)
    centre = np.append(st.catch_centre(ps, th), g.z_hit)
    with World(p) as w:
        w.reset_joints({**cc.FACE_MIDDLE, f"{rl.f1}_root": g.q1_hit, f"{rl.f1}_tip": math.pi / 2,
                        f"{rl.f2}_root": g.q1_hit, f"{rl.f2}_tip": math.pi / 2})
        for f in (rl.f1, rl.f2):
            tip = w.tip_point(f)
            rel = tip - centre
            off_axis = rel - (rel @ _axis(theta_deg)) * _axis(theta_deg)
            assert abs(rel[2]) < 1e-6
            assert np.linalg.norm(off_axis) == pytest.approx(p.cylinder.radius + p.hand.link_radius,
                                                             abs=1e-6)
            # and the tip moves as StrikeGeometry says
            w.pb.resetJointState(w.hand, w.joint[f"{f}_root"], g.q1_hit, 10.0,
                                 physicsClientId=w.client)
            assert np.allclose(w.tip_velocity(f), g.tip_velocity(f, 10.0, ps), atol=1e-6)


def test_strike_reach_ends_before_sixty_degrees(p):
    assert reachable(p, math.radians(55.0))
    assert not reachable(p, math.radians(60.0))
    assert not reachable(p, math.radians(-70.0))


def test_profile_meets_its_ends_smoothly():
    pr = cc.Profile(0.0, -1.0, 0.0, 0.05, -0.5, 30.0)
    assert pr.at(0.0) == pytest.approx((-1.0, 0.0))
    assert pr.at(0.05) == pytest.approx((-0.5, 30.0))
    q, v = pr.at(0.06)
    assert (q, v) == pytest.approx((-0.5 + 0.3, 30.0))
    # the speed is the derivative of the angle
    h = 1e-6
    for t in (0.01, 0.03, 0.049):
        assert pr.at(t)[1] == pytest.approx((pr.at(t + h)[0] - pr.at(t - h)[0]) / (2 * h), rel=1e-5)
    assert pr.peak_acceleration() == pytest.approx(
        max(abs((pr.at(h)[1] - pr.at(0)[1]) / h), abs((pr.at(0.05)[1] - pr.at(0.05 - h)[1]) / h)),
        rel=1e-3)


@pytest.fixture(scope="module")
def catch50(p):
    return run_cylinder(p, CylinderTrial(math.radians(50.0), seed=0))


def test_seeded_catch_at_fifty_degrees(catch50):
    """The paper's hardest case: the strikes come within a millisecond of each other, turn
    the cylinder toward the grasp, and it ends held in the grasp orientation."""
    r = catch50
    assert r.caught, r.reason
    assert abs(math.degrees(r.theta_meas) - 50.0) < 1.0
    assert abs(r.strike_dt) <= 1e-3
    assert r.omega_meas > 0
    assert abs(math.degrees(r.theta_final)) <= 10.0
    assert {"M", "L", "R"} >= set(r.fingers) >= {"M", "L"}
    assert set(r.omega_pred) == set(CYLINDER_MODELS.names())
    j = r.to_json()
    for key in ("theta_deg", "omega_pred_rad_s", "omega_meas_rad_s", "caught"):
        assert key in j


def test_the_strikes_are_predicted_where_they_touched(p, catch50):
    """The record keeps each strike's contact elevation (how far round the axis above its
    height the tip met the cylinder, from the engine's contact normal). At it, ``coulomb``
    is within the 10 % criterion of the measured omega; taken at the axis height, as a plan
    does, it is not: the cylinder falls at 4.4 m/s past the rising tips, and a tilted
    normal takes a share of the approach."""
    r = catch50
    assert len(r.contact_elevation) == 2
    assert max(abs(math.degrees(x)) for x in r.contact_elevation) > 0.5
    err = abs(r.omega_meas - r.omega_at_contact["coulomb"]) / r.omega_meas
    level, _ = cc.predict(abs(r.theta_meas), cc.sim_params(p, abs(r.theta_meas)),
                          r.tip_velocity[0], r.tip_velocity[1], r.fall_speed)
    assert err <= 0.10 < abs(r.omega_meas - level["coulomb"]) / r.omega_meas
    assert r.to_json()["contact_elevation_deg"] == [
        pytest.approx(math.degrees(x), abs=1e-6) for x in r.contact_elevation]


def test_a_contact_elevation_is_the_normals_tilt_round_the_axis():
    """The elevation of a contact from its inward normal: 0 for a horizontal normal across
    the axis, phi where the normal is tilted down by phi about it, whatever the normal's
    part along the axis and the axis's heading."""
    from catchplan.validation.targets.cylinder import contact_elevation

    for heading in (0.0, 0.7, -1.9):
        a = np.array([math.cos(heading), math.sin(heading), 0.0])
        across = np.array([-a[1], a[0], 0.0])
        for phi in (0.0, 0.05, -0.3):
            n = math.cos(phi) * across - math.sin(phi) * np.array([0.0, 0.0, 1.0])
            skew = (n + 0.2 * a) / np.linalg.norm(n + 0.2 * a)  # a part along the axis
            assert contact_elevation(skew, a) == pytest.approx(phi, abs=1e-12)
            assert contact_elevation(-n, a) == pytest.approx(-phi, abs=1e-12)


def test_mirrored_catch_strikes_with_the_other_side_finger(p):
    r = run_cylinder(p, CylinderTrial(math.radians(-40.0), seed=1))
    assert r.caught, r.reason
    assert abs(r.strike_dt) <= 1e-3
    assert r.omega_meas > 0  # toward the grasp, for the mirrored strategy too


def test_an_open_hand_does_not_catch(p):
    """Control for the judgement: no strikes and no close -- the cylinder drops into the
    open hand -- is not a catch."""
    r = run_cylinder(p, CylinderTrial(math.radians(50.0), strike=False, close=False, seed=0))
    assert not r.caught
    assert r.reason


def test_beyond_reach_the_hand_says_so_and_closes_plainly(p):
    r = run_cylinder(p, CylinderTrial(math.radians(65.0), seed=0))
    assert r.fallback == "out of reach"
    assert math.isnan(r.root_speed)  # no strike was planned
    assert r.caught or r.reason.startswith("plain close (out of reach)")


def test_an_axis_in_the_grasp_orientation_is_not_turned(p):
    r = run_cylinder(p, CylinderTrial(math.radians(4.0), seed=0))
    assert r.fallback == "no turn needed" and math.isnan(r.root_speed)


@pytest.mark.parametrize("theta_deg", [0.0, 30.0, 50.0, -45.0])
def test_strike_angles_at_the_catch_centre_are_the_strike_geometry(p, theta_deg):
    ps = cc.sim_params(p)
    th = math.radians(theta_deg)
    g = st.strike_geometry(th, ps)
    rl = st.roles(th)
    z, q1s = st.strike_angles(th, st.catch_centre(ps, th), ps, (rl.f1, rl.f2))
    assert z == pytest.approx(g.z_hit, abs=1e-9)
    for f in (rl.f1, rl.f2):
        assert q1s[f] == pytest.approx(g.q1_hit, abs=1e-9)


def test_strike_angles_off_centre_touch_the_cylinder_together(p):
    """5 mm off in x and y: both tips touch the side at the common strike height."""
    ps = cc.sim_params(p)
    th = math.radians(40.0)
    rl = st.roles(th)
    centre = st.catch_centre(ps, th) + np.array([0.005, -0.005])
    z, q1s = st.strike_angles(th, centre, ps, (rl.f1, rl.f2))
    g = st.strike_geometry(th, ps)
    assert q1s[rl.f1] != pytest.approx(q1s[rl.f2], abs=1e-3)  # off centre they differ
    ax = _axis(40.0)
    with World(p) as w:
        w.reset_joints({**cc.FACE_MIDDLE, **{f"{f}_root": q1s[f] for f in q1s},
                        **{f"{f}_tip": math.pi / 2 for f in q1s}})
        for f in q1s:
            rel = w.tip_point(f) - np.append(centre, z)
            d = np.linalg.norm(rel - (rel @ ax) * ax)
            assert d == pytest.approx(p.cylinder.radius + p.hand.link_radius, abs=1e-6)
    assert abs(z - g.z_hit) < 0.01


def test_drop_axial_puts_the_centre_of_mass_off_the_catch_centre_along_the_axis():
    """`drop.axial` (sigma [m]) moves the released cylinder along its own axis and nowhere
    else; at 0 the drop is the one it always was (the committed records replay)."""
    import numpy as np

    from catchplan.params import load
    from catchplan.validation.engines import open_world
    from catchplan.validation.targets.cylinder import CylinderEpisode

    th = math.radians(30.0)

    def released(axial: float):
        p = load().replace({"drop.axial": axial, "drop.scatter": 0.002})
        ep = CylinderEpisode(p, CylinderTrial(th, vision="ideal", seed=4),
                             np.random.default_rng(4))
        with open_world(p) as world:
            body = ep.setup(world)
            pos = np.asarray(world.body_state(body)[0])
        return pos, ep.axial

    base, zero = released(0.0)
    moved, drawn = released(0.02)
    assert zero == 0.0 and 0.0 < abs(drawn) < 0.1
    shift = moved - base
    assert shift == pytest.approx([drawn * math.cos(th), drawn * math.sin(th), 0.0], abs=1e-9)


def test_a_carrying_strike_pushes_the_centre_of_mass_toward_the_catch_centre(p):
    """``carry`` (eq 15c in the simulator): the strikers' speeds differ, the faster one
    pushing G toward the catch centre across the push (F1 = M pushes +y), and the planned
    speed of G opposes G's measured offset. The paired strike (the control) keeps the two
    speeds equal and plans no speed of G."""
    from catchplan.validation.targets.cylinder import CylinderEpisode

    q = p.replace({"drop.axial": 0.02, "drop.scatter": 0.002})
    th = math.radians(30.0)

    def offset(seed: int) -> float:  # G's offset across the push, as the drop draws it
        ep = CylinderEpisode(q, CylinderTrial(th, seed=seed, vision="ideal"),
                             np.random.default_rng(seed))
        return float(ep.scatter[1] + ep.axial * math.sin(th))

    seeds = [s for s in range(1, 40) if abs(offset(s)) > 3e-3][:3]  # offsets vision resolves
    assert len(seeds) == 3
    for seed in seeds:
        dy = offset(seed)
        carried = run_cylinder(q, CylinderTrial(th, seed=seed, vision="ideal", carry=True))
        paired = run_cylinder(q, CylinderTrial(th, seed=seed, vision="ideal"))
        assert paired.root_speeds[0] == paired.root_speeds[1]
        assert math.isnan(paired.carry_speed)
        w1, w2 = carried.root_speeds
        assert carried.carry_speed * dy < 0, (seed, dy, carried.carry_speed)
        assert (w1 - w2) * carried.carry_speed > 0, (seed, w1, w2)


def test_carry_needs_a_strike():
    from click.testing import CliRunner

    from catchplan.cli import cli

    for args in (["validate", "--target", "cylinder", "--plain", "--carry"],
                 ["sweep", "--target", "cylinder", "--vary", "plain=0:1:1", "--vary",
                  "carry=0:1:1", "--out", "never-written.jsonl"]):
        r = CliRunner().invoke(cli, args)
        assert r.exit_code == 2, r.output
        assert "carry" in r.output and "Traceback" not in r.output
        assert len(r.output.strip().splitlines()) == 1


def test_records_hold_the_drop_as_drawn():
    """Each record says where its target was dropped (the draws of ``drop.scatter``,
    ``drop.lateral``, ``drop.axial``), so a loss can be read against its offset: the ball's
    offset across the plane and the cylinder's G offsets are the episode's own draws."""
    from catchplan.validation.targets.ball import BallEpisode, BallTrial, run_ball
    from catchplan.validation.targets.cylinder import CylinderEpisode

    p = load(conditions="realistic").replace({"drop.axial": 0.01})
    ball = BallTrial(D=0.04, seed=5, vision="ideal")
    drawn = BallEpisode(p, ball, np.random.default_rng(5))
    rec = run_ball(p, ball).to_json()
    assert drawn.y_true != 0.0
    assert rec["y_true_mm"] == pytest.approx(drawn.y_true * 1e3, abs=1e-6)
    assert rec["D_true_cm"] == pytest.approx(drawn.D_true * 100, abs=1e-6)
    cyl = CylinderTrial(math.radians(30.0), seed=5, vision="ideal")
    ep = CylinderEpisode(p, cyl, np.random.default_rng(5))
    got = run_cylinder(p, cyl).to_json()["drop_offset_mm"]
    assert got == pytest.approx([ep.scatter[0] * 1e3, ep.scatter[1] * 1e3, ep.axial * 1e3],
                                abs=1e-6)
    assert all(v != 0.0 for v in got)


def test_the_axis_in_the_fall_is_recorded_apart_from_every_frames_median(catch50):
    """A plain close at 70 deg watches the cylinder turn on the opening fingers, so the
    median of every frame (``theta_meas``) lands far from the axis it fell with; the first
    frames' (``theta_fall``, what the table prints) stay within a few degrees of it. The
    struck catch at 50 deg, which stops watching at the strike, has both near 50."""
    plain = run_cylinder(load(overrides={"drop.scatter": 0.005}),
                         CylinderTrial(math.radians(70.0), strike=False, seed=0))
    assert abs(math.degrees(plain.theta_fall) - 70.0) < 3.0
    assert abs(math.degrees(plain.theta_meas) - 70.0) > 10.0  # the control: it moved
    assert plain.to_json()["theta_fall_deg"] == pytest.approx(math.degrees(plain.theta_fall),
                                                              abs=1e-6)
    for th in (catch50.theta_fall, catch50.theta_meas):
        assert abs(math.degrees(th) - 50.0) < 1.5
    # and each says when and why it ended: the plain close lost below the hand, the
    # struck catch held to the end of its hold test
    assert (plain.ended, catch50.ended) == ("below the hand", "hold test decided")
    assert plain.ended_s < 1.0 < catch50.ended_s


def test_the_axis_median_joins_the_seam_at_ninety_degrees():
    """An axis near +-90 deg is seen on both sides of the seam (the same axis): the median
    joins them, where the plain median of the same frames lands near 0 (the control)."""
    seen = [math.radians(d) for d in (89.5, -89.6, 89.8, -89.9)]
    assert abs(math.degrees(float(np.median(seen)))) < 1.0  # the plain median: wrong by 90
    m = math.degrees(cc.axis_median(seen))
    assert -90.0 < m <= 90.0
    assert min(abs(m - 90.0), abs(m + 90.0)) < 0.5


@settings(max_examples=200, deadline=None)
@given(st_h.lists(st_h.floats(-79.0, 79.0), min_size=1, max_size=15), st_h.floats(-8.0, 8.0))
def test_the_axis_median_off_the_seam_is_the_plain_median_to_the_bit(spread, centre):
    """Frames that do not straddle +-90 deg: the plain median, bit for bit (so the records
    made with the plain median replay)."""
    samples = [math.radians(centre * 10.0 + s / 8.0) for s in spread]  # within (-90, 90)
    assert cc.axis_median(samples) == float(np.median(samples))


def test_the_open_fingers_lean_as_asked(p):
    """A plain close's fingers wait leaning out by ``open_lean``; without it, by OPEN's
    30 deg, the posture the committed records were made with."""
    base = cc.CylinderController(p, "cascade", strike=False)
    assert base.open_posture() == {**cc.FACE_MIDDLE, **{f"{k}_{j}": v for k in "RLM"
                                                        for j, v in cc.OPEN.items()}}
    wide = cc.CylinderController(p, "cascade", strike=False, open_lean=math.radians(60.0))
    assert all(wide.open_posture()[f"{k}_root"] == -math.radians(60.0) for k in "RLM")
    assert all(wide.open_posture()[f"{k}_tip"] == 0.0 for k in "RLM")
    from catchplan.validation.targets import sim_target

    cyl = sim_target("cylinder")
    assert cyl.trial(1.0, 0, "cascade", "ideal", {"plain": True}).open_lean == cc.OPEN_LEAN
    asked = cyl.trial(1.0, 0, "cascade", "ideal", {"plain": True, "open_lean_deg": 60.0})
    assert asked.open_lean == math.radians(60.0)


def test_theta_ninety_is_an_axis_and_minus_ninety_the_same_one_refused():
    from click.testing import CliRunner

    from catchplan.cli import cli

    ok = CliRunner().invoke(cli, ["validate", "--target", "cylinder", "--theta", "90",
                                  "--plain", "--vision", "ideal", "--format", "json"])
    assert ok.exit_code == 0, ok.output
    bad = CliRunner().invoke(cli, ["validate", "--target", "cylinder", "--theta", "-90"])
    assert bad.exit_code == 2 and "(-90, 90]" in bad.output
    assert len(bad.output.strip().splitlines()) == 1
