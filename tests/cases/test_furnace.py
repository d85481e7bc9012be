"""A furnace of fed floors in series (cases/furnace.py): the stream between
floors, the gas balance over real floor runs, resuming, the file's errors."""
from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest

from cases import furnace as fu
from cases import parameters as p
from cases.gas_balance import Gas, sweep
from postprocess.case import read_case
from postprocess.discharge import read_discharge_log
from postprocess.ledger import read_ledger
from tests.cases.conftest import FAST
from tests.conftest import REPO

#: Two floors of the fast arm; a gas of small capacity rate (0.02 kg/s of
#: air-like gas: 20 W/K) so that the floors' losses move it measurably.
FURNACE = """
[furnace]
floors = 2
feed_rate = 20.0
feed_temperature = 300.0
minutes = 0.05
steady_from_minutes = 0.025

[gas]
mass_flow_kg_s = 0.02
heat_capacity_J_kgK = 1000.0
inlet_temperature_K = 360.0
tolerance_K = 50.0
max_iterations = 3

[[floor]]
angle = 45
floor_temperature = 343.15

[[floor]]
angle = 90

[run]
args = [{args}]
"""
RUN_ARGS = [a for a in FAST if a not in ("--angle", "45", "--mode", "loss", "--quiet")]


def _furnace_file(tmp_path, text=None):
    path = tmp_path / "two_floors.toml"
    path.write_text(text if text is not None else
                    FURNACE.format(args=", ".join(f'"{a}"' for a in RUN_ARGS)))
    return path


