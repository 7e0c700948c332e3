"""``catchplan design``: a strategy chosen for a set-up in the simulator, then confirmed on
seeds that did not choose it.

Ball, per D: the candidates are alpha_d on a grid; those the finger cannot reach are
screened out analytically (they are never simulated, and never scored). Each of the
others runs ``screen_trials`` seeded trials; the choice is
:func:`catchplan.validation.targets.ball.choose_alpha`'s -- the highest lowest Wilson lower bound
over the candidate and its grid neighbours (so it still catches if alpha_d comes out a
step off), ties by the widest analytic q1 window for U_alpha +-1 deg. Analytic screening
alone does not do (measured: the widest-window alpha_d at D = 3 cm caught 0 of 3).

Cylinder, per theta: the candidates are the strike (the controller's, which closes plainly
itself within the grasp tolerance and beyond the strikers' reach) and a plain close; the
one with the higher Wilson lower bound on the screening trials is chosen, the strike on a
tie (no evidence against the active strategy).

Then every choice runs ``trials`` confirming trials with seeds of their own (the design
seed + 1; a seed shared with the screening is refused), and the strategy file holds the
set-up, the seeds, the screening counts, the confirmed rates and intervals and the
versions (:mod:`catchplan.validation.strategy`). Both stages are sweep logs (resumable, any number of
workers, the same records in serial and in a pool).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from catchplan.params import Params
from catchplan.versions import versions

from . import sweep
from .strategy import Choice, Strategy, StrategyError


@dataclass(frozen=True)
class DesignRequest:
    """What to design: the target, its axis values, the candidates, the trials and seed."""

    target: str
    values: tuple[float, ...]  # D [cm] or theta [deg]
    candidates: tuple[float, ...]  # ball: alpha_d [deg]; cylinder: plain 0 / 1
    screen_trials: int
    trials: int
    seed: int
    model: str
    vision: str
    command: str

    @property
    def key(self) -> str:
        """The candidate's cell key."""
        return "alpha_d" if self.target == "ball" else "plain"

    @property
    def axis_key(self) -> str:
        return "D_cm" if self.target == "ball" else "theta_deg"


def logs(out: Path, log_dir: Path | None) -> tuple[Path, Path]:
    """The screening and confirming logs of a strategy file ``out``."""
    folder = log_dir if log_dir is not None else out.parent
    return folder / f"{out.stem}.screen.jsonl", folder / f"{out.stem}.confirm.jsonl"


def design(p: Params, req: DesignRequest, out: Path, log_dir: Path | None = None,
           workers: int = 1, scheduler: str | None = None,
           progress: Callable[[str, int], Callable | None] | None = None) -> Strategy:
    """Screen, choose, confirm, and return the strategy (the caller writes it).
    ``progress(stage, n)`` makes the progress callback of a stage of ``n`` trials (it is
    told when each is done, and ends itself with the last)."""
    screen_log, confirm_log = logs(out, log_dir)
    screen = _stage(p, req, screen_log, _screen_cells(req), req.screen_trials, req.seed,
                    workers, scheduler, progress, "screening")
    chosen = _choose(p, req, sweep.summarize(screen))
    confirm = _stage(p, req, confirm_log, [c for _, c in chosen], req.trials, req.seed + 1,
                     workers, scheduler, progress, "confirming")
    _refuse_shared_seeds(screen, confirm)
    return _strategy(p, req, chosen, screen, confirm)


def _screen_cells(req: DesignRequest) -> list[dict]:
    return [{req.axis_key: float(v), req.key: float(c)} for v in req.values for c in req.candidates]


def _stage(p, req, path: Path, cells: Sequence[dict], trials: int, seed: int, workers,
           scheduler, progress, what: str) -> list[dict]:
    """Run the ``cells`` into the log at ``path`` (resuming it); its lines."""
    with sweep.locked(path):
        done, _ = sweep.read_log(path)
        jobs = sweep.jobs_for_cells(p, cells, trials, seed, 0.0, req.model, req.vision, done,
                                    target=req.target)
        bar = progress(what, len(jobs)) if progress is not None else None
        sweep.run(jobs, path, workers=workers, progress=bar, scheduler=scheduler)
        lines, _ = sweep.read_log(path)
    want = {sweep.cell_key(c) for c in cells}
    return [ln for ln in lines if sweep.cell_key(ln["cell"]) in want]


