"""Temperature statistics of a run: the paper's Fig. 9 and Fig. 12 quantities."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.case import PARAMS, CaseSpec, is_case, read_case
from postprocess.dumps import DumpFormatError, DumpFrame, read_dump
from postprocess.rig import rotation_sign
from postprocess.runfiles import dump_files, file_step
from postprocess.tables import differences, read_table, write_csv

SURFACE = "f_Temp"
#: The paper's evaluation times [min] (Fig. 12, section 4.2).
DEFAULT_TIMES = [10.0, 15.0, 30.0, 100.0]


def shell_columns(frame: DumpFrame) -> list[str]:
    cols = sorted((c for c in frame.columns if c.startswith("f_heat_shells[")),
                  key=lambda c: int(c.split("[")[1].rstrip("]")))
    return cols


def surface_temperature(frame: DumpFrame) -> np.ndarray:
    """Outermost-shell temperature of every particle [K]."""
    if SURFACE in frame.columns:
        return frame[SURFACE]
    cols = shell_columns(frame)
    if not cols:
        raise DumpFormatError(f"{frame.where} has no temperatures "
                              f"(needs {SURFACE} or f_heat_shells[k])")
    return frame[cols[-1]]


def has_cells(frame: DumpFrame) -> bool:
    """Whether the dump has an orientation-resolved surface (fix heat/shells ... cells C)."""
    from postprocess.sphere_cells import surface_field
    return surface_field(frame) is not None


def _facing_or_none(frame: DumpFrame) -> np.ndarray | None:
    from postprocess.sphere_cells import surface_field, upward_mean
    field = surface_field(frame)
    return None if field is None else upward_mean(field.cells, field.orientation,
                                                  field.temperatures)


def facing_temperature(frame: DumpFrame) -> np.ndarray:
    """Camera-facing temperature of every particle [K]: the mean over the
    surface cells whose centroid points upwards in space (the hemisphere a
    camera above the floor sees), from the dumped surface cells and
    orientation (read as the camera reads them, sphere_cells.surface_field)."""
    T = _facing_or_none(frame)
    if T is None:
        raise DumpFormatError(f"{frame.where} has no surface cells and "
                              f"orientations (f_heat_cells[..], f_heat_orientation[1..4]): "
                              f"the camera-facing temperature needs a run with --cells")
    return T


def volume_mean_temperature(frame: DumpFrame) -> np.ndarray:
    """Volume-weighted mean over each particle's shells [K] (equal-thickness shells)."""
    cols = shell_columns(frame)
    if not cols:
        raise DumpFormatError(f"{frame.where} has no shell temperatures")
    n = len(cols)
    k = np.arange(n)
    w = ((k + 1) ** 3 - k ** 3) / n ** 3
    return np.sum([w[i] * frame[c] for i, c in enumerate(cols)], axis=0)


@dataclass
class TemperatureRow:
    t_min: float
    mean_surface_K: float
    volume_mean_K: float
    min_K: float
    max_K: float
    sigma_K: float
    facing_mean_K: float = float("nan")    # with cells: the camera-facing hemispheres
    facing_sigma_K: float = float("nan")


def temperature_series(frames: list[DumpFrame], dt: float,
                       atom_type: int | None = None) -> list[TemperatureRow]:
    """Per frame the statistics of every particle, or of those of
    ``atom_type`` (a mixture's type)."""
    rows = []
    for f in frames:
        sel = slice(None) if atom_type is None else f["type"] == atom_type
        ts = surface_temperature(f)[sel]
        if ts.size == 0:
            raise DumpFormatError(f"{f.where}: no particle of atom type {atom_type}")
        vm = volume_mean_temperature(f)[sel] if shell_columns(f) else ts
        row = TemperatureRow(f.timestep * dt / 60, float(ts.mean()), float(vm.mean()),
                             float(ts.min()), float(ts.max()), float(ts.std()))
        tf = _facing_or_none(f)
        if tf is not None:
            tf = tf[sel]
            row.facing_mean_K, row.facing_sigma_K = float(tf.mean()), float(tf.std())
        rows.append(row)
    return rows


def frequency_distribution(temps: np.ndarray, bin_width: float = 0.5,
                           lo: float | None = None, hi: float | None = None):
    """Probability density [1/K] on bins of ``bin_width`` K: (centres, density)."""
    lo = np.floor(temps.min() / bin_width) * bin_width if lo is None else lo
    hi = np.ceil(temps.max() / bin_width) * bin_width + bin_width if hi is None else hi
    edges = np.arange(lo, hi + 0.5 * bin_width, bin_width)
    density, edges = np.histogram(temps, bins=edges, density=True)
    return 0.5 * (edges[:-1] + edges[1:]), density


