"""Virtual contact model (eq 1-5): derivation, Jacobians, and the update law in closed loop."""

import math

import numpy as np
import pytest
import sympy as sp

from catchplan import virtual_contact as vc
from catchplan.derive import virtual_contact as V

L1, L2, R = 0.067, 0.030, 0.035


def test_eq1_foot_is_perpendicular():
    for i in (1, 2):
        rp = V.contact_point(i)
        (r0, r1, _), es = V.links()
        expr = (es[i - 1].T * (sp.Matrix([V.rox, V.roy]) - rp))[0]
        assert sp.simplify(expr) == 0


def test_eq2_is_the_perpendicular_distance():
    vals = {V.q1: -0.7, V.q2: 1.2, V.rox: 0.02, V.roy: 0.09, V.L1: L1, V.L2: L2, V.R: R}
    d = V.eq2().subs(vals)
    # the distance of a point from a line through r0 along e1
    e1 = np.array([math.sin(-0.7), math.cos(-0.7)])
    ro = np.array([0.02, 0.09])
    perp = abs(e1[0] * ro[1] - e1[1] * ro[0])
    assert float(d[0]) == pytest.approx(perp - R)


def test_jacobians_against_finite_differences():
    rng = np.random.default_rng(1)
    h = 1e-7
    for _ in range(20):
        q = rng.uniform([-1.2, 0.3], [0.5, 2.0])
        ro = rng.uniform([-0.05, 0.05], [0.08, 0.15])
        c = vc.full(q, ro, L1, L2, R)
        for j in range(2):
            dq = np.zeros(2)
            dq[j] = h
            fd = (vc.full(q + dq, ro, L1, L2, R).d - vc.full(q - dq, ro, L1, L2, R).d) / (2 * h)
            assert np.allclose(c.J[:, j], fd, atol=1e-6)
            dr = np.zeros(2)
            dr[j] = h
            fd = (vc.full(q, ro + dr, L1, L2, R).d - vc.full(q, ro - dr, L1, L2, R).d) / (2 * h)
            assert np.allclose(c.G[:, j], fd, atol=1e-6)


def test_root_gradient_against_finite_differences():
    rng = np.random.default_rng(2)
    h = 1e-7
    seen = set()
    for _ in range(300):
        q1 = rng.uniform(-1.5, 1.0)
        ro = rng.uniform([-0.12, -0.02], [0.1, 0.15])
        c = vc.root(q1, ro, L1, L2, R)
        seen.add(str(c.which))
        lo, hi = vc.root(q1 - h, ro, L1, L2, R), vc.root(q1 + h, ro, L1, L2, R)
        if lo.which != hi.which:
            continue  # a kink between candidates
        assert float(c.J) == pytest.approx(float((hi.d - lo.d) / (2 * h)), abs=1e-6)
        for j in range(2):
            dr = np.zeros(2)
            dr[j] = h
            a, b = vc.root(q1, ro - dr, L1, L2, R), vc.root(q1, ro + dr, L1, L2, R)
            if a.which == b.which:
                assert float(c.G[j]) == pytest.approx(float((b.d - a.d) / (2 * h)), abs=1e-6)
    assert {"link1", "link2", "tip", "joint"} <= seen


def test_root_distance_is_the_polyline_distance():
    rng = np.random.default_rng(3)
    for _ in range(200):
        q1 = rng.uniform(-1.5, 1.0)
        ro = rng.uniform([-0.12, -0.02], [0.1, 0.15])
        j = L1 * np.array([math.sin(q1), math.cos(q1)])
        t = j + L2 * np.array([math.cos(q1), -math.sin(q1)])
        pts = [np.zeros(2) + u * j for u in np.linspace(0, 1, 2001)]
        pts += [j + u * (t - j) for u in np.linspace(0, 1, 2001)]
        brute = min(np.linalg.norm(p - ro) for p in pts) - R
        assert float(vc.root(q1, ro, L1, L2, R).d) == pytest.approx(brute, abs=2e-5)


def test_damped_inverse_is_exact_away_from_singularity_and_bounded_near_it():
    J = np.array([[0.05, 0.01], [0.0, 0.03]])
    assert np.allclose(vc.damped_inverse(J), np.linalg.inv(J))
    Js = np.array([[0.05, 0.05], [0.05, 0.05 + 1e-9]])
    step = vc.damped_inverse(Js) @ np.array([0.01, -0.01])
    assert np.all(np.isfinite(step)) and np.linalg.norm(step) < 10.0


def test_update_law_drives_d_to_command_on_a_moving_target():
    """eq 5 iterated at 1 kHz, each joint limited to 180 deg per 0.1 s, on a moving target."""
    q = np.array([-0.4, 1.3])
    ro = np.array([0.03, 0.12])
    d_cmd = vc.full(q, ro, L1, L2, R).d - 0.004
    vel = np.array([0.05, -0.3]) * 1e-3
    step = math.pi / 0.1 * 1e-3
    for _ in range(80):
        # measure now, command for where the target will be after this period
        q = vc.update(q, ro, d_cmd, vel, L1, L2, R, max_step=step)
        ro = ro + vel
    assert np.allclose(vc.full(q, ro, L1, L2, R).d, d_cmd, atol=1e-6)


def test_update_law_without_motion_compensation_lags():
    """The -G dr_o term matters: without it the distance trails the moving target."""
    q = np.array([-0.4, 1.3])
    ro = np.array([0.03, 0.12])
    d_cmd = vc.full(q, ro, L1, L2, R).d - 0.004
    vel = np.array([0.05, -0.3]) * 1e-3
    for _ in range(80):
        c = vc.full(q, ro, L1, L2, R)
        ro = ro + vel
        q = q + vc.damped_inverse(c.J) @ (d_cmd - c.d)  # eq 5 without -G dr_o
    assert not np.allclose(vc.full(q, ro, L1, L2, R).d, d_cmd, atol=1e-4)


def test_root_update_drives_the_scalar_distance():
    """The root joint alone (q2 = 90 deg) closing on a target falling past the finger: d
    falls as fast as the target allows, then holds the command while the target moves."""
    q1 = -1.2
    ro = np.array([0.0, 0.16])
    vel = np.array([0.0, -0.5]) * 1e-3
    step = math.pi / 0.1 * 1e-3
    held = []
    for i in range(200):
        q1 = float(vc.root_update(q1, ro, 0.005, vel, L1, L2, R, max_step=step))
        ro = ro + vel
        c = vc.root(q1, ro, L1, L2, R)
        if i >= 150:
            held.append(float(c.d))
    # a steady few-micrometre bias remains: eq 5 compensates the motion to first order
    assert np.allclose(held, 0.005, atol=1e-5)
