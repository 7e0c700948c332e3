r"""The simulated world, whatever engine steps it: the interface and what every engine shares.

A :class:`World` is one trial's physics: the hand generated from the parameters
(:mod:`.hand`), the targets added to it, the joint servo, the 1 ms tick. Two engines
implement it, registered by name in :data:`.engines.ENGINES`:

* ``pybullet`` -- :class:`.bullet_world.BulletWorld`, Bullet's impulse solver with Newton
  restitution (the reference of every committed record);
* ``mujoco`` -- :class:`.mujoco_world.MujocoWorld`, MuJoCo's soft, regularized contacts
  with elliptic friction cones, calibrated to the same restitution and friction.

The episode loop, the controllers, the judgement and the records are the same code for
both: they see only the methods below.

Time: the vision/control tick is :data:`TICK` = 1 ms; physics advances in ``substeps``
steps of TICK / substeps each. Before every step the servo (:meth:`World._servo`) sets the
joint torques

.. math:: \tau = \mathrm{clip}(K_p (q_{ref} - q) + K_d (\dot q_{ref} - \dot q),
          \pm\tau_{max}),\quad K_p = I \omega^2,\ K_d = 2 I \omega,

critically damped at ``hand.servo_hz``, I the joint's diagonal mass-matrix entry at the
start posture. Orientations are quaternions (x, y, z, w), as pybullet writes them.
"""

from __future__ import annotations

import abc
import contextlib
import math
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np

from catchplan.params import Params

from .. import hand as hand_mod

#: Vision/control tick [s].
TICK = 1e-3
#: Default physics steps per tick: 16, a 62.5 us step as MuJoCo's (docs/engines.md: at 8
#: Bullet's knock is 1-3 deg off every impact model at alpha_d <= -20 deg, at 16 ``routh``
#: is within 1 deg of it at every referee case).
SUBSTEPS = 16


@dataclass(frozen=True)
class ServoPlan:
    """One tick's servo references (:meth:`World._servo_plan`): for the joints ``names``,
    the reference positions ``qr`` [rad] and speeds ``vr`` [rad/s] at each sub-step's start
    (arrays (substeps, joints)), the gains ``kp``, ``kd`` (joints); ``t`` the tick's start."""

    t: float
    names: list[str]
    qr: np.ndarray
    vr: np.ndarray
    kp: np.ndarray
    kd: np.ndarray


class Touch(NamedTuple):
    """One contact of a target with the hand, as the step that resolved it found it."""

    link: str  # the hand's link ("palm", "M_link2", ...)
    point: np.ndarray  # on the target's surface, world [m]
    force: float  # normal force [N]
    depth: float  # signed distance, <= 0 touching [m]
    normal: np.ndarray  # unit, world, from the hand into the target


class JointState(NamedTuple):
    """The hand's joints at one instant: names, positions [rad], speeds [rad/s]."""

    names: tuple[str, ...]
    q: np.ndarray
    qd: np.ndarray

    def of(self, name: str) -> tuple[float, float]:
        """The position and speed of joint ``name``."""
        i = self.names.index(name)
        return float(self.q[i]), float(self.qd[i])


@dataclass
class ContactTally:
    """What :meth:`World.step` keeps of a watched target's contacts while asked: each
    touching link's normal impulse on the target (normal force x sub-step) [N s], summed,
    its contact normal (:attr:`Touch.normal`) at the first sub-step it touched, and the
    hand's joints at that sub-step's start (:class:`JointState`, the posture and speeds
    the engine resolved the contact in)."""

    impulses: dict[str, float] = field(default_factory=dict)
    normals: dict[str, np.ndarray] = field(default_factory=dict)
    joints: dict[str, JointState] = field(default_factory=dict)

    def add(self, touch: Touch, dt: float, joints: JointState | None = None) -> None:
        self.impulses[touch.link] = self.impulses.get(touch.link, 0.0) + touch.force * dt
        self.normals.setdefault(touch.link, touch.normal)
        if joints is not None:
            self.joints.setdefault(touch.link, joints)


