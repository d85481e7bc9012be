"""fix heat/shells ... cells N: orientation-resolved particles in
real LIGGGHTS runs, against the independent axisymmetric solution."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cases import parameters as p
from cases.validation import orientation
from postprocess.dumps import read_dump
from tests.conftest import run_deck
from tests.liggghts_plugin import heat_decks as hd
from tests.liggghts_plugin.test_heat_shells_physics import vm_conductance_wall

R = hd.PARTICLE_RADIUS
M = p.sphere_mass()
FLOOR_TYPE = p.ATOM_TYPES["floor"]
N_SHELLS = p.SHELLS


@pytest.mark.parametrize("cells", [12, 48])
def test_sphere_at_rest_on_the_floor_against_axisymmetric_conduction(tmp_path, cells):
    """The floor's H_c enters the cell under the contact (the lower polar
    cap), its gas layer H_g the cells by its footprint; the reference spreads
    the same footprint.  Compared over 600 s:
    the contact cell, the top cell and the mean of the surface shell, each as
    the volume mean over the same region of the fine reference
    (cases/validation/orientation.py, which also tabulates more resolutions)."""
    # the reference's conductance is the fix's (eqs. 3-11, the tests' own model)
    assert orientation.contact_conductance() == pytest.approx(
        vm_conductance_wall(M * p.GRAVITY, p.POM, p.ALUMINIUM, p.AIR_THERMAL_CONDUCTIVITY), rel=1e-12)
    row = orientation.compare(N_SHELLS, cells, 600.0, tmp_path)
    err = {k: row[f"{k}_error_K"] for k in ("contact", "top", "mean")}
    print(f"cells {cells}: largest difference over 600 s [K]: " +
          ", ".join(f"{k} {v:.3f}" for k, v in err.items()))
    assert row["contact_model_end_K"] - row["top_model_end_K"] > 10.0   # POM: hot below, cold on top
    assert row["contact_model_end_K"] < p.FLOOR_TEMPERATURE
    # measured (python -m cases.validation.orientation convergence, with the bed's loss
    # share): 12 cells 11.9 / 1.99 / 2.98 K, 48 cells 7.81 / 0.61 / 0.95 K, 192 cells
    # 2.39 / 0.17 / 0.28 K against the reference with the same gas-layer footprint (issue
    # #28: the footprint no longer shrinks with the cells; the coarse cells' error is their
    # resolution of the hot spot near the contact, where most of H_g enters).
    bound = {12: {"contact": 14.0, "top": 2.6, "mean": 3.6},
             48: {"contact": 9.5, "top": 0.9, "mean": 1.4}}[cells]
    for k, v in err.items():
        assert v < bound[k], k


def test_mesh_and_primitive_floors_heat_the_same_cell(tmp_path):
    """The contact vector of a mesh and of a primitive wall point the same way:
    the lower cap cell is the hot one with either floor."""
    hd.write_rectangle_stl(tmp_path / "floor.stl", -0.05, 0.05, -0.05, 0.05)
    deck = orientation.resting_sphere_deck(N_SHELLS, 12, 60.0).replace(
        f"primitive type {FLOOR_TYPE} zplane 0.0", "mesh n_meshes 1 meshes floor").replace(
        f" wall_temperature floor {p.FLOOR_TEMPERATURE}", "")
    deck = deck.replace("fix floor all wall/gran",
                        hd.mesh_wall("floor", "floor.stl", FLOOR_TYPE, p.FLOOR_TEMPERATURE) +
                        "fix walls all wall/gran")
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    last = read_dump(tmp_path / "cells.dump")[-1]
    T = np.array([last[f"f_heat_cells[{(N_SHELLS - 1) * 12 + c + 1}]"][0] for c in range(12)])
    assert int(np.argmax(T)) == 11 and T[11] - T[0] > 10.0


# ------------------------------------------ moving beds: ledger, ranks, restart
from tests.liggghts_plugin.test_heat_shells_ledger import bed_deck  # noqa: E402

BED_CELLS = 24
ORIENTATION = " ".join(f"f_heat_orientation[{k}]" for k in range(1, 5))
SURFACE_CELLS = " ".join(f"f_heat_cells[{(N_SHELLS - 1) * BED_CELLS + c + 1}]"
                         for c in range(BED_CELLS))


def with_cells(deck: str) -> str:
    """A bed deck of the ledger tests with cells, its dump with the
    orientation and the surface cells."""
    deck = deck.replace("fix heat all heat/shells ", f"fix heat all heat/shells cells {BED_CELLS} ")
    lines = []
    for line in deck.splitlines():
        if line.startswith("dump d all custom") and "shells.dump id x y z" in line:
            line = line.replace("shells.dump id x y z", f"shells.dump id x y z {ORIENTATION} {SURFACE_CELLS}")
        if line.startswith("dump_modify d format"):
            line = f"dump_modify d format {hd.precise_format(3 + 4 + BED_CELLS + N_SHELLS)}"
        if "set_shells" in line or "f_heat_shells" in line and line.startswith("set "):
            continue
        lines.append(line)
    assert f"cells {BED_CELLS}" in "\n".join(lines)
    return "\n".join(lines) + "\n"


def test_ledger_closes_with_cells_on_a_tumbling_bed(tmp_path):
    run = run_deck(with_cells(bed_deck(tmp_path, 20000, walls_kind="primitive")), tmp_path)
    assert run.returncode == 0, run.output
    row = run.thermo_rows()[-1]
    walls, ledger = row[3:10], row[10:17]
    e_solid, e_gas, e_loss, e_pp, e_stored, closure, gross = ledger
    assert walls[0] > 0.5 and e_loss > 0 and gross > 0
    assert e_solid + e_gas == pytest.approx(sum(walls), rel=1e-12)
    budget = abs(sum(walls)) + abs(e_loss) + gross
    assert abs(closure) < 1e-9 * (abs(e_stored) + budget)
    last = read_dump(tmp_path / "shells.dump")[-1]
    q = np.column_stack([last[f"f_heat_orientation[{k}]"] for k in range(1, 5)])
    assert np.abs(np.linalg.norm(q, axis=1) - 1).max() < 1e-12
    assert np.abs(q[:, 0]).min() < 0.999                  # the spheres turned
    cells = np.column_stack([last[f"f_heat_cells[{(N_SHELLS - 1) * BED_CELLS + c + 1}]"]
                             for c in range(BED_CELLS)])
    assert np.ptp(cells, axis=1).max() > 0.5              # hot spots on the surfaces


def _matched(a, b):
    ia = np.lexsort((np.round(a["z"], 5), np.round(a["y"], 5), np.round(a["x"], 5)))
    ib = np.lexsort((np.round(b["z"], 5), np.round(b["y"], 5), np.round(b["x"], 5)))
    return ({k: v[ia] for k, v in a.columns.items()}, {k: v[ib] for k, v in b.columns.items()})


@pytest.mark.mpi
def test_cells_and_orientations_agree_on_one_and_two_ranks(tmp_path):
    results = {}
    for np_ in (1, 2):
        wd = tmp_path / f"np{np_}"
        wd.mkdir()
        run = run_deck(with_cells(bed_deck(wd, 400)), wd, nprocs=np_)
        assert run.returncode == 0, run.output
        results[np_] = read_dump(wd / "shells.dump")[-1]
    a, b = _matched(results[1], results[2])
    assert np.max(np.abs(a["x"] - b["x"])) < 1e-9
    assert np.any(a["x"] < 0) and np.any(a["x"] > 0)
    for col in [c for c in a if c.startswith(("f_heat_cells", "f_heat_shells", "f_heat_orientation"))]:
        assert np.max(np.abs(a[col] - b[col])) < 1e-6, col
    assert np.abs(a["f_heat_orientation[1]"]).min() < 0.9999


def test_cells_and_orientations_continue_across_a_restart(tmp_path):
    # 1500 steps: the restart falls between two conduction steps (every 1000
    # steps by default on this deck, 30 ms), so the conduction's phase must travel
    n = 1500
    full, first, second = (tmp_path / d for d in ("full", "first", "second"))
    for d in (full, first, second):
        d.mkdir()
    assert run_deck(with_cells(bed_deck(full, 2 * n)), full).returncode == 0
    assert run_deck(with_cells(bed_deck(first, n, write_restart="bed.restart")), first).returncode == 0
    for f in first.glob("*.stl"):
        (second / f.name).write_text(f.read_text())
    run = run_deck(with_cells(bed_deck(second, n, read_restart=str(first / "bed.restart"))), second)
    assert run.returncode == 0, run.output
    a = read_dump(full / "shells.dump")[-1].sorted_by_id()
    b = read_dump(second / "shells.dump")[-1].sorted_by_id()
    assert a.timestep == b.timestep == 2 * n
    for col in [c for c in a.columns if c.startswith(("f_heat_cells", "f_heat_orientation"))]:
        assert np.max(np.abs(a[col] - b[col])) < 1e-6, col


def test_one_full_turn_returns_the_orientation(tmp_path):
    """A sphere turned at omega = v / R = 10 rad/s about y (as rolling at
    0.1 m/s would turn it; fix move rotate about its own centre sets omega)
    for 2 pi / omega: back to its orientation (up to the quaternion's sign);
    after half the time turned by pi."""
    turn_steps = 62832
    dt = 2 * math.pi / 10.0 / turn_steps
    deck = hd.header(dt=dt) + f"""
create_atoms 1 single 0 0 0.02 units box
set atom 1 diameter {2 * R} density {p.POM.density}
fix spin all move rotate 0 0 0.02 0 1 0 {2 * math.pi / 10.0!r}
fix heat all heat/shells initial_temperature {p.PARTICLE_INITIAL_TEMPERATURE} gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY} every 4 cells 12 particle_particle off
dump d all custom {turn_steps // 2} turn.dump id omegay {ORIENTATION}
dump_modify d format {hd.precise_format(5)}
run {turn_steps}
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    frames = read_dump(tmp_path / "turn.dump")
    q = [np.array([f[f"f_heat_orientation[{k}]"][0] for k in range(1, 5)]) for f in frames]
    assert frames[1]["omegay"][0] == pytest.approx(10.0)
    assert q[0] == pytest.approx([1, 0, 0, 0])
    assert q[1] == pytest.approx([0, 0, 1, 0], abs=1e-9)      # half a turn about y
    assert abs(q[2] @ q[0]) == pytest.approx(1.0, abs=1e-9)   # a full turn


def test_fast_uniform_turn_symmetrises_and_approaches_the_radial_model(tmp_path):
    """A sphere on the hot floor turned about the horizontal y axis through
    its centre at 2 revolutions per second (fix move rotate): the contact
    sweeps a great circle of its surface, so the field becomes symmetric
    about the axis, and the heat, no longer held in one cap, comes closer to
    what the radial model (the whole surface at one temperature) takes in;
    a fixed axis spreads it over a band only, not over the whole surface."""
    from postprocess.sphere_cells import SphereCells, centroids
    cells, seconds, dt = 48, 120.0, 0.001
    surface_cols = [f"f_heat_cells[{(N_SHELLS - 1) * cells + c + 1}]" for c in range(cells)]
    results = {}
    for name, keyword, spin in (("turning", f" cells {cells}", True),
                                ("resting", f" cells {cells}", False),
                                ("radial", "", True)):
        wd = tmp_path / name
        wd.mkdir()
        deck = orientation.resting_sphere_deck(N_SHELLS, cells, seconds, every=5)
        z0 = deck.split("create_atoms 1 single 0.013 -0.021 ")[1].split()[0]
        dump = deck[deck.index("dump d all custom"):deck.index("run ")]
        columns = hd.shell_columns("heat", N_SHELLS) + (" " + " ".join(surface_cols) if keyword else "")
        n_cols = N_SHELLS + (cells if keyword else 0)
        deck = deck.replace(dump, f"dump d all custom {int(round(seconds / dt))} cells.dump id {columns}\n"
                                  f"dump_modify d format {hd.precise_format(n_cols)}\n")
        deck = deck.replace(f" cells {cells}", keyword).replace("timestep 0.01", f"timestep {dt}")
        deck = deck.replace(f"run {int(round(seconds / 0.01))}",
                            (f"fix spin all move rotate 0.013 -0.021 {z0} 0 1 0 0.5\n" if spin else "")
                            + f"run {int(round(seconds / dt))}")
        run = run_deck(deck, wd)
        assert run.returncode == 0, run.output
        results[name] = read_dump(wd / "cells.dump")[-1]
    mean = {k: v[f"f_heat_shells[{N_SHELLS}]"][0] for k, v in results.items()}
    print("surface-shell mean after 120 s [K]:", {k: round(v, 3) for k, v in mean.items()})
    assert mean["resting"] < mean["turning"] < mean["radial"]
    assert mean["radial"] - mean["turning"] < 0.6 * (mean["radial"] - mean["resting"])
    surface = np.array([results["turning"][c][0] for c in surface_cols])
    # symmetric about the axis: the temperature falls with the distance from the swept
    # great circle (|y| of the cell), whatever the azimuth about y
    y = np.abs(centroids(SphereCells.of(cells))[:, 1])
    def rank(v):
        return np.argsort(np.argsort(v))
    assert np.corrcoef(rank(y), rank(surface))[0, 1] < -0.9
    assert surface[y < 0.1].mean() - surface[y > 0.8].mean() > 10.0
    on_circle = surface[y < 0.1]
    assert np.ptp(on_circle) < 0.15 * (on_circle.mean() - surface[y > 0.8].mean())
