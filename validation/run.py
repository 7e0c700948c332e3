"""Many trials, summarised: the library side of ``catchplan validate``.

A :class:`Cell` is the trials at one value of a target's axis (a D, a theta); its summary
is the target's (:attr:`.targets.SimTarget.summarize`): trials, caught, the rate and its
95 % Wilson interval, and the target's error statistics.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from catchplan.stats import wilson


def rate(records: Sequence[dict]) -> dict:
    """Trials, caught, the rate and its 95 % Wilson interval over JSON trial records, and
    how many rested (the judgement before the hold test) and were held upside down.

    A trial whose set-up could not be simulated (``reachable: false``: an alpha_d or D the
    finger cannot reach) is not a failure: it is counted apart (``unreachable``), and the
    rate and its interval are over the reachable trials only (NaN, and the interval
    (0, 1), where none is)."""
    n = len(records)
    unreachable = sum(r.get("reachable") is False for r in records)
    caught = sum(bool(r.get("caught")) for r in records)
    k = n - unreachable
    lo, hi = wilson(caught, k)
    return {"trials": n, "caught": caught, "rate": caught / k if k else math.nan,
            "wilson95_low": lo, "wilson95_high": hi, "unreachable": unreachable,
            "rests": sum(bool(r.get("rests")) for r in records),
            "held_inverted": sum(bool(r.get("held_inverted")) for r in records)}


def mean(values) -> float:
    """The mean of the values that are not None (NaN for none)."""
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else math.nan


def summarize_ball(records: list[dict]) -> dict:
    """The rate, and the mean (and SD) of the U_alpha and q1 errors, over JSON trial
    records (as ``BallRecord.to_json`` writes them)."""
    err = [r["alpha_error_deg"] for r in records if r.get("alpha_error_deg") is not None]
    dq = [r["q1_contact_deg"] - r["q1d_deg"] for r in records
          if r.get("q1_contact_deg") is not None and r.get("q1d_deg") is not None]
    return {
        **rate(records),
        "alpha_error_mean_deg": float(np.mean(err)) if err else math.nan,
        "alpha_error_sd_deg": float(np.std(err)) if len(err) > 1 else math.nan,
        "q1_error_mean_deg": float(np.mean(dq)) if dq else math.nan,
    }


def summarize_cylinder(records: list[dict]) -> dict:
    """The rate; the mean measured omega after the strikes and, per model, the mean of
    (measured - predicted) omega -- against the plan and against the strike that happened
    (the measured tip velocities and theta) -- over JSON trial records (as
    ``CylinderRecord.to_json`` writes them)."""
    meas = [r["omega_meas_rad_s"] for r in records if r.get("omega_meas_rad_s") is not None]
    out = {**rate(records),
           "omega_meas_mean_rad_s": float(np.mean(meas)) if meas else math.nan,
           "strike_dt_mean_ms": mean([r.get("strike_dt_ms") for r in records]),
           "theta_final_mean_deg": mean([r.get("theta_final_deg") for r in records]),
           "t_aligned_mean_s": mean([r.get("t_aligned_s") for r in records])}
    for key, tag in (("omega_pred_rad_s", "plan"), ("omega_at_contact_rad_s", "contact")):
        names = sorted({k for r in records for k in (r.get(key) or {})})
        for name in names:
            err = [r["omega_meas_rad_s"] - r[key][name] for r in records
                   if r.get("omega_meas_rad_s") is not None and (r.get(key) or {}).get(name) is not None]
            out[f"omega_error_{tag}_{name}_rad_s"] = float(np.mean(err)) if err else math.nan
    return out


@dataclass
class Cell:
    """The trials at one value of a target's axis (SI): their records."""

    value: float
    records: list[Any] = field(default_factory=list)

    @property
    def caught(self) -> int:
        return sum(r.caught for r in self.records)


def run_cells(values: Sequence[float], trials: int, seed: int,
              run_one: Callable[[float, int], Any],
              progress: Callable[[int, int], None] | None = None) -> list[Cell]:
    """``trials`` seeded trials (seeds ``seed``, ``seed + 1``, ...) at each axis value;
    ``run_one(value, seed)`` runs one and returns its record; ``progress(done, total)``
    is called after each."""
    cells = []
    total = len(values) * trials
    done = 0
    for v in values:
        cell = Cell(v)
        for i in range(trials):
            cell.records.append(run_one(v, seed + i))
            done += 1
            if progress is not None:
                progress(done, total)
        cells.append(cell)
    return cells


def overall(cells: Sequence[Cell]) -> dict:
    """The rate over every trial of every cell."""
    return rate([{"caught": r.caught} for c in cells for r in c.records])
