"""Strategy files: what ``catchplan design`` chose for a set-up, and how the simulator uses it.

A strategy is a choice per value of the target's axis -- the ball: the alpha_d to knock
toward at each D; the cylinder: strike or a plain close at each theta -- with the set-up it
was designed for (target, preset, every parameter, model, vision), the seeds that chose it
and the seeds that confirmed it, each choice's confirmed rate and Wilson interval, and the
versions. It is a TOML file (:func:`write`, :func:`read`); ``catchplan validate --strategy
FILE`` and ``catchplan sweep --strategy FILE`` use it (:meth:`Strategy.controls`,
:meth:`Strategy.cell`), and a preset ships one per target (:func:`preset_strategy`), which
``validate`` uses when no flag asks for something else.

A file for another target or another set-up, a malformed one, or one with an unknown key
is refused in one line (:class:`StrategyError`).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from catchplan.errors import CatchplanError
from catchplan.io import atomic_path
from catchplan.params import ParamError, Params, read_config_text

#: The file format's version (a file of another refuses to load).
FORMAT = 1
#: The vision modes a strategy may have been designed with.
VISIONS = ("render", "ideal")
#: Where a preset's strategies live: ``catchplan/presets/strategies/<preset>-<target>.toml``.
PRESET_FOLDER = "strategies"
class StrategyError(CatchplanError):
    """A strategy file that cannot be used; the message is one line."""


@dataclass(frozen=True)
class Choice:
    """The choice at one axis value (``D_cm`` or ``theta_deg``) and its confirmation.

    ``fields`` are the target's own keys (:attr:`.targets.base.StrategySchema.fields`: the
    ball's ``alpha_d_deg``; the cylinder's ``action``, its planned ``root_speed_rad_s`` at
    the nominal fall speed, NaN for a plain close, and F2's ``strike_offset_ms``)."""

    value: float
    fields: Mapping[str, Any] = field(default_factory=dict)
    caught: int = 0
    trials: int = 0
    unreachable: int = 0
    rate: float = math.nan
    wilson95_low: float = math.nan
    wilson95_high: float = math.nan
    screened: Mapping[str, str] = field(default_factory=dict)  # candidate -> "k/n"
    seeds: tuple[int, ...] = ()  # the confirming trials' seeds
    #: what the design found to say of it ("confirmed 5/10 against 3/3 screened: worse
    #: beyond chance"); a file without one has nothing said
    note: str = ""


@dataclass(frozen=True)
class Strategy:
    """A designed strategy (see the module docstring)."""

    target: str
    preset: str
    model: str
    vision: str
    seed: int
    screen_trials: int
    confirm_trials: int
    command: str
    params: Mapping[str, float]
    versions: Mapping[str, str]
    choices: tuple[Choice, ...]
    source: str = ""  # where it was read from (for messages)
    #: How the candidates were screened (:data:`.design.SCREENINGS`, with its round size):
    #: "fixed" (every candidate ``screen_trials``), or "sequential N" (rounds of N trials,
    #: a candidate dropped once beaten beyond chance). A file without it is "fixed".
    screening: str = "fixed"

    @property
    def sim(self):
        """The target (:data:`.targets.SIM_TARGETS`), which says what a choice means."""
        from .targets import sim_target

        return sim_target(self.target)

    @property
    def axis(self):
        """The target's axis (:mod:`catchplan.targets`): its key, name and unit."""
        from catchplan.targets import TARGETS

        return TARGETS.get(self.target).axis

    def cell(self, c: Choice) -> dict[str, float]:
        """Choice ``c`` as a sweep cell's own quantities (the schema's extras it sets
        included)."""
        return {**self.sim.choice_cell(c.fields), **self.sim.strategy.extra_fields(c.fields)}

    def chooses(self, values) -> tuple[list[str], set[str]]:
        """What the strategy decides at axis ``values`` (each must have a choice): the sweep
        cell quantities, sorted (what a sweep may not --vary with it), and the ``validate``
        controls they set (what a command line may not give with it).

        Parameters
        ----------
        values : iterable of float
            D [cm] or theta [deg].

        Returns
        -------
        (list of str, set of str)
            The cell keys and the control names.
        """
        choices = [self.require(v) for v in values]
        return (sorted({k for c in choices for k in self.cell(c)}),
                {k for c in choices for k in self.controls(c)})

    def controls(self, c: Choice) -> dict[str, Any]:
        """Choice ``c`` as ``validate``'s controls (the schema's extras it sets included)."""
        return {**self.sim.choice_controls(c.fields), **self.sim.strategy.extra_fields(c.fields)}

    def describe(self, c: Choice) -> str:
        """Choice ``c`` in a few words."""
        schema = self.sim.strategy
        extra = "".join(f", {schema.extras[k].flag.lstrip('-')} {v:g}"
                        f"{' ' + schema.extras[k].unit if schema.extras[k].unit else ''}"
                        for k, v in schema.extra_fields(c.fields).items())
        return self.sim.describe_choice(c.fields) + extra

    @property
    def axis_key(self) -> str:
        return self.axis.key

    def choice_at(self, value: float) -> Choice | None:
        """The choice at axis value ``value`` (D [cm] or theta [deg]), or None."""
        for c in self.choices:
            if abs(c.value - value) <= 1e-6:
                return c
        return None

    def values_text(self) -> str:
        return ", ".join(f"{c.value:g}" for c in self.choices)

    def require(self, value: float) -> Choice:
        """The choice at ``value``, or StrategyError naming the values it has."""
        c = self.choice_at(value)
        if c is None:
            raise StrategyError(f"strategy {self.source or '(file)'} has no choice at "
                                f"{self.axis.name}={value:g} {self.axis.unit}; it has "
                                f"{self.values_text()}")
        return c

    def check_setup(self, target: str, p: Params, model: str | None = None) -> None:
        """Refuse this strategy for another target, parameter set or model."""
        where = self.source or "the strategy"
        if target != self.target:
            raise StrategyError(f"{where} is a {self.target} strategy, not for --target {target}")
        if model is not None and model != self.model:
            raise StrategyError(f"{where} was designed with model {self.model}, not {model}")
        diff = differing_params(self.params, p.as_dict(), self.preset)
        if diff:
            raise StrategyError(f"{where} was designed for other parameters ({diff}); design "
                                f"one for this set-up with `catchplan design`")


