"""Orientation-resolved particles against the independent
axisymmetric solution (cases/validation/axisymmetric.py).

    python -m cases.validation.orientation convergence [--seconds 600] [--resolutions 10:48 ...]

One 20 mm POM sphere at rest on the heated floor (a primitive plane at
343.15 K, F_n = m g), fix heat/shells ... cells C with N shells, for 600 s,
losing αA_0 / 606 (--loss); the floor's H_c enters the cell under the
contact, its gas layer H_g the cells by its footprint (hearth_footprint.h).
The reference spreads the same footprint, analytic per band, and resolves
the sphere finely (80 x 240 cells, gas_layer_heating).  Compared: the contact cell,
the top cell and the mean of the surface shell, each against the reference's
volume mean over the same region.  -> results/orientation/convergence.csv
"""
from __future__ import annotations

import argparse
import math
import subprocess
from pathlib import Path

import numpy as np

from cases import casedir
from cases import parameters as p
from cases.casedir import REPO
from cases.small_deck import header
from cases.validation.axisymmetric import Sphere, gas_layer_heating

OUT = REPO / "results" / "orientation"
#: (shells, cells, outer shells with cells) compared by `convergence`.
RESOLUTIONS = ((10, 12, 10), (10, 48, 10), (10, 192, 10), (20, 48, 20), (20, 192, 20),
               (10, 48, 3), (10, 48, 1), (20, 192, 6))
TIME_STEP = 0.01     # s: a resting sphere needs no collision resolution
DUMP_SECONDS = 60.0


def resting_sphere_deck(shells: int, cells: int, seconds: float, every: int = 10,
                        cell_shells: int | None = None, loss: float = 0.0) -> str:
    """The deck: one sphere resting on a heated primitive floor, its surface
    cells dumped and the floor's heat (f_heat[1]) printed every DUMP_SECONDS;
    loss: the sphere's loss conductance [W/K] (eq. 12, against 298.15 K)."""
    radius = p.PARTICLE_DIAMETER / 2
    k_n = p.pair_spring_dashpot(1, p.ATOM_TYPES["floor"]).k_n
    z0 = radius - p.sphere_mass() * p.GRAVITY / k_n          # k_n delta = m g
    outer = shells if cell_shells is None else cell_shells
    first = (shells - outer) + (outer - 1) * cells
    columns = " ".join(f"f_heat_cells[{first + c + 1}]" for c in range(cells))
    fmt = '"%d ' + " ".join(["%.12g"] * cells) + '"'
    heat_loss = f" heat_loss {loss!r} {p.AMBIENT_TEMPERATURE}" if loss > 0 else ""
    dump_steps = int(round(DUMP_SECONDS / TIME_STEP))
    return header(dt=TIME_STEP) + f"""
fix floor all wall/gran model hooke/stiffness tangential history rolling_friction cdt primitive type {p.ATOM_TYPES['floor']} zplane 0.0 absolute_damping on
create_atoms 1 single 0.013 -0.021 {z0:.12g} units box
set atom 1 diameter {2 * radius} density {p.POM.density}
fix heat all heat/shells initial_temperature {p.PARTICLE_INITIAL_TEMPERATURE} gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY} every {every} shells {shells} cells {cells} cell_shells {outer} wall_temperature floor {p.FLOOR_TEMPERATURE}{heat_loss}
dump d all custom {dump_steps} cells.dump id {columns}
dump_modify d format {fmt}
thermo_style custom step f_heat[1] f_heat[7]
thermo_modify format float %.12g
thermo {dump_steps}
run {int(round(seconds / TIME_STEP))}
"""


