"""A case in one file: a TOML description of a floor and its run, read into
the options of ``python -m cases.run`` (so every value passes the same checks
and lands in the same record, postprocess/case.py CaseSpec).

    python -m cases.run --case cases/paper.toml [OPTIONS]   # options after it override the file
    make case CASE=cases/paper.toml

Sections and keys (units as the options' help says; every key optional
but ``rig.blade_angle``):

- ``[rig]``: every field of geometry/rig.py RigParameters (floor and shaft
  diameters, wall height, arms, the blades' count, length, thickness, height,
  clearance, spacing, angle and inclination, ...).
- ``[particles]``: ``count`` (per layer), ``diameter``, ``layers``, ``seed``,
  ``material`` (one of cases/materials.py's library; POM the default), or a
  mixture as ``[[particles.types]]`` entries, each with ``material``,
  ``diameter`` [m], ``share`` and optionally ``initial_temperature`` [K]
  (cases/mixture.py; then no ``diameter`` or
  ``material`` of their own in ``[particles]``).
- ``[walls]``: ``floor_temperature``, ``wall_zone_temperatures`` (four,
  bottom up), ``blades_temperature``, ``kind`` (fast or mesh), ``blade_ends``
  (curved or flat in eq. 7), and the
  materials ``floor_material``, ``outer_wall_material``, ``blades_material``
  (the library's; default Table 1's aluminium and steel).
- ``[operation]``: ``rpm``, ``rotation`` (clockwise or counterclockwise seen
  from above), ``feed_rate``, ``feed_temperature`` or ``feed_stream``
  (another floor's discharge log, a path as on the command line).
- ``[heat]``: ``mode``, ``alpha_A`` (W/K; absent: Table 2 by eq. 13), or
  ``alpha_A_eq13`` = [alpha*A_0 (W/K), RFSA (%), T_i (K), T_0 (K)] (eq. 13 for
  a rig of one's own),
  ``loss_share``, ``initial_temperature``, ``ambient_temperature``,
  ``shells``, ``cells``, ``cell_shells``, ``every``, ``conductance``,
  ``particle_particle``, ``near_contact``, ``lambda_factor``,
  ``heat_capacity_factor``.
- ``[mechanics]``: ``variant`` (paper or calibrated, cases/parameters.py
  MECHANICS), ``contacts`` (a list of GROUP.FIELD=VALUE),
  ``rolling_model``, ``rolling_torsion``, ``settle_time``.
- ``[run]``: ``minutes``, ``mpi``, ``dump_seconds``, ``vtk_seconds``,
  ``restart_seconds``, ``thermo_steps``.
- ``[replay]``: ``enabled``, ``assignment``, ``window_revolutions``,
  ``window_realisations``, ``min_revolutions``, ``max_revolutions``,
  ``steady_tolerance``, ``pair_tolerance``, ``merge_updates``,
  ``branch_revolutions``.

``cases/paper.toml`` is the paper's floor with today's defaults written out.
- ``[[probes]]``: camera points and thermocouple-like volumes, as in a
  probes file (postprocess/probes.py): checked against the floor, kept as
  RUN/probes.toml, read by ``python -m postprocess compare RUN --measured CSV``.

An unknown section or key is refused with the nearest known one; a value of
the wrong type names its key, the type and the value.
"""
from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

from postprocess.errors import HearthError, did_you_mean

#: section -> key -> (cases.run option, kind): kind "value", "flag" (a bool
#: switching the option on), "list" (the option repeated per item), "values"
#: (one option, several values), "rig" (--rig KEY=VALUE)
RIG_OPTIONS = {"blade_angle": ("--angle", float), "inclination": ("--inclination", str)}
#: RigParameters fields a case file gives in another section ([operation] rotation).
RIG_ELSEWHERE = ("rotation",)


def _rig_fields() -> dict:
    from geometry.rig import RigParameters
    out = {}
    for f in dataclasses.fields(RigParameters):
        if f.name in RIG_ELSEWHERE:
            continue
        if f.name in RIG_OPTIONS:
            out[f.name] = (RIG_OPTIONS[f.name][0], "value", RIG_OPTIONS[f.name][1])
        elif f.type in ("float", "int", "str", float, int, str):
            kind = {"float": float, "int": int, "str": str}.get(f.type, f.type)
            out[f.name] = ("--rig", "rig", kind)
    return out


