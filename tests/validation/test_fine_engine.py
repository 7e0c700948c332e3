"""``pybullet-fine``: Bullet with its knock converged (256 steps a tick, contact position
correction off). At the default 16 steps Bullet finds a 5 m/s knock up to 0.3 mm deep and
its multibody solver adds a separating speed ERP * depth / step to the restitution's; the
knock then depends on the step. These tests hold the variant to what it is for: a knock
that no longer moves with the step, and a physics model that it agrees with.
"""

from __future__ import annotations

import pytest

pytest.importorskip("pybullet")

from catchplan import params  # noqa: E402
from catchplan.validation import referee  # noqa: E402
from catchplan.validation.engines.bullet_world import FINE_SUBSTEPS, BulletWorld  # noqa: E402
from catchplan.validation.engines import ENGINES  # noqa: E402

#: D = 3 cm, alpha_d = 0: a knock the ball-knock catches found about 0.06 mm deep at 16 steps.
CASE = (0.03, {"alpha": 0.0})


def _knock(engine: str, substeps: int | None = None) -> dict:
    D, controls = CASE
    return referee.run_case(params.load(), "ball", D, engine, "routh", controls, substeps)


def test_the_fine_engine_is_bullet_at_its_own_step():
    world = ENGINES.get("pybullet-fine").open(params.load())
    try:
        assert isinstance(world, BulletWorld)
        assert world.substeps == FINE_SUBSTEPS
        assert world.engine == "pybullet-fine"
    finally:
        world.close()


def test_its_knock_no_longer_moves_with_the_step():
    """Doubling the fine engine's steps moves U_alpha by far less than the default
    engine's own step (16 -> 256 with its position correction on) does: the control."""
    fine = _knock("pybullet-fine")["alpha_meas_deg"]
    finer = _knock("pybullet-fine", 2 * FINE_SUBSTEPS)["alpha_meas_deg"]
    coarse = _knock("pybullet")["alpha_meas_deg"]
    refined = _knock("pybullet", FINE_SUBSTEPS)["alpha_meas_deg"]
    assert abs(finer - fine) < 0.15
    assert abs(refined - coarse) > 4 * abs(finer - fine)


def test_routh_at_the_finger_matches_the_converged_knock():
    row = _knock("pybullet-fine")
    assert abs(row["error_finger"]["routh"]) < 0.5
    assert abs(row["error"]["paper"]) > 5.0  # the printed eq 7 is far off: the test can fail


def test_a_logged_trial_runs_again_in_the_fine_engine():
    """``validate --replay LOG --line N --engine pybullet-fine``: the same trial (seed,
    cell, set-up) in the converged Bullet, said to be another engine's record. Trial 3 of
    the cell D = 2 cm, alpha_d = +10 deg of ball-knock is one of the seven knocks `routh`
    missed by more than 1 deg at 16 steps (a log's lines are in the order its pool
    finished them, so the trial is found by its cell)."""
    import json
    from pathlib import Path

    from click.testing import CliRunner

    from catchplan.cli import cli
    from catchplan.validation import sweep

    log = Path(__file__).resolve().parents[2] / "figures" / "ball-knock.jsonl"
    lines = sweep.read_log(log)[0]
    n = next(i + 1 for i, ln in enumerate(lines)
             if ln["cell"] == {"D_cm": 2.0, "alpha_d": 10.0} and ln["trial"] == 3)
    want = lines[n - 1]["record"]
    r = CliRunner().invoke(cli, ["validate", "--replay", str(log), "--line", str(n),
                                 "--engine", "pybullet-fine", "--format", "json"],
                           catch_exceptions=False)
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["engine"] == "pybullet-fine" and not doc["same_record"]
    assert "run again in pybullet-fine (the log's: pybullet" in r.stderr
    got = doc["record"]
    was = abs(want["alpha_meas_deg"] - want["alpha_at_finger_deg"]["routh"])
    now = abs(got["alpha_meas_deg"] - got["alpha_at_finger_deg"]["routh"])
    assert was > 1.0 and now < 0.5


def test_the_knocks_direction_is_read_with_the_flights_gravity_taken_out(monkeypatch):
    """``alpha_knock_deg`` against a probe of the ball's velocity at the end of the one
    sub-step that carries the knock's impulse; the raw reading (``alpha_meas_deg``, a tick
    or two later) is the control, lower by the gravity of that flight. And against the
    probe ``routh`` at the finger is within 0.1 deg: the converged knock is the model's."""
    import math

    import numpy as np

    seen: dict = {}
    touching, step = BulletWorld.touching, BulletWorld.physics_step

    def watch(self, body):
        seen.setdefault("body", body)
        return touching(self, body)

    def probe(self):
        body = seen.get("body")
        if body is None or "alpha" in seen:
            return step(self)
        v0 = np.array(self.pb.getBaseVelocity(body, physicsClientId=self.client)[0])
        step(self)
        v1 = np.array(self.pb.getBaseVelocity(body, physicsClientId=self.client)[0])
        if np.linalg.norm(v1 - v0) > 0.5:  # the knock's impulse, not a sub-step's gravity
            seen["alpha"] = math.degrees(math.atan2(v1[2], v1[0]))

    monkeypatch.setattr(BulletWorld, "touching", watch)
    monkeypatch.setattr(BulletWorld, "physics_step", probe)
    row = _knock("pybullet-fine")
    probed = seen["alpha"]
    assert abs(row["alpha_knock_deg"] - probed) < 0.005
    assert row["alpha_meas_deg"] < probed - 0.05
    routh = row["alpha_at_finger_deg"]["routh"]
    assert abs(probed - routh) < 0.1