@dataclass(frozen=True)
class Body:
    """A rigid target as every engine builds it: its shape, its mass properties, its
    material against the hand, and where it starts. A target describes its own body
    (``validation.ball.body``, ``validation.cylinder.body``); an engine knows shapes, not
    targets.

    Parameters
    ----------
    shape : {"sphere", "cylinder"}
        The cylinder's axis is the body's local z.
    size : tuple of float
        ``(radius,)`` for a sphere, ``(radius, length)`` for a cylinder [m].
    mass : float
        [kg].
    inertia : tuple of float, shape (3,)
        The principal moments about the centre, along the local axes [kg m^2].
    restitution, friction : float
        The pair's coefficients with the hand (Newton's e, Coulomb's mu).
    position : tuple of float, shape (3,)
        The centre, world [m].
    orientation : tuple of float, shape (4,)
        A quaternion (x, y, z, w).
    velocity : tuple of float, shape (3,)
        The centre's, world [m/s]; it starts without spin.
    duration : float
        The pair's contact time [s] (``contact.duration``, ``cylinder.duration``): what a
        compliant engine's contact stiffness follows from (Bullet's contact is an impulse).
    """

    shape: str
    size: tuple[float, ...]
    mass: float
    inertia: tuple[float, float, float]
    restitution: float
    friction: float
    position: tuple[float, ...]
    orientation: tuple[float, ...] = (0.0, 0.0, 0.0, 1.0)
    velocity: tuple[float, ...] = (0.0, 0.0, 0.0)
    duration: float = 1e-3


#: The shapes a :class:`Body` may have, which every engine builds.
SHAPES = ("sphere", "cylinder")


def contact_times(p: Params) -> tuple[float, float]:
    """Every target's contact time with the fingertip [s]: ``contact.duration`` (the ball),
    ``cylinder.duration`` (a compliant engine's steps follow the shortest)."""
    return p.contact.duration, p.cylinder.duration


def check_durations(p: Params, engine: str, bounds: tuple[float, float]) -> None:
    """CatchplanError, in one line, where a target's contact time (``contact.duration``,
    ``cylinder.duration``) lies outside ``bounds`` [s] for ``engine`` (a compliant
    engine's steps follow the shortest)."""
    from catchplan.errors import CatchplanError

    lo, hi = bounds
    for key, t in zip(("contact.duration", "cylinder.duration"), contact_times(p)):
        if not lo <= t <= hi:
            raise CatchplanError(f"--engine {engine} simulates contact times of "
                                 f"{lo * 1e3:g}-{hi * 1e3:g} ms; {key}={t:g} s is outside")


