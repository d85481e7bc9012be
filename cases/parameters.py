"""Every physical number of the study, once, with its source.

Sources: Hilse et al. (2023), ``../shared/reference/paper.md`` (Table 1,
Table A1, section 3) and ``../shared/reference/conventions.md`` (sections
1-4, the readings and assumptions fixed for this project).  Decks get these
values through :func:`materials_include`, never as literals of their own.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

from postprocess import layout
from postprocess.errors import HearthError

GRAVITY = 9.81  # m/s^2


@dataclass(frozen=True)
class Material:
    """Table 1 of the paper: one solid."""
    name: str
    density: float               # kg/m^3
    heat_capacity: float         # J/(kg K)
    thermal_conductivity: float  # W/(m K)
    youngs_modulus: float        # Pa
    poissons_ratio: float        # -

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) [Pa] (used in eq. A6)."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poissons_ratio))


POM = Material("POM", 1420.0, 1460.0, 0.292, 3.2e9, 0.44)
ALUMINIUM = Material("aluminium", 2700.0, 900.0, 237.0, 7.0e10, 0.33)
STEEL = Material("steel", 7700.0, 466.0, 50.0, 2.0e11, 0.27)
AIR_THERMAL_CONDUCTIVITY = 0.0262  # W/(m K), Table 1
#: Eq. 7 at the blades' rounded ends (issue #28): "curved", each end a convex
#: cylinder of radius B/2 (RigParameters.blade_end_radius, conventions 1), or
#: "flat" as the rest of the blades (the records before the option, and the
#: committed coupled references).
BLADE_ENDS = "curved"

PARTICLE_DIAMETER = 0.020   # m, 20 mm POM spheres (section 1/4)
PARTICLE_COUNT = 606        # section 4.1

#: LIGGGHTS atom types: one material type per part (conventions 2).
ATOM_TYPES = {"particle": 1, "floor": 2, "outer_wall": 3, "blade_shaft": 4}
TYPE_MATERIAL = {1: POM, 2: ALUMINIUM, 3: STEEL, 4: STEEL}


@dataclass(frozen=True)
class ContactParameters:
    """Table A1: one contact pair of the linear spring-dashpot model."""
    restitution: float        # e_n
    collision_time: float     # t_n [s]
    sliding_friction: float   # mu_c
    rolling_friction: float   # mu_r


COLLISION_TIME = 6e-4  # s, Table A1
SPHERE_SPHERE = ContactParameters(0.85, COLLISION_TIME, 0.3, 0.015)
SPHERE_FLOOR = ContactParameters(0.75, COLLISION_TIME, 0.3, 0.02)
SPHERE_OUTER_WALL = ContactParameters(0.75, COLLISION_TIME, 0.3, 0.02)
SPHERE_BLADE_SHAFT = ContactParameters(0.75, COLLISION_TIME, 0.25, 0.02)
PAIR_CONTACT = {(1, 1): SPHERE_SPHERE, (1, 2): SPHERE_FLOOR,
                (1, 3): SPHERE_OUTER_WALL, (1, 4): SPHERE_BLADE_SHAFT}

#: Named groups of the contact pairs of Table A1, for changing one input of
#: the mechanics (cases.run --contact GROUP.FIELD=VALUE): the type pairs each
#: group covers.
CONTACT_GROUPS = {
    "sphere_sphere": ((1, 1),),
    "sphere_floor": ((1, 2),),
    "sphere_outer_wall": ((1, 3),),
    "sphere_blade_shaft": ((1, 4),),
    "sphere_walls": ((1, 2), (1, 3), (1, 4)),
    "all": ((1, 1), (1, 2), (1, 3), (1, 4)),
}
#: The fields of ContactParameters such a change may set, with the accepted
#: range (open at 0 unless stated) and its unit.
CONTACT_FIELD_RANGES = {
    "restitution": (0.0, 1.0, "-"),           # e_n in (0, 1): ln e_n of eqs. A2-A3
    "collision_time": (0.0, 1.0, "s"),
    "sliding_friction": (0.0, 10.0, "-"),
    "rolling_friction": (0.0, 1.0, "-"),
}
#: The time step is this fraction of the shortest collision time (conventions:
#: t_n / 20, TIME_STEP below).
TIME_STEP_PER_COLLISION_TIME = 1.0 / 20.0


class ContactOverrideError(HearthError, ValueError):
    """A --contact GROUP.FIELD=VALUE that names no group or field, or a value
    out of range."""


def parse_contact_override(text: str) -> tuple[str, str, float]:
    """``GROUP.FIELD=VALUE`` (e.g. ``sphere_sphere.sliding_friction=0.5``) as
    (group, field, value), checked against CONTACT_GROUPS and
    CONTACT_FIELD_RANGES."""
    name, sep, value_text = text.partition("=")
    group, dot, field = name.partition(".")
    if not sep or not dot:
        raise ContactOverrideError(f"--contact takes GROUP.FIELD=VALUE, got '{text}'")
    if group not in CONTACT_GROUPS:
        raise ContactOverrideError(f"--contact {text}: no contact group '{group}' (one of "
                                   f"{', '.join(CONTACT_GROUPS)})")
    if field not in CONTACT_FIELD_RANGES:
        raise ContactOverrideError(f"--contact {text}: no field '{field}' (one of "
                                   f"{', '.join(CONTACT_FIELD_RANGES)})")
    lo, hi, unit = CONTACT_FIELD_RANGES[field]
    try:
        value = float(value_text)
    except ValueError:
        value = math.nan
    if not lo < value < hi:
        raise ContactOverrideError(f"--contact {text}: {field} must be in ({lo:g}, {hi:g}) "
                                   f"{unit}, got '{value_text}'")
    return group, field, value


def pair_contacts(overrides: tuple[str, ...] | list[str] = ()) -> dict:
    """Table A1's contact parameters per type pair with ``overrides``
    (GROUP.FIELD=VALUE, applied in order) replacing single values."""
    pairs = dict(PAIR_CONTACT)
    for text in overrides:
        group, field, value = parse_contact_override(text)
        for pair in CONTACT_GROUPS[group]:
            pairs[pair] = dataclasses.replace(pairs[pair], **{field: value})
    return pairs


def time_step_for(overrides: tuple[str, ...] | list[str] = ()) -> float:
    """The DEM time step [s] of a mechanics with ``overrides``: TIME_STEP, or
    shorter where a collision time falls below Table A1's."""
    shortest = min(c.collision_time for c in pair_contacts(overrides).values())
    return min(TIME_STEP, shortest * TIME_STEP_PER_COLLISION_TIME)


