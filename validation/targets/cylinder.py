"""The cylinder in the simulator: its trial, its pieces of the episode loop, its judgement (paper sec. IV).

The cylinder -- ``p.cylinder``'s size, mass, ``cylinder.e`` and ``cylinder.mu``, inertia
from its mass and size -- is released ``drop.height`` above the strike height with its
axis level at angle theta, its centre over the catch centre
(:func:`catchplan.cylinder.strike.catch_centre`, plus ``drop.scatter`` in x and y), not
turning. Every tick both cameras render; vision segments the cylinder by colour,
triangulates its centre with the model silhouette of a cylinder of known size and measures
its axis from the two blobs' second moments (``--vision render``: no true pose reaches the
controller, :mod:`.cylinder_control`). The loop is :func:`.episode.run`.

Judgement (:data:`RULE`): in the :data:`~.judge.WINDOW` seconds up to
:data:`~.judge.SETTLE` seconds after the strikes (after the close, for a plain close), the
cylinder *rests* in the grasp when it touches the middle finger and a side finger (both
sides of the grasp), its centre stays above the palm's top face within the palm's outline,
it moves less than :data:`~.judge.REST_SPEED` on average (from the end of the window's
first tick), and its axis ends within :data:`GRASP_TOLERANCE` of the grasp orientation
(theta = 0). It is *caught* when it rests and then survives the hold test
(:class:`~.judge.HoldTest`): with the hand turned onto its side it stays in that region,
touched by two fingers; ``held_inverted`` continues the test to upside down.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from catchplan import cylinder as cyl_model
from catchplan.cylinder import DEFAULT_CYLINDER_MODEL
from catchplan.cylinder.strike import catch_centre, roles, strike_geometry
from catchplan.errors import CatchplanError
from catchplan.params import GRAVITY, Params

from .. import hand as hand_mod
from .. import judge, vision
from . import cylinder_control, cylinder_vision
from .cylinder_control import (GRASP_TOLERANCE, READY_GUESS, CylinderController, predict,
                               sim_params)
from ..episode import START_HEIGHT, Feed, rounded, run
from ..estimator import FreeFallEstimator
from ..run import mean, rate
from .base import Control, RefereeSpec, StrategySchema, TargetBase
from ..engines import DEFAULT_ENGINE
from ..engines.world import TICK, Body, ContactTally, World

SETTLE, WINDOW, REST_SPEED = judge.SETTLE, judge.WINDOW, judge.REST_SPEED

RULE = (f"in the {WINDOW:g} s up to {SETTLE:g} s after the strikes the cylinder touches the "
        f"middle finger and a side finger, stays above the palm, moves less than "
        f"{REST_SPEED * 100:g} cm/s on average, and lies within {GRASP_TOLERANCE:g} deg of the "
        f"grasp orientation; then, the hand turned onto its side over {judge.HOLD_TURN:g} s, "
        f"it stays there {judge.HOLD_TIME:g} s touched by {judge.HOLD_FINGERS} fingers")
#: The joints whose angles and speeds the controller reads each tick.
JOINTS = ("R_root", "L_root", "M_root", "R_tip", "L_tip", "M_tip")


def _over_palm(world: World):
    """The cylinder's grasp region: above the palm's top face, within its outline."""
    px, py, _ = hand_mod.palm_size(world.spec)
    cy = world.spec.hand.palm_centre_y

    def region(now) -> bool:
        return bool(abs(now[0]) < px / 2 and now[2] > 0.0 and abs(now[1] - cy) < py / 2)
    return region


def judgement(world: World) -> judge.Judgement:
    """The cylinder's rules, in the order their reasons are given."""
    return judge.Judgement(
        (judge.acted("strike"), judge.ABOVE, judge.FINISHED, judge.inside(_over_palm(world)),
         judge.held_by((("M",), ("R", "L"))), judge.AT_REST, judge.aligned(GRASP_TOLERANCE)),
        RULE)


@dataclass(frozen=True)
class CylinderTrial:
    """What one trial is asked to do (the CLI's flags)."""

    theta: float  # [rad]
    model: str = DEFAULT_CYLINDER_MODEL
    strike: bool = True
    offset: float = 0.0  # F2's strike after F1's [s]
    close: bool = True  # with strike=False: close to the grasp (plain close) or stay open
    carry: bool = False  # the strike of eq 15c: P1 != P2, G carried over the catch centre
    #: How far [rad] the open fingers of a plain close lean out while they wait
    #: (:data:`.cylinder_control.OPEN`'s 30 deg unless asked).
    open_lean: float = cylinder_control.OPEN_LEAN
    vision: str = "render"
    seed: int = 0
    engine: str = DEFAULT_ENGINE