def count_peaks(density: np.ndarray, min_prominence: float = 0.2) -> int:
    """Number of peaks in a (lightly smoothed) density: 2 means bimodal.

    A peak counts if it stands above the lowest point between it and any
    higher peak by ``min_prominence`` times the highest peak.
    """
    d = np.convolve(density, [0.25, 0.5, 0.25], mode="same")
    top = d.max()
    if top <= 0:
        return 0
    peaks = [i for i in range(len(d)) if d[i] > 0 and (i == 0 or d[i] > d[i - 1])
             and (i == len(d) - 1 or d[i] >= d[i + 1])]
    kept = 0
    for i in peaks:
        higher = [j for j in peaks if d[j] > d[i] or (d[j] == d[i] and j < i)]
        if not higher:
            kept += 1
            continue
        valley = min(d[min(i, j):max(i, j) + 1].min() for j in higher)
        if d[i] - valley >= min_prominence * top:
            kept += 1
    return kept


def run_dump_files(run_dir: str | Path) -> tuple[list[Path], CaseSpec]:
    """The run's particle dump files in time order (none read) and its record."""
    run_dir = Path(run_dir)
    if not is_case(run_dir):
        raise DumpFormatError(f"{run_dir / PARAMS}: missing (not a run directory)")
    files = dump_files(run_dir)
    if not files:
        raise DumpFormatError(f"{run_dir / 'dump'}: no particle dumps")
    return files, read_case(run_dir)


def load_run(run_dir: str | Path) -> tuple[list[DumpFrame], CaseSpec]:
    """The run's particle dumps in time order and its record."""
    files, spec = run_dump_files(run_dir)
    return [read_dump(f)[0] for f in files], spec


def nearest_frames(frames: list[DumpFrame], dt: float, times_min) -> list[DumpFrame]:
    """The frame nearest each of ``times_min`` within the run; a run shorter
    than all of them: its last frame."""
    t = np.array([f.timestep * dt / 60 for f in frames])
    picked = []
    for tm in times_min:
        if tm <= t[-1] + 1e-9:
            picked.append(frames[int(np.argmin(np.abs(t - tm)))])
    if not picked:                      # a short run: its last frame
        picked.append(frames[-1])
    return picked


def write_temperatures(out: Path, rows: list[TemperatureRow], spec: CaseSpec) -> Path:
    """temperatures.csv of a run's temperature_series rows."""
    header = ["t_min", "mean_surface_temperature_K", "volume_mean_temperature_K",
              "min_K", "max_K", "sigma_K"]
    values = [[r.t_min, r.mean_surface_K, r.volume_mean_K, r.min_K, r.max_K, r.sigma_K]
              for r in rows]
    if spec.cells:          # orientation-resolved: the camera-facing hemispheres too
        header += ["facing_mean_temperature_K", "facing_sigma_K"]
        values = [v + [r.facing_mean_K, r.facing_sigma_K] for v, r in zip(values, rows)]
    write_csv(out, header, values)
    return out


def type_temperatures(run: Path, frames: list[DumpFrame], spec: CaseSpec) -> list[str]:
    """A mixture's RUN/temperatures_type<T>.csv per particle type (as
    temperatures.csv, of that type's particles); returns the summary line of
    each type at the last frame (none for one type)."""
    from postprocess.persistence import off_floor_percent
    lines = []
    last = frames[-1]
    for t in spec.bed.types or []:
        rows = temperature_series(frames, spec.time_step_s, t.atom_type)
        name = f"temperatures_type{t.atom_type}.csv"
        print(write_temperatures(Path(run) / name, rows, spec))
        own = last["type"] == t.atom_type
        lines.append(f"type {t.atom_type} ({t.count} {t.material}, {t.diameter_m * 1e3:g} mm): "
                     f"mean surface temperature {rows[-1].mean_surface_K:.3f} K, sigma "
                     f"{rows[-1].sigma_K:.3f} K, volume mean {rows[-1].volume_mean_K:.3f} K, "
                     f"{off_floor_percent(last['z'][own], last['radius'][own]):.1f} % off the "
                     f"floor ({name})")
    return lines


