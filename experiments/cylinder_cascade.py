"""Probe: what Bullet does between and after the cylinder's two strikes, sub-step
by sub-step, beside the ``cascade`` model's sequence of impacts.

`staggered` (two impacts in their order) left the in-step strikes of whole catches
between its two readings at 10-20 deg: above two impacts, below one simultaneous one. This
probe runs seeded rendered catches (pybullet) and keeps, at every sub-step of the strikes,
the normal force Bullet reports on the cylinder from each striker's tip and the
cylinder's spin after the sub-step. An *impact* is a run of sub-steps in which a striker
pushes (normal force > 0); its impulse is the run's force x sub-step. For each in-step
strike (both first touches within 1 ms) it prints Bullet's impacts beside those of
`cascade` (:func:`catchplan.cylinder.cascade.impacts`) at the record's own inputs (tip
velocities, elevations, fall speed, stagger).

Found (``--theta 10,20 --seeds 0:16 --frozen``, ``figures/cylinder-cascade.json``: 19
in-step strikes):

* in 7 of the 19 the first striker touches again after the other's impact, 0-0.31 ms
  after it, and adds to omega (at 10 deg, 13.9 -> 15.1 and 16.4 -> 18.8 rad/s); the
  cascade has a recontact in the same 7 (and in 2 more); where the first touches are
  0.19 ms or more apart its omega after each impact is within 1.1 rad/s of Bullet's
  (12 of 13 strikes; the 13th below);
* where they are one sub-step apart (4 of the 19) Bullet's first contact still pushes in
  the second's sub-step: one push by both, which the cascade takes as two impacts and a
  recontact, 7-13 % low; in one strike (20 deg, seed 14) the same happens at 0.19 ms;
* within 10 % of the measured omega: `staggered` 16, `cascade` 17, the cascade with the
  elevations held 16.

``--log figures/cylinder-scatter.jsonl`` counts the same post hoc on a log's in-step
strikes at 10-50 deg: on ``figures/cylinder-scatter.jsonl`` `staggered` 319 of 352,
`cascade` 337, and the cascade with each contact's elevation held at its first touch's
316 (22 of 49 at 10 deg, against 40). ``--fine figures/cylinder-scatter.jsonl --out
figures/cylinder-fine-replays.json`` runs the log's strikes `cascade` misses (15) and as
many it meets again in ``pybullet-fine``: 29 in-step strikes, measured omega moved by a
median 3 % (up to 44 %), within 10 % `cascade` 17, `staggered` 20, `coulomb` 6; there the
recontacts are weaker and `cascade` is 12-18 % high at 10 deg. With ``--per-theta 8``
(``figures/cylinder-fine-sample.json``) eight in-step strikes a theta are drawn alike
whatever they gave: 38 in step in both engines, `cascade` within 10 % in 36 in
pybullet-fine (per theta 2.1-6.7 % mean), `staggered` 33, `coulomb` 15.

``--limits --engine pybullet-fine`` runs the strikes alone (the referee's cases) at 15-55
deg, where the converged Bullet touches 4-20 us apart: ``cascade`` with 1 us of stagger
gives the same omega whichever finger is first (within 1.2 % at 15-50 deg) and 7-12 % less
than the simultaneous impact at 15-35 deg; a rigid strike at two contacts is not
continuous in the stagger at 0. ``--engine`` also runs the seeded catches in
``pybullet-fine``.

Usage, from the repository root with the project installed::

    python experiments/cylinder_cascade.py --theta 10,20 --seeds 0:16 --frozen \\
        --out figures/cylinder-cascade.json
    python experiments/cylinder_cascade.py --log figures/cylinder-scatter.jsonl
    python experiments/cylinder_cascade.py --fine figures/cylinder-scatter.jsonl \\
        --out figures/cylinder-fine-replays.json --workers 2
    python experiments/cylinder_cascade.py --limits --engine pybullet-fine

It changes nothing in the package.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan.cylinder import cascade
from catchplan.cylinder.contact import finger_inverse_mass
from catchplan.params import load
from catchplan.validation import sweep
from catchplan.validation.engines import bullet_world, world
from catchplan.validation.targets import cylinder as cyl
from catchplan.validation.targets.cylinder_control import strike_velocities
from catchplan.validation.engines import ENGINES
from catchplan.validation.engines.world import TICK

import numpy as np  # noqa: E402  (after catchplan)

#: The code's own functions, kept before the probe wraps them.
INIT, STEP, PHYSICS = (cyl.CylinderEpisode.__init__, world.World.step,
                       bullet_world.BulletWorld.physics_step)
PREDICT = cyl.predict


class Probe:
    """What the hooks keep of one trial: per sub-step (its start [s]), each touching link's
    summed normal force [N] on the watched body, and the body's spin about z after it."""

    def __init__(self):
        self.episode = None
        self.k = 0
        self.rows: list[tuple[float, dict, float]] = []


