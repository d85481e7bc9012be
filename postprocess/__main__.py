"""python -m postprocess <command> ...  (run `python -m postprocess -h`)"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from postprocess.dumps import DumpFormatError
from postprocess.camera import SceneError
from postprocess.radiometry import RadiometryError
from postprocess.rfsa import CameraError
from postprocess.thermogram import ThermogramError
from postprocess.heat_loss import TableFormatError

DEFAULT_TIMES = [10.0, 15.0, 30.0, 100.0]


def write_temperatures(out: Path, rows, params: dict) -> Path:
    """temperatures.csv of a run's temperature_series rows."""
    from postprocess.plots import write_csv
    header = ["t_min", "mean_surface_temperature_K", "volume_mean_temperature_K",
              "min_K", "max_K", "sigma_K"]
    values = [[r.t_min, r.mean_surface_K, r.volume_mean_K, r.min_K, r.max_K, r.sigma_K]
              for r in rows]
    if params.get("cells"):          # orientation-resolved: the camera-facing hemispheres too
        header += ["facing_mean_temperature_K", "facing_sigma_K"]
        values = [v + [r.facing_mean_K, r.facing_sigma_K] for v, r in zip(values, rows)]
    write_csv(out, header, values)
    return out


def cmd_temperatures(a) -> int:
    from postprocess.temperatures import load_run, temperature_series
    frames, params = load_run(a.run)
    rows = temperature_series(frames, params["conditions"]["time_step_s"])
    print(write_temperatures(Path(a.out or Path(a.run) / "temperatures.csv"), rows, params))
    return 0


def nearest_frames(frames, dt, times_min):
    t = np.array([f.timestep * dt / 60 for f in frames])
    picked = []
    for tm in times_min:
        if tm <= t[-1] + 1e-9:
            picked.append(frames[int(np.argmin(np.abs(t - tm)))])
    if not picked:                      # a short run: its last frame
        picked.append(frames[-1])
    return picked


def cmd_mean_temperature(a) -> int:
    """Fig. 9 style for several runs."""
    from postprocess.plots import plot_mean_temperature
    from postprocess.temperatures import load_run, temperature_series
    series = {}
    for run in a.runs:
        frames, params = load_run(run)
        rows = temperature_series(frames, params["conditions"]["time_step_s"])
        label = f"β = {params['angle_deg']:g}°, {params['mode']}"
        if label in series:
            label += f" ({Path(run).name})"
        series[label] = (np.array([r.t_min for r in rows]), np.array([r.mean_surface_K for r in rows]))
    out = Path(a.out or Path(a.runs[0]) / "mean_temperature.png")
    plot_mean_temperature(series, out)
    print(out)
    return 0


def cmd_distributions(a) -> int:
    from postprocess.plots import plot_distributions
    from postprocess.temperatures import (count_peaks, facing_temperature,
                                          frequency_distribution, load_run, surface_temperature)
    dists = {}
    temperature = facing_temperature if getattr(a, "facing", False) else surface_temperature
    for run in a.runs:
        frames, params = load_run(run)
        dt = params["conditions"]["time_step_s"]
        entries = []
        for f in nearest_frames(frames, dt, a.times):
            T = temperature(f)
            c, d = frequency_distribution(T, a.bin_width)
            entries.append((round(f.timestep * dt / 60, 3), c, d, float(T.std())))
            print(f"{params['case']}: t = {f.timestep * dt / 60:.2f} min, sigma = {T.std():.3f} K, "
                  f"peaks = {count_peaks(d)} (bins {a.bin_width} K)")
        dists[params["case"]] = entries
    out = Path(a.out or Path(a.runs[0]) / ("distributions_facing.png" if getattr(a, "facing", False)
                                            else "distributions.png"))
    plot_distributions(dists, out)
    print(out)
    return 0


def cmd_rfsa(a) -> int:
    from postprocess.plots import write_csv
    from postprocess.rfsa import rfsa_of_run_openings
    params = json.loads((Path(a.run) / "params.json").read_text())
    period = params["conditions"]["rotation_period_s"]
    res = rfsa_of_run_openings(a.run, (0.0, a.opening_radius), a.pixel, a.camera_height)
    base = res[0.0]
    out = Path(a.out or Path(a.run) / "rfsa.csv")
    write_csv(out, ["t_s", "revolutions", "rfsa_percent_opening_0",
                    f"rfsa_percent_opening_{a.opening_radius * 1e3:g}mm"],
              [(t, t / period, x, y) for t, x, y in
               zip(base.t_s, base.rfsa_percent, res[a.opening_radius].rfsa_percent)])
    for r, s in res.items():
        m, sd = s.steady_state(a.last_revolutions, period)
        print(f"opening {r * 1e3:g} mm: RFSA over the last {a.last_revolutions:g} revolutions "
              f"= {m:.2f} ± {sd:.2f} % (FA_0 = {100 * s.fa0_m2 / s.floor_area_m2:.2f} % of the floor)")
    print(out)
    return 0


