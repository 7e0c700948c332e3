r"""The Drake engine of :class:`.world.World`: the same hand, point contacts calibrated to e and mu.

Drake is the third referee. Its ``MultibodyPlant`` steps discretely with the SAP solver,
point contact and the ``lagged`` contact approximation: a compliant contact whose normal
force is Hunt and Crossley's, :math:`f_n = k x (1 + d \dot x)` for the penetration x, and
whose friction is Coulomb's cone, regularized only below the solver's stiction tolerance.
Everything else -- the hand (the same URDF as pybullet's, :func:`.hand.urdf`), the servo,
the tick, the episode -- is shared.

Contacts. A target's pair with the hand is set from the target's own contact time T
(:attr:`.world.Body.duration`, ``contact.duration`` and ``cylinder.duration``) and its
mass m:

* the stiffness ``k = m (pi / T)^2``, the spring whose half period against a fixed hand is
  T (a knock meets the finger's effective mass too, so its contact is a little shorter);
* the dissipation d is *measured*, not derived: Drake's implicit step itself dissipates
  (a drop with d = 0 keeps e = 0.75 at 16 steps a contact, 0.86 at 32), so
  :func:`calibrate_restitution` bisects on d until a drop test at the target's impact
  speed on the hand gives the pair's e. Hunt and Crossley's restitution falls with the
  impact speed; :func:`calibration_report` shows it at half and twice that speed;
* the friction coefficient: Drake combines two geometries' values,
  :math:`\mu = 2 \mu_1 \mu_2 / (\mu_1 + \mu_2)` and :math:`k = k_1 k_2 / (k_1 + k_2)`;
  the hand's geometries carry :data:`HAND_FRICTION` and :data:`HAND_STIFFNESS` and every
  target the value that combines to its pair's (:func:`_own_friction`,
  :func:`_own_stiffness`). A slide test checks mu (:func:`slide_test`); a sliding impact
  (:func:`oblique_test`) shows that the lagged approximation's friction is Coulomb's in an
  impact too, and leaves restitution where it was.

Steps: :data:`STEPS_PER_CONTACT` in the shortest target's contact, 32 per tick at 1 ms:
at 16 the lagged friction of a sliding impact exceeds Coulomb's by 1.3 % (ball) and 5.4 %
(cylinder), at 32 by 0.4 % and 1.4 %, at 64 by 0.1 % and 0.4 %.
The hand does not collide with itself (as in pybullet and MuJoCo). Drake's bodies are
fixed once the plant is finalized, so adding a target rebuilds the plant and carries the
state over, as MuJoCo's world does. The vision heads are not rendered here (ideal vision
only).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np

from catchplan.errors import CatchplanError
from catchplan.params import GRAVITY, Params

from .. import hand as hand_mod
from .world import SHAPES, TICK, Body, ServoPlan, Touch, World, check_durations, contact_times

#: Physics steps in the shortest target's contact time: the steps per tick follow (module
#: docstring: 32 keeps a sliding impact's friction within 2 % of Coulomb's).
STEPS_PER_CONTACT = 32
#: Drake's discrete contact approximation (``MultibodyPlantConfig``): Hunt-Crossley
#: normal forces, friction on the previous step's normal force.
APPROXIMATION = "lagged"
#: The hand's geometries' point stiffness [N/m]: stiff enough that a pair's combined
#: stiffness is the target's own to within 1e-5, which each target's is set to meet exactly.
HAND_STIFFNESS = 1e10
#: The hand's geometries' friction coefficient (each target's combines with it to its pair's).
HAND_FRICTION = 1.0
#: The target shapes that meet the hand's links as capsules (Drake's sphere-capsule
#: contact is exact); every other shape meets them as their exact unions, a cylinder and
#: two spheres (its capsule-cylinder normals are up to 26 deg off, its sphere-cylinder
#: ones exact).
MEETS_CAPSULES = ("sphere",)
#: The name a link's union geometries carry after the link's (then 0, 1, 2).
UNION = "_union"
#: The contact times [s] Drake simulates here (below, past 600 steps a tick).
DURATION_RANGE = (5e-5, 1e-2)
#: Onset phases of the drop test (where the first penetrating step falls between two steps).
PHASES = 4
#: Slide test: initial speed [m/s], interval [s], and the probe sphere's radius [m].
SLIDE_SPEED = 1.0
SLIDE_TIME = 0.05
PROBE_RADIUS = 0.01


def import_drake() -> Any:
    """The pydrake modules the world uses (one namespace), or one line that says what to
    install."""
    try:
        from pydrake import all as drake
    except ImportError:
        raise CatchplanError("--engine drake needs pydrake, which is not installed: "
                             "pip install 'catchplan[drake]'") from None
    return drake


def _own_stiffness(k: float) -> float:
    """The target geometry's point stiffness [N/m] that combines with the hand's
    (:data:`HAND_STIFFNESS`, in series) to the pair's ``k``."""
    return k * HAND_STIFFNESS / (HAND_STIFFNESS - k)


