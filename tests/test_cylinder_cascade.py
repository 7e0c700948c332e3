"""The ``cascade`` cylinder model: the strikes in their order and every contact again."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from catchplan import cylinder as C
from catchplan.cylinder import CYLINDER_MODELS
from catchplan.cylinder import cascade as K
from catchplan.cylinder.contact import finger_inverse_mass, sequential_solve

#: A strike of the catches at 10 deg (cylinder-scatter, rendered vision): F2 first, F1
#: 0.4375 ms later, both contacts 4-7 deg below the axis, the cylinder falling at 4.17 m/s.
TIPS = (np.array([0.0, 0.222, 0.030]), np.array([0.0, -0.367, -0.031]))
EL = (math.radians(-4.31), math.radians(-7.11))


#: The committed records.
FIGURES = Path(__file__).resolve().parents[1] / "figures"


def _within_10(rec: dict, model: str) -> bool:
    """``model``'s omega at the strike that happened within 10 % of the measured one."""
    return abs(rec["omega_at_contact_rad_s"][model] - rec["omega_meas_rad_s"]) \
        <= 0.1 * abs(rec["omega_meas_rad_s"])


def _sim(p):
    from catchplan.validation.targets.cylinder import sim_params

    return sim_params(p, math.radians(10))


def test_closing_time_is_the_first_touch_of_the_circle():
    """Against a scan of the line: the first t where |q + w t| reaches Rr, approaching."""
    rng = np.random.default_rng(3)
    Rr = 0.03
    for _ in range(200):
        phi = rng.uniform(-0.5, 0.5)
        q = (Rr + rng.uniform(1e-6, 2e-4)) * np.array([math.cos(phi), math.sin(phi)])
        w = rng.normal(size=2) * 0.3
        got = K._closing_time(q, w, Rr)
        ts = np.linspace(0.0, 5e-3, 500001)
        d = np.hypot(q[0] + w[0] * ts, q[1] + w[1] * ts) - Rr
        hit = np.flatnonzero(d <= 0)
        if hit.size == 0:
            assert got == math.inf or got > 5e-3
        else:
            assert got == pytest.approx(ts[hit[0]], abs=2e-8)
    assert K._closing_time(np.array([Rr, 0.0]), np.array([0.1, 0.0]), Rr) == math.inf  # leaving


def test_a_planned_strike_is_coulombs_to_the_bit(p):
    """Both at once and level, as a plan strikes, no contact closes again: ``coulomb``'s
    strike, to the bit, over theta and push speeds (so the model's plans are ``coulomb``'s)."""
    co = CYLINDER_MODELS.get("coulomb")
    for q in (p, _sim(p)):
        for th in np.radians(np.arange(0.0, 71.0, 10.0)):
            for speed in (0.2, 0.8, 1.5):
                v1, v2 = np.array([0.0, speed, 0.0]), np.array([0.0, -speed, 0.0])
                want = co.strike_with(th, q, v1, v2, q.drop.speed)
                got = CYLINDER_MODELS.get("cascade").strike_with(th, q, v1, v2, q.drop.speed)
                assert got.omega == want.omega and got.impulse == want.impulse
    s, co = CYLINDER_MODELS.get("cascade"), CYLINDER_MODELS.get("coulomb")
    assert s.turn(math.radians(30), p) == co.turn(math.radians(30), p)


def test_with_no_window_it_is_the_two_impacts_in_order(p):
    """Counting no contact after the later first touch leaves ``staggered``'s two impacts
    (:func:`sequential_solve`): the first striker cannot close again before the other's
    impact, nothing having changed the cylinder's motion."""
    q = _sim(p)
    inv = C.finger_inverse_mass(q)
    th = math.radians(10)
    for stagger in (-4.375e-4, -1.25e-4, 2.5e-4):
        got = K.cascade_solve(th, q, TIPS, stagger, 4.17, EL, window=0.0, inv_m_finger=inv)
        want = sequential_solve(th, q, TIPS, 0 if stagger > 0 else 1, (0.0, 0.0, -4.17),
                                elevation=EL, inv_m_finger=inv)
        assert got.omega == pytest.approx(want.omega, rel=1e-12)
        assert got.impulse_n == pytest.approx(want.impulse_n, rel=1e-12)


