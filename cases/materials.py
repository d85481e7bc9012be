"""LIGGGHTS' material and contact properties for any set of materials and
type pairs: the linear spring-dashpot of Appendix A (eqs. A1-A6) from each
pair's restitution and collision time, the latter stated or taken from a
Hertzian impact at a stated velocity (from E and nu).

    python -m cases.materials FILE.toml [--out materials.in]
    python -m cases.materials --library          # the materials below, with sources

FILE.toml lists the atom types in order and every particle pair::

    [[types]]                      # type 1
    material = "POM"               # the library's, or one of [materials.NAME]
    diameter = 0.020               # m: a particle type; absent: a wall type
    [[types]]                      # type 2
    material = "aluminium"
    [[pairs]]
    types = [1, 2]                 # a particle type and any type
    restitution = 0.75             # e_n, 0 < e_n < 1
    collision_time = 6e-4          # s; or impact_velocity = 0.5 (m/s, Hertz)
    sliding_friction = 0.3
    rolling_friction = 0.02

    [materials.glass_beads]        # optional: materials beyond the library
    density = 2500.0               # kg/m^3
    heat_capacity = 840.0          # J/(kg K)
    thermal_conductivity = 1.0     # W/(m K)
    youngs_modulus = 6.3e10        # Pa
    poissons_ratio = 0.22

``cases/materials_paper.toml`` is the paper's set (Table 1, Table A1): its
output is ``cases/materials.in``, the hearth deck's.  A pair of two wall
types never touches; LIGGGHTS only needs an entry, the one of the first
particle type with the second wall.  The writer is cases/parameters.py
``property_commands``, the hearth deck's own.
"""
from __future__ import annotations

import argparse
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

from cases import parameters as p
from postprocess.errors import HearthError, did_you_mean, report, table_number

#: Hertzian impact duration t = HERTZ_DURATION (m_eff^2 / (R_eff E*^2 v))^(1/5)
#: (Johnson, Contact Mechanics, 1985, eq. 11.24).
HERTZ_DURATION = 2.868


@dataclass(frozen=True)
class LibraryEntry:
    material: p.Material
    source: str


#: Solid materials, room-temperature values with their sources.
LIBRARY = {
    "POM": LibraryEntry(p.POM, "Hilse et al. 2023, Table 1"),
    "aluminium": LibraryEntry(p.ALUMINIUM, "Hilse et al. 2023, Table 1"),
    "steel": LibraryEntry(p.STEEL, "Hilse et al. 2023, Table 1"),
    "glass": LibraryEntry(p.Material("glass", 2500.0, 840.0, 1.0, 6.3e10, 0.22),
                          "soda-lime glass beads, handbook values (Incropera et al., "
                          "Fundamentals of Heat and Mass Transfer, Table A.3: rho 2500, "
                          "k 1.0-1.4; E and nu of soda-lime glass)"),
    "alumina": LibraryEntry(p.Material("alumina", 3970.0, 765.0, 36.0, 3.7e11, 0.22),
                            "polycrystalline aluminium oxide at 300 K (Incropera et al., "
                            "Table A.2: rho 3970, c_p 765, k 36.0); E 370 GPa, nu 0.22 "
                            "(dense sintered alumina, handbook)"),
}
#: Gases: only their conductivity enters (the gas layer, eqs. 9-11).
GAS_CONDUCTIVITY = {"air": (p.AIR_THERMAL_CONDUCTIVITY, "Hilse et al. 2023, Table 1")}

MATERIAL_FIELDS = {"density": "kg/m^3", "heat_capacity": "J/(kg K)",
                   "thermal_conductivity": "W/(m K)", "youngs_modulus": "Pa",
                   "poissons_ratio": "-"}
PAIR_FIELDS = ("types", "restitution", "collision_time", "impact_velocity",
               "sliding_friction", "rolling_friction")
TYPE_FIELDS = ("material", "diameter")


class MaterialsFileError(HearthError):
    """A materials file that cannot be used: the message names the file, the
    entry and the key, the accepted range and the value given."""


