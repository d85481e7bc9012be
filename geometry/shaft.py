"""The rotating steel shaft: an open cylinder of diameter d_s, normals outward."""
from __future__ import annotations

import meshio

from geometry.cylinders import open_cylinder
from geometry.rig import RigParameters


def shaft_mesh(rig: RigParameters) -> meshio.Mesh:
    return open_cylinder(rig.shaft_radius, 0.0, rig.shaft_height, rig.chordal_tolerance,
                         normals_outward=True, name="shaft")