PROBE = Probe()


def _install() -> None:
    def init(self, *a, **k):
        INIT(self, *a, **k)
        PROBE.episode = self

    def step(self, watch=None, tally=None):
        PROBE.k = 0
        return STEP(self, watch, tally)

    def physics(self):
        PHYSICS(self)
        ep = PROBE.episode
        if ep is None or getattr(ep, "body", None) is None:
            return
        t = self.ticks * TICK + PROBE.k * self.dt  # the sub-step's start
        PROBE.k += 1
        force: dict[str, float] = {}
        for cp in self.pb.getContactPoints(bodyA=ep.body, bodyB=self.hand,
                                           physicsClientId=self.client):
            if cp[8] <= 0.0:
                name = self.link_name(cp[4])
                force[name] = force.get(name, 0.0) + cp[9]
        w = float(self.body_state(ep.body)[3][2])
        PROBE.rows.append((t, force, w))

    cyl.CylinderEpisode.__init__ = init
    world.World.step = step
    bullet_world.BulletWorld.physics_step = physics


def bullet_impacts(ep, h: float) -> list[dict]:
    """Bullet's impacts from the first touch to 1 ms after the later one: per striker, each
    run of sub-steps with a push, its start from the first touch [ms], impulse [mN s] and
    omega toward the grasp after it [rad/s]."""
    lg, rl = ep.log, ep.roles
    links = [f"{rl.f1}_link2", f"{rl.f2}_link2"]
    t0 = min(lg.first)
    end = max(lg.first) + 1e-3
    out: list[dict] = []
    open_: dict[int, dict] = {}
    for t, force, w in PROBE.rows:
        if t < t0 - 1e-12 or t > end + 1e-12:
            continue
        for i, link in enumerate(links):
            f = force.get(link, 0.0)
            if f > 0.0:
                run = open_.get(i)
                if run is None:
                    run = open_[i] = {"finger": i, "t_ms": round((t - t0) * 1e3, 4),
                                      "impulse_mN_s": 0.0}
                    out.append(run)
                run["impulse_mN_s"] += f * h * 1e3
                run["omega_after_rad_s"] = -w * rl.sign
            else:
                open_.pop(i, None)
    for run in out:
        run["impulse_mN_s"] = round(run["impulse_mN_s"], 3)
        run["omega_after_rad_s"] = round(run["omega_after_rad_s"], 3)
    return out


def run(theta_deg: float, seed: int, frozen: bool, engine: str = "pybullet") -> dict | None:
    PROBE.rows.clear()
    p = load()
    rec = cyl.run_cylinder(p, cyl.CylinderTrial(theta=math.radians(theta_deg), seed=seed,
                                                vision="render", engine=engine)).to_json()
    ep = PROBE.episode
    if not cyl.in_step(rec):
        return None
    h = TICK / ENGINES.get(engine).world_class().default_substeps(p)
    th = math.radians(abs(rec["theta_deg"]))
    tips = strike_velocities(*rec["tip_velocity_m_s"])
    el = tuple(math.radians(x) for x in rec["contact_elevation_deg"])
    inv = finger_inverse_mass(ep.p_sim)
    args = (th, ep.p_sim, tips, rec["strike_dt_ms"] * 1e-3, rec["fall_speed_m_s"], el)
    model = cascade.impacts(*args, inv_m_finger=inv)
    row = {"theta_deg": theta_deg, "seed": seed, "strike_dt_ms": rec["strike_dt_ms"],
           "omega_meas_rad_s": rec["omega_meas_rad_s"],
           "staggered_rad_s": rec["omega_at_contact_rad_s"]["staggered"],
           "cascade_rad_s": rec["omega_at_contact_rad_s"]["cascade"],
           "bullet": bullet_impacts(ep, h),
           "cascade": [{"finger": list(f), "t_ms": round(t * 1e3, 4),
                        "omega_after_rad_s": round(w, 3)} for t, f, w in model]}
    if frozen:
        row["cascade_frozen_rad_s"] = _frozen(args, inv)
    return row


