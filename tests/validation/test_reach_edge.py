"""The knock at the reach edge: where the wanted alpha_d is out of the finger's reach at the
measured D, R knocks at the limit of its root joint's range, toward the reachable direction
nearest alpha_d (:func:`ball_control.reach_edge`), and ``--no-reach-edge`` is the control
that does not knock there. The edge's direction is checked against the inverse's own
reachable range (eq 13's branches), and in a scripted trial against the engine."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from catchplan import ball as ball_model
from catchplan.validation.targets import ball as B
from catchplan.validation.targets import ball_control as C

ALPHA = math.radians(-5.0)


def test_the_edge_knock_is_the_low_end_of_the_reachable_directions(p):
    """Beyond the reach of alpha_d = -5 deg, the edge is the root joint's lower limit, and
    its U_alpha is where the inverse's reachable range begins at that D."""
    ps = B.sim_params(p, 0.08, ALPHA)
    Ds = np.array([0.083, 0.085])
    q, z = C.reach_edge(ps, ALPHA, "routh", Ds)
    np.testing.assert_array_equal(q, ps.finger.q1_min)
    for D, z_hit in zip(Ds, z):
        assert not ball_model.q1d(ALPHA, D, ps, "routh").reachable
        low = min(lo for lo, _ in ball_model.alpha_ranges(D, ps, "routh"))
        k = ball_model.knock(ps.finger.q1_min, D, ps, "routh")
        assert float(k.alpha) == pytest.approx(low, abs=math.radians(0.05))
        assert float(k.alpha) > ALPHA  # the nearest reachable direction lies above it
        assert z_hit == pytest.approx(float(k.ball_y))


def test_the_plan_adds_the_edge_where_alpha_d_is_out_of_reach_and_keeps_the_rest(p):
    ps = B.sim_params(p, 0.08, ALPHA)
    edge = C.Plan(ps, ALPHA, "routh", 0.08)
    none = C.Plan(ps, ALPHA, "routh", 0.08, edge=False)
    # where alpha_d is reachable the two plans are one, to the bit
    np.testing.assert_array_equal(edge.D[~edge.at_edge], none.D)
    np.testing.assert_array_equal(edge.q1d[~edge.at_edge], none.q1d)
    np.testing.assert_array_equal(edge.q1d_reached, none.q1d)
    beyond = float(none.D[-1]) + 0.003
    assert none.lookup(beyond) is None and not none.reaches(beyond)
    q1d, _ = edge.lookup(beyond)
    assert q1d == ps.finger.q1_min and edge.edge_at(beyond) and not edge.reaches(beyond)
    inside = float(none.D[0]) + 0.005
    assert edge.lookup(inside) == none.lookup(inside) and not edge.edge_at(inside)
    # the waiting posture does not move: R waits where it did
    assert (C.BallController(ps, edge).initial_q1() == C.BallController(ps, none).initial_q1())


def test_a_nominal_request_out_of_reach_is_still_refused(p):
    """The edge serves a ball that lands beyond the reach, not a trial that asks for it."""
    trial = B.BallTrial(D=0.083, alpha_d=ALPHA, vision="ideal")
    with pytest.raises(ball_model.Unreachable):
        B.run_ball(p, trial)


def _seed_landing_at(D_cell: float, scatter: float, lo: float, hi: float) -> int:
    """The first seed whose drawn drop offset (as :class:`B.BallEpisode` draws it) lies in
    [lo, hi] [m]."""
    for seed in range(1000):
        D = D_cell + np.random.default_rng(seed).normal(0.0, scatter)
        if lo <= D <= hi:
            return seed
    raise AssertionError("no seed")


def test_a_ball_beyond_the_reach_is_knocked_at_the_edge_and_without_it_is_not(p):
    """A scripted trial: the 2 cm pads, the ball 3 mm beyond where alpha_d = -5 deg can be
    reached. With the edge, R meets it at its lowest root angle, sends it up toward L (above
    alpha_d, as the edge's direction lies), and the hand catches it; the control does not
    knock, and the ball falls past."""
    q = p.replace({"hand.pad_width": 0.02, "drop.scatter": 0.003})
    seed = _seed_landing_at(0.08, 0.003, 0.0825, 0.0835)
    trial = B.BallTrial(D=0.08, alpha_d=ALPHA, vision="ideal", seed=seed)
    rec = B.run_ball(q, trial)
    assert rec.at_reach_edge and rec.q1d == q.finger.q1_min
    assert abs(rec.q1_contact - q.finger.q1_min) < math.radians(1.0)
    ps = B.sim_params(q, 0.08, ALPHA)
    edge = float(ball_model.knock(q.finger.q1_min, rec.D_true, ps, "routh").alpha)
    assert ALPHA < edge < rec.alpha_knock < edge + math.radians(6.0)
    assert rec.caught
    control = B.run_ball(q, dataclasses.replace(trial, reach_edge=False))
    assert not control.at_reach_edge and control.reason == "no knock"
    assert not control.caught
