"""Figures (PNG) from analysed data; each also writes the CSV behind it."""
from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from postprocess.tables import write_csv  # noqa: E402


def save_figure(fig, png: Path, header: list[str], rows,
                rect: tuple[float, float, float, float] = (0, 0, 1, 1)) -> Path:
    """Write the PNG and, beside it, the CSV of the data it shows (rect: the
    part of the figure the axes fill, leaving room for a figure legend)."""
    fig.tight_layout(rect=rect)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)
    plt.close(fig)
    write_csv(png.with_suffix(".csv"), header, rows)
    return png


def line_plot(series: dict[str, tuple[np.ndarray, np.ndarray]], png: Path, xlabel: str,
              ylabel: str, header: list[str], title: str = "", x_scale: float = 1.0) -> Path:
    """One line per label; the CSV holds the unscaled x."""
    fig, ax = plt.subplots(figsize=(6, 4))
    rows = []
    for label, (x, y) in series.items():
        ax.plot(np.asarray(x) * x_scale, y, label=label)
        rows += [(label, a, b) for a, b in zip(x, y)]
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.legend()
    ax.grid(alpha=0.3)
    return save_figure(fig, png, header, rows)


def plot_mean_temperature(series: dict[str, tuple[np.ndarray, np.ndarray]], png: Path,
                          title: str = "mean particle surface temperature") -> Path:
    """Fig. 9 style: label -> (t_min, T_mean_K)."""
    return line_plot(series, png, "t [min]", "mean surface temperature [K]",
                     ["label", "t_min", "mean_surface_temperature_K"], title)


def plot_distributions(dists: dict[str, list[tuple[float, np.ndarray, np.ndarray, float]]],
                       png: Path) -> Path:
    """Fig. 12 style: label -> [(t_min, bin centres, density, sigma)], one panel per time."""
    times = sorted({d[0] for v in dists.values() for d in v})
    fig, axes = plt.subplots(1, max(len(times), 1), figsize=(4 * max(len(times), 1), 3.5),
                             squeeze=False)
    rows = []
    for k, t in enumerate(times):
        ax = axes[0, k]
        for label, entries in dists.items():
            for (tm, c, d, s) in entries:
                if tm == t:
                    ax.step(c, d, where="mid", label=f"{label} (σ = {s:.2f} K)")
                    rows += [(label, tm, a, b) for a, b in zip(c, d)]
        ax.set_title(f"t = {t:g} min")
        ax.set_xlabel("T [K]")
        ax.set_ylabel("probability density [1/K]")
        ax.legend(fontsize=7)
    return save_figure(fig, png, ["label", "t_min", "T_bin_centre_K", "density_per_K"], rows)


def plot_rfsa_series(t_s: np.ndarray, rfsa: dict[str, np.ndarray], png: Path,
                     rotation_period: float) -> Path:
    return line_plot({k: (t_s, v) for k, v in rfsa.items()}, png, "revolutions", "RFSA [%]",
                     ["label", "t_s", "rfsa_percent"], x_scale=1.0 / rotation_period)