@dataclass
class CylinderRecord:
    seed: int
    theta: float
    theta_meas: float
    model: str
    caught: bool
    reason: str
    t_strike: float
    strike_dt: float  # F2's first contact minus F1's [s]
    root_speed: float
    feasible: bool
    omega_pred: dict
    impulse_pred: dict
    omega_at_contact: dict
    omega_from_impulse: dict
    omega_meas: float
    impulse_meas: list
    theta_final: float
    fingers: list
    final_position: list
    speed_final: float
    effective_mass: float
    vision_frames: int
    vc_fallback_ticks: int
    position_error: float = math.nan
    tip_velocity: list = field(default_factory=list)
    contact_elevation: list = field(default_factory=list)  # F1's, F2's [rad]
    fall_speed: float = math.nan
    t_aligned: float = math.nan
    fallback: str = ""  # why the controller closed plainly instead of striking
    rests: bool = False
    held_inverted: bool = False
    root_speeds: list = field(default_factory=list)  # F1's, F2's as planned last [rad/s]
    carry_speed: float = math.nan  # the speed of G along y the strike aimed for [m/s]
    v_y_meas: float = math.nan  # G's velocity along y right after the strikes [m/s]
    #: The catch centre's distance [m] from the cylinder's axis line (horizontal, signed
    #: along y) when the axis first came within the grasp tolerance: what the grasp
    #: closes on.
    axis_offset: float = math.nan
    #: The drop as drawn: G's offset from the catch centre in x and y (``drop.scatter``) and
    #: along the axis (``drop.axial``) [m].
    drop_offset: list = field(default_factory=list)
    #: The axis angle vision measured in the fall, from the first frames (before any
    #: contact) [rad]; ``theta_meas`` is the median of every frame the controller saw, a
    #: plain close's turn on the fingers included.
    theta_fall: float = math.nan
    #: When [s] and why the trial ended (:data:`.episode.HOLD_DECIDED`, ...).
    ended_s: float = math.nan
    ended: str = ""
    frames: list = field(default_factory=list, repr=False)
    #: The filmstrip's event: ("strike", its time [s] from the planned strike), or None.
    frame_event: tuple[str, float] | None = field(default=None, repr=False)

    @property
    def axis_value(self) -> float:
        """theta [rad], the value of the target's axis."""
        return self.theta

    def to_json(self) -> dict:
        deg = math.degrees
        return {
            "seed": self.seed, "caught": self.caught, "rests": self.rests,
            "held_inverted": self.held_inverted, "theta_deg": round(deg(self.theta), 10),
            "theta_meas_deg": rounded(deg(self.theta_meas)), "model": self.model,
            "reason": self.reason, "t_strike_s": rounded(self.t_strike),
            "strike_dt_ms": rounded(self.strike_dt * 1e3), "root_speed_rad_s": rounded(self.root_speed),
            "feasible": self.feasible,
            "omega_pred_rad_s": {k: rounded(v) for k, v in self.omega_pred.items()},
            "impulse_pred_N_s": {k: rounded(v) for k, v in self.impulse_pred.items()},
            "omega_at_contact_rad_s": {k: rounded(v) for k, v in self.omega_at_contact.items()},
            "omega_from_impulse_rad_s": {k: rounded(v) for k, v in self.omega_from_impulse.items()},
            "omega_meas_rad_s": rounded(self.omega_meas),
            "impulse_meas_N_s": [rounded(v) for v in self.impulse_meas],
            "theta_final_deg": rounded(deg(self.theta_final)), "contact_fingers": self.fingers,
            "cylinder_final_m": self.final_position, "speed_final_m_s": rounded(self.speed_final),
            "effective_mass_kg": rounded(self.effective_mass), "vision_frames": self.vision_frames,
            "vc_fallback_ticks": self.vc_fallback_ticks,
            "position_error_mm": rounded(self.position_error * 1e3),
            "tip_velocity_m_s": [[rounded(x, 4) for x in v] for v in self.tip_velocity],
            "contact_elevation_deg": [rounded(deg(x)) for x in self.contact_elevation],
            "fall_speed_m_s": rounded(self.fall_speed),
            "t_aligned_s": rounded(self.t_aligned), "fallback": self.fallback,
            "root_speeds_rad_s": [rounded(v) for v in self.root_speeds],
            "carry_speed_m_s": rounded(self.carry_speed),
            "v_y_meas_m_s": rounded(self.v_y_meas),
            "axis_offset_mm": rounded(self.axis_offset * 1e3),
            "drop_offset_mm": [rounded(v * 1e3) for v in self.drop_offset],
            "theta_fall_deg": rounded(deg(self.theta_fall)),
            "ended_s": rounded(self.ended_s), "ended": self.ended,
        }


#: Two strikes whose first touches are at most this far apart [ms] are "in step": the
#: strikes whose omega the impact models are held to.
IN_STEP_MS = 1.0


def in_step(rec: Mapping[str, Any]) -> bool:
    """Whether a cylinder record (as logged) holds an in-step strike: omega measured after
    both strikes, their first touches within :data:`IN_STEP_MS` of each other."""
    dt = rec.get("strike_dt_ms")
    return rec.get("omega_meas_rad_s") is not None and dt is not None and abs(dt) <= IN_STEP_MS


