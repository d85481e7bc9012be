"""The heated aluminium floor: an annulus at z = 0, normals up (+z)."""
from __future__ import annotations

import gmsh
import meshio
import numpy as np

from geometry.meshing import check_triangles, gmsh_model, mesh_surfaces, orient, to_mesh
from geometry.rig import RigParameters

#: Largest floor triangle [m]: well below the particle diameter keeps
#: LIGGGHTS' per-triangle neighbour lists short.
FLOOR_SIZE_MAX = 0.015


def floor_mesh(rig: RigParameters) -> meshio.Mesh:
    """Annulus r_s <= r <= d_f/2 (the hole is the shaft's)."""
    with gmsh_model("floor"):
        occ = gmsh.model.occ
        outer = occ.addDisk(0, 0, 0, rig.floor_radius, rig.floor_radius)
        inner = occ.addDisk(0, 0, 0, rig.shaft_radius, rig.shaft_radius)
        cut, _ = occ.cut([(2, outer)], [(2, inner)])
        pts, tris = mesh_surfaces([t for _, t in cut], rig.shaft_radius,
                                  rig.chordal_tolerance, FLOOR_SIZE_MAX)
    pts[:, 2] = 0.0
    tris = orient(pts, tris, lambda c: np.tile([0.0, 0.0, 1.0], (len(c), 1)))
    check_triangles(pts, tris, "floor")
    return to_mesh(pts, tris)
