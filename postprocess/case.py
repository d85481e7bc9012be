"""The case record: what one run of the hearth is, typed, and its files.

A case directory (``results/<case>/``) holds ``params.json``, the record
:class:`CaseSpec` of every input of the run (rig, bed, conditions, thermal
model, outputs, replay), and ``geometry/geometry.json``, the rig's metadata
written with its meshes.  This module is the only reader and writer of both
files, and the only place that names run folders (``beta<A>_...``):
``cases/`` (the runner, the replay, the validation) and ``postprocess/``
take a :class:`CaseSpec`, never a raw dictionary.

Versions of ``params.json``: 1, files written before the record (no
``schema_version`` key; keys added over time are read with the defaults the
code used then); 2, this record.
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from postprocess.errors import HearthError, did_you_mean

PARAMS = "params.json"
GEOMETRY = "geometry.json"
SCHEMA_VERSION = 2
#: The walls a run was prepared with when params.json does not say (files of
#: version 1 written before the key existed: every part a mesh).
_V1_WALLS = "mesh"


class CaseRecordError(HearthError, ValueError):
    """``params.json`` or ``geometry.json`` is missing, not JSON, or not a record
    (names the file, the key and what is wrong)."""


def _check(path: Path, key: str, value: Any, types: tuple, optional: bool = False) -> Any:
    if value is None and optional:
        return None
    if isinstance(value, bool) and bool not in types:
        ok = False
    else:
        ok = isinstance(value, types)
    if not ok:
        names = " or ".join(t.__name__ for t in types)
        raise CaseRecordError(f"{path}: key '{key}' must be {names}, got {value!r}")
    return value


_NUMBER = (int, float)


def _from_dict(cls, data: dict, path: Path, where: str):
    """A dataclass from a JSON object: required keys present, types checked,
    unknown keys refused (naming the nearest known one)."""
    if not isinstance(data, dict):
        raise CaseRecordError(f"{path}: '{where}' must be an object, got {data!r}")
    names = [f.name for f in fields(cls)]
    unknown = [k for k in data if k not in names]
    if unknown:
        hint = did_you_mean(unknown[0], names)
        raise CaseRecordError(f"{path}: unknown key '{where + '.' if where else ''}{unknown[0]}'{hint}")
    values = dict(data)
    kwargs = {}
    for f in fields(cls):
        key = f"{where}.{f.name}" if where else f.name
        if f.name not in values:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise CaseRecordError(f"{path}: required key '{key}' is missing")
            continue
        kwargs[f.name] = _check(path, key, values[f.name], *_TYPES[cls.__name__][f.name])
    return cls(**kwargs)


def _to_dict(obj, omit_none: tuple = ()) -> dict:
    out = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        if f.name in omit_none and value is None:
            continue
        if dataclasses.is_dataclass(value):
            value = value.to_dict()
        elif isinstance(value, tuple):
            value = list(value)
        out[f.name] = value
    return out


@dataclass
class Conditions:
    """The thermal and kinematic conditions of the run (conventions.md)."""
    time_step_s: float
    rotation_period_s: float
    T_floor_K: float
    T_wall_zones_K: list
    T_blades_shaft_K: float
    T_initial_K: float
    T_ambient_K: float
    lambda_gas_W_per_mK: float
    rotation_rpm: float | None = None

    def to_dict(self) -> dict:
        d = _to_dict(self)
        rpm = d.pop("rotation_rpm")
        out = {"time_step_s": d.pop("time_step_s"), "rotation_period_s": d.pop("rotation_period_s")}
        if rpm is not None:
            out["rotation_rpm"] = rpm
        out.update(d)
        return out


@dataclass
class ParticleType:
    """One particle type of a mixture: its LIGGGHTS atom type, material (the
    library of cases/materials.py), diameter and how many of the bed's."""
    atom_type: int
    material: str
    diameter_m: float
    count: int
    initial_temperature_K: float | None = None    # None: the case's T_initial

    def to_dict(self) -> dict:
        return _to_dict(self, omit_none=("initial_temperature_K",))


