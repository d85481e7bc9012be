"""Steady-state replay: fix heat/shells `record` and build/hearth-replay.

The replay must reproduce the coupled fix exactly when it replays the very
window it recorded, and follow the coupled run when the contacts repeat.
"""
from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from cases import parameters as p
from postprocess.dumps import read_dump
from tests.conftest import REPO, run_deck
from tests.liggghts_plugin import heat_decks as hd

REPLAY = REPO / "build" / "hearth-replay"
R = hd.PARTICLE_RADIUS
N = p.SHELLS
FLOOR_TYPE = p.ATOM_TYPES["floor"]
HEAT = (f"initial_temperature {p.PARTICLE_INITIAL_TEMPERATURE} "
        f"gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY}")
DT = 2e-5
# Heat capacity / 10^4: heating is visible within a few thousand steps.
CAPACITY_FACTOR = 1e-4


# The fix's ledger every 2000 steps, at full precision.
THERMO_LEDGER = (f"thermo_style custom step f_heat {' '.join(f'f_heat[{k}]' for k in range(1, 10))}\n"
                 "thermo_modify format float %.15g\nthermo 2000")


def bed_deck(tmp: Path, wiggle: bool, settle_steps: int = 1000, top: bool = False) -> str:
    """2 x 2 spheres squeezed into a square box a little under 4R wide: pressed against
    each other and the walls, the bed comes to rest with floor, wall and
    pair contacts.  Heated floor, adiabatic box walls.  top: a fifth sphere
    in the pocket on top, heated through its four pair contacts only."""
    hd.write_rectangle_stl(tmp / "floor.stl", -2 * R, 2 * R, -2 * R, 2 * R, nx=2)
    h, s = 0.05, 2 * R * 0.999   # squeezed: contacts stay firmly closed
    hd.write_quads_stl(tmp / "box.stl", [
        [(-s, -s, 0), (s, -s, 0), (s, -s, h), (-s, -s, h)],
        [(s, -s, 0), (s, s, 0), (s, s, h), (s, -s, h)],
        [(s, s, 0), (-s, s, 0), (-s, s, h), (s, s, h)],
        [(-s, s, 0), (-s, -s, 0), (-s, -s, h), (-s, s, h)]])
    atoms = [(sx * R * 0.999, sy * R * 0.999, R * 1.001) for sx in (-1, 1) for sy in (-1, 1)]
    if top:   # touching the four: (0.999 sqrt(2) R)^2 + dz^2 = (2 R)^2
        atoms.append((0.0, 0.0, R * 1.001 + R * np.sqrt(4.0 - 2.0 * 0.999 ** 2) * 1.0005))
    create = "\n".join(f"create_atoms 1 single {x:.9g} {y:.9g} {z:.9g} units box"
                       for x, y, z in atoms)
    motion = ("fix shake all move/mesh mesh floor wiggle amplitude 0 0 5e-5 period 0.01\n"
              if wiggle else "")
    return hd.header(dt=DT, capacity_factor=CAPACITY_FACTOR) + hd.mesh_wall(
        "floor", "floor.stl", FLOOR_TYPE, p.FLOOR_TEMPERATURE) + hd.mesh_wall(
        "box", "box.stl", p.ATOM_TYPES["outer_wall"], None) + hd.wall_gran(["floor", "box"]) + f"""
{create}
set group all diameter {2 * R} density {p.POM.density}
# a heated mesh makes wall/gran want Temp and heatFlux before heat/shells exists
fix Temp all property/atom Temp scalar yes yes no {p.PARTICLE_INITIAL_TEMPERATURE}
fix heatFlux all property/atom heatFlux scalar no no no 0
fix grav all gravity 9.81 vector 0 0 -1
fix integrate all nve/sphere
run {settle_steps}
{motion}"""


def dump_cmd(fix_id: str, every: int, name: str) -> str:
    cols = f"x y z {hd.shell_columns(fix_id, N)}"
    return (f"dump {name} all custom {every} {name}.*.dump id {cols}\n"
            f"dump_modify {name} format {hd.precise_format(3 + N)}\n")


def replay(*args: str) -> subprocess.CompletedProcess:
    if not REPLAY.exists():
        pytest.fail(f"{REPLAY} missing: run `make build`")
    return subprocess.run([str(REPLAY), *map(str, args)], capture_output=True, text=True)


def frame(path: Path, fix_id: str):
    f = read_dump(path)[-1].sorted_by_id()
    shells = np.column_stack([f[f"f_{fix_id}_shells[{k}]"] for k in range(1, N + 1)])
    return f, shells


