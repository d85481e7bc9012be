"""The opening of small LIGGGHTS decks on the project's materials: atom
style, box, the four material types and the granular pair style.  Used by the
validation's small decks (cases/validation/walls.py drag) and the tests."""
from __future__ import annotations

from cases import parameters as p


def interactions(dt: float, conductivity_factor: float = 1.0,
                 capacity_factor: float = 1.0) -> str:
    """Neighbour settings, all four material types, the granular pair style."""
    return f"""
neighbor 0.002 bin
neigh_modify delay 0
{p.materials_include(conductivity_factor, capacity_factor)}
pair_style gran model hooke/stiffness tangential history rolling_friction cdt absolute_damping on
pair_coeff * *
timestep {dt}
"""


def header(box: str = "-0.06 0.06 -0.06 0.06 -0.01 0.05", dt: float = 0.01,
           conductivity_factor: float = 1.0, extra: str = "",
           capacity_factor: float = 1.0) -> str:
    """Atom style, box, then :func:`interactions`."""
    return f"""
atom_style granular
atom_modify map array sort 0 0
boundary f f f
newton off
communicate single vel yes
units si
hard_particles yes
region box block {box} units box
create_box 4 box
""" + interactions(dt, conductivity_factor, capacity_factor) + extra + "\n"
