r"""Two 1 kHz vision heads: pinhole cameras, colour segmentation, image moments, stereo.

Each head renders a 128 x 128 image per tick (:func:`render`, pybullet's TinyRenderer),
and measures it the way the paper's column-parallel vision chip does: a threshold on the
target's colour gives a binary image, whose moments

.. math:: m_{pq} = \sum_{u,v} u^p v^q \, b(u, v)

give the area m00, the centroid (m10/m00, m01/m00) and, from the central second moments,
the orientation of an elongated blob (a cylinder's axis). The two centroids are
triangulated into a 3-D point (:func:`triangulate`), and the two image orientations into a
3-D axis (:func:`axis_from_views`).

Pixel convention: column u to the right, row v down, pixel (v, u) covers
[u, u + 1) x [v, v + 1), so a pixel's centre is at (u + 0.5, v + 0.5). Everything but
:func:`render` is plain numpy and is tested on drawn images.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

#: Image size of the vision chip [px].
SIZE = 128
#: Where the renderer's image centre sits relative to (W/2, H/2) [px]; see
#: :attr:`Camera.principal_point`.
RENDER_OFFSET = (0.5, -0.5)


@dataclass(frozen=True)
class Camera:
    """A pinhole camera at ``eye`` looking at ``target`` (world, m), ``fov_deg`` vertical.

    The camera frame is OpenGL's (x right, y up, looking along -z), as pybullet's
    ``computeViewMatrix`` builds it.
    """

    name: str
    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fov_deg: float = 40.0
    width: int = SIZE
    height: int = SIZE
    near: float = 0.05
    far: float = 3.0

    @cached_property
    def focal_px(self) -> float:
        """Focal length [px] (square pixels)."""
        return 0.5 * self.height / math.tan(math.radians(self.fov_deg) / 2)

    @cached_property
    def principal_point(self) -> np.ndarray:
        """(cx, cy) [px] in this module's pixel convention. pybullet's TinyRenderer samples
        pixel (row i, column j) at (u, v) = (j + 1, i) of the ideal image, so the image
        centre falls at (W/2 + 0.5, H/2 - 0.5) (measured: a 1 cm sphere's centroid sat
        +0.5, -0.5 px from the ideal projection everywhere in view)."""
        return np.array([self.width / 2 + RENDER_OFFSET[0], self.height / 2 + RENDER_OFFSET[1]])

    @cached_property
    def rotation(self) -> np.ndarray:
        """Rows: camera x (right), y (down), z (forward) in world coordinates."""
        eye = np.asarray(self.eye, float)
        fwd = np.asarray(self.target, float) - eye
        fwd /= np.linalg.norm(fwd)
        right = np.cross(fwd, np.asarray(self.up, float))
        right /= np.linalg.norm(right)
        down = np.cross(fwd, right)
        return np.stack([right, down, fwd])

    def project(self, points) -> np.ndarray:
        """World points (..., 3) [m] to pixel coordinates (..., 2) [px]."""
        pc = (np.asarray(points, float) - np.asarray(self.eye, float)) @ self.rotation.T
        uv = pc[..., :2] / pc[..., 2:3]
        return uv * self.focal_px + self.principal_point

    def ray(self, uv) -> tuple[np.ndarray, np.ndarray]:
        """The viewing ray of pixel coordinates ``uv`` (..., 2): origin and unit direction."""
        uv = np.asarray(uv, float)
        xy = (uv - self.principal_point) / self.focal_px
        d_cam = np.concatenate([xy, np.ones(xy.shape[:-1] + (1,))], -1)
        d = d_cam @ self.rotation
        unit = d / np.linalg.norm(d, axis=-1, keepdims=True)
        return np.broadcast_to(np.asarray(self.eye, float), d.shape), unit

    def view_matrix(self) -> list[float]:
        """pybullet's column-major view matrix."""
        Rw = self.rotation
        # OpenGL camera axes: x right, y up, z backward
        R_gl = np.stack([Rw[0], -Rw[1], -Rw[2]])
        t = -R_gl @ np.asarray(self.eye, float)
        M = np.eye(4)
        M[:3, :3] = R_gl
        M[:3, 3] = t
        return M.T.reshape(-1).tolist()

    def projection_matrix(self) -> list[float]:
        """pybullet's column-major OpenGL projection matrix (vertical FOV)."""
        f = 1.0 / math.tan(math.radians(self.fov_deg) / 2)
        a = self.width / self.height
        n, fa = self.near, self.far
        M = np.array([[f / a, 0, 0, 0], [0, f, 0, 0],
                      [0, 0, (fa + n) / (n - fa), 2 * fa * n / (n - fa)], [0, 0, -1, 0]])
        return M.T.reshape(-1).tolist()


