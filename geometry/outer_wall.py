"""The steel blanket: a cylinder of diameter d_f in temperature zones, normals inward."""
from __future__ import annotations

import meshio

from geometry.cylinders import open_cylinder
from geometry.rig import RigParameters


def outer_wall_zone_meshes(rig: RigParameters) -> list[meshio.Mesh]:
    """One mesh per zone, bottom up (zone 1 touches the floor)."""
    return [open_cylinder(rig.floor_radius, z0, z1, rig.chordal_tolerance,
                          normals_outward=False, name=f"wall_zone{k + 1}")
            for k, (z0, z1) in enumerate(rig.wall_zones())]
