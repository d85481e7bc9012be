"""Writing a full rig: one STL per part plus geometry.json."""
from __future__ import annotations

import time
from pathlib import Path

import meshio

from geometry.analytic_walls import BLADE_END_FACETS, WALLS_INCLUDE, analytic_walls_include
from geometry.blades import blades_mesh, end_facets_text
from geometry.floor import floor_mesh, outlet_mesh
from geometry.lid import lid_mesh
from geometry.meshing import write_stl
from geometry.outer_wall import outer_wall_zone_meshes
from geometry.rig import RigParameters
from geometry.shaft import shaft_mesh
from postprocess.case import write_geometry

FLOOR, SHAFT, BLADES, LID = "floor.stl", "shaft.stl", "blades.stl", "lid.stl"
OUTLET = "outlet.stl"      # a fed floor's


def wall_zone_file(k: int) -> str:
    """File of outer-wall zone k (1 = bottom)."""
    return f"wall_zone{k}.stl"


def build_meshes(rig: RigParameters) -> dict[str, meshio.Mesh]:
    """Every part of the rig, keyed by its file name."""
    rig.validate()
    meshes = {FLOOR: floor_mesh(rig), SHAFT: shaft_mesh(rig), BLADES: blades_mesh(rig)}
    for k, m in enumerate(outer_wall_zone_meshes(rig), start=1):
        meshes[wall_zone_file(k)] = m
    meshes[LID] = lid_mesh(rig)
    if rig.fed:
        meshes[OUTLET] = outlet_mesh(rig)
    return meshes


def build_rig(rig: RigParameters, out: str | Path) -> dict:
    """Validate, mesh and write the rig to ``out``; return the metadata.

    Nothing is written unless every part meshed: a bad parameter leaves
    ``out`` untouched.
    """
    t0 = time.perf_counter()
    meshes = build_meshes(rig)        # raises GeometryError before any file exists
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for name, mesh in meshes.items():
        write_stl(mesh, out / f".{name}.tmp")
    (out / f".{WALLS_INCLUDE}.tmp").write_text(analytic_walls_include(rig))
    (out / f".{BLADE_END_FACETS}.tmp").write_text(end_facets_text(meshes[BLADES], rig))
    for name in [*meshes, WALLS_INCLUDE, BLADE_END_FACETS]:
        (out / f".{name}.tmp").replace(out / name)
    meta = {
        "units": "m, deg",
        "parameters": rig.to_dict(),
        "derived": {
            "blade_centres": rig.blade_centres(),
            "blade_axis_to_trailing_end": list(rig.blade_axis()),
            "passage_between_blades_b": rig.passage_between_blades(),
            "passage_inner_t_i": rig.passage_inner(),
            "passage_outer_t_o": rig.passage_outer(),
            "wall_zones": rig.wall_zones(),
        },
        "files": {name: {"triangles": int(len(m.cells_dict["triangle"]))}
                  for name, m in meshes.items()},
        "seconds": round(time.perf_counter() - t0, 3),
    }
    write_geometry(out, meta)
    return meta
