"""fix heat/shells near_contact: the gas lens between surfaces that do not
touch, in the real LIGGGHTS.  The lens is written anew here (flux tubes of a
sphere of radius r_eff facing a plane, its minimum gap from scipy's root
finder); every measured conductance is a dumped flow over the temperature
difference that drove it."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from cases import parameters as p
from postprocess import layout
from postprocess.dumps import read_dump
from tests.conftest import run_deck
from tests.liggghts_plugin import heat_decks as hd

R = hd.PARTICLE_RADIUS
FLOOR = p.ATOM_TYPES["floor"]
T0 = p.PARTICLE_INITIAL_TEMPERATURE
T_FLOOR = p.FLOOR_TEMPERATURE
LAMBDA = p.AIR_THERMAL_CONDUCTIVITY
CUT = 0.4                                     # near_contact: cutoff gap over the smaller radius
MODEL = "model hooke/stiffness tangential history rolling_friction cdt"
SURFACE = f"f_heat_shells[{p.SHELLS}]"


def profile(sigma: float) -> float:
    """int_0^1 (1 - x) / (sigma + x) dx."""
    return (1 + sigma) * math.log((1 + sigma) / sigma) - 1


def lens(r_eff: float, gap: float, cutoff: float) -> float:
    """The near contact's conductance [W/K]: tubes 1/(h + s + l) - 1/(h + s_c + l),
    l such that the lens at s = 0 is eqs. 9-11 at a_c = 0, 2 pi lambda r / (1 - pi/4)."""
    if gap >= cutoff:
        return 0.0
    c = cutoff / r_eff
    e = brentq(lambda e: profile(e) - profile(e + c) - 1 / (1 - math.pi / 4), 1e-15, 10.0,
               xtol=1e-17, rtol=1e-15)
    return 2 * math.pi * LAMBDA * r_eff * (profile(gap / r_eff + e) - profile(c + e))


def floor_plane(keywords: str = "") -> str:
    return (f"fix floor all wall/gran {MODEL} primitive type {FLOOR} zplane 0.0 "
            f"absolute_damping on\n"), f"wall_temperature floor {T_FLOOR} {keywords}"


def flows(frame, column: str, nwall: int = 1) -> np.ndarray:
    return frame[f"f_heat_flows[{layout.flow_index(column, nwall)}]"]


DUMP = ("dump d all custom {every} heat.dump id x y z " + SURFACE
        + " f_heat_flows[1] f_heat_flows[2] f_heat_flows[3] f_heat_flows[4]\n"
        'dump_modify d format "%d' + " %.17g" * 8 + '" sort id\n')


def ledger_prints(nwall: int = 1) -> str:
    names = ["E_walls_gas_J", "E_walls_near_J", "E_particles_gross_J", "E_particles_near_gross_J"]
    idx = [layout.ledger_index(n, nwall) for n in names]
    stats = layout.vector_indices("CONTACT_STAT", nwall)
    lines = "".join(f"variable v{n} equal f_heat[{k}]\n" for n, k in enumerate(idx + stats))
    vals = " ".join(f"${{v{n}}}" for n in range(len(idx + stats)))
    return lines + f'print "LEDGER {vals}"\n'


def read_ledger(output: str, which: int = -1) -> dict[str, float]:
    """The values of ledger_prints' line `which` (the last by default)."""
    line = [ln for ln in output.splitlines() if ln.startswith("LEDGER ")][which]
    names = ["walls_gas", "walls_near", "pp_gross", "pp_near_gross",
             *(e.column for e in layout._DEF["CONTACT_STAT"])]
    return dict(zip(names, map(float, line.split()[1:])))


