r"""The MuJoCo engine of :class:`.world.World`: the same hand, soft contacts calibrated to the same e and mu.

MuJoCo is the second referee: its contacts are soft and regularized, with
elliptic friction cones, where Bullet's are impulses with Newton restitution. Everything
else -- the hand (:func:`.hand.mjcf_hand`, written from the same parameters as the URDF,
the rotor on the child link as there unless ``hand.rotor_armature``), the servo, the tick,
the episode -- is shared.

Contacts. Only the target-hand pairs collide (explicit ``<pair>`` elements; the hand does
not collide with itself, as in pybullet). A pair is a linear spring-damper in constraint
space, ``solref = (-k, -b)`` with a constant impedance ``solimp = (d, d, ...)``,
:data:`IMPEDANCE`: the contact's own dynamics :math:`\ddot r = -k r - b \dot r` do not
depend on the masses, so one calibration holds for every body pair of that material.

* ``k`` sets the contact's duration, ``k = (pi / T)^2`` for a half period T: each pair
  lasts its target's contact time (:attr:`.world.Body.duration`: ``contact.duration``,
  ``cylinder.duration``; 1 ms, a rubber fingertip), the shortest in
  :data:`STEPS_PER_CONTACT` steps (16 per tick at 1 ms, dt = 62.5 us; a 4 m/s knock
  penetrates about 1.3 mm).
* ``b`` is *measured*, not derived: MuJoCo releases a contact when its force would pull,
  before the spring is back at rest, so the damped-oscillator formula overestimates e
  (0.82 for 0.75). :func:`calibrate_restitution` bisects on b until a drop
  test's e, averaged over where the contact begins between two steps (:data:`PHASES`), is
  the pair's. A single contact's e still depends on that phase: 0.680-0.710 for the
  ball's e = 0.6925 and 0.274-0.328 for the cylinder's 0.3 at 16 steps per contact
  (:class:`PairContact` keeps the range).
* The friction coefficient is calibrated the same way (:func:`calibrate_friction`): a
  sphere of the pair's material slides on a plate (one contact point: a box rocked); the
  slope of its speed over g is mu.
* Friction has a time constant of its own, ``mujoco.friction_ratio`` times the pair's
  contact time (the pair's ``solreffriction``, :meth:`Solver.for_contact`), calibrated
  with it. On the contact's own reference (ratio 0) a short sliding impact delivers as
  little as 74 % of Coulomb's tangential impulse; at the contact's time, within 1.3 %
  (:func:`oblique_test`, docs/engines.md).

Both calibrations are cached per material pair (:func:`pair_contact`); a test holds them
within 2 %. The friction cone (``mujoco.elliptic``) and ``impratio`` (``mujoco.impratio``)
are parameters, so that an experiment can take them apart (``catchplan referee --set``).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import numpy as np

from catchplan.errors import CatchplanError
from catchplan.params import GRAVITY, Params

from .. import hand as hand_mod
from ..vision import TARGET_RGBA
from .mujoco_settings import SETTINGS
from .world import SHAPES, TICK, Body, ServoPlan, Touch, World, check_durations, contact_times

#: Physics steps in the shortest target's contact time: the steps per tick follow.
STEPS_PER_CONTACT = 16
#: The contact duration [s] the calibration functions assume unless told.
CONTACT_TIME = 1e-3
#: The contact's constant impedance (MuJoCo's solimp d): 99 % of the reference acceleration.
IMPEDANCE = 0.99
#: Speed [m/s] of the drop test that calibrates restitution.
DROP_SPEED = 2.0
#: Slide test: the box's initial speed [m/s], and the interval [s] its deceleration is
#: measured over (it is still sliding at the end).
SLIDE_SPEED = 1.0
SLIDE_TIME = 0.05


def import_mujoco():
    """The ``mujoco`` package, or one line that says what to install."""
    try:
        import mujoco
    except ImportError:
        raise CatchplanError("--engine mujoco needs the mujoco package, which is not installed: "
                             "pip install 'catchplan[mujoco]'") from None
    return mujoco



#: The contact times [s] MuJoCo simulates: below, the steps per tick grow past 300.
DURATION_RANGE = (5e-5, 1e-2)


@lru_cache(maxsize=1)
def render_unavailable() -> str | None:
    """Why the cameras cannot render in MuJoCo here (None where they can): its offscreen
    renderer must open headless (``MUJOCO_GL``, EGL by default)."""
    try:
        mj = import_mujoco()
        m = mj.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>")
        mj.Renderer(m, 8, 8).close()
    except CatchplanError:
        raise
    except Exception as exc:  # noqa: BLE001 -- whatever the GL stack says, it cannot render
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return (f"rendered vision in --engine mujoco needs MuJoCo's offscreen renderer, which "
                f"does not open here (MUJOCO_GL={os.environ.get('MUJOCO_GL', '')}: {why}); "
                f"use --vision ideal")
    return None


def _fmt(x: float) -> str:
    return f"{x:.17g}"


def _rgba(c) -> str:
    return " ".join(_fmt(v) for v in c)


#: Where MuJoCo's principal point must move [px] for its images to follow TinyRenderer's
#: pixel convention (:data:`.vision.RENDER_OFFSET`), which the vision pipeline's camera
#: model assumes: measured, a rendered sphere's centroid then sits within 0.15 px of the
#: camera model's projection (a test holds 0.25).
PRINCIPAL_SHIFT = (-0.5, 0.5)

#: The scene as the cameras see it: no light at all, the targets in their own colour
#: (emission 1: exactly TARGET_RGBA, what the colour rule picks out), everything else
#: black; no multisampling (TinyRenderer has none); near and far planes of a 1 m scene.
_VISUAL = ('<statistic extent="1" center="0 0 0.15"/>'
           '<visual><quality offsamples="0"/><global offwidth="640" offheight="480"/>'
           '<headlight active="0" ambient="0 0 0" diffuse="0 0 0" specular="0 0 0"/></visual>')


def _camera_xml(cam) -> str:
    """A :class:`.vision.Camera` as a fixed MJCF camera with the same pose and intrinsics."""
    R = cam.rotation  # rows: right, down, forward
    x, y = R[0], -R[1]
    f = cam.focal_px
    return (f'<camera name="{cam.name}" pos="{" ".join(_fmt(v) for v in cam.eye)}" '
            f'xyaxes="{" ".join(_fmt(v) for v in (*x, *y))}" '
            f'resolution="{cam.width} {cam.height}" sensorsize="{cam.width} {cam.height}" '
            f'focalpixel="{_fmt(f)} {_fmt(f)}" '
            f'principalpixel="{_fmt(PRINCIPAL_SHIFT[0])} {_fmt(PRINCIPAL_SHIFT[1])}"/>')


def _cameras() -> str:
    from ..vision import default_cameras

    return "".join(_camera_xml(c) for c in default_cameras())


@dataclass(frozen=True)
class PairContact:
    """A calibrated material pair: MuJoCo's ``solref = (-stiffness, -damping)`` and the
    friction coefficient to write, with what the calibration measured."""

    e: float
    mu: float
    stiffness: float
    damping: float
    friction: float
    e_measured: float
    mu_measured: float
    e_lowest: float = math.nan
    e_highest: float = math.nan
    contact_time: float = math.nan

    def attributes(self, solver: Solver) -> str:
        """The ``<pair>`` attributes (friction's time constant :meth:`Solver.for_contact`'s
        for this pair's contact time)."""
        d = _fmt(solver.impedance)
        ref = solver.for_contact(self.contact_time).friction_ref()
        return (f'condim="3" friction="{_fmt(self.friction)} {_fmt(self.friction)} 0 0 0" '
                f'solref="{_fmt(-self.stiffness)} {_fmt(-self.damping)}" '
                f'solimp="{d} {d} 0.001 0.5 2" margin="0" gap="0"{ref}')


def _stiffness(contact_time: float) -> float:
    """The spring constant [1/s^2] of a contact lasting ``contact_time`` (undamped)."""
    return (math.pi / contact_time) ** 2


#: Onset phases of the drop test: where the first penetrating step falls between two
#: steps, in fractions of a step (a contact begins only at a step, so e varies with it).
PHASES = 8


@dataclass(frozen=True)
class Solver:
    """The model options a contact's behaviour depends on: the step [s], the friction cone
    (elliptic or pyramidal), impratio, and the levers on friction in an impact: a
    friction time constant (the pair's ``solreffriction``) of two steps (``fast_friction``),
    of ``friction_time`` [s], or of ``friction_ratio`` times the pair's contact time (0 and
    0: the contact's solref), ``noslip_iterations``, and the pairs' constant ``solimp``
    ``impedance`` (an experiment's lever)."""

    dt: float
    elliptic: bool = True
    impratio: float = 10.0
    fast_friction: bool = False
    friction_time: float = 0.0
    noslip_iterations: int = 0
    friction_ratio: float = 0.0
    impedance: float = IMPEDANCE

    @classmethod
    def of(cls, p: Params, dt: float) -> Solver:
        m = p.group(SETTINGS.name)
        return cls(float(dt), bool(m.elliptic), float(m.impratio), bool(m.fast_friction),
                   friction_ratio=float(m.friction_ratio))

    def for_contact(self, contact_time: float) -> Solver:
        """The options of a pair whose contact lasts ``contact_time`` [s]: ``friction_ratio``
        made that pair's ``friction_time`` (itself where a time is given or the ratio is 0)."""
        if self.friction_ratio == 0 or self.friction_time > 0 or self.fast_friction:
            return self
        if not contact_time > 0:
            raise ValueError("a friction_ratio needs the pair's contact time")
        return replace(self, friction_time=self.friction_ratio * contact_time,
                       friction_ratio=0.0)

    def friction_ref(self) -> str:
        """The pair's ``solreffriction`` attribute: a time constant of two steps where
        friction is fast, ``friction_time`` where one is given, else none (MuJoCo then uses
        the contact's solref)."""
        tau = 2 * self.dt if self.fast_friction else self.friction_time
        return f' solreffriction="{_fmt(tau)} 1"' if tau > 0 else ""

    def option(self, gravity) -> str:
        """The ``<option>`` element."""
        g = " ".join(_fmt(v) for v in gravity)
        cone = "elliptic" if self.elliptic else "pyramidal"
        noslip = f' noslip_iterations="{self.noslip_iterations}"' if self.noslip_iterations else ""
        return (f'<option timestep="{_fmt(self.dt)}" gravity="{g}" cone="{cone}" '
                f'impratio="{_fmt(self.impratio)}" integrator="Euler"{noslip}/>')


@lru_cache(maxsize=8)
def _probe(kind: str, solver: Solver):
    """A compiled test model and its data: a probe (``kind``: a sphere for the drop, a
    sphere for the slide -- one contact point, nothing to rock) above a fixed plate, one
    contact pair whose solref and friction :func:`_set_pair` writes."""
    mj = import_mujoco()
    attrs = PairContact(0, 0, 1.0, 0.0, 1.0, 0, 0).attributes(solver)
    g = 0.0 if kind == "drop" else GRAVITY
    xml = (f'<mujoco><compiler angle="radian" inertiafromgeom="false"/>'
           f'{solver.option((0.0, 0.0, -g))}'
           f'<worldbody><geom name="plate" type="box" size="1 1 0.01" pos="0 0 -0.01" '
           f'contype="0" conaffinity="0"/>'
           f'<body name="b" pos="0 0 0.01"><freejoint/>'
           f'<inertial pos="0 0 0" mass="0.05" diaginertia="2e-6 2e-6 2e-6"/>'
           f'<geom name="probe" type="sphere" size="0.01" contype="0" conaffinity="0"/></body>'
           f'</worldbody><contact><pair geom1="probe" geom2="plate" {attrs}/></contact></mujoco>')
    m = mj.MjModel.from_xml_string(xml)
    return m, mj.MjData(m)


def _set_pair(m, stiffness: float, damping: float, friction: float) -> None:
    m.pair_solref[0] = (-stiffness, -damping)
    m.pair_friction[0, :2] = friction


def drop_test(stiffness: float, damping: float, solver: Solver, speed: float = DROP_SPEED,
              phase: float = 0.0) -> float:
    """The restitution a pair ``solref = (-stiffness, -damping)`` gives: a sphere hits a
    fixed plate at ``speed`` (no gravity), its first penetrating step ``phase`` of a step
    past the touch; rebound speed / impact speed."""
    mj = import_mujoco()
    m, d = _probe("drop", solver)
    dt = solver.dt
    _set_pair(m, stiffness, damping, 0.0)
    mj.mj_resetData(m, d)
    d.qpos[2] = 0.01 + speed * dt * (4.0 - phase)
    d.qvel[2] = -speed
    touched = False
    for _ in range(int(0.05 / dt)):
        mj.mj_step(m, d)
        if d.ncon:
            touched = True
        elif touched:
            break
    return float(d.qvel[2] / speed)


def drop_restitution(stiffness: float, damping: float, solver: Solver,
                     speed: float = DROP_SPEED) -> tuple[float, float, float]:
    """The drop test over :data:`PHASES` onset phases: (mean, lowest, highest) e."""
    # mid-step phases: at a whole step the sphere would just touch, a tie rounding decides
    es = [drop_test(stiffness, damping, solver, speed, (k + 0.5) / PHASES) for k in range(PHASES)]
    return float(np.mean(es)), min(es), max(es)


def slide_test(friction: float, stiffness: float, damping: float, solver: Solver) -> float:
    """The friction coefficient a pair with ``friction`` gives: a sphere resting on a plate
    under gravity starts sliding at :data:`SLIDE_SPEED` without spin; the slope of its
    speed over :data:`SLIDE_TIME` (a least-squares line: it is still sliding at the end),
    over g."""
    mj = import_mujoco()
    m, d = _probe("slide", solver)
    dt = solver.dt
    _set_pair(m, stiffness, damping, friction)
    mj.mj_resetData(m, d)
    for _ in range(int(0.05 / dt)):  # settle on the plate
        mj.mj_step(m, d)
    d.qvel[:] = 0.0
    d.qvel[0] = SLIDE_SPEED
    n = int(round(SLIDE_TIME / dt))
    v = np.empty(n)
    for i in range(n):
        mj.mj_step(m, d)
        v[i] = d.qvel[0]
    slope = np.polyfit(np.arange(1, n + 1) * dt, v, 1)[0]
    return float(-slope / GRAVITY)


def oblique_test(pc: PairContact, solver: Solver, normal_speed: float = DROP_SPEED,
                 slip: float = 3.0) -> tuple[float, float]:
    r"""What a calibrated pair does in a sliding impact: a solid sphere without spin hits the
    plate at ``normal_speed`` with a tangential speed ``slip`` times the least that keeps it
    sliding throughout a Coulomb impact (:math:`(1 + 1/\kappa) \mu (1 + e) v_n`, kappa =
    0.4). Returns (tangential / normal change of the sphere's velocity -- Coulomb's mu --,
    the normal restitution). Not a calibration target: it shows what MuJoCo's soft friction
    does where a knock needs it."""
    mj = import_mujoco()
    solver = solver.for_contact(pc.contact_time)
    m, d = _probe("drop", solver)
    _set_pair(m, pc.stiffness, pc.damping, pc.friction)
    vt = slip * (1 + 1 / 0.4) * pc.mu * (1 + pc.e) * normal_speed
    mj.mj_resetData(m, d)
    d.qpos[2] = 0.01 + normal_speed * solver.dt * (4.0 - 0.5)
    d.qvel[0], d.qvel[2] = vt, -normal_speed
    touched = False
    for _ in range(int(0.05 / solver.dt)):
        mj.mj_step(m, d)
        if d.ncon:
            touched = True
        elif touched:
            break
    dvn = d.qvel[2] + normal_speed
    return float((vt - d.qvel[0]) / dvn), float(d.qvel[2] / normal_speed)


def _bisect(f, lo: float, hi: float, want: float, rising: bool, iters: int = 40) -> float:
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if (f(mid) < want) == rising:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def calibrate_restitution(e: float, solver: Solver, contact_time: float = CONTACT_TIME) -> float:
    """The damping b [1/s] for which the drop test's mean over onset phases
    (:func:`drop_restitution`) is ``e``."""
    k = _stiffness(contact_time)
    if e >= 1.0:
        return 0.0
    return _bisect(lambda b: drop_restitution(k, b, solver)[0], 0.0, 2.0 * math.sqrt(k), e,
                   rising=False)


def calibrate_friction(mu: float, stiffness: float, damping: float, solver: Solver) -> float:
    """The friction coefficient to write for which the slide test gives ``mu``."""
    if mu <= 0.0:
        return 0.0
    return _bisect(lambda f: slide_test(f, stiffness, damping, solver), 0.8 * mu, 1.25 * mu, mu,
                   rising=True, iters=20)


@lru_cache(maxsize=32)
def pair_contact(e: float, mu: float, solver: Solver,
                 contact_time: float = CONTACT_TIME) -> PairContact:
    """The calibrated contact of a material pair (restitution ``e``, friction ``mu``)
    with the model options ``solver`` (cached), friction's time constant the pair's own
    (:meth:`Solver.for_contact`)."""
    solver = solver.for_contact(contact_time)
    k = _stiffness(contact_time)
    b = calibrate_restitution(e, solver, contact_time)
    f = calibrate_friction(mu, k, b, solver)
    mean, lo, hi = drop_restitution(k, b, solver)
    return PairContact(e, mu, k, b, f, mean, slide_test(f, k, b, solver), lo, hi,
                       contact_time)


def calibration(p: Params, pairs) -> tuple[str, list[dict]]:
    """``catchplan referee --calibration``'s table for MuJoCo: what its rows hold, and
    :func:`calibration_report`'s rows for ``pairs``."""
    return ("MuJoCo's contact pairs, each its target's contact time: asked "
            "(e, mu), written (solref = -stiffness -damping, friction), "
            "measured (drop e over onset phases, slide mu, and a sliding "
            "impact's mu and e at 1.5 and 3 x the least slip; Coulomb: mu, e)",
            calibration_report(p, pairs))


def calibration_report(p: Params, pairs) -> list[dict]:
    """Each material pair of ``pairs`` ((name, :class:`.world.Body`): every target's with
    the hand) as MuJoCo runs it for ``p``: what was asked (e, mu),
    the solref and friction written, what the drop test (mean and range over onset
    phases) and the slide test give, and what sliding impacts give (:func:`oblique_test`
    at 1.5 and 3 times the least slip that keeps a Coulomb impact sliding; Coulomb's
    answer would be mu and e)."""
    dt = TICK / MujocoWorld.default_substeps(p)
    solver = Solver.of(p, dt)
    rows = []
    for pair, body in pairs:
        e, mu = body.restitution, body.friction
        pc = pair_contact(float(e), float(mu), solver, float(body.duration))
        row = {"pair": pair, "e": e, "mu": mu, "stiffness": pc.stiffness,
               "damping": pc.damping, "friction_written": pc.friction,
               "drop_e": pc.e_measured, "drop_e_lowest": pc.e_lowest,
               "drop_e_highest": pc.e_highest, "slide_mu": pc.mu_measured}
        for slip in (1.5, 3.0):
            m, r = oblique_test(pc, solver, slip=slip)
            row[f"impact_mu_slip{slip:g}"] = m
            row[f"impact_e_slip{slip:g}"] = r
        rows.append(row)
    return rows


@dataclass
class _Body:
    """A body added to the world: its MJCF and the state to restore after a rebuild."""

    xml: str
    geom: str
    pair: PairContact | None
    qpos: np.ndarray | None = None
    qvel: np.ndarray | None = None


class MujocoWorld(World):
    """A MuJoCo model with the hand, at rest in its initial posture (module docstring).

    MuJoCo's bodies are compiled into the model, so adding a target rebuilds the model and
    carries the state over (joints, targets, time, gravity): a target may be added at any
    time, as in pybullet.

    Parameters
    ----------
    p : Params
        Parameter set; the hand is generated from its ``finger.*`` and ``hand.*`` groups,
        each target's contact lasts its own contact time.
    substeps : int
        Physics steps per 1 ms tick (default :meth:`default_substeps`).
    gui : bool
        Refused where True: the engine has no window here (``--gui`` is pybullet's).
    """


    @classmethod
    def require(cls) -> None:
        import_mujoco()

    @classmethod
    def check_params(cls, p: Params) -> None:
        """A contact time outside :data:`DURATION_RANGE` is refused in one line."""
        check_durations(p, "mujoco", DURATION_RANGE)

    @classmethod
    def render_unavailable(cls) -> str | None:
        return render_unavailable()

    @classmethod
    def default_substeps(cls, p: Params) -> int:
        """:data:`STEPS_PER_CONTACT` steps in a contact: 16 per tick at 1 ms contacts."""
        return max(1, math.ceil(STEPS_PER_CONTACT * TICK / min(contact_times(p)) - 1e-9))

    def __init__(self, p: Params, substeps: int | None = None, gui: bool = False):
        if gui:
            raise CatchplanError("--gui is pybullet's; run --engine mujoco without it")
        super().__init__(p, substeps or self.default_substeps(p))
        self.mj = import_mujoco()
        self.solver = Solver.of(p, self.dt)
        self._g = np.array([0.0, 0.0, -GRAVITY])
        self._bodies: list[_Body] = []
        self._renderer: Any = None
        self._addr: tuple | None = None
        self._f6 = np.zeros(6)
        self._build()
        self._init_servo()

    # --- construction --------------------------------------------------------------------

    def _pair(self, body: Body) -> PairContact:
        return pair_contact(float(body.restitution), float(body.friction), self.solver,
                            float(body.duration))

    def _xml(self) -> str:
        palm, fingers = hand_mod.mjcf_hand(self.spec, limit_timeconst=2 * self.dt)
        hand_geoms = list(hand_mod.hand_geoms(self.spec))
        bodies = "".join(b.xml for b in self._bodies)
        pairs = "".join(f'<pair geom1="{b.geom}" geom2="{g}" {b.pair.attributes(self.solver)}/>'
                        for b in self._bodies if b.pair is not None for g in hand_geoms)
        pairs += "".join(f'<pair geom1="{b.geom}" geom2="{o.geom}" {b.pair.attributes(self.solver)}/>'
                         for b in self._bodies if b.pair is not None
                         for o in self._bodies if o.pair is None)
        return (f'<mujoco model="catchplan_hand">'
                f'<compiler angle="radian" inertiafromgeom="false" autolimits="true"/>'
                f'{self.solver.option(self._g)}{_VISUAL}'
                f'<asset><material name="target" rgba="{_rgba(TARGET_RGBA)}" emission="1" '
                f'specular="0" shininess="0"/></asset>'
                f'<default><geom contype="0" conaffinity="0" margin="0"/></default>'
                f'<worldbody>{_cameras()}{palm}{fingers}{bodies}</worldbody>'
                f'<contact>{pairs}</contact></mujoco>')

    def _build(self) -> None:
        """Compile the model from the hand and the bodies, and carry the state over."""
        mj = self.mj
        old = getattr(self, "data", None)
        self.model = m = mj.MjModel.from_xml_string(self._xml())
        self.data = d = mj.MjData(m)
        self._scratch = mj.MjData(m)
        self._jnt = {n: m.joint(n) for n in hand_mod.JOINTS}
        self._qadr = {n: int(j.qposadr[0]) for n, j in self._jnt.items()}
        self._vadr = {n: int(j.dofadr[0]) for n, j in self._jnt.items()}
        self._hand_dofs = [self._vadr[n] for n in hand_mod.JOINTS]
        self._site = {f: m.site(f"{f}_tip_point").id for f in hand_mod.FINGERS}
        self._link_of_geom = {m.geom(g).id: link for g, link in
                              {"palm": "palm", **hand_mod.hand_geoms(self.spec)}.items()}
        self._target_geom = {i: m.geom(b.geom).id for i, b in enumerate(self._bodies)}
        if old is not None:
            n = len(hand_mod.JOINTS)
            d.qpos[:n], d.qvel[:n] = old.qpos[:n], old.qvel[:n]
            d.qfrc_applied[:n] = old.qfrc_applied[:n]
            d.time = old.time
        for i, b in enumerate(self._bodies):
            if b.qpos is not None:
                qa, va = self._body_adr(i)
                d.qpos[qa:qa + 7] = b.qpos
                d.qvel[va:va + 6] = b.qvel
        mj.mj_forward(m, d)
        if self._renderer is not None:  # it was made for the old model
            self._renderer.close()
            self._renderer = None

    def _save_targets(self) -> None:
        d = self.data
        for i, b in enumerate(self._bodies):
            if b.pair is not None:
                qa, va = self._body_adr(i)
                b.qpos, b.qvel = d.qpos[qa:qa + 7].copy(), d.qvel[va:va + 6].copy()

    def _add(self, geom_xml: str, inertial: str, position, orientation, velocity,
             pair: PairContact) -> int:
        self._save_targets()
        i = len(self._bodies)
        x, y, z, w = (float(v) for v in orientation)
        xml = (f'<body name="target{i}" pos="0 0 0"><freejoint name="target{i}"/>{inertial}'
               f'{geom_xml.format(name=f"target{i}")}</body>')
        b = _Body(xml, f"target{i}", pair,
                  np.array([*map(float, position), w, x, y, z]),
                  np.array([*map(float, velocity), 0.0, 0.0, 0.0]))
        self._bodies.append(b)
        self._build()
        return i

    def add_body(self, body: Body) -> int:
        """A target of the :class:`.world.Body` it describes, its pair with the hand's geoms
        calibrated to the body's restitution and friction (:func:`pair_contact`)."""
        if body.shape == "sphere":
            size = _fmt(body.size[0])
        elif body.shape == "cylinder":
            r, length = body.size
            size = f"{_fmt(r)} {_fmt(length / 2)}"
        else:
            raise ValueError(f"a body's shape is one of {', '.join(SHAPES)}, not {body.shape!r}")
        geom = f'<geom name="{{name}}" type="{body.shape}" size="{size}" material="target"/>'
        ix, iy, iz = body.inertia
        inertial = (f'<inertial pos="0 0 0" mass="{_fmt(body.mass)}" '
                    f'diaginertia="{_fmt(ix)} {_fmt(iy)} {_fmt(iz)}"/>')
        return self._add(geom, inertial, body.position, body.orientation, body.velocity,
                         self._pair(body))

    def add_plate(self, position, half_extents=(0.1, 0.1, 0.01)) -> int:
        self._save_targets()
        i = len(self._bodies)
        size = " ".join(_fmt(v) for v in half_extents)
        pos = " ".join(_fmt(float(v)) for v in position)
        self._bodies.append(_Body(f'<geom name="plate{i}" type="box" size="{size}" pos="{pos}"/>',
                                  f"plate{i}", None))
        self._build()
        return i

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def set_gravity(self, g) -> None:
        self._g = np.array([float(v) for v in g])
        self.model.opt.gravity[:] = self._g

    # --- state ---------------------------------------------------------------------------

    def _body_adr(self, body: int) -> tuple[int, int]:
        """A target's addresses in qpos and qvel (its free joint's)."""
        m = self.model
        ja = m.body_jntadr[m.body(f"target{body}").id]
        return int(m.jnt_qposadr[ja]), int(m.jnt_dofadr[ja])

    def body_state(self, body: int):
        qa, va = self._body_adr(body)
        q, v = self.data.qpos, self.data.qvel
        w, x, y, z = q[qa + 3:qa + 7]
        orn = np.array([x, y, z, w])
        ang = self.rotation(orn) @ v[va + 3:va + 6]  # MuJoCo's is in the body's frame
        return q[qa:qa + 3].copy(), orn, v[va:va + 3].copy(), ang

    def set_body_state(self, body: int, position, velocity, angular_velocity) -> None:
        qa, va = self._body_adr(body)
        _, orn, _, _ = self.body_state(body)
        d = self.data
        d.qpos[qa:qa + 3] = position
        d.qvel[va:va + 3] = velocity
        d.qvel[va + 3:va + 6] = self.rotation(orn).T @ np.asarray(angular_velocity, float)
        self.mj.mj_forward(self.model, d)

    def joint_state(self, names=hand_mod.JOINTS) -> tuple[np.ndarray, np.ndarray]:
        d = self.data
        return (np.array([d.qpos[self._qadr[n]] for n in names]),
                np.array([d.qvel[self._vadr[n]] for n in names]))

    def set_joint(self, name: str, q: float) -> None:
        self.data.qpos[self._qadr[name]] = q
        self.data.qvel[self._vadr[name]] = 0.0
        self.mj.mj_forward(self.model, self.data)

    # --- stepping ------------------------------------------------------------------------

    def _addresses(self, plan: ServoPlan) -> tuple[np.ndarray, np.ndarray]:
        """The qpos and qvel addresses of ``plan.names`` (found once per tick's plan)."""
        if self._addr is None or self._addr[0] is not plan:
            self._addr = (plan, np.array([self._qadr[n] for n in plan.names]),
                          np.array([self._vadr[n] for n in plan.names]))
        return self._addr[1], self._addr[2]

    def _servo_state(self, plan: ServoPlan) -> tuple[np.ndarray, np.ndarray]:
        qa, va = self._addresses(plan)
        return self.data.qpos[qa], self.data.qvel[va]

    def _apply_torques(self, plan: ServoPlan, tau: np.ndarray) -> None:
        self.data.qfrc_applied[self._addresses(plan)[1]] = tau

    def physics_step(self) -> None:
        self.mj.mj_step(self.model, self.data)

    def touching(self, body: int) -> list[Touch]:
        """MuJoCo's contacts of the last step between ``body`` and the hand (the forces
        that acted in it): position on the target's surface, normal force, the normal
        turned to point from the hand into the target."""
        d = self.data
        if d.ncon == 0:
            return []
        gid = self._target_geom.get(body)
        con = d.contact
        out = []
        f6 = self._f6
        arrays = None  # the contacts' distances, points and frames, read once (each read
        # of a field builds its array from MuJoCo's buffer)
        for i, (g1, g2) in enumerate(con.geom.tolist()):
            # the frame's normal points from geom1 to geom2; the contact point lies midway
            # between the surfaces, the target's deepest point half the depth toward the other
            if gid == g1:
                other, sign = g2, 1.0
            elif gid == g2:
                other, sign = g1, -1.0
            else:
                continue
            link = self._link_of_geom.get(other)
            if link is None:
                continue
            if arrays is None:
                arrays = con.dist, con.pos, con.frame
            dist = float(arrays[0][i])
            if dist > 0.0:
                continue
            self.mj.mj_contactForce(self.model, d, i, f6)
            normal = arrays[2][i, :3]
            point = arrays[1][i] - normal * (0.5 * dist * sign)
            out.append(Touch(link, point, float(f6[0]), dist, -sign * normal.copy()))
        return out

    # --- finger kinematics ---------------------------------------------------------------

    def _posed(self, q) -> Any:
        """The scratch data at the hand's joint angles ``q`` (targets as they are)."""
        s = self._scratch
        s.qpos[:] = self.data.qpos
        for n, v in zip(hand_mod.JOINTS, q):
            s.qpos[self._qadr[n]] = float(v)
        self.mj.mj_kinematics(self.model, s)
        self.mj.mj_comPos(self.model, s)
        return s

    def tip_point(self, finger: str) -> np.ndarray:
        q, _ = self.joint_state()
        return self._posed(q).site_xpos[self._site[finger]].copy()

    def mass_matrix(self, q) -> np.ndarray:
        mj, m = self.mj, self.model
        s = self._posed(q)
        mj.mj_crb(m, s)
        M = np.zeros((m.nv, m.nv))
        try:
            mj.mj_fullM(m, s, M)  # mujoco >= 4
        except TypeError:
            mj.mj_fullM(m, M, s.qM)
        idx = self._hand_dofs
        return M[np.ix_(idx, idx)]

    def tip_jacobian(self, finger: str, q) -> np.ndarray:
        s = self._posed(q)
        jacp = np.zeros((3, self.model.nv))
        self.mj.mj_jacSite(self.model, s, jacp, None, self._site[finger])
        return jacp[:, self._hand_dofs]

    # --- rendering -----------------------------------------------------------------------

    def render(self, cam) -> np.ndarray:
        """The image of one of the two vision heads (:func:`.vision.default_cameras`, fixed
        cameras of the model) at the current state."""
        from ..vision import default_cameras

        if cam not in default_cameras():
            raise CatchplanError(f"--engine mujoco renders the two vision heads only, not "
                                 f"camera {cam.name!r} (filmstrips are pybullet's)")
        mj, m, d = self.mj, self.model, self.data
        if self._renderer is None:
            why = render_unavailable()
            if why:
                raise CatchplanError(why)
            self._renderer = mj.Renderer(m, cam.height, cam.width)
        mj.mj_kinematics(m, d)  # the state after the last step, not before it
        self._renderer.update_scene(d, camera=cam.name)
        return self._renderer.render()


__all__ = ["MujocoWorld", "PairContact", "Solver", "pair_contact", "drop_test", "slide_test",
           "oblique_test", "calibration_report"]
