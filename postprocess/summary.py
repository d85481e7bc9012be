"""summary.json of a finished run: the numbers a person looks at first."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from postprocess.dumps import read_dump
from postprocess.ledger import energy_balance, read_ledger


def file_step(f: Path) -> int:
    """The time step in a file name ``<stem>.<step>.<ext>`` (dumps, restart
    files, contact recordings)."""
    return int(f.name.split(".")[1])


def dump_files(out: Path, stem: str = "particles") -> list[Path]:
    """Per-frame dump files ``dump/<stem>.<step>.txt`` of a run, in time order."""
    return sorted((Path(out) / "dump").glob(f"{stem}.*.txt"), key=file_step)


def write_summary(out: str | Path, wall_seconds: float | None = None) -> dict:
    out = Path(out)
    params = json.loads((out / "params.json").read_text())
    frames = [read_dump(f)[0] for f in dump_files(out)]
    dt = params["conditions"]["time_step_s"]
    series = [{"t_min": f.timestep * dt / 60,
               "mean_surface_temperature_K": float(np.mean(f["f_Temp"])),
               "sigma_K": float(np.std(f["f_Temp"])),
               "particles": int(f.natoms)} for f in frames]
    last = frames[-1]
    summary = {
        "case": params["case"],
        "final_time_min": last.timestep * dt / 60,
        "mean_surface_temperature_K": float(np.mean(last["f_Temp"])),
        "sigma_K": float(np.std(last["f_Temp"])),
        "min_K": float(np.min(last["f_Temp"])), "max_K": float(np.max(last["f_Temp"])),
        "particles": int(last.natoms),
        # centre more than 1 mm above resting: not touching the floor
        "particles_off_floor_at_start": int(np.sum(frames[0]["z"] > frames[0]["radius"] + 1e-3)),
        "particles_off_floor": int(np.sum(last["z"] > last["radius"] + 1e-3)),
        "energy_balance": energy_balance(read_ledger(out / "ledger.txt")),
        "series": series,
        "wall_seconds": wall_seconds,
    }
    tmp = out / "summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=2) + "\n")
    tmp.replace(out / "summary.json")
    return summary
