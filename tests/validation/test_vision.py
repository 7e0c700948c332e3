"""Vision on synthetic images: moments of a drawn disc, triangulation of a known point,
orientation of a drawn bar; and the camera model against pybullet's renderer."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from catchplan.validation import vision as V
from catchplan.validation.targets import cylinder_vision as CV
from catchplan.validation.targets.cylinder import body as cylinder_body


def disc(cx, cy, r, n=128):
    u = np.arange(n) + 0.5
    U, Vv = np.meshgrid(u, u)
    return (U - cx) ** 2 + (Vv - cy) ** 2 <= r * r


@given(cx=st.floats(30, 98), cy=st.floats(30, 98), r=st.floats(8, 20))
@settings(max_examples=40, deadline=None)
def test_disc_moments(cx, cy, r):
    m = V.moments(disc(cx, cy, r))
    assert m.m00 == pytest.approx(math.pi * r * r, rel=0.05)
    # pixelation moves an 8 px disc's centroid by up to 0.21 px where its edge runs through
    # pixel centres (cx = 30, cy = 30.78, r = 8.66); a half-pixel slip fails
    assert np.allclose(m.centroid, [cx, cy], atol=0.3)
    a, b, c = m.central
    # a disc's central second moments are r^2 / 4 on both axes and 0 across; with the
    # radius of the drawn (pixelated) disc, plus the 1/12 px^2 of each pixel's own extent
    r2 = m.m00 / math.pi
    assert a == pytest.approx(r2 / 4 + 1 / 12, rel=0.06)
    assert c == pytest.approx(r2 / 4 + 1 / 12, rel=0.06)
    assert abs(b) < 0.02 * r * r


@given(ang=st.floats(-1.5, 1.5))
@settings(max_examples=40, deadline=None)
def test_bar_orientation(ang):
    u = np.arange(128) + 0.5
    U, Vv = np.meshgrid(u, u)
    du, dv = U - 64, Vv - 64
    along = du * math.cos(ang) + dv * math.sin(ang)
    across = -du * math.sin(ang) + dv * math.cos(ang)
    bar = (np.abs(along) <= 40) & (np.abs(across) <= 4)
    m = V.moments(bar)
    err = (m.orientation - ang + math.pi / 2) % math.pi - math.pi / 2
    assert abs(err) < math.radians(1.0)
    assert m.elongation > 5


def test_empty_image_has_no_centroid():
    m = V.moments(np.zeros((128, 128), bool))
    assert m.m00 == 0 and np.all(np.isnan(m.centroid))


def test_triangulation_of_a_known_point():
    cams = V.default_cameras()
    rng = np.random.default_rng(3)
    errs = []
    for _ in range(200):
        X = rng.uniform([-0.1, -0.05, 0.0], [0.1, 0.05, 0.35])
        uvs = [c.project(X) for c in cams]
        assert np.allclose(V.triangulate(cams, uvs), X, atol=1e-9)
        noisy = [uv + rng.normal(0, 0.5, 2) for uv in uvs]
        errs.append(np.linalg.norm(V.triangulate(cams, noisy) - X))
    # 0.5 px of centroid noise per view: a pixel is ~4.3 mm at 0.75 m, so the RMS error
    # of the point is a few millimetres, not centimetres
    assert 0.5e-3 < np.sqrt(np.mean(np.square(errs))) < 4e-3


def test_project_and_ray_are_inverse():
    cam = V.default_cameras()[0]
    X = np.array([0.03, 0.01, 0.2])
    o, d = cam.ray(cam.project(X))
    t = (X - o) @ d
    assert np.allclose(o + t * d, X, atol=1e-12)


def test_axis_from_two_views():
    cams = V.default_cameras()
    for theta in np.radians([0, 20, 50, 80, -40]):
        axis = np.array([math.cos(theta), math.sin(theta), 0.0])
        c = np.array([0.0, 0.0, 0.15])
        cents, angs = [], []
        for cam in cams:
            a, b = cam.project(c - 0.05 * axis), cam.project(c + 0.05 * axis)
            cents.append(cam.project(c))
            angs.append(math.atan2(b[1] - a[1], b[0] - a[0]))
        got = V.axis_from_views(cams, cents, angs)
        want = axis if axis[0] >= 0 else -axis
        assert np.allclose(got, want, atol=1e-9)


def test_colour_rule_picks_the_target_not_the_scene():
    rule = V.ColourRule()
    px = np.array([[[255, 89, 13], [150, 52, 8], [255, 255, 255], [153, 153, 166], [80, 80, 90]]],
                  dtype=np.uint8)
    assert rule.mask(px).tolist() == [[True, True, False, False, False]]


def test_rendered_sphere_centroid_matches_the_camera_model():
    """The renderer and the pinhole model agree to a tenth of a pixel (a small sphere)."""
    from catchplan.validation.engines.bullet_world import import_pybullet, render_image

    pb = import_pybullet()
    c = pb.connect(pb.DIRECT)
    try:
        vis = pb.createVisualShape(pb.GEOM_SPHERE, radius=0.006, rgbaColor=V.TARGET_RGBA,
                                   physicsClientId=c)
        body = pb.createMultiBody(0.0, -1, vis, [0, 0, 0.15], physicsClientId=c)
        for X in ([0.0, 0.0, 0.15], [0.05, 0.02, 0.25], [-0.06, -0.03, 0.05]):
            pb.resetBasePositionAndOrientation(body, X, [0, 0, 0, 1], physicsClientId=c)
            for cam in V.default_cameras():
                m = V.moments(V.ColourRule().mask(render_image(pb, c, cam)))
                assert m.m00 > 3
                assert np.allclose(m.centroid, cam.project(X), atol=0.25)
    finally:
        pb.disconnect(physicsClientId=c)


@pytest.mark.parametrize("theta_deg", [0.0, 20.0, 50.0, 75.0, -30.0])
def test_rendered_cylinder_axis_from_both_views(p, theta_deg):
    """A level cylinder's axis from the second moments of its two rendered images."""
    from catchplan.validation.engines.bullet_world import BulletWorld as World

    th = math.radians(theta_deg)
    # the cylinder's local z is its axis: turn z onto (cos th, sin th, 0)
    q = _quat_z_to(np.array([math.cos(th), math.sin(th), 0.0]))
    with World(p) as w:
        w.pb.setGravity(0, 0, 0, physicsClientId=w.client)
        w.add_body(cylinder_body(w.p, (0.0, 0.0, 0.2), q))
        cams = V.default_cameras()
        obs = V.measure(cams, [w.render(c) for c in cams], 0.0)
    assert obs is not None and obs.axis is not None
    got = math.degrees(math.atan2(obs.axis[1], obs.axis[0]))
    err = (got - theta_deg + 90.0) % 180.0 - 90.0
    assert abs(err) < 3.0
    assert abs(obs.axis[2]) < 0.06  # level
    # the visible surface's centroid, not the axis: within about a centimetre
    assert np.linalg.norm(obs.position - [0.0, 0.0, 0.2]) < 0.015