def _furnace(*args):
    return subprocess.run([sys.executable, "-m", "cases.furnace", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, timeout=1800)


@pytest.fixture(scope="module")
def furnace_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("furnace")
    path = _furnace_file(tmp)
    out = tmp / "out"
    proc = _furnace(path, "--out", out)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return path, out, proc.stdout


def _rows(out):
    with open(out / fu.REPORT) as fh:
        return list(csv.DictReader(fh))


def test_the_floors_follow_each_other_and_the_gas_balance(furnace_run):
    """Sweep 0 at the inlet's gas; the converged sweep (1) at the gas the
    balance gives from sweep 0's losses (by hand: bottom-up, each floor
    implicit in its own gas); each floor's loss reference is that gas; the
    blades alternate inward, outward; floor 1 charges floor 0's steady
    discharges with their heat."""
    _, out, stdout = furnace_run
    assert "converged after 1 gas sweep(s) and 2 runs of the floors" in stdout
    rows = _rows(out)
    assert [r["floor"] for r in rows] == ["0", "1"]
    assert [r["inclination"] for r in rows] == ["inward", "outward"]
    assert all(abs(float(r["ledger_closure_relative"])) < 1e-6 for r in rows)
    figure = out / fu.FIGURE
    assert figure.is_file()
    shown = figure.with_suffix(".csv").read_text().splitlines()
    assert len(shown) == 3 and shown[0].startswith("floor,discharge_T_mean_K")
    floors0 = [out / "sweep0" / f"floor{k}" for k in range(2)]
    floors1 = [out / "sweep1" / f"floor{k}" for k in range(2)]
    gas = Gas(0.02, 1000.0, 360.0)
    alpha, solids0 = [], []
    for k, run in enumerate(floors0):
        spec = read_case(run)
        assert spec.conditions.T_ambient_K == pytest.approx(360.0)
        assert spec.geometry["inclination"] == ("inward", "outward")[k]
        assert spec.angle_deg == (45, 90)[k]
        ledger = read_ledger(run / "ledger.txt")
        t = ledger["t_min"] * 60
        loss = (np.interp(t[-1], t, ledger["E_loss_J"]) - np.interp(1.5, t, ledger["E_loss_J"])) \
            / (t[-1] - 1.5)
        alpha.append(spec.alpha_A_W_per_K)
        solids0.append(360.0 + loss / spec.alpha_A_W_per_K)
    assert alpha[0] != alpha[1]                     # Table 2 by angle: 45 and 90 deg
    expected = sweep(np.array(solids0), alpha, gas)
    assert abs(expected[0] - 360.0) > 0.05         # the losses moved the gas
    for k, run in enumerate(floors1):
        assert read_case(run).conditions.T_ambient_K == pytest.approx(expected[k], abs=1e-5)
        assert float(rows[k]["gas_K"]) == pytest.approx(expected[k], abs=1e-9)
    # floor 1 of the final sweep charged from floor 0's steady stream
    stream = read_discharge_log(out / "sweep1" / "floor1_stream.txt")
    upstream = read_discharge_log(floors1[0] / "discharged.txt")
    assert np.all(np.isin(stream.T_mean_K, upstream.T_mean_K[upstream.time_s > 1.5]))
    ledger = read_ledger(floors1[1] / "ledger.txt")
    k = int(ledger["particles_charged"][-1])
    c = p.POM.heat_capacity * read_case(floors1[1]).heat_capacity_factor
    order = np.lexsort((stream.tag, stream.step))
    taken = np.sum((stream.mass_kg * c * (stream.T_mean_K - p.PARTICLE_INITIAL_TEMPERATURE))
                   [order][:k])
    assert ledger["E_charged_J"][-1] == pytest.approx(taken, rel=1e-5)


def test_a_finished_furnace_is_read_not_run_again(furnace_run):
    path, out, _ = furnace_run
    before = (out / fu.REPORT).read_text()
    stamp = (out / "sweep1" / "floor1" / "summary.json").stat().st_mtime
    proc = _furnace(path, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "[furnace] sweep" not in proc.stdout          # no floor ran
    assert (out / fu.REPORT).read_text() == before
    assert (out / "sweep1" / "floor1" / "summary.json").stat().st_mtime == stamp
    other = path.with_name("other.toml")
    other.write_text(path.read_text().replace("inlet_temperature_K = 360.0",
                                              "inlet_temperature_K = 370.0"))
    proc = _furnace(other, "--out", out)
    assert proc.returncode == 1 and "belongs to another furnace" in proc.stderr


#: The same two floors replayed (cases/fed_replay.py), both conveying
#: outward (the fast arm's inward floor of 40 is not steady in 0.15 min):
#: each of sweep 0 coupled until steady and through a 2-revolution window,
#: then replayed; sweep 1 replays their mechanics at its gas temperatures
#: and charges.
REPLAYED_ARGS = RUN_ARGS + ["--particles", "40", "--replay", "--min-revolutions", "2",
                            "--max-revolutions", "3", "--window-revolutions", "2"]


@pytest.fixture(scope="module")
def replayed_furnace(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("furnace_replayed")
    text = FURNACE.format(args=", ".join(f'"{a}"' for a in REPLAYED_ARGS)) \
        .replace("minutes = 0.05", "minutes = 0.15") \
        .replace("steady_from_minutes = 0.025", "steady_from_minutes = 0.075\n"
                 "first_inclination = \"outward\"") \
        .replace("[[floor]]\nangle = 90", "[[floor]]\nangle = 90\ninclination = \"outward\"")
    path = _furnace_file(tmp, text)
    out = tmp / "out"
    proc = _furnace(path, "--out", out, "--jobs", 2)      # both floors' mechanics at once
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out, proc.stdout


def test_replayed_floors_record_their_mechanics_side_by_side(replayed_furnace):
    """With --replay the floors' mechanics are recorded once, both at once
    (--jobs 2), charged at the feed temperature; every sweep, the first
    included, replays them: floor 1 of sweep 0 charges floor 0's stream on
    floor 1's very mechanics (its dumps' positions are the mechanics run's),
    at the stream's heat, not at the feed temperature."""
    out, stdout = replayed_furnace
    assert "2 at once" in stdout
    for k in range(2):
        assert (out / fu.MECHANICS / f"floor{k}" / "summary.json").exists()
        replay = read_case(out / "sweep0" / f"floor{k}").replay
        assert replay.variant_of == str((out / fu.MECHANICS / f"floor{k}").resolve())
    from postprocess.dumps import read_dump
    from postprocess.runfiles import dump_files
    mech, swept = out / fu.MECHANICS / "floor1", out / "sweep0" / "floor1"
    last = dump_files(mech)[-1]
    a = read_dump(last)[0].sorted_by_id()
    b = read_dump(swept / "dump" / last.name)[0].sorted_by_id()
    assert np.array_equal(a["id"], b["id"]) and np.allclose(a["x"], b["x"], rtol=0, atol=1e-12)
    assert read_case(mech).feed.stream is None and read_case(swept).feed.stream
    charged_mech = read_ledger(mech / "ledger.txt")["E_charged_J"][-1]
    charged = read_ledger(swept / "ledger.txt")["E_charged_J"][-1]
    assert abs(charged - charged_mech) > 1e-3 * abs(charged_mech)   # the stream's heat
    assert "[furnace] cost:" in stdout and "mechanics" in stdout.split("[furnace] cost:")[-1]


def test_a_furnace_directory_of_the_old_layout_is_refused(replayed_furnace, tmp_path):
    """Before the mechanics were recorded apart, sweep 0's floors were the
    mechanics: such a directory is refused, not mixed with new mechanics."""
    import dataclasses
    import shutil

    from postprocess.case import write_case
    out, _ = replayed_furnace
    copy = tmp_path / "old"
    shutil.copytree(out, copy)
    assert _furnace(copy / fu.RECORD, "--out", copy).returncode == 0   # moved: still read
    floor = copy / "sweep1" / "floor0"
    spec = read_case(floor)
    write_case(floor, spec.replace(replay=dataclasses.replace(
        spec.replay, variant_of=str(copy / "sweep0" / "floor0"))))
    proc = _furnace(copy / fu.RECORD, "--out", copy)
    assert proc.returncode == 1 and "is not a replay of mechanics/floor0" in proc.stderr, \
        proc.stderr


def test_particles_are_followed_through_the_replayed_furnace(replayed_furnace):
    """Through the furnace: a particle leaving the bottom floor joined it
    from the stream row its join log names; that row carries its residence
    on the floor above (the stream's first pass holds the upstream rows
    themselves, so an upstream particle of the initial bed is known there).
    The time through, by hand, against the report's; the furnace ledger
    closes as the floors' ledgers do, with the streams' resampling named."""
    from postprocess.discharge import read_join_log
    out, stdout = replayed_furnace
    assert "through the furnace (" in stdout and "[furnace] cost: " in stdout
    floor0, floor1 = (out / "sweep1" / f"floor{k}" for k in range(2))
    stream = read_discharge_log(out / "sweep1" / "floor1_stream.txt")
    upstream = read_discharge_log(floor0 / "discharged.txt")
    n_keep = int(np.sum(upstream.time_s > 0.075 * 60))
    joins = read_join_log(floor1 / "join_log.txt")
    row = {(int(t), int(s)): int(r) for t, s, r in zip(joins.tag, joins.step, joins.stream_row)}
    assert joins.stream_row.min() >= 1                       # floor 1 charges from the stream
    assert not read_join_log(floor0 / "join_log.txt").stream_row.any()   # at the feed's T
    log = read_discharge_log(floor1 / "discharged.txt")
    t1 = read_ledger(floor1 / "ledger.txt")["t_min"][-1] * 60
    through, root = [], []
    for j in np.flatnonzero((log.time_s > 0.075 * 60) & (log.time_s <= t1 + 1e-9)):
        if log.step_seen[j] == 0:
            continue
        r = row[(int(log.tag[j]), int(log.step_seen[j]))]
        if stream.step_seen[(r - 1) % n_keep] == 0:
            continue                                         # from floor 0's initial bed
        through.append(stream.residence_s[r - 1] + log.residence_s[j])
        root.append((r - 1) % n_keep)                        # its floor-0 discharge
    assert len(through) >= 10
    table = {r["quantity"]: r for r in csv.DictReader(open(out / fu.RESIDENCE_REPORT))}
    assert float(table["particles"]["through_furnace_s"]) == len(through)
    assert float(table["mean"]["through_furnace_s"]) == pytest.approx(np.mean(through), rel=1e-9)
    # its error with the descendants of one floor-0 discharge as one cluster
    d = np.array(through) - np.mean(through)
    clusters = [d[np.array(root) == c].sum() for c in set(root)]
    assert len(clusters) < len(through)                      # the stream repeats its window
    assert float(table["se_clustered"]["through_furnace_s"]) == pytest.approx(
        np.sqrt(np.sum(np.square(clusters))) / len(d), rel=1e-9)
    floors = _rows(out)
    assert float(table["mean"]["floors_s"]) == pytest.approx(
        sum(float(r["residence_mean_s"]) for r in floors), rel=1e-9)
    assert (out / fu.RESIDENCE_FIGURE).is_file()
    ledger = {r["part"]: float(r["J"]) for r in csv.DictReader(open(out / fu.LEDGER_REPORT))}
    assert abs(ledger["closure_J"]) < 1e-9 * ledger["walls_J"]
    assert ledger["closure_J"] == pytest.approx(ledger["floors_closure_J"], abs=1e-9 * ledger["walls_J"])
    assert ledger["streams_resampled_J"] != 0.0
    assert ledger["charged_top_J"] > 0 and ledger["gone_bottom_J"] > 0


def test_the_steady_stream_by_hand(tmp_path):
    """The rows after the window's start, by (step, tag), repeated with
    steps and joining steps shifted by the span: 3 rows -> 7."""
    log = tmp_path / "discharged.txt"
    state = "0.01 1 2 301.0 302.0"
    log.write_text(f"100 0.003 5 0 0.003 300 299 0.006 {state}\n"
                   f"400 0.012 9 50 0.0105 303 302 0.006 {state}\n"
                   f"300 0.009 7 40 0.0078 302 301 0.006 {state}\n"
                   f"400 0.012 8 60 0.0102 304 303 0.006 {state}\n")
    out = fu.steady_stream(log, 0.005, 7, tmp_path / "stream.txt", 3e-5)
    s = read_discharge_log(out)
    assert len(s) == 7
    assert list(s.tag) == [7, 8, 9, 7, 8, 9, 7]
    assert list(s.step) == [300, 400, 400, 401, 501, 501, 502]
    assert list(s.step_seen) == [40, 60, 50, 141, 161, 151, 242]
    assert s.time_s[3] == pytest.approx(0.009 + 101 * 3e-5)
    assert list(s.T_mean_K) == [301, 303, 302, 301, 303, 302, 301]
    assert np.all(s.state_K == [301.0, 302.0])
    with pytest.raises(fu.FurnaceError, match="no particle discharged after 1 s"):
        fu.steady_stream(log, 1.0, 7, tmp_path / "none.txt", 3e-5)


def test_the_charge_bound_is_the_decks():
    """One insertion at step 0, then every round(1/(R dt)) steps, int(n + u)
    particles each (n = R dt E): 20/s, dt 3e-5 s, 3 s -> E = 1667, 60
    insertions, n = 1.0002: one more with 1.2e-2 expected and 5 sd of
    0.11 on top -> 61; 5/s for 4 min: 1200 insertions, n = 1.00005 ->
    1200 + ceil(0.06 + 1.22) = 1202; for 5 min (the example furnace's
    floor run): 1500 insertions -> 1500 + ceil(0.075 + 1.37) = 1502."""
    from cases.casedir import feed_charge_bound
    assert feed_charge_bound(20.0, 3e-5, 0.05) == 61
    assert feed_charge_bound(5.0, 3e-5, 4.0) == 1202
    assert feed_charge_bound(5.0, 3e-5, 5.0) == 1502
    assert feed_charge_bound(1.0 / (3e-5 * 1000), 3e-5, 0.05) == 100 + 1   # n = 1 exactly
    # a furnace's stream: 10 % more, for a replayed floor's cycle
    spec = fu.read_furnace(REPO / "cases" / "examples" / "furnace_4floors.toml")
    assert spec.minutes == 5.0
    assert fu.stream_rows(spec, 3e-5) == 1502 + 151


@pytest.mark.parametrize("change,message", [
    (("floors = 2", "floors = 0"), "[furnace] floors must be an integer in [1, 20], got 0"),
    (("feed_rate = 20.0", "feed_rate = -1.0"),
     "[furnace] feed_rate must be in (0, 500] particles per second, got -1.0"),
    (("steady_from_minutes = 0.025", "steady_from_minutes = 0.05"),
     "[furnace] steady_from_minutes must be in [0, 0.05) min, got 0.05"),
    (("[[floor]]\nangle = 90", "[[floor]]\nangel = 90"), "floor 1: unknown key angel"),
    (("mass_flow_kg_s = 0.02", "mass_flow_kg_s = 0.0"), "[gas] gas mass_flow_kg_s must be > 0"),
    (("[run]", "[runs]"), "unknown table [runs]"),
    (("minutes = 0.05\n", "minutes = 0.05\nfloor_count = 3\n"), "unknown key [furnace] floor_count"),
    (("minutes = 0.05\n", "minutes = 0.05\nseed = 0\n"),
     "[furnace] seed must be an integer >= 1 (floor k's bed placement: seed + k), got 0"),
    (("max_iterations = 3", "max_iterations = 3.0"),
     "[gas] max_iterations must be an integer >= 1, got 3.0"),
    (("tolerance_K = 50.0", 'tolerance_K = "50"'), "[gas] tolerance_K must be > 0 K, got '50'"),
    (("[[floor]]\nangle = 90", '[[floor]]\nangle = "90"'),
     "floor 1 angle must be a number >= 0 (K, deg, rpm or W/K), got '90'"),
    (("[[floor]]\nangle = 90", "[[floor]]\nangle = 90\nwall_zone_temperatures = [330.0]"),
     "floor 1 wall_zone_temperatures must be four temperatures > 0 K, bottom up"),
    (("args = [", 'args = ["--minutes", "1", '),
     "[run] args must be free of the options the furnace sets itself"),
])
def test_a_bad_furnace_file_is_named(tmp_path, change, message):
    text = _furnace_file(tmp_path).read_text().replace(*change)
    path = _furnace_file(tmp_path, text)
    proc = _furnace(path, "--out", tmp_path / "out")
    assert proc.returncode == 1 and message in proc.stderr, proc.stderr
    assert str(path) in proc.stderr
    assert not (tmp_path / "out").exists()


def test_the_dry_run_prints_the_first_sweep(tmp_path):
    path = _furnace_file(tmp_path)
    proc = _furnace(path, "--out", tmp_path / "out", "--dry-run")
    assert proc.returncode == 0, proc.stderr
    lines = [ln for ln in proc.stdout.splitlines() if "cases.run" in ln]
    assert len(lines) == 2
    assert "--feed-temperature 300" in lines[0] and "--inclination inward" in lines[0]
    assert "--feed-stream" in lines[1] and "--inclination outward" in lines[1]
    assert "--ambient-temperature 360.000000" in lines[1]
    assert "--seed 1 " in lines[0] and "--seed 2 " in lines[1]   # each floor its own bed
    assert not (tmp_path / "out").exists()                 # nothing written


def test_the_dry_run_of_replayed_floors_and_jobs(tmp_path):
    """Replayed floors: the dry run prints every floor's mechanics command,
    each charged at the feed temperature (none waits for the one above), then
    what the first sweep replays; --jobs > 1 needs replayed floors."""
    path = _furnace_file(tmp_path, FURNACE.format(args=", ".join(
        f'"{a}"' for a in RUN_ARGS + ["--replay"])))
    proc = _furnace(path, "--out", tmp_path / "out", "--dry-run", "--jobs", 2)
    assert proc.returncode == 0, proc.stderr
    lines = [ln for ln in proc.stdout.splitlines() if "cases.run" in ln]
    assert len(lines) == 2 and all("--feed-temperature 300" in ln for ln in lines)
    assert all(str(tmp_path / "out" / fu.MECHANICS) in ln for ln in lines)
    assert "then: floor 1 replayed from" in proc.stdout and "floor1_stream.txt" in proc.stdout
    assert not (tmp_path / "out").exists()
    proc = _furnace(_furnace_file(tmp_path), "--out", tmp_path / "out", "--jobs", 2)
    assert proc.returncode == 1 and "--jobs must be 1, or more with replayed floors" in proc.stderr


def test_the_example_furnace_reads():
    """cases/examples/furnace_4floors.toml: four floors, inward and outward
    in turn from the top, 45 and 90 deg, the floors hotter downward."""
    spec = fu.read_furnace(REPO / "cases" / "examples" / "furnace_4floors.toml")
    assert spec.floors == 4 and spec.feed_rate == 5.0
    assert [spec.inclination(k) for k in range(4)] == ["inward", "outward"] * 2
    assert [spec.angle(k) for k in range(4)] == [45, 90, 45, 90]
    floor_T = [o["floor_temperature"] for o in spec.floor_options]
    assert floor_T == sorted(floor_T) and len(set(floor_T)) == 4