CAMERA_HELP = ("[m] pinhole camera this high on the rotation axis (default: straight top view); "
               "the paper does not state where its camera is")


def cmd_rfsa_table(a) -> int:
    from postprocess.heat_loss import TABLE_A2, read_table
    from postprocess.plots import plot_rfsa_vs_angle, write_csv
    from postprocess.rfsa import rfsa_of_run_openings
    rows = []
    for run in sorted(Path(a.sweep).glob("beta*"), key=lambda p: float(p.name[4:])):
        if not (run / "summary.json").exists():
            print(f"skipping {run}: no summary.json (unfinished)", file=sys.stderr)
            continue
        params = json.loads((run / "params.json").read_text())
        period = params["conditions"]["rotation_period_s"]
        res = rfsa_of_run_openings(run, (0.0, a.opening_radius), camera_height=a.camera_height,
                                   last_revolutions=a.last_revolutions)
        s0, s2 = res[0.0], res[a.opening_radius]
        m0, sd0 = s0.steady_state(a.last_revolutions, period)
        m2, sd2 = s2.steady_state(a.last_revolutions, period)
        off = s0.steady_state(a.last_revolutions, period, s0.off_floor_percent)[0]
        rows.append((params["angle_deg"], s0.t_s[-1] / period, m0, sd0, m2, sd2, off))
    if not rows:
        raise DumpFormatError(f"{a.sweep}: no finished runs")
    paper = read_table(TABLE_A2, ["angle_deg", "rfsa_percent"])
    out = Path(a.out or Path(a.sweep) / "rfsa_table.csv")
    write_csv(out, ["angle_deg", "revolutions", "rfsa_percent", "sigma_percent",
                    f"rfsa_percent_opening_{a.opening_radius * 1e3:g}mm", "sigma_opening_percent",
                    "off_floor_percent", "paper_rfsa_percent", "camera_height_m"],
              [(*r, float(paper["rfsa_percent"][np.argmin(np.abs(paper["angle_deg"] - r[0]))]),
                "" if a.camera_height is None else a.camera_height) for r in rows])
    ang = [r[0] for r in rows]
    plot_rfsa_vs_angle(ang, [r[2] for r in rows], [r[3] for r in rows],
                       paper["angle_deg"], paper["rfsa_percent"], out.with_name(out.stem.replace("rfsa_table", "rfsa_vs_angle", 1) + ".png"),
                       [r[4] for r in rows], [r[5] for r in rows], a.opening_radius * 1e3,
                       a.camera_height)
    print(out)
    return 0


def cmd_study_table(a) -> int:
    from postprocess.plots import write_csv
    from postprocess.study import study_rows
    rows = study_rows(a.study)
    if not rows:
        raise DumpFormatError(f"{a.study}: no finished cases with dumps at 10/15/30/100 min")
    out = Path(a.out or Path(a.study) / "study_table.csv")
    write_csv(out, ["angle_deg", "mode", "t_min", "mean_surface_temperature_K", "sigma_K",
                    "paper_sigma_K", "paper_temperature_K", "replayed", "assignment"],
              [(r.angle_deg, r.mode, r.t_min, r.mean_surface_temperature_K, r.sigma_K,
                r.paper_sigma_K, r.paper_temperature_K, int(r.replayed), r.assignment)
               for r in rows])
    print(f"{'mode':>9} {'assignment':>10} {'angle':>5} {'t/min':>6} {'T_mean/K':>9} "
          f"{'sigma/K':>8} {'paper sigma':>11} {'paper T':>8}")
    for r in rows:
        ps = "" if math.isnan(r.paper_sigma_K) else f"{r.paper_sigma_K:.1f}"
        pt = "" if math.isnan(r.paper_temperature_K) else f"{r.paper_temperature_K:.2f}"
        print(f"{r.mode:>9} {r.assignment:>10} {r.angle_deg:5g} {r.t_min:6g} {r.mean_surface_temperature_K:9.2f} "
              f"{r.sigma_K:8.2f} {ps:>11} {pt:>8}")
    print(out)
    return 0


def cmd_heat_loss(a) -> int:
    from postprocess.heat_loss import heat_loss_table
    angles, alpha = heat_loss_table(a.table)
    print("angle_deg,alpha_A_W_per_K")
    for ang, v in zip(angles, alpha):
        print(f"{ang:g},{v:.3f}")
    return 0


def cmd_energy(a) -> int:
    from postprocess.ledger import energy_balance, read_ledger
    bal = energy_balance(read_ledger(Path(a.run) / "ledger.txt"))
    for k, v in bal.items():
        print(f"{k},{v:.6g}")
    return 0


