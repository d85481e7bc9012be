"""Pair conduction, energy ledger, MPI and restart of fix heat/shells."""
from __future__ import annotations

import numpy as np
import pytest

from cases import parameters as p
from postprocess.dumps import read_dump
from tests.conftest import run_deck
from tests.liggghts_plugin import heat_decks as hd

R = hd.PARTICLE_RADIUS
N_SHELLS = p.SHELLS
HEAT = (f"initial_temperature {p.PARTICLE_INITIAL_TEMPERATURE} "
        f"gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY}")


def shell_capacities(n=N_SHELLS):
    k = np.arange(n)
    frac = ((k + 1) ** 3 - k ** 3) / n ** 3
    return p.sphere_mass() * p.POM.heat_capacity * frac


def set_shells(region_or_atom: str, temperature: float, n=N_SHELLS) -> str:
    values = " ".join([f"{temperature}"] * n)
    return f"set {region_or_atom} property/atom heat_shells {values}\n"


def test_two_touching_spheres(tmp_path):
    """Pair conductance H = H_c + H_g by hand; energy conserved to round-off."""
    k_n = p.pair_spring_dashpot(1, 1).k_n
    F_n = 0.05835
    overlap = F_n / k_n
    T_hot = 340.0
    deck = hd.header(dt=0.01) + f"""
create_atoms 1 single 0 0 0.02 units box
create_atoms 1 single {2 * R - overlap:.15g} 0 0.02 units box
set group all diameter {2 * R} density {p.POM.density}
fix heat all heat/shells {HEAT} every 10
run 0
{set_shells('atom 2', T_hot)}
dump d all custom 10 pair.dump id f_heat_flows[1] f_heat_flows[2] f_heat_flows[5] {hd.shell_columns('heat', N_SHELLS)}
dump_modify d format {hd.precise_format(3 + N_SHELLS)}
thermo_style custom step f_heat[4] f_heat[5] f_heat[6] f_heat[7]
thermo_modify format float %.15g
thermo 60000
run 60000
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    frames = [f.sorted_by_id() for f in read_dump(tmp_path / "pair.dump")]
    first = frames[1]                       # first thermal update, old temps
    # Equal spheres, F_n = 0.05835 N: H_c = 3.52850e-5, H_g = 7.62444e-3 W/K
    # (hand computation in tests/liggghts_plugin/test_heat_kernels.cpp).
    dT = T_hot - p.PARTICLE_INITIAL_TEMPERATURE
    assert first["f_heat_flows[1]"][0] == pytest.approx(3.52850e-5 * dT, rel=1e-4)
    assert first["f_heat_flows[2]"][0] == pytest.approx(7.62444e-3 * dT, rel=1e-4)
    assert first["f_heat_flows[1]"][1] == pytest.approx(-3.52850e-5 * dT, rel=1e-4)
    assert list(first["f_heat_flows[5]"]) == [1, 1]       # one contact each

    C = shell_capacities()

    def energy(frame):
        cols = np.array([frame[f"f_heat_shells[{k}]"] for k in range(1, N_SHELLS + 1)])
        return float(np.sum(C[:, None] * cols))
    E0, E1 = energy(frames[0]), energy(frames[-1])
    last = frames[-1]
    assert abs(last["f_heat_shells[10]"][1] - last["f_heat_shells[10]"][0]) < 0.6 * dT
    assert abs(E1 - E0) < 1e-10 * E0
    pp_net, stored, closure, gross = run.thermo_rows()[-1][1:5]
    assert abs(stored) < 1e-9 * E0 and abs(pp_net) < 1e-9 * E0
    assert abs(closure) < 1e-9 * E0
    assert gross > 100.0                     # J actually exchanged


def tumbling_atoms(seed: int) -> str:
    """Thirty spheres on a cubic lattice with seeded random velocities."""
    return f"""
lattice sc 0.0205
region fill block -0.05 0.05 -0.03 0.03 0.011 0.055 units box
create_atoms 1 region fill
set group all diameter {2 * R} density {p.POM.density}
variable vxr atom 0.2*sin({seed}*x+700*y+300*z)
variable vyr atom 0.2*cos(500*x+{seed}*y+900*z)
velocity all set v_vxr v_vyr -0.05
"""


def hot_half() -> str:
    """After setup: the shells of the particles at x > 0 at 330 K."""
    return f"""run 0
