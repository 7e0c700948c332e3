"""The pybullet engine of :class:`.world.World`: settings that keep restitution, the hand, the targets.

One :class:`BulletWorld` per trial: it is built from nothing (``resetSimulation`` and a fresh
load), so that a seed gives the same record every time (docs/engines.md, "Simulator
facts": determinism holds after a rebuild, not after ``restoreState``).

Time: physics advances in ``substeps`` explicit steps of TICK / substeps each
(``stepSimulation`` called that many times, ``numSubSteps`` left at 0). That keeps a
motor's ``force`` the torque it says: with pybullet's own ``numSubSteps`` the motor
impulse is applied per sub-step and a 3 N m limit acted like ~30 N m in a probe
(``tests/validation/test_world.py`` measures it).

Materials: Bullet combines a contact pair's restitution and friction by multiplying the
two bodies' values, so the hand has restitution 1 and friction 1 and each target carries
its pair's values (:class:`.world.Body`).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
from dataclasses import dataclass

import numpy as np

from catchplan.params import GRAVITY, Params

from .. import hand as hand_mod
from ..vision import TARGET_RGBA
from .world import SHAPES, SUBSTEPS, Body, ContactTally, JointState, ServoPlan, Touch, World


def _log_to_stderr() -> bool:
    return os.environ.get("CATCHPLAN_PYBULLET_LOG") == "stderr"


@contextlib.contextmanager
def _silenced(fd: int):
    """Point file descriptor ``fd`` at ``os.devnull`` for the duration (fd 1 at stderr
    instead when ``CATCHPLAN_PYBULLET_LOG=stderr``; fd 2 is then left alone)."""
    stream = sys.stdout if fd == 1 else sys.stderr
    try:
        stream.flush()
    except (ValueError, OSError, AttributeError):
        pass
    if fd == 2 and _log_to_stderr():
        yield
        return
    try:
        saved = os.dup(fd)
    except OSError:  # no such descriptor at all
        yield
        return
    try:
        os.dup2(2 if _log_to_stderr() else _devnull(), fd)
        yield
    finally:
        try:
            stream.flush()
        except (ValueError, OSError, AttributeError):
            pass
        os.dup2(saved, fd)
        os.close(saved)


_DEVNULL: list[int] = []


def _devnull() -> int:
    """A descriptor of ``os.devnull``, opened once a process (a tick silences the engine's
    stdout, and opening the file each time cost as much as the servo of a sub-step)."""
    if not _DEVNULL:
        _DEVNULL.append(os.open(os.devnull, os.O_WRONLY))
    return _DEVNULL[0]


def quiet_stdout():
    """Keep the process's C-level stdout (file descriptor 1) away from the user for the
    duration -- pybullet prints its ``b3Warning`` lines there, and stdout carries data --
    sending it to ``os.devnull``, or to stderr when ``CATCHPLAN_PYBULLET_LOG=stderr``."""
    return _silenced(1)


def import_pybullet():
    """pybullet, imported with its build banner (written to stderr) and anything it prints
    on stdout kept out of the user's streams."""
    try:
        with _silenced(1), _silenced(2):
            import pybullet
    except ImportError:
        from catchplan.errors import CatchplanError

        raise CatchplanError("the simulator needs pybullet, which is not installed: "
                             "pip install 'catchplan[sim]'") from None
    return pybullet


@dataclass(frozen=True)
class Materials:
    """Dynamics of the hand links (pair coefficients come from the target)."""

    restitution: float = 1.0
    friction: float = 1.0


def render_image(pb, client: int, cam) -> np.ndarray:
    """Camera ``cam``'s RGB image (height, width, 3) uint8 of pybullet client ``client``,
    from its TinyRenderer (the pixel convention :class:`..vision.Camera` assumes)."""
    _, _, rgba, _, _ = pb.getCameraImage(
        cam.width, cam.height, cam.view_matrix(), cam.projection_matrix(), shadow=0,
        renderer=pb.ER_TINY_RENDERER, flags=pb.ER_NO_SEGMENTATION_MASK, physicsClientId=client)
    return np.asarray(rgba, dtype=np.uint8).reshape(cam.height, cam.width, 4)[..., :3]


