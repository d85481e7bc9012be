"""The pinhole-camera top view against analytic shadows and an exact ray test."""
import math

import numpy as np
import pytest

from postprocess.rfsa import CameraError, free_area
from postprocess.rig import Rig
from postprocess.topview import Grid, paint_discs, paint_prism_shadows, paint_sphere_shadows, paint_stadiums

PIXEL = 2.5e-4
GRID = Grid(0.3, PIXEL)


def shadow_ellipse_area(c, a, H):
    """Floor section of the cone from the camera (0, 0, H) tangent to a sphere
    (centre c, radius a): an ellipse with semi-axes H sin(al) cos(al) / (cos^2 th
    - sin^2 al) and H sin(al) / sqrt(cos^2 th - sin^2 al), al the cone's half
    angle, th its axis' tilt from the vertical."""
    v = np.array([c[0], c[1], c[2] - H])
    al = math.asin(a / np.linalg.norm(v))
    th = math.acos(-v[2] / np.linalg.norm(v))
    q = math.cos(th) ** 2 - math.sin(al) ** 2
    return math.pi * (H * math.sin(al) * math.cos(al) / q) * (H * math.sin(al) / math.sqrt(q))


@pytest.mark.parametrize("centre, H", [((0.15, 0.0, 0.01), 0.6), ((0.1, -0.2, 0.03), 0.5),
                                       ((-0.05, 0.25, 0.01), 1.0)])
def test_sphere_shadow_is_the_tangent_cone_section(centre, H):
    mask = np.zeros((GRID.n, GRID.n), bool)
    paint_sphere_shadows(mask, GRID, [centre[0]], [centre[1]], [centre[2]], [0.01], H)
    area = mask.sum() * PIXEL ** 2
    assert area == pytest.approx(shadow_ellipse_area(centre, 0.01, H), rel=5e-3)
    # and it is larger than the footprint by more than the pixel error
    assert area > 1.05 * math.pi * 0.01 ** 2


def test_far_camera_is_the_straight_top_view():
    x, y, z, r = [0.1, -0.12, 0.2], [0.05, 0.1, -0.1], [0.01, 0.03, 0.01], [0.01] * 3
    far = np.zeros((GRID.n, GRID.n), bool)
    paint_sphere_shadows(far, GRID, x, y, z, r, 1e4)
    top = np.zeros_like(far)
    paint_discs(top, GRID, x, y, r)
    assert (far ^ top).sum() < 0.002 * top.sum()
    centres, axis = np.array([[0.15, 0.0]]), np.array([[0.6, 0.8]])
    far_b = paint_prism_shadows(np.zeros_like(far), GRID, centres, axis, 0.025, 0.005,
                                0.002, 0.062, 1e4)
    top_b = paint_stadiums(np.zeros_like(far), GRID, centres, axis, 0.025, 0.005)
    assert (far_b ^ top_b).sum() < 0.002 * top_b.sum()


def segment_distance(p0, p1, q0, q1):
    """Shortest distance between 2-D segments p0-p1 (per point, arrays) and q0-q1."""
    def point_seg(p, a, b):
        ab = b - a
        t = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
        return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)
    d = np.minimum.reduce([point_seg(p0, q0, q1), point_seg(p1, q0, q1)])
    # endpoints of q against the moving segments p
    for qe in (q0, q1):
        ab = p1 - p0
        t = np.clip(np.sum((qe - p0) * ab, axis=1) / np.sum(ab * ab, axis=1), 0.0, 1.0)
        d = np.minimum(d, np.linalg.norm(qe - (p0 + t[:, None] * ab), axis=1))
    # crossing segments
    def cross(u, v):
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    r, s = p1 - p0, q1 - q0
    den = cross(r, s[None, :])
    with np.errstate(divide="ignore", invalid="ignore"):
        t = cross(q0 - p0, s[None, :]) / den
        u = cross(q0 - p0, r) / den
    d[(t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)] = 0.0
    return d


def test_blade_shadow_matches_the_exact_ray_test():
    """A floor point is hidden by a stadium prism from z0 to z1 when the path of
    its line of sight, q (1 - z/H) for z in [z0, z1], comes within the end radius
    of the blade's axis segment."""
    H, z0, z1, half, R = 0.6, 0.002, 0.062, 0.025, 0.005
    centres = np.array([[0.1, 0.17]])
    axis = np.array([[math.cos(0.4), math.sin(0.4)]])
    mask = paint_prism_shadows(np.zeros((GRID.n, GRID.n), bool), GRID, centres, axis, half, R,
                               z0, z1, H)
    X, Y = GRID.centres()
    q = np.column_stack([X.ravel(), Y.ravel()])
    near = np.hypot(q[:, 0] - 0.1, q[:, 1] - 0.17) < 0.08
    qn = q[near]
    a = centres[0] - half * axis[0]
    b = centres[0] + half * axis[0]
    exact = segment_distance(qn * (1 - z0 / H), qn * (1 - z1 / H), a, b) <= R
    painted = mask.ravel()[near]
    assert exact.sum() > 1.3 * (2 * half * 2 * R + math.pi * R * R) / PIXEL ** 2  # taller than wide
    assert (exact ^ painted).sum() < 0.01 * exact.sum()
    assert not mask.ravel()[~near].any()


def test_camera_below_a_body_is_refused():
    rig = Rig(0.275, 0.025, (0.15,), (0.0, 1.0), 0.025, 0.005, -1.0, 0.002, 0.062, 0.15)
    with pytest.raises(CameraError, match=r"camera_height .*0\.150 m.* got 0\.1"):
        free_area(rig, 0.0, [0.1], [0.0], [0.01], z=[0.01], camera_height=0.1)
    with pytest.raises(CameraError, match="particle heights z"):
        free_area(rig, 0.0, [0.1], [0.0], [0.01], camera_height=1.0)


def test_camera_hides_the_floor_around_the_shaft():
    """No particles, no blades: the shaft (radius 25 mm, 150 mm tall) seen from
    1 m hides the annulus out to 25 mm * 1 / (1 - 0.15)."""
    rig = Rig(0.275, 0.025, (), (0.0, 1.0), 0.025, 0.005, -1.0, 0.002, 0.062, 0.15)
    top = free_area(rig, 0.0, [], [], [], pixel=PIXEL)
    cam = free_area(rig, 0.0, [], [], [], pixel=PIXEL, z=[], camera_height=1.0)
    r_shadow = 0.025 / 0.85
    assert top - cam == pytest.approx(math.pi * (r_shadow ** 2 - 0.025 ** 2), rel=0.02)


def test_blades_painted_in_their_boxes_are_the_full_grid_test():
    """paint_stadiums tests each blade within its bounding box only: the same
    pixels as testing every pixel of the grid, blades at any angle, on the
    edge of the grid too."""
    import math

    from postprocess.topview import Grid, in_stadium, paint_stadiums
    grid = Grid(0.28, 0.0005)
    X, Y = grid.centres()
    rng = np.random.default_rng(1)
    for _ in range(10):
        centres = rng.uniform(-0.29, 0.29, (3, 2))
        angles = rng.uniform(0, 2 * math.pi, 3)
        axis = np.column_stack([np.cos(angles), np.sin(angles)])
        full = np.zeros((grid.n, grid.n), bool)
        for (cx, cy), (ux, uy) in zip(centres, axis):
            full |= in_stadium(X - cx, Y - cy, ux, uy, 0.025, 0.005)
        painted = paint_stadiums(np.zeros((grid.n, grid.n), bool), grid, centres, axis, 0.025, 0.005)
        assert full.any() and np.array_equal(painted, full)
