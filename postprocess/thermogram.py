"""The paper's infrared evaluation taken in the simulation (section 4.1, Fig. 6).

Every chosen dump is rendered by the synthetic camera (camera.py) and read
radiometrically (radiometry.py).  The evaluation follows the experiment:
frames with the arm at the same angle, eight measuring points fixed in the
arm's frame (conventions §6: P1–P4 15° ahead of the arm in the sense of
rotation, P5–P8 45° ahead, at 70/120/180/240 mm), each the mean reading over
a disc of 5 mm radius where it shows a particle (a point on bare floor or a
blade is skipped in that frame).  Beside it, per frame: the mean reading of
all particle pixels, the mean surface temperature of all particles (the
simulation's curve, Fig. 9) and of the particles the camera sees at all.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.camera import (
    CAMERA_HEIGHT,
    CAMERA_RESOLUTION,
    PARTICLE,
    SURROUNDINGS,
    Camera,
    Scene,
    SurfaceField,
    Thermogram,
    render,
)
from postprocess.case import read_case
from postprocess.errors import HearthError
from postprocess.radiometry import POM_EMISSIVITY, REFLECTED_TEMPERATURE, Radiometer, check_emissivity
from postprocess.runfiles import dump_files, file_step
from postprocess.sphere_cells import surface_field, upward_mean
from postprocess.tables import write_csv
from postprocess.temperatures import DEFAULT_TIMES

#: Measuring points (conventions §6): radii [m], lead ahead of the arm in the
#: sense of rotation of P1–P4 and P5–P8 [deg], reading disc radius [m].
POINT_RADII = (0.070, 0.120, 0.180, 0.240)
POINT_LEADS_DEG = (15.0, 45.0)
POINT_DISC_RADIUS = 0.005
#: Emissivity of the floor, blades, shaft and wall: assumed as POM's (surfaces
#: blackened for the thermography; bare aluminium would be about 0.1).
METAL_EMISSIVITY = 0.95
#: Frames count as "the arm at the same position" within this angle [deg].
ARM_TOLERANCE_DEG = 5.0


class ThermogramError(HearthError, ValueError):
    """A run or option the camera evaluation cannot use."""


@dataclass(frozen=True)
class MeasuringPoints:
    """P1..P(n·m) in the arm's frame: every radius at every lead, leads outer."""
    radii: tuple[float, ...] = POINT_RADII
    leads_deg: tuple[float, ...] = POINT_LEADS_DEG
    disc_radius: float = POINT_DISC_RADIUS
    #: the height at which the points are marked: the top of a resting particle [m]
    height: float = 0.02

    @property
    def names(self) -> list[str]:
        return [f"P{k + 1}" for k in range(len(self.radii) * len(self.leads_deg))]

    def positions(self, arm_angle: float, sense: float) -> np.ndarray:
        """World (x, y) of every point [m] with the arm at ``arm_angle`` [rad];
        sense: +1 anticlockwise, −1 clockwise rotation seen from above."""
        out = []
        for lead in self.leads_deg:
            phi = arm_angle + math.copysign(math.radians(lead), sense)
            out += [(r * math.cos(phi), r * math.sin(phi)) for r in self.radii]
        return np.array(out)

    def discs(self, camera: Camera, xy: np.ndarray) -> list[np.ndarray]:
        """Pixel masks of the reading discs around the points' positions xy
        (:meth:`positions`), each disc projected at ``height``."""
        cols, rows = camera.project(xy[:, 0], xy[:, 1], np.full(len(xy), self.height))
        radius_px = self.disc_radius / ((camera.height - self.height) * camera.pitch)
        nx, ny = camera.resolution
        C, R = np.meshgrid(np.arange(nx) + 0.5, np.arange(ny) + 0.5, indexing="xy")
        return [(C - c) ** 2 + (R - r) ** 2 <= radius_px ** 2 for c, r in zip(cols, rows)]


def emissivity_image(kind: np.ndarray, particle_emissivity: float = POM_EMISSIVITY,
                     metal_emissivity: float = METAL_EMISSIVITY) -> np.ndarray:
    """True emissivity of the surface in every pixel (the surroundings black)."""
    check_emissivity("particle emissivity", particle_emissivity)
    check_emissivity("metal emissivity", metal_emissivity)
    eps = np.full(kind.shape, metal_emissivity)
    eps[kind == PARTICLE] = particle_emissivity
    eps[kind == SURROUNDINGS] = 1.0
    return eps


def read_points(reading: np.ndarray, thermogram: Thermogram, discs: list[np.ndarray]) -> np.ndarray:
    """The mean reading over each disc's particle pixels [K]; NaN where the
    disc shows no particle (skipped, as in the experiment)."""
    on = thermogram.kind == PARTICLE
    out = np.full(len(discs), np.nan)
    for k, d in enumerate(discs):
        sel = d & on
        if sel.any():
            out[k] = reading[sel].mean()
    return out