def test_lens_across_gaps_to_the_floor_and_between_spheres(tmp_path):
    """Sphere 1 a gap s1 above the heated floor, sphere 2 a gap s2 above it:
    the floor's flow into 1 and the pair's into 2 are the lens (1e-9), nothing
    crosses from the floor to 2 (beyond the cutoff), the ledger books them as
    near, and the statistics count one near contact of each kind."""
    s1, s2, every = 0.05 * R, 0.1 * R, 10
    wall, keys = floor_plane()
    deck = hd.header(dt=1e-3, box="-0.05 0.05 -0.05 0.05 -0.01 0.1") + wall + f"""
create_atoms 1 single 0.0 0.0 {R + s1:.15g} units box
create_atoms 1 single 0.0 0.0 {3 * R + s1 + s2:.15g} units box
set group all diameter {2 * R} density {p.POM.density}
fix heat all heat/shells initial_temperature {T0} gas_conductivity {LAMBDA} every {every} {keys} near_contact {CUT}
{DUMP.format(every=every)}
run {8 * every}
{ledger_prints()}
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    frames = read_dump(tmp_path / "heat.dump")
    H_floor = lens(2 * R, s1, CUT * R)
    H_pair = lens(R, s2, CUT * R)
    assert H_floor > 0 and H_pair > 0
    heated = 0
    for prev, fr in zip(frames[:-1], frames[1:]):
        T1, T2 = fr[SURFACE]
        q_pp = flows(fr, "q_particles_gas_W")
        q_wall_gas = fr["f_heat_flows[2]"]          # the floor's H_g column
        assert q_wall_gas[0] == pytest.approx(H_floor * (T_FLOOR - T1), rel=1e-9)
        assert q_wall_gas[1] == 0.0
        assert fr["f_heat_flows[1]"][0] == 0.0     # no solid contact
        dT = prev[SURFACE][0] - prev[SURFACE][1]   # the pair flow is explicit: old temperatures
        if dT > 1e-6:
            heated += 1
            assert q_pp[1] == pytest.approx(H_pair * dT, rel=1e-9)
            assert q_pp[0] == pytest.approx(-q_pp[1], rel=1e-12)
    assert heated >= 5
    L = read_ledger(run.output)
    assert L["walls_near"] == pytest.approx(L["walls_gas"], rel=1e-12)
    assert L["walls_gas"] > 0
    assert L["pp_near_gross"] == pytest.approx(L["pp_gross"], rel=1e-12)
    assert L["near_wall_contacts"] == 1 and L["near_pairs"] == 1
    assert L["wall_contacts"] == 0 and L["pair_contacts"] == 0


def drift_deck(v: float, z1: float, z2: float, steps: int, every: int, near: str,
               box: str = "-0.05 0.05 -0.05 0.05 -0.01 0.12") -> str:
    """Sphere 1 held a small gap above the heated floor, sphere 2 above it:
    both at rest for 60 s (sphere 1 heats), then sphere 2 moving up at v [m/s]
    (no gravity: it drifts at constant speed) for `steps` of 1e-4 s."""
    wall, keys = floor_plane()
    return hd.header(dt=0.01, box=box) + wall + f"""
create_atoms 1 single 0.0 0.0 {z1:.15g} units box
create_atoms 1 single 0.0 0.0 {z2:.15g} units box
set group all diameter {2 * R} density {p.POM.density}
group mover id 2
fix heat all heat/shells initial_temperature {T0} gas_conductivity {LAMBDA} every {every} {keys} {near}
run 6000
{ledger_prints()}
timestep 1e-4
velocity mover set 0.0 0.0 {v} units box
fix move mover nve/sphere
{DUMP.format(every=every)}
run {steps}
{ledger_prints()}
"""


def test_a_pair_drifting_through_the_cutoff_exchanges_no_heat_by_the_switch(tmp_path):
    """Sphere 2 leaves sphere 1 at constant speed and crosses the cutoff: at
    every update the pair's flow is the lens at that gap (1e-9 of the flow at
    the start), it falls continuously to 0 at the cutoff (linearly: no step),
    and the ledger's near exchange is the sum of those flows."""
    s_start, v, every = 0.25 * R, 0.01, 10          # 0.15 R to the cutoff in 0.3 s
    z1 = R + 0.02 * R
    steps = 6000
    run = run_deck(drift_deck(v, z1, z1 + 2 * R + s_start, steps, every, f"near_contact {CUT}"),
                   tmp_path)
    assert run.returncode == 0, run.output
    frames = read_dump(tmp_path / "heat.dump")
    H0 = lens(R, s_start, CUT * R)
    crossed, last_before, gross = None, None, 0.0
    for prev, fr in zip(frames[:-1], frames[1:]):
        dT = prev[SURFACE][0] - prev[SURFACE][1]        # explicit: the last update's temperatures
        q = flows(fr, "q_particles_gas_W")[1]
        # and this step's positions
        gap_now = (fr["z"][1] - fr["z"][0]) - 2 * R
        expected = lens(R, gap_now, CUT * R) * dT
        assert q == pytest.approx(expected, abs=1e-9 * H0 * abs(dT) + 1e-18), gap_now / R
        gross += abs(q) * every * 1e-4
        if gap_now < CUT * R:
            last_before = (gap_now, q, dT)
        elif crossed is None:
            crossed = (gap_now, q)
    assert crossed is not None and last_before is not None
    assert crossed[1] == 0.0
    # the last flow before the switch is on the lens's linear tail, H ~ (s_c - s):
    # it vanishes with the step in gap per update (here 1e-3 R), no jump
    s_last, q_last, dT_last = last_before
    s_c = CUT * R
    slope = lens(R, s_c * (1 - 1e-6), s_c) / (1e-6 * s_c)
    assert q_last / dT_last == pytest.approx(slope * (s_c - s_last), rel=1e-2)
    assert 0 < s_c - s_last <= v * every * 1e-4 * (1 + 1e-9)
    L = read_ledger(run.output)
    before = read_ledger(run.output, 0)
    assert L["pp_near_gross"] - before["pp_near_gross"] == pytest.approx(gross, rel=1e-9)
    assert L["pp_gross"] - before["pp_gross"] == pytest.approx(gross, rel=1e-9)


