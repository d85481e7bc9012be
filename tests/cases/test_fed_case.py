"""A fed floor through cases.run: the real deck with its opening,
charge and discharge; the ledger and the hold-up monitor on the way."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from cases import parameters as p
from postprocess.case import read_case
from postprocess.discharge import read_discharge_log
from postprocess.ledger import read_ledger
from tests.cases.conftest import FAST
from tests.conftest import REPO, run_case

FEED = 20.0            # particles/s


@pytest.fixture(scope="module")
def fed(tmp_path_factory):
    out = tmp_path_factory.mktemp("fed") / "beta45_fed"
    proc = run_case(*FAST, "--minutes", "0.05", "--feed-rate", str(FEED),
                    "--feed-temperature", "300", "--out", str(out))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out


def test_charge_discharge_and_the_ledger(fed):
    params = read_case(fed).to_dict()
    assert params["feed"] == {"rate_per_s": FEED, "temperature_K": 300.0,
                              "discharge_z_m": -p.PARTICLE_DIAMETER}
    assert params["geometry"]["discharge_gap"] == p.DISCHARGE_GAP
    ledger = read_ledger(fed / "ledger.txt")
    t_s = ledger["t_min"] * 60
    # one particle every 1/FEED s (rounded to whole steps) from the first step on
    assert np.all(np.abs(ledger["particles_charged"] - t_s * FEED) <= 2)
    assert ledger["particles_charged"][-1] >= 55
    log = read_discharge_log(fed / "discharged.txt")
    assert ledger["particles_gone"][-1] > 0
    assert len(log) >= ledger["particles_gone"][-1]          # every one gone was logged first
    # the charged at the feed temperature, relative to the initial 298.15 K
    c = p.sphere_mass() * p.POM.heat_capacity * params["heat_capacity_factor"]
    assert ledger["E_charged_J"][-1] == pytest.approx(ledger["particles_charged"][-1] * c
                                                      * (300.0 - p.PARTICLE_INITIAL_TEMPERATURE),
                                                      rel=1e-5)   # ledger.txt: 6 digits
    stored = ledger["E_stored_J"][-1]
    assert abs(ledger["E_closure_J"][-1]) < 1e-9 * abs(stored) + 1e-9
    gone_initial = log.select(log.step_seen == 0)
    assert np.all(gone_initial.tag <= params["bed"]["particles"])
    proc = subprocess.run([sys.executable, "-m", "postprocess", "continuous", str(fed),
                           "--from-min", "0.01"], cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (fed / "continuous.csv").is_file() and (fed / "holdup.png").is_file()
    assert "Little" not in proc.stderr
    row = dict(zip(*[r.split(",") for r in (fed / "continuous.csv").read_text().split()]))
    rpm = float(FAST[FAST.index("--rpm") + 1])
    assert float(row["rpm"]) == params["conditions"]["rotation_rpm"] == rpm
    assert float(row["feed_rate_per_s"]) == FEED
    table = fed.parent / "sweep.csv"
    proc = subprocess.run([sys.executable, "-m", "postprocess", "continuous-table", str(fed),
                           str(fed), "--out", str(table)], cwd=REPO, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    lines = table.read_text().splitlines()
    assert len(lines) == 3 and lines[1] == lines[2] and lines[0].startswith("case,angle_deg")
    figure = fed.parent / "sweep_figure.csv"           # the figure's data, beside its PNG
    assert figure.with_suffix(".png").is_file()
    panels = {line.split(",")[0] for line in figure.read_text().splitlines()[1:]}
    assert panels == {"hold-up", "residence", "discharge"}


@pytest.mark.parametrize("args,message", [
    (["--feed-rate", "-1"], "--feed-rate must be in [0, 500] particles per second (0: batch), got -1"),
    (["--feed-rate", "2", "--replay", "--cells", "12"], "the fed floor's replay is radial only"),
    (["--feed-rate", "2", "--rig", "discharge_gap=0.015"],
     "--rig discharge_gap must be wider than a particle (0.02 m), got 0.015 m"),
    (["--rig", "discharge_gap=0.03"], "--rig discharge_gap > 0 opens the floor: give --feed-rate"),
])
def test_fed_options_are_checked(tmp_path, args, message):
    proc = run_case(*FAST, "--minutes", "0.01", *args, "--out", str(tmp_path / "x"))
    assert proc.returncode == 1 and message in proc.stderr, proc.stderr


def _stream_rows(log):
    """The rows in the order fix heat/shells takes them: by (step, tag)."""
    return log.select(np.lexsort((log.tag, log.step)))


def test_a_second_floor_charges_what_the_first_discharged(fed, tmp_path):
    """--feed-stream: floor 2 charges floor 1's discharged particles with
    their states. The record names the stream and no feed temperature, the
    case keeps a copy, and the heat charged is the content of the first
    rows taken (m c (T_mean - T_0) each, by hand from the log), not that of
    particles at the initial temperature."""
    source = fed / "discharged.txt"
    rate = 5.0
    out = tmp_path / "floor2"
    proc = run_case(*FAST, "--minutes", "0.02", "--feed-rate", str(rate),
                    "--feed-stream", str(source), "--out", str(out))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    feed = read_case(out).to_dict()["feed"]
    assert feed["stream"] == str(source.resolve()) and feed["temperature_K"] is None
    assert (out / "feed_stream.txt").read_bytes() == source.read_bytes()
    ledger = read_ledger(out / "ledger.txt")
    k = int(ledger["particles_charged"][-1])
    assert k >= 6
    rows = _stream_rows(read_discharge_log(source))
    c = p.POM.heat_capacity * read_case(out).heat_capacity_factor
    taken = np.sum(rows.mass_kg[:k] * c * (rows.T_mean_K[:k] - p.PARTICLE_INITIAL_TEMPERATURE))
    assert taken > 0.0
    assert ledger["E_charged_J"][-1] == pytest.approx(taken, rel=1e-5)    # ledger.txt: 6 digits
    assert abs(ledger["E_closure_J"][-1]) < 1e-9 * abs(ledger["E_stored_J"][-1]) + 1e-9


def test_a_feed_stream_is_checked_before_anything_is_written(fed, tmp_path):
    source = str(fed / "discharged.txt")
    n = len(read_discharge_log(source))
    old = tmp_path / "old.txt"                              # a log of an older build: no states
    old.write_text("1000 0.03 7 0 0.03 300.5 300.1 0.0059\n")
    for args, message in [
        (["--feed-stream", source], "a batch floor charges nothing; give --feed-rate too"),
        (["--feed-rate", "5", "--feed-stream", source, "--feed-temperature", "310"],
         "the stream sets every charged particle's state; give one of the two"),
        (["--feed-rate", "500", "--feed-stream", source],
         f"{n} particles discharged, the run charges"),
        (["--feed-rate", "5", "--feed-stream", str(old)], "a log without the particles' states"),
        (["--feed-rate", "5", "--feed-stream", str(tmp_path / "none.txt")],
         "no such discharge log"),
    ]:
        out = tmp_path / "x"
        proc = run_case(*FAST, "--minutes", "0.02", *args, "--out", str(out))
        assert proc.returncode == 1 and message in proc.stderr, (args, proc.stderr)
        assert not out.exists()
