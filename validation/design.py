"""``catchplan design``: a strategy chosen for a set-up in the simulator, then confirmed on
seeds that did not choose it.

Per axis value the candidates are the target's (:attr:`.targets.base.SimTarget.strategy`:
the ball's alpha_d on a grid, those the finger cannot reach screened out analytically and
never simulated; the cylinder's strike and plain close, and plain closes from other leans
of the open fingers where asked). Each runs up to ``screen_trials``
seeded trials -- in rounds, a candidate beaten beyond chance leaving play (:func:`_screen`),
or all at once (the fixed rule) -- and :func:`choose` picks, by one rule for every target, the candidate whose
lowest Wilson lower bound over itself and its grid neighbours is highest (so that it
still catches if the candidate comes out a step off), ties by its own Wilson lower bound
and then by the target's tie-break (the ball's widest analytic q1 window for U_alpha
+-1 deg; the strike before a plain close). Analytic screening alone does not do
(measured: the widest-window alpha_d at D = 3 cm caught 0 of 3).

Then every choice runs ``trials`` confirming trials with seeds of their own (the design
seed + 1; a seed shared with the screening is refused), and the strategy file holds the
set-up, the seeds, the screening counts, the confirmed rates and intervals and the
versions (:mod:`catchplan.validation.strategy`). Both stages are sweep logs (resumable, any
number of workers, the same records in serial and in a pool).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from catchplan.params import Params
from catchplan.versions import versions

from . import sweep
from .strategy import Choice, Strategy, StrategyError
from .targets import SimTarget, sim_target


@dataclass(frozen=True)
class DesignRequest:
    """What to design: the target, its axis values, the candidates, the trials and seed."""

    target: str
    values: tuple[float, ...]  # in the axis key's unit (D [cm], theta [deg])
    #: The target's candidates as cell quantities (:meth:`.targets.base.SimTarget.design_candidates`):
    #: ``{"alpha_d": -10.0}``; ``{"plain": 1.0}``, ``{"plain": 1.0, "open_lean_deg": 60.0}``.
    candidates: tuple[Mapping[str, float], ...]
    screen_trials: int
    trials: int
    seed: int
    model: str
    vision: str
    command: str
    #: Trials a screening round (:func:`screen`); 0: every candidate ``screen_trials`` at
    #: once (the fixed rule).
    round_trials: int = 0

    @property
    def screening(self) -> str:
        """The rule as the strategy file holds it (one round of every trial is the fixed
        rule)."""
        sequential = 0 < self.round_trials < self.screen_trials
        return f"sequential {self.round_trials}" if sequential else "fixed"

    @property
    def sim(self) -> SimTarget:
        return sim_target(self.target)

    @property
    def key(self) -> str:
        """The candidate's cell key."""
        return self.sim.strategy.key

    @property
    def axis_key(self) -> str:
        return self.sim.core.axis.key

    def own(self, cell: Mapping[str, Any]) -> dict[str, float]:
        """A cell's (or a summary's) axis value and candidate, the quantities that name it."""
        return {self.axis_key: float(cell[self.axis_key]), **self.sim.strategy.fragment(cell)}


def logs(out: Path, log_dir: Path | None) -> tuple[Path, Path]:
    """The screening and confirming logs of a strategy file ``out``."""
    folder = log_dir if log_dir is not None else out.parent
    return folder / f"{out.stem}.screen.jsonl", folder / f"{out.stem}.confirm.jsonl"


