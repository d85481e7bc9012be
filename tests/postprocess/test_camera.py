"""The synthetic camera against analytic projections."""
from __future__ import annotations

import math

import numpy as np
import pytest

from postprocess.camera import (
    BLADE,
    FLOOR,
    PARTICLE,
    SHAFT,
    SURROUNDINGS,
    WALL,
    Camera,
    Scene,
    SceneError,
    render,
)
from postprocess.rig import Rig

H = 1.0
RIG = Rig(floor_radius=0.275, shaft_radius=0.025, blade_centres=(0.15,),
          blade_axis=(-math.sqrt(0.5), math.sqrt(0.5)), blade_half_length=0.025,
          blade_end_radius=0.005, angular_velocity=-2 * math.pi / 7.5, blade_bottom=0.002,
          blade_top=0.062, shaft_top=0.15)
SCENE = Scene(RIG, wall_height=0.15, zone_tops=(0.02, 0.04, 0.06, 0.15), T_floor=343.15,
              T_zones=(338.15, 328.15, 318.15, 308.15), T_blades_shaft=313.15, T_ambient=298.15)
NONE = (np.empty(0),) * 5


def in_cone(camera, c, r):
    """Pixels whose ray lies inside the tangent cone from the camera to the
    sphere (c, r): the angle to the centre at most asin(r / |c - C|)."""
    U, V = camera.rays()
    d = np.stack([U, V, -np.ones_like(U)], axis=-1)
    m = np.array([c[0], c[1], c[2] - camera.height])
    cosang = d @ m / (np.linalg.norm(d, axis=-1) * np.linalg.norm(m))
    return cosang >= math.cos(math.asin(r / np.linalg.norm(m)))


def ellipse_area(camera, c, r):
    """Area [image units] of the sphere's outline on the plane at unit depth:
    the conic (p.m)^2 = |p|^2 (|m|^2 - r^2), p = (u, v, 1), m in camera axes."""
    m = np.array([c[0], c[1], camera.height - c[2]])        # depth positive
    Q = np.outer(m, m) - (m @ m - r * r) * np.eye(3)
    return math.pi * abs(np.linalg.det(Q)) / np.linalg.det(Q[:2, :2]) ** 1.5