def _own_friction(mu: float) -> float:
    """The target geometry's friction that combines with the hand's (:data:`HAND_FRICTION`,
    Drake's :math:`2 \\mu_1 \\mu_2 / (\\mu_1 + \\mu_2)`) to the pair's ``mu``."""
    if mu >= 2 * HAND_FRICTION:
        raise CatchplanError(f"--engine drake combines friction with the hand's "
                             f"{HAND_FRICTION:g}: a pair's mu must be below "
                             f"{2 * HAND_FRICTION:g}, not {mu:g}")
    return mu * HAND_FRICTION / (2 * HAND_FRICTION - mu)


def stiffness(mass: float, duration: float) -> float:
    """The pair's point stiffness [N/m]: a body of ``mass`` [kg] on a spring of half period
    ``duration`` [s]."""
    return mass * (math.pi / duration) ** 2


@dataclass(frozen=True)
class PairContact:
    """A calibrated material pair: the pair's stiffness [N/m], the target geometry's
    Hunt-Crossley dissipation [s/m] and friction to write, with what the calibration
    measured (drop e: mean and range over onset phases, slide mu)."""

    e: float
    mu: float
    mass: float
    duration: float
    speed: float
    stiffness: float
    dissipation: float
    friction: float
    e_measured: float = math.nan
    mu_measured: float = math.nan
    e_lowest: float = math.nan
    e_highest: float = math.nan

    def properties(self, drake: Any) -> Any:
        """The target geometry's ``ProximityProperties``."""
        return _properties(drake, _own_stiffness(self.stiffness), self.dissipation, self.friction)


def _properties(drake: Any, k: float, d: float, mu: float) -> Any:
    props = drake.ProximityProperties()
    drake.AddContactMaterial(dissipation=float(d), point_stiffness=float(k),
                             friction=drake.CoulombFriction(float(mu), float(mu)),
                             properties=props)
    return props


def _hand_properties(drake: Any) -> Any:
    return _properties(drake, HAND_STIFFNESS, 0.0, HAND_FRICTION)


def _config(drake: Any, dt: float) -> Any:
    return drake.MultibodyPlantConfig(time_step=float(dt), contact_model="point",
                                      discrete_contact_approximation=APPROXIMATION)


def _capsule_union(drake: Any, plant, body, X, capsule, props) -> list:
    """A capsule of ``body`` at pose ``X`` registered again as its exact union, the
    cylinder and a sphere at each end (the module docstring: which targets meet which)."""
    r, half = capsule.radius(), capsule.length() / 2
    name = f"{body.name()}{UNION}"
    parts = [(X, drake.Cylinder(r, 2 * half))]
    parts += [(X.multiply(drake.RigidTransform([0.0, 0.0, z])), drake.Sphere(r)) for z in (-half, half)]
    return [plant.RegisterCollisionGeometry(body, Xp, shape, f"{name}{k}", props)
            for k, (Xp, shape) in enumerate(parts)]


