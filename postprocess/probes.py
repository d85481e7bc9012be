"""Probes: where and how an instrument reads the bed, evaluated on a run as
the instrument would.

A probes file (TOML) lists them::

    [[probes]]
    name = "P1"
    kind = "camera"           # the synthetic IR camera (thermogram.py)
    radius = 0.070            # m from the axis
    lead_deg = 15.0           # ahead of the arm in its sense of rotation
    disc_radius = 0.005       # m: the reading disc (particle pixels only)

    [[probes]]
    name = "TC1"
    kind = "volume"           # a thermocouple-like volume
    x = 0.15                  # m, fixed in the rig (the floor does not turn)
    y = 0.0
    z = 0.01
    radius = 0.02             # m: particles whose centres lie inside
    quantity = "mean"         # their volume-mean temperature, or "surface"

A camera probe is read in the frames with the arm at the measurement's arm
angle, exactly as thermogram.py reads P1-P8 (its MeasuringPoints are the
default probes, ``paper_camera_probes``); a volume probe in every dump, the
mean over the particles inside (NaN when none is).
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.case import read_case, read_geometry
from postprocess.dumps import DumpFormatError, read_dump
from postprocess.errors import HearthError, did_you_mean, table_number
from postprocess.runfiles import dump_files
from postprocess.temperatures import surface_temperature, volume_mean_temperature


class ProbeError(HearthError, ValueError):
    """A probes file or probe that cannot be read: names the file, the probe,
    the key, the accepted range and the value given."""


@dataclass(frozen=True)
class CameraProbe:
    name: str
    radius: float          # m
    lead_deg: float        # ahead of the arm [deg]
    disc_radius: float     # m


@dataclass(frozen=True)
class VolumeProbe:
    name: str
    x: float
    y: float
    z: float
    radius: float          # m
    quantity: str = "mean"


QUANTITIES = ("mean", "surface")
_KEYS = {"camera": ("name", "kind", "radius", "lead_deg", "disc_radius"),
         "volume": ("name", "kind", "x", "y", "z", "radius", "quantity")}


def paper_camera_probes() -> list[CameraProbe]:
    """P1-P8 of conventions 6 (thermogram.MeasuringPoints)."""
    from postprocess.thermogram import MeasuringPoints
    m = MeasuringPoints()
    return [CameraProbe(name, r, lead, m.disc_radius)
            for name, (lead, r) in zip(m.names, [(lead, r) for lead in m.leads_deg
                                                 for r in m.radii], strict=True)]


def _number(where: str, d: dict, key: str, lo: float, hi: float, unit: str) -> float:
    return table_number(where, d, key, lo, hi, unit, ProbeError, closed=True)


def read_probes(path: str | Path, floor_radius: float | None = None) -> list:
    """The probes of a probes file, each checked (against the floor's radius
    [m] when given: a probe outside the floor is refused)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ProbeError(f"{path}: {exc}") from None
    entries = data.get("probes")
    if not entries:
        raise ProbeError(f"{path}: no [[probes]]")
    probes, names = [], set()
    limit = floor_radius if floor_radius is not None else 100.0
    for k, d in enumerate(entries, start=1):
        where = f"{path}: [[probes]] {k}"
        kind = d.get("kind")
        if kind not in _KEYS:
            raise ProbeError(f"{where}: kind must be one of {', '.join(_KEYS)}, got {kind!r}")
        for key in d:
            if key not in _KEYS[kind]:
                raise ProbeError(f"{where}: unknown key '{key}' for a {kind} probe"
                                 f"{did_you_mean(key, _KEYS[kind])}")
        name = d.get("name")
        if not isinstance(name, str) or not name or name in names:
            raise ProbeError(f"{where}: name must be a new non-empty string, got {name!r}")
        names.add(name)
        where = f"{path}: probe '{name}'"
        if kind == "camera":
            probes.append(CameraProbe(name, _number(where, d, "radius", 0, limit, "m"),
                                      _number(where, d, "lead_deg", -360, 360, "deg"),
                                      _number(where, d, "disc_radius", 1e-4, 0.1, "m")))
        else:
            x, y = (_number(where, d, c, -limit, limit, "m") for c in ("x", "y"))
            if floor_radius is not None and math.hypot(x, y) > floor_radius:
                raise ProbeError(f"{where}: (x, y) = ({x:g}, {y:g}) m lies outside the floor "
                                 f"(radius {floor_radius:g} m)")
            quantity = d.get("quantity", "mean")
            if quantity not in QUANTITIES:
                raise ProbeError(f"{where}: quantity must be one of {', '.join(QUANTITIES)}, "
                                 f"got {quantity!r}")
            probes.append(VolumeProbe(name, x, y, _number(where, d, "z", -1.0, 10.0, "m"),
                                      _number(where, d, "radius", 1e-4, limit, "m"), quantity))
    return probes


