r"""The three-fingered, eight-joint hand of the paper, generated as URDF from the parameters.

World frame of the simulator: x is the ball frame's X (from the knocking finger toward
the hand centre), z is the ball frame's Y (up), y completes a right-handed frame. The
finger bases sit on the palm's top face z = 0 and the hand centre is x = y = 0. The palm
(:func:`palm_size`) reaches ``hand.palm_margin`` beyond the two side fingers' bases in x and
covers the middle finger's base in y: a ball that drops beside the hand falls past it.

Fingers (paper sec. II-A: "eight joints and three fingers"):

* ``R`` -- right finger, the knocking finger of the ball catch: base rotation joint
  ``R_base`` (about z) at x = -``finger.base``, root joint ``R_root`` and tip joint
  ``R_tip`` (about +y: positive leans toward the centre, as q1 of eq 11).
* ``L`` -- left finger, mirrored at x = +``finger.base`` (its frame turned 180 deg about z),
  joints ``L_base``, ``L_root``, ``L_tip``.
* ``M`` -- middle finger, root ``M_root`` and tip ``M_tip``, at y = -``hand.middle_offset``,
  bending about +x (positive toward the y = 0 plane where the ball is caught).

The root link is ``finger.l1`` long, the tip link ``finger.l2``; both are capsules of
radius ``hand.link_radius``, so the fingertip is a sphere of that radius centred on the
tip point of eq 11 -- the simulator's ``finger.tip_radius``.

Actuators (harmonic drive): every joint has the torque limit ``hand.torque_limit`` and the
reflected rotor inertia ``hand.rotor_inertia``, added to its child link's inertia (pybullet
has no armature setting; see :func:`_with_rotor`). A body-fixed inertia on the tip link
also turns with the root joint, so the root joint of a finger with its tip joint held
feels both rotors plus the links: about 2.3e-3 kg m^2 (measured from the mass matrix and
from a full-torque start, 1300 rad/s^2 at 3 N m), and a full-torque close of 180 deg in
0.11 s (:func:`full_torque_close_time` counts the rotors only: 0.105 s), the paper's
0.1 s. The price: the tip joint's rotor also adds to the root-tip coupling of the mass
matrix, which a real geared rotor would not; the model is told the resulting effective
mass anyway.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

from catchplan.params import Finger, Hand, Params

#: The palm is the fixed base: its inertia never enters the dynamics.
PALM_INERTIA = (0.01, 0.01, 0.01)

FINGERS = ("R", "L", "M")
JOINTS = ("R_base", "R_root", "R_tip", "L_base", "L_root", "L_tip", "M_root", "M_tip")


@dataclass(frozen=True)
class HandSpec:
    """The generated hand: the parameter groups it is built from (``finger.*`` and
    ``hand.*``, SI units, :func:`spec_from`) and what follows from them."""

    finger: Finger
    hand: Hand

    @property
    def l1(self) -> float:
        """Root link length [m]."""
        return self.finger.l1

    @property
    def l2(self) -> float:
        """Tip link length [m]."""
        return self.finger.l2

    @property
    def base(self) -> float:
        """A side finger's base from the hand's centre line [m]."""
        return self.finger.base

    @property
    def max_speed(self) -> float:
        """Every joint's speed limit [rad/s] (``finger.speed``)."""
        return self.finger.speed

    @property
    def base_range(self) -> tuple[float, float]:
        return self.hand.base_min, self.hand.base_max

    @property
    def root_range(self) -> tuple[float, float]:
        return self.hand.root_min, self.hand.root_max

    @property
    def tip_range(self) -> tuple[float, float]:
        return self.hand.tip_min, self.hand.tip_max

    @property
    def mass(self) -> float:
        """Total mass of the hand [kg]."""
        h = self.hand
        return h.palm_mass + 2 * h.housing_mass + 3 * (h.root_link_mass + h.tip_link_mass)


def palm_size(spec: HandSpec) -> tuple[float, float, float]:
    """The palm box (x, y, z) [m]."""
    return (2 * (spec.base + spec.hand.palm_margin), spec.hand.palm_depth, spec.hand.palm_thickness)


def spec_from(p: Params) -> HandSpec:
    """The hand that the parameter set ``p`` describes."""
    return HandSpec(p.finger, p.hand)


