"""Open vertical cylinders about the z axis (shaft, outer-wall zones)."""
from __future__ import annotations

import math

import gmsh
import meshio
import numpy as np

from geometry.meshing import check_triangles, elements_per_turn, gmsh_model, mesh_surfaces, orient, to_mesh

#: Height of one structured layer of the cylinders [m].  The surface is
#: extruded from its circle, so triangles are as wide as the chordal tolerance
#: requires and as tall as this: few triangles, each exactly on the surface.
CYLINDER_LAYER_HEIGHT = 0.015


def open_cylinder(radius: float, z0: float, z1: float, chordal_tolerance: float,
                  normals_outward: bool, name: str) -> meshio.Mesh:
    """Lateral surface r = radius, z0 <= z <= z1, no caps."""
    with gmsh_model(name):
        occ = gmsh.model.occ
        circle = occ.addCircle(0, 0, z0, radius)
        layers = max(1, math.ceil((z1 - z0) / CYLINDER_LAYER_HEIGHT))
        ext = occ.extrude([(1, circle)], 0, 0, z1 - z0, numElements=[layers])
        surfaces = [t for d, t in ext if d == 2]
        occ.synchronize()
        gmsh.model.mesh.setTransfiniteCurve(circle, elements_per_turn(radius, chordal_tolerance) + 1)
        pts, tris = mesh_surfaces(surfaces, radius, chordal_tolerance, CYLINDER_LAYER_HEIGHT)
    sign = 1.0 if normals_outward else -1.0

    def radial(c: np.ndarray) -> np.ndarray:
        v = c.copy()
        v[:, 2] = 0.0
        return sign * v
    tris = orient(pts, tris, radial)
    check_triangles(pts, tris, name)
    return to_mesh(pts, tris)