@dataclass
class Bed:
    """The particles: how many, in how many layers, how large; a mixture
    lists its particle types (``types``; absent: one type, POM)."""
    particles: int
    lattice_sites: int
    second_layer: int
    layers: int | None = None               # version 1 files before multilayer beds: one
    particle_diameter_m: float | None = None  # ... before the diameter option: the paper's
    types: list[ParticleType] | None = None

    def to_dict(self) -> dict:
        out = {"particles": self.particles}
        if self.layers is not None:
            out["layers"] = self.layers
        if self.particle_diameter_m is not None:
            out["particle_diameter_m"] = self.particle_diameter_m
        out["lattice_sites"] = self.lattice_sites
        out["second_layer"] = self.second_layer
        if self.types is not None:
            out["types"] = [t.to_dict() for t in self.types]
        return out


@dataclass
class Feed:
    """A fed floor: the charge and where a particle counts as discharged.
    ``stream``: another floor's discharge log the charged particles take
    their thermal states from (fix heat/shells feed_stream; its copy is
    RUN/FEED_STREAM); ``temperature_K`` is then None."""
    rate_per_s: float
    temperature_K: float | None
    discharge_z_m: float
    stream: str | None = None

    def to_dict(self) -> dict:
        return _to_dict(self, omit_none=("stream",))


@dataclass
class ReplayRecord:
    """What the steady-state replay of a case did (cases/replay.py)."""
    window: list | None = None                 # [first step, last step] of the recorded window
    window_revolutions: int | None = None
    realisations: int | None = None            # beds whose windows are cycled
    realisation_windows: list | None = None    # their contacts, relative to the case
    assignment: str | None = None
    recordings: list | None = None             # contacts from t = 0 in time order
    steady: bool | None = None
    steady_revolution: int | None = None
    wall_conductance_change: float | None = None
    pair_conductance_change: float | None = None
    tolerance: float | None = None
    pair_tolerance: float | None = None
    coupled_seconds: float | None = None
    replay_seconds: float | None = None
    variant_of: str | None = None              # a thermal variant: the case it replays
    flat_walls: bool | None = None
    other_windows: list | None = None          # a reference's replay: the other members' windows
    recorded_from: str | None = None           # a reference's window: the reference run
    branch_revolutions: int | None = None      # the other beds branched from the first's window start
    warmup_seconds: float | None = None        # wall time of the coupled revolutions before the window
    window_seconds: float | None = None        # ... of the recorded window
    beds_seconds: float | None = None          # ... of the other beds' windows
    merged_updates: int | None = None          # recorded updates per replayed step (None: 1)

    def to_dict(self) -> dict:
        return _to_dict(self, omit_none=tuple(f.name for f in fields(self)))


