"""The replay pipeline of cases.run on the real deck (fixtures in
tests/cases/conftest.py): coupled until the contact statistics settle, a
recorded window, the replay, and a fully coupled twin for comparison."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from postprocess.case import read_case, write_case
from postprocess.dumps import read_dump
from postprocess.ledger import energy_balance, read_ledger
from postprocess.runfiles import dump_files
from tests.cases.conftest import FAST, P
from tests.conftest import REPO, run_case


def test_stages_and_outputs(replayed):
    params = read_case(replayed).to_dict()
    info = params["replay"]
    assert info["window"] == [2 * P, 3 * P] and info["steady"]
    assert (replayed / "replay" / "window.contacts").is_file()
    log = (replayed / "replay.log").read_text()
    assert "revolution 2: wall conductance changed" in log and "reached step 250000" in log
    steps = [int(f.name.split(".")[1]) for f in dump_files(replayed)]
    assert steps == list(range(0, 5 * P + 1, 12500))       # coupled, then replayed
    frames = {s: read_dump(f)[0] for s, f in zip(steps, dump_files(replayed))}
    assert all(f.natoms == 606 for f in frames.values())
    # the replayed dumps carry positions of the recorded phase: RFSA and top
    # views work; one revolution later the blades are back, and so are the
    # recorded places (rows), taken by particles re-assigned at the window start
    a, b = frames[3 * P + 12500], frames[4 * P + 12500]
    assert np.allclose(a["x"], b["x"]) and np.allclose(a["y"], b["y"])
    assert sorted(a["id"]) == sorted(b["id"]) and not np.array_equal(a["id"], b["id"])
    summary = json.loads((replayed / "summary.json").read_text())
    assert summary["final_time_min"] == pytest.approx(0.125)
    led = read_ledger(replayed / "ledger.txt")
    assert led["step"][-1] == 5 * P and np.all(np.diff(led["step"]) > 0)
    assert np.all(np.diff(led["E_floor_J"]) > 0)             # heat keeps coming in
    assert energy_balance(led)["closure_relative"] < 1e-6


def test_replay_follows_the_coupled_twin(replayed, twin):
    worst = 0.0
    for step in range(3 * P + 12500, 5 * P + 1, 12500):
        T_r = read_dump(replayed / "dump" / f"particles.{step}.txt")[0]["f_Temp"]
        T_c = read_dump(twin / "dump" / f"particles.{step}.txt")[0]["f_Temp"]
        worst = max(worst, abs(T_r.mean() - T_c.mean()))
    rise = T_c.mean() - read_dump(twin / "dump" / f"particles.{3 * P}.txt")[0]["f_Temp"].mean()
    assert rise > 2.0              # heating goes on over the compared time
    assert worst < 0.3             # K, the replay's requirement


def check_stage_progress(stdout: str, name: str, stages: list[str]) -> None:
    """Every stage of a replayed case prints progress lines with the whole
    case's time left, in order, and the time left falls from the first to the
    last line (the start line estimates the whole case)."""
    import re
    first = stdout.splitlines()[0]
    assert first.startswith(f"[{name}] ") and "coupled steps" in first
    assert "then the replay of" in first and "min at the reference machine's rates" in first
    found = [(m.group(1), float(m.group(2))) for m in
             re.finditer(rf"^\[{name}: ([^\]]+)\] t = .* case left ~\s*([\d.]+) min$", stdout, re.M)]
    seen = [stage for stage, _ in found]
    assert [s for s in stages if s in seen] == stages, seen
    order = [seen.index(s) for s in stages]
    assert order == sorted(order), seen
    left = [value for _, value in found]
    assert left[0] > left[-1] and left[-1] < 0.5 * left[0] + 1e-9, left


def test_windows_of_other_beds(tmp_path):
    """--window-realisations 2: a second bed (seed + 1) records the same
    revolutions; the replay cycles both windows; a variant plays them too,
    the matched assignment only its own."""
    out = tmp_path / "beds"
    loud = [a for a in FAST if a != "--quiet"]          # its progress is checked below
    proc = run_case(*loud, "--minutes", "0.1", "--replay", "--min-revolutions", "2",
                    "--window-revolutions", "1", "--steady-tolerance", "0.99",
                    "--pair-tolerance", "0.99", "--window-realisations", "2", "--out", str(out))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    check_stage_progress(proc.stdout, "beds", ["warm-up", "window", "bed 1 of 1", "replay"])
    info = read_case(out).to_dict()["replay"]
    assert info["realisations"] == 2
    assert info["realisation_windows"] == ["replay/realisation1/replay/window.contacts"]
    bed = out / "replay" / "realisation1"
    assert read_case(bed).to_dict()["seed"] == 2
    assert (bed / "replay" / "window.end.state").is_file()
    assert not (bed / "dump").exists() and not (bed / "restart").exists()   # only the recording
    log = (out / "replay.log").read_text()
    assert "--window " + str(bed / "replay" / "window.contacts") in log
    assert "then 2 windows in turn" in log
    # the other bed's mechanics differ from the case's own
    own = (out / "replay" / "window.contacts").read_bytes()
    assert own[:16] == (bed / "replay" / "window.contacts").read_bytes()[:16]
    assert own != (bed / "replay" / "window.contacts").read_bytes()
    for assignment, windows in (("spread", 1), ("matched", 0)):
        variant = tmp_path / f"adiabatic_{assignment}"
        proc = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(out), "--mode",
                               "adiabatic", "--assignment", assignment, "--quiet", "--out",
                               str(variant)], cwd=REPO, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
        assert (variant / "replay.log").read_text().count("--window ") == windows


def test_branched_beds(tmp_path):
    """--branch-revolutions 1: the second bed leaves the case's own state at
    its window start with velocities kicked by 1e-9 m/s, runs one revolution
    and records one: another realisation of the same bed (the same particles
    in other places), replayed after the case's own window."""
    out = tmp_path / "branched"
    loud = [a for a in FAST if a != "--quiet"]
    proc = run_case(*loud, "--minutes", "0.1", "--replay", "--min-revolutions", "2",
                    "--window-revolutions", "1", "--steady-tolerance", "0.99",
                    "--pair-tolerance", "0.99", "--window-realisations", "2",
                    "--branch-revolutions", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    check_stage_progress(proc.stdout, "branched", ["warm-up", "window", "bed 1 of 1", "replay"])
    info = read_case(out).to_dict()["replay"]
    assert info["window"] == [2 * P, 3 * P] and info["branch_revolutions"] == 1
    bed = out / "replay" / "realisation1"
    spec = read_case(bed).to_dict()
    assert spec["seed"] == read_case(out).to_dict()["seed"]          # the same placement
    assert spec["resumed_from"].endswith(f"hearth.{2 * P}.restart")
    assert "random(-1e-09,1e-09,10007)" in (bed / "branch.in").read_text()
    log = (out / "replay.log").read_text()
    assert f"branched at step {2 * P} (kick seed 10007): 1 revolutions, then recording " \
           f"steps {3 * P}..{4 * P}" in log
    # its window, on its own mechanics
    own = (out / "replay" / "window.contacts").read_bytes()
    theirs = (bed / "replay" / "window.contacts").read_bytes()
    assert own[:16] == theirs[:16] and own != theirs
    assert "--window " + str(bed / "replay" / "window.contacts") in log
    bad = run_case(*FAST, "--minutes", "1", "--replay", "--branch-revolutions", "-1",
                   "--out", str(tmp_path / "x"))
    assert bad.returncode == 1 and "--branch-revolutions must be an integer in [0, 100]" \
        in bad.stderr and "got -1" in bad.stderr
    assert not (tmp_path / "x").exists()


def test_replay_options_are_checked(tmp_path):
    for bad, message in ((["--window-revolutions", "0"], "--window-revolutions must be >= 1, got 0"),
                         (["--steady-tolerance", "2"], "--steady-tolerance must be in (0, 1)"),
                         (["--max-revolutions", "1"], "--max-revolutions must be >= --min-revolutions")):
        proc = run_case(*FAST, "--minutes", "1", "--replay", *bad, "--out", str(tmp_path / "x"))
        assert proc.returncode == 1 and message in proc.stderr, proc.stderr
        assert not (tmp_path / "x").exists()
    proc = run_case(*FAST, "--minutes", "1", "--rpm", "100", "--out", str(tmp_path / "x"))
    assert proc.returncode == 1 and "--rpm must be in (0, 60] revolutions per minute, got 100.0" \
        in proc.stderr
    for ranks in ("0", "-2", "65"):
        proc = run_case(*FAST, "--minutes", "1", "--mpi", ranks, "--out", str(tmp_path / "x"))
        assert proc.returncode == 1, proc.stdout
        assert f"--mpi must be an integer number of MPI ranks in [1, 64], got {ranks}" in proc.stderr
        assert not (tmp_path / "x").exists()


def test_study_table_marks_replayed_times(replayed):
    from postprocess.study import study_rows
    rows = study_rows(replayed.parent, times=(0.05, 0.1))     # steps 100000, 200000
    assert [(r.t_min, r.replayed) for r in rows] == [(0.05, False), (0.1, True)]
    T = read_dump(replayed / "dump" / "particles.200000.txt")[0]["f_Temp"]
    assert rows[1].mean_surface_temperature_K == pytest.approx(T.mean(), abs=1e-9)
    assert rows[1].sigma_K == pytest.approx(T.std(), abs=1e-9)
    assert np.isnan(rows[1].paper_sigma_K) and rows[1].mode == "loss"


def test_study_times_split_the_stages(replayed):
    """The record books the warm-up, the window and the replay; the rest of
    the case's wall time is the geometry, the bed and the summary."""
    from postprocess.study import study_times
    info = read_case(replayed).replay
    wall = json.loads((replayed / "summary.json").read_text())["wall_seconds"]
    assert info.warmup_seconds > 0 and info.window_seconds > 0 and info.replay_seconds > 0
    assert info.warmup_seconds + info.window_seconds == pytest.approx(info.coupled_seconds, rel=1e-6)
    times = study_times(replayed.parent)
    assert times["warm-up"] == pytest.approx(info.warmup_seconds)
    assert times["replay"] == pytest.approx(info.replay_seconds)
    assert times["other beds"] == 0.0 and times["variants"] == 0.0
    assert sum(times.values()) == pytest.approx(wall, rel=1e-9)


def test_adiabatic_variant_from_the_recordings(replayed, tmp_path):
    """python -m cases.replay: the same mechanics, no loss term, from t = 0."""
    out = tmp_path / "beta45_adiabatic"
    proc = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(replayed),
                           "--mode", "adiabatic", "--out", str(out), "--quiet"],
                          cwd=REPO, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    params = read_case(out).to_dict()
    assert params["mode"] == "adiabatic" and params["alpha_A_W_per_K"] == 0.0
    assert params["replay"]["recordings"] == ["replay/segment.0.contacts", "replay/window.contacts"]
    assert [f.name for f in dump_files(out)] == [f.name for f in dump_files(replayed)]
    led = read_ledger(out / "ledger.txt")
    assert led["E_loss_J"][-1] == 0.0 and energy_balance(led)["closure_relative"] < 1e-6
    T_a = read_dump(out / "dump" / f"particles.{5 * P}.txt")[0]["f_Temp"].mean()
    T_l = read_dump(replayed / "dump" / f"particles.{5 * P}.txt")[0]["f_Temp"].mean()
    assert T_a > T_l + 1.0                     # no loss: hotter
    bad = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(tmp_path),
                          "--mode", "adiabatic", "--out", str(tmp_path / "x")],
                         cwd=REPO, capture_output=True, text=True)
    assert bad.returncode == 1 and "not a finished replayed case" in bad.stderr
    no_exposure = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(replayed),
                                  "--mode", "loss", "--loss-share", "exposed",
                                  "--out", str(tmp_path / "y")],
                                 cwd=REPO, capture_output=True, text=True)
    assert no_exposure.returncode == 1 and "hold no exposure" in no_exposure.stderr
    assert not (tmp_path / "y").exists()
    no_cells = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(replayed),
                               "--mode", "loss", "--cells", "48", "--out", str(tmp_path / "z")],
                              cwd=REPO, capture_output=True, text=True)
    assert no_cells.returncode == 1 and "its recordings hold no orientations" in no_cells.stderr
    assert not (tmp_path / "z").exists()