def differing_params(a: Mapping[str, float], b: Mapping[str, float], preset: str = "") -> str:
    """The first set-up keys whose values differ (text), or "" where none does, both as the
    simulator reads them (:func:`catchplan.finger.as_simulated`); the test conditions
    (:func:`catchplan.params.is_condition`: the drop, the vision) are not the set-up, and a
    strategy runs under any (:func:`conditions_note` says which), nor are an engine's own
    settings (:func:`catchplan.params.is_setting`): a strategy runs in any engine. A key that ``a``
    (a file) lacks -- it did not exist when the file was written -- counts as equal where
    ``b`` has it at the value of ``a``'s ``preset``."""
    from catchplan.finger import as_simulated
    from catchplan.params import is_condition, is_setting

    a, b = as_simulated(a), as_simulated(b)
    keys = sorted(k for k in set(a) | set(b) if not (is_condition(k) or is_setting(k)))
    defaults = as_simulated(_preset_values(preset))
    out = [k for k in keys if not _same(a.get(k), b.get(k))
           and not (k not in a and k in defaults and _same(defaults[k], b.get(k)))]
    if not out:
        return ""
    k = out[0]
    more = f" and {len(out) - 1} more" if len(out) > 1 else ""
    return f"{k} = {_num(a.get(k))} there, {_num(b.get(k))} here{more}"


def condition_changes(designed: Mapping[str, float], run: Mapping[str, float],
                      preset: str = "") -> dict:
    """The test conditions that differ between a strategy's design and a run:
    ``{key: (designed, run)}`` (empty: run under its own). A key the file predates was its
    ``preset``'s value when it was designed."""
    from catchplan.params import is_condition

    defaults = _preset_values(preset)
    designed = {**{k: v for k, v in defaults.items() if k not in designed}, **designed}
    keys = sorted(k for k in set(designed) | set(run) if is_condition(k))
    return {k: (designed.get(k), run.get(k)) for k in keys
            if not _same(designed.get(k), run.get(k))}


def conditions_note(s: Strategy, run: Mapping[str, float]) -> str:
    """"designed under X, run under Y" for the conditions that differ ("" where none)."""
    ch = condition_changes(s.params, run, s.preset)
    if not ch:
        return ""
    return ("designed under " + ", ".join(f"{k} = {_num(a)}" for k, (a, _) in ch.items())
            + "; run under " + ", ".join(f"{k} = {_num(b)}" for k, (_, b) in ch.items()))


