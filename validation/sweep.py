"""Monte Carlo sweeps of the ball and cylinder catches: cells, derived seeds, an
append-only JSON Lines log that a rerun resumes, and a local process pool.

A *cell* is one value of the target's axis (the ball's ``D_cm``, the cylinder's
``theta_deg``: :attr:`catchplan.targets.Target.axis`) and one value of every varied
quantity (a parameter key such as ``vision.noise_px``, or one of the target's own
quantities, :attr:`.simtarget.SimTarget.specials`: ``q1d_offset`` and ``alpha_d`` in
degrees for the ball, ``strike_offset_ms`` for the cylinder). Trial ``i`` of a cell gets the seed
``derive_seed(seed, cell, i)`` -- a function of the sweep's seed, the cell's own values
and ``i`` only -- so a cell's trials are the same whatever else the sweep holds, and the
same whether they run in one process or in a pool.

The log holds one finished trial per line and nothing else
(``{"cell": ..., "trial": i, "seed": s, "record": ...}``), each line flushed and synced to
disk as it is written, by the parent process alone. A rerun of the same command reads the
log, drops a torn last line (a kill mid-write), and runs only what is missing.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import itertools
import json
import math
import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from catchplan import params as params_mod
from catchplan import stats
from catchplan.errors import CatchplanError, OutOfReach
from catchplan.params import Params
from catchplan.targets import TARGETS

from .engines import DEFAULT_ENGINE, LEGACY_ENGINE


#: The most trials one sweep plans (checked before any is allocated).
MAX_TRIALS = 1_000_000
#: The target of the logs written before a line's set-up named its target.
LEGACY_TARGET = "ball"


class SweepError(CatchplanError):
    """A sweep that cannot run or resume as asked."""


def cell_key(cell: dict) -> str:
    """Canonical text of a cell (sorted keys, values rounded to 12 digits)."""
    return json.dumps({k: round(float(v), 12) for k, v in sorted(cell.items())},
                      sort_keys=True, separators=(",", ":"))


def derive_seed(seed: int, cell: dict, trial: int) -> int:
    """The seed of trial ``trial`` of ``cell`` in a sweep seeded ``seed`` (31 bits)."""
    digest = hashlib.sha256(f"{int(seed)}|{cell_key(cell)}|{int(trial)}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


def cells(Ds_cm: Sequence[float], vary: dict[str, Sequence[float]],
          first: str = "D_cm") -> list[dict]:
    """Every combination of the axis values (named ``first``: the target's axis key, in its
    unit) and the varied values, that first."""
    names = list(vary)
    out = []
    for D in Ds_cm:
        for combo in itertools.product(*(vary[n] for n in names)):
            out.append({first: float(D), **{n: float(v) for n, v in zip(names, combo)}})
    return out


@dataclass(frozen=True)
class Job:
    """One trial to run: everything a worker needs (picklable)."""

    cell: dict
    trial: int
    seed: int
    params: dict  # flat SI parameter values
    preset: str
    alpha_d: float
    model: str
    vision: str
    target: str = LEGACY_TARGET
    engine: str = LEGACY_ENGINE

    def setup(self) -> dict:
        """What must match for a log to be resumed: everything but the cell and trial."""
        out = {"preset": self.preset, "alpha_d_deg": math.degrees(self.alpha_d),
               "model": self.model, "vision": self.vision,
               "params": {k: (str(v) if math.isinf(v) else v) for k, v in self.params.items()}}
        if self.target != LEGACY_TARGET:  # such logs keep the set-up they were written with
            out["target"] = self.target
        if self.engine != LEGACY_ENGINE:  # likewise: logs from before the second engine
            out["engine"] = self.engine
        return out


def sim_target(name: str):
    """The simulator's side of target ``name`` (:data:`.targets.SIM_TARGETS`)."""
    from .targets import SIM_TARGETS

    return SIM_TARGETS.get(name)


def job_trial(job: Job):
    """The parameters and the trial of a job: the set-up's parameters, the cell's varied
    parameter keys over them, the target's own varied quantities in the trial."""
    target = sim_target(job.target)
    p = params_mod.load(job.preset, overrides=job.params)
    own = (TARGETS.get(job.target).axis.key, *target.specials)
    over = {k: v for k, v in job.cell.items() if k not in own}
    if over:
        p = p.replace(over, source="set", note="sweep cell")
    return p, dataclasses.replace(target.from_cell(job.cell, job), engine=job.engine)


