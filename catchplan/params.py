"""Parameters of a catch: ball, cylinder, finger, hand, contact, drop and vision.

Every parameter has a dotted key (``finger.l1``), an SI unit, a valid range and, once
loaded, a *source* saying where its value came from (``paper``, ``assumed``, ``fitted``,
``derived``, ``config``, ``set``). The key table :data:`SPECS` is the one place where
names, units, ranges and descriptions are defined; the dataclasses, the checks, the
``catchplan params`` listing and the TOML writer all read it.

Values inside the library are SI (m, kg, s, rad). Presets live in
``catchplan/presets/NAME.toml``; a config file has the same shape and may give a bare
number instead of a ``{value, source, note}`` table.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any
from collections.abc import Callable, Mapping

from .errors import CatchplanError

#: Standard gravity [m/s^2].
GRAVITY = 9.80665


class ParamError(CatchplanError):
    """A parameter value, key or file that cannot be used; the message is one line."""


@dataclass(frozen=True)
class Spec:
    """What one parameter key means: unit, valid range, and a one-line description.

    Parameters
    ----------
    key : str
        ``group.name``, e.g. ``"contact.mu"``.
    unit : str
        SI unit (``"1"``: dimensionless).
    description : str
        One line.
    low, high : float
        The valid range's ends.
    low_open, high_open : bool
        Whether each end is excluded.
    allow_inf : bool
        Whether +inf is a value (``finger.effective_mass``: a rigid joint).
    choices : tuple of float
        The only values allowed (a switch), if any.
    legacy : float, optional
        The value a record written before the key existed was made with, where that is not
        the preset's (a default that changed what was simulated); :func:`as_recorded`.
    """

    key: str
    unit: str
    description: str
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    allow_inf: bool = False
    choices: tuple[float, ...] = ()  # the only values allowed (a switch), if any
    legacy: float | None = None  # what records that predate the key were made with

    def range_text(self) -> str:
        """The valid range as text.

        Returns
        -------
        str
            For example ``"(0, 0.5]"``, or ``"{0, 1}"`` for a switch.
        """
        if self.choices:
            return "{" + ", ".join(_fmt(c) for c in self.choices) + "}"
        lo = "(" if self.low_open or math.isinf(self.low) else "["
        hi = ")" if self.high_open or (math.isinf(self.high) and not self.allow_inf) else "]"
        return f"{lo}{_fmt(self.low)}, {_fmt(self.high)}{hi}"

    def check(self, value: Any) -> float:
        """A value coerced to float and checked against the range.

        Parameters
        ----------
        value : object
            A number, or text that is one.

        Returns
        -------
        float
            The value.

        Raises
        ------
        ParamError
            Where it is not a number, NaN, infinite (unless allowed) or out of range; the
            message names the key, the range and the unit.
        """
        if isinstance(value, bool):
            raise ParamError(f"{self.key}={str(value).lower()} is not a number; valid range "
                             f"{self.range_text()} {self.unit}")
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ParamError(
                f"{self.key}={value!r} is not a number; valid range {self.range_text()} {self.unit}"
            ) from None
        if math.isnan(x):
            raise ParamError(f"{self.key} is NaN; valid range {self.range_text()} {self.unit}")
        if math.isinf(x) and not (self.allow_inf and x > 0):
            raise ParamError(
                f"{self.key}={x} is not finite; valid range {self.range_text()} {self.unit}"
            )
        below = x < self.low or (self.low_open and x == self.low)
        above = x > self.high or (self.high_open and x == self.high)
        if below or above or (self.choices and x not in self.choices):
            raise ParamError(
                f"{self.key}={_fmt(x)} is out of range; valid range {self.range_text()} {self.unit}"
            )
        return x


def _fmt(x: float) -> str:
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:g}"


_POS: dict[str, Any] = dict(low=0.0, low_open=True)
_NONNEG: dict[str, Any] = dict(low=0.0)
_UNIT: dict[str, Any] = dict(low=0.0, high=1.0)

#: Every parameter key, in display order.
SPECS: dict[str, Spec] = {
    s.key: s
    for s in [
        Spec("ball.radius", "m", "ball radius R", high=0.5, **_POS),
        Spec("ball.mass", "kg", "ball mass M", high=10.0, **_POS),
        Spec("ball.inertia_ratio", "1", "I / (M R^2): 0.4 solid, 2/3 thin shell", low=0.0,
             low_open=True, high=2.0 / 3.0),
        Spec("drop.height", "m", "fall from release to the contact height", high=100.0, **_POS),
        Spec("drop.scatter", "m", "standard deviation of the horizontal drop position",
             high=1.0, **_NONNEG),
        Spec("drop.lateral", "m", "ball: standard deviation of the drop position across the "
             "catch plane (y; drop.scatter is along it)", high=1.0, **_NONNEG),
        Spec("drop.axial", "m", "cylinder: standard deviation of its centre of mass's offset "
             "along its axis from the catch centre", high=1.0, **_NONNEG),
        Spec("finger.l1", "m", "root link length L1 (eq 11)", high=1.0, **_POS),
        Spec("finger.l2", "m", "tip link length L2 (eq 11)", high=1.0, **_POS),
        Spec("finger.base", "m", "distance of the knocking finger's root joint from the hand centre",
             high=1.0, **_NONNEG),
        Spec("finger.speed", "rad/s", "root-joint speed at the knock", high=1000.0, **_POS),
        Spec("finger.tip_radius", "m", "fingertip sphere radius (0: point contact)", high=0.1, **_NONNEG),
        Spec("finger.effective_mass", "kg", "mass felt at the fingertip (inf: rigid joint)",
             low=0.0, low_open=True, allow_inf=True),
        Spec("finger.q1_min", "rad", "lowest root-joint angle", low=-math.pi, high=math.pi),
        Spec("finger.q1_max", "rad", "highest root-joint angle", low=-math.pi, high=math.pi),
        Spec("contact.e", "1", "coefficient of restitution, ball on fingertip", **_UNIT),
        Spec("contact.mu", "1", "friction coefficient, ball on fingertip", high=10.0, **_NONNEG),
        Spec("contact.duration", "s", "the knock's contact time, ball on fingertip (the "
             "compliant model's, and MuJoCo's and Drake's)", high=0.1, **_POS),
        Spec("cylinder.radius", "m", "cylinder radius", high=0.5, **_POS),
        Spec("cylinder.length", "m", "cylinder length", high=5.0, **_POS),
        Spec("cylinder.mass", "kg", "cylinder mass", high=100.0, **_POS),
        Spec("cylinder.e", "1", "coefficient of restitution, cylinder on fingertip", **_UNIT),
        Spec("cylinder.mu", "1", "friction coefficient, cylinder on fingertip", high=10.0, **_NONNEG),
        Spec("cylinder.duration", "s", "a strike's contact time, cylinder on fingertip (the "
             "compliant model's, and MuJoCo's and Drake's)", high=0.1, **_POS),
        Spec("hand.finger_interval", "m", "distance between the lines of F1 and F2", high=1.0, **_POS),
        Spec("hand.link_radius", "m", "simulated hand: capsule radius of every link = its "
             "fingertip sphere's radius", high=0.1, **_POS),
        Spec("hand.pad_width", "m", "simulated hand: every link's width across its finger's "
             "bending plane (a pad: the link capsule's section drawn out across the plane, so "
             "the section in the plane stays the capsule's); 0: the capsule itself", high=0.1,
             **_NONNEG),
        Spec("hand.middle_offset", "m", "simulated hand: the middle finger's base from the "
             "side fingers' line", high=1.0, **_POS),
        Spec("hand.torque_limit", "N m", "simulated hand: every joint's torque limit", high=1000.0,
             **_POS),
        Spec("hand.rotor_inertia", "kg m^2", "simulated hand: reflected rotor inertia per "
             "joint, added to its child link", high=1.0, **_NONNEG),
        Spec("hand.rotor_armature", "1", "simulated hand: 1 puts each joint's rotor inertia "
             "on the joint itself (MuJoCo's armature: a geared rotor; --engine mujoco only), "
             "0 on its child link as the URDF must", choices=(0.0, 1.0)),
        Spec("hand.servo_hz", "Hz", "simulated hand: natural frequency of the critically "
             "damped joint servos", high=10000.0, **_POS),
        Spec("hand.palm", "1", "simulated hand: the palm's surface, 1 on, 0 off (a target that "
             "is not held falls through it)", choices=(0.0, 1.0)),
        Spec("hand.palm_mass", "kg", "simulated hand: palm mass", high=100.0, **_POS),
        Spec("hand.housing_mass", "kg", "simulated hand: a side finger's base-rotation "
             "housing", high=100.0, **_POS),
        Spec("hand.housing_inertia", "kg m^2", "simulated hand: the housing's own inertia "
             "(each axis, before the rotor)", high=1.0, **_POS),
        Spec("hand.root_link_mass", "kg", "simulated hand: root link mass", high=100.0, **_POS),
        Spec("hand.tip_link_mass", "kg", "simulated hand: tip link mass", high=100.0, **_POS),
        Spec("hand.palm_margin", "m", "simulated hand: the palm's reach beyond the side "
             "fingers' bases in x", high=1.0, **_NONNEG),
        Spec("hand.palm_depth", "m", "simulated hand: the palm's extent in y", high=1.0, **_POS),
        Spec("hand.palm_thickness", "m", "simulated hand: the palm's thickness", high=1.0, **_POS),
        Spec("hand.palm_centre_y", "m", "simulated hand: y of the palm's centre", low=-1.0,
             high=1.0),
        Spec("hand.base_min", "rad", "simulated hand: lowest base-rotation angle",
             low=-math.pi, high=math.pi),
        Spec("hand.base_max", "rad", "simulated hand: highest base-rotation angle",
             low=-math.pi, high=math.pi),
        Spec("hand.root_min", "rad", "simulated hand: lowest root-joint angle",
             low=-math.pi, high=math.pi),
        Spec("hand.root_max", "rad", "simulated hand: highest root-joint angle",
             low=-math.pi, high=math.pi),
        Spec("hand.tip_min", "rad", "simulated hand: lowest tip-joint angle",
             low=-math.pi, high=math.pi),
        Spec("hand.tip_max", "rad", "simulated hand: highest tip-joint angle",
             low=-math.pi, high=math.pi),
        Spec("vision.noise_px", "px", "standard deviation of centroid noise", high=128.0, **_NONNEG),
        Spec("vision.latency_ms", "ms", "vision latency", high=1000.0, **_NONNEG),
        Spec("vision.drop_rate", "1", "fraction of frames dropped", low=0.0, high=1.0,
             high_open=True),
    ]
}

SOURCES = ("paper", "assumed", "fitted", "derived", "config", "set", "default", "simulator",
           "conditions")

#: The groups that are the conditions a strategy is tested under (how the target is
#: dropped and seen), not the set-up it is designed for (the hand, the target, the contact).
CONDITION_GROUPS = ("drop", "vision")


def is_condition(key: str) -> bool:
    """Whether a key is a test condition (:data:`CONDITION_GROUPS`), not a set-up's.

    Parameters
    ----------
    key : str
        A parameter key.

    Returns
    -------
    bool
        True for ``drop.*`` and ``vision.*`` keys.
    """
    return key.partition(".")[0] in CONDITION_GROUPS


@dataclass(frozen=True)
class Ball:
    """The ball (paper sec. III)."""
    radius: float
    mass: float
    inertia_ratio: float

    @property
    def inertia(self) -> float:
        """Moment of inertia about a diameter, k M R^2 [kg m^2]."""
        return self.inertia_ratio * self.mass * self.radius**2


@dataclass(frozen=True)
class Drop:
    """How the target is dropped: the height and the scatter of where it falls."""
    height: float
    scatter: float
    lateral: float
    axial: float

    @property
    def speed(self) -> float:
        """Impact speed sqrt(2 g h) [m/s]."""
        return math.sqrt(2.0 * GRAVITY * self.height)


@dataclass(frozen=True)
class Finger:
    """The paper's finger (eq 11): a point tip of infinite mass unless told."""
    l1: float
    l2: float
    base: float
    speed: float
    tip_radius: float
    effective_mass: float
    q1_min: float
    q1_max: float