class _Probe:
    """A calibration world: a sphere of ``mass`` (radius :data:`PROBE_RADIUS`, solid) above
    a fixed plate of the hand's material, one step ``dt``."""

    def __init__(self, mass: float, dt: float, k: float, d: float, mu: float, gravity: float):
        drake = self.drake = import_drake()
        b = drake.DiagramBuilder()
        plant, _ = drake.AddMultibodyPlant(_config(drake, dt), b)
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -gravity])
        r = PROBE_RADIUS
        self.body = plant.AddRigidBody("probe", drake.SpatialInertia(
            mass, np.zeros(3), drake.UnitInertia.SolidSphere(r)))
        plant.RegisterCollisionGeometry(self.body, drake.RigidTransform(), drake.Sphere(r),
                                        "probe", _properties(drake, _own_stiffness(k), d, mu))
        plant.RegisterCollisionGeometry(plant.world_body(), drake.RigidTransform([0, 0, -0.01]),
                                        drake.Box(2, 2, 0.02), "plate", _hand_properties(drake))
        plant.Finalize()
        self.plant, self.dt = plant, dt
        self.sim = drake.Simulator(b.Build())
        self.pc = plant.GetMyMutableContextFromRoot(self.sim.get_mutable_context())

    def start(self, height: float, velocity) -> None:
        d = self.drake
        self.plant.SetFreeBodyPose(self.pc, self.body, d.RigidTransform([0, 0, PROBE_RADIUS + height]))
        self.plant.SetFreeBodySpatialVelocity(self.pc, self.body,
                                              d.SpatialVelocity(np.zeros(3), np.asarray(velocity, float)))
        self.sim.Initialize()
        self.steps = 0

    def step(self) -> bool:
        """One step; whether the probe touched the plate in it."""
        self.steps += 1
        self.sim.AdvanceTo(self.steps * self.dt)
        return self.plant.get_contact_results_output_port().Eval(self.pc).num_point_pair_contacts() > 0

    def velocity(self) -> np.ndarray:
        return self.plant.EvalBodySpatialVelocityInWorld(self.pc, self.body).translational().copy()

    def bounce(self, speed: float, phase: float, tangential: float = 0.0) -> np.ndarray:
        """Hit the plate at ``speed`` (and ``tangential`` along x), the first penetrating step
        ``phase`` of a step past the touch; the velocity after the contact."""
        self.start(speed * self.dt * (4.0 - phase), (tangential, 0.0, -speed))
        touched = False
        for _ in range(int(0.05 / self.dt)):
            if self.step():
                touched = True
            elif touched:
                break
        return self.velocity()


def contact_time(pc: PairContact, dt: float, dissipation: float | None = None) -> float:
    """How long [s] the pair's drop-test contact lasts (steps that touched x ``dt``, the
    onset half a step past the touch): ``pc.duration`` is the undamped spring's half
    period, and dissipation moves it."""
    d = pc.dissipation if dissipation is None else dissipation
    probe = _Probe(pc.mass, dt, pc.stiffness, d, 0.0, 0.0)
    probe.start(pc.speed * dt * 3.5, (0.0, 0.0, -pc.speed))
    touched = 0
    for _ in range(int(0.05 / dt)):
        if probe.step():
            touched += 1
        elif touched:
            break
    return touched * dt


def drop_test(pc: PairContact, dt: float, phase: float = 0.5, dissipation: float | None = None) -> float:
    """The restitution of the pair ``pc`` (its dissipation, or ``dissipation``): the probe
    of its mass hits the hand's plate at ``pc.speed`` without gravity; rebound / impact
    speed."""
    d = pc.dissipation if dissipation is None else dissipation
    probe = _Probe(pc.mass, dt, pc.stiffness, d, 0.0, 0.0)
    return float(probe.bounce(pc.speed, phase)[2] / pc.speed)


def drop_restitution(pc: PairContact, dt: float, dissipation: float | None = None,
                     speed: float | None = None) -> tuple[float, float, float]:
    """The drop test over :data:`PHASES` onset phases (at ``speed``, default the pair's):
    (mean, lowest, highest) e."""
    if speed is not None:
        pc = _with(pc, speed=speed)
    es = [drop_test(pc, dt, (k + 0.5) / PHASES, dissipation) for k in range(PHASES)]
    return float(np.mean(es)), min(es), max(es)


