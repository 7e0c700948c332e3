"""Probe: where the cylinder's measured omega and the models part in
whole catches.

In rendered-vision catches `coulomb` at the contact that happened over-predicts the
in-step strikes' omega at 10-30 deg by 13-33 % and meets it at 40 deg. This probe runs
seeded catches (pybullet) and keeps every contact force Bullet reports on the cylinder
during the strikes, each sub-step, to settle three questions per trial:

1. **Does Bullet's own ledger close?** The angular and linear impulse of the reported
   contact forces (normal force along ``contactNormalOnB`` plus the two lateral friction
   forces) against the cylinder's measured change of omega and momentum. For a contact
   with the hand's links (a Bullet multibody) pybullet gives the friction forces'
   directions for body B, the hand: the force on the target is minus them (with the other
   sign the ledger over-shoots by 19-35 %, measured); between two plain bodies it gives
   them for body A (``cylinder_single_contact.py``).
2. **Which part misses?** omega split into the normal impulses' share and friction's, in
   the simulator and in `coulomb`, and each finger's normal impulse in both.
3. **What the contacts' elevations do.** `coulomb` at the measured elevations (the
   records' prediction) and with both contacts taken level.
4. **Which way friction points.** Each contact's friction impulse along the cylinder's
   axis and round it (up at an elevation of 0), in Bullet and in `coulomb`.

Usage, from the repository root with the project installed::

    python experiments/cylinder_ledger.py --theta 20,30,40,50 --trials 8 \\
        --out figures/cylinder-ledger.json

It changes nothing in the package; the document holds a row per in-step strike (both
within 1 ms) and the script prints the summary per theta.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan.cylinder import contact as cyl_contact
from catchplan.cylinder import models as cyl_models
from catchplan.params import load
from catchplan.validation.engines import bullet_world
from catchplan.validation.targets import cylinder as cyl
from catchplan.validation.targets.cylinder_control import strike_velocities
from catchplan.validation.engines.world import TICK, Touch, quaternion_matrix

import numpy as np  # noqa: E402  (after catchplan)

#: The code's own functions, kept before the probe wraps them.
INIT, AFTER, FIRST = (cyl.CylinderEpisode.__init__, cyl.CylinderEpisode.after_step,
                      cyl.CylinderEpisode.first_touches)
TOUCHING, STRIKE = bullet_world.BulletWorld.touching, cyl_contact.make_strike


class Probe:
    """What the hooks keep of one trial."""

    def __init__(self):
        self.episode = None
        self.forces: list = []  # (t, link, point, G, normal force, friction force, orientation)
        self.model: dict = {}  # the last coulomb solve's bodies, bases and local impulses


PROBE = Probe()


def _install() -> None:
    def init(self, *a, **k):
        INIT(self, *a, **k)
        PROBE.episode = self

    def first(self, world, touches, state):
        started = self.log.started
        FIRST(self, world, touches, state)
        if not started and self.log.started:
            self.before = (np.array(state[2], float), -float(state[3][2]) * self.roles.sign,
                           world.t)

    def after(self, world, t, touches, state):
        had = self.log.omega_meas
        AFTER(self, world, t, touches, state)
        if had is None and self.log.omega_meas is not None:
            self.after_strikes = (np.array(world.body_state(self.body)[2], float), world.t)

    def touching(self, body):
        G, orn, _, _ = self.body_state(body)
        out = []
        for cp in self.pb.getContactPoints(bodyA=body, bodyB=self.hand, physicsClientId=self.client):
            if cp[8] > 0.0:
                continue
            name = self.link_name(cp[4])
            n = np.array(cp[7])
            friction_on_B = cp[10] * np.array(cp[11]) + cp[12] * np.array(cp[13])
            PROBE.forces.append((self.t, name, np.array(cp[5]), np.array(G), cp[9] * n,
                                 -friction_on_B, np.array(orn)))
            out.append(Touch(name, np.array(cp[5]), cp[9], cp[8], n))
        return out

    def strike(b, basis, flat, mass, mu):
        PROBE.model = {"b": b, "basis": basis, "flat": flat}
        return STRIKE(b, basis, flat, mass, mu)

    cyl.CylinderEpisode.__init__ = init
    cyl.CylinderEpisode.first_touches = first
    cyl.CylinderEpisode.after_step = after
    bullet_world.BulletWorld.touching = touching
    cyl_contact.make_strike = strike


def _coulomb(theta, p_sim, v1, v2, fall, elevation) -> dict:
    """``coulomb``'s strike as the records predict it, split into the normal impulses' and
    friction's shares of omega, and its normal impulses (F1, F2) [N s]."""
    c1, c2 = strike_velocities(v1, v2)
    s = cyl_models.CYLINDER_MODELS.get("coulomb").strike_with(theta, p_sim, c1, c2, fall,
                                                               tuple(elevation))
    b, flat = PROBE.model["b"], PROBE.model["flat"]
    basis = {i: np.asarray(B, float) for i, B in PROBE.model["basis"].items()}  # rows
    J = np.asarray(flat, float).reshape(len(b.active), 3)
    Ln = sum(np.cross(b.rho[i], basis[i][0] * J[a][0]) for a, i in enumerate(b.active))
    Lf = sum(np.cross(b.rho[i], basis[i][1] * J[a][1] + basis[i][2] * J[a][2])
             for a, i in enumerate(b.active))
    wn, wf = float((b.W @ Ln)[2]), float((b.W @ Lf)[2])
    share = s.omega / (wn + wf)
    jn, jt = [0.0, 0.0], [[0.0, 0.0], [0.0, 0.0]]
    for a, i in enumerate(b.active):
        jn[i] = float(J[a][0])
        jt[i] = [float(J[a][1]), float(J[a][2])]
    return {"omega": s.omega, "normal": wn * share, "friction": wf * share, "Jn": jn, "Jt": jt,
            "mode": list(s.mode)}