@dataclass(frozen=True)
class Contact:
    """The ball on the fingertip."""
    e: float
    mu: float
    duration: float


@dataclass(frozen=True)
class Cylinder:
    """The cylinder (paper sec. IV) and its contact with a fingertip."""
    radius: float
    length: float
    mass: float
    e: float
    mu: float
    duration: float

    @property
    def inertia(self) -> float:
        """Moment of inertia about a transverse axis through G, M (3 R^2 + L^2) / 12."""
        return self.mass * (3.0 * self.radius**2 + self.length**2) / 12.0

    @property
    def axial_inertia(self) -> float:
        """Moment of inertia about its own axis, M R^2 / 2."""
        return 0.5 * self.mass * self.radius**2


@dataclass(frozen=True)
class Hand:
    """The hand: the analytic strike's F1-F2 interval, and what the simulated hand is built
    from (``catchplan.validation.hand`` writes it as URDF and MJCF).
    """

    finger_interval: float
    link_radius: float
    pad_width: float
    middle_offset: float
    torque_limit: float
    rotor_inertia: float
    rotor_armature: float
    servo_hz: float
    palm: float
    palm_mass: float
    housing_mass: float
    housing_inertia: float
    root_link_mass: float
    tip_link_mass: float
    palm_margin: float
    palm_depth: float
    palm_thickness: float
    palm_centre_y: float
    base_min: float
    base_max: float
    root_min: float
    root_max: float
    tip_min: float
    tip_max: float