SECTIONS = {
    "particles": {"count": ("--particles", "value", int),
                  "diameter": ("--particle-diameter", "value", float),
                  "layers": ("--layers", "value", int), "seed": ("--seed", "value", int),
                  "material": (None, "material", str),
                  "types": ("--particle-type", "types", None)},
    "walls": {"floor_temperature": ("--floor-temperature", "value", float),
              "floor_material": ("--wall-material", "part", "floor"),
              "outer_wall_material": ("--wall-material", "part", "outer_wall"),
              "blades_material": ("--wall-material", "part", "blade_shaft"),
              "wall_zone_temperatures": ("--wall-zone-temperatures", "values", float),
              "blades_temperature": ("--blades-temperature", "value", float),
              "kind": ("--walls", "value", str),
              "blade_ends": ("--blade-ends", "value", str)},
    "operation": {"rpm": ("--rpm", "value", float),
                  "rotation": ("--rotation", "value", str),
                  "feed_rate": ("--feed-rate", "value", float),
                  "feed_temperature": ("--feed-temperature", "value", float),
                  "feed_stream": ("--feed-stream", "value", str)},
    "heat": {"mode": ("--mode", "value", str), "alpha_A": ("--alpha-A", "value", float),
             "alpha_A_eq13": ("--alpha-A-eq13", "values", float),
             "loss_share": ("--loss-share", "value", str),
             "initial_temperature": ("--initial-temperature", "value", float),
             "ambient_temperature": ("--ambient-temperature", "value", float),
             "shells": ("--shells", "value", int), "cells": ("--cells", "value", int),
             "cell_shells": ("--cell-shells", "value", int), "every": ("--every", "value", int),
             "conductance": ("--conductance", "value", str),
             "particle_particle": ("--pp", "value", str),
             "near_contact": ("--near-contact", "value", float),
             "lambda_factor": ("--lambda-factor", "value", float),
             "heat_capacity_factor": ("--heat-capacity-factor", "value", float)},
    "mechanics": {"variant": ("--mechanics", "value", str),
                  "contacts": ("--contact", "list", str),
                  "rolling_model": ("--rolling-model", "value", str),
                  "rolling_torsion": ("--rolling-torsion", "value", str),
                  "settle_time": ("--settle-time", "value", float)},
    "run": {"minutes": ("--minutes", "value", float), "mpi": ("--mpi", "value", int),
            "dump_seconds": ("--dump-seconds", "value", float),
            "vtk_seconds": ("--vtk-seconds", "value", float),
            "restart_seconds": ("--restart-seconds", "value", float),
            "thermo_steps": ("--thermo-steps", "value", int)},
    "replay": {"enabled": ("--replay", "flag", bool),
               "assignment": ("--replay-assignment", "value", str),
               "window_revolutions": ("--window-revolutions", "value", int),
               "window_realisations": ("--window-realisations", "value", int),
               "min_revolutions": ("--min-revolutions", "value", int),
               "max_revolutions": ("--max-revolutions", "value", int),
               "steady_tolerance": ("--steady-tolerance", "value", float),
               "pair_tolerance": ("--pair-tolerance", "value", float),
               "merge_updates": ("--merge-updates", "value", int),
               "branch_revolutions": ("--branch-revolutions", "value", int)},
}
#: The keys of a [[particles.types]] entry: (kind, unit).
TYPE_KEYS = {"material": (str, "-"), "diameter": (float, "m"), "share": (float, "-"),
             "initial_temperature": (float, "K")}
#: ... of which these may be left out.
TYPE_OPTIONAL = ("initial_temperature",)


class CaseFileError(HearthError):
    """A case file that cannot be read: names the file, the section and key,
    what is accepted and the value given."""


def _typed(where: str, value, kind: type):
    """``value`` as ``kind`` (an int is a float too; a bool is only a bool)."""
    accepted = (int, float) if kind is float else kind
    if isinstance(value, accepted) and (kind is bool) == isinstance(value, bool):
        return float(value) if kind is float else value
    raise CaseFileError(f"{where} must be {'a number' if kind is float else kind.__name__}, "
                        f"got {value!r}")


