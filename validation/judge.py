"""The judgement of a trial: named rules over the judging window, shared by every target.

Every 1 ms tick of the last :data:`WINDOW` seconds before the window's end (``SETTLE``
after the target's action: the knock, the strikes, or the close of a control) adds a
:class:`Sample` -- where the target was at the tick's start and end, and which links of
the hand it touched at any sub-step. A window, not an instant, because a target resting
on fingertips chatters: at a given sub-step it may be touching nothing.

A :class:`Judgement` is an ordered tuple of :class:`Rule` objects; the trial *rests* when
every rule passes, and the reason of a miss is the first failing rule's. The rules here
are the shared ones (the action happened, above the hand, the window finished, inside a
region, touched as asked, at rest, aligned); a target picks and parametrises them
(``catchplan.validation.targets.ball`` and ``.cylinder``).

Caught means held (:class:`HoldTest`): a target that rests is then turned with the hand
onto its side and must stay in the grasp region, touched by at least two fingers; the
test continues to upside down (``held_inverted``). The hand rolls about the axis of a
forearm: y, perpendicular to the line of the side fingers' bases (R and L stand on the x
axis like a human hand's knuckles, M opposes them like a thumb), so gravity turns from -z
through +x (:data:`HOLD_TOWARD`) to +z. In the simulator the hand's base is fixed, so
gravity turns instead of the hand: in the hand's frame the same load, without teleporting
a fixed base (kinematic moves that Bullet resolves as penetrations). It leaves out the
fictitious forces of a real turn (at 90 deg in 0.3 s, about 1.4 m/s^2 at 5 cm from the
axis, against 9.81).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

#: Time after the target's action at which a catch is judged [s].
SETTLE = 0.5
#: Length of the judging window that ends SETTLE after the action [s].
WINDOW = 0.1
#: Largest mean speed [m/s] of a target at rest in the hand.
REST_SPEED = 0.05


@dataclass(frozen=True)
class Sample:
    """One tick of the judging window: the target's position at the tick's start and end
    (world, m) and the hand's links it touched during the tick."""

    before: np.ndarray
    after: np.ndarray
    links: tuple[str, ...]


@dataclass
class Window:
    """The judging window of one trial, filled tick by tick by the episode loop.

    ``end`` is when the window ends (None until the action that starts the clock); the
    samples start ``length`` (:data:`WINDOW`) before it. The mean speed over the window is
    the net displacement from the first sample (its start, or with ``from_tick_end`` its
    end) to the last sample's end, divided by the length.
    """

    from_tick_end: bool = False
    end: float | None = None
    samples: list[Sample] = field(default_factory=list)
    length: float = WINDOW

    def is_open(self, t: float) -> bool:
        return self.end is not None and t >= self.end - self.length - 1e-9

    def is_over(self, t: float) -> bool:
        return self.end is not None and t >= self.end - 1e-9

    def add(self, before, after, touches) -> None:
        self.samples.append(Sample(np.array(before), np.array(after),
                                   tuple(name for _, name in touches)))

    @property
    def fingers(self) -> list[str]:
        """Fingers (R, L, M) touched in the window."""
        return sorted({name[0] for s in self.samples for name in s.links if name != "palm"})

    @property
    def touched(self) -> bool:
        return any(s.links for s in self.samples)

    def inside(self, region: Callable[[np.ndarray], bool]) -> bool:
        """Whether every tick of the window ended with the target in ``region``."""
        return all(region(s.after) for s in self.samples)

    @property
    def speed(self) -> float:
        start = self.samples[0].after if self.from_tick_end else self.samples[0].before
        return float(np.linalg.norm(self.samples[-1].after - start)) / self.length


@dataclass(frozen=True)
class Evidence:
    """What the rules see at the end of a trial."""

    window: Window
    finished: bool  # the window ran to its end
    final: np.ndarray  # the target's final position (world, m)
    speed: float  # mean speed over the window (the final speed if it did not finish)
    acted: bool  # the trial's action (knock, strikes) happened, or none was asked
    theta_final: float = math.nan  # a cylinder's final axis angle [rad]


@dataclass(frozen=True)
class Rule:
    """One named condition of a catch and the reason given when it fails."""

    name: str
    check: Callable[[Evidence], bool]
    reason: Callable[[Evidence], str]


@dataclass(frozen=True)
class Verdict:
    caught: bool
    reason: str  # "" when caught, else the first failing rule's reason
    failed: str  # the name of that rule ("" when caught)


@dataclass(frozen=True)
class Judgement:
    """Ordered rules and the one-line text that states them (records carry it)."""

    rules: tuple[Rule, ...]
    text: str

    def __call__(self, ev: Evidence) -> Verdict:
        for r in self.rules:
            if not r.check(ev):
                return Verdict(False, r.reason(ev), r.name)
        return Verdict(True, "", "")


# --- the shared rules ------------------------------------------------------------------------


def acted(what: str) -> Rule:
    """The action happened (``no <what>`` otherwise)."""
    return Rule("acted", lambda ev: ev.acted, lambda ev: f"no {what}")


ABOVE = Rule("above the hand", lambda ev: ev.final[2] > 0.0, lambda ev: "fell past the hand")
FINISHED = Rule("finished", lambda ev: ev.finished, lambda ev: "not finished")
AT_REST = Rule("at rest", lambda ev: ev.speed < REST_SPEED,
               lambda ev: f"still moving at {ev.speed:.3f} m/s")


