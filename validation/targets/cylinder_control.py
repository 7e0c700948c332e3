r"""The cylinder catch's controller in the simulated hand (paper sec. IV): when and how fast.

Who strikes and where each tip meets the cylinder is the core's
(:mod:`catchplan.cylinder.strike`: F1 = M, F2 = L, F3 = R for theta >= 0, mirrored
below; each striker's contact angle for the measured centre).

Speed. The analytic strategy (:func:`catchplan.cylinder.plan` with the simulator's
parameters, :func:`sim_params`) gives the horizontal tip speed the turn needs; the root
speed delivers it at :math:`q_{1,hit}`, capped at ``finger.speed`` (then the plan is
marked infeasible and the strike is the fastest the finger has).

Loop. Each striker's root joint follows a C1 cubic profile from its reference state to
its own contact angle for the measured centre (:func:`~catchplan.cylinder.strike.strike_angles`)
at the planned time and speed (:class:`Profile`, renewed every tick from vision), and
eq 5 (root only) drives it on the virtual contact distance to the cylinder's
cross-section in its own plane (an ellipse, :mod:`catchplan.approach`) over the last
:data:`EQ5_LEAD`. F3 waits open, behind, and catches the rotation as the grasp closes:
standing it upright beside the grasp orientation once the sign of theta is known (the
paper's "F3 stands ready") made it sweep up through the falling cylinder's end at small
theta (0 of 4 caught at 12 deg), and waiting upright with both side fingers left F2 too
little time to wind up at 50 deg (it struck 30 ms after F1). ``close_delay`` after the
strikes all three fingers go to :data:`GRASP` and hold the cylinder between M and the two
side fingers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from catchplan import approach
from catchplan import finger as finger_dyn
from catchplan import cylinder as cyl_model
from catchplan import virtual_contact as vc
from catchplan.cylinder import strike as strike_mod
from catchplan.kinematics import bent_tip_jacobian
from catchplan.cylinder.strike import (Roles, StrikeGeometry, base_point, catch_centre,
                                       push_direction, roles, strike_angles, strike_geometry,
                                       tip_in_plane)
from catchplan.params import Params

from .ball_control import Command
from ..engines.world import TICK

#: Base-joint angles that turn the side fingers to face the middle finger.
FACE_MIDDLE = {f"{k}_base": v for k, v in strike_mod.FACE_MIDDLE.items()}
#: Lean [rad] of the grasp: each root link leans this far toward the cylinder.
GRASP_LEAN = math.radians(6.0)
#: The grasp: root links leaning in, tip links at 90 deg over the cylinder.
GRASP = {**FACE_MIDDLE, "R_root": GRASP_LEAN, "L_root": GRASP_LEAN, "M_root": GRASP_LEAN,
         "R_tip": math.pi / 2, "L_tip": math.pi / 2, "M_tip": math.pi / 2}
#: Fingers open for a plain close (the control without strikes, and the fallback where no
#: strike is made): leaning out, straight.
OPEN = {"root": math.radians(-30.0), "tip": 0.0}
#: How far [rad] the open fingers lean out unless a trial asks otherwise (``open_lean``):
#: :data:`OPEN`'s. Leaning out further catches at 60-70 deg and loses at 50 deg
#: (docs/results.md, "The fingers' lean").
OPEN_LEAN = -OPEN["root"]
#: Time [s] of the move to OPEN when a strike is called off in flight.
OPEN_MOVE = 0.045
#: Largest |theta| [deg] of a cylinder in the grasp orientation: it needs no turn (the
#: controller closes plainly) and, at the end of a trial, it is held as it should be.
GRASP_TOLERANCE = 10.0
#: Axis angle [rad] the strikers wait for before the cylinder is seen (mid-range), and
#: the number of axis measurements after which they wait for the measured one instead.
READY_GUESS = math.radians(30.0)
READY_FRAMES = 3
#: Axis measurements after which the strike is planned (its speed fixed; the geometry and
#: timing follow vision).
PLAN_FRAMES = 10
#: How far [rad] behind q1_hit the strikers wait.
READY_BACK = math.radians(40.0)
#: The strike's profile is renewed until this long [s] before the strike ...
FREEZE = 0.003
#: ... and eq 5 tracks it over this last stretch [s].
EQ5_LEAD = 0.015
#: Slowest root speed [rad/s] of a run-up (a strike that needs no turn still meets it).
MIN_ROOT_SPEED = 0.5


def sim_params(p: Params, theta: float | None = None) -> Params:
    """``p`` with the simulated hand's strike: tip radius, F1-F2 interval (the M-L or M-R
    spacing in x, ``finger.base``) and (given ``theta``) the effective mass at F1's tip
    along its contact normal, from the derived finger of the same ``hand.*`` parameters
    (:func:`catchplan.finger.effective_mass`, the simulator's mass matrix's to 1e-6)."""
    q = finger_dyn.simulated(p).replace({"hand.finger_interval": p.finger.base},
                                        source="simulator", note="the generated hand's M-L spacing")
    if theta is None:
        return q
    g = strike_geometry(theta, q)
    if not g.reachable:
        return q
    n = np.array([-math.sin(abs(theta)), math.cos(abs(theta)), 0.0])  # F1's normal, into the cylinder
    n[0] *= roles(theta).sign
    m = finger_dyn.effective_mass("M", {"M_root": g.q1_hit, "M_tip": math.pi / 2}, n, p)
    return q.replace({"finger.effective_mass": m}, source="derived",
                     note="the derived finger's mass along F1's contact normal")


@dataclass(frozen=True)
class StrikePlan:
    """The strike for one measured theta: geometry, root speed and every model's answer."""

    geometry: StrikeGeometry
    root_speed: float  # [rad/s]
    feasible: bool  # the analytic plan's tip speed is within the finger's
    tip_speed_needed: float  # horizontal [m/s], from the analytic plan
    omega_pred: dict  # rad/s toward the grasp, per model, for this strike
    impulse_pred: dict  # mean |J| per finger [N s], per model