def run_resting_sphere(workdir: Path, shells: int, cells: int, seconds: float,
                       cell_shells: int | None = None, loss: float = 0.0
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times [s], surface-cell temperatures (times, cells) [K] and the heat
    taken from the floor so far [J] of the deck."""
    from postprocess.dumps import read_dump
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.sphere").write_text(resting_sphere_deck(shells, cells, seconds,
                                                           cell_shells=cell_shells, loss=loss))
    proc = subprocess.run(casedir.launcher_command(["-in", "in.sphere", "-log", "log.liggghts"]),
                          cwd=workdir, capture_output=True, text=True)
    if proc.returncode != 0:
        raise casedir.CaseError(f"{workdir}: the resting-sphere deck failed:\n{proc.stdout[-1500:]}")
    frames = read_dump(workdir / "cells.dump")
    outer = shells if cell_shells is None else cell_shells
    first = (shells - outer) + (outer - 1) * cells
    cols = [f"f_heat_cells[{first + c + 1}]" for c in range(cells)]
    heat, closure = {}, 0.0
    in_table = False
    for line in (workdir / "log.liggghts").read_text().splitlines():
        words = line.split()
        if words[:1] == ["Step"]:
            in_table = True
            continue
        if in_table:
            try:
                step, floor, closing = (float(w) for w in words)
            except ValueError:
                in_table = False
                continue
            heat[int(step)] = floor
            closure = max(closure, abs(closing))
    if closure > 1e-9 * max(1.0, max(heat.values())):
        raise casedir.CaseError(f"{workdir}: the ledger does not close ({closure:.3g} J)")
    return (np.array([f.timestep for f in frames]) * TIME_STEP,
            np.array([[f[c][0] for c in cols] for f in frames]),
            np.array([heat[f.timestep] for f in frames]))


def contact_conductance() -> float:
    """Eqs. 3-11 of the resting sphere on the aluminium floor [W/K] (the fix's kernel inputs)."""
    solid, gas, _ = contact_parts()
    return solid + gas


def contact_parts() -> tuple[float, float, float]:
    """H_c (eq. 4), H_g (eqs. 9-11) [W/K] and a_c (eq. 5) [m] of the resting sphere."""
    r_eff = p.PARTICLE_DIAMETER                       # 2 r on a flat wall (eq. 7)
    F = p.sphere_mass() * p.GRAVITY
    E = 2 * p.POM.youngs_modulus * p.ALUMINIUM.youngs_modulus / (
        p.POM.youngs_modulus + p.ALUMINIUM.youngs_modulus)
    a = (3 * (1 - p.POM.poissons_ratio ** 2) * F * r_eff / (2 * E)) ** (1 / 3)
    lam = 2 * p.POM.thermal_conductivity * p.ALUMINIUM.thermal_conductivity / (
        p.POM.thermal_conductivity + p.ALUMINIUM.thermal_conductivity)
    gas = p.AIR_THERMAL_CONDUCTIVITY * 2 * math.pi * r_eff ** 2 * (1 - 0.5 * (a / r_eff) ** 2) / (
        r_eff ** 2 * (1 - math.pi / 4) / (r_eff - a))
    return 2 * lam * a, gas, a


#: the resting sphere's loss in `convergence` [W/K]: the bed's αA_0 (Table 2) over 606
BED_LOSS_SHARE = 4.04 / p.PARTICLE_COUNT


def reference(shells: int, cells: int, seconds: float, loss: float = 0.0):
    """The axisymmetric reference with the cells' footprint (gas layer over
    the hemisphere, gas_layer_heating), 80 x 240 in (r, θ), Δt 0.25 s; probes:
    the model's contact cell (the lower polar cap), top cell, surface shell."""
    R = p.PARTICLE_DIAMETER / 2
    cap, dr = math.acos(1 - 2 / cells), R / shells
    sphere = Sphere(R, p.POM.thermal_conductivity, p.POM.density, p.POM.heat_capacity,
                    p.PARTICLE_INITIAL_TEMPERATURE)
    solid, gas, a_c = contact_parts()
    every = int(round(DUMP_SECONDS / 0.25))
    return gas_layer_heating(sphere, solid, gas, a_c / R, p.FLOOR_TEMPERATURE, seconds, 0.25,
                             n_r=80, n_theta=240, g_loss=loss, T_ambient=p.AMBIENT_TEMPERATURE,
                             every=every,
                             probes=[(R - dr, R, 0.0, cap), (R - dr, R, math.pi - cap, math.pi),
                                     (R - dr, R, 0.0, math.pi)])


def compare(shells: int, cells: int, seconds: float, workdir: Path,
            cell_shells: int | None = None, loss: float = 0.0) -> dict:
    """Largest differences over the run [K] and the values at the end; the
    heat taken from the floor [J]."""
    t, T, heat = run_resting_sphere(workdir, shells, cells, seconds, cell_shells, loss)
    ref = reference(shells, cells, seconds, loss)
    contact, top, mean = ref.probes_K.T
    model = {"contact": T[:, -1], "top": T[:, 0], "mean": T.mean(axis=1)}
    refs = {"contact": contact, "top": top, "mean": mean}
    row = {"shells": shells, "cells": cells, "cell_shells": cell_shells or shells,
           "cap_half_angle_deg": math.degrees(math.acos(1 - 2 / cells))}
    for k in model:
        row[f"{k}_error_K"] = float(np.abs(model[k] - refs[k]).max())
        row[f"{k}_model_end_K"] = float(model[k][-1])
        row[f"{k}_reference_end_K"] = float(refs[k][-1])
    row["heat_model_end_J"] = float(heat[-1])
    row["heat_reference_end_J"] = float(ref.contact_heat_J[-1])
    return row


def parse_resolution(text: str) -> tuple[int, int, int]:
    """SHELLS:CELLS[:CELL_SHELLS]."""
    parts = [int(v) for v in text.split(":")]
    if len(parts) not in (2, 3):
        raise argparse.ArgumentTypeError(f"SHELLS:CELLS[:CELL_SHELLS], got {text!r}")
    return (parts[0], parts[1], parts[2] if len(parts) == 3 else parts[0])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.orientation",
                                 description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    c = sub.add_parser("convergence", help="the resting sphere at several resolutions")
    c.add_argument("--seconds", type=float, default=600.0)
    c.add_argument("--loss", type=float, default=BED_LOSS_SHARE,
                   help="the sphere's loss conductance [W/K] (default αA_0 / 606)")
    c.add_argument("--resolutions", type=parse_resolution, nargs="+", default=list(RESOLUTIONS),
                   help="SHELLS:CELLS[:CELL_SHELLS] ... (default: the table's)")
    c.add_argument("--out", default=str(OUT))
    a = ap.parse_args(argv)
    from postprocess.tables import write_csv
    rows = []
    print(f"{'shells':>6} {'cells':>5} {'in':>3} {'cap':>6}  largest difference [K]: contact / "
          f"top / mean   at the end, model (reference) [K]; floor heat [J]")
    for shells, cells, outer in a.resolutions:
        r = compare(shells, cells, a.seconds, Path(a.out) / f"s{shells}_c{cells}_o{outer}", outer,
                    loss=a.loss)
        rows.append(r)
        print(f"{shells:6d} {cells:5d} {outer:3d} {r['cap_half_angle_deg']:5.1f}°  "
              f"{r['contact_error_K']:6.2f} / {r['top_error_K']:5.2f} / {r['mean_error_K']:5.2f}"
              f"   contact {r['contact_model_end_K']:.2f} ({r['contact_reference_end_K']:.2f}), "
              f"top {r['top_model_end_K']:.2f} ({r['top_reference_end_K']:.2f}), "
              f"mean {r['mean_model_end_K']:.2f} ({r['mean_reference_end_K']:.2f}), "
              f"heat {r['heat_model_end_J']:.1f} ({r['heat_reference_end_J']:.1f})", flush=True)
    write_csv(Path(a.out) / "convergence.csv", list(rows[0]), [list(r.values()) for r in rows])
    print(Path(a.out) / "convergence.csv")
    return 0


if __name__ == "__main__":
    from postprocess.errors import command_line
    raise SystemExit(command_line("python -m cases.validation.orientation", main))
