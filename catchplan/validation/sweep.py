"""Monte Carlo sweeps of the ball and cylinder catches: cells, derived seeds, an
append-only JSON Lines log that a rerun resumes, and a local process pool.

A *cell* is one D (ball, ``D_cm``) or one axis angle (cylinder, ``theta_deg``) and one value
of every varied quantity (a parameter key such as ``vision.noise_px``, or ``q1d_offset`` and
``alpha_d`` in degrees for the ball, ``strike_offset_ms`` for the cylinder). Trial ``i`` of a cell gets the seed
``derive_seed(seed, cell, i)`` -- a function of the sweep's seed, the cell's own values
and ``i`` only -- so a cell's trials are the same whatever else the sweep holds, and the
same whether they run in one process or in a pool.

The log holds one finished trial per line and nothing else
(``{"cell": ..., "trial": i, "seed": s, "record": ...}``), each line flushed and synced to
disk as it is written, by the parent process alone. A rerun of the same command reads the
log, drops a torn last line (a kill mid-write), and runs only what is missing.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from catchplan.errors import CatchplanError
from catchplan.params import Params

#: Varied quantities that are not parameter keys: name -> unit.
SPECIAL = {"q1d_offset": "deg", "alpha_d": "deg", "strike_offset_ms": "ms"}
#: Which target each special quantity belongs to.
SPECIAL_TARGET = {"q1d_offset": "ball", "alpha_d": "ball", "strike_offset_ms": "cylinder"}
#: The first key of a cell, per target.
FIRST = {"ball": "D_cm", "cylinder": "theta_deg"}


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
    """Every combination of D [cm] (or, with ``first="theta_deg"``, the cylinder's axis
    angle [deg]) and the varied values, that first."""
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
    target: str = "ball"

    def setup(self) -> dict:
        """What must match for a log to be resumed: everything but the cell and trial."""
        out = {"preset": self.preset, "alpha_d_deg": math.degrees(self.alpha_d),
               "model": self.model, "vision": self.vision,
               "params": {k: (str(v) if math.isinf(v) else v) for k, v in self.params.items()}}
        if self.target != "ball":  # ball logs keep the set-up they were written with
            out["target"] = self.target
        return out


def job_trial(job: Job):
    """The parameters and the trial (:class:`~catchplan.validation.episode.BallTrial` or
    :class:`~catchplan.validation.cylinder_episode.CylinderTrial`) of a job."""
    from catchplan import params as params_mod

    from .episode import BallTrial

    p = params_mod.load(job.preset, overrides=job.params)
    over = {k: v for k, v in job.cell.items() if k not in (*FIRST.values(), *SPECIAL)}
    if over:
        p = p.replace(over, source="set", note="sweep cell")
    if job.target == "cylinder":
        from .cylinder_episode import CylinderTrial

        return p, CylinderTrial(theta=math.radians(job.cell["theta_deg"]), model=job.model,
                                offset=job.cell.get("strike_offset_ms", 0.0) * 1e-3,
                                vision=job.vision, seed=job.seed)
    alpha_d = math.radians(job.cell["alpha_d"]) if "alpha_d" in job.cell else job.alpha_d
    trial = BallTrial(D=job.cell["D_cm"] / 100, alpha_d=alpha_d, model=job.model,
                      q1d_offset=math.radians(job.cell.get("q1d_offset", 0.0)),
                      vision=job.vision, seed=job.seed)
    return p, trial


def job_from_line(line: dict) -> Job:
    """The job that wrote a log line (to replay it)."""
    s = line["setup"]
    params = {k: float(v) for k, v in s["params"].items()}
    return Job(line["cell"], int(line["trial"]), int(line["seed"]), params, s["preset"],
               math.radians(s["alpha_d_deg"]), s["model"], s["vision"], s.get("target", "ball"))


def _run_job(job: Job) -> dict:
    """Run one trial (in whatever process) and return its log line as a dict."""
    from .cylinder_episode import run_cylinder
    from .episode import run_ball

    p, trial = job_trial(job)
    try:
        rec = (run_cylinder if job.target == "cylinder" else run_ball)(p, trial).to_json()
    except CatchplanError as exc:  # an unreachable cell is a result, not a crash
        rec = {"seed": job.seed, "caught": False, "reachable": False, "reason": str(exc)}
    from catchplan.versions import versions

    return {"cell": job.cell, "trial": job.trial, "seed": job.seed, "record": rec,
            "setup": job.setup(), "versions": versions()}


def read_log(path: Path) -> tuple[list[dict], int]:
    """The complete lines of a log and the byte length they occupy (a torn last line, from
    a kill mid-write, is not counted)."""
    if not path.exists():
        return [], 0
    data = path.read_bytes()
    lines, good = [], 0
    for raw in data.splitlines(keepends=True):
        if not raw.endswith(b"\n"):
            break
        try:
            line = json.loads(raw)
        except json.JSONDecodeError:
            line = None
        if not (isinstance(line, dict) and isinstance(line.get("cell"), dict)
                and isinstance(line.get("record"), dict) and "trial" in line and "seed" in line):
            raise SweepError(f"{path}: line {len(lines) + 1} is not a finished trial; "
                             f"not a sweep log, or edited")
        lines.append(line)
        good += len(raw)
    return lines, good


def plan_jobs(p: Params, Ds_cm, vary, trials: int, seed: int, alpha_d: float, model: str,
              vision: str, log: Sequence[dict] = (), target: str = "ball") -> list[Job]:
    """The jobs of a sweep that the ``log`` lines do not already hold (``Ds_cm``: the
    cylinder's axis angles [deg] for ``target="cylinder"``). Raises SweepError if the log
    was made by a different set-up (target, parameters, model, alpha_d, vision, seed)."""
    flat = p.as_dict()
    done = set()
    for ln in log:
        done.add((cell_key(ln["cell"]), int(ln["trial"])))
    jobs = []
    for cell in cells(Ds_cm, vary, FIRST[target]):
        key = cell_key(cell)
        for i in range(trials):
            if (key, i) not in done:
                jobs.append(Job(cell, i, derive_seed(seed, cell, i), flat, p.preset,
                                alpha_d, model, vision, target))
    if log:
        want = Job({}, 0, 0, flat, p.preset, alpha_d, model, vision, target).setup()
        got = log[0].get("setup")
        first = log[0]
        if got != json.loads(json.dumps(want)) or first["seed"] != derive_seed(seed, first["cell"], first["trial"]):
            raise SweepError("the log was written by a sweep with other parameters, target, "
                             "model, alpha, vision or seed; give a new --out file to start afresh")
    return jobs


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
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor, as_completed

            ctx = mp.get_context("spawn")
            with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
                futures = [pool.submit(_run_job, j) for j in jobs]
                for f in as_completed(futures):
                    write(f.result())
    return done


def _json_default(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    raise TypeError(f"not JSON: {type(v).__name__}")


def summarize(lines: list[dict]) -> list[dict]:
    """Per cell, in the log's order: its values and :func:`~.run.summarize_records` (the
    ball) or :func:`~.run.summarize_cylinder_records` (the cylinder)."""
    from .run import summarize_cylinder_records, summarize_records

    by: dict[str, list[dict]] = {}
    for ln in lines:
        by.setdefault(cell_key(ln["cell"]), []).append(ln)
    return [{**lns[0]["cell"], **(summarize_cylinder_records if "theta_deg" in lns[0]["cell"]
                                  else summarize_records)([ln["record"] for ln in lns])}
            for lns in by.values()]


def choose_alpha(cells: list[dict], p: Params, model: str) -> list[dict]:
    """Per D, the alpha_d to use for robustness, from a sweep's cells over D and alpha_d.

    Score of an alpha_d: the lowest lower bound of the 95 % Wilson interval of the catch
    rate over its own cell and its two neighbours on the alpha_d grid (what the simulator
    says catches, with its uncertainty, and still catches if alpha_d comes out one grid
    step off -- the edge of a catching band scores low); the highest score wins, ties
    broken by the widest q1 window that keeps U_alpha within +-1 deg
    (:func:`catchplan.sensitivity.sensitivity`, the analytic tolerance)."""
    from catchplan import ball as ball_model
    from catchplan import sensitivity as sens

    from .episode import sim_params
    from .world import World

    out = []
    by: dict[float, list[dict]] = {}
    for c in cells:
        by.setdefault(float(c["D_cm"]), []).append(c)
    with World(p) as world:
        for D_cm, cs in sorted(by.items()):
            rows = []
            grid = sorted(cs, key=lambda c: c["alpha_d"])
            for i, c in enumerate(grid):
                a = math.radians(c["alpha_d"])
                near = grid[max(i - 1, 0):i + 2]
                try:
                    # the simulator's tip and its effective mass along this knock's normal
                    ps = sim_params(p, world, D_cm / 100, a, model)
                    w = sens.sensitivity(a, D_cm / 100, ps, model).window_width
                except ball_model.Unreachable:
                    w = math.nan
                score = min(n["wilson95_low"] for n in near)
                rows.append((score, w if math.isfinite(w) else -1.0, c, w))
            best = max(rows, key=lambda r: (r[0], r[1]))
            out.append({"D_cm": D_cm, "alpha_d": best[2]["alpha_d"], "rate": best[2]["rate"],
                        "trials": best[2]["trials"], "wilson95_low": best[2]["wilson95_low"],
                        "score": best[0],
                        "window_deg": math.degrees(best[3]) if math.isfinite(best[3]) else math.nan,
                        "candidates": len(rows)})
    return out