@dataclass(frozen=True)
class Vision:
    """The cameras' measurement: noise, latency and dropped frames."""
    noise_px: float
    latency_ms: float
    drop_rate: float


_GROUPS = {
    "ball": Ball,
    "drop": Drop,
    "finger": Finger,
    "contact": Contact,
    "cylinder": Cylinder,
    "hand": Hand,
    "vision": Vision,
}


def _document(group: str, cls: type, specs: Mapping[str, Spec]) -> None:
    """Give a group's class a numpydoc section of its fields, read from their specs
    (their one source: unit, range and meaning)."""
    head = inspect.cleandoc(cls.__doc__ or "").split("\n\nParameters\n")[0]  # once
    lines = [head, "", "Parameters", "----------"]
    for f in dataclasses.fields(cls):
        s = specs[f"{group}.{f.name}"]
        lines += [f"{f.name} : float", f"    {s.description} [{s.unit}]; valid {s.range_text()}."]
    cls.__doc__ = "\n".join(lines)


for _group, _cls in _GROUPS.items():
    _document(_group, _cls, SPECS)


@dataclass(frozen=True)
class Source:
    """Where a value came from.

    Parameters
    ----------
    kind : str
        One of :data:`SOURCES` (``paper``, ``assumed``, ``set``, ...).
    note : str
        Why, in a line.
    """

    kind: str
    note: str = ""