def _preset_values(preset: str) -> dict[str, float]:
    from catchplan import params as params_mod

    if preset not in params_mod.preset_names():
        return {}
    return params_mod.load(preset).as_dict()


def _same(x, y) -> bool:
    if x is None or y is None:
        return x is y
    return float(x) == float(y)


def _num(x) -> str:
    return "missing" if x is None else f"{float(x):g}"


# --- writing -----------------------------------------------------------------------------------


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if math.isnan(v):
            return "nan"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _toml_key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else _toml_value(k)


def to_toml(s: Strategy) -> str:
    """The strategy file's text."""
    lines = [f"# catchplan strategy for the {s.target}: made by `{s.command}`.",
             "# `catchplan validate --strategy FILE` and `catchplan sweep --strategy FILE` use it.",
             f"format = {FORMAT}"]
    for k in ("target", "preset", "model", "vision", "seed", "screen_trials",
              "confirm_trials", "command"):
        lines.append(f"{k} = {_toml_value(getattr(s, k))}")
    if s.screening != "fixed":  # files of the fixed rule read as they were written
        lines.append(f"screening = {_toml_value(s.screening)}")
    lines += ["", "[versions]"] + [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in s.versions.items()]
    lines += ["", "[params]  # the set-up it was designed for"]
    lines += [f"{_toml_key(k)} = {_toml_value(float(v))}" for k, v in s.params.items()]
    for c in s.choices:
        lines += ["", "[[choice]]", f"{s.axis_key} = {_toml_value(float(c.value))}"]
        for k in s.sim.strategy.fields:
            lines.append(f"{k} = {_toml_value(c.fields[k])}")
        for k, v in s.sim.strategy.extra_fields(c.fields).items():  # only where set
            lines.append(f"{k} = {_toml_value(v)}")
        for k in ("caught", "trials", "unreachable", "rate", "wilson95_low", "wilson95_high"):
            lines.append(f"{k} = {_toml_value(getattr(c, k))}")
        lines.append(f"screened = {_toml_value(dict(c.screened))}")
        lines.append(f"seeds = {_toml_value(list(c.seeds))}")
        if c.note:
            lines.append(f"note = {_toml_value(c.note)}")
    return "\n".join(lines) + "\n"


def write(path: str | Path, s: Strategy) -> None:
    """Write the strategy file atomically (nothing half-written is left)."""
    with atomic_path(path) as tmp:
        tmp.write_text(to_toml(s), encoding="utf-8")


# --- reading -----------------------------------------------------------------------------------

_TOP = {"format": int, "target": str, "preset": str, "model": str, "vision": str, "seed": int,
        "screen_trials": int, "confirm_trials": int, "command": str, "versions": dict,
        "params": dict, "choice": list}
_CHOICE = {"caught": int, "trials": int, "unreachable": int, "rate": float,
           "wilson95_low": float, "wilson95_high": float, "screened": dict, "seeds": list}


def read(path: str | Path) -> Strategy:
    """Read and check a strategy file; StrategyError (one line) if it cannot be used."""
    path = Path(path)
    name = repr(str(path))
    try:
        data = tomllib.loads(read_config_text(path))
    except ParamError as exc:
        raise StrategyError(str(exc).replace("config file", "strategy file")) from None
    except tomllib.TOMLDecodeError as exc:
        raise StrategyError(f"strategy file {name} is not valid TOML: {exc}") from None
    return from_data(data, name)


def from_data(data: Mapping[str, Any], name: str) -> Strategy:
    """A strategy from a parsed file's tables (see :func:`read`)."""
    screening = data.get("screening", "fixed") if isinstance(data, Mapping) else "fixed"
    if isinstance(data, Mapping) and "screening" in data:
        data = {k: v for k, v in data.items() if k != "screening"}
        _check_screening(screening, f"strategy file {name}")
    _check_keys(data, _TOP, f"strategy file {name}")
    if data["format"] != FORMAT:
        raise StrategyError(f"strategy file {name} has format {data['format']}; this catchplan "
                            f"reads format {FORMAT}")
    target = data["target"]
    from .targets import SIM_TARGETS

    if target not in SIM_TARGETS:
        raise StrategyError(f"strategy file {name}: unknown target {target!r}; one of "
                            f"{', '.join(SIM_TARGETS.names())}")
    params = {}
    for k, v in data["params"].items():
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise StrategyError(f"strategy file {name}: params.{k} is not a number")
        params[k] = float(v)
    sim = SIM_TARGETS.get(target)
    _check_top(data, sim, f"strategy file {name}")
    axis = sim.core.axis.key
    choices = tuple(_choice(c, sim, axis, f"strategy file {name}, choice {i + 1}")
                    for i, c in enumerate(data["choice"]))
    if not choices:
        raise StrategyError(f"strategy file {name} has no choice")
    values = [c.value for c in choices]
    if len(set(values)) != len(values):
        raise StrategyError(f"strategy file {name}: two choices at one {axis}")
    return Strategy(target, data["preset"], data["model"], data["vision"], data["seed"],
                    data["screen_trials"], data["confirm_trials"], data["command"], params,
                    {str(k): str(v) for k, v in data["versions"].items()}, choices, str(name),
                    screening)