region hot block 0 0.06 -0.04 0.04 0 0.1 units box
{set_shells('region hot', 330.0)}
"""


def bed_deck(tmp_path, nsteps: int, extra_fix: str = "", read_restart: str | None = None,
             write_restart: str | None = None, procs: str = "", seed: int = 1000,
             heat_loss: float = 0.5, walls_kind: str = "mesh") -> str:
    """Thirty spheres tumbling on a heated floor between four cold walls:
    meshes, or (walls_kind "primitive") LIGGGHTS' analytic planes, the walls
    at x = -/+0.06 in two zones by height (below/above 20 mm)."""
    if walls_kind == "primitive":
        return primitive_bed_deck(tmp_path, nsteps, read_restart, write_restart, seed, heat_loss)
    hd.write_rectangle_stl(tmp_path / "floor.stl", -0.06, 0.06, -0.04, 0.04, nx=6)
    walls = []
    # four vertical walls, each its own mesh at its own temperature
    for name, verts in {
        "wx0": [(-0.06, -0.04), (-0.06, 0.04)], "wx1": [(0.06, 0.04), (0.06, -0.04)],
        "wy0": [(0.06, -0.04), (-0.06, -0.04)], "wy1": [(-0.06, 0.04), (0.06, 0.04)],
    }.items():
        (a, b) = verts
        hd.write_quads_stl(tmp_path / f"{name}.stl",
                           [[(a[0], a[1], 0.0), (b[0], b[1], 0.0), (b[0], b[1], 0.06),
                             (a[0], a[1], 0.06)]])
        walls.append(name)
    if read_restart:
        start = hd.restart_header(read_restart, dt=3e-5)
    else:
        start = hd.header(box="-0.07 0.07 -0.05 0.05 -0.01 0.08", dt=3e-5, extra=procs)
    deck = start
    deck += hd.mesh_wall("floor", "floor.stl", p.ATOM_TYPES["floor"], p.FLOOR_TEMPERATURE)
    for k, w in enumerate(walls):
        deck += hd.mesh_wall(w, f"{w}.stl", p.ATOM_TYPES["outer_wall"],
                             p.WALL_ZONE_TEMPERATURES[k])
    deck += hd.wall_gran(["floor"] + walls)
    if not read_restart:
        deck += tumbling_atoms(seed)
    deck += f"""
fix grav all gravity 9.81 vector 0 0 -1
fix nve all nve/sphere
fix heat all heat/shells {HEAT} every 10 heat_loss {heat_loss} {p.AMBIENT_TEMPERATURE}
{extra_fix}
"""
    if not read_restart:
        deck += hot_half()
    deck += """
variable vx atom vx
compute vmax all reduce max v_vx
"""
    return deck + run_and_dump("f_heat f_heat[1] f_heat[2] f_heat[6] f_heat[7] f_heat[8] f_heat[9] "
                               "f_heat[10] f_heat[11] f_heat[12] c_vmax", nsteps, write_restart)


PLANES = {  # fix ID: (LIGGGHTS primitive, zone table or one temperature)
    "floor": ("zplane 0.0", f"wall_temperature floor {p.FLOOR_TEMPERATURE}"),
    "wx0": ("xplane -0.06", f"wall_zones wx0 2 {p.WALL_ZONE_TEMPERATURES[0]} 0.02 "
                            f"{p.WALL_ZONE_TEMPERATURES[1]}"),
    "wx1": ("xplane 0.06", f"wall_zones wx1 2 {p.WALL_ZONE_TEMPERATURES[2]} 0.02 "
                           f"{p.WALL_ZONE_TEMPERATURES[3]}"),
    "wy0": ("yplane -0.04", f"wall_temperature wy0 {p.WALL_ZONE_TEMPERATURES[1]}"),
    "wy1": ("yplane 0.04", ""),                       # adiabatic
}


def primitive_bed_deck(tmp_path, nsteps, read_restart, write_restart, seed, heat_loss) -> str:
    start = hd.restart_header(read_restart, dt=3e-5) if read_restart else \
        hd.header(box="-0.07 0.07 -0.05 0.05 -0.01 0.08", dt=3e-5)
    deck = start + "".join(
        f"fix {w} all wall/gran model hooke/stiffness tangential history rolling_friction cdt "
        f"primitive type {p.ATOM_TYPES['floor' if w == 'floor' else 'outer_wall']} {prim} "
        f"absolute_damping on\n" for w, (prim, _) in PLANES.items())
    if not read_restart:
        deck += tumbling_atoms(seed)
    tables = " ".join(t for _, t in PLANES.values())
    nwall = 7                                   # floor, wx0 (2 zones), wx1 (2), wy0, wy1
    deck += f"""
fix grav all gravity 9.81 vector 0 0 -1
fix nve all nve/sphere
fix heat all heat/shells {HEAT} every 10 heat_loss {heat_loss} {p.AMBIENT_TEMPERATURE} {tables}
"""
    if not read_restart:
        deck += hot_half()
    ledger = " ".join(f"f_heat[{k}]" for k in range(nwall + 1, nwall + 8))
    walls = " ".join(f"f_heat[{k}]" for k in range(1, nwall + 1))
    return deck + run_and_dump(f"f_heat {walls} {ledger}", nsteps, write_restart)


def run_and_dump(thermo: str, nsteps: int, write_restart: str | None) -> str:
    """Thermo columns (after step atoms), the shells dumped at the end, the run."""
    deck = f"""