@dataclass
class CaseSpec:
    """Every input of one run of the hearth deck, as ``params.json`` holds it.

    Units are in the names: ``_deg``, ``_s``, ``_K``, ``_W_per_K``, ``_m``.
    ``geometry`` is the rig as :meth:`geometry.rig.RigParameters.to_dict`
    writes it; ``replay`` what the replay did (None: not replayed yet).
    """
    case: str
    angle_deg: float
    mode: str
    minutes: float
    alpha_A_W_per_K: float
    settle_time_s: float
    every: int
    shells: int
    bed: Bed
    geometry: dict
    conditions: Conditions
    conductance: str = "total"
    particle_particle: str = "on"
    lambda_factor: float = 1.0
    seed: int = 1
    mpi_ranks: int = 1
    include: str | None = None
    dump_seconds: float = 60.0
    vtk_seconds: float = 60.0
    restart_seconds: float = 60.0
    cells: int = 0
    cell_shells: int | None = None
    loss_share: str = "all"
    near_contact: float = 0.0
    heat_capacity_factor: float = 1.0
    walls: str = _V1_WALLS
    feed: Feed | None = None
    rolling_torsion: str = "off"
    rolling_model: str = "cdt"                   # LIGGGHTS' rolling friction model
    mechanics: str = "paper"                     # the named variant (cases/parameters.py MECHANICS)
    blade_ends: str = "flat"                     # eq. 7 at the blades' rounded ends: curved or
    #                                              flat (the records before the key: flat)
    wall_materials: dict | None = None          # part -> library material (default Table 1's)
    contact_overrides: list | None = None       # GROUP.FIELD=VALUE changes of Table A1
    include_on_resume: str | None = None
    resumed_from: str | None = None
    replay: ReplayRecord | None = None
    coupled_twin_of: str | None = None
    schema_version: int = SCHEMA_VERSION

    # ----------------------------------------------------------- derived
    @property
    def time_step_s(self) -> float:
        return self.conditions.time_step_s

    @property
    def rotation_period_s(self) -> float:
        return self.conditions.rotation_period_s

    def steps_of(self, seconds: float) -> int:
        """Simulated seconds as time steps of this case."""
        return round(seconds / self.time_step_s)

    @property
    def total_steps(self) -> int:
        return self.steps_of(self.minutes * 60)

    @property
    def steps_per_revolution(self) -> int:
        return self.steps_of(self.rotation_period_s)

    def replace(self, **changes) -> "CaseSpec":
        """A copy with ``changes`` (dataclasses.replace)."""
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------- (de)serialise
    _ORDER = ("case", "angle_deg", "mode", "minutes", "alpha_A_W_per_K", "settle_time_s",
              "every", "shells", "cells", "cell_shells", "loss_share", "near_contact",
              "conductance",
              "particle_particle", "lambda_factor", "heat_capacity_factor", "seed", "mpi_ranks",
              "include", "dump_seconds", "vtk_seconds", "restart_seconds", "walls", "feed",
              "bed", "geometry", "conditions", "rolling_torsion", "rolling_model", "mechanics",
              "blade_ends",
              "wall_materials", "contact_overrides", "include_on_resume", "resumed_from", "replay",
              "coupled_twin_of", "schema_version")
    _OPTIONAL = ("contact_overrides", "wall_materials", "include_on_resume", "replay",
                 "coupled_twin_of")

    def to_dict(self) -> dict:
        out = {}
        for name in self._ORDER:
            value = getattr(self, name)
            if name in self._OPTIONAL and value is None:
                continue
            out[name] = value.to_dict() if dataclasses.is_dataclass(value) else value
        return out

    @classmethod
    def from_dict(cls, data: dict, path: Path | str = PARAMS) -> "CaseSpec":
        path = Path(path)
        if not isinstance(data, dict):
            raise CaseRecordError(f"{path}: not a case record (a JSON object), got {type(data).__name__}")
        version = data.get("schema_version", 1)
        if version not in (1, SCHEMA_VERSION):
            raise CaseRecordError(f"{path}: schema_version {version!r} is not one this version "
                                  f"reads (1 or {SCHEMA_VERSION})")
        top = dict(data)
        parts = {}
        for key, part_cls in (("bed", Bed), ("conditions", Conditions)):
            if key not in top:
                raise CaseRecordError(f"{path}: required key '{key}' is missing")
            parts[key] = _from_dict(part_cls, top.pop(key), path, key)
        if parts["bed"].types is not None:
            parts["bed"].types = [_from_dict(ParticleType, t, path, f"bed.types[{k}]")
                                  for k, t in enumerate(parts["bed"].types)]
        feed = top.pop("feed", None)
        parts["feed"] = None if feed is None else _from_dict(Feed, feed, path, "feed")
        replay = top.pop("replay", None)
        parts["replay"] = None if replay is None else _from_dict(ReplayRecord, replay, path, "replay")
        geometry = top.pop("geometry", None)
        if not isinstance(geometry, dict):
            raise CaseRecordError(f"{path}: key 'geometry' must be an object (the rig), got {geometry!r}")
        parts["geometry"] = geometry
        top["schema_version"] = version
        return cls(**_scalars(top, path), **parts)


