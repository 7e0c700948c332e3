"""Probe: why pybullet drops cylinders that MuJoCo holds -- the landing's spin.

The engines' cylinder verdicts differ in 23 of 240 trials (``figures/engines-cylinder-
ENGINE.jsonl``, ideal vision, the same seeds), 14 of them pybullet's losses after a plain
close at theta = 0-10 deg. A trace of one (seed 1548704829, theta = 0) shows the cause: the
cylinder lands level on the palm at 4.5 m/s and pybullet sends it up tipping at 25 rad/s
about the horizontal across its axis, and it tips off the palm; MuJoCo's bounces level.

Two parts:

``drops``
    The cylinder alone, level, at 4.45 m/s onto a fixed box of the palm's size and the
    hand's material, no gravity, no hand: each engine, axis angle theta = 0, 10, 20 deg,
    the centre 0-30 mm along the axis from the box's centre. A rigid level landing with
    its centre over the support has no reason to tip (each point of the contact line
    separates alike); the table gives the tipping spin right after the bounce, and for
    pybullet the number of contact points it reported in the first step that touched.
``trials``
    Every trial of the committed logs replayed (same seed and set-up, checked to give the
    logged record), the tipping spin read the tick after the cylinder's first touch of
    the palm, beside the verdicts: each engine's log, and ``engines-cylinder-pybullet-
    tiled.jsonl``, the same sweep in ``pybullet-tiled`` (the palm's collision in strips).

Found (``figures/cylinder-landing.json``): alone, Bullet reports one contact point in the
first touching step and the cylinder tips in proportion to its centre's distance from it
(0 at the box's centre, 8.4 rad/s at 10 mm, 23.5 at 30 mm, where the catches land); MuJoCo's
lands level (0.02 rad/s at most). In the catches at 0-10 deg (plain closes, 80 trials an
engine) pybullet's cylinder leaves the palm's first touch tipping at a median 20 rad/s and
MuJoCo's at 0.0; pybullet catches 66 of 80, MuJoCo 80. From 20 deg on the closing fingers
turn the cylinder before it lands, in both engines.

Usage, from the repository root with the project installed::

    python experiments/cylinder_landing.py --out figures/cylinder-landing.json --workers 2

It prints both parts' tables and writes them to ``--out``; it changes nothing in the
package.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan.params import load
from catchplan.validation import episode, sweep
from catchplan.validation import hand as hand_mod
from catchplan.validation.engines import open_world
from catchplan.validation.targets.cylinder import body as cylinder_body

import numpy as np  # noqa: E402  (after catchplan)

ENGINES = ("pybullet", "mujoco")
#: The logs whose trials are replayed: each engine's, and pybullet's with the palm in strips.
LOGGED = (*ENGINES, "pybullet-tiled")
#: The landing speed of the catches [m/s] (1 m drop, 4.4-4.5 m/s at the palm).
SPEED = 4.45
THETAS = (0.0, 10.0, 20.0)
#: The centre's offsets along the axis from the box's centre [mm]; the catches land about
#: 30 mm off the palm's centre (the grasp lies between the side fingers and the middle one).
OFFSETS_MM = (0.0, 2.0, 5.0, 10.0, 30.0)
LOGS = {e: Path(f"figures/engines-cylinder-{e}.jsonl") for e in LOGGED}


def tip_spin(world, body) -> float:
    """The cylinder's angular velocity about the horizontal across its axis [rad/s] (the
    tipping; its sign follows the axis's)."""
    _, orn, _, ang = world.body_state(body)
    axis = world.rotation(orn)[:, 2]
    across = np.cross(axis, [0.0, 0.0, 1.0])
    return float(np.asarray(ang, float) @ (across / np.linalg.norm(across)))


def drop(job: tuple[str, float, float]) -> dict:
    """One bare level drop onto a palm-sized box (part ``drops``)."""
    engine, theta_deg, dx_mm = job
    p = load()
    with open_world(p, engine) as w:
        px, py, pz = hand_mod.palm_size(hand_mod.spec_from(p))
        w.set_gravity((0.0, 0.0, 0.0))
        w.add_plate((0.0, 0.5, 0.0), (px / 2, py / 2, pz / 2))
        q = w.quaternion_from_euler((0.0, math.pi / 2, math.radians(theta_deg)))
        body = w.add_body(cylinder_body(w.p, (dx_mm * 1e-3, 0.5, pz / 2 + p.cylinder.radius + 5e-4), q,
                              (0.0, 0.0, -SPEED)))
        first, points = None, None
        for k in range(400 * w.substeps):
            w.physics_step()  # one sub-step
            v = w.body_state(body)[2]
            if first is None and v[2] > -SPEED + 0.05:  # the first sub-step that touched
                first = k
                if engine == "pybullet":
                    points = len(w.pb.getContactPoints(bodyA=body, physicsClientId=w.client))
            if first is not None and k > first + 8 * w.substeps and v[2] > 0:
                break
        return {"engine": engine, "theta_deg": theta_deg, "offset_mm": dx_mm,
                "restitution": round(float(v[2]) / SPEED, 4),
                "tip_spin_rad_s": round(abs(tip_spin(w, body)), 3),
                "first_contact_points": points}