def test_continuous_through_the_touch(tmp_path):
    """A sphere settling slowly onto the floor: the floor's gas conductance at
    each update just before the touch (near) and just after (touching, a_c of
    eq. 5) differ by under 1 %: no step as the gap closes.  Without
    near_contact it jumps from 0 to eqs. 9-11."""
    v, every, z0 = -2e-3, 10, R + 2e-5
    wall, keys = floor_plane()
    deck = hd.header(dt=1e-5, box="-0.05 0.05 -0.05 0.05 -0.01 0.05") + wall + f"""
create_atoms 1 single 0.0 0.0 {z0:.15g} units box
set group all diameter {2 * R} density {p.POM.density}
velocity all set 0.0 0.0 {v} units box
fix move all nve/sphere
fix heat all heat/shells initial_temperature {T0} gas_conductivity {LAMBDA} every {every} {keys} near_contact {CUT}
{DUMP.format(every=every)}
run 2000
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    frames = read_dump(tmp_path / "heat.dump")[1:]
    H = np.array([f["f_heat_flows[2]"][0] / (T_FLOOR - f[SURFACE][0]) for f in frames])
    gap = np.array([f["z"][0] - R for f in frames])
    touch = np.flatnonzero(gap < 0)
    assert touch.size and touch[0] > 3
    k = touch[0]
    at_contact = 2 * math.pi * LAMBDA * 2 * R / (1 - math.pi / 4)
    assert H[k - 1] == pytest.approx(at_contact, rel=1e-2)
    assert H[k] == pytest.approx(at_contact, rel=1e-2)
    assert np.max(np.abs(np.diff(H[k - 3:k + 3]))) < 1e-2 * at_contact
    # the near side is the lens at each gap
    for j in range(k):
        assert H[j] == pytest.approx(lens(2 * R, gap[j], CUT * R), rel=1e-9)


def test_the_mechanics_are_liggghts_own_with_its_contact_distance_factor(tmp_path):
    """near_contact only raises LIGGGHTS' contact distance factor (as its
    cohesion models do): a small bed falling onto a mesh floor moves exactly
    as with `neigh_modify contact_distance_factor` set so by hand, heat off.
    (Both differ from the factor 1 run as any neighbour setting makes
    LIGGGHTS' trajectories differ: skin 2.0 against 2.1 mm parts them by
    3e-6 m 600 steps in, at the first floor contacts; measured on this deck.)"""
    dumps = {}
    variants = (("by_hand", f"neigh_modify delay 0 contact_distance_factor {1 + CUT}", ""),
                ("near_contact", "", f"near_contact {CUT}"))
    for name, neigh, near in variants:
        wd = tmp_path / name
        wd.mkdir()
        hd.write_rectangle_stl(wd / "floor.stl", -0.05, 0.05, -0.05, 0.05, nx=3)
        deck = hd.header(dt=1e-4, box="-0.05 0.05 -0.05 0.05 -0.01 0.1") + neigh + "\n" + \
            hd.mesh_wall("floor", "floor.stl", FLOOR, T_FLOOR) + hd.wall_gran(["floor"]) + f"""