def test_flat_blade_ends_variant(replayed, tmp_path):
    """The case runs with curved blade ends (the default): its recordings hold
    the ends' facet group, and --flat-blade-ends replays the same mechanics
    with them flat: more heat through the blades (r_eff 20 mm instead of 6.7
    mm at the ends), the floor's and the shaft's as they were."""
    assert read_case(replayed).blade_ends == "curved"
    out = tmp_path / "beta45_flat_ends"
    proc = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(replayed),
                           "--mode", "loss", "--flat-blade-ends", "--out", str(out), "--quiet"],
                          cwd=REPO, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert read_case(out).blade_ends == "flat"
    flat, curved = read_ledger(out / "ledger.txt"), read_ledger(replayed / "ledger.txt")
    assert curved["E_blades_J"][-1] > 0.1                    # the ends were touched
    assert flat["E_blades_J"][-1] > 1.1 * curved["E_blades_J"][-1]
    assert flat["E_floor_J"][-1] == pytest.approx(curved["E_floor_J"][-1], rel=2e-3)
    flat_case = tmp_path / "flat_case"           # a case run with flat ends
    flat_case.mkdir()
    write_case(flat_case, read_case(replayed).replace(blade_ends="flat"))
    (flat_case / "summary.json").write_text((replayed / "summary.json").read_text())
    again = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(flat_case),
                            "--mode", "loss", "--flat-blade-ends", "--out", str(tmp_path / "x")],
                           cwd=REPO, capture_output=True, text=True)
    assert again.returncode == 1 and "its blades' ends are flat already" in again.stderr


