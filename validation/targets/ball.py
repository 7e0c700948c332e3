"""The ball in the simulator: its trial, its pieces of the episode loop, its judgement, its record.

The ball is released ``drop.height`` above the nominal contact height (docs/design.md), at
offset D from the hand centre toward the knocking finger (plus ``drop.scatter`` along X and
``drop.lateral`` across the catch plane, along y),
and the knocking finger R runs up to pass the predicted q1d as it reaches the contact
height (:mod:`.ball_control`); then R and L close. The loop is :func:`.episode.run`.

Judgement (:data:`RULE`), over the window of :data:`~.judge.WINDOW` seconds that ends
:data:`~.judge.SETTLE` seconds after the knock (after the moment the fingers start to
close, for a passive catch): the ball *rests* in the hand when its centre stays inside the
grasp region between the two side fingers' bases (``|x| < finger.base``, ``|y| < R``,
above the palm's top face), it touches the hand in the window, and its mean speed over the
window (net displacement / WINDOW, from the start of the window's first tick) is below
:data:`~.judge.REST_SPEED`. It is *caught* when it rests and then survives the hold test
(:class:`~.judge.HoldTest`): with the hand turned onto its side it stays in that region,
touched by two fingers; ``held_inverted`` continues the test to upside down. A ball lying
on the palm or balanced on the fingertips rests but is not caught.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np

from catchplan import ball as ball_model
from catchplan import finger
from catchplan.ball import BALL_MODELS, DEFAULT_BALL_MODEL
from catchplan.errors import CatchplanError
from catchplan.params import GRAVITY, Params

from .. import judge, vision
from .ball_control import BallController, Plan
from ..episode import START_HEIGHT, Feed, rounded, run
from ..estimator import FreeFallEstimator
from ..run import rate
from .base import Control, RefereeSpec, StrategySchema, TargetBase
from ..engines import DEFAULT_ENGINE
from ..engines.world import TICK, Body, ContactTally, World

SETTLE, WINDOW, REST_SPEED = judge.SETTLE, judge.WINDOW, judge.REST_SPEED


def _in_grasp(p: Params):
    """The ball's grasp region: between the side fingers' bases, within R of the catch
    plane, above the palm."""
    def region(now) -> bool:
        return bool(abs(now[0]) < p.finger.base and abs(now[1]) < p.ball.radius and now[2] > 0.0)
    return region


def judgement(p: Params) -> judge.Judgement:
    """The ball's rules, in the order their reasons are given."""
    return judge.Judgement(
        (judge.acted("knock"), judge.ABOVE, judge.FINISHED, judge.inside(_in_grasp(p)),
         judge.TOUCHING, judge.AT_REST), RULE)


RULE = (f"in the {WINDOW:g} s up to {SETTLE:g} s after the knock the ball stays between the "
        f"side fingers' bases above the palm, touches the hand, and moves less than "
        f"{REST_SPEED * 100:g} cm/s on average; then, the hand turned onto its side over "
        f"{judge.HOLD_TURN:g} s, it stays there {judge.HOLD_TIME:g} s touched by "
        f"{judge.HOLD_FINGERS} fingers")


@dataclass(frozen=True)
class BallTrial:
    """What one trial is asked to do (the CLI's flags)."""

    D: float
    alpha_d: float = 0.0
    model: str = DEFAULT_BALL_MODEL
    q1d_override: float | None = None
    q1d_offset: float = 0.0
    knock: bool = True
    vision: str = "render"  # or "ideal"
    seed: int = 0
    engine: str = DEFAULT_ENGINE
    #: the controller's q1d table covers D +- this [m] (the referee, with the true D, needs less)
    plan_width: float = 0.015
    #: True: the base joints held at 0 (the planar catch); False: the whole hand
    #: (:mod:`.ball_control`)
    planar: bool = True
    #: True: where alpha_d is out of reach at the measured D, knock at the reach edge
    #: (:func:`.ball_control.reach_edge`); False: no knock there (the control)
    reach_edge: bool = True