@dataclass(frozen=True)
class MaterialSet:
    """Atom types 1..N (their materials, the particle types' diameters) and
    the contact parameters of every particle pair."""
    materials: list
    diameters: list            # per type [m], None for a wall type
    pairs: dict                # (i, j), i a particle type, i <= j -> ContactParameters

    def particle_first(self, i: int, j: int) -> tuple[int, int]:
        """(particle type, other type) of a pair; two walls never touch, so
        LIGGGHTS only needs an entry: the first particle type's with the second."""
        a, b = sorted((i, j))
        if self.diameters[a - 1] is None:
            if self.diameters[b - 1] is not None:
                return b, a
            return self.first_particle_type(), b
        return a, b

    def contact(self, i: int, j: int) -> p.ContactParameters:
        a, b = self.particle_first(i, j)
        return self.pairs[(a, b)] if (a, b) in self.pairs else self.pairs[(b, a)]

    def first_particle_type(self) -> int:
        return next(k + 1 for k, d in enumerate(self.diameters) if d is not None)

    def spring(self, i: int, j: int) -> p.SpringDashpot:
        a, b = self.particle_first(i, j)
        da, db = self.diameters[a - 1], self.diameters[b - 1]
        ma = p.sphere_mass(da, self.materials[a - 1])
        mb = None if db is None else p.sphere_mass(db, self.materials[b - 1])
        kappa = p.stiffness_ratio(self.materials[a - 1], self.materials[b - 1])
        return p.spring_dashpot(self.contact(a, b), p.effective_mass(ma, mb), kappa)

    def commands(self) -> list[str]:
        return p.property_commands(self.materials, self.spring, self.contact)


def hertz_collision_time(a: p.Material, b: p.Material, d_a: float, d_b: float | None,
                         velocity: float) -> float:
    """Duration [s] of a Hertzian impact of a sphere of ``d_a`` [m] on one of
    ``d_b`` (None: a flat wall of infinite mass) at ``velocity`` [m/s]."""
    e_star = 1.0 / ((1 - a.poissons_ratio ** 2) / a.youngs_modulus
                    + (1 - b.poissons_ratio ** 2) / b.youngs_modulus)
    r_a = d_a / 2
    r_eff = r_a if d_b is None else r_a * (d_b / 2) / (r_a + d_b / 2)
    m_eff = p.effective_mass(p.sphere_mass(d_a, a), None if d_b is None else p.sphere_mass(d_b, b))
    return HERTZ_DURATION * (m_eff ** 2 / (r_eff * e_star ** 2 * velocity)) ** 0.2


def _check_keys(where: str, table: dict, allowed) -> None:
    for key in table:
        if key not in allowed:
            raise MaterialsFileError(f"{where}: unknown key '{key}'"
                                     f"{did_you_mean(key, allowed, list_known=True)}")


def _number(where: str, table: dict, key: str, lo: float, hi: float, unit: str,
            required: bool = True) -> float | None:
    return table_number(where, table, key, lo, hi, unit, MaterialsFileError, required=required)


