"""Surface meshes of the single-hearth rig (conventions.md section 1), made with gmsh.

One module per part, each returning a :class:`meshio.Mesh` in metres:
:mod:`geometry.floor`, :mod:`geometry.shaft`, :mod:`geometry.outer_wall`,
:mod:`geometry.blades`.  :func:`geometry.build.build_rig` writes the set.
"""
from geometry.rig import GeometryError, RigParameters

__all__ = ["GeometryError", "RigParameters"]
