"""A design table: rows (flat dicts whose field names carry their unit, ready for text, CSV
or JSON) and notes for stderr. Each target makes its own (``catchplan.ball.table``,
``catchplan.cylinder.table``); :mod:`catchplan.targets` says which."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Table:
    rows: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def reachable(self) -> list[dict]:
        return [r for r in self.rows if r["reachable"]]
