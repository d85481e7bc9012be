"""The study table: mean surface temperature and sigma per angle and mode at
the paper's times (10, 15, 30, 100 min), next to the paper's values
(sigma with heat loss, section 4.2; quasi-adiabatic temperature, Table A2)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.case import read_case
from postprocess.dumps import DumpFormatError, read_dump
from postprocess.heat_loss import DATA, TABLE_A2
from postprocess.runfiles import dump_files, file_step
from postprocess.tables import read_table, write_csv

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
        spec = read_case(run)
        dt = spec.time_step_s
        replay = spec.replay
        window_end = replay.window[1] if replay and replay.window else float("inf")
        assignment = (replay.assignment or "matched") if replay else "coupled"
        by_step = {file_step(f): f for f in dump_files(run)}
        for t in times:
            step = round(t * 60 / dt)
            if step not in by_step:
                continue
            T = read_dump(by_step[step])[0]["f_Temp"]
            adiabatic = spec.mode == "adiabatic" and abs(t - 100.0) < 1e-9
            rows.append(StudyRow(
                spec.angle_deg, spec.mode, t, float(np.mean(T)), float(np.std(T)),
                paper_sigma(spec.angle_deg, t) if spec.mode == "loss" else float("nan"),
                paper_adiabatic_temperature(spec.angle_deg) if adiabatic else float("nan"),
                step > window_end, assignment))
    return sorted(rows, key=lambda r: (r.mode, r.assignment, r.angle_deg, r.t_min))


#: The stages a study's wall time is split into (study_times).
TIME_STAGES = ("warm-up", "window", "other beds", "replay", "variants", "other")


def study_times(study_dir: str | Path) -> dict[str, float]:
    """Wall seconds of a study's finished cases by stage, summed over the
    cases: the coupled revolutions before the window, the window, the other
    beds, the loss cases' replays, the replayed variants (adiabatic,
    matched: their whole run), and the rest of the loss cases (geometry,
    bed, summary).  Stages a record does not hold (older cases) count 0."""
    import json
    total = dict.fromkeys(TIME_STAGES, 0.0)
    for run in sorted(Path(study_dir).glob("beta*")):
        summary = run / "summary.json"
        if not summary.exists():
            continue
        wall = json.loads(summary.read_text()).get("wall_seconds") or 0.0
        info = read_case(run).replay
        if info and info.variant_of:
            total["variants"] += wall
            continue
        parts = {"warm-up": info.warmup_seconds, "window": info.window_seconds,
                 "other beds": info.beds_seconds, "replay": info.replay_seconds} if info else {}
        booked = 0.0
        for stage, seconds in parts.items():
            total[stage] += seconds or 0.0
            booked += seconds or 0.0
        total["other"] += max(wall - booked, 0.0)
    return total


def study_table(study_dir: str | Path, out: str | Path | None = None) -> Path:
    """make study's table: STUDY_DIR/study_table.csv (or ``out``), printed as
    a fixed-width table, then its path."""
    rows = study_rows(study_dir)
    if not rows:
        raise DumpFormatError(f"{study_dir}: no finished cases with dumps at 10/15/30/100 min")
    path = Path(out or Path(study_dir) / "study_table.csv")
    write_csv(path, ["angle_deg", "mode", "t_min", "mean_surface_temperature_K", "sigma_K",
                     "paper_sigma_K", "paper_temperature_K", "replayed", "assignment"],
              [(r.angle_deg, r.mode, r.t_min, r.mean_surface_temperature_K, r.sigma_K,
                r.paper_sigma_K, r.paper_temperature_K, int(r.replayed), r.assignment)
               for r in rows])
    print(f"{'mode':>9} {'assignment':>10} {'angle':>5} {'t/min':>6} {'T_mean/K':>9} "
          f"{'sigma/K':>8} {'paper sigma':>11} {'paper T':>8}")
    for r in rows:
        ps = "" if math.isnan(r.paper_sigma_K) else f"{r.paper_sigma_K:.1f}"
        pt = "" if math.isnan(r.paper_temperature_K) else f"{r.paper_temperature_K:.2f}"
        print(f"{r.mode:>9} {r.assignment:>10} {r.angle_deg:5g} {r.t_min:6g} "
              f"{r.mean_surface_temperature_K:9.2f} {r.sigma_K:8.2f} {ps:>11} {pt:>8}")
    times = study_times(study_dir)
    whole = sum(times.values())
    write_csv(path.with_name("study_times.csv"), ["stage", "wall_seconds"], list(times.items()))
    print("wall time of the cases by stage (summed over cases; with make -j2 two run at once): " +
          ", ".join(f"{k} {v / 60:.1f} min" for k, v in times.items()) +
          f"; in all {whole / 60:.1f} min")
    print(path)
    return path