def test_loss_variant_repeats_the_case_and_other_assignments_differ(replayed, tmp_path):
    """python -m cases.replay --mode loss: from t = 0 the recordings give the
    case itself (same contacts, loss term and random draws); with
    --assignment matched the replayed phase differs, the coupled one not."""
    runs = {}
    for assignment in (None, "matched"):
        out = tmp_path / f"beta45_loss_{assignment}"
        extra = ["--assignment", assignment] if assignment else []
        proc = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(replayed),
                               "--mode", "loss", "--out", str(out), "--quiet", *extra],
                              cwd=REPO, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
        runs[assignment] = out
    assert read_case(runs["matched"]).to_dict()["replay"]["assignment"] \
        == "matched"

    def shells(run, step):
        f = read_dump(run / "dump" / f"particles.{step}.txt")[0].sorted_by_id()
        return f["f_Temp"]
    # the deck's dumps carry T to 1e-3 K; the replay's to 1e-12 K
    at_window_end = 3 * P
    assert np.max(np.abs(shells(runs[None], at_window_end) - shells(replayed, at_window_end))) < 6e-4
    assert np.max(np.abs(shells(runs[None], 5 * P) - shells(replayed, 5 * P))) < 1e-6
    assert np.max(np.abs(shells(runs["matched"], at_window_end) -
                         shells(replayed, at_window_end))) < 6e-4
    assert np.max(np.abs(shells(runs["matched"], 5 * P) - shells(replayed, 5 * P))) > 1e-3
    bad = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(replayed),
                          "--mode", "loss", "--assignment", "nearest", "--out", str(tmp_path / "x")],
                         cwd=REPO, capture_output=True, text=True)
    assert bad.returncode == 1 and "--assignment must be one of spread, matched" in bad.stderr
    assert not (tmp_path / "x").exists()


