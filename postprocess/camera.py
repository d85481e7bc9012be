"""A synthetic infrared camera above the rig: which surface every pixel sees.

A pinhole camera on the rotation axis at height H looks straight down.  The
ray of a pixel with image-plane offset w = (u, v) (per unit of depth) is at
(H − z) w at height z: it descends monotonically, so along a ray the
nearest surface is the highest one it meets, and a depth buffer is a
height buffer.  Surfaces: the particles (spheres, exact ray–sphere
intersection), the floor annulus (z = 0), the top of the shaft, the blades
(vertical stadium prisms, sampled in height finer than half a pixel), the
inside of the outer wall (its zones by height).  Rays that pass above the
rim see the surroundings at the ambient temperature.  The lid of the deck
is a mechanical stand-in the real, open rig does not have; it is not drawn.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.case import read_case, read_geometry
from postprocess.errors import HearthError
from postprocess.rig import Rig
from postprocess.sphere_cells import SurfaceField, space_to_body
from postprocess.topview import in_stadium

#: The camera of the paper (section 4.1, conventions §6): InfraTec ImageIR
#: 8380, 640 x 512 pixels; assumed on the axis 1.0 m above the floor with the
#: field of view just covering the floor (the 512-pixel side spans its diameter).
CAMERA_RESOLUTION = (640, 512)
CAMERA_HEIGHT = 1.0                # m

#: What a pixel shows (Thermogram.kind).
SURROUNDINGS, PARTICLE, FLOOR, BLADE, SHAFT, WALL = range(6)
KIND_NAMES = ("surroundings", "particle", "floor", "blade", "shaft", "wall")


class SceneError(HearthError, ValueError):
    """A camera or scene the renderer cannot use."""


@dataclass(frozen=True)
class Scene:
    """The rig's surfaces and temperatures [m, K]."""
    rig: Rig
    wall_height: float
    zone_tops: tuple[float, ...]          # upper edge of each outer-wall zone, bottom up
    T_floor: float
    T_zones: tuple[float, ...]
    T_blades_shaft: float
    T_ambient: float

    @classmethod
    def of_run(cls, run_dir: str | Path) -> "Scene":
        run_dir = Path(run_dir)
        spec = read_case(run_dir)
        c = spec.conditions
        meta = read_geometry(run_dir)
        zones = meta["derived"]["wall_zones"]
        return cls(Rig.from_geometry(meta, c.rotation_period_s),
                   meta["parameters"]["wall_height"], tuple(z[1] for z in zones),
                   c.T_floor_K, tuple(c.T_wall_zones_K), c.T_blades_shaft_K, c.T_ambient_K)


