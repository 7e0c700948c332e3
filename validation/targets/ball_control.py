r"""The 1 kHz visual-feedback controller of the ball catch (paper sec. II-C and III-C).

The knocking finger ``R`` must pass the root angle :math:`q_{1d}` at the moment it meets
the ball, moving at ``finger.speed``, with its tip joint held at 90 deg. Its motion is a
*run-up*: at rest at :math:`q_{ready}`, constant acceleration ``accel`` up to the speed,
then ``coast`` seconds at speed through :math:`q_{1d}` (:class:`RunUp`). The plan -- which
:math:`q_{1d}` (from the analytic core for the measured D and the wanted
:math:`\alpha_d`) and when (the estimator's time at which the ball centre reaches the
contact height) -- is renewed every tick from vision.

Each tick, the run-up gives the reference virtual contact distance one tick ahead,
:math:`d_{ref} = d(q^*(t + \Delta t), r_o(t + \Delta t))`, and eq 5 (root-only, with damping)
turns it into the joint command, :math:`q_d = q_1 + J^{\#}(d_{ref} - d - G \Delta r_o)`,
so that the measured joint angle and the measured ball position, not the clock alone,
decide the step. Where :math:`|J|` is below :data:`catchplan.virtual_contact.EPSILON` (the
tip moving across the line to the ball, so d says little about q1) the command is the
run-up's own :math:`q^*(t + \Delta t)`; the record counts those ticks.

Where the wanted :math:`\alpha_d` is out of the finger's reach at the measured D (the
root joint would have to pass beyond ``finger.q1_min`` or ``finger.q1_max``), R knocks at
the reach edge: the limit of its range whose :math:`U_\alpha` lies nearest
:math:`\alpha_d` (:func:`reach_edge`). Beyond D = 8 cm that is the only knock the finger
has, and without it the ball falls past the hand; ``Plan(edge=False)`` is the control.

After the knock (``close_delay`` after the planned contact) both catching fingers close:
``R`` and ``L`` to the closed posture (root joints vertical, tip joints at 90 deg, the tips
facing each other). ``L`` waits during the knock in :data:`WAIT_POSTURE`; the middle
finger ``M`` stays parked out of the catch plane (:data:`PARK_POSTURE`).

The whole hand (``planar=False``): vision measures the ball's offset across the catch
plane, and each tick eq 5 for the two base joints (:func:`catchplan.virtual_contact.
base_update`, taken from the home angle 0) turns R and L by the least angle that puts the
ball over the part of each finger that meets it -- R's fingertip at the planned knock, L's
link at the ball's height while it waits, both fingertips in the closed posture -- where
a contact normal lies parallel to the catch plane. On a round tip that is the ball's own
y; on a pad (``hand.pad_width``) the pad's width less :data:`PAD_MARGIN`, so over the pad
the base joints stay at 0. The offset is the last one measured before the planned contact
(after it the free-fall estimate no longer holds). ``planar=True`` holds them at 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from catchplan import ball as ball_model
from catchplan import virtual_contact as vc
from catchplan.params import Params

#: Left finger while it waits for the knocked ball: leaning in 10 deg, straight.
WAIT_POSTURE = {"L_base": 0.0, "L_root": math.radians(10.0), "L_tip": 0.0}
#: The knocking finger in a passive catch (no knock): upright like L, mirrored.
PASSIVE_POSTURE = {"R_base": 0.0, "R_root": math.radians(10.0), "R_tip": 0.0}
#: Middle finger parked: leaning 60 deg away from the catch plane, straight.
PARK_POSTURE = {"M_root": math.radians(-60.0), "M_tip": 0.0}
#: Closed posture of the two catching fingers.
CLOSED_POSTURE = {"R_root": 0.0, "R_tip": math.pi / 2, "L_root": 0.0, "L_tip": math.pi / 2}
#: The largest base-joint turn the whole hand commands [rad].
BASE_TURN = math.radians(30.0)
#: The part of a pad's half-width the whole hand does not count on [m] (a sphere meets a
#: pad's face at its own y, and the offset is measured).
PAD_MARGIN = 0.002


@dataclass(frozen=True)
class RunUp:
    """Root-joint reference through ``q1d`` at ``t_hit`` [s] at ``speed`` [rad/s].

    Rest at ``q_ready`` until ``t_start``, acceleration ``accel`` [rad/s^2] to ``speed``,
    then ``coast`` [s] at speed up to the hit, and on at speed after it.
    """

    q1d: float
    t_hit: float
    speed: float
    accel: float
    coast: float

    @property
    def t_acc(self) -> float:
        return self.speed / self.accel

    @property
    def angle(self) -> float:
        """Angle covered from rest to the hit [rad]."""
        return 0.5 * self.speed * self.t_acc + self.speed * self.coast

    @property
    def q_ready(self) -> float:
        return self.q1d - self.angle

    @property
    def t_start(self) -> float:
        return self.t_hit - self.t_acc - self.coast

    def at(self, t: float) -> tuple[float, float]:
        """Reference angle [rad] and speed [rad/s] at time ``t``."""
        s = t - self.t_start
        if s <= 0:
            return self.q_ready, 0.0
        if s < self.t_acc:
            return self.q_ready + 0.5 * self.accel * s * s, self.accel * s
        return self.q1d + self.speed * (t - self.t_hit), self.speed


class Plan:
    """q1d and the ball-centre height at contact, tabulated over D for one alpha_d, so the
    controller looks them up each tick instead of solving eq 13 at 1 kHz.

    ``q1d_override`` [rad] replaces the prediction by one angle, ``q1d_offset`` [rad] shifts
    it (both for controls). With ``edge`` (the default), a D of the table at which alpha_d
    is out of the finger's reach gets the knock nearest to it that the finger can make
    (:func:`reach_edge`) instead of none; :meth:`reaches` still says whether alpha_d itself
    is reachable there."""

    def __init__(self, p: Params, alpha_d: float, model: str, D_center: float,
                 half_width: float = 0.015, step: float = 1e-3,
                 q1d_override: float | None = None, q1d_offset: float = 0.0,
                 edge: bool = True):
        self.alpha_d = alpha_d
        self.model = model
        D = np.arange(max(D_center - half_width, 1e-4), D_center + half_width + step / 2, step)
        pred = ball_model.q1d_many(alpha_d, D, p, model)
        ks = ball_model.knock(pred, D, p, model)
        ok = np.isfinite(pred) & np.asarray(ks.valid)
        z_pred = np.asarray(ks.ball_y)
        if q1d_override is None:
            q, z = pred, z_pred
        else:
            # the override's own contact height where it has one, else the prediction's
            q = np.full_like(D, q1d_override)
            ko = ball_model.knock(q, D, p, model)
            own = np.asarray(ko.valid)
            z = np.where(own, np.asarray(ko.ball_y), z_pred)
            ok = own | ok
        # an offset keeps the timing of the knock it shifts: the finger passes q1d + offset
        # when the ball is where the unshifted knock would have met it
        q = q + q1d_offset
        at_edge = np.zeros(D.shape, dtype=bool)
        if edge and q1d_override is None:
            q_edge, z_edge = reach_edge(p, alpha_d, model, D[~ok])
            fill = np.isfinite(q_edge)
            idx = np.flatnonzero(~ok)[fill]
            q, z = q.copy(), z.copy()
            q[idx], z[idx] = q_edge[fill] + q1d_offset, z_edge[fill]
            at_edge[idx] = True
        keep = ok | at_edge
        self.D = D[keep]
        self.q1d = q[keep]
        self.z_hit = z[keep]
        #: True where the entry is the reach edge's knock, not alpha_d's
        self.at_edge = at_edge[keep]
        for a in (self.D, self.q1d, self.z_hit, self.at_edge):
            a.flags.writeable = False  # plans are shared between trials

    @property
    def D_reached(self) -> np.ndarray:
        """The table's D at which alpha_d itself is reachable (the prediction's, or the
        override's) [m]."""
        return self.D[~self.at_edge]

    @property
    def q1d_reached(self) -> np.ndarray:
        """q1d at :attr:`D_reached` [rad]."""
        return self.q1d[~self.at_edge]

    def lookup(self, D: float) -> tuple[float, float] | None:
        """(q1d, contact height of the ball centre) at offset D, or None outside the table
        (and outside the finger's reach)."""
        if self.D.size == 0 or D < self.D[0] or D > self.D[-1]:
            return None
        return float(np.interp(D, self.D, self.q1d)), float(np.interp(D, self.D, self.z_hit))

    def reaches(self, D: float) -> bool:
        """Whether alpha_d itself is reachable at offset D (not only the reach edge)."""
        r = self.D_reached
        return bool(r.size) and r[0] <= D <= r[-1]

    def edge_at(self, D: float) -> bool:
        """Whether :meth:`lookup` at offset D knocks at the reach edge (interpolated
        between an edge entry and its neighbour counts as the edge)."""
        if self.D.size == 0 or D < self.D[0] or D > self.D[-1]:
            return False
        i = int(np.searchsorted(self.D, D))
        lo, hi = max(i - 1, 0), min(i, self.D.size - 1)
        return bool(self.at_edge[lo] or self.at_edge[hi])