def _quat_z_to(d):
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, d)
    s = np.linalg.norm(axis)
    ang = math.atan2(s, z @ d)
    axis = axis / s
    return [*(axis * math.sin(ang / 2)), math.cos(ang / 2)]


def _rgb(mask):
    """An image with the target's colour where ``mask`` is set, white elsewhere."""
    img = np.full(mask.shape + (3,), 255, np.uint8)
    img[mask] = (255, 89, 13)
    return img


@given(cx=st.floats(20, 108), cy=st.floats(20, 108), r=st.floats(3, 15),
       du=st.integers(-6, 6), dv=st.integers(-6, 6))
@settings(max_examples=60, deadline=None)
def test_search_window_gives_the_whole_image_moments_to_the_bit(cx, cy, r, du, dv):
    """A blob found in a search window (the last frame's box, moved and grown) has the
    moments and box the whole image gives, to the bit; a window that cuts the blob or
    misses it falls back to the whole image."""
    img = _rgb(disc(cx, cy, r))
    rule = V.ColourRule()
    whole = V.find_blob(rule, img)
    assert whole.moments == V.moments(rule.mask(img))
    v0, v1, u0, u1 = whole.window(img.shape[:2])
    moved = (max(v0 + dv, 0), min(v1 + dv, 128), max(u0 + du, 0), min(u1 + du, 128))
    for window in (moved, (v0 + 4, v1 - 4, u0 + 4, u1 - 4), (0, 5, 0, 5)):
        got = V.find_blob(rule, img, window)
        assert got.moments == whole.moments and got.box == whole.box


def test_a_blob_touching_the_window_edge_is_searched_again():
    img = _rgb(disc(64, 64, 10))
    rule = V.ColourRule()
    whole = V.find_blob(rule, img)
    cut = V.find_blob(rule, img, (50, 64, 50, 80))  # the disc's lower half lies outside
    assert cut.moments == whole.moments


def _hull_centroid(cam, centre, axis, radius, length):
    """An independent reference: the centroid of the convex hull of 4000 projected rim
    points (scipy's Qhull)."""
    from scipy.spatial import ConvexHull

    a = np.asarray(axis, float) / np.linalg.norm(axis)
    e1 = np.cross(a, [0.3, 0.5, 0.8])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    ph = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    ring = np.cos(ph)[:, None] * e1 + np.sin(ph)[:, None] * e2
    pts = np.concatenate([centre + s * length / 2 * a + radius * ring for s in (-1, 1)])
    P = cam.project(pts)[ConvexHull(cam.project(pts)).vertices]
    Q = np.roll(P, -1, 0)
    cross = P[:, 0] * Q[:, 1] - Q[:, 0] * P[:, 1]
    return ((P + Q) * cross[:, None]).sum(0) / (3 * cross.sum())


def test_silhouette_centroid_is_the_convex_hulls():
    rng = np.random.default_rng(7)
    cams = V.default_cameras()
    for _ in range(150):
        axis = rng.normal(size=3)
        centre = np.array([rng.uniform(-0.04, 0.06), rng.uniform(-0.07, 0.02), rng.uniform(0.05, 0.35)])
        for cam in cams:
            got = CV.silhouette_centroid(cam, centre, axis, 0.025, 0.2)
            assert np.linalg.norm(got - _hull_centroid(cam, centre, axis, 0.025, 0.2)) < 0.01


@pytest.mark.parametrize("sign", [1, -1])
def test_silhouette_centroid_end_on(sign):
    """Seen along its axis (either end toward the camera) the silhouette is the near cap."""
    for cam in V.default_cameras():
        centre = np.array([0.0, 0.0, 0.15])
        axis = sign * (centre - np.array(cam.eye))
        got = CV.silhouette_centroid(cam, centre, axis, 0.025, 0.2)
        assert np.linalg.norm(got - _hull_centroid(cam, centre, axis, 0.025, 0.2)) < 0.01
