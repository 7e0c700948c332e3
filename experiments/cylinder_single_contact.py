"""Probe: fingertip-like spheres, one and then two, against the falling
cylinder in Bullet, against the exact Coulomb impulse and `coulomb`'s strike.

`experiments/cylinder_ledger.py` found Bullet's friction in the catches' strikes lying
more along the cylinder's axis than `coulomb`'s. This isolates one contact: a heavy
sphere of the fingertip's radius and the hand's material (10 t: a rigid tip) pushes at
``--push`` m/s across a level cylinder falling at ``--fall`` m/s, its push turned
``theta`` from the cylinder's normal toward its axis (the strike's geometry at axis angle
theta), the contact ``phi`` round the axis from the horizontal (below the axis: phi < 0).
No gravity, no hand. For each case the cylinder's momentum change (Bullet's impulse, in
the contact's basis: normal, along the axis, round it) is set beside

* the exact Coulomb impulse at the first touch's geometry (``catchplan.cylinder.contact.
  single_contact``: friction opposing the slip that remains after it, `coulomb`'s law),
* and the impulse with friction opposing the slip *before* it, on the cone (what Bullet's
  friction directions, taken from the relative velocity at the step's start, would give).

Found (the output, 2 cores, the pinned numerics): Bullet's normal impulse and its friction
round the axis are the exact Coulomb impulse's within 4 % in every case (below the axis
too), and the friction's magnitude is on the cone in both (|J_t| = 0.50 J_n); its friction
along the axis is 2.4-2.8x the exact one at theta = 40 deg and larger than the one
opposing the slip before (so Bullet's law is neither); at 20 deg the axial parts are under
4 % of the friction and differ in sign. So the 40-50 deg friction excess of the catches is
Bullet's friction at a single rigid contact. Second, both strikers as rigid spheres (no
hand) where `coulomb`'s geometry puts them: Bullet's omega is 1-9 % below `coulomb`'s at
20 deg (3.6 % with F2 5 deg below the axis: the elevation's effect is Bullet's too) and
20 % below at 40 deg. So the catches' 20 deg miss (F2's normal impulse, its contact below
the axis) is not the two simultaneous contacts in Bullet; ``cylinder_stagger.py`` finds it
is their stagger. Their 40 deg agreement is a cancellation.

Usage, from the repository root with the project installed::

    python experiments/cylinder_single_contact.py

It prints a row per case; it changes nothing in the package.
"""

from __future__ import annotations

import argparse
import math
import sys

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan.cylinder import contact as cyl_contact
from catchplan.cylinder.contact import single_contact, cylinder_block
from catchplan.params import load
from catchplan.validation.engines.bullet_world import BulletWorld
from catchplan.validation.targets.cylinder import sim_params
from catchplan.validation.engines.world import quaternion_matrix
from catchplan.validation.targets.cylinder import body as cylinder_body

import numpy as np  # noqa: E402  (after catchplan)

#: The rigid tip's mass [kg].
TIP_MASS = 1e4


def bullet_impulse(p, phi: float, theta: float, fall: float, push: float, s: float = 0.04):
    """Bullet's impulse on the cylinder (world) over the contact, the first touch's normal
    (from the tip into the cylinder) and point, the tip's velocity and the axis; None if
    the two never touch."""
    cy, r_tip = p.cylinder, p.hand.link_radius
    with BulletWorld(p) as w:
        pb, c = w.pb, w.client
        w.set_gravity((0.0, 0.0, 0.0))
        G = np.array([1.0, 0.0, 0.5])  # away from the hand
        orn = pb.getQuaternionFromEuler([0.0, math.pi / 2, 0.0])  # the axis (local z) along x
        body = w.add_body(cylinder_body(w.p, G.tolist(), orn, (0.0, 0.0, -fall)))
        ax = quaternion_matrix(orn)[:, 2]
        d = cy.radius + r_tip + 1e-5
        centre = G + s * ax + d * np.array([0.0, -math.cos(phi), math.sin(phi)])
        col = pb.createCollisionShape(pb.GEOM_SPHERE, radius=r_tip, physicsClientId=c)
        tip = pb.createMultiBody(TIP_MASS, col, -1, basePosition=centre.tolist(), physicsClientId=c)
        w.hand_material(tip, -1)
        vt = push * np.array([math.sin(theta), math.cos(theta), 0.0])
        pb.resetBaseVelocity(tip, vt.tolist(), [0.0, 0.0, 0.0], physicsClientId=c)
        v0 = np.array(pb.getBaseVelocity(body, physicsClientId=c)[0])
        first, reported, h = None, np.zeros(3), 1e-3 / w.substeps
        for _ in range(400):
            w.physics_step()
            cps = [cp for cp in pb.getContactPoints(bodyA=body, bodyB=tip, physicsClientId=c)
                   if cp[8] <= 0.0]
            for cp in cps:  # normal along contactNormalOnB; the friction as reported
                reported += (cp[9] * np.array(cp[7]) + cp[10] * np.array(cp[11])
                             + cp[12] * np.array(cp[13])) * h
            if cps and first is None:
                first = (np.array(cps[0][7]), np.array(cps[0][5]))
            if first is not None and not cps:
                break
        if first is None:
            return None
        v1 = np.array(pb.getBaseVelocity(body, physicsClientId=c)[0])
    return cy.mass * (v1 - v0), first[0], first[1], G, vt, ax, reported


def _basis(n, ax):
    tz = np.array([0.0, 0.0, 1.0]) - n[2] * n - ax[2] * ax
    return np.array([n, ax, tz / np.linalg.norm(tz)])


