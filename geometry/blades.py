"""The blades: stadium prisms on the rabble arms (the first along +x at t = 0), rotated by beta."""
from __future__ import annotations

import math

import gmsh
import meshio
import numpy as np

from geometry.meshing import (
    check_triangles,
    gmsh_model,
    mesh_surfaces,
    resolve_curves,
    to_mesh,
    triangle_normals,
)
from geometry.rig import GeometryError, RigParameters

#: Triangles per flat side face of a blade: a rectangle needs two, so the
#: straight outline edges and the extrusion are single segments; only the
#: rounded ends are subdivided (by the chordal tolerance).  Fewer triangles
#: make the moving mesh cheaper (860 -> 204 for three blades).
FLAT_FACE_TRIANGLES = 2


def blades_mesh(rig: RigParameters) -> meshio.Mesh:
    """All blades in one closed mesh, outward normals.

    Each blade: flat sides of length L - B joined by half-cylinders of radius
    B/2, from z = clearance to clearance + height, its long axis rotated by
    beta from the tangential direction about its own vertical centre axis.
    """
    half = (rig.blade_length - rig.blade_thickness) / 2
    rad = rig.blade_end_radius
    z0 = rig.blade_clearance
    with gmsh_model("blades"):
        occ = gmsh.model.occ
        volumes = []
        for xc, yc, bx, by in rig.blade_placements():
            parts = [(2, occ.addDisk(-half, 0, z0, rad, rad)),
                     (2, occ.addDisk(half, 0, z0, rad, rad))]
            if half > 0:
                parts.append((2, occ.addRectangle(-half, -rad, z0, 2 * half, 2 * rad)))
            face, _ = occ.fuse(parts[:1], parts[1:]) if len(parts) > 1 else (parts, None)
            # place the outline first: the extrusion keeps its structured layers
            occ.rotate(face, 0, 0, 0, 0, 0, 1, math.atan2(by, bx))
            occ.translate(face, xc, yc, 0)
            ext = occ.extrude(face, 0, 0, rig.blade_height, numElements=[FLAT_FACE_TRIANGLES // 2])
            vols = [(d, t) for d, t in ext if d == 3]
            volumes += vols
        occ.synchronize()
        # outline: arcs by the chordal tolerance, straight sides by the size
        # the longest straight edge in one segment: no size limit below it
        size = max(rig.blade_length, rig.blade_height)
        resolve_curves(rad, rig.chordal_tolerance, size, skip_vertical=True)
        surfaces = [t for d, t in gmsh.model.getBoundary(volumes, oriented=False) if d == 2]
        pts, tris = mesh_surfaces(sorted(set(surfaces)), rad, rig.chordal_tolerance, size)

    def away_from_core(c: np.ndarray) -> np.ndarray:
        """Direction from the nearest point of the blade's core (its centre
        segment swept over the height) to c: outward on every face."""
        blades = np.array(rig.blade_placements())
        k = np.argmin(np.hypot(c[:, 0][:, None] - blades[None, :, 0],
                               c[:, 1][:, None] - blades[None, :, 1]), axis=1)
        rel = c.copy()
        rel[:, :2] -= blades[k, :2]
        bx, by = blades[k, 2], blades[k, 3]
        s = np.clip(rel[:, 0] * bx + rel[:, 1] * by, -half, half)
        core = np.stack([s * bx, s * by, np.clip(rel[:, 2], z0 + 1e-9, z0 + rig.blade_height - 1e-9)], axis=1)
        return rel - core

    centroids = pts[tris].mean(axis=1)
    flip = np.einsum("ij,ij->i", triangle_normals(pts, tris), away_from_core(centroids)) < 0
    tris[flip] = tris[flip][:, [0, 2, 1]]
    check_triangles(pts, tris, "blades")
    if len(tris) == 0:
        raise GeometryError("blades: no triangles")
    return to_mesh(pts, tris)


def blade_end_facets(mesh: meshio.Mesh, rig: RigParameters, tolerance: float = 1e-7) -> np.ndarray:
    """Indices (0-based, the mesh's order: the STL file's) of the triangles on
    the blades' rounded ends: every vertex on one end's half-cylinder (within
    ``tolerance`` [m] of radius B/2 about its vertical axis) and the normal
    horizontal (the caps on top and below are flat)."""
    pts = np.asarray(mesh.points, dtype=float)
    tris = np.asarray(mesh.cells_dict["triangle"])
    half = (rig.blade_length - rig.blade_thickness) / 2
    rad = rig.blade_end_radius
    axes = []                        # (x, y) of every end's axis
    for xc, yc, bx, by in rig.blade_placements():
        axes += [(xc + half * bx, yc + half * by), (xc - half * bx, yc - half * by)]
    axes = np.array(axes)
    # per vertex, per end axis: the distance from that axis
    d = np.hypot(pts[:, 0][:, None] - axes[None, :, 0], pts[:, 1][:, None] - axes[None, :, 1])
    on = np.abs(d - rad) <= tolerance                        # (vertices, ends)
    on_one_end = np.any(on[tris[:, 0]] & on[tris[:, 1]] & on[tris[:, 2]], axis=1)
    n = triangle_normals(pts, tris)
    horizontal = np.abs(n[:, 2]) <= 1e-9 * np.linalg.norm(n, axis=1)
    return np.flatnonzero(on_one_end & horizontal)


def end_facets_text(mesh: meshio.Mesh, rig: RigParameters, mesh_id: str = "blades") -> str:
    """The rounded ends as a fix heat/walls ``wall_facets`` file: the mesh ID
    of the deck, eq. 7's radius (convex, +B/2) and the facet indices."""
    facets = blade_end_facets(mesh, rig)
    rows = [" ".join(str(int(k)) for k in facets[i:i + 16]) for i in range(0, len(facets), 16)]
    return "\n".join([
        "# generated by python -m geometry (geometry/blades.py): the blades' rounded ends,",
        "# half-cylinders of radius B/2, convex in eq. 7 (fix heat/walls wall_facets)",
        f"mesh {mesh_id}",
        f"radius {rig.blade_end_radius!r}",
        f"triangles {len(mesh.cells_dict['triangle'])}  # in blades.stl, checked against the mesh",
        f"facets  # {len(facets)}, 0-based in blades.stl's order",
        *rows]) + "\n"
