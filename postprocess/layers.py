"""Heating of a multilayer bed (particles stacked in more than one layer,
beyond the paper's single layer): each layer's mean surface temperature, and
the particles seen from above.

A particle's layer is its height band: layer k (0 at the floor) holds the
centres within half a layer pitch of r + k p, p = d sqrt(2/3) the rise of a
close-packed layer over the one below (a settled bed sits near it; heaps
and loose packing blur the bands).  "Visible" is what the synthetic camera
(camera.py) sees of the particles: those with at least one pixel in view.
"Covered" is fix heat/shells' reading for heat_loss_share exposed: a
particle in contact with one whose centre lies more than 30 degrees above
the horizontal from its own (liggghts_plugin/physics/hearth_heat_kernels.h,
covers), recomputed here from the dumped positions.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: Rise of a close-packed layer over the one below, over the diameter.
LAYER_PITCH = math.sqrt(2.0 / 3.0)
#: fix heat/shells' covering rule (hearth_heat_kernels.h kCoverElevationDeg) [deg].
COVER_ELEVATION_DEG = 30.0


def covered(x: np.ndarray, y: np.ndarray, z: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Per particle whether another in contact (centres closer than the sum of
    the radii) lies on it: its centre higher by more than sin(30 deg) times
    that sum, as fix heat/shells heat_loss_share exposed decides."""
    from scipy.spatial import cKDTree
    pos = np.column_stack([x, y, z]).astype(float)
    r = np.asarray(radius, float)
    out = np.zeros(len(r), dtype=bool)
    rise = math.sin(math.radians(COVER_ELEVATION_DEG))
    for i, j in cKDTree(pos).query_pairs(2 * r.max()):
        d = pos[j] - pos[i]
        s = r[i] + r[j]
        if d @ d >= s * s:
            continue
        if d[2] > rise * s:
            out[i] = True
        elif -d[2] > rise * s:
            out[j] = True
    return out