#: The parts of CaseSpec that are records (or the rig) of their own.
_PARTS = ("bed", "conditions", "feed", "replay", "geometry")


def _scalars(data: dict, path: Path) -> dict:
    """CaseSpec's scalar keys of ``data``, checked: unknown keys refused (with
    the nearest known one), required ones present, types right."""
    names = [f.name for f in fields(CaseSpec) if f.name not in _PARTS]
    for key in data:
        if key not in names:
            raise CaseRecordError(f"{path}: unknown key '{key}'"
                                  f"{did_you_mean(key, names + list(_PARTS))}")
    out = {}
    for f in fields(CaseSpec):
        if f.name in _PARTS:
            continue
        if f.name not in data:
            if f.default is dataclasses.MISSING:
                raise CaseRecordError(f"{path}: required key '{f.name}' is missing")
            continue
        out[f.name] = _check(path, f.name, data[f.name], *_TYPES["CaseSpec"][f.name])
    return out


_STR, _INT, _BOOL, _LIST = (str,), (int,), (bool,), (list,)
_TYPES: dict[str, dict[str, tuple]] = {
    "CaseSpec": {
        "case": (_STR,), "angle_deg": (_NUMBER,), "mode": (_STR,), "minutes": (_NUMBER,),
        "alpha_A_W_per_K": (_NUMBER,), "settle_time_s": (_NUMBER,), "every": (_INT,),
        "shells": (_INT,), "conductance": (_STR,), "particle_particle": (_STR,),
        "lambda_factor": (_NUMBER,), "seed": (_INT,), "mpi_ranks": (_INT,),
        "include": (_STR, True), "dump_seconds": (_NUMBER,), "vtk_seconds": (_NUMBER,),
        "restart_seconds": (_NUMBER,), "cells": (_INT,), "cell_shells": (_INT, True),
        "loss_share": (_STR,), "near_contact": (_NUMBER,), "heat_capacity_factor": (_NUMBER,),
        "walls": (_STR,),
        "rolling_torsion": (_STR,), "rolling_model": (_STR, True), "mechanics": (_STR,),
        "blade_ends": (_STR,),
        "wall_materials": (dict, True),
        "contact_overrides": (_LIST, True),
        "include_on_resume": (_STR, True),
        "resumed_from": (_STR, True), "coupled_twin_of": (_STR, True), "schema_version": (_INT,),
    },
    "Bed": {"particles": (_INT,), "lattice_sites": (_INT,), "second_layer": (_INT,),
            "layers": (_INT, True), "particle_diameter_m": (_NUMBER, True),
            "types": (_LIST, True)},
    "ParticleType": {"atom_type": (_INT,), "material": (_STR,), "diameter_m": (_NUMBER,),
                     "count": (_INT,), "initial_temperature_K": (_NUMBER, True)},
    "Conditions": {"time_step_s": (_NUMBER,), "rotation_period_s": (_NUMBER,),
                   "T_floor_K": (_NUMBER,), "T_wall_zones_K": (_LIST,),
                   "T_blades_shaft_K": (_NUMBER,), "T_initial_K": (_NUMBER,),
                   "T_ambient_K": (_NUMBER,), "lambda_gas_W_per_mK": (_NUMBER,),
                   "rotation_rpm": (_NUMBER, True)},
    "Feed": {"rate_per_s": (_NUMBER,), "temperature_K": (_NUMBER, True),
             "discharge_z_m": (_NUMBER,), "stream": (_STR, True)},
    "ReplayRecord": {f.name: (t, True) for f, t in zip(fields(ReplayRecord), (
        _LIST, _INT, _INT, _LIST, _STR, _LIST, _BOOL, _INT, _NUMBER, _NUMBER, _NUMBER, _NUMBER,
        _NUMBER, _NUMBER, _STR, _BOOL, _LIST, _STR, _INT, _NUMBER, _NUMBER, _NUMBER, _INT),
        strict=True)},
}


