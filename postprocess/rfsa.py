"""Relative free surface area, RFSA = (FA - FA_0) / A_fl (paper section 3, conventions 5).

FA is the floor area not hidden by particles or blades seen from straight
above, FA_0 the same before the arm moves, A_fl the floor (annulus) area.
An image pipeline has two parameters the paper does not state: the smallest
gap that counts as free floor, ``opening_radius`` (a morphological opening of
the free-floor mask with a disc of that radius; 0 counts every visible pixel),
and where the camera is, ``camera_height`` (a pinhole camera on the rotation
axis; None is the straight top view, the default).  A camera at finite height
sees every body's central projection, so taller bodies (heaps, blades, shaft)
hide more floor than their footprint.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

from postprocess.case import read_case, read_geometry
from postprocess.dumps import DumpFormatError, read_dump
from postprocess.errors import HearthError
from postprocess.persistence import off_floor_percent
from postprocess.rig import Rig
from postprocess.runfiles import dump_files, file_step
from postprocess.tables import read_table, write_csv
from postprocess.topview import (
    PIXEL_SIZE,
    Grid,
    annulus_mask,
    disk_structure,
    paint_discs,
    paint_prism_shadows,
    paint_sphere_shadows,
    paint_stadiums,
    projection_scale,
)


class CameraError(HearthError, ValueError):
    """A camera height the top view cannot use."""


def check_camera_height(camera_height: float, rig: Rig, z: np.ndarray, radius: np.ndarray) -> None:
    """Raise CameraError unless the camera is above every body it must see over."""
    top = max(rig.blade_top, rig.shaft_top)
    if len(z):
        top = max(top, float(np.max(np.asarray(z) + np.asarray(radius))))
    if not camera_height > top:
        raise CameraError(f"camera_height must be above the highest body in view "
                          f"({top:.3f} m: particles, blades, shaft) [m], got {camera_height}")


def free_floor_mask(rig: Rig, t: float, x: np.ndarray, y: np.ndarray, radius: np.ndarray,
                    pixel: float = PIXEL_SIZE, opening_radius: float = 0.0,
                    z: np.ndarray | None = None,
                    camera_height: float | None = None) -> tuple[np.ndarray, Grid]:
    """Pixels of visible floor at time t (particles at x, y, z with radii) [m].

    camera_height None: straight top view (footprints); otherwise a pinhole
    camera at (0, 0, camera_height), which needs the particle heights z.
    """
    grid = Grid(rig.floor_radius * 1.01, pixel)
    floor = annulus_mask(grid, rig.shaft_radius, rig.floor_radius)
    covered = np.zeros_like(floor)
    centres, axis = rig.blades_at(t)
    if camera_height is None:
        paint_discs(covered, grid, x, y, radius)
        paint_stadiums(covered, grid, centres, axis, rig.blade_half_length, rig.blade_end_radius)
    else:
        if z is None:
            raise CameraError("a camera at finite height needs the particle heights z")
        check_camera_height(camera_height, rig, z, radius)
        paint_sphere_shadows(covered, grid, x, y, z, radius, camera_height)
        paint_prism_shadows(covered, grid, centres, axis, rig.blade_half_length,
                            rig.blade_end_radius, rig.blade_bottom, rig.blade_top, camera_height)
        shaft_shadow = rig.shaft_radius * projection_scale(rig.shaft_top, camera_height)
        covered |= annulus_mask(grid, 0.0, shaft_shadow)
    return open_gaps(floor & ~covered, pixel, opening_radius), grid


def floor_hidden_by_type(rig: Rig, x: np.ndarray, y: np.ndarray, radius: np.ndarray,
                         particle_types: np.ndarray, atom_types: list[int],
                         pixel: float = PIXEL_SIZE) -> list[float]:
    """A mixture in the straight top view: the share of the floor [%] that the
    footprints of each of ``atom_types`` hide (``particle_types``: each
    particle's type; a pixel under two types counts for both)."""
    grid = Grid(rig.floor_radius * 1.01, pixel)
    floor = annulus_mask(grid, rig.shaft_radius, rig.floor_radius)
    out = []
    for t in atom_types:
        own = particle_types == t
        covered = np.zeros_like(floor)
        paint_discs(covered, grid, x[own], y[own], radius[own])
        out.append(100.0 * float((covered & floor).sum()) / float(floor.sum()))
    return out


def open_gaps(free: np.ndarray, pixel: float, opening_radius: float) -> np.ndarray:
    """Drop free-floor gaps narrower than 2 * opening_radius (0: keep all)."""
    if opening_radius <= 0:
        return free
    return ndimage.binary_opening(free, structure=disk_structure(opening_radius / pixel))


def free_area(rig: Rig, t: float, x, y, radius, pixel: float = PIXEL_SIZE,
              opening_radius: float = 0.0, z=None, camera_height: float | None = None) -> float:
    """FA [m^2]."""
    free, grid = free_floor_mask(rig, t, np.asarray(x), np.asarray(y), np.asarray(radius),
                                 pixel, opening_radius,
                                 None if z is None else np.asarray(z), camera_height)
    return float(free.sum()) * grid.pixel ** 2


def rfsa(fa: float, fa0: float, floor_area: float) -> float:
    """RFSA [%]."""
    return 100.0 * (fa - fa0) / floor_area


@dataclass
class RfsaSeries:
    t_s: np.ndarray
    rfsa_percent: np.ndarray
    fa0_m2: float
    floor_area_m2: float
    opening_radius_m: float
    pixel_m: float
    camera_height_m: float | None = None
    off_floor_percent: np.ndarray | None = None   # particles not on the floor, per dump [%]

    def steady_state(self, last_revolutions: float, rotation_period: float,
                     values: np.ndarray | None = None) -> tuple[float, float]:
        """Mean and standard deviation over the last revolutions [%] of RFSA
        (or of ``values``, one per dump, e.g. off_floor_percent)."""
        sel = self.t_s >= self.t_s[-1] - last_revolutions * rotation_period
        v = self.rfsa_percent if values is None else np.asarray(values)
        return float(np.mean(v[sel])), float(np.std(v[sel]))


def rfsa_of_run_openings(run_dir: str | Path, openings=(0.0,), pixel: float = PIXEL_SIZE,
                         camera_height: float | None = None,
                         last_revolutions: float | None = None) -> dict[float, RfsaSeries]:
    """RFSA of every particle dump of a run for each opening radius [m].

    Each dump is read and rasterised once; FA_0 is the dump at t = 0.
    camera_height [m]: None for the straight top view, else a pinhole camera
    on the axis (free_floor_mask).  last_revolutions: only the dumps of the
    run's last revolutions (and the one at t = 0), for steady-state means.
    """
    run_dir = Path(run_dir)
    spec = read_case(run_dir)
    period = spec.rotation_period_s
    dt = spec.time_step_s
    rig = Rig.from_geometry(read_geometry(run_dir), period)
    files = dump_files(run_dir)
    if not files:
        raise DumpFormatError(f"{run_dir / 'dump'}: no particle dumps")
    if last_revolutions is not None:
        first = file_step(files[-1]) - last_revolutions * period / dt - 0.5
        files = [files[0]] + [f for f in files[1:] if file_step(f) >= first]
    times, fas, off_floor = [], {r: [] for r in openings}, []
    for f in files:
        frame = read_dump(f)[0]
        t = frame.timestep * dt
        times.append(t)
        off_floor.append(off_floor_percent(frame["z"], frame["radius"]))
        free, grid = free_floor_mask(rig, t, frame["x"], frame["y"], frame["radius"], pixel,
                                     z=frame["z"], camera_height=camera_height)
        for r in openings:
            fas[r].append(float(open_gaps(free, pixel, r).sum()) * grid.pixel ** 2)
    if times[0] != 0.0:
        raise DumpFormatError(f"{files[0]}: first dump is at t = {times[0]} s, FA_0 needs t = 0")
    out = {}
    for r in openings:
        fa = np.array(fas[r])
        out[r] = RfsaSeries(np.array(times), rfsa(fa, fa[0], rig.floor_area), float(fa[0]),
                            rig.floor_area, r, pixel, camera_height, np.array(off_floor))
    return out


def rfsa_of_run(run_dir: str | Path, opening_radius: float = 0.0, pixel: float = PIXEL_SIZE,
                camera_height: float | None = None) -> RfsaSeries:
    """RFSA of every particle dump of a run at one opening radius [m]."""
    return rfsa_of_run_openings(run_dir, (opening_radius,), pixel, camera_height)[opening_radius]


def rfsa_csv(run_dir: str | Path, opening_radius: float = 0.002, pixel: float = PIXEL_SIZE,
             last_revolutions: float = 5.0, camera_height: float | None = None,
             out: str | Path | None = None) -> Path:
    """RFSA over time at opening 0 and ``opening_radius`` [m]: RUN/rfsa.csv
    (or ``out``); prints each one's steady state over the last revolutions,
    then the path."""
    spec = read_case(run_dir)
    period = spec.rotation_period_s
    res = rfsa_of_run_openings(run_dir, (0.0, opening_radius), pixel, camera_height)
    base = res[0.0]
    path = Path(out or Path(run_dir) / "rfsa.csv")
    write_csv(path, ["t_s", "revolutions", "rfsa_percent_opening_0",
                     f"rfsa_percent_opening_{opening_radius * 1e3:g}mm"],
              [(t, t / period, x, y) for t, x, y in
               zip(base.t_s, base.rfsa_percent, res[opening_radius].rfsa_percent)])
    for r, s in res.items():
        m, sd = s.steady_state(last_revolutions, period)
        print(f"opening {r * 1e3:g} mm: RFSA over the last {last_revolutions:g} revolutions "
              f"= {m:.2f} ± {sd:.2f} % (FA_0 = {100 * s.fa0_m2 / s.floor_area_m2:.2f} % of the floor)")
    print(path)
    return path


def rfsa_table(sweep: str | Path, opening_radius: float = 0.002, last_revolutions: float = 5.0,
               camera_height: float | None = None, out: str | Path | None = None) -> Path:
    """Fig. 4 and Table A2: the steady-state RFSA of every finished run
    SWEEP/beta<angle> against the paper's, SWEEP/rfsa_table.csv (or ``out``)
    and rfsa_vs_angle.png beside it; prints the table's path."""
    from postprocess.heat_loss import TABLE_A2
    from postprocess.plots import plot_rfsa_vs_angle
    rows = []
    for run in sorted(Path(sweep).glob("beta*"), key=lambda p: float(p.name[4:])):
        if not (run / "summary.json").exists():
            print(f"skipping {run}: no summary.json (unfinished)", file=sys.stderr)
            continue
        spec = read_case(run)
        period = spec.rotation_period_s
        res = rfsa_of_run_openings(run, (0.0, opening_radius), camera_height=camera_height,
                                   last_revolutions=last_revolutions)
        s0, s2 = res[0.0], res[opening_radius]
        m0, sd0 = s0.steady_state(last_revolutions, period)
        m2, sd2 = s2.steady_state(last_revolutions, period)
        off = s0.steady_state(last_revolutions, period, s0.off_floor_percent)[0]
        rows.append((spec.angle_deg, s0.t_s[-1] / period, m0, sd0, m2, sd2, off))
    if not rows:
        raise DumpFormatError(f"{sweep}: no finished runs")
    paper = read_table(TABLE_A2, ["angle_deg", "rfsa_percent"])
    path = Path(out or Path(sweep) / "rfsa_table.csv")
    write_csv(path, ["angle_deg", "revolutions", "rfsa_percent", "sigma_percent",
                     f"rfsa_percent_opening_{opening_radius * 1e3:g}mm", "sigma_opening_percent",
                     "off_floor_percent", "paper_rfsa_percent", "camera_height_m"],
              [(*r, float(paper["rfsa_percent"][np.argmin(np.abs(paper["angle_deg"] - r[0]))]),
                "" if camera_height is None else camera_height) for r in rows])
    ang = [r[0] for r in rows]
    plot_rfsa_vs_angle(ang, [r[2] for r in rows], [r[3] for r in rows],
                       paper["angle_deg"], paper["rfsa_percent"],
                       path.with_name(path.stem.replace("rfsa_table", "rfsa_vs_angle", 1) + ".png"),
                       [r[4] for r in rows], [r[5] for r in rows], opening_radius * 1e3,
                       camera_height)
    print(path)
    return path
