"""Measured curves against runs, probe by probe, like with like.

    python -m postprocess compare RUN [RUN ...] --measured MEASURED.csv --probes PROBES.toml \
        [--arm-angle DEG] [--out DIR]

MEASURED.csv holds a time column and one column per probe, the unit in the
header: ``t_min`` or ``t_s``, then ``NAME_K`` or ``NAME_degC`` (NAME a probe
of PROBES.toml, postprocess/probes.py).  Each probe is evaluated in each run
as its instrument reads (camera probes through the synthetic camera with the
arm at --arm-angle, volume probes as the mean over the particles inside),
interpolated linearly in time to the measured times inside the run.  Per
run and probe, and pooled over the probes: bias = mean(simulated −
measured), RMSE, and the largest deviation (signed, with its time).
Writes ``compare_metrics.csv`` and ``.png``, ``compare_curves.png`` (the
overlay) and ``compare_parity.png`` (Fig. 10 style), each PNG with the CSV
of what it shows, in DIR (default: the first run's ``compare/``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.errors import HearthError
from postprocess.probes import (
    RUN_PROBES,
    CameraProbe,
    ProbeError,
    VolumeProbe,
    camera_series,
    floor_radius_of,
    read_probes,
    volume_series,
)
from postprocess.tables import write_csv

KELVIN = 273.15
TIME_UNITS = {"t_min": 1.0, "t_s": 1.0 / 60.0}        # to minutes
TEMPERATURE_UNITS = {"_K": 0.0, "_degC": KELVIN}     # added to reach kelvin


class MeasuredTableError(HearthError, ValueError):
    """A measured table that cannot be read: names the file, the column and the value."""


@dataclass
class Measured:
    t_min: np.ndarray
    temperature_K: dict                # probe name -> readings [K] (NaN: no reading)


def read_measured(path: str | Path) -> Measured:
    """The measured table, converted to minutes and kelvin."""
    path = Path(path)
    try:
        lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    except OSError as exc:
        raise MeasuredTableError(f"{path}: {exc}") from None
    if len(lines) < 2:
        raise MeasuredTableError(f"{path}: needs a header and at least one row")
    header = [h.strip() for h in lines[0].split(",")]
    if header[0] not in TIME_UNITS:
        raise MeasuredTableError(f"{path}: the first column must be the time, "
                                 f"{' or '.join(TIME_UNITS)}, got '{header[0]}'")
    probes = []
    for h in header[1:]:
        unit = next((u for u in TEMPERATURE_UNITS if h.endswith(u)), None)
        if unit is None or len(h) == len(unit):
            raise MeasuredTableError(f"{path}: column '{h}' must be PROBE_K or PROBE_degC")
        probes.append((h[:-len(unit)], TEMPERATURE_UNITS[unit]))
    rows = []
    for n, ln in enumerate(lines[1:], start=2):
        cells = [c.strip() for c in ln.split(",")]
        if len(cells) != len(header):
            raise MeasuredTableError(f"{path}: line {n} has {len(cells)} values, the header "
                                     f"{len(header)}")
        try:
            rows.append([float(c) if c else math.nan for c in cells])
        except ValueError:
            raise MeasuredTableError(f"{path}: line {n}: not a number in {cells}") from None
    a = np.array(rows)
    t = a[:, 0] * TIME_UNITS[header[0]]
    if np.any(np.diff(t) <= 0):
        raise MeasuredTableError(f"{path}: the times must increase")
    return Measured(t, {name: a[:, k + 1] + offset for k, (name, offset) in enumerate(probes)})


@dataclass
class Deviation:
    n: int
    bias: float
    rmse: float
    largest: float          # signed simulated − measured of largest magnitude [K]
    t_largest_min: float


def deviation(t_min: np.ndarray, simulated: np.ndarray, measured: np.ndarray) -> Deviation:
    """Bias, RMSE and the largest deviation of simulated − measured [K] over
    the finite pairs."""
    d = np.asarray(simulated, float) - np.asarray(measured, float)
    ok = np.isfinite(d)
    if not ok.any():
        return Deviation(0, math.nan, math.nan, math.nan, math.nan)
    k = int(np.argmax(np.where(ok, np.abs(d), -1.0)))
    return Deviation(int(ok.sum()), float(d[ok].mean()), float(np.sqrt(np.mean(d[ok] ** 2))),
                     float(d[k]), float(np.asarray(t_min)[k]))


def at_times(t: np.ndarray, v: np.ndarray, t_min: np.ndarray) -> np.ndarray:
    """A reading series (t [min], v [K], NaN where nothing was read) at the
    times t_min: linear between its finite values, NaN outside them."""
    ok = np.isfinite(v)
    at = np.full(len(t_min), math.nan)
    if ok.sum() >= 2:
        inside = (t_min >= t[ok][0] - 1e-9) & (t_min <= t[ok][-1] + 1e-9)
        at[inside] = np.interp(t_min[inside], t[ok], v[ok])
    elif ok.sum() == 1:
        at[np.abs(t_min - t[ok][0]) < 1e-9] = v[ok][0]
    return at


def simulated_at(run: str | Path, probes: list, t_min: np.ndarray, arm_angle_deg: float,
                 arm_tolerance_deg: float | None = None) -> dict:
    """Each probe's simulated reading at the measured times [K] (NaN outside
    the run or where the probe reads nothing)."""
    out = {}
    camera = [p for p in probes if isinstance(p, CameraProbe)]
    volume = [p for p in probes if isinstance(p, VolumeProbe)]
    if camera:
        t, values = camera_series(run, camera, arm_angle_deg, arm_tolerance_deg)
        out.update({p.name: at_times(t, values[p.name], t_min) for p in camera})
    if volume:
        t, values = volume_series(run, volume)
        out.update({p.name: at_times(t, values[p.name], t_min) for p in volume})
    return out


METRIC_COLUMNS = ["run", "probe", "n", "bias_K", "rmse_K", "largest_deviation_K",
                  "t_largest_min"]


def compare(runs: list[str | Path], measured: str | Path, probes_file: str | Path | None,
            arm_angle_deg: float = 0.0, arm_tolerance_deg: float | None = None,
            out: str | Path | None = None) -> Path:
    """The comparison of every run with the measured table; returns the
    metrics CSV (and prints it)."""
    from postprocess.plots import plot_compare_curves, plot_compare_metrics, plot_parity_groups
    runs = [Path(r) for r in runs]
    meas = read_measured(measured)
    if probes_file is None:                 # the probes the first run was given
        probes_file = runs[0] / RUN_PROBES
        if not probes_file.is_file():
            raise ProbeError(f"{probes_file}: missing; give --probes FILE (or run the case with "
                             f"its probes: cases.run --probes, a case file's [[probes]])")
    probes = read_probes(probes_file, floor_radius_of(runs[0]))
    by_name = {p.name: p for p in probes}
    missing = [n for n in meas.temperature_K if n not in by_name]
    if missing:
        raise ProbeError(f"{measured}: column(s) {', '.join(missing)} name no probe of "
                         f"{probes_file} ({', '.join(by_name)})")
    used = [by_name[n] for n in meas.temperature_K]
    rows, curves, parity = [], {}, {}
    for run in runs:
        sim = simulated_at(run, used, meas.t_min, arm_angle_deg, arm_tolerance_deg)
        pooled_s, pooled_m, pooled_t = [], [], []
        for p in used:
            d = deviation(meas.t_min, sim[p.name], meas.temperature_K[p.name])
            rows.append([run.name, p.name, d.n, d.bias, d.rmse, d.largest, d.t_largest_min])
            curves[f"{run.name}: {p.name}"] = (meas.t_min, sim[p.name])
            pooled_s.append(sim[p.name])
            pooled_m.append(meas.temperature_K[p.name])
            pooled_t.append(meas.t_min)
        s, m, t = np.concatenate(pooled_s), np.concatenate(pooled_m), np.concatenate(pooled_t)
        d = deviation(t, s, m)
        rows.append([run.name, "pooled", d.n, d.bias, d.rmse, d.largest, d.t_largest_min])
        parity[run.name] = (m, s)
    for p in used:
        curves[f"measured: {p.name}"] = (meas.t_min, meas.temperature_K[p.name])
    out = Path(out or runs[0] / "compare")
    out.mkdir(parents=True, exist_ok=True)
    path = out / "compare_metrics.csv"
    write_csv(path, METRIC_COLUMNS, rows)
    plot_compare_metrics(rows, out / "compare_metrics.png")
    plot_compare_curves(curves, out / "compare_curves.png")
    plot_parity_groups(parity, out / "compare_parity.png")
    print(",".join(METRIC_COLUMNS))
    for r in rows:
        print(",".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in r))
    print(path)
    return path