def quaternion_matrix(q) -> np.ndarray:
    """The rotation matrix (3, 3) of the unit quaternion ``q`` = (x, y, z, w)."""
    x, y, z, w = (float(v) for v in q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def quaternion_from_euler(rpy) -> np.ndarray:
    """The quaternion (x, y, z, w) of the fixed-axis rotations roll about x, then pitch
    about y, then yaw about z (pybullet's ``getQuaternionFromEuler``)."""
    r, p, y = (0.5 * float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


class World(abc.ABC):
    """One trial's physics (see the module docstring): the hand at rest in its initial
    posture, and the servo. Subclasses are the engines.

    Parameters
    ----------
    p : Params
        Parameter set; the hand is generated from its ``finger.*`` and ``hand.*`` groups.
    substeps : int
        Physics steps per 1 ms tick.
    """

    #: The engine's registered name (:meth:`.engines.Engine.open` sets it; a world built
    #: directly from its class has none).
    engine: str = ""
    #: Whether the engine can open a window to watch a trial in (``--gui``).
    can_show: ClassVar[bool] = False
    #: Whether it renders any :class:`.vision.Camera` (the filmstrips' too), or only the
    #: two vision heads.
    can_film: ClassVar[bool] = False

    def __init__(self, p: Params, substeps: int = SUBSTEPS):
        self.p = p
        self.substeps = int(substeps)
        self.dt = TICK / self.substeps
        self.spec = hand_mod.spec_from(p)
        self.t = 0.0
        self.ticks = 0
        self._ref: dict[str, tuple[str, float, float, float]] = {}
        self._gains: dict[str, tuple[float, float]] = {}
        self._plan: ServoPlan | None = None

    @classmethod
    def default_substeps(cls, p: Params) -> int:
        """Physics steps per tick unless told: :data:`SUBSTEPS`."""
        return SUBSTEPS

    @classmethod
    @abc.abstractmethod
    def require(cls) -> None:
        """CatchplanError, in one line saying what to install, where the engine's package
        is missing (the engines import theirs only when asked)."""

    @classmethod
    def check_params(cls, p: Params) -> None:
        """CatchplanError, in one line, for parameters this engine cannot simulate (an
        engine that simulates every parameter set keeps this)."""
        return None

    @classmethod
    def render_unavailable(cls) -> str | None:
        """Why the cameras cannot render in this engine here (one line), or None."""
        return None

    # --- what an engine implements -------------------------------------------------------

    @abc.abstractmethod
    def set_gravity(self, g) -> None:
        """Set gravity (world, m/s^2): the hold test turns it (:class:`.judge.HoldTest`)."""

    @abc.abstractmethod
    def add_body(self, body: Body) -> int:
        """Add a target described by ``body`` (:class:`Body`); its id."""

    @abc.abstractmethod
    def add_plate(self, position, half_extents=(0.1, 0.1, 0.01)) -> int:
        """A fixed box of the hand's material (for calibrating contact pairs)."""

    @abc.abstractmethod
    def body_state(self, body: int):
        """Position, quaternion (x, y, z, w), linear and angular velocity of a target
        (world frame, numpy arrays)."""

    @abc.abstractmethod
    def set_body_state(self, body: int, position, velocity, angular_velocity) -> None:
        """Put a target at ``position`` [m] moving at ``velocity`` [m/s] and turning at
        ``angular_velocity`` [rad/s] (world frame, as :meth:`body_state` reads them), its
        orientation kept: what a probe changes mid-trial."""

    @abc.abstractmethod
    def joint_state(self, names=hand_mod.JOINTS) -> tuple[np.ndarray, np.ndarray]:
        """Positions [rad] and velocities [rad/s] of the named joints."""

    @abc.abstractmethod
    def set_joint(self, name: str, q: float) -> None:
        """Put one joint at ``q`` at rest."""

    @abc.abstractmethod
    def mass_matrix(self, q) -> np.ndarray:
        """The hand's joint-space mass matrix (8, 8) [kg m^2] at the joint angles ``q``
        (:data:`.hand.JOINTS` order), leaving the world's state as it is."""

    @abc.abstractmethod
    def tip_jacobian(self, finger: str, q) -> np.ndarray:
        """The fingertip point's linear Jacobian (3, 8) [m/rad] at the joint angles ``q``."""

    @abc.abstractmethod
    def tip_point(self, finger: str) -> np.ndarray:
        """World position of the fingertip point (the tip sphere's centre)."""

    @abc.abstractmethod
    def _apply_torques(self, plan: ServoPlan, tau: np.ndarray) -> None:
        """Joint torques [N m] of ``plan.names`` for the next physics step (what
        :meth:`_servo` hands the engine)."""

    def _servo_state(self, plan: ServoPlan) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of ``plan.names`` now (an engine may read them faster)."""
        return self.joint_state(plan.names)

    @abc.abstractmethod
    def physics_step(self) -> None:
        """One physics step of ``dt``."""

    @abc.abstractmethod
    def touching(self, body: int) -> list[Touch]:
        """The contacts of ``body`` with the hand that touch after the last physics step
        (:class:`Touch`, penetration <= 0)."""

    @abc.abstractmethod
    def render(self, cam) -> np.ndarray:
        """The camera's RGB image (height, width, 3) uint8 (:class:`.vision.Camera`)."""

    @abc.abstractmethod
    def close(self) -> None:
        """Release the engine."""

    def _quiet(self):
        """A context kept around the physics steps (pybullet's keeps its prints away)."""
        return contextlib.nullcontext()

    def rotation(self, orn) -> np.ndarray:
        """The rotation matrix (3, 3) of a quaternion (x, y, z, w)."""
        return quaternion_matrix(orn)

    def quaternion_from_euler(self, rpy) -> np.ndarray:
        """:func:`quaternion_from_euler` (an engine may use its own, to the bit)."""
        return quaternion_from_euler(rpy)

    # --- shared --------------------------------------------------------------------------

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def reset_joints(self, q: dict[str, float]) -> None:
        """Put joints at ``q`` at rest, each servoed to stay there until it is driven: no
        joint put anywhere is left without its servo (a joint no command names would
        otherwise swing free -- the knock's striker's base joint did, until the hold test
        turned the ball out of the plane)."""
        for name, v in q.items():
            self.set_joint(name, v)
            self._ref[name] = ("goto", float(v), float(v), self.t)
        self._plan = None

    def servoed(self) -> list[str]:
        """The joints that have a servo reference now, in the order they got one."""
        return list(self._ref)

    def release(self, names) -> None:
        """Leave the joints ``names`` without a servo: they swing free until a command
        names them (an experiment's; :meth:`reset_joints` servoes every joint it puts
        anywhere)."""
        for name in names:
            self._ref.pop(name, None)
        self._plan = None

    def tip_velocity(self, finger: str) -> np.ndarray:
        """World velocity [m/s] of the fingertip point: the tip Jacobian times the joint
        speeds."""
        q, qd = self.joint_state()
        return self.tip_jacobian(finger, q) @ qd

    def effective_mass(self, finger: str, q: dict[str, float], direction) -> float:
        r"""Mass [kg] felt at the fingertip point along ``direction`` (world), from the
        engine's joint-space mass matrix M and the tip Jacobian J:
        :math:`1 / (n^T J M^{-1} J^T n)`, at the joint angles ``q`` (others at their
        current values)."""
        cur, _ = self.joint_state()
        qs = [q.get(n, v) for n, v in zip(hand_mod.JOINTS, cur)]
        M = self.mass_matrix(qs)
        J = self.tip_jacobian(finger, qs)
        n = np.asarray(direction, float)
        n = n / np.linalg.norm(n)
        w = J.T @ n
        return float(1.0 / (w @ np.linalg.solve(M, w)))

    def contacts(self, body: int) -> list[Touch]:
        """Touching contacts of ``body`` with the hand (:class:`Touch`)."""
        return self.touching(body)

    def drive(self, targets: dict[str, float], velocities: dict[str, float] | None = None,
              at: float | None = None) -> None:
        """Servo the named joints: each follows its reference with the joint servo of
        :meth:`_servo` (PD on the reference, torque clipped to the actuator's limit).

        With a feed-forward speed in ``velocities`` the reference is the moving point
        ``targets[name] + v (t - at)`` (a trajectory sampled each tick; ``at``, default now,
        is the time the sample belongs to); without one it moves toward ``targets[name]``
        at no more than ``spec.max_speed`` (a posture).
        """
        velocities = velocities or {}
        at = self.t if at is None else float(at)
        self._plan = None
        for name, q in targets.items():
            if name in velocities:
                self._ref[name] = ("track", float(q), float(velocities[name]), at)
            else:
                old = self._ref.get(name)
                start = self._ref_position(name, self.t) if old else self.joint_state([name])[0][0]
                self._ref[name] = ("goto", float(q), float(start), self.t)

    def _ref_position(self, name: str, t: float) -> float:
        kind, a, b, t0 = self._ref[name]
        if kind == "track":
            return a + b * (t - t0)
        step = self.spec.max_speed * (t - t0)
        return b + max(-step, min(step, a - b))

    def _ref_velocity(self, name: str, t: float) -> float:
        kind, a, b, t0 = self._ref[name]
        if kind == "track":
            return b
        if abs(a - self._ref_position(name, t)) < 1e-12:
            return 0.0
        return math.copysign(self.spec.max_speed, a - b)

    def _servo_plan(self) -> ServoPlan:
        """The servo's references for every sub-step of this tick, as arrays (sub-step,
        joint): the law of :meth:`_ref_position` and :meth:`_ref_velocity`, vectorized
        (a test holds them equal)."""
        names = list(self._ref)
        refs = [self._ref[n] for n in names]
        track = np.array([r[0] == "track" for r in refs])
        a, b, t0 = (np.array([r[i] for r in refs]) for i in (1, 2, 3))
        ts = (self.t + np.arange(self.substeps) * self.dt)[:, None]
        vmax = self.spec.max_speed
        step = vmax * (ts - t0)
        goto_q = b + np.maximum(-step, np.minimum(step, a - b))
        qr = np.where(track, a + b * (ts - t0), goto_q)
        goto_v = np.where(np.abs(a - goto_q) < 1e-12, 0.0, np.copysign(vmax, a - b))
        vr = np.where(track, b, goto_v)
        kp = np.array([self._gains[n][0] for n in names])
        kd = np.array([self._gains[n][1] for n in names])
        return ServoPlan(self.t, names, qr, vr, kp, kd)

    def _servo(self, k: int) -> JointState | None:
        """Joint torques of the servo (module docstring) for this tick's sub-step ``k``;
        the state of the servoed joints it read (None: no joint is servoed)."""
        if not self._ref:
            return None
        plan = self._plan
        if plan is None or plan.t != self.t:
            plan = self._plan = self._servo_plan()
        q, v = self._servo_state(plan)
        lim = self.spec.hand.torque_limit
        u = plan.kp * (plan.qr[k] - q) + plan.kd * (plan.vr[k] - v)
        self._apply_torques(plan, np.minimum(np.maximum(u, -lim, out=u), lim, out=u))
        return JointState(tuple(plan.names), q, v)

    def _init_servo(self) -> None:
        """The servo's gains, from the mass matrix at the posture the hand starts in."""
        q, _ = self.joint_state()
        M = self.mass_matrix(q.tolist())
        w = 2 * math.pi * self.spec.hand.servo_hz
        self._gains = {n: (M[i, i] * w * w, 2 * M[i, i] * w) for i, n in enumerate(hand_mod.JOINTS)}
        self._ref = {}

    def step(self, watch: int | None = None,
             tally: ContactTally | None = None) -> list[tuple[float, str]]:
        """Advance one tick (``substeps`` physics steps).

        With ``watch`` a target body, returns the (time, link name) of every sub-step
        that found that body touching the hand, its time the sub-step's start: both engines
        find a contact in the posture the step began in and resolve it there (Bullet's
        collision pass and MuJoCo's ``mj_forward`` run before the step integrates; a test
        holds the reported penetration equal to the gap before the step). A 1 ms knock can
        begin and end inside one tick. With ``tally`` too, adds each touch to it
        (:class:`ContactTally`: impulses, first normals, the joints at the first touch).
        """
        touches = []
        with self._quiet():
            for k in range(self.substeps):
                joints = self._servo(k)
                if tally is not None and joints is None:
                    q, qd = self.joint_state()
                    joints = JointState(tuple(hand_mod.JOINTS), q, qd)
                self.physics_step()
                if watch is not None:
                    t = self.ticks * TICK + k * self.dt
                    for touch in self.touching(watch):
                        touches.append((t, touch.link))
                        if tally is not None:
                            tally.add(touch, self.dt, joints)
        self.ticks += 1
        self.t = self.ticks * TICK
        return touches