def design(p: Params, req: DesignRequest, out: Path, log_dir: Path | None = None,
           workers: int = 1, scheduler: str | None = None,
           progress: Callable[[str, int], Callable | None] | None = None,
           warn: Callable[[str], None] | None = None) -> Strategy:
    """Screen, choose, confirm, and return the strategy (the caller writes it).
    ``progress(stage, n)`` makes the progress callback of a stage of ``n`` trials (it is
    told when each is done, and ends itself with the last); ``warn(text)`` hears of a
    choice left out (it caught nothing on its confirming seeds) or that confirmed worse
    than it screened. StrategyError where no choice is confirmed: nothing is to be
    written."""
    screen_log, confirm_log = logs(out, log_dir)
    # one pool for every stage and round: its workers start once
    with sweep.worker_pool(workers if scheduler is None else 1) as pool:
        screen = _screen(p, req, screen_log, (workers, pool), scheduler, progress)
        chosen = _choose(p, req, sweep.summarize(screen))
        confirm = _stage(p, req, confirm_log, [c for _, c in chosen], req.trials,
                         req.seed + 1, (workers, pool), scheduler, progress, "confirming")
    _refuse_shared_seeds(screen, confirm)
    return _strategy(p, req, chosen, screen, confirm, warn or (lambda text: None))


def _screen_cells(req: DesignRequest) -> list[dict]:
    return [{req.axis_key: float(v), **c} for v in req.values for c in req.candidates]


def _screen(p, req: DesignRequest, path: Path, workers, scheduler, progress) -> list[dict]:
    """The screening's lines. Fixed: every candidate ``screen_trials`` trials. Sequential
    (``round_trials``): in rounds of that many trials up to ``screen_trials``, each round
    for the candidates still in play, and a candidate leaves play once the upper bound of
    its 95 % Wilson interval falls below the best candidate's lower bound at its axis value
    (it cannot be the surest there, beyond chance), or once it is the last in play there;
    a candidate out of reach leaves after its first trial. Which trials run depends only
    on the records, so a seed gives the same rounds, lines and choice in serial, in a
    pool and on a cluster. Each candidate's lines are the trials its rounds asked for."""
    cells = _screen_cells(req)
    if req.screening == "fixed":  # one round of every trial is the fixed rule
        return _stage(p, req, path, cells, req.screen_trials, req.seed, workers, scheduler,
                      progress, "screening")
    asked = {sweep.cell_key(c): 0 for c in cells}
    play, n, k = list(cells), 0, 0
    while play and n < req.screen_trials:
        n, k = min(n + req.round_trials, req.screen_trials), k + 1
        _stage(p, req, path, play, n, req.seed, workers, scheduler, progress,
               f"screening round {k}", held=cells)
        for c in play:
            asked[sweep.cell_key(c)] = n
        play = _in_play(req, play, _own_lines(path, asked))
    return _own_lines(path, asked)


def _own_lines(path: Path, asked: dict) -> list[dict]:
    """The log's lines of the cells in ``asked``, each up to the trials asked of it."""
    lines, _ = sweep.read_log(path)
    return [ln for ln in lines if ln["trial"] < asked.get(sweep.cell_key(ln["cell"]), 0)]


def _in_play(req: DesignRequest, play: list[dict], lines: list[dict]) -> list[dict]:
    """The candidates of ``play`` still in play after a round (:func:`_screen`)."""
    cells = {sweep.cell_key(req.own(c)): c for c in sweep.summarize(lines)}
    out = []
    for value in sorted({c[req.axis_key] for c in play}):
        here = [(c, cells[sweep.cell_key(c)]) for c in play if c[req.axis_key] == value]
        scored = [(c, s) for c, s in here if s["trials"] > s.get("unreachable", 0)]
        best = max((s["wilson95_low"] for _, s in scored), default=math.nan)
        keep = [c for c, s in scored if not s["wilson95_high"] < best]
        if len(keep) > 1:  # the last in play needs no more screening
            out += keep
    return out