def _ledger(ep, h: float) -> dict:
    """The reported contact forces of the strikers over the strikes: their omega about z
    (normal and friction shares) and momentum, against what the cylinder did."""
    lg, c = ep.log, ep.p_sim.cylinder
    t0, t1 = lg.t_strike, ep.after_strikes[1]
    links = [f"{ep.roles.f1}_link2", f"{ep.roles.f2}_link2"]
    Ln, Lf, P, jn = np.zeros(3), np.zeros(3), np.zeros(3), [0.0, 0.0]
    jt = [[0.0, 0.0], [0.0, 0.0]]  # friction along the axis and round it (up at level)
    orn = None
    for t, name, point, G, fn, ff, o in PROBE.forces:
        # a force logged at the start t of a tick acted in that tick's sub-steps
        if name not in links or t < t0 - 1e-3 - 1e-9 or t > t1 - 1e-9:
            continue
        r = point - G
        Ln += np.cross(r, fn) * h
        Lf += np.cross(r, ff) * h
        P += (fn + ff) * h
        k = links.index(name)
        jn[k] += float(np.linalg.norm(fn)) * h
        ax = quaternion_matrix(o)[:, 2]
        n = fn / max(float(np.linalg.norm(fn)), 1e-300)
        tz = np.array([0.0, 0.0, 1.0]) - n[2] * n - ax[2] * ax
        tz /= max(float(np.linalg.norm(tz)), 1e-300)
        # the axis' sign as coulomb's frame has it: F1 at -a, F2 at +b along it
        sa = 1.0 if (r @ ax) * (1 if k else -1) > 0 else -1.0
        jt[k][0] += float(ff @ ax) * sa * h
        jt[k][1] += float(ff @ tz) * h
        orn = o
    R = quaternion_matrix(orn) if orn is not None else np.eye(3)
    I = R @ np.diag([c.inertia, c.inertia, c.axial_inertia]) @ R.T
    sign = -ep.roles.sign
    wn, wf = (float(np.linalg.solve(I, L)[2]) * sign for L in (Ln, Lf))
    v0, w0, ta = ep.before
    dP = c.mass * (ep.after_strikes[0] - v0) - c.mass * np.array([0.0, 0.0, -9.81]) * (t1 - ta)
    return {"normal": wn, "friction": wf, "omega_before": w0, "Jn": jn, "Jt": jt,
            "momentum_N_s": P.tolist(), "momentum_measured_N_s": dP.tolist()}