def temperatures_csv(run: str | Path, out: str | Path | None = None) -> Path:
    """Mean, volume mean, min, max and sigma over time: RUN/temperatures.csv
    (or ``out``); prints its path."""
    frames, spec = load_run(run)
    rows = temperature_series(frames, spec.time_step_s)
    path = write_temperatures(Path(out or Path(run) / "temperatures.csv"), rows, spec)
    print(path)
    return path


def mean_temperature_figure(runs, out: str | Path | None = None) -> Path:
    """Fig. 9 style: the mean surface temperature of several runs over time
    (default RUNS[0]/mean_temperature.png); prints its path."""
    from postprocess.plots import plot_mean_temperature
    series = {}
    for run in runs:
        frames, spec = load_run(run)
        rows = temperature_series(frames, spec.time_step_s)
        label = f"β = {spec.angle_deg:g}°, {spec.mode}"
        if label in series:
            label += f" ({Path(run).name})"
        series[label] = (np.array([r.t_min for r in rows]), np.array([r.mean_surface_K for r in rows]))
    path = Path(out or Path(runs[0]) / "mean_temperature.png")
    plot_mean_temperature(series, path)
    print(path)
    return path


def distributions_figure(runs, times=DEFAULT_TIMES, bin_width: float = 0.25,
                         out: str | Path | None = None, facing: bool = False) -> Path:
    """Fig. 12 style: frequency distributions of several runs at ``times``
    [min], of the surface or (``facing``) camera-facing temperature (a
    mixture: the bed's and each type's); prints sigma and the peak count of
    each, then the figure's path."""
    from postprocess.plots import plot_distributions
    dists = {}
    temperature = facing_temperature if facing else surface_temperature
    for run in runs:
        frames, spec = load_run(run)
        dt = spec.time_step_s
        groups = {spec.case: None}
        for t in spec.bed.types if spec.bed.types and len(spec.bed.types) > 1 else []:
            groups[f"{spec.case}, type {t.atom_type} ({t.material}, "
                   f"{t.diameter_m * 1e3:g} mm)"] = t.atom_type
        for label, atom_type in groups.items():
            entries = []
            for f in nearest_frames(frames, dt, times):
                T = temperature(f)
                if atom_type is not None:
                    T = T[f["type"] == atom_type]
                c, d = frequency_distribution(T, bin_width)
                entries.append((round(f.timestep * dt / 60, 3), c, d, float(T.std())))
                print(f"{label}: t = {f.timestep * dt / 60:.2f} min, sigma = {T.std():.3f} K, "
                      f"peaks = {count_peaks(d)} (bins {bin_width} K)")
            dists[label] = entries
    path = Path(out or Path(runs[0]) / ("distributions_facing.png" if facing
                                        else "distributions.png"))
    plot_distributions(dists, path)
    print(path)
    return path


def parity_figure(run: str | Path, measured: str | Path, out: str | Path | None = None) -> Path:
    """Fig. 10 style: simulated over measured mean temperature (CSV
    time_s,temperature_K) at the measured times within the run; prints its path."""
    from postprocess.plots import plot_parity
    meas = read_table(measured, ["time_s", "temperature_K"])
    frames, spec = load_run(run)
    rows = temperature_series(frames, spec.time_step_s)
    t_sim = np.array([r.t_min * 60 for r in rows])
    T_sim = np.array([r.mean_surface_K for r in rows])
    keep = meas["time_s"] <= t_sim[-1]
    sim_at = np.interp(meas["time_s"][keep], t_sim, T_sim)
    path = Path(out or Path(run) / "parity.png")
    plot_parity(sim_at, meas["temperature_K"][keep], path, f"{spec.case} vs {Path(measured).name}")
    print(path)
    return path