def job_from_line(line: dict) -> Job:
    """The job that wrote a log line (to replay it)."""
    s = line["setup"]
    params = {k: float(v) for k, v in s["params"].items()}
    return Job(line["cell"], int(line["trial"]), int(line["seed"]), params, s["preset"],
               math.radians(s["alpha_d_deg"]), s["model"], s["vision"], s.get("target", LEGACY_TARGET),
               s.get("engine", LEGACY_ENGINE))


def _run_job(job: Job) -> dict:
    """Run one trial (in whatever process) and return its log line as a dict."""
    p, trial = job_trial(job)
    try:
        rec = sim_target(job.target).run(p, trial).to_json()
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
    return _run_job(job)["record"]


#: A record's fields that hold a value per registered model (a model registered after a
#: record was written adds its own value to each).
PER_MODEL = ("alpha_at_contact_deg", "alpha_at_finger_deg", "omega_at_contact_rad_s",
             "omega_pred_rad_s", "impulse_pred_N_s", "omega_from_impulse_rad_s")


def as_logged(got: dict, logged: dict) -> dict:
    """``got`` cut to what ``logged`` holds: the fields records gained after ``logged`` was
    written left out, and the per-model fields (:data:`PER_MODEL`) cut to the models it
    has. Records grow, never change (docs/design.md): a record replays when
    ``as_logged(got, logged) == logged``, every committed field and every older model's
    value bit for bit."""
    out = {k: v for k, v in got.items() if k in logged}
    for key in _per_model(got, logged):
        out[key] = {m: got[key][m] for m in logged[key] if m in got[key]}
    return out


def added_since(got: dict, logged: dict) -> list[str]:
    """What ``got`` holds that ``logged`` does not: new fields, and ``field.model`` for
    each model's value new to a per-model field."""
    out = [k for k in got if k not in logged]
    for key in _per_model(got, logged):
        out += [f"{key}.{m}" for m in got[key] if m not in logged[key]]
    return out


def _per_model(got: dict, logged: dict) -> list[str]:
    """The per-model fields (:data:`PER_MODEL`) both records hold as a value per model."""
    return [k for k in PER_MODEL if isinstance(logged.get(k), dict) and isinstance(got.get(k), dict)]


#: How every log line starts (``json.dumps`` of a line dict): a last line without its
#: newline is a torn trial only if it begins so.
LINE_START = b'{"cell": '


def read_log(path: Path) -> tuple[list[dict], int]:
    """The complete lines of a log and the byte length they occupy.

    A last line without its newline that begins like a trial line is a write torn by a
    kill: it is not counted (and a resumed sweep drops it). Anything else that is not a
    finished trial -- a foreign file, a hand-edited line, a field of the wrong type -- is
    refused with :class:`SweepError`; nothing then writes to the file.
    """
    if not path.exists():
        return [], 0
    if not path.is_file():
        raise SweepError(f"{path}: not a regular file, so not a sweep log")
    data = path.read_bytes()
    lines: list[dict] = []
    good = 0
    for raw in data.splitlines(keepends=True):
        if not raw.endswith(b"\n"):
            if raw.startswith(LINE_START) or LINE_START.startswith(raw):
                break
            raise SweepError(f"{path}: line {len(lines) + 1} is not a trial; not a sweep log "
                             f"(left untouched)")
        try:
            line = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError):
            line = None
        why = _not_a_trial(line)
        if why:
            raise SweepError(f"{path}: line {len(lines) + 1} is not a finished trial ({why}); "
                             f"not a sweep log, or edited (left untouched)")
        lines.append(line)
        good += len(raw)
    return lines, good


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _not_a_trial(line) -> str:
    """Why a parsed log line is not a finished trial ("" if it is one)."""
    if not isinstance(line, dict):
        return "not a JSON object"
    cell = line.get("cell")
    if not isinstance(cell, dict) or not cell or not all(_number(v) for v in cell.values()):
        return "its cell is not a set of numbers"
    for key in ("trial", "seed"):
        v = line.get(key)
        if not isinstance(v, int) or isinstance(v, bool) or v < 0:
            return f"its {key} is not a whole number"
    rec = line.get("record")
    if not isinstance(rec, dict) or not isinstance(rec.get("caught"), bool):
        return "its record has no caught: true/false"
    setup = line.get("setup")
    if not isinstance(setup, dict) or not isinstance(setup.get("params"), dict):
        return "it has no set-up"
    return ""


def unique(lines: Sequence[dict]) -> list[dict]:
    """The lines with each (cell, trial) once, the first kept (two writers on one log, or a
    file joined from two, would otherwise count a trial twice)."""
    seen, out = set(), []
    for ln in lines:
        key = (cell_key(ln["cell"]), int(ln["trial"]))
        if key not in seen:
            seen.add(key)
            out.append(ln)
    return out