def _check_screening(value: Any, where: str) -> None:
    """"fixed", or "sequential N" with N a positive round size."""
    words = value.split() if isinstance(value, str) else []
    ok = words == ["fixed"] or (len(words) == 2 and words[0] == "sequential"
                                and words[1].isdigit() and int(words[1]) >= 1)
    if not ok:
        raise StrategyError(f"{where}: screening = {value!r} is not \"fixed\" or "
                            f"\"sequential N\" (N trials a round)")


def _check_top(data: Mapping[str, Any], sim, where: str) -> None:
    """Every top-level value where the command line would take it: a known preset, one of
    the target's models, a vision mode, counts and a seed in their ranges."""
    from catchplan import params as params_mod

    if data["preset"] not in params_mod.preset_names():
        raise StrategyError(f"{where}: preset {data['preset']!r} is not one of "
                            f"{', '.join(params_mod.preset_names())}")
    if data["model"] not in sim.core.models:
        raise StrategyError(f"{where}: model {data['model']!r} is not a {sim.name} model; one "
                            f"of {', '.join(sim.core.models.names())}")
    if data["vision"] not in VISIONS:
        raise StrategyError(f"{where}: vision {data['vision']!r} is not one of "
                            f"{', '.join(VISIONS)}")
    for key, low in (("seed", 0), ("screen_trials", 1), ("confirm_trials", 1)):
        if not low <= data[key] <= 2**31 - 1:
            raise StrategyError(f"{where}: {key} = {data[key]} is out of range; valid range "
                                f"[{low}, {2**31 - 1}]")


def _check_counts(c: Mapping[str, Any], where: str) -> None:
    """A choice's confirmation as numbers that can be: counts within the trials, a rate and
    its interval within [0, 1] (NaN where no trial was reachable), seeds non-negative."""
    n = c["trials"]
    if n < 0 or not 0 <= c["unreachable"] <= n or not 0 <= c["caught"] <= n - c["unreachable"]:
        raise StrategyError(f"{where}: caught {c['caught']}, unreachable {c['unreachable']} of "
                            f"{n} trials cannot be")
    for key in ("rate", "wilson95_low", "wilson95_high"):
        v = float(c[key])
        if not (math.isnan(v) or 0.0 <= v <= 1.0):
            raise StrategyError(f"{where}: {key} = {v:g} is out of range; valid range [0, 1]")
    if any(s < 0 for s in c["seeds"]):
        raise StrategyError(f"{where}: a seed is negative")


def _check_keys(data: Mapping[str, Any], want: Mapping[str, type], where: str) -> None:
    if not isinstance(data, Mapping):
        raise StrategyError(f"{where} is not a table")
    unknown = sorted(set(data) - set(want))
    if unknown:
        raise StrategyError(f"{where}: unknown key {unknown[0]!r}")
    missing = [k for k in want if k not in data]
    if missing:
        raise StrategyError(f"{where}: missing key {missing[0]!r}")
    for k, t in want.items():
        v = data[k]
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) if t is float else \
            isinstance(v, t) and not (t is int and isinstance(v, bool))
        if not ok:
            raise StrategyError(f"{where}: {k} is not a {t.__name__}")