@dataclass
class BallRecord:
    """The outcome of one trial (SI units inside; :meth:`to_json` converts)."""

    seed: int
    D: float
    D_meas: float
    alpha_d: float
    model: str
    q1d: float
    q1_contact: float
    alpha_pred: float
    alpha_meas: float
    caught: bool
    t_knock: float
    contact_fingers: list
    ball_final: list
    speed_final: float
    knock_speed: float
    effective_mass: float
    vision_frames: int
    vc_fallback_ticks: int
    reason: str = ""
    D_true: float = math.nan
    y_true: float = math.nan  # the drawn offset across the catch plane [m] (drop.lateral)
    alpha_at_contact: dict = field(default_factory=dict)
    q2_contact: float = math.nan
    speed_contact: float = math.nan
    finger_contact: FingerAtContact | None = None
    alpha_at_finger: dict = field(default_factory=dict)
    alpha_knock: float = math.nan
    rests: bool = False
    held_inverted: bool = False
    #: When [s] and why the trial ended (:data:`.episode.HOLD_DECIDED`, ...).
    ended_s: float = math.nan
    ended: str = ""
    #: The knock's plan was the reach edge's (alpha_d out of reach at the measured D).
    at_reach_edge: bool = False
    frames: list = field(default_factory=list, repr=False)
    #: The filmstrip's event: ("knock", its time [s] from the planned contact), or None.
    frame_event: tuple[str, float] | None = field(default=None, repr=False)

    @property
    def axis_value(self) -> float:
        """D [m], the value of the target's axis."""
        return self.D

    def to_json(self) -> dict:
        deg = math.degrees
        return {
            "seed": self.seed, "caught": self.caught, "rests": self.rests,
            "held_inverted": self.held_inverted, "D_cm": round(self.D * 100, 10),
            "D_meas_cm": rounded(self.D_meas * 100), "alpha_d_deg": round(deg(self.alpha_d), 10),
            "q1d_deg": rounded(deg(self.q1d)), "q1_contact_deg": rounded(deg(self.q1_contact)),
            "alpha_pred_deg": rounded(deg(self.alpha_pred)), "alpha_meas_deg": rounded(deg(self.alpha_meas)),
            "alpha_error_deg": rounded(deg(self.alpha_meas - self.alpha_pred)),
            "t_knock_s": rounded(self.t_knock), "knock_speed_m_s": rounded(self.knock_speed),
            "effective_mass_kg": rounded(self.effective_mass),
            "contact_fingers": self.contact_fingers, "ball_final_m": self.ball_final,
            "speed_final_m_s": rounded(self.speed_final), "vision_frames": self.vision_frames,
            "vc_fallback_ticks": self.vc_fallback_ticks, "reason": self.reason,
            "D_true_cm": rounded(self.D_true * 100),
            "y_true_mm": rounded(self.y_true * 1e3),
            "alpha_at_contact_deg": {k: rounded(deg(v)) for k, v in self.alpha_at_contact.items()},
            "q2_contact_deg": rounded(deg(self.q2_contact)),
            "speed_contact_rad_s": rounded(self.speed_contact),
            "finger_at_contact": _finger_json(self.finger_contact),
            "alpha_at_finger_deg": {k: rounded(deg(v)) for k, v in self.alpha_at_finger.items()},
            "alpha_knock_deg": rounded(deg(self.alpha_knock)),
            "ended_s": rounded(self.ended_s), "ended": self.ended,
            "at_reach_edge": self.at_reach_edge,
        }


def sim_params(p: Params, D: float | None = None, alpha_d: float = 0.0,
               model: str = DEFAULT_BALL_MODEL) -> Params:
    """``p`` with the simulated hand's fingertip: its radius, and (given ``D``) the
    effective mass felt at the tip along the contact normal of the knock at (D, alpha_d),
    from the derived finger of the same ``hand.*`` parameters (:func:`catchplan.finger.
    effective_mass`, equal to the simulator's mass matrix's to 1e-6, a test); two passes:
    the normal depends on q1d, which may depend on the mass."""
    q = finger.simulated(p)
    if D is None:
        return q
    m = math.inf
    for _ in range(2):
        q = q.replace({"finger.effective_mass": m}, source="derived",
                      note="the derived finger's mass along the knock normal")
        inv = ball_model.q1d(alpha_d, D, q, model)
        if not inv.reachable:
            break
        k = ball_model.knock(inv.q1d, D, q, model)
        th = float(k.theta)
        m = finger.effective_mass("R", {"R_base": 0.0, "R_root": inv.q1d, "R_tip": math.pi / 2},
                                  [math.sin(th), 0.0, math.cos(th)], p)
    return q.replace({"finger.effective_mass": m}, source="derived",
                     note="the derived finger's mass along the knock normal")


