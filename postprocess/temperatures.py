"""Temperature statistics of a run: the paper's Fig. 9 and Fig. 12 quantities."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.dumps import DumpFormatError, DumpFrame, read_dump

SURFACE = "f_Temp"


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
        raise DumpFormatError(f"dump at step {frame.timestep} has no temperatures "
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
        raise DumpFormatError(f"dump at step {frame.timestep} has no surface cells and "
                              f"orientations (f_heat_cells[..], f_heat_orientation[1..4]): "
                              f"the camera-facing temperature needs a run with --cells")
    return T


def volume_mean_temperature(frame: DumpFrame) -> np.ndarray:
    """Volume-weighted mean over each particle's shells [K] (equal-thickness shells)."""
    cols = shell_columns(frame)
    if not cols:
        raise DumpFormatError(f"dump at step {frame.timestep} has no shell temperatures")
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


def temperature_series(frames: list[DumpFrame], dt: float) -> list[TemperatureRow]:
    rows = []
    for f in frames:
        ts = surface_temperature(f)
        vm = volume_mean_temperature(f) if shell_columns(f) else ts
        row = TemperatureRow(f.timestep * dt / 60, float(ts.mean()), float(vm.mean()),
                             float(ts.min()), float(ts.max()), float(ts.std()))
        tf = _facing_or_none(f)
        if tf is not None:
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


def load_run(run_dir: str | Path) -> tuple[list[DumpFrame], dict]:
    from postprocess.summary import dump_files
    run_dir = Path(run_dir)
    params_file = run_dir / "params.json"
    if not params_file.is_file():
        raise DumpFormatError(f"{params_file}: missing (not a run directory)")
    params = json.loads(params_file.read_text())
    files = dump_files(run_dir)
    if not files:
        raise DumpFormatError(f"{run_dir / 'dump'}: no particle dumps")
    return [read_dump(f)[0] for f in files], params