#: Issue #30's one calibrated input: the sphere-sphere sliding friction that
#: brings RFSA through the camera reading closest to Table A2 over the angles
#: of the sensitivity study (least squares, piecewise linear between its
#: points, on a 0.05 grid: python -m cases.validation.sensitivity calibrate;
#: cases/validation/VALIDATION.md). Ours, not the paper's: Table A1 says 0.3.
CALIBRATED_SPHERE_SPHERE_SLIDING_FRICTION = 0.4
#: Named variants of the mechanics (cases.run --mechanics NAME): changes of
#: Table A1 as GROUP.FIELD=VALUE. "paper", the default, is Table A1 as stated.
MECHANICS = {
    "paper": (),
    "calibrated": (f"sphere_sphere.sliding_friction={CALIBRATED_SPHERE_SPHERE_SLIDING_FRICTION:g}",),
}


#: Thermal boundary conditions [K], conventions 4.
FLOOR_TEMPERATURE = 343.15
WALL_ZONE_TEMPERATURES = (338.15, 328.15, 318.15, 308.15)  # zones 1..4, bottom up
BLADE_SHAFT_TEMPERATURE = 313.15
PARTICLE_INITIAL_TEMPERATURE = 298.15
AMBIENT_TEMPERATURE = 298.15   # T_P0 of eq. 12
#: The case record's temperature fields (postprocess.case.Conditions) at the
#: values above: cases.run's defaults, and what the deck has without -var.
CONDITION_TEMPERATURES = {
    "T_floor_K": FLOOR_TEMPERATURE, "T_wall_zones_K": list(WALL_ZONE_TEMPERATURES),
    "T_blades_shaft_K": BLADE_SHAFT_TEMPERATURE, "T_initial_K": PARTICLE_INITIAL_TEMPERATURE,
    "T_ambient_K": AMBIENT_TEMPERATURE,
}