@contextlib.contextmanager
def locked(path: Path) -> Iterator[None]:
    """Hold the log's writer lock (``filelock``, beside the log as ``LOG.lock``) for the
    duration: a second sweep on the same log is refused in one line instead of writing
    every trial twice. The empty lock file stays (deleting it while another process may
    be opening it would let two writers in)."""
    from filelock import FileLock, Timeout

    lock = FileLock(f"{path}.lock")
    try:
        lock.acquire(timeout=0)
    except Timeout:
        raise SweepError(f"{path}: another sweep is writing this log; wait for it to finish "
                         f"or give another --out") from None
    except OSError as exc:
        raise SweepError(f"{path}: cannot lock the log ({exc.strerror or exc})") from None
    try:
        yield
    finally:
        lock.release()


def plan_jobs(p: Params, Ds_cm, vary, trials: int, seed: int, alpha_d: float, model: str,
              vision: str, log: Sequence[dict] = (), target: str = LEGACY_TARGET,
              per_value: Callable[[float], dict] | None = None,
              engine: str = DEFAULT_ENGINE) -> list[Job]:
    """The jobs of a sweep that the ``log`` lines do not already hold (``Ds_cm``: the
    cylinder's axis angles [deg] for ``target="cylinder"``). ``per_value(value)`` adds a
    strategy's own quantities to each cell at that axis value. Raises SweepError if the
    log was made by a different set-up (target, parameters, model, alpha_d, vision, seed)."""
    n = len(Ds_cm) * math.prod(len(v) for v in vary.values()) * trials
    if n > MAX_TRIALS:
        raise SweepError(f"the grid has {n} trials; at most {MAX_TRIALS} in one sweep (split it "
                         f"into several logs)")
    axis = TARGETS.get(target).axis.key
    grid = cells(Ds_cm, vary, axis)
    if per_value is not None:
        grid = [{**c, **per_value(c[axis])} for c in grid]
    return jobs_for_cells(p, grid, trials, seed, alpha_d, model, vision, log, target, engine)


def jobs_for_cells(p: Params, grid: Sequence[dict], trials: int, seed: int, alpha_d: float,
                   model: str, vision: str, log: Sequence[dict] = (),
                   target: str = LEGACY_TARGET, engine: str = DEFAULT_ENGINE) -> list[Job]:
    """The jobs of the cells ``grid`` (any cells, not only a product) that the ``log`` lines
    do not already hold; SweepError if the log was made by a different set-up."""
    flat = p.as_dict()
    done = set()
    for ln in log:
        done.add((cell_key(ln["cell"]), int(ln["trial"])))
    jobs = []
    for cell in grid:
        key = cell_key(cell)
        for i in range(trials):
            if (key, i) not in done:
                jobs.append(Job(cell, i, derive_seed(seed, cell, i), flat, p.preset,
                                alpha_d, model, vision, target, engine))
    if log:
        want = json.loads(json.dumps(Job({}, 0, 0, flat, p.preset, alpha_d, model, vision,
                                         target, engine).setup()))
        defaults = _preset_params(p.preset)
        for n, ln in enumerate(log, 1):
            if not same_setup(ln.get("setup"), want, defaults) \
                    or ln["seed"] != derive_seed(seed, ln["cell"], ln["trial"]):
                raise SweepError(f"line {n} of the log was written by a sweep with other "
                                 f"parameters, target, model, alpha, vision, engine or seed; give a "
                                 f"new --out file to start afresh")
    return jobs


def _preset_params(preset: str) -> dict:
    """A preset's parameters as a log's set-up holds them."""
    if preset not in params_mod.preset_names():
        return {}
    flat = params_mod.load(preset).as_dict()
    return json.loads(json.dumps(Job({}, 0, 0, flat, preset, 0.0, "", "").setup()))["params"]


def same_setup(got: dict | None, want: dict, defaults: dict | None = None) -> bool:
    """Whether a log's set-up ``got`` is the set-up ``want``. A parameter key that did not
    exist when the log was written counts as equal where ``want`` has it at its preset's
    value (``defaults``; the log's trials were made with that value)."""
    if not isinstance(got, dict) or not isinstance(got.get("params"), dict):
        return False
    if defaults is None:
        defaults = _preset_params(want.get("preset", ""))
    params = dict(got["params"])
    for k, v in want["params"].items():
        if k not in params and defaults.get(k) == v:
            params[k] = v
    return {**got, "params": params} == want


