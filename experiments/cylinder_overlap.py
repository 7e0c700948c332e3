"""Probe: three other readings of the staggered strikes, none better than
`staggered`.

`staggered` (two impacts in their order where the first touches are 0.125 ms or more
apart, one simultaneous impact where closer) puts 319 of the 352 in-step strikes of
``figures/cylinder-scatter.jsonl`` at theta = 10-50 deg within 10 % of the measured omega;
the criterion asks for every one. At 10 deg its misses lie between the two readings: the two
impacts 10-28 % low, the simultaneous one 20-30 % high, at staggers up to 0.375 ms. This
probe evaluates, post hoc on those strikes (each record's tip velocities, elevations, fall
speed, stagger and theta), three readings that might lie between:

``compliant-staggered``
    the ``compliant`` strike (Kelvin-Voigt contacts over ``--duration``, each striker's
    chain) with the later striker's contact starting ``stagger`` after the earlier's;
    ``--no-servo`` leaves the joints unpowered during the contact;
``recontact``
    `staggered`'s two impacts, then each contact again in turn while it still approaches
    (the servo-driven tip meets the cylinder again), until both separate;
``chain-staggered``
    `staggered` with each striker's own 3 x 3 mobility (`chain`'s) for the scalar mass.

Found (2 cores, the pinned numerics; within 10 % of 352): `staggered` 319;
``compliant-staggered`` 138-269 over durations of 0.0625-1 ms, servo on or off;
``recontact`` 212; ``chain-staggered`` 315. The probe takes each cell's theta, the record
the axis angle measured at the first touch, so the records' `staggered` values come back
to 1e-4 of the measured omega in all but one strike (at 50 deg, 0.94 ms apart, on a
cylinder already on the tips, falling at 0.36 m/s: 12 %); `staggered`'s count is 319
either way.

Usage, from the repository root with the project installed::

    python experiments/cylinder_overlap.py
    python experiments/cylinder_overlap.py --duration 0.125 --no-servo

It prints the counts per theta; it changes nothing in the package.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan.cylinder import compliant as C
from catchplan.cylinder.contact import bodies, contact_solve, sequential_solve
from catchplan.cylinder.models import CYLINDER_MODELS, OVERLAP
from catchplan.cylinder.strike import striker_mobility
from catchplan.params import load
from catchplan.validation import sweep
from catchplan.validation.targets.cylinder import in_step, sim_params
from catchplan.validation.targets.cylinder_control import strike_velocities

import numpy as np  # noqa: E402  (after catchplan)

LOG = Path("figures/cylinder-scatter.jsonl")
THETAS = (10.0, 20.0, 30.0, 40.0, 50.0)


def strikes() -> list[tuple[float, dict]]:
    """(theta [deg], record) of every in-step strike of the log at ``THETAS``."""
    out = []
    for ln in sweep.unique(sweep.read_log(LOG)[0]):
        rec, th = ln["record"], float(ln["cell"]["theta_deg"])
        if th in THETAS and in_step(rec):
            out.append((th, rec))
    return out


def compliant_staggered(th, p, tips, fall, elevation, stagger, duration, servo) -> float:
    """``compliant``'s strike, the later contact starting ``stagger`` [s] after the other."""
    starts = (max(0.0, -stagger), max(0.0, stagger))
    return C.integrate(th, p, tips, (0.0, 0.0, -fall), None, elevation=elevation,
                       duration=duration, torque_limit=None if servo else 0.0,
                       starts=starts).omega


