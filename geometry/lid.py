"""A lid over the rig at the wall height, normals down (assumed, numerical).

Soft-contact jams between a blade, particles and the outer wall now and then
pop a particle up at 1-2 m/s (seen at 0 deg about once per revolution,
results/debug0b); without a lid it flies out over the 150 mm wall and the
run loses it.  The lid keeps the bed closed; it is adiabatic (no
temperature) and touches a particle only in such an event.
"""
from __future__ import annotations

import meshio

from geometry.floor import annulus
from geometry.rig import RigParameters


def lid_mesh(rig: RigParameters) -> meshio.Mesh:
    """Annulus r_s <= r <= d_f/2 at z = wall height (the shaft passes through)."""
    return annulus(rig.shaft_radius, rig.floor_radius, rig.wall_height, -1.0,
                   rig.chordal_tolerance, "lid")
