"""The gmsh session, triangle extraction, orientation checks and STL output."""
from __future__ import annotations

import math
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator

import gmsh
import meshio
import numpy as np

from geometry.rig import GeometryError


@contextmanager
def gmsh_model(name: str) -> Iterator[None]:
    """A fresh gmsh model, quiet, removed (and gmsh finalized) on exit."""
    owns = not gmsh.isInitialized()
    if owns:
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add(name)
    try:
        yield
    finally:
        gmsh.model.remove()
        if owns:
            gmsh.finalize()


def elements_per_turn(radius: float, chordal_tolerance: float) -> int:
    """Segments per 2 pi so that a chord stays within the tolerance of its arc."""
    theta = 2.0 * math.acos(max(1.0 - chordal_tolerance / radius, -1.0))
    return max(8, math.ceil(2.0 * math.pi / theta))


def chord_length(radius: float, chordal_tolerance: float) -> float:
    """Longest chord of a circle of this radius within the chordal tolerance [m]."""
    return 2.0 * math.pi * radius / elements_per_turn(radius, chordal_tolerance)


def resolve_curves(radius: float, chordal_tolerance: float, size_max: float,
                   skip_vertical: bool = False) -> None:
    """Fix the node count of every curve of the model (call after synchronize).

    Curved edges (arcs of the given radius) get chords within the tolerance,
    straight ones at most ``size_max``; vertical edges of extruded surfaces
    are left to their extrusion layers when ``skip_vertical``.
    """
    for _, curve in gmsh.model.getEntities(1):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(1, curve)
        horizontal = abs(z1 - z0) < 1e-5
        if skip_vertical and not horizontal:
            continue
        length = gmsh.model.occ.getMass(1, curve)
        step = size_max if gmsh.model.getType(1, curve) == "Line" else \
            chord_length(radius, chordal_tolerance)
        gmsh.model.mesh.setTransfiniteCurve(curve, max(2, math.ceil(length / step - 1e-9) + 1))


def mesh_surfaces(surfaces: list[int], curvature_radius: float, chordal_tolerance: float,
                  size_max: float, extend_from_boundary: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Mesh the current model's geometry; return (points, triangles) of the surfaces.

    Sizes follow the curvature (gmsh ``MeshSizeFromCurvature``) with the number
    of elements per turn that keeps every chord on the smallest radius within
    ``chordal_tolerance``; flat parts are meshed at ``size_max``.
    """
    gmsh.model.occ.synchronize()
    n_turn = elements_per_turn(curvature_radius, chordal_tolerance)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", n_turn)
    gmsh.option.setNumber("Mesh.MeshSizeMax", size_max)
    gmsh.option.setNumber("Mesh.MeshSizeMin", 0.0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1 if extend_from_boundary else 0)
    gmsh.option.setNumber("Mesh.Algorithm", 6)  # Frontal-Delaunay: well-shaped triangles
    gmsh.model.mesh.generate(2)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = {int(t): k for k, t in enumerate(tags)}
    points = coords.reshape(-1, 3)
    tris = []
    for s in surfaces:
        etypes, _, enodes = gmsh.model.mesh.getElements(2, s)
        for et, nodes in zip(etypes, enodes):
            if et != 2:
                raise GeometryError(f"gmsh produced element type {et} on surface {s}, expected triangles")
            tris.append(np.array([index[int(n)] for n in nodes]).reshape(-1, 3))
    triangles = np.vstack(tris)
    used, inverse = np.unique(triangles, return_inverse=True)
    return points[used].copy(), inverse.reshape(-1, 3)


def triangle_normals(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Unnormalised normals (cross products); their length is twice the area."""
    a, b, c = (points[triangles[:, k]] for k in range(3))
    return np.cross(b - a, c - a)


def orient(points: np.ndarray, triangles: np.ndarray,
           wanted: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Flip triangles whose normal points against ``wanted(centroids)``."""
    centroids = points[triangles].mean(axis=1)
    flip = np.einsum("ij,ij->i", triangle_normals(points, triangles), wanted(centroids)) < 0
    out = triangles.copy()
    out[flip] = out[flip][:, [0, 2, 1]]
    return out


def check_triangles(points: np.ndarray, triangles: np.ndarray, part: str,
                    min_area: float = 1e-12) -> None:
    """No degenerate, duplicated or unused-vertex triangles."""
    areas = 0.5 * np.linalg.norm(triangle_normals(points, triangles), axis=1)
    if np.any(areas <= min_area):
        raise GeometryError(f"{part}: {np.sum(areas <= min_area)} degenerate triangle(s)")
    keys = np.sort(triangles, axis=1)
    if len(np.unique(keys, axis=0)) != len(keys):
        raise GeometryError(f"{part}: duplicated triangles")


def to_mesh(points: np.ndarray, triangles: np.ndarray) -> meshio.Mesh:
    return meshio.Mesh(points, [("triangle", triangles)])


def write_stl(mesh: meshio.Mesh, path: Path) -> Path:
    """ASCII STL (LIGGGHTS' reader), coordinates in metres."""
    meshio.write(path, mesh, file_format="stl", binary=False)
    return path


def read_stl(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    with np.errstate(over="ignore"):   # meshio's binary-size probe on ASCII files
        mesh = meshio.read(path, file_format="stl")
    return mesh.points, mesh.cells_dict["triangle"]


def surface_area(points: np.ndarray, triangles: np.ndarray) -> float:
    return float(0.5 * np.linalg.norm(triangle_normals(points, triangles), axis=1).sum())