def plan_strike(theta: float, p_sim: Params, fall_speed: float, model: str) -> StrikePlan:
    """The strike at axis angle ``theta`` [rad] with the cylinder falling at ``fall_speed``
    [m/s], rounded to 0.5 deg and 0.1 m/s: one analytic plan takes ~1 s, so the trials that
    share the rounded values share it (and its predictions are those of the rounded values,
    so a record does not depend on which trial came first)."""
    return _plan_strike(p_sim, round(math.degrees(theta) * 2) / 2, round(fall_speed, 1), model)


@lru_cache(maxsize=256)
def _plan_strike(p_sim: Params, theta_deg: float, fall_speed: float, model: str) -> StrikePlan:
    theta = math.radians(theta_deg)
    g = strike_geometry(theta, p_sim)
    pl = cyl_model.plan(theta, p_sim, model)
    f = p_sim.finger
    du, _ = bent_tip_jacobian(g.q1_hit, f.l1, f.l2)
    need = pl.tip_speed_needed
    w = need / du if math.isfinite(need) and du > 0 else math.inf
    w = min(max(w, MIN_ROOT_SPEED), f.speed)
    rl = roles(theta)
    v1 = g.tip_velocity(rl.f1, w, p_sim)
    v2 = g.tip_velocity(rl.f2, w, p_sim)
    omega, impulse = predict(abs(theta), p_sim, v1, v2, fall_speed)
    return StrikePlan(g, w, pl.feasible, need, omega, impulse)


def strike_velocities(v1, v2) -> tuple[np.ndarray, np.ndarray]:
    """Measured tip velocities of F1 and F2 [m/s, world, either sign of theta] in the
    cylinder frame the models take: F1 pushing +y, F2 -y (only the push and vertical parts
    enter)."""
    return (np.array([0.0, float(abs(v1[1])), float(v1[2])]),
            np.array([0.0, -float(abs(v2[1])), float(v2[2])]))


