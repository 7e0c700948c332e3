"""The hold test: caught means held with the hand on its side, not resting on it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from catchplan.params import load
from catchplan.validation import judge
from catchplan.validation.targets import ball
from catchplan.validation.targets.ball_control import Command
from catchplan.validation.episode import run
from catchplan.validation.targets.ball import body as ball_body

OPEN = {"R_base": 0.0, "L_base": 0.0, "R_root": -0.6, "L_root": -0.6, "R_tip": 0.0,
        "L_tip": 0.0, "M_root": math.radians(-60.0), "M_tip": 0.0}


class PlacedBall:
    """A target of the episode loop (the :class:`~catchplan.validation.episode.Episode`
    protocol, defined here): the ball set down at ``position`` at rest, the hand held in
    ``posture``, the judgement's clock started at once."""

    def __init__(self, p, posture, position):
        self.p, self.posture, self.position = p, posture, position
        self.window = judge.Window()
        self.rest = None

    def setup(self, world):
        world.reset_joints(self.posture)
        return world.add_body(ball_body(world.p, self.position))

    def watching(self):
        return False

    def capture(self, feed, world, tick, t, state):
        pass

    def observe(self, obs):
        pass

    def command(self, world, t):
        return Command(dict(self.posture), {})

    def film_reference(self):
        return None

    def before_step(self, world):
        return None

    def after_step(self, world, t, touches, state):
        pass

    def window_end(self, world):
        return judge.SETTLE

    def judge_rest(self, world, body):
        pos = world.body_state(body)[0]
        self.rest = ball.judgement(self.p)(judge.Evidence(self.window, True, pos,
                                                          self.window.speed, True))
        return self.rest.caught

    def grasp_region(self, world):
        return ball._in_grasp(self.p)

    def record(self, world, body, feed, shots, hold):
        return self.rest, hold, world.body_state(body)[0]


def test_a_ball_lying_on_the_open_palm_rests_but_is_not_held():
    p = load()
    rest, hold, final = run(p, PlacedBall(p, OPEN, (0.0, 0.0, p.ball.radius + 1e-3)),
                            np.random.default_rng(0), "ideal")
    assert rest.caught  # the old rule: it rests in the grasp region, touching the palm
    assert hold is not None and not hold.held
    assert hold.reason in ("dropped when the hand turned on its side",
                           "held by fewer than 2 fingers on its side")
    assert final[0] > 0.02  # it rolled toward +x, where gravity turned


def test_gravity_turns_a_quarter_then_holds_then_another():
    h = judge.HoldTest(1.0, lambda x: True)
    assert h.gravity(1.0, 9.81) == pytest.approx((0.0, 0.0, -9.81))
    side = (9.81 * judge.HOLD_TOWARD[0], 9.81 * judge.HOLD_TOWARD[1], 0.0)
    assert h.gravity(1.0 + judge.HOLD_TURN, 9.81) == pytest.approx(side, abs=1e-12)
    assert h.gravity(1.0 + judge.HOLD_TURN + judge.HOLD_TIME, 9.81) == pytest.approx(side, abs=1e-12)
    end = 1.0 + 2 * (judge.HOLD_TURN + judge.HOLD_TIME)
    assert h.gravity(end, 9.81) == pytest.approx((0.0, 0.0, 9.81), abs=1e-12)
    assert h.side.end == pytest.approx(1.0 + judge.HOLD_TURN + judge.HOLD_TIME)
    assert h.inverted.end == pytest.approx(end)