@dataclass
class CameraFrame:
    """A frame's evaluation: its thermogram, the radiometric reading [K], the
    point readings [K] and the particle means [K]."""
    thermogram: Thermogram
    reading: np.ndarray
    points: np.ndarray
    particle_pixels_mean: float
    surface_mean: float
    visible_surface_mean: float
    visible_fraction: float
    point_positions: np.ndarray       # (x, y) of the measuring points [m]
    facing_surface_mean: float = math.nan   # with cells: the upward hemispheres' mean [K]


def evaluate(camera: Camera, scene: Scene, radiometer: Radiometer, points: MeasuringPoints,
             t_s: float, x, y, z, radius, surface_temperature,
             metal_emissivity: float = METAL_EMISSIVITY,
             field: SurfaceField | None = None) -> CameraFrame:
    """Render one frame and evaluate it as the experiment does (``field``:
    orientation-resolved particles, each pixel at the temperature of its cell)."""
    T = np.asarray(surface_temperature, dtype=float)
    th = render(camera, scene, t_s, x, y, z, radius, T, field)
    reading = radiometer.read(th.temperature, emissivity_image(th.kind, POM_EMISSIVITY,
                                                               metal_emissivity))
    sense = math.copysign(1.0, scene.rig.angular_velocity)
    xy = points.positions(th.arm_angle, sense)
    values = read_points(reading, th, points.discs(camera, xy))
    seen = np.unique(th.particle[th.particle >= 0])
    on = th.kind == PARTICLE
    return CameraFrame(th, reading, values,
                       float(reading[on].mean()) if on.any() else math.nan,
                       float(T.mean()), float(T[seen].mean()) if seen.size else math.nan,
                       seen.size / T.size if T.size else math.nan, xy,
                       float(upward_mean(field.cells, field.orientation, field.temperatures).mean())
                       if field is not None else math.nan)


def type_pixel_means(frame: CameraFrame, particle_types: np.ndarray,
                     atom_types: list[int]) -> list[float]:
    """A mixture's camera reading per particle type [K]: the mean over the
    particle pixels showing a particle of each of ``atom_types``
    (``particle_types``: each particle's atom type; NaN where none shows)."""
    th = frame.thermogram
    on = th.kind == PARTICLE
    shown = np.where(on, particle_types[np.clip(th.particle, 0, None)], -1)
    return [float(frame.reading[shown == t].mean()) if (shown == t).any() else math.nan
            for t in atom_types]


def arm_offset_deg(arm_angle: float, reference_deg: float) -> float:
    """Smallest angle between the arm and a reference position [deg]."""
    d = (math.degrees(arm_angle) - reference_deg + 180.0) % 360.0 - 180.0
    return abs(d)


CURVE_COLUMNS = ["t_min", "arm_angle_deg", "points_mean_K", "points_upstream_K",
                 "points_ahead_K", "particle_pixels_mean_K", "surface_mean_K",
                 "visible_surface_mean_K", "visible_fraction", "facing_surface_mean_K"]


def curve_row(t_min: float, frame: CameraFrame, points: MeasuringPoints) -> list[float]:
    """One CSV row of CURVE_COLUMNS + the points' names."""
    n = len(points.radii)
    v = frame.points

    def mean(a):
        return float(np.nanmean(a)) if np.isfinite(a).any() else math.nan

    arm = math.degrees(frame.thermogram.arm_angle) % 360.0
    return [t_min, arm, mean(v), mean(v[:n]), mean(v[n:]), frame.particle_pixels_mean,
            frame.surface_mean, frame.visible_surface_mean, frame.visible_fraction,
            frame.facing_surface_mean, *v]


def heating_deviation(t_min: np.ndarray, camera_K: np.ndarray, all_K: np.ndarray,
                      end_min: float | None = None) -> tuple[float, float, float]:
    """Largest |camera − all-particle mean| during heating, the time of it
    [min], and the difference at the last time (or at ``end_min``) [K]
    (camera − all; signed)."""
    ok = np.isfinite(camera_K) & np.isfinite(all_K)
    if not ok.any():
        raise ThermogramError("no frame with both curves")
    t, c, a = t_min[ok], camera_K[ok], all_K[ok]
    k = int(np.argmax(np.abs(c - a)))
    j = len(t) - 1 if end_min is None else int(np.argmin(np.abs(t - end_min)))
    return float(c[k] - a[k]), float(t[k]), float(c[j] - a[j])


