"""The knock at the finger as it was: the tip joint's angle and speed at the contact.

The design's knock (eq 11) has the tip joint at 90 deg and at rest; the simulated servo
holds it there to a fraction of a degree while the root swings it at 31 rad/s. The models
that take the tip's state (:func:`catchplan.ball.tip_state_models`) are checked here
against independent values: the posture differentiated numerically, a frictionless knock
on a rigid finger worked by hand, and pybullet's own Jacobian and mass matrix; and the
engines' record of the finger at the touching sub-step against the same angle found
another way.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from catchplan import ball, finger
from catchplan._generated import ball as gball
from catchplan._generated import ball_tip as gtip
from catchplan.errors import CatchplanError
from catchplan.params import load
from catchplan.validation.targets import ball as vball
from catchplan.validation import hand as H
from catchplan.validation.engines.bullet_world import BulletWorld

TIP = gtip.ARGS["tip_geometry"]


@pytest.fixture(scope="module")
def p():
    base = load()
    return base.replace({"finger.tip_radius": base.hand.link_radius})


def _geometry(p, q1, q2, D, w1, w2):
    a = ball.model_args(p)
    a.update(q1=q1, q2=q2, D=D, speed=w1, q2_rate=w2)
    with np.errstate(invalid="ignore"):  # out of reach: NaN
        return dict(zip(gtip.OUTPUTS["tip_geometry"], gtip.tip_geometry(*(a[n] for n in TIP))))


def test_the_tip_geometry_at_90_deg_at_rest_is_the_designs(p):
    a = ball.model_args(p)
    q1 = np.linspace(-1.2, 0.1, 9)
    for D in (0.02, 0.05, 0.08):
        with np.errstate(invalid="ignore"):
            want = dict(zip(gball.OUTPUTS["knock_paper"],
                            gball.knock_paper(q1, D, *list(a.values())[:12])))
        got = _geometry(p, q1, math.pi / 2, D, a["speed"], 0.0)
        for k in ("tip_x", "tip_y", "ball_y", "radicand", "theta", "v_x", "v_y", "v_n", "u_n"):
            np.testing.assert_allclose(got[k], want[k], rtol=0, atol=1e-12, err_msg=k)


def test_the_tip_velocity_is_its_posture_differentiated(p):
    """Both joints turning: the tip point's velocity is the time derivative of its
    position, by central differences (an independent route to the same number)."""
    q1, q2, w1, w2, h = -0.7, 1.45, 31.0, 3.0, 1e-7
    g = _geometry(p, q1, q2, 0.05, w1, w2)
    ahead = _geometry(p, q1 + w1 * h, q2 + w2 * h, 0.05, w1, w2)
    behind = _geometry(p, q1 - w1 * h, q2 - w2 * h, 0.05, w1, w2)
    for k, v in (("tip_x", "v_x"), ("tip_y", "v_y")):
        assert float(g[v]) == pytest.approx(float(ahead[k] - behind[k]) / (2 * h), rel=1e-7)


def test_the_material_contact_point_turns_with_both_joints(p):
    """The tip link turns clockwise at q1' + q2': its material point at r n from the tip
    point slides along x_C at v_t + (q1' + q2') r."""
    r = p.finger.tip_radius
    for q2, w2 in ((1.45, 3.0), (1.7, -5.0)):
        g = _geometry(p, -0.7, q2, 0.05, 31.0, w2)
        th = float(g["theta"])
        v_t = float(g["v_x"]) * math.cos(th) - float(g["v_y"]) * math.sin(th)
        assert float(g["v_t"]) == pytest.approx(v_t, abs=1e-12)
        assert float(g["v_ct"]) == pytest.approx(v_t + (31.0 + w2) * r, abs=1e-12)


def test_a_frictionless_knock_on_a_rigid_bent_finger_is_newtons(p):
    """mu = 0, the chain 1e9 times heavier: the ball keeps its tangential velocity and
    leaves along the normal at v_n + e (v_n - u_n) -- worked here by hand from the
    posture, for a tip bent 8 deg and turning."""
    heavy = {k: getattr(p.hand, k) * 1e9 for k in (
        "housing_mass", "housing_inertia", "root_link_mass", "tip_link_mass", "rotor_inertia")}
    q = p.replace({"contact.mu": 0.0})
    b, l1, l2 = p.finger.base, p.finger.l1, p.finger.l2
    R, r, V, e = p.ball.radius, p.finger.tip_radius, p.drop.speed, p.contact.e
    q1, q2, w1, w2, D = -0.75, math.radians(82.0), 31.0, 4.0, 0.05
    tx = -b + l1 * math.sin(q1) + l2 * math.sin(q1 + q2)
    ty = l1 * math.cos(q1) + l2 * math.cos(q1 + q2)
    by = ty + math.sqrt((R + r) ** 2 - (-D - tx) ** 2)
    th = math.atan2(-D - tx, by - ty)
    vx = l1 * math.cos(q1) * w1 + l2 * math.cos(q1 + q2) * (w1 + w2)
    vy = -l1 * math.sin(q1) * w1 - l2 * math.sin(q1 + q2) * (w1 + w2)
    v_n = vx * math.sin(th) + vy * math.cos(th)
    u_t, u_n = V * math.sin(th), -V * math.cos(th)
    want = -th + math.atan2(v_n + e * (v_n - u_n), u_t)
    for model in ("routh", "stronge"):
        got = ball.knock(q1, D, q, model, tip=(q2, w2), speed=w1, **heavy)
        assert bool(got.valid)
        assert float(got.alpha) == pytest.approx(want, abs=1e-7), model


def test_the_contact_mobility_at_a_bent_tip_is_the_simulators(p):
    r = p.finger.tip_radius
    with BulletWorld(p) as w:
        for q1, q2, th in ((-0.4, 1.5, 0.9), (-0.8, 1.65, 1.2), (-1.1, 1.35, 0.6)):
            q = {n: 0.0 for n in H.JOINTS}
            q.update({"R_root": q1, "R_tip": q2})
            w.reset_joints(q)
            qs = [q[n] for n in H.JOINTS]
            link = w.link["R_link2"]
            ls = w.pb.getLinkState(w.hand, link, computeForwardKinematics=True,
                                   physicsClientId=w.client)
            Rl = np.array(w.pb.getMatrixFromQuaternion(ls[5])).reshape(3, 3)
            n = np.array([math.sin(th), 0.0, math.cos(th)])
            local = np.array([0.0, 0.0, w.spec.l2]) + Rl.T @ (r * n)
            zeros = [0.0] * len(qs)
            lin, _ = w.pb.calculateJacobian(w.hand, link, local.tolist(), qs, zeros, zeros,
                                            physicsClientId=w.client)
            J = np.array(lin)
            W = J @ np.linalg.solve(w.mass_matrix(qs), J.T)
            t = np.array([math.cos(th), 0.0, -math.sin(th)])
            want = (t @ W @ t, t @ W @ n, n @ W @ n)
            got = finger.knock_mobility(q1, th, r, p.finger.l1, p.finger.l2,
                                        *finger.hand_args(p).values(), q2=q2)
            assert [float(g) for g in got] == pytest.approx(want, rel=1e-7, abs=1e-12)


@pytest.mark.parametrize("model", ["routh", "stronge", "compliant"])
def test_a_tip_state_model_at_90_deg_at_rest_is_its_own_knock(p, model):
    assert model in ball.tip_state_models()
    q1 = np.linspace(-1.0, 0.0, 6)
    for D in (0.03, 0.07):
        want = ball.knock(q1, D, p, model)
        got = ball.knock(q1, D, p, model, tip=(math.pi / 2, 0.0))
        np.testing.assert_allclose(got.alpha, want.alpha, rtol=0, atol=1e-12)
        np.testing.assert_allclose(got.impulse_n, want.impulse_n, rtol=1e-12, atol=0)
        np.testing.assert_array_equal(got.valid, want.valid)


@pytest.mark.parametrize("model", ["coulomb", "paper"])
def test_a_model_derived_at_90_deg_refuses_a_tip_state(p, model):
    assert model not in ball.tip_state_models()
    with pytest.raises(CatchplanError, match="takes no tip state"):
        ball.knock(-0.5, 0.05, p, model, tip=(1.5, 0.0))


def test_a_knock_the_tip_state_explains():
    """A committed knock (figures/ball-knock.jsonl, D = 7 cm, alpha_d = -20 deg) where the
    tip joint was 0.45 deg short of 90 and turning at 2.2 rad/s: ``routh`` at the contact
    the design sees misses the simulator by 2.2 deg, at the finger as it was it is within
    1 deg. The finger recorded at the touching sub-step is the root angle the record
    extrapolates from the tick's start, to 0.05 deg."""
    p = load()
    trial = vball.BallTrial(D=0.07, alpha_d=math.radians(-20.0), seed=1867142652, model="routh")
    rec = json.loads(json.dumps(vball.run_ball(p, trial).to_json()))
    f = rec["finger_at_contact"]
    assert f["q1_deg"] == pytest.approx(rec["q1_contact_deg"], abs=0.05)
    assert f["q2_deg"] == pytest.approx(rec["q2_contact_deg"], abs=0.05)
    assert abs(f["q2_deg"] - 90.0) > 0.3
    at_contact = rec["alpha_meas_deg"] - rec["alpha_at_contact_deg"]["routh"]
    at_finger = rec["alpha_meas_deg"] - rec["alpha_at_finger_deg"]["routh"]
    assert abs(at_contact) > 2.0 and abs(at_finger) < 1.0
    assert set(rec["alpha_at_finger_deg"]) == set(ball.tip_state_models())


def test_both_engines_record_the_finger_at_the_knock():
    pytest.importorskip("mujoco")
    from catchplan.validation import referee

    p = load()
    for engine in ("pybullet", "mujoco"):
        row = referee.run_case(p, "ball", 0.04, engine, "routh", {"alpha": -20.0})
        f = row["finger_at_contact"]
        assert f["q1_deg"] == pytest.approx(row["q1_contact_deg"], abs=0.05), engine
        assert f["q1_rate_rad_s"] == pytest.approx(row["speed_contact_rad_s"], rel=0.02)
        assert set(row["error_finger"]) == set(ball.tip_state_models())