def models(p, n, point, G, vt, ax, fall):
    """The exact Coulomb impulse, and the one opposing the slip before it, in the basis."""
    cy = p.cylinder
    B = _basis(n, ax)
    W = np.outer(ax, ax) / cy.axial_inertia + (np.eye(3) - np.outer(ax, ax)) / cy.inertia
    K = B @ (cylinder_block(point - G, point - G, W, cy.mass) + np.eye(3) / TIP_MASS) @ B.T
    u = B @ (np.array([0.0, 0.0, -fall]) - vt)
    exact = single_contact(K, u, -cy.e * u[0], cy.mu)
    # friction against the slip before: direction fixed, on the cone, normal from e
    d = -u[1:] / np.linalg.norm(u[1:])
    col = K @ np.array([1.0, cy.mu * d[0], cy.mu * d[1]])
    jn = (-cy.e * u[0] - u[0]) / col[0]
    before = np.array([jn, cy.mu * jn * d[0], cy.mu * jn * d[1]])
    return B, exact, before


def two_tips(theta: float, elevation, fall: float, push: float, rise: float = 0.05,
             gap: float = 2e-6):
    """Both strikers as rigid spheres (no hand) where `coulomb`'s geometry puts them at
    ``theta`` and ``elevation`` (F1 pushing +y, F2 -y, both rising at ``rise``), against
    `coulomb` for the same strike: Bullet's omega toward the grasp and `coulomb`'s."""
    p = sim_params(load(), theta)
    r_tip = p.hand.link_radius
    vs = (np.array([0.0, push, rise]), np.array([0.0, -push, rise]))
    b = cyl_contact.bodies(theta, p, vs, (0.0, 0.0, -fall), None, (0.0, 0.0), elevation)
    model = cyl_contact.contact_solve(theta, p, vs, (0.0, 0.0, -fall), elevation=elevation,
                                      inv_m_finger=1.0 / TIP_MASS)
    with BulletWorld(p) as w:
        pb, c = w.pb, w.client
        w.set_gravity((0.0, 0.0, 0.0))
        G = np.array([1.0, 0.0, 0.5])
        orn = pb.getQuaternionFromEuler([0.0, math.pi / 2, theta])  # the axis at theta from x
        body = w.add_body(cylinder_body(w.p, G.tolist(), orn, (0.0, 0.0, -fall)))
        tips = []
        for i, v in enumerate(vs):
            centre = G + b.rho[i] - (r_tip + gap) * b.normals[i]
            col = pb.createCollisionShape(pb.GEOM_SPHERE, radius=r_tip, physicsClientId=c)
            tip = pb.createMultiBody(TIP_MASS, col, -1, basePosition=centre.tolist(),
                                     physicsClientId=c)
            w.hand_material(tip, -1)
            pb.resetBaseVelocity(tip, v.tolist(), [0.0, 0.0, 0.0], physicsClientId=c)
            tips.append(tip)
        touched = [False, False]
        for _ in range(400):
            w.physics_step()
            on = [any(cp[8] <= 0.0 for cp in pb.getContactPoints(bodyA=body, bodyB=tip,
                                                                  physicsClientId=c))
                  for tip in tips]
            touched = [a or b_ for a, b_ in zip(touched, on)]
            if all(touched) and not any(on):
                break
        omega_z = float(pb.getBaseVelocity(body, physicsClientId=c)[1][2])
    return -omega_z, model.omega


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fall", type=float, default=4.4)
    ap.add_argument("--push", type=float, default=0.46)
    a = ap.parse_args(argv)
    p = sim_params(load(), math.radians(30.0))
    print("theta  phi   Bullet (n, axis, round) [mN s]      exact Coulomb              "
          "against the slip before    axis/round: Bullet exact before")
    worst = 0.0
    for theta in (20.0, 40.0):
        for phi in (-5.0, -2.5, 0.0):
            got = bullet_impulse(p, math.radians(phi), math.radians(theta), a.fall, a.push)
            if got is None:
                print(f"{theta:5.0f} {phi:+5.1f}   no contact")
                continue
            J, n, point, G, vt, ax, reported = got
            worst = max(worst, float(np.max(np.abs(reported - J))))
            B, exact, before = models(p, n, point, G, vt, ax, a.fall)
            Jb = B @ J

            def fmt(v):
                return "(" + ", ".join(f"{x * 1e3:6.3f}" for x in v) + ")"

            print(f"{theta:5.0f} {phi:+5.1f}   {fmt(Jb)}   {fmt(exact)}   {fmt(before)}   "
                  f"{Jb[1] / Jb[2]:+.3f} {exact[1] / exact[2]:+.3f} {before[1] / before[2]:+.3f}")
    print(f"the reported contact forces (friction as given, on the cylinder, body A) against "
          f"its momentum change: largest difference {worst * 1e3:.4f} mN s")
    print("\nboth strikers as rigid spheres, no hand: omega toward the grasp [rad/s]")
    print("theta  elevations F1, F2   Bullet  coulomb  Bullet/coulomb - 1")
    for theta, e1, e2 in ((20.0, 0.5, -5.0), (20.0, 0.5, -2.0), (20.0, 0.0, 0.0),
                          (40.0, 3.0, -1.0), (40.0, 0.0, 0.0)):
        got, want = two_tips(math.radians(theta), (math.radians(e1), math.radians(e2)),
                             a.fall, a.push)
        print(f"{theta:5.0f}  {e1:+5.1f} {e2:+5.1f}         {got:6.2f}  {want:6.2f}   "
              f"{(got / want - 1) * 100:+5.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