def write_vti(path: Path, frame: CameraFrame, camera: Camera) -> Path:
    """The frame as a VTK image (ParaView): reading, true temperature, kind."""
    import pyvista as pv
    nx, ny = camera.resolution
    img = pv.ImageData(dimensions=(nx + 1, ny + 1, 1),
                       spacing=(camera.pitch * camera.height,) * 2 + (1.0,),
                       origin=(-nx / 2 * camera.pitch * camera.height,
                               -ny / 2 * camera.pitch * camera.height, 0.0))
    # image rows run downwards, VTK's y upwards
    for name, a in (("reading_K", frame.reading), ("temperature_K", frame.thermogram.temperature),
                    ("kind", frame.thermogram.kind), ("particle", frame.thermogram.particle)):
        img.cell_data[name] = np.ascontiguousarray(a[::-1]).ravel()
    img.save(path)
    return path


@dataclass
class RunEvaluation:
    """The camera curves of a run (one row per evaluated frame, CURVE_COLUMNS
    + point names) and the frames kept for images, by time [min]."""
    header: list[str]
    rows: list[list[float]]
    frames: dict[float, CameraFrame]
    skipped: int              # dumps with the arm elsewhere


def evaluate_run(run_dir: str | Path, camera: Camera, radiometer: Radiometer,
                 points: MeasuringPoints, image_times_min: list[float] = (),
                 arm_angle_deg: float = 0.0, arm_tolerance_deg: float = ARM_TOLERANCE_DEG,
                 metal_emissivity: float = METAL_EMISSIVITY, progress=None) -> RunEvaluation:
    """Every dump of a run with the arm within ``arm_tolerance_deg`` of
    ``arm_angle_deg`` (the arm's angle from +x, 0 at t = 0), evaluated; the
    frames nearest ``image_times_min`` kept (the last if the run is shorter)."""
    from postprocess.dumps import DumpFormatError, read_dump
    from postprocess.temperatures import surface_temperature
    run_dir = Path(run_dir)
    spec = read_case(run_dir)
    dt = spec.time_step_s
    scene = Scene.of_run(run_dir)
    files = dump_files(run_dir)
    if not files:
        raise DumpFormatError(f"{run_dir / 'dump'}: no particle dumps")
    rows, kept, skipped = [], {}, 0
    chosen = []
    # a mixture: the particle pixels' reading per type too (every particle at
    # the radiometer's one emissivity)
    mixture = [t.atom_type for t in spec.bed.types] if spec.bed.types and \
        len(spec.bed.types) > 1 else []
    for f in files:
        step = file_step(f)
        arm = scene.rig.angular_velocity * step * dt
        if arm_offset_deg(arm, arm_angle_deg) > arm_tolerance_deg:
            skipped += 1
            continue
        chosen.append((step * dt / 60.0, f))
    if not chosen:
        raise ThermogramError(
            f"{run_dir}: no dump with the arm within {arm_tolerance_deg:g} deg of "
            f"{arm_angle_deg:g} deg (dumps every {spec.dump_seconds:g} s, one revolution "
            f"{spec.rotation_period_s:g} s): give --arm-angle or dump at a "
            f"multiple of the revolution")
    times = np.array([t for t, _ in chosen])
    wanted = {int(np.argmin(np.abs(times - tm))) for tm in image_times_min
              if tm <= times[-1] + 1e-9} or ({len(times) - 1} if len(image_times_min) else set())
    for k, (t_min, f) in enumerate(chosen):
        fr = read_dump(f)[0]
        frame = evaluate(camera, scene, radiometer, points, fr.timestep * dt, fr["x"], fr["y"],
                         fr["z"], fr["radius"], surface_temperature(fr), metal_emissivity,
                         surface_field(fr))
        rows.append(curve_row(t_min, frame, points)
                    + (type_pixel_means(frame, fr["type"].astype(int), mixture) if mixture else []))
        if k in wanted:
            kept[round(t_min, 4)] = frame
        if progress:
            progress(k + 1, len(chosen), t_min)
    return RunEvaluation(CURVE_COLUMNS + points.names
                         + [f"particle_pixels_mean_type{t}_K" for t in mixture], rows, kept, skipped)