def contact_elevation(normal, axis) -> float:
    """How far round the cylinder's ``axis`` (world, unit) a contact with inward
    ``normal`` (world, unit) lies above the horizontal through the axis [rad]: 0 where
    the fingers' lines meet it, positive above (the normal into the cylinder tilted
    down). The strike models take it (:meth:`~catchplan.cylinder.CylinderImpactModel.
    strike_with`): with the cylinder falling 4 m/s past the rising tips, 1 deg of it
    changes the normal approach by about 0.1 m/s."""
    n = np.asarray(normal, float)
    a = np.asarray(axis, float)
    radial = n - (n @ a) * a
    return float(math.atan2(-radial[2], math.hypot(radial[0], radial[1])))


def axis_angle(world: World, orn) -> float:
    """The cylinder's axis angle [rad] in the horizontal plane, in (-90, 90] deg."""
    a = world.rotation(orn)[:, 2]
    th = math.atan2(a[1], a[0])
    if th > math.pi / 2:
        th -= math.pi
    elif th <= -math.pi / 2:
        th += math.pi
    return th


def level_quaternion(world: World, theta: float):
    """Orientation that lays the cylinder's local z axis level at angle theta."""
    return world.quaternion_from_euler([0.0, math.pi / 2, theta])


@dataclass
class StrikeLog:
    """The strikes as they happened (None until they do): each striker's first touching
    sub-step, its tip velocity (at the start of that tick), the fall speed then and its
    contact's elevation (:func:`contact_elevation`), theta at the first; the contacts'
    tally while they strike (normal impulses, first normals); omega and the impulses
    right after (the first tick that ends with both strikers off)."""

    first: list = field(default_factory=lambda: [None, None])
    tip_v: list = field(default_factory=lambda: [None, None])
    fall_at: list = field(default_factory=lambda: [None, None])
    elevation: list = field(default_factory=lambda: [None, None])
    theta_at: float | None = None
    tally: ContactTally = field(default_factory=ContactTally)
    omega_meas: float | None = None
    impulse_meas: list | None = None
    v_y_meas: float | None = None  # G's velocity along y (F1's push) then [m/s]

    @property
    def started(self) -> bool:
        return any(x is not None for x in self.first)

    @property
    def both(self) -> bool:
        return all(x is not None for x in self.first)

    @property
    def t_strike(self) -> float | None:
        return min(x for x in self.first if x is not None) if self.started else None

    @property
    def dt(self) -> float:
        """F2's first contact minus F1's [s] (NaN unless both struck)."""
        return self.first[1] - self.first[0] if self.both else math.nan


def _mean(values) -> float:
    got = [x for x in values if x is not None]
    return float(np.mean(got)) if got else math.nan


def _nan(x: float | None) -> float:
    return math.nan if x is None else x