def test_replayed_case_with_cells_and_its_report(tmp_path):
    """Orientation-resolved particles through the whole pipeline:
    the coupled phase and the window record the cells, the replay carries
    them on (its dumps have the surface cells and orientations, and the
    rotations go on), and the report adds the camera-facing curve and figures."""
    from postprocess.temperatures import facing_temperature, surface_temperature
    out = tmp_path / "cells"
    proc = run_case(*FAST, "--minutes", "0.1", "--replay", "--min-revolutions", "2",
                    "--window-revolutions", "1", "--steady-tolerance", "0.99",
                    "--window-realisations", "1",
                    "--pair-tolerance", "0.99", "--cells", "12", "--out", str(out))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    params = read_case(out).to_dict()
    assert params["cells"] == 12 and params["replay"]["window"] == [2 * P, 3 * P]
    files = dump_files(out)
    last = read_dump(files[-1])[0]
    assert last.timestep == 4 * P                           # replayed from 3 P on
    assert "f_heat_cells[109]" in last.columns and "f_heat_cells[120]" in last.columns
    T_face, T_surf = facing_temperature(last), surface_temperature(last)
    assert np.all(np.isfinite(T_face)) and abs(T_face.mean() - T_surf.mean()) < 5.0
    assert T_face.mean() < T_surf.mean()                    # the floor heats the lower sides
    q_mid = read_dump(next(f for f in files if f.name == f"particles.{3 * P}.txt"))[0]
    assert not np.allclose(q_mid.sorted_by_id()["f_heat_orientation[1]"],
                           last.sorted_by_id()["f_heat_orientation[1]"])  # still turning
    led = energy_balance(read_ledger(out / "ledger.txt"))
    assert led["closure_relative"] < 1e-6
    report = run_case_report(out)
    assert report.returncode == 0, report.stdout[-2000:] + report.stderr[-2000:]
    for name in ("distributions_facing.png", "topview_facing_final.png"):
        assert (out / name).is_file(), name
    assert "camera-facing hemispheres: mean" in (out / "summary.txt").read_text()
    header = (out / "temperatures.csv").read_text().splitlines()[0]
    assert header.endswith("facing_mean_temperature_K,facing_sigma_K")
    # the same mechanics by 48 cells (the resolution's effect): from t = 0
    finer = tmp_path / "cells48"
    proc = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(out), "--mode",
                           "loss", "--cells", "48", "--out", str(finer), "--quiet"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert read_case(finer).cells == 48 and "--cells 48" in (finer / "replay.log").read_text()
    again = read_dump(dump_files(finer)[-1])[0]
    assert again.timestep == last.timestep and "f_heat_cells[480]" in again.columns
    assert abs(surface_temperature(again).mean() - T_surf.mean()) > 1e-4   # another resolution
    assert energy_balance(read_ledger(finer / "ledger.txt"))["closure_relative"] < 1e-6
    # ... with the innermost shell one node (--cell-shells): nearly the same answer, not the same
    core = tmp_path / "cells48_core"
    shells = read_case(out).shells
    proc = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(out), "--mode",
                           "loss", "--cells", "48", "--cell-shells", str(shells - 1), "--out",
                           str(core), "--quiet"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert read_case(core).cell_shells == shells - 1
    # its t = 0 dump on its own cells, as its later dumps
    from postprocess.layout import cell_columns
    zero = read_dump(core / "dump" / "particles.0.txt")[0].sorted_by_id()
    later = read_dump(dump_files(core)[-1])[0]
    cols = [c for c in cell_columns(shells, 48, cell_shells=shells - 1).split() if "cells" in c]
    assert all(c in zero.columns and c in later.columns for c in cols)
    source_zero = read_dump(out / "dump" / "particles.0.txt")[0].sorted_by_id()
    assert np.array_equal(zero[cols[0]], source_zero[f"f_heat_cells[{(shells - 1) * 12 + 1}]"])
    assert np.array_equal(zero["x"], source_zero["x"])
    assert f"--cell-shells {shells - 1}" in (core / "replay.log").read_text()
    cored = read_dump(dump_files(core)[-1])[0]
    delta = abs(surface_temperature(cored).mean() - surface_temperature(again).mean())
    assert 0 < delta < 0.01, delta
    assert energy_balance(read_ledger(core / "ledger.txt"))["closure_relative"] < 1e-6
    bad = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(out), "--mode",
                          "loss", "--cell-shells", str(shells + 1), "--out", str(tmp_path / "bad")],
                         capture_output=True, text=True)
    assert bad.returncode == 1 and f"--cell-shells must be in [1, {shells}]" in bad.stderr
    # the resolution's table: fine - coarse at every dump both have
    from cases.validation.cells_hearth import CellsHearthError, resolution_rows
    rows, series = resolution_rows(out, finer)
    assert series.finished and len(rows) == len(dump_files(out))
    assert rows[-1][3] == pytest.approx(surface_temperature(again).mean() - T_surf.mean(),
                                        abs=1e-12)
    assert rows[-1][5] == pytest.approx(facing_temperature(again).mean(), abs=1e-12)
    with pytest.raises(CellsHearthError, match="not two cell counts of one case"):
        resolution_rows(out, out)
    for args, message in ((["--cells", "3"], "--cells must be 1, 2 or 4..10000 surface cells "
                                             "per shell, got 3"),
                          (["--cells", "48", "--radial"], "--cells and --radial exclude each other")):
        bad = subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(out), "--mode",
                              "loss", *args, "--out", str(tmp_path / "bad")],
                             capture_output=True, text=True)
        assert bad.returncode != 0 and message in bad.stderr, bad.stderr


