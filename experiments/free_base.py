"""Probe: the striker's free base joint, and why MuJoCo dropped rested balls.

Until a fix, a ball episode of the knock strategy never servoed the R finger's base
joint: the ready posture put it at 0 and no command named it again, so it swung free
(CHANGELOG, Fixed). At rest between the fingers the ball is then unstable out of the
catch plane: when the hand turns onto its side the base joint's turn grows about 1.6-fold
every 25 ms and carries the ball out. pybullet's ball rests on the plane to the bit, so
its turn starts from almost nothing and is still small when the side window closes (every
pybullet catch was dropped upside down); MuJoCo's rests up to 3 mm off it, and the ball
fell out on its side. That, not the engines' contacts, was most of the 38 % of trials
whose verdicts differed. ``World.reset_joints`` now servoes every joint it puts at rest.

This probe replays chosen trials of a committed sweep log (same seed, set-up, engine)
under variants:

``servoed``
    the code as it is: every joint servoed from the reset on (replays the committed logs
    bit for bit);
``free``
    ``World.reset_joints`` as it was before the fix (it kept only the references of joints
    already servoed, so R_base had none): the bug put back, which replays the logs
    committed before the fix bit for bit (``git show 401a457:figures/...``);
``free-plane``
    ``free``, and at the tick the rest is judged (the hold test's start, before gravity
    turns) the ball put back on the catch plane and both side fingers' base joints at 0;
``free-kick`` / ``servoed-kick``
    at that tick R_base turned by 1 deg.

Usage, from the repository root with the project installed::

    python experiments/free_base.py figures/engines-ball-strategy-mujoco.jsonl \\
        --out figures/free-base-mujoco.json --workers 2 --limit 20

The document holds, per trial, the log's line and every variant's verdict (rests,
caught on its side, held upside down, and R_base [deg] every 25 ms of the hold); the
script prints the counts. It changes nothing in the package.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

from catchplan.validation import episode, sweep
from catchplan.validation.engines.world import World

VARIANTS = ("servoed", "free", "free-plane", "free-kick", "servoed-kick")
#: The side fingers' base joints.
BASES = ("R_base", "L_base")
#: How far a kick turns R_base [rad].
KICK = math.radians(1.0)
#: The code's own methods, kept before any variant replaces them.
JUDGE_TICK, RESET_JOINTS = episode.judge_tick, World.reset_joints


def _at_rest(variant: str, world, body) -> None:
    """What ``variant`` does at the tick the rest is judged."""
    if variant.endswith("-kick"):
        q, _ = world.joint_state(["R_base"])
        world.set_joint("R_base", float(q[0]) + KICK)
    elif variant == "free-plane":
        pos, _, vel, ang = ([float(v) for v in a] for a in world.body_state(body))
        pos[1], vel[1], ang[0], ang[2] = 0.0, 0.0, 0.0, 0.0
        for name in BASES:
            world.set_joint(name, 0.0)
        world.set_body_state(body, pos, vel, ang)


def reset_before_the_fix(self, q: dict[str, float]) -> None:
    """``World.reset_joints`` before the fix: the joints put at ``q``, and the servo
    references of only those joints that had one already (no servo until a command names
    a joint, and none ever named R_base)."""
    had = set(self.servoed())
    RESET_JOINTS(self, q)
    self.release([name for name in q if name not in had])


def _install(variant: str) -> list[float]:
    """Put ``variant``'s hooks in place; the list they fill with R_base [deg] every 25 ms
    of the hold test."""
    turn: list[float] = []
    reset_joints = reset_before_the_fix if variant.startswith("free") else RESET_JOINTS

    def judge_tick(ep, world, body, touches, state, hold):
        go, new = JUDGE_TICK(ep, world, body, touches, state, hold)
        if hold is None and new is not None:
            _at_rest(variant, world, body)
        h = new if new is not None else hold
        if h is not None and round((world.t - h.start) * 1e3) % 25 == 0:
            turn.append(round(math.degrees(float(world.joint_state(["R_base"])[0][0])), 3))
        return go, new

    World.reset_joints = reset_joints
    episode.judge_tick = judge_tick
    return turn


def run(job: tuple[str, dict]) -> dict:
    variant, line = job
    turn = _install(variant)
    try:
        rec = sweep.replay(line)
    finally:
        World.reset_joints, episode.judge_tick = RESET_JOINTS, JUDGE_TICK
    return {"record": rec, "R_base_deg_every_25ms": turn}


def _verdict(rec: dict) -> dict:
    return {k: rec.get(k) for k in ("rests", "caught", "held_inverted", "reason")}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--limit", type=int, default=0, help="only the first N trials")
    a = ap.parse_args(argv)
    lines = sweep.read_log(a.log)[0]
    rested = [i for i, ln in enumerate(lines) if ln["record"].get("rests")]
    if a.limit:
        rested = rested[:a.limit]
    jobs = [(v, i) for i in rested for v in VARIANTS]
    with ProcessPoolExecutor(a.workers) as pool:
        out = list(pool.map(run, [(v, lines[i]) for v, i in jobs], chunksize=5))
    trials: dict[int, dict] = {}
    for (v, i), res in zip(jobs, out):
        t = trials.setdefault(i, {"line": i + 1, "cell": lines[i]["cell"],
                                  "logged": _verdict(lines[i]["record"])})
        t[v] = {**_verdict(res["record"]), "R_base_deg_every_25ms": res["R_base_deg_every_25ms"]}
        if v == "servoed":
            old = lines[i]["record"]  # every field it has (a newer record has more)
            t[v]["replays_the_log"] = sweep.as_logged(res["record"], old) == old
    rows = [trials[i] for i in rested]
    doc = {"log": str(a.log), "kick_deg": math.degrees(KICK), "trials": rows,
           "command": "python experiments/free_base.py " + " ".join(sys.argv[1:])}
    a.out.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"{a.log}: {len(rows)} rested balls; the log replayed bit for bit by `servoed` in "
          f"{sum(r['servoed']['replays_the_log'] for r in rows)}")
    for v in VARIANTS:
        side = sum(bool(r[v]["caught"]) for r in rows)
        inv = sum(bool(r[v]["held_inverted"]) for r in rows)
        print(f"  {v:13s} held on its side {side:3d}, upside down {inv:3d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