def plot_rfsa_vs_angle(angles, simulated, spread, paper_angles, paper_rfsa, png: Path,
                       opened=None, opened_spread=None, opening_mm: float = 2.0,
                       camera_height: float | None = None) -> Path:
    """Fig. 4 style: steady-state RFSA against the blade angle (camera_height [m]:
    the pinhole camera the top view was read with, None for the straight view)."""
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(paper_angles, paper_rfsa, "k--o", label="paper, Table A2 (DEM)")
    ax.errorbar(angles, simulated, yerr=spread, fmt="s-", color="C0", capsize=3,
                label="this project, opening 0 (mean ± σ, last revolutions)")
    if opened is not None:
        ax.errorbar(angles, opened, yerr=opened_spread, fmt="^-", color="C1", capsize=3,
                    label=f"this project, opening {opening_mm:g} mm")
    ax.set_xlabel("blade angle β [°]")
    ax.set_ylabel("RFSA [%]")
    ax.set_title("straight top view" if camera_height is None else
                 f"camera {camera_height:g} m above the floor", fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    return save_figure(fig, png, ["angle_deg", "rfsa_percent", "rfsa_sigma_percent"],
              zip(angles, simulated, spread))


def plot_parity(sim_T: np.ndarray, meas_T: np.ndarray, png: Path, label: str) -> Path:
    """Fig. 10 style: simulated over measured temperature at equal times."""
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    lo, hi = min(sim_T.min(), meas_T.min()) - 1, max(sim_T.max(), meas_T.max()) + 1
    ax.plot([lo, hi], [lo, hi], "k--", lw=1)
    ax.plot(meas_T, sim_T, "o", ms=4, label=label)
    ax.set_xlabel("measured T [K]")
    ax.set_ylabel("simulated T [K]")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.legend(fontsize=8)
    return save_figure(fig, png, ["measured_K", "simulated_K"], zip(meas_T, sim_T))


def render_bed_top_view(x, y, z, radius, temperature, geometry_dir: Path, arm_angle: float,
                        png: Path, size: int = 900, clim=None) -> Path:
    """Fig. 5/6 style: particles coloured by surface temperature, blades at their angle."""
    import pyvista as pv

    plotter = pv.Plotter(off_screen=True, window_size=(size, size))
    plotter.set_background("white")
    plotter.add_mesh(pv.read(geometry_dir / "floor.stl"), color="#9a9a9a")
    blades = pv.read(geometry_dir / "blades.stl")
    blades.rotate_z(np.degrees(arm_angle), point=(0, 0, 0), inplace=True)
    plotter.add_mesh(blades, color="#1f4e9c")
    shaft = pv.read(geometry_dir / "shaft.stl")
    r_s = float(np.hypot(shaft.points[:, 0], shaft.points[:, 1]).max())
    plotter.add_mesh(pv.Disc(center=(0, 0, 0.16), inner=0, outer=r_s, c_res=60), color="#3a3a3a")
    cloud = pv.PolyData(np.column_stack([x, y, z]))
    cloud["surface temperature [K]"] = np.asarray(temperature)
    cloud["r"] = np.asarray(radius)
    glyphs = cloud.glyph(scale="r", geom=pv.Sphere(radius=1.0, theta_resolution=16,
                                                   phi_resolution=16), orient=False)
    plotter.add_mesh(glyphs, scalars="surface temperature [K]", cmap="inferno", clim=clim,
                     scalar_bar_args={"color": "black", "title": "surface temperature [K]",
                                      "fmt": "%.1f"})
    plotter.view_xy()
    plotter.enable_parallel_projection()
    png.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(png))
    plotter.close()
    return png


def plot_replay_against_ensemble(panels: dict[str, dict[str, tuple[np.ndarray, np.ndarray,
                                                                 np.ndarray]]],
                                 png: Path, tolerance_K: float) -> Path:
    """Deviation of the mean surface temperature (top row) and of sigma
    (bottom row) from the coupled ensemble's mean [K] against time [s], one
    column per panel (blade angle).  Series whose label starts with
    "coupled" (one realisation against the others) are drawn grey; the band
    is +-tolerance_K.  One legend for all panels, one colour per label."""
    fig, axes = plt.subplots(2, len(panels), figsize=(4.2 * len(panels), 6.6), squeeze=False,
                             sharex="col")
    labels = sorted({k for series in panels.values() for k in series if not k.startswith("coupled")})
    colour = {k: f"C{i}" for i, k in enumerate(labels)}
    handles = {}
    rows = []
    for col, (panel, series) in enumerate(panels.items()):
        for row in (0, 1):
            ax = axes[row, col]
            ax.axhspan(-tolerance_K, tolerance_K, color="0.9")
            for label, (t, d_mean, d_sigma) in series.items():
                grey = label.startswith("coupled")
                line, = ax.plot(t, d_mean if row == 0 else d_sigma,
                                color="0.5" if grey else colour[label], lw=1 if grey else 1.8)
                handles.setdefault("coupled realisations, each against the others" if grey
                                   else label, line)
            ax.axhline(0, color="k", lw=0.5)
            ax.grid(alpha=0.3)
            if row == 0:
                ax.set_title(panel)
            else:
                ax.set_xlabel("t [s]")
            if col == 0:
                ax.set_ylabel(f"Δ {'mean' if row == 0 else 'σ'} from the coupled ensemble [K]")
        for label, (t, d_mean, d_sigma) in series.items():
            rows += [(panel, label, a, b, c) for a, b, c in zip(t, d_mean, d_sigma)]
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=2, fontsize=8)
    return save_figure(fig, png, ["panel", "series", "t_s", "d_mean_K", "d_sigma_K"], rows,
                       rect=(0, 0.08, 1, 1))