def cmd_mechanism(a) -> int:
    """Section 4.2: gas-layer share of the wall heat; weight of particle-particle heat."""
    from postprocess.ledger import energy_balance, read_ledger
    from postprocess.temperatures import load_run, surface_temperature
    led = read_ledger(Path(a.run) / "ledger.txt")
    bal = energy_balance(led)
    walls_in = led["E_walls_solid_J"][-1] + led["E_walls_gas_J"][-1]
    print(f"gas-layer share of wall heat (H_g): {100 * bal['gas_share_of_wall_heat']:.2f} %")
    print(f"solid-contact share of wall heat (H_c): {100 * (1 - bal['gas_share_of_wall_heat']):.2f} %")
    print(f"particle-particle exchange / wall heat: "
          f"{100 * led['E_particles_gross_J'][-1] / walls_in:.3f} % (gross)")
    if a.compare:
        fa, _ = load_run(a.run)
        fb, pb = load_run(a.compare)
        ta, tb = surface_temperature(fa[-1]).mean(), surface_temperature(fb[-1]).mean()
        print(f"mean surface temperature {ta:.4f} K vs {tb:.4f} K ({pb['case']}): "
              f"relative difference {100 * abs(ta - tb) / ta:.4f} %")
    return 0


def cmd_topview(a) -> int:
    from postprocess.plots import render_bed_top_view
    from postprocess.temperatures import facing_temperature, load_run, surface_temperature
    frames, params = load_run(a.run)
    dt, period = params["conditions"]["time_step_s"], params["conditions"]["rotation_period_s"]
    f = nearest_frames(frames, dt, [a.time])[0] if a.time is not None else frames[-1]
    t = f.timestep * dt
    facing = getattr(a, "facing", False)
    out = Path(a.out or Path(a.run) / f"topview{'_facing' if facing else ''}_{t / 60:.2f}min.png")
    render_bed_top_view(f["x"], f["y"], f["z"], f["radius"],
                        facing_temperature(f) if facing else surface_temperature(f),
                        Path(a.run) / "geometry", -2 * math.pi * t / period, out)
    print(out)
    return 0


def cmd_parity(a) -> int:
    from postprocess.heat_loss import read_table
    from postprocess.plots import plot_parity
    from postprocess.temperatures import load_run, temperature_series
    meas = read_table(a.measured, ["time_s", "temperature_K"])
    frames, params = load_run(a.run)
    rows = temperature_series(frames, params["conditions"]["time_step_s"])
    t_sim = np.array([r.t_min * 60 for r in rows])
    T_sim = np.array([r.mean_surface_K for r in rows])
    keep = meas["time_s"] <= t_sim[-1]
    sim_at = np.interp(meas["time_s"][keep], t_sim, T_sim)
    out = Path(a.out or Path(a.run) / "parity.png")
    plot_parity(sim_at, meas["temperature_K"][keep], out, f"{params['case']} vs {Path(a.measured).name}")
    print(out)
    return 0


def cmd_subcycling(a) -> int:
    """Mean and sigma of the surface temperature of every thermal instance."""
    from postprocess.dumps import read_dump
    from postprocess.summary import dump_files
    run = Path(a.run)
    files = dump_files(run, "subcycling")
    if not files:
        raise DumpFormatError(f"{run / 'dump'}: no subcycling.*.txt (run with --include cases/subcycling.in)")
    params = json.loads((run / "params.json").read_text())
    dt = params["conditions"]["time_step_s"]
    cols = {"f_heat_e1_shells": "every 1", "f_heat_e10_shells": "every 10",
            "f_Temp": f"every {params['every']} (fix heat)", "f_heat_e1000_shells": "every 1000"}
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
    print(f"# largest |difference| of fix heat (every {params['every']}) from every 1: {worst:.5f} K")
    return 0


def parse_resolution(text: str) -> tuple[int, int]:
    """'640x512' -> (640, 512)."""
    try:
        nx, ny = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--resolution must be COLUMNSxROWS, e.g. 640x512, "
                                         f"got {text!r}") from None
    if not (1 <= nx <= 8192 and 1 <= ny <= 8192):
        raise argparse.ArgumentTypeError(f"--resolution must be 1..8192 pixels each way, got {text!r}")
    return nx, ny


