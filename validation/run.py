"""Many trials, summarised: the library side of ``catchplan validate``.

A :class:`Cell` is the trials at one value of a target's axis (a D, a theta); its summary
is the target's (:meth:`.targets.base.SimTarget.summarize`): trials, caught, the rate and its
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
    is called before the first (``done`` 0: the clock starts) and after each."""
    cells = []
    total = len(values) * trials
    done = 0
    if progress is not None:
        progress(0, total)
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
    """:func:`rate` over every trial of every cell (the records' JSON, as each cell's
    summary reads them: the rested and inverted counts too)."""
    return rate([r.to_json() for c in cells for r in c.records])