def inside(region: Callable[[np.ndarray], bool]) -> Rule:
    """Every tick of the window ends with the target in ``region``."""
    return Rule("inside", lambda ev: ev.window.inside(region), lambda ev: "left the hand")


TOUCHING = Rule("touching", lambda ev: ev.window.touched, lambda ev: "not touching the hand")


def held_by(sides: Sequence[Sequence[str]]) -> Rule:
    """In the window the target touched at least one finger of each group in ``sides``."""
    def check(ev: Evidence) -> bool:
        got = set(ev.window.fingers)
        return all(got & set(group) for group in sides)
    return Rule("held from both sides", check, lambda ev: "not held from both sides")


def aligned(tolerance_deg: float) -> Rule:
    """The final axis lies within ``tolerance_deg`` of the grasp orientation."""
    return Rule("aligned", lambda ev: abs(math.degrees(ev.theta_final)) <= tolerance_deg,
                lambda ev: f"held at {math.degrees(ev.theta_final):.1f} deg")


# --- the hold test ---------------------------------------------------------------------------

#: Time [s] in which the hold test turns the hand through each quarter turn.
HOLD_TURN = 0.3
#: Time [s] the target must stay held after each quarter turn.
HOLD_TIME = 0.2
#: The side the hand turns onto: the horizontal unit vector gravity turns toward from -z.
HOLD_TOWARD = (1.0, 0.0)
#: Fingers that must touch a held target.
HOLD_FINGERS = 2


def at_least_fingers(n: int, where: str) -> Rule:
    """In the window the target touched ``n`` or more fingers (the palm not counted)."""
    return Rule("held by fingers", lambda ev: len(ev.window.fingers) >= n,
                lambda ev: f"held by fewer than {n} fingers {where}")


def hold_judgement(region: Callable[[np.ndarray], bool], where: str) -> Judgement:
    """The rules of one stage of the hold test (``where``: "on its side", "upside down")."""
    stay = Rule("held " + where, lambda ev: ev.window.inside(region),
                lambda ev: f"dropped when the hand turned {where}")
    return Judgement((stay, at_least_fingers(HOLD_FINGERS, where)),
                     f"stays in the grasp region {where}, touched by {HOLD_FINGERS} fingers")


@dataclass
class HoldTest:
    """The hold test of a target that rests, from ``start`` [s]: gravity turns from -z to
    :data:`HOLD_TOWARD` over :data:`HOLD_TURN`, stays :data:`HOLD_TIME` (the side window),
    turns on to +z over another :data:`HOLD_TURN`, and stays :data:`HOLD_TIME` (the
    inverted window). The episode loop calls :meth:`tick` after every step."""

    start: float
    region: Callable[[np.ndarray], bool]
    side: Window = field(init=False)
    inverted: Window = field(init=False)
    side_verdict: Verdict | None = None
    inverted_verdict: Verdict | None = None

    def __post_init__(self) -> None:
        quarter = HOLD_TURN + HOLD_TIME
        self.side = Window(end=self.start + quarter, length=HOLD_TIME)
        self.inverted = Window(end=self.start + 2 * quarter, length=HOLD_TIME)

    def angle(self, t: float) -> float:
        """The turn [rad] of gravity from -z at time ``t``."""
        s = t - self.start
        quarter = HOLD_TURN + HOLD_TIME
        first = min(max(s / HOLD_TURN, 0.0), 1.0)
        second = min(max((s - quarter) / HOLD_TURN, 0.0), 1.0)
        return 0.5 * math.pi * (first + second)

    def gravity(self, t: float, g: float) -> tuple[float, float, float]:
        """Gravity (world, m/s^2) of magnitude ``g`` at time ``t``."""
        a = self.angle(t)
        s = g * math.sin(a)
        return (s * HOLD_TOWARD[0], s * HOLD_TOWARD[1], -g * math.cos(a))

    def tick(self, t: float, before, after, touches) -> bool:
        """Sample the tick that ended at ``t``; False when the test is decided."""
        for w in (self.side, self.inverted):
            if w.is_open(t) and w.end is not None and t <= w.end + 1e-9:
                w.add(before, after, touches)
        if self.side_verdict is None and self.side.is_over(t):
            self.side_verdict = self._verdict(self.side, "on its side")
            return self.side_verdict.caught
        if self.inverted.is_over(t):
            self.inverted_verdict = self._verdict(self.inverted, "upside down")
            return False
        return True

    def _verdict(self, w: Window, where: str) -> Verdict:
        final = w.samples[-1].after if w.samples else np.full(3, np.nan)
        return hold_judgement(self.region, where)(Evidence(w, True, final, 0.0, True))

    @property
    def held(self) -> bool:
        return self.side_verdict is not None and self.side_verdict.caught

    @property
    def held_inverted(self) -> bool:
        return self.held and self.inverted_verdict is not None and self.inverted_verdict.caught

    @property
    def reason(self) -> str:
        """The first failing stage's reason ("" when held on its side)."""
        return self.side_verdict.reason if self.side_verdict is not None else "hold test not finished"


def apply_hold(rec, rests: bool, hold: HoldTest | None) -> None:
    """Set a record's ``rests``, ``caught`` (rests and held on its side), ``held_inverted``
    and, where it rested but was not held, the hold test's reason."""
    rec.rests = rests
    rec.caught = rests and hold is not None and hold.held
    rec.held_inverted = rec.caught and hold is not None and hold.held_inverted
    if rests and not rec.caught:
        rec.reason = hold.reason if hold is not None else "hold test not run"