class CylinderEpisode:
    """The cylinder's pieces of :func:`.episode.run` (the protocol :class:`.episode.Episode`)."""

    def __init__(self, p: Params, trial: CylinderTrial, rng: np.random.Generator):
        self.p, self.trial = p, trial
        self.scatter = rng.normal(0.0, p.drop.scatter, 2) if p.drop.scatter > 0 else np.zeros(2)
        # the centre of mass off the catch centre along the axis (drawn after the scatter,
        # and only where asked: a drop without it draws what it always drew)
        self.axial = float(rng.normal(0.0, p.drop.axial)) if p.drop.axial > 0 else 0.0
        self.window = judge.Window(from_tick_end=True)
        self._rest: tuple | None = None
        self.log = StrikeLog()
        self.est = FreeFallEstimator()
        self.roles = roles(trial.theta)
        self.strikers = {f"{self.roles.f1}_link2": 0, f"{self.roles.f2}_link2": 1}
        self.pos_err: list[float] = []
        self.t_aligned: float | None = None
        self.axis_offset: float | None = None

    def setup(self, world: World) -> int:
        p, trial = self.p, self.trial
        self.p_sim = sim_params(p, trial.theta)
        g = strike_geometry(trial.theta, self.p_sim)
        if not g.reachable:
            # released as for a strike at the fingertips' top height
            g = strike_geometry(0.0, self.p_sim)
        self.ctrl = CylinderController(self.p_sim, trial.model, strike=trial.strike,
                                       offset=trial.offset, close=trial.close,
                                       carry=trial.carry, open_lean=trial.open_lean)
        start = self.ctrl.ready_posture(READY_GUESS) if trial.strike else self.ctrl.open_posture()
        world.reset_joints(start)
        world.drive(start)
        centre = (catch_centre(self.p_sim, trial.theta) + self.scatter
                  + self.axial * np.array([math.cos(trial.theta), math.sin(trial.theta)]))
        release = g.z_hit + p.drop.height
        v0 = -math.sqrt(2 * GRAVITY * max(release - START_HEIGHT, 0.0))
        self.body = world.add_body(body(p, (centre[0], centre[1], START_HEIGHT),
                                        level_quaternion(world, trial.theta), (0.0, 0.0, v0)))
        return self.body

    def watching(self) -> bool:
        return self.ctrl.phase in ("wait", "runup")

    def capture(self, feed: Feed, world: World, tick: int, t: float, state) -> None:
        pos, orn = state[0], state[1]
        th_true = axis_angle(world, orn)
        ideal = vision.Observation(t, pos.copy(), (),
                                   np.array([math.cos(th_true), math.sin(th_true), 0.0]))
        c = self.p.cylinder
        obs = feed.capture(world, tick, ideal, locate=cylinder_vision.locator(c.radius, c.length),
                           axis_hint=self.ctrl.axis)
        if obs is not None:
            self.pos_err.append(float(np.linalg.norm(obs.position - pos)))

    def observe(self, obs: vision.Observation) -> None:
        self.est.add(obs.t, obs.position)
        self.ctrl.add_axis(obs.axis)

    def command(self, world: World, t: float):
        qs, qds = world.joint_state(list(JOINTS))
        return self.ctrl.command(t, dict(zip(JOINTS, map(float, qs))), self.est.estimate(), TICK,
                                 dict(zip(JOINTS, map(float, qds))))

    def film_reference(self) -> float | None:
        return self.ctrl.t_hit

    def film_note(self, world: World, state) -> str:
        """A filmstrip frame's note: the cylinder's axis angle theta in the horizontal plane."""
        return f"θ = {math.degrees(axis_angle(world, state[1])):.0f}°"

    def before_step(self, world: World) -> ContactTally | None:
        lg, rl = self.log, self.roles
        self._tips = {f: world.tip_velocity(f) for f in (rl.f1, rl.f2)} if not lg.both else None
        striking = lg.started and lg.omega_meas is None
        return lg.tally if striking or not lg.both else None

    def after_step(self, world: World, t: float, touches, state) -> None:
        self.first_touches(world, touches, state)
        lg = self.log
        if lg.both and lg.omega_meas is None:
            if not any(name in self.strikers for _, name in touches):
                # the first tick that ends with both strikers off: omega after the strikes
                _, _, v, w = world.body_state(self.body)
                lg.omega_meas = -float(w[2]) * self.roles.sign
                lg.v_y_meas = float(v[1])
                lg.impulse_meas = [lg.tally.impulses.get(f"{self.roles.f1}_link2", 0.0),
                                   lg.tally.impulses.get(f"{self.roles.f2}_link2", 0.0)]
        end = self.window.end
        if end is not None and self.t_aligned is None:
            # when the axis first comes within the grasp tolerance, from the strikes
            st = world.body_state(self.body)
            th_now = axis_angle(world, st[1])
            if abs(math.degrees(th_now)) <= GRASP_TOLERANCE:
                self.t_aligned = world.t - (end - SETTLE)
                self.axis_offset = self._axis_offset(world, st)

    def _axis_offset(self, world: World, state) -> float:
        """The catch centre's signed distance [m] from the axis line, horizontal: along the
        normal to the axis that points to +y (0 where the grasp closes on the axis)."""
        ax = world.rotation(state[1])[:, 2]
        n = np.array([-ax[1], ax[0]])
        n = n / (np.linalg.norm(n) or 1.0)
        n = n if n[1] >= 0 else -n
        off = catch_centre(self.p_sim, self.trial.theta) - np.asarray(state[0][:2], float)
        return float(off @ n)

    def first_touches(self, world: World, touches, state) -> None:
        lg, rl = self.log, self.roles
        for tt, name in touches:
            i = self.strikers.get(name)
            if i is not None and lg.first[i] is None:
                assert self._tips is not None  # noted before every step until both struck
                lg.first[i] = tt
                lg.tip_v[i] = self._tips[(rl.f1, rl.f2)[i]]  # at the start of the tick
                lg.fall_at[i] = float(-state[2][2])
                lg.elevation[i] = contact_elevation(lg.tally.normals[name],
                                                    world.rotation(state[1])[:, 2])
                if lg.theta_at is None:
                    lg.theta_at = axis_angle(world, state[1])

    def window_end(self, world: World) -> float | None:
        t_strike = self.log.t_strike
        if self.ctrl.strike and t_strike is not None:
            return t_strike + SETTLE
        if not self.ctrl.strike and self.ctrl.phase in ("grasp", "open"):
            return world.t + SETTLE
        return None

    def judge_rest(self, world: World, body: int) -> bool:
        pos, orn, lin, _ = world.body_state(body)
        w = self.window
        finished = w.is_over(world.t) and bool(w.samples)
        ev = judge.Evidence(w, finished, pos, w.speed if finished else float(np.linalg.norm(lin)),
                            acted=not (self.ctrl.strike and not self.log.started),
                            theta_final=axis_angle(world, orn))
        self._rest = (judgement(world)(ev), w.fingers if finished else [], pos, ev)
        return self._rest[0].caught

    def acted(self) -> bool:
        return self.log.omega_meas is not None

    def grasp_region(self, world: World):
        return _over_palm(world)

    def record(self, world: World, body: int, feed: Feed, shots, hold) -> CylinderRecord:
        if self._rest is None:
            self.judge_rest(world, body)
        assert self._rest is not None
        verdict, fingers, pos, ev = self._rest
        rec = self._record(verdict.caught, verdict.reason, fingers, pos, ev, feed)
        judge.apply_hold(rec, verdict.caught, hold)
        if self.ctrl.fallback and not rec.caught:
            rec.reason = f"plain close ({self.ctrl.fallback}): {rec.reason}"
        if shots:
            plan = self.ctrl.t_hit
            rec.frames = [(t - plan, img, note) for t, img, note in shots]
            rec.frame_event = (("strike", rec.t_strike - plan) if math.isfinite(rec.t_strike)
                               else None)
        return rec

    def _strikes(self) -> StrikeLog:
        """The strike log, or an empty one where no strike was made (the fingers' first
        touches are then the cylinder landing on them)."""
        return self.log if self.ctrl.strike else StrikeLog()

    def _record(self, caught, reason, fingers, pos, ev, feed) -> CylinderRecord:
        trial, ctrl, lg = self.trial, self.ctrl, self._strikes()
        plan = ctrl.plan
        at_contact, from_impulse = self._every_model(lg)
        return CylinderRecord(
            seed=trial.seed, theta=trial.theta, theta_meas=ctrl.theta,
            theta_fall=ctrl.theta_fall, model=trial.model,
            caught=caught, reason=reason, t_strike=_nan(lg.t_strike), strike_dt=lg.dt,
            root_speed=plan.root_speed if plan else math.nan,
            feasible=bool(plan.feasible) if plan else False,
            omega_pred=dict(plan.omega_pred) if plan and trial.strike else {},
            impulse_pred=dict(plan.impulse_pred) if plan and trial.strike else {},
            omega_at_contact=at_contact, omega_from_impulse=from_impulse,
            omega_meas=_nan(lg.omega_meas), impulse_meas=lg.impulse_meas or [math.nan] * 2,
            theta_final=ev.theta_final,
            fingers=fingers, final_position=[round(float(v), 5) for v in pos],
            speed_final=ev.speed, effective_mass=self.p_sim.finger.effective_mass,
            vision_frames=feed.frames, vc_fallback_ticks=ctrl.fallback_ticks,
            position_error=float(np.mean(self.pos_err)) if self.pos_err else math.nan,
            tip_velocity=[list(map(float, v)) for v in lg.tip_v if v is not None],
            contact_elevation=[x for x in lg.elevation if x is not None],
            fall_speed=self._fall_speed(),
            t_aligned=_nan(self.t_aligned), fallback=ctrl.fallback,
            root_speeds=list(ctrl.root_speeds) if ctrl.root_speeds and trial.strike else [],
            carry_speed=ctrl.carry_speed, v_y_meas=_nan(lg.v_y_meas),
            axis_offset=_nan(self.axis_offset),
            drop_offset=[float(self.scatter[0]), float(self.scatter[1]), self.axial])

    def _fall_speed(self) -> float:
        """The fall speed at the fingers' first touches (the strikers', or where no strike
        was made, the fingers the cylinder landed on)."""
        return _mean(self.log.fall_at)

    def _every_model(self, lg: StrikeLog) -> tuple[dict, dict]:
        """Every model's omega for the strike that happened (the measured tip velocities,
        theta, fall speed, contact elevations and stagger), and for the measured normal impulses
        where the model's omega follows from the impulse alone."""
        th = lg.theta_at
        if lg.tip_v[0] is None or lg.tip_v[1] is None or th is None \
                or abs(th) >= math.pi / 2 - 1e-6:
            return {}, {}
        at_contact, _ = predict(abs(th), self.p_sim, lg.tip_v[0], lg.tip_v[1], _mean(lg.fall_at),
                                lg.elevation, lg.dt)
        from_impulse = {}
        if lg.impulse_meas is not None:
            P = 0.5 * (lg.impulse_meas[0] + lg.impulse_meas[1])
            for name, m in cyl_model.CYLINDER_MODELS.items():
                w = m.omega_from_impulse(abs(th), self.p_sim, P)
                if w is not None:
                    from_impulse[name] = w
        return at_contact, from_impulse