def default_cameras() -> tuple[Camera, Camera]:
    """The two vision heads: 0.75 m from a point 0.15 m above the palm plane, at azimuths
    45 deg either side of the catch plane's normal and at elevations of 10 and 30 deg, both
    aimed at that point. The different elevations tilt the baseline out of the horizontal
    plane, so that no horizontal line (a falling cylinder's axis) is parallel to it -- a
    line along the baseline lies in one plane with both camera centres and its direction
    cannot be recovered. At that range a pixel is about 4 mm and the 3.5 cm ball about
    18 px across; the views reach about 0.4 m above the palm plane, some 60 ms of the
    ball's fall at 4.4 m/s."""
    target = (0.0, 0.0, 0.15)
    out = []
    for name, az, el_deg in (("left_head", -135.0, 10.0), ("right_head", -45.0, 30.0)):
        r, el = 0.75, math.radians(el_deg)
        a = math.radians(az)
        eye = (r * math.cos(el) * math.cos(a), r * math.cos(el) * math.sin(a),
               target[2] + r * math.sin(el))
        out.append(Camera(name, eye, target, fov_deg=40.0))
    return out[0], out[1]


def film_camera() -> Camera:
    """A third camera for filmstrips: facing the catch plane from the front (-y)."""
    return Camera("film", (0.0, -0.55, 0.10), (0.0, 0.0, 0.10), fov_deg=32.0,
                  width=240, height=240)


def film_top_camera() -> Camera:
    """The filmstrip's second view: from above, looking down on the palm (a cylinder's
    turn is about the vertical axis, invisible from the front)."""
    return Camera("film-top", (0.0, -0.03, 0.60), (0.0, -0.03, 0.0), up=(0.0, 1.0, 0.0),
                  fov_deg=32.0, width=240, height=240)


# --- segmentation and moments --------------------------------------------------------------


@dataclass(frozen=True)
class ColourRule:
    """A pixel belongs to the target where its red channel is at least ``min_red`` and
    green and blue are below ``ratio`` times red (an orange-red target on a white or grey
    scene)."""

    min_red: int = 90
    ratio_green: float = 0.6
    ratio_blue: float = 0.45

    def mask(self, rgb: np.ndarray) -> np.ndarray:
        r = rgb[..., 0].astype(np.int32)
        # integer form of g < ratio r, b < ratio r (ratios in 1/256 steps)
        kg = int(round(self.ratio_green * 256))
        kb = int(round(self.ratio_blue * 256))
        return ((r >= self.min_red) & ((rgb[..., 1].astype(np.int32) << 8) < kg * r)
                & ((rgb[..., 2].astype(np.int32) << 8) < kb * r))


#: Colour of targets in the simulator (RGBA) that :class:`ColourRule` picks out.
TARGET_RGBA = (1.0, 0.35, 0.05, 1.0)


