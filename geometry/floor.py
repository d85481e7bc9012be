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


def annulus(r_in: float, r_out: float, z: float, normal_z: float, chordal_tolerance: float,
            name: str) -> meshio.Mesh:
    """Horizontal annulus r_in <= r <= r_out at height z, normals along normal_z."""
    with gmsh_model(name):
        occ = gmsh.model.occ
        outer = occ.addDisk(0, 0, z, r_out, r_out)
        inner = occ.addDisk(0, 0, z, r_in, r_in)
        cut, _ = occ.cut([(2, outer)], [(2, inner)])
        occ.synchronize()
        # each rim within the chordal tolerance of its own radius
        for _, curve in gmsh.model.getEntities(1):
            x0, _, _, x1, _, _ = gmsh.model.getBoundingBox(1, curve)
            gmsh.model.mesh.setTransfiniteCurve(
                curve, elements_per_turn((x1 - x0) / 2, chordal_tolerance) + 1)
        pts, tris = mesh_surfaces([t for _, t in cut], r_in, chordal_tolerance, FLOOR_SIZE_MAX,
                                  extend_from_boundary=False)
    pts[:, 2] = z
    tris = orient(pts, tris, lambda c: np.tile([0.0, 0.0, normal_z], (len(c), 1)))
    check_triangles(pts, tris, name)
    return to_mesh(pts, tris)


def floor_mesh(rig: RigParameters) -> meshio.Mesh:
    """Annulus r_s <= r <= d_f/2 (the hole is the shaft's); on a fed floor
    without its opening (RigParameters.heated_floor)."""
    r_in, r_out = rig.heated_floor()
    return annulus(r_in, r_out, 0.0, 1.0, rig.chordal_tolerance, "floor")


def outlet_mesh(rig: RigParameters) -> meshio.Mesh:
    """Where a fed floor's particles are removed: a square at outlet_depth
    below the floor covering the whole rig, normals up (two triangles)."""
    r, z = rig.floor_radius, -rig.outlet_depth
    pts = np.array([[-r, -r, z], [r, -r, z], [r, r, z], [-r, r, z]])
    return to_mesh(pts, np.array([[0, 1, 2], [0, 2, 3]]))