def full_torque_close_time(spec: HandSpec, angle: float = math.pi) -> float:
    """Time [s] for a root joint to turn ``angle`` from rest at full torque and speed limit,
    counting only the two rotors it carries (the links add about 12 %)."""
    acc = spec.hand.torque_limit / (2 * spec.hand.rotor_inertia)
    t_acc = spec.max_speed / acc
    a_acc = 0.5 * acc * t_acc**2
    if a_acc >= angle:
        return math.sqrt(2 * angle / acc)
    return t_acc + (angle - a_acc) / spec.max_speed


def refuse_armature(spec: HandSpec) -> None:
    """One line where the hand's rotors are asked to sit on the joints (URDF, pybullet)."""
    if spec.hand.rotor_armature:
        from catchplan.errors import CatchplanError

        raise CatchplanError("hand.rotor_armature=1 puts the rotors on the joints, which a URDF "
                             "and pybullet cannot hold; use --engine mujoco (or "
                             "hand.rotor_armature=0)")


def _capsule_inertia(m: float, r: float, length: float) -> tuple[float, float, float]:
    """Principal inertias (about the cross axes, about the axis) of a solid cylinder of
    the capsule's length -- close enough for a link -- [kg m^2]."""
    cross = m * (3 * r * r + length * length) / 12.0
    return cross, cross, 0.5 * m * r * r


def _fmt(x: float) -> str:
    return f"{x:.9g}"


def _link(name: str, mass: float, com_z: float, inertia: tuple[float, float, float],
          geometry: str = "", origin_z: float = 0.0, rgba: str = "0.6 0.6 0.65 1",
          origin_y: float = 0.0, collide: bool = True,
          collision: Sequence[tuple[str, str]] | None = None,
          pads: Sequence[tuple[str, str, str]] = (), pads_cover: bool = True) -> str:
    """A URDF link; its collision is the visual's ``geometry`` unless ``collision`` gives
    (origin xyz, geometry) pairs instead. ``pads`` are further shapes (origin xyz, rpy,
    geometry), seen and colliding as the link (:func:`link_shapes`); where they
    ``pads_cover`` the geometry, it does not collide."""
    ixx, iyy, izz = (_fmt(v) for v in inertia)
    vis = col = ""
    if geometry:
        at = f'<origin xyz="0 {_fmt(origin_y)} {_fmt(origin_z)}"/>'
        vis = (f'    <visual>{at}<geometry>{geometry}</geometry>'
               f'<material name="{name}_mat"><color rgba="{rgba}"/></material></visual>\n')
        if collide and not (pads and pads_cover):
            col = "".join(f'    <collision><origin xyz="{xyz}"/><geometry>{g}</geometry>'
                          f'</collision>\n' for xyz, g in collision) if collision else \
                f'    <collision>{at}<geometry>{geometry}</geometry></collision>\n'
    for xyz, rpy, g in pads:
        at = f'<origin xyz="{xyz}" rpy="{rpy}"/>'
        vis += (f'    <visual>{at}<geometry>{g}</geometry>'
                f'<material name="{name}_mat"><color rgba="{rgba}"/></material></visual>\n')
        col += f'    <collision>{at}<geometry>{g}</geometry></collision>\n'

    return (f'  <link name="{name}">\n'
            f'    <inertial><origin xyz="0 0 {_fmt(com_z)}"/><mass value="{_fmt(mass)}"/>'
            f'<inertia ixx="{ixx}" iyy="{iyy}" izz="{izz}" ixy="0" ixz="0" iyz="0"/></inertial>\n'
            f'{vis}{col}  </link>\n')


class Shape(NamedTuple):
    """One of a link's collision shapes, in the link's frame (the link runs along +z from
    0 to its length): ``kind`` "box" (``size`` its full extents x, y, z [m]) or "cylinder"
    (``size`` = (radius, length) [m], its axis along ``axis``), centred at z = ``z`` [m]."""

    kind: str
    z: float
    size: tuple[float, ...]
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)