@lru_cache(maxsize=64)
def plan_for(p_sim: Params, D: float, alpha_d: float, model: str, q1d_override: float | None,
             q1d_offset: float, width: float = 0.015, edge: bool = True) -> Plan:
    """The q1d table of a trial, shared by the trials that ask for the same one (it depends
    only on the prediction's parameters and the trial's D, alpha_d, model and overrides,
    not on the seed), so a run of N trials at one D solves eq 13 once."""
    return Plan(p_sim, alpha_d, model, D, half_width=width, q1d_override=q1d_override,
                q1d_offset=q1d_offset, edge=edge)


class FingerAtContact(NamedTuple):
    """Finger R's root and tip joints at the start of the first sub-step that found the
    ball touching it, as the engine read them (:attr:`.world.ContactTally.joints`): the
    finger the knock met. ``KnockLog.q1`` and ``q2`` are the same angles extrapolated
    from the tick's start (the records before this was measured have those)."""

    q1: float
    q1_rate: float
    q2: float
    q2_rate: float


@dataclass
class KnockLog:
    """The knock as it happened (None until it does): the start of the first sub-step
    that found the ball touching R (the posture the engine resolved the knock in,
    :meth:`.world.World.step`), the root angle, tip angle and root speed then, the ball's
    speed before and its direction after (the first tick that ends with the ball off R)."""

    t: float | None = None
    q1: float | None = None
    q2: float | None = None
    speed: float | None = None
    ball_speed: float | None = None
    alpha_meas: float | None = None
    finger: FingerAtContact | None = None
    t_last: float | None = None  # the last sub-step (its start) that found the ball on R
    alpha_knock: float | None = None


def alpha_after_knock(v, flight: float, g: float = GRAVITY) -> float:
    r"""U_alpha [rad] right after the knock, from the ball's velocity ``v`` (world, m/s)
    read ``flight`` seconds after its last sub-step on the finger: with the gravity of that
    flight taken out, :math:`\operatorname{atan2}(v_z + g\,t, v_x)`. The ball flies free
    in between (nothing else touches it), so this is the direction the knock gave it, which
    the impact models predict; the raw reading (``alpha_meas``) is lower by
    :math:`g t \cos\alpha / |v|`, 0.05-0.2 deg for 0.5-1.5 ms at 5 m/s."""
    return math.atan2(float(v[2]) + g * flight, float(v[0]))


def _nan(x: float | None) -> float:
    """A record's number: NaN for what was not measured."""
    return math.nan if x is None else x


