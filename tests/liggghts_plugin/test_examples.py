"""liggghts_plugin/examples/: decks of fix heat/shells outside the hearth, run
from their own folders with their README's command."""
from __future__ import annotations

import subprocess
import sys

import numpy as np

from postprocess.dumps import read_dump
from tests.conftest import REPO

PLATE = REPO / "liggghts_plugin" / "examples" / "plate_heated_bed"


def test_plate_heated_bed_materials_are_current():
    out = subprocess.run([sys.executable, "-m", "cases.materials", str(PLATE / "materials.toml")],
                         cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout == (PLATE / "materials.in").read_text(), \
        "regenerate: python -m cases.materials .../materials.toml --out .../materials.in"


def test_plate_heated_bed_runs_from_its_folder(tmp_path):
    """The README's command, the output sent to tmp_path: the ledger closes,
    all the heat comes from the plate (the side walls are adiabatic, no
    loss) and it climbs the bed layer by layer."""
    command = "../../../build/liggghts-hearth -in in.plate"
    assert command in (PLATE / "README.md").read_text()
    run = subprocess.run(command.split() + ["-var", "out", str(tmp_path)], cwd=PLATE,
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "WARNING" not in run.stdout                     # wall_adiabatic: meant so
    rows = [line.split() for line in run.stdout.splitlines()
            if line.split()[:1] and line.split()[0] == "820000"]
    step, atoms, T, plate, h_c, h_g, stored, closure = (float(v) for v in rows[-1])
    assert atoms == 100 and stored > 100.0                 # J
    assert abs(plate - stored) < 1e-9 * stored and abs(h_c + h_g - plate) < 1e-9 * stored
    assert abs(closure) < 1e-9 * stored and h_g > 10 * h_c   # the gas layer carries it
    f = read_dump(tmp_path / "beads.800000.dump")[0]
    layer = np.floor(f["z"] / 0.0099).astype(int)         # 10 mm beads, four layers
    means = [float(f["f_heat_mean"][layer == k].mean()) for k in range(4)]
    assert means[0] > means[1] > means[2] >= means[3] >= 298.15 - 1e-9
    assert means[0] - 298.15 > 3.0
