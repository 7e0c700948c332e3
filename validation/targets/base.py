"""What the simulator needs of a target: :class:`SimTarget` (registered in :mod:`.targets`).

A :class:`SimTarget` says how to run one seeded trial of the target (:attr:`trial`,
:attr:`run`), which controls it takes and what they mean, how a sweep cell becomes a trial
(its extra varied quantities, :attr:`specials`), how its records are summarised and
tabulated, and the rule that judges it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from catchplan.errors import CatchplanError
from catchplan.targets import TARGETS, Target

from .. import run as run_mod


@dataclass(frozen=True)
class Control:
    """A control option of ``catchplan validate`` (``--passive``, ``--strike-offset-ms``):
    its flag, default, and the range a number must lie in."""

    name: str
    flag: str
    default: Any
    low: float = -math.inf
    high: float = math.inf
    unit: str = ""
    low_open: bool = False
    switch: bool = False  # as a sweep quantity: 0 (off) or 1 (on) only

    def given(self, controls: Mapping[str, Any]) -> bool:
        v = controls.get(self.name, self.default)
        return v is not None and v != self.default

    def check(self, value: Any, flag: str | None = None) -> None:
        """Refuse a number outside the range (``flag`` names it in the message)."""
        if isinstance(value, bool) or value is None:
            return
        if self.switch and value not in (0, 1):
            raise CatchplanError(f"{flag or self.flag}={value:g}: a switch, 0 (off) or 1 (on)")
        below = value <= self.low if self.low_open else value < self.low
        if not math.isfinite(value) or below or value > self.high:
            lo = "(" if self.low_open else "["
            raise CatchplanError(f"{flag or self.flag}={value:g} is out of range; valid range "
                                 f"{lo}{self.low:g}, {self.high:g}] {self.unit}".rstrip())


@dataclass(frozen=True)
class RefereeSpec:
    """A target in ``catchplan referee`` (:mod:`.referee`): what its row keeps of a record,
    the measured quantity and the per-model predictions at the contact, how an error is
    expressed, and how its tables and figure are laid out.

    ``case`` names the keys that tell cases apart; ``control`` the control the referee
    varies beside the axis (its flag's name, the record key it becomes), if any;
    ``relative``: errors in % of the measured value, else in ``unit``; ``narrow`` the trial
    as the referee runs it. The figure plots each case's error against ``x``, a line per
    value of ``group`` (labelled ``group_label.format(value)``), shading +-``band``;
    ``tolerance`` is the |error| a model must stay within to count as describing a case
    (:func:`.referee.model_errors`: the 1 deg criterion for U_alpha, 10 % for omega);
    ``spread_margin`` what a model's largest |error| over the engines may exceed their spread
    by and still count as within it (:func:`.referee.spread`: the spread test's 0.5 deg, 5 %);
    ``at_finger`` the record's per-model predictions at the finger's whole measured state
    (the ball's tip joint as it was, :data:`.referee.AT`), if the target has them;
    ``measured_knock`` the measured quantity right after the action where it differs from
    the reading (the ball's direction with the flight's gravity taken out,
    :data:`.referee.MEASURED`)."""

    keys: tuple[str, ...]
    measured: str
    predicted: str
    unit: str
    case: tuple[str, ...]
    error_text: str  # the error's unit, as the text tables say it
    what: str  # the action, for titles ("the knock")
    quantity: str  # the measured quantity, for titles ("U_alpha")
    x: str
    x_label: str
    y_label: str
    relative: bool = False
    control: tuple[str, str] | None = None
    columns: tuple[str, ...] = ()  # extra columns of the text table
    group: str | None = None
    group_label: str = ""
    band: float = 0.0
    tolerance: float = 0.0
    spread_margin: float = 0.0
    at_finger: str | None = None
    measured_knock: str | None = None
    narrow: Callable[[Any], Any] = lambda trial: trial

    def layout(self) -> dict:
        """The figure's layout, as :func:`catchplan.plots.fig_referee` takes it."""
        return {"x": self.x, "x_label": self.x_label, "y_label": self.y_label,
                "group": self.group, "group_label": self.group_label, "band": self.band,
                "what": self.what, "quantity": self.quantity}


@dataclass(frozen=True)
class SimTarget:
    """One target in the simulator (see the module docstring).

    ``trial(value, seed, model, vision, controls)`` builds the trial at an axis value (SI);
    ``run(p, trial, substeps=, gui=, frames=)`` returns its record; ``from_cell(cell, job)``
    the trial of a sweep cell; ``check(controls, values, p, model)`` refuses contradictory
    controls and what cannot be simulated; ``variant(controls, model)`` names the variant
    (for titles), ``header(controls, model)`` the run (for tables); ``cell_columns(model)``
    the text table's summary columns.
    """

    name: str
    rule: str
    controls: tuple[Control, ...]
    trial: Callable[..., Any]
    run: Callable[..., Any]
    from_cell: Callable[[Mapping[str, float], Any], Any]
    summarize: Callable[[list[dict]], dict]
    variant: Callable[[Mapping[str, Any], str], str]
    header: Callable[[Mapping[str, Any], str], str]
    check: Callable[..., None]
    trial_columns: tuple[str, ...]
    cell_columns: Callable[[str], tuple[str, ...]]
    csv_columns: tuple[str, ...]
    #: the sweep's own quantities of this target (not parameter keys), each with its range
    specials: Mapping[str, Control] = field(default_factory=dict)
    #: refuses a sweep cell whose quantities contradict each other (one line)
    check_cell: Callable[[Mapping[str, float]], None] = lambda cell: None
    cell_value: Callable[[float], float] = float  # axis value (SI) -> the cell's number
    text_row: Callable[[dict], dict] = dict  # a record as the text table shows it
    doc_extras: Callable[[Mapping[str, Any]], dict] = lambda c: {}
    map_title: Callable[[dict, int, list], str] = lambda setup, n, varied: ""  # success map
    frame_name: Callable[[Any], str] = str  # a record's filmstrip file name
    frame_title: Callable[[Any, str], str] = lambda r, what: ""  # its title
    referee: RefereeSpec | None = None  # how `catchplan referee` runs and shows it

    @property
    def core(self) -> Target:
        return TARGETS.get(self.name)

    def cell_summary(self, cell: run_mod.Cell) -> dict:
        """A cell's axis value and the summary of its records."""
        return {self.core.axis.key: self.cell_value(cell.value),
                **self.summarize([r.to_json() for r in cell.records])}

    def refuse_foreign(self, controls: Mapping[str, Any], others) -> None:
        """Refuse the controls of the ``others`` targets that were given; check the ranges
        of this target's."""
        mine = {c.name for c in self.controls}
        for other in others:
            for c in other.controls:
                if c.name not in mine and c.given(controls):
                    raise CatchplanError(f"{c.flag} is for --target {other.name}")
        for c in self.controls:
            c.check(controls.get(c.name, c.default))
