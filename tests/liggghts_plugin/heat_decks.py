"""Building blocks of the small decks that test fix heat/shells."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from cases import parameters as p
from cases.small_deck import header, interactions  # noqa: F401  (the tests' decks start so)

PARTICLE_RADIUS = p.PARTICLE_DIAMETER / 2


def write_quads_stl(path: Path, quads) -> Path:
    """ASCII STL of planar quads (4 corners each, counter-clockwise), two triangles each."""
    facets = []
    for quad in quads:
        q = np.asarray(quad, dtype=float)
        n = np.cross(q[1] - q[0], q[2] - q[0])
        n /= np.linalg.norm(n)
        for tri in ((0, 1, 2), (0, 2, 3)):
            v = "\n".join("   vertex %.9g %.9g %.9g" % tuple(q[t]) for t in tri)
            facets.append(f" facet normal {n[0]:.9g} {n[1]:.9g} {n[2]:.9g}\n  outer loop\n{v}\n"
                          "  endloop\n endfacet")
    path.write_text("solid quads\n" + "\n".join(facets) + "\nendsolid quads\n")
    return path


def write_rectangle_stl(path: Path, x0: float, x1: float, y0: float, y1: float,
                        z: float = 0.0, nx: int = 1) -> Path:
    """A horizontal rectangle at height z, normals +z, split in nx strips."""
    xs = [x0 + (x1 - x0) * k / nx for k in range(nx + 1)]
    return write_quads_stl(path, [[(a, y0, z), (b, y0, z), (b, y1, z), (a, y1, z)]
                                  for a, b in zip(xs[:-1], xs[1:])])


def mesh_wall(name: str, stl: str, atom_type: int, temperature: float | None) -> str:
    temp = f" temperature {temperature}" if temperature is not None else ""
    return f"fix {name} all mesh/surface file {stl} type {atom_type}{temp}\n"


def wall_gran(meshes: list[str], fix_id: str = "walls", settings: str = "") -> str:
    """The hearth deck's wall contact model; settings (e.g. torsionTorque on) go last."""
    return (f"fix {fix_id} all wall/gran model hooke/stiffness tangential history "
            f"rolling_friction cdt mesh n_meshes {len(meshes)} meshes {' '.join(meshes)} "
            f"absolute_damping on {settings}\n")


def shell_columns(fix_id: str, nshells: int) -> str:
    return " ".join(f"f_{fix_id}_shells[{k}]" for k in range(1, nshells + 1))


def precise_format(n_float_columns: int, n_int_columns: int = 1) -> str:
    """dump_modify format string: integer id columns, then full-precision floats."""
    return '"' + " ".join(["%d"] * n_int_columns + ["%.12g"] * n_float_columns) + '"'


def restart_header(restart_file: str, dt: float, conductivity_factor: float = 1.0,
                   capacity_factor: float = 1.0) -> str:
    """Like :func:`header`, but the box and atoms come from a restart file."""
    return f"""
atom_modify map array sort 0 0
communicate single vel yes
newton off
units si
hard_particles yes
read_restart {restart_file}
""" + interactions(dt, conductivity_factor, capacity_factor)
