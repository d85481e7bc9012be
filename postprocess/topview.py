"""Top-view rasterisation of the bed: what a camera straight above sees."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Default pixel size [m]; halving it changes RFSA by < 0.1 percentage point
#: (tests/postprocess/test_rfsa.py::test_resolution_converged).
PIXEL_SIZE = 5e-4


@dataclass(frozen=True)
class Grid:
    """A square pixel grid centred on the rotation axis."""
    half_width: float      # [m]
    pixel: float = PIXEL_SIZE

    @property
    def n(self) -> int:
        return int(math.ceil(2 * self.half_width / self.pixel))

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        c = (np.arange(self.n) + 0.5) * self.pixel - self.half_width
        return np.meshgrid(c, c, indexing="xy")

    def index(self, v: float) -> int:
        return int(math.floor((v + self.half_width) / self.pixel))


def annulus_mask(grid: Grid, r_in: float, r_out: float) -> np.ndarray:
    X, Y = grid.centres()
    r2 = X * X + Y * Y
    return (r2 >= r_in * r_in) & (r2 <= r_out * r_out)


def paint_discs(mask: np.ndarray, grid: Grid, x: np.ndarray, y: np.ndarray,
                radius: np.ndarray) -> np.ndarray:
    """Set the pixels whose centres lie inside any disc (particles from above)."""
    c = (np.arange(grid.n) + 0.5) * grid.pixel - grid.half_width
    for xi, yi, ri in zip(x, y, radius):
        i0, i1 = max(grid.index(xi - ri), 0), min(grid.index(xi + ri) + 1, grid.n)
        j0, j1 = max(grid.index(yi - ri), 0), min(grid.index(yi + ri) + 1, grid.n)
        if i0 >= i1 or j0 >= j1:
            continue
        dx = c[i0:i1][None, :] - xi
        dy = c[j0:j1][:, None] - yi
        mask[j0:j1, i0:i1] |= dx * dx + dy * dy <= ri * ri
    return mask


def paint_stadiums(mask: np.ndarray, grid: Grid, centres: np.ndarray, axis: np.ndarray,
                   half_length: float, radius: float) -> np.ndarray:
    """Set the pixels covered by blade footprints (stadiums) seen from above."""
    X, Y = grid.centres()
    for (cx, cy), (ux, uy) in zip(centres, axis):
        rx, ry = X - cx, Y - cy
        s = np.clip(rx * ux + ry * uy, -half_length, half_length)
        mask |= (rx - s * ux) ** 2 + (ry - s * uy) ** 2 <= radius * radius
    return mask


def disk_structure(radius_px: float) -> np.ndarray:
    r = int(math.floor(radius_px))
    i = np.arange(-r, r + 1)
    return (i[None, :] ** 2 + i[:, None] ** 2) <= radius_px * radius_px


# ------------------------------------------------- a pinhole camera on the axis
# A camera at height H above the floor centre sees a floor point q hidden when
# the ray from q to the camera meets a body.  The point of that ray at height z
# lies above q * (1 - z / H), so a body's shadow is its central projection
# from the camera onto the floor; H -> infinity is the straight top view.

def projection_scale(z: float, camera_height: float) -> float:
    """Floor-plane magnification H / (H - z) of a point at height z [m]."""
    return camera_height / (camera_height - z)


def paint_sphere_shadows(mask: np.ndarray, grid: Grid, x: np.ndarray, y: np.ndarray,
                         z: np.ndarray, radius: np.ndarray, camera_height: float) -> np.ndarray:
    """Set the floor pixels whose line of sight to a camera at (0, 0, H) meets a sphere.

    A pixel centre q is hidden when the distance from the sphere centre c to
    the line through q and the camera C is at most the radius:
    |w|^2 |d|^2 - (w . d)^2 <= r^2 |d|^2 with w = c - q, d = C - q.
    """
    H = camera_height
    c = (np.arange(grid.n) + 0.5) * grid.pixel - grid.half_width
    for xi, yi, zi, ri in zip(x, y, z, radius):
        # the shadow lies inside the projection of the sphere's bounding box
        s_lo, s_hi = projection_scale(zi - ri, H), projection_scale(zi + ri, H)
        xs = [(xi - ri) * s_lo, (xi - ri) * s_hi, (xi + ri) * s_lo, (xi + ri) * s_hi]
        ys = [(yi - ri) * s_lo, (yi - ri) * s_hi, (yi + ri) * s_lo, (yi + ri) * s_hi]
        i0, i1 = max(grid.index(min(xs)), 0), min(grid.index(max(xs)) + 1, grid.n)
        j0, j1 = max(grid.index(min(ys)), 0), min(grid.index(max(ys)) + 1, grid.n)
        if i0 >= i1 or j0 >= j1:
            continue
        X = c[i0:i1][None, :]
        Y = c[j0:j1][:, None]
        wx, wy = xi - X, yi - Y
        d2 = X * X + Y * Y + H * H
        wd = -wx * X - wy * Y + zi * H
        w2 = wx * wx + wy * wy + zi * zi
        mask[j0:j1, i0:i1] |= w2 * d2 - wd * wd <= ri * ri * d2
    return mask


def paint_prism_shadows(mask: np.ndarray, grid: Grid, centres: np.ndarray, axis: np.ndarray,
                        half_length: float, radius: float, bottom: float, top: float,
                        camera_height: float) -> np.ndarray:
    """Set the floor pixels hidden from a camera at (0, 0, H) by vertical stadium
    prisms (blades) from height bottom to top [m].

    The shadow is the union of the cross-sections projected from every height;
    they are painted at heights whose projections differ by at most half a pixel.
    """
    H = camera_height
    reach = float(np.max(np.hypot(centres[:, 0], centres[:, 1]))) + half_length + radius \
        if len(centres) else 0.0
    shift = reach * (projection_scale(top, H) - projection_scale(bottom, H))
    levels = np.linspace(bottom, top, max(2, int(math.ceil(2 * shift / grid.pixel)) + 1))
    c = (np.arange(grid.n) + 0.5) * grid.pixel - grid.half_width
    for (cx, cy), (ux, uy) in zip(centres, axis):
        ext = half_length + radius
        s_hi = projection_scale(top, H)
        i0 = max(grid.index(min(cx - ext, (cx - ext) * s_hi)), 0)
        i1 = min(grid.index(max(cx + ext, (cx + ext) * s_hi)) + 1, grid.n)
        j0 = max(grid.index(min(cy - ext, (cy - ext) * s_hi)), 0)
        j1 = min(grid.index(max(cy + ext, (cy + ext) * s_hi)) + 1, grid.n)
        if i0 >= i1 or j0 >= j1:
            continue
        X = c[i0:i1][None, :]
        Y = c[j0:j1][:, None]
        sub = mask[j0:j1, i0:i1]
        for zl in levels:
            # the ray from q is at q (1 - z/H) at height z: test that point
            f = 1.0 - zl / H
            rx, ry = X * f - cx, Y * f - cy
            s = np.clip(rx * ux + ry * uy, -half_length, half_length)
            sub |= (rx - s * ux) ** 2 + (ry - s * uy) ** 2 <= radius * radius
    return mask
