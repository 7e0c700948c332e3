r"""The strike in the simulated hand: who strikes, and where each tip meets the cylinder.

Fingers. The two side fingers turn on their base joints to face the middle finger, so
all three bend in planes x = const: ``M`` at x = 0 pushes +y, ``R`` (x =
-``finger.base``) and ``L`` (x = +``finger.base``) push -y; the side fingers' bases are
``hand.middle_offset`` from M's in y. For :math:`\theta \ge 0` F1 is ``M``, F2 is ``L``
and F3 is ``R``; for :math:`\theta < 0` the strategy is mirrored in x: F2 is ``R`` and
F3 is ``L`` (:func:`roles`). So the F1-F2 interval of the analytic model is
``finger.base``, and the cylinder frame of docs/design.md is the world frame shifted to
the catch centre :func:`catch_centre` -- midway between F1's and F2's planes in x and
between the fingers' bases in y (the paper's assumption 4: the cylinder's centre over the
hand centre, which for the cylinder catch is this point).

Strike. With the tip joint at 90 deg a fingertip runs on a circle of radius
:math:`A = \sqrt{l_1^2 + l_2^2}` about its root (eq 11, :mod:`catchplan.kinematics`);
each striker meets the cylinder's side at the height of its axis, where the contact
normal is horizontal (the analytic model's contact): the tip centre sits
:math:`h = ((R + r) + (D/2)\sin\theta)/\cos\theta` from the centre across the F1-F2 line,
i.e. :math:`u = y_{gap}/2 - h` ahead of its base, so
:math:`q_{1,hit} = \arcsin(u/A) - \arctan(l_2/l_1)` and the centre's height at the strike
is :math:`z_{hit} = \sqrt{A^2 - u^2}` (:func:`strike_geometry`). Off the catch centre each
striker's own contact angle follows from the measured centre (:func:`strike_angles`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kinematics import bent_radius, bent_tip, bent_tip_jacobian
from ..params import Params


@dataclass(frozen=True)
class Roles:
    """F1, F2, F3 for the sign of theta."""

    sign: int  # +1 for theta >= 0, -1 mirrored

    @property
    def f1(self) -> str:
        return "M"

    @property
    def f2(self) -> str:
        return "L" if self.sign > 0 else "R"

    @property
    def f3(self) -> str:
        return "R" if self.sign > 0 else "L"


def roles(theta: float) -> Roles:
    return Roles(1 if theta >= 0 else -1)


def catch_centre(p: Params, theta: float) -> np.ndarray:
    """The catch centre (x, y) [m]: midway between F1's and F2's planes and the bases."""
    return np.array([roles(theta).sign * p.finger.base / 2, -p.hand.middle_offset / 2])


def base_point(p: Params, finger: str) -> np.ndarray:
    """A finger's root-joint position (x, y, z) [m] in the world."""
    f = p.finger
    return {"R": np.array([-f.base, 0.0, 0.0]), "L": np.array([f.base, 0.0, 0.0]),
            "M": np.array([0.0, -p.hand.middle_offset, 0.0])}[finger]


def push_direction(finger: str) -> np.ndarray:
    """Horizontal unit vector along which the finger's tip moves as q1 grows."""
    return np.array([0.0, 1.0, 0.0]) if finger == "M" else np.array([0.0, -1.0, 0.0])


def tip_in_plane(q1: float, p: Params) -> np.ndarray:
    """(u, z) of the tip point with the tip joint at 90 deg [m] (eq 11)."""
    return np.array(bent_tip(q1, p.finger.l1, p.finger.l2))


@dataclass(frozen=True)
class StrikeGeometry:
    theta: float  # signed axis angle [rad]
    u: float  # tip ahead of its base at contact [m]
    q1_hit: float  # root angle at contact [rad]
    z_hit: float  # centre height at the strike [m]
    reachable: bool

    def tip_velocity(self, finger: str, root_speed: float, p: Params) -> np.ndarray:
        """World velocity [m/s] of the finger's tip at contact for root speed [rad/s]."""
        du, dz = bent_tip_jacobian(self.q1_hit, p.finger.l1, p.finger.l2)
        return root_speed * (du * push_direction(finger) + np.array([0.0, 0.0, dz]))


def strike_geometry(theta: float, p: Params) -> StrikeGeometry:
    """Where F1 and F2 meet the cylinder at axis angle ``theta`` [rad] (both alike)."""
    f, c = p.finger, p.cylinder
    th = abs(theta)
    r = f.tip_radius
    D = p.hand.finger_interval
    h = ((c.radius + r) + (D / 2) * math.sin(th)) / math.cos(th)
    u = p.hand.middle_offset / 2 - h
    A = bent_radius(f.l1, f.l2)
    if abs(u) >= A:
        return StrikeGeometry(theta, u, math.nan, math.nan, False)
    q1 = math.asin(u / A) - math.atan2(f.l2, f.l1)
    z = math.sqrt(A * A - u * u)
    # reachable: within the root's range, and struck before the cylinder lies on the palm
    return StrikeGeometry(theta, u, q1, z, p.hand.root_min < q1 < p.hand.root_max
                          and z > c.radius)


