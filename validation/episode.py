"""One seeded trial in the simulator: the episode loop every target shares.

Timeline: the target is released ``drop.height`` above its contact height; the simulation
starts when it is :data:`START_HEIGHT` above the palm, moving at the speed the fall has
given it (a free fall in vacuum, so nothing is lost by not simulating the first metre).
Every 1 ms tick:

1. while the controller still needs it, both cameras render and the frame is measured
   (:class:`Feed`: ``vision.noise_px``, a fraction ``vision.drop_rate`` lost, delivered
   ``vision.latency_ms`` later, rounded to ticks);
2. the frames that arrive go to the target's estimator;
3. the controller commands the joints, for the end of the tick;
4. physics runs one tick (``substeps`` sub-steps), reporting every touching contact;
5. the target keeps its books of the contacts (knock, strikes), and
6. once the clock of the judgement has started, the tick is a :class:`~.judge.Sample` of
   the judging window; when the window is over the target says whether it rests, and a
   target that rests is turned with the hand (:class:`~.judge.HoldTest`: gravity turns
   before each tick) until the hold test is decided.

The target supplies every piece through the :class:`Episode` protocol
(:class:`catchplan.validation.targets.ball.BallEpisode`,
:class:`catchplan.validation.targets.cylinder.CylinderEpisode`); :func:`run` drives them.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

from catchplan.params import GRAVITY, Params

from . import vision
from .judge import HoldTest, Window
from .engines import DEFAULT_ENGINE, open_world
from .engines.world import TICK, ContactTally, World

#: Height above the palm [m] at which the simulated part of the fall begins.
START_HEIGHT = 0.50
#: Simulated time [s] after which a trial ends whatever happened, unless its hold test
#: has begun (which then runs to its end).
MAX_TIME = 1.5
#: Interval [s] of filmstrip frames and their span around the action.
FRAME_STEP = 0.010
FRAME_SPAN = (-0.020, 0.050)


def rounded(x: float | None, nd: int = 6):
    """``x`` rounded to ``nd`` digits for a record, None where it is missing or not finite."""
    return None if x is None or not math.isfinite(x) else round(float(x), nd)


class Feed:
    """The stereo frames as the controller gets them: measured from both cameras' renders
    on the ticks it asks (or the true pose given, ``mode="ideal"``), a fraction
    ``vision.drop_rate`` lost, each delivered ``vision.latency_ms`` later (rounded to
    ticks). ``frames`` counts the delivered ones."""

    def __init__(self, p: Params, rng: np.random.Generator, mode: str):
        self.p = p
        self.rng = rng
        self.mode = mode
        self.cams = vision.default_cameras()
        self.latency = int(round(p.vision.latency_ms * 1e-3 / TICK))
        self.pending: list[tuple[int, vision.Observation | None]] = []
        self.frames = 0
        self.windows: list | None = None  # where the next frame's blobs are searched first

    def capture(self, world: World, tick: int, ideal: vision.Observation,
                **measure) -> vision.Observation | None:
        """Measure this tick's frame (``ideal`` in ideal mode; ``measure`` goes to
        :func:`.vision.measure`), and queue it; returns what was measured."""
        obs: vision.Observation | None
        if self.mode == "ideal":
            obs = ideal
        else:
            imgs = [world.render(c) for c in self.cams]
            obs = vision.measure(self.cams, imgs, ideal.t, noise_px=self.p.vision.noise_px,
                                 rng=self.rng, windows=self.windows, **measure)
            self.windows = None if obs is None else obs.windows([im.shape[:2] for im in imgs])
        rate = self.p.vision.drop_rate
        if obs is not None and rate > 0 and self.rng.random() < rate:
            obs = None
        self.pending.append((tick + self.latency, obs))
        return obs

    def arrived(self, tick: int) -> list[vision.Observation]:
        """The frames that reach the controller at ``tick``."""
        out = []
        while self.pending and self.pending[0][0] <= tick:
            _, obs = self.pending.pop(0)
            if obs is not None:
                out.append(obs)
                self.frames += 1
        return out


def frame_due(t: float, ref: float | None) -> int | None:
    """The filmstrip frame index k due at tick time ``t``: frames sit at the reference time
    ``ref`` (the planned contact) plus k FRAME_STEP, within FRAME_SPAN; None if no frame is
    due or there is no reference yet."""
    if ref is None or not math.isfinite(ref):
        return None
    k = round((t - ref) / FRAME_STEP)
    if not (FRAME_SPAN[0] - 1e-9 <= k * FRAME_STEP <= FRAME_SPAN[1] + 1e-9):
        return None
    if abs(t - (ref + k * FRAME_STEP)) > TICK / 2 + 1e-12:
        return None
    return k


class Episode(Protocol):
    """A target's pieces of one trial (see the module docstring). ``state`` is the
    target's (position, quaternion, linear, angular velocity) at the tick's start."""

    window: Window

    def setup(self, world: World) -> int:
        """Build the trial in ``world`` (controller, posture, the target); the body id."""
        ...

    def watching(self) -> bool:
        """Whether the cameras are needed this tick."""
        ...

    def capture(self, feed: Feed, world: World, tick: int, t: float, state) -> None:
        """Take this tick's frame through ``feed`` (the target knows what to measure)."""
        ...

    def observe(self, obs: vision.Observation) -> None:
        """A frame that reached the controller."""
        ...

    def command(self, world: World, t: float):
        """The controller's :class:`~.ball_control.Command` for the tick starting at ``t``."""
        ...

    def film_reference(self) -> float | None:
        """The time the filmstrip's frames are placed around (the planned contact)."""
        ...

    def before_step(self, world: World) -> ContactTally | None:
        """Note what the books need from before the step; the contact tally to fill, if any."""
        ...

    def after_step(self, world: World, t: float, touches, state) -> None:
        """Keep the books of this tick's contacts."""
        ...

    def window_end(self, world: World) -> float | None:
        """When the judging window ends, once the action that starts its clock happened."""
        ...

    def judge_rest(self, world: World, body: int) -> bool:
        """Judge the resting window now (its end, or the trial's end if it never came) and
        keep the verdict and the state for the record; whether the target rests."""
        ...

    def acted(self) -> bool:
        """Whether the action is over and measured (the knock's direction, the strikes'
        omega): where a referee run (:mod:`.referee`) stops."""
        ...

    def grasp_region(self, world: World):
        """The grasp region (world, m) -> bool the hold test keeps the target in."""
        ...

    def record(self, world: World, body: int, feed: Feed,
               shots: list[tuple[float, tuple[np.ndarray, ...], str]],
               hold: HoldTest | None) -> Any:
        """The trial's record: the resting verdict, the hold test's (None where the target
        did not rest), and the filmstrip's ``shots`` ((tick time, one image per filming
        camera, the episode's ``film_note`` of the moment where it has one), placed around
        the action)."""
        ...


