"""Many trials, summarised: the library side of ``catchplan validate``."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from catchplan.stats import wilson

from .episode import BallRecord, BallTrial, run_ball


@dataclass
class Cell:
    """The trials at one D: their records and the success rate with its Wilson interval."""

    D: float
    records: list[BallRecord] = field(default_factory=list)

    @property
    def caught(self) -> int:
        return sum(r.caught for r in self.records)

    def summary(self) -> dict:
        return {"D_cm": self.D * 100, **summarize_records([r.to_json() for r in self.records])}


def summarize_records(records: list[dict]) -> dict:
    """Trials, caught, rate and its Wilson interval, and the mean (and SD) of the U_alpha
    and q1 errors, over JSON trial records (as ``BallRecord.to_json`` writes them)."""
    n = len(records)
    caught = sum(bool(r.get("caught")) for r in records)
    lo, hi = wilson(caught, n)
    err = [r["alpha_error_deg"] for r in records if r.get("alpha_error_deg") is not None]
    dq = [r["q1_contact_deg"] - r["q1d_deg"] for r in records
          if r.get("q1_contact_deg") is not None and r.get("q1d_deg") is not None]
    return {
        "trials": n, "caught": caught, "rate": caught / n if n else math.nan,
        "wilson95_low": lo, "wilson95_high": hi,
        "alpha_error_mean_deg": float(np.mean(err)) if err else math.nan,
        "alpha_error_sd_deg": float(np.std(err)) if len(err) > 1 else math.nan,
        "q1_error_mean_deg": float(np.mean(dq)) if dq else math.nan,
    }


def run_cells(p, Ds, trials: int, seed: int, make_trial, progress=None, **kw) -> list[Cell]:
    """``trials`` seeded trials (seeds ``seed``, ``seed + 1``, ...) at each D of ``Ds`` [m].

    ``make_trial(D, seed)`` builds the :class:`BallTrial`; ``kw`` go to :func:`run_ball`;
    ``progress(done, total)`` is called after each trial.
    """
    cells = []
    total = len(Ds) * trials
    done = 0
    for D in Ds:
        cell = Cell(D)
        for i in range(trials):
            trial: BallTrial = make_trial(D, seed + i)
            cell.records.append(run_ball(p, trial, **kw))
            done += 1
            if progress is not None:
                progress(done, total)
        cells.append(cell)
    return cells


def overall(cells: list[Cell]) -> dict:
    n = sum(len(c.records) for c in cells)
    k = sum(c.caught for c in cells)
    lo, hi = wilson(k, n)
    return {"trials": n, "caught": k, "rate": k / n if n else math.nan,
            "wilson95_low": lo, "wilson95_high": hi}