def run_case_report(run):
    return subprocess.run([sys.executable, "-m", "postprocess", "report", str(run)],
                          capture_output=True, text=True)


def test_merged_updates_follow_the_heat_capacity(replayed):
    """The replay's runs of merged updates: MERGED_RUN_SECONDS (0.06 s) of
    recorded updates at the real heat capacity, 20 of 100 steps of 3e-5 s;
    fewer as the heat capacity (and with it every thermal time scale)
    shrinks; none with cells; the fixture case (factor 0.01) plays every
    update, as its record says."""
    from cases.casedir import CaseError
    from cases.replay import default_merged_updates, merged_updates_for
    spec = read_case(replayed)
    assert spec.replay.merged_updates == 1 and spec.heat_capacity_factor == 0.01
    real = spec.replace(heat_capacity_factor=1.0)
    assert spec.every == 100 and spec.time_step_s == pytest.approx(3e-5)
    assert default_merged_updates(real) == 20
    assert default_merged_updates(real.replace(every=50)) == 40
    assert default_merged_updates(real.replace(heat_capacity_factor=0.1)) == 2
    assert default_merged_updates(spec) == 1
    assert merged_updates_for(real, None) == 20 and merged_updates_for(real, 7) == 7
    assert merged_updates_for(real.replace(cells=48), None) == 1
    assert merged_updates_for(real.replace(cells=48), None, radial=True) == 20
    with pytest.raises(CaseError, match=r"--merge-updates must be an integer in \[1, 1000\].*got 0"):
        merged_updates_for(real, 0)