def _stage(p, req, path: Path, cells: Sequence[dict], trials: int, seed: int, workers,
           scheduler, progress, what: str, held: Sequence[dict] | None = None) -> list[dict]:
    """Run the ``cells`` into the log at ``path`` (resuming it; it may hold the cells of
    ``held``, default ``cells``); their lines. ``workers``: (how many, the shared pool or
    None)."""
    with sweep.locked(path):
        done, _ = sweep.read_log(path)
        try:
            jobs = sweep.jobs_for_cells(p, cells, trials, seed, 0.0, req.model, req.vision, done,
                                        target=req.target, held=held)
        except sweep.SweepError as exc:
            raise StrategyError(f"the {what} log {path}: {exc}") from None
        bar = progress(what, len(jobs)) if progress is not None else None
        n, pool = workers
        sweep.run(jobs, path, workers=n, progress=bar, scheduler=scheduler, pool=pool)
        lines, _ = sweep.read_log(path)
    want = {sweep.cell_key(c) for c in cells}
    # a log resumed from a run with more trials holds more: this design counts its own
    return [ln for ln in lines if sweep.cell_key(ln["cell"]) in want and ln["trial"] < trials]


def choose(cells: list[dict], target: SimTarget, p: Params, model: str) -> list[dict]:
    """Per axis value, the candidate to use for robustness, from a sweep's cells over the
    target's axis and its candidate key (:attr:`.targets.base.StrategySchema.key`).

    Score of a candidate: the lowest lower bound of the 95 % Wilson interval of the catch
    rate over its own cell and its two neighbours on the candidates' grid (what the
    simulator says catches, with its uncertainty, and still catches if the candidate comes
    out one grid step off -- the edge of a catching band scores low; a cell that could not
    be simulated, out of reach, is neither scored nor a neighbour); where the candidates
    are not a grid (:attr:`.targets.base.StrategySchema.grid`, the cylinder's actions),
    its own cell's bound alone. The highest score wins,
    ties broken by the cell's own Wilson lower bound, then by the target's tie-break
    (:meth:`.targets.base.SimTarget.tiebreak`; NaN lowest), then by the first on the grid
    (:func:`_order`: an extra at its default first). A row per axis value: the
    candidate, its rate, trials and Wilson lower bound, the score, the tie-break's value
    (its column the schema's ``tiebreak``) and how many candidates were scored."""
    axis, key, col = target.core.axis.key, target.strategy.key, target.strategy.tiebreak
    schema = target.strategy
    by: dict[float, list[dict]] = {}
    for c in cells:
        if c["trials"] > c.get("unreachable", 0):  # an unreachable cell is never scored
            by.setdefault(float(c[axis]), []).append(c)
    out = []
    for value, cs in sorted(by.items()):
        rows = []
        grid = sorted(cs, key=lambda c: _order(schema, c))
        for i, c in enumerate(grid):
            near = grid[max(i - 1, 0):i + 2] if schema.grid else [c]
            tb = target.tiebreak(p, model, value, c[key])
            score = min(n["wilson95_low"] for n in near)
            rows.append((score, c["wilson95_low"], tb if math.isfinite(tb) else -1.0, c, tb))
        best = max(rows, key=lambda r: (r[0], r[1], r[2]))
        c, tb = best[3], best[4]
        out.append({axis: value, **schema.fragment(c), "rate": c["rate"], "trials": c["trials"],
                    "wilson95_low": c["wilson95_low"], "score": best[0], col: tb,
                    "candidates": len(rows)})
    return out


def _order(schema, cell: Mapping[str, Any]) -> tuple[float, ...]:
    """A candidate's place on the candidates' grid: its key, then each extra (a candidate
    without one at the extra's default): a tie goes to the first, the default before
    the others."""
    return (float(cell[schema.key]),
            *(float(cell.get(k, c.default)) for k, c in schema.extras.items()))


def _label(req: DesignRequest, cell: Mapping[str, Any]) -> str:
    """A candidate as the strategy file's screening counts name it: the target's label,
    then each extra it sets (``plain open_lean_deg=60``)."""
    extra = req.sim.strategy.extra_fields(cell)
    return " ".join([req.sim.candidate_label(cell[req.key]),
                     *(f"{k}={v:g}" for k, v in extra.items())])


