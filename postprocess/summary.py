"""summary.json of a finished run: the numbers a person looks at first."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from postprocess.case import read_case
from postprocess.dumps import read_dump
from postprocess.ledger import energy_balance, read_ledger
from postprocess.persistence import off_floor

# dump_files and file_step moved to runfiles.py; still importable from here
from postprocess.runfiles import dump_files


def write_summary(out: str | Path, wall_seconds: float | None = None) -> dict:
    out = Path(out)
    spec = read_case(out)
    frames = [read_dump(f)[0] for f in dump_files(out)]
    dt = spec.time_step_s
    series = [{"t_min": f.timestep * dt / 60,
               "mean_surface_temperature_K": float(np.mean(f["f_Temp"])),
               "sigma_K": float(np.std(f["f_Temp"])),
               "particles": int(f.natoms)} for f in frames]
    last = frames[-1]
    summary = {
        "case": spec.case,
        "final_time_min": last.timestep * dt / 60,
        "mean_surface_temperature_K": float(np.mean(last["f_Temp"])),
        "sigma_K": float(np.std(last["f_Temp"])),
        "min_K": float(np.min(last["f_Temp"])), "max_K": float(np.max(last["f_Temp"])),
        "particles": int(last.natoms),
        "particles_off_floor_at_start": int(np.sum(off_floor(frames[0]["z"], frames[0]["radius"]))),
        "particles_off_floor": int(np.sum(off_floor(last["z"], last["radius"]))),
        "energy_balance": energy_balance(read_ledger(out / "ledger.txt")),
        "series": series,
        "wall_seconds": wall_seconds,
    }
    tmp = out / "summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=2) + "\n")
    tmp.replace(out / "summary.json")
    return summary