def run(theta_deg: float, seed: int, vision: str) -> dict | None:
    p = load()
    PROBE.forces.clear()
    rec = cyl.run_cylinder(p, cyl.CylinderTrial(theta=math.radians(theta_deg), seed=seed,
                                                vision=vision))
    ep = PROBE.episode
    lg = ep.log
    if lg.omega_meas is None or not lg.both or abs(lg.dt) > 1e-3 + 1e-12:
        return None
    led = _ledger(ep, TICK / bullet_world.BulletWorld.default_substeps(p))
    th, fall = abs(lg.theta_at), float(np.mean(lg.fall_at))
    at = _coulomb(th, ep.p_sim, lg.tip_v[0], lg.tip_v[1], fall, lg.elevation)
    level = _coulomb(th, ep.p_sim, lg.tip_v[0], lg.tip_v[1], fall, (0.0, 0.0))
    assert abs(at["omega"] - rec.omega_at_contact["coulomb"]) < 1e-9  # the record's own
    return {"theta_deg": theta_deg, "seed": seed, "omega_meas": lg.omega_meas,
            "elevation_deg": [math.degrees(x) for x in lg.elevation], "ledger": led,
            "coulomb": at, "coulomb_level": level}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--theta", default="20,30,40,50")
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--vision", default="render")
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args(argv)
    _install()
    rows = []
    for th in (float(x) for x in a.theta.split(",")):
        for seed in range(a.trials):
            r = run(th, seed, a.vision)
            if r is not None:
                rows.append(r)
    doc = {"command": "python experiments/cylinder_ledger.py " + " ".join(sys.argv[1:]),
           "rows": rows}
    a.out.write_text(json.dumps(doc, indent=1) + "\n")
    print(summary(rows))
    return 0


def summary(rows: list[dict]) -> str:
    """Per theta: the ledger's closure, omega measured against coulomb (at the measured
    elevations and level), the shares, and each finger's normal impulse."""
    out = ["theta  n  ledger-meas  omega_meas  coulomb (err)    level (err)      "
           "normal sim/coulomb  friction sim/coulomb  Jn F1 sim/coulomb  Jn F2 sim/coulomb [mN s]"]
    for th in sorted({r["theta_deg"] for r in rows}):
        rs = [r for r in rows if r["theta_deg"] == th]

        def m(f):
            return float(np.mean([f(r) for r in rs]))

        meas = m(lambda r: r["omega_meas"])
        close = m(lambda r: r["ledger"]["normal"] + r["ledger"]["friction"] - r["omega_meas"])
        at, lv = m(lambda r: r["coulomb"]["omega"]), m(lambda r: r["coulomb_level"]["omega"])

        def pair(key, i=None, scale=1.0):
            s = m(lambda r: (r["ledger"][key] if i is None else r["ledger"][key][i]) * scale)
            c = m(lambda r: (r["coulomb"][key] if i is None else r["coulomb"][key][i]) * scale)
            return f"{s:5.2f} / {c:5.2f}"

        out.append(f"{th:5.0f} {len(rs):2d}  {close:+10.2f}  {meas:10.1f}  "
                   f"{at:5.1f} ({(at / meas - 1) * 100:+4.0f} %)  "
                   f"{lv:5.1f} ({(lv / meas - 1) * 100:+4.0f} %)   {pair('normal')}        "
                   f"{pair('friction')}        {pair('Jn', 0, 1e3)}      {pair('Jn', 1, 1e3)}")
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(main())
