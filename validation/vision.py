r"""Two 1 kHz vision heads: pinhole cameras, colour segmentation, image moments, stereo.

Each head renders a 128 x 128 image per tick (the engine's :meth:`.engines.world.World.render`),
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

from collections.abc import Callable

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
        if xy.ndim == 1:  # one point: the same arithmetic without the array plumbing
            d = np.array([xy[0], xy[1], 1.0]) @ self.rotation
            return self._eye, d / np.linalg.norm(d, axis=-1, keepdims=True)
        d_cam = np.concatenate([xy, np.ones(xy.shape[:-1] + (1,))], -1)
        d = d_cam @ self.rotation
        unit = d / np.linalg.norm(d, axis=-1, keepdims=True)
        return np.broadcast_to(self._eye, d.shape), unit

    @cached_property
    def _eye(self) -> np.ndarray:
        eye = np.asarray(self.eye, float)
        eye.flags.writeable = False
        return eye

    @cached_property
    def _frame(self) -> tuple:
        """eye, rotation rows, principal point and focal length as Python floats (the
        scalar paths of :meth:`ray_unit` and :func:`triangulate`)."""
        return (tuple(float(x) for x in self.eye), self.rotation.tolist(),
                tuple(float(x) for x in self.principal_point), float(self.focal_px))

    def ray_unit(self, u: float, v: float) -> tuple[float, float, float]:
        """The unit direction (world) of the viewing ray of one pixel coordinate (u, v):
        :meth:`ray` for a single point, in scalar arithmetic (no array overhead)."""
        _, R, (cx, cy), f = self._frame
        x, y = (u - cx) / f, (v - cy) / f
        d = [x * R[0][k] + y * R[1][k] + R[2][k] for k in range(3)]
        n = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        return d[0] / n, d[1] / n, d[2] / n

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
    return Camera("film", (0.0, -0.55, 0.09), (0.0, 0.0, 0.09), fov_deg=27.0,
                  width=240, height=240)


def film_top_camera() -> Camera:
    """The filmstrip's second view: from above, looking down on the palm (a cylinder's
    turn is about the vertical axis, invisible from the front)."""
    return Camera("film-top", (0.0, -0.03, 0.60), (0.0, -0.03, 0.0), up=(0.0, 1.0, 0.0),
                  fov_deg=27.0, width=240, height=240)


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
        """The target's pixels (height, width) of an RGB uint8 image."""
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


def moments(mask: np.ndarray, origin: tuple[int, int] = (0, 0)) -> Moments:
    """Moments of a binary image (rows v, columns u), pixel centres at half-integers;
    ``origin`` = (v0, u0) is the image position of ``mask[0, 0]`` (a search window's).

    Sums over the set pixels only (their flat indices), so the cost is one scan of the
    image plus a few operations per target pixel.
    """
    return _pixels_moments(*_pixels(mask, origin))