def cmd_thermogram(a) -> int:
    """The synthetic infrared camera: images at --times, curves of every frame
    with the arm at --arm-angle."""
    from postprocess.camera import Camera
    from postprocess.plots import (plot_camera_curves, plot_camera_parity, plot_thermogram,
                                   write_animation, write_csv)
    from postprocess.radiometry import Radiometer
    from postprocess.thermogram import MeasuringPoints, evaluate_run, heating_deviation, write_vti
    run = Path(a.run)
    out = Path(a.out or run / "thermogram")
    camera = Camera(a.camera_height, a.resolution)
    radiometer = Radiometer(a.emissivity, a.reflected_temperature)
    points = MeasuringPoints()

    def progress(k, n, t):
        if not a.quiet and (k == n or k % 10 == 0):
            print(f"[thermogram] {run.name}: frame {k}/{n} (t = {t:.2f} min)", flush=True)

    ev = evaluate_run(run, camera, radiometer, points, a.times, a.arm_angle, a.arm_tolerance,
                      metal_emissivity=a.metal_emissivity, progress=progress)
    t = np.array([r[0] for r in ev.rows])
    cols = {name: np.array([r[k] for r in ev.rows]) for k, name in enumerate(ev.header)}
    half_w = camera.resolution[0] / 2 * camera.pitch * camera.height
    half_h = camera.resolution[1] / 2 * camera.pitch * camera.height
    clim = (float(np.nanmin(cols["surface_mean_K"])) - 5.0,
            max(float(np.nanmax(f.thermogram.temperature)) for f in ev.frames.values())
            if ev.frames else float(np.nanmax(cols["surface_mean_K"])) + 5.0)
    for tm, frame in ev.frames.items():
        stem = f"thermogram_t{tm:g}min"       # not with_suffix: "0.5min" has a dot
        xy = frame.point_positions
        marks = [(n, float(x), float(y), float(v))
                 for n, (x, y), v in zip(points.names, xy, frame.points)]
        plot_thermogram(frame.reading, frame.thermogram.temperature, out / f"{stem}.png",
                        half_w, half_h, marks, f"{run.name}: t = {tm:g} min, camera "
                        f"{camera.height:g} m, emissivity {radiometer.emissivity:g}", clim)
        np.savez_compressed(out / f"{stem}.npz", reading_K=frame.reading,
                            temperature_K=frame.thermogram.temperature,
                            kind=frame.thermogram.kind, particle=frame.thermogram.particle,
                            height_m=frame.thermogram.height)
        write_vti(out / f"{stem}.vti", frame, camera)
    if a.animation and len(ev.frames) > 1:
        write_animation([f.reading for f in ev.frames.values()], out / "thermogram.gif", clim)
    label = run.name
    plot_camera_curves({label: {"camera, P1–P8": (t, cols["points_mean_K"]),
                                "camera, all particle pixels": (t, cols["particle_pixels_mean_K"]),
                                "visible particles' surfaces": (t, cols["visible_surface_mean_K"]),
                                "all particles' surfaces": (t, cols["surface_mean_K"])}},
                       out / "camera_curves.png")
    plot_camera_parity({label: (cols["points_mean_K"], cols["surface_mean_K"])},
                       out / "camera_parity.png")
    dev, at, end = heating_deviation(t, cols["points_mean_K"], cols["surface_mean_K"])
    csv_path = write_csv(out / "camera_curves.csv.part", ev.header, ev.rows)
    csv_path.replace(out / "camera_curves.csv")     # last: the CSV marks a finished evaluation
    print(f"{run.name}: {len(ev.rows)} frames ({ev.skipped} with the arm elsewhere); camera P1–P8 "
          f"minus all-particle mean: largest {dev:+.2f} K at {at:g} min, {end:+.2f} K at "
          f"{t[-1]:g} min")
    print(out / "camera_curves.csv")
    return 0


#: The paper's camera-against-simulation differences (section 4.1; conventions §5):
#: beta [deg] -> (largest during heating, at the end) [K]; None: not stated.
PAPER_CAMERA_DEVIATION_K = {0: (4.3, 0.5), 45: (6.0, 0.05), 90: (None, 1.2)}


def cmd_camera_figures(a) -> int:
    """The camera curves of several evaluated runs side by side, their
    parity plot and the table of their largest differences."""
    import csv as _csv
    from postprocess.plots import plot_camera_curves, plot_camera_parity, write_csv
    from postprocess.thermogram import heating_deviation
    curves, pairs, table = {}, {}, []
    for run in map(Path, a.runs):
        path = run / "thermogram" / "camera_curves.csv"
        if not path.is_file():
            raise ThermogramError(f"{path}: missing (run python -m postprocess thermogram {run})")
        with open(path) as fh:
            rows = list(_csv.DictReader(fh))
        col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
        params = json.loads((run / "params.json").read_text())
        label = f"β = {params['angle_deg']:g}°"
        if label in curves:
            label += f" ({run.name})"
        t = col["t_min"]
        curves[label] = {"camera, P1–P8": (t, col["points_mean_K"]),
                         "camera, all particle pixels": (t, col["particle_pixels_mean_K"]),
                         "all particles' surfaces": (t, col["surface_mean_K"])}
        pairs[label] = (col["points_mean_K"], col["surface_mean_K"])
        dev, at, end = heating_deviation(t, col["points_mean_K"], col["surface_mean_K"])
        pix, pix_at, pix_end = heating_deviation(t, col["particle_pixels_mean_K"],
                                                 col["surface_mean_K"])
        face, face_end = math.nan, math.nan      # orientation-resolved runs only
        if np.isfinite(col["facing_surface_mean_K"]).any():
            face, _, face_end = heating_deviation(t, col["facing_surface_mean_K"],
                                                  col["surface_mean_K"])
        paper = PAPER_CAMERA_DEVIATION_K.get(round(params["angle_deg"]), (None, None))
        table.append([params["angle_deg"], run.name, dev, at, end, pix, pix_end, face, face_end,
                      "" if paper[0] is None else paper[0], "" if paper[1] is None else paper[1]])
    out = Path(a.out)
    plot_camera_curves(curves, out / "camera_curves.png")
    plot_camera_parity(pairs, out / "camera_parity.png")
    header = ["angle_deg", "run", "points_minus_all_largest_K", "at_min", "points_minus_all_end_K",
              "pixels_minus_all_largest_K", "pixels_minus_all_end_K",
              "facing_minus_all_largest_K", "facing_minus_all_end_K",
              "paper_largest_during_heating_K", "paper_end_K"]
    write_csv(out / "camera_deviation.csv", header, table)
    for r in table:
        facing = (f"; camera-facing hemispheres {r[7]:+.2f} / {r[8]:+.2f} K"
                  if math.isfinite(r[7]) else "")
        print(f"beta {r[0]:g}: P1-P8 minus all-particle mean {r[2]:+.2f} K at {r[3]:g} min, "
              f"{r[4]:+.2f} K at the end; all particle pixels {r[5]:+.2f} / {r[6]:+.2f} K{facing} "
              f"(paper: {r[9] or '-'} during heating, {r[10] or '-'} at the end, magnitudes)")
    print(out / "camera_deviation.csv")
    return 0


