"""postprocess compare: probes read as their instruments read, against a
measured table whose deviations are known exactly; the camera probes are
thermogram's P1-P8; bad probes and tables refused with their names."""
from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from postprocess import compare as cp
from postprocess import probes as pr
from postprocess.case import PARAMS
from postprocess.thermogram import MeasuringPoints, evaluate_run
from tests.conftest import REPO

DATA = REPO / "tests" / "data" / "run_beta45"
PROBES = """
[[probes]]
name = "TC1"
kind = "volume"
x = 0.1
y = 0.0
z = 0.01
radius = 0.02

[[probes]]
name = "TC2"
kind = "volume"
x = -0.1
y = 0.0
z = 0.01
radius = 0.02
quantity = "surface"
"""


def hand_made_run(tmp_path):
    """Three dumps (steps 0, 20000, 40000: 0, 0.01, 0.02 min): inside TC1 two
    particles with every shell at 300 + 100 t_min [K], inside TC2 one with
    its surface shell at 310 + 200 t_min and its core at 290, one far away
    at 350 K (read by neither)."""
    run = tmp_path / "run"
    (run / "dump").mkdir(parents=True)
    shutil.copy(DATA / PARAMS, run)
    shutil.copytree(DATA / "geometry", run / "geometry")
    cols = " ".join(f"f_heat_shells[{k}]" for k in range(1, 11))
    for step in (0, 20000, 40000):
        t = step * 3e-5 / 60
        rows = [(1, 0.105, 0.0, 0.01, [300 + 100 * t] * 10),
                (2, 0.095, 0.005, 0.01, [300 + 100 * t] * 10),
                (3, -0.1, 0.0, 0.01, [290.0] * 9 + [310 + 200 * t]),
                (4, 0.2, 0.15, 0.01, [350.0] * 10)]
        text = (f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n4\nITEM: BOX BOUNDS ff ff ff\n"
                f"-0.3 0.3\n-0.3 0.3\n0 0.2\nITEM: ATOMS id type x y z radius f_Temp {cols}\n")
        for i, x, y, z, shells in rows:
            text += f"{i} 1 {x} {y} {z} 0.01 {shells[-1]} " + " ".join(map(str, shells)) + "\n"
        (run / "dump" / f"particles.{step}.txt").write_text(text)
    return run


def test_volume_probes_against_known_deviations(tmp_path):
    run = hand_made_run(tmp_path)
    probes = tmp_path / "probes.toml"
    probes.write_text(PROBES)
    # measured at 0, 0.3, 0.6, 0.9, 1.2 s: TC1 = simulated + (1, -1, 2, 0, -2) K,
    # TC2 in degC = simulated surface - 0.5 K (a constant bias of +0.5 K)
    t_s = np.array([0.0, 0.3, 0.6, 0.9, 1.2])
    t_min = t_s / 60
    tc1 = 300 + 100 * t_min + np.array([1, -1, 2, 0, -2])
    tc2 = 310 + 200 * t_min - 0.5 - 273.15
    measured = tmp_path / "measured.csv"
    measured.write_text("t_s,TC1_K,TC2_degC\n" + "".join(
        f"{a},{b:.12f},{c:.12f}\n" for a, b, c in zip(t_s, tc1, tc2)))
    path = cp.compare([run], measured, probes, out=tmp_path / "out")
    rows = {r.split(",")[1]: r.split(",") for r in path.read_text().splitlines()[1:]}
    n, bias, rmse, largest, t_largest = (float(v) for v in rows["TC1"][2:])
    assert n == 5 and bias == pytest.approx(0.0, abs=1e-9)
    assert rmse == pytest.approx(math.sqrt(2.0), abs=1e-9)            # sqrt((1+1+4+0+4)/5)
    assert largest == pytest.approx(-2.0, abs=1e-9) and t_largest == pytest.approx(0.01)
    n, bias, rmse, largest, _ = (float(v) for v in rows["TC2"][2:])
    assert bias == pytest.approx(0.5, abs=1e-9) and rmse == pytest.approx(0.5, abs=1e-9)
    n, bias, rmse, largest, _ = (float(v) for v in rows["pooled"][2:])
    assert n == 10 and bias == pytest.approx(0.25, abs=1e-9)
    assert rmse == pytest.approx(math.sqrt((10 + 5 * 0.25) / 10), abs=1e-9)
    for name in ("compare_metrics.png", "compare_curves.png", "compare_parity.png"):
        assert (tmp_path / "out" / name).is_file() and (tmp_path / "out" / name).stat().st_size > 0
    # the volume-mean of TC2's particle is not its surface: quantity matters
    t, v = pr.volume_series(run, [pr.VolumeProbe("m", -0.1, 0.0, 0.01, 0.02, "mean")])
    assert v["m"][0] == pytest.approx(0.271 * 310 + 0.729 * 290, abs=1e-9)   # 1 - 0.9^3