def _pixels(mask: np.ndarray, origin: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Row and column (image integers) of the set pixels, in row-major order."""
    v, u = np.divmod(np.flatnonzero(mask), mask.shape[1])
    return v + origin[0], u + origin[1]


def _pixels_moments(v: np.ndarray, u: np.ndarray) -> Moments:
    if v.size == 0:
        return Moments(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    u = u + 0.5
    v = v + 0.5
    return Moments(float(v.size), float(u.sum()), float(v.sum()), float(u @ u),
                   float(u @ v), float(v @ v))


# --- stereo ------------------------------------------------------------------------------


def triangulate(cams, uvs) -> np.ndarray:
    r"""The 3-D point closest, in the least-squares sense, to the viewing rays of the pixel
    coordinates ``uvs`` (one (u, v) per camera) [m]. Needs two or more rays.

    With each ray's origin o and unit direction d, :math:`P = I - d d^T` and the point
    solves :math:`(\sum P)\, x = \sum P o`.
    """
    A = np.zeros((3, 3))
    b = np.zeros(3)
    for cam, uv in zip(cams, uvs):
        o, d = cam.ray(uv)
        P = _EYE3 - np.outer(d, d)
        A += P
        b += P @ o
    return np.linalg.solve(A, b)


_EYE3 = np.eye(3)


def _view_plane_normal(cam, c, ang) -> np.ndarray:
    u, v = float(c[0]), float(c[1])
    d0 = cam.ray_unit(u, v)
    d1 = cam.ray_unit(u + 10.0 * math.cos(ang), v + 10.0 * math.sin(ang))
    n = (d0[1] * d1[2] - d0[2] * d1[1], d0[2] * d1[0] - d0[0] * d1[2],
         d0[0] * d1[1] - d0[1] * d1[0])
    s = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    return np.array([n[0] / s, n[1] / s, n[2] / s])


def level_axis_from_view(cam, centroid, angle) -> np.ndarray:
    """A *horizontal* line's unit direction from one view: the line of the view's plane
    (camera centre and image line) that is level, returned with non-negative x. For a
    cylinder falling with its axis horizontal (the paper's assumption 1), when the other
    view sees it end-on."""
    n = _view_plane_normal(cam, centroid, angle)
    return _line_direction(n, np.array([0.0, 0.0, 1.0]))


def axis_from_views(cams, centroids, angles) -> np.ndarray:
    """A 3-D line's unit direction from its image direction in two views.

    Each view's line (through the centroid at image angle ``angle``) and the camera centre
    span a plane; the axis is the intersection of the two planes (their normals' cross
    product), returned with non-negative x (a line has no sign).
    """
    normals = [_view_plane_normal(cam, c, ang) for cam, c, ang in zip(cams, centroids, angles)]
    return _line_direction(normals[0], normals[1])


def _line_direction(n1: np.ndarray, n2: np.ndarray) -> np.ndarray:
    """The unit direction of the line where the planes of normals n1 and n2 meet, with
    non-negative x (a line has no sign)."""
    a, b = n1.tolist(), n2.tolist()
    d = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    s = math.copysign(1.0, d[0]) / math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    return np.array([d[0] * s, d[1] * s, d[2] * s])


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
    boxes: tuple[tuple[int, int, int, int], ...] = ()  # each view's blob (v0, v1, u0, u1)

    def windows(self, shapes) -> list:
        """Where the next frame's blobs are searched first: each view's box grown by
        :data:`WINDOW_MARGIN` and clipped to its image (``shapes``: (height, width) each)."""
        return [Blob(m, b).window(s) for m, b, s in zip(self.moments, self.boxes, shapes)]


#: Margin [px] around the last frame's blob of the window the next frame is searched in
#: (the ball moves about 1 px per 1 ms frame).
WINDOW_MARGIN = 8


@dataclass(frozen=True)
class Blob:
    """The target's pixels in one view: their moments and bounding box (v0, v1, u0, u1),
    rows v0..v1-1 and columns u0..u1-1 (all zero where there are none)."""

    moments: Moments
    box: tuple[int, int, int, int]

    def on_border(self, shape: tuple[int, int]) -> bool:
        """Whether the blob touches the image's edge."""
        v0, v1, u0, u1 = self.box
        return self.moments.m00 > 0 and (v0 == 0 or u0 == 0 or v1 == shape[0] or u1 == shape[1])

    def window(self, shape: tuple[int, int], margin: int = WINDOW_MARGIN):
        """The box grown by ``margin`` and clipped to the image: where to look next."""
        v0, v1, u0, u1 = self.box
        return (max(v0 - margin, 0), min(v1 + margin, shape[0]),
                max(u0 - margin, 0), min(u1 + margin, shape[1]))


def _blob_in(mask: np.ndarray, origin: tuple[int, int]) -> Blob:
    v, u = _pixels(mask, origin)
    if v.size == 0:
        return Blob(_pixels_moments(v, u), (0, 0, 0, 0))
    box = (int(v[0]), int(v[-1]) + 1, int(u.min()), int(u.max()) + 1)  # v is sorted
    return Blob(_pixels_moments(v, u), box)


def find_blob(rule: ColourRule, image: np.ndarray, window=None) -> Blob:
    """The target's blob in ``image``, searched in ``window`` (v0, v1, u0, u1) first.

    A search window is what a vision chip's tracking does: only its pixels are segmented.
    The answer is the whole image's whenever the target is the only thing of its colour
    in view (the simulated scene): a blob that is empty in the window or reaches a window
    edge that is not the image's is searched for again in the whole image. Same pixels in
    the same order, so the same moments to the bit (test).
    """
    shape = image.shape[:2]
    if window is not None:
        v0, v1, u0, u1 = window
        b = _blob_in(rule.mask(image[v0:v1, u0:u1]), (v0, u0))
        bv0, bv1, bu0, bu1 = b.box
        inside = ((bv0 > v0 or v0 == 0) and (bv1 < v1 or v1 == shape[0])
                  and (bu0 > u0 or u0 == 0) and (bu1 < u1 or u1 == shape[1]))
        if b.moments.m00 > 0 and inside:
            return b
    return _blob_in(rule.mask(image), (0, 0))


def measure(cams, images, t: float, rule: ColourRule = ColourRule(), noise_px: float = 0.0,
            rng: np.random.Generator | None = None, min_area: float = 4.0,
            locate: Callable[..., np.ndarray] | None = None,
            axis_hint: np.ndarray | None = None, windows=None) -> Observation | None:
    """Segment, take moments, add centroid noise, triangulate; None if a view misses the
    target (fewer than ``min_area`` pixels). The axis: from both views where both blobs
    are elongated (major/minor > :data:`ELONGATED`), the level line of the one elongated
    view where the other sees the target end-on, else None.

    Under perspective a long body's silhouette centroid is not the image of its centre
    (a sphere's is within a fraction of a millimetre). A target that knows its silhouette
    gives ``locate(cams, centroids, axis, start=)``, which places the centre from the
    centroids along the measured axis or, where this frame gives none, ``axis_hint`` (the
    cylinder's :func:`.targets.cylinder_vision.locate_cylinder`); a view whose blob touches
    the image border then gives no observation (the target is entering the view).
    ``windows``: per view, where to search first (:func:`find_blob`; the last
    observation's :attr:`Observation.boxes` grown by :data:`WINDOW_MARGIN`), or None for
    the whole image."""
    blobs = [find_blob(rule, img, None if windows is None else windows[i])
             for i, img in enumerate(images)]
    ms = tuple(b.moments for b in blobs)
    if any(m.m00 < min_area for m in ms):
        return None
    if locate is not None and any(b.on_border(img.shape[:2]) for b, img in zip(blobs, images)):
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
    if locate is not None and along is not None:
        pos = locate(cams, cents, along, start=pos)
    return Observation(t, pos, ms, axis, tuple(b.box for b in blobs))