def _frozen(args, inv) -> float:
    """The cascade with each contact's elevation held at its first touch's."""
    return cascade.cascade_solve(*args, inv_m_finger=inv, frozen=True).omega


def from_log(log: Path) -> str:
    """Post hoc, on every in-step strike of a committed log at 10-50 deg: ``staggered`` and
    ``cascade`` as recorded, and the cascade with the elevations held (each record's tip
    velocities, elevations, fall speed and stagger), within 10 % of the measured omega."""
    from catchplan.validation.targets.cylinder import sim_params

    base = load()
    count: dict[str, dict[float, list[bool]]] = {}
    for _, ln in _in_step(log):
        rec, th = ln["record"], float(ln["cell"]["theta_deg"])
        p = sim_params(base, math.radians(th))
        args = (math.radians(abs(rec["theta_deg"])), p,
                strike_velocities(*rec["tip_velocity_m_s"]), rec["strike_dt_ms"] * 1e-3,
                rec["fall_speed_m_s"], tuple(math.radians(x) for x in rec["contact_elevation_deg"]))
        got = {"staggered": rec["omega_at_contact_rad_s"]["staggered"],
               "cascade": rec["omega_at_contact_rad_s"]["cascade"],
               "cascade, elevations held": _frozen(args, finger_inverse_mass(p))}
        for k, w in got.items():
            count.setdefault(k, {}).setdefault(th, []).append(_near(rec, w))
    out = [f"{log}: in-step strikes within 10 % of the measured omega"]
    for k, by in count.items():
        n = sum(sum(v) for v in by.values())
        total = sum(len(v) for v in by.values())
        out.append(f"  {k:25s} {n} of {total}: " + ", ".join(
            f"{th:g} deg {sum(v)}/{len(v)}" for th, v in sorted(by.items())))
    return "\n".join(out)


def _in_step(log: Path) -> list[tuple[int, dict]]:
    """(line index, line) of every in-step strike of ``log`` at 10-50 deg."""
    lines, _ = sweep.read_log(log)
    return [(i, ln) for i, ln in enumerate(lines)
            if 10 <= float(ln["cell"]["theta_deg"]) <= 50 and cyl.in_step(ln["record"])]


def _near(rec: dict, omega: float) -> bool:
    """``omega`` within 10 % of the record's measured omega."""
    return abs(omega - rec["omega_meas_rad_s"]) <= 0.1 * abs(rec["omega_meas_rad_s"])


def _within(rec: dict, model: str) -> bool:
    return _near(rec, rec["omega_at_contact_rad_s"][model])


def _fine(job) -> dict:
    """One log line run again in ``pybullet-fine`` (256 sub-steps a tick, no position
    correction): its record."""
    return sweep.replay(job[1], engine="pybullet-fine")


MODELS = ("coulomb", "staggered", "cascade")


def fine(log: Path, out: Path, workers: int, seed: int = 0, per_theta: int = 0) -> str:
    """Every in-step strike of ``log`` that ``cascade`` misses, and as many it meets
    (drawn with ``seed``), or with ``per_theta`` that many of each theta's in-step strikes
    drawn alike whatever they gave, run again in ``pybullet-fine``: each model within 10 %
    of the measured omega at its own engine's strike, in both engines."""
    from concurrent.futures import ProcessPoolExecutor

    strikes = _in_step(log)
    miss = [(i, ln) for i, ln in strikes if not _within(ln["record"], "cascade")]
    missed = {i for i, _ in miss}
    rng = np.random.default_rng(seed)
    if per_theta:
        by: dict[float, list] = {}
        for i, ln in strikes:
            by.setdefault(float(ln["cell"]["theta_deg"]), []).append((i, ln))
        jobs = [g[k] for _, g in sorted(by.items())
                for k in sorted(rng.choice(len(g), size=min(per_theta, len(g)), replace=False))]
    else:
        meet = [(i, ln) for i, ln in strikes if i not in missed]
        meet = [meet[k] for k in sorted(rng.choice(len(meet), size=len(miss), replace=False))]
        jobs = miss + meet
    with ProcessPoolExecutor(workers) as pool:
        recs = list(pool.map(_fine, jobs))
    rows = []
    for (i, ln), rec in zip(jobs, recs):
        row = {"line": i + 1, "cell": ln["cell"], "trial": ln["trial"],
               "cascade_missed": i in missed}
        for name, r in (("pybullet", ln["record"]), ("pybullet-fine", rec)):
            st = r.get("strike_dt_ms")
            row[name] = {"strike_dt_ms": st, "omega_meas_rad_s": r.get("omega_meas_rad_s"),
                         "omega_at_contact_rad_s": {m: r["omega_at_contact_rad_s"].get(m)
                                                    for m in MODELS}
                         if r.get("omega_at_contact_rad_s") else {}}
        rows.append(row)
    out.write_text(json.dumps({"command": "python experiments/cylinder_cascade.py "
                                          + " ".join(sys.argv[1:]), "rows": rows}, indent=1)
                   + "\n")
    return fine_summary(rows)