def test_camera_probes_are_thermograms_p1_to_p8():
    from postprocess.camera import CAMERA_RESOLUTION, Camera
    from postprocess.radiometry import POM_EMISSIVITY, REFLECTED_TEMPERATURE, Radiometer
    t, values = pr.camera_series(DATA, pr.paper_camera_probes(), 0.0, 20.0)
    ev = evaluate_run(DATA, Camera(1.0, CAMERA_RESOLUTION),
                      Radiometer(POM_EMISSIVITY, REFLECTED_TEMPERATURE), MeasuringPoints(), (),
                      0.0, 20.0)
    assert len(t) == len(ev.rows) == 3
    for k, name in enumerate(MeasuringPoints().names):
        col = ev.header.index(name)
        assert np.array_equal(values[name], np.array([r[col] for r in ev.rows]), equal_nan=True)
    assert np.nanmax(values["P1"]) > 298.16                # the floor heated them


@pytest.mark.parametrize("text,message", [
    ('[[probes]]\nname = "A"\nkind = "volume"\nx = 0.2\ny = 0.2\nz = 0.01\nradius = 0.01\n',
     "probe 'A': (x, y) = (0.2, 0.2) m lies outside the floor (radius 0.275 m)"),
    ('[[probes]]\nname = "A"\nkind = "camera"\nradius = 0.1\nlead = 15.0\ndisc_radius = 0.005\n',
     "unknown key 'lead' for a camera probe (did you mean 'lead_deg'?)"),
    ('[[probes]]\nname = "A"\nkind = "camera"\nradius = 0.4\nlead_deg = 15.0\n'
     'disc_radius = 0.005\n', "radius must be a number in [0, 0.275] m, got 0.4"),
    ('[[probes]]\nname = "A"\nkind = "pyrometer"\n', "kind must be one of camera, volume"),
])
def test_bad_probes_are_named(tmp_path, text, message):
    f = tmp_path / "p.toml"
    f.write_text(text)
    with pytest.raises(pr.ProbeError) as err:
        pr.read_probes(f, pr.floor_radius_of(DATA))
    assert message in str(err.value)


@pytest.mark.parametrize("text,message", [
    ("time,TC1_K\n0,300\n", "the first column must be the time, t_min or t_s, got 'time'"),
    ("t_min,TC1_F\n0,300\n", "column 'TC1_F' must be PROBE_K or PROBE_degC"),
    ("t_min,TC1_K\n0,300\n0,301\n", "the times must increase"),
    ("t_min,TC1_K\n0,warm\n", "line 2: not a number"),
])
def test_bad_measured_tables_are_named(tmp_path, text, message):
    f = tmp_path / "m.csv"
    f.write_text(text)
    with pytest.raises(cp.MeasuredTableError) as err:
        cp.read_measured(f)
    assert message in str(err.value) and str(f) in str(err.value)


def test_a_measured_column_without_probe_is_refused(tmp_path):
    run = hand_made_run(tmp_path)
    probes = tmp_path / "probes.toml"
    probes.write_text(PROBES)
    m = tmp_path / "m.csv"
    m.write_text("t_min,TC9_K\n0,300\n")
    with pytest.raises(pr.ProbeError, match="column\\(s\\) TC9 name no probe"):
        cp.compare([run], m, probes, out=tmp_path / "out")
    assert not (tmp_path / "out").exists()