#: Radial shells per particle (section 2.2: 10 shells of 1 mm).
SHELLS = 10
#: Thermal sub-cycling interval [mechanical steps]: fix heat/shells samples
#: the contacts and advances the particles every this many steps (our choice,
#: measured: liggghts_plugin/README.md, "Sub-cycling"), 3 ms at the paper's
#: time step.
THERMAL_EVERY = 100
#: ... with orientation-resolved particles (cells), whose update costs about
#: nine times the radial one's: 15 ms, as accurate on the bed's quantities
#: (cases/validation/VALIDATION.md, "Sub-cycling the cells", issue #28).
THERMAL_EVERY_CELLS = 500


def thermal_every(cells: int) -> int:
    """The default sub-cycling interval of a particle model [steps]."""
    return THERMAL_EVERY_CELLS if cells else THERMAL_EVERY


#: The near contacts' cutoff gap over the smaller radius used by this
#: project's studies (fix heat/shells near_contact; our choice, not the
#: paper's: its model has no near contacts, the default stays off).
NEAR_CONTACT_CUTOFF = 0.4
# Continuous operation, assumed: the floor's opening (wider than a
# particle, narrower than the room to the nearest blade) and the height below
# the floor at which a particle counts as discharged (its centre a diameter
# under the floor: through the opening, no longer on it).
DISCHARGE_GAP = 0.025              # m
DISCHARGE_DEPTH_DIAMETERS = 1.0

#: Rabble arm speed (section 4.1): 8 rpm, clockwise seen from above.
ROTATION_RPM = 8.0
ROTATION_PERIOD = 60.0 / ROTATION_RPM          # s
#: Time step: t_n / 20 resolves a collision of t_n = 6e-4 s in 20 steps.
TIME_STEP = COLLISION_TIME * TIME_STEP_PER_COLLISION_TIME   # s
#: Revolutions after which the paper reads the steady-state RFSA (section 4.1).
STEADY_STATE_REVOLUTIONS = 35


def sphere_mass(diameter: float = PARTICLE_DIAMETER, material: Material = POM) -> float:
    """Mass of one sphere [kg]."""
    return material.density * math.pi * diameter ** 3 / 6.0


def effective_mass(m_i: float, m_j: float | None) -> float:
    """Eq. A4; ``m_j = None`` is a wall (infinite mass), m_eff = m_i."""
    return m_i if m_j is None else m_i * m_j / (m_i + m_j)


def stiffness_ratio(a: Material, b: Material) -> float:
    """Eq. A6: kappa = k_t / k_n factor from shear moduli and Poisson ratios."""
    num = (1 - a.poissons_ratio) / a.shear_modulus + (1 - b.poissons_ratio) / b.shear_modulus
    den = ((1 - 0.5 * a.poissons_ratio) / a.shear_modulus
           + (1 - 0.5 * b.poissons_ratio) / b.shear_modulus)
    return num / den


@dataclass(frozen=True)
class SpringDashpot:
    k_n: float      # N/m
    gamma_n: float  # kg/s
    k_t: float      # N/m
    kappa: float


def spring_dashpot(contact: ContactParameters, m_eff: float, kappa: float) -> SpringDashpot:
    """Eqs. A2, A3, A5 solved for k_n, gamma_n and k_t from e_n and t_n."""
    ln_e = math.log(contact.restitution)
    t_n = contact.collision_time
    gamma_n = -2.0 * m_eff * ln_e / t_n
    k_n = m_eff * (math.pi ** 2 / t_n ** 2 + (ln_e / t_n) ** 2)
    k_t = kappa * m_eff * math.pi ** 2 / t_n ** 2
    return SpringDashpot(k_n, gamma_n, k_t, kappa)