def run_cylinder(p: Params, trial: CylinderTrial, substeps: int | None = None, gui: bool = False,
                 frames: bool = False, until_acted: bool = False) -> CylinderRecord:
    """Run one cylinder trial and return its record (``until_acted``: only until the
    strikes' omega is measured, :func:`.episode.run`)."""
    rng = np.random.default_rng(trial.seed)
    return run(p, CylinderEpisode(p, trial, rng), rng, trial.vision, substeps=substeps,
               gui=gui, frames=frames, engine=trial.engine, until_acted=until_acted)


def body(p: Params, position, orientation=(0.0, 0.0, 0.0, 1.0),
         velocity=(0.0, 0.0, 0.0)) -> Body:
    """The cylinder of ``p.cylinder`` as an engine builds it (:class:`.engines.world.Body`):
    its axis the local z, ``orientation`` a quaternion (x, y, z, w), the pair's
    ``cylinder.e``, ``cylinder.mu`` and ``cylinder.duration``."""
    c = p.cylinder
    return Body("cylinder", (c.radius, c.length), c.mass, (c.inertia, c.inertia, c.axial_inertia),
                c.e, c.mu, tuple(position), tuple(orientation), tuple(velocity), c.duration)


def reachable(p: Params, theta: float) -> bool:
    """Whether F1 and F2 can strike a cylinder at axis angle ``theta`` [rad] in the
    simulated hand (within their root range, with its centre above the palm)."""
    return strike_geometry(theta, sim_params(p)).reachable