@dataclass(frozen=True)
class Params:
    """A complete, checked parameter set. Build with :func:`load`; change with :meth:`replace`.

    Parameters
    ----------
    ball, drop, finger, contact, cylinder, hand, vision
        The core's groups of :data:`SPECS`, each a frozen dataclass of floats in SI units
        (:class:`Ball`, ...).
    sources : mapping of str to Source
        Where each key's value came from.
    preset : str
        The preset it was loaded from.
    owned : tuple of (str, object)
        The registered :class:`Settings` groups' values (an engine's), by group name, in
        registration order; :meth:`group` reads one.
    """

    ball: Ball
    drop: Drop
    finger: Finger
    contact: Contact
    cylinder: Cylinder
    hand: Hand
    vision: Vision
    sources: Mapping[str, Source] = field(default_factory=dict, compare=False)
    preset: str = ""
    owned: tuple[tuple[str, Any], ...] = ()

    def group(self, name: str) -> Any:
        """One group of values: a core group, or a registered :class:`Settings` group.

        Parameters
        ----------
        name : str
            ``"drop"``, ``"hand"``, ... or a registered group's name (``"mujoco"``).

        Returns
        -------
        object
            The group's frozen dataclass.

        Raises
        ------
        ParamError
            Where there is no such group (one line).
        """
        if name in _GROUPS:
            return getattr(self, name)
        for key, values in self.owned:
            if key == name:
                return values
        raise ParamError(f"no parameter group {name!r}; groups: "
                         f"{', '.join([*_GROUPS, *(k for k, _ in self.owned)])}")

    def get(self, key: str) -> float:
        """One value by its key.

        Parameters
        ----------
        key : str
            ``group.name``, e.g. ``"drop.height"``.

        Returns
        -------
        float
            In the key's SI unit.
        """
        group, name = _split(key)
        return getattr(self.group(group), name)

    def as_dict(self) -> dict[str, float]:
        """Every value by its key.

        Returns
        -------
        dict of str to float
            ``{key: value}`` for every key of :data:`SPECS` whose group the set holds, in
            their order.
        """
        mine = {*_GROUPS, *(k for k, _ in self.owned)}
        return {k: self.get(k) for k in SPECS if _split(k)[0] in mine}

    def replace(self, values: Mapping[str, Any], source: str = "set", note: str = "") -> Params:
        """A copy with some values changed and checked.

        Parameters
        ----------
        values : mapping of str to object
            ``{key: value}``.
        source : str
            The :class:`Source` kind the new values get.
        note : str
            Its note.

        Returns
        -------
        Params
            The new set (this one is unchanged).

        Raises
        ------
        ParamError
            An unknown key, a value out of range or a set that contradicts itself (one line).
        """
        flat = self.as_dict()
        sources = dict(self.sources)
        values = fold(values, flat)
        for key, value in values.items():
            spec = _spec(key)
            flat[key] = spec.check(value)
            sources[key] = Source(source, note)
        return _build(flat, sources, self.preset)

    def to_json(self) -> dict[str, float | str | None]:
        """The values as a JSON-safe flat mapping.

        Returns
        -------
        dict of str to float or str
            As :meth:`as_dict`, with infinity as the string ``"inf"``.
        """
        return {k: (_fmt(v) if math.isinf(v) else v) for k, v in self.as_dict().items()}


def _split(key: str) -> tuple[str, str]:
    group, _, name = key.partition(".")
    return group, name


