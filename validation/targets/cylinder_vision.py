r"""The cylinder seen by the vision heads: its model silhouette and where it puts the centre.

Under perspective a long cylinder's silhouette centroid is not the image of its centre:
triangulated as it stands it sits up to about 1.2 cm off (measured for the 5 cm x 20 cm
target). :func:`locate_cylinder` finds the centre whose model silhouette
(:func:`silhouette_centroid`, or the pixel ray-cast :func:`cylinder_silhouette`) has the
measured centroids; :func:`locator` gives :func:`catchplan.validation.vision.measure` the
function that does so for a cylinder of a given size.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..vision import Camera, moments, triangulate


def locator(radius: float, length: float):
    """``locate(cams, centroids, axis, start=)`` for :func:`..vision.measure`: the centre
    of a cylinder of ``radius`` and ``length`` [m] (:func:`locate_cylinder`)."""
    return functools.partial(_locate, radius=radius, length=length)


def _locate(cams, centroids, axis, start=None, *, radius: float, length: float) -> np.ndarray:
    return locate_cylinder(cams, centroids, axis, radius, length, start=start)


def cylinder_silhouette(cam: Camera, centre, axis, radius: float, length: float) -> np.ndarray:
    """The mask (height, width) of the pixels whose sample ray hits a solid cylinder
    (centre, unit axis, radius, length [m]) -- what the renderer fills, without occlusion.

    A ray hits the finite cylinder where its stretch inside the infinite cylinder overlaps
    its stretch between the two cap planes; only the pixels of the cylinder's projected
    bounding box are tested.
    """
    c = np.asarray(centre, float)
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    # bounding box of the projected corners of the cylinder's bounding prism
    e1, e2 = _perpendicular_basis(a)
    corners = np.array([c + s * length / 2 * a + radius * (i * e1 + j * e2)
                        for s in (-1, 1) for i in (-1, 1) for j in (-1, 1)])
    uv = cam.project(corners)
    u0, v0 = np.maximum(np.floor(uv.min(0)).astype(int) - 1, 0)
    u1 = min(int(np.ceil(uv[:, 0].max())) + 1, cam.width)
    v1 = min(int(np.ceil(uv[:, 1].max())) + 1, cam.height)
    mask = np.zeros((cam.height, cam.width), bool)
    if u0 >= u1 or v0 >= v1:
        return mask
    jj, ii = np.meshgrid(np.arange(u0, u1), np.arange(v0, v1))
    o, d = cam.ray(np.stack([jj + 0.5, ii + 0.5], -1))
    w = o - c
    # infinite cylinder: |(w + t d) - ((w + t d) . a) a|^2 <= r^2
    dp = d - (d @ a)[..., None] * a
    wp = w - (w @ a)[..., None] * a
    A = np.einsum("...k,...k", dp, dp)
    B = 2 * np.einsum("...k,...k", dp, wp)
    C = np.einsum("...k,...k", wp, wp) - radius * radius
    disc = B * B - 4 * A * C
    ok = disc >= 0
    sq = np.sqrt(np.where(ok, disc, 0.0))
    A_ = np.where(A > 1e-18, A, 1e-18)
    t1, t2 = (-B - sq) / (2 * A_), (-B + sq) / (2 * A_)
    # slab between the caps: |(w + t d) . a| <= L/2
    da, wa = d @ a, w @ a
    with np.errstate(divide="ignore", invalid="ignore"):
        s1 = (-length / 2 - wa) / da
        s2 = (length / 2 - wa) / da
    lo_s, hi_s = np.minimum(s1, s2), np.maximum(s1, s2)
    par = np.abs(da) < 1e-12  # ray parallel to the caps: inside the slab or never
    lo_s = np.where(par, np.where(np.abs(wa) <= length / 2, -np.inf, np.inf), lo_s)
    hi_s = np.where(par, np.where(np.abs(wa) <= length / 2, np.inf, -np.inf), hi_s)
    # a ray along the axis direction (A ~ 0) is inside the infinite cylinder throughout or never
    along = A <= 1e-18
    t1 = np.where(along, np.where(C <= 0, -np.inf, np.inf), t1)
    t2 = np.where(along, np.where(C <= 0, np.inf, -np.inf), t2)
    hit = (ok | along) & (np.maximum(t1, lo_s) <= np.minimum(t2, hi_s)) & (np.minimum(t2, hi_s) > 0)
    mask[v0:v1, u0:u1] = hit
    return mask


def _perpendicular_basis(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors e1, e2 with (a, e1, e2) orthonormal: e1 = a x z (a x x for a
    near-vertical a), e2 = a x e1 (``a`` a unit vector)."""
    ax, ay, az = float(a[0]), float(a[1]), float(a[2])
    if abs(az) < 0.9:
        e1 = (ay, -ax, 0.0)  # a x (0, 0, 1)
    else:
        e1 = (0.0, az, -ay)  # a x (1, 0, 0)
    n = math.sqrt(e1[0] ** 2 + e1[1] ** 2 + e1[2] ** 2)
    x, y, z = e1[0] / n, e1[1] / n, e1[2] / n
    return np.array([x, y, z]), np.array([ay * z - az * y, az * x - ax * z, ax * y - ay * x])


