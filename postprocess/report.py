"""The report of one run: every CSV and figure of the other modules for it,
and summary.txt, the few lines a person reads first."""
from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np

from postprocess.case import read_geometry
from postprocess.ledger import energy_balance, read_ledger
from postprocess.rfsa import floor_hidden_by_type, rfsa_of_run_openings
from postprocess.rig import Rig
from postprocess.temperatures import (
    DEFAULT_TIMES,
    distributions_figure,
    load_run,
    temperature_series,
    topview_figure,
    type_temperatures,
    write_temperatures,
)
from postprocess.thermogram import thermogram_of_run


def report(run_dir: str | Path) -> list[str]:
    """temperatures.csv, mean_temperature.png, distributions.png, rfsa.png,
    topview_final.png (with cells also the camera-facing ones), thermogram/
    and RUN/summary.txt; prints every path and the summary, returns its lines.

    The synthetic camera (thermogram/) is evaluated in a second process
    while this one makes the rest: the two are independent and each about
    half of the report's time. summary.txt is written last, after both."""
    run = Path(run_dir)
    # spawn, not fork: the parent may hold VTK's and matplotlib's state
    with ProcessPoolExecutor(1, mp_context=get_context("spawn")) as pool:
        camera = pool.submit(thermogram_of_run, run, quiet=True)
        text = _report_lines(run)
        camera.result()            # its error, if any, is the report's
    (run / "summary.txt").write_text("\n".join(text) + "\n")
    print("\n".join(text))
    return text


def _report_lines(run: Path) -> list[str]:
    """Everything of report() but the camera; returns summary.txt's lines."""
    from postprocess.plots import plot_mean_temperature, plot_rfsa_series
    frames, spec = load_run(run)
    dt, period = spec.time_step_s, spec.rotation_period_s
    rows = temperature_series(frames, dt)
    print(write_temperatures(run / "temperatures.csv", rows, spec))
    t_min = np.array([r.t_min for r in rows])
    curves = {spec.case: (t_min, np.array([r.mean_surface_K for r in rows]))}
    cells = bool(spec.cells)
    if cells:                        # orientation-resolved: what a camera above sees of each
        curves[f"{spec.case}, camera-facing hemispheres"] = (
            t_min, np.array([r.facing_mean_K for r in rows]))
    plot_mean_temperature(curves, run / "mean_temperature.png")
    distributions_figure([run], DEFAULT_TIMES, 0.25)
    if cells:
        distributions_figure([run], DEFAULT_TIMES, 0.25, facing=True)
    res = rfsa_of_run_openings(run, (0.0, 0.002))
    r0, r2 = res[0.0], res[0.002]
    plot_rfsa_series(r0.t_s, {"opening 0 mm": r0.rfsa_percent, "opening 2 mm": r2.rfsa_percent},
                     run / "rfsa.png", period)
    topview_figure(run, None, run / "topview_final.png")
    if cells:
        topview_figure(run, None, run / "topview_facing_final.png", facing=True)
    bal = energy_balance(read_ledger(run / "ledger.txt"))
    last = rows[-1]
    text = [f"case {spec.case}: beta = {spec.angle_deg:g} deg, mode {spec.mode}, "
            f"alpha*A = {spec.alpha_A_W_per_K:g} W/K",
            f"simulated {last.t_min:.2f} min ({last.t_min * 60 / period:.1f} revolutions)",
            f"mean surface temperature {last.mean_surface_K:.3f} K, sigma {last.sigma_K:.3f} K, "
            f"min {last.min_K:.2f} K, max {last.max_K:.2f} K",
            *([f"camera-facing hemispheres: mean {last.facing_mean_K:.3f} K, sigma "
               f"{last.facing_sigma_K:.3f} K (cells {spec.cells})"] if cells else []),
            f"RFSA at the end: {r0.rfsa_percent[-1]:.2f} % (opening 0), "
            f"{r2.rfsa_percent[-1]:.2f} % (opening 2 mm)",
            f"energy: walls in {bal['E_walls_in_J']:.4g} J, loss {bal['E_loss_J']:.4g} J, "
            f"stored {bal['E_stored_J']:.4g} J, closure {bal['closure_relative']:.2e} (relative), "
            f"gas share of wall heat {100 * bal['gas_share_of_wall_heat']:.2f} %",
            "figures: mean_temperature.png, distributions.png, rfsa.png, topview_final.png, "
            + ("distributions_facing.png, topview_facing_final.png, " if cells else "")
            + "thermogram/ (camera images and curves)"]
    text[3:3] = type_temperatures(run, frames, spec)      # a mixture: each type's own
    if spec.bed.types and len(spec.bed.types) > 1:
        last_frame = frames[-1]
        hidden = floor_hidden_by_type(
            Rig.from_geometry(read_geometry(run), period), last_frame["x"], last_frame["y"],
            last_frame["radius"], last_frame["type"].astype(int),
            [t.atom_type for t in spec.bed.types])
        text.insert(3 + len(spec.bed.types), "floor hidden at the end (straight view): " + ", ".join(
            f"type {t.atom_type} {h:.2f} %" for t, h in zip(spec.bed.types, hidden, strict=True)))
    replay = spec.replay
    if replay:
        start, end = replay.window
        text.insert(2, f"fully coupled to {end * dt / 60:.2f} min (steady after revolution "
                       f"{replay.steady_revolution}, window of revolutions "
                       f"{round(start * dt / period)}-{round(end * dt / period)}), then replayed "
                       f"({replay.assignment or 'own'} assignment)")
    return text