def link_shapes(spec: HandSpec, length: float, bend_axis) -> list[Shape]:
    """The pad of a link beside its capsule (``hand.pad_width``; empty for a zero width).

    The capsule's section in the bending plane drawn out ``hand.pad_width`` across it: a
    box between the capsule's two end circles and a cylinder of the link radius along the
    bending axis at each end. Within the pad's width a body meets the link as it meets the
    capsule in the bending plane, but with the normal in that plane: an offset across it
    does not tilt it. A pad at least the capsule's diameter wide holds the capsule
    (:func:`pad_covers`), which then takes no part in contact.

    Parameters
    ----------
    spec : HandSpec
        The hand (its ``hand.pad_width`` and ``hand.link_radius`` [m]).
    length : float
        The link's length [m]; it runs along its frame's +z from 0.
    bend_axis : sequence of float, shape (3,)
        The joint axis the link bends about, its frame's x or y (either sign).

    Returns
    -------
    list of Shape
        The box, then the cylinders at z = 0 and z = ``length``, in the link's frame.
    """
    w, r = spec.hand.pad_width, spec.hand.link_radius
    if w <= 0.0:
        return []
    across = tuple(float(abs(a)) for a in bend_axis)
    box = (w, 2 * r, length) if across[0] else (2 * r, w, length)
    return [Shape("box", length / 2, box),
            *(Shape("cylinder", z, (r, w), across) for z in (0.0, length))]  # type: ignore[arg-type]


def pad_covers(spec: HandSpec) -> bool:
    """Whether the links' pads hold their capsules (``hand.pad_width`` >= 2
    ``hand.link_radius``): then the pads alone are the links' surfaces."""
    return spec.hand.pad_width >= 2 * spec.hand.link_radius


def _urdf_pads(shapes: Sequence[Shape]) -> list[tuple[str, str, str]]:
    """:func:`link_shapes` as (origin xyz, rpy, geometry) for :func:`_link`."""
    out = []
    for sh in shapes:
        if sh.kind == "box":
            rpy, g = "0 0 0", f'<box size="{" ".join(_fmt(v) for v in sh.size)}"/>'
        else:  # a URDF cylinder lies along z: turned onto y (about x) or x (about y)
            rpy = "1.57079633 0 0" if sh.axis[1] else "0 1.57079633 0"
            g = f'<cylinder radius="{_fmt(sh.size[0])}" length="{_fmt(sh.size[1])}"/>'
        out.append((f"0 0 {_fmt(sh.z)}", rpy, g))
    return out


def _joint(name: str, parent: str, child: str, xyz, rpy, axis, lo: float, hi: float,
           spec: HandSpec) -> str:
    return (f'  <joint name="{name}" type="revolute">\n'
            f'    <parent link="{parent}"/><child link="{child}"/>\n'
            f'    <origin xyz="{" ".join(_fmt(v) for v in xyz)}" rpy="{" ".join(_fmt(v) for v in rpy)}"/>\n'
            f'    <axis xyz="{" ".join(_fmt(v) for v in axis)}"/>\n'
            f'    <limit lower="{_fmt(lo)}" upper="{_fmt(hi)}" effort="{_fmt(spec.hand.torque_limit)}" '
            f'velocity="{_fmt(spec.max_speed)}"/>\n'
            f'  </joint>\n')


def _with_rotor(inertia: tuple[float, float, float], spec: HandSpec):
    """The link inertia plus the rotor's, added on all three principal axes.

    Only the joint axis matters for a joint that turns about it; adding the rotor inertia
    to one axis alone breaks the triangle inequality (Ixx + Izz >= Iyy), and Bullet then
    silently sets the whole tensor to zero ("Bad inertia tensor properties").
    """
    if spec.hand.rotor_armature:  # the rotor is the joint's armature instead (MJCF only)
        return tuple(inertia)
    return tuple(v + spec.hand.rotor_inertia for v in inertia)


