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

    def coordinates(self) -> np.ndarray:
        """Pixel-centre coordinates along either axis [m]."""
        return (np.arange(self.n) + 0.5) * self.pixel - self.half_width

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        c = self.coordinates()
        return np.meshgrid(c, c, indexing="xy")

    def index(self, v: float) -> int:
        return int(math.floor((v + self.half_width) / self.pixel))

    def window(self, xmin: float, xmax: float, ymin: float, ymax: float):
        """The pixels of a bounding box [m], clipped to the grid: (rows, columns)
        slices and the pixel-centre coordinates X (1, nx) and Y (ny, 1), or None
        if the box misses the grid."""
        i0, i1 = max(self.index(xmin), 0), min(self.index(xmax) + 1, self.n)
        j0, j1 = max(self.index(ymin), 0), min(self.index(ymax) + 1, self.n)
        if i0 >= i1 or j0 >= j1:
            return None
        c = self.coordinates()
        return (slice(j0, j1), slice(i0, i1)), c[i0:i1][None, :], c[j0:j1][:, None]


def annulus_mask(grid: Grid, r_in: float, r_out: float) -> np.ndarray:
    X, Y = grid.centres()
    r2 = X * X + Y * Y
    return (r2 >= r_in * r_in) & (r2 <= r_out * r_out)


def paint_discs(mask: np.ndarray, grid: Grid, x: np.ndarray, y: np.ndarray,
                radius: np.ndarray) -> np.ndarray:
    """Set the pixels whose centres lie inside any disc (particles from above)."""
    for xi, yi, ri in zip(x, y, radius):
        win = grid.window(xi - ri, xi + ri, yi - ri, yi + ri)
        if win is None:
            continue
        box, X, Y = win
        mask[box] |= (X - xi) ** 2 + (Y - yi) ** 2 <= ri * ri
    return mask


def in_stadium(rx: np.ndarray, ry: np.ndarray, ux: float, uy: float, half_length: float,
               radius: float) -> np.ndarray:
    """Points (rx, ry) from a stadium's centre within it: a segment of half length
    half_length along (ux, uy), widened by radius [m]."""
    s = np.clip(rx * ux + ry * uy, -half_length, half_length)
    return (rx - s * ux) ** 2 + (ry - s * uy) ** 2 <= radius * radius


def paint_stadiums(mask: np.ndarray, grid: Grid, centres: np.ndarray, axis: np.ndarray,
                   half_length: float, radius: float) -> np.ndarray:
    """Set the pixels covered by blade footprints (stadiums) seen from above
    (each tested within its bounding box only)."""
    for (cx, cy), (ux, uy) in zip(centres, axis):
        ex, ey = half_length * abs(ux) + radius, half_length * abs(uy) + radius
        win = grid.window(cx - ex, cx + ex, cy - ey, cy + ey)
        if win is None:
            continue
        box, X, Y = win
        mask[box] |= in_stadium(X - cx, Y - cy, ux, uy, half_length, radius)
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
    for xi, yi, zi, ri in zip(x, y, z, radius):
        # the shadow lies inside the projection of the sphere's bounding box
        s_lo, s_hi = projection_scale(zi - ri, H), projection_scale(zi + ri, H)
        xs = [(xi - ri) * s_lo, (xi - ri) * s_hi, (xi + ri) * s_lo, (xi + ri) * s_hi]
        ys = [(yi - ri) * s_lo, (yi - ri) * s_hi, (yi + ri) * s_lo, (yi + ri) * s_hi]
        win = grid.window(min(xs), max(xs), min(ys), max(ys))
        if win is None:
            continue
        box, X, Y = win
        wx, wy = xi - X, yi - Y
        d2 = X * X + Y * Y + H * H
        wd = -wx * X - wy * Y + zi * H
        w2 = wx * wx + wy * wy + zi * zi
        mask[box] |= w2 * d2 - wd * wd <= ri * ri * d2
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
    ext = half_length + radius
    s_hi = projection_scale(top, H)
    reach = float(np.max(np.hypot(centres[:, 0], centres[:, 1]))) + ext if len(centres) else 0.0
    shift = reach * (s_hi - projection_scale(bottom, H))
    levels = np.linspace(bottom, top, max(2, int(math.ceil(2 * shift / grid.pixel)) + 1))
    for (cx, cy), (ux, uy) in zip(centres, axis):
        win = grid.window(min(cx - ext, (cx - ext) * s_hi), max(cx + ext, (cx + ext) * s_hi),
                          min(cy - ext, (cy - ext) * s_hi), max(cy + ext, (cy + ext) * s_hi))
        if win is None:
            continue
        box, X, Y = win
        sub = mask[box]
        for zl in levels:
            # the ray from q is at q (1 - z/H) at height z: test that point
            f = 1.0 - zl / H
            sub |= in_stadium(X * f - cx, Y * f - cy, ux, uy, half_length, radius)
    return mask