def subcycling_table(run: str | Path) -> float:
    """Mean and sigma of the surface temperature of every thermal instance of
    cases/subcycling.in, printed as CSV against the instance updated every
    step; returns the largest difference of fix heat's [K]."""
    run = Path(run)
    files = dump_files(run, "subcycling")
    if not files:
        raise DumpFormatError(f"{run / 'dump'}: no subcycling.*.txt (run with --include cases/subcycling.in)")
    spec = read_case(run)
    dt = spec.time_step_s
    cols = {"f_heat_e1_shells": "every 1", "f_heat_e10_shells": "every 10",
            "f_Temp": f"every {spec.every} (fix heat)", "f_heat_e1000_shells": "every 1000"}
    print("t_s,instance,mean_K,sigma_K,mean_minus_every1_K,sigma_minus_every1_K")
    worst = 0.0
    for f in files:
        fr = read_dump(f)[0]
        ref = next(c for c in fr.columns if c.startswith("f_heat_e1_shells"))
        m0, s0 = fr[ref].mean(), fr[ref].std()
        for c in fr.columns:
            if c == "id":
                continue
            name = next((v for k, v in cols.items() if c.startswith(k)), c)
            m, s = fr[c].mean(), fr[c].std()
            print(f"{fr.timestep * dt:.3f},{name},{m:.5f},{s:.5f},{m - m0:+.5f},{s - s0:+.5f}")
            if c == "f_Temp":
                worst = max(worst, abs(m - m0), abs(s - s0))
    print(f"# largest |difference| of fix heat (every {spec.every}) from every 1: {worst:.5f} K")
    return worst


#: What ``runs_against`` compares: the bed's mean surface temperature, its
#: sigma, the camera-facing mean (runs with cells) and the camera's P1-P8 mean
#: (runs with postprocess thermogram's camera_curves.csv) [K].
AGAINST_QUANTITIES = ("mean", "sigma", "facing", "camera")


def run_values(run: str | Path, times) -> dict[str, list[float]]:
    """AGAINST_QUANTITIES of a run at the dumps of ``times`` [min] (nan where
    the run has no cells or no camera curves); a time without a dump is
    refused, named."""
    files, spec = run_dump_files(run)
    dt = spec.time_step_s
    t = np.array([file_step(f) * dt / 60 for f in files])
    picked = []
    for tm in times:                    # only the dumps asked for are read
        k = np.flatnonzero(np.isclose(t, tm, rtol=0, atol=1e-6))
        if not k.size:
            raise DumpFormatError(f"{Path(run) / 'dump'}: no particle dump at {tm:g} min "
                                  f"(dumps from {t[0]:g} to {t[-1]:g} min)")
        picked.append(read_dump(files[int(k[0])])[0])
    rows = temperature_series(picked, dt)
    values = {"mean": [r.mean_surface_K for r in rows], "sigma": [r.sigma_K for r in rows],
              "facing": [r.facing_mean_K for r in rows], "camera": [math.nan] * len(rows)}
    curves = Path(run) / "thermogram" / "camera_curves.csv"
    if curves.is_file():
        cam = read_table(curves, ["t_min", "points_mean_K"])
        for i, tm in enumerate(times):
            k = np.flatnonzero(np.isclose(cam["t_min"], tm, rtol=0, atol=1e-6))
            if k.size:
                values["camera"][i] = float(cam["points_mean_K"][k[0]])
    return values


def runs_against(reference: str | Path, runs, times=DEFAULT_TIMES,
                 out: str | Path | None = None) -> Path:
    """Each of ``runs`` minus ``reference`` (run_values) at ``times`` [min]:
    a CSV (``out``, default against_<reference>.csv beside the first run; one
    row per run and time) and markdown rows (– where either lacks the
    quantity); prints its path."""
    ref = run_values(reference, times)
    rows, lines = differences(ref, runs, run_values, times, AGAINST_QUANTITIES, digits=3)
    path = Path(out or Path(runs[0]).parent / f"against_{Path(reference).name}.csv")
    write_csv(path, ["run", "t_min", *(f"{q}_minus_reference_K" for q in AGAINST_QUANTITIES)],
              rows)
    print(f"minus {reference} at {' / '.join(f'{tm:g}' for tm in times)} min [K]")
    print("| run | mean surface T | σ | camera-facing mean | camera P1–P8 |")
    print("|---|---|---|---|---|")
    for line in lines:
        print(line)
    print(path)
    return path


#: The instances of cases/subcycling_cells.in, updated every N steps.
SUBCYCLING_CELLS_EVERY = (10, 100, 250, 1000)


