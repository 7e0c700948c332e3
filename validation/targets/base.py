"""What the simulator needs of a target: the :class:`SimTarget` protocol and its pieces.

A target is one class (:class:`catchplan.validation.targets.ball.BallTarget`,
:class:`~catchplan.validation.targets.cylinder.CylinderTarget`) registered once in
:data:`catchplan.validation.targets.SIM_TARGETS`, beside its analytic side in
:data:`catchplan.targets.TARGETS`. It owns

* its trial: how a command line or a sweep cell becomes one (:meth:`SimTarget.trial`,
  :meth:`~SimTarget.from_cell`), the episode that runs it and the rule that judges it
  (:meth:`~SimTarget.run`, :attr:`~SimTarget.rule`), its body as an engine builds it
  (:meth:`~SimTarget.body`);
* its controls: the options of ``catchplan validate`` and the quantities of ``catchplan
  sweep --vary`` (:class:`Control`; the command line makes its options from them);
* its records' summaries, tables and figures' titles;
* its strategy: the candidates ``catchplan design`` screens, the tie-break of its choice
  and the keys of a strategy file's choice (:class:`StrategySchema`).

:class:`TargetBase` gives the defaults a target may keep. Nothing outside a target's own
module and its registration names it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

from catchplan.errors import CatchplanError
from catchplan.params import Params
from catchplan.targets import TARGETS, Target

from .. import run as run_mod
from ..engines.world import Body


@dataclass(frozen=True)
class Control:
    """A control of a target: an option of ``catchplan validate`` (``--passive``,
    ``--strike-offset-ms``), or a quantity a sweep may vary (a switch: 0 or 1).

    Parameters
    ----------
    name : str
        The key in a trial's controls and in a sweep cell.
    flag : str
        The option (``--q1d-offset``), or how a message names the quantity.
    default : Any
        Its value unless given; a bool makes the option a flag.
    low, high : float
        The range a number must lie in.
    low_open : bool
        Whether ``low`` itself is out of the range.
    unit : str
        Its unit on the command line (``deg``, ``ms``).
    help : str
        The option's help text (the command line puts the target's name before it).
    metavar : str
        The option's value in its help (``DEG``).
    option_default : Any
        The option's default where it differs from ``default`` (``--alpha``'s None: "the
        strategy decides").
    switch : bool
        As a sweep quantity: 0 (off) or 1 (on) only.
    """

    name: str
    flag: str
    default: Any
    low: float = -math.inf
    high: float = math.inf
    unit: str = ""
    low_open: bool = False
    switch: bool = False
    help: str = ""
    metavar: str = ""
    option_default: Any = ...

    @classmethod
    def vary_switch(cls, name: str) -> Control:
        """The sweep quantity ``name`` as a switch: 0 (off, the default) or 1 (on).

        Parameters
        ----------
        name : str
            The key in a sweep cell (``passive``, ``plain``).

        Returns
        -------
        Control
            Named in messages as ``--vary NAME``.
        """
        return cls(name, f"--vary {name}", 0.0, 0.0, 1.0, switch=True)

    def given(self, controls: Mapping[str, Any]) -> bool:
        """Whether the controls set this control away from its default.

        Parameters
        ----------
        controls : mapping of str to object
            The trial's controls by :attr:`Control.name`.

        Returns
        -------
        bool
            True where its value is neither None nor its default.
        """
        v = controls.get(self.name, self.default)
        return v is not None and v != self.default

    @property
    def is_flag(self) -> bool:
        """Whether the option is a flag (bool: its default is a bool)."""
        return isinstance(self.default, bool)

    @property
    def unset(self) -> Any:
        """The option's default (:attr:`option_default`, else :attr:`default`)."""
        return self.default if self.option_default is ... else self.option_default

    def check(self, value: Any, flag: str | None = None) -> None:
        """Refuse a number outside the control's range.

        Parameters
        ----------
        value : object
            The value; a bool or None is not checked.
        flag : str, optional
            How the message names it (default :attr:`flag`).

        Raises
        ------
        CatchplanError
            Outside the range, or a switch that is neither 0 nor 1 (one line).
        """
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
    """A target in ``catchplan referee`` (:mod:`catchplan.validation.referee`).

    What its row keeps of a record, the measured quantity and the per-model predictions at
    the contact, how an error is expressed, and how its tables and figure are laid out.

    Parameters
    ----------
    keys : tuple of str
        The record's keys a row keeps.
    measured, predicted : str
        The record's measured quantity and its per-model predictions.
    unit : str
        The quantity's unit.
    case : tuple of str
        The keys that tell cases apart.
    error_text : str
        The error's unit, as the text tables say it.
    what : str
        The action, for titles ("the knock").
    quantity : str
        The measured quantity, for titles ("U_alpha").
    x, x_label, y_label : str
        The figure's abscissa key and the axes' labels.
    relative : bool
        Errors in % of the measured value, else in ``unit``.
    control : (str, str), optional
        The control the referee varies beside the axis: its flag's name and the record key
        it becomes.
    columns : tuple of str
        Extra columns of the text table.
    group : str, optional
        The figure draws a line per value of this key.
    group_label : str
        Each line's label, ``group_label.format(value)``.
    band : float
        The figure shades +-``band``.
    tolerance : float
        The absolute error a model must stay within to count as describing a case
        (:func:`catchplan.validation.referee.model_errors`: 1 deg for U_alpha, 10 % for omega).
    spread_margin : float
        What a model's largest absolute error over the engines may exceed their spread by
        and still count as within it (:func:`catchplan.validation.referee.spread`).
    at_finger : str, optional
        The record's per-model predictions at the finger's whole measured state.
    measured_knock : str, optional
        The measured quantity right after the action, where it differs from the reading.
    narrow : callable
        ``narrow(trial)``: the trial as the referee runs it.
    """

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
        """The figure's layout, as :func:`catchplan.outputs.plots.fig_referee` takes it.

        Returns
        -------
        dict
            ``x``, ``x_label``, ``y_label``, ``group``, ``group_label``, ``band``, ``what``,
            ``quantity``.
        """
        return {"x": self.x, "x_label": self.x_label, "y_label": self.y_label,
                "group": self.group, "group_label": self.group_label, "band": self.band,
                "what": self.what, "quantity": self.quantity}


