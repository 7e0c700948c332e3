r"""The approaching phase of the cylinder catch (paper sec. IV-B, Fig. 9), in numbers.

Each finger moves in its own vertical plane. The falling cylinder (centre c, unit axis u,
radius R, length L; from vision: its 3-D position and orientation) cuts that plane in an
ellipse: its centre is where the axis pierces the plane, its semi-minor axis R lies across
the axis's projection, its semi-major axis :math:`R / |u \cdot n_p|` along it (n_p the
plane's normal), and the cut is on the cylinder only where the piercing point lies within
L/2 of the centre. For a level cylinder at axis angle :math:`\theta` to the F1-F2 line,
cut by the plane of F1 (normal x), the section is R tall and :math:`R/\cos\theta` wide.

The virtual contact distance in that plane is the distance from the finger (its two links
as segments, the fingertip joint held at 90 deg) to the ellipse, less the tip radius; the
root joint alone is driven on it by the scalar form of eq 5 (:func:`approach_update`), with
dd/dq1 and dd/dr_o by central differences of that distance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .virtual_contact import damping_squared


@dataclass(frozen=True)
class Section:
    """An ellipse in a finger's plane, in that plane's 2-D coordinates (h, z) [m]."""

    centre: np.ndarray  # (2,)
    semi_major: float
    semi_minor: float
    major_dir: np.ndarray  # unit (2,) along the axis's projection
    on_cylinder: bool  # the axis pierces the plane within the cylinder's length


def cross_section(centre3, axis3, radius: float, length: float, plane_point3, plane_normal3,
                  plane_h3) -> Section:
    """The cylinder's cut by the vertical plane through ``plane_point3`` with normal
    ``plane_normal3``; ``plane_h3`` is the plane's horizontal in-plane unit vector (the
    finger's push direction); the plane's second coordinate is world z (up)."""
    c = np.asarray(centre3, float)
    u = np.asarray(axis3, float)
    u = u / np.linalg.norm(u)
    n = np.asarray(plane_normal3, float)
    h = np.asarray(plane_h3, float)
    z = np.array([0.0, 0.0, 1.0])
    un = float(u @ n)
    if abs(un) < 1e-12:
        raise ValueError("the cylinder's axis is parallel to the finger's plane")
    t = float((np.asarray(plane_point3, float) - c) @ n) / un
    pierce = c + t * u
    o = np.asarray(plane_point3, float)
    centre = np.array([(pierce - o) @ h, (pierce - o) @ z])
    proj = np.array([u @ h, u @ z])
    nrm = np.linalg.norm(proj)
    major = proj / nrm if nrm > 1e-12 else np.array([1.0, 0.0])
    return Section(centre, radius / abs(un), radius, major, abs(t) <= length / 2)


def distance_to_ellipse(point, s: Section) -> float:
    """Signed distance [m] from a point in the plane to the ellipse's boundary (negative
    inside), exact to ~1e-12 m (Eberly's bisection on the closest-point parameter)."""
    p = np.asarray(point, float) - s.centre
    ca, sa = s.major_dir
    x = abs(ca * p[0] + sa * p[1])
    y = abs(-sa * p[0] + ca * p[1])
    a, b = s.semi_major, s.semi_minor
    inside = (x / a) ** 2 + (y / b) ** 2 < 1.0
    if y == 0.0 and x < a - b * b / a:
        # on the major axis, close to the centre: the nearest point is off the axis
        xe = a * a * x / (a * a - b * b)
        ye = b * math.sqrt(max(0.0, 1 - (xe / a) ** 2))
        d = math.hypot(x - xe, ye)
        return -d if inside else d
    # closest point (a^2 x / (t + a^2), b^2 y / (t + b^2)) with F(t) = 0, t in (-b^2, inf)
    def F(t):
        u, v = a * x / (t + a * a), b * y / (t + b * b)
        return u * u + v * v - 1.0

    lo = -b * b * (1 - 1e-15)  # F is +inf at -b^2 and falls monotonically to -1
    hi = math.hypot(a * x, b * y)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if F(mid) > 0:
            lo = mid
        else:
            hi = mid
    t = 0.5 * (lo + hi)
    xe = a * a * x / (t + a * a)
    ye = b * b * y / (t + b * b)
    d = math.hypot(x - xe, y - ye)
    return -d if inside else d


def approach_distance(q1: float, root, l1: float, l2: float, tip_radius: float, s: Section) -> float:
    """Virtual contact distance [m] in the finger's plane: the nearest point of the finger
    to the section's boundary, refined by golden-section search on the best segment, less
    the tip radius."""
    from scipy.optimize import minimize_scalar

    root = np.asarray(root, float)
    j = root + l1 * np.array([math.sin(q1), math.cos(q1)])
    t = j + l2 * np.array([math.cos(q1), -math.sin(q1)])
    best = math.inf
    for a_, b_ in ((root, j), (j, t)):
        us = np.linspace(0.0, 1.0, 41)
        ds = [distance_to_ellipse(a_ + u * (b_ - a_), s) for u in us]
        k = int(np.argmin(ds))
        lo, hi = us[max(k - 1, 0)], us[min(k + 1, len(us) - 1)]
        res = minimize_scalar(lambda u: distance_to_ellipse(a_ + u * (b_ - a_), s),
                              bounds=(lo, hi), method="bounded", options={"xatol": 1e-10})
        best = min(best, float(res.fun), float(min(ds)))
    return best - tip_radius


def approach_update(q1: float, root, l1: float, l2: float, tip_radius: float, s: Section,
                    d_cmd: float, dcentre, max_step: float | None = None, h: float = 1e-6) -> float:
    """Scalar eq 5 for the root joint on the section: q1 + J# (d_cmd - d - G dcentre)."""
    d = approach_distance(q1, root, l1, l2, tip_radius, s)
    J = (approach_distance(q1 + h, root, l1, l2, tip_radius, s)
         - approach_distance(q1 - h, root, l1, l2, tip_radius, s)) / (2 * h)
    G = np.zeros(2)
    for k in range(2):
        dc = np.zeros(2)
        dc[k] = h
        sp = Section(s.centre + dc, s.semi_major, s.semi_minor, s.major_dir, s.on_cylinder)
        sm = Section(s.centre - dc, s.semi_major, s.semi_minor, s.major_dir, s.on_cylinder)
        G[k] = (approach_distance(q1, root, l1, l2, tip_radius, sp)
                - approach_distance(q1, root, l1, l2, tip_radius, sm)) / (2 * h)
    step = J / (J * J + float(damping_squared(J))) * (d_cmd - d - G @ np.asarray(dcentre, float))
    if max_step is not None:
        step = max(-max_step, min(max_step, step))
    return q1 + step