def _with(pc: PairContact, **changes) -> PairContact:
    return replace(pc, **changes)


def slide_test(pc: PairContact, dt: float) -> float:
    """The friction coefficient the pair gives: the probe rests on the plate under gravity,
    starts sliding at :data:`SLIDE_SPEED` without spin, and the slope of its speed over
    :data:`SLIDE_TIME` (least squares; still sliding at the end), over g, is mu."""
    probe = _Probe(pc.mass, dt, pc.stiffness, pc.dissipation, pc.friction, GRAVITY)
    settle = pc.mass * GRAVITY / pc.stiffness
    probe.start(-settle, (0.0, 0.0, 0.0))
    for _ in range(int(0.01 / dt)):
        probe.step()
    plant = probe.plant
    plant.SetFreeBodySpatialVelocity(probe.pc, probe.body, probe.drake.SpatialVelocity(
        np.zeros(3), np.array([SLIDE_SPEED, 0.0, 0.0])))
    n = int(round(SLIDE_TIME / dt))
    v = np.empty(n)
    for i in range(n):
        probe.step()
        v[i] = probe.velocity()[0]
    return float(-np.polyfit(np.arange(1, n + 1) * dt, v, 1)[0] / GRAVITY)


def oblique_test(pc: PairContact, dt: float, slip: float = 3.0) -> tuple[float, float]:
    r"""A sliding impact: the probe (a solid sphere, no spin) hits the plate at the pair's
    speed with a tangential speed ``slip`` times the least that keeps a Coulomb impact
    sliding throughout (:math:`(1 + 1/\kappa) \mu (1 + e) v_n`, kappa = 0.4). Returns
    (tangential / normal change of velocity -- Coulomb's mu --, the normal restitution)."""
    probe = _Probe(pc.mass, dt, pc.stiffness, pc.dissipation, pc.friction, 0.0)
    vn = pc.speed
    vt = slip * (1 + 1 / 0.4) * pc.mu * (1 + pc.e) * vn
    v = probe.bounce(vn, 0.5, vt)
    return float((vt - v[0]) / (v[2] + vn)), float(v[2] / vn)


def calibrate_restitution(pc: PairContact, dt: float, iters: int = 30) -> float:
    """The dissipation d [s/m] for which the drop test's mean over onset phases is ``pc.e``
    (CatchplanError where even d = 0 keeps less: the step dissipates too much)."""
    top = drop_restitution(pc, dt, 0.0)[0]
    if pc.e > top:
        raise CatchplanError(f"--engine drake keeps at most e = {top:.3f} for a "
                             f"{pc.duration * 1e3:g} ms contact at {STEPS_PER_CONTACT} steps "
                             f"per contact (its implicit step dissipates); e = {pc.e:g} "
                             f"needs a longer contact time")
    lo, hi = 0.0, 1.0
    while drop_restitution(pc, dt, hi)[0] > pc.e:
        lo, hi = hi, 2 * hi
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if drop_restitution(pc, dt, mid)[0] > pc.e:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@lru_cache(maxsize=32)
def pair_contact(e: float, mu: float, mass: float, duration: float, speed: float,
                 dt: float) -> PairContact:
    """The calibrated pair of a target of ``mass`` [kg] with the hand (restitution ``e`` at
    impact ``speed`` [m/s], friction ``mu``, contact time ``duration`` [s]) for steps of
    ``dt`` (cached)."""
    pc = PairContact(e, mu, mass, duration, speed, stiffness(mass, duration), 0.0,
                     _own_friction(mu))
    pc = _with(pc, dissipation=calibrate_restitution(pc, dt))
    mean, lo, hi = drop_restitution(pc, dt)
    return _with(pc, e_measured=mean, e_lowest=lo, e_highest=hi, mu_measured=slide_test(pc, dt))


def steps_per_tick(durations) -> int:
    """Physics steps per tick: :data:`STEPS_PER_CONTACT` in the shortest contact time [s]."""
    return max(1, math.ceil(STEPS_PER_CONTACT * TICK / min(durations) - 1e-9))


