"""Running a sweep's jobs: serially, in a local process pool or on a Dask cluster, each
finished trial appended to the log by this process alone.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any


from catchplan.errors import OutOfReach


from . import jobs
from .jobs import Job, SweepError, job_from_line, job_trial
from .log import _json_default, read_log


def _run_job(job: Job) -> dict:
    """Run one trial (in whatever process) and return its log line as a dict."""
    p, trial = job_trial(job)
    try:
        rec = jobs.sim_target(job.target).run(p, trial).to_json()
    except OutOfReach as exc:  # an unreachable cell is a result; other errors are bad input
        rec = {"seed": job.seed, "caught": False, "reachable": False, "reason": str(exc)}
    from catchplan.versions import versions

    return {"cell": job.cell, "trial": job.trial, "seed": job.seed, "record": rec,
            "setup": job.setup(), "versions": versions()}


def replay(line: dict, engine: str | None = None) -> dict:
    """The record the job of a log line gives when it is run again now (compare it with
    ``line["record"]`` by :func:`as_logged`: same seed, same set-up, same record), or in
    another ``engine`` (an experiment: the same trial there)."""
    job = job_from_line(line)
    if engine is not None:
        job = dataclasses.replace(job, engine=engine)
    warn_other_numerics(line)
    return _run_job(job)["record"]


def warn_other_numerics(line: dict) -> None:
    """A :class:`RuntimeWarning` where this process computes with other numerics than the
    line was made with (a script that imported numpy before
    :func:`catchplan.pin_numerics`): its replay may then differ in the last bits, and a
    trial amplifies them."""
    import warnings

    from catchplan import _numerics

    logged = (line.get("versions") or {}).get("numerics")
    here = _numerics.current()
    if logged is not None and logged != here:
        warnings.warn(f"this process's numerics are {here!r}, the line's {logged!r}: its "
                      "replay may not give the logged record bit for bit (call "
                      "catchplan.pin_numerics() before numpy is imported)", RuntimeWarning,
                      stacklevel=3)


def run(jobs: list[Job], path: Path, workers: int = 1,
        progress: Callable[[int, int, int], None] | None = None,
        scheduler: str | None = None, pool=None) -> int:
    """Run ``jobs``, appending each finished trial to the log at ``path``; returns how many
    were run. ``progress(done, total, caught)`` after each.

    ``workers`` > 1 runs them in a local process pool (``pool``, one of
    :func:`worker_pool`, where several runs share it); ``scheduler`` (an address such as
    ``tcp://10.0.0.5:8786``) on a Dask distributed cluster (the optional extra
    ``catchplan[dask]``). Either way only this process writes the log."""
    client = None
    if scheduler is not None:
        try:
            from distributed import Client
            from distributed import as_completed as dask_completed
        except ImportError:
            raise SweepError("--scheduler needs Dask: pip install 'catchplan[dask]'") from None
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise SweepError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
        try:
            _refuse_other_numerics(client, scheduler)
        except BaseException:
            client.close()
            raise
    _, good = read_log(path)
    with open(path, "ab") as fh:
        if fh.tell() != good:  # drop a torn last line before appending
            fh.truncate(good)
            fh.seek(good)
        done = caught = 0

        def write(line: dict) -> None:
            nonlocal done, caught
            fh.write((json.dumps(line, allow_nan=False, default=_json_default) + "\n").encode())
            fh.flush()
            os.fsync(fh.fileno())
            done += 1
            caught += bool(line["record"].get("caught"))
            if progress is not None:
                progress(done, len(jobs), caught)

        if client is not None:
            with client:
                futures = client.map(_run_job, jobs, pure=False)
                for f in dask_completed(futures):
                    write(f.result())
        elif pool is not None:
            _run_on(pool, jobs, write)
        elif workers <= 1:
            for job in jobs:
                write(_run_job(job))
        else:
            with worker_pool(workers) as own:
                _run_on(own, jobs, write)
    return done


def worker_numerics() -> str:
    """This process's numerics (:func:`catchplan._numerics.current`), run on each worker."""
    from catchplan import _numerics

    return _numerics.current()


def _refuse_other_numerics(client, scheduler: str) -> None:
    """SweepError, in one line, where a cluster's worker computes with other numerics than
    this process (its numpy loaded before catchplan could pin its kernels): its records
    would not replay here. Checked on every worker before any job runs."""
    from catchplan import _numerics

    states = client.run(worker_numerics)
    here = _numerics.current()
    other = sorted(a for a, s in states.items() if s != here)
    if not states:
        raise SweepError(f"--scheduler {scheduler}: the cluster has no worker")
    if other:
        got = states[other[0]]
        raise SweepError(f"--scheduler {scheduler}: {len(other)} of {len(states)} workers "
                         f"compute with other numerics ({got!r}, here {here!r}), "
                         f"so their records would not replay; start the workers with "
                         f"{_numerics.environment()} in their environment (numpy loads "
                         f"before catchplan can pin it there)")


@contextmanager
def worker_pool(workers: int) -> Iterator[Any]:
    """A local pool of ``workers`` spawned processes, for one run or several (a design's
    rounds share one, so its workers start once); None for one worker (the jobs run in
    this process). If this process is interrupted (Ctrl-C, or SIGTERM, which the command
    line turns into the same), the queued jobs are cancelled and the workers ended at once;
    if it is killed outright, each worker ends with it (``_die_with_parent``)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    if workers <= 1:
        yield None
        return
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                               initializer=_die_with_parent)
    try:
        yield pool
    except BaseException:
        procs = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            proc.terminate()
        for proc in procs:
            proc.join(5)
        raise
    pool.shutdown(wait=True)


def _run_on(pool, jobs: list[Job], write: Callable[[dict], None]) -> None:
    """The jobs in ``pool``, each line written as its trial finishes."""
    from concurrent.futures import as_completed

    futures = [pool.submit(_run_job, j) for j in jobs]
    for f in as_completed(futures):
        write(f.result())


def _die_with_parent() -> None:
    """In a pool worker: ask the kernel to end this process when its parent dies (Linux's
    PR_SET_PDEATHSIG), so a SIGKILLed sweep leaves no worker running; elsewhere nothing."""
    import ctypes
    import multiprocessing as mp
    import signal
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGTERM))  # PR_SET_PDEATHSIG
    except OSError:
        return
    parent = mp.parent_process()
    if parent is not None and os.getppid() != parent.pid:  # it died before the prctl
        os._exit(1)
