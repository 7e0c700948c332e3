"""No joint put at rest is left free: ``World.reset_joints`` servoes every joint it puts
anywhere, until a command moves it on.

A bug, measured and fixed: the ball's striker R never named its base joint after the
reset, so R_base swung free in every knock-strategy ball trial. A ball resting between the
fingers is unstable out of the catch plane about that joint and fell out when the hand
turned (docs/engines.md, "Catches in both engines"; ``experiments/free_base.py``). The
controls here put the bug back (:func:`_free_base`) and must show it.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from catchplan.params import load
from catchplan.validation import sweep
from catchplan.validation.engines.bullet_world import BulletWorld
from catchplan.validation.engines.world import World

from ._experiments import experiment

FIGURES = Path(__file__).resolve().parents[2] / "figures"
POSTURE = {"R_base": 0.0, "R_root": -0.6, "R_tip": math.pi / 2, "L_base": 0.0,
           "L_root": -0.6, "L_tip": math.pi / 2, "M_root": math.radians(-60.0), "M_tip": 0.0}


def _free_base(monkeypatch) -> None:
    """The bug put back: ``World.reset_joints`` as it was before the fix
    (``experiments/free_base.py``'s ``free``, which replays the logs made before it)."""
    probe = experiment("free_base")
    monkeypatch.setattr(World, "reset_joints", probe.reset_before_the_fix)


def _turned_base_after(world, ticks: int) -> float:
    """R_base [deg] ``ticks`` ms after it is turned 1 deg off the posture."""
    world.set_joint("R_base", math.radians(1.0))
    for _ in range(ticks):
        world.step()
    return math.degrees(float(world.joint_state(["R_base"])[0][0]))


def test_every_joint_put_at_rest_has_a_servo_reference_there():
    with BulletWorld(load()) as w:
        w.reset_joints(POSTURE)
        assert {n: w._ref.get(n) for n in POSTURE} == {n: ("goto", v, v, 0.0)
                                                       for n, v in POSTURE.items()}


def test_a_joint_put_at_rest_and_turned_off_it_is_turned_back(monkeypatch):
    with BulletWorld(load()) as w:
        w.reset_joints(POSTURE)
        servoed = _turned_base_after(w, 100)
    _free_base(monkeypatch)
    with BulletWorld(load()) as w:
        w.reset_joints(POSTURE)
        free = _turned_base_after(w, 100)
    assert abs(servoed) < 0.01  # a 60 Hz servo settles it well inside 100 ms
    assert abs(free - 1.0) < 0.01  # the control: nothing turns a free joint back


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_rested_ball_is_held_upside_down_only_with_its_base_servoed(engine, monkeypatch):
    """The committed log's first trial, a ball that rests in both engines: held on its side
    and upside down, as logged. The control, R_base free (the bug): dropped on its side in
    MuJoCo (its ball rests 0.15 mm off the plane), held on its side but dropped upside
    down in pybullet (on the plane to the bit, the turn has barely started when the side
    window closes)."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    line = sweep.read_log(FIGURES / f"engines-ball-strategy-{engine}.jsonl")[0][0]
    servoed = sweep.replay(line)
    assert servoed["rests"] and servoed["caught"] and servoed["held_inverted"]
    assert {k: servoed[k] for k in ("caught", "held_inverted", "ball_final_m")} == {
        k: line["record"][k] for k in ("caught", "held_inverted", "ball_final_m")}
    _free_base(monkeypatch)
    free = sweep.replay(line)
    assert free["rests"] and not free["held_inverted"]
    assert free["caught"] == (engine == "pybullet")