def cmd_layers(a) -> int:
    """Heating curves of a multilayer bed per layer, of the particles seen
    from above and of all (issue 19): RUN/layers.csv and layers_curves.png."""
    from postprocess.camera import Camera, Scene, render
    from postprocess.layers import covered, layer_index, layer_means
    from postprocess.plots import line_plot, write_csv
    from postprocess.temperatures import load_run, surface_temperature
    run = Path(a.run)
    frames, params = load_run(run)
    dt = params["conditions"]["time_step_s"]
    layers = a.layers or params.get("bed", {}).get("layers", 1)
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
    out = Path(a.out or run / "layers.csv")
    write_csv(out, header, rows)
    t = np.array([r[0] for r in rows])
    series = {name: (t, np.array([r[k] for r in rows])) for k, name in enumerate(header)
              if k and name.endswith("_K")}
    # the figure's own CSV (long format) beside it, not over layers.csv
    line_plot(series, out.with_name(out.stem + "_curves.png"), "t [min]",
              "mean surface temperature [K]",
              ["curve", "t_min", "T_K"], f"{run.name}: layers (1 at the floor)")
    print(out)
    return 0


def cmd_layers_figure(a) -> int:
    """The layer curves (RUN/layers.csv of postprocess layers) of several
    runs, one panel each, and a last panel with every run's mean over all."""
    import csv
    from postprocess.plots import plot_curve_grid
    panels, every_run = {}, {}
    for run in map(Path, a.runs):
        path = run / "layers.csv"
        if not path.is_file():
            raise FileNotFoundError(f"{path}: missing (python -m postprocess layers {run})")
        with open(path) as f:
            table = list(csv.DictReader(f))
        params = json.loads((run / "params.json").read_text())
        t = np.array([float(r["t_min"]) for r in table])
        curves = {name[:-2].replace("layer", "layer ").replace("_", " "):
                  (t, np.array([float(r[name]) for r in table]))
                  for name in table[0] if name.endswith("_K")}
        panels[f"{run.name}: {params.get('bed', {}).get('layers', 1)} layer(s), "
               f"loss over {params.get('loss_share', 'all')}"] = curves
        every_run[run.name] = curves["all"]
    panels["every run: all particles"] = every_run      # the layer counts beside each other
    plot_curve_grid(panels, Path(a.out), a.columns, "t [min]", "mean surface temperature [K]")
    print(a.out)
    return 0


def cmd_continuous(a) -> int:
    """A fed floor (issue 19): RUN/continuous.csv (the steady window's
    averages and Little's law), holdup.csv/.png, residence.csv/.png."""
    from postprocess.continuous import (APPROACH_BAND, hold_up, read_run, residence_histogram,
                                        steady_state)
    from postprocess.plots import line_plot, write_csv
    run = Path(a.run)
    ledger, log, initial, params = read_run(run)
    t_end = float(ledger["t_min"][-1] * 60)
    t0 = a.from_min * 60 if a.from_min is not None else t_end / 2
    st = steady_state(ledger, log, initial, t0, t_end)
    row = st.row()
    write_csv(run / "continuous.csv", ["case", "angle_deg", "feed_rate_per_s", "rpm", *row],
              [[run.name, params["angle_deg"], params["feed"]["rate_per_s"],
                params["conditions"]["rotation_rpm"], *row.values()]])
    h = hold_up(ledger, initial)
    line_plot({"particles on the floor": (h.t_s / 60, h.particles)}, run / "holdup.png",
              "t [min]", "hold-up [particles]", ["curve", "t_min", "particles"],
              f"{run.name}: hold-up (feed {params['feed']['rate_per_s']:g}/s)")
    window = log.select((log.time_s > t0) & (log.time_s <= t_end))
    edges, counts = residence_histogram(window, a.bin_seconds)
    write_csv(run / "residence.csv", ["residence_from_s", "residence_to_s", "particles"],
              [[e, e + a.bin_seconds, int(c)] for e, c in zip(edges, counts)])
    line_plot({f"discharged after {t0 / 60:.3g} min": (edges + a.bin_seconds / 2, counts)},
              run / "residence.png", "residence time [s]", "particles per bin",
              ["curve", "residence_s", "particles"], f"{run.name}: residence times")
    print(f"{run.name}: hold-up {st.hold_up_mean:.1f} (drift {100 * st.hold_up_drift:+.1f} %, "
          f"within {100 * APPROACH_BAND:g} % from {st.approach_s:.0f} s), "
          f"throughput {st.throughput_per_s:.3f}/s, W = {st.residence_mean_s:.1f} "
          f"± {st.residence_se_s:.1f} s, L/lambda = {st.little_s:.1f} ± {st.little_se_s:.1f} s "
          f"({st.littles_law_sigmas:+.2f} sigma), discharge T_mean {st.discharge_T_mean_mean_K:.2f}"
          f" ± {st.discharge_T_mean_sd_K:.2f} K, heat duty {st.heat_duty_W:.1f} W")
    print(run / "continuous.csv")
    return 0


