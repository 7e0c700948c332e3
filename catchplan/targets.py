"""What can be caught: the registry of targets, the only place that knows their names.

A :class:`Target` is one kind of catch with its analytic home (``catchplan.ball``,
``catchplan.cylinder``): the quantity its tables, validations and sweeps run over
(:class:`Axis`: the ball's drop offset D in cm, the cylinder's axis angle theta in
degrees), its registry of impact models and default, and its design table. The command
line's ``--target`` choices, the table columns, the sweep cells and summaries, the plots
and the replay of logs read :data:`TARGETS`; the simulator's side of each target
registers in :mod:`catchplan.validation.targets`. Adding a third target is its own
modules and one registration in each of the two registries.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from .errors import CatchplanError
from .registry import Registry
from .tables import Table


@dataclass(frozen=True)
class Range:
    """An interval of valid values, open or closed at each end.

    Parameters
    ----------
    low, high : float
        The ends (default the whole real line).
    low_open, high_open : bool
        Whether each end is excluded.
    """

    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False


@dataclass(frozen=True)
class Axis:
    """The quantity a target's tables, validations and sweeps run over.

    Parameters
    ----------
    key : str
        Its name in JSON and sweep cells, with its unit (``D_cm``, ``theta_deg``).
    flag : str
        Its command-line option (``--D``).
    unit : {"cm", "deg"}
        The unit of command-line values; :meth:`to_si` makes them SI (m, rad).
    description : str
        What it is, for help texts.
    table, simulated : Range
        The ranges a design table and a simulator command take.
    paper : tuple of float
        The paper's range, marked in maps.
    default : str
        The list every command takes when given none (``2:8:2``, ``start:stop:step``): one
        default, so that `table`, `validate`, `sweep`, `design` and `referee` speak of the
        same cells unless told.
    """

    key: str
    flag: str
    unit: str
    description: str
    table: Range
    simulated: Range
    paper: tuple[float, float] = (-math.inf, math.inf)
    default: str = ""

    @property
    def name(self) -> str:
        """The key without its unit (str): ``D``, ``theta``."""
        return self.key.rsplit("_", 1)[0]

    @property
    def label(self) -> str:
        """The name with its unit in brackets (str): ``D [cm]``."""
        return f"{self.name} [{self.unit}]"

    def to_si(self, value: float) -> float:
        """A command-line value in SI.

        Parameters
        ----------
        value : float
            In the axis's unit (cm or deg).

        Returns
        -------
        float
            In m (cm / 100) or rad.
        """
        return math.radians(value) if self.unit == "deg" else value / 100.0

    def from_si(self, value: float) -> float:
        """An SI value in the axis's unit, the inverse of :meth:`to_si`.

        Parameters
        ----------
        value : float
            In m or rad.

        Returns
        -------
        float
            In cm or deg.
        """
        return math.degrees(value) if self.unit == "deg" else value * 100.0


@dataclass(frozen=True)
class Target:
    """One kind of catch, as the analytic core knows it.

    Its simulator side is the :class:`catchplan.validation.targets.base.SimTarget` of the
    same name.

    Parameters
    ----------
    name, description : str
        Its registered name and what it is.
    axis : Axis
        The quantity its tables, validations and sweeps run over.
    models : Registry
        Its impact models.
    default_model : str
        The one every command uses unless told.
    table : callable
        ``table(values, p, model, **options) -> Table``: the design table at axis values in
        SI (None: the default), with the options named in ``table_options`` (the ball's
        ``alphas``).
    table_columns : callable
        ``table_columns(models) -> tuple of str``: the text table's columns.
    table_digits : dict of str to int
        Digits of named columns in the text table.
    table_default_digits : int
        Digits of its other columns.
    table_options : tuple of str
        The options ``table`` takes beyond the axis values.
    table_header : str
        The text table's first line.
    sensitivity : bool
        Whether dq1d/dp is derived (``table --sensitivity``).
    """

    name: str
    description: str
    axis: Axis
    models: Registry
    default_model: str
    table: Callable[..., Table]
    table_columns: Callable[[Sequence[str]], tuple[str, ...]]
    table_digits: dict[str, int] = field(default_factory=dict)
    table_default_digits: int = 2  # digits of the text table's other columns
    table_options: tuple[str, ...] = ()
    table_header: str = ""
    sensitivity: bool = False  # whether dq1d/dp is derived (``table --sensitivity``)

    def model(self, name: str | None) -> str:
        """A model name checked against this target's models.

        Parameters
        ----------
        name : str or None
            A model name; None: the target's default.

        Returns
        -------
        str
            The name.

        Raises
        ------
        CatchplanError
            Where it is not this target's model, saying whose it is (one line).
        """
        name = self.default_model if name is None else name
        if name not in self.models:
            others = [t.name for t in TARGETS if t is not self and name in t.models]
            what = f"is a {others[0]} model, not a {self.name} model" if others else \
                f"is not a {self.name} model"
            raise CatchplanError(f"--model {name!r} {what}; choose from "
                                 f"{', '.join(self.models.names())}")
        return name


TARGETS: Registry[Target] = Registry("target")


def _ball() -> Target:
    from . import ball
    from .ball import table

    return Target(
        "ball", "a falling ball, knocked by one finger toward the grasp (paper sec. III)",
        Axis("D_cm", "--D", "cm", "drop offset D from the hand centre", Range(0.0),
             Range(0.0, 20.0, low_open=True), paper=(2.0, 8.0), default="2:8:2"),
        ball.BALL_MODELS, ball.DEFAULT_BALL_MODEL,
        lambda values, p, model, alphas=None: table.ball_table(values, alphas, p, model),
        lambda models: table.BALL_COLUMNS,
        {"D_cm": 2, "alpha_d_deg": 2, "q1d_deg": 3, "contact_angle_deg": 2,
         "contact_height_mm": 1, "tip_speed_m_s": 3, "u_out_m_s": 3, "impulse_N_s": 4,
         "spin_rad_s": 1},
        table_options=("alphas",), table_header="q1d for each D and alpha_d", sensitivity=True)


def _cylinder() -> Target:
    from . import cylinder
    from .cylinder import table

    return Target(
        "cylinder", "a falling cylinder, struck by two fingers into the grasp (paper sec. IV)",
        Axis("theta_deg", "--theta", "deg", "axis angle theta in the horizontal plane",
             Range(-90.0, 90.0, True, True), Range(-90.0, 90.0, True, False), paper=(0.0, 50.0),
             default="0:50:10"),
        cylinder.CYLINDER_MODELS, cylinder.DEFAULT_CYLINDER_MODEL,
        table.cylinder_table,
        table.cylinder_columns, {"impulse_N_s": 5, "tip_speed_m_s": 3, "tip_speed_max_m_s": 3},
        table_default_digits=1,
        table_header="cylinder strikes by F1 and F2 (omega toward theta = 0; top: the "
                     "model's omega at the finger's top tip speed; apart: its omega with "
                     "F2's strike 1 us after F1's; arm = I omega / P per finger)")


TARGETS.register(_ball())
TARGETS.register(_cylinder())