@dataclass(frozen=True)
class Folded:
    """A key the parameters no longer have, and what now says what it said.

    Parameters
    ----------
    keys : tuple of str
        The keys it folded into.
    rule : callable
        ``rule(values) -> float``: the value it must have had, from those keys' values.
    why : str
        What it became, for the message (``"each pair's own contact time"``).
    implies : callable, optional
        ``implies(value) -> {key: value}``: what the old key's value says of keys it folded
        into where the file does not give them (a record written before they existed);
        applied before the check.
    """

    keys: tuple[str, ...]
    rule: Callable[[list[float]], float]
    why: str
    implies: Callable[[float], Mapping[str, float]] | None = None


#: Keys the parameters no longer have, by key (:class:`Folded`). A record or a file that
#: holds such a key is read at the value its keys give (:func:`fold`), and refused in one
#: line where it holds another. The owner of a :class:`Settings` group registers its own.
FOLDED: dict[str, Folded] = {}


@dataclass(frozen=True)
class Settings:
    """A group of parameters that something outside the core declares and owns: an
    engine's settings (``catchplan.validation.engines`` registers each engine's).

    Once registered (:func:`register_settings`) its keys are parameters like any other:
    :data:`SPECS` lists them, ``--set``, config files, sweeps and records hold them, and
    :meth:`Params.group` reads them. Without its owner the core knows none of them.

    Parameters
    ----------
    name : str
        The group, the keys' prefix (``"mujoco"``).
    cls : type
        A frozen dataclass with one float field per key.
    specs : tuple of Spec
        Each key's unit, range and meaning, in display order.
    defaults : mapping of str to (float, Source)
        Each key's value and source unless a preset, a config or ``--set`` says otherwise.
    folded : mapping of str to Folded
        The group's keys that became others.
    """

    name: str
    cls: type
    specs: tuple[Spec, ...]
    defaults: Mapping[str, tuple[float, Source]]
    folded: Mapping[str, Folded] = field(default_factory=dict)


#: The registered :class:`Settings` groups, by name, in registration order.
SETTINGS: dict[str, Settings] = {}


def is_setting(key: str) -> bool:
    """Whether a key is a registered :class:`Settings` group's (an engine's own), not the
    set-up a strategy is designed for.

    Parameters
    ----------
    key : str
        A parameter key.

    Returns
    -------
    bool
        True for ``mujoco.*`` where the MuJoCo engine is registered.
    """
    return key.partition(".")[0] in SETTINGS


def register_settings(settings: Settings) -> Settings:
    """Make a group's keys parameters (:class:`Settings`).

    Parameters
    ----------
    settings : Settings
        The group.

    Returns
    -------
    Settings
        ``settings``.

    Raises
    ------
    ValueError
        Where the group or one of its keys is already known, or a key's prefix is not the
        group's name, or a field has no spec or no default.
    """
    name = settings.name
    keys = [sp.key for sp in settings.specs]
    fields = [f"{name}.{f.name}" for f in dataclasses.fields(settings.cls)]
    if name in SETTINGS or name in _GROUPS:
        raise ValueError(f"parameter group {name!r} is already registered")
    if sorted(keys) != sorted(fields) or sorted(settings.defaults) != sorted(fields):
        raise ValueError(f"parameter group {name!r}: its specs, defaults and fields differ")
    clash = [k for k in [*keys, *settings.folded] if k in SPECS or k in FOLDED]
    if clash:
        raise ValueError(f"parameter key {clash[0]!r} is already registered")
    SETTINGS[name] = settings
    SPECS.update({sp.key: sp for sp in settings.specs})
    FOLDED.update(settings.folded)
    _document(name, settings.cls, {sp.key: sp for sp in settings.specs})
    return settings


def unregister_settings(name: str) -> Settings:
    """Forget a registered group (a test's or a plug-in's), the inverse of
    :func:`register_settings`.

    Parameters
    ----------
    name : str
        The group.

    Returns
    -------
    Settings
        The group forgotten.
    """
    settings = SETTINGS.pop(name)
    for sp in settings.specs:
        SPECS.pop(sp.key, None)
    for key in settings.folded:
        FOLDED.pop(key, None)
    return settings


def fold(values: Mapping[str, Any], flat: Mapping[str, Any]) -> dict[str, Any]:
    """The given values without the :data:`FOLDED` keys, each checked against its set-up.

    Parameters
    ----------
    values : mapping of str to object
        ``{key: value}``, perhaps with keys the parameters no longer have.
    flat : mapping of str to object
        The set-up they are read with (``values`` over ``flat``).

    Returns
    -------
    dict of str to object
        ``values`` without the folded keys.

    Raises
    ------
    ParamError
        For a folded key whose value says otherwise than the keys it folded into (one line).
    """
    out = {k: v for k, v in values.items() if k not in FOLDED}
    out.update(_implied(values))
    both = {**flat, **out}
    for key, f in FOLDED.items():
        if key not in values:
            continue
        want = f.rule([float(both[k]) for k in f.keys])
        if not math.isclose(float(values[key]), want, rel_tol=1e-9):
            said = f"they give {want:g}" if math.isfinite(want) else "no one value of it says them"
            raise ParamError(f"{key} is now {' and '.join(f.keys)} ({f.why}); set those "
                             f"({key}={float(values[key]):g} where {said})")
    return out