@dataclass(frozen=True)
class StrategySchema:
    """What a target's strategy holds and how ``catchplan design`` screens for it.

    Parameters
    ----------
    key : str
        The candidate's key in a design's sweep cells (the ball's ``alpha_d``).
    fields : mapping of str to type
        A choice's own keys in a strategy file and their types, in the file's order (the
        ball's ``alpha_d_deg``), beyond the keys every choice has.
    option : Control, optional
        The ``catchplan design`` option that lists the candidates (the ball's ``--alphas``,
        its ``default`` the list's text, ``low`` and ``high`` each candidate's range);
        without one the target's :attr:`candidates` are screened.
    candidates : tuple of float
        The candidates where the target has no option (the cylinder's strike 0 and plain
        close 1).
    tiebreak : str
        The column of :func:`catchplan.validation.design.choose` that breaks a tie
        (the ball's ``window_deg``), the target's :meth:`SimTarget.tiebreak`.
    tiebreak_text : str
        What breaks a tie, for the table's header ("the widest q1 window").
    shown : tuple of str
        The choice's own keys that ``catchplan design``'s table shows (default: all).
    extras : mapping of str to Control
        Sweep-cell quantities a candidate may set beside its ``key`` (the cylinder's
        ``open_lean_deg``): each is a cell key, a ``validate`` control and, where a choice
        sets it, a choice's key of the same name; a candidate without it runs the
        control's default. The target's :meth:`SimTarget.design_candidates` makes them.
    grid : bool
        Whether the candidates lie on a grid of ``key`` whose neighbours score a candidate
        too (the ball's alpha_d); otherwise each scores alone (the cylinder's actions).
    """

    key: str
    fields: Mapping[str, type]
    option: Control | None = None
    candidates: tuple[float, ...] = ()
    tiebreak: str = "tiebreak"
    tiebreak_text: str = ""
    shown: tuple[str, ...] | None = None
    extras: Mapping[str, Control] = field(default_factory=dict)
    grid: bool = True

    def fragment(self, cell: Mapping[str, Any]) -> dict[str, float]:
        """A cell's candidate.

        Parameters
        ----------
        cell : mapping of str to float
            A sweep cell, or a summary of one.

        Returns
        -------
        dict of str to float
            Its ``key`` and the :attr:`extras` it sets.
        """
        return {k: float(cell[k]) for k in (self.key, *self.extras) if k in cell}

    def extra_fields(self, fields: Mapping[str, Any]) -> dict[str, float]:
        """The :attr:`extras` a choice (or a cell) sets.

        Parameters
        ----------
        fields : mapping of str to object
            A choice's keys, or a cell's quantities.

        Returns
        -------
        dict of str to float
            Each extra it sets, by name.
        """
        return {k: float(fields[k]) for k in self.extras if k in fields}

    @property
    def shown_fields(self) -> tuple[str, ...]:
        """The choice's own keys ``catchplan design``'s table shows (tuple of str)."""
        return tuple(self.fields) if self.shown is None else self.shown