# ----------------------------------------------------------------- files

def _read_json(path: Path) -> Any:
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise CaseRecordError(f"{path}: no such file") from None
    except OSError as exc:
        raise CaseRecordError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise CaseRecordError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno}, "
                              f"column {exc.colno})") from None


def is_case(run_dir: str | Path) -> bool:
    """Whether ``run_dir`` holds a case record."""
    return (Path(run_dir) / PARAMS).is_file()


def read_case(run_dir: str | Path) -> CaseSpec:
    """The record of the case in ``run_dir`` (CaseRecordError naming the file
    if it is missing or damaged)."""
    path = Path(run_dir) / PARAMS
    if not path.is_file():
        raise CaseRecordError(f"{Path(run_dir)}: no {PARAMS} (not a case directory of "
                              f"python -m cases.run)")
    return CaseSpec.from_dict(_read_json(path), path)


def write_case(run_dir: str | Path, spec: CaseSpec) -> Path:
    """Write ``run_dir/params.json`` whole (a temporary file renamed: a failure
    never leaves half a record)."""
    path = Path(run_dir) / PARAMS
    tmp = path.with_name(PARAMS + ".tmp")
    # written in this version's layout, whatever version it was read from
    tmp.write_text(json.dumps(spec.replace(schema_version=SCHEMA_VERSION).to_dict(), indent=2) + "\n")
    tmp.replace(path)
    return path


class Metadata(dict):
    """A JSON object read from a file whose missing key raises CaseRecordError
    naming the file and the key's path (``parameters.floor_diameter``)."""

    def __init__(self, data: dict, path: Path, prefix: str = ""):
        super().__init__({k: _checked(v, path, f"{prefix}{k}.") for k, v in data.items()})
        self.path, self.prefix = path, prefix

    def __missing__(self, key):
        raise CaseRecordError(f"{self.path}: no key '{self.prefix}{key}'")


def _checked(value, path: Path, prefix: str):
    if isinstance(value, dict):
        return Metadata(value, path, prefix)
    if isinstance(value, list):
        return [_checked(v, path, prefix) for v in value]
    return value


def read_geometry(path: str | Path) -> Metadata:
    """``geometry.json`` (a file, or a case or geometry directory holding it):
    ``{"units", "parameters", "derived", "files", "seconds"}``; a missing key
    names the file and the key."""
    path = Path(path)
    if path.is_dir():
        path = path / GEOMETRY if (path / GEOMETRY).is_file() else path / "geometry" / GEOMETRY
    meta = _read_json(path)
    for key in ("parameters", "derived"):
        if not isinstance(meta, dict) or not isinstance(meta.get(key), dict):
            raise CaseRecordError(f"{path}: key '{key}' missing or not an object")
    return Metadata(meta, path)


def write_geometry(directory: str | Path, meta: dict) -> Path:
    """Write ``directory/geometry.json`` (renamed into place whole)."""
    path = Path(directory) / GEOMETRY
    tmp = path.with_name(f".{GEOMETRY}.tmp")
    tmp.write_text(json.dumps(meta, indent=2) + "\n")
    tmp.replace(path)
    return path


# ------------------------------------------------------------ run folders

def angle_label(angle: float | str) -> str:
    """The blade angle as run folders write it: 45, 7.5."""
    return f"{angle:g}" if isinstance(angle, (int, float)) else str(angle)


def run_name(angle: float | str, *labels: str) -> str:
    """``beta<A>_<label>_...``: the name of a run folder of blade angle A."""
    return "_".join([f"beta{angle_label(angle)}", *labels])


def run_prefix(angle: float | str) -> str:
    """``beta<A>_``: what every run folder of blade angle A starts with."""
    return f"beta{angle_label(angle)}_"