def test_a_variant_stopped_at_a_checkpoint_resumes_exactly(replayed, tmp_path):
    """python -m cases.replay --resume: a variant whose replay stopped (here at
    a checkpoint halfway, by its own logged command with an earlier --until)
    continues from there to the very dumps and ledger of the variant that ran
    through; the checkpoint is gone when it is done."""
    from cases.replay import CHECKPOINT

    def variant(out, *extra):
        return subprocess.run([sys.executable, "-m", "cases.replay", "--from", str(replayed),
                               "--mode", "loss", "--out", str(out), "--quiet", *extra],
                              cwd=REPO, capture_output=True, text=True, timeout=600)
    through, stopped = tmp_path / "through", tmp_path / "stopped"
    for out in (through, stopped):
        proc = variant(out)
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
        assert not (out / CHECKPOINT).exists()
    # stop `stopped` halfway: its own command to an earlier step leaves the checkpoint there
    cmd = (stopped / "replay.log").read_text().splitlines()[0].removeprefix("replaying: ").split()
    until = cmd.index("--until") + 1
    half = int(cmd[until]) // 2 // P * P
    cmd[until] = str(half)
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    assert (stopped / CHECKPOINT).exists()
    (stopped / "summary.json").unlink()
    proc = variant(stopped, "--resume")
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert f"resumed from {stopped / CHECKPOINT} at step {half}" in \
        (stopped / "replay.log").read_text()
    assert not (stopped / CHECKPOINT).exists() and (stopped / "summary.json").exists()
    # its wall time: the earlier part's (carried by the checkpoint) and the resumed one's
    import re
    before = float(re.search(r"after ([\d.]+) s of wall", (stopped / "replay.log").read_text())[1])
    assert before > 0
    assert json.loads((stopped / "summary.json").read_text())["wall_seconds"] > before
    for f in dump_files(through):
        assert (stopped / "dump" / f.name).read_bytes() == f.read_bytes(), f.name
    assert (stopped / "ledger.txt").read_bytes() == (through / "ledger.txt").read_bytes()
    # nothing to resume, or a variant of other arguments
    proc = variant(through, "--resume")
    assert proc.returncode == 1 and "replay.checkpoint is missing" in proc.stderr, proc.stderr
    assert subprocess.run(cmd, capture_output=True).returncode == 0      # stopped again
    proc = variant(stopped, "--resume", "--alpha-A", "1.5")
    assert proc.returncode == 1 and "holds a variant made with other arguments" in proc.stderr
