"""Particles that join and leave fix heat/shells' group: charged by
LIGGGHTS' fix insert/rate/region, discharged by fix massflow/mesh ...
delete_atoms yes.

A heated inclined plate with side rails: particles are dropped onto its upper
end at the feed temperature, roll down, fall off the lower edge, cross the
discharge height and are deleted further down.  Checked against LIGGGHTS'
own counts and against heat contents computed here from the dumps.
"""
from __future__ import annotations

import numpy as np
import pytest

from cases import parameters as p
from postprocess.dumps import read_dump
from tests.conftest import run_deck
from tests.liggghts_plugin import heat_decks as hd

R = hd.PARTICLE_RADIUS
N = p.SHELLS
T0 = p.PARTICLE_INITIAL_TEMPERATURE
T_FEED = 320.0                    # K, the charged particles
CAPACITY_FACTOR = 1e-4            # heating visible while a particle rolls
DT = 2e-5
Z_DISCHARGE = -0.04               # m, the discharge log's height
N0 = 2                            # the initial bed
INSERTED = 12
STEPS = 70000
EVERY = 500                       # dumps and thermo
NWALL = 1                         # the plate (the outlet mesh is no wall)
# fix heat/shells' global vector, 1-based (hearth_outputs.def): the wall,
# then the ledger columns
WALL, STORED, CLOSURE, CHARGED, GONE, N_CHARGED, N_GONE = (1, NWALL + 5, NWALL + 6, NWALL + 8,
                                                           NWALL + 9, NWALL + 10, NWALL + 11)
THERMO = ("thermo_style custom step atoms f_ins[1] f_out[6] "
          + " ".join(f"f_heat[{k}]" for k in (WALL, STORED, CLOSURE, CHARGED, GONE, N_CHARGED,
                                               N_GONE))
          + "\nthermo_modify format float %.15g lost ignore norm no\n")


def geometry(tmp) -> None:
    tmp.mkdir(parents=True, exist_ok=True)
    # down towards +x, 20 mm over 120 mm; rails 30 mm high at y = +-25 mm
    hd.write_quads_stl(tmp / "plate.stl", [
        [(-0.06, -0.025, 0.02), (0.06, -0.025, 0.0), (0.06, 0.025, 0.0), (-0.06, 0.025, 0.02)],
        [(-0.06, -0.025, 0.02), (-0.06, -0.025, 0.05), (0.06, -0.025, 0.03), (0.06, -0.025, 0.0)],
        [(-0.06, 0.025, 0.02), (0.06, 0.025, 0.0), (0.06, 0.025, 0.03), (-0.06, 0.025, 0.05)]])
    hd.write_rectangle_stl(tmp / "outlet.stl", -0.1, 0.2, -0.1, 0.1, z=-0.05)


def fixes(z_discharge: float = Z_DISCHARGE, heat_extra: str = "",
          feed: str = f"feed_temperature {T_FEED}") -> str:
    """The plate, the outlet, the feed and fix heat/shells (after a restart too)."""
    return hd.mesh_wall("plate", "plate.stl", p.ATOM_TYPES["floor"], p.FLOOR_TEMPERATURE) + \
        hd.wall_gran(["plate"]) + f"""
fix outlet all mesh/surface file outlet.stl type {p.ATOM_TYPES['floor']}
fix grav all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
fix heat all heat/shells initial_temperature {T0} gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY} every 10 {feed} discharge_log discharged.txt {z_discharge}{heat_extra}
fix pts all particletemplate/sphere 15485863 atom_type 1 density constant {p.POM.density} radius constant {R}
fix pdd all particledistribution/discrete 32452843 1 pts 1.0
region feed block -0.055 -0.035 -0.012 0.012 0.042 0.062 units box
fix ins all insert/rate/region seed 32452867 distributiontemplate pdd nparticles {INSERTED} particlerate 40 insert_every 2500 overlapcheck yes vel constant 0.1 0 0 region feed ntry_mc 1000
fix out all massflow/mesh mesh outlet vec_side 0 0 -1 count once delete_atoms yes
fix hold all check/natoms {EVERY} hold_up heat inserted ins
{THERMO}thermo {EVERY}
dump d all custom {EVERY} feed.*.dump id mass x y z f_heat_feed[1] {hd.shell_columns('heat', N)}
dump_modify d format {hd.precise_format(5 + N)}
"""


