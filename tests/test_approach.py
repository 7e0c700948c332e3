"""The approaching phase: the cylinder's section in a finger's plane and the distance to it."""

import math

import numpy as np
import pytest

from catchplan import approach as A

R, L = 0.025, 0.2


def level(theta, centre=(0.0, 0.0, 0.3)):
    return np.asarray(centre), np.array([math.cos(theta), math.sin(theta), 0.0])


def f1_plane(D=0.05):
    return np.array([-D / 2, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])


@pytest.mark.parametrize("theta_deg", [0, 20, 50])
def test_level_cylinder_cut_is_R_tall_and_R_over_cos_wide(theta_deg):
    th = math.radians(theta_deg)
    c, u = level(th)
    s = A.cross_section(c, u, R, L, *f1_plane())
    assert s.semi_minor == pytest.approx(R)
    assert s.semi_major == pytest.approx(R / math.cos(th))
    assert np.allclose(s.major_dir, [1.0, 0.0])
    # the axis pierces x = -D/2 at y = -D/2 tan(theta), at the centre's height
    assert s.centre == pytest.approx([-0.025 * math.tan(th), 0.3])
    assert s.on_cylinder


def test_tilted_cylinder_cut():
    u = np.array([math.cos(0.3), 0.0, math.sin(0.3)])  # axis in x-z, tilted 0.3 rad
    s = A.cross_section([0, 0, 0], u, R, L, *f1_plane())
    assert s.semi_major == pytest.approx(R / math.cos(0.3))
    assert np.allclose(s.major_dir, [0.0, 1.0])  # the long axis of the cut is vertical
    assert s.centre == pytest.approx([0.0, -0.025 * math.tan(0.3)])


def test_cut_beyond_the_end_is_marked():
    # F1's plane pierces the axis 2.5 cm / cos(theta) from the centre: on the 20 cm
    # cylinder up to theta = 75.5 deg
    assert A.cross_section(*level(math.radians(60)), R, L, *f1_plane(0.05)).on_cylinder
    assert not A.cross_section(*level(math.radians(80)), R, L, *f1_plane(0.05)).on_cylinder


def test_distance_to_ellipse_against_brute_force():
    rng = np.random.default_rng(4)
    s = A.Section(np.array([0.01, 0.02]), 0.05, 0.025, np.array([math.cos(0.4), math.sin(0.4)]), True)
    t = np.linspace(0, 2 * math.pi, 200001)
    e = np.stack([0.05 * np.cos(t), 0.025 * np.sin(t)], -1)
    rot = np.array([[math.cos(0.4), -math.sin(0.4)], [math.sin(0.4), math.cos(0.4)]])
    boundary = e @ rot.T + s.centre
    for _ in range(40):
        pnt = rng.uniform(-0.1, 0.12, 2)
        brute = np.min(np.linalg.norm(boundary - pnt, axis=1))
        d = A.distance_to_ellipse(pnt, s)
        assert abs(d) == pytest.approx(brute, abs=2e-6)
        q = (rot.T @ (pnt - s.centre))
        assert (d < 0) == ((q[0] / 0.05) ** 2 + (q[1] / 0.025) ** 2 < 1)


def test_approach_update_drives_the_distance_on_a_falling_section():
    c, u = level(math.radians(30), centre=(0.0, 0.0, 0.10))
    plane = f1_plane()
    root = np.array([-0.05, 0.0])  # F1's root joint in its plane (h, z)
    q1 = -0.8
    dt = 1e-3
    v = np.array([0.0, 0.0, -0.1])
    step = math.pi / 0.1 * dt
    held = []
    for i in range(150):
        s = A.cross_section(c, u, R, L, *plane)
        nxt = A.cross_section(c + v * dt, u, R, L, *plane)
        q1 = A.approach_update(q1, root, 0.067, 0.03, 0.0, s, 0.004, nxt.centre - s.centre,
                               max_step=step)
        c = c + v * dt
        if i > 130:
            held.append(A.approach_distance(q1, root, 0.067, 0.03, 0.0,
                                            A.cross_section(c, u, R, L, *plane)))
    assert np.allclose(held, 0.004, atol=5e-5)
