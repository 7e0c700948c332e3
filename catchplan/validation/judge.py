"""The judgement of a trial: named rules over the judging window, shared by every target.

Every 1 ms tick of the last :data:`WINDOW` seconds before the window's end (``SETTLE``
after the target's action: the knock, the strikes, or the close of a control) adds a
:class:`Sample` -- where the target was at the tick's start and end, and which links of
the hand it touched at any sub-step. A window, not an instant, because a target resting
on fingertips chatters: at a given sub-step it may be touching nothing.

A :class:`Judgement` is an ordered tuple of :class:`Rule` objects; the trial is caught
when every rule passes, and the reason of a miss is the first failing rule's. The rules
here are the shared ones (the action happened, above the hand, the window finished,
inside a region, touched as asked, at rest, aligned); a target picks and parametrises
them (``catchplan.validation.ball`` and ``.cylinder``).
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
    samples start :data:`WINDOW` before it. The mean speed over the window is the net
    displacement from the first sample (its start, or with ``from_tick_end`` its end) to
    the last sample's end, divided by :data:`WINDOW`.
    """

    from_tick_end: bool = False
    end: float | None = None
    samples: list[Sample] = field(default_factory=list)

    def is_open(self, t: float) -> bool:
        return self.end is not None and t >= self.end - WINDOW - 1e-9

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
        return float(np.linalg.norm(self.samples[-1].after - start)) / WINDOW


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
