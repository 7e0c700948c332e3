"""Probe: the cylinder's two strikes as two impacts in their order.

The fidelity criterion defines "the contact that happened" with the stagger between the strikes: two
impacts in their order, the cylinder moving between them. `coulomb` solves both strikes
as one simultaneous impact whatever their stagger. This probe runs seeded rendered
catches and, for every in-step strike pair (both within 1 ms), evaluates `coulomb` at the
contact that happened both ways:

``simultaneous``
    `coulomb`'s record (both contacts solved together);
``sequential``
    the earlier striker's impact alone, then the other's on the cylinder as the first left
    it (its centre's velocity and its spin at the second contact point), each with its
    measured tip velocity and elevation; omega the sum;
``by stagger``
    sequential where the first touches are ``--apart`` ms or more apart, simultaneous
    where they are closer (the contacts then overlap in time).

The threshold is chosen on seeds 0-7 and held to on a second set of seeds (``--seeds``);
the document keeps every trial (and the record's ``staggered``: the registered model this
probe led to, which is ``by stagger`` at 0.125 ms), the script prints the per-theta counts
within 10 %.

Usage, from the repository root with the project installed::

    python experiments/cylinder_stagger.py --theta 10,20,30,40,50 --seeds 0:8 \\
        --out figures/cylinder-stagger.json
    python experiments/cylinder_stagger.py --theta 10,20,30,40,50 --seeds 8:16 \\
        --out figures/cylinder-stagger-holdout.json

It changes nothing in the package.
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
from catchplan.validation.targets import cylinder as cyl
from catchplan.validation.targets.cylinder_control import strike_velocities

import numpy as np  # noqa: E402  (after catchplan)

#: The code's own constructor, kept before the probe wraps it.
INIT = cyl.CylinderEpisode.__init__
EPISODES: list = []


def _install() -> None:
    def init(self, *a, **k):
        INIT(self, *a, **k)
        EPISODES.append(self)

    cyl.CylinderEpisode.__init__ = init


def sequential(theta: float, p, tips, fall: float, elevation, first) -> float:
    """`coulomb` as two impacts in the measured order, whatever the stagger
    (:func:`catchplan.cylinder.contact.sequential_solve`): omega toward the grasp [rad/s]."""
    fingers = cyl_models.CYLINDER_MODELS.get("coulomb").fingers(theta, p)
    s = cyl_contact.sequential_solve(theta, p, strike_velocities(tips[0], tips[1]),
                                     0 if first[0] <= first[1] else 1, (0.0, 0.0, -fall),
                                     elevation=tuple(elevation), **fingers)
    return float(s.omega)


def run(theta_deg: float, seed: int) -> dict | None:
    rec = cyl.run_cylinder(load(), cyl.CylinderTrial(theta=math.radians(theta_deg), seed=seed,
                                                     vision="render"))
    ep = EPISODES[-1]
    lg = ep.log
    if lg.omega_meas is None or not lg.both or abs(lg.dt) > 1e-3 + 1e-12:
        return None
    seq = sequential(abs(lg.theta_at), ep.p_sim, lg.tip_v, float(np.mean(lg.fall_at)),
                     lg.elevation, lg.first)
    return {"theta_deg": theta_deg, "seed": seed, "strike_dt_ms": lg.dt * 1e3,
            "omega_meas": lg.omega_meas, "simultaneous": rec.omega_at_contact["coulomb"],
            "sequential": seq, "staggered": rec.omega_at_contact["staggered"]}


def by_stagger(r: dict, apart_ms: float) -> float:
    return r["sequential"] if abs(r["strike_dt_ms"]) >= apart_ms - 1e-9 else r["simultaneous"]


def summary(rows: list[dict], apart_ms: float) -> str:
    out = [f"theta   n   within 10 % of the measured omega: simultaneous  sequential  "
           f"by stagger (sequential from {apart_ms:g} ms apart); mean |error|"]
    for th in sorted({r["theta_deg"] for r in rows}):
        rs = [r for r in rows if r["theta_deg"] == th]
        cols = []
        for f in (lambda r: r["simultaneous"], lambda r: r["sequential"],
                  lambda r: by_stagger(r, apart_ms)):
            err = np.array([abs(f(r) / r["omega_meas"] - 1) * 100 for r in rs])
            cols.append(f"{int((err <= 10).sum()):2d} ({err.mean():4.1f} %)")
        out.append(f"{th:5.0f} {len(rs):3d}   " + "      ".join(cols))
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--theta", default="10,20,30,40,50")
    ap.add_argument("--seeds", default="0:8", help="start:stop (stop excluded)")
    ap.add_argument("--apart", type=float, default=0.125,
                    help="stagger [ms] from which the strikes are taken as two impacts")
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args(argv)
    _install()
    lo, hi = (int(x) for x in a.seeds.split(":"))
    rows = [r for th in (float(x) for x in a.theta.split(",")) for s in range(lo, hi)
            if (r := run(th, s)) is not None]
    doc = {"command": "python experiments/cylinder_stagger.py " + " ".join(sys.argv[1:]),
           "apart_ms": a.apart, "rows": rows}
    a.out.write_text(json.dumps(doc, indent=1) + "\n")
    print(summary(rows, a.apart))
    return 0


if __name__ == "__main__":
    sys.exit(main())