def layer_index(z: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Layer of each particle by the height of its centre [m]: 0 at the floor."""
    z, r = np.asarray(z, float), np.asarray(radius, float)
    return np.maximum(np.floor((z - r) / (2 * r * LAYER_PITCH) + 0.5), 0).astype(int)


def layer_means(T: np.ndarray, layer: np.ndarray, layers: int) -> np.ndarray:
    """Mean of T over each layer 0..layers-1 (NaN where a layer is empty);
    particles above the top band count in the top layer."""
    layer = np.minimum(layer, layers - 1)
    out = np.full(layers, np.nan)
    for k in range(layers):
        sel = layer == k
        if sel.any():
            out[k] = T[sel].mean()
    return out


def layers_csv(run_dir: str | Path, layers: int | None = None, out: str | Path | None = None) -> Path:
    """Heating curves of a multilayer bed per layer, of the particles seen
    from above and of all: RUN/layers.csv (or ``out``) and, beside it,
    layers_curves.png with its own CSV; ``layers`` defaults to the run's
    layer count. Prints the table's path."""
    from postprocess.camera import Camera, Scene, render
    from postprocess.plots import line_plot
    from postprocess.tables import write_csv
    from postprocess.temperatures import load_run, surface_temperature
    run = Path(run_dir)
    frames, spec = load_run(run)
    dt = spec.time_step_s
    layers = layers or (spec.bed.layers or 1)
    scene, camera = Scene.of_run(run), Camera(resolution=(320, 256))
    rows = []
    for f in frames:
        T = surface_temperature(f)
        t_s = f.timestep * dt
        th = render(camera, scene, t_s, f["x"], f["y"], f["z"], f["radius"], T)
        seen = np.unique(th.particle[th.particle >= 0])
        visible = np.zeros(len(T), dtype=bool)
        visible[seen] = True
        exposed = ~covered(f["x"], f["y"], f["z"], f["radius"])
        rows.append([t_s / 60, *layer_means(T, layer_index(f["z"], f["radius"]), layers),
                     float(T[seen].mean()) if seen.size else math.nan, float(T.mean()),
                     int(visible.sum()), int(exposed.sum()), int((visible & exposed).sum())])
    header = ["t_min", *(f"layer{k + 1}_K" for k in range(layers)), "visible_from_above_K",
              "all_K", "visible_count", "exposed_count", "visible_and_exposed_count"]
    path = Path(out or run / "layers.csv")
    write_csv(path, header, rows)
    t = np.array([r[0] for r in rows])
    series = {name: (t, np.array([r[k] for r in rows])) for k, name in enumerate(header)
              if k and name.endswith("_K")}
    # the figure's own CSV (long format) beside it, not over layers.csv
    line_plot(series, path.with_name(path.stem + "_curves.png"), "t [min]",
              "mean surface temperature [K]",
              ["curve", "t_min", "T_K"], f"{run.name}: layers (1 at the floor)")
    print(path)
    return path


def layers_figure(runs, out: str | Path, columns: int = 2) -> Path:
    """The layer curves (RUN/layers.csv of layers_csv) of several runs, one
    panel each, and a last panel with every run's mean over all; prints its
    path."""
    import csv

    from postprocess.case import read_case
    from postprocess.plots import plot_curve_grid
    panels, every_run = {}, {}
    for run in map(Path, runs):
        path = run / "layers.csv"
        if not path.is_file():
            raise FileNotFoundError(f"{path}: missing (python -m postprocess layers {run})")
        with open(path) as f:
            table = list(csv.DictReader(f))
        spec = read_case(run)
        t = np.array([float(r["t_min"]) for r in table])
        curves = {name[:-2].replace("layer", "layer ").replace("_", " "):
                  (t, np.array([float(r[name]) for r in table]))
                  for name in table[0] if name.endswith("_K")}
        panels[f"{run.name}: {(spec.bed.layers or 1)} layer(s), "
               f"loss over {spec.loss_share}"] = curves
        every_run[run.name] = curves["all"]
    panels["every run: all particles"] = every_run      # the layer counts beside each other
    plot_curve_grid(panels, Path(out), columns, "t [min]", "mean surface temperature [K]")
    print(out)
    return Path(out)


#: The times of the multilayer table's mean and sigma columns [min] (the study's).
TABLE_TIMES_MIN = (10.0, 15.0, 30.0, 100.0)
#: The bands' split and the camera's offset are read from this time on [min]:
#: the first minutes are the floor's start-up, not the bed's turnover.
SETTLED_FROM_MIN = 2.0


def _layer_run(run_dir: str | Path, columns) -> tuple:
    """A layered run's layers.csv (t_min, its bands bottom first, then
    ``columns``) and summary.json series: (run, layers.csv path, summary path,
    band names, table, series, the series' times [min], time steps per
    minute); TableFormatError naming a missing file and how to make it."""
    import json

    from postprocess.case import read_case
    from postprocess.tables import TableFormatError, read_table
    run = Path(run_dir)
    path, summary = run / "layers.csv", run / "summary.json"
    for need, how in ((path, f"python -m postprocess layers {run}"),
                      (summary, "the run did not finish")):
        if not need.is_file():
            raise TableFormatError(f"{need}: missing ({how})")
    header = path.read_text().partition("\n")[0].split(",")
    bands = sorted((k for k in header if k.startswith("layer")), key=lambda k: int(k[5:-2]))
    table = read_table(path, ["t_min", *bands, *columns])
    series = json.loads(summary.read_text())["series"]
    ts = np.array([s["t_min"] for s in series])
    return run, path, summary, bands, table, series, ts, 60.0 / read_case(run).time_step_s


def layers_table_row(run_dir: str | Path, times=TABLE_TIMES_MIN) -> dict:
    """One multilayer table row of a run with RUN/layers.csv (layers_csv) and
    RUN/summary.json: mean surface temperature and sigma [K] at ``times``
    [min], the bottom band minus the top one [K] at the first dump after t = 0
    and its largest value from SETTLED_FROM_MIN on, the particles seen from
    above minus all [K] where it is largest in size from SETTLED_FROM_MIN on
    (signed), and the exposed / visible / all counts of the last frame.
    Frames without a value (an empty band, nothing in view) are skipped; a
    table without the frames these need raises TableFormatError."""
    from postprocess.case import read_case
    from postprocess.tables import TableFormatError
    run, path, summary, bands, table, series, ts, minute_steps = _layer_run(
        run_dir, ["visible_from_above_K", "all_K", "visible_count", "exposed_count"])
    t = table["t_min"]
    if not len(t):
        raise TableFormatError(f"{path}: no rows")
    spec = read_case(run)

    def same_step(a, b) -> np.ndarray:
        return np.abs(np.asarray(a) - b) * minute_steps < 0.5

    def at(when: float, key: str, what: str) -> float:
        hit = np.flatnonzero(same_step(ts, when))
        if not len(hit):
            raise TableFormatError(f"{summary}: no dump at {when:g} min for the {what}")
        return float(series[hit[0]][key])

    def settled(values: np.ndarray, what: str) -> np.ndarray:
        """Indices of the frames from SETTLED_FROM_MIN on that have a value."""
        ok = np.flatnonzero((t >= SETTLED_FROM_MIN - 0.5 / minute_steps) & np.isfinite(values))
        if not len(ok):
            raise TableFormatError(f"{path}: no frame with a {what} from {SETTLED_FROM_MIN:g} "
                                   f"min on")
        return ok

    row = {"run": run.name, "layers": len(bands), "loss_share": spec.loss_share,
           **{f"mean_{w:g}min_K": at(w, "mean_surface_temperature_K", "mean") for w in times},
           **{f"sigma_{w:g}min_K": at(w, "sigma_K", "sigma") for w in times},
           "bottom_minus_top_first_K": "", "bottom_minus_top_first_min": "",
           "bottom_minus_top_settled_max_K": ""}
    if len(bands) > 1:
        split = table[bands[0]] - table[bands[-1]]
        after = np.flatnonzero((t > 0) & np.isfinite(split))
        if not len(after):
            raise TableFormatError(f"{path}: no frame after t = 0 with a bottom and a top band")
        row["bottom_minus_top_first_K"] = float(split[after[0]])
        row["bottom_minus_top_first_min"] = float(t[after[0]])
        row["bottom_minus_top_settled_max_K"] = float(
            split[settled(split, "bottom and a top band")].max())
    seen = table["visible_from_above_K"] - table["all_K"]
    ok = settled(seen, "particle in view")
    k = int(ok[np.argmax(np.abs(seen[ok]))])       # the largest in size, signed
    row["visible_minus_all_K"] = float(seen[k])
    row["visible_minus_all_min"] = float(t[k])
    if not same_step(t[-1], ts[-1]):
        raise TableFormatError(f"{path} ends at {t[-1]:g} min, {summary} at {ts[-1]:g} min: "
                               f"python -m postprocess layers {run} again")
    row.update(exposed=int(table["exposed_count"][-1]), visible=int(table["visible_count"][-1]),
               particles=int(series[-1]["particles"]))
    return row


def layers_table(runs, out: str | Path | None = None, times=TABLE_TIMES_MIN) -> Path:
    """The multilayer table (VALIDATION.md, "Multilayer beds") of several runs:
    a CSV of layers_table_row per run (``out``, default beside the first
    run: multilayer_table.csv), printed as markdown rows; prints its path."""
    from postprocess.tables import write_csv
    rows = [layers_table_row(r, times) for r in runs]
    header = list(rows[0])                  # every row has the same keys
    path = Path(out or Path(runs[0]).parent / "multilayer_table.csv")
    write_csv(path, header, [[r[k] for k in header] for r in rows])
    at = " / ".join(f"{w:g}" for w in times)
    print(f"| layers | loss over | mean T at {at} min [K] | σ at {at} min [K] | bottom − top, "
          f"first dump; largest from {SETTLED_FROM_MIN:g} min on [K] | visible − all, largest "
          f"from {SETTLED_FROM_MIN:g} min on [K] | exposed / visible / all (last frame) |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        means = " / ".join(f"{r[f'mean_{w:g}min_K']:.2f}" for w in times)
        sigmas = " / ".join(f"{r[f'sigma_{w:g}min_K']:.2f}" for w in times)
        split = (f"{r['bottom_minus_top_first_K']:.2f}; {r['bottom_minus_top_settled_max_K']:.2f}"
                 if r["layers"] > 1 else "–")
        print(f"| {r['layers']} | {r['loss_share']} | {means} | {sigmas} | {split} | "
              f"{r['visible_minus_all_K']:+.2f} ({r['visible_minus_all_min']:.0f} min) | "
              f"{r['exposed']:,} / {r['visible']:,} / {r['particles']:,} |")
    print(path)
    return path


#: The minutes at which replayed layers are set against a coupled run
#: (VALIDATION.md, "The replay of a 2-layer bed against the coupled run"):
#: the coupled reference's dumps after the replay takes over.
AGAINST_TIMES_MIN = (2.0, 3.0, 4.0, 5.0)
AGAINST_QUANTITIES = ("mean", "sigma", "visible", "bottom", "top")


def layer_values(run_dir: str | Path, times=AGAINST_TIMES_MIN) -> dict[str, list[float]]:
    """A layered run's mean surface temperature and sigma (summary.json), the
    particles seen from above, the bottom and the top band (layers.csv) [K]
    at each of ``times`` [min] (the dump at that step; TableFormatError
    naming the file and the time when there is none)."""
    from postprocess.tables import TableFormatError
    _, path, summary, bands, table, series, ts, minute_steps = _layer_run(
        run_dir, ["visible_from_above_K"])
    if len(bands) < 2:
        raise TableFormatError(f"{path}: {len(bands)} band(s); bottom and top need two")
    out = {q: [] for q in AGAINST_QUANTITIES}
    for when in times:
        k = np.flatnonzero(np.abs(table["t_min"] - when) * minute_steps < 0.5)
        j = np.flatnonzero(np.abs(ts - when) * minute_steps < 0.5)
        if not len(k) or not len(j):
            raise TableFormatError(f"{path if not len(k) else summary}: no frame at {when:g} min")
        k, j = int(k[0]), int(j[0])
        out["mean"].append(float(series[j]["mean_surface_temperature_K"]))
        out["sigma"].append(float(series[j]["sigma_K"]))
        out["visible"].append(float(table["visible_from_above_K"][k]))
        out["bottom"].append(float(table[bands[0]][k]))
        out["top"].append(float(table[bands[-1]][k]))
    return out


def layers_against(coupled: str | Path, runs, out: str | Path | None = None,
                   times=AGAINST_TIMES_MIN) -> Path:
    """Replayed minus coupled (layer_values) of each of ``runs`` against the
    ``coupled`` run at ``times`` [min]: a CSV (``out``, default
    layers_against_coupled.csv beside the coupled run; one row per run and
    time) and markdown rows; prints its path."""
    from postprocess.tables import differences, write_csv
    ref = layer_values(coupled, times)
    rows, lines = differences(ref, runs, layer_values, times, AGAINST_QUANTITIES)
    path = Path(out or Path(coupled).parent / "layers_against_coupled.csv")
    write_csv(path, ["run", "t_min", *(f"{q}_minus_coupled_K" for q in AGAINST_QUANTITIES)], rows)
    at = " / ".join(f"{w:g}" for w in times)
    print(f"replayed minus coupled ({Path(coupled).name}) at {at} min [K]")
    print("| run | mean T | σ | visible from above | bottom band | top band |")
    print("|---|---|---|---|---|---|")
    for line in lines:
        print(line)
    print(f"(coupled at {times[-1]:g} min: mean {ref['mean'][-1]:.2f} K, σ {ref['sigma'][-1]:.2f} "
          f"K, bottom {ref['bottom'][-1]:.2f} K, top {ref['top'][-1]:.2f} K)")
    print(path)
    return path