@runtime_checkable
class SimTarget(Protocol):
    """One target in the simulator (see the module docstring).

    Values on its axis are SI (``trial``'s ``value``: D [m], theta [rad]); a sweep cell's are
    in the axis key's unit.
    """

    # read-only members (a subclass sets them as class attributes)
    @property
    def name(self) -> str:
        """Its name, the one of its analytic side in :data:`catchplan.targets.TARGETS`."""
        ...

    @property
    def rule(self) -> str:
        """The judgement, in one sentence, for tables and documents."""
        ...

    @property
    def controls(self) -> tuple[Control, ...]:
        """The options of ``catchplan validate`` that select a control of this target."""
        ...

    @property
    def specials(self) -> Mapping[str, Control]:
        """The sweep's own quantities of this target (not parameter keys), with ranges."""
        ...

    @property
    def trial_columns(self) -> tuple[str, ...]:
        """The columns of the text table of trials."""
        ...

    @property
    def csv_columns(self) -> tuple[str, ...]:
        """The extra columns of its CSV."""
        ...

    @property
    def referee(self) -> RefereeSpec | None:
        """How ``catchplan referee`` runs and shows it (None: the referee does not)."""
        ...

    @property
    def strategy(self) -> StrategySchema:
        """What its strategy holds and how ``catchplan design`` screens for it."""
        ...

    @property
    def core(self) -> Target:
        """Its analytic side (:data:`catchplan.targets.TARGETS`): the axis, the models."""
        ...

    def body(self, p: Params, position, orientation=(0.0, 0.0, 0.0, 1.0),
             velocity=(0.0, 0.0, 0.0)) -> Body:
        """The target's body as an engine builds it (:meth:`.world.World.add_body`).

        Parameters
        ----------
        p : Params
            The parameter set.
        position : array_like
            Its centre (x, y, z) in the world [m].
        orientation : array_like
            Its quaternion (x, y, z, w).
        velocity : array_like
            Its initial velocity [m/s].

        Returns
        -------
        Body
            Shape, size, mass, inertia and material.
        """
        ...

    def material(self, p: Params) -> tuple[float, float]:
        """The target's pair with the hand.

        Parameters
        ----------
        p : Params
            The parameter set.

        Returns
        -------
        (float, float)
            Restitution and friction.
        """
        ...

    def trial(self, value: float, seed: int, model: str, vision: str,
              controls: Mapping[str, Any]) -> Any:
        """The trial ``catchplan validate`` runs at one axis value.

        Parameters
        ----------
        value : float
            The axis value in SI (D [m], theta [rad]).
        seed : int
            The trial's seed.
        model : str
            The target's impact model the trial plans with.
        vision : str
            ``"render"`` or ``"ideal"``.
        controls : mapping of str to object
            The trial's controls by :attr:`Control.name`.

        Returns
        -------
        object
            The target's trial (a frozen dataclass).
        """
        ...

    def run(self, p: Params, trial: Any, substeps: int | None = None, gui: bool = False,
            frames: bool = False, until_acted: bool = False) -> Any:
        """Run one trial.

        Parameters
        ----------
        p : Params
            The parameter set.
        trial : object
            The target's trial (:meth:`trial`, :meth:`from_cell`).
        substeps : int, optional
            Physics steps per 1 ms tick (default the engine's).
        gui : bool
            Watch it in the engine's window.
        frames : bool
            Keep the camera frames for a filmstrip.
        until_acted : bool
            Stop once the action is measured (the referee).

        Returns
        -------
        object
            Its record: ``to_json()``, ``caught``, ``seed``, ``axis_value``, ``frames``.
        """
        ...

    def from_cell(self, cell: Mapping[str, float], job: Any) -> Any:
        """The trial of a sweep cell.

        Parameters
        ----------
        cell : mapping of str to float
            The cell's quantities (the axis key's unit).
        job : object
            The sweep's job: its model, vision and seed.

        Returns
        -------
        object
            The target's trial.
        """
        ...

    def check(self, controls: Mapping[str, Any], values: Sequence[float], p: Params,
              model: str) -> None:
        """Refuse contradictory controls and what cannot be simulated.

        Parameters
        ----------
        controls : mapping of str to object
            The trial's controls by :attr:`Control.name`.
        values : sequence of float
            The axis values (SI).
        p : Params
            The parameter set.
        model : str
            The target's impact model the trial plans with.

        Raises
        ------
        CatchplanError
            What cannot be run, in one line.
        """
        ...

    def check_cell(self, cell: Mapping[str, float]) -> None:
        """Refuse a sweep cell whose quantities contradict each other.

        Parameters
        ----------
        cell : mapping of str to float
            The cell.

        Raises
        ------
        CatchplanError
            A contradiction, in one line.
        """
        ...

    def summarize(self, records: list[dict]) -> dict:
        """The summary of JSON records.

        Parameters
        ----------
        records : list of dict
            Trial records (``to_json()``).

        Returns
        -------
        dict
            The rate and its 95 % Wilson interval, and the target's own errors.
        """
        ...

    def variant(self, controls: Mapping[str, Any], model: str) -> str:
        """The variant the controls ask for, for titles.

        Parameters
        ----------
        controls : mapping of str to object
            The trial's controls by :attr:`Control.name`.
        model : str
            The target's impact model the trial plans with.

        Returns
        -------
        str
            For example ``"strategy"`` or ``"plain close"``.
        """
        ...

    def header(self, controls: Mapping[str, Any], model: str) -> str:
        """The run, for tables.

        Parameters
        ----------
        controls : mapping of str to object
            The trial's controls by :attr:`Control.name`.
        model : str
            The target's impact model the trial plans with.

        Returns
        -------
        str
            One line.
        """
        ...

    def cell_columns(self, model: str) -> tuple[str, ...]:
        """The text table's summary columns.

        Parameters
        ----------
        model : str
            The target's impact model the trial plans with.

        Returns
        -------
        tuple of str
            Column keys.
        """
        ...

    def cell_value(self, value: float) -> float:
        """An axis value as a sweep cell's number.

        Parameters
        ----------
        value : float
            In SI.

        Returns
        -------
        float
            In the axis key's unit.
        """
        ...

    def text_row(self, record: dict) -> dict:
        """A record as the text table shows it.

        Parameters
        ----------
        record : dict
            A JSON record.

        Returns
        -------
        dict
            The row.
        """
        ...

    def doc_extras(self, controls: Mapping[str, Any]) -> dict:
        """What a JSON document says of the controls.

        Parameters
        ----------
        controls : mapping of str to object
            The trial's controls by :attr:`Control.name`.

        Returns
        -------
        dict
            Extra top-level keys.
        """
        ...

    def map_title(self, setup: dict, n: int, varied: Sequence[str],
                  fixed: Mapping[str, float]) -> str:
        """A success map's title.

        Parameters
        ----------
        setup : dict
            The log's set-up.
        n : int
            Trials in the log.
        varied : sequence of str
            The cell keys the map varies.
        fixed : mapping of str to float
            The cell keys that hold one value in every cell, with it (a control such as
            ``plain`` that the whole log shares).

        Returns
        -------
        str
            The title (empty: the map's own).
        """
        ...

    def frame_name(self, record: Any) -> str:
        """A record's filmstrip file name.

        Parameters
        ----------
        record : object
            A trial's record.

        Returns
        -------
        str
            For example ``ball-D6-seed0``.
        """
        ...

    def frame_title(self, record: Any, what: str) -> str:
        """A filmstrip's title.

        Parameters
        ----------
        record : object
            A trial's record.
        what : str
            What the strip shows.

        Returns
        -------
        str
            The title.
        """
        ...

    def film_labels(self, record: Any) -> dict[str, str]:
        """The filmstrip's label of each finger: its role in this target's catch.

        Parameters
        ----------
        record : object
            A trial's record.

        Returns
        -------
        dict of str to str
            Label by finger (``R``, ``L``, ``M``).
        """
        ...

    def tiebreak(self, p: Params, model: str, value: float, candidate: float) -> float:
        """What breaks a tie between candidates of equal catch rates; higher wins.

        Parameters
        ----------
        p : Params
            The parameter set.
        model : str
            The target's impact model the trial plans with.
        value : float
            The axis value (the axis key's unit).
        candidate : float
            The candidate (:attr:`StrategySchema.key`).

        Returns
        -------
        float
            The score; NaN counts lowest.
        """
        ...

    def choice_fields(self, p: Params, model: str, value: float, candidate: float) -> dict:
        """A strategy file's own keys for a chosen candidate.

        Parameters
        ----------
        p : Params
            The parameter set.
        model : str
            The target's impact model the trial plans with.
        value : float
            The axis value (the axis key's unit).
        candidate : float
            The candidate chosen there.

        Returns
        -------
        dict
            The keys of :attr:`StrategySchema.fields`.
        """
        ...

    def check_choice(self, fields: Mapping[str, Any], where: str) -> None:
        """Refuse a strategy file's choice whose own keys cannot be used.

        Parameters
        ----------
        fields : mapping of str to object
            A choice's own keys (:attr:`StrategySchema.fields`).
        where : str
            How the message names the choice.

        Raises
        ------
        CatchplanError
            What is wrong, in one line.
        """
        ...

    def choice_cell(self, fields: Mapping[str, Any]) -> dict[str, float]:
        """A choice as a sweep cell's own quantities.

        Parameters
        ----------
        fields : mapping of str to object
            A choice's own keys (:attr:`StrategySchema.fields`).

        Returns
        -------
        dict of str to float
            The cell's quantities.
        """
        ...

    def choice_controls(self, fields: Mapping[str, Any]) -> dict[str, Any]:
        """A choice as ``catchplan validate``'s controls.

        Parameters
        ----------
        fields : mapping of str to object
            A choice's own keys (:attr:`StrategySchema.fields`).

        Returns
        -------
        dict
            Controls by name.
        """
        ...

    def describe_choice(self, fields: Mapping[str, Any]) -> str:
        """A choice in a few words.

        Parameters
        ----------
        fields : mapping of str to object
            A choice's own keys (:attr:`StrategySchema.fields`).

        Returns
        -------
        str
            For example ``alpha_d = -10 deg``.
        """
        ...

    def candidate_label(self, candidate: float) -> str:
        """A candidate as a strategy file's screening counts name it.

        Parameters
        ----------
        candidate : float
            The candidate.

        Returns
        -------
        str
            Its label.
        """
        ...

    def design_candidates(self, option: Sequence[float] | None) -> list[dict[str, float]]:
        """``catchplan design``'s candidates at each axis value, as sweep-cell quantities.

        Parameters
        ----------
        option : sequence of float, optional
            The values of the schema's design option (the ball's ``--alphas``), None
            where it has none or it was not given.

        Returns
        -------
        list of dict of str to float
            Each candidate's cell quantities: its :attr:`StrategySchema.key` and any
            :attr:`StrategySchema.extras` it sets.
        """
        ...

    def cell_summary(self, cell: run_mod.Cell) -> dict:
        """A cell's axis value and the summary of its records.

        Parameters
        ----------
        cell : catchplan.validation.run.Cell
            The cell's axis value and records.

        Returns
        -------
        dict
            The axis key, then :meth:`summarize`'s keys.
        """
        ...

    def refuse_foreign(self, controls: Mapping[str, Any], others) -> None:
        """Refuse the controls of other targets that were given; check this target's ranges.

        Parameters
        ----------
        controls : mapping of str to object
            The trial's controls by :attr:`Control.name`.
        others : iterable of SimTarget
            The other registered targets.

        Raises
        ------
        CatchplanError
            A control of another target, or one out of range (one line).
        """
        ...


