"""The base joints' virtual contact (:func:`catchplan.virtual_contact.base`, derived) against
the simulated hand's own forward kinematics, and the whole hand in scripted trials: it
turns R's plane so that the fingertip meets the ball at the ball's offset, and over a pad
it is the planar catch."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from catchplan import virtual_contact as vc
from catchplan.validation.engines.bullet_world import BulletWorld
from catchplan.validation.episode import run
from catchplan.validation.targets import ball as B


@pytest.fixture
def world(p):
    w = BulletWorld(p)
    yield w
    w.close()


def _reach(p, q1: float) -> float:
    """The bent finger's tip reach from its base axis, toward the centre (eq 11, q2 = 90)."""
    return p.finger.l1 * math.sin(q1) + p.finger.l2 * math.cos(q1)


def _tip_y(world, finger: str, phi: float, q1: float) -> np.ndarray:
    world.reset_joints({f"{finger}_base": phi, f"{finger}_root": q1, f"{finger}_tip": math.pi / 2})
    return world.tip_point(finger)


@pytest.mark.parametrize("finger,mirror", [("R", 1.0), ("L", -1.0)])
def test_the_base_distance_is_the_simulated_tips_offset_and_J_its_derivative(world, p, finger,
                                                                                mirror):
    """d_b is the ball's offset across the plane from the engine's fingertip (in the
    finger's frame: L's is turned 180 deg), and J_b = dd_b/dphi by central differences of
    the engine's fingertip, at random postures."""
    rng = np.random.default_rng(11)
    b, h = p.finger.base, 1e-3  # (pybullet's link states hold ~6e-9 m)
    for phi, q1, x, y in zip(*rng.uniform([-0.5, -1.3, -0.08, -0.01], [0.5, 0.6, 0.08, 0.01],
                                          size=(6, 4)).T):
        tip = _tip_y(world, finger, phi, q1)
        r_o = (b + mirror * x, mirror * y)  # the ball at world (x, y), in the finger's frame
        bc = vc.base(phi, _reach(p, q1), r_o)
        assert float(bc.d) == pytest.approx(mirror * (y - tip[1]), abs=1e-7)
        up, down = (_tip_y(world, finger, phi + s, q1)[1] for s in (h, -h))
        assert float(bc.J) == pytest.approx(-mirror * (up - down) / (2 * h), abs=1e-5)
        assert np.allclose(bc.G, [0.0, 1.0])


def test_over_a_pad_the_base_joint_has_nothing_to_do():
    half = 0.008
    inside = vc.base(0.0, -0.03, (0.01, 0.005), half)
    assert (float(inside.d), float(inside.J)) == (0.0, 0.0)
    beyond = vc.base(0.0, -0.03, (0.01, -0.011), half)
    assert float(beyond.d) == pytest.approx(-0.003)
    assert float(vc.base_update(0.0, -0.03, (0.01, 0.005), (0.0, 0.0), half)) == 0.0


@pytest.mark.parametrize("reach,y", [(-0.027, 0.003), (0.03, -0.005), (0.017, 0.008)])
def test_eq5_for_the_base_joint_turns_the_tip_onto_the_ball(reach, y):
    """Iterated from the measured angle, eq 5 converges to the closed form asin(y/rho)."""
    phi = 0.0
    for _ in range(6):
        phi = float(vc.base_update(phi, reach, (0.02, y), (0.0, 0.0)))
    assert phi == pytest.approx(math.asin(y / reach), abs=1e-12)
    # a point on the base axis cannot move across the plane: the damped step stays bounded
    assert abs(float(vc.base_update(0.0, 1e-6, (0.0, y), (0.0, 0.0)))) < 1.0


class _Knock(B.BallEpisode):
    """The ball's lateral speed and R_base on the first tick after the knock."""

    def after_step(self, world, t, touches, state):
        super().after_step(world, t, touches, state)
        if self.knock.alpha_meas is not None and not hasattr(self, "after"):
            q, _ = world.joint_state(["R_base"])
            self.after = (float(world.body_state(self.body)[2][1]), float(q[0]))


def _knock(p, offset: float, planar: bool, pad: float = 0.0):
    p = p.replace({"hand.pad_width": pad})
    trial = B.BallTrial(D=0.04, alpha_d=math.radians(-10.0), vision="ideal", planar=planar)
    rng = np.random.default_rng(trial.seed)
    ep = _Knock(p, trial, rng)
    ep.y_true = offset
    rec = run(p, ep, rng, "ideal")
    return rec, ep.after


def test_the_whole_hand_turns_R_so_that_its_tip_meets_the_ball_at_its_offset(p):
    offset = 0.003
    rec, (vy, phi) = _knock(p, offset, planar=False)
    sim = B.sim_params(p, 0.04, math.radians(-10.0))
    assert phi == pytest.approx(math.asin(offset / _reach(sim, rec.q1d)), abs=math.radians(0.3))
    rec_planar, (vy_planar, phi_planar) = _knock(p, offset, planar=True)
    assert abs(phi_planar) < 1e-3
    # the planar knock on a round tip throws the ball sideways; the turned one does not
    assert abs(vy_planar) > 0.2
    assert abs(vy) < 0.2 * abs(vy_planar)  # measured: 0.06 against 0.38 m/s


def test_over_a_pad_the_whole_hand_is_the_planar_catch(p):
    """A 2 cm pad holds a 3 mm offset: both base joints stay at 0, and the trial is the
    planar one to the bit."""
    whole, _ = _knock(p, 0.003, planar=False, pad=0.02)
    planar, _ = _knock(p, 0.003, planar=True, pad=0.02)
    assert dataclasses.asdict(whole) == dataclasses.asdict(planar)