def fine_summary(rows: list[dict]) -> str:
    lines = []
    for group, label in ((True, "cascade's misses in pybullet"), (False, "strikes it meets")):
        rs = [r for r in rows if r["cascade_missed"] == group]
        ok = [r for r in rs if cyl.in_step(r["pybullet-fine"])]
        lines.append(f"{label}: {len(rs)}; in pybullet-fine {len(ok)} are in-step strikes")
        for eng in ("pybullet", "pybullet-fine"):
            counts = ", ".join(f"{m} {sum(_within(r[eng], m) for r in ok)}" for m in MODELS)
            lines.append(f"  {eng:13s} within 10 %: {counts} (of {len(ok)})")
    lines.append("per theta, the strikes in step in both engines, within 10 % in pybullet / "
                 "in pybullet-fine:")
    by: dict[float, list[dict]] = {}
    for r in rows:
        if cyl.in_step(r["pybullet"]) and cyl.in_step(r["pybullet-fine"]):
            by.setdefault(float(r["cell"]["theta_deg"]), []).append(r)
    for th, rs in sorted(by.items()):
        counts = ", ".join(f"{m} {sum(_within(r['pybullet'], m) for r in rs)} / "
                           f"{sum(_within(r['pybullet-fine'], m) for r in rs)}" for m in MODELS)
        lines.append(f"  {th:g} deg ({len(rs)}): {counts}")
    return "\n".join(lines)


def summary(rows: list[dict]) -> str:
    if not rows:
        return "no in-step strikes"
    lines = []
    again = [r for r in rows if len(r["bullet"]) > 2]
    lines.append(f"{len(rows)} in-step strikes; Bullet: a striker touches again in "
                 f"{len(again)}, the cascade in {sum(len(r['cascade']) > 2 for r in rows)}; "
                 f"both in {sum(len(r['cascade']) > 2 for r in again)}")
    gaps_b = [r["bullet"][2]["t_ms"] - r["bullet"][1]["t_ms"] for r in again]
    gaps_c = [r["cascade"][2]["t_ms"] - r["cascade"][1]["t_ms"] for r in rows
              if len(r["cascade"]) > 2]
    if gaps_b and gaps_c:
        lines.append(f"the recontact after the second impact: Bullet {min(gaps_b):.2f}-"
                     f"{max(gaps_b):.2f} ms (median {statistics.median(gaps_b):.2f}), cascade "
                     f"{min(gaps_c):.2f}-{max(gaps_c):.2f} ms (median "
                     f"{statistics.median(gaps_c):.2f})")
    for key in ("staggered_rad_s", "cascade_rad_s", "cascade_frozen_rad_s"):
        if key in rows[0]:
            err = [abs(r[key] - r["omega_meas_rad_s"]) / abs(r["omega_meas_rad_s"]) for r in rows]
            lines.append(f"  {key[:-6]:17s} within 10 %: {sum(e <= 0.1 for e in err)} of "
                         f"{len(err)}, mean |error| {100 * statistics.mean(err):.1f} %")
    for r in rows:
        b = " ".join(f"F{x['finger'] + 1}@{x['t_ms']:.3f}->{x['omega_after_rad_s']:.1f}"
                     for x in r["bullet"])
        c = " ".join(f"{'+'.join(f'F{i + 1}' for i in x['finger'])}@{x['t_ms']:.3f}->"
                     f"{x['omega_after_rad_s']:.1f}" for x in r["cascade"])
        lines.append(f"  {r['theta_deg']:g} deg seed {r['seed']:2d}  dt {r['strike_dt_ms']:+.4f}  "
                     f"measured {r['omega_meas_rad_s']:.2f}\n      Bullet  {b}\n      cascade {c}")
    return "\n".join(lines)