def strike_angles(theta: float, centre_xy, p: Params, fingers) -> tuple[float, dict]:
    """For a cylinder at axis angle ``theta`` [rad] whose centre is at ``centre_xy`` [m]
    (the catch centre, or wherever vision puts it): the centre height at which both
    strikers meet it together, and each one's root angle then.

    Each striker's tip meets the side at the axis's height where its plane cuts the axis
    (u_i ahead of its base, height sqrt(A^2 - u_i^2)); off centre those heights differ, so
    the strike is at their mean and each root angle is where its tip sphere touches the
    cylinder there (3-D distance to the axis R + r, the tip on its rising arc). At the
    catch centre this is :func:`strike_geometry`.
    """
    f, c = p.finger, p.cylinder
    A = bent_radius(f.l1, f.l2)
    R = c.radius + f.tip_radius
    ax = np.array([math.cos(theta), math.sin(theta), 0.0])
    xc, yc = float(centre_xy[0]), float(centre_xy[1])
    us = {}
    for fg in fingers:
        base = base_point(p, fg)
        y_axis = yc + (base[0] - xc) * math.tan(theta)
        side = -1.0 if fg == "M" else 1.0  # M meets the -y side, R and L the +y side
        y_contact = y_axis + side * R / math.cos(theta)
        us[fg] = float((y_contact - base[1]) * push_direction(fg)[1])
    if any(abs(u) >= A for u in us.values()):
        return math.nan, {}
    z_hit = float(np.mean([math.sqrt(A * A - u * u) for u in us.values()]))
    centre = np.array([xc, yc, z_hit])
    phi = math.atan2(f.l2, f.l1)
    q1s = {}
    for fg in fingers:
        q1 = _touch_angle(p, base_point(p, fg), push_direction(fg), centre, ax, R,
                          math.asin(us[fg] / A) - phi)
        if q1 is None:
            return math.nan, {}
        q1s[fg] = q1
    return z_hit, q1s


#: Root angles scanned either side of the in-plane estimate in :func:`_touch_angle` [rad].
TOUCH_SCAN = np.radians(np.linspace(-25.0, 25.0, 11))


def _touch_angle(p: Params, base, h, centre, ax, R: float, q_mid: float) -> float | None:
    """The root angle near ``q_mid`` at which the rising tip sphere first touches the
    cylinder: the first sign change (outside to touching) of its distance to the axis
    minus R over :data:`TOUCH_SCAN`, then Brent's method to 1e-15 rad."""
    from scipy.optimize import brentq

    bx, by, bz = (float(x) for x in base)
    hx, hy = float(h[0]), float(h[1])
    cx, cy, cz = (float(x) for x in centre)
    ax0, ax1, ax2 = (float(x) for x in ax)
    l1, l2 = p.finger.l1, p.finger.l2

    def gap(q1):
        u, z = bent_tip(q1, l1, l2)
        rx, ry, rz = bx + u * hx - cx, by + u * hy - cy, bz + z - cz
        along = rx * ax0 + ry * ax1 + rz * ax2
        return math.sqrt(max(rx * rx + ry * ry + rz * rz - along * along, 0.0)) - R

    qs = [q_mid + float(d) for d in TOUCH_SCAN]
    gs = [gap(q) for q in qs]
    k = next((i for i in range(len(qs) - 1) if gs[i] > 0 >= gs[i + 1]), None)
    if k is None:
        return None
    if gs[k + 1] == 0:
        return qs[k + 1]
    return brentq(gap, qs[k], qs[k + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps)


#: The side fingers' base angles when they face the middle finger [rad].
FACE_MIDDLE = {"R": -math.pi / 2, "L": math.pi / 2}


#: The strikers F1 and F2 of :func:`striker_chains` (the mirrored strike's R is L's image).
STRIKERS = ("M", "L")


def root_index(i: int) -> int:
    """The root joint's index among striker ``i``'s joints (:data:`catchplan.finger.JOINTS`)."""
    from ..finger import JOINTS

    return JOINTS[STRIKERS[i]].index(f"{STRIKERS[i]}_root")


def striker_chains(theta: float, p: Params) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    r"""F1's and F2's chains at their contacts for the planned strike at ``|theta|``: each
    mass matrix M and contact-point Jacobian J_c (the joints of :data:`STRIKERS` in
    :data:`catchplan.finger.JOINTS` order; the
    cylinder frame of docs/design.md). M at its hit angle, L facing it (the mirrored
    strike's R is L's mirror image), tip joints at 90 deg (:func:`catchplan.finger.
    point_chain`; the contact point sits ``finger.tip_radius`` from the tip point along the
    normal into the cylinder)."""
    from .. import finger

    th = abs(theta)
    g = strike_geometry(th, p)
    nn = np.array([-math.sin(th), math.cos(th), 0.0])  # F1's normal into the cylinder
    r = p.finger.tip_radius
    c1 = finger.point_chain("M", {"M_root": g.q1_hit, "M_tip": math.pi / 2}, r * nn, p)
    c2 = finger.point_chain("L", {"L_base": FACE_MIDDLE["L"], "L_root": g.q1_hit,
                                  "L_tip": math.pi / 2}, -r * nn, p)
    return c1, c2


def striker_mobility(theta: float, p: Params) -> tuple[np.ndarray, np.ndarray]:
    r"""F1's and F2's own mobility W = J_c M^-1 J_c^T at their contacts (3 x 3 each,
    [1/kg]), every joint free (:func:`striker_chains`; NaN out of the finger's reach)."""
    (M1, J1), (M2, J2) = striker_chains(theta, p)
    return J1 @ np.linalg.solve(M1, J1.T), J2 @ np.linalg.solve(M2, J2.T)
