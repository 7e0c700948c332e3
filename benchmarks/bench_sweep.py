"""Sweep throughput: the same 30 rendered trials with 2 worker processes against 1, in two
rounds (1 worker, 2 workers, 1, 2), so that the machine's drift (its speed moves by up to
2x within minutes) shows as a spread between the rounds instead of one misleading ratio.

Aim: >= 1.8x on two cores. Then the same trials on a Dask ``LocalCluster`` of 2 worker
processes (if the extra ``catchplan[dask]`` is installed), against the local pool: the
overhead of the distributed path. Each run writes its own log in a temporary folder; the
logs must hold the same records (checked, so a fast wrong answer does not count).
"""

import json
import tempfile
import time
from pathlib import Path

import catchplan

catchplan.pin_numerics()  # before numpy loads: the committed records' kernels (catchplan/_numerics.py)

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


def timed_cluster(jobs, address, folder):
    path = Path(folder) / "dask.jsonl"
    t0 = time.perf_counter()
    sweep.run(jobs, path, scheduler=address)
    wall = time.perf_counter() - t0
    lines, _ = sweep.read_log(path)
    return wall, {(sweep.cell_key(ln["cell"]), ln["trial"]): json.dumps(ln["record"], sort_keys=True)
                  for ln in lines}


def main(rounds: int = 2):
    p = load()
    jobs = sweep.plan_jobs(p, [4.0, 6.0, 8.0], {}, 10, 0, 0.0, "coulomb", "render")
    ratios, t2s = [], []
    with tempfile.TemporaryDirectory() as d:
        for r in range(rounds):
            t1, r1 = timed(jobs, 1, d)
            t2, r2 = timed(jobs, 2, d)
            assert r1 == r2, "the pool's records differ from the serial ones"
            ratios.append(t1 / t2)
            t2s.append(t2)
            print(f"round {r + 1}, {len(jobs)} trials: 1 worker {t1:.1f} s, 2 workers {t2:.1f} s "
                  f"({t1 / t2:.2f}x)")
        print(f"speed-up: {min(ratios):.2f}-{max(ratios):.2f}x over {rounds} rounds (aim >= 1.8)")
        try:
            from distributed import LocalCluster
        except ImportError:
            print("Dask not installed (pip install 'catchplan[dask]'): no cluster timing")
            return
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster:
            td, rd = timed_cluster(jobs, cluster.scheduler_address, d)
            t2, _ = timed(jobs, 2, d)
        assert rd == r1, "the cluster's records differ from the serial ones"
        print(f"Dask LocalCluster, 2 workers: {td:.1f} s ({td / t2:.2f}x the local pool, "
              f"timed right after it: {t2:.1f} s)")


if __name__ == "__main__":
    main()