def _implied(values: Mapping[str, Any]) -> dict[str, float]:
    """What the folded keys ``values`` holds say of keys it does not give (:class:`Folded`'s
    ``implies``)."""
    out: dict[str, float] = {}
    for key, f in FOLDED.items():
        if key in values and f.implies is not None:
            out.update({k: v for k, v in f.implies(float(values[key])).items() if k not in values})
    return out


def as_recorded(values: Mapping[str, Any]) -> dict[str, Any]:
    """A record's parameter values as its trials were run, in today's keys.

    A key the record predates is the preset's value, unless its spec says otherwise
    (:attr:`Spec.legacy`, a default that changed what was simulated: ``mujoco.friction_ratio``
    was 0 before the key existed); a folded key the record holds says what it implies of the
    keys it folded into (``mujoco.friction_ms = 0``). The folded keys stay, for :func:`fold`
    to check.

    Parameters
    ----------
    values : mapping of str to object
        A record's or a log line's ``{key: value}``, complete when it was written.

    Returns
    -------
    dict of str to object
        ``values`` with those keys added.
    """
    out = {**values, **_implied(values)}
    covered = {k for key, f in FOLDED.items() if key in values for k in f.keys}
    for key, spec in SPECS.items():
        if key not in out and key not in covered and spec.legacy is not None:
            out[key] = spec.legacy
    return out


def _spec(key: str) -> Spec:
    try:
        return SPECS[key]
    except KeyError:
        raise ParamError(
            f"unknown parameter key {key!r}; valid keys: {', '.join(SPECS)}"
        ) from None


def _build(flat: Mapping[str, float], sources: Mapping[str, Source], preset: str) -> Params:
    flat, sources = _with_defaults(flat, sources)
    missing = [k for k in SPECS if k not in flat]
    if missing:
        raise ParamError(f"missing parameter(s): {', '.join(missing)}")
    groups = {}
    for gname, cls in _GROUPS.items():
        kw = {f.name: flat[f"{gname}.{f.name}"] for f in dataclasses.fields(cls)}
        groups[gname] = cls(**kw)
    owned = tuple((s.name, s.cls(**{f.name: flat[f"{s.name}.{f.name}"]
                                    for f in dataclasses.fields(s.cls)}))
                  for s in SETTINGS.values())
    p = Params(**groups, sources=dict(sources), preset=preset, owned=owned)
    for group, lo, hi in (("finger", "q1_min", "q1_max"), ("hand", "base_min", "base_max"),
                          ("hand", "root_min", "root_max"), ("hand", "tip_min", "tip_max")):
        a, b = getattr(getattr(p, group), lo), getattr(getattr(p, group), hi)
        if a >= b:
            raise ParamError(f"{group}.{lo}={a:g} must be below {group}.{hi}={b:g} rad")
    return p


def _with_defaults(flat: Mapping[str, float], sources: Mapping[str, Source]
                   ) -> tuple[dict[str, float], dict[str, Source]]:
    """``flat`` and ``sources`` with every registered group's key that they lack at its
    default (a set built before its group was registered gains them on a change)."""
    flat, sources = dict(flat), dict(sources)
    for settings in SETTINGS.values():
        for key, (value, source) in settings.defaults.items():
            if key not in flat:
                flat[key], sources[key] = value, source
    return flat, sources


# --- files -------------------------------------------------------------------------------


def shell_inertia_ratio(mass: float, radius: float, density: float) -> float:
    r"""I / (M R^2) of a hollow sphere of outer ``radius`` whose wall has ``density``.

    The wall thickness follows from the mass: :math:`M = \rho \frac43 \pi (R^3 - r_i^3)`.
    A shell with :math:`I = \frac25 M (R^5 - r_i^5) / (R^3 - r_i^3)` lies between 0.4
    (solid) and 2/3 (thin).

    Parameters
    ----------
    mass : float
        The ball's mass M [kg].
    radius : float
        Its outer radius R [m].
    density : float
        The wall's density [kg/m^3].

    Returns
    -------
    float
        The inertia ratio k.

    Raises
    ------
    ParamError
        Where the mass is more than a solid sphere's.
    """
    solid = density * 4.0 / 3.0 * math.pi * radius**3
    if mass > solid:
        raise ParamError(
            f"a ball of {mass:g} kg is heavier than a solid sphere of density {density:g} kg/m^3"
        )
    x3 = 1.0 - mass / solid  # (r_i / R)^3
    if x3 <= 0.0:
        return 0.4
    x = x3 ** (1.0 / 3.0)
    return 0.4 * (1.0 - x**5) / (1.0 - x3)


