"""What a sweep's log says: each cell's summary, every model's error at the contacts
that happened, and a strategy's cells against its controls (Fisher's exact p).
"""

from __future__ import annotations



from catchplan import stats


from .jobs import SweepError, cell_key, sim_target
from .log import line_target, unique


def summarize(lines: list[dict]) -> list[dict]:
    """Per cell, in the log's order: its values and its target's summary of its records
    (:meth:`.targets.base.SimTarget.summarize`)."""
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
    from .. import referee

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