@dataclass(frozen=True)
class Moments:
    """Raw image moments up to second order of a binary image [px units]."""

    m00: float
    m10: float
    m01: float
    m20: float
    m11: float
    m02: float

    @property
    def centroid(self) -> np.ndarray:
        """(u, v) [px]; NaN for an empty image."""
        if self.m00 <= 0:
            return np.array([np.nan, np.nan])
        return np.array([self.m10 / self.m00, self.m01 / self.m00])

    @property
    def central(self) -> tuple[float, float, float]:
        """Central second moments mu20, mu11, mu02 divided by m00 [px^2]."""
        u, v = self.centroid
        return (self.m20 / self.m00 - u * u, self.m11 / self.m00 - u * v, self.m02 / self.m00 - v * v)

    @property
    def orientation(self) -> float:
        """Angle [rad] of the blob's major axis from the +u axis toward +v, in (-pi/2, pi/2]."""
        a, b, c = self.central
        return 0.5 * math.atan2(2 * b, a - c)

    @property
    def elongation(self) -> float:
        """Ratio of the major to the minor axis of the blob's equivalent ellipse."""
        a, b, c = self.central
        s = math.hypot(a - c, 2 * b)
        lo = max((a + c - s) / 2, 1e-12)
        return math.sqrt(((a + c + s) / 2) / lo)