def test_the_first_striker_closes_again_and_adds_spin(p):
    """The measured strike above: the second impact sends the first striker's contact back
    onto its tip, and that impact adds spin (pybullet, per sub-step: the first striker
    touches again up to 0.31 ms after the other's impact, ``experiments/cylinder_cascade.py``)."""
    q = _sim(p)
    inv = C.finger_inverse_mass(q)
    th = math.radians(10)
    two = K.cascade_solve(th, q, TIPS, -4.375e-4, 4.17, EL, window=0.0, inv_m_finger=inv)
    seq = K._Sequence(th, q, TIPS, 4.17, EL, {"inv_m_finger": inv})
    seq.impact((1,))
    seq.advance(4.375e-4)
    seq.impact((0,))
    dt, i = seq.next_closing()
    assert i == 1 and 5e-5 < dt < 1e-3  # F2, the first striker, within the window
    events = K.impacts(th, q, TIPS, -4.375e-4, 4.17, EL, inv_m_finger=inv)
    assert [e[1] for e in events[:3]] == [(1,), (0,), (1,)]
    assert events[1][0] == pytest.approx(4.375e-4, rel=1e-12)
    assert events[2][0] == pytest.approx(4.375e-4 + dt, rel=1e-9)
    full = K.cascade_solve(th, q, TIPS, -4.375e-4, 4.17, EL, inv_m_finger=inv)
    assert events[-1][2] == full.omega
    assert full.omega > two.omega * 1.05
    assert full.impulse_n[1] > two.impulse_n[1]  # F2 struck again
    assert full.impulse_n[0] == two.impulse_n[0]  # F1 once


def test_the_contacts_elevation_follows_the_fall(p):
    """Between impacts a contact's elevation is the tip centre's angle round the axis: a
    cylinder falling at v past a tip turns it up by about v t / (R + r), v the fall the
    impact left relative to the tip (its spin moves the axis point a little more)."""
    q = _sim(p)
    inv = C.finger_inverse_mass(q)
    seq = K._Sequence(math.radians(10), q, TIPS, 4.17, EL, {"inv_m_finger": inv})
    seq.impact((1,))
    w = seq.relative(1)
    v = TIPS[1][2] - seq.V[2]
    seq.advance(2e-4)
    Rr = q.cylinder.radius + q.finger.tip_radius
    start = Rr * np.array([math.cos(EL[1]), math.sin(EL[1])])
    want = math.atan2(*(start + w * 2e-4)[::-1])
    assert seq.phi[1] == pytest.approx(want, rel=1e-12)
    assert math.degrees(seq.phi[1] - EL[1]) == pytest.approx(
        math.degrees(v * 2e-4 / (Rr * math.cos(EL[1]))), rel=0.15)


def test_not_both_struck_is_coulomb(p):
    co, s = CYLINDER_MODELS.get("coulomb"), CYLINDER_MODELS.get("cascade")
    th = math.radians(30)
    tips = (np.array([0.0, 1.2, 0.1]), np.array([0.0, -1.1, 0.1]))
    assert s.strike_with(th, p, *tips, 4.3, (0.0, 0.0), math.nan).omega == \
        co.strike_with(th, p, *tips, 4.3).omega


def test_the_default_meets_the_most_catch_strikes_and_the_gain_is_real():
    """In the committed catches (``figures/cylinder-scatter.jsonl``, rendered vision) the
    default meets the 10 % at more in-step strikes than any other model, and its gain
    over ``staggered`` (the default before it) is real: a paired sign test on the strikes
    only one of them meets, p < 0.05. ``coulomb``, one simultaneous impact, is the control
    that fails: far fewer."""
    from catchplan.cylinder import DEFAULT_CYLINDER_MODEL
    from catchplan.stats import sign_test
    from catchplan.validation import sweep
    from catchplan.validation.targets.cylinder import in_step

    recs = [ln["record"] for ln in sweep.unique(sweep.read_log(FIGURES / "cylinder-scatter.jsonl")[0])
            if in_step(ln["record"])]
    near = _within_10
    models = [m for m in CYLINDER_MODELS.names() if all(m in r["omega_at_contact_rad_s"]
                                                         for r in recs)]
    count = {m: sum(near(r, m) for r in recs) for m in models}
    assert DEFAULT_CYLINDER_MODEL == "cascade"
    assert count["cascade"] == max(count.values())
    only = sum(near(r, "cascade") and not near(r, "staggered") for r in recs)
    other = sum(near(r, "staggered") and not near(r, "cascade") for r in recs)
    assert only > other and sign_test(only, other) < 0.05
    assert count["coulomb"] < 0.6 * count["cascade"]