def recontact(th, p, tips, fall, elevation, first, most: int = 20) -> float:
    """Two impacts in order, then each contact again while it approaches, until neither
    does (at most ``most`` impacts)."""
    rho = bodies(th, p, (None, None), (0.0, 0.0, 0.0), None, (0.0, 0.0), elevation).rho
    V, W = np.array([0.0, 0.0, -fall]), np.zeros(3)
    inv_m = 1.0 / p.finger.effective_mass
    i = first
    for _ in range(most):
        alone = [tips[0] if i == 0 else None, tips[1] if i == 1 else None]
        s = contact_solve(th, p, alone, tuple(V + np.cross(W, rho[i])), elevation=elevation,
                          inv_m_finger=inv_m)
        V, W = V + s.v_G, W + s.w_G
        nxt = [j for j in (1 - i, i) if bodies(
            th, p, [tips[0] if j == 0 else None, tips[1] if j == 1 else None],
            tuple(V + np.cross(W, rho[j])), None, (0.0, 0.0), elevation).active]
        if not nxt:
            break
        i = nxt[0]
    return float(-W[2])


def chain_staggered(th, p, tips, fall, elevation, stagger) -> float:
    """`staggered` with each striker's 3 x 3 mobility (NaN where the chain cannot strike)."""
    W = striker_mobility(th, p)
    if not all(np.isfinite(w).all() for w in W):
        return math.nan
    if abs(stagger) >= OVERLAP * (1 - 1e-6):
        s = sequential_solve(th, p, tips, 0 if stagger > 0 else 1, (0.0, 0.0, -fall),
                             elevation=elevation, finger_W=W)
    else:
        s = contact_solve(th, p, tips, (0.0, 0.0, -fall), elevation=elevation, finger_W=W)
    return s.omega


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=0.25,
                    help="compliant-staggered's contact duration [ms]")
    ap.add_argument("--no-servo", action="store_true", help="compliant-staggered unpowered")
    a = ap.parse_args(argv)
    base = load()
    psim = {th: sim_params(base, math.radians(th)) for th in THETAS}
    errors: dict[str, dict[float, list[float]]] = {}
    off: list[float] = []  # the records' staggered against the probe's, of the measured omega
    for th, rec in strikes():
        p = psim[th]
        t = math.radians(abs(rec["theta_deg"]))
        tips = strike_velocities(*rec["tip_velocity_m_s"])
        el = tuple(math.radians(x) for x in rec["contact_elevation_deg"])
        fall, stagger = rec["fall_speed_m_s"], rec["strike_dt_ms"] * 1e-3
        meas = rec["omega_meas_rad_s"]
        again = CYLINDER_MODELS.get("staggered").strike_with(t, p, *tips, fall, el, stagger).omega
        off.append(abs(again - rec["omega_at_contact_rad_s"]["staggered"]) / abs(meas))
        first = 0 if stagger > 0 else 1
        got = {"staggered": again,
               "compliant-staggered": compliant_staggered(t, p, tips, fall, el, stagger,
                                                          a.duration * 1e-3, not a.no_servo),
               "recontact": (recontact(t, p, tips, fall, el, first)
                             if abs(stagger) >= OVERLAP * (1 - 1e-6) else again),
               "chain-staggered": chain_staggered(t, p, tips, fall, el, stagger)}
        for name, w in got.items():
            errors.setdefault(name, {}).setdefault(th, []).append(100 * (meas - w) / meas)
    print(f"{LOG}: {len(off)} in-step strikes at theta = 10-50 deg; the records' staggered "
          f"reproduced to 1e-4 of the measured omega in {sum(x <= 1e-4 for x in off)} "
          f"(worst {max(off):.1e})")
    print(f"compliant-staggered: {a.duration:g} ms contacts, servo {'off' if a.no_servo else 'on'}")
    for name, by in errors.items():
        cells = []
        for th, v in sorted(by.items()):
            v = [x for x in v if x == x]
            cells.append(f"{th:g} deg {statistics.mean(map(abs, v)):.1f} % "
                         f"({sum(abs(x) <= 10 for x in v)}/{len(v)})")
        n = sum(abs(x) <= 10 for v in by.values() for x in v if x == x)
        total = sum(1 for v in by.values() for x in v if x == x)
        print(f"  {name:20s} within 10 %: {n} of {total};  " + "; ".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