def _derived_value(key: str, entry: Mapping[str, Any], flat: Mapping[str, float]) -> float:
    """Values a file states by how they are derived rather than by number (from the other
    values ``flat`` holds: the file's, over the preset's)."""
    rules = {("ball.inertia_ratio", "hollow_shell_density"):
             lambda d: shell_inertia_ratio(flat["ball.mass"], flat["ball.radius"], d),
             ("cylinder.mass", "density"):
             lambda d: d * math.pi * flat["cylinder.radius"] ** 2 * flat["cylinder.length"]}
    for (k, name), rule in rules.items():
        if key == k and name in entry:
            d = entry[name]
            if isinstance(d, bool) or not isinstance(d, (int, float)) or not math.isfinite(d) \
                    or d <= 0:
                raise ParamError(f"{key}: {name} = {d!r} is not a positive number")
            return rule(float(d))
    raise ParamError(f"{key}: give a value (no derivation rule for {sorted(entry)})")


def _read_table(data: Mapping[str, Any], origin: str, default_source: str,
                base: Mapping[str, float] | None = None
                ) -> tuple[dict[str, float], dict[str, Source]]:
    """The values and sources of a preset or config file's table; derived entries are
    computed from the file's values over ``base`` (the preset's, for a config)."""
    flat: dict[str, float] = {}
    sources: dict[str, Source] = {}
    deferred: list[tuple[str, Mapping[str, Any]]] = []
    for group, body in data.items():
        if group == "meta":
            continue
        if group not in {*_GROUPS, *SETTINGS} or not isinstance(body, Mapping):
            raise ParamError(f"{origin}: unknown section [{group}]; valid: "
                             f"{', '.join([*_GROUPS, *SETTINGS])}")
        for name, entry in body.items():
            key = f"{group}.{name}"
            spec = _spec(key)
            if isinstance(entry, Mapping):
                kind = str(entry.get("source", default_source))
                if kind not in SOURCES:
                    raise ParamError(f"{origin}: {key} has source {kind!r}; valid: {', '.join(SOURCES)}")
                sources[key] = Source(kind, str(entry.get("note", "")))
                if "value" in entry:
                    flat[key] = spec.check(_inf(entry["value"]))
                else:
                    deferred.append((key, entry))
            else:
                flat[key] = spec.check(_inf(entry))
                sources[key] = Source(default_source, origin)
    for key, entry in deferred:
        flat[key] = SPECS[key].check(_derived_value(key, entry, {**(base or {}), **flat}))
    return flat, sources


def _inf(v: Any) -> Any:
    return math.inf if isinstance(v, str) and v.strip().lower() in ("inf", "+inf", "infinity") else v


def condition_names() -> list[str]:
    """The named condition sets (``presets/conditions/NAME.toml``; ``--conditions NAME``).

    Returns
    -------
    list of str
        Sorted names, e.g. ``["realistic"]``.
    """
    folder = resources.files("catchplan.presets").joinpath("conditions")
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def read_conditions(name: str) -> tuple[dict[str, float], dict[str, Source]]:
    """A named condition set's values and sources.

    Parameters
    ----------
    name : str
        One of :func:`condition_names`.

    Returns
    -------
    values : dict of str to float
        Condition keys only (:data:`CONDITION_GROUPS`).
    sources : dict of str to Source
        Where each came from.

    Raises
    ------
    ParamError
        An unknown name, or a set that holds a key that is no condition.
    """
    names = condition_names()
    if name not in names:
        raise ParamError(f"unknown conditions {name!r}; available: {', '.join(names)}")
    text = resources.files("catchplan.presets").joinpath("conditions", f"{name}.toml") \
        .read_text("utf-8")
    flat, sources = _read_table(tomllib.loads(text), f"conditions {name}", "conditions")
    other = [k for k in flat if not is_condition(k)]
    if other:
        raise ParamError(f"conditions {name}: {other[0]} is not a condition (only "
                         f"{', '.join(g + '.*' for g in CONDITION_GROUPS)})")
    return flat, sources


def preset_names() -> list[str]:
    """The presets shipped (``catchplan/presets/NAME.toml``).

    Returns
    -------
    list of str
        Sorted names, e.g. ``["namiki2004"]``.
    """
    return sorted(p.name[:-5] for p in resources.files("catchplan.presets").iterdir()
                  if p.name.endswith(".toml"))


#: The largest config file read [bytes]: a parameter file is a few kB.
CONFIG_MAX_BYTES = 1 << 20