def reach_edge(p: Params, alpha_d: float, model: str, D) -> tuple[np.ndarray, np.ndarray]:
    r"""The knock nearest to ``alpha_d`` that the finger can make at each offset ``D`` [m]
    where ``alpha_d`` is out of its reach: the root joint at the limit of its range
    (``finger.q1_min`` or ``finger.q1_max``) whose :math:`U_\alpha` (eq 12) lies nearest
    ``alpha_d``.

    Parameters
    ----------
    p : Params
        The prediction's parameters.
    alpha_d : float
        The wanted direction [rad].
    model : str
        A registered ball impact model.
    D : array_like, shape (n,)
        Drop offsets [m].

    Returns
    -------
    q1d, z_hit : numpy.ndarray, shape (n,)
        The edge's root angle [rad] and the ball centre's height at that contact [m]; NaN
        where neither limit gives a valid contact.
    """
    D = np.asarray(D, dtype=float)
    q1d = np.full(D.shape, np.nan)
    z_hit = np.full(D.shape, np.nan)
    best = np.full(D.shape, np.inf)
    for limit in (p.finger.q1_min, p.finger.q1_max):
        k = ball_model.knock(np.full(D.shape, limit), D, p, model)
        a = np.asarray(k.alpha, dtype=float)
        good = np.asarray(k.valid) & np.isfinite(a)
        miss = np.abs(np.where(good, np.angle(np.exp(1j * (a - alpha_d))), np.inf))
        take = miss < best
        q1d = np.where(take, limit, q1d)
        z_hit = np.where(take, np.asarray(k.ball_y, dtype=float), z_hit)
        best = np.minimum(best, miss)
    return q1d, z_hit