def test_a_strike_is_not_continuous_in_the_stagger_at_zero(p):
    """Two rigid impacts a microsecond apart give the same omega whichever finger is first,
    and not the simultaneous impact's: at a planned strike at 20 deg (both fingers level at
    the plan's speed) 1 us either way is within 2 % both ways and more than 5 % below the
    strike at once, which is ``coulomb``'s to the bit. The limit is not an artefact of a
    small step: 1 us and 10 ns of stagger agree to 0.1 %."""
    th = math.radians(20)
    v = 0.8
    tips = (np.array([0.0, v, 0.0]), np.array([0.0, -v, 0.0]))
    fall = p.drop.speed
    inv = finger_inverse_mass(p)
    at = {s: K.cascade_solve(th, p, tips, s, fall, inv_m_finger=inv).omega
          for s in (-1e-6, -1e-8, 0.0, 1e-8, 1e-6)}
    assert at[0.0] == CYLINDER_MODELS.get("coulomb").strike_with(th, p, *tips, fall).omega
    assert at[-1e-6] == pytest.approx(at[1e-6], rel=0.02)
    for s in (-1e-6, 1e-6):
        assert at[s] < 0.95 * at[0.0]
        assert at[s / 100] == pytest.approx(at[s], rel=1e-3)


def test_converged_bullet_strikes_in_order_and_cascade_follows_it():
    """The strikes alone at 15-55 deg, four touch phases each (the committed
    ``figures/referee-cylinder-fine-phases.json``). At pybullet's step both first touches
    share a sub-step in most runs and ``cascade`` is ``coulomb`` there; converged
    (``pybullet-fine``) they are microseconds apart, every run's are, and ``cascade`` at the
    measured stagger is within 10 % in every run and nearer than ``coulomb`` at every
    theta (the sign test over theta, p < 0.01). ``coulomb``, the simultaneous impact, is the
    control that fails: it misses 10 % in a third of the converged runs."""
    from catchplan.stats import sign_test

    doc = json.loads((FIGURES / "referee-cylinder-fine-phases.json").read_text())
    runs = {e: [r for r in doc["records"] if r["engine"] == e and r["omega_meas_rad_s"]]
            for e in ("pybullet", "pybullet-fine")}
    assert len(runs["pybullet-fine"]) == 36
    together = [r for r in runs["pybullet"] if r["strike_dt_ms"] == 0.0]
    assert len(together) > 0.8 * len(runs["pybullet"])
    assert all(r["error"]["cascade"] == r["error"]["coulomb"] for r in together)
    fine = runs["pybullet-fine"]
    assert all(0.0 < abs(r["strike_dt_ms"]) <= 0.025 for r in fine)
    assert all(abs(r["error"]["cascade"]) <= 10.0 for r in fine)
    assert sum(abs(r["error"]["coulomb"]) > 10.0 for r in fine) >= len(fine) / 3
    by: dict[float, list[dict]] = {}
    for r in fine:
        by.setdefault(r["theta_deg"], []).append(r["error"])
    closer = sum(sum(abs(e["cascade"]) for e in es) < sum(abs(e["coulomb"]) for e in es)
                 for es in by.values())
    assert len(by) == 9 and closer == 9 and sign_test(closer, 0) < 0.01


def test_in_converged_bullet_cascade_meets_the_catch_strikes_drawn_alike():
    """Catch strikes drawn alike per theta and run again in ``pybullet-fine`` (the committed
    ``figures/cylinder-fine-sample.json``): ``cascade`` within 10 % of the measured omega in
    nine in ten of those in step in both engines, at every theta on average, and its lead
    over ``coulomb``, the simultaneous impact that fails as the control, is real (sign
    test on the strikes only one of them meets)."""
    from catchplan.stats import sign_test
    from catchplan.validation.targets.cylinder import in_step

    rows = json.loads((FIGURES / "cylinder-fine-sample.json").read_text())["rows"]
    both = [r for r in rows if in_step(r["pybullet"]) and in_step(r["pybullet-fine"])]
    ok = [r["pybullet-fine"] for r in both]
    assert len(ok) >= 35
    near = {m: [_within_10(r, m) for r in ok] for m in ("cascade", "coulomb")}
    assert sum(near["cascade"]) >= 0.9 * len(ok)
    assert sum(near["coulomb"]) < 0.5 * len(ok)
    only = sum(a and not b for a, b in zip(near["cascade"], near["coulomb"]))
    other = sum(b and not a for a, b in zip(near["cascade"], near["coulomb"]))
    assert sign_test(only, other) < 0.01
    by: dict[float, list[float]] = {}
    for r in both:
        rec = r["pybullet-fine"]
        by.setdefault(float(r["cell"]["theta_deg"]), []).append(
            abs(rec["omega_at_contact_rad_s"]["cascade"] - rec["omega_meas_rad_s"])
            / abs(rec["omega_meas_rad_s"]))
    assert len(by) == 5 and all(sum(e) / len(e) <= 0.1 for e in by.values())