lattice sc 0.0205
region pile block -0.045 0.045 -0.045 0.045 0.012 0.075 units box
create_atoms 1 region pile
set group all diameter {2 * R} density {p.POM.density}
displace_atoms all random 0.0002 0.0002 0.0 15485863 units box
fix g all gravity 9.81 vector 0 0 -1
fix integr all nve/sphere
fix heat all heat/shells initial_temperature {T0} gas_conductivity {LAMBDA} every 20 {near}
dump d all custom 1000 pos.dump id x y z vx vy vz
dump_modify d format "%d{' %.17g' * 6}" sort id
run 6000
{ledger_prints()}
"""
        run = run_deck(deck, wd)
        assert run.returncode == 0, run.output
        dumps[name] = (read_dump(wd / "pos.dump"), read_ledger(run.output))
    frames, ledger = dumps["near_contact"]
    assert len(frames[0]["id"]) == 75
    assert ledger["near_pairs"] > 10 and ledger["near_wall_contacts"] > 5
    assert dumps["by_hand"][1]["near_pairs"] == 0
    for a, b in zip(dumps["by_hand"][0], frames):
        for col in ("x", "y", "z", "vx", "vy", "vz"):
            np.testing.assert_array_equal(a[col], b[col])


# ------------------------------------------------- recording, ranks, restart

def near_bed(tmp, cells: int = 0) -> str:
    """Four spheres on a wiggling heated mesh floor, a gap of 0.1 R between
    neighbours: the pairs are near, the floor contacts open and close."""
    from tests.liggghts_plugin.test_replay import CAPACITY_FACTOR, DT
    hd.write_rectangle_stl(tmp / "floor.stl", -3 * R, 3 * R, -3 * R, 3 * R, nx=2)
    c = R * 1.05
    atoms = "\n".join(f"create_atoms 1 single {sx * c:.9g} {sy * c:.9g} {R * 1.001:.9g} units box"
                      for sx in (-1, 1) for sy in (-1, 1))
    model = f" cells {cells} cell_every 5" if cells else ""
    return hd.header(dt=DT, capacity_factor=CAPACITY_FACTOR,
                     box="-0.04 0.04 -0.04 0.04 -0.01 0.05") + hd.mesh_wall(
        "floor", "floor.stl", FLOOR, T_FLOOR) + hd.wall_gran(["floor"]) + f"""
{atoms}
set group all diameter {2 * R} density {p.POM.density}
fix Temp all property/atom Temp scalar yes yes no {T0}
fix heatFlux all property/atom heatFlux scalar no no no 0
fix grav all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
fix shake all move/mesh mesh floor wiggle amplitude 0 0 3e-5 period 0.01
fix heat all heat/shells initial_temperature {T0} gas_conductivity {LAMBDA} every 10 near_contact {CUT}{model} record rec 1000 3000
run 0
set atom 1 property/atom heat_shells {' '.join(['340'] * p.SHELLS)}
"""


@pytest.mark.parametrize("nprocs,cells", [(1, 0), (2, 0), (1, 12)])
def test_replay_of_near_contacts_is_the_coupled_run(tmp_path, nprocs, cells):
    """The recording carries the near contacts (minus their gaps): replaying
    the window gives the coupled shells (and cells), ledger and near parts;
    one and two ranks alike."""
    from tests.liggghts_plugin.test_replay import frame, replay
    cols = f"x y z {hd.shell_columns('heat', p.SHELLS)}"
    deck = near_bed(tmp_path, cells) + f"""
dump coupled all custom 500 coupled.*.dump id {cols}
dump_modify coupled format {hd.precise_format(3 + p.SHELLS)}
run 3000
{ledger_prints()}
"""
    run = run_deck(deck, tmp_path, nprocs=nprocs)
    assert run.returncode == 0, run.output
    coupled = read_ledger(run.output)
    assert coupled["near_pairs"] >= 4 and coupled["pp_near_gross"] > 0
    out = tmp_path / "replay"
    (out / "dump").mkdir(parents=True)
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", 3000, "--out", out, "--dump-every", 500, "--ledger-every", 1000)
    assert res.returncode == 0, res.stdout + res.stderr
    for step in (1500, 2000, 3000):
        c, c_shells = frame(tmp_path / f"coupled.{step}.dump", "heat")
        r, r_shells = frame(out / "dump" / f"particles.{step}.txt", "heat")
        assert np.array_equal(c["id"], r["id"])
        assert np.max(np.abs(c_shells - r_shells)) < (1e-6 if cells else 1e-8)
    assert np.max(c_shells[:, -1]) - T0 > 0.5
    names = ["step", "t_min", "T", "E_floor_J", *(e.column for e in layout._DEF["LEDGER"])]
    rows = [ln.split() for ln in (out / "ledger.replay.txt").read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]
    last = dict(zip(names, map(float, rows[-1])))
    # the window's near parts (the replay's ledger starts at the window)
    assert last["E_particles_near_gross_J"] > 0
    assert last["E_walls_near_J"] > 0
    assert abs(last["E_closure_J"]) < 1e-9 * abs(last["E_stored_J"])


@pytest.mark.mpi
@pytest.mark.parametrize("cells", [0, 12])
def test_near_contacts_agree_on_one_and_two_ranks(tmp_path, cells):
    """The coupled near-contact bed on one rank and on two: the same shells,
    cells and near parts of the ledger (a near pair split across the ranks
    is booked once, from both sides alike)."""
    cols = f"x y z {hd.shell_columns('heat', p.SHELLS)}"
    if cells:
        cols += " " + " ".join(f"f_heat_cells[{(p.SHELLS - 1) * cells + c + 1}]"
                               for c in range(cells))
    n_float = 3 + p.SHELLS + cells
    frames, ledgers = {}, {}
    for nprocs in (1, 2):
        wd = tmp_path / f"np{nprocs}"
        wd.mkdir()
        deck = near_bed(wd, cells).replace(" record rec 1000 3000", "") + f"""
