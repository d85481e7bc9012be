"""Open vertical cylinders about the z axis (shaft, outer-wall zones)."""
from __future__ import annotations

import gmsh
import meshio
import numpy as np

from geometry.meshing import check_triangles, gmsh_model, mesh_surfaces, orient, to_mesh

#: Largest triangle on the cylinders [m].
CYLINDER_SIZE_MAX = 0.015


def open_cylinder(radius: float, z0: float, z1: float, chordal_tolerance: float,
                  normals_outward: bool, name: str) -> meshio.Mesh:
    """Lateral surface r = radius, z0 <= z <= z1, no caps."""
    with gmsh_model(name):
        occ = gmsh.model.occ
        circle = occ.addCircle(0, 0, z0, radius)
        ext = occ.extrude([(1, circle)], 0, 0, z1 - z0)
        surfaces = [t for d, t in ext if d == 2]
        pts, tris = mesh_surfaces(surfaces, radius, chordal_tolerance, CYLINDER_SIZE_MAX)
    sign = 1.0 if normals_outward else -1.0

    def radial(c: np.ndarray) -> np.ndarray:
        v = c.copy()
        v[:, 2] = 0.0
        return sign * v
    tris = orient(pts, tris, radial)
    check_triangles(pts, tris, name)
    return to_mesh(pts, tris)