class BallEpisode:
    """The ball's pieces of :func:`.episode.run` (the protocol :class:`.episode.Episode`)."""

    def __init__(self, p: Params, trial: BallTrial, rng: np.random.Generator,
                 p_sim: Params | None = None):
        self.p, self.trial, self._p_sim_given = p, trial, p_sim
        self.D_true = trial.D + (rng.normal(0.0, p.drop.scatter) if p.drop.scatter > 0 else 0.0)
        # across the catch plane: drawn after D (and only where asked), so that records
        # without it stay what they were
        self.y_true = rng.normal(0.0, p.drop.lateral) if p.drop.lateral > 0 else 0.0
        self.window = judge.Window()
        self._rest: tuple | None = None
        self.knock = KnockLog()
        self.est = FreeFallEstimator()

    def setup(self, world: World) -> int:
        p, trial = self.p, self.trial
        self.p_sim: Params = (self._p_sim_given if self._p_sim_given is not None else
                              sim_params(p, trial.D, trial.alpha_d, trial.model))
        plan = plan_for(self.p_sim, trial.D, trial.alpha_d, trial.model, trial.q1d_override,
                        trial.q1d_offset, trial.plan_width, trial.reach_edge)
        if trial.knock and not plan.reaches(trial.D):
            raise self._unreachable()
        self.ctrl = BallController(self.p_sim, plan, knock=trial.knock, planar=trial.planar)
        world.reset_joints(self.ctrl.ready_posture)
        # the release height: drop.height above the nominal contact height
        nominal = plan.lookup(trial.D)
        release = (nominal[1] if nominal else 0.09) + p.drop.height
        v0 = -math.sqrt(2 * GRAVITY * max(release - START_HEIGHT, 0.0))
        self.body = world.add_body(body(p, (-self.D_true, self.y_true, START_HEIGHT), (0.0, 0.0, v0)))
        return self.body

    def _unreachable(self) -> ball_model.Unreachable:
        t = self.trial
        inv = ball_model.q1d(t.alpha_d, t.D, self.p_sim, t.model)
        return ball_model.Unreachable(
            f"alpha_d={math.degrees(t.alpha_d):g} deg is unreachable at D={t.D * 100:g} cm "
            f"with the simulator's fingertip (model {t.model}); reachable: "
            f"{ball_model.describe_ranges(inv.alpha_ranges)}")

    def watching(self) -> bool:
        return self.ctrl.phase in ("wait", "ready", "runup")

    def capture(self, feed: Feed, world: World, tick: int, t: float, state) -> None:
        feed.capture(world, tick, vision.Observation(t, state[0].copy(), ()))

    def observe(self, obs: vision.Observation) -> None:
        self.est.add(obs.t, obs.position)

    def command(self, world: World, t: float):
        e = self.est.estimate()
        q, _ = world.joint_state(["R_root"])
        return self.ctrl.command(t, float(q[0]), e, TICK)

    def film_reference(self) -> float | None:
        ru = self.ctrl.runup
        return ru.t_hit if ru is not None else self.ctrl.close_time

    def film_note(self, world: World, state) -> str:
        """A filmstrip frame's note: the ball's direction of flight (U_alpha's angle: 0
        toward the hand centre, up positive), or that it is at rest."""
        v = state[2]
        if math.hypot(v[0], v[2]) < 0.3:
            return "in the hand" if self.knock.t is not None else "at rest"
        return f"flight {math.degrees(math.atan2(v[2], v[0])):.0f}°"

    def before_step(self, world: World) -> ContactTally | None:
        self._before = world.joint_state(["R_root", "R_tip"])
        # until the knock: the joints at the first touching sub-step (ContactTally.joints)
        self._tally = ContactTally() if self.trial.knock and self.knock.t is None else None
        return self._tally

    def after_step(self, world: World, t: float, touches, state) -> None:
        k = self.knock
        on_r = [(tt, name) for tt, name in touches if name.startswith("R_")]
        if k.t is None and on_r and self.trial.knock:
            # the root angle at the first touching sub-step's start, from the tick's start
            q_before, qd_before = self._before
            k.t, link = on_r[0]
            k.q1 = float(q_before[0] + qd_before[0] * (k.t - t))
            k.q2 = float(q_before[1] + qd_before[1] * (k.t - t))
            k.speed = float(qd_before[0])
            k.ball_speed = float(np.linalg.norm(state[2]))
            if self._tally is not None and link in self._tally.joints:
                js = self._tally.joints[link]
                k.finger = FingerAtContact(*js.of("R_root"), *js.of("R_tip"))
        if k.t is not None and k.alpha_meas is None and on_r:
            k.t_last = max(tt for tt, _ in on_r)
        if k.t is not None and k.alpha_meas is None and not on_r:
            # the first tick that ends with the ball off R: its velocity after the knock
            _, _, v_after, _ = world.body_state(self.body)
            k.alpha_meas = math.atan2(v_after[2], v_after[0])
            last = k.t_last if k.t_last is not None else k.t
            k.alpha_knock = alpha_after_knock(v_after, world.t - (last + world.dt))

    def window_end(self, world: World) -> float | None:
        if self.trial.knock and self.knock.t is not None:
            return self.knock.t + SETTLE
        if not self.trial.knock and self.ctrl.phase == "close":
            return world.t + SETTLE
        return None

    def judge_rest(self, world: World, body: int) -> bool:
        pos, _, lin, _ = world.body_state(body)
        w = self.window
        finished = w.is_over(world.t) and bool(w.samples)
        ev = judge.Evidence(w, finished, pos, w.speed if finished else float(np.linalg.norm(lin)),
                            acted=self.knock.t is not None or not self.trial.knock)
        fingers = w.fingers if finished else _fingers(world.contacts(body))
        self._rest = (judgement(self.p)(ev), fingers, pos, ev.speed)
        return self._rest[0].caught

    def acted(self) -> bool:
        return self.knock.alpha_meas is not None

    def grasp_region(self, world: World):
        return _in_grasp(self.p)

    def record(self, world: World, body: int, feed: Feed, shots, hold) -> BallRecord:
        if self._rest is None:
            self.judge_rest(world, body)
        assert self._rest is not None
        verdict, fingers, pos, speed = self._rest
        rec = self._record(verdict, fingers, pos, speed, feed.frames)
        judge.apply_hold(rec, verdict.caught, hold)
        if shots:
            k = self.knock
            plan = self.film_reference() or 0.0
            rec.frames = [(t - plan, img, note) for t, img, note in shots]
            rec.frame_event = ("knock", k.t - plan) if k.t is not None else None
        return rec

    def _record(self, verdict, fingers, pos, speed, frames) -> BallRecord:
        trial, ctrl, k, p_sim = self.trial, self.ctrl, self.knock, self.p_sim
        q1d = ctrl.runup.q1d if ctrl.runup is not None else math.nan
        alpha_pred = math.nan
        if math.isfinite(q1d):
            alpha_pred = float(ball_model.knock(q1d, self.D_true, p_sim, trial.model).alpha)
        return BallRecord(
            seed=trial.seed, D=trial.D, D_meas=ctrl.last_D, alpha_d=trial.alpha_d,
            model=trial.model, q1d=q1d, q1_contact=_nan(k.q1), alpha_pred=alpha_pred,
            alpha_meas=_nan(k.alpha_meas), caught=verdict.caught, t_knock=_nan(k.t),
            contact_fingers=fingers, ball_final=[round(float(v), 5) for v in pos],
            speed_final=speed, knock_speed=_nan(k.ball_speed),
            effective_mass=p_sim.finger.effective_mass, vision_frames=frames,
            vc_fallback_ticks=ctrl.fallback_ticks, reason=verdict.reason, D_true=self.D_true,
            y_true=self.y_true,
            alpha_at_contact=self._every_model(), q2_contact=_nan(k.q2),
            speed_contact=_nan(k.speed), finger_contact=k.finger,
            alpha_at_finger=self._every_model_at_finger(), alpha_knock=_nan(k.alpha_knock),
            at_reach_edge=ctrl.at_edge)

    def _every_model(self) -> dict[str, float]:
        """Every model's U_alpha at the knock that happened (measured q1 and root speed,
        true D): the impact models compared without the timing error."""
        k = self.knock
        if k.q1 is None:
            return {}
        return {name: float(ball_model.knock(k.q1, self.D_true, self.p_sim, name,
                                             speed=k.speed).alpha)
                for name in BALL_MODELS.names()}


    def _every_model_at_finger(self) -> dict[str, float]:
        """Every model that takes the tip joint's state (:func:`catchplan.ball.tip_state_models`)
        at the finger the knock met (:class:`FingerAtContact`: root and tip angles and speeds
        at the touching sub-step's start), true D: nothing of the knock assumed."""
        f = self.knock.finger
        if f is None:
            return {}
        return {name: float(ball_model.knock(f.q1, self.D_true, self.p_sim, name,
                                             speed=f.q1_rate, tip=(f.q2, f.q2_rate)).alpha)
                for name in ball_model.tip_state_models()}


