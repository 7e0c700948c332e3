"""The ``compliant`` cylinder strike (contacts of finite duration, the strikers' chains and
servos) against independent limits: the rigid restitution through the same mobility, its
own integration step, and what the servo and friction do."""

import math

import numpy as np
import pytest

from catchplan.cylinder import CYLINDER_MODELS, compliant
from catchplan.cylinder.contact import contact_solve
from catchplan.cylinder.strike import striker_mobility
from catchplan.params import load
from catchplan.validation.targets.cylinder_control import sim_params

V1, V2 = np.array([0.0, 1.5, 0.0]), np.array([0.0, -1.5, 0.0])
FALL = (0.0, 0.0, -2.0)


def _hand(theta_deg, **sets):
    return sim_params(load(), math.radians(theta_deg)).replace(sets) if sets else \
        sim_params(load(), math.radians(theta_deg))


@pytest.mark.parametrize("theta_deg", [10.0, 30.0, 50.0])
@pytest.mark.parametrize("which", [0, 1])
def test_one_frictionless_contact_without_servo_rebounds_as_the_rigid_law(theta_deg, which):
    """One contact, mu = 0, no servo torque: a linear no-pull spring-damper rebounds with e
    whatever its duration, so the normal impulse is (1 + e) u_n / (n K n) through the same
    finger mobility, the rigid chain model's answer, to the integration's O(dt): 2e-3."""
    q = _hand(theta_deg, **{"cylinder.mu": 0.0, "hand.torque_limit": 1e-12})
    th = math.radians(theta_deg)
    tips = (V1, None) if which == 0 else (None, V2)
    got = compliant.integrate(th, q, tips, FALL)
    want = contact_solve(th, q, tips, FALL, mu=0.0, finger_W=striker_mobility(th, q))
    assert got.impulse_n[which] == pytest.approx(want.impulse_n[which], rel=2e-3)
    assert got.omega == pytest.approx(want.omega, rel=2e-3)
    assert got.impulse_n[1 - which] == 0.0


def test_the_step_is_converged_to_half_a_percent():
    q, th = _hand(40.0), math.radians(40.0)
    omegas = []
    for steps in (200, 400):
        compliant.STEPS = steps
        try:
            omegas.append(compliant.integrate(th, q, (V1, V2), FALL).omega)
        finally:
            compliant.STEPS = 200
    assert omegas[0] == pytest.approx(omegas[1], rel=5e-3)


def test_the_servo_keeps_pushing_and_friction_grips_the_fall():
    """The clipped servo adds impulse over the millisecond (more omega than the free
    chain); friction adds a tangential impulse against the fall's slip."""
    th = math.radians(30.0)
    free = compliant.integrate(th, _hand(30.0, **{"hand.torque_limit": 1e-12}), (V1, V2), FALL)
    driven = compliant.integrate(th, _hand(30.0), (V1, V2), FALL)
    assert driven.impulse[0] > free.impulse[0] * 1.01
    assert driven.omega > free.omega
    smooth = compliant.integrate(th, _hand(30.0, **{"cylinder.mu": 0.0}), (V1, V2), FALL)
    assert smooth.impulse[0] == pytest.approx(smooth.impulse_n[0])  # normal only
    assert driven.impulse[0] > driven.impulse_n[0] * 1.05 and driven.v_G[2] > smooth.v_G[2]


def test_the_strike_is_symmetric_in_the_two_fingers_at_zero_fall():
    """F1 is M and F2 is L facing it; their chains differ (two joints against three), so
    their impulses differ only by what the chains do: both push, within 5 %."""
    got = compliant.integrate(math.radians(30.0), _hand(30.0), (V1, V2), (0.0, 0.0, 0.0))
    assert got.impulse[0] > 0 and got.impulse[1] > 0
    assert got.impulse[0] == pytest.approx(got.impulse[1], rel=0.05)


def test_out_of_the_strikers_reach_there_is_no_strike():
    m = CYLINDER_MODELS.get("compliant")
    assert math.isnan(m.strike(math.radians(70.0), load(), 2.0).omega)
    assert math.isnan(m.turn(math.radians(70.0), load()).speed)