thermo_style custom step atoms {thermo}
thermo_modify format float %.15g
thermo {nsteps}
dump d all custom {nsteps} shells.dump id x y z {hd.shell_columns('heat', N_SHELLS)}
dump_modify d format {hd.precise_format(3 + N_SHELLS)}
run {nsteps}
"""
    if write_restart:
        deck += f"write_restart {write_restart}\n"
    return deck


def test_ledger_closes_with_primitive_walls(tmp_path):
    """Every primitive wall and zone its own entry; the ledger closes to round-off."""
    run = run_deck(bed_deck(tmp_path, 20000, walls_kind="primitive"), tmp_path)
    assert run.returncode == 0, run.output
    row = run.thermo_rows()[-1]
    walls, ledger = row[3:10], row[10:17]
    e_solid, e_gas, e_loss, e_pp, e_stored, closure, gross = ledger
    assert row[1] == 30
    assert walls[0] > 0.5                          # the floor heats
    assert walls[6] == 0.0                         # wy1 is adiabatic
    assert sum(w != 0.0 for w in walls[1:6]) >= 3  # spheres reached zones and walls
    assert e_solid + e_gas == pytest.approx(sum(walls), rel=1e-12)
    budget = abs(sum(walls)) + abs(e_loss) + gross
    assert abs(closure) < 1e-9 * (abs(e_stored) + budget)


def test_ledger_closes_with_moving_contacts(tmp_path):
    run = run_deck(bed_deck(tmp_path, 20000), tmp_path)
    assert run.returncode == 0, run.output
    row = run.thermo_rows()[-1]
    # columns: step atoms Tmean E_floor E_wx0 (x4: E_wx0..wy1 = f_heat[2..5])
    e_floor = row[3]
    e_solid, e_gas, e_loss, e_pp, e_stored, closure, gross = row[5:12]
    assert row[1] == 30
    assert e_floor > 0.5                          # heat came from the floor
    assert e_loss > 0
    budget = abs(e_floor) + abs(e_loss) + gross
    assert abs(closure) < 1e-3 * budget
    assert abs(closure) < 1e-9 * (abs(e_stored) + budget)   # round-off in fact
    assert gross > 0                              # pairs exchanged heat
    assert [r for r in run.thermo_rows() if len(r) == 13][0][12] > 0.05  # moving


@pytest.mark.mpi
@pytest.mark.parametrize("walls_kind", ["mesh", "primitive"])
def test_one_and_two_ranks_agree(tmp_path, walls_kind):
    """Same temperatures to 1e-6 K with 1 and 2 ranks (split at x = 0)."""
    results = {}
    for np_ in (1, 2):
        wd = tmp_path / f"np{np_}"
        wd.mkdir()
        deck = bed_deck(wd, 400, walls_kind=walls_kind)   # 2 ranks split the long x axis: 2 by 1 by 1
        run = run_deck(deck, wd, nprocs=np_)
        assert run.returncode == 0, run.output
        results[np_] = read_dump(wd / "shells.dump")[-1]
    # create_atoms numbers atoms per rank: match particles by position
    a, b = results[1], results[2]
    ia = np.lexsort((np.round(a["z"], 5), np.round(a["y"], 5), np.round(a["x"], 5)))
    ib = np.lexsort((np.round(b["z"], 5), np.round(b["y"], 5), np.round(b["x"], 5)))
    assert np.max(np.abs(a["x"][ia] - b["x"][ib])) < 1e-9
    a = type(a)(a.timestep, a.box, {k: v[ia] for k, v in a.columns.items()})
    b = type(b)(b.timestep, b.box, {k: v[ib] for k, v in b.columns.items()})
    assert np.any(a["x"] < 0) and np.any(a["x"] > 0)
    for k in range(1, N_SHELLS + 1):
        col = f"f_heat_shells[{k}]"
        assert np.max(np.abs(a[col] - b[col])) < 1e-6
    assert np.ptp(a["f_heat_shells[10]"]) > 1.0   # not trivially uniform


@pytest.mark.parametrize("walls_kind", ["mesh", "primitive"])
def test_restart_continues_shell_state(tmp_path, walls_kind):
    """N + N steps across write_restart/read_restart equal 2N steps."""
    n = 1000
    full = tmp_path / "full"
    full.mkdir()
    run = run_deck(bed_deck(full, 2 * n, walls_kind=walls_kind), full)
    assert run.returncode == 0, run.output
    first = tmp_path / "first"
    first.mkdir()
    run = run_deck(bed_deck(first, n, write_restart="bed.restart", walls_kind=walls_kind), first)
    assert run.returncode == 0, run.output
    second = tmp_path / "second"
    second.mkdir()
    for f in first.glob("*.stl"):
        (second / f.name).write_text(f.read_text())
    deck = bed_deck(second, n, read_restart=str(first / "bed.restart"), walls_kind=walls_kind)
    run2 = run_deck(deck, second)
    assert run2.returncode == 0, run2.output
    a = read_dump(full / "shells.dump")[-1].sorted_by_id()
    b = read_dump(second / "shells.dump")[-1].sorted_by_id()
    assert a.timestep == b.timestep == 2 * n
    for k in range(1, N_SHELLS + 1):
        col = f"f_heat_shells[{k}]"
        assert np.max(np.abs(a[col] - b[col])) < 1e-6
