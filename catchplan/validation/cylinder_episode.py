"""One seeded falling-cylinder trial in the simulator, and its record (paper sec. IV).

Timeline as for the ball (:mod:`.episode`): the cylinder -- ``p.cylinder``'s size, mass,
``cylinder.e`` and ``cylinder.mu``, inertia from its mass and size -- is released
``drop.height`` above the strike height with its axis level at angle theta, its centre
over the catch centre (:func:`.cylinder_control.catch_centre`, plus ``drop.scatter`` in x
and y), not turning; the simulated fall begins :data:`START_HEIGHT` above the palm. Every
1 ms tick both cameras render; vision segments the cylinder by colour, triangulates its
centre with the model silhouette of a cylinder of known size and measures its axis from
the two blobs' second moments (``--vision render``: no true pose reaches the controller).

Judgement (:data:`RULE`): in the :data:`WINDOW` seconds up to :data:`SETTLE` seconds after
the strikes (after the close, for a plain close), the cylinder is held by the fingers --
it touches the middle finger and a side finger (both sides of the grasp), its centre
stays above the palm's top face within the palm's outline, it moves less than
:data:`REST_SPEED` on average, and its axis ends within :data:`GRASP_TOLERANCE` of the
grasp orientation (theta = 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from catchplan.cylinder import DEFAULT_CYLINDER_MODEL
from catchplan.params import GRAVITY, Params

from . import hand as hand_mod
from . import vision
from .cylinder_control import (GRASP_TOLERANCE, READY_GUESS, CylinderController, catch_centre, predict, roles,
                               sim_params, strike_geometry)
from .episode import REST_SPEED, SETTLE, START_HEIGHT, WINDOW, Feed, frame_due, rounded
from .estimator import FreeFallEstimator
from .world import TICK, World

RULE = (f"in the {WINDOW:g} s up to {SETTLE:g} s after the strikes the cylinder touches the "
        f"middle finger and a side finger, stays above the palm, moves less than "
        f"{REST_SPEED * 100:g} cm/s on average, and lies within {GRASP_TOLERANCE:g} deg of the "
        f"grasp orientation")


@dataclass(frozen=True)
class CylinderTrial:
    """What one trial is asked to do (the CLI's flags)."""

    theta: float  # [rad]
    model: str = DEFAULT_CYLINDER_MODEL
    strike: bool = True
    offset: float = 0.0  # F2's strike after F1's [s]
    close: bool = True  # with strike=False: close to the grasp (plain close) or stay open
    vision: str = "render"
    seed: int = 0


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
    fall_speed: float = math.nan
    t_aligned: float = math.nan
    fallback: str = ""  # why the controller closed plainly instead of striking
    frames: list = field(default_factory=list, repr=False)

    def to_json(self) -> dict:
        deg = math.degrees
        return {
            "seed": self.seed, "caught": self.caught, "theta_deg": deg(self.theta),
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
            "fall_speed_m_s": rounded(self.fall_speed),
            "t_aligned_s": rounded(self.t_aligned), "fallback": self.fallback,
        }


def axis_angle(world: World, orn) -> float:
    """The cylinder's axis angle [rad] in the horizontal plane, in (-90, 90] deg."""
    R = np.array(world.pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
    a = R[:, 2]
    th = math.atan2(a[1], a[0])
    if th > math.pi / 2:
        th -= math.pi
    elif th <= -math.pi / 2:
        th += math.pi
    return th


def level_quaternion(world: World, theta: float):
    """Orientation that lays the cylinder's local z axis level at angle theta."""
    return world.pb.getQuaternionFromEuler([0.0, math.pi / 2, theta])


def run_cylinder(p: Params, trial: CylinderTrial, substeps: int = 8, gui: bool = False,
                 frames: bool = False) -> CylinderRecord:
    """Run one cylinder trial and return its record."""
    rng = np.random.default_rng(trial.seed)
    c = p.cylinder
    scatter = rng.normal(0.0, p.drop.scatter, 2) if p.drop.scatter > 0 else np.zeros(2)
    with World(p, substeps=substeps, gui=gui) as world:
        p_sim = sim_params(p, world, trial.theta)
        g = strike_geometry(trial.theta, p_sim)
        if not g.reachable:
            # released as for a strike at the fingertips' top height
            g = strike_geometry(0.0, p_sim)
        ctrl = CylinderController(p_sim, trial.model, strike=trial.strike, offset=trial.offset,
                                  close=trial.close)
        start = ctrl.ready_posture(READY_GUESS) if trial.strike else ctrl.open_posture()
        world.reset_joints(start)
        world.drive(start)
        centre = catch_centre(p_sim, trial.theta) + scatter
        release = g.z_hit + p.drop.height
        v0 = -math.sqrt(2 * GRAVITY * max(release - START_HEIGHT, 0.0))
        body = world.add_cylinder((centre[0], centre[1], START_HEIGHT),
                                  level_quaternion(world, trial.theta), (0.0, 0.0, v0))
        feed = Feed(p, rng, trial.vision)
        film = vision.film_camera() if frames else None
        est = FreeFallEstimator()
        rl = roles(trial.theta)
        strikers = {f"{rl.f1}_link2": 0, f"{rl.f2}_link2": 1}
        first = [math.nan, math.nan]
        tip_v = [None, None]
        fall_at = [math.nan, math.nan]
        theta_at = math.nan
        impulses: dict[str, float] = {}
        omega_meas = math.nan
        t_aligned = math.nan
        imp_meas = [math.nan, math.nan]
        pos_err = []
        frame_log = []
        filmed: set[int] = set()
        t_end = None
        judge = None
        joints = ["R_root", "L_root", "M_root", "R_tip", "L_tip", "M_tip"]
        for tick in range(int(1.5 / TICK)):
            t = tick * TICK
            pos, orn, lin, ang = world.body_state(body)
            if ctrl.phase in ("wait", "runup"):
                th_true = axis_angle(world, orn)
                ideal = vision.Observation(t, pos.copy(), (),
                                           np.array([math.cos(th_true), math.sin(th_true), 0.0]))
                obs = feed.capture(world, tick, ideal, cylinder=(c.radius, c.length),
                                   axis_hint=ctrl.axis)
                if obs is not None:
                    pos_err.append(float(np.linalg.norm(obs.position - pos)))
            for obs in feed.arrived(tick):
                est.add(obs.t, obs.position)
                ctrl.add_axis(obs.axis)
            qs, qds = world.joint_state(joints)
            cmd = ctrl.command(t, dict(zip(joints, map(float, qs))), est.estimate(), TICK,
                               dict(zip(joints, map(float, qds))))
            world.drive(cmd.targets, cmd.velocities, at=t + TICK)
            if film is not None:
                k = frame_due(t, ctrl.t_hit)
                if k is not None and k not in filmed:
                    filmed.add(k)
                    frame_log.append((t, vision.render(world.client, film)))
            before = {f: world.tip_velocity(f) for f in (rl.f1, rl.f2)} if any(map(math.isnan, first)) else None
            striking = not all(map(math.isnan, first)) and math.isnan(omega_meas)
            touches = world.step(watch=body, impulses=impulses if striking or any(
                math.isnan(x) for x in first) else None)
            for tt, name in touches:
                i = strikers.get(name)
                if i is not None and math.isnan(first[i]):
                    first[i] = tt
                    finger = (rl.f1, rl.f2)[i]
                    tip_v[i] = before[finger]  # at the start of the tick of the contact
                    fall_at[i] = float(-lin[2])
                    if math.isnan(theta_at):
                        theta_at = axis_angle(world, orn)
            if not any(map(math.isnan, first)) and math.isnan(omega_meas):
                if not any(name in strikers for _, name in touches):
                    # the first tick that ends with both strikers off: omega after the strikes
                    _, _, _, w = world.body_state(body)
                    omega_meas = -float(w[2]) * rl.sign
                    imp_meas = [impulses.get(f"{rl.f1}_link2", 0.0), impulses.get(f"{rl.f2}_link2", 0.0)]
            if t_end is not None and math.isnan(t_aligned):
                # when the axis first comes within the grasp tolerance, from the strikes
                th_now = axis_angle(world, world.body_state(body)[1])
                if abs(math.degrees(th_now)) <= GRASP_TOLERANCE:
                    t_aligned = world.t - (t_end - SETTLE)
            if t_end is None:
                if ctrl.strike and not all(map(math.isnan, first)):
                    t_end = float(np.nanmin(first)) + SETTLE
                elif not ctrl.strike and ctrl.phase in ("grasp", "open"):
                    t_end = world.t + SETTLE
            if t_end is not None and world.t >= t_end - WINDOW - 1e-9:
                now = world.body_state(body)[0]
                if judge is None:
                    judge = {"start": now.copy(), "fingers": set(), "inside": True}
                judge["fingers"].update(name[0] for _, name in touches if name != "palm")
                px, py, _ = hand_mod.palm_size(world.spec)
                judge["inside"] &= bool(abs(now[0]) < px / 2 and now[2] > 0.0
                                        and abs(now[1] - hand_mod.PALM_CENTRE_Y) < py / 2)
            if t_end is not None and world.t >= t_end - 1e-9:
                break
            if pos[2] < -0.3:
                break
        pos, orn, lin, _ = world.body_state(body)
        theta_final = axis_angle(world, orn)
        finished = t_end is not None and world.t >= t_end - 1e-9 and judge is not None
        if finished:
            fingers = sorted(judge["fingers"])
            speed = float(np.linalg.norm(pos - judge["start"])) / WINDOW
            inside = judge["inside"]
        else:
            fingers, speed, inside = [], float(np.linalg.norm(lin)), False
        both_sides = "M" in fingers and ("R" in fingers or "L" in fingers)
        aligned = abs(math.degrees(theta_final)) <= GRASP_TOLERANCE
        caught = finished and inside and both_sides and speed < REST_SPEED and aligned
        reason = "" if caught else _why(ctrl.strike, first, finished, pos, inside, both_sides,
                                        speed, aligned, theta_final)
        if ctrl.fallback and not caught:
            reason = f"plain close ({ctrl.fallback}): {reason}"
        plan = ctrl.plan
        if not ctrl.strike:
            # no strikes: the fingers' first touches are the cylinder landing on them
            first, omega_meas, imp_meas, tip_v = [math.nan, math.nan], math.nan, [math.nan] * 2, [None, None]
        at_contact, from_impulse = {}, {}
        if tip_v[0] is not None and tip_v[1] is not None and math.isfinite(theta_at) \
                and abs(theta_at) < math.pi / 2 - 1e-6:
            at_contact, _ = predict(abs(theta_at), p_sim, tip_v[0], tip_v[1],
                                         float(np.nanmean(fall_at)))
            if all(map(math.isfinite, imp_meas)):
                P = 0.5 * (imp_meas[0] + imp_meas[1])
                # the impulse models' omega for the measured (normal) impulses
                from catchplan import cylinder as cyl_model

                for name in cyl_model.CYLINDER_MODELS.names():
                    if name != "coulomb":
                        k = cyl_model.CYLINDER_MODELS.get(name).omega_per_impulse(abs(theta_at), p_sim)
                        from_impulse[name] = k * P
        rec = CylinderRecord(
            seed=trial.seed, theta=trial.theta, theta_meas=ctrl.theta, model=trial.model,
            caught=bool(caught), reason=reason,
            t_strike=float(np.nanmin(first)) if not all(map(math.isnan, first)) else math.nan,
            strike_dt=first[1] - first[0], root_speed=plan.root_speed if plan else math.nan,
            feasible=bool(plan.feasible) if plan else False,
            omega_pred=dict(plan.omega_pred) if plan and trial.strike else {},
            impulse_pred=dict(plan.impulse_pred) if plan and trial.strike else {},
            omega_at_contact=at_contact, omega_from_impulse=from_impulse,
            omega_meas=omega_meas, impulse_meas=imp_meas, theta_final=theta_final,
            fingers=fingers, final_position=[round(float(v), 5) for v in pos],
            speed_final=speed, effective_mass=p_sim.finger.effective_mass,
            vision_frames=feed.frames, vc_fallback_ticks=ctrl.fallback_ticks,
            position_error=float(np.mean(pos_err)) if pos_err else math.nan,
            tip_velocity=[list(map(float, v)) for v in tip_v if v is not None],
            fall_speed=float(np.nanmean(fall_at)) if not all(map(math.isnan, fall_at)) else math.nan,
            t_aligned=t_aligned, fallback=ctrl.fallback)
        if frames and frame_log:
            ref = rec.t_strike if math.isfinite(rec.t_strike) else ctrl.t_hit
            rec.frames = [(t - ref, img) for t, img in frame_log]
        return rec


def reachable(p: Params, theta: float) -> bool:
    """Whether F1 and F2 can strike a cylinder at axis angle ``theta`` [rad] in the
    simulated hand (within their root range, with its centre above the palm)."""
    return strike_geometry(theta, sim_params(p)).reachable


def _why(struck, first, finished, pos, inside, both_sides, speed, aligned, theta_final) -> str:
    if struck and all(map(math.isnan, first)):
        return "no strike"
    if pos[2] <= 0.0:
        return "fell past the hand"
    if not finished:
        return "not finished"
    if not inside:
        return "left the hand"
    if not both_sides:
        return "not held from both sides"
    if speed >= REST_SPEED:
        return f"still moving at {speed:.3f} m/s"
    if not aligned:
        return f"held at {math.degrees(theta_final):.1f} deg"
    return "timed out"