def _finger_links(prefix: str, parent: str, xyz, rpy, bend_axis, spec: HandSpec,
                  base_joint: bool) -> str:
    """Links and joints of one finger; the root link points along the local +z."""
    r = spec.hand.link_radius
    out = []
    root_parent = parent
    root_xyz, root_rpy = xyz, rpy
    if base_joint:
        housing = f"{prefix}_housing"
        h = spec.hand.housing_inertia
        out.append(_link(housing, spec.hand.housing_mass, 0.0, _with_rotor((h, h, h), spec)))
        out.append(_joint(f"{prefix}_base", parent, housing, xyz, rpy, (0, 0, 1),
                          *spec.base_range, spec))
        root_parent, root_xyz, root_rpy = housing, (0, 0, 0), (0, 0, 0)
    cap1 = f'<capsule radius="{_fmt(r)}" length="{_fmt(spec.l1)}"/>'
    cap2 = f'<capsule radius="{_fmt(r)}" length="{_fmt(spec.l2)}"/>'
    m1, m2 = spec.hand.root_link_mass, spec.hand.tip_link_mass
    out.append(_link(f"{prefix}_link1", m1, spec.l1 / 2,
                     _with_rotor(_capsule_inertia(m1, r, spec.l1), spec), cap1, spec.l1 / 2,
                     pads=_urdf_pads(link_shapes(spec, spec.l1, bend_axis)),
                     pads_cover=pad_covers(spec)))
    out.append(_joint(f"{prefix}_root", root_parent, f"{prefix}_link1", root_xyz, root_rpy,
                      bend_axis, *spec.root_range, spec))
    out.append(_link(f"{prefix}_link2", m2, spec.l2 / 2,
                     _with_rotor(_capsule_inertia(m2, r, spec.l2), spec),
                     cap2, spec.l2 / 2, rgba="0.45 0.45 0.5 1",
                     pads=_urdf_pads(link_shapes(spec, spec.l2, bend_axis)),
                     pads_cover=pad_covers(spec)))
    out.append(_joint(f"{prefix}_tip", f"{prefix}_link1", f"{prefix}_link2", (0, 0, spec.l1),
                      (0, 0, 0), bend_axis, *spec.tip_range, spec))
    return "".join(out)


def palm_tiles(spec: HandSpec, nx: int, ny: int = 1) -> list[tuple[tuple[float, float, float],
                                                                  tuple[float, float, float]]]:
    """The palm's box as ``nx`` x ``ny`` tiles (along x and y): (centre, size) per tile [m],
    the palm link's frame. Their union is the palm; 1 x 1 is the palm itself."""
    px, py, pz = palm_size(spec)
    y0 = spec.hand.palm_centre_y
    return [((-px / 2 + (i + 0.5) * px / nx, y0 - py / 2 + (j + 0.5) * py / ny, -pz / 2),
             (px / nx, py / ny, pz)) for i in range(nx) for j in range(ny)]


def _tile_boxes(spec: HandSpec, nx: int) -> list[tuple[str, str]]:
    """``nx`` strips across x (:func:`palm_tiles`) as (origin xyz, box) for :func:`_link`."""
    return [(" ".join(_fmt(v) for v in c), f'<box size="{" ".join(_fmt(v) for v in size)}"/>')
            for c, size in palm_tiles(spec, nx)]


def urdf(spec: HandSpec, palm_tiles_x: int = 1) -> str:
    """The hand as URDF text. Inertias are meant to be loaded with
    ``URDF_USE_INERTIA_FROM_FILE`` (they include the rotor inertia). A URDF has no joint
    armature: ``hand.rotor_armature = 1`` is refused. ``palm_tiles_x`` > 1 gives the palm's
    collision as that many strips across x (:func:`palm_tiles`, the palm's whole depth in
    y; the same surface, its visual and inertia unchanged): Bullet then finds a contact
    point per strip a level body lands on in the first step, instead of one for the whole
    box (docs/engines.md, "Simulator facts")."""
    refuse_armature(spec)
    px, py, pz = palm_size(spec)
    box = f'<box size="{_fmt(px)} {_fmt(py)} {_fmt(pz)}"/>'
    palm = _link("palm", spec.hand.palm_mass, -pz / 2, PALM_INERTIA, box, -pz / 2,
                 rgba="0.3 0.3 0.35 1" if spec.hand.palm else "0.3 0.3 0.35 0.25",
                 origin_y=spec.hand.palm_centre_y, collide=bool(spec.hand.palm),
                 collision=_tile_boxes(spec, palm_tiles_x) if palm_tiles_x > 1 else None)
    parts = [
        '<?xml version="1.0"?>\n',
        f'<!-- catchplan hand: l1={_fmt(spec.l1)} l2={_fmt(spec.l2)} base={_fmt(spec.base)} m, '
        f'link radius {_fmt(spec.hand.link_radius)} m, torque {_fmt(spec.hand.torque_limit)} N m, '
        f'rotor inertia {_fmt(spec.hand.rotor_inertia)} kg m^2 per joint -->\n',
        '<robot name="catchplan_hand">\n',
        palm,
        # the knocking finger: at x = -base, its +x faces the centre
        _finger_links("R", "palm", (-spec.base, 0, 0), (0, 0, 0), (0, 1, 0), spec, True),
        # the mirrored finger: turned 180 deg about z, so its local +x faces the centre too
        _finger_links("L", "palm", (spec.base, 0, 0), (0, 0, math.pi), (0, 1, 0), spec, True),
        # the middle finger: local frame turned so that bending about +x leans toward y = 0
        _finger_links("M", "palm", (0, -spec.hand.middle_offset, 0), (0, 0, 0), (-1, 0, 0), spec, False),
        '</robot>\n',
    ]
    return "".join(parts)