# --- the cylinder as a target -----------------------------------------------------------------


def summarize(records: list[dict]) -> dict:
    """The rate; the mean measured omega after the strikes and, per model, the mean of
    (measured - predicted) omega -- against the plan and against the strike that happened
    (the measured tip velocities and theta) -- over JSON trial records (as
    ``CylinderRecord.to_json`` writes them)."""
    meas = [r["omega_meas_rad_s"] for r in records if r.get("omega_meas_rad_s") is not None]
    out = {**rate(records),
           "omega_meas_mean_rad_s": float(np.mean(meas)) if meas else math.nan,
           "strike_dt_mean_ms": mean([r.get("strike_dt_ms") for r in records]),
           "theta_final_mean_deg": mean([r.get("theta_final_deg") for r in records]),
           "t_aligned_mean_s": mean([r.get("t_aligned_s") for r in records])}
    for key, tag in (("omega_pred_rad_s", "plan"), ("omega_at_contact_rad_s", "contact")):
        names = sorted({k for r in records for k in (r.get(key) or {})})
        for name in names:
            err = [r["omega_meas_rad_s"] - r[key][name] for r in records
                   if r.get("omega_meas_rad_s") is not None and (r.get(key) or {}).get(name) is not None]
            out[f"omega_error_{tag}_{name}_rad_s"] = float(np.mean(err)) if err else math.nan
    return out


def strike_action(p: Params, model: str, theta_deg: float, plain: bool) -> dict:
    """A strategy's choice at ``theta_deg``: its action, and for a strike its planned root
    speed (at the nominal fall speed ``drop.speed``, as the controller plans it from the
    simulator's hand) and F2's delay (0: both strike together)."""
    if plain:
        return {"action": "plain", "root_speed_rad_s": math.nan, "strike_offset_ms": 0.0}
    from .cylinder_control import plan_strike, sim_params

    th = math.radians(theta_deg)
    plan = plan_strike(th, sim_params(p, th), p.drop.speed, model)
    return {"action": "strike", "root_speed_rad_s": float(plan.root_speed),
            "strike_offset_ms": 0.0}


#: A strategy's actions for the cylinder.
ACTIONS = ("strike", "plain")

_PLAIN = Control("plain", "--plain", False,
                 help="no strikes; the open fingers close to the grasp when the cylinder "
                      "arrives (a control).")
_OPEN_HAND = Control("open_hand", "--open-hand", False,
                     help="no strikes and no close; the hand stays open (a control for the "
                          "judgement).")
_CARRY = Control("carry", "--carry", False,
                 help="strike with P1 != P2 (eq 15c): the same turn, and G carried over the "
                      "catch centre by the grasp.")
_OFFSET = Control("strike_offset_ms", "--strike-offset-ms", 0.0, -50.0, 50.0, "ms",
                  help="F2 strikes this long after F1 (a control).", metavar="MS")
_LEAN = Control("open_lean_deg", "--open-lean", 30.0, 0.0, 90.0, "deg",
                help="open fingers' lean: how far the fingers of a plain close (and of a "
                     "strike called off) lean out while they wait, 30 unless given; 60 and "
                     "75 catch more at 60-70 deg and lose at 50 deg (docs/results.md).",
                metavar="DEG", option_default=None)
#: A strategy's planned root speed of a strike [rad/s]: above 0, and no finger turns a
#: thousand radians a second (the preset's tops at 31.4).
_ROOT_SPEED = Control("root_speed_rad_s", "root_speed_rad_s", 0.0, 0.0, 1000.0, "rad/s",
                      low_open=True)


def _lean(controls: Mapping[str, Any]) -> float:
    """The open fingers' lean [rad] a trial's controls or cell ask for (``open_lean_deg``;
    the controller's own unless given, so that a trial without it is the one it was)."""
    deg = controls.get("open_lean_deg")
    return cylinder_control.OPEN_LEAN if deg is None else math.radians(deg)