def cmd_continuous_table(a) -> int:
    """The continuous.csv rows of several fed runs in one table, and beside it
    (STEM_figure.png, its data STEM_figure.csv) their hold-up, residence times
    and discharge temperatures over each run's steady window."""
    import csv
    from postprocess.continuous import density, hold_up, read_run
    from postprocess.plots import plot_continuous_sweep, write_csv
    rows, header, sweep = [], None, {}
    for run in map(Path, a.runs):
        with open(run / "continuous.csv") as f:
            r = list(csv.reader(f))
        if header and r[0] != header:
            raise TableFormatError(f"{run / 'continuous.csv'}: other columns than {a.runs[0]}'s "
                                   f"(written by another version: run postprocess continuous "
                                   f"again)")
        header = header or r[0]
        rows.append(r[1])
        got = dict(zip(r[0], r[1]))
        ledger, log, initial, params = read_run(run)
        t0, t1 = float(got["t0_s"]), float(got["t1_s"])
        window = log.select((log.time_s > t0) & (log.time_s <= t1))
        h = hold_up(ledger, initial)
        label = (f"β {float(got['angle_deg']):g}°, {float(got['feed_rate_per_s']):g}/s, "
                 f"{float(got['rpm']):g} rpm")
        sweep[label] = {"hold-up": (h.t_s / 60, h.particles),
                        "residence": density(window.residence_s, a.bin_seconds),
                        "discharge": density(window.T_mean_K, a.bin_kelvin)}
    out = Path(a.out)
    write_csv(out, header, rows)
    figure = plot_continuous_sweep(sweep, out.with_name(out.stem + "_figure.png"))
    print(out)
    print(figure)
    return 0


def cmd_report(a) -> int:
    """Everything for one run: CSVs, figures, a short summary text."""
    from postprocess.ledger import energy_balance, read_ledger
    from postprocess.plots import plot_mean_temperature, plot_rfsa_series
    from postprocess.rfsa import rfsa_of_run_openings
    from postprocess.temperatures import load_run, temperature_series
    run = Path(a.run)
    frames, params = load_run(run)
    dt, period = params["conditions"]["time_step_s"], params["conditions"]["rotation_period_s"]
    rows = temperature_series(frames, dt)
    print(write_temperatures(run / "temperatures.csv", rows, params))
    t_min = np.array([r.t_min for r in rows])
    curves = {params["case"]: (t_min, np.array([r.mean_surface_K for r in rows]))}
    cells = bool(params.get("cells"))
    if cells:                        # orientation-resolved: what a camera above sees of each
        curves[f"{params['case']}, camera-facing hemispheres"] = (
            t_min, np.array([r.facing_mean_K for r in rows]))
    plot_mean_temperature(curves, run / "mean_temperature.png")
    cmd_distributions(argparse.Namespace(runs=[run], times=DEFAULT_TIMES, bin_width=0.25, out=None))
    if cells:
        cmd_distributions(argparse.Namespace(runs=[run], times=DEFAULT_TIMES, bin_width=0.25,
                                             out=None, facing=True))
    res = rfsa_of_run_openings(run, (0.0, 0.002))
    r0, r2 = res[0.0], res[0.002]
    plot_rfsa_series(r0.t_s, {"opening 0 mm": r0.rfsa_percent, "opening 2 mm": r2.rfsa_percent},
                     run / "rfsa.png", period)
    cmd_topview(argparse.Namespace(run=run, time=None, out=run / "topview_final.png"))
    if cells:
        cmd_topview(argparse.Namespace(run=run, time=None, out=run / "topview_facing_final.png",
                                       facing=True))
    cmd_thermogram(parser().parse_args(["thermogram", str(run), "--quiet"]))
    bal = energy_balance(read_ledger(run / "ledger.txt"))
    last = rows[-1]
    text = [f"case {params['case']}: beta = {params['angle_deg']:g} deg, mode {params['mode']}, "
            f"alpha*A = {params['alpha_A_W_per_K']:g} W/K",
            f"simulated {last.t_min:.2f} min ({last.t_min * 60 / period:.1f} revolutions)",
            f"mean surface temperature {last.mean_surface_K:.3f} K, sigma {last.sigma_K:.3f} K, "
            f"min {last.min_K:.2f} K, max {last.max_K:.2f} K",
            *([f"camera-facing hemispheres: mean {last.facing_mean_K:.3f} K, sigma "
               f"{last.facing_sigma_K:.3f} K (cells {params['cells']})"] if cells else []),
            f"RFSA at the end: {r0.rfsa_percent[-1]:.2f} % (opening 0), "
            f"{r2.rfsa_percent[-1]:.2f} % (opening 2 mm)",
            f"energy: walls in {bal['E_walls_in_J']:.4g} J, loss {bal['E_loss_J']:.4g} J, "
            f"stored {bal['E_stored_J']:.4g} J, closure {bal['closure_relative']:.2e} (relative), "
            f"gas share of wall heat {100 * bal['gas_share_of_wall_heat']:.2f} %",
            "figures: mean_temperature.png, distributions.png, rfsa.png, topview_final.png, "
            + ("distributions_facing.png, topview_facing_final.png, " if cells else "")
            + "thermogram/ (camera images and curves)"]
    replay = params.get("replay")
    if replay:
        start, end = replay["window"]
        text.insert(2, f"fully coupled to {end * dt / 60:.2f} min (steady after revolution "
                       f"{replay['steady_revolution']}, window of revolutions "
                       f"{round(start * dt / period)}-{round(end * dt / period)}), then replayed "
                       f"({replay.get('assignment', 'own')} assignment)")
    (run / "summary.txt").write_text("\n".join(text) + "\n")
    print("\n".join(text))
    return 0


