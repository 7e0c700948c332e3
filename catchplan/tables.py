"""A design table: rows (flat dicts whose field names carry their unit, ready for text, CSV
or JSON) and notes for stderr. Each target makes its own (``catchplan.ball.table``,
``catchplan.cylinder.table``); :mod:`catchplan.targets` says which."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Table:
    """A design table: rows and notes.

    Parameters
    ----------
    rows : list of dict
        Flat rows whose field names carry their unit (``q1d_deg``), ready for text, CSV or
        JSON; each has a bool ``reachable``.
    notes : list of str
        Lines for stderr (what the rows cannot say).
    """
    rows: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def reachable(self) -> list[dict]:
        """The rows the hand can reach (list of dict)."""
        return [r for r in self.rows if r["reachable"]]