# --- the same hand for MuJoCo ---------------------------------------------------------------


def _mj_inertial(mass: float, com_z: float, inertia) -> str:
    return (f'<inertial pos="0 0 {_fmt(com_z)}" mass="{_fmt(mass)}" '
            f'diaginertia="{" ".join(_fmt(v) for v in inertia)}"/>')


def _mj_joint(name: str, axis, lo: float, hi: float, limit_timeconst: float,
              armature: float = 0.0) -> str:
    return (f'<joint name="{name}" type="hinge" axis="{" ".join(_fmt(v) for v in axis)}" '
            f'range="{_fmt(lo)} {_fmt(hi)}" limited="true" damping="0" '
            f'armature="{_fmt(armature)}" frictionloss="0" '
            f'solreflimit="{_fmt(limit_timeconst)} 1"/>')


def _mj_pads(link: str, shapes: Sequence[Shape], rgba: str) -> str:
    """:func:`link_shapes` as MJCF geoms named ``{link}_pad{k}`` (:func:`hand_geoms`)."""
    out = []
    for k, sh in enumerate(shapes):
        name = f'name="{link}_pad{k}"'
        if sh.kind == "box":
            out.append(f'<geom {name} type="box" size="{" ".join(_fmt(v / 2) for v in sh.size)}" '
                       f'pos="0 0 {_fmt(sh.z)}" rgba="{rgba}"/>')
        else:
            r, length = sh.size
            a, b = ([_fmt(s * v * length / 2) for v in sh.axis] for s in (-1, 1))
            out.append(f'<geom {name} type="cylinder" size="{_fmt(r)}" fromto="{a[0]} {a[1]} '
                       f'{_fmt(sh.z)} {b[0]} {b[1]} {_fmt(sh.z)}" rgba="{rgba}"/>')
    return "".join(out)


def _mj_finger(prefix: str, xyz, yaw: float, bend_axis, spec: HandSpec, base_joint: bool,
               limit_timeconst: float) -> str:
    """One finger as nested MJCF bodies, the links and inertias of :func:`_finger_links`."""
    r = spec.hand.link_radius
    m1, m2 = spec.hand.root_link_mass, spec.hand.tip_link_mass
    yaw = float(_fmt(yaw))  # the angle the URDF's rpy says, to the digit
    arm = spec.hand.rotor_inertia if spec.hand.rotor_armature else 0.0
    frame = (f'pos="{" ".join(_fmt(v) for v in xyz)}" '
             f'quat="{_fmt(math.cos(yaw / 2))} 0 0 {_fmt(math.sin(yaw / 2))}"')
    link1 = (f'<body name="{prefix}_link1" {{at}}>'
             f'{_mj_joint(f"{prefix}_root", bend_axis, *spec.root_range, limit_timeconst, arm)}'
             f'{_mj_inertial(m1, spec.l1 / 2, _with_rotor(_capsule_inertia(m1, r, spec.l1), spec))}'
             f'<geom name="{prefix}_link1" type="capsule" size="{_fmt(r)}" '
             f'fromto="0 0 0 0 0 {_fmt(spec.l1)}" rgba="0.6 0.6 0.65 1"/>'
             f'{_mj_pads(f"{prefix}_link1", link_shapes(spec, spec.l1, bend_axis), "0.6 0.6 0.65 1")}'
             f'<body name="{prefix}_link2" pos="0 0 {_fmt(spec.l1)}">'
             f'{_mj_joint(f"{prefix}_tip", bend_axis, *spec.tip_range, limit_timeconst, arm)}'
             f'{_mj_inertial(m2, spec.l2 / 2, _with_rotor(_capsule_inertia(m2, r, spec.l2), spec))}'
             f'<geom name="{prefix}_link2" type="capsule" size="{_fmt(r)}" '
             f'fromto="0 0 0 0 0 {_fmt(spec.l2)}" rgba="0.45 0.45 0.5 1"/>'
             f'{_mj_pads(f"{prefix}_link2", link_shapes(spec, spec.l2, bend_axis), "0.45 0.45 0.5 1")}'
             f'<site name="{prefix}_tip_point" pos="0 0 {_fmt(spec.l2)}"/>'
             f'</body></body>')
    if not base_joint:
        return link1.format(at=frame) + "\n"
    h = spec.hand.housing_inertia
    inner = link1.format(at='pos="0 0 0"')
    return (f'<body name="{prefix}_housing" {frame}>'
            f'{_mj_joint(f"{prefix}_base", (0, 0, 1), *spec.base_range, limit_timeconst, arm)}'
            f'{_mj_inertial(spec.hand.housing_mass, 0.0, _with_rotor((h, h, h), spec))}'
            f'{inner}</body>\n')