class BulletWorld(World):
    """A pybullet client with the hand loaded, at rest in its initial posture.

    Parameters
    ----------
    p : Params
        Parameter set; the hand is generated from its finger geometry.
    substeps : int
        Physics steps per 1 ms tick.
    gui : bool
        Open pybullet's GUI instead of DIRECT mode.
    """

    can_show = True
    can_film = True
    #: The palm's collision strips across x (:func:`.hand.palm_tiles`; 1: one box).
    PALM_TILES = 1

    @classmethod
    def require(cls) -> None:
        import_pybullet()

    @classmethod
    def check_params(cls, p: Params) -> None:
        """A rotor on the joint is refused: a URDF has no armature."""
        hand_mod.refuse_armature(hand_mod.spec_from(p))

    def __init__(self, p: Params, substeps: int = SUBSTEPS, gui: bool = False):
        super().__init__(p, substeps)
        self.pb = pb = import_pybullet()
        with quiet_stdout():
            self.client = pb.connect(pb.GUI if gui else pb.DIRECT)
        if self.client < 0:
            from catchplan.errors import CatchplanError

            raise CatchplanError("pybullet could not open its GUI (is there a display?); "
                                 "run without --gui" if gui else "pybullet could not connect")
        self.gui = gui
        self._wall0: float | None = None
        self._plan_lists: tuple | None = None
        self._build()

    # --- construction --------------------------------------------------------------------

    def _build(self) -> None:
        pb, c = self.pb, self.client
        with quiet_stdout():
            pb.resetSimulation(physicsClientId=c)
            pb.setPhysicsEngineParameter(
                fixedTimeStep=self.dt, numSubSteps=0, deterministicOverlappingPairs=1,
                restitutionVelocityThreshold=0.0, warmStartingFactor=0.0, useSplitImpulse=1,
                contactSlop=0.0, numSolverIterations=50, physicsClientId=c)
            pb.setGravity(0, 0, -GRAVITY, physicsClientId=c)
            with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as fh:
                fh.write(hand_mod.urdf(self.spec, self.PALM_TILES))
                path = fh.name
            try:
                self.hand = pb.loadURDF(path, basePosition=(0, 0, 0), useFixedBase=True,
                                        flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
            finally:
                os.unlink(path)
        self.joint = {}
        self.link = {}
        for j in range(pb.getNumJoints(self.hand, physicsClientId=c)):
            info = pb.getJointInfo(self.hand, j, physicsClientId=c)
            self.joint[info[1].decode()] = j
            self.link[info[12].decode()] = j
        self._link_names = {v: k for k, v in self.link.items()}
        self.joint_indices = [self.joint[n] for n in hand_mod.JOINTS]
        for j in [-1, *self.joint_indices]:
            self.hand_material(self.hand, j)
        # release the default velocity motors, so that every joint is driven only by us
        pb.setJointMotorControlArray(self.hand, self.joint_indices, pb.VELOCITY_CONTROL,
                                     forces=[0.0] * len(self.joint_indices), physicsClientId=c)
        self._init_servo()

    def hand_material(self, body: int, link: int) -> None:
        """Give one link the hand's material (:class:`.hand.Materials`): its restitution and
        friction, no rolling or spinning friction, no damping.

        Parameters
        ----------
        body : int
            The body's pybullet id.
        link : int
            Its link index (-1: the base).
        """
        m = Materials()
        self.pb.changeDynamics(body, link, restitution=m.restitution, lateralFriction=m.friction,
                               rollingFriction=0.0, spinningFriction=0.0,
                               contactProcessingThreshold=0.0, linearDamping=0.0,
                               angularDamping=0.0, jointDamping=0.0, physicsClientId=self.client)

    def add_plate(self, position, half_extents=(0.1, 0.1, 0.01)) -> int:
        """A fixed box of the hand's material (for calibrating contact pairs)."""
        pb, c = self.pb, self.client
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(half_extents), physicsClientId=c)
        body = pb.createMultiBody(0.0, col, -1, basePosition=list(position), physicsClientId=c)
        self.hand_material(body, -1)
        return body

    def close(self) -> None:
        if self.client is not None and self.client >= 0:
            with quiet_stdout():
                self.pb.disconnect(physicsClientId=self.client)
            self.client = -1

    def set_gravity(self, g) -> None:
        self.pb.setGravity(*map(float, g), physicsClientId=self.client)

    # --- targets -------------------------------------------------------------------------

    def add_body(self, body: Body) -> int:
        """A target of the :class:`.world.Body` it describes, with its pair's restitution and
        friction (the hand's are 1: Bullet multiplies the two)."""
        pb, c = self.pb, self.client
        if body.shape == "sphere":
            (r,) = body.size
            col = pb.createCollisionShape(pb.GEOM_SPHERE, radius=r, physicsClientId=c)
            vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=r, rgbaColor=TARGET_RGBA,
                                       physicsClientId=c)
        elif body.shape == "cylinder":
            r, length = body.size
            col = pb.createCollisionShape(pb.GEOM_CYLINDER, radius=r, height=length,
                                          physicsClientId=c)
            vis = pb.createVisualShape(pb.GEOM_CYLINDER, radius=r, length=length,
                                       rgbaColor=TARGET_RGBA, physicsClientId=c)
        else:
            raise ValueError(f"a body's shape is one of {', '.join(SHAPES)}, not {body.shape!r}")
        uid = pb.createMultiBody(body.mass, col, vis, basePosition=list(body.position),
                                 baseOrientation=list(body.orientation), physicsClientId=c)
        self._target_dynamics(uid, body.restitution, body.friction, body.inertia)
        pb.resetBaseVelocity(uid, list(body.velocity), [0, 0, 0], physicsClientId=c)
        return uid

    def _target_dynamics(self, body: int, e: float, mu: float, inertia) -> None:
        pb, c = self.pb, self.client
        pb.changeDynamics(body, -1, restitution=e, lateralFriction=mu, rollingFriction=0.0,
                          spinningFriction=0.0, contactProcessingThreshold=0.0,
                          linearDamping=0.0, angularDamping=0.0,
                          localInertiaDiagonal=list(inertia), physicsClientId=c)
        info = pb.getDynamicsInfo(body, -1, physicsClientId=c)
        got = dict(mass=info[0], friction=info[1], inertia=info[2], restitution=info[5])
        want = dict(friction=mu, restitution=e)
        for k, v in want.items():
            if not math.isclose(got[k], v, rel_tol=1e-6, abs_tol=1e-9):
                raise RuntimeError(f"pybullet dropped {k}={v} (reads back {got[k]})")
        if not np.allclose(got["inertia"], inertia, rtol=1e-6):
            raise RuntimeError(f"pybullet dropped the inertia {inertia} (reads back {got['inertia']})")
    # --- state ---------------------------------------------------------------------------

    def joint_state(self, names=hand_mod.JOINTS) -> tuple[np.ndarray, np.ndarray]:
        idx = [self.joint[n] for n in names]
        st = self.pb.getJointStates(self.hand, idx, physicsClientId=self.client)
        return np.array([s[0] for s in st]), np.array([s[1] for s in st])

    def set_joint(self, name: str, q: float) -> None:
        self.pb.resetJointState(self.hand, self.joint[name], q, 0.0, physicsClientId=self.client)

    def body_state(self, body: int):
        pb, c = self.pb, self.client
        pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        lin, ang = pb.getBaseVelocity(body, physicsClientId=c)
        return np.array(pos), np.array(orn), np.array(lin), np.array(ang)

    def set_body_state(self, body: int, position, velocity, angular_velocity) -> None:
        pb, c = self.pb, self.client
        _, orn = pb.getBasePositionAndOrientation(body, physicsClientId=c)
        pb.resetBasePositionAndOrientation(body, [float(x) for x in position], orn,
                                           physicsClientId=c)
        pb.resetBaseVelocity(body, [float(x) for x in velocity],
                             [float(x) for x in angular_velocity], physicsClientId=c)

    def rotation(self, orn) -> np.ndarray:
        return np.array(self.pb.getMatrixFromQuaternion(list(orn))).reshape(3, 3)

    def quaternion_from_euler(self, rpy) -> np.ndarray:
        return np.array(self.pb.getQuaternionFromEuler(list(rpy)))

    # --- stepping ------------------------------------------------------------------------

    def _quiet(self):
        return quiet_stdout()

    def _apply_torques(self, plan: ServoPlan, tau: np.ndarray) -> None:
        idx = [self.joint[n] for n in plan.names]
        self.pb.setJointMotorControlArray(self.hand, idx, self.pb.TORQUE_CONTROL,
                                          forces=tau.tolist(), physicsClientId=self.client)

    def _servo(self, k: int, keep: bool = True) -> JointState | None:
        """:meth:`World._servo`'s law on Python floats: the same operations in the same
        order, so the same torques to the bit, without numpy's cost on eight numbers at
        every sub-step (a test holds the two equal)."""
        if not self._ref:
            return None
        plan = self._tick_plan()
        lists = self._plan_lists
        if lists is None or lists[0] is not plan:
            lists = self._plan_lists = (plan, [self.joint[n] for n in plan.names],
                                        plan.qr.tolist(), plan.vr.tolist(),
                                        plan.kp.tolist(), plan.kd.tolist())
        _, idx, qr, vr, kp, kd = lists
        st = self.pb.getJointStates(self.hand, idx, physicsClientId=self.client)
        lim = self.spec.hand.torque_limit
        tau = [min(max(a * (r - s[0]) + b * (w - s[1]), -lim), lim)
               for a, b, r, w, s in zip(kp, kd, qr[k], vr[k], st)]
        self.pb.setJointMotorControlArray(self.hand, idx, self.pb.TORQUE_CONTROL, forces=tau,
                                          physicsClientId=self.client)
        if not keep:
            return None
        return JointState(tuple(plan.names), np.array([s[0] for s in st]),
                          np.array([s[1] for s in st]))

    def physics_step(self) -> None:
        self.pb.stepSimulation(physicsClientId=self.client)

    def step(self, watch: int | None = None,
             tally: ContactTally | None = None) -> list[tuple[float, str]]:
        touches = super().step(watch, tally)
        if self.gui:  # watchable: GUI_SLOWDOWN wall seconds per simulated second
            import time

            if self._wall0 is None:
                self._wall0 = time.perf_counter()
            ahead = self._wall0 + self.t * GUI_SLOWDOWN - time.perf_counter()
            if ahead > 0:
                time.sleep(ahead)
        return touches

    def link_name(self, index: int) -> str:
        """The hand's link of a pybullet link index.

        Parameters
        ----------
        index : int
            The link index (-1: the palm, the base).

        Returns
        -------
        str
            Its name (``"palm"``, ``"M_link2"``, ...).
        """
        return "palm" if index == -1 else self._link_names[index]

    def touching(self, body: int) -> list[Touch]:
        """pybullet's contact points of ``body`` with the hand that touch: it also reports
        pairs that are only near (contactDistance > 0), which would detect a knock early.
        Its normal (``contactNormalOnB``) points from the hand (B) toward the target (A)."""
        return [Touch(self.link_name(cp[4]), np.array(cp[5]), cp[9], cp[8], np.array(cp[7]))
                for cp in self.pb.getContactPoints(bodyA=body, bodyB=self.hand,
                                                   physicsClientId=self.client)
                if cp[8] <= 0.0]

    def render(self, cam) -> np.ndarray:
        """The camera's RGB image (height, width, 3) uint8 (:func:`render_image`)."""
        return render_image(self.pb, self.client, cam)

    # --- finger kinematics ---------------------------------------------------------------

    def tip_point(self, finger: str) -> np.ndarray:
        ls = self.pb.getLinkState(self.hand, self.link[f"{finger}_link2"],
                                  computeForwardKinematics=True, physicsClientId=self.client)
        pos, orn = np.array(ls[4]), ls[5]
        R = np.array(self.pb.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return pos + R @ np.array([0.0, 0.0, self.spec.l2])

    def mass_matrix(self, q) -> np.ndarray:
        return np.array(self.pb.calculateMassMatrix(self.hand, list(map(float, q)),
                                                    physicsClientId=self.client))

    def tip_jacobian(self, finger: str, q) -> np.ndarray:
        """(getLinkState's link velocity is not the link frame's: velocities go through
        this Jacobian.)"""
        qs = list(map(float, q))
        zeros = [0.0] * len(qs)
        lin, _ = self.pb.calculateJacobian(self.hand, self.link[f"{finger}_link2"],
                                           [0.0, 0.0, self.spec.l2], qs, zeros, zeros,
                                           physicsClientId=self.client)
        return np.array(lin)


#: With --gui, wall seconds per simulated second (a catch lasts about 0.1 s).
GUI_SLOWDOWN = 10.0


#: :class:`FineBulletWorld`'s physics steps per 1 ms tick (3.9 us each).
FINE_SUBSTEPS = 256


class FineBulletWorld(BulletWorld):
    r"""Bullet with its knock converged: :data:`FINE_SUBSTEPS` steps a tick and its contact
    position correction off (``contactERP`` 0), registered as the engine ``pybullet-fine``.

    Bullet finds a contact only once the bodies overlap, and the multibody solver (the
    hand's; it has no split impulse) then adds a separating speed of about
    :math:`\mathrm{ERP}\, d / \Delta t` for the depth d to the restitution's. At the default
    16 steps a tick a 5 m/s knock is found up to 0.3 mm deep, and that term moves U_alpha by
    up to about 1.5 deg from one trial to the next (measured: the same pre-impact state at
    16 and 256 steps gave U_alpha 1.4 deg apart). With the correction off and 256 steps the
    knock no longer depends on the step (64 -> 256 -> 1024 steps: the models' error
    shrinks and settles; with the reading's gravity taken out, ``routh`` meets it to 0.01
    deg at 1024 steps). 16x the steps of ``pybullet`` (measured: 5x its wall time for a
    knock alone, 10x for a catch with ideal vision, 3.5x with rendered vision): for
    experiments on the knock, not for everyday sweeps. A resting target is held by the
    velocity constraint alone, so a penetration once made is not undone.

    Parameters
    ----------
    p : Params
        Parameter set; the hand is generated from its finger geometry.
    substeps : int
        Physics steps per 1 ms tick.
    gui : bool
        Open pybullet's GUI instead of DIRECT mode.
    """

    #: Bullet's contact error-reduction parameter here.
    CONTACT_ERP = 0.0

    @classmethod
    def default_substeps(cls, p: Params) -> int:
        return FINE_SUBSTEPS

    def _build(self) -> None:
        super()._build()
        with quiet_stdout():
            self.pb.setPhysicsEngineParameter(contactERP=self.CONTACT_ERP,
                                              physicsClientId=self.client)


#: The strips across x of ``pybullet-tiled``'s palm: 8.6 mm wide on the preset's 13.8 cm
#: palm, each its whole 10 cm depth (16 x 4 tiles landed alike in a probe; 16 x 12 square
#: ones cost about 4x pybullet's wall time, 16 strips 2.6-5.3x; benchmarks/bench_engines.py).
TILES = 16


class TiledBulletWorld(BulletWorld):
    """Bullet with the palm's collision box in :data:`TILES` strips across x, registered as
    the engine ``pybullet-tiled``.

    Bullet finds one contact point between two convex shapes in the first step they touch.
    A cylinder landing level on the one-box palm meets it at that point alone, and the
    landing's whole impulse, acting off its centre, tips it (23.5 rad/s at 4.45 m/s, 30 mm
    from the box's centre, where the catches land; ``experiments/cylinder_landing.py``). A
    palm of strips has the same surface, and the landing finds a point on every strip it
    touches. Everything else is ``pybullet``'s.

    Parameters
    ----------
    p : Params
        Parameter set; the hand is generated from its finger geometry.
    substeps : int
        Physics steps per 1 ms tick.
    gui : bool
        Open pybullet's GUI instead of DIRECT mode.
    """

    PALM_TILES = TILES
