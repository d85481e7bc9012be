"""The study table: mean surface temperature and sigma per angle and mode at
the paper's times (10, 15, 30, 100 min), next to the paper's values
(sigma with heat loss, section 4.2; quasi-adiabatic temperature, Table A2)."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.dumps import read_dump
from postprocess.heat_loss import DATA, TABLE_A2, read_table
from postprocess.summary import dump_files, file_step

PAPER_SIGMA = DATA / "paper_sigma.csv"
STUDY_TIMES_MIN = (10.0, 15.0, 30.0, 100.0)


@dataclass(frozen=True)
class StudyRow:
    angle_deg: float
    mode: str
    t_min: float
    mean_surface_temperature_K: float
    sigma_K: float
    paper_sigma_K: float          # nan where the paper gives none
    paper_temperature_K: float    # Table A2, adiabatic at 100 min; else nan
    replayed: bool                # this time lies in the replayed phase
    assignment: str = "coupled"   # the replay's assignment of particles to histories


def paper_sigma(angle: float, t_min: float) -> float:
    table = read_table(PAPER_SIGMA, ["time_min", "sigma_0_K", "sigma_45_K", "sigma_90_K"])
    col = {0.0: "sigma_0_K", 45.0: "sigma_45_K", 90.0: "sigma_90_K"}.get(float(angle))
    hit = np.flatnonzero(np.abs(table["time_min"] - t_min) < 1e-9)
    return float(table[col][hit[0]]) if col and len(hit) else float("nan")


def paper_adiabatic_temperature(angle: float) -> float:
    table = read_table(TABLE_A2, ["angle_deg", "final_temperature_adiabatic_K"])
    hit = np.flatnonzero(np.abs(table["angle_deg"] - angle) < 1e-9)
    return float(table["final_temperature_adiabatic_K"][hit[0]]) if len(hit) else float("nan")


def study_rows(study_dir: str | Path, times=STUDY_TIMES_MIN) -> list[StudyRow]:
    """One row per finished case (summary.json) and time present in its dumps."""
    rows = []
    for run in sorted(Path(study_dir).glob("beta*")):
        if not (run / "summary.json").exists():
            continue
        params = json.loads((run / "params.json").read_text())
        dt = params["conditions"]["time_step_s"]
        replay = params.get("replay") or {}
        window_end = replay.get("window", [0, float("inf")])[1]
        assignment = replay.get("assignment", "matched") if replay else "coupled"
        by_step = {file_step(f): f for f in dump_files(run)}
        for t in times:
            step = round(t * 60 / dt)
            if step not in by_step:
                continue
            T = read_dump(by_step[step])[0]["f_Temp"]
            adiabatic = params["mode"] == "adiabatic" and abs(t - 100.0) < 1e-9
            rows.append(StudyRow(
                params["angle_deg"], params["mode"], t, float(np.mean(T)), float(np.std(T)),
                paper_sigma(params["angle_deg"], t) if params["mode"] == "loss" else float("nan"),
                paper_adiabatic_temperature(params["angle_deg"]) if adiabatic else float("nan"),
                step > window_end, assignment))
    return sorted(rows, key=lambda r: (r.mode, r.assignment, r.angle_deg, r.t_min))
