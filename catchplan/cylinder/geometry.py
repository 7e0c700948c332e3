r"""Where F1 and F2 meet the cylinder (paper sec. IV-A, eq 14's geometry), in numbers.

Cylinder frame (docs/design.md): the horizontal plane, x along the line from F1 to F2 (the
fingers ``hand.finger_interval`` = D apart, F1 on x = -D/2 pushing +y, F2 on x = +D/2
pushing -y), :math:`\theta` the axis angle from x, counter-clockwise positive. For
:math:`\theta < 0` the strategy is mirrored (F1 and F2 swap sides) and every number is that
of :math:`|\theta|`. The contacts sit a (F1) and b (F2) from the centre G along the axis,
:math:`a + b = D/\cos\theta + 2(R + r)\tan\theta` (derived in
:mod:`catchplan.derive.cylinder`, evaluated here from the generated code).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._generated import cylinder as _g
from ..errors import CatchplanError
from ..params import Params


class BadAngle(CatchplanError):
    """An axis angle at or beyond +-90 deg."""


def check_theta(theta: float) -> float:
    r"""An axis angle, refused beyond the open range (-90, 90) deg.

    Parameters
    ----------
    theta : float
        The axis angle [rad].

    Returns
    -------
    float
        ``theta`` unchanged.

    Raises
    ------
    BadAngle
        Where ``theta`` is not finite or :math:`|\theta| \ge \pi/2`.
    """
    if not math.isfinite(theta) or abs(theta) >= math.pi / 2:
        raise BadAngle(f"theta={math.degrees(theta):g} deg is out of range; valid range (-90, 90) deg")
    return theta


@dataclass(frozen=True)
class Geometry:
    r"""Contact geometry at axis angle theta (>= 0 after mirroring), in the cylinder frame.

    Parameters
    ----------
    theta : float
        :math:`|\theta|` [rad].
    a, b : float
        F1's and F2's contacts from G along the axis [m] (eq 14's moment arms).
    p1, p2 : numpy.ndarray
        The contact points (x, y) [m], shape (2,).
    on_cylinder : bool
        Whether both contacts lie on the side surface (:math:`|s| \le L/2`).
    """

    theta: float
    a: float  # F1's contact from G along the axis
    b: float  # F2's contact from G along the axis
    p1: np.ndarray  # contact points (x, y) in the cylinder frame
    p2: np.ndarray
    on_cylinder: bool  # both contacts on the side surface (|s| <= L/2)


def geometry(theta: float, p: Params, D: float | None = None, g=(0.0, 0.0)) -> Geometry:
    r"""The contacts of F1 and F2 with the cylinder (eq 14's moment arms).

    Parameters
    ----------
    theta : float
        The axis angle [rad], :math:`|\theta| < \pi/2`.
    p : Params
        The parameter set.
    D : float, optional
        The distance between F1's and F2's lines [m] (``hand.finger_interval``).
    g : tuple of float, shape (2,)
        The centre G's offset (x, y) from the hand centre [m].

    Returns
    -------
    Geometry
        The arms a and b [m] along the axis from G to each contact, and the contact points.
    """
    th = abs(check_theta(theta))
    c = p.cylinder
    D = p.hand.finger_interval if D is None else D
    out = dict(zip(_g.OUTPUTS["strike_normal"],
                   _g.strike_normal(th, D, c.radius, p.finger.tip_radius, c.length, c.mass,
                                    g[0], g[1], 0.0, 0.0)))
    a, b = float(out["a"]), float(out["b"])
    return Geometry(th, a, b, np.array([out["p1_x"], out["p1_y"]], float),
                    np.array([out["p2_x"], out["p2_y"]], float),
                    bool(max(a, b) <= c.length / 2 and min(a, b) >= -c.length / 2))


def squeeze_angle(theta: float, p: Params, D: float | None = None, g=(0.0, 0.0)) -> float:
    """The angle between the line joining the two contact points and their normals.

    Parameters
    ----------
    theta : float
        The axis angle [rad].
    p : Params
        The parameter set.
    D : float, optional
        The distance between F1's and F2's lines [m] (default ``hand.finger_interval``).
    g : tuple of float, shape (2,)
        The centre G's offset (x, y) from the hand centre [m].

    Returns
    -------
    float
        The angle [rad]: 0 where the two pushes meet head on; past the friction angle the
        rigid strike jams (:class:`~catchplan.cylinder.Jammed`).
    """
    geo = geometry(theta, p, D, g)
    d = geo.p2 - geo.p1
    nn = np.array([-math.sin(geo.theta), math.cos(geo.theta)])
    return math.acos(min(1.0, abs(d @ nn) / np.linalg.norm(d)))