def subcycling_cells_table(run: str | Path) -> float:
    """The orientation-resolved sub-cycling check of cases/subcycling_cells.in:
    per dump and instance (fix heat at the run's every, and every 100, 250, 1000)
    the bed's mean surface temperature, its sigma, the camera-facing mean and
    the hottest cell, each minus the instance updated every 10 steps, and the
    RMS over all surface cells of the difference [K].  Prints CSV; returns
    fix heat's largest |difference| of any of these [K]."""
    from postprocess.sphere_cells import SphereCells, surface_field, upward_mean
    run = Path(run)
    spec = read_case(run)
    if (spec.cells, spec.shells, spec.cell_shells or spec.shells, spec.near_contact,
            spec.loss_share) != (48, 10, 10, 0.0, "all"):
        raise DumpFormatError(f"{run}: cases/subcycling_cells.in's instances are 48 cells in "
                              f"every one of 10 shells, loss shared by all, no near contacts; "
                              f"the run has cells {spec.cells}, shells {spec.shells}, "
                              f"cell_shells {spec.cell_shells}, near_contact "
                              f"{spec.near_contact:g}, loss share {spec.loss_share}")
    series = {e: dump_files(run, f"subcycling_e{e}") for e in SUBCYCLING_CELLS_EVERY}
    if not series[10]:
        raise DumpFormatError(f"{run / 'dump'}: no subcycling_e10.*.txt (run with --cells 48 "
                              f"--include cases/subcycling_cells.in)")
    own = {file_step(p): p for p in dump_files(run)}
    print("t_s,instance,mean_K,sigma_K,facing_K,hottest_cell_K,"
          "mean_minus_every10_K,sigma_minus_every10_K,facing_minus_every10_K,"
          "hottest_minus_every10_K,cells_rms_minus_every10_K")
    worst = 0.0
    for ref_file in series[10]:
        step = file_step(ref_file)
        if step not in own:
            raise DumpFormatError(f"{ref_file}: no particle dump at step {step} beside it")
        frame = read_dump(own[step])[0]
        field = surface_field(frame)
        if field is None:
            raise DumpFormatError(f"{own[step]}: no surface cells (run with --cells 48)")
        order = np.argsort(frame["id"])
        q = field.orientation[order]
        cells = SphereCells.of(field.temperatures.shape[1])
        surfaces = {f"every {spec.every} (fix heat)": field.temperatures[order]}
        for e in SUBCYCLING_CELLS_EVERY:
            path = ref_file.with_name(f"subcycling_e{e}.{step}.txt")
            if not path.exists():
                raise DumpFormatError(f"{path}: missing beside {ref_file}")
            f = read_dump(path)[0]
            cols = sorted((c for c in f.columns if c.startswith(f"f_heat_e{e}_cells[")),
                          key=lambda c: int(c.split("[")[1].rstrip("]")))
            if len(cols) != cells.count:
                raise DumpFormatError(f"{path}: {len(cols)} cell columns, the particle dump "
                                      f"has {cells.count}")
            if not np.array_equal(np.sort(f["id"]), frame["id"][order]):
                raise DumpFormatError(f"{path}: other particles than {own[step]}")
            surfaces[f"every {e}"] = np.column_stack([f[c] for c in cols])[np.argsort(f["id"])]
        ref = surfaces["every 10"]

        def stats(T):
            per = T.mean(axis=1)
            return per.mean(), per.std(), upward_mean(cells, q, T).mean(), T.max()
        r = stats(ref)
        t = step * spec.time_step_s
        for name, T in surfaces.items():
            v = stats(T)
            d = [a - b for a, b in zip(v, r)] + [float(np.sqrt(((T - ref) ** 2).mean()))]
            print(f"{t:.3f},{name},{v[0]:.5f},{v[1]:.5f},{v[2]:.5f},{v[3]:.5f},"
                  + ",".join(f"{x:+.5f}" for x in d))
            if name.endswith("(fix heat)"):
                worst = max([worst] + [abs(x) for x in d])
    print(f"# largest |difference| of fix heat (every {spec.every}) from every 10: {worst:.5f} K")
    return worst


def topview_figure(run: str | Path, time: float | None = None, out: str | Path | None = None,
                   facing: bool = False) -> Path:
    """Fig. 5/6 style: the bed from above at the dump nearest ``time`` [min]
    (default the last), particles coloured by surface or (``facing``)
    camera-facing temperature, blades at their angle; prints its path."""
    from postprocess.plots import render_bed_top_view
    frames, spec = load_run(run)
    dt, period = spec.time_step_s, spec.rotation_period_s
    f = nearest_frames(frames, dt, [time])[0] if time is not None else frames[-1]
    t = f.timestep * dt
    path = Path(out or Path(run) / f"topview{'_facing' if facing else ''}_{t / 60:.2f}min.png")
    render_bed_top_view(f["x"], f["y"], f["z"], f["radius"],
                        facing_temperature(f) if facing else surface_temperature(f),
                        Path(run) / "geometry",
                        rotation_sign(spec.geometry) * 2 * math.pi * t / period, path)
    print(path)
    return path
