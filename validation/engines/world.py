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
    """One tick's servo references (:meth:`World._servo_plan`).

    Parameters
    ----------
    t : float
        The tick's start [s].
    names : list of str
        The servoed joints.
    qr : numpy.ndarray
        Reference positions [rad] at each sub-step's start, shape (substeps, joints).
    vr : numpy.ndarray
        Reference speeds [rad/s], shape (substeps, joints).
    kp, kd : numpy.ndarray
        The gains [N m/rad], [N m s/rad], shape (joints,).
    """

    t: float
    names: list[str]
    qr: np.ndarray
    vr: np.ndarray
    kp: np.ndarray
    kd: np.ndarray


class Touch(NamedTuple):
    """One contact of a target with the hand, as the step that resolved it found it.

    Parameters
    ----------
    link : str
        The hand's link (``"palm"``, ``"M_link2"``, ...).
    point : numpy.ndarray
        The contact point on the target's surface, world [m], shape (3,).
    force : float
        The normal force [N].
    depth : float
        The signed distance [m], <= 0 touching.
    normal : numpy.ndarray
        Unit, world, from the hand into the target, shape (3,).
    """

    link: str  # the hand's link ("palm", "M_link2", ...)
    point: np.ndarray  # on the target's surface, world [m]
    force: float  # normal force [N]
    depth: float  # signed distance, <= 0 touching [m]
    normal: np.ndarray  # unit, world, from the hand into the target


class JointState(NamedTuple):
    """The hand's joints at one instant.

    Parameters
    ----------
    names : tuple of str
        The joints, in the order of ``q`` and ``qd``.
    q : numpy.ndarray
        Positions [rad], shape (n,).
    qd : numpy.ndarray
        Speeds [rad/s], shape (n,).
    """

    names: tuple[str, ...]
    q: np.ndarray
    qd: np.ndarray

    def of(self, name: str) -> tuple[float, float]:
        """The position and speed of one joint.

        Parameters
        ----------
        name : str
            One of :attr:`names`.

        Returns
        -------
        q, qd : float
            [rad], [rad/s].
        """
        i = self.names.index(name)
        return float(self.q[i]), float(self.qd[i])


@dataclass
class ContactTally:
    """What :meth:`World.step` keeps of a watched target's contacts while asked.

    Parameters
    ----------
    impulses : dict of str to float
        Each touching link's normal impulse on the target (normal force x sub-step),
        summed [N s].
    normals : dict of str to numpy.ndarray
        Each link's contact normal (:attr:`Touch.normal`) at the first sub-step it touched.
    joints : dict of str to JointState
        The hand's joints at that sub-step's start (the posture and speeds the engine
        resolved the contact in).
    """

    impulses: dict[str, float] = field(default_factory=dict)
    normals: dict[str, np.ndarray] = field(default_factory=dict)
    joints: dict[str, JointState] = field(default_factory=dict)

    def add(self, touch: Touch, dt: float, joints: JointState | None = None) -> None:
        """Add one touch.

        Parameters
        ----------
        touch : Touch
            The contact.
        dt : float
            The sub-step it lasted [s].
        joints : JointState, optional
            The hand's joints at the sub-step's start.
        """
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
    """Every target's contact time with the fingertip; a compliant engine's steps follow the
    shortest.

    Parameters
    ----------
    p : Params
        The parameter set.

    Returns
    -------
    (float, float)
        ``contact.duration`` (the ball) and ``cylinder.duration`` [s].
    """
    return p.contact.duration, p.cylinder.duration


def check_durations(p: Params, engine: str, bounds: tuple[float, float]) -> None:
    """Refuse, in one line, a target's contact time outside what an engine simulates.

    Parameters
    ----------
    p : Params
        The parameter set (``contact.duration``, ``cylinder.duration``).
    engine : str
        The engine's name, for the message.
    bounds : (float, float)
        The contact times it simulates [s].

    Raises
    ------
    CatchplanError
        Where one lies outside ``bounds``.
    """
    from catchplan.errors import CatchplanError

    lo, hi = bounds
    for key, t in zip(("contact.duration", "cylinder.duration"), contact_times(p)):
        if not lo <= t <= hi:
            raise CatchplanError(f"--engine {engine} simulates contact times of "
                                 f"{lo * 1e3:g}-{hi * 1e3:g} ms; {key}={t:g} s is outside")