run 3000
dump d all custom 1000 end.dump id {cols}
dump_modify d format {hd.precise_format(n_float)} sort id
run 0
{ledger_prints()}
"""
        run = run_deck(deck, wd, nprocs=nprocs)
        assert run.returncode == 0, run.output
        frames[nprocs] = read_dump(wd / "end.dump")[-1]
        ledgers[nprocs] = read_ledger(run.output)
    a, b = frames[1], frames[2]
    assert np.max(np.abs(a["x"] - b["x"])) < 1e-12
    heated = [c for c in a.columns if c.startswith(("f_heat_shells", "f_heat_cells"))]
    assert len(heated) == p.SHELLS + cells
    for col in heated:
        np.testing.assert_allclose(a[col], b[col], rtol=0, atol=1e-9, err_msg=col)
    assert np.max(a[f"f_heat_shells[{p.SHELLS}]"]) - T0 > 0.5       # the floor heats the bed
    one, two = ledgers[1], ledgers[2]
    assert one["near_pairs"] >= 4 and one["pp_near_gross"] > 0 and one["walls_near"] > 0
    for key in ("walls_near", "walls_gas", "pp_near_gross", "pp_gross"):
        assert two[key] == pytest.approx(one[key], rel=1e-9), key
    assert two["near_pairs"] == one["near_pairs"]


@pytest.mark.parametrize("cells", [0, 12])
def test_near_contacts_continue_across_a_restart(tmp_path, cells):
    """2000 steps at once, and 1000, a restart, 1000 more: the same shells,
    and with cells (each near contact's heat over its footprint,
    orientations turning on the wiggling floor) the same surface cells."""
    surface = " ".join(f"f_heat_cells[{(p.SHELLS - 1) * cells + c + 1}]" for c in range(cells))
    cols = f"x y z {hd.shell_columns('heat', p.SHELLS)} {surface}"
    end_dump = f"""
dump d all custom 1000 end.dump id {cols}
dump_modify d format {hd.precise_format(3 + p.SHELLS + cells)} sort id
run 0
"""
    once, split, again = tmp_path / "once", tmp_path / "split", tmp_path / "split" / "again"
    for d in (once, split, again):
        d.mkdir()
    run = run_deck(near_bed(once, cells).replace(" record rec 1000 3000", "")
                   + "run 1000\nrun 1000\n" + end_dump, once)
    assert run.returncode == 0, run.output
    run = run_deck(near_bed(split, cells).replace(" record rec 1000 3000", "")
                   + "run 1000\nwrite_restart bed.restart\n", split)
    assert run.returncode == 0, run.output
    hd.write_rectangle_stl(again / "floor.stl", -3 * R, 3 * R, -3 * R, 3 * R, nx=2)
    from tests.liggghts_plugin.test_replay import CAPACITY_FACTOR, DT
    model = f" cells {cells} cell_every 5" if cells else ""
    second = hd.restart_header(str(split / "bed.restart"), DT,
                               capacity_factor=CAPACITY_FACTOR) + hd.mesh_wall(
        "floor", "floor.stl", FLOOR, T_FLOOR) + hd.wall_gran(["floor"]) + f"""
