"""A known bug, measured: the ball's striker R has no servo on its base joint.

The ready posture puts R_base at 0 and no command names it again, so it swings free in
every knock-strategy ball trial. A ball resting between the fingers is unstable out of the
catch plane about that joint and falls out when the hand turns (docs/engines.md, "Catches
in both engines"). The fix, ``World.reset_joints`` servoing every joint it puts at rest,
changes every ball log under figures/ and lands with them regenerated; these tests then
turn round (the xfail below is strict: the fix makes it fail until it is removed).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from catchplan.params import load
from catchplan.validation import sweep
from catchplan.validation.bullet_world import BulletWorld
from catchplan.validation.world import World

FIGURES = Path(__file__).resolve().parents[2] / "figures"
POSTURE = {"R_base": 0.0, "R_root": -0.6, "R_tip": math.pi / 2, "L_base": 0.0,
           "L_root": -0.6, "L_tip": math.pi / 2, "M_root": math.radians(-60.0), "M_tip": 0.0}


def _servoed_base(monkeypatch) -> None:
    """What the fix does for R_base: a servo reference at the posture from the reset on
    (``docs/probes/free_base.py``'s ``servoed``)."""
    reset = World.reset_joints

    def reset_joints(self, q):
        reset(self, q)
        if "R_base" in q:
            self._ref["R_base"] = ("goto", float(q["R_base"]), float(q["R_base"]), self.t)

    monkeypatch.setattr(World, "reset_joints", reset_joints)


def _turned_base_after(world, ticks: int) -> float:
    """R_base [deg] ``ticks`` ms after it is turned 1 deg off the posture."""
    world._set_joint("R_base", math.radians(1.0))
    for _ in range(ticks):
        world.step()
    return math.degrees(float(world.joint_state(["R_base"])[0][0]))


@pytest.mark.xfail(strict=True, reason="known bug: a joint put at rest has no servo until a "
                                       "command names it (fix pending the ball logs' regeneration)")
def test_every_joint_put_at_rest_has_a_servo_reference_there():
    with BulletWorld(load()) as w:
        w.reset_joints(POSTURE)
        assert {n: w._ref.get(n) for n in POSTURE} == {n: ("goto", v, v, 0.0)
                                                       for n, v in POSTURE.items()}


def test_a_joint_put_at_rest_and_turned_off_it_stays_turned(monkeypatch):
    with BulletWorld(load()) as w:
        w.reset_joints(POSTURE)
        free = _turned_base_after(w, 100)
    _servoed_base(monkeypatch)
    with BulletWorld(load()) as w:
        w.reset_joints(POSTURE)
        servoed = _turned_base_after(w, 100)
    assert abs(free - 1.0) < 0.01  # nothing turns a free joint back
    assert abs(servoed) < 0.01  # the control: a 60 Hz servo settles it well inside 100 ms


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_rested_ball_falls_out_about_the_free_base_joint(engine, monkeypatch):
    """The committed log's first trial, a ball that rests in both engines. As committed
    (R_base free): dropped on its side in MuJoCo (its ball rests 0.15 mm off the plane),
    held on its side but dropped upside down in pybullet (on the plane to the bit, the turn
    has barely started when the side window closes). With R_base servoed: held on its side
    and upside down in both."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    line = sweep.read_log(FIGURES / f"engines-ball-strategy-{engine}.jsonl")[0][0]
    free = sweep.replay(line)
    assert free["rests"] and not free["held_inverted"]
    assert free["caught"] == (engine == "pybullet")
    _servoed_base(monkeypatch)
    servoed = sweep.replay(line)
    assert servoed["rests"] and servoed["caught"] and servoed["held_inverted"]