def pair_spring_dashpot(type_i: int, type_j: int,
                        diameter: float = PARTICLE_DIAMETER,
                        contacts: dict | None = None) -> SpringDashpot:
    """Spring-dashpot of a particle (type 1) of ``diameter`` [m] with a
    particle or a wall type: the same collision time and restitution for any
    size (Table A1), so the stiffness follows the mass.  ``contacts``: the
    contact parameters per type pair (pair_contacts; default Table A1)."""
    if type_i > type_j:
        type_i, type_j = type_j, type_i
    if type_i != ATOM_TYPES["particle"]:
        # wall-wall pairs never touch; LIGGGHTS only needs a symmetric entry
        type_i, type_j = 1, type_j
    m = sphere_mass(diameter)
    m_eff = effective_mass(m, m if type_j == 1 else None)
    kappa = stiffness_ratio(TYPE_MATERIAL[type_i], TYPE_MATERIAL[type_j])
    return spring_dashpot((contacts or PAIR_CONTACT)[(type_i, type_j)], m_eff, kappa)


def _pair_contact(type_i: int, type_j: int, contacts: dict | None = None) -> ContactParameters:
    a, b = sorted((type_i, type_j))
    contacts = contacts or PAIR_CONTACT
    return contacts[(1, b)] if a != 1 else contacts[(a, b)]


def property_commands(materials: list[Material],
                      spring: Callable[[int, int], SpringDashpot],
                      contact: Callable[[int, int], ContactParameters]) -> list[str]:
    """The fix property/global commands of the granular pair style for atom
    types 1..N, type k of ``materials[k - 1]``, with each type pair's
    spring-dashpot ``spring(i, j)`` and friction ``contact(i, j)``."""
    types = range(1, len(materials) + 1)
    ntypes = len(materials)

    def per_type(attr):
        return " ".join(f"{getattr(m, attr):.10g}" for m in materials)

    pairs = {(i, j): (spring(i, j), contact(i, j)) for i in types for j in types}

    def per_pair(fn):
        return " ".join(f"{fn(*pairs[i, j]):.10g}" for i in types for j in types)

    return [
        f"fix m_E all property/global youngsModulus peratomtype {per_type('youngs_modulus')}",
        f"fix m_nu all property/global poissonsRatio peratomtype {per_type('poissons_ratio')}",
        f"fix m_lambda all property/global thermalConductivity peratomtype "
        f"{per_type('thermal_conductivity')}",
        f"fix m_cp all property/global thermalCapacity peratomtype {per_type('heat_capacity')}",
        f"fix m_kn all property/global kn peratomtypepair {ntypes} {per_pair(lambda s, c: s.k_n)}",
        f"fix m_kt all property/global kt peratomtypepair {ntypes} {per_pair(lambda s, c: s.k_t)}",
        f"fix m_gn all property/global gamman_abs peratomtypepair {ntypes} "
        f"{per_pair(lambda s, c: s.gamma_n)}",
        # eq. A7 has no tangential dashpot
        f"fix m_gt all property/global gammat_abs peratomtypepair {ntypes} "
        f"{per_pair(lambda s, c: 0.0)}",
        f"fix m_mu all property/global coefficientFriction peratomtypepair {ntypes} "
        f"{per_pair(lambda s, c: c.sliding_friction)}",
        f"fix m_mur all property/global coefficientRollingFriction peratomtypepair {ntypes} "
        f"{per_pair(lambda s, c: c.rolling_friction)}",
    ]


