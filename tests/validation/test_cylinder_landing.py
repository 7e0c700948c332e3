"""A level cylinder landing on the palm: pybullet spins it, MuJoCo does not
(docs/engines.md, "Simulator facts"; ``experiments/cylinder_landing.py``).

Bullet reports one contact point in the first step that touches, and the whole landing's
impulse acts there, off the cylinder's centre: it leaves tipping about the horizontal
across its axis. A rigid level landing with its centre over the support has no reason to
tip, and MuJoCo's does not. In the catches that is most of the trials the engines judge
differently (pybullet's losses after a plain close at theta = 0-10 deg).
"""

from __future__ import annotations


import pytest

from catchplan.validation import sweep

from ._experiments import ROOT, experiment



@pytest.fixture(scope="module")
def probe():
    return experiment("cylinder_landing")


def test_pybullet_tips_a_level_landing_and_mujoco_does_not(probe):
    pytest.importorskip("mujoco")
    pb = probe.drop(("pybullet", 0.0, 30.0))
    mj = probe.drop(("mujoco", 0.0, 30.0))
    assert pb["first_contact_points"] == 1
    assert pb["tip_spin_rad_s"] > 15.0  # 23.5 rad/s here
    assert mj["tip_spin_rad_s"] < 0.1
    # the control: centred over the box, Bullet's one point is under the centre
    assert probe.drop(("pybullet", 0.0, 0.0))["tip_spin_rad_s"] < 0.1


def test_a_logged_plain_close_pybullet_lost_lands_tipping(probe):
    """Seed 1548704829 at theta = 0 (line 12 of the pybullet log, 11 of MuJoCo's): the
    same trial, lost in pybullet, caught in MuJoCo; replayed to the logged records, it
    lands tipping at over 20 rad/s in pybullet and level in MuJoCo."""
    pytest.importorskip("mujoco")
    rows = {}
    for engine, n in (("pybullet", 12), ("mujoco", 11)):
        line = sweep.read_log(ROOT / "figures" / f"engines-cylinder-{engine}.jsonl")[0][n - 1]
        rows[engine] = probe.replay((engine, n - 1, line))
        assert rows[engine]["replays_the_log"]
    assert rows["pybullet"]["trial"] == rows["mujoco"]["trial"] == 10
    assert not rows["pybullet"]["caught"] and rows["mujoco"]["caught"]
    assert rows["pybullet"]["landing_tip_spin_rad_s"] > 20.0
    assert rows["mujoco"]["landing_tip_spin_rad_s"] < 0.5


def test_the_palms_tiles_are_the_palm():
    """``hand.palm_tiles``: the tiles cover the palm's box exactly, without overlap; the
    hand's URDF takes strips across x."""
    from catchplan.params import load
    from catchplan.validation import hand as H

    spec = H.spec_from(load())
    px, py, pz = H.palm_size(spec)
    ((centre, size),) = H.palm_tiles(spec, 1)
    assert centre == pytest.approx((0.0, spec.hand.palm_centre_y, -pz / 2), abs=1e-15)
    assert size == (px, py, pz)
    tiles = H.palm_tiles(spec, 16, 3)
    assert len(tiles) == 16 * 3
    assert sum(sx * sy * sz for _, (sx, sy, sz) in tiles) == pytest.approx(px * py * pz, rel=1e-12)
    lo = [min(c[k] - s[k] / 2 for c, s in tiles) for k in range(3)]
    hi = [max(c[k] + s[k] / 2 for c, s in tiles) for k in range(3)]
    assert lo == pytest.approx([-px / 2, spec.hand.palm_centre_y - py / 2, -pz])
    assert hi == pytest.approx([px / 2, spec.hand.palm_centre_y + py / 2, 0.0], abs=1e-15)
    assert H.urdf(spec, 1) == H.urdf(spec)  # one tile: the records' hand, to the byte
    text = H.urdf(spec, 16)
    palm = text[text.index('<link name="palm">'):text.index("</link>")]
    assert palm.count("<collision>") == 16 and palm.count("<visual>") == 1


def test_a_tiled_palm_lands_the_cylinder_level(probe):
    """The same logged trial in ``pybullet-tiled``: the palm's first touch finds a point on
    each strip under the cylinder, which lands level and is caught (pybullet's one box: 25
    rad/s, lost; the test above)."""
    line = sweep.read_log(ROOT / "figures" / "engines-cylinder-pybullet.jsonl")[0][11]
    tiled = {**line, "setup": {**line["setup"], "engine": "pybullet-tiled"}}
    row = probe.replay(("pybullet-tiled", 11, tiled))
    assert row["landing_tip_spin_rad_s"] < 0.5
    assert row["caught"] and not line["record"]["caught"]