def body(p: Params, position, velocity=(0.0, 0.0, 0.0)) -> Body:
    """The ball of ``p.ball`` as an engine builds it (:class:`.engines.world.Body`), with
    the pair's ``contact.e``, ``contact.mu`` and ``contact.duration``."""
    b = p.ball
    return Body("sphere", (b.radius,), b.mass, (b.inertia,) * 3, p.contact.e, p.contact.mu,
                tuple(position), velocity=tuple(velocity), duration=p.contact.duration)


def _finger_json(f: FingerAtContact | None) -> dict | None:
    """A record's :class:`FingerAtContact`: degrees and rad/s (None: no knock)."""
    if f is None:
        return None
    return {"q1_deg": rounded(math.degrees(f.q1)), "q1_rate_rad_s": rounded(f.q1_rate),
            "q2_deg": rounded(math.degrees(f.q2)), "q2_rate_rad_s": rounded(f.q2_rate)}


def _fingers(contacts) -> list[str]:
    return sorted({name[0] for name, *_ in contacts if name != "palm"})


def run_ball(p: Params, trial: BallTrial, substeps: int | None = None, gui: bool = False,
             frames: bool = False, p_sim: Params | None = None,
             until_acted: bool = False) -> BallRecord:
    """Run one ball trial and return its record. ``p`` is the parameter set of the world
    (the target, the hand); ``p_sim`` the one the prediction uses (default: ``p`` with the
    simulator's tip radius and effective mass, :func:`sim_params`); ``until_acted`` ends it
    once the knock's direction is measured (:func:`.episode.run`)."""
    rng = np.random.default_rng(trial.seed)
    ep = BallEpisode(p, trial, rng, p_sim)
    return run(p, ep, rng, trial.vision, substeps=substeps, gui=gui, frames=frames,
               engine=trial.engine, until_acted=until_acted)


