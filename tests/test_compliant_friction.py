"""``compliant``'s friction time constant (``friction_time``): exact stick at 0, MuJoCo's
soft friction constraint above it (catchplan/ball/compliant.py; docs/engines.md)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from catchplan import ball
from catchplan.ball import compliant
from catchplan.params import load

ROOT = Path(__file__).resolve().parents[1]


def test_the_relaxation_per_step():
    """A step of half the time constant applies 1 - 1/e of the stopping impulse; a time
    constant of 0 is the exact stick (None: the code path without it)."""
    assert compliant._relaxation(0.0, 1e-5) is None
    assert compliant._relaxation(np.zeros(3), 1e-5) is None
    got = compliant._relaxation(np.array([2e-5, 0.0]), 1e-5)
    assert got[0] == pytest.approx(1.0 - math.exp(-1.0), rel=1e-12)
    assert got[1] == 1.0


def test_a_vanishing_time_constant_is_the_exact_stick():
    """friction_time -> 0 gives the exact stick's knock, and a positive one moves it (the
    control: 1 ms moves U_alpha by more than a tenth of a degree at a sticking knock)."""
    p = load()
    q1, D = math.radians(-45.0), 0.04
    exact = ball.knock(q1, D, p, "compliant")
    tiny = ball.knock(q1, D, p, "compliant", friction_time=1e-12)
    soft = ball.knock(q1, D, p, "compliant", friction_time=1e-3)
    assert float(tiny.alpha) == float(exact.alpha)
    assert abs(math.degrees(float(soft.alpha - exact.alpha))) > 0.1


def test_impact_models_ignore_it():
    p = load()
    q1, D = math.radians(-45.0), 0.04
    assert float(ball.knock(q1, D, p, "routh", friction_time=1e-3).alpha) == \
        float(ball.knock(q1, D, p, "routh").alpha)


@pytest.mark.parametrize("doc", ["referee-ball-engines.json", "referee-ball-engines-short.json"])
def test_with_mujocos_friction_time_compliant_follows_mujocos_knock(doc):
    """The committed MuJoCo knocks (friction's time constant the contact's, its default):
    with friction_time = contact.duration compliant lies within 1.3 deg of every one, where
    the exact stick leaves some 2.7 deg off; the controls, pybullet and Drake, whose friction
    sticks at once, move away from it."""
    d = json.loads((ROOT / "figures" / doc).read_text())
    p = load().replace({"contact.duration": d["params"]["contact.duration"]})

    def errors(engine, tf):
        rs = [r for r in d["records"] if r["engine"] == engine and r.get("q1_contact_deg") is not None]
        k = ball.knock(np.radians([r["q1_contact_deg"] for r in rs]),
                       np.array([r["D_cm"] for r in rs]) / 100, p, "compliant",
                       speed=np.array([r["speed_contact_rad_s"] for r in rs]), friction_time=tf)
        return np.abs(np.array([r["alpha_meas_deg"] for r in rs]) - np.degrees(k.alpha))

    T = p.contact.duration
    soft, hard = errors("mujoco", T), errors("mujoco", 0.0)
    assert soft.max() < 1.3 and hard.max() > 2.5
    for engine in ("pybullet", "drake"):
        assert errors(engine, T).mean() > errors(engine, 0.0).mean()