class TargetBase:
    """Defaults for a :class:`SimTarget`.

    A subclass sets the attributes and writes the methods its target needs beyond these;
    each default is the protocol's method of the same name.
    """

    name: ClassVar[str] = ""
    rule: ClassVar[str] = ""
    controls: ClassVar[tuple[Control, ...]] = ()
    specials: ClassVar[Mapping[str, Control]] = {}
    trial_columns: ClassVar[tuple[str, ...]] = ()
    csv_columns: ClassVar[tuple[str, ...]] = ()
    referee: ClassVar[RefereeSpec | None] = None
    strategy: ClassVar[StrategySchema] = StrategySchema("", {})

    @property
    def core(self) -> Target:
        return TARGETS.get(self.name)

    def check_cell(self, cell: Mapping[str, float]) -> None:
        return None

    def cell_value(self, value: float) -> float:
        return float(value)

    def text_row(self, record: dict) -> dict:
        return dict(record)

    def doc_extras(self, controls: Mapping[str, Any]) -> dict:
        return {}

    def map_title(self, setup: dict, n: int, varied: Sequence[str],
                  fixed: Mapping[str, float]) -> str:
        return ""

    def frame_name(self, record: Any) -> str:
        return str(record)

    def frame_title(self, record: Any, what: str) -> str:
        return ""

    def film_labels(self, record: Any) -> dict[str, str]:
        return {f: f for f in ("R", "L", "M")}

    def tiebreak(self, p: Params, model: str, value: float, candidate: float) -> float:
        return math.nan

    def design_candidates(self, option: Sequence[float] | None) -> list[dict[str, float]]:
        """``catchplan design``'s candidates as cell quantities: one per value of the
        schema's option (``option``, parsed), or the schema's fixed ``candidates``."""
        s = self.strategy
        values = s.candidates if s.option is None or option is None else option
        return [{s.key: float(v)} for v in values]

    def check_choice(self, fields: Mapping[str, Any], where: str) -> None:
        return None

    def candidate_label(self, candidate: float) -> str:
        return f"{candidate:g}"

    def cell_summary(self, cell: run_mod.Cell) -> dict:
        """A cell's axis value and the summary of its records."""
        return {self.core.axis.key: self.cell_value(cell.value),
                **self.summarize([r.to_json() for r in cell.records])}

    def summarize(self, records: list[dict]) -> dict:
        return run_mod.rate(records)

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


__all__ = ["Control", "RefereeSpec", "SimTarget", "StrategySchema", "TargetBase"]
