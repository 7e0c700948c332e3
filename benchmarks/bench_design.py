"""A ball design under a scattered drop on 2 workers: sequential screening (rounds of
``--round-trials``, losers dropped beyond chance) against the fixed count of the same grid,
measured in one run, with the trials each ran and whether they chose alike.

    python benchmarks/bench_design.py [--D 2:8:2] [--alphas -30:20:10] [--screen-trials 10]
        [--round-trials 2] [--trials 10] [--scatter 0.005]
        [--conditions NAME] [--set KEY=VALUE ...]

``--conditions realistic --set hand.pad_width=0.02 --trials 40`` is the realistic drop's
design (5 mm in and across the plane) of the hand that catches under it, with 40
confirming trials a D; ``--conditions`` replaces ``--scatter``.

The confirmation is the same in both (the same choices confirm on the same seeds), so the
ratio is the screening's; the wall times include it.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXE = Path(sys.executable).with_name("catchplan")


def design(folder: Path, args, *rule: str) -> tuple[float, dict, int]:
    """Wall time, the JSON output and the screening trials of one design."""
    out = folder / "s.toml"
    cmd = [str(EXE), "design", "--target", "ball", "--D", args.D, "--alphas", args.alphas,
           "--screen-trials", str(args.screen_trials), "--trials", str(args.trials),
           "--seed", "1", "--workers", "2", *_setup(args),
           "--format", "json", "--out", str(out), *rule]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    screened = sum(1 for _ in open(folder / "s.screen.jsonl"))
    return wall, json.loads(r.stdout), screened


def _setup(args) -> list[str]:
    """The design's conditions and set-up flags."""
    cond = (["--conditions", args.conditions] if args.conditions
            else ["--set", f"drop.scatter={args.scatter}"])
    return [*cond, *(x for kv in args.set for x in ("--set", kv))]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--D", default="2:8:2")
    ap.add_argument("--alphas", default="-30:20:10")
    ap.add_argument("--screen-trials", type=int, default=10)
    ap.add_argument("--round-trials", type=int, default=2)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--scatter", type=float, default=0.005)
    ap.add_argument("--conditions", default="", help="a named condition set (replaces --scatter)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a set-up parameter, as for catchplan design")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        (Path(d) / "fixed").mkdir()
        (Path(d) / "seq").mkdir()
        tf, fixed, nf = design(Path(d) / "fixed", a, "--screening", "fixed")
        ts, seq, ns = design(Path(d) / "seq", a, "--round-trials", str(a.round_trials))
    pick = [{k: c[k] for k in ("D_cm", "alpha_d_deg")} for c in fixed["choices"]]
    same = pick == [{k: c[k] for k in ("D_cm", "alpha_d_deg")} for c in seq["choices"]]
    cond = f"conditions {a.conditions}" if a.conditions else f"drop.scatter {a.scatter} m"
    extra = "".join(f", {kv}" for kv in a.set)
    print(f"ball design, D {a.D} cm, alpha_d {a.alphas} deg, {cond}{extra}, "
          f"{a.screen_trials} screening trials at most, {a.trials} confirming, 2 workers")
    print(f"fixed screening: {nf} trials, {tf:.0f} s")
    print(f"sequential (rounds of {a.round_trials}): {ns} trials, {ts:.0f} s; "
          f"fixed / sequential = {tf / ts:.2f}x wall, {nf / ns:.2f}x trials; "
          f"same choice: {'yes' if same else 'NO'}")
    print("choices: " + ", ".join(f"{c['D_cm']:g} cm -> {c['alpha_d_deg']:g} deg"
                                  for c in seq["choices"]))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