def materials_include(thermal_conductivity_factor: float = 1.0,
                      heat_capacity_factor: float = 1.0,
                      particle_diameter: float = PARTICLE_DIAMETER,
                      contact_overrides: tuple[str, ...] | list[str] = ()) -> str:
    """LIGGGHTS commands defining every material and contact property.

    ``thermal_conductivity_factor`` scales the particle conductivity (the
    paper's lambda x 1000 case, section 4.2); ``heat_capacity_factor`` the
    particle heat capacity (a numerical device: heating completes within a
    short, affordable run, used to validate the steady-state replay).
    Nothing else changes; the mechanics never see either.
    ``particle_diameter`` [m] sets the stiffnesses (same collision time).
    ``contact_overrides``: GROUP.FIELD=VALUE changes of Table A1 (pair_contacts).
    """
    particle = TYPE_MATERIAL[1]
    materials = [dataclasses.replace(
        particle, thermal_conductivity=particle.thermal_conductivity * thermal_conductivity_factor,
        heat_capacity=particle.heat_capacity * heat_capacity_factor)]
    materials += [TYPE_MATERIAL[t] for t in range(2, len(TYPE_MATERIAL) + 1)]
    contacts = pair_contacts(contact_overrides)
    lines = ["# generated by cases/parameters.py (Table 1, Table A1, conventions 2)",
             *[f"# changed: {text}" for text in contact_overrides],
             *property_commands(materials,
                                lambda i, j: pair_spring_dashpot(i, j, particle_diameter, contacts),
                                lambda i, j: _pair_contact(i, j, contacts))]
    return "\n".join(lines) + "\n"


MATERIALS_INCLUDE = "materials.in"
CONDITIONS_INCLUDE = "conditions.in"


def conditions_include() -> str:
    """LIGGGHTS index variables for the operating conditions (override with -var)."""
    values = [
        ("dt", TIME_STEP, "s, time step t_n/20"),
        ("rotation_period", ROTATION_PERIOD, "s, 8 rpm"),
        ("particle_count", PARTICLE_COUNT, "-"),
        ("particle_diameter", PARTICLE_DIAMETER, "m"),
        ("particle_density", POM.density, "kg/m^3"),
        ("T_floor", FLOOR_TEMPERATURE, "K"),
        *[(f"T_zone{k}", t, f"K, outer wall zone {k}")
          for k, t in enumerate(WALL_ZONE_TEMPERATURES, start=1)],
        ("T_blades", BLADE_SHAFT_TEMPERATURE, "K, blades and shaft"),
        ("T_initial", PARTICLE_INITIAL_TEMPERATURE, "K, particles at t = 0"),
        ("T_ambient", AMBIENT_TEMPERATURE, "K, T_P0 of eq. 12"),
        ("lambda_gas", AIR_THERMAL_CONDUCTIVITY, "W/(m K)"),
        ("shells", SHELLS, "-"),
    ]
    lines = ["# generated by cases/parameters.py (conventions 1-4); -var NAME VALUE overrides"]
    lines += [f"variable {name} index {value:.10g}  # {unit}" for name, value, unit in values]
    lines += [f"variable type_{name} index {t}" for name, t in ATOM_TYPES.items()]
    return "\n".join(lines) + "\n"


#: The deck's output column lists, from the fix's one layout definition.
OUTPUTS_INCLUDE = "outputs.in"
GENERATED_INCLUDES = {MATERIALS_INCLUDE: materials_include, CONDITIONS_INCLUDE: conditions_include,
                      OUTPUTS_INCLUDE: lambda: layout.outputs_include(SHELLS)}


def main(argv: list[str] | None = None) -> int:
    """``python -m cases.parameters`` rewrites cases/materials.in, conditions.in and outputs.in."""
    import argparse
    from pathlib import Path

    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("--dir", default=str(Path(__file__).parent),
                    help="directory to write the include files to (default: cases/)")
    args = ap.parse_args(argv)
    for name, make in GENERATED_INCLUDES.items():
        (Path(args.dir) / name).write_text(make())
        print(f"wrote {Path(args.dir) / name}")
    return 0


if __name__ == "__main__":
    from postprocess.errors import command_line
    raise SystemExit(command_line("python -m cases.parameters", main))