def thermogram_of_run(run_dir: str | Path, times=DEFAULT_TIMES, camera_height: float = CAMERA_HEIGHT,
                      resolution: tuple[int, int] = CAMERA_RESOLUTION,
                      emissivity: float = POM_EMISSIVITY,
                      reflected_temperature: float = REFLECTED_TEMPERATURE,
                      metal_emissivity: float = METAL_EMISSIVITY, arm_angle: float = 0.0,
                      arm_tolerance: float = ARM_TOLERANCE_DEG, animation: bool = False,
                      quiet: bool = False, out: str | Path | None = None) -> Path:
    """The synthetic infrared camera on a run: images (PNG, .npz, .vti) at the
    evaluated frames nearest ``times`` [min], the curves of every frame with
    the arm at ``arm_angle`` (camera_curves.csv, written last) and their
    figures, in RUN/thermogram (or ``out``); prints progress (unless
    ``quiet``), the largest camera difference and the CSV's path."""
    from postprocess.plots import plot_camera_curves, plot_camera_parity, plot_thermogram, write_animation
    run = Path(run_dir)
    out = Path(out or run / "thermogram")
    camera = Camera(camera_height, resolution)
    radiometer = Radiometer(emissivity, reflected_temperature)
    points = MeasuringPoints()

    def progress(k, n, t):
        if not quiet and (k == n or k % 10 == 0):
            print(f"[thermogram] {run.name}: frame {k}/{n} (t = {t:.2f} min)", flush=True)

    ev = evaluate_run(run, camera, radiometer, points, times, arm_angle, arm_tolerance,
                      metal_emissivity=metal_emissivity, progress=progress)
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
    if animation and len(ev.frames) > 1:
        write_animation([f.reading for f in ev.frames.values()], out / "thermogram.gif", clim)
    label = run.name
    plot_camera_curves({label: {"camera, P1–P8": (t, cols["points_mean_K"]),
                                "camera, all particle pixels": (t, cols["particle_pixels_mean_K"]),
                                "visible particles' surfaces": (t, cols["visible_surface_mean_K"]),
                                "all particles' surfaces": (t, cols["surface_mean_K"])}},
                       out / "camera_curves.png")
    plot_camera_parity({label: (cols["points_mean_K"], cols["surface_mean_K"])},
                       out / "camera_parity.png")
    try:
        dev, at, end = heating_deviation(t, cols["points_mean_K"], cols["surface_mean_K"])
    except ThermogramError as exc:
        raise ThermogramError(f"{run}: {exc}") from None
    csv_path = write_csv(out / "camera_curves.csv.part", ev.header, ev.rows)
    csv_path.replace(out / "camera_curves.csv")     # last: the CSV marks a finished evaluation
    print(f"{run.name}: {len(ev.rows)} frames ({ev.skipped} with the arm elsewhere); camera P1–P8 "
          f"minus all-particle mean: largest {dev:+.2f} K at {at:g} min, {end:+.2f} K at "
          f"{t[-1]:g} min")
    print(out / "camera_curves.csv")
    return out / "camera_curves.csv"


#: The paper's camera-against-simulation differences (section 4.1; conventions §5):
#: beta [deg] -> (largest during heating, at the end) [K]; None: not stated.
PAPER_CAMERA_DEVIATION_K = {0: (4.3, 0.5), 45: (6.0, 0.05), 90: (None, 1.2)}


def camera_figures(runs, out: str | Path) -> Path:
    """The camera curves of several evaluated runs (after thermogram_of_run)
    side by side, their parity plot and the table of their largest
    differences beside the paper's (OUT/camera_deviation.csv); prints each
    run's line and the table's path."""
    import csv

    from postprocess.plots import plot_camera_curves, plot_camera_parity
    curves, pairs, table = {}, {}, []
    for run in map(Path, runs):
        path = run / "thermogram" / "camera_curves.csv"
        if not path.is_file():
            raise ThermogramError(f"{path}: missing (run python -m postprocess thermogram {run})")
        with open(path) as fh:
            rows = list(csv.DictReader(fh))
        col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
        spec = read_case(run)
        label = f"β = {spec.angle_deg:g}°"
        if label in curves:
            label += f" ({run.name})"
        t = col["t_min"]
        curves[label] = {"camera, P1–P8": (t, col["points_mean_K"]),
                         "camera, all particle pixels": (t, col["particle_pixels_mean_K"]),
                         "all particles' surfaces": (t, col["surface_mean_K"])}
        pairs[label] = (col["points_mean_K"], col["surface_mean_K"])
        try:
            dev, at, end = heating_deviation(t, col["points_mean_K"], col["surface_mean_K"])
            pix, pix_at, pix_end = heating_deviation(t, col["particle_pixels_mean_K"],
                                                     col["surface_mean_K"])
        except ThermogramError as exc:
            raise ThermogramError(f"{path}: {exc}") from None
        face, face_end = math.nan, math.nan      # orientation-resolved runs only
        if np.isfinite(col["facing_surface_mean_K"]).any():
            face, _, face_end = heating_deviation(t, col["facing_surface_mean_K"],
                                                  col["surface_mean_K"])
        paper = PAPER_CAMERA_DEVIATION_K.get(round(spec.angle_deg), (None, None))
        table.append([spec.angle_deg, run.name, dev, at, end, pix, pix_end, face, face_end,
                      "" if paper[0] is None else paper[0], "" if paper[1] is None else paper[1]])
    out = Path(out)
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
    return out / "camera_deviation.csv"