# --- the ball as a target ---------------------------------------------------------------------


def summarize(records: list[dict]) -> dict:
    """The rate, and the mean (and SD) of the U_alpha and q1 errors, over JSON trial
    records (as ``BallRecord.to_json`` writes them)."""
    err = [r["alpha_error_deg"] for r in records if r.get("alpha_error_deg") is not None]
    dq = [r["q1_contact_deg"] - r["q1d_deg"] for r in records
          if r.get("q1_contact_deg") is not None and r.get("q1d_deg") is not None]
    return {
        **rate(records),
        "alpha_error_mean_deg": float(np.mean(err)) if err else math.nan,
        "alpha_error_sd_deg": float(np.std(err)) if len(err) > 1 else math.nan,
        "q1_error_mean_deg": float(np.mean(dq)) if dq else math.nan,
    }


def q1_window_deg(p: Params, model: str, D_cm: float, alpha_d_deg: float) -> float:
    """The width [deg] of the q1 window that keeps U_alpha within +-1 deg of alpha_d at D
    (:func:`catchplan.ball.sensitivity.sensitivity`, the analytic tolerance), for the
    simulated hand's tip and its effective mass along this knock's normal; NaN where the
    finger cannot reach it."""
    from catchplan.ball import sensitivity as sens

    a = math.radians(alpha_d_deg)
    try:
        ps = sim_params(p, D_cm / 100, a, model)
        w = sens.sensitivity(a, D_cm / 100, ps, model).window_width
    except ball_model.Unreachable:
        return math.nan
    return math.degrees(w) if math.isfinite(w) else math.nan


_ALPHA = Control("alpha", "--alpha", 0.0, -180.0, 180.0, "deg", low_open=True,
                 help="wanted direction alpha_d after the knock, degrees.  [default: the "
                      "strategy's alpha_d at each D, else 0, the paper's]",
                 metavar="DEG", option_default=None)
_Q1D = Control("q1d", "--q1d", None, -150.0, 150.0, "deg",
               help="knock at this root angle instead of the prediction (for controls).",
               metavar="DEG")
_Q1D_OFFSET = Control("q1d_offset", "--q1d-offset", 0.0, -90.0, 90.0, "deg",
                      help="knock at the predicted q1d plus this many degrees (controls).",
                      metavar="DEG")
_PASSIVE = Control("passive", "--passive", False,
                   help="no knock; the fingers just close when the ball arrives (a control).")
_WHOLE_HAND = Control("whole_hand", "--whole-hand", False,
                      help="turn R's and L's base joints toward the ball's measured offset "
                           "across the catch plane (eq 5 for the base joints); without it "
                           "they stay at 0, the planar catch.")
_NO_REACH_EDGE = Control("no_reach_edge", "--no-reach-edge", False,
                         help="where alpha_d is out of the finger's reach at the measured D, "
                              "do not knock (a control); without it R knocks at the reach "
                              "edge, toward the reachable direction nearest alpha_d.")

#: The referee's q1d table around the true D [m]: the ideal vision measures D to ~1e-12 m.
REFEREE_PLAN_WIDTH = 0.002