#: Points per arc of a cap's outline in :func:`silhouette_centroid`.
ARC_POINTS = 32
_ARC = np.linspace(0.0, 1.0, ARC_POINTS)


def silhouette_centroid(cam: Camera, centre, axis, radius: float,
                        length: float) -> np.ndarray | None:
    r"""The area centroid (u, v) [px] of a solid cylinder's silhouette, from its outline.

    The cylinder is convex, so its silhouette is the convex region bounded by an arc of
    each cap's projected rim and the two *contour generators*: the side's lines where the
    view ray grazes it. With :math:`w = c - e` (centre minus eye) and the rim point
    :math:`c + s a + R(\cos\phi\, e_1 + \sin\phi\, e_2)`, the side's normal at angle
    :math:`\phi` turns away from the eye where
    :math:`g(\phi) = w_1\cos\phi + w_2\sin\phi + R > 0`; the view ray grazes the side
    where g = 0, at the same two angles :math:`\phi_\pm` along the whole length. The
    outline runs along one cap's rim from :math:`\phi_+` to :math:`\phi_-`, down a
    generator, back along the other's rim, up the other generator; on a cap that faces the
    eye it is the rim's far arc (g > 0), on one that faces away the near arc (g < 0).
    Where the eye lies within the side's extension there is no generator and the
    silhouette is the near cap's rim. The polygon's centroid (:data:`ARC_POINTS` per arc)
    is the convex hull's to 0.01 px (test); the pixel sampling of a rendered blob moves
    its centroid by 0.05 px typically, 0.5 px at most. None where part of the outline lies
    behind the camera's near plane.
    """
    c = np.asarray(centre, float)
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    e1, e2 = _perpendicular_basis(a)
    w = c - cam._eye
    w1, w2, wa = float(w @ e1), float(w @ e2), float(w @ a)
    rho = math.hypot(w1, w2)
    if rho <= radius:
        ends = np.array([-math.copysign(length / 2, wa)])
        phis = 2 * math.pi * _ARC[None, :-1]
    else:
        base, half = math.atan2(w2, w1), math.acos(-radius / rho)
        far, near = -2 * half, 2 * math.pi - 2 * half  # the two ways from phi_+ to phi_-
        top = far if wa < -length / 2 else near  # the cap at +L/2 faces the eye?
        bottom = far if wa > length / 2 else near
        ends = np.array([length / 2, -length / 2])
        phis = np.stack([base + half + top * _ARC, base - half - bottom * _ARC])
    Rw, Ra, R1, R2 = (cam.rotation @ np.column_stack([w, a, e1, e2])).T
    pc = ((Rw + ends[:, None] * Ra)[:, None, :]
          + radius * (np.cos(phis)[..., None] * R1 + np.sin(phis)[..., None] * R2))
    if pc[..., 2].min() <= cam.near:
        return None
    uv = pc[..., :2] / pc[..., 2:3] * cam.focal_px + cam.principal_point
    return _polygon_centroid(uv.reshape(-1, 2))


def _polygon_centroid(P: np.ndarray) -> np.ndarray:
    """The area centroid of the closed polygon through the points ``P`` (n, 2) in turn
    (the shoelace sums; the closing edge from the last point to the first included)."""
    Q = np.concatenate([P[1:], P[:1]])
    cross = P[:, 0] * Q[:, 1] - Q[:, 0] * P[:, 1]
    return (cross @ (P + Q)) / (3.0 * cross.sum())


def locate_cylinder(cams, centroids, axis, radius: float, length: float,
                    iterations: int = 2, start: np.ndarray | None = None) -> np.ndarray:
    """The centre [m] of a cylinder of known size from its measured image centroids.

    Under perspective a long cylinder's silhouette centroid is not the image of its centre
    (the nearer end looks bigger): triangulated as it stands it misses by up to about a
    centimetre (measured for the 5 cm x 20 cm target 0.75 m from the cameras). Each
    iteration takes the model silhouette's centroid (:func:`silhouette_centroid`, from its
    outline; the pixel ray-cast :func:`cylinder_silhouette` where the outline is not in
    front of the camera) at the current estimate, removes its offset from the projected
    centre from the measured centroid in each view, and triangulates again. ``start``: the
    centroids' triangulation, where the caller has it already.
    """
    cents = [np.asarray(c, float) for c in centroids]
    pos = triangulate(cams, cents) if start is None else start
    for _ in range(iterations):
        fixed = []
        for cam, c in zip(cams, cents):
            model = silhouette_centroid(cam, pos, axis, radius, length)
            if model is None:
                m = moments(cylinder_silhouette(cam, pos, axis, radius, length))
                if m.m00 < 1:
                    return pos
                model = m.centroid
            fixed.append(c - (model - cam.project(pos)))
        pos = triangulate(cams, fixed)
    return pos