def moments(mask: np.ndarray) -> Moments:
    """Moments of a binary image (rows v, columns u), pixel centres at half-integers.

    Sums over the set pixels only (their flat indices), so the cost is one scan of the
    image plus a few operations per target pixel.
    """
    h, w = mask.shape
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return Moments(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    v, u = np.divmod(idx, w)
    u = u + 0.5
    v = v + 0.5
    return Moments(float(idx.size), float(u.sum()), float(v.sum()), float(u @ u),
                   float(u @ v), float(v @ v))


# --- stereo ------------------------------------------------------------------------------


def triangulate(cams, uvs) -> np.ndarray:
    """The 3-D point closest, in the least-squares sense, to the viewing rays of the pixel
    coordinates ``uvs`` (one (u, v) per camera) [m]. Needs two or more rays."""
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for cam, uv in zip(cams, uvs):
        o, d = cam.ray(uv)
        P = np.eye(3) - np.outer(d, d)
        A += P
        b += P @ o
    return np.linalg.solve(A, b)


def _view_plane_normal(cam, c, ang) -> np.ndarray:
    c = np.asarray(c, float)
    step = np.array([math.cos(ang), math.sin(ang)])
    _, d0 = cam.ray(c)
    _, d1 = cam.ray(c + 10.0 * step)
    n = np.cross(d0, d1)
    return n / np.linalg.norm(n)


def level_axis_from_view(cam, centroid, angle) -> np.ndarray:
    """A *horizontal* line's unit direction from one view: the line of the view's plane
    (camera centre and image line) that is level, returned with non-negative x. For a
    cylinder falling with its axis horizontal (the paper's assumption 1), when the other
    view sees it end-on."""
    axis = np.cross(_view_plane_normal(cam, centroid, angle), [0.0, 0.0, 1.0])
    axis /= np.linalg.norm(axis)
    return axis if axis[0] >= 0 else -axis


def axis_from_views(cams, centroids, angles) -> np.ndarray:
    """A 3-D line's unit direction from its image direction in two views.

    Each view's line (through the centroid at image angle ``angle``) and the camera centre
    span a plane; the axis is the intersection of the two planes (their normals' cross
    product), returned with non-negative x (a line has no sign).
    """
    normals = [_view_plane_normal(cam, c, ang) for cam, c, ang in zip(cams, centroids, angles)]
    axis = np.cross(normals[0], normals[1])
    axis /= np.linalg.norm(axis)
    return axis if axis[0] >= 0 else -axis


# --- rendering (pybullet) ------------------------------------------------------------------


def render(client: int, cam: Camera) -> np.ndarray:
    """The camera's RGB image (height, width, 3) uint8 from pybullet's TinyRenderer."""
    import pybullet as pb

    _, _, rgba, _, _ = pb.getCameraImage(
        cam.width, cam.height, cam.view_matrix(), cam.projection_matrix(), shadow=0,
        renderer=pb.ER_TINY_RENDERER, flags=pb.ER_NO_SEGMENTATION_MASK, physicsClientId=client)
    return np.asarray(rgba, dtype=np.uint8).reshape(cam.height, cam.width, 4)[..., :3]


#: Major/minor axis ratio above which a blob's orientation is used.
ELONGATED = 1.5


@dataclass(frozen=True)
class Observation:
    """One stereo measurement: time [s], 3-D centroid [m], per-view moments, and the 3-D
    axis [unit] where the blobs are elongated (None otherwise)."""

    t: float
    position: np.ndarray
    moments: tuple[Moments, ...]  # one per view (empty for an ideal observation)
    axis: np.ndarray | None = None


def measure(cams, images, t: float, rule: ColourRule = ColourRule(), noise_px: float = 0.0,
            rng: np.random.Generator | None = None, min_area: float = 4.0,
            cylinder: tuple[float, float] | None = None,
            axis_hint: np.ndarray | None = None) -> Observation | None:
    """Segment, take moments, add centroid noise, triangulate; None if a view misses the
    target (fewer than ``min_area`` pixels). The axis: from both views where both blobs
    are elongated (major/minor > :data:`ELONGATED`), the level line of the one elongated
    view where the other sees the target end-on, else None.

    Under perspective a long cylinder's silhouette centroid is not the image of its centre:
    triangulated as it stands it sits up to about 1.2 cm off (measured for the 5 cm x 20 cm
    target); a sphere's is within a fraction of a millimetre. With ``cylinder`` = (radius,
    length) [m] the centre is located with the model silhouette instead
    (:func:`locate_cylinder`), along the measured axis or, where this frame gives none,
    ``axis_hint``; a view whose blob touches the image border then gives no observation
    (the cylinder is entering the view)."""
    masks = [rule.mask(img) for img in images]
    ms = tuple(moments(m) for m in masks)
    if any(m.m00 < min_area for m in ms):
        return None
    if cylinder is not None and any(_on_border(m) for m in masks):
        return None  # a blob cut by the image edge: its centroid and axis say little
    cents = [m.centroid for m in ms]
    if noise_px > 0:
        if rng is None:
            raise ValueError("noise_px > 0 needs a random generator")
        cents = [c + rng.normal(0.0, noise_px, 2) for c in cents]
    pos = triangulate(cams, cents)
    axis = None
    long = [m.elongation > ELONGATED for m in ms]
    if all(long):
        axis = axis_from_views(cams, cents, [m.orientation for m in ms])
    elif any(long):
        # one view sees the blob end-on: take the level line of the other view
        i = long.index(True)
        axis = level_axis_from_view(cams[i], cents[i], ms[i].orientation)
    along = axis if axis is not None else axis_hint
    if cylinder is not None and along is not None:
        pos = locate_cylinder(cams, cents, along, *cylinder)
    return Observation(t, pos, ms, axis)


def _on_border(mask: np.ndarray) -> bool:
    return bool(mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())


# --- a cylinder's silhouette ------------------------------------------------------------------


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
    e1 = np.cross(a, [0.0, 0.0, 1.0] if abs(a[2]) < 0.9 else [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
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


def locate_cylinder(cams, centroids, axis, radius: float, length: float,
                    iterations: int = 2) -> np.ndarray:
    """The centre [m] of a cylinder of known size from its measured image centroids.

    Under perspective a long cylinder's silhouette centroid is not the image of its centre
    (the nearer end looks bigger): triangulated as it stands it misses by up to about a
    centimetre (measured for the 5 cm x 20 cm target 0.75 m from the cameras). Each
    iteration renders the model silhouette (:func:`cylinder_silhouette`) at the current
    estimate, takes its centroid's offset from the projected centre in each view, removes
    that offset from the measured centroid and triangulates again.
    """
    cents = [np.asarray(c, float) for c in centroids]
    pos = triangulate(cams, cents)
    for _ in range(iterations):
        fixed = []
        for cam, c in zip(cams, cents):
            m = moments(cylinder_silhouette(cam, pos, axis, radius, length))
            if m.m00 < 1:
                return pos
            fixed.append(c - (m.centroid - cam.project(pos)))
        pos = triangulate(cams, fixed)
    return pos