def plot_thermogram(reading: np.ndarray, true: np.ndarray, png: Path, half_width_m: float,
                    half_height_m: float, points: list[tuple[str, float, float, float]],
                    title: str, clim: tuple[float, float] | None = None) -> Path:
    """Fig. 6 style: the camera's radiometric reading and the true surface
    temperatures side by side [K], floor-level extent [m]; ``points``:
    (name, x, y, reading) of the measuring points, circled in the reading."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    extent = (-half_width_m, half_width_m, -half_height_m, half_height_m)
    clim = clim or (float(np.nanmin(true)), float(np.nanmax(true)))
    for ax, image, label in ((axes[0], reading, "camera reading"), (axes[1], true, "true surface")):
        im = ax.imshow(image, cmap="inferno", extent=extent, vmin=clim[0], vmax=clim[1],
                       interpolation="nearest")
        ax.set_title(label, fontsize=10)
        ax.set_xlabel("x [m]")
        fig.colorbar(im, ax=ax, label="T [K]", fraction=0.046, pad=0.03)
    axes[0].set_ylabel("y [m]")
    for name, x, y, value in points:
        axes[0].plot(x, y, "o", mfc="none", mec="cyan" if np.isfinite(value) else "0.6", ms=6)
        axes[0].annotate(name, (x, y), color="cyan", fontsize=7, xytext=(3, 3),
                         textcoords="offset points")
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, png, ["point", "x_m", "y_m", "reading_K"], points)


def plot_camera_curves(curves: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]],
                       png: Path) -> Path:
    """One panel per run: label -> {curve name: (t_min, T_K)}."""
    fig, axes = plt.subplots(1, len(curves), figsize=(4.6 * len(curves), 4), squeeze=False)
    rows = []
    for ax, (panel, series) in zip(axes[0], curves.items()):
        for name, (t, T) in series.items():
            ax.plot(t, T, label=name, lw=1.5)
            rows += [(panel, name, a, b) for a, b in zip(t, T)]
        ax.set_title(panel, fontsize=10)
        ax.set_xlabel("t [min]")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("temperature [K]")
    axes[0, 0].legend(fontsize=7)
    return save_figure(fig, png, ["run", "curve", "t_min", "T_K"], rows)


def plot_camera_parity(pairs: dict[str, tuple[np.ndarray, np.ndarray]], png: Path) -> Path:
    """Fig. 10 style: the camera-evaluated temperature (x) against the mean
    over all particles' surfaces (y) at equal times, one marker set per run."""
    fig, ax = plt.subplots(figsize=(4.8, 4.6))
    rows = []
    lo = min(np.nanmin(np.r_[c, a]) for c, a in pairs.values()) - 1
    hi = max(np.nanmax(np.r_[c, a]) for c, a in pairs.values()) + 1
    ax.plot([lo, hi], [lo, hi], "k--", lw=1)
    for label, (cam, all_) in pairs.items():
        ax.plot(cam, all_, "o", ms=3.5, label=label)
        rows += [(label, a, b) for a, b in zip(cam, all_)]
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("camera, mean of P1–P8 [K]")
    ax.set_ylabel("simulation, mean over all particle surfaces [K]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return save_figure(fig, png, ["run", "camera_K", "all_particles_K"], rows)


def write_animation(images: list[np.ndarray], gif: Path, clim: tuple[float, float],
                    seconds_per_frame: float = 0.2) -> Path:
    """The readings as an animated GIF (inferno colours, no axes)."""
    from PIL import Image
    cmap = plt.get_cmap("inferno")
    frames = [Image.fromarray((cmap(np.clip((im - clim[0]) / (clim[1] - clim[0]), 0, 1))[..., :3]
                               * 255).astype(np.uint8)) for im in images]
    gif.parent.mkdir(parents=True, exist_ok=True)
    frames[0].save(gif, save_all=True, append_images=frames[1:],
                   duration=int(seconds_per_frame * 1000), loop=0)
    return gif


def plot_distribution_grid(panels: dict[str, dict[str, tuple]], png: Path, columns: int,
                           reference_marker: str = "coupled") -> Path:
    """Fig. 12 style on a grid: panel title -> {label: (bin centres [K],
    density [1/K][, sigma [K]])}.  A label keeps its colour in every panel;
    labels containing ``reference_marker`` are drawn thicker; a sigma goes
    into the legend."""
    rows_n = max(1, -(-len(panels) // columns))
    fig, axes = plt.subplots(rows_n, columns, figsize=(3.6 * columns, 2.9 * rows_n),
                             squeeze=False)
    rows = []
    colours: dict[str, str] = {}

    def series_key(label: str) -> str:       # "coupled (3)" and "coupled (1)": one colour
        return re.sub(r" \(\d+\)", "", label)
    for series in panels.values():
        for label in series:
            colours.setdefault(series_key(label), f"C{len(colours) % 10}")
    for ax in axes.ravel()[len(panels):]:
        ax.set_visible(False)
    for ax, (title, series) in zip(axes.ravel(), panels.items()):
        for label, (c, d, *sigma) in series.items():
            ref = reference_marker in label
            shown = f"{label}, σ {sigma[0]:.2f} K" if sigma else label
            ax.step(c, d, where="mid", label=shown, color=colours[series_key(label)],
                    lw=2.0 if ref else 1.2)
            rows += [(title, label, a, b) for a, b in zip(c, d)]
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("surface temperature [K]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6)
    for ax in axes[:, 0]:
        ax.set_ylabel("density [1/K]", fontsize=8)
    return save_figure(fig, png, ["panel", "series", "T_bin_centre_K", "density_per_K"], rows)


def plot_continuous_sweep(runs: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]],
                          png: Path) -> Path:
    """Fed floors (charged at the rim, discharged at the shaft) side by side:
    label -> {"hold-up": (t [min], particles), "residence": (bin centres [s],
    density [1/s]), "discharge": (bin centres [K], density [1/K])}, one panel
    each."""
    panels = (("hold-up", "t [min]", "particles on the floor"),
              ("residence", "residence time [s]", "density [1/s]"),
              ("discharge", "discharge volume-mean temperature [K]", "density [1/K]"))
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    rows = []
    for ax, (key, xlabel, ylabel) in zip(axes, panels):
        for k, (label, series) in enumerate(runs.items()):
            x, y = series[key]
            if key == "hold-up":
                ax.plot(x, y, label=label, color=f"C{k}", lw=1.0)
            else:
                ax.step(x, y, where="mid", label=label, color=f"C{k}", lw=1.2)
            rows += [(key, label, a, b) for a, b in zip(x, y)]
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    for ax in axes[1:]:
        ax.set_title("discharged in the steady window", fontsize=9)
    return save_figure(fig, png, ["panel", "series", "x", "y"], rows)


def plot_curve_grid(panels: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]], png: Path,
                    columns: int, xlabel: str, ylabel: str) -> Path:
    """One panel per title, one line per label (the same label, the same
    colour in every panel); the CSV holds panel, curve, x, y."""
    rows_n = max(1, -(-len(panels) // columns))
    fig, axes = plt.subplots(rows_n, columns, figsize=(3.8 * columns, 3.0 * rows_n),
                             squeeze=False, sharex=True, sharey=True)
    colours: dict[str, str] = {}
    rows = []
    for ax in axes.ravel()[len(panels):]:
        ax.set_visible(False)
    for ax, (title, series) in zip(axes.ravel(), panels.items()):
        for label, (x, y) in series.items():
            colour = colours.setdefault(label, f"C{len(colours) % 10}")
            ax.plot(x, y, label=label, color=colour, lw=1.2)
            rows += [(title, label, a, b) for a, b in zip(x, y)]
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=7, labelbottom=True)   # also above an empty panel
        ax.legend(fontsize=6)
        ax.set_xlabel(xlabel, fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel(ylabel, fontsize=8)
    return save_figure(fig, png, ["panel", "curve", "x", "y"], rows)


def plot_compare_curves(curves: dict[str, tuple[np.ndarray, np.ndarray]], png: Path) -> Path:
    """Simulated probe curves (lines) over the measured ones (markers), per
    probe and run (postprocess/compare.py)."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    rows = []
    for label, (t, T) in curves.items():
        measured = label.startswith("measured")
        ax.plot(t, T, "o" if measured else "-", ms=3, lw=1.2, label=label)
        rows += [(label, float(a), float(b)) for a, b in zip(t, T)]
    ax.set_xlabel("t [min]")
    ax.set_ylabel("T [K]")
    ax.legend(fontsize=6, ncol=2)
    return save_figure(fig, png, ["label", "t_min", "T_K"], rows)


def plot_parity_groups(groups: dict[str, tuple[np.ndarray, np.ndarray]], png: Path) -> Path:
    """Fig. 10 style for several runs: simulated over measured, every probe
    and time of each run one series."""
    fig, ax = plt.subplots(figsize=(4.8, 4.8))
    rows = []
    finite = [np.concatenate([m[np.isfinite(m) & np.isfinite(s)], s[np.isfinite(m) & np.isfinite(s)]])
              for m, s in groups.values()]
    allv = np.concatenate(finite) if finite else np.array([0.0, 1.0])
    lo, hi = (float(allv.min()) - 1, float(allv.max()) + 1) if allv.size else (0.0, 1.0)
    ax.plot([lo, hi], [lo, hi], "k--", lw=1)
    for label, (m, s) in groups.items():
        ok = np.isfinite(m) & np.isfinite(s)
        ax.plot(m[ok], s[ok], "o", ms=3, label=label)
        rows += [(label, float(a), float(b)) for a, b in zip(m[ok], s[ok])]
    ax.set_xlabel("measured T [K]")
    ax.set_ylabel("simulated T [K]")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.legend(fontsize=7)
    return save_figure(fig, png, ["run", "measured_K", "simulated_K"], rows)


def plot_compare_metrics(rows: list[list], png: Path) -> Path:
    """Bias and RMSE per run and probe (and pooled) as bars; the CSV is the
    metrics table (postprocess/compare.py METRIC_COLUMNS)."""
    labels = [f"{r[0]}: {r[1]}" for r in rows]
    bias = [r[3] for r in rows]
    rmse = [r[4] for r in rows]
    fig, ax = plt.subplots(figsize=(max(5.0, 0.45 * len(rows) + 2), 4))
    x = np.arange(len(rows))
    ax.bar(x - 0.2, bias, 0.4, label="bias (simulated − measured)")
    ax.bar(x + 0.2, rmse, 0.4, label="RMSE")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(x, labels, rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("K")
    ax.legend(fontsize=8)
    return save_figure(fig, png, ["run", "probe", "n", "bias_K", "rmse_K", "largest_deviation_K",
                                  "t_largest_min"], rows)


def plot_sensitivity(points: dict, png: Path, targets: dict | None = None) -> Path:
    """The mechanics' sensitivity (cases/validation/sensitivity.py): per angle
    one column; above, per input and value the camera reading's RFSA [%]
    with its revolution-to-revolution standard deviation, the control as a
    band and Table A2's value as a line (``targets``: angle -> percent);
    below, the heap's persistence: the completed stays off the floor, mean
    and 90th percentile [revolutions], the control's mean as a line.
    ``points``: angle -> list of (label, mean, sd, stay_mean, stay_p90), the
    control first."""
    angles = sorted(points)
    fig, axes = plt.subplots(2, len(angles), figsize=(4.2 * len(angles), 9.0), squeeze=False,
                             sharey="col", gridspec_kw={"height_ratios": [1.0, 1.0]})
    rows = []
    for k, angle in enumerate(angles):
        ax, ax_stay = axes[0][k], axes[1][k]
        entries = points[angle]
        labels = [e[0] for e in entries]
        y = np.arange(len(entries))
        control = next((e for e in entries if e[0] == "control"), None)
        if control is not None:
            ax.axvspan(control[1] - control[2], control[1] + control[2], color="0.85",
                       label="control ± sd")
            ax_stay.axvline(control[3], color="0.6", label="control's mean")
        ax.errorbar([e[1] for e in entries], y, xerr=[e[2] for e in entries], fmt="o", ms=4,
                    capsize=2, color="C0")
        if targets and angle in targets:
            ax.axvline(targets[angle], color="C3", ls="--", label=f"Table A2 {targets[angle]:g} %")
        ax_stay.plot([e[3] for e in entries], y, "o", ms=4, color="C1", label="mean")
        ax_stay.plot([e[4] for e in entries], y, "x", ms=5, color="C2", label="90th percentile")
        for a in (ax, ax_stay):
            a.set_yticks(y, labels, fontsize=7)
            a.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3)
        ax.invert_yaxis()
        ax.set_xlabel("RFSA, camera reading [%]")
        ax.set_title(f"β = {angle:g}°")
        ax_stay.set_xlabel("a stay off the floor [revolutions]")
        rows += [(angle, *e) for e in entries]
    return save_figure(fig, png, ["angle_deg", "point", "rfsa_camera_percent", "sd_percent",
                                  "stay_off_floor_mean_rev", "stay_off_floor_p90_rev"], rows)


def plot_furnace(floors: list[dict], png: Path, title: str = "") -> Path:
    """A furnace at a glance (cases/furnace.py): per floor, top first, the
    solids' discharge temperature (volume mean, ± its spread) beside the gas
    above the floor [K], and the mean residence time (± its standard error)
    [s]. ``floors``: dicts with floor, discharge_T_mean_K,
    discharge_T_mean_sd_K, gas_K, residence_mean_s, residence_se_s."""
    k = [f["floor"] for f in floors]
    fig, (ax_t, ax_w) = plt.subplots(1, 2, figsize=(9, 4), sharey=True)
    ax_t.errorbar([f["discharge_T_mean_K"] for f in floors], k,
                  xerr=[f["discharge_T_mean_sd_K"] for f in floors], fmt="o-", capsize=3,
                  label="solids leaving (mean ± sd)")
    ax_t.plot([f["gas_K"] for f in floors], k, "s--", label="gas above the floor")
    ax_t.set_xlabel("temperature [K]")
    ax_t.set_ylabel("floor (top first)")
    ax_t.invert_yaxis()
    ax_t.set_yticks(k)
    ax_t.legend(fontsize=8)
    ax_w.errorbar([f["residence_mean_s"] for f in floors], k,
                  xerr=[f["residence_se_s"] for f in floors], fmt="o-", capsize=3)
    ax_w.set_xlabel("mean residence time [s]")
    if title:
        fig.suptitle(title)
    keys = ["floor", "discharge_T_mean_K", "discharge_T_mean_sd_K", "gas_K", "residence_mean_s",
            "residence_se_s"]
    return save_figure(fig, png, keys, [[f[c] for c in keys] for f in floors])


def plot_furnace_residence(through_s: np.ndarray, convolution_s: np.ndarray, png: Path,
                           title: str = "") -> Path:
    """The residence-time distribution through a furnace [s]: of the
    particles followed from the top floor's charge to the bottom floor's
    discharge, against the convolution of the floors' own distributions
    (cases/furnace.py furnace_residence)."""
    top = float(np.percentile(np.concatenate([through_s, convolution_s]), 99.5))
    edges = np.linspace(0.0, top, 41)
    fig, ax = plt.subplots(figsize=(6, 4))
    h_through, _ = np.histogram(through_s, edges, density=True)
    h_conv, _ = np.histogram(convolution_s, edges, density=True)
    mid = 0.5 * (edges[1:] + edges[:-1])
    ax.step(mid, h_through, where="mid", label=f"followed through ({through_s.size})")
    ax.plot(mid, h_conv, "--", label="convolution of the floors'")
    ax.set_xlabel("residence time through the furnace [s]")
    ax.set_ylabel("density [1/s]")
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    keys = ["residence_s", "through_density_per_s", "convolution_density_per_s"]
    return save_figure(fig, png, keys, [[m, a, b] for m, a, b in zip(mid, h_through, h_conv)])
