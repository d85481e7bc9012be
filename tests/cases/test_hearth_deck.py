"""The real hearth deck, briefly: all walls, heat from the floor, ledger closes, resume."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from cases import casedir
from postprocess.case import GEOMETRY, PARAMS, read_case, read_geometry
from postprocess.dumps import read_dump
from postprocess.ledger import energy_balance, read_ledger
from postprocess.runfiles import dump_files
from tests.conftest import REPO, run_case

SHORT = ["--settle-time", "0.02", "--dump-seconds", "0.06", "--vtk-seconds", "0.12",
         "--restart-seconds", "0.06", "--thermo-steps", "1000", "--quiet"]



@pytest.fixture(scope="module")
def short_case(tmp_path_factory):
    out = tmp_path_factory.mktemp("hearth") / "beta45"
    # 0.0025 min = 0.15 s = 5000 steps: a fiftieth of a revolution
    proc = run_case("--angle", "45", "--mode", "loss", "--minutes", "0.0025", "--out", str(out), *SHORT)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return out


def test_heat_arrives_and_ledger_closes(short_case):
    led = read_ledger(short_case / "ledger.txt")
    bal = energy_balance(led)
    # upper bound: all 606 spheres on the floor for 0.15 s with H of one resting
    # sphere (conventions 3: 7.154e-5 + 1.529e-2 W/K) across 343.15 - 298.15 K;
    # the arm's start jostles the layer, so fewer touch at any instant
    bound = 606 * (7.154e-5 + 1.529e-2) * 45.0 * 0.15
    assert 0.6 * bound < led["E_floor_J"][-1] < 1.01 * bound
    assert bal["closure_relative"] < 1e-3
    assert 0.95 < bal["gas_share_of_wall_heat"] < 1.0   # paper: ~99 % through the gas layer
    assert led["E_loss_J"][-1] > 0
    summary = json.loads((short_case / "summary.json").read_text())
    assert summary["particles"] == 606
    assert summary["particles_off_floor_at_start"] == 0      # one settled layer
    assert summary["mean_surface_temperature_K"] > 298.15


def test_outputs_complete(short_case):
    params = read_case(short_case).to_dict()
    assert params["alpha_A_W_per_K"] == 2.66 and params["bed"]["particles"] == 606
    frames = [read_dump(f)[0] for f in dump_files(short_case)]
    assert [f.timestep for f in frames] == [0, 2000, 4000]
    assert all(f.natoms == 606 for f in frames)
    for col in ("x", "radius", "f_Temp", "f_heat_shells[1]", "f_heat_shells[10]"):
        assert col in frames[-1].columns
    assert np.all(frames[-1]["f_Temp"] >= 298.15 - 1e-9)
    assert {"particles_0.vtk", "particles_4000.vtk"} <= \
        {p.name for p in (short_case / "vtk").glob("particles_*.vtk")}
    assert list((short_case / "vtk").glob("mesh_*.vtk"))
    assert (short_case / "geometry" / GEOMETRY).exists()
    # the run read its own copy of the deck, so editing the source cannot derail it
    assert (short_case / "in.hearth").read_text() == (REPO / "cases/hearth/in.hearth").read_text()
    cmd = casedir.deck_command(short_case, read_case(short_case))
    assert cmd[cmd.index("-in") + 1] == str(short_case / "in.hearth")


def test_mesh_walls_are_one_switch_away(short_case, tmp_path):
    """--walls mesh: the same walls, columns and heat as the default fast walls,
    from the same settled bed (the first 5000 steps differ only by the chaos
    of the stirred layer)."""
    out = tmp_path / "beta45_mesh"
    proc = run_case("--angle", "45", "--mode", "loss", "--minutes", "0.0025", "--walls", "mesh",
                    "--out", str(out), *SHORT)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    fast, mesh = read_ledger(short_case / "ledger.txt"), read_ledger(out / "ledger.txt")
    assert list(fast) == list(mesh)
    assert read_case(short_case).to_dict()["walls"] == "fast"
    assert read_case(out).to_dict()["walls"] == "mesh"
    start_fast = read_dump(short_case / "dump" / "particles.0.txt")[0].sorted_by_id()
    start_mesh = read_dump(out / "dump" / "particles.0.txt")[0].sorted_by_id()
    assert np.max(np.abs(start_fast["z"] - start_mesh["z"])) < 1e-6   # settled alike
    assert mesh["E_floor_J"][-1] == pytest.approx(fast["E_floor_J"][-1], rel=0.03)
    assert energy_balance(mesh)["closure_relative"] < 1e-3
    # only the moving meshes are dumped as VTK: the fast deck has the blades only
    assert len(list((out / "vtk").glob("mesh_*.vtk"))) == len(list((short_case / "vtk").glob("mesh_*.vtk")))


def test_resume_continues_from_restart(short_case, tmp_path):
    import shutil
    out = tmp_path / "beta45"
    shutil.copytree(short_case, out)
    # forget the end: resume must start from the last periodic restart file
    (out / "restart" / "hearth.5000.restart").unlink()
    # a case prepared before the analytic walls has no walls.in: it is written on resume
    (out / "geometry" / "walls.in").unlink()
    proc = run_case("--angle", "45", "--mode", "loss", "--minutes", "0.004", "--out", str(out),
                    "--resume", *SHORT)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    led = read_ledger(out / "ledger.txt")
    assert led["step"][-1] == 8000
    assert led["step"][0] == 0                   # rows from before the resume kept
    assert np.all(np.diff(led["step"]) > 0)
    assert led["E_floor_J"][-1] > read_ledger(short_case / "ledger.txt")["E_floor_J"][-1]
    assert energy_balance(led)["closure_relative"] < 1e-3
    assert read_case(out).to_dict()["resumed_from"].endswith("hearth.4000.restart")
    # a run keeps its blade ends (eq. 7 at the rounded ends: curved by default)
    assert read_case(out).blade_ends == "curved"
    assert (out / "geometry" / "blade_ends.facets").is_file()
    proc = run_case("--angle", "45", "--mode", "loss", "--minutes", "0.005", "--out", str(out),
                    "--resume", "--blade-ends", "flat", *SHORT)
    assert proc.returncode != 0
    assert "--blade-ends flat (the option" in proc.stderr and "runs with curved blade ends" in proc.stderr


def test_bad_input_keeps_earlier_results(tmp_path):
    out = tmp_path / "earlier"
    out.mkdir()
    (out / "summary.json").write_text("{}")
    proc = run_case("--angle", "95", "--mode", "loss", "--alpha-A", "1", "--out", str(out))
    assert proc.returncode == 1
    assert (out / "summary.json").exists()


def test_bad_case_options_are_named():
    proc = run_case("--angle", "45", "--mode", "hot", "--minutes", "1")
    assert proc.returncode == 1 and "--mode must be one of adiabatic, loss, got 'hot'" in proc.stderr
    proc = run_case("--angle", "120", "--mode", "loss", "--alpha-A", "1", "--minutes", "1")
    assert proc.returncode == 1 and "--angle must be a blade angle in [0, 90] deg, got 120.0" \
        in proc.stderr
    proc = run_case("--angle", "45", "--minutes", "1", "--rig", "blade_hight=0.1")
    assert proc.returncode == 1 and "--rig expects NAME=VALUE" in proc.stderr and "blade_hight" in proc.stderr
    proc = run_case("--angle", "45", "--minutes", "1", "--rig", "blade_height=-1")
    assert proc.returncode == 1 and "parameter 'blade_height' must be > 0" in proc.stderr


def stop_mid_run(out, *args):
    """Start cases.run, SIGTERM its LIGGGHTS once the heating has begun; (rc, stderr)."""
    import os
    import signal
    import time
    screen = out / "screen.txt"
    before = screen.read_text(errors="replace").count("t_min") if screen.exists() else 0
    proc = subprocess.Popen([sys.executable, "-m", "cases.run", *args, "--out", str(out), *SHORT],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 300
    while time.time() < deadline:
        if screen.exists() and screen.read_text(errors="replace").count("t_min") > before:
            break
        time.sleep(0.5)
    pids = subprocess.run(["pgrep", "-f", f"liggghts-hearth.*{out}"], capture_output=True,
                          text=True).stdout.split()
    assert pids, "LIGGGHTS did not start"
    for pid in pids:
        os.kill(int(pid), signal.SIGTERM)
    _, err = proc.communicate(timeout=300)
    return proc.returncode, err


def test_stopped_run_does_not_look_complete(tmp_path):
    """SIGTERM to LIGGGHTS mid-run: its clean exit must not yield a summary.json."""
    out = tmp_path / "stopped"
    rc, err = stop_mid_run(out, "--angle", "0", "--mode", "adiabatic", "--minutes", "1")
    assert rc != 0
    assert not (out / "summary.json").exists()
    assert "resume with --resume" in err


def test_stopped_extension_of_a_finished_run(short_case, tmp_path):
    """A finished run extended with --resume and stopped: the first run's end
    line in screen.txt must not make the extension look complete."""
    import shutil
    out = tmp_path / "extended"
    shutil.copytree(short_case, out)
    rc, err = stop_mid_run(out, "--angle", "45", "--mode", "loss", "--minutes", "1", "--resume")
    assert rc != 0 and "the run stopped early" in err
    assert not (out / "summary.json").exists()


def test_variants_ride_on_one_mechanical_run(tmp_path):
    """cases/variants.in: the loss variant equals the main instance; H_c alone heats ~1 %."""
    out = tmp_path / "variants"
    proc = run_case("--angle", "45", "--mode", "loss", "--minutes", "0.003", "--out", str(out),
                    "--include", str(REPO / "cases" / "variants.in"), *SHORT)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    main = read_dump(out / "dump" / "particles.6000.txt")[0].sorted_by_id()
    var = read_dump(out / "dump" / "variants.6000.txt")[0].sorted_by_id()
    assert np.max(np.abs(main["f_Temp"] - var["f_heat_loss_shells[10]"])) < 1e-9
    T0 = 298.15
    gas = var["f_heat_gas_shells[10]"].mean() - T0
    solid = var["f_heat_solid_shells[10]"].mean() - T0
    assert gas > 0.02 and 0 < solid < 0.02 * gas      # paper: 99 % through the gas layer
    # quasi-adiabatic heats a little more than with the loss term
    assert var["f_heat_adiabatic_shells[10]"].mean() > var["f_heat_loss_shells[10]"].mean()


@pytest.mark.parametrize("option, value, message", [
    ("--angle", "100", "--angle must be a blade angle in [0, 90] deg, got 100.0"),
    ("--every", "0", "--every must be an integer in [1, 1000000] time steps, got 0"),
    ("--shells", "0", "--shells must be an integer in [1, 1000], got 0"),
    ("--cells", "3", "--cells must be 0 (the radial model), 1, 2 or 4..10000 surface cells per "
                     "shell, got 3"),
    ("--layers", "0", "--layers must be an integer in [1, 10] layers of --particles, got 0"),
    ("--particle-diameter", "0.5", "--particle-diameter must be in [0.002, 0.1] m, got 0.5"),
    ("--particles", "0", "--particles must be an integer in [1, 10000000] per layer, got 0"),
    ("--dump-seconds", "0", "--dump-seconds must be at least one time step (3e-05 s), got 0.0 s"),
    ("--settle-time", "-1", "--settle-time must be >= 0 s, got -1.0"),
    ("--lambda-factor", "0", "--lambda-factor must be > 0"),
    ("--alpha-A", "-1", "--alpha-A must be >= 0 W/K, got -1.0"),
    ("--mpi", "0", "--mpi must be an integer number of MPI ranks in [1, 64], got 0"),
    # more than the floor's bed takes: refused from the placement, before the geometry
    ("--particles", "100000", "--particles: 100000 particles do not fit this floor's bed, "
                              "which takes at most 1226 (613 lattice sites"),
    # a batch floor charges nothing: a feed temperature alone would be ignored
    ("--feed-temperature", "-5", "--feed-temperature -5 K: a batch floor charges nothing"),
])
def test_bad_option_is_refused_before_anything_is_written(tmp_path, option, value, message):
    args = ["--angle", "45", "--mode", "loss", "--minutes", "0.001", *SHORT]
    if option in args:
        args[args.index(option) + 1] = value
    else:
        args += [option, value]
    proc = run_case(*args, "--out", str(tmp_path / "x"))
    assert proc.returncode == 1 and message in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr      # one line, no traceback
    assert not (tmp_path / "x").exists()


def test_a_damaged_record_on_resume_is_one_line_naming_the_file(short_case, tmp_path):
    import shutil
    out = tmp_path / "damaged"
    shutil.copytree(short_case, out)
    record = out / PARAMS
    record.write_text(record.read_text()[:-40])          # cut short: no longer JSON
    proc = run_case("--angle", "45", "--minutes", "1", "--resume", "--out", str(out))
    assert proc.returncode == 1
    assert proc.stderr.strip().splitlines() == [proc.stderr.strip()]
    assert str(record) in proc.stderr and "not valid JSON" in proc.stderr


def short_run_last_frame(tmp_path, *options):
    """A 0.002-minute 45 deg loss case with options: its directory and last dump frame."""
    out = tmp_path / "beta45"
    proc = run_case("--angle", "45", "--mode", "loss", "--minutes", "0.002", *options,
                    "--out", str(out), *SHORT)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return out, read_dump(dump_files(out)[-1])[0]


def test_other_shell_count_dumps_every_shell(tmp_path):
    """--shells 5: the deck's dump holds five shell columns (outputs.in's
    default is overridden by the case), the surface one equal to f_Temp."""
    _, frame = short_run_last_frame(tmp_path, "--shells", "5")
    shells = [c for c in frame.columns if c.startswith("f_heat_shells")]
    assert shells == [f"f_heat_shells[{k}]" for k in range(1, 6)]
    assert np.allclose(frame["f_heat_shells[5]"], frame["f_Temp"], atol=1e-3)
    assert frame["f_Temp"].max() > 298.15 + 1e-3          # heat arrived


def test_cells_case_dumps_the_surface_field_and_the_camera_reads_it(tmp_path):
    """--cells 12: the dump holds the surface cells and the orientation; their
    mean is the surface shell; the thermogram colours the particles by cell."""
    out, frame = short_run_last_frame(tmp_path, "--cells", "12")
    cells = [c for c in frame.columns if c.startswith("f_heat_cells")]
    assert cells == [f"f_heat_cells[{9 * 12 + k}]" for k in range(1, 13)]
    mean = np.mean([frame[c] for c in cells], axis=0)
    assert np.allclose(mean, frame["f_heat_shells[10]"], atol=1e-3)
    assert np.max([frame[c] for c in cells]) > 298.15 + 1e-3          # heat arrived
    from postprocess.camera import Camera
    from postprocess.radiometry import Radiometer
    from postprocess.thermogram import MeasuringPoints, evaluate_run
    ev = evaluate_run(out, Camera(resolution=(160, 128)), Radiometer(), MeasuringPoints(),
                      [0.002], arm_tolerance_deg=360)
    assert all(np.isfinite(r[ev.header.index("facing_surface_mean_K")]) for r in ev.rows)


def test_two_layer_bed_runs_with_every_particle(tmp_path):
    """--layers 2: 1212 particles placed in two layers, counted by the deck's
    check/natoms, heated from the floor, the upper layer above the lower."""
    out, frame = short_run_last_frame(tmp_path, "--layers", "2")
    assert frame.natoms == 1212
    assert read_case(out).to_dict()["bed"]["layers"] == 2
    z = frame["z"]
    assert (z > 0.025).sum() > 500 and (z < 0.0105).sum() > 500
    assert frame["f_Temp"].max() > 298.15 + 1e-3
    proc = subprocess.run([sys.executable, "-m", "postprocess", "layers", str(out)], cwd=REPO,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    import csv
    with open(out / "layers.csv") as f:
        rows = list(csv.DictReader(f))
    last = rows[-1]
    # the floor heats the lower layer first; what the camera sees lies between
    # (0.002 min in, the upper layer has not settled and hides little)
    assert float(last["layer1_K"]) > float(last["layer2_K"])
    assert float(last["layer2_K"]) <= float(last["visible_from_above_K"]) <= float(last["layer1_K"])
    assert float(last["layer2_K"]) < float(last["all_K"]) < float(last["layer1_K"])
    from postprocess.layers import layer_index
    counts = np.bincount(layer_index(frame["z"], frame["radius"]), minlength=2)
    assert counts[0] > 560 and counts[1] > 560
    exposed, visible = int(last["exposed_count"]), int(last["visible_count"])
    assert 0 < int(last["visible_and_exposed_count"]) <= min(exposed, visible) <= 1212
    png = tmp_path / "layers_figure.png"
    proc = subprocess.run([sys.executable, "-m", "postprocess", "layers-figure", str(out),
                           "--out", str(png)], cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    with open(png.with_suffix(".csv")) as f:
        shown = [r for r in csv.DictReader(f) if r["curve"] == "layer 2"]
    assert [float(r["y"]) for r in shown] == pytest.approx([float(r["layer2_K"]) for r in rows])
    with open(png.with_suffix(".csv")) as f:
        beside = [r for r in csv.DictReader(f) if r["panel"] == "every run: all particles"]
    assert {r["curve"] for r in beside} == {out.name}
    assert [float(r["y"]) for r in beside] == pytest.approx([float(r["all_K"]) for r in rows])
    missing = subprocess.run([sys.executable, "-m", "postprocess", "layers-figure", str(tmp_path),
                              "--out", str(png)], cwd=REPO, capture_output=True, text=True)
    assert missing.returncode != 0 and "python -m postprocess layers" in missing.stderr


def test_larger_floor_with_two_arms_and_smaller_particles(tmp_path):
    """A larger rig: an 0.8 m floor, two arms of four blades,
    10 mm spheres; the deck takes the count and diameter, the stiffnesses
    follow the mass (k_n of a pair: 1/8 of the 20 mm pair's, same collision
    time), the floor heats them."""
    from cases import parameters as p
    out, frame = short_run_last_frame(tmp_path, "--rig", "floor_diameter=0.8", "--rig",
                                      "arm_count=2", "--rig", "blade_count=4",
                                      "--particle-diameter", "0.01", "--particles", "3000")
    assert frame.natoms == 3000
    assert np.allclose(frame["radius"], 0.005)
    assert frame["f_Temp"].max() > 298.15 + 1e-3
    k_small = p.pair_spring_dashpot(1, 1, 0.01).k_n
    assert k_small == pytest.approx(p.pair_spring_dashpot(1, 1).k_n / 8, rel=1e-12)
    assert f"{k_small:.10g}" in (out / "materials.in").read_text()
    meta = read_geometry(out)
    assert meta["parameters"]["arm_count"] == 2 and meta["parameters"]["blade_count"] == 4
    r = np.hypot(frame["x"], frame["y"])
    assert r.max() > 0.3                                     # the bed fills the larger floor