@dataclass(frozen=True)
class Camera:
    """A pinhole camera on the axis at ``height`` [m] looking down; ``view_radius``
    [m]: half the floor-level span of the shorter image side."""
    height: float = CAMERA_HEIGHT
    resolution: tuple[int, int] = CAMERA_RESOLUTION     # (columns, rows)
    view_radius: float = 0.275

    def __post_init__(self):
        nx, ny = self.resolution
        if nx < 1 or ny < 1:
            raise SceneError(f"resolution must be at least 1x1 pixels, got {nx}x{ny}")
        if not self.view_radius > 0:
            raise SceneError(f"view radius must be > 0 m, got {self.view_radius}")

    @property
    def pitch(self) -> float:
        """Image-plane pixel size per unit depth (floor-level pixel [m] / H)."""
        return 2 * self.view_radius / (self.height * min(self.resolution))

    def rays(self) -> tuple[np.ndarray, np.ndarray]:
        """(u, v) of every pixel centre, shape (rows, columns); x to the right,
        y up in the image (the top view)."""
        nx, ny = self.resolution
        u = (np.arange(nx) + 0.5 - nx / 2) * self.pitch
        v = (ny / 2 - np.arange(ny) - 0.5) * self.pitch
        return np.meshgrid(u, v, indexing="xy")

    def project(self, x, y, z) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (column, row; continuous, centres at k + 0.5) of
        world points [m]."""
        nx, ny = self.resolution
        d = self.height - np.asarray(z, dtype=float)
        return (np.asarray(x) / d / self.pitch + nx / 2, ny / 2 - np.asarray(y) / d / self.pitch)


@dataclass
class Thermogram:
    """One rendered frame: per pixel the true temperature of the surface seen
    [K], its kind (SURROUNDINGS..WALL), the particle index (−1: none) and the
    height of the point seen [m]."""
    temperature: np.ndarray
    kind: np.ndarray
    particle: np.ndarray
    height: np.ndarray
    t_s: float
    arm_angle: float          # rad, blade centres' direction from +x


def render(camera: Camera, scene: Scene, t_s: float, x, y, z, radius,
           surface_temperature, field: SurfaceField | None = None) -> Thermogram:
    """What the camera sees at time t [s] of particles at x, y, z with radii [m]
    and surface temperatures [K]; with ``field``, each pixel of a particle
    shows the temperature of the surface cell it meets."""
    x, y, z, radius, T = (np.asarray(a, dtype=float) for a in
                          (x, y, z, radius, surface_temperature))
    top = max(scene.wall_height, scene.rig.blade_top, scene.rig.shaft_top,
              float(np.max(z + radius)) if z.size else 0.0)
    if not camera.height > top:
        raise SceneError(f"camera height must be above the highest surface in view "
                         f"({top:.3f} m) [m], got {camera.height}")
    U, V = camera.rays()
    rig, H = scene.rig, camera.height
    w = np.hypot(U, V)
    shape = U.shape
    height = np.full(shape, -np.inf)
    kind = np.full(shape, SURROUNDINGS, dtype=np.uint8)
    temp = np.full(shape, scene.T_ambient)
    particle = np.full(shape, -1, dtype=np.int32)

    def put(mask, zhit, k, T_k):
        mask = mask & (zhit > height)
        height[mask] = zhit[mask] if np.ndim(zhit) else zhit
        kind[mask] = k
        temp[mask] = T_k[mask] if np.ndim(T_k) else T_k
        particle[mask] = -1

    # floor annulus; beyond it the inner side of the outer wall, zone by height
    rho0 = H * w
    put((rho0 >= rig.shaft_radius) & (rho0 <= rig.floor_radius), np.zeros(shape), FLOOR,
        scene.T_floor)
    with np.errstate(divide="ignore"):
        z_wall = np.where(w > 0, H - rig.floor_radius / np.where(w > 0, w, 1), np.inf)
    on_wall = (rho0 > rig.floor_radius) & (z_wall <= scene.wall_height)
    zone = np.clip(np.searchsorted(np.asarray(scene.zone_tops), z_wall, side="right"),
                   0, len(scene.T_zones) - 1)
    put(on_wall, z_wall, WALL, np.asarray(scene.T_zones)[zone])
    # the shaft's top disc (its side faces away from a camera on the axis)
    put((H - rig.shaft_top) * w <= rig.shaft_radius, np.full(shape, rig.shaft_top), SHAFT,
        scene.T_blades_shaft)
    _blades(camera, scene, t_s, U, V, put)
    _spheres(camera, x, y, z, radius, T, U, V, height, kind, temp, particle, field)
    arm = rig.angular_velocity * t_s
    return Thermogram(temp, kind, particle, height, t_s, arm)


def _blades(camera: Camera, scene: Scene, t_s: float, U, V, put) -> None:
    """Stadium prisms from the clearance to the blade top: the highest level
    at which the ray is inside; levels closer than half a pixel in shift."""
    rig, H = scene.rig, camera.height
    centres, axis = rig.blades_at(t_s)
    if not len(centres) or rig.blade_top <= rig.blade_bottom:
        return
    ext = rig.blade_half_length + rig.blade_end_radius
    reach = float(np.max(np.hypot(centres[:, 0], centres[:, 1]))) + ext
    # image shift of the farthest blade point between its top and bottom [pixels]
    shift = reach * (1 / (H - rig.blade_top) - 1 / (H - rig.blade_bottom)) / camera.pitch
    levels = np.linspace(rig.blade_top, rig.blade_bottom, max(2, int(math.ceil(2 * shift)) + 1))
    for (cx, cy), (ux, uy) in zip(centres, axis):
        c0, r0 = camera.project([cx - ext, cx + ext], [cy - ext, cy + ext], [rig.blade_top] * 2)
        c1, r1 = camera.project([cx - ext, cx + ext], [cy - ext, cy + ext], [rig.blade_bottom] * 2)
        cols = np.concatenate([c0, c1])
        rows = np.concatenate([r0, r1])
        box = _window(cols.min(), cols.max(), rows.min(), rows.max(), U.shape)
        if box is None:
            continue
        u, v = U[box], V[box]
        zhit = np.full(u.shape, -np.inf)
        for zl in levels[::-1]:          # bottom up: the last level inside is the highest
            inside = in_stadium((H - zl) * u - cx, (H - zl) * v - cy, ux, uy,
                                rig.blade_half_length, rig.blade_end_radius)
            zhit[inside] = zl
        hit = np.zeros(U.shape, bool)
        hit[box] = np.isfinite(zhit)
        full = np.full(U.shape, -np.inf)
        full[box] = zhit
        put(hit, full, BLADE, scene.T_blades_shaft)


def _window(c0: float, c1: float, r0: float, r1: float, shape) -> tuple[slice, slice] | None:
    """Pixel rows/columns covering continuous pixel coordinates (clipped)."""
    ny, nx = shape
    i0, i1 = max(int(math.floor(c0)), 0), min(int(math.ceil(c1)) + 1, nx)
    j0, j1 = max(int(math.floor(r0)), 0), min(int(math.ceil(r1)) + 1, ny)
    if i0 >= i1 or j0 >= j1:
        return None
    return slice(j0, j1), slice(i0, i1)


def _spheres(camera: Camera, x, y, z, radius, T, U, V, height, kind, temp, particle,
             field: SurfaceField | None = None) -> None:
    """Exact ray–sphere intersections: ray (0, 0, H) + s (u, v, −1), nearest s."""
    H = camera.height
    for k in range(x.size):
        r = radius[k]
        # the bounding box projected: at a fixed height the projection scales x
        # and y apart, so its extremes are at x ± r (y ± r) and z ± r
        cols, rows = camera.project(np.array([x[k] - r, x[k] + r] * 2),
                                    np.array([y[k] - r, y[k] + r] * 2),
                                    np.array([z[k] - r] * 2 + [z[k] + r] * 2))
        box = _window(cols.min(), cols.max(), rows.min(), rows.max(), U.shape)
        if box is None:
            continue
        u, v = U[box], V[box]
        # |s d - m|^2 = r^2 with d = (u, v, -1), m = c - C = (x, y, z - H)
        mx, my, mz = x[k], y[k], z[k] - H
        a = u * u + v * v + 1.0
        b = u * mx + v * my - mz                  # d . m
        c = mx * mx + my * my + mz * mz - r * r
        disc = b * b - a * c
        hit = disc >= 0
        s = (b - np.sqrt(np.where(hit, disc, 0.0))) / a
        zhit = H - s
        sub_h = height[box]
        hit &= zhit > sub_h
        sub_h[hit] = zhit[hit]
        kind[box][hit] = PARTICLE
        particle[box][hit] = k
        if field is None:
            temp[box][hit] = T[k]
            continue
        # the point met, from the centre, in the body frame: its cell's temperature
        sh = s[hit]
        to_point = np.stack([sh * u[hit] - mx, sh * v[hit] - my, -sh - mz], axis=-1)
        body = space_to_body(np.broadcast_to(field.orientation[k], to_point.shape[:-1] + (4,)),
                             to_point)
        temp[box][hit] = field.temperatures[k][field.cells.cell_of(*body.T)]
