"""Monte Carlo sweeps of a target's catches: cells, derived seeds, an append-only JSON Lines
log that a rerun resumes, a local process pool or a Dask cluster, and what the log says.

One concern a module:

* :mod:`.jobs` -- cells, derived seeds, jobs and the set-up a log resumes under;
* :mod:`.log` -- the log's format, its reader, its lock, and replayed records;
* :mod:`.pool` -- running jobs serially, in a pool or on a cluster, writing the log;
* :mod:`.analysis` -- each cell's summary, model errors, strategy against control.

The names callers use are here as well (``sweep.run``, ``sweep.read_log``, ...).
"""

from .analysis import compare, compare_logs, model_errors, summarize
from .jobs import (LEGACY_TARGET, MAX_TRIALS, Job, SweepError, cell_key, cells, derive_seed,
                   job_from_line, job_trial, jobs_for_cells, plan_jobs, same_setup, sim_target)
from .log import (LINE_START, PER_MODEL, added_since, as_logged, line_target, locked, read_log,
                  unique)
from .pool import replay, run, worker_pool

__all__ = ["LEGACY_TARGET", "LINE_START", "MAX_TRIALS", "PER_MODEL", "Job", "SweepError",
           "added_since", "as_logged", "cell_key", "cells", "compare", "compare_logs",
           "derive_seed", "job_from_line", "job_trial", "jobs_for_cells", "line_target", "locked",
           "model_errors", "plan_jobs", "read_log", "replay", "run", "same_setup", "sim_target",
           "summarize", "unique", "worker_pool"]