def calibration(p: Params, pairs) -> tuple[str, list[dict]]:
    """``catchplan referee --calibration``'s table for Drake: what its rows hold, and
    :func:`calibration_report`'s rows for ``pairs``."""
    return (f"Drake's point contacts ({APPROXIMATION} approximation, "
            f"{DrakeWorld.default_substeps(p)} steps a tick): asked (e at the drop's "
            f"impact speed, mu, contact time), written (stiffness, dissipation), measured "
            f"(drop e over onset phases, and at half and twice the speed; the drop's "
            f"contact time; slide mu; a sliding impact's mu and e at 1.5 and 3 x the least "
            f"slip; Coulomb: mu, e)",
            calibration_report(p, pairs))


def calibration_report(p: Params, pairs) -> list[dict]:
    """Each target's pair of ``pairs`` ((name, :class:`.world.Body`)) as Drake runs it for
    ``p``: asked, written, and what the drop, slide and sliding-impact tests measure."""
    dt = TICK / DrakeWorld.default_substeps(p)
    rows = []
    for name, body in pairs:
        pc = pair_contact(float(body.restitution), float(body.friction), float(body.mass),
                          float(body.duration), p.drop.speed, dt)
        row = {"pair": name, "e": pc.e, "mu": pc.mu, "contact_ms": pc.duration * 1e3,
               "speed_m_s": pc.speed, "stiffness": pc.stiffness, "dissipation": pc.dissipation,
               "drop_e": pc.e_measured, "drop_e_lowest": pc.e_lowest,
               "drop_e_highest": pc.e_highest,
               "drop_e_half_speed": drop_restitution(pc, dt, speed=pc.speed / 2)[0],
               "drop_e_twice_speed": drop_restitution(pc, dt, speed=2 * pc.speed)[0],
               "contact_ms_measured": contact_time(pc, dt) * 1e3,
               "slide_mu": pc.mu_measured}
        for slip in (1.5, 3.0):
            m, r = oblique_test(pc, dt, slip=slip)
            row[f"impact_mu_slip{slip:g}"] = m
            row[f"impact_e_slip{slip:g}"] = r
        rows.append(row)
    return rows


@dataclass
class _Target:
    """A body added to the world (a :class:`.world.Body`, or a fixed plate at ``position``
    of ``half_extents``), with the state to restore after a rebuild."""

    body: Body | None
    position: tuple[float, ...] = ()
    half_extents: tuple[float, ...] = ()
    pose: Any = None
    velocity: Any = None


