"""Seeded ball catches in the simulator: a catch, controls that fail, determinism."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from catchplan.validation.targets.ball import BallTrial, run_ball, sim_params
from catchplan.validation.estimator import FreeFallEstimator
from catchplan.validation.targets.ball_control import RunUp


@pytest.fixture(scope="module")
def catch6(p_module):
    return run_ball(p_module, BallTrial(D=0.06, seed=0))


@pytest.fixture(scope="module")
def p_module():
    from catchplan.params import load

    return load()


def test_predicted_q1d_catches_at_6_cm_with_rendered_vision(catch6):
    r = catch6
    assert r.caught, r.reason
    assert set(r.contact_fingers) == {"L", "R"}
    # the knock happened where it was planned, and sent the ball where it was predicted
    assert abs(math.degrees(r.q1_contact - r.q1d)) < 1.5
    assert abs(math.degrees(r.alpha_meas - r.alpha_pred)) < 4.0
    assert abs(r.D_meas - 0.06) < 0.002  # the controller's D came from the images
    assert r.vision_frames > 40


def test_same_seed_same_record(p_module, catch6):
    again = run_ball(p_module, BallTrial(D=0.06, seed=0)).to_json()
    assert again == catch6.to_json()


def test_other_seed_other_noise(p_module, catch6):
    other = run_ball(p_module, BallTrial(D=0.06, seed=1)).to_json()
    assert other["D_meas_cm"] != catch6.to_json()["D_meas_cm"]


@pytest.mark.parametrize("offset_deg", [-20.0, 20.0])
def test_q1d_off_by_20_deg_does_not_catch(p_module, catch6, offset_deg):
    r = run_ball(p_module, BallTrial(D=0.06, seed=0, vision="ideal",
                                     q1d_override=catch6.q1d + math.radians(offset_deg)))
    assert not r.caught


def test_passive_catch_fails_where_the_ball_falls_beside_the_hand(p_module):
    r = run_ball(p_module, BallTrial(D=0.08, seed=0, vision="ideal", knock=False))
    assert not r.caught
    assert not math.isfinite(r.t_knock)


def test_simulator_params_carry_the_fingertip_and_its_mass(p_module):
    q = sim_params(p_module, 0.06)
    assert q.finger.tip_radius == p_module.hand.link_radius
    assert 0.1 < q.finger.effective_mass < 1.0
    assert q.sources["finger.effective_mass"].kind == "derived"


def test_free_fall_estimator_recovers_a_thrown_point():
    est = FreeFallEstimator(window=20)
    p0, v0 = (0.01, -0.02, 0.4), (0.1, 0.0, -4.0)
    for k in range(20):
        t = k * 1e-3
        est.add(t, [p0[0] + v0[0] * t, p0[1], p0[2] + v0[2] * t - 0.5 * 9.80665 * t * t])
    e = est.estimate()
    pos, vel = e.at(0.0)
    assert pos == pytest.approx(p0, abs=1e-9)
    assert vel == pytest.approx(v0, abs=1e-7)
    t = e.time_at_height(0.3)
    assert e.at(t)[0][2] == pytest.approx(0.3, abs=1e-9)



def test_the_estimate_is_fitted_again_only_when_a_sample_arrives():
    """Between samples (the hand closing, the hold test) the estimate is the last fit,
    the same numbers a fresh fit of the same window gives; a new sample refits."""
    est = FreeFallEstimator(window=10)
    for k in range(12):
        est.add(k * 1e-3, [0.0, 0.0, 0.4 - 4.0 * k * 1e-3])
    first = est.estimate()
    assert est.estimate() is first
    fresh = est._fit()
    assert (fresh.position == first.position).all() and (fresh.velocity == first.velocity).all()
    est.add(12e-3, [0.001, 0.0, 0.35])  # off the line: the fit must move
    second = est.estimate()
    assert second is not first and second.t0 == 12e-3
    assert not (second.position == first.position).all()

def test_runup_reaches_q1d_at_speed_at_the_hit():
    ru = RunUp(q1d=-1.0, t_hit=0.2, speed=31.4, accel=1000.0, coast=0.01)
    q, v = ru.at(0.2)
    assert q == pytest.approx(-1.0) and v == pytest.approx(31.4)
    assert ru.at(ru.t_start - 0.01) == (pytest.approx(ru.q_ready), 0.0)
    # continuous where acceleration ends
    t = ru.t_start + ru.t_acc
    assert ru.at(t - 1e-9)[0] == pytest.approx(ru.at(t + 1e-9)[0], abs=1e-6)


def test_validate_json_is_clean_on_stdout(tmp_path):
    """pybullet's banner and warnings must not reach stdout."""
    exe = Path(sys.executable).with_name("catchplan")
    r = subprocess.run([str(exe), "validate", "--D", "6", "--vision", "ideal", "--format", "json"],
                       capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["model"] == "routh" and "params" in doc
    assert doc["summary"]["trials"] == 1
    rec = doc["records"][0]
    for key in ("seed", "caught", "q1d_deg", "q1_contact_deg", "alpha_pred_deg", "alpha_meas_deg"):
        assert key in rec
    assert "pybullet" not in r.stderr  # the build banner is silenced too


def test_plan_offset_keeps_the_timing_of_the_predicted_knock(p_module):
    from catchplan.validation.targets.ball_control import Plan

    q = p_module.replace({"finger.tip_radius": 0.005})
    base = Plan(q, 0.0, "coulomb", 0.06)
    off = Plan(q, 0.0, "coulomb", 0.06, q1d_offset=math.radians(-20))
    (q0, z0), (q1, z1) = base.lookup(0.06), off.lookup(0.06)
    assert q1 - q0 == pytest.approx(math.radians(-20))
    assert z1 == z0


def test_the_two_finger_catch_is_planar(p_module):
    """A measured limit of the ball catch, not a wish: dropped a quarter of a millimetre
    (sigma) off the catch plane, the ball that the same seed catches in the plane is
    squeezed out sideways by the two closing fingers (figures/ball-lateral.jsonl: 6 of
    160 caught at sigma 0.25-1 mm, 40 of 40 at 0). A catch made robust to it changes this
    test into the fix's own."""
    base = run_ball(p_module, BallTrial(D=0.06, alpha_d=math.radians(-5), seed=3, vision="ideal"))
    assert base.caught, base.reason
    off = run_ball(p_module.replace({"drop.lateral": 2.5e-4}),
                   BallTrial(D=0.06, alpha_d=math.radians(-5), seed=3, vision="ideal"))
    assert not off.caught
    assert abs(off.ball_final[1]) > p_module.ball.radius  # it left across the plane


@pytest.mark.parametrize("alpha_deg,until_acted,ended", [
    (-10.0, False, "hold test decided"),  # the strategy's alpha_d at 4 cm: caught, held
    (10.0, False, "not at rest"),  # knocked too high: the resting window judges it
    (-10.0, True, "acted"),  # a referee run: over once the knock is measured
])
def test_a_record_says_when_and_why_its_trial_ended(p_module, alpha_deg, until_acted, ended):
    """Each record keeps why its trial ended and when; a caught ball runs the hold test to
    its end, a lost one ends with the resting window, a referee run right after the knock."""
    from catchplan.validation import episode

    r = run_ball(p_module, BallTrial(D=0.04, alpha_d=math.radians(alpha_deg), seed=0,
                                     vision="ideal"), until_acted=until_acted)
    assert r.ended == ended and r.to_json()["ended"] == ended
    knock = r.to_json()["alpha_meas_deg"]
    assert knock is not None
    if ended == episode.HOLD_DECIDED:
        assert r.caught and r.ended_s > 1.0
    elif ended == episode.NOT_AT_REST:
        assert not r.caught and 0.3 < r.ended_s < 1.0
    else:
        assert r.ended_s < 0.3  # the knock is at about 0.1 s