#: The probes a run keeps (cases.run --probes): compare reads them when
#: --probes is not given.
RUN_PROBES = "probes.toml"


def probes_toml(probes: list) -> str:
    """The probes as a probes file (read_probes reads it back to the same)."""
    lines = ["# the probes of this run (postprocess/probes.py); written by cases.run --probes"]
    for pr in probes:
        kind = "camera" if isinstance(pr, CameraProbe) else "volume"
        lines += ["", "[[probes]]", f'name = "{pr.name}"', f'kind = "{kind}"']
        for key in _KEYS[kind][2:]:
            value = getattr(pr, key)
            lines.append(f'{key} = "{value}"' if isinstance(value, str) else f"{key} = {value!r}")
    return "\n".join(lines) + "\n"


class CameraPoints:
    """Camera probes as the camera evaluation reads them (the interface of
    thermogram.MeasuringPoints: names, positions, discs), each with its own
    radius, lead and disc."""

    def __init__(self, probes: list[CameraProbe], height: float = 0.02):
        self.probes = list(probes)
        self.height = height               # marked on top of a resting particle [m]
        self.radii = tuple(p.radius for p in self.probes)

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.probes]

    def positions(self, arm_angle: float, sense: float) -> np.ndarray:
        out = []
        for p in self.probes:
            phi = arm_angle + math.copysign(math.radians(p.lead_deg), sense)
            out.append((p.radius * math.cos(phi), p.radius * math.sin(phi)))
        return np.array(out)

    def discs(self, camera, xy: np.ndarray) -> list[np.ndarray]:
        cols, rows = camera.project(xy[:, 0], xy[:, 1], np.full(len(xy), self.height))
        nx, ny = camera.resolution
        C, R = np.meshgrid(np.arange(nx) + 0.5, np.arange(ny) + 0.5, indexing="xy")
        out = []
        for p, c, r in zip(self.probes, cols, rows, strict=True):
            radius_px = p.disc_radius / ((camera.height - self.height) * camera.pitch)
            out.append((C - c) ** 2 + (R - r) ** 2 <= radius_px ** 2)
        return out


def volume_series(run: str | Path, probes: list[VolumeProbe]) -> tuple[np.ndarray, dict]:
    """Time [min] of every dump and each volume probe's reading [K] there."""
    run = Path(run)
    dt = read_case(run).time_step_s
    files = dump_files(run)
    if not files:
        raise DumpFormatError(f"{run / 'dump'}: no particle dumps")
    t, values = [], {p.name: [] for p in probes}
    for f in files:
        frame = read_dump(f)[0]
        t.append(frame.timestep * dt / 60.0)
        surface = surface_temperature(frame)
        mean = volume_mean_temperature(frame) if any(p.quantity == "mean" for p in probes) else None
        for p in probes:
            inside = (frame["x"] - p.x) ** 2 + (frame["y"] - p.y) ** 2 + \
                (frame["z"] - p.z) ** 2 <= p.radius ** 2
            T = mean if p.quantity == "mean" else surface
            values[p.name].append(float(T[inside].mean()) if inside.any() else math.nan)
    return np.array(t), {k: np.array(v) for k, v in values.items()}


def camera_series(run: str | Path, probes: list[CameraProbe], arm_angle_deg: float = 0.0,
                  arm_tolerance_deg: float | None = None, camera_height: float | None = None
                  ) -> tuple[np.ndarray, dict]:
    """Time [min] of every frame with the arm at ``arm_angle_deg`` and each
    camera probe's reading [K] there (NaN where its disc shows no particle),
    through the synthetic camera and radiometer of thermogram.py."""
    from postprocess.camera import CAMERA_HEIGHT, CAMERA_RESOLUTION, Camera
    from postprocess.radiometry import POM_EMISSIVITY, REFLECTED_TEMPERATURE, Radiometer
    from postprocess.thermogram import ARM_TOLERANCE_DEG, evaluate_run
    camera = Camera(camera_height or CAMERA_HEIGHT, CAMERA_RESOLUTION)
    radiometer = Radiometer(POM_EMISSIVITY, REFLECTED_TEMPERATURE)
    points = CameraPoints(probes)
    ev = evaluate_run(run, camera, radiometer, points, (), arm_angle_deg,
                      ARM_TOLERANCE_DEG if arm_tolerance_deg is None else arm_tolerance_deg)
    column = {name: k for k, name in enumerate(ev.header)}
    t = np.array([r[0] for r in ev.rows])
    return t, {p.name: np.array([r[column[p.name]] for r in ev.rows]) for p in probes}


def floor_radius_of(run: str | Path) -> float | None:
    """The run's floor radius [m] from its geometry, if it has one."""
    try:
        return float(read_geometry(Path(run))["parameters"]["floor_diameter"]) / 2
    except (OSError, KeyError, ValueError, HearthError):
        return None
