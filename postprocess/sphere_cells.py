"""The equal-area cells of an orientation-resolved particle's surface, as fix
heat/shells ... cells C lays them out (liggghts_plugin/physics/hearth_sphere_cells.h):
two polar caps and collars of equal sectors, Leopardi's zonal partition.
Here only what reading a dump needs: which cell a body-frame direction falls
in, body frame <-> space frame by the dumped quaternion, and a dump frame's
surface cells and orientations (surface_field), for the camera and the
camera-facing temperature alike.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from postprocess.dumps import DumpFormatError
from postprocess.errors import HearthError


class CellsError(HearthError, ValueError):
    """A cell count the partition does not have."""


@dataclass(frozen=True)
class SphereCells:
    """The zones (colatitude limits from +z [rad], cells per zone) of C cells."""
    count: int
    limits: tuple[float, ...]
    zone_cells: tuple[int, ...]

    @classmethod
    def of(cls, n: int) -> "SphereCells":
        if n < 1 or n == 3:
            raise CellsError(f"the cell count must be 1, 2 or >= 4, got {n}")
        if n == 1:
            cells = [1]
        elif n == 2:
            cells = [1, 1]
        else:
            area = 4 * math.pi / n
            cap = math.acos(1 - 2 / n)
            collars = max(1, math.floor((math.pi - 2 * cap) / math.sqrt(area) + 0.5))
            fit = (math.pi - 2 * cap) / collars
            cells, carry = [1], 0.0
            for i in range(collars):
                a = cap + i * fit
                ideal = 2 * math.pi * (math.cos(a) - math.cos(a + fit)) / area
                m = math.floor(ideal + carry + 0.5)
                carry += ideal - m
                cells.append(m)
            cells.append(1)
            cells[-2] += n - sum(cells)
        limits, below = [0.0], 0
        for z, m in enumerate(cells):
            below += m
            limits.append(math.pi if z == len(cells) - 1 else
                          math.acos(max(-1.0, 1 - 2 * below / n)))
        return cls(n, tuple(limits), tuple(cells))

    def cell_of(self, x, y, z) -> np.ndarray:
        """Cell index of body-frame directions (arrays of any length)."""
        x, y, z = (np.asarray(a, dtype=float) for a in (x, y, z))
        r = np.sqrt(x * x + y * y + z * z)
        theta = np.arccos(np.clip(z / np.where(r > 0, r, 1), -1, 1))
        inner = np.asarray(self.limits[1:-1])
        zone = np.searchsorted(inner, theta, side="right")
        first = np.concatenate([[0], np.cumsum(self.zone_cells)[:-1]])
        m = np.asarray(self.zone_cells)[zone]
        offset = np.where(zone % 2 == 1, np.where(m > 1, math.pi / m, 0.0), 0.0)
        phi = np.mod(np.arctan2(y, x) - offset, 2 * math.pi)
        sector = np.minimum((phi / (2 * math.pi / m)).astype(int), m - 1)
        return first[zone] + np.where(m > 1, sector, 0)


def space_to_body(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Body-frame components of space-frame vectors v (..., 3) for unit
    quaternions q (..., 4) = (w, x, y, z) turning body into space: q* v q."""
    w = q[..., 0:1]
    u = -q[..., 1:4]                      # vector part of q*
    t = 2 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def centroids(cells: SphereCells) -> np.ndarray:
    """Unit centroid directions of the cells in the body frame (C, 3), as the
    plugin computes them (the integral of the normal over each cell)."""
    out = []
    for z, m in enumerate(cells.zone_cells):
        a, b = cells.limits[z], cells.limits[z + 1]
        w = 2 * math.pi / m
        offset = (z % 2) * (math.pi / m if m > 1 else 0.0)
        sin2 = 0.5 * (b - a) - 0.25 * (math.sin(2 * b) - math.sin(2 * a))
        sincos = 0.25 * (math.cos(2 * a) - math.cos(2 * b))
        for s in range(m):
            p0 = offset + s * w
            v = np.array([(math.sin(p0 + w) - math.sin(p0)) * sin2 if m > 1 else 0.0,
                          (math.cos(p0) - math.cos(p0 + w)) * sin2 if m > 1 else 0.0,
                          1.0 if len(cells.zone_cells) == 1 else w * sincos])
            out.append(v / np.linalg.norm(v))
    return np.array(out)


def body_to_space(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Space-frame components of body-frame vectors: q v q*."""
    conj = np.concatenate([q[..., :1], -q[..., 1:]], axis=-1)
    return space_to_body(conj, v)


def upward_mean(cells: SphereCells, q: np.ndarray, surface: np.ndarray) -> np.ndarray:
    """Per particle the mean over the cells whose centroid points upwards in
    space (the camera-facing hemisphere) [K]; q (n, 4), surface (n, C)."""
    c = centroids(cells)
    up = body_to_space(q[:, None, :], c[None, :, :])[..., 2] > 0
    return np.where(up, surface, 0.0).sum(axis=1) / np.maximum(up.sum(axis=1), 1)


@dataclass(frozen=True)
class SurfaceField:
    """Orientation-resolved particles (fix heat/shells ... cells C): per
    particle the surface cells' temperatures (n, C) [K] and the quaternion
    (n, 4) turning the body frame into space."""
    cells: SphereCells
    temperatures: np.ndarray
    orientation: np.ndarray


CELL_COLUMN = re.compile(r"f_(\w+)_cells\[(\d+)\]")


def surface_field(frame) -> SurfaceField | None:
    """The orientation-resolved surface of a dump frame: the dumped cell
    columns f_ID_cells[k] (the surface shell's C cells) and f_ID_orientation[1..4];
    None for the radial model."""
    found = [(m[1], int(m[2]), c) for c in frame.columns if (m := CELL_COLUMN.fullmatch(c))]
    if not found:
        return None
    fix = found[0][0]
    cols = [c for _, _, c in sorted(found, key=lambda t: t[1])]
    quat = [f"f_{fix}_orientation[{k}]" for k in range(1, 5)]
    missing = [c for c in quat if c not in frame.columns]
    if missing:
        raise DumpFormatError(f"{frame.where} has {cols[0]}... but not {missing}")
    try:
        cells = SphereCells.of(len(cols))
    except CellsError as exc:
        raise CellsError(f"{frame.where}: {len(cols)} surface cell columns "
                         f"f_{fix}_cells[k]: {exc}") from None
    return SurfaceField(cells, np.column_stack([frame[c] for c in cols]),
                        np.column_stack([frame[c] for c in quat]))