def read_config_text(path: Path) -> str:
    """A config file's text, checked before it is parsed.

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Returns
    -------
    str
        Its text: a regular file of at most :data:`CONFIG_MAX_BYTES`, UTF-8, valid TOML.

    Raises
    ------
    ParamError
        Where it is missing, not a regular file, unreadable, too large, not UTF-8 or not TOML
        (one line).
    """
    name = repr(str(path))
    try:
        if not path.exists():
            raise ParamError(f"config file {name} does not exist")
        if not path.is_file():
            raise ParamError(f"config file {name} is not a regular file")
        with open(path, "rb") as fh:
            raw = fh.read(CONFIG_MAX_BYTES + 1)
    except OSError as exc:
        raise ParamError(f"config file {name} cannot be read: {exc.strerror or exc}") from None
    if len(raw) > CONFIG_MAX_BYTES:
        raise ParamError(f"config file {name} is over {CONFIG_MAX_BYTES >> 10} KiB; not a "
                         f"parameter file")
    try:
        text = raw.decode("utf-8")
        tomllib.loads(text)
    except UnicodeDecodeError:
        raise ParamError(f"config file {name} is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParamError(f"config file {name} is not valid TOML: {exc}") from None
    return text


def load(preset: str = "namiki2004", config: str | Path | None = None,
         overrides: Mapping[str, Any] | None = None, conditions: str | None = None) -> Params:
    """A parameter set: a preset, then a condition set, a config file and overrides over it.

    Parameters
    ----------
    preset : str
        One of :func:`preset_names`.
    config : str or pathlib.Path, optional
        A TOML file of ``[group] name = value`` (or ``{ value = ..., source = ..., note =
        ... }``) entries.
    overrides : mapping of str to object, optional
        ``{key: value}`` applied last (``--set``).
    conditions : str, optional
        A named condition set (:func:`read_conditions`), applied after the preset.

    Returns
    -------
    Params
        The checked set.

    Raises
    ------
    ParamError
        An unknown preset, a missing or malformed file, an unknown key or a value out of
        range (one line).

    Examples
    --------
    >>> from catchplan.params import load
    >>> load(overrides={"contact.mu": 0.1}).contact.mu
    0.1
    """
    names = preset_names()
    if preset not in names:
        raise ParamError(f"unknown preset {preset!r}; available: {', '.join(names)}")
    text = resources.files("catchplan.presets").joinpath(f"{preset}.toml").read_text("utf-8")
    flat, sources = _read_table(tomllib.loads(text), f"preset {preset}", "assumed")
    if conditions is not None:
        cflat, csrc = read_conditions(conditions)
        flat.update(cflat)
        sources.update(csrc)
    if config is not None:
        path = Path(config)
        data = tomllib.loads(read_config_text(path))
        cflat, csrc = _read_table(data, f"config {path.name}", "config", base=flat)
        flat.update(cflat)
        sources.update(csrc)
    p = _build(flat, sources, preset)
    if overrides:
        p = p.replace(overrides, source="set")
    return p


def parse_assignment(text: str) -> tuple[str, float]:
    """``KEY=VALUE``, as given to ``--set``, parsed and checked.

    Parameters
    ----------
    text : str
        For example ``"contact.mu=0.1"``.

    Returns
    -------
    key : str
        The key.
    value : float
        The checked value (``inf`` spelt out is infinity).

    Raises
    ------
    ParamError
        No ``=``, an unknown key or a value out of range (one line).
    """
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep:
        raise ParamError(f"--set {text!r} is not KEY=VALUE")
    if key in FOLDED:  # checked against the keys it folded into when it is applied (fold)
        try:
            return key, float(_inf(value.strip()))
        except ValueError:
            raise ParamError(f"--set {text!r}: {value.strip()!r} is not a number") from None
    spec = _spec(key)
    return key, spec.check(_inf(value.strip()))


def to_toml(p: Params) -> str:
    """A config file for a parameter set that :func:`load` reads back to the same values.

    Parameters
    ----------
    p : Params
        The set.

    Returns
    -------
    str
        TOML text: every key with its value, source and note, and its unit as a comment.
    """
    lines = [f"# catchplan parameters (preset {p.preset}); SI units", ""]
    group = None
    for key, spec in SPECS.items():
        g, name = _split(key)
        if g != group:
            if group is not None:
                lines.append("")
            lines.append(f"[{g}]")
            group = g
        v = p.get(key)
        src = p.sources.get(key, Source("default"))
        value = "inf" if math.isinf(v) else repr(float(v))  # TOML's own infinity
        note = src.note.replace("\\", "\\\\").replace('"', '\\"')
        lines.append(f'{name} = {{ value = {value}, source = "{src.kind}", note = "{note}" }}'
                     f"  # {spec.unit}")
    return "\n".join(lines) + "\n"