def quaternion_matrix(q) -> np.ndarray:
    """The rotation matrix of a unit quaternion.

    Parameters
    ----------
    q : array_like
        (x, y, z, w), shape (4,).

    Returns
    -------
    numpy.ndarray
        Shape (3, 3).
    """
    x, y, z, w = (float(v) for v in q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def quaternion_from_euler(rpy) -> np.ndarray:
    """The quaternion of fixed-axis rotations: roll about x, then pitch about y, then yaw
    about z (pybullet's ``getQuaternionFromEuler``).

    Parameters
    ----------
    rpy : array_like
        Roll, pitch, yaw [rad], shape (3,).

    Returns
    -------
    numpy.ndarray
        (x, y, z, w), shape (4,).
    """
    r, p, y = (0.5 * float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy])


class World(abc.ABC):
    """One trial's physics: the hand at rest in its initial posture, and the servo.

    Subclasses are the engines (see the module docstring); the episode, the controllers
    and the judgement see only the methods here.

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
        """Physics steps per tick unless told.

        Parameters
        ----------
        p : Params
            The parameter set (an engine may need more steps for a short contact).

        Returns
        -------
        int
            Here :data:`SUBSTEPS`.
        """
        return SUBSTEPS

    @classmethod
    @abc.abstractmethod
    def require(cls) -> None:
        """Refuse, in one line saying what to install, where the engine's package is missing.

        The engines import theirs only when asked.

        Raises
        ------
        CatchplanError
            Where the package cannot be imported.
        """

    @classmethod
    def check_params(cls, p: Params) -> None:
        """Refuse, in one line, parameters this engine cannot simulate.

        Parameters
        ----------
        p : Params
            The parameter set.

        Raises
        ------
        CatchplanError
            What cannot be simulated (an engine that simulates every set keeps this default).
        """
        return None

    @classmethod
    def render_unavailable(cls) -> str | None:
        """Why the cameras cannot render in this engine here.

        Returns
        -------
        str or None
            One line, or None where they can.
        """
        return None

    # --- what an engine implements -------------------------------------------------------

    @abc.abstractmethod
    def set_gravity(self, g) -> None:
        """Set gravity: the hold test turns it (:class:`.judge.HoldTest`).

        Parameters
        ----------
        g : array_like
            Gravity, world [m/s^2], shape (3,).
        """

    @abc.abstractmethod
    def add_body(self, body: Body) -> int:
        """Add a target.

        Parameters
        ----------
        body : Body
            Its shape, mass properties, material and initial state.

        Returns
        -------
        int
            Its id.
        """

    @abc.abstractmethod
    def add_plate(self, position, half_extents=(0.1, 0.1, 0.01)) -> int:
        """Add a fixed box of the hand's material (for calibrating contact pairs).

        Parameters
        ----------
        position : array_like
            Its centre, world [m], shape (3,).
        half_extents : array_like
            Its half sizes [m], shape (3,).

        Returns
        -------
        int
            Its id.
        """

    @abc.abstractmethod
    def body_state(self, body: int):
        """A target's state, world frame.

        Parameters
        ----------
        body : int
            A target's id (:meth:`add_body`).

        Returns
        -------
        position : numpy.ndarray
            [m], shape (3,).
        orientation : numpy.ndarray
            Quaternion (x, y, z, w), shape (4,).
        velocity : numpy.ndarray
            [m/s], shape (3,).
        angular_velocity : numpy.ndarray
            [rad/s], shape (3,).
        """

    @abc.abstractmethod
    def set_body_state(self, body: int, position, velocity, angular_velocity) -> None:
        """Put a target somewhere, moving, its orientation kept: what a probe changes mid-trial.

        Parameters
        ----------
        body : int
            A target's id (:meth:`add_body`).
        position : array_like
            [m], world, shape (3,).
        velocity : array_like
            [m/s], world, shape (3,).
        angular_velocity : array_like
            [rad/s], world, shape (3,).
        """

    @abc.abstractmethod
    def joint_state(self, names=hand_mod.JOINTS) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of the named joints.

        Parameters
        ----------
        names : sequence of str
            Joints (default all eight, :data:`.hand.JOINTS`).

        Returns
        -------
        q : numpy.ndarray
            [rad], shape (n,).
        qd : numpy.ndarray
            [rad/s], shape (n,).
        """

    @abc.abstractmethod
    def set_joint(self, name: str, q: float) -> None:
        """Put one joint at an angle, at rest.

        Parameters
        ----------
        name : str
            The joint (:data:`.hand.JOINTS`).
        q : float
            Its angle [rad].
        """

    @abc.abstractmethod
    def mass_matrix(self, q) -> np.ndarray:
        """The hand's joint-space mass matrix, leaving the world's state as it is.

        Parameters
        ----------
        q : sequence of float
            The joint angles [rad], shape (8,), :data:`.hand.JOINTS` order.

        Returns
        -------
        numpy.ndarray
            M(q) [kg m^2], shape (8, 8).
        """

    @abc.abstractmethod
    def tip_jacobian(self, finger: str, q) -> np.ndarray:
        """The fingertip point's linear Jacobian.

        Parameters
        ----------
        finger : str
            ``"R"``, ``"L"`` or ``"M"``.
        q : sequence of float
            The joint angles [rad], shape (8,), :data:`.hand.JOINTS` order.

        Returns
        -------
        numpy.ndarray
            J(q) [m/rad], shape (3, 8).
        """

    @abc.abstractmethod
    def tip_point(self, finger: str) -> np.ndarray:
        """The fingertip point (the tip sphere's centre) now.

        Parameters
        ----------
        finger : str
            ``"R"``, ``"L"`` or ``"M"``.

        Returns
        -------
        numpy.ndarray
            World position [m], shape (3,).
        """

    @abc.abstractmethod
    def _apply_torques(self, plan: ServoPlan, tau: np.ndarray) -> None:
        """Joint torques [N m] of ``plan.names`` for the next physics step (what
        :meth:`_servo` hands the engine)."""

    def _servo_state(self, plan: ServoPlan) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of ``plan.names`` now (an engine may read them faster)."""
        return self.joint_state(plan.names)

    @abc.abstractmethod
    def physics_step(self) -> None:
        """Advance one physics step of ``dt`` = TICK / substeps."""

    @abc.abstractmethod
    def touching(self, body: int) -> list[Touch]:
        """The contacts of a target with the hand that touch after the last physics step.

        Parameters
        ----------
        body : int
            A target's id (:meth:`add_body`).

        Returns
        -------
        list of Touch
            Penetration <= 0 only.
        """

    @abc.abstractmethod
    def render(self, cam) -> np.ndarray:
        """A camera's image.

        Parameters
        ----------
        cam : catchplan.validation.vision.Camera
            The camera.

        Returns
        -------
        numpy.ndarray
            RGB, uint8, shape (height, width, 3).
        """

    @abc.abstractmethod
    def close(self) -> None:
        """Release the engine."""

    def _quiet(self):
        """A context kept around the physics steps (pybullet's keeps its prints away)."""
        return contextlib.nullcontext()

    def rotation(self, orn) -> np.ndarray:
        """The rotation matrix of a quaternion.

        Parameters
        ----------
        orn : array_like
            (x, y, z, w), shape (4,).

        Returns
        -------
        numpy.ndarray
            Shape (3, 3).
        """
        return quaternion_matrix(orn)

    def quaternion_from_euler(self, rpy) -> np.ndarray:
        """:func:`quaternion_from_euler` (an engine may use its own, to the bit).

        Parameters
        ----------
        rpy : array_like
            Roll, pitch, yaw [rad], shape (3,).

        Returns
        -------
        numpy.ndarray
            (x, y, z, w), shape (4,).
        """
        return quaternion_from_euler(rpy)

    # --- shared --------------------------------------------------------------------------

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def reset_joints(self, q: dict[str, float]) -> None:
        """Put joints at angles, at rest, each servoed to stay there until it is driven.

        No joint put anywhere is left without its servo (a joint no command names would
        otherwise swing free).

        Parameters
        ----------
        q : dict of str to float
            Angle [rad] by joint.
        """
        for name, v in q.items():
            self.set_joint(name, v)
            self._ref[name] = ("goto", float(v), float(v), self.t)
        self._plan = None

    def servoed(self) -> list[str]:
        """The joints that have a servo reference now.

        Returns
        -------
        list of str
            In the order they got one.
        """
        return list(self._ref)

    def release(self, names) -> None:
        """Leave joints without a servo: they swing free until a command names them.

        Parameters
        ----------
        names : iterable of str
            The joints.
        """
        for name in names:
            self._ref.pop(name, None)
        self._plan = None

    def tip_velocity(self, finger: str) -> np.ndarray:
        """The fingertip point's velocity: the tip Jacobian times the joint speeds.

        Parameters
        ----------
        finger : str
            ``"R"``, ``"L"`` or ``"M"``.

        Returns
        -------
        numpy.ndarray
            World velocity [m/s], shape (3,).
        """
        q, qd = self.joint_state()
        return self.tip_jacobian(finger, q) @ qd

    def effective_mass(self, finger: str, q: dict[str, float], direction) -> float:
        """The mass felt at the fingertip point along a direction.

        From the engine's joint-space mass matrix M and the tip Jacobian J:
        :math:`m = 1 / (n^T J M^{-1} J^T n)`.

        Parameters
        ----------
        finger : str
            ``"R"``, ``"L"`` or ``"M"``.
        q : dict of str to float
            Joint angles [rad] by name; the others at their current values.
        direction : array_like
            The direction n, world, shape (3,) (normalized here).

        Returns
        -------
        float
            m [kg].
        """
        cur, _ = self.joint_state()
        qs = [q.get(n, v) for n, v in zip(hand_mod.JOINTS, cur)]
        M = self.mass_matrix(qs)
        J = self.tip_jacobian(finger, qs)
        n = np.asarray(direction, float)
        n = n / np.linalg.norm(n)
        w = J.T @ n
        return float(1.0 / (w @ np.linalg.solve(M, w)))

    def contacts(self, body: int) -> list[Touch]:
        """The touching contacts of a target with the hand.

        Parameters
        ----------
        body : int
            A target's id (:meth:`add_body`).

        Returns
        -------
        list of Touch
            As :meth:`touching`.
        """
        return self.touching(body)

    def drive(self, targets: dict[str, float], velocities: dict[str, float] | None = None,
              at: float | None = None) -> None:
        """Servo the named joints: each follows its reference with the joint servo.

        The servo is :meth:`_servo`'s: PD on the reference, the torque clipped to the
        actuator's limit. With a feed-forward speed in ``velocities`` the reference is the
        moving point ``targets[name] + v (t - at)`` (a trajectory sampled each tick); without
        one it moves toward ``targets[name]`` at no more than ``spec.max_speed`` (a posture).

        Parameters
        ----------
        targets : dict of str to float
            Reference angle [rad] by joint.
        velocities : dict of str to float, optional
            Feed-forward speed [rad/s] by joint.
        at : float, optional
            The time [s] the sample belongs to (default now).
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

    def _tick_plan(self) -> ServoPlan:
        """This tick's :class:`ServoPlan`, made at the tick's first sub-step."""
        plan = self._plan
        if plan is None or plan.t != self.t:
            plan = self._plan = self._servo_plan()
        return plan

    def _servo(self, k: int, keep: bool = True) -> JointState | None:
        """Joint torques of the servo (module docstring) for this tick's sub-step ``k``;
        the state of the servoed joints it read (None: no joint is servoed).

        ``keep`` False: the caller does not need the state (an engine may then skip
        building it)."""
        if not self._ref:
            return None
        plan = self._tick_plan()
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

        Both engines find a contact in the posture the step began in and resolve it there
        (Bullet's collision pass and MuJoCo's ``mj_forward`` run before the step integrates; a
        test holds the reported penetration equal to the gap before the step). A 1 ms knock can
        begin and end inside one tick.

        Parameters
        ----------
        watch : int, optional
            A target whose contacts with the hand are reported.
        tally : ContactTally, optional
            Where each touch of ``watch`` is added (impulses, first normals, the joints at the
            first touch).

        Returns
        -------
        list of (float, str)
            The (time [s], link name) of every sub-step that found ``watch`` touching the hand,
            the time the sub-step's start; empty without ``watch``.
        """
        touches = []
        with self._quiet():
            for k in range(self.substeps):
                joints = self._servo(k, keep=tally is not None)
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