def run(jobs: list[Job], path: Path, workers: int = 1,
        progress: Callable[[int, int, int], None] | None = None,
        scheduler: str | None = None) -> int:
    """Run ``jobs``, appending each finished trial to the log at ``path``; returns how many
    were run. ``progress(done, total, caught)`` after each.

    ``workers`` > 1 runs them in a local process pool; ``scheduler`` (an address such as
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
        elif workers <= 1:
            for job in jobs:
                write(_run_job(job))
        else:
            _run_pool(jobs, workers, write)
    return done


def _run_pool(jobs: list[Job], workers: int, write: Callable[[dict], None]) -> None:
    """The jobs in a local pool of ``workers`` spawned processes. If this process is
    interrupted (Ctrl-C, or SIGTERM, which the command line turns into the same), the
    queued jobs are cancelled and the workers ended at once; if it is killed outright,
    each worker ends with it (``_die_with_parent``)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"),
                               initializer=_die_with_parent)
    try:
        futures = [pool.submit(_run_job, j) for j in jobs]
        for f in as_completed(futures):
            write(f.result())
    except BaseException:
        procs = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            proc.terminate()
        for proc in procs:
            proc.join(5)
        raise
    pool.shutdown(wait=True)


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


def _json_default(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    raise TypeError(f"not JSON: {type(v).__name__}")


def line_target(line: dict) -> str:
    """The target a log line belongs to (logs of the ball predate the field)."""
    return (line.get("setup") or {}).get("target", LEGACY_TARGET)


def summarize(lines: list[dict]) -> list[dict]:
    """Per cell, in the log's order: its values and its target's summary of its records
    (:attr:`.simtarget.SimTarget.summarize`)."""
    by: dict[str, list[dict]] = {}
    for ln in unique(lines):
        by.setdefault(cell_key(ln["cell"]), []).append(ln)
    return [{**lns[0]["cell"],
             **sim_target(line_target(lns[0])).summarize([ln["record"] for ln in lns])}
            for lns in by.values()]


def model_errors(lines: list[dict], at: str = "contact", measured: str = "read") -> list[dict]:
    """Per cell, in the log's order: every model's error at the knock or strikes that
    happened in its trials (the records' measured quantity against each model's prediction
    at that contact, :func:`.referee.error`; ``at``: where the models are evaluated,
    :data:`.referee.AT`; ``measured``: which measurement, :data:`.referee.MEASURED`): the
    trials measured, and per model the mean and largest absolute error and how many trials
    are within the target's tolerance (:func:`.referee.model_errors`, grouped by cell)."""
    from . import referee

    if not lines:
        raise SweepError("the log holds no finished trials")
    target = line_target(lines[0])
    rs = referee.spec(target)
    key = referee.predicted_key(rs, at)
    if not any(ln["record"].get(key) for ln in lines):
        raise SweepError(f"--at {at}: the log has no {key} (written before it was recorded)")
    got = referee.measured_key(rs, measured)
    if not any(ln["record"].get(got) is not None for ln in lines):
        raise SweepError(f"--measured {measured}: the log has no {got} (written before it "
                         "was recorded)")
    rows = []
    for ln in unique(lines):
        rec = ln["record"]
        preds = rec.get(key) or {}
        if rec.get(got) is None or not preds:
            continue
        rows.append({"cell": cell_key(ln["cell"]),
                     "error": {m: referee.error(rs, rec[got], v) for m, v in preds.items()}})
    per = referee.model_errors(rows, target, by="cell") if rows else []
    out = []
    for ln in {cell_key(ln["cell"]): ln for ln in unique(lines)}.values():
        key = cell_key(ln["cell"])
        mine = [s for s in per if s["cell"] == key]
        row: dict = {**ln["cell"], "measured": max((s["cases"] for s in mine), default=0)}
        for s in mine:
            row[f"{s['model']}_mean_abs"] = s["mean_abs_err"]
            row[f"{s['model']}_max_abs"] = s["max_abs_err"]
            row[f"{s['model']}_within"] = s["within"]
        out.append(row)
    return out


def compare(lines: list[dict], key: str, value: float) -> list[dict]:
    """Each cell of a log against the cell that differs from it only in ``key`` = ``value``
    (the strategy; every other value of ``key`` is a control): per control cell, its
    coordinates, the caught/reachable counts of both, both rates, the difference strategy -
    control and the two-sided p-value of Fisher's exact test (:func:`catchplan.stats.compare`).

    Raises :class:`SweepError` where the log does not vary ``key`` or no cell has
    ``key`` = ``value``."""
    if not lines:
        raise SweepError("the log holds no finished trials")
    if key not in lines[0]["cell"]:
        raise SweepError(f"the log does not vary {key!r} (its cells vary: "
                         f"{', '.join(lines[0]['cell'])})")
    rows = summarize(lines)
    target = round(float(value), 12)
    cell_keys = list(lines[0]["cell"])
    others = [k for k in cell_keys if k != key]

    def where(r: dict) -> tuple:
        return tuple(round(float(r[k]), 12) for k in others)

    base = {where(r): r for r in rows if round(float(r[key]), 12) == target}
    if not base:
        have = ", ".join(f"{v:g}" for v in sorted({float(r[key]) for r in rows}))
        raise SweepError(f"no cell of the log has {key} = {value:g} (it has {have})")
    pairs = [(base[where(r)], r) for r in rows if where(r) in base and base[where(r)] is not r]
    return [{**{k: c[k] for k in others}, key: c[key], **_versus(s, c)} for s, c in pairs]


def compare_logs(strategy: list[dict], control: list[dict]) -> list[dict]:
    """Each cell of a strategy log against the cell at the same coordinates in a control log
    (another model, alpha_d or set-up of the same target): the counts, rates, difference
    and Fisher p as in :func:`compare`. Cells in one log only are left out.

    The coordinates are the keys both logs' cells have; a key only the strategy log has
    (what a ``--strategy`` chose at each axis value, e.g. ``alpha_d``) is reported, not
    matched -- but each log's cells must be told apart by the shared keys alone.

    Trials of the two logs with the same coordinates, index and seed -- the same trial in
    another engine or set-up -- are paired: ``paired`` counts them, ``same_verdict`` those
    both logs judged alike (both caught or both not), ``same_rest`` those whose resting
    verdict (the judgement before the hold test) was alike.

    Raises :class:`SweepError` where the logs are of different targets, share no key, the
    shared keys do not tell cells apart, or they share no cell."""
    if not strategy or not control:
        raise SweepError("both logs must hold finished trials")
    if line_target(strategy[0]) != line_target(control[0]):
        raise SweepError(f"the logs are of different targets ({line_target(strategy[0])} and "
                         f"{line_target(control[0])})")
    mine, other = list(strategy[0]["cell"]), list(control[0]["cell"])
    keys = [k for k in mine if k in other]
    if set(other) - set(mine) or not keys:
        raise SweepError(f"the logs vary different keys ({', '.join(mine)} and "
                         f"{', '.join(other)})")
    theirs = _by_coordinates(summarize(control), keys, "control")
    ours = _by_coordinates(summarize(strategy), keys, "strategy")
    pairs = [(k, s, theirs[k]) for k, s in ours.items() if k in theirs]
    if not pairs:
        raise SweepError("the logs share no cell")
    verdicts = _paired_verdicts(strategy, control, keys)
    return [{**{k: s[k] for k in mine}, **_versus(s, c),
             "paired": len(verdicts.get(key, [])),
             "same_verdict": sum(a[0] == b[0] for a, b in verdicts.get(key, [])),
             "same_rest": sum(a[1] == b[1] for a, b in verdicts.get(key, []))}
            for key, s, c in pairs]


def _paired_verdicts(strategy: list[dict], control: list[dict], keys: list[str]) -> dict:
    """Per cell (coordinates on ``keys``): the strategy's and the control's (caught, rests)
    of each trial that both logs ran with the same index and seed."""
    def coords(ln: dict):
        return cell_key({x: ln["cell"][x] for x in keys})

    def verdict(ln: dict) -> tuple[bool, bool]:
        return bool(ln["record"].get("caught")), bool(ln["record"].get("rests"))

    theirs = {(coords(ln), int(ln["trial"]), int(ln["seed"])): verdict(ln) for ln in control}
    out: dict = {}
    for ln in strategy:
        k = (coords(ln), int(ln["trial"]), int(ln["seed"]))
        if k in theirs:
            out.setdefault(k[0], []).append((verdict(ln), theirs[k]))
    return out


def _by_coordinates(rows: list[dict], keys: list[str], which: str) -> dict:
    out: dict = {}
    for r in rows:
        k = cell_key({x: r[x] for x in keys})
        if k in out:
            raise SweepError(f"the {which} log has two cells at one {', '.join(keys)}: the "
                             f"shared keys do not tell its cells apart")
        out[k] = r
    return out


def _versus(s: dict, c: dict) -> dict:
    """Strategy cell summary ``s`` against control cell summary ``c``."""
    n_s, n_c = s["trials"] - s["unreachable"], c["trials"] - c["unreachable"]
    return {"caught": s["caught"], "reachable": n_s,
            "control_caught": c["caught"], "control_reachable": n_c,
            **stats.compare(s["caught"], n_s, c["caught"], n_c)}
