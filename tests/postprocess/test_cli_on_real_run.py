"""Every postprocess command on the committed dumps of a real short run.

tests/data/run_beta45: `python -m cases.run --angle 45 --mode loss --minutes 0.005
--settle-time 0.2 --dump-seconds 0.15 --thermo-steps 1000` (3 dump frames,
0.3 s of heating); the STL files are rebuilt from its geometry.json.
"""
from __future__ import annotations

import csv
import shutil
import subprocess
import sys

import numpy as np
import pytest

from geometry.build import build_rig
from geometry.rig import RigParameters
from postprocess.case import PARAMS, read_geometry
from postprocess.dumps import read_dump
from tests.conftest import REPO

DATA = REPO / "tests" / "data" / "run_beta45"
SYNTHETIC = REPO / "postprocess" / "data" / "example_measured_curve_SYNTHETIC.csv"


@pytest.fixture
def run(tmp_path):
    out = tmp_path / "run_beta45"
    shutil.copytree(DATA, out)
    meta = read_geometry(out / "geometry")
    params = dict(meta["parameters"])
    params["zone_heights"] = tuple(params["zone_heights"])
    build_rig(RigParameters(**params), out / "geometry")
    return out


def cli(*args):
    return subprocess.run([sys.executable, "-m", "postprocess", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True)


def rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def test_temperatures(run):
    proc = cli("temperatures", run)
    assert proc.returncode == 0, proc.stderr
    r = rows(run / "temperatures.csv")
    assert [float(x["t_min"]) for x in r] == pytest.approx([0, 0.0025, 0.005])
    assert float(r[0]["mean_surface_temperature_K"]) == pytest.approx(298.15)
    assert float(r[-1]["mean_surface_temperature_K"]) > float(r[-1]["volume_mean_temperature_K"])


def test_mean_temperature_of_runs(run, tmp_path):
    other = tmp_path / "other"
    shutil.copytree(run, other)
    proc = cli("mean-temperature", run, other, "--out", tmp_path / "fig9.png")
    assert proc.returncode == 0, proc.stderr
    r = rows(tmp_path / "fig9.csv")
    assert len(r) == 6 and r[0]["label"].startswith("β = 45°")


def test_distributions_and_rfsa(run):
    proc = cli("distributions", run, "--times", 0.005)
    assert proc.returncode == 0, proc.stderr
    assert "sigma" in proc.stdout and (run / "distributions.png").stat().st_size > 10000
    proc = cli("rfsa", run, "--last-revolutions", 0.05)
    assert proc.returncode == 0, proc.stderr
    r = rows(run / "rfsa.csv")
    assert float(r[0]["rfsa_percent_opening_0"]) == 0.0      # FA = FA_0 at t = 0
    assert "FA_0 = 1" in proc.stdout                         # ~18-19 % of the floor visible


def test_rfsa_resolution_converged(run):
    """Halving the pixel changes RFSA by < 0.1 percentage point."""
    from postprocess.rfsa import rfsa_of_run
    coarse = rfsa_of_run(run, 0.0, pixel=5e-4).rfsa_percent
    fine = rfsa_of_run(run, 0.0, pixel=2.5e-4).rfsa_percent
    assert np.max(np.abs(coarse - fine)) < 0.1
    fa0 = rfsa_of_run(run, 0.0, pixel=5e-4)
    # conventions 2: 606 discs of 20 mm leave FA_0 ~ 18-19 % of the floor (blades included)
    assert 0.17 < fa0.fa0_m2 / fa0.floor_area_m2 < 0.20


def test_energy_topview_parity_report(run):
    proc = cli("energy", run)
    assert proc.returncode == 0, proc.stderr
    bal = dict(line.split(",") for line in proc.stdout.splitlines())
    assert float(bal["closure_relative"]) < 1e-6
    proc = cli("topview", run)
    assert proc.returncode == 0, proc.stderr
    proc = cli("parity", run, SYNTHETIC)
    assert proc.returncode == 0, proc.stderr
    assert len(rows(run / "parity.csv")) == 1               # only t = 0 is inside 0.3 s
    proc = cli("report", run)
    assert proc.returncode == 0, proc.stderr
    for f in ("mean_temperature.png", "distributions.png", "rfsa.png", "topview_final.png",
              "summary.txt", "mean_temperature.csv", "thermogram/camera_curves.csv",
              "thermogram/thermogram_t0min.png"):   # the last evaluated frame
        assert (run / f).exists(), f


def test_mechanism(run, tmp_path):
    other = tmp_path / "other"
    shutil.copytree(run, other)
    proc = cli("mechanism", run, "--compare", other)
    assert proc.returncode == 0, proc.stderr
    share = float(proc.stdout.split("(H_g): ")[1].split(" %")[0])
    assert 99.0 < share < 100.0                        # paper: ~99 % through the gas layer
    assert "relative difference 0.0000 %" in proc.stdout


def test_rfsa_table_on_a_sweep(run, tmp_path):
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    shutil.copytree(run, sweep / "beta45")
    proc = cli("rfsa-table", sweep, "--last-revolutions", 0.05)
    assert proc.returncode == 0, proc.stderr
    r = rows(sweep / "rfsa_table.csv")
    assert r[0]["angle_deg"] == "45.0" and r[0]["paper_rfsa_percent"] == "16.8"
    # the arm's first push lifts a few spheres: count them from the dumps here
    # (all dumps: 0.05 revolutions reach back past t = 0)
    off = [100 * np.mean(read_dump(f)[0]["z"] > 1.2 * 0.01)
           for f in (run / "dump").glob("particles.*.txt")]
    assert float(r[0]["off_floor_percent"]) == pytest.approx(np.mean(off), abs=1e-9)
    assert 0 < np.mean(off) < 5
    assert r[0]["camera_height_m"] == ""


def test_rfsa_with_a_camera(run):
    """A camera 1 m up hides more of the packed layer than the straight view."""
    top = cli("rfsa", run)
    cam = cli("rfsa", run, "--camera-height", 1.0, "--out", run / "rfsa_camera.csv")
    assert top.returncode == 0 and cam.returncode == 0, cam.stderr
    fa0 = [float(p.stdout.split("FA_0 = ")[1].split(" %")[0]) for p in (top, cam)]
    assert 18.0 < fa0[0] < 19.0 and fa0[1] < fa0[0] - 2.0
    low = cli("rfsa", run, "--camera-height", 0.1)
    assert low.returncode == 1
    assert "camera_height must be above the highest body" in low.stderr and "got 0.1" in low.stderr


@pytest.mark.parametrize("mutate,message", [
    (lambda d: (d / "dump" / "particles.5000.txt").write_text(
        (d / "dump" / "particles.5000.txt").read_text()[:5000]), "truncated frame"),
    (lambda d: shutil.rmtree(d / "dump"), "no particle dumps"),
    (lambda d: (d / PARAMS).unlink(), f"{PARAMS}: missing"),
])
def test_bad_run_directory_is_named(run, mutate, message):
    mutate(run)
    proc = cli("temperatures", run)
    assert proc.returncode == 1
    assert message in proc.stderr and str(run) in proc.stderr


def test_measured_csv_with_wrong_columns(run, tmp_path):
    bad = tmp_path / "m.csv"
    bad.write_text("t,T\n0,298\n")
    proc = cli("parity", run, bad)
    assert proc.returncode == 1
    assert str(bad) in proc.stderr and "missing column(s) time_s, temperature_K" in proc.stderr


def test_thermogram(run):
    from postprocess.temperatures import surface_temperature
    out = run / "camera"
    proc = cli("thermogram", run, "--resolution", "160x128", "--arm-tolerance", "20",
               "--times", "0", "0.005", "--quiet", "--out", out)
    assert proc.returncode == 0, proc.stderr
    r = rows(out / "camera_curves.csv")
    assert [float(x["t_min"]) for x in r] == pytest.approx([0, 0.0025, 0.005])
    # the arm turns clockwise, 7.2 degrees per 0.15 s
    assert [float(x["arm_angle_deg"]) for x in r] == pytest.approx([0, 352.8, 345.6])
    for x, f in zip(r, sorted((run / "dump").glob("*.txt"), key=lambda f: int(f.name.split(".")[1]))):
        assert float(x["surface_mean_K"]) == pytest.approx(surface_temperature(read_dump(f)[0]).mean())
        assert 0.5 < float(x["visible_fraction"]) <= 1.0
    assert float(r[0]["points_mean_K"]) == pytest.approx(298.15, abs=1e-6)
    for stem in ("thermogram_t0min", "thermogram_t0.005min"):
        assert (out / f"{stem}.png").stat().st_size > 0 and (out / f"{stem}.vti").exists()
        with np.load(out / f"{stem}.npz") as z:
            assert z["reading_K"].shape == (128, 160)
            assert set(np.unique(z["kind"])) >= {1, 2}        # particles and floor in view
    # the default: only frames with the arm where it was at t = 0
    proc = cli("thermogram", run, "--resolution", "160x128", "--quiet", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "1 frames (2 with the arm elsewhere)" in proc.stdout
    assert len(rows(out / "camera_curves.csv")) == 1
    proc = cli("thermogram", run, "--resolution", "160by128")
    assert proc.returncode == 2 and "--resolution must be COLUMNSxROWS" in proc.stderr
    proc = cli("thermogram", run, "--arm-angle", "90", "--quiet")
    assert proc.returncode == 1 and "no dump with the arm within 5 deg of 90 deg" in proc.stderr


def test_camera_figures(run, tmp_path):
    """camera-figures on an evaluated run: the table's largest difference is
    the curves' own (recomputed here), the facing columns empty (radial run)."""
    proc = cli("thermogram", run, "--resolution", "160x128", "--arm-tolerance", "20",
               "--times", "0.005", "--quiet")
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "figures"
    proc = cli("camera-figures", run, "--out", out)
    assert proc.returncode == 0, proc.stderr
    (row,) = rows(out / "camera_deviation.csv")
    curve = rows(run / "thermogram" / "camera_curves.csv")
    d = [float(x["points_mean_K"]) - float(x["surface_mean_K"]) for x in curve]
    k = int(np.argmax(np.abs(d)))
    assert float(row["points_minus_all_largest_K"]) == pytest.approx(d[k])
    assert float(row["points_minus_all_end_K"]) == pytest.approx(d[-1])
    assert row["facing_minus_all_largest_K"] == "nan"
    assert (out / "camera_curves.png").stat().st_size > 0
    proc = cli("camera-figures", tmp_path, "--out", out)
    assert proc.returncode == 1 and "missing (run python -m postprocess thermogram" in proc.stderr