def limits(engine: str) -> str:
    """The strikes alone (the referee's case, phase 0) at theta = 15-55 deg in ``engine``:
    at each run's own inputs, ``cascade`` with the measured stagger, with 1 us of it either
    finger first, and with none (the simultaneous impact, ``coulomb``'s)."""
    from catchplan.validation import referee

    p = referee.referee_params(load())
    got: dict[str, list[float]] = {}

    def wrap(th, ps, t0, t1, fall, el, dt, *a, **k):
        out = PREDICT(th, ps, t0, t1, fall, el, dt, *a, **k)
        got["at"] = [PREDICT(th, ps, t0, t1, fall, el, s, *a, **k)[0]["cascade"]
                     for s in (-1e-6, 0.0, 1e-6)]
        return out

    cyl.predict = wrap
    lines = [f"{engine}: theta, stagger [ms], measured omega, cascade at it; cascade with "
             f"F2 first by 1 us, together, F1 first by 1 us [rad/s]; each first against "
             f"together"]
    try:
        for th in range(15, 60, 5):
            trial = cyl.CylinderTrial(theta=math.radians(th), vision="ideal", engine=engine)
            rec = cyl.run_cylinder(p, trial, until_acted=True).to_json()
            if rec.get("omega_meas_rad_s") is None:
                continue
            f2, both, f1 = got["at"]
            lines.append(f"  {th:2d} deg  {rec['strike_dt_ms']:+.4f}  "
                         f"{rec['omega_meas_rad_s']:6.2f}  "
                         f"{rec['omega_at_contact_rad_s']['cascade']:6.2f};  {f2:6.2f} "
                         f"{both:6.2f} {f1:6.2f};  {100 * (f2 - both) / both:+.1f} % "
                         f"{100 * (f1 - both) / both:+.1f} %")
    finally:
        cyl.predict = PREDICT
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--theta", default="10,20")
    ap.add_argument("--seeds", default="0:16", help="start:stop")
    ap.add_argument("--frozen", action="store_true",
                    help="also the cascade with the elevations held at the first touches'")
    ap.add_argument("--out", type=Path, help="the document of the seeded catches")
    ap.add_argument("--log", type=Path,
                    help="instead: post hoc on a committed log's in-step strikes")
    ap.add_argument("--fine", type=Path,
                    help="instead: a log's strikes cascade misses, and as many it meets, "
                         "run again in pybullet-fine (the document: --out)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--per-theta", type=int, default=0,
                    help="with --fine: instead of the misses and as many hits, this many of "
                         "each theta's in-step strikes, drawn whatever they gave")
    ap.add_argument("--limits", action="store_true",
                    help="instead: the strikes alone at 15-55 deg in --engine, cascade at "
                         "1 us of stagger either way against none")
    ap.add_argument("--engine", default="pybullet", choices=("pybullet", "pybullet-fine"),
                    help="the engine of the seeded catches (a Bullet one: the hooks read its "
                         "contact points)")
    a = ap.parse_args(argv)
    if a.limits:
        print(limits(a.engine))
        return 0
    if a.log is not None:
        print(from_log(a.log))
        return 0
    if a.fine is not None:
        if a.out is None:
            ap.error("--fine needs --out")
        print(fine(a.fine, a.out, a.workers, per_theta=a.per_theta))
        return 0
    if a.out is None:
        ap.error("--out or --log is needed")
    lo, hi = (int(x) for x in a.seeds.split(":"))
    _install()
    rows = [r for th in (float(x) for x in a.theta.split(",")) for s in range(lo, hi)
            if (r := run(th, s, a.frozen, a.engine)) is not None]
    doc = {"command": "python experiments/cylinder_cascade.py " + " ".join(sys.argv[1:]),
           "rows": rows}
    a.out.write_text(json.dumps(doc, indent=1) + "\n")
    print(summary(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
