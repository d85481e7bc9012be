"""Particle mixtures: several particle types in one bed (sizes, materials).

    python -m cases.run --particle-type POM:0.02:0.7 --particle-type alumina:0.014:0.3:350 ...
    [[particles.types]] in a case file (cases/casefile.py): material, diameter, share
                        [, initial_temperature]

Each type is MATERIAL:DIAMETER:SHARE[:T0], the material one of
cases/materials.py's library, the diameter in metres, the share of the bed's
particles (the shares sum to 1; counts by the largest remainder, each type at
least one) and the type's own initial temperature [K] (fix heat/shells
type_temperature; absent: the case's --initial-temperature). The first
type is LIGGGHTS atom type 1, every further one takes a type after the walls
(5, 6, ...: cases/parameters.py ATOM_TYPES keeps 1-4). The bed's lattice is
laid for the largest diameter and the types are drawn onto its sites at
random with the case's seed, so a type's particles spread over the floor.

Contacts: Table A1 gives sphere-sphere and sphere-wall parameters for POM
only; every particle pair of a mixture takes its sphere-sphere row, every
particle-wall pair the row of that wall (changed per group with --contact),
while the spring-dashpot of each pair follows its own masses, radii and
materials (eqs. A2-A6), so the collision time and the time step stay.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from cases import parameters as p
from cases.materials import LIBRARY, MaterialSet
from postprocess.case import ParticleType
from postprocess.errors import HearthError, did_you_mean

#: Accepted particle diameters [m] (as --particle-diameter).
DIAMETER_RANGE = (0.002, 0.1)
#: Most particle types in one bed.
MAX_TYPES = 8
#: How far the shares may miss 1 in sum.
SHARE_TOLERANCE = 1e-6


class MixtureError(HearthError, ValueError):
    """A --particle-type (or [[particles.types]] entry) that cannot be used."""


def atom_type(k: int) -> int:
    """The LIGGGHTS atom type of the mixture's ``k``-th type (0-based)."""
    return p.ATOM_TYPES["particle"] if k == 0 else len(p.ATOM_TYPES) + k


#: Accepted initial temperatures of a type [K].
TEMPERATURE_RANGE = (0.0, 2000.0)


def parse(text: str) -> tuple[str, float, float, float | None]:
    """MATERIAL:DIAMETER:SHARE[:T0] as (material, diameter [m], share,
    initial temperature [K] or None), checked."""
    parts = text.split(":")
    if len(parts) not in (3, 4):
        raise MixtureError(f"--particle-type takes MATERIAL:DIAMETER:SHARE[:T0] (e.g. "
                           f"POM:0.02:0.7), got '{text}'")
    material, diameter_text, share_text = parts[:3]
    T0 = None
    if len(parts) == 4:
        try:
            T0 = float(parts[3])
        except ValueError:
            T0 = math.nan
        lo, hi = TEMPERATURE_RANGE
        if not lo < T0 < hi:
            raise MixtureError(f"--particle-type {text}: T0 must be in ({lo:g}, {hi:g}) K, got "
                               f"'{parts[3]}'")
    if material not in LIBRARY:
        raise MixtureError(f"--particle-type {text}: no material '{material}' in the library"
                           f"{did_you_mean(material, LIBRARY, list_known=True)} "
                           f"(python -m cases.materials --library)")
    try:
        diameter, share = float(diameter_text), float(share_text)
    except ValueError:
        raise MixtureError(f"--particle-type {text}: DIAMETER [m] and SHARE must be numbers, got "
                           f"'{diameter_text}' and '{share_text}'") from None
    lo, hi = DIAMETER_RANGE
    if not lo <= diameter <= hi:
        raise MixtureError(f"--particle-type {text}: diameter must be in [{lo:g}, {hi:g}] m, "
                           f"got {diameter_text}")
    if not 0 < share <= 1:
        raise MixtureError(f"--particle-type {text}: share must be in (0, 1], got {share_text}")
    return material, diameter, share, T0


def counts_of(shares: list[float], total: int) -> list[int]:
    """``total`` split by ``shares`` (largest remainder; ties to the earlier type)."""
    exact = [s * total for s in shares]
    counts = [math.floor(x) for x in exact]
    for k in sorted(range(len(shares)), key=lambda k: (-(exact[k] - counts[k]), k))[
            :total - sum(counts)]:
        counts[k] += 1
    return counts