def test_single_sphere_is_its_analytic_projection():
    camera = Camera(H, (640, 512))
    c, r, T = (0.1, 0.05, 0.03), 0.02, 320.0
    th = render(camera, SCENE, 1.875, *([v] for v in c), [r], [T])  # arm at -90 deg
    seen = th.kind == PARTICLE
    assert np.array_equal(seen, in_cone(camera, c, r))
    assert np.all(th.temperature[seen] == T) and np.all(th.particle[seen] == 0)
    area = seen.sum() * camera.pitch ** 2
    assert area == pytest.approx(ellipse_area(camera, c, r), rel=0.02)
    # the ring of pixels around the disc is floor at the floor temperature
    ring = in_cone(camera, c, 1.5 * r) & ~seen
    assert ring.sum() > 20
    assert np.all(th.kind[ring] == FLOOR) and np.all(th.temperature[ring] == SCENE.T_floor)
    # the height buffer holds the ray's first contact with the sphere
    j, i = np.argwhere(seen)[len(np.argwhere(seen)) // 2]
    U, V = camera.rays()
    p = np.array([0, 0, H]) + (H - th.height[j, i]) * np.array([U[j, i], V[j, i], -1])
    assert np.linalg.norm(p - np.array(c)) == pytest.approx(r, abs=1e-12)
    assert (p - np.array(c)) @ np.array([U[j, i], V[j, i], -1]) < 0     # the near side


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_of_two_spheres_on_one_ray_the_upper_is_seen(order):
    camera = Camera(H, (320, 256))
    low = np.array([0.12, -0.04, 0.01])
    high = low * 0 + np.array([low[0], low[1], 0]) * (H - 0.04) / (H - low[2]) + [0, 0, 0.04]
    spheres = [(low, 310.0), (high, 330.0)]
    spheres = [spheres[k] for k in order]
    th = render(camera, SCENE, 0.0, [s[0][0] for s in spheres], [s[0][1] for s in spheres],
                [s[0][2] for s in spheres], [0.01, 0.01], [s[1] for s in spheres])
    col, row = camera.project(low[0], low[1], low[2])
    j, i = int(row), int(col)
    assert th.kind[j, i] == PARTICLE
    assert th.temperature[j, i] == 330.0
    assert th.particle[j, i] == order.index(1)
    assert th.height[j, i] == pytest.approx(0.05, abs=2e-3)   # top of the upper sphere


def test_rig_surfaces_and_their_temperatures():
    camera = Camera(H, (640, 512))
    th = render(camera, SCENE, 0.0, *NONE)
    U, V = camera.rays()
    w = np.hypot(U, V)
    # the shaft's top disc where the ray at its height is within its radius
    assert np.array_equal(th.kind == SHAFT, (H - RIG.shaft_top) * w <= RIG.shaft_radius)
    # the wall's inside between the floor's rim and the rim's projection, zone by height
    wall = th.kind == WALL
    rho0 = H * w
    assert np.array_equal(wall, (rho0 > RIG.floor_radius)
                          & (rho0 <= RIG.floor_radius * H / (H - SCENE.wall_height)))
    for z_lo, z_hi, T in zip((0, 0.02, 0.04, 0.06), SCENE.zone_tops, SCENE.T_zones):
        zone = wall & (th.height >= z_lo + 1e-9) & (th.height < z_hi - 1e-9)
        assert zone.any() and np.all(th.temperature[zone] == T)
    beyond = th.kind == SURROUNDINGS
    assert beyond.any() and np.all(th.temperature[beyond] == SCENE.T_ambient)
    # the blade: its top seen at the top's projection of its centre, at the blade temperature
    col, row = camera.project(0.15, 0.0, RIG.blade_top)
    assert th.kind[int(row), int(col)] == BLADE
    assert th.height[int(row), int(col)] == RIG.blade_top
    assert th.temperature[int(row), int(col)] == SCENE.T_blades_shaft
    # the blade footprint is hidden floor; its top's projection is larger than the footprint
    blade = th.kind == BLADE
    footprint = (camera.pitch * H) ** 2 * blade.sum()
    top_area = 2 * RIG.blade_half_length * 2 * RIG.blade_end_radius + math.pi * 0.005 ** 2
    assert footprint > top_area * (H / (H - RIG.blade_top)) ** 2 * 0.97


def test_camera_must_be_above_everything():
    with pytest.raises(SceneError, match=r"camera height must be above .*0\.150 m.*got 0\.1"):
        render(Camera(0.1, (8, 8)), SCENE, 0.0, *NONE)
    with pytest.raises(SceneError, match="resolution"):
        Camera(H, (0, 10))


def test_orientation_resolved_particle_shows_the_cell_it_meets():
    from postprocess.camera import SurfaceField
    from postprocess.sphere_cells import SphereCells, centroids
    camera = Camera(H, (640, 512))
    cells = SphereCells.of(48)
    hot_top = np.where(centroids(cells)[:, 2] > 0, 330.0, 300.0)
    c, r = (0.05, -0.02, 0.01), 0.01
    shown = {}
    for name, q in (("upright", [1.0, 0, 0, 0]), ("flipped", [0.0, 1, 0, 0])):
        field = SurfaceField(cells, hot_top[None, :], np.array([q]))
        th = render(camera, SCENE, 0.0, *([v] for v in c), [r], [315.0], field)
        seen = th.kind == PARTICLE
        shown[name] = np.mean(th.temperature[seen] == 330.0)
        # the pixel at the centre's projection meets the point facing the camera
        col, row = camera.project(*c)
        to_camera = np.array([0, 0, H]) - np.array(c)
        facing = cells.cell_of(*to_camera)               # upright: body = space
        if name == "upright":
            assert th.temperature[int(row), int(col)] == hot_top[facing]
    assert shown["upright"] > 0.95 and shown["flipped"] < 0.05