def _particle_types(path: Path, entries, particles: dict) -> list[str]:
    """--particle-type options of the [[particles.types]] entries."""
    where = f"{path}: [[particles.types]]"
    if not isinstance(entries, list) or not entries or not all(isinstance(e, dict) for e in entries):
        raise CaseFileError(f"{where} must be one or more tables ([[particles.types]] entries), "
                            f"got {entries!r}")
    for own in ("diameter", "material"):
        if own in particles:
            raise CaseFileError(f"{path}: [particles] {own} and [[particles.types]]: give each "
                                f"type's {own} in its entry")
    args = []
    for k, entry in enumerate(entries, start=1):
        for key in entry:
            if key not in TYPE_KEYS:
                raise CaseFileError(f"{where} {k}: unknown key '{key}'"
                                    f"{did_you_mean(key, TYPE_KEYS, list_known=True)}")
        required = [key for key in TYPE_KEYS if key not in TYPE_OPTIONAL]
        missing = [key for key in required if key not in entry]
        if missing:
            raise CaseFileError(f"{where} {k}: needs {', '.join(missing)} (of "
                                f"{', '.join(f'{n} [{TYPE_KEYS[n][1]}]' for n in required)})")
        values = [_typed(f"{where} {k} {key}", entry[key], kind)
                  for key, (kind, _) in TYPE_KEYS.items() if key in entry]
        args += ["--particle-type", ":".join(map(str, values))]
    return args


def _without(args: list[str], option: str) -> list[str]:
    """``args`` without ``option`` and its value."""
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
        elif a == option:
            skip = True
        else:
            out.append(a)
    return out


def case_arguments(path: str | Path) -> list[str]:
    """The cases.run options a case file stands for."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise CaseFileError(f"--case {path}: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise CaseFileError(f"--case {path}: not TOML: {exc}") from None
    sections = {"rig": _rig_fields(), **SECTIONS}
    args: list[str] = []
    particles = data.get("particles", {})
    material = particles.get("material", "POM") if isinstance(particles, dict) else "POM"
    for section, table in data.items():
        if section == "probes":              # [[probes]]: postprocess/probes.py reads them
            args += ["--probes", str(path)]
            continue
        if section not in sections:
            raise CaseFileError(f"{path}: unknown section [{section}]"
                                f"{did_you_mean(section, [*sections, 'probes'], list_known=True)}")
        if not isinstance(table, dict):
            raise CaseFileError(f"{path}: [{section}] must be a table of keys, got {table!r}")
        for key, value in table.items():
            where = f"{path}: [{section}] {key}"
            if key not in sections[section]:
                raise CaseFileError(f"{path}: [{section}] unknown key '{key}'"
                                    f"{did_you_mean(key, sections[section], list_known=True)}")
            option, how, kind = sections[section][key]
            if how == "values" or how == "list":
                if not isinstance(value, list):
                    raise CaseFileError(f"{where} must be a list, got {value!r}")
                items = [_typed(f"{where}[{k}]", v, kind) for k, v in enumerate(value)]
                if how == "values":
                    args += [option, *map(str, items)]
                else:
                    for v in items:
                        args += [option, str(v)]
            elif how == "flag":
                if _typed(where, value, bool):
                    args.append(option)
            elif how == "rig":
                args += [option, f"{key}={_typed(where, value, kind)}"]
            elif how == "material":
                _typed(where, value, str)           # one type: --particle-type below
            elif how == "part":                       # a wall part's material
                args += [option, f"{kind}={_typed(where, value, str)}"]
            elif how == "types":
                args += _particle_types(path, value, particles)
            else:
                args += [option, str(_typed(where, value, kind))]
    if material != "POM" and "types" not in particles:      # one type of another material
        diameter = particles.get("diameter")
        if diameter is None:
            raise CaseFileError(f"{path}: [particles] material = '{material}' needs its diameter "
                                f"(m)")
        args = _without(args, "--particle-diameter")
        args += ["--particle-type", f"{material}:{diameter}:1"]
    if "--angle" not in args:
        raise CaseFileError(f"{path}: [rig] blade_angle is required (deg, 0 tangential .. 90 "
                            f"radial)")
    return args