def run(p: Params, ep: Episode, rng: np.random.Generator, vision_mode: str = "render",
        substeps: int | None = None, gui: bool = False, frames: bool = False,
        engine: str = DEFAULT_ENGINE, until_acted: bool = False):
    """Run one trial of ``ep`` in a new world of ``engine`` and return its record. ``rng``
    is the trial's seeded generator (vision noise and drops draw from it); ``substeps``
    defaults to the engine's; with ``frames`` a film camera in front and one above film
    the action every :data:`FRAME_STEP` (rendering changes nothing in the world); with
    ``until_acted`` the trial ends as soon as the action is measured (:meth:`Episode.acted`;
    the record's judgement is then of that moment)."""
    with open_world(p, engine, substeps=substeps, gui=gui) as world:
        body = ep.setup(world)
        feed = Feed(p, rng, vision_mode)
        film = (vision.film_camera(), vision.film_top_camera()) if frames else None
        shots: list[tuple[float, tuple[np.ndarray, ...], str]] = []
        filmed: set[int] = set()
        hold: HoldTest | None = None
        tick = 0
        while hold is not None or tick < int(MAX_TIME / TICK):
            t = tick * TICK
            state = world.body_state(body)
            if ep.watching():
                ep.capture(feed, world, tick, t, state)
            for obs in feed.arrived(tick):
                ep.observe(obs)
            cmd = ep.command(world, t)
            # the controller's targets are for the end of this tick (eq 5 looks one tick ahead)
            world.drive(cmd.targets, cmd.velocities, at=t + TICK)
            if film is not None:
                k = frame_due(t, ep.film_reference())
                if k is not None and k not in filmed:
                    filmed.add(k)
                    note = getattr(ep, "film_note", None)
                    shots.append((t, tuple(world.render(c) for c in film),
                                  note(world, state) if note is not None else ""))
            if hold is not None:
                world.set_gravity(hold.gravity(t, GRAVITY))
            tally = ep.before_step(world)
            touches = world.step(watch=body, tally=tally)
            ep.after_step(world, t, touches, state)
            ended, hold = judge_tick(ep, world, body, touches, state, hold)
            if ended is None and until_acted and ep.acted():
                ended = ACTED
            if ended is not None:
                break
            tick += 1
        rec = ep.record(world, body, feed, shots, hold)
        if hasattr(rec, "ended"):  # a record that keeps when and why its trial ended
            rec.ended, rec.ended_s = ended or TIME_LIMIT, world.t
        return rec


#: Why a trial ended (a record's ``ended``): the hold test decided, the resting window
#: judged the target not at rest, the target fell below the hand, the action was measured
#: (a referee run), or the time ran out without a hold test.
HOLD_DECIDED, NOT_AT_REST, BELOW_HAND, ACTED, TIME_LIMIT = (
    "hold test decided", "not at rest", "below the hand", "acted", "time limit")
#: Height [m] below the palm plane at which a target is past the hand.
BELOW = -0.3


def judge_tick(ep: Episode, world: World, body: int, touches, state,
                hold: HoldTest | None) -> tuple[str | None, HoldTest | None]:
    """Start the judgement's clock, sample the window, judge the rest and start the hold
    test, or sample the hold test; (why the trial ends, None while it goes on; the hold
    test)."""
    after = world.body_state(body)[0]
    if hold is not None:
        if not hold.tick(world.t, state[0], after, touches):
            return HOLD_DECIDED, hold
        return (None if after[2] >= BELOW else BELOW_HAND), hold
    w = ep.window
    if w.end is None:
        w.end = ep.window_end(world)
    if w.is_open(world.t):
        w.add(state[0], after, touches)
    if w.is_over(world.t):
        if not ep.judge_rest(world, body):
            return NOT_AT_REST, None
        return None, HoldTest(world.t, ep.grasp_region(world))
    return (None if state[0][2] >= BELOW else BELOW_HAND), None