def fed_deck(tmp, steps: int = STEPS, restart_at: int | None = None,
             z_discharge: float = Z_DISCHARGE, heat_extra: str = "", extra: str = "",
             feed: str = f"feed_temperature {T_FEED}") -> str:
    geometry(tmp)
    deck = hd.header(box="-0.08 0.2 -0.05 0.05 -0.07 0.12", dt=DT,
                     capacity_factor=CAPACITY_FACTOR) + f"""
create_atoms 1 single -0.03 0 {0.015 + R * 1.05} units box
create_atoms 1 single 0.01 0 {0.0083 + R * 1.05} units box
set group all diameter {2 * R} density {p.POM.density}
fix Temp all property/atom Temp scalar yes yes no {T0}
fix heatFlux all property/atom heatFlux scalar no no no 0
""" + fixes(z_discharge, heat_extra, feed) + extra
    if restart_at is None:
        return deck + f"run {steps}\n"
    return deck + f"run {restart_at}\nwrite_restart fed.restart\n"


def thermo_rows(run) -> np.ndarray:
    """The thermo rows (the insertion's messages interrupt the table)."""
    rows = []
    for line in run.output.splitlines():
        try:
            values = [float(w) for w in line.split()]
        except ValueError:
            continue
        if len(values) == 11:
            rows.append(values)
    return np.array(rows)


def discharge_log(path) -> np.ndarray:
    return np.loadtxt(path, comments="#", ndmin=2)


def capacity(mass: np.ndarray) -> np.ndarray:
    return mass * p.POM.heat_capacity * CAPACITY_FACTOR


def shell_fractions() -> np.ndarray:
    k = np.arange(N)
    return ((k + 1) ** 3 - k ** 3) / N ** 3


def shells(frame) -> np.ndarray:
    return np.column_stack([frame[f"f_heat_shells[{k}]"] for k in range(1, N + 1)])


@pytest.mark.parametrize("nprocs", [1, 2])
def test_charged_particles_and_the_ledger(tmp_path, nprocs):
    """Counts against LIGGGHTS' insertion and deletion at every output; the
    feed temperature in every shell; charged, gone and stored heat against
    contents computed from the dumps and the discharge log; the closure."""
    run = run_deck(fed_deck(tmp_path), tmp_path, nprocs=nprocs)
    assert run.returncode == 0, run.output[-3000:]
    rows = thermo_rows(run)
    assert rows.shape[0] == STEPS // EVERY + 1
    atoms, inserted, deleted = rows[:, 1], rows[:, 2], rows[:, 3]
    charged_n, gone_n = rows[:, 9], rows[:, 10]
    # particles in = out + change of hold-up, exactly, at every output
    assert np.array_equal(atoms, N0 + inserted - deleted)
    assert np.array_equal(charged_n, inserted)
    assert np.array_equal(gone_n, deleted)
    assert inserted[-1] == INSERTED and deleted[-1] == N0 + INSERTED   # all fed, all through
    # a particle new in a dump is still falling: the feed temperature, every shell
    frames = [read_dump(f)[0].sorted_by_id() for f in
              sorted(tmp_path.glob("feed.*.dump"), key=lambda f: int(f.name.split(".")[1]))]
    seen, new = set(), 0
    for f in frames:
        for k, tag in enumerate(f["id"]):
            if tag in seen:
                continue
            seen.add(tag)
            if tag > N0:
                new += 1
                assert np.all(shells(f)[k] == T_FEED), (tag, shells(f)[k])
    assert new == INSERTED
    # every particle deleted went through the log first, once
    log = discharge_log(tmp_path / "discharged.txt")
    assert len(np.unique(log[:, 2])) == len(log) == deleted[-1]
    assert np.all(log[:, 4] == pytest.approx((log[:, 0] - log[:, 3]) * DT))   # residence [s]
    assert np.all(log[:, 4] > 0.1)
    # heat: by hand from the feed temperature, the log, the final dump
    last = rows[-1]
    m = log[0, 7]
    C = capacity(m)
    assert last[7] == pytest.approx(INSERTED * C * (T_FEED - T0), rel=1e-12)        # charged
    assert last[8] == pytest.approx(np.sum(C * (log[:, 6] - T0)), rel=1e-9)        # gone
    end = frames[-1]
    present = np.sum(capacity(end["mass"])[:, None] * shell_fractions() * (shells(end) - T0))
    assert last[5] == pytest.approx(present, rel=1e-9, abs=1e-12)                  # stored
    assert abs(last[6]) < 1e-9 * max(abs(last[4]), 1e-12)                         # closure
    heated = log[log[:, 3] > 0, 6] - T_FEED                      # the charged ones, at exit
    assert last[4] > 0 and heated.max() > 0.5                   # the plate heated them


