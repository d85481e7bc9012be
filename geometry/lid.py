"""A lid over the rig at the wall height, normals down (assumed, numerical).

Soft-contact jams between a blade, particles and the outer wall now and then
pop a particle up at 1-2 m/s (seen at 0 deg about once per revolution,
results/debug0b); without a lid it flies out over the 150 mm wall and the
run loses it.  The lid keeps the bed closed; it is adiabatic (no
temperature) and touches a particle only in such an event.
"""
from __future__ import annotations

import gmsh
import meshio
import numpy as np

from geometry.floor import FLOOR_SIZE_MAX
from geometry.meshing import check_triangles, elements_per_turn, gmsh_model, mesh_surfaces, orient, to_mesh
from geometry.rig import RigParameters


def lid_mesh(rig: RigParameters) -> meshio.Mesh:
    """Disc r <= d_f/2 at z = wall height (the shaft passes through its centre)."""
    with gmsh_model("lid"):
        occ = gmsh.model.occ
        outer = occ.addDisk(0, 0, rig.wall_height, rig.floor_radius, rig.floor_radius)
        inner = occ.addDisk(0, 0, rig.wall_height, rig.shaft_radius, rig.shaft_radius)
        cut, _ = occ.cut([(2, outer)], [(2, inner)])
        occ.synchronize()
        for _, curve in gmsh.model.getEntities(1):
            x0, _, _, x1, _, _ = gmsh.model.getBoundingBox(1, curve)
            gmsh.model.mesh.setTransfiniteCurve(
                curve, elements_per_turn((x1 - x0) / 2, rig.chordal_tolerance) + 1)
        pts, tris = mesh_surfaces([t for _, t in cut], rig.shaft_radius, rig.chordal_tolerance,
                                  FLOOR_SIZE_MAX, extend_from_boundary=False)
    pts[:, 2] = rig.wall_height
    tris = orient(pts, tris, lambda c: np.tile([0.0, 0.0, -1.0], (len(c), 1)))
    check_triangles(pts, tris, "lid")
    return to_mesh(pts, tris)