@pytest.mark.parametrize("nprocs", [1, 2])
def test_replay_of_the_recorded_window_is_the_coupled_run(tmp_path, nprocs):
    """Replaying (1010, 3000] from the start state gives the fix's shells and ledger."""
    deck = bed_deck(tmp_path, wiggle=True) + f"""
fix heat all heat/shells {HEAT} every 10 record rec 1010 3000 record_positions 500
run 0
set atom 1 property/atom heat_shells {' '.join(['340'] * N)}
{dump_cmd('heat', 500, 'coupled')}
{THERMO_LEDGER}
run 2000
"""
    run = run_deck(deck, tmp_path, nprocs=nprocs)
    assert run.returncode == 0, run.output
    for name in ("rec.contacts", "rec.start.state", "rec.end.state"):
        assert (tmp_path / name).is_file(), name
    assert not list(tmp_path.glob("*.part"))

    out = tmp_path / "replay"
    (out / "dump").mkdir(parents=True)
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", 3000, "--out", out, "--dump-every", 500, "--ledger-every", 1000)
    assert res.returncode == 0, res.stdout + res.stderr
    heated = 0.0
    for step in (1500, 2000, 2500, 3000):
        c, c_shells = frame(tmp_path / f"coupled.{step}.dump", "heat")
        r, r_shells = frame(out / "dump" / f"particles.{step}.txt", "heat")
        assert np.array_equal(c["id"], r["id"])
        for axis in "xyz":                                   # recorded positions
            assert np.allclose(c[axis], r[axis], rtol=0, atol=1e-8)
        assert np.max(np.abs(c_shells - r_shells)) < 1e-8    # K
        heated = max(heated, float(np.max(c_shells[:, -1])) - p.PARTICLE_INITIAL_TEMPERATURE)
    assert heated > 0.5                                      # the floor really heated them
    # --match from the window's own start state: every rank matches itself, so
    # its first cycle is the coupled run; --mix deals the histories out anew at the
    # next window start. The dump at the window's end (3000) still shows every
    # particle where its history ended, with its own temperature: the first
    # cycle is the coupled run, the new places only after it (4000).
    for option, same in ((["--match", tmp_path / "rec.start.state"], True),
                         (["--mix", 3], False)):
        other = tmp_path / f"replay_{option[0][2:]}"
        (other / "dump").mkdir(parents=True)
        res = replay("--contacts", tmp_path / "rec.contacts", "--state",
                     tmp_path / "rec.start.state", "--until", 4000, "--out", other,
                     "--dump-every", 1000, *option)
        assert res.returncode == 0, res.stdout + res.stderr
        c, c_shells = frame(tmp_path / "coupled.3000.dump", "heat")
        o = read_dump(other / "dump" / "particles.3000.txt")[0]
        assert sorted(o["id"]) == sorted(c["id"])
        o = o.sorted_by_id()
        shells = np.column_stack([o[f"f_heat_shells[{k}]"] for k in range(1, N + 1)])
        assert np.max(np.abs(shells - c_shells)) < 1e-8
        for axis in "xyz":
            assert np.allclose(o[axis], c[axis], rtol=0, atol=1e-8)
        if not same:
            later = read_dump(other / "dump" / "particles.4000.txt")[0]
            assert not np.array_equal(later["id"], np.sort(later["id"]))   # places exchanged
        assert "closure" in res.stdout

    # the bed moved: contacts changed within the window
    c0, _ = frame(tmp_path / "coupled.1500.dump", "heat")
    c1, _ = frame(tmp_path / "coupled.2500.dump", "heat")
    assert np.max(np.abs(c0["z"] - c1["z"])) > 1e-6

    # ledger at 3000: the fix's vector (thermo) and the replay's row agree
    thermo = [r for r in run.thermo_rows() if int(r[0]) == 3000][-1]
    rows = [line.split() for line in (out / "ledger.replay.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    last = np.array(rows[-1], dtype=float)
    assert int(last[0]) == 3000
    assert last[2] == pytest.approx(thermo[1], abs=1e-9)       # mean surface T
    # replay row: step t T, then as the fix's vector (floor, box, H_c, H_g,
    # loss, pp net, stored, closure, pp gross, then the turnover: charged,
    # gone, their counts, all 0 in a recording; then the near contacts' parts, 0)
    assert len(last) == 3 + 9 + 4 + 2 and len(thermo) == 1 + 1 + 9
    assert not np.any(last[-6:])
    assert last[3] == pytest.approx(thermo[2], rel=1e-9)       # from the floor
    assert last[4] == 0.0 and thermo[3] == 0.0                 # adiabatic box
    assert last[5] == pytest.approx(thermo[4], rel=1e-9)       # H_c
    assert last[6] == pytest.approx(thermo[5], rel=1e-9)       # H_g
    assert last[9] == pytest.approx(thermo[8], rel=1e-9)       # stored
    assert last[11] == pytest.approx(thermo[10], rel=1e-9)     # pp gross
    assert thermo[10] > 0.0
    assert abs(last[10]) < 1e-9 * abs(last[9])                 # closure


def test_recordings_played_in_a_row_give_another_loss_exactly(tmp_path):
    """Two consecutive recordings (1000, 2000] and (2000, 3000] played from the
    very first state with a loss term the recording instance did not have:
    the coupled instance that had it, exactly (the study's adiabatic/loss pair)."""
    alpha_A = 0.05
    deck = bed_deck(tmp_path, wiggle=True) + f"""
fix heat all heat/shells {HEAT} every 10 record rec1 1000 2000 record_positions 500
fix heat_b all heat/shells {HEAT} every 10 export_temp no record rec2 2000 3000 record_positions 500
fix heat_loss all heat/shells {HEAT} every 10 heat_loss {alpha_A} {p.AMBIENT_TEMPERATURE} export_temp no
{dump_cmd('heat_loss', 500, 'lossy')}
run 2000
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    out = tmp_path / "replay"
    (out / "dump").mkdir(parents=True)
    res = replay("--contacts", tmp_path / "rec1.contacts", "--contacts", tmp_path / "rec2.contacts",
                 "--state", tmp_path / "rec1.start.state", "--until", 4000, "--out", out,
                 "--dump-every", 500, "--fix-id", "heat_loss", "--alpha-A", alpha_A,
                 "--ambient", p.AMBIENT_TEMPERATURE, "--match", "self")
    assert res.returncode == 0, res.stdout + res.stderr
    assert "100 recorded updates played once, then a window of 100" in res.stdout
    for step in (1500, 2500, 3000):
        c, c_shells = frame(tmp_path / f"lossy.{step}.dump", "heat_loss")
        r, r_shells = frame(out / "dump" / f"particles.{step}.txt", "heat_loss")
        assert np.allclose(c["x"], r["x"], rtol=0, atol=1e-8)
        assert np.max(np.abs(c_shells - r_shells)) < 1e-8
    assert (out / "dump" / "particles.4000.txt").is_file()      # then the window, cyclically
    # recordings that do not follow each other are refused
    res = replay("--contacts", tmp_path / "rec2.contacts", "--contacts", tmp_path / "rec1.contacts",
                 "--state", tmp_path / "rec1.start.state", "--until", 4000, "--out", out)
    assert res.returncode == 1 and "starts at step 1000, the recording before ends at 3000" \
        in res.stderr


def test_windows_of_other_recordings_are_cycled_in_turn(tmp_path):
    """--window: windows cycled one after the other (the windows from
    several realisations).  Two consecutive recordings given as two windows
    (--contacts rec1 --window rec2) play exactly as the one window they make
    together (--contacts rec1 --contacts rec2 --cycle 2): the coupled run to
    3000, then rec1 and rec2 again.  A state at any window boundary continues
    the same replay."""
    deck = bed_deck(tmp_path, wiggle=True) + f"""
fix heat all heat/shells {HEAT} every 10 record rec1 1000 2000 record_positions 500
fix heat_b all heat/shells {HEAT} every 10 export_temp no record rec2 2000 3000 record_positions 500
fix heat_c all heat/shells {HEAT} every 10 export_temp no cells 12 record rec3 2000 3000 record_positions 500
fix heat_d all heat/shells {HEAT} every 10 export_temp no record rec4 1000 3000 record_positions 500
{dump_cmd('heat', 500, 'coupled')}
run 2000
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output

    def play(name, state, *contacts):
        out = tmp_path / name
        (out / "dump").mkdir(parents=True)
        res = replay(*contacts, "--state", tmp_path / state, "--until", 5000, "--out", out,
                     "--dump-every", 500)
        assert res.returncode == 0, res.stdout + res.stderr
        return res, out

    res, two = play("two_windows", "rec1.start.state", "--contacts", tmp_path / "rec1.contacts",
                    "--window", tmp_path / "rec2.contacts")
    assert "then 2 windows in turn, of 200 updates (2000 steps)" in res.stdout
    _, one = play("one_window", "rec1.start.state", "--contacts", tmp_path / "rec1.contacts",
                  "--contacts", tmp_path / "rec2.contacts", "--cycle", 2)
    # from each window boundary of the cycle: 2000 (into rec2), 3000 (into rec1)
    _, mid = play("from_2000", "rec1.end.state", "--contacts", tmp_path / "rec1.contacts",
                  "--window", tmp_path / "rec2.contacts")
    _, end = play("from_3000", "rec2.end.state", "--contacts", tmp_path / "rec1.contacts",
                  "--window", tmp_path / "rec2.contacts")
    heated = 0.0
    for step in (1500, 2500, 3000, 3500, 4000, 4500, 5000):
        r, r_shells = frame(two / "dump" / f"particles.{step}.txt", "heat")
        for other in (one, mid, end):
            f = other / "dump" / f"particles.{step}.txt"
            if not f.exists():
                assert other is not one and step <= 3000
                continue
            o, o_shells = frame(f, "heat")
            assert np.allclose(o["x"], r["x"], rtol=0, atol=1e-12), (other.name, step)
            assert np.max(np.abs(o_shells - r_shells)) < 1e-10, (other.name, step)
        if step <= 3000:                                # the recorded mechanics: coupled
            c, c_shells = frame(tmp_path / f"coupled.{step}.dump", "heat")
            assert np.max(np.abs(c_shells - r_shells)) < 1e-8, step
        heated = max(heated, float(r_shells[:, -1].mean()) - p.PARTICLE_INITIAL_TEMPERATURE)
    assert heated > 0.5
    # rec1 again after rec2: positions of step 1500 at 3500
    a, _ = frame(two / "dump" / "particles.1500.txt", "heat")
    b, _ = frame(two / "dump" / "particles.3500.txt", "heat")
    assert np.allclose(a["z"], b["z"], rtol=0, atol=1e-12)

    # --window-end: the first half of a longer recording is the shorter window
    _, short = play("window_end", "rec1.start.state", "--contacts", tmp_path / "rec4.contacts",
                    "--window-end", 2000)
    _, alone = play("rec1_alone", "rec1.start.state", "--contacts", tmp_path / "rec1.contacts")
    for step in (1500, 2000, 2500, 3000, 4000, 5000):
        a, a_shells = frame(short / "dump" / f"particles.{step}.txt", "heat")
        b, b_shells = frame(alone / "dump" / f"particles.{step}.txt", "heat")
        assert np.allclose(a["x"], b["x"], rtol=0, atol=1e-12), step
        assert np.max(np.abs(a_shells - b_shells)) < 1e-10, step
    a, _ = frame(short / "dump" / "particles.1500.txt", "heat")
    b, _ = frame(short / "dump" / "particles.2500.txt", "heat")   # one window (1000 steps) later
    assert np.allclose(a["z"], b["z"], rtol=0, atol=1e-12)

    for extra, message in (
            (["--window-end", 1750], "that update has no positions"),
            (["--window-end", 2005], "--window-end 2005: not a recorded thermal update"),
            (["--window-end", 2000, "--window", tmp_path / "rec2.contacts"],
             "--window-end shortens the window of --contacts only"),
            (["--window", tmp_path / "rec3.contacts"], "recorded with another model"),
            (["--window", tmp_path / "rec2.contacts", "--match", "self"], "excludes --window")):
        contacts = "rec4.contacts" if extra[0] == "--window-end" else "rec1.contacts"
        res = replay("--contacts", tmp_path / contacts, *extra, "--state",
                     tmp_path / "rec1.start.state", "--until", 5000, "--out", tmp_path)
        assert res.returncode in (1, 2) and message in res.stderr, res.stderr


def test_cyclic_replay_follows_a_steady_bed_and_takes_new_loss(tmp_path):
    """A bed at rest: the window (S, S + 500] replayed 3 times = coupled to S + 2000.

    The second instance has a loss term; replaying the first instance's
    contacts with --alpha-A from its state reproduces it too.
    """
    alpha_A = 0.05
    S = 20010                    # long settling: the squeezed bed slides onto the floor
    deck = bed_deck(tmp_path, wiggle=False, settle_steps=S - 10) + f"""
fix heat all heat/shells {HEAT} every 10 record rec {S} {S + 500} record_positions 10
fix heat_loss all heat/shells {HEAT} every 10 heat_loss {alpha_A} {p.AMBIENT_TEMPERATURE} export_temp no record loss {S} {S + 500}
run 0
# one hot particle: heat also flows between the particles
set atom 1 property/atom heat_shells {' '.join(['340'] * N)}
set atom 1 property/atom heat_loss_shells {' '.join(['340'] * N)}
{dump_cmd('heat', 2000, 'plain')}
{dump_cmd('heat_loss', 2000, 'lossy')}
run 2000
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    for prefix, fix_id, extra in (("rec", "heat", []),
                                  ("rec", "heat", ["--stitch", "yes"]),   # at rest: identity
                                  # drawn anew per cycle, but 0.01 diameters: still the identity
                                  ("rec", "heat", ["--stitch", "yes", "--spread", 0.01]),
                                  ("loss", "heat_loss",
                                   ["--alpha-A", alpha_A, "--ambient", p.AMBIENT_TEMPERATURE])):
        out = tmp_path / f"replay_{prefix}_{len(extra)}"
        (out / "dump").mkdir(parents=True)
        res = replay("--contacts", tmp_path / "rec.contacts", "--state",
                     tmp_path / f"{prefix}.end.state", "--until", S + 1990, "--out", out,
                     "--dump-every", S + 1990, "--fix-id", fix_id, *extra)
        assert res.returncode == 0, res.stdout + res.stderr
        c, c_shells = frame(tmp_path / f"{'plain' if prefix == 'rec' else 'lossy'}.{S + 1990}.dump",
                            fix_id)
        r, r_shells = frame(out / "dump" / f"particles.{S + 1990}.txt", fix_id)
        assert c_shells[:, -1].mean() - p.PARTICLE_INITIAL_TEMPERATURE > 1.0
        assert np.max(np.abs(c_shells - r_shells)) < 1e-4
    # the loss really mattered: the two instances differ far beyond that
    _, a = frame(tmp_path / f"plain.{S + 1990}.dump", "heat")
    _, b = frame(tmp_path / f"lossy.{S + 1990}.dump", "heat_loss")
    assert np.max(np.abs(a - b)) > 0.01
    # a kernel 100 diameters wide: the particles swap histories at random each
    # cycle, heat content is conserved but the hot particle's shells move
    out = tmp_path / "replay_wide"
    (out / "dump").mkdir(parents=True)
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.end.state",
                 "--until", S + 1990, "--out", out, "--dump-every", S + 1990,
                 "--stitch", "yes", "--spread", 100, "--seed", 3)
    assert res.returncode == 0, res.stdout + res.stderr
    _, wide = frame(out / "dump" / f"particles.{S + 1990}.txt", "heat")
    assert np.max(np.abs(wide - a)) > 0.1
    assert "closure" in res.stdout
    closure, stored = (float(x) for x in
                       res.stdout.split("closure ")[1].split(" J stored")[0].split(" J of "))
    assert abs(closure) < 1e-9 * max(1.0, abs(stored))


def test_merged_updates_are_the_coupled_fix_at_the_longer_step(tmp_path):
    """--merge-updates K: a bed at rest, recorded every 10 steps, replayed K = 5
    updates at a time, is the coupled fix updating every 50 steps on the same
    contacts (one implicit step over the runs' summed time, the pair flows
    explicit at its start); update by update it is the fix every 10.  The two
    steps differ far beyond the tolerance, so the merge is what makes the
    match.  Outputs due inside a run split it: dumps every 30 steps exist."""
    S, W = 20000, 1000            # settled at rest; the window (S, S + W] from T0
    deck = bed_deck(tmp_path, wiggle=False, settle_steps=S, top=True) + f"""
fix heat all heat/shells {HEAT} every 10 record rec {S} {S + W}
fix heat50 all heat/shells {HEAT} every 50 export_temp no
{dump_cmd('heat', W, 'every10')}
{dump_cmd('heat50', W, 'every50')}
run {W}
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    _, every10 = frame(tmp_path / f"every10.{S + W}.dump", "heat")
    _, every50 = frame(tmp_path / f"every50.{S + W}.dump", "heat50")
    results = {}
    for K in (1, 5):
        out = tmp_path / f"merged{K}"
        res = replay("--contacts", tmp_path / "rec.contacts", "--state",
                     tmp_path / "rec.start.state", "--until", S + W, "--out", out,
                     "--dump-every", W, "--merge-updates", K)
        assert res.returncode == 0, res.stdout + res.stderr
        _, results[K] = frame(out / "dump" / f"particles.{S + W}.txt", "heat")
        closure, stored = (float(x) for x in
                           res.stdout.split("closure ")[1].split(" J stored")[0].split(" J of "))
        assert abs(closure) < 1e-9 * abs(stored)
    assert every10[-1, -1] - p.PARTICLE_INITIAL_TEMPERATURE > 1.0   # the top one, by its pairs
    # measured: 0.10 K between the steps; 5e-10 and 7e-7 K (the bed still
    # settles a little: the merged conductances are means of 5 updates')
    assert np.max(np.abs(every10 - every50)) > 0.05            # the step length shows [K]
    assert np.max(np.abs(results[1] - every10)) < 1e-8
    assert np.max(np.abs(results[5] - every50)) < 1e-5
    # dumps due inside a run (every 30 steps, runs of 50): each one written
    out = tmp_path / "merged_dumps"
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", S + W, "--out", out, "--dump-every", 30, "--merge-updates", 5)
    assert res.returncode == 0, res.stdout + res.stderr
    steps = sorted(int(f.name.split(".")[1]) for f in (out / "dump").glob("particles.*.txt"))
    assert steps == list(range(S + 30 - S % 30, S + W + 1, 30))


def test_record_and_replay_errors(tmp_path):
    for keywords, extra, message in (("record rec 1005 1500", "", "multiples of 'every' (10)"),
                                     ("record rec 500 1500", "run 100",
                                      "inside the window (500, 1500]")):
        deck = bed_deck(tmp_path, wiggle=False) + f"""
fix heat all heat/shells {HEAT} every 10 {keywords}
{extra}
"""
        run = run_deck(deck, tmp_path)
        assert run.returncode != 0 and message in run.output, run.output[-500:]

    # an unfinished window leaves only .part files
    deck = bed_deck(tmp_path, wiggle=False) + f"""
fix heat all heat/shells {HEAT} every 10 record cut 1000 1500
run 200
"""
    run = run_deck(deck, tmp_path)
    assert run.returncode == 0, run.output
    assert (tmp_path / "cut.contacts.part").is_file()
    assert not (tmp_path / "cut.contacts").exists()
    assert not (tmp_path / "cut.end.state").exists()

    res = replay("--contacts", tmp_path / "cut.contacts", "--state", tmp_path / "cut.start.state",
                 "--until", 2000, "--out", tmp_path)
    assert res.returncode == 1 and "cut.contacts: cannot open" in res.stderr
    res = replay("--contacts", tmp_path / "cut.contacts.part", "--state",
                 tmp_path / "cut.start.state", "--until", "soon", "--out", tmp_path)
    assert res.returncode == 2 and "--until must be an integer >= 1 (time steps), got 'soon'" \
        in res.stderr
    res = replay("--contacts", tmp_path / "cut.start.state", "--state",
                 tmp_path / "cut.start.state", "--until", 2000, "--out", tmp_path)
    assert res.returncode == 1 and "not a HEARTH-CONTACTS" in res.stderr
    res = replay("--contacts", tmp_path / "cut.contacts.part", "--state",
                 tmp_path / "cut.start.state", "--until", 2000, "--out", tmp_path,
                 "--conductance", "both")
    assert res.returncode == 2 and "--conductance must be total, solid or gas, got 'both'" \
        in res.stderr
    res = replay("--contacts", tmp_path / "cut.contacts.part", "--state",
                 tmp_path / "cut.start.state", "--until", 2000, "--out", tmp_path, "--spread", 1)
    assert res.returncode == 2 and "--spread needs --stitch yes" in res.stderr
    res = replay("--contacts", tmp_path / "cut.contacts.part", "--state",
                 tmp_path / "cut.start.state", "--until", 2000, "--out", tmp_path,
                 "--stitch", "yes", "--spread", "0")
    assert res.returncode == 2 and "--spread must be a width in diameters in (0, 100], got '0'" \
        in res.stderr
    for value in ("0", "1001", "ten"):
        res = replay("--contacts", tmp_path / "cut.contacts.part", "--state",
                     tmp_path / "cut.start.state", "--until", 2000, "--out", tmp_path,
                     "--merge-updates", value)
        assert res.returncode == 2 and ("--merge-updates must be an integer from 1 to 1000 "
                                        f"(recorded updates), got '{value}'") in res.stderr


CELLS = 12
CELL_COLUMNS = " ".join(f"f_heat_cells[{(N - 1) * CELLS + c + 1}]" for c in range(CELLS))
ORIENTATION = " ".join(f"f_heat_orientation[{k}]" for k in range(1, 5))


@pytest.mark.parametrize("nprocs", [1, 2])
def test_replay_with_cells_is_the_coupled_run(tmp_path, nprocs):
    """Orientation-resolved particles: the recording carries every
    contact's direction and every particle's rotation, the states the cells
    and orientations; replaying the recorded window from its start state
    gives the fix's surface cells, orientations and shells (conduction every
    20 updates, so its phase must travel with the state).  The box turns
    about the vertical, carrying the bed round: the particles roll on the
    floor."""
    deck = bed_deck(tmp_path, wiggle=True) + f"""
fix heat all heat/shells {HEAT} every 10 cells {CELLS} cell_every 20 record rec 1010 3000 record_positions 500
fix turn all move/mesh mesh box rotate origin 0 0 0 axis 0 0 1 period 0.05
run 0
dump coupled all custom 500 coupled.*.dump id x y z {hd.shell_columns('heat', N)} {CELL_COLUMNS} {ORIENTATION}
dump_modify coupled format {hd.precise_format(3 + N + CELLS + 4)}
{THERMO_LEDGER}
run 2000
"""
    run = run_deck(deck, tmp_path, nprocs=nprocs)
    assert run.returncode == 0, run.output
    out = tmp_path / "replay"
    (out / "dump").mkdir(parents=True)
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", 3000, "--out", out, "--dump-every", 500, "--ledger-every", 1000)
    assert res.returncode == 0, res.stdout + res.stderr
    cols = ([f"f_heat_shells[{k}]" for k in range(1, N + 1)] + CELL_COLUMNS.split() +
            ORIENTATION.split())
    spread = 0.0
    for step in (1500, 2000, 2500, 3000):
        c = read_dump(tmp_path / f"coupled.{step}.dump")[-1].sorted_by_id()
        r = read_dump(out / "dump" / f"particles.{step}.txt")[-1].sorted_by_id()
        assert np.array_equal(c["id"], r["id"])
        for col in cols:
            # measured 2.5e-9 (the recorded rotations are float32); without them 3.7e-4
            assert np.max(np.abs(c[col] - r[col])) < 1e-6, (step, col)
        cells = np.column_stack([c[k] for k in CELL_COLUMNS.split()])
        spread = max(spread, float(np.ptp(cells, axis=1).max()))
    assert spread > 0.5                                       # hot spots under the contacts
    q = np.column_stack([c[k] for k in ORIENTATION.split()])
    assert np.abs(q[:, 0]).min() < 0.99                      # the spheres turned (> 16 deg)
    thermo = [r for r in run.thermo_rows() if int(r[0]) == 3000][-1]
    rows = [line.split() for line in (out / "ledger.replay.txt").read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    last = np.array(rows[-1], dtype=float)
    assert last[3] == pytest.approx(thermo[2], rel=1e-7)       # from the floor
    assert last[9] == pytest.approx(thermo[8], rel=1e-7)       # stored
    assert abs(last[10]) < 1e-9 * abs(last[9])                 # closure
    # the cells take each contact where it was: no merged runs
    res = replay("--contacts", tmp_path / "rec.contacts", "--state", tmp_path / "rec.start.state",
                 "--until", 3000, "--out", out, "--merge-updates", 5)
    assert res.returncode == 1 and "--merge-updates: the recording has cells" in res.stderr


def test_a_cells_recording_by_the_radial_model_or_other_cells_is_that_run(tmp_path):
    """hearth-replay --radial yes plays a recording made with cells by the
    radial model, --cells C by C cells: from the recording's start (every
    particle at T0, so the cells regrid exactly) it gives the coupled run of
    that model on the same mechanics (the thermal model does not move the
    particles): shells to 1e-8 K radial; shells, surface cells and
    orientations to 1e-6 K with cells (the recorded rotations are float32).
    So cells - radial and one cell count against another are measured on
    the very same contacts."""
    dumps = {}
    finer = 48
    finer_columns = [f"f_heat_cells[{(N - 1) * finer + c + 1}]" for c in range(finer)]
    # the innermost shell one node: the surface cells come one shell's cells earlier
    core_columns = [f"f_heat_cells[{1 + (N - 2) * finer + c + 1}]" for c in range(finer)]
    for name, model, extra in (("cells", f" cells {CELLS} cell_every 20", ""),
                               ("finer", f" cells {finer} cell_every 20",
                                " ".join(finer_columns) + " " + ORIENTATION),
                               ("core", f" cells {finer} cell_shells {N - 1} cell_every 20",
                                " ".join(core_columns) + " " + ORIENTATION),
                               ("radial", "", "")):
        wd = tmp_path / name
        wd.mkdir()
        dump = dump_cmd('heat', 1000, 'coupled')
        if extra:
            dump = (f"dump coupled all custom 1000 coupled.*.dump id x y z "
                    f"{hd.shell_columns('heat', N)} {extra}\n"
                    f"dump_modify coupled format {hd.precise_format(3 + N + finer + 4)}")
        deck = bed_deck(wd, wiggle=True) + f"""
fix heat all heat/shells {HEAT} every 10{model} record rec 1000 3000
fix turn all move/mesh mesh box rotate origin 0 0 0 axis 0 0 1 period 0.05
{dump}
run 2000
"""
        run = run_deck(deck, wd)
        assert run.returncode == 0, run.output
        dumps[name] = wd
    out = tmp_path / "radial_replay"
    (out / "dump").mkdir(parents=True)
    cells = dumps["cells"]
    res = replay("--contacts", cells / "rec.contacts", "--state", cells / "rec.start.state",
                 "--until", 3000, "--out", out, "--dump-every", 1000, "--radial", "yes")
    assert res.returncode == 0, res.stdout + res.stderr
    _, radial = frame(dumps["radial"] / "coupled.3000.dump", "heat")
    _, replayed = frame(out / "dump" / "particles.3000.txt", "heat")
    _, with_cells = frame(cells / "coupled.3000.dump", "heat")
    assert np.max(np.abs(replayed - radial)) < 1e-8
    assert np.max(np.abs(with_cells - radial)) > 1e-3          # the models differ
    res = replay("--contacts", dumps["radial"] / "rec.contacts", "--state",
                 dumps["radial"] / "rec.start.state", "--until", 3000, "--out", out,
                 "--radial", "yes")
    assert res.returncode != 0 and "recorded by the radial model already" in res.stderr

    # the 12-cell recording by 48 cells is the coupled 48-cell run
    out = tmp_path / "finer_replay"
    (out / "dump").mkdir(parents=True)
    res = replay("--contacts", cells / "rec.contacts", "--state", cells / "rec.start.state",
                 "--until", 3000, "--out", out, "--dump-every", 1000, "--cells", finer)
    assert res.returncode == 0, res.stdout + res.stderr
    c = read_dump(dumps["finer"] / "coupled.3000.dump")[-1].sorted_by_id()
    r = read_dump(out / "dump" / "particles.3000.txt")[-1].sorted_by_id()
    assert np.array_equal(c["id"], r["id"])
    for col in [f"f_heat_shells[{k}]" for k in range(1, N + 1)] + finer_columns + \
            ORIENTATION.split():
        assert np.max(np.abs(c[col] - r[col])) < 1e-6, col
    # ... and by 48 cells with the innermost shell one node (--cell-shells) the coupled run of that
    out = tmp_path / "core_replay"
    (out / "dump").mkdir(parents=True)
    res = replay("--contacts", cells / "rec.contacts", "--state", cells / "rec.start.state",
                 "--until", 3000, "--out", out, "--dump-every", 1000, "--cells", finer,
                 "--cell-shells", N - 1)
    assert res.returncode == 0, res.stdout + res.stderr
    core = read_dump(dumps["core"] / "coupled.3000.dump")[-1].sorted_by_id()
    r = read_dump(out / "dump" / "particles.3000.txt")[-1].sorted_by_id()
    for col in [f"f_heat_shells[{k}]" for k in range(1, N + 1)] + core_columns + \
            ORIENTATION.split():
        assert np.max(np.abs(core[col] - r[col])) < 1e-6, col
    assert np.max(np.abs(core[core_columns[0]] - c[finer_columns[0]])) > 1e-9   # another model
    coarse = read_dump(cells / "coupled.3000.dump")[-1].sorted_by_id()
    assert np.max(np.abs(coarse["f_heat_shells[%d]" % N] - c["f_heat_shells[%d]" % N])) > 1e-3
    # errors: a radial recording, a count the partition refuses, a state with hot spots
    for args, message in (
            (["--contacts", dumps["radial"] / "rec.contacts", "--state",
              dumps["radial"] / "rec.start.state", "--cells", 48],
             "was recorded by the radial model (no orientations to resolve)"),
            (["--contacts", cells / "rec.contacts", "--state", cells / "rec.start.state",
              "--cells", 3], "--cells must be 1, 2 or 4 to 10000 (cells per shell), got 3"),
            (["--contacts", cells / "rec.contacts", "--state", cells / "rec.start.state",
              "--cells", 48, "--radial", "yes"], "--cells and --radial exclude each other"),
            (["--contacts", cells / "rec.contacts", "--state", cells / "rec.end.state",
              "--cells", 48], "--cells regrids only a state uniform over each shell"),
            (["--contacts", cells / "rec.contacts", "--state", cells / "rec.end.state",
              "--cell-shells", N - 1], "--cell-shells regrids only a state uniform over each shell"),
            (["--contacts", cells / "rec.contacts", "--state", cells / "rec.start.state",
              "--cell-shells", N + 1], f"--cell-shells must be 1 to the recording's {N} (shells "
                                       f"with cells), got {N + 1}")):
        res = replay(*args, "--until", 4000, "--out", out)
        assert res.returncode != 0 and message in res.stderr, (message, res.stderr)