def load(path: str | Path) -> MaterialSet:
    """The material set of a materials file, every entry checked."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise MaterialsFileError(f"{path}: {exc}") from None
    _check_keys(str(path), data, ("types", "pairs", "materials"))
    own = {}
    for name, table in data.get("materials", {}).items():
        where = f"{path}: [materials.{name}]"
        _check_keys(where, table, MATERIAL_FIELDS)
        ranges = {"density": (0, 1e5), "heat_capacity": (0, 1e5),
                  "thermal_conductivity": (0, 1e4), "youngs_modulus": (0, 1e13),
                  "poissons_ratio": (-1, 0.5)}
        values = {k: _number(where, table, k, *ranges[k], MATERIAL_FIELDS[k]) for k in ranges}
        own[name] = p.Material(name, **values)
    types = data.get("types", [])
    if not types:
        raise MaterialsFileError(f"{path}: no [[types]]")
    materials, diameters = [], []
    for k, t in enumerate(types, start=1):
        where = f"{path}: [[types]] {k}"
        _check_keys(where, t, TYPE_FIELDS)
        name = t.get("material")
        if name in own:
            materials.append(own[name])
        elif name in LIBRARY:
            materials.append(LIBRARY[name].material)
        else:
            known = sorted(set(own) | set(LIBRARY))
            raise MaterialsFileError(f"{where}: no material '{name}'"
                                     f"{did_you_mean(name, known, list_known=True)}")
        diameters.append(_number(where, t, "diameter", 0, 10, "m", required=False))
    if all(d is None for d in diameters):
        raise MaterialsFileError(f"{path}: no particle type (a [[types]] entry with a diameter)")
    pairs = {}
    for k, pair in enumerate(data.get("pairs", []), start=1):
        where = f"{path}: [[pairs]] {k}"
        _check_keys(where, pair, PAIR_FIELDS)
        ij = pair.get("types")
        if (not isinstance(ij, list) or len(ij) != 2
                or not all(isinstance(x, int) and 1 <= x <= len(types) for x in ij)):
            raise MaterialsFileError(f"{where}: types must be two type numbers in [1, "
                                     f"{len(types)}], got {ij!r}")
        a, b = sorted(ij)
        if diameters[a - 1] is None and diameters[b - 1] is None:
            raise MaterialsFileError(f"{where}: types {ij}: two wall types never touch; "
                                     f"give the pairs of particle types")
        if diameters[a - 1] is None:               # the particle type first
            a, b = b, a
        e_n = _number(where, pair, "restitution", 0, 1, "-")
        t_n = _number(where, pair, "collision_time", 0, 1, "s", required=False)
        v = _number(where, pair, "impact_velocity", 0, 1e3, "m/s", required=False)
        if (t_n is None) == (v is None):
            raise MaterialsFileError(f"{where}: give exactly one of collision_time [s] and "
                                     f"impact_velocity [m/s] (Hertz from E and nu)")
        if t_n is None:
            t_n = hertz_collision_time(materials[a - 1], materials[b - 1], diameters[a - 1],
                                       diameters[b - 1], v)
        pairs[(a, b)] = p.ContactParameters(
            e_n, t_n, _number(where, pair, "sliding_friction", 0, 10, "-"),
            _number(where, pair, "rolling_friction", 0, 1, "-"))
    for a in range(1, len(types) + 1):
        for b in range(a, len(types) + 1):
            if diameters[a - 1] is not None and (a, b) not in pairs:
                raise MaterialsFileError(f"{path}: no [[pairs]] entry for types [{a}, {b}]")
            if diameters[a - 1] is None and diameters[b - 1] is not None and (a, b) not in pairs \
                    and (b, a) not in pairs:
                raise MaterialsFileError(f"{path}: no [[pairs]] entry for types [{b}, {a}]")
    return MaterialSet(materials, diameters, pairs)


def include_text(path: str | Path) -> str:
    """The LIGGGHTS include of a materials file."""
    ms = load(path)
    return "\n".join([f"# generated by python -m cases.materials {Path(path).name}",
                      *ms.commands()]) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.materials",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("file", nargs="?", help="materials file (TOML)")
    ap.add_argument("--out", help="write the include here (default: standard output)")
    ap.add_argument("--library", action="store_true", help="list the library and its sources")
    a = ap.parse_args(argv)
    if a.library:
        for name, e in LIBRARY.items():
            m = e.material
            print(f"{name}: rho {m.density:g} kg/m^3, c_p {m.heat_capacity:g} J/(kg K), "
                  f"lambda {m.thermal_conductivity:g} W/(m K), E {m.youngs_modulus:g} Pa, "
                  f"nu {m.poissons_ratio:g}; {e.source}")
        for name, (lam, src) in GAS_CONDUCTIVITY.items():
            print(f"{name} (gas): lambda {lam:g} W/(m K); {src}")
        return 0
    if not a.file:
        ap.error("a materials file is required (or --library)")
    try:
        text = include_text(a.file)
    except HearthError as exc:
        return report("python -m cases.materials", exc)
    if a.out:
        Path(a.out).write_text(text)
        print(a.out)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