def _choose(p: Params, req: DesignRequest, cells: list[dict]) -> list[tuple[dict, dict]]:
    """Per axis value: (the choice's row of :func:`choose`, its cell)."""
    rows = choose(cells, req.sim, p, req.model)
    return [(r, req.own(r)) for r in rows]


def _refuse_shared_seeds(screen: list[dict], confirm: list[dict]) -> None:
    shared = {ln["seed"] for ln in screen} & {ln["seed"] for ln in confirm}
    if shared:
        raise StrategyError(f"the confirming trials share {len(shared)} seed(s) with the "
                            f"screening; choose another --seed")


#: Fisher's two-sided p below which a choice's confirmation and its screening differ.
WORSE_P = 0.05


def _worse(screened: str, c: dict) -> bool:
    """Whether the choice confirmed worse than it screened, beyond chance: the confirmed
    rate below the screened ``k/n``, and Fisher's exact two-sided p of the two counts below
    :data:`WORSE_P`."""
    from catchplan.stats import fisher_p

    k, n = (int(x) for x in screened.split("/"))
    caught, reachable = int(c["caught"]), int(c["trials"]) - int(c.get("unreachable", 0))
    if n == 0 or reachable == 0 or caught / reachable >= k / n:
        return False
    return fisher_p(k, n, caught, reachable) < WORSE_P


def _strategy(p: Params, req: DesignRequest, chosen, screen, confirm, warn) -> Strategy:
    screen_cells = sweep.summarize(screen)
    confirm_cells = {sweep.cell_key(req.own(c)): c for c in sweep.summarize(confirm)}
    choices: list[Choice] = []
    unconfirmed: list[str] = []
    for _, cell in chosen:
        c = confirm_cells.get(sweep.cell_key(cell))
        if c is None:
            continue
        seeds = tuple(sorted((ln["trial"], ln["seed"]) for ln in confirm
                             if sweep.cell_key(ln["cell"]) == sweep.cell_key(cell)))
        screened = {_label(req, s):
                    f"{s['caught']}/{s['trials'] - s.get('unreachable', 0)}"
                    for s in screen_cells if abs(s[req.axis_key] - cell[req.axis_key]) < 1e-9
                    and s["trials"] > s.get("unreachable", 0)}
        value = cell[req.axis_key]
        label = _label(req, cell)
        where = f"{req.axis_key.rsplit('_', 1)[0]} = {value:g}"
        reachable = c["trials"] - c.get("unreachable", 0)
        if reachable > 0 and c["caught"] == 0:
            unconfirmed.append(f"{where} ({label}: 0/{reachable})")
            continue
        note = ""
        if label in screened and _worse(screened[label], c):
            note = (f"confirmed {c['caught']}/{reachable} against {screened[label]} screened: "
                    f"worse beyond chance")
            warn(f"{where}: the choice {label} {note}")
        own = {**req.sim.choice_fields(p, req.model, value, cell[req.key]),
               **req.sim.strategy.extra_fields(cell)}
        choices.append(Choice(value, own, caught=c["caught"], trials=c["trials"],
                              unreachable=c.get("unreachable", 0), rate=c["rate"],
                              wilson95_low=c["wilson95_low"], wilson95_high=c["wilson95_high"],
                              screened=screened, seeds=tuple(s for _, s in seeds), note=note))
    if unconfirmed and choices:
        warn(f"left out, caught nothing on their confirming seeds: {', '.join(unconfirmed)}")
    if unconfirmed and not choices:
        raise StrategyError(f"no choice is confirmed (each caught nothing on its confirming "
                            f"seeds: {', '.join(unconfirmed)}); no strategy written")
    if not choices:
        raise StrategyError("no axis value has a candidate the hand can reach; nothing to "
                            "choose")
    return Strategy(req.target, p.preset, req.model, req.vision, req.seed, req.screen_trials,
                    req.trials, req.command, p.as_dict(), versions(), tuple(choices),
                    screening=req.screening)