def predict(theta_abs: float, p_sim: Params, v1, v2, fall_speed: float,
            elevation=(0.0, 0.0), stagger: float = 0.0):
    """Every model's omega [rad/s] and mean impulse [N s] for a strike with tip
    velocities v1 (F1) and v2 (F2) [m/s, world, either sign of theta: only the push and
    vertical parts enter] on a cylinder falling at ``fall_speed``, the contacts at
    ``elevation`` [rad], F2's first touch ``stagger`` [s] after F1's
    (:meth:`~catchplan.cylinder.CylinderImpactModel.strike_with`)."""
    c1, c2 = strike_velocities(v1, v2)
    omega, impulse = {}, {}
    for name, m in cyl_model.CYLINDER_MODELS.items():
        s = m.strike_with(theta_abs, p_sim, c1, c2, fall_speed, tuple(elevation), stagger)
        omega[name] = float(s.omega)
        impulse[name] = float(0.5 * (s.impulse[0] + s.impulse[1]))
    return omega, impulse


def axis_median(samples) -> float:
    """The median [rad] of axis angles in (-90, 90] deg, where +90 and -90 deg are one axis.

    Each sample is taken about the first: one more than 90 deg from it is moved by 180 deg
    (an axis near +-90 deg seen on both sides of the seam), the median taken, and the
    result put back in (-90, 90] deg. Samples that do not straddle the seam are taken as
    they are, so their median is the plain one to the bit.
    """
    ref = samples[0]
    near = [s - math.pi if s - ref > math.pi / 2 else s + math.pi if s - ref < -math.pi / 2
            else s for s in samples]
    m = float(np.median(near))
    if m > math.pi / 2:
        return m - math.pi
    return m + math.pi if m <= -math.pi / 2 else m


@dataclass(frozen=True)
class Profile:
    """A root-joint reference from (q0, v0) at t0 to (q1, v1) at t1, cubic in time (C1),
    then on at v1. Replanned every tick from the reference's own state, so that a new
    estimate of where and when to strike bends it without a jump."""

    t0: float
    q0: float
    v0: float
    t1: float
    q1: float
    v1: float

    def at(self, t: float) -> tuple[float, float]:
        if t >= self.t1:
            return self.q1 + self.v1 * (t - self.t1), self.v1
        T = self.t1 - self.t0
        s = max(t - self.t0, 0.0)
        d = self.q1 - self.q0
        c2 = 3 * d / T**2 - (2 * self.v0 + self.v1) / T
        c3 = -2 * d / T**3 + (self.v0 + self.v1) / T**2
        return (self.q0 + self.v0 * s + c2 * s * s + c3 * s**3,
                self.v0 + 2 * c2 * s + 3 * c3 * s * s)

    def peak_acceleration(self) -> float:
        """Largest |q''| [rad/s^2] on the cubic (at one of its ends)."""
        T = self.t1 - self.t0
        d = self.q1 - self.q0
        c2 = 3 * d / T**2 - (2 * self.v0 + self.v1) / T
        c3 = -2 * d / T**3 + (self.v0 + self.v1) / T**2
        return max(abs(2 * c2), abs(2 * c2 + 6 * c3 * T))