def test_one_and_two_ranks_and_a_restart_agree(tmp_path):
    """The same fed run on 1 and 2 ranks, and on 1 rank stopped half-way and
    continued from its restart file: the same counts, the same discharge log,
    the same ledger (restarts are not bit-exact in LIGGGHTS: 1e-6)."""
    runs = {}
    for name, nprocs in (("one", 1), ("two", 2)):
        run = run_deck(fed_deck(tmp_path / name), tmp_path / name, nprocs=nprocs)
        assert run.returncode == 0, run.output[-3000:]
        runs[name] = thermo_rows(run)
    half = STEPS // 2
    first = run_deck(fed_deck(tmp_path / "restarted", restart_at=half), tmp_path / "restarted")
    assert first.returncode == 0, first.output[-3000:]
    second = run_deck(hd.restart_header("fed.restart", DT, 1.0, CAPACITY_FACTOR) + f"""
fix Temp all property/atom Temp scalar yes yes no {T0}
fix heatFlux all property/atom heatFlux scalar no no no 0
""" + fixes() + f"run {STEPS - half}\n", tmp_path / "restarted")
    assert second.returncode == 0, second.output[-3000:]
    runs["restarted"] = np.vstack([thermo_rows(first), thermo_rows(second)[1:]])
    logs = {k: discharge_log(tmp_path / k / "discharged.txt") for k in runs}
    ref = runs["one"]
    for name in ("two", "restarted"):
        r = runs[name]
        assert r.shape == ref.shape, name
        assert np.array_equal(r[:, [0, 1, 2, 3, 9, 10]], ref[:, [0, 1, 2, 3, 9, 10]]), name
        assert np.allclose(r[:, 4:9], ref[:, 4:9], rtol=1e-6, atol=1e-12), name
        assert np.array_equal(logs[name][:, :4], logs["one"][:, :4]), name
        assert np.allclose(logs[name][:, 5:7], logs["one"][:, 5:7], rtol=0, atol=1e-6), name


def test_the_hold_up_monitor_stops_a_run_that_loses_particles(tmp_path):
    """fix check/natoms ... hold_up: particles deleted below the discharge
    height (here the log's height lies under the outlet, so none passes it
    first) count as lost, and the run stops naming them."""
    run = run_deck(fed_deck(tmp_path, z_discharge=-0.06), tmp_path)
    assert run.returncode != 0
    assert "particle(s) left the group without passing the discharge height of fix " \
           "heat/shells 'heat'" in run.output, run.output[-2000:]
    deck = fed_deck(tmp_path).replace("hold_up heat inserted ins", "inserted ins")
    run = run_deck(deck, tmp_path)
    assert run.returncode != 0 and "keyword 'inserted' needs 'hold_up HEAT-ID'" in run.output


def test_charged_particles_with_cells_start_at_the_feed_temperature_in_every_cell(tmp_path):
    """Orientation-resolved particles (cells 4 in the outer 2 shells: 8 + 2 x 4
    nodes): a charged particle's first dump holds the feed temperature in
    every node, while the initial bed has heated on the plate."""
    cells, cell_shells = 4, 2
    nodes = (N - cell_shells) + cell_shells * cells
    columns = " ".join(f"f_heat_cells[{k}]" for k in range(1, nodes + 1))
    deck = fed_deck(tmp_path, steps=6000, heat_extra=f" cells {cells} cell_shells {cell_shells}",
                    extra=f"dump c all custom {EVERY} cells.*.dump id {columns}\n"
                          f"dump_modify c format {hd.precise_format(nodes)}\n")
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output[-3000:]
    seen, new = set(), 0
    for path in sorted(tmp_path.glob("cells.*.dump"), key=lambda f: int(f.name.split(".")[1])):
        f = read_dump(path)[0].sorted_by_id()
        T = np.column_stack([f[f"f_heat_cells[{k}]"] for k in range(1, nodes + 1)])
        for k, tag in enumerate(f["id"]):
            if tag not in seen and tag > N0:
                assert np.all(T[k] == pytest.approx(T_FEED, abs=1e-9)), (tag, T[k])
                new += 1
            seen.add(tag)
    assert new >= 2
    last = read_dump(tmp_path / "cells.6000.dump")[0].sorted_by_id()
    assert max(last["f_heat_cells[" + str(nodes) + "]"][:N0]) > T0 + 1e-3   # the bed heats
