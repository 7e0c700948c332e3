"""A pad across the bending plane (``hand.pad_width``): the links' section in the plane is
the capsule's, and a ball offset across the plane meets a pad with its contact normal in
the plane, in every engine; a round tip tilts it (the control)."""

from __future__ import annotations

import importlib.util
import math
import re

import numpy as np
import pytest

from catchplan.validation import hand as H
from catchplan.validation.engines import open_world
from catchplan.validation.targets.ball import body as ball_body

ENGINES = ["pybullet", "mujoco",
           pytest.param("drake", marks=pytest.mark.skipif(
               importlib.util.find_spec("pydrake") is None,
               reason="the drake extra is not installed (pip install 'catchplan[drake]')"))]
#: The ball's direction from the fingertip, in the finger's plane, from +x toward +z.
ELEVATION = math.radians(40.0)


def _padded(p, width: float):
    return p.replace({"hand.pad_width": width})


def test_a_zero_width_is_the_capsule_alone(p):
    spec = H.spec_from(p)
    assert H.link_shapes(spec, 0.03, (0, 1, 0)) == []
    urdf = H.urdf(spec)
    assert urdf.count("<collision>") == 1 + 6  # the palm and one capsule a link
    assert "_pad" not in H.mjcf(spec)
    assert set(H.hand_geoms(spec)) == set(H.HAND_GEOMS)


def test_a_pad_is_the_capsules_section_drawn_across_the_plane(p):
    spec = H.spec_from(_padded(p, 0.02))
    r, w = p.hand.link_radius, 0.02
    box, end0, end1 = H.link_shapes(spec, 0.03, (0, 1, 0))
    assert box == H.Shape("box", 0.015, (2 * r, w, 0.03))
    assert (end0.z, end1.z, end0.size, end0.axis) == (0.0, 0.03, (r, w), (0.0, 1.0, 0.0))
    # the middle finger bends about x: its pad is drawn out along x
    assert H.link_shapes(spec, 0.03, (-1, 0, 0))[0].size == (w, 2 * r, 0.03)
    urdf = H.urdf(spec)
    assert urdf.count("<collision>") == 1 + 6 * 3  # a 2 cm pad holds its 5 mm capsule
    assert not [c for c in re.findall(r"<collision>.*?</collision>", urdf) if "<capsule" in c]
    geoms = H.hand_geoms(spec)
    assert set(geoms.values()) == set(H.HAND_GEOMS)
    assert "R_link2" not in geoms and geoms["R_link2_pad1"] == "R_link2"
    narrow = H.spec_from(_padded(p, 0.006))  # narrower than the capsule: both collide
    assert H.urdf(narrow).count("<collision>") == 1 + 6 * 4


def _normal(p, engine: str, offset: float) -> np.ndarray:
    """The contact normal on R's closed fingertip of a ball resting against it at
    :data:`ELEVATION`, ``offset`` [m] across the catch plane."""
    with open_world(p, engine) as world:
        world.set_gravity((0.0, 0.0, 0.0))
        world.reset_joints({"R_root": 0.0, "R_tip": math.pi / 2})
        tip = world.tip_point("R")
        d = p.ball.radius + p.hand.link_radius - 3e-4
        centre = tip + np.array([d * math.cos(ELEVATION), 0.0, d * math.sin(ELEVATION)])
        centre[1] = offset
        body = world.add_body(ball_body(p, centre))
        world.physics_step()
        normals = [t.normal for t in world.contacts(body) if t.link == "R_link2"]
    assert normals, f"{engine}: no contact with the fingertip"
    return np.mean(normals, axis=0)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("offset", [0.0, 0.004, -0.008])
def test_a_ball_across_the_plane_meets_a_pad_in_the_plane(p, engine, offset):
    n = _normal(_padded(p, 0.02), engine, offset)
    n = n / np.linalg.norm(n)
    assert abs(n[1]) < 1e-3
    assert math.atan2(n[2], n[0]) == pytest.approx(ELEVATION, abs=math.radians(1.0))


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_round_tip_tilts_the_normal_across_the_plane(p, engine):
    """The control: the capsule's tip sphere turns the same offset into a sideways normal,
    by about offset / (R + r)."""
    offset = 0.004
    n = _normal(p, engine, offset)
    n = n / np.linalg.norm(n)
    assert n[1] == pytest.approx(offset / (p.ball.radius + p.hand.link_radius), rel=0.05)
