"""A damaged input ends `python -m postprocess` in one line naming the file
(and the key or value), exit status 1, no traceback; every named error of
postprocess is a HearthError and keeps its ValueError."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest

from postprocess.case import GEOMETRY, PARAMS
from postprocess.errors import HearthError
from tests.conftest import REPO

DATA = REPO / "tests" / "data" / "run_beta45"


def cli(*args):
    return subprocess.run([sys.executable, "-m", "postprocess", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True)


def one_line_error(proc, command: str) -> str:
    """The single stderr line of a failed command, checked for its form."""
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"python -m postprocess {command}: error: ")
    return lines[0]


@pytest.fixture
def run(tmp_path):
    out = tmp_path / "run_beta45"
    shutil.copytree(DATA, out)
    return out


def edit_record(run, change):
    path = run / PARAMS
    record = json.loads(path.read_text())
    change(record)
    path.write_text(json.dumps(record, indent=2))


#: A fed floor's record: the charge and where a particle counts as discharged.
FEED = {"rate_per_s": 5.0, "temperature_K": 298.15, "discharge_z_m": 0.01}


def test_named_errors_are_hearth_errors():
    from postprocess.camera import SceneError
    from postprocess.case import CaseRecordError
    from postprocess.continuous import FedRunError
    from postprocess.discharge import DischargeLogError
    from postprocess.dumps import DumpFormatError
    from postprocess.layout import LayoutError
    from postprocess.radiometry import RadiometryError
    from postprocess.rfsa import CameraError
    from postprocess.sphere_cells import CellsError
    from postprocess.tables import TableFormatError
    from postprocess.thermogram import ThermogramError
    for error in (SceneError, FedRunError, DischargeLogError, DumpFormatError, LayoutError,
                  RadiometryError, CameraError, CaseRecordError, CellsError, TableFormatError,
                  ThermogramError):
        assert issubclass(error, HearthError) and issubclass(error, ValueError), error


def test_corrupt_discharge_log(run):
    edit_record(run, lambda p: p.update(feed=FEED))
    log = run / "discharged.txt"
    log.write_text("# step time_s tag step_seen residence_s T_surface_K T_mean_K mass_kg\n"
                   "1000 0.5 7 0 0.5 300.0 299.0 0.004\n"
                   "2000 1.0 8 0 1.0 30O.0 299.5 0.004\n")
    line = one_line_error(cli("continuous", run), "continuous")
    assert f"{log}:3: not a number" in line and "30O.0" in line


def test_not_a_fed_case_is_named(run):
    line = one_line_error(cli("continuous", run), "continuous")
    assert str(run / PARAMS) in line and "not a fed case" in line


def test_wrong_cell_count(run):
    """A run of orientation-resolved particles (cells 4) whose dump has 3
    surface cells, a count the partition does not have: the dump file and the
    count are named."""
    edit_record(run, lambda p: p.update(cells=4))
    dump = run / "dump" / "particles.5000.txt"
    lines = dump.read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    n = int(lines[3])
    extra = [f"f_heat_cells[{c}]" for c in (1, 2, 3)] + [f"f_heat_orientation[{c}]"
                                                        for c in (1, 2, 3, 4)]
    lines[k] += " " + " ".join(extra)
    for i in range(k + 1, k + 1 + n):
        lines[i] += " 300 300 300 1 0 0 0"
    dump.write_text("\n".join(lines) + "\n")
    line = one_line_error(cli("temperatures", run), "temperatures")
    assert str(dump) in line and "3 surface cell columns" in line and "got 3" in line


def test_params_not_json(run):
    path = run / PARAMS
    path.write_text(path.read_text()[:200])
    for command in ("temperatures", "rfsa", "report"):
        line = one_line_error(cli(command, run), command)
        assert f"{path}: not valid JSON" in line


@pytest.mark.parametrize("command", ["temperatures", "rfsa", "thermogram", "energy"])
def test_params_missing_key(run, command):
    edit_record(run, lambda p: p["conditions"].pop("time_step_s"))
    proc = cli(command, run)
    if command == "energy":                 # reads the ledger only
        assert proc.returncode == 0, proc.stderr
        return
    line = one_line_error(proc, command)
    assert str(run / PARAMS) in line and "time_step_s" in line


def test_missing_file_is_one_line(run, tmp_path):
    (run / "ledger.txt").unlink()
    line = one_line_error(cli("energy", run), "energy")
    assert str(run / "ledger.txt") in line
    proc = cli("layers-figure", tmp_path, "--out", tmp_path / "f.png")
    line = one_line_error(proc, "layers-figure")
    assert str(tmp_path / "layers.csv") in line


def test_unreadable_geometry_json_is_named(run):
    path = run / "geometry" / GEOMETRY
    text = path.read_text()
    assert '"floor_diameter": ' in text
    path.write_text("\n".join(line for line in text.splitlines() if '"floor_diameter": ' not in line))
    line = one_line_error(cli("rfsa", run), "rfsa")
    assert str(path) in line and "floor_diameter" in line