fix Temp all property/atom Temp scalar yes yes no {T0}
fix heatFlux all property/atom heatFlux scalar no no no 0
fix grav all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
fix shake all move/mesh mesh floor wiggle amplitude 0 0 3e-5 period 0.01
fix heat all heat/shells initial_temperature {T0} gas_conductivity {LAMBDA} every 10 near_contact {CUT}{model}
run 1000
""" + end_dump
    run = run_deck(second, again)
    assert run.returncode == 0, run.output
    a = read_dump(once / "end.dump")[-1]
    b = read_dump(again / "end.dump")[-1]
    assert a.timestep == b.timestep == 2000
    columns = [c for c in a.columns if c.startswith(("f_heat_shells", "f_heat_cells"))]
    assert len(columns) == p.SHELLS + cells
    for col in columns:
        np.testing.assert_allclose(a[col], b[col], rtol=0, atol=1e-9, err_msg=col)
    if cells:
        surface_cells = np.column_stack([a[f"f_heat_cells[{(p.SHELLS - 1) * cells + c + 1}]"]
                                         for c in range(cells)])
        assert np.ptp(surface_cells, axis=1).max() > 0.1      # hot spots that had to travel


def test_a_fast_turn_over_a_near_floor_symmetrises(tmp_path):
    """A sphere held 0.05 R above the hot floor (no contact: all its heat
    crosses the gas lens), turned about the horizontal y axis through its
    centre at 0.5 revolutions per second: the lens's footprint sweeps a
    great circle, so the field becomes symmetric about the axis, and the
    heat comes closer to what the radial model takes in than the held
    sphere's, whose heat stays in the cap facing the floor."""
    from postprocess.sphere_cells import SphereCells, centroids
    cells, seconds, dt, every = 48, 60.0, 1e-3, 5
    gap = 0.05 * R
    surface_cols = [f"f_heat_cells[{(p.SHELLS - 1) * cells + c + 1}]" for c in range(cells)]
    wall, keys = floor_plane()
    steps = int(round(seconds / dt))
    results = {}
    for name, model, spin in (("turning", f" cells {cells}", True),
                              ("held", f" cells {cells}", False),
                              ("radial", "", True)):
        wd = tmp_path / name
        wd.mkdir()
        columns = hd.shell_columns("heat", p.SHELLS) + (" " + " ".join(surface_cols) if model else "")
        n_cols = p.SHELLS + (cells if model else 0)
        turn = f"fix spin all move rotate 0 0 {R + gap!r} 0 1 0 2.0\n" if spin else ""
        deck = hd.header(dt=dt, box="-0.05 0.05 -0.05 0.05 -0.01 0.1") + wall + f"""
create_atoms 1 single 0.0 0.0 {R + gap!r} units box
set group all diameter {2 * R} density {p.POM.density}
fix heat all heat/shells initial_temperature {T0} gas_conductivity {LAMBDA} every {every} {keys} near_contact {CUT}{model}
{turn}dump d all custom {steps} cells.dump id z {columns}
dump_modify d format {hd.precise_format(1 + n_cols)}
run {steps}
{ledger_prints()}
"""
        run = run_deck(deck, wd)
        assert run.returncode == 0, run.output
        L = read_ledger(run.output)
        assert L["walls_near"] == pytest.approx(L["walls_gas"], rel=1e-12) and L["walls_near"] > 0
        assert L["wall_contacts"] == 0 and L["near_wall_contacts"] == 1
        results[name] = read_dump(wd / "cells.dump")[-1]
        assert results[name]["z"][0] == pytest.approx(R + gap, abs=1e-12)   # it never touched
    mean = {k: v[f"f_heat_shells[{p.SHELLS}]"][0] for k, v in results.items()}
    print("surface-shell mean after 60 s [K]:", {k: round(v, 3) for k, v in mean.items()})
    assert mean["held"] < mean["turning"] < mean["radial"]
    assert mean["radial"] - mean["turning"] < 0.6 * (mean["radial"] - mean["held"])
    surface = np.array([results["turning"][c][0] for c in surface_cols])
    y = np.abs(centroids(SphereCells.of(cells))[:, 1])

    def rank(v):
        return np.argsort(np.argsort(v))
    assert np.corrcoef(rank(y), rank(surface))[0, 1] < -0.9
    on_circle = surface[y < 0.1]
    assert np.ptp(on_circle) < 0.15 * (on_circle.mean() - surface[y > 0.8].mean())
    held = np.array([results["held"][c][0] for c in surface_cols])
    assert np.ptp(held) > 3 * np.ptp(on_circle)          # held: one hot cap, not a band