class BallTarget(TargetBase):
    """The ball: knocked by R toward the grasp, caught by R and L (the module docstring)."""

    name = "ball"
    rule = RULE
    controls = (_ALPHA, _Q1D, _Q1D_OFFSET, _PASSIVE, _WHOLE_HAND, _NO_REACH_EDGE)
    specials = {"q1d_offset": _Q1D_OFFSET, "alpha_d": _ALPHA,
                **{k: Control.vary_switch(k) for k in ("passive", "whole_hand", "no_reach_edge")}}
    trial_columns = ("D_cm", "seed", "caught", "q1d_deg", "q1_contact_deg", "alpha_pred_deg",
                     "alpha_meas_deg", "contact_fingers", "reason")
    csv_columns = ("alpha_error_deg", "t_knock_s", "effective_mass_kg")
    referee = RefereeSpec(
        keys=("D_cm", "alpha_d_deg", "q1d_deg", "q1_contact_deg", "speed_contact_rad_s",
              "knock_speed_m_s", "alpha_meas_deg", "alpha_at_contact_deg", "finger_at_contact",
              "alpha_at_finger_deg", "alpha_knock_deg"),
        measured="alpha_meas_deg", predicted="alpha_at_contact_deg", unit="deg",
        measured_knock="alpha_knock_deg",
        case=("D_cm", "alpha_d_deg"), error_text="deg", what="the knock", quantity=r"$U_\alpha$",
        x="alpha_d_deg", x_label=r"$\alpha_d$ [deg]", y_label="[deg]",
        control=("alpha", "alpha_d_deg"), group="D_cm", group_label="$D$ = {:g} cm", band=1.0,
        tolerance=1.0, spread_margin=0.5, at_finger="alpha_at_finger_deg",
        narrow=lambda t: dataclasses.replace(t, plan_width=REFEREE_PLAN_WIDTH))
    strategy = StrategySchema(
        "alpha_d", {"alpha_d_deg": float},
        option=Control("alphas", "--alphas", "-30:20:5", -90.0, 90.0, "deg",
                       help="the alpha_d candidates [deg], a list or start:stop:step.",
                       metavar="DEG"),
        tiebreak="window_deg", tiebreak_text="the widest q1 window (U_alpha +-1 deg)")

    def body(self, p: Params, position, orientation=(0.0, 0.0, 0.0, 1.0),
             velocity=(0.0, 0.0, 0.0)) -> Body:
        return body(p, position, velocity)

    def material(self, p: Params) -> tuple[float, float]:
        """The ball's pair with the hand: (``contact.e``, ``contact.mu``)."""
        return p.contact.e, p.contact.mu

    def trial(self, value: float, seed: int, model: str, vision: str,
              controls: Mapping[str, Any]) -> BallTrial:
        q1d = controls.get("q1d")
        return BallTrial(D=value, alpha_d=math.radians(controls.get("alpha", 0.0)),
                         model=model, q1d_override=None if q1d is None else math.radians(q1d),
                         q1d_offset=math.radians(controls.get("q1d_offset", 0.0)),
                         knock=not controls.get("passive", False), vision=vision, seed=seed,
                         planar=not controls.get("whole_hand", False),
                         reach_edge=not controls.get("no_reach_edge", False))

    def run(self, p: Params, trial: BallTrial, substeps: int | None = None, gui: bool = False,
            frames: bool = False, until_acted: bool = False) -> BallRecord:
        return run_ball(p, trial, substeps=substeps, gui=gui, frames=frames, until_acted=until_acted)

    def from_cell(self, cell: Mapping[str, float], job) -> BallTrial:
        alpha_d = math.radians(cell["alpha_d"]) if "alpha_d" in cell else job.alpha_d
        return BallTrial(D=cell["D_cm"] / 100, alpha_d=alpha_d, model=job.model,
                         q1d_offset=math.radians(cell.get("q1d_offset", 0.0)),
                         knock=not cell.get("passive", 0.0), vision=job.vision, seed=job.seed,
                         planar=not cell.get("whole_hand", 0.0),
                         reach_edge=not cell.get("no_reach_edge", 0.0))

    def check_cell(self, cell: Mapping[str, float]) -> None:
        if cell.get("passive", 0.0) and cell.get("q1d_offset", 0.0):
            raise CatchplanError("--vary passive and q1d_offset: a passive catch has no knock "
                                 "to offset; vary them in separate sweeps")
        if cell.get("passive", 0.0) and cell.get("no_reach_edge", 0.0):
            raise CatchplanError("--vary passive and no_reach_edge: a passive catch has no "
                                 "knock at the reach edge; vary them in separate sweeps")

    def check(self, controls: Mapping[str, Any], values, p: Params, model: str) -> None:
        if controls.get("passive") and (controls.get("q1d") is not None
                                        or controls.get("q1d_offset", 0.0) != 0.0):
            raise CatchplanError("--q1d/--q1d-offset and --passive exclude each other (a "
                                 "passive catch has no knock)")
        if controls.get("no_reach_edge") and (controls.get("passive")
                                              or controls.get("q1d") is not None):
            raise CatchplanError("--no-reach-edge is a control of the planned knock; --passive "
                                 "has no knock and --q1d knocks at one angle everywhere")
        if controls.get("q1d") is None and not controls.get("passive"):
            for D in values:
                ball_model.require_D(D, p, model)

    def summarize(self, records: list[dict]) -> dict:
        return summarize(records)

    def variant(self, controls: Mapping[str, Any], model: str) -> str:
        q1d = controls.get("q1d")
        what = ("passive" if controls.get("passive") else
                (f"q1d={q1d:g} deg" if q1d is not None else model))
        if controls.get("q1d_offset"):
            what += f" {controls['q1d_offset']:+g} deg"
        if controls.get("whole_hand"):
            what += ", whole hand"
        if controls.get("no_reach_edge"):
            what += ", no knock out of reach"
        return what

    def header(self, controls: Mapping[str, Any], model: str) -> str:
        return (f"ball catch, {self.variant(controls, model)}, alpha_d "
                f"{controls.get('alpha', 0.0):g} deg")

    def cell_columns(self, model: str) -> tuple[str, ...]:
        return ("D_cm", "trials", "caught", "rate", "wilson95_low", "wilson95_high",
                "alpha_error_mean_deg", "q1_error_mean_deg")

    def cell_value(self, value: float) -> float:
        return value * 100

    def doc_extras(self, controls: Mapping[str, Any]) -> dict:
        return {"alpha_d_deg": controls.get("alpha", 0.0),
                "q1d_override_deg": controls.get("q1d"),
                "q1d_offset_deg": controls.get("q1d_offset", 0.0),
                "passive": bool(controls.get("passive", False)),
                "whole_hand": bool(controls.get("whole_hand", False)),
                "no_reach_edge": bool(controls.get("no_reach_edge", False))}

    def map_title(self, setup: dict, n: int, varied, fixed) -> str:
        alpha = "" if "alpha_d" in varied else f", alpha_d {setup.get('alpha_d_deg', 0):g} deg"
        pad = float((setup.get("params") or {}).get("hand.pad_width", 0.0))
        hand = f", {pad * 100:g} cm pads" if pad > 0 else ""
        return (f"Ball catch rate, {n} trials, model {setup.get('model', '?')}{alpha}{hand}, "
                f"vision {setup.get('vision', '?')}")

    def frame_name(self, record: BallRecord) -> str:
        return f"ball-D{record.D * 100:g}-seed{record.seed}.png"

    def frame_title(self, record: BallRecord, what: str) -> str:
        return (f"Ball: $D$ = {record.D * 100:g} cm, $\\alpha_d$ = "
                f"{math.degrees(record.alpha_d):g}°, $q_{{1d}}$ = "
                f"{math.degrees(record.q1d):.1f}°, {'caught' if record.caught else 'not caught'} "
                f"(seed {record.seed})")

    def film_labels(self, record: BallRecord) -> dict[str, str]:
        return {"R": "R (knocks)", "L": "L", "M": "M"}

    def tiebreak(self, p: Params, model: str, value: float, candidate: float) -> float:
        return q1_window_deg(p, model, value, candidate)

    def choice_fields(self, p: Params, model: str, value: float, candidate: float) -> dict:
        return {"alpha_d_deg": candidate}

    def check_choice(self, fields: Mapping[str, Any], where: str) -> None:
        """alpha_d_deg within ``--alpha``'s range."""
        try:
            _ALPHA.check(float(fields["alpha_d_deg"]), "alpha_d_deg")
        except CatchplanError as exc:
            raise CatchplanError(f"{where}: {exc}") from None

    def choice_cell(self, fields: Mapping[str, Any]) -> dict[str, float]:
        return {"alpha_d": float(fields["alpha_d_deg"])}

    def choice_controls(self, fields: Mapping[str, Any]) -> dict[str, Any]:
        return {"alpha": float(fields["alpha_d_deg"])}

    def describe_choice(self, fields: Mapping[str, Any]) -> str:
        return f"alpha_d {fields['alpha_d_deg']:g} deg"