class CylinderTarget(TargetBase):
    """The cylinder: struck by F1 and F2 into the grasp, caught by all three fingers (the
    module docstring)."""

    name = "cylinder"
    rule = RULE
    controls = (_PLAIN, _OPEN_HAND, _CARRY, _OFFSET, _LEAN)
    specials = {"strike_offset_ms": _OFFSET, "open_lean_deg": _LEAN,
                **{k: Control.vary_switch(k) for k in ("carry", "plain", "open_hand")}}
    trial_columns = ("theta_deg", "seed", "caught", "theta_fall_deg", "root_speed_rad_s",
                     "strike_dt_ms", "omega_meas_rad_s", "omega_plan_rad_s", "theta_final_deg",
                     "t_aligned_s", "contact_fingers", "reason")
    csv_columns = ("t_strike_s", "effective_mass_kg")
    referee = RefereeSpec(
        keys=("theta_deg", "strike_dt_ms", "root_speed_rad_s", "contact_elevation_deg",
              "omega_meas_rad_s", "omega_at_contact_rad_s"),
        measured="omega_meas_rad_s", predicted="omega_at_contact_rad_s", unit="%",
        case=("theta_deg",), error_text="% of the measured omega", what="the strikes",
        quantity=r"$\omega$", x="theta_deg", x_label=r"$\theta$ [deg]",
        y_label=r"[% of the measured $\omega$]",
        relative=True, columns=("strike_dt_ms",), tolerance=10.0,
        spread_margin=5.0)
    strategy = StrategySchema(
        "plain", {"action": str, "root_speed_rad_s": float, "strike_offset_ms": float},
        option=Control("open_leans", "--open-leans", "", 0.0, 90.0, "deg",
                       help="plain closes from these leans of the open fingers [deg], a "
                            "list or start:stop:step, as candidates beside the strike and "
                            "the plain close from 30 deg (--open-lean).",
                       metavar="DEG", option_default=None),
        candidates=(0.0, 1.0), tiebreak="strike",
        tiebreak_text="the strike, then the plain close from the least lean",
        shown=("action", "root_speed_rad_s"), extras={"open_lean_deg": _LEAN}, grid=False)

    def body(self, p: Params, position, orientation=(0.0, 0.0, 0.0, 1.0),
             velocity=(0.0, 0.0, 0.0)) -> Body:
        return body(p, position, orientation, velocity)

    def material(self, p: Params) -> tuple[float, float]:
        """The cylinder's pair with the hand: (``cylinder.e``, ``cylinder.mu``)."""
        return p.cylinder.e, p.cylinder.mu

    def trial(self, value: float, seed: int, model: str, vision: str,
              controls: Mapping[str, Any]) -> CylinderTrial:
        plain, open_hand = controls.get("plain", False), controls.get("open_hand", False)
        return CylinderTrial(theta=value, model=model, strike=not (plain or open_hand),
                             close=not open_hand, carry=bool(controls.get("carry", False)),
                             offset=controls.get("strike_offset_ms", 0.0) * 1e-3,
                             open_lean=_lean(controls), vision=vision, seed=seed)

    def run(self, p: Params, trial: CylinderTrial, substeps: int | None = None, gui: bool = False,
            frames: bool = False, until_acted: bool = False) -> CylinderRecord:
        return run_cylinder(p, trial, substeps=substeps, gui=gui, frames=frames, until_acted=until_acted)

    def from_cell(self, cell: Mapping[str, float], job) -> CylinderTrial:
        plain, open_hand = bool(cell.get("plain", 0.0)), bool(cell.get("open_hand", 0.0))
        return CylinderTrial(theta=math.radians(cell["theta_deg"]), model=job.model,
                             strike=not (plain or open_hand), close=not open_hand,
                             carry=bool(cell.get("carry", 0.0)),
                             offset=cell.get("strike_offset_ms", 0.0) * 1e-3,
                             open_lean=_lean(cell), vision=job.vision, seed=job.seed)

    def check_cell(self, cell: Mapping[str, float]) -> None:
        plain, open_hand = cell.get("plain", 0.0), cell.get("open_hand", 0.0)
        if plain and open_hand:
            raise CatchplanError("--vary plain and open_hand: a cell cannot close plainly and "
                                 "stay open; vary them in separate sweeps")
        if (plain or open_hand) and cell.get("strike_offset_ms", 0.0):
            raise CatchplanError("--vary strike_offset_ms with plain or open_hand: those have "
                                 "no strikes to offset; vary them in separate sweeps")
        if (plain or open_hand) and cell.get("carry", 0.0):
            raise CatchplanError("--vary carry with plain or open_hand: those have no strikes "
                                 "to carry with; vary them in separate sweeps")

    def check(self, controls: Mapping[str, Any], values, p: Params, model: str) -> None:
        plain, open_hand = controls.get("plain", False), controls.get("open_hand", False)
        if (plain or open_hand) and controls.get("strike_offset_ms", 0.0):
            raise CatchplanError("--plain/--open-hand and --strike-offset-ms exclude each other "
                                 "(they have no strikes)")
        if plain and open_hand:
            raise CatchplanError("--plain and --open-hand exclude each other (close, or stay "
                                 "open)")
        if (plain or open_hand) and controls.get("carry", False):
            raise CatchplanError("--plain/--open-hand and --carry exclude each other (they "
                                 "have no strikes)")

    def summarize(self, records: list[dict]) -> dict:
        return summarize(records)

    def variant(self, controls: Mapping[str, Any], model: str) -> str:
        what = ("plain close" if controls.get("plain") else
                ("open hand" if controls.get("open_hand") else f"strike ({model})"))
        if controls.get("carry"):
            what += ", carrying G (eq 15c)"
        if controls.get("strike_offset_ms"):
            what += f", F2 {controls['strike_offset_ms']:+g} ms"
        lean = controls.get("open_lean_deg")
        if lean is not None and lean != _LEAN.default:
            what += f", fingers open {lean:g} deg"
        return what

    def header(self, controls: Mapping[str, Any], model: str) -> str:
        return f"cylinder catch, {self.variant(controls, model)}"

    def cell_columns(self, model: str) -> tuple[str, ...]:
        return ("theta_deg", "trials", "caught", "rate", "wilson95_low", "wilson95_high",
                "omega_meas_mean_rad_s", f"omega_error_contact_{model}_rad_s",
                "strike_dt_mean_ms", "t_aligned_mean_s")

    def cell_value(self, value: float) -> float:
        return round(math.degrees(value), 9)

    def text_row(self, record: dict) -> dict:
        """A record with the planning model's predicted omega as a column."""
        return {**record, "omega_plan_rad_s": (record["omega_pred_rad_s"] or {}).get(record["model"])}

    def doc_extras(self, controls: Mapping[str, Any]) -> dict:
        out = {"plain": bool(controls.get("plain", False)),
               "open_hand": bool(controls.get("open_hand", False)),
               "strike_offset_ms": controls.get("strike_offset_ms", 0.0)}
        lean = controls.get("open_lean_deg")
        if lean is not None and lean != _LEAN.default:
            out["open_lean_deg"] = lean
        return {**out, "carry": True} if controls.get("carry") else out

    def map_title(self, setup: dict, n: int, varied, fixed) -> str:
        """Names the action where every cell shares it (a plain close, the open hand);
        otherwise the strikes' planning model."""
        model = setup.get("model", "?")
        shared = {k: fixed[k] for k in ("plain", "open_hand", "open_lean_deg") if k in fixed}
        what = (self.variant(shared, model) if shared.get("plain") or shared.get("open_hand")
                else f"strike planned by {model}")
        return f"Cylinder catch rate, {n} trials, {what}, vision {setup.get('vision', '?')}"

    def frame_name(self, record: CylinderRecord) -> str:
        return f"cylinder-theta{math.degrees(record.theta):g}-seed{record.seed}.png"

    def frame_title(self, record: CylinderRecord, what: str) -> str:
        return (f"Cylinder: $\\theta$ = {math.degrees(record.theta):g}°, {what}, "
                f"{'caught' if record.caught else 'not caught'} (seed {record.seed})")

    def film_labels(self, record: CylinderRecord) -> dict[str, str]:
        r = roles(record.theta)
        return {f: f"{f} = F{i}" for i, f in enumerate((r.f1, r.f2, r.f3), 1)}

    def tiebreak(self, p: Params, model: str, value: float, candidate: float) -> float:
        """The strike wins a tie: no evidence against the active strategy."""
        return 0.0 if candidate else 1.0

    def choice_fields(self, p: Params, model: str, value: float, candidate: float) -> dict:
        return strike_action(p, model, value, bool(candidate))

    def design_candidates(self, option) -> list[dict[str, float]]:
        """The strike, the plain close (from 30 deg), and a plain close from each lean of
        ``option`` [deg] other than 30."""
        leans = [float(v) for v in option or () if float(v) != _LEAN.default]
        return [{"plain": 0.0}, {"plain": 1.0},
                *({"plain": 1.0, "open_lean_deg": v} for v in dict.fromkeys(leans))]

    def check_choice(self, fields: Mapping[str, Any], where: str) -> None:
        """The action one of :data:`ACTIONS`; F2's delay within ``--strike-offset-ms``'s
        range; a strike's planned root speed a speed (a plain close's NaN)."""
        if fields["action"] not in ACTIONS:
            raise CatchplanError(f"{where}: action {fields['action']!r} is not one of "
                                 f"{', '.join(ACTIONS)}")
        try:
            _OFFSET.check(float(fields["strike_offset_ms"]), "strike_offset_ms")
            speed = float(fields["root_speed_rad_s"])
            if fields["action"] == "strike":
                _ROOT_SPEED.check(speed, "root_speed_rad_s")
            elif not math.isnan(speed):
                raise CatchplanError(f"root_speed_rad_s={speed:g}: a plain close plans no "
                                     f"strike (nan)")
        except CatchplanError as exc:
            raise CatchplanError(f"{where}: {exc}") from None

    def choice_cell(self, fields: Mapping[str, Any]) -> dict[str, float]:
        return {"plain": 1.0 if fields["action"] == "plain" else 0.0}

    def choice_controls(self, fields: Mapping[str, Any]) -> dict[str, Any]:
        if fields["action"] == "plain":
            return {"plain": True}
        return {"plain": False, "strike_offset_ms": float(fields["strike_offset_ms"])}

    def describe_choice(self, fields: Mapping[str, Any]) -> str:
        if fields["action"] == "plain":
            return "plain close"
        root = float(fields["root_speed_rad_s"])
        speed = f", root {root:.1f} rad/s planned" if math.isfinite(root) else ""
        offset = float(fields["strike_offset_ms"])
        late = f", F2 {offset:+g} ms" if offset else ""
        return f"strike{speed}{late}"

    def candidate_label(self, candidate: float) -> str:
        return "plain" if candidate else "strike"


