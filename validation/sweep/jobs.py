"""A sweep's cells, their derived seeds and the jobs that run them.

A *cell* is one value of the target's axis (the ball's ``D_cm``, the cylinder's
``theta_deg``: :attr:`catchplan.targets.Target.axis`) and one value of every varied
quantity (a parameter key such as ``vision.noise_px``, or one of the target's own
quantities, :attr:`..targets.base.SimTarget.specials`). Trial ``i`` of a cell gets the seed
``derive_seed(seed, cell, i)`` -- a function of the sweep's seed, the cell's own values and
``i`` only -- so a cell's trials are the same whatever else the sweep holds, and the same
whether they run in one process, in a pool or on a cluster. A :class:`Job` is one trial
with its set-up; a log resumes only under the same set-up (:func:`same_setup`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass


from catchplan import params as params_mod
from catchplan.errors import CatchplanError
from catchplan.finger import as_simulated
from catchplan.params import Params
from catchplan.targets import TARGETS

from ..engines import DEFAULT_ENGINE, LEGACY_ENGINE, foreign_settings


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
    from ..targets import SIM_TARGETS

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
    """The job that wrote a log line (to replay it), its parameters as the line's trial was
    run (:func:`catchplan.params.as_recorded`)."""
    s = line["setup"]
    params = params_mod.as_recorded({k: float(v) for k, v in s["params"].items()})
    return Job(line["cell"], int(line["trial"]), int(line["seed"]), params, s["preset"],
               math.radians(s["alpha_d_deg"]), s["model"], s["vision"], s.get("target", LEGACY_TARGET),
               s.get("engine", LEGACY_ENGINE))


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


def grid_keys(cell, target: str) -> list[str]:
    """The quantities of a cell (its keys) that name its sweep's grid, sorted: all but the
    target's strategy extras, which a design's candidate sets or not (a plain close from
    another lean beside the strike)."""
    from ..targets import SIM_TARGETS

    extras = SIM_TARGETS.get(target).strategy.extras if target in SIM_TARGETS else {}
    return sorted(set(cell) - set(extras))


def jobs_for_cells(p: Params, grid: Sequence[dict], trials: int, seed: int, alpha_d: float,
                   model: str, vision: str, log: Sequence[dict] = (),
                   target: str = LEGACY_TARGET, engine: str = DEFAULT_ENGINE,
                   held: Sequence[dict] | None = None) -> list[Job]:
    """The jobs of the cells ``grid`` (any cells, not only a product) that the ``log`` lines
    do not already hold; SweepError if the log was made by a different set-up, or holds a
    cell outside ``held`` (default: ``grid``; a design's later screening rounds run some
    of the cells a log holds)."""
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
        keys = sorted(grid[0]) if grid else None
        mine = {cell_key(c) for c in (grid if held is None else held)}
        for n, ln in enumerate(log, 1):
            if keys is not None and grid_keys(ln["cell"], target) != grid_keys(keys, target):
                raise SweepError(f"line {n} of the log is a cell of another grid (it varies "
                                 f"{', '.join(sorted(ln['cell']))}; this sweep varies "
                                 f"{', '.join(keys)}); give a new --out file to start afresh")
            if keys is not None and cell_key(ln["cell"]) not in mine:
                where = ", ".join(f"{k} = {v:g}" for k, v in ln["cell"].items())
                raise SweepError(f"line {n} of the log is a cell this sweep does not hold "
                                 f"({where}): the log was made with another grid or "
                                 f"strategy; run its own command to resume it, or give a new "
                                 f"--out file")
            if not same_setup(ln.get("setup"), want, defaults):
                raise SweepError(f"line {n} of the log was written by a sweep with another "
                                 f"{setup_difference(ln.get('setup'), want, defaults)}; give "
                                 f"a new --out file to start afresh")
            if ln["seed"] != derive_seed(seed, ln["cell"], ln["trial"]):
                raise SweepError(f"line {n} of the log was written by a sweep with another "
                                 f"--seed; give a new --out file to start afresh")
    return jobs


def setup_difference(got: dict | None, want: dict, defaults: dict | None = None,
                     here: str = "here") -> str:
    """What differs between a log's set-up ``got`` and ``want`` (:func:`same_setup`), as a
    few words ("parameter contact.mu (0.3 there, 0.2 here)", "model", ...)."""
    if not isinstance(got, dict) or not isinstance(got.get("params"), dict):
        return "set-up (the line has none)"
    for k in ("target", "model", "vision", "engine", "preset", "alpha_d_deg"):
        if got.get(k) != want.get(k):
            name = "alpha_d" if k == "alpha_d_deg" else k
            return f"{name} ({got.get(k)} there, {want.get(k)} {here})"
    params = _own(as_simulated(_with_defaults(got["params"], want, defaults)), want)
    mine = _own(as_simulated(params_mod.as_recorded(want["params"])), want)
    for k in sorted(set(params) | set(mine)):
        if params.get(k) != mine.get(k):
            return (f"parameter {k} ({params.get(k, 'missing')} there, "
                    f"{mine.get(k, 'missing')} {here})")
    return "set-up"


def _preset_params(preset: str) -> dict:
    """A preset's parameters as a log's set-up holds them."""
    if preset not in params_mod.preset_names():
        return {}
    flat = params_mod.load(preset).as_dict()
    return json.loads(json.dumps(Job({}, 0, 0, flat, preset, 0.0, "", "").setup()))["params"]


def same_setup(got: dict | None, want: dict, defaults: dict | None = None) -> bool:
    """Whether a log's set-up ``got`` is the set-up ``want``, both as the simulator reads
    them (:func:`catchplan.finger.as_simulated`: the keys it sets from others compare as
    it sets them), other engines' settings left out (:func:`_own`). A parameter key that did not
    exist when the log was written counts as equal where ``want`` has it at its preset's
    value (``defaults``; the log's trials were made with that value)."""
    if not isinstance(got, dict) or not isinstance(got.get("params"), dict):
        return False
    mine = {**want, "params": _own(as_simulated(params_mod.as_recorded(want["params"])), want)}
    theirs = _own(as_simulated(_with_defaults(got["params"], want, defaults)), want)
    return {**got, "params": theirs} == mine


def _own(params: dict, setup: dict) -> dict:
    """``params`` without the settings of engines other than ``setup``'s
    (:func:`..engines.foreign_settings`): they do not touch its trials, so a log resumes
    whatever they are."""
    foreign = foreign_settings(setup.get("engine", LEGACY_ENGINE))
    return {k: v for k, v in params.items() if k.partition(".")[0] not in foreign}


def _with_defaults(params: dict, want: dict, defaults: dict | None) -> dict:
    """A log's parameters as its trials were run (:func:`catchplan.params.as_recorded`), and
    each other key it predates at ``want``'s value where that is its preset's
    (``defaults``): the log's trials were made with that value."""
    if defaults is None:
        defaults = _preset_params(want.get("preset", ""))
    out = params_mod.as_recorded(params)
    for k, v in want["params"].items():
        if k not in out and defaults.get(k) == v:
            out[k] = v
    return out