def _choose(p: Params, req: DesignRequest, cells: list[dict]) -> list[tuple[dict, dict]]:
    """Per axis value: (the screening summary of the chosen candidate, its cell)."""
    if req.target == "ball":
        from .targets.ball import choose_alpha

        rows = choose_alpha(cells, p, req.model)
        return [(r, {"D_cm": r["D_cm"], "alpha_d": r["alpha_d"]}) for r in rows]
    out = []
    for v in req.values:
        here = {c["plain"]: c for c in cells if abs(c["theta_deg"] - v) < 1e-9}
        strike, plain = here.get(0.0), here.get(1.0)
        best = plain if (plain is not None and (strike is None or plain["wilson95_low"]
                                               > strike["wilson95_low"])) else strike
        if best is not None:
            out.append((best, {"theta_deg": float(v), "plain": best["plain"]}))
    return out


def _refuse_shared_seeds(screen: list[dict], confirm: list[dict]) -> None:
    shared = {ln["seed"] for ln in screen} & {ln["seed"] for ln in confirm}
    if shared:
        raise StrategyError(f"the confirming trials share {len(shared)} seed(s) with the "
                            f"screening; choose another --seed")


def _strategy(p: Params, req: DesignRequest, chosen, screen, confirm) -> Strategy:
    screen_cells = sweep.summarize(screen)
    confirm_cells = {sweep.cell_key({k: c[k] for k in (req.axis_key, req.key)}): c
                     for c in sweep.summarize(confirm)}
    choices = []
    for _, cell in chosen:
        c = confirm_cells.get(sweep.cell_key(cell))
        if c is None:
            continue
        seeds = tuple(sorted((ln["trial"], ln["seed"]) for ln in confirm
                             if sweep.cell_key(ln["cell"]) == sweep.cell_key(cell)))
        screened = {_label(req, s[req.key]): f"{s['caught']}/{s['trials'] - s.get('unreachable', 0)}"
                    for s in screen_cells if abs(s[req.axis_key] - cell[req.axis_key]) < 1e-9
                    and s["trials"] > s.get("unreachable", 0)}
        value = cell[req.axis_key]
        own = ({"alpha_d_deg": cell["alpha_d"]} if req.target == "ball"
               else _cylinder_action(p, req, value, bool(cell["plain"])))
        choices.append(Choice(value, **own, caught=c["caught"], trials=c["trials"],
                              unreachable=c.get("unreachable", 0), rate=c["rate"],
                              wilson95_low=c["wilson95_low"], wilson95_high=c["wilson95_high"],
                              screened=screened, seeds=tuple(s for _, s in seeds)))
    if not choices:
        raise StrategyError("no axis value has a candidate the hand can reach; nothing to "
                            "choose")
    return Strategy(req.target, p.preset, req.model, req.vision, req.seed, req.screen_trials,
                    req.trials, req.command, p.as_dict(), versions(), tuple(choices))


def _cylinder_action(p: Params, req: DesignRequest, theta_deg: float, plain: bool) -> dict:
    """A cylinder choice's action, and for a strike its planned root speed (at the nominal
    fall speed ``drop.speed``, as the controller plans it from the simulator's hand) and
    F2's delay (0: both strike together)."""
    if plain:
        return {"action": "plain", "root_speed_rad_s": math.nan, "strike_offset_ms": 0.0}
    from .targets.cylinder_control import plan_strike, sim_params

    th = math.radians(theta_deg)
    plan = plan_strike(th, sim_params(p, th), p.drop.speed, req.model)
    return {"action": "strike", "root_speed_rad_s": float(plan.root_speed),
            "strike_offset_ms": 0.0}


def _label(req: DesignRequest, candidate: float) -> str:
    if req.target == "ball":
        return f"{candidate:g}"
    return "plain" if candidate else "strike"