def replay(job: tuple[str, int, dict]) -> dict:
    """One logged trial replayed, the tipping spin read the tick after the first palm touch
    (part ``trials``)."""
    engine, index, line = job
    judge = episode.judge_tick
    seen: dict = {}

    def judge_tick(ep, world, body, touches, state, hold):
        if "spin" not in seen and any(name == "palm" for _, name in (touches or [])):
            seen["spin"] = round(abs(tip_spin(world, body)), 3)
            seen["t_ms"] = round(world.t * 1e3, 3)
        return judge(ep, world, body, touches, state, hold)

    episode.judge_tick = judge_tick
    try:
        rec = sweep.replay(line)
    finally:
        episode.judge_tick = judge
    old = line["record"]
    return {"engine": engine, "line": index + 1, "cell": line["cell"], "trial": line["trial"],
            "caught": rec["caught"], "reason": rec["reason"],
            "replays_the_log": sweep.as_logged(rec, old) == old,
            "landing_tip_spin_rad_s": seen.get("spin"), "landing_t_ms": seen.get("t_ms")}


def _key(r: dict) -> tuple:
    return json.dumps(r["cell"], sort_keys=True), r["trial"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--limit", type=int, default=0, help="only the first N trials per log")
    a = ap.parse_args(argv)
    drops = [(e, th, dx) for e in ENGINES for th in THETAS for dx in OFFSETS_MM]
    jobs = []
    for e in LOGGED:
        lines = sweep.read_log(LOGS[e])[0]
        if a.limit:
            lines = lines[:a.limit]
        jobs += [(e, i, ln) for i, ln in enumerate(lines)]
    with ProcessPoolExecutor(a.workers) as pool:
        drop_rows = list(pool.map(drop, drops))
        trial_rows = list(pool.map(replay, jobs, chunksize=4))
    print("bare level drops at 4.45 m/s onto a palm-sized box: |tipping spin| after the "
          "bounce [rad/s] (pybullet: contact points in the first touching step)")
    for r in drop_rows:
        pts = "" if r["first_contact_points"] is None else f"  points {r['first_contact_points']}"
        print(f"  {r['engine']:9s} theta {r['theta_deg']:4.0f}  offset {r['offset_mm']:4.1f} mm"
              f"  e {r['restitution']:.3f}  spin {r['tip_spin_rad_s']:6.2f}{pts}")
    by = {e: {_key(r): r for r in trial_rows if r["engine"] == e} for e in LOGGED}
    print(f"\nreplayed to the logged record: {sum(r['replays_the_log'] for r in trial_rows)} "
          f"of {len(trial_rows)}")
    summary = []
    for bullet in ("pybullet", "pybullet-tiled"):
        both = sorted(set(by[bullet]) & set(by["mujoco"]))
        groups: dict[str, list[tuple[float, float]]] = {}
        for k in both:
            pb_, mj = by[bullet][k], by["mujoco"][k]
            name = ("both caught" if pb_["caught"] and mj["caught"] else
                    f"{bullet} only lost" if mj["caught"] else
                    "MuJoCo only lost" if pb_["caught"] else "both lost")
            groups.setdefault(name, []).append((pb_["landing_tip_spin_rad_s"],
                                                mj["landing_tip_spin_rad_s"]))
        print(f"{bullet} against MuJoCo, {len(both)} trials in both logs")
        for name, pairs in sorted(groups.items()):
            row = {"against": bullet, "verdicts": name, "trials": len(pairs)}
            for i, e in enumerate((bullet, "mujoco")):
                xs = [x[i] for x in pairs if x[i] is not None]
                row[e] = {"median": round(statistics.median(xs), 2) if xs else None,
                          "max": round(max(xs), 2) if xs else None,
                          "over_5_rad_s": sum(x > 5.0 for x in xs), "landed": len(xs)}
            summary.append(row)
            print(f"  {name:26s} {len(pairs):4d} trials; landing tip spin, median (max), "
                  f"> 5 rad/s: " + "; ".join(f"{e} {row[e]['median']} ({row[e]['max']}), "
                                             f"{row[e]['over_5_rad_s']}"
                                             for e in (bullet, "mujoco")))
    doc = {"command": "python experiments/cylinder_landing.py " + " ".join(sys.argv[1:]),
           "landing_speed_m_s": SPEED, "drops": drop_rows, "summary": summary,
           "trials": trial_rows}
    a.out.write_text(json.dumps(doc, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