def particle_types(texts: list[str], total: int) -> list[ParticleType]:
    """The record's types of the --particle-type options for a bed of ``total``."""
    if not 1 <= len(texts) <= MAX_TYPES:
        raise MixtureError(f"--particle-type: 1 to {MAX_TYPES} types, got {len(texts)}")
    parsed = [parse(t) for t in texts]
    shares = [s for _, _, s, _ in parsed]
    if abs(sum(shares) - 1.0) > SHARE_TOLERANCE:
        raise MixtureError(f"--particle-type: the shares must sum to 1, got "
                           f"{' + '.join(f'{s:g}' for s in shares)} = {sum(shares):g}")
    counts = counts_of(shares, total)
    for text, n in zip(texts, counts, strict=True):
        if n < 1:
            raise MixtureError(f"--particle-type {text}: no particle of this type in a bed of "
                               f"{total}; give a larger share or more particles")
    return [ParticleType(atom_type(k), m, d, n, T0)
            for k, ((m, d, _, T0), n) in enumerate(zip(parsed, counts, strict=True))]


def heat_keywords(types: list[ParticleType]) -> list[str]:
    """fix heat/shells keywords of the types with their own initial temperature."""
    return [f"type_temperature {t.atom_type} {t.initial_temperature_K:.10g}"
            for t in types if t.initial_temperature_K is not None]


def largest_diameter(types: list[ParticleType]) -> float:
    return max(t.diameter_m for t in types)


def draw_types(types: list[ParticleType], seed: int) -> np.ndarray:
    """The atom type of each placed particle: every type's count, in a
    random order drawn with ``seed`` (independent of the lattice's draws)."""
    order = np.concatenate([np.full(t.count, t.atom_type) for t in types])
    return np.random.default_rng(seed + 104729).permutation(order)


def size_commands(types: list[ParticleType]) -> list[str]:
    """LIGGGHTS set commands giving each type its diameter and density."""
    return [f"set type {t.atom_type} diameter {t.diameter_m:.9g} density "
            f"{LIBRARY[t.material].material.density:.9g}" for t in types]


def wall_materials(names: dict | None) -> dict[int, "p.Material"]:
    """The walls' materials by atom type: Table 1's (cases/parameters.py
    TYPE_MATERIAL), or the library's for the parts ``names`` gives
    (part of cases/parameters.py ATOM_TYPES -> material name)."""
    out = {t: m for t, m in p.TYPE_MATERIAL.items() if t != p.ATOM_TYPES["particle"]}
    for part, name in (names or {}).items():
        out[p.ATOM_TYPES[part]] = LIBRARY[name].material
    return out


def material_set(types: list[ParticleType], thermal_conductivity_factor: float = 1.0,
                 heat_capacity_factor: float = 1.0,
                 contact_overrides: tuple[str, ...] | list[str] = (),
                 walls: dict | None = None) -> MaterialSet:
    """Atom types 1..N of the hearth with a mixture: the walls as
    cases/parameters.py TYPE_MATERIAL (or ``walls``: atom type -> material),
    each particle type its material
    (conductivity and heat capacity scaled by the factors), diameter and the
    contact rows of Table A1 (with the overrides) for its pairs."""
    walls = walls or wall_materials(None)
    ntypes = len(p.ATOM_TYPES) + len(types) - 1
    materials: list = [None] * ntypes
    diameters: list = [None] * ntypes
    for w, m in walls.items():
        materials[w - 1] = m
    for t in types:
        m = LIBRARY[t.material].material
        materials[t.atom_type - 1] = dataclasses.replace(
            m, thermal_conductivity=m.thermal_conductivity * thermal_conductivity_factor,
            heat_capacity=m.heat_capacity * heat_capacity_factor)
        diameters[t.atom_type - 1] = t.diameter_m
    rows = p.pair_contacts(contact_overrides)
    particle = p.ATOM_TYPES["particle"]
    pairs = {}
    for a in (t.atom_type for t in types):
        for b in range(1, ntypes + 1):
            if diameters[b - 1] is not None:
                pairs[tuple(sorted((a, b)))] = rows[(particle, particle)]
            else:
                pairs[(a, b)] = rows[(particle, b)]
    return MaterialSet(materials, diameters, pairs)


def materials_include(types: list[ParticleType], thermal_conductivity_factor: float = 1.0,
                      heat_capacity_factor: float = 1.0,
                      contact_overrides: tuple[str, ...] | list[str] = (),
                      wall_names: dict | None = None) -> str:
    """The hearth deck's materials.in for a mixture (or other wall materials:
    ``wall_names``, part -> library material)."""
    ms = material_set(types, thermal_conductivity_factor, heat_capacity_factor, contact_overrides,
                      wall_materials(wall_names))
    lines = ["# generated by cases/mixture.py (Table 1, Table A1 for every particle type; "
             "the library of cases/materials.py)",
             *[f"# type {t.atom_type}: {t.count} {t.material} spheres of {t.diameter_m:g} m"
               for t in types],
             *[f"# {part}: {name}" for part, name in (wall_names or {}).items()],
             *[f"# changed: {text}" for text in contact_overrides], *ms.commands()]
    return "\n".join(lines) + "\n"