@dataclass
class Command:
    """Joint targets [rad] and feed-forward speeds [rad/s] for one tick."""

    targets: dict
    velocities: dict


class BallController:
    """The knock-and-close controller; see the module docstring.

    Parameters
    ----------
    p : Params
        The parameters the prediction uses (the simulator's tip radius and effective mass).
    plan : Plan
        q1d over D.
    accel, coast : float
        Run-up acceleration [rad/s^2] and time at speed before the hit [s].
    close_delay : float
        Time after the planned contact at which the fingers close [s].
    knock : bool
        False for a passive catch: no knock; both side fingers wait upright
        (:data:`PASSIVE_POSTURE`, :data:`WAIT_POSTURE`) and close when the ball centre is
        below the fingertips.
    planar : bool
        True holds R's and L's base joints at 0; False turns them toward the ball's
        measured offset across the catch plane (the whole hand, the module docstring).
    """

    def __init__(self, p: Params, plan: Plan, accel: float = 1000.0, coast: float = 0.010,
                 close_delay: float = 0.003, knock: bool = True, planar: bool = True):
        self.planar = planar
        #: the ball's last measured position in the palm's plane [m] (the whole hand)
        self.x_meas, self.y_meas = 0.0, 0.0
        self.p = p
        self.plan = plan
        self.accel = accel
        self.coast = coast
        self.close_delay = close_delay
        self.knock = knock
        self.runup: RunUp | None = None
        self.phase = "wait"
        self.fallback_ticks = 0
        #: the current run-up is the reach edge's (:meth:`Plan.edge_at`)
        self.at_edge = False
        self.last_D = math.nan
        self.close_time: float | None = None

    @property
    def ready_posture(self) -> dict:
        if not self.knock:
            return {**PASSIVE_POSTURE, **WAIT_POSTURE, **PARK_POSTURE}
        return {"R_base": 0.0, "R_root": self.initial_q1(), "R_tip": math.pi / 2,
                **WAIT_POSTURE, **PARK_POSTURE}

    def initial_q1(self) -> float:
        """Where R waits: the run-up start for the plan at the table's centre."""
        reached = self.plan.q1d_reached
        if not self.knock or reached.size == 0:
            return math.radians(-60.0)
        q1d = float(reached[reached.size // 2])
        return q1d - RunUp(q1d, 0.0, self.p.finger.speed, self.accel, self.coast).angle

    def _replan(self, t: float, est) -> None:
        pos, _ = est.at(t)
        self.last_D = -float(pos[0])
        found = self.plan.lookup(self.last_D)
        if found is None:
            return
        q1d, z_hit = found
        t_hit = est.time_at_height(z_hit)
        if math.isnan(t_hit):
            return
        self.runup = RunUp(q1d, t_hit, self.p.finger.speed, self.accel, self.coast)
        self.at_edge = self.plan.edge_at(self.last_D)

    def command(self, t: float, q1: float, est, dt: float) -> Command:
        """The command for the tick starting at ``t`` [s], given the measured root angle
        ``q1`` [rad] and the latest vision estimate (None before the ball is seen)."""
        cmd = self._planar_command(t, q1, est, dt)
        if self.planar:
            return cmd
        return Command({**cmd.targets, **self._bases(t, est)}, cmd.velocities)

    def _planar_command(self, t: float, q1: float, est, dt: float) -> Command:
        hold = {"R_tip": math.pi / 2, **WAIT_POSTURE, **PARK_POSTURE}
        if self.phase == "close":
            return Command({**CLOSED_POSTURE, **PARK_POSTURE}, {})
        if not self.knock:
            # passive: both fingers wait upright, as L does, and close once the ball
            # centre is below the fingertips' height
            if est is not None:
                pos, _ = est.at(t)
                if pos[2] <= self.p.finger.l1 + self.p.finger.l2:
                    self.phase = "close"
                    self.close_time = t
            return Command({**PASSIVE_POSTURE, **WAIT_POSTURE, **PARK_POSTURE}, {})
        if est is not None and (self.runup is None or t < self.runup.t_hit - 0.002):
            self._replan(t, est)
        ru = self.runup
        if ru is None:
            return Command({"R_root": self.initial_q1(), **hold}, {})
        if t >= ru.t_hit + self.close_delay:
            self.phase = "close"
            return Command({**CLOSED_POSTURE, **PARK_POSTURE}, {})
        q_next, v_next = ru.at(t + dt)
        self.phase = "runup" if t >= ru.t_start else "ready"
        q_cmd = q_next
        if est is not None and t >= ru.t_start:
            q_cmd = self._eq5(t, q1, est, q_next, dt)
        return Command({"R_root": q_cmd, **hold}, {"R_root": v_next})

    def _eq5(self, t: float, q1: float, est, q_next: float, dt: float) -> float:
        f, R = self.p.finger, self.p.ball.radius + self.p.finger.tip_radius
        root = np.array([-f.base, 0.0])
        now, _ = est.at(t)
        nxt, _ = est.at(t + dt)
        r_now = np.array([now[0], now[2]]) - root
        r_next = np.array([nxt[0], nxt[2]]) - root
        rc = vc.root(q1, r_now, f.l1, f.l2, R)
        if abs(float(rc.J)) < vc.EPSILON:
            self.fallback_ticks += 1
            return q_next
        d_ref = float(vc.root(q_next, r_next, f.l1, f.l2, R).d)
        return float(vc.root_update(q1, r_now, d_ref, r_next - r_now, f.l1, f.l2, R))

    def _reaches(self, t: float, est) -> tuple[float, float]:
        """The horizontal reach [m] of the point of R and of L that meets the ball now:
        R's fingertip at the planned knock (then closed), L's link at the ball's height
        while it waits (then its closed fingertip)."""
        f = self.p.finger
        if self.phase == "close":
            return f.l2, f.l2
        q1d = self.runup.q1d if self.runup is not None else self.initial_q1()
        lean = WAIT_POSTURE["L_root"]
        height = float(est.at(t)[0][2]) if est is not None else f.l1 + f.l2
        height = min(max(height, 0.0), (f.l1 + f.l2) * math.cos(lean))
        return f.l1 * math.sin(q1d) + f.l2 * math.cos(q1d), height * math.tan(lean)

    def _bases(self, t: float, est) -> dict:
        """eq 5 for R_base and L_base toward the ball's offset across the plane."""
        hit = self.runup.t_hit if self.runup is not None else math.inf
        if est is not None and self.phase != "close" and t < hit:
            self.x_meas, self.y_meas = (float(v) for v in est.at(t)[0][:2])
        b = self.p.finger.base
        half = max(self.p.hand.pad_width / 2 - PAD_MARGIN, 0.0)
        out = {}
        for name, reach, mirror in zip(("R_base", "L_base"), self._reaches(t, est), (1.0, -1.0)):
            # the ball in the finger's own frame: x toward the centre, y across (L's turned)
            r_o = (b + mirror * self.x_meas, mirror * self.y_meas)
            target = float(vc.base_update(0.0, reach, r_o, (0.0, 0.0), half))
            out[name] = min(max(target, -BASE_TURN), BASE_TURN)
        return out