class CylinderController:
    """Strike with F1 and F2, F3 ready, then grasp (see the module docstring).

    The strikers wait at the run-up start for :data:`READY_GUESS` (then for the measured
    axis); once the analytic plan is made, each root follows a :class:`Profile` from its
    reference state to q1_hit at the strike time at the planned speed, renewed every tick
    from vision until :data:`FREEZE` before the strike, and eq 5 on the virtual contact
    distance tracks it from :data:`EQ5_LEAD` before the strike.

    ``strike=False`` is the plain close (a control): all fingers wait open (:data:`OPEN`)
    and close to the grasp when the centre reaches the strike height; with ``close=False``
    too they stay open (the hand does nothing: a control for the judgement). ``offset`` [s] delays
    F2's strike against F1's (a control). Where the measured axis needs no turn (within
    :data:`GRASP_TOLERANCE` of the grasp orientation) or is out of the strikers' reach
    (:func:`strike_geometry`), the controller says so (``fallback``) and makes a plain
    close instead.
    """

    def __init__(self, p_sim: Params, model: str, close_delay: float = 0.003,
                 strike: bool = True, offset: float = 0.0, close: bool = True,
                 carry: bool = False, open_lean: float = OPEN_LEAN):
        self.p = p_sim
        self.open_lean = open_lean
        self.carry = carry
        self.root_speeds: tuple[float, float] | None = None  # F1's, F2's, as last planned
        self.carry_speed = math.nan  # the speed of G along y the strike aims for [m/s]
        self.close = close
        self.model = model
        self.close_delay = close_delay
        self.strike = strike
        self.offset = offset
        self.phase = "wait"
        self.theta_samples: list[float] = []
        self.plan: StrikePlan | None = None
        self.profiles: dict[str, Profile] = {}
        self.t_hit = math.nan
        self.fallback_ticks = 0
        self.fallback = ""
        self._decided = False  # strike or plain close, decided once
        self._open_at: dict[str, Profile] | None = None
        # the posture a plain close waits in until it closes
        self._wait = self.open_posture()
        self._roles: Roles | None = None

    # --- what vision says ------------------------------------------------------------------

    def add_axis(self, axis) -> None:
        if axis is None:
            return
        a = np.asarray(axis, float)
        th = math.atan2(a[1], a[0])
        if th > math.pi / 2:
            th -= math.pi
        elif th <= -math.pi / 2:
            th += math.pi
        self.theta_samples.append(th)

    @property
    def theta(self) -> float:
        """The measured axis angle [rad]: median of the frames so far (NaN before any); a
        plain close's frames go on while the fingers turn it (:attr:`theta_fall` is the
        axis before)."""
        return axis_median(self.theta_samples) if self.theta_samples else math.nan

    @property
    def theta_fall(self) -> float:
        """The axis angle [rad] of the first :data:`PLAN_FRAMES` frames (their median): the
        axis in the fall, before anything touched it (NaN before that many)."""
        first = self.theta_samples[:PLAN_FRAMES]
        return axis_median(first) if len(first) == PLAN_FRAMES else math.nan

    @property
    def axis(self) -> np.ndarray | None:
        th = self.theta
        return None if math.isnan(th) else np.array([math.cos(th), math.sin(th), 0.0])

    # --- postures --------------------------------------------------------------------------

    def open_posture(self) -> dict:
        """Where a plain close waits: :data:`OPEN`, the root links leaning out by
        :attr:`open_lean`."""
        posture = {**OPEN, "root": -self.open_lean}
        return {**FACE_MIDDLE, **{f"{k}_{j}": v for k in "RLM" for j, v in posture.items()}}

    def _call_off(self, theta: float) -> bool:
        """Call the strike off, as soon as theta is first measured, where the axis is
        already in the grasp orientation or out of the strikers' reach: the hand then
        closes plainly from :data:`OPEN` (measured: a strike at |theta| <= 5 deg turns the
        cylinder past the grasp and is caught in 2 of 12 trials). The move to OPEN is a
        cubic of :data:`OPEN_MOVE` (:meth:`_move_open`): the servo's own top-speed posture
        move overshot by 40 deg, into the falling cylinder (0 of 20 caught at 0 deg with
        1 mm of drop scatter)."""
        g = strike_geometry(theta, self.p)
        # to 1e-9 deg: an axis at the tolerance itself is called off in every engine (the
        # engines' quaternions differ in the last bit)
        if round(abs(math.degrees(theta)), 9) > GRASP_TOLERANCE and g.reachable:
            return False
        self.fallback = "out of reach" if not g.reachable else "no turn needed"
        self.strike = False
        self._wait = self.open_posture()
        self._open_at = None  # the move there is planned on the next tick, from its state
        return True

    def _move_open(self, t: float, q: dict, qd: dict):
        """Joint references that take the fingers from where they are to :data:`OPEN`
        in :data:`OPEN_MOVE` seconds on C1 cubics (the servo's own posture move, at top
        speed, overshoots by ~40 deg here)."""
        if self._open_at is None:
            self._open_at = {k: Profile(t, q[k], qd.get(k, 0.0), t + OPEN_MOVE, v, 0.0)
                             for k, v in self._wait.items() if k in q}
        targets, speeds = dict(self._wait), {}
        for k, pr in self._open_at.items():
            targets[k], speeds[k] = pr.at(t + TICK)
        return Command(targets, speeds)

    def ready_posture(self, theta_guess: float = READY_GUESS) -> dict:
        """Where the fingers wait: all three :data:`READY_BACK` behind q1_hit for
        ``theta_guess``, tip joints at 90 deg (either side finger may be F2 until the sign
        of theta is known; F3 then waits there for the grasp)."""
        g = strike_geometry(theta_guess, self.p)
        q0 = (g.q1_hit if g.reachable else strike_geometry(READY_GUESS, self.p).q1_hit) - READY_BACK
        return {**FACE_MIDDLE, **{f"{k}_root": q0 for k in "RLM"},
                **{f"{k}_tip": math.pi / 2 for k in "RLM"}}

    # --- the loop --------------------------------------------------------------------------

    def _replan(self, t: float, est, q: dict, qd: dict) -> None:
        th = self.theta
        if math.isnan(th) or len(self.theta_samples) < PLAN_FRAMES:
            return
        if not self.profiles:
            self._roles = roles(th)
        g = strike_geometry(th, self.p)
        if not g.reachable:
            return
        rl = self._roles
        assert rl is not None  # set with the first profiles
        z_hit, q1s = strike_angles(th, self.centre_estimate(est), self.p, (rl.f1, rl.f2))
        if not q1s:
            return
        t_hit = est.time_at_height(z_hit)
        if math.isnan(t_hit) or t_hit <= t + 2 * FREEZE:
            return
        if self.plan is None:
            # the analytic plan (about 1 s) once, when theta has settled; the geometry and
            # the timing follow vision every tick
            _, v_hit = est.at(t_hit)
            self.plan = plan_strike(th, self.p, float(-v_hit[2]), self.model)
        self.t_hit = t_hit
        self.root_speeds = w1, w2 = self._root_speeds(th, est, t_hit)
        for finger, when, w in ((rl.f1, t_hit, w1), (rl.f2, t_hit + self.offset, w2)):
            old = self.profiles.get(finger)
            q0, v0 = old.at(t) if old is not None else (q[f"{finger}_root"], qd[f"{finger}_root"])
            pr = Profile(t, q0, v0, when, q1s[finger], w)
            self.profiles[finger] = pr

    def _root_speeds(self, theta: float, est, t_hit: float) -> tuple[float, float]:
        """F1's and F2's root speeds: the plan's for both (the paired strike), or, with
        ``carry``, the pair of eq 15c (:func:`catchplan.cylinder.turn_and_carry`) that
        gives the same spin and moves G across the push by its measured offset from the
        catch centre in the time the turn takes, so that the turned axis lies over the
        grasp. Each finger's speed scales the plan's by its impulse over the paired one's
        (an impulse grows with the approach speed), within what the fingers give."""
        plan = self.plan
        assert plan is not None  # the strike is planned before its speeds
        w = plan.root_speed
        omega = plan.omega_pred.get(self.model, math.nan)
        if not self.carry or not omega > 0:
            return w, w
        th = abs(theta)
        off = self.centre_estimate(est) - catch_centre(self.p, theta)
        g = (roles(theta).sign * float(off[0]), float(off[1]))
        _, v_hit = est.at(t_hit)
        t_turn = (self.p.finger.l1 + self.p.finger.l2) / max(-float(v_hit[2]), 1e-6)
        lo, hi = cyl_model.carry_limits(th, self.p, omega, g=g)
        self.carry_speed = v = min(max(-g[1] / t_turn, lo), hi)
        p1, p2 = cyl_model.turn_and_carry(th, self.p, omega, v, g=g)
        paired = cyl_model.turn_and_carry(th, self.p, omega, 0.0, g=g)[0]
        top = self.p.finger.speed
        return (min(max(w * p1 / paired, MIN_ROOT_SPEED), top),
                min(max(w * p2 / paired, MIN_ROOT_SPEED), top))

    def centre_estimate(self, est) -> np.ndarray:
        """Where the strike is aimed (x, y) [m]: the centre vision sees, the mean of every
        frame so far (the cylinder falls without horizontal motion). Measured: it is within
        about 1 mm, and 1 mm puts the strikes about 1 ms apart at 50 deg. (Aiming at the
        catch centre instead -- the paper's assumption 4, exact in a drop without scatter
        -- caught as often: 15 of 20 at +-50 deg against 14 of 20.)"""
        return np.asarray(est.xy_mean, float)

    def command(self, t: float, q: dict, est, dt: float, qd: dict | None = None):
        """Joint targets and feed-forward speeds for the tick starting at ``t`` [s], given
        the measured root angles ``q`` and speeds ``qd`` and the latest vision estimate
        (None before)."""
        qd = qd if qd is not None else {k: 0.0 for k in q}
        if self.phase == "grasp":
            return Command(dict(GRASP), {})
        if not self.strike:
            if self.phase == "wait" and est is not None and not math.isnan(self.theta):
                g = strike_geometry(self.theta, self.p)
                z = g.z_hit if g.reachable else self.p.finger.l1
                pos, _ = est.at(t)
                if pos[2] <= z:
                    self.phase = "grasp" if self.close else "open"
                    self.t_hit = t
            if self.phase == "grasp":
                return Command(dict(GRASP), {})
            if self.fallback:
                return self._move_open(t, q, qd)
            return Command(dict(self._wait), {})
        if est is not None and (not self.profiles or t < self.t_hit - FREEZE):
            self._replan(t, est, q, qd)
        if not self.profiles:
            # wait behind the strike for the axis seen so far (a guess before that)
            seen = len(self.theta_samples) >= READY_FRAMES
            if seen and not self._decided:
                self._decided = True
                if self._call_off(self.theta):
                    return self.command(t, q, est, dt, qd)
            self._wait = self.ready_posture(self.theta if seen else READY_GUESS)
            return Command(dict(self._wait), {})
        last = max(pr.t1 for pr in self.profiles.values())
        if t >= last + self.close_delay:
            self.phase = "grasp"
            return Command(dict(GRASP), {})
        targets = {**FACE_MIDDLE}
        speeds = {}
        for finger, pr in self.profiles.items():
            q_next, v_next = pr.at(t + dt)
            q_cmd = q_next
            if est is not None and pr.t1 - EQ5_LEAD <= t < pr.t1:
                q_cmd = self._eq5(finger, t, q[f"{finger}_root"], est, q_next, dt)
            targets[f"{finger}_root"] = q_cmd
            targets[f"{finger}_tip"] = math.pi / 2
            speeds[f"{finger}_root"] = v_next
        self.phase = "runup"
        return Command(targets, speeds)

    def _section(self, finger: str, centre) -> approach.Section:
        c = self.p.cylinder
        base = base_point(self.p, finger)
        return approach.cross_section(centre, self.axis, c.radius, c.length, base,
                                      np.array([1.0, 0.0, 0.0]), push_direction(finger))

    def _d(self, q1: float, s: approach.Section) -> float:
        return approach.distance_to_ellipse(tip_in_plane(q1, self.p), s) - self.p.finger.tip_radius

    def _eq5(self, finger: str, t: float, q1: float, est, q_next: float, dt: float) -> float:
        """Root-only eq 5 on the virtual contact distance to the cross-section ellipse:
        q_d = q1 + J# (d_ref - d(q1, section at t + dt)), d_ref the run-up's distance one
        tick ahead; J = dd/dq1 by central differences."""
        now, _ = est.at(t)
        nxt, _ = est.at(t + dt)
        xy = self.centre_estimate(est)
        now[:2] = nxt[:2] = xy
        try:
            s_now = self._section(finger, now)
            s_next = self._section(finger, nxt)
        except ValueError:
            self.fallback_ticks += 1
            return q_next
        h = 1e-5
        J = (self._d(q1 + h, s_now) - self._d(q1 - h, s_now)) / (2 * h)
        if abs(J) < vc.EPSILON:
            self.fallback_ticks += 1
            return q_next
        d_ref = self._d(q_next, s_next)
        return q1 + (d_ref - self._d(q1, s_next)) / J
