"""One seeded ball-catch trial in the simulator, and its record.

Timeline: the ball is released ``drop.height`` above the contact height (DESIGN.md), at
offset D from the hand centre toward the knocking finger (plus ``drop.scatter`` along X);
the simulation starts when it is :data:`START_HEIGHT` above the palm, moving at the speed
the fall has given it (a free fall in vacuum, so nothing is lost by not simulating the
first metre). Every 1 ms tick both cameras render and are measured; the measurement
reaches the controller ``vision.latency_ms`` later (rounded to ticks), and a fraction
``vision.drop_rate`` of frames never arrives. The controller acts; physics runs one tick.

Judgement (:data:`RULE`), over the window of :data:`WINDOW` seconds that ends
:data:`SETTLE` seconds after the knock (after the moment the fingers start to close, for a
passive catch): the ball is *caught* when it rests in the hand -- its centre stays inside
the grasp region between the two side fingers' bases (|x| < ``finger.base``, |y| < R,
above the palm's top face), it touches the hand in the window, and its mean speed over the
window (net displacement / WINDOW) is below :data:`REST_SPEED`. It may rest on the two
closed fingertips or on the palm inside the closed fingers; the record says which fingers
it touched. A window, not an instant, because a ball resting on fingertips chatters: at a
given sub-step it may be touching nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from catchplan import ball as ball_model
from catchplan.models import BALL_MODELS, DEFAULT_BALL_MODEL
from catchplan.params import GRAVITY, Params

from . import hand as hand_mod
from . import vision
from .controller import BallController, Plan
from .estimator import FreeFallEstimator
from .world import TICK, World

#: Height above the palm [m] at which the simulated part of the fall begins.
START_HEIGHT = 0.50
#: Time after the knock at which a catch is judged [s].
SETTLE = 0.5
#: Largest speed [m/s] of a ball at rest in the hand.
REST_SPEED = 0.05
#: Length of the judging window that ends SETTLE after the knock [s].
WINDOW = 0.1
RULE = (f"in the {WINDOW:g} s up to {SETTLE:g} s after the knock the ball stays between the "
        f"side fingers' bases above the palm, touches the hand, and moves less than "
        f"{REST_SPEED * 100:g} cm/s on average")
#: Interval [s] of filmstrip frames and their span around the knock.
FRAME_STEP = 0.010
FRAME_SPAN = (-0.020, 0.050)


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
    alpha_at_contact: dict = field(default_factory=dict)
    q2_contact: float = math.nan
    speed_contact: float = math.nan
    frames: list = field(default_factory=list, repr=False)

    def to_json(self) -> dict:
        deg = math.degrees
        return {
            "seed": self.seed, "caught": self.caught, "D_cm": self.D * 100,
            "D_meas_cm": rounded(self.D_meas * 100), "alpha_d_deg": deg(self.alpha_d),
            "q1d_deg": rounded(deg(self.q1d)), "q1_contact_deg": rounded(deg(self.q1_contact)),
            "alpha_pred_deg": rounded(deg(self.alpha_pred)), "alpha_meas_deg": rounded(deg(self.alpha_meas)),
            "alpha_error_deg": rounded(deg(self.alpha_meas - self.alpha_pred)),
            "t_knock_s": rounded(self.t_knock), "knock_speed_m_s": rounded(self.knock_speed),
            "effective_mass_kg": rounded(self.effective_mass),
            "contact_fingers": self.contact_fingers, "ball_final_m": self.ball_final,
            "speed_final_m_s": rounded(self.speed_final), "vision_frames": self.vision_frames,
            "vc_fallback_ticks": self.vc_fallback_ticks, "reason": self.reason,
            "D_true_cm": rounded(self.D_true * 100),
            "alpha_at_contact_deg": {k: rounded(deg(v)) for k, v in self.alpha_at_contact.items()},
            "q2_contact_deg": rounded(deg(self.q2_contact)),
            "speed_contact_rad_s": rounded(self.speed_contact),
        }


def rounded(x: float, nd: int = 6):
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

    def capture(self, world: World, tick: int, ideal: vision.Observation,
                **measure) -> vision.Observation | None:
        """Measure this tick's frame (``ideal`` in ideal mode; ``measure`` goes to
        :func:`.vision.measure`), and queue it; returns what was measured."""
        if self.mode == "ideal":
            obs = ideal
        else:
            imgs = [vision.render(world.client, c) for c in self.cams]
            obs = vision.measure(self.cams, imgs, ideal.t, noise_px=self.p.vision.noise_px,
                                 rng=self.rng, **measure)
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


def sim_params(p: Params, world: World | None = None, D: float | None = None,
               alpha_d: float = 0.0, model: str = DEFAULT_BALL_MODEL) -> Params:
    """``p`` with the simulator's fingertip: its radius, and the effective mass felt at the
    tip along the contact normal of the knock at (D, alpha_d), read from the mass matrix
    (two passes: the normal depends on q1d, which depends on the mass)."""
    q = p.replace({"finger.tip_radius": hand_mod.LINK_RADIUS}, source="simulator",
                  note="fingertip sphere of the generated hand")
    if world is None or D is None:
        return q
    m = math.inf
    for _ in range(2):
        q = q.replace({"finger.effective_mass": m}, source="simulator",
                      note="from the simulator's mass matrix along the knock normal")
        inv = ball_model.q1d(alpha_d, D, q, model)
        if not inv.reachable:
            break
        k = ball_model.knock(inv.q1d, D, q, model)
        th = float(k.theta)
        m = world.effective_mass("R", {"R_base": 0.0, "R_root": inv.q1d, "R_tip": math.pi / 2},
                                 [math.sin(th), 0.0, math.cos(th)])
    return q.replace({"finger.effective_mass": m}, source="simulator",
                     note="from the simulator's mass matrix along the knock normal")


def _fingers(contacts) -> list[str]:
    return sorted({name[0] for name, *_ in contacts if name != "palm"})


_PLANS: dict[tuple, Plan] = {}


def _plan(p_sim: Params, trial: BallTrial) -> Plan:
    """The q1d table for this trial, shared by trials that ask for the same one (it depends
    only on the prediction's parameters and the trial's D, alpha_d, model and overrides,
    not on the seed), so a run of N trials at one D solves eq 13 once."""
    key = (tuple(sorted(p_sim.as_dict().items())), trial.D, trial.alpha_d, trial.model,
           trial.q1d_override, trial.q1d_offset)
    plan = _PLANS.get(key)
    if plan is None:
        if len(_PLANS) > 64:
            _PLANS.clear()
        plan = _PLANS[key] = Plan(p_sim, trial.alpha_d, trial.model, trial.D,
                                  q1d_override=trial.q1d_override, q1d_offset=trial.q1d_offset)
    return plan


def run_ball(p: Params, trial: BallTrial, substeps: int = 8, gui: bool = False,
             frames: bool = False, p_sim: Params | None = None) -> BallRecord:
    """Run one ball trial and return its record. ``p`` is the parameter set of the world
    (the target, the hand); ``p_sim`` the one the prediction uses (default: ``p`` with the
    simulator's tip radius and effective mass, :func:`sim_params`)."""
    rng = np.random.default_rng(trial.seed)
    D_true = trial.D + (rng.normal(0.0, p.drop.scatter) if p.drop.scatter > 0 else 0.0)
    with World(p, substeps=substeps, gui=gui) as world:
        if p_sim is None:
            p_sim = sim_params(p, world, trial.D, trial.alpha_d, trial.model)
        plan = _plan(p_sim, trial)
        if trial.knock and plan.lookup(trial.D) is None:
            inv = ball_model.q1d(trial.alpha_d, trial.D, p_sim, trial.model)
            raise ball_model.Unreachable(
                f"alpha_d={math.degrees(trial.alpha_d):g} deg is unreachable at D={trial.D * 100:g} cm "
                f"with the simulator's fingertip (model {trial.model}); reachable: "
                f"{ball_model.describe_ranges(inv.alpha_ranges)}")
        ctrl = BallController(p_sim, plan, knock=trial.knock)
        world.reset_joints(ctrl.ready_posture)
        # the release height: drop.height above the nominal contact height
        nominal = plan.lookup(trial.D)
        z_contact = nominal[1] if nominal else 0.09
        release = z_contact + p.drop.height
        v0 = -math.sqrt(2 * GRAVITY * max(release - START_HEIGHT, 0.0))
        body = world.add_ball((-D_true, 0.0, START_HEIGHT), (0.0, 0.0, v0))
        feed = Feed(p, rng, trial.vision)
        film = vision.film_camera() if frames else None
        est = FreeFallEstimator()
        t_knock = math.nan
        q1_contact = math.nan
        q2_contact = math.nan
        speed_contact = math.nan
        knock_speed = math.nan
        alpha_meas = math.nan
        frame_log: list[tuple[float, np.ndarray]] = []
        filmed: set[int] = set()
        t_end = None
        judge = None
        max_ticks = int(1.5 / TICK)
        for tick in range(max_ticks):
            t = tick * TICK
            pos, _, lin, _ = world.body_state(body)
            if ctrl.phase in ("wait", "ready", "runup"):
                feed.capture(world, tick, vision.Observation(t, pos.copy(), ()))
            for obs in feed.arrived(tick):
                est.add(obs.t, obs.position)
            e = est.estimate()
            q, _ = world.joint_state(["R_root"])
            cmd = ctrl.command(t, float(q[0]), e, TICK)
            # the controller's targets are for the end of this tick (eq 5 looks one tick ahead)
            world.drive(cmd.targets, cmd.velocities, at=t + TICK)
            if film is not None:
                k = frame_due(t, ctrl.runup.t_hit if ctrl.runup is not None else ctrl.close_time)
                if k is not None and k not in filmed:
                    filmed.add(k)
                    frame_log.append((t, vision.render(world.client, film)))
            q_before, qd_before = world.joint_state(["R_root", "R_tip"])
            touches = world.step(watch=body)
            on_r = [tt for tt, name in touches if name.startswith("R_")]
            if math.isnan(t_knock) and on_r and trial.knock:
                # the root angle at the first touching sub-step, from the tick's start
                t_knock = on_r[0]
                q1_contact = float(q_before[0] + qd_before[0] * (t_knock - t))
                q2_contact = float(q_before[1] + qd_before[1] * (t_knock - t))
                speed_contact = float(qd_before[0])
                knock_speed = float(np.linalg.norm(lin))
            if not math.isnan(t_knock) and math.isnan(alpha_meas) and not on_r:
                # the first tick that ends with the ball off R: its velocity after the knock
                _, _, v_after, _ = world.body_state(body)
                alpha_meas = math.atan2(v_after[2], v_after[0])
            if t_end is None:
                if trial.knock and not math.isnan(t_knock):
                    t_end = t_knock + SETTLE
                elif not trial.knock and ctrl.phase == "close":
                    t_end = world.t + SETTLE
            if t_end is not None and world.t >= t_end - WINDOW - 1e-9:
                if judge is None:
                    judge = {"start": pos.copy(), "fingers": set(), "touch": False, "inside": True}
                judge["fingers"].update(name[0] for _, name in touches if name != "palm")
                judge["touch"] |= bool(touches)
                now = world.body_state(body)[0]
                judge["inside"] &= bool(abs(now[0]) < p.finger.base and abs(now[1]) < p.ball.radius
                                        and now[2] > 0.0)
            if t_end is not None and world.t >= t_end - 1e-9:
                break
            if pos[2] < -0.3:
                break
        pos, _, lin, _ = world.body_state(body)
        finished = t_end is not None and world.t >= t_end - 1e-9 and judge is not None
        if finished:
            fingers = sorted(judge["fingers"])
            speed = float(np.linalg.norm(pos - judge["start"])) / WINDOW
            inside, touch = judge["inside"], judge["touch"]
        else:
            fingers, speed = _fingers(world.contacts(body)), float(np.linalg.norm(lin))
            inside, touch = False, False
        caught = finished and inside and touch and speed < REST_SPEED
        knocked = math.isfinite(t_knock) or not trial.knock
        reason = "" if caught else _why(finished, knocked, inside, touch, pos, speed)
        q1d = ctrl.runup.q1d if ctrl.runup is not None else math.nan
        alpha_pred = math.nan
        if math.isfinite(q1d):
            alpha_pred = float(ball_model.knock(q1d, D_true, p_sim, trial.model).alpha)
        # every model's U_alpha at the knock that happened (measured q1, true D): the
        # impact models compared without the timing error
        by_model = {}
        if math.isfinite(q1_contact):
            for name in BALL_MODELS.names():
                by_model[name] = float(ball_model.knock(q1_contact, D_true, p_sim, name,
                                                        speed=speed_contact).alpha)
        rec = BallRecord(
            seed=trial.seed, D=trial.D, D_meas=ctrl.last_D,
            alpha_d=trial.alpha_d, model=trial.model, q1d=q1d, q1_contact=q1_contact,
            alpha_pred=alpha_pred, alpha_meas=alpha_meas, caught=bool(caught), t_knock=t_knock,
            contact_fingers=fingers, ball_final=[round(float(v), 5) for v in pos],
            speed_final=speed, knock_speed=knock_speed,
            effective_mass=p_sim.finger.effective_mass, vision_frames=feed.frames,
            vc_fallback_ticks=ctrl.fallback_ticks, reason=reason, D_true=D_true,
            alpha_at_contact=by_model, q2_contact=q2_contact, speed_contact=speed_contact,
        )
        if frames and frame_log:
            ref = t_knock if math.isfinite(t_knock) else (t_end - SETTLE if t_end else 0.0)
            rec.frames = [(t - ref, img) for t, img in frame_log]
        return rec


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


def _why(finished, knocked, inside, touch, pos, speed) -> str:
    if not knocked:
        return "no knock"
    if pos[2] <= 0.0:
        return "fell past the hand"
    if not finished:
        return "not finished"
    if not inside:
        return "left the hand"
    if not touch:
        return "not touching the hand"
    if speed >= REST_SPEED:
        return f"still moving at {speed:.3f} m/s"
    return "timed out"
