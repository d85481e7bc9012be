"""The heated aluminium floor: an annulus at z = 0, normals up (+z)."""
from __future__ import annotations

import gmsh
import meshio
import numpy as np

from geometry.meshing import check_triangles, elements_per_turn, gmsh_model, mesh_surfaces, orient, to_mesh
from geometry.rig import RigParameters

#: Largest floor triangle edge [m].  The floor is flat, so large triangles
#: cost nothing in accuracy, and each sphere then has few triangles in its
#: neighbourhood (LIGGGHTS' wall cost grows with that number).
FLOOR_SIZE_MAX = 0.05


def floor_mesh(rig: RigParameters) -> meshio.Mesh:
    """Annulus r_s <= r <= d_f/2 (the hole is the shaft's)."""
    with gmsh_model("floor"):
        occ = gmsh.model.occ
        outer = occ.addDisk(0, 0, 0, rig.floor_radius, rig.floor_radius)
        inner = occ.addDisk(0, 0, 0, rig.shaft_radius, rig.shaft_radius)
        cut, _ = occ.cut([(2, outer)], [(2, inner)])
        occ.synchronize()
        # each rim within the chordal tolerance of its own radius
        for _, curve in gmsh.model.getEntities(1):
            x0, _, _, x1, _, _ = gmsh.model.getBoundingBox(1, curve)
            radius = (x1 - x0) / 2
            gmsh.model.mesh.setTransfiniteCurve(
                curve, elements_per_turn(radius, rig.chordal_tolerance) + 1)
        pts, tris = mesh_surfaces([t for _, t in cut], rig.shaft_radius,
                                  rig.chordal_tolerance, FLOOR_SIZE_MAX,
                                  extend_from_boundary=False)
    pts[:, 2] = 0.0
    tris = orient(pts, tris, lambda c: np.tile([0.0, 0.0, 1.0], (len(c), 1)))
    check_triangles(pts, tris, "floor")
    return to_mesh(pts, tris)
