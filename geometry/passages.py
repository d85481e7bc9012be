"""Passage widths along the arm, measured from written STL files alone."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geometry.meshing import read_stl


@dataclass
class Passages:
    between_blades: list[float]   # b between neighbouring blades [m]
    inner: float                  # t_i shaft surface -> inner blade [m]
    outer: float                  # t_o outer blade -> outer wall [m]


def connected_components(triangles: np.ndarray, npoints: int) -> list[np.ndarray]:
    """Vertex index sets of the connected parts of a triangle mesh."""
    parent = np.arange(npoints)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    for t in triangles:
        ra, rb, rc = find(t[0]), find(t[1]), find(t[2])
        parent[rb] = ra
        parent[find(rc)] = ra
    roots = np.array([find(i) for i in range(npoints)])
    used = np.unique(triangles)
    return [used[roots[used] == r] for r in np.unique(roots[used])]


def measure_passages(directory: str | Path) -> Passages:
    """Project the blades on the arm (x axis at t = 0) and measure the gaps."""
    d = Path(directory)
    bp, bt = read_stl(d / "blades.stl")
    # the first arm's blades: their centres lie on +x (another arm's at least
    # 30 deg away, geometry/rig.py arm_count <= 12)
    first = [c for c in connected_components(bt, len(bp))
             if abs(math.atan2(bp[c, 1].mean(), bp[c, 0].mean())) < math.radians(5)]
    blades = sorted((bp[c, 0].min(), bp[c, 0].max()) for c in first)
    sp, _ = read_stl(d / "shaft.stl")
    shaft_r = float(np.hypot(sp[:, 0], sp[:, 1]).max())
    walls = sorted(d.glob("wall_zone*.stl"))
    wall_r = min(float(np.hypot(*read_stl(w)[0][:, :2].T).min()) for w in walls)
    return Passages(
        between_blades=[b[0] - a[1] for a, b in zip(blades[:-1], blades[1:])],
        inner=blades[0][0] - shaft_r,
        outer=wall_r - blades[-1][1],
    )
