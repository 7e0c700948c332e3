"""Many trials, summarised: the library side of ``catchplan validate``."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from catchplan.stats import wilson

from .episode import BallRecord, run_ball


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
    return _run(Cell, run_ball, p, Ds, trials, seed, make_trial, progress, kw)


def _run(cell_type, run_one, p, values, trials, seed, make_trial, progress, kw) -> list:
    """The cells of ``cell_type``, one per value, each with ``trials`` seeded runs of
    ``run_one(p, make_trial(value, seed + i), **kw)``."""
    cells = []
    total = len(values) * trials
    done = 0
    for v in values:
        cell = cell_type(v)
        for i in range(trials):
            cell.records.append(run_one(p, make_trial(v, seed + i), **kw))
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


# --- the cylinder ---------------------------------------------------------------------------


@dataclass
class CylinderCell:
    """The trials at one theta: their records and the success rate with its interval."""

    theta: float
    records: list = field(default_factory=list)

    @property
    def caught(self) -> int:
        return sum(r.caught for r in self.records)

    def summary(self) -> dict:
        return {"theta_deg": round(math.degrees(self.theta), 9),
                **summarize_cylinder_records([r.to_json() for r in self.records])}


def summarize_cylinder_records(records: list[dict]) -> dict:
    """Trials, caught, rate and its Wilson interval; the mean measured omega after the
    strikes and, per model, the mean of (measured - predicted) omega -- against the plan
    and against the strike that happened (the measured tip velocities and theta) -- over
    JSON trial records (as ``CylinderRecord.to_json`` writes them)."""
    n = len(records)
    caught = sum(bool(r.get("caught")) for r in records)
    lo, hi = wilson(caught, n)
    meas = [r["omega_meas_rad_s"] for r in records if r.get("omega_meas_rad_s") is not None]
    out = {"trials": n, "caught": caught, "rate": caught / n if n else math.nan,
           "wilson95_low": lo, "wilson95_high": hi,
           "omega_meas_mean_rad_s": float(np.mean(meas)) if meas else math.nan,
           "strike_dt_mean_ms": _mean([r.get("strike_dt_ms") for r in records]),
           "theta_final_mean_deg": _mean([r.get("theta_final_deg") for r in records]),
           "t_aligned_mean_s": _mean([r.get("t_aligned_s") for r in records])}
    for key, tag in (("omega_pred_rad_s", "plan"), ("omega_at_contact_rad_s", "contact")):
        names = sorted({k for r in records for k in (r.get(key) or {})})
        for name in names:
            err = [r["omega_meas_rad_s"] - r[key][name] for r in records
                   if r.get("omega_meas_rad_s") is not None and (r.get(key) or {}).get(name) is not None]
            out[f"omega_error_{tag}_{name}_rad_s"] = float(np.mean(err)) if err else math.nan
    return out


def _mean(values) -> float:
    v = [x for x in values if x is not None]
    return float(np.mean(v)) if v else math.nan


def run_cylinder_cells(p, thetas, trials: int, seed: int, make_trial, progress=None,
                       **kw) -> list[CylinderCell]:
    """``trials`` seeded cylinder trials at each theta of ``thetas`` [rad]
    (``make_trial(theta, seed)``; ``kw`` go to :func:`run_cylinder`)."""
    from .cylinder_episode import run_cylinder

    return _run(CylinderCell, run_cylinder, p, thetas, trials, seed, make_trial, progress, kw)
