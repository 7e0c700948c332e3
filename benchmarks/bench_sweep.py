"""Sweep throughput: the same 60 rendered trials with 2 worker processes against 1.

Aim: >= 1.8x on two cores. Then the same trials on a Dask ``LocalCluster`` of 2 worker
processes (if the extra ``catchplan[dask]`` is installed), against the local pool: the
overhead of the distributed path. Each run writes its own log in a temporary folder; the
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


def timed_cluster(jobs, address, folder):
    path = Path(folder) / "dask.jsonl"
    t0 = time.perf_counter()
    sweep.run(jobs, path, scheduler=address)
    wall = time.perf_counter() - t0
    lines, _ = sweep.read_log(path)
    return wall, {(sweep.cell_key(ln["cell"]), ln["trial"]): json.dumps(ln["record"], sort_keys=True)
                  for ln in lines}


def main():
    p = load()
    jobs = sweep.plan_jobs(p, [4.0, 6.0, 8.0], {}, 20, 0, 0.0, "coulomb", "render")
    with tempfile.TemporaryDirectory() as d:
        t1, r1 = timed(jobs, 1, d)
        t2, r2 = timed(jobs, 2, d)
        assert r1 == r2, "the pool's records differ from the serial ones"
        print(f"{len(jobs)} trials: 1 worker {t1:.1f} s, 2 workers {t2:.1f} s")
        print(f"speed-up: {t1 / t2:.2f}x (aim >= 1.8)")
        try:
            from distributed import LocalCluster
        except ImportError:
            print("Dask not installed (pip install 'catchplan[dask]'): no cluster timing")
            return
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster:
            td, rd = timed_cluster(jobs, cluster.scheduler_address, d)
        assert rd == r1, "the cluster's records differ from the serial ones"
        print(f"Dask LocalCluster, 2 workers: {td:.1f} s ({td / t2:.2f}x the local pool)")


if __name__ == "__main__":
    main()