class DrakeWorld(World):
    """A Drake ``MultibodyPlant`` with the hand, at rest in its initial posture (module
    docstring).

    Parameters
    ----------
    p : Params
        Parameter set; the hand is generated from its ``finger.*`` and ``hand.*`` groups.
    substeps : int
        Physics steps per 1 ms tick (default :meth:`default_substeps`).
    gui : bool
        Refused where True: the engine has no window here (``--gui`` is pybullet's).
    """

    @classmethod
    def require(cls) -> None:
        import_drake()

    @classmethod
    def check_params(cls, p: Params) -> None:
        """A rotor on the joint is refused (the hand is the URDF's), and a contact time
        outside :data:`DURATION_RANGE`."""
        hand_mod.refuse_armature(hand_mod.spec_from(p))
        check_durations(p, "drake", DURATION_RANGE)

    @classmethod
    def render_unavailable(cls) -> str | None:
        return ("--engine drake runs with --vision ideal (Drake's renderer does not open "
                "headless here: docs/engines.md, Drake facts)")

    @classmethod
    def default_substeps(cls, p: Params) -> int:
        """:data:`STEPS_PER_CONTACT` steps in the shortest contact: 32 a tick at 1 ms."""
        return steps_per_tick(contact_times(p))

    def __init__(self, p: Params, substeps: int | None = None, gui: bool = False):
        if gui:
            raise CatchplanError("--gui is pybullet's; run --engine drake without it")
        super().__init__(p, substeps or self.default_substeps(p))
        self.drake = import_drake()
        self._g = np.array([0.0, 0.0, -GRAVITY])
        self._targets: list[_Target] = []
        self._u = np.zeros(len(hand_mod.JOINTS))
        self._build()
        self._init_servo()

    # --- construction --------------------------------------------------------------------

    def _pair(self, body: Body) -> PairContact:
        return pair_contact(float(body.restitution), float(body.friction), float(body.mass),
                            float(body.duration), self.p.drop.speed, self.dt)

    def _add_hand(self, plant, sg) -> None:
        d = self.drake
        (self._model,) = d.Parser(plant).AddModelsFromString(hand_mod.urdf(self.spec), "urdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm", self._model))
        for n in hand_mod.JOINTS:
            plant.AddJointActuator(n, plant.GetJointByName(n, self._model))
        props = _hand_properties(d)
        inspector = sg.model_inspector()
        bodies = [plant.get_body(i) for i in plant.GetBodyIndices(self._model)]
        for body in bodies:
            capsules = []
            for g in plant.GetCollisionGeometriesForBody(body):
                sg.AssignRole(plant.get_source_id(), g, props, d.RoleAssign.kReplace)
                shape = inspector.GetShape(g)
                if isinstance(shape, d.Capsule):
                    capsules.append((inspector.GetPoseInFrame(g), shape))
            for X, shape in capsules:  # (registering moves the body's geometry ids)
                _capsule_union(d, plant, body, X, shape, props)
        # read the ids once every geometry is registered: pydrake's refer into the plant
        self._hand_geoms = [g for b in bodies for g in plant.GetCollisionGeometriesForBody(b)]
        self._capsules = [g for g in self._hand_geoms if isinstance(inspector.GetShape(g), d.Capsule)]
        self._unions = [g for g in self._hand_geoms if inspector.GetName(g).endswith(
            tuple(f"{UNION}{k}" for k in range(3)))]

    def _add_target(self, plant, i: int, t: _Target) -> Any:
        d = self.drake
        if t.body is None:  # a plate, fixed, of the hand's material
            return plant.RegisterCollisionGeometry(
                plant.world_body(), d.RigidTransform(list(t.position)),
                d.Box(*(2 * v for v in t.half_extents)), f"plate{i}", _hand_properties(d))
        b = t.body
        ix, iy, iz = (v / b.mass for v in b.inertia)
        body = plant.AddRigidBody(f"target{i}", plant.AddModelInstance(f"target{i}"),
                                  d.SpatialInertia(b.mass, np.zeros(3), d.UnitInertia(ix, iy, iz)))
        shape = d.Sphere(b.size[0]) if b.shape == "sphere" else d.Cylinder(*b.size)
        plant.RegisterCollisionGeometry(body, d.RigidTransform(), shape, f"target{i}",
                                        self._pair(b).properties(d))
        return body

    def _build(self) -> None:
        """Build the plant from the hand and the targets, and carry the state over."""
        d = self.drake
        old = self._saved() if hasattr(self, "plant") else None
        b = d.DiagramBuilder()
        plant, sg = d.AddMultibodyPlant(_config(d, self.dt), b)
        plant.mutable_gravity_field().set_gravity_vector(self._g)
        self._add_hand(plant, sg)
        self._bodies = {i: self._add_target(plant, i, t) for i, t in enumerate(self._targets)}
        plant.Finalize()
        self._filter(plant, sg)
        self.plant = plant
        self.sim = d.Simulator(b.Build())
        self.pc = plant.GetMyMutableContextFromRoot(self.sim.get_mutable_context())
        self._scratch = plant.CreateDefaultContext()
        self._index(plant)
        self._actuation = plant.get_actuation_input_port()
        self._actuation.FixValue(self.pc, self._u)
        self._restore(old)
        self.sim.Initialize()

    def _filter(self, plant, sg) -> None:
        """The hand does not collide with itself; a sphere meets its capsules, anything
        else their unions (:data:`MEETS_CAPSULES`)."""
        d = self.drake
        decl = d.CollisionFilterDeclaration().ExcludeWithin(d.GeometrySet(self._hand_geoms))
        for i, t in enumerate(self._targets):
            if t.body is None:
                continue
            ids = plant.GetCollisionGeometriesForBody(self._bodies[i])
            skip = self._unions if t.body.shape in MEETS_CAPSULES else self._capsules
            decl.ExcludeBetween(d.GeometrySet(ids), d.GeometrySet(skip))
        sg.collision_filter_manager().Apply(decl)

    def _index(self, plant) -> None:
        joints = {n: plant.GetJointByName(n, self._model) for n in hand_mod.JOINTS}
        self._qi = {n: j.position_start() for n, j in joints.items()}
        self._vi = {n: j.velocity_start() for n, j in joints.items()}
        self._hand_v = [self._vi[n] for n in hand_mod.JOINTS]
        self._link_of = {int(i): plant.get_body(i).name() for i in plant.GetBodyIndices(self._model)}
        self._target_of = {int(b.index()): i for i, b in self._bodies.items()
                           if self._targets[i].body is not None}
        self._frame = {f: plant.GetBodyByName(f"{f}_link2", self._model).body_frame()
                       for f in hand_mod.FINGERS}

    def _saved(self) -> dict:
        q, v = self.joint_state()
        for i, t in enumerate(self._targets):
            if t.body is not None and i in self._bodies:
                t.pose = self.plant.EvalBodyPoseInWorld(self.pc, self._bodies[i])
                t.velocity = self.plant.EvalBodySpatialVelocityInWorld(self.pc, self._bodies[i])
        return {"q": q, "v": v, "t": self.sim.get_context().get_time()}

    def _restore(self, old: dict | None) -> None:
        d, plant, pc = self.drake, self.plant, self.pc
        if old is not None:
            self._set_hand(old["q"], old["v"])
            self.sim.get_mutable_context().SetTime(old["t"])
        for i, t in enumerate(self._targets):
            if t.body is None:
                continue
            if t.pose is None:
                b = t.body
                x, y, z, w = (float(v) for v in b.orientation)
                t.pose = d.RigidTransform(d.Quaternion(w, x, y, z), list(b.position))
                t.velocity = d.SpatialVelocity(np.zeros(3), np.asarray(b.velocity, float))
            plant.SetFreeBodyPose(pc, self._bodies[i], t.pose)
            plant.SetFreeBodySpatialVelocity(pc, self._bodies[i], t.velocity)

    def _set_hand(self, q, v) -> None:
        Q, V = self.plant.GetPositions(self.pc), self.plant.GetVelocities(self.pc)
        for n, qn, vn in zip(hand_mod.JOINTS, q, v):
            Q[self._qi[n]], V[self._vi[n]] = qn, vn
        self.plant.SetPositions(self.pc, Q)
        self.plant.SetVelocities(self.pc, V)

    def add_body(self, body: Body) -> int:
        """A target of the :class:`.world.Body` it describes, its pair with the hand
        calibrated to the body's restitution, friction and contact time (:func:`pair_contact`)."""
        if body.shape not in SHAPES:
            raise ValueError(f"a body's shape is one of {', '.join(SHAPES)}, not {body.shape!r}")
        self._targets.append(_Target(body))
        self._build()
        return len(self._targets) - 1

    def add_plate(self, position, half_extents=(0.1, 0.1, 0.01)) -> int:
        self._targets.append(_Target(None, tuple(map(float, position)), tuple(half_extents)))
        self._build()
        return len(self._targets) - 1

    def close(self) -> None:
        self.sim = None

    def set_gravity(self, g) -> None:
        self._g = np.array([float(v) for v in g])
        self.plant.mutable_gravity_field().set_gravity_vector(self._g)

    # --- state ---------------------------------------------------------------------------

    def body_state(self, body: int):
        b = self._bodies[body]
        X = self.plant.EvalBodyPoseInWorld(self.pc, b)
        V = self.plant.EvalBodySpatialVelocityInWorld(self.pc, b)
        q = X.rotation().ToQuaternion()
        return (X.translation().copy(), np.array([q.x(), q.y(), q.z(), q.w()]),
                V.translational().copy(), V.rotational().copy())

    def set_body_state(self, body: int, position, velocity, angular_velocity) -> None:
        d, b = self.drake, self._bodies[body]
        R = self.plant.EvalBodyPoseInWorld(self.pc, b).rotation()
        self.plant.SetFreeBodyPose(self.pc, b, d.RigidTransform(R, [float(x) for x in position]))
        self.plant.SetFreeBodySpatialVelocity(self.pc, b, d.SpatialVelocity(
            np.asarray(angular_velocity, float), np.asarray(velocity, float)))

    def joint_state(self, names=hand_mod.JOINTS) -> tuple[np.ndarray, np.ndarray]:
        Q, V = self.plant.GetPositions(self.pc), self.plant.GetVelocities(self.pc)
        return (np.array([Q[self._qi[n]] for n in names]),
                np.array([V[self._vi[n]] for n in names]))

    def set_joint(self, name: str, q: float) -> None:
        Q, V = self.plant.GetPositions(self.pc), self.plant.GetVelocities(self.pc)
        Q[self._qi[name]], V[self._vi[name]] = float(q), 0.0
        self.plant.SetPositions(self.pc, Q)
        self.plant.SetVelocities(self.pc, V)

    # --- stepping ------------------------------------------------------------------------

    def _apply_torques(self, plan: ServoPlan, tau: np.ndarray) -> None:
        u = np.zeros(len(hand_mod.JOINTS))
        for n, v in zip(plan.names, tau):
            u[hand_mod.JOINTS.index(n)] = v
        self._u = u
        self._actuation.FixValue(self.pc, u)

    def physics_step(self) -> None:
        self.sim.AdvanceTo(self.sim.get_context().get_time() + self.dt)
        if self._u.any():  # a torque acts for one step, as pybullet's
            self._u = np.zeros(len(hand_mod.JOINTS))
            self._actuation.FixValue(self.pc, self._u)

    def touching(self, body: int) -> list[Touch]:
        """Drake's point contacts of the last step between ``body`` and the hand: the
        target's deepest point, the normal force, the normal from the hand into the target."""
        results = self.plant.get_contact_results_output_port().Eval(self.pc)
        out = []
        for k in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(k)
            a, b = int(info.bodyA_index()), int(info.bodyB_index())
            pp = info.point_pair()
            if self._target_of.get(a) == body and b in self._link_of:
                link, point, n = self._link_of[b], pp.p_WCa, pp.nhat_BA_W
            elif self._target_of.get(b) == body and a in self._link_of:
                link, point, n = self._link_of[a], pp.p_WCb, -pp.nhat_BA_W
            else:
                continue
            force = abs(float(np.dot(info.contact_force(), pp.nhat_BA_W)))
            out.append(Touch(link, np.array(point), force, -float(pp.depth), np.array(n)))
        return out

    # --- finger kinematics ---------------------------------------------------------------

    def _posed(self, q) -> Any:
        s = self._scratch
        Q = self.plant.GetPositions(self.pc)
        for n, v in zip(hand_mod.JOINTS, q):
            Q[self._qi[n]] = float(v)
        self.plant.SetPositions(s, Q)
        return s

    def tip_point(self, finger: str) -> np.ndarray:
        p = self.plant.CalcPointsPositions(self.pc, self._frame[finger], [0.0, 0.0, self.spec.l2],
                                           self.plant.world_frame())
        return np.asarray(p).reshape(3).copy()

    def mass_matrix(self, q) -> np.ndarray:
        M = self.plant.CalcMassMatrix(self._posed(q))
        return M[np.ix_(self._hand_v, self._hand_v)]

    def tip_jacobian(self, finger: str, q) -> np.ndarray:
        w = self.plant.world_frame()
        J = self.plant.CalcJacobianTranslationalVelocity(
            self._posed(q), self.drake.JacobianWrtVariable.kV, self._frame[finger],
            [0.0, 0.0, self.spec.l2], w, w)
        return J[:, self._hand_v]

    def render(self, cam) -> np.ndarray:
        raise CatchplanError(self.render_unavailable() or "")


__all__ = ["DrakeWorld", "PairContact", "pair_contact", "drop_test", "slide_test",
           "oblique_test", "contact_time", "calibration_report", "stiffness"]