def parser() -> argparse.ArgumentParser:
    from postprocess.camera import CAMERA_HEIGHT, CAMERA_RESOLUTION
    from postprocess.radiometry import POM_EMISSIVITY, REFLECTED_TEMPERATURE
    from postprocess.thermogram import ARM_TOLERANCE_DEG, METAL_EMISSIVITY
    ap = argparse.ArgumentParser(prog="python -m postprocess", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("temperatures", help="mean/volume-mean/min/max/sigma over time -> CSV")
    p.add_argument("run"); p.add_argument("--out")
    p.set_defaults(func=cmd_temperatures)
    p = sub.add_parser("mean-temperature", help="mean surface temperature vs time of runs (Fig. 9)")
    p.add_argument("runs", nargs="+"); p.add_argument("--out")
    p.set_defaults(func=cmd_mean_temperature)
    p = sub.add_parser("distributions", help="temperature frequency distributions (Fig. 12)")
    p.add_argument("runs", nargs="+")
    p.add_argument("--times", type=float, nargs="+", default=DEFAULT_TIMES, help="[min]")
    p.add_argument("--bin-width", type=float, default=0.25, help="[K]")
    p.add_argument("--facing", action="store_true",
                   help="the camera-facing (upward) hemispheres' temperature (runs with --cells)")
    p.add_argument("--out")
    p.set_defaults(func=cmd_distributions)
    p = sub.add_parser("rfsa", help="RFSA over time of a run, at opening 0 and --opening-radius")
    p.add_argument("run")
    p.add_argument("--opening-radius", type=float, default=0.002, help="[m]")
    p.add_argument("--pixel", type=float, default=5e-4, help="[m]")
    p.add_argument("--last-revolutions", type=float, default=5.0)
    p.add_argument("--camera-height", type=float, help=CAMERA_HELP)
    p.add_argument("--out")
    p.set_defaults(func=cmd_rfsa)
    p = sub.add_parser("rfsa-table", help="steady-state RFSA of a sweep vs Table A2 (Fig. 4)")
    p.add_argument("sweep")
    p.add_argument("--opening-radius", type=float, default=0.002, help="[m]")
    p.add_argument("--last-revolutions", type=float, default=5.0)
    p.add_argument("--camera-height", type=float, help=CAMERA_HELP)
    p.add_argument("--out")
    p.set_defaults(func=cmd_rfsa_table)
    p = sub.add_parser("study-table", help="T and sigma per angle/mode at 10/15/30/100 min "
                                          "vs the paper (make study)")
    p.add_argument("study", help="directory of the study's case directories")
    p.add_argument("--out")
    p.set_defaults(func=cmd_study_table)
    p = sub.add_parser("heat-loss", help="alpha*A per angle from eq. 13 (default: Table A2)")
    from postprocess.heat_loss import TABLE_A2
    p.add_argument("--table", default=str(TABLE_A2),
                   help="CSV with angle_deg, rfsa_percent, final_temperature_adiabatic_K")
    p.set_defaults(func=cmd_heat_loss)
    p = sub.add_parser("energy", help="energy balance of a run from its ledger")
    p.add_argument("run")
    p.set_defaults(func=cmd_energy)
    p = sub.add_parser("mechanism", help="H_g vs H_c share and particle-particle weight (section 4.2)")
    p.add_argument("run"); p.add_argument("--compare", help="a run with another switch, e.g. --pp off")
    p.set_defaults(func=cmd_mechanism)
    p = sub.add_parser("topview", help="top view coloured by surface temperature (Fig. 5/6)")
    p.add_argument("run"); p.add_argument("--time", type=float, help="[min]"); p.add_argument("--out")
    p.add_argument("--facing", action="store_true",
                   help="coloured by the camera-facing (upward) hemispheres (runs with --cells)")
    p.set_defaults(func=cmd_topview)
    p = sub.add_parser("parity", help="simulated vs measured temperature (Fig. 10)")
    p.add_argument("run"); p.add_argument("measured", help="CSV time_s,temperature_K"); p.add_argument("--out")
    p.set_defaults(func=cmd_parity)
    p = sub.add_parser("subcycling", help="compare thermal sub-cycling intervals of one run")
    p.add_argument("run")
    p.set_defaults(func=cmd_subcycling)
    p = sub.add_parser("thermogram", help="synthetic infrared camera: thermograms and the "
                                          "paper's P1-P8 evaluation (Fig. 6, 10)")
    p.add_argument("run")
    p.add_argument("--times", type=float, nargs="+", default=DEFAULT_TIMES,
                   help="[min] images at the evaluated frames nearest these times")
    p.add_argument("--camera-height", type=float, default=CAMERA_HEIGHT,
                   help="[m] above the floor, on the axis")
    p.add_argument("--resolution", type=parse_resolution, default=CAMERA_RESOLUTION,
                   help="COLUMNSxROWS (default %(default)s)")
    p.add_argument("--emissivity", type=float, default=POM_EMISSIVITY,
                   help="camera setting (default: POM's, %(default)s)")
    p.add_argument("--reflected-temperature", type=float, default=REFLECTED_TEMPERATURE,
                   help="[K] (default %(default)s)")
    p.add_argument("--metal-emissivity", type=float, default=METAL_EMISSIVITY,
                   help="true emissivity of floor, blades, shaft, wall (default %(default)s: "
                        "assumed blackened)")
    p.add_argument("--arm-angle", type=float, default=0.0,
                   help="[deg] evaluate the frames with the arm here (0: its position at t = 0)")
    p.add_argument("--arm-tolerance", type=float, default=ARM_TOLERANCE_DEG,
                   help="[deg] how far from --arm-angle a frame's arm may be")
    p.add_argument("--animation", action="store_true", help="also thermogram.gif of the image frames")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--out", help="default RUN/thermogram")
    p.set_defaults(func=cmd_thermogram)
    p = sub.add_parser("camera-figures", help="camera curves and parity of several runs "
                                              "(after thermogram) with the paper's differences")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", required=True, help="directory of the figures and camera_deviation.csv")
    p.set_defaults(func=cmd_camera_figures)
    p = sub.add_parser("layers", help="multilayer bed: heating per layer and seen from above")
    p.add_argument("run")
    p.add_argument("--layers", type=int, help="layers to tell apart (default: the run's)")
    p.add_argument("--out", help="default RUN/layers.csv")
    p.set_defaults(func=cmd_layers)
    p = sub.add_parser("layers-figure", help="the layer curves of several runs (after layers)")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", required=True, help="the figure (.png); its data beside it (.csv)")
    p.add_argument("--columns", type=int, default=2, help="panels per row")
    p.set_defaults(func=cmd_layers_figure)
    p = sub.add_parser("continuous", help="fed floor: hold-up, residence times, discharge "
                                          "temperatures, heat duty, Little's law")
    p.add_argument("run")
    p.add_argument("--from-min", type=float,
                   help="start of the steady window [min] (default: half the run)")
    p.add_argument("--bin-seconds", type=float, default=5.0, help="residence histogram bins [s]")
    p.set_defaults(func=cmd_continuous)
    p = sub.add_parser("continuous-table", help="the continuous.csv of several fed runs and "
                                                "their figure (hold-up, residence, discharge T)")
    p.add_argument("runs", nargs="+")
    p.add_argument("--out", required=True,
                   help="the table (.csv); the figure beside it (STEM_figure.png)")
    p.add_argument("--bin-seconds", type=float, default=5.0, help="residence time bins [s]")
    p.add_argument("--bin-kelvin", type=float, default=0.5, help="discharge temperature bins [K]")
    p.set_defaults(func=cmd_continuous_table)
    p = sub.add_parser("report", help="all CSVs, figures and summary.txt of one run")
    p.add_argument("run")
    p.set_defaults(func=cmd_report)
    return ap


def main(argv=None) -> int:
    a = parser().parse_args(argv)
    try:
        return a.func(a)
    except (DumpFormatError, TableFormatError, CameraError, SceneError, RadiometryError,
            ThermogramError, FileNotFoundError) as exc:
        print(f"python -m postprocess {a.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
