"""Sweep throughput: the same 60 rendered trials with 2 worker processes against 1.

Aim: >= 1.8x on two cores. Each run writes its own log in a temporary folder; the two
logs must hold the same records (checked, so a fast wrong answer does not count).
"""

import json
import tempfile
import time
from pathlib import Path

from catchplan.params import load
from catchplan.validation import sweep


def timed(jobs, workers, folder):
    path = Path(folder) / f"w{workers}.jsonl"
    t0 = time.perf_counter()
    sweep.run(jobs, path, workers=workers)
    wall = time.perf_counter() - t0
    lines, _ = sweep.read_log(path)
    recs = {(sweep.cell_key(ln["cell"]), ln["trial"]): json.dumps(ln["record"], sort_keys=True)
            for ln in lines}
    return wall, recs


def main():
    p = load()
    jobs = sweep.plan_jobs(p, [4.0, 6.0, 8.0], {}, 20, 0, 0.0, "coulomb", "render")
    with tempfile.TemporaryDirectory() as d:
        t1, r1 = timed(jobs, 1, d)
        t2, r2 = timed(jobs, 2, d)
    assert r1 == r2, "the pool's records differ from the serial ones"
    print(f"{len(jobs)} trials: 1 worker {t1:.1f} s, 2 workers {t2:.1f} s")
    print(f"speed-up: {t1 / t2:.2f}x (aim >= 1.8)")


if __name__ == "__main__":
    main()