def mjcf_hand(spec: HandSpec, limit_timeconst: float = 2.5e-4) -> tuple[str, str]:
    """The hand as MJCF: (the palm geom, the finger bodies) for a ``<worldbody>``, with
    the same links, masses, inertias (the rotor on the child link, as in :func:`urdf`)
    and joint order (:data:`JOINTS`) as the URDF. The palm is a static geom (the URDF's
    fixed base); joint limits are stiff constraints of time constant
    ``limit_timeconst`` [s] (Bullet's are hard). Geoms are named after their links."""
    px, py, pz = palm_size(spec)
    alpha = "1" if spec.hand.palm else "0.25"
    palm = (f'<geom name="palm" type="box" size="{_fmt(px / 2)} {_fmt(py / 2)} {_fmt(pz / 2)}" '
            f'pos="0 {_fmt(spec.hand.palm_centre_y)} {_fmt(-pz / 2)}" rgba="0.3 0.3 0.35 {alpha}"/>\n')
    fingers = (_mj_finger("R", (-spec.base, 0, 0), 0.0, (0, 1, 0), spec, True, limit_timeconst)
               + _mj_finger("L", (spec.base, 0, 0), math.pi, (0, 1, 0), spec, True, limit_timeconst)
               + _mj_finger("M", (0, -spec.hand.middle_offset, 0), 0.0, (-1, 0, 0), spec, False,
                            limit_timeconst))
    return palm, fingers


def mjcf(spec: HandSpec) -> str:
    """The hand alone as an MJCF document (the palm fixed in the world; what
    ``catchplan hand --mjcf`` writes), loadable by ``mujoco.MjModel.from_xml_string``."""
    palm, fingers = mjcf_hand(spec)
    return ('<mujoco model="catchplan_hand">\n'
            f'<!-- catchplan hand: l1={_fmt(spec.l1)} l2={_fmt(spec.l2)} base={_fmt(spec.base)} m, '
            f'rotor inertia {_fmt(spec.hand.rotor_inertia)} kg m^2 on each child link, as in '
            f'the URDF -->\n'
            '<compiler angle="radian" inertiafromgeom="false" autolimits="true"/>\n'
            f'<worldbody>\n{palm}{fingers}</worldbody>\n</mujoco>\n')


#: The hand's collision geoms (MJCF names): the palm and every link capsule.
HAND_GEOMS = ("palm", *(f"{f}_link{k}" for f in FINGERS for k in (1, 2)))


def hand_geoms(spec: HandSpec) -> dict[str, str]:
    """Every collision geom of the MJCF hand, named, to the link it belongs to: the palm
    (where ``hand.palm`` is on), each link's capsule (unless its pad holds it,
    :func:`pad_covers`) and its pad's shapes."""
    out = {"palm": "palm"} if spec.hand.palm else {}
    n = len(link_shapes(spec, 1.0, (0, 1, 0)))
    for g in HAND_GEOMS[1:]:
        if not (n and pad_covers(spec)):
            out[g] = g
        out.update({f"{g}_pad{k}": g for k in range(n)})
    return out
