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