def _choice(c: Any, sim, axis: str, where: str) -> Choice:
    own = sim.strategy.fields
    note = ""
    if isinstance(c, Mapping) and "note" in c:  # an optional key
        if not isinstance(c["note"], str):
            raise StrategyError(f"{where}: note is not a str")
        c = dict(c)
        note = c.pop("note")
    extra = _extras(c, sim, where)
    c = {k: v for k, v in c.items() if k not in extra} if extra else c
    _check_keys(c, {axis: float, **own, **_CHOICE}, where)
    if not all(isinstance(s, int) and not isinstance(s, bool) for s in c["seeds"]):
        raise StrategyError(f"{where}: seeds are not integers")
    value = float(c[axis])
    ax = sim.core.axis
    lo, hi = ax.simulated.low, ax.simulated.high
    if not math.isfinite(value) or value < lo or value > hi \
            or (ax.simulated.low_open and value == lo) or (ax.simulated.high_open and value == hi):
        raise StrategyError(f"{where}: {axis} = {value:g} is out of range; valid range "
                            f"{'(' if ax.simulated.low_open else '['}{lo:g}, {hi:g}"
                            f"{')' if ax.simulated.high_open else ']'} {ax.unit}")
    _check_counts(c, where)
    fields = {**{k: (float(c[k]) if t is float else c[k]) for k, t in own.items()}, **extra}
    try:
        sim.check_choice(fields, where)
    except StrategyError:
        raise
    except CatchplanError as exc:
        raise StrategyError(str(exc)) from None
    return Choice(float(c[axis]), fields, c["caught"], c["trials"], c["unreachable"],
                  float(c["rate"]), float(c["wilson95_low"]), float(c["wilson95_high"]),
                  {str(k): str(v) for k, v in c["screened"].items()}, tuple(c["seeds"]), note)


def _extras(c: Any, sim, where: str) -> dict[str, float]:
    """The schema's extras a choice sets (optional keys), each a number in its control's
    range."""
    out: dict[str, float] = {}
    if not isinstance(c, Mapping):
        return out
    for k, control in sim.strategy.extras.items():
        if k not in c:
            continue
        v = c[k]
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise StrategyError(f"{where}: {k} is not a float")
        try:
            control.check(float(v), k)
        except CatchplanError as exc:
            raise StrategyError(f"{where}: {exc}") from None
        out[k] = float(v)
    return out


# --- a preset's strategies ---------------------------------------------------------------------


def preset_strategy_path(preset: str, target: str):
    """The resource of the strategy the preset ships for ``target`` (it may not exist)."""
    return resources.files("catchplan.presets").joinpath(PRESET_FOLDER, f"{preset}-{target}.toml")


def preset_strategy(preset: str, target: str) -> Strategy | None:
    """The strategy the preset ships for ``target``, or None."""
    return _shipped(preset, target, f"{preset}-{target}.toml")


def _shipped(preset: str, target: str, name: str) -> Strategy | None:
    """The shipped strategy file ``name`` of the preset's folder, or None; the preset's
    own file is "preset P's T strategy", another "... strategy NAME"."""
    res = preset_strategy_path(preset, target).parent.joinpath(name)
    if not res.is_file():
        return None
    own = name == f"{preset}-{target}.toml"
    label = f"preset {preset}'s {target} strategy" + ("" if own else f" {name}")
    return from_data(tomllib.loads(res.read_text("utf-8")), label)


def preset_strategies(preset: str, target: str) -> list[tuple[str, Strategy]]:
    """Every strategy the preset ships for ``target``, (file name, strategy): its own
    (``<preset>-<target>.toml``, :func:`preset_strategy`) first, then those for other
    set-ups of it (``<preset>-<target>-<what>.toml``, e.g. ``-pad``: the padded hand)."""
    folder = preset_strategy_path(preset, target).parent
    names = [f"{preset}-{target}.toml"] + sorted(
        r.name for r in folder.iterdir()
        if r.name.startswith(f"{preset}-{target}-") and r.name.endswith(".toml"))
    found = ((name, _shipped(preset, target, name)) for name in names)
    return [(name, s) for name, s in found if s is not None]


def preset_strategy_for(preset: str, target: str,
                        flat: Mapping[str, float]) -> tuple[str, Strategy] | None:
    """The preset's strategy for ``target`` designed for the set-up ``flat`` (the
    conditions aside: :func:`differing_params`), or None."""
    for name, s in preset_strategies(preset, target):
        if not differing_params(s.params, flat, s.preset):
            return name, s
    return None


def describe(s: Strategy, values: Sequence[float]) -> str:
    """One line: which choice each asked value gets."""
    parts = []
    for v in values:
        c = s.choice_at(v)
        parts.append(f"{v:g}: {s.describe(c) if c else 'none'}")
    return "; ".join(parts)
