"""Effective conductivity of a packed bed: touching-only against near-contact
conduction, against the Zehner-Bauer-Schluender correlation.

    python -m cases.validation.packed_bed table [--out results/packed_bed] [--quick]
    python -m cases.validation.packed_bed run --material glass --friction 0.3 --near 0.4
    python -m cases.validation.packed_bed placement [--material steel --friction 0.3]

A random bed of spheres settles under gravity between periodic side walls
onto a plate (sliding friction sets its porosity, 0.38-0.45).  Frozen, it
lies between a hot plate below and a cold plate above, pressed onto its top
layer, and conducts to steady state (fix heat/shells, the paper's
Vargas-McCarthy contacts, with ``near_contact`` or without).  The bed's own
conductivity is read in its interior, away from both plates:
k_eff = q / (dT/dz), q the heat flow per area through the bed (the mean of
what the hot plate gives and the cold plate takes, which agree to
``BALANCE`` at steady state), dT/dz a straight-line fit of the particles'
mean temperatures over their heights.  The porosity psi is that of the same
slab (exact sphere-slab volumes).  ZBS: VDI Heat Atlas, section D6.3 (no
radiation, no flattening, no Smoluchowski effect), the correlation of
Zehner & Schluender (1970) with Bauer's shape factor C_f = 1.25 for spheres.
Results (one JSON per run, resumable) and packed_bed.csv under ``--out``.
``placement`` moves the cold plate from the highest sphere's top (one
sphere touches it) down into the top layer: the heat through the bed, with
and without near contacts (placement_<material>_mu<f>.csv).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cases import parameters as p
from cases.casedir import MPI_ENV, REPO, launcher_command
from cases.materials import LIBRARY
from postprocess.dumps import read_dump
from postprocess.errors import HearthError
from postprocess.tables import write_csv

ROOT = REPO / "results" / "packed_bed"

#: Soda-lime glass beads (cases/materials.py's library, handbook values).
GLASS = LIBRARY["glass"].material
MATERIALS = {"glass": GLASS, "steel": p.STEEL}
#: The plates: steel (their conductivity hardly matters: they are isothermal).
PLATE = p.STEEL
SPHERE_DIAMETER = 0.004           # m
#: The bed: a periodic square of BED_WIDTH diameters, BED_PARTICLES spheres.
BED_WIDTH = 10
BED_PARTICLES = 1150
#: Settling: restitution, collision time [s] (the stiffness follows the mass).
SETTLE_RESTITUTION, SETTLE_COLLISION_TIME, SETTLE_SECONDS = 0.3, 2e-4, 0.6
#: Sliding friction coefficients of the beds (each its own porosity).
FRICTIONS = (0.0, 0.3, 1.0)
#: The plates' temperatures [K].
T_HOT, T_COLD = 320.0, 300.0
#: Where the cold plate lies: this quantile of the top layer's tops (the
#: spheres above it are pressed into it).
PLATE_QUANTILE = 0.8
#: The placements of `placement`: the plate at the highest top (one sphere
#: touches) to the 60th percentile.
PLACEMENTS = (1.0, 0.95, 0.8, 0.6)
#: The slab read for k_eff and psi starts this many diameters from each plate.
INTERIOR_MARGIN = 2.0
#: Steady state: the hot plate's and the cold plate's heat flow agree to this.
BALANCE = 0.01
SHELLS = 5
#: How long the bed conducts, in its diffusion time L^2 rho c (1 - psi) / k
#: (k guessed 8 lambda_g); it starts from the linear profile
DIFFUSION_TIMES = 0.6
BAUER_SHAPE_FACTOR = 1.25         # C_f of spheres (VDI Heat Atlas D6.3)
LAMBDA_GAS = p.AIR_THERMAL_CONDUCTIVITY


#: The contact model of the pair style and the plates (the hearth deck's).
CONTACT_MODEL = "model hooke/stiffness tangential history rolling_friction cdt"


def plate(fix_id: str, z: float) -> str:
    """A plate: fix wall/gran's primitive plane at height z [m], type 2."""
    return (f"fix {fix_id} all wall/gran {CONTACT_MODEL} primitive type 2 zplane {z:.15g} "
            f"absolute_damping on\n")


class PackedBedError(HearthError, RuntimeError):
    """A packed-bed run failed or did not reach its steady state."""


# --------------------------------------------------------------- correlation

def zbs_conductivity(porosity: float, conductivity_ratio: float,
                     shape_factor: float = BAUER_SHAPE_FACTOR) -> float:
    """k_eff / lambda_g of a packed bed by Zehner-Bauer-Schluender (no
    radiation, flattening or Smoluchowski effect), porosity psi in (0, 1),
    kappa = lambda_p / lambda_g > 0:

        k_eff/lambda_g = 1 - sqrt(1 - psi) + sqrt(1 - psi) k_c
        k_c = 2/N [B (kappa - 1) / (N^2 kappa) ln(kappa / B) - (B + 1)/2 - (B - 1)/N]
        N = 1 - B / kappa,  B = C_f ((1 - psi) / psi)^(10/9).
    """
    if not 0.0 < porosity < 1.0:
        raise ValueError(f"porosity must be in (0, 1), got {porosity}")
    if not conductivity_ratio > 0.0:
        raise ValueError(f"conductivity ratio lambda_p/lambda_g must be > 0, "
                         f"got {conductivity_ratio}")
    k, B = conductivity_ratio, shape_factor * ((1 - porosity) / porosity) ** (10 / 9)
    if abs(k - B) < 1e-9 * k:              # N -> 0: k_c -> kappa's limit, continuous
        k = B * (1 + 1e-6)
    N = 1 - B / k
    kc = 2 / N * (B * (k - 1) / (N * N * k) * math.log(k / B) - (B + 1) / 2 - (B - 1) / N)
    s = math.sqrt(1 - porosity)
    return 1 - s + s * kc


# ------------------------------------------------------------------- the bed

def slab_volume(z: np.ndarray, r: float, z1: float, z2: float) -> float:
    """Sum of the volumes of spheres (centres z, radius r) between heights z1 < z2."""
    def below(h):                          # volume of a sphere below its centre + h, |h| <= r
        h = np.clip(h, -r, r)
        return math.pi * (r * r * (h + r) - (h ** 3 + r ** 3) / 3)
    return float(np.sum(below(z2 - z) - below(z1 - z)))


def random_positions(n: int, d: float, width: float, height: float, seed: int) -> np.ndarray:
    """n sphere centres (diameter d) placed one by one at random, none closer
    than 1.02 d to another (periodic in x and y), in [0, width)^2 x [d, height]."""
    rng = np.random.default_rng(seed)
    pts = np.empty((n, 3))
    k, tries = 0, 0
    while k < n:
        tries += 1
        if tries > 200 * n:
            raise PackedBedError(f"cannot place {n} spheres of {d} m in {width} x {width} x {height} m")
        c = rng.uniform((0, 0, d), (width, width, height))
        dv = pts[:k] - c
        dv[:, :2] -= width * np.round(dv[:, :2] / width)
        if k and np.min(np.einsum("ij,ij->i", dv, dv)) < (1.02 * d) ** 2:
            continue
        pts[k] = c
        k += 1
    return pts


def materials(material: p.Material, friction: float, d: float) -> str:
    """Two atom types: 1 the spheres, 2 the plates."""
    m = p.sphere_mass(d, material)
    contact = p.ContactParameters(SETTLE_RESTITUTION, SETTLE_COLLISION_TIME, friction, 0.0)

    def spring(a: int, b: int) -> p.SpringDashpot:
        pair = (a, b) == (1, 1)
        return p.spring_dashpot(contact, p.effective_mass(m, m if pair else None),
                                p.stiffness_ratio(material, material if pair else PLATE))
    return "\n".join(p.property_commands([material, PLATE], spring, lambda a, b: contact)) + "\n"


def deck_head(material: p.Material, friction: float, d: float, top: float, dt: float) -> str:
    w = BED_WIDTH * d
    return f"""atom_style granular
atom_modify map array sort 0 0
boundary p p f
newton off
communicate single vel yes
units si
hard_particles yes
region box block 0 {w:.10g} 0 {w:.10g} {-0.5 * d:.10g} {top:.10g} units box
create_box 2 box
neighbor {0.25 * d:.10g} bin
neigh_modify delay 0
{materials(material, friction, d)}
pair_style gran {CONTACT_MODEL} absolute_damping on
pair_coeff * *
timestep {dt:.10g}
"""


@dataclass
class Bed:
    material: str
    friction: float
    path: Path            # the settled positions (a dump)


def run_liggghts(deck: str, work: Path, ranks: int) -> str:
    work.mkdir(parents=True, exist_ok=True)
    (work / "in.deck").write_text(deck)
    proc = subprocess.run(launcher_command(["-in", "in.deck", "-log", "log.liggghts"], ranks),
                          cwd=work, capture_output=True, text=True, errors="replace",
                          env=dict(os.environ, **MPI_ENV))
    if proc.returncode != 0:
        raise PackedBedError(f"LIGGGHTS failed in {work} (exit {proc.returncode}):\n"
                             f"{(proc.stdout + proc.stderr)[-2000:]}")
    return proc.stdout


def settle(material: str, friction: float, out: Path, ranks: int = 1, seed: int = 104729,
           particles: int = BED_PARTICLES) -> Bed:
    """The bed of ``material`` with sliding friction ``friction``, settled (kept when there)."""
    d, mat = SPHERE_DIAMETER, MATERIALS[material]
    work = out / f"settle_{material}_mu{friction:g}"
    final = work / "settled.dump"
    if final.exists():
        return Bed(material, friction, final)
    w = BED_WIDTH * d
    height = particles * (math.pi / 6) * d ** 3 / (0.25 * w * w)  # a quarter full
    pts = random_positions(particles, d, w, height, seed)
    atoms = "\n".join(f"create_atoms 1 single {x:.9g} {y:.9g} {z:.9g} units box" for x, y, z in pts)
    dt = SETTLE_COLLISION_TIME / 20
    steps = int(round(SETTLE_SECONDS / dt))
    deck = deck_head(mat, friction, d, height + d, dt) + f"""
{plate("floor", 0.0)}{atoms}
set group all diameter {d:.10g} density {mat.density:.10g}
fix grav all gravity 9.81 vector 0 0 -1
fix integr all nve/sphere
thermo {steps // 10}
run {steps}
dump d all custom 1 settled.dump.part id x y z radius
dump_modify d format "%d %.15g %.15g %.15g %.15g" sort id
run 0
"""
    run_liggghts(deck, work, ranks)
    (work / "settled.dump.part").rename(final)
    return Bed(material, friction, final)


def thermal_time_step(mat: p.Material, d: float, near: float) -> float:
    """A stable thermal step [s] for the explicit pair flows: a fifth of the
    surface shell's capacity over 12 neighbours' gas layers at contact
    (doubled with near contacts)."""
    r = d / 2
    C = p.sphere_mass(d, mat) * mat.heat_capacity * (1 - ((SHELLS - 1) / SHELLS) ** 3)
    H = 2 * math.pi * p.AIR_THERMAL_CONDUCTIVITY * r / (1 - math.pi / 4)
    return 0.2 * C / (12 * H * (2 if near > 0 else 1))


def conduct(bed: Bed, near: float, out: Path, ranks: int = 1, seconds: float | None = None,
            plate_quantile: float = PLATE_QUANTILE) -> dict:
    """The settled bed frozen between the plates to steady state: k_eff, psi
    (kept when there).  The cold plate touches the top layer at the
    ``plate_quantile`` of its tops (1: only the highest sphere)."""
    d, mat = SPHERE_DIAMETER, MATERIALS[bed.material]
    name = f"{bed.material}_mu{bed.friction:g}_" + (f"near{near:g}" if near > 0 else "touching")
    if plate_quantile != PLATE_QUANTILE:
        name += f"_plate{plate_quantile:g}"
    result = out / f"{name}.json"
    frame = read_dump(bed.path)[-1]
    z = np.asarray(frame["z"])
    r = d / 2
    if result.exists():
        res = json.loads(result.read_text())
        res.setdefault("touching_plate", int(np.sum(z + r > res["top_plate_m"])))
        return res
    tops = np.sort(z + r)
    # the cold plate pressed onto the top layer (by default it touches the highest fifth of it)
    top_layer = tops[tops > tops[-1] - d]
    z_top = float(np.quantile(top_layer, plate_quantile))
    dt = thermal_time_step(mat, d, near)
    diffusion = (z_top / 1.0) ** 2 * mat.density * mat.heat_capacity * 0.6 / (
        8 * p.AIR_THERMAL_CONDUCTIVITY)
    seconds = seconds or DIFFUSION_TIMES * diffusion
    steps = int(math.ceil(seconds / dt / 1000)) * 1000
    # a linear start between the plates: the steady state comes sooner
    slabs = 20
    start = []
    for k in range(slabs):
        z0, z1 = z_top * k / slabs, z_top * (k + 1) / slabs
        T = T_HOT + (T_COLD - T_HOT) * (k + 0.5) / slabs
        start.append(f"region s{k} block INF INF INF INF {z0:.10g} {z1:.10g} units box\n"
                     f"set region s{k} property/atom heat_shells {' '.join([f'{T:.6f}'] * SHELLS)}")
    atoms = "\n".join(f"create_atoms 1 single {x:.15g} {y:.15g} {zz:.15g} units box"
                      for x, y, zz in zip(frame["x"], frame["y"], frame["z"]))
    heat_keywords = (f"initial_temperature {T_COLD} gas_conductivity {p.AIR_THERMAL_CONDUCTIVITY} "
                     f"shells {SHELLS} every 1 wall_temperature hot {T_HOT} wall_temperature cold "
                     f"{T_COLD}" + (f" near_contact {near:g}" if near > 0 else ""))
    every_out = max(steps // 50, 1)
    shells = " ".join(f"f_heat_shells[{k}]" for k in range(1, SHELLS + 1))
    deck = deck_head(mat, bed.friction, d, z_top + 0.5 * d, dt) + f"""
{plate("hot", 0.0)}{plate("cold", z_top)}{atoms}
set group all diameter {d:.10g} density {mat.density:.10g}
fix heat all heat/shells {heat_keywords}
run 0
{chr(10).join(start)}
thermo_style custom step f_heat f_heat[1] f_heat[2]
thermo_modify format float %.15g
thermo {every_out}
run {steps}
dump d all custom 1 bed.dump id z {shells}
dump_modify d format "%d{' %.15g' * (SHELLS + 1)}" sort id
run 0
"""
    work = out / name
    stdout = run_liggghts(deck, work, ranks)
    rows = np.array([[float(v) for v in line.split()] for line in stdout.splitlines()
                     if len(line.split()) == 4 and line.split()[0].isdigit()])
    t = rows[:, 0] * dt
    tail = t >= t[-1] * 0.8
    q_hot = np.polyfit(t[tail], rows[tail, 2], 1)[0]
    q_cold = -np.polyfit(t[tail], rows[tail, 3], 1)[0]
    A = (BED_WIDTH * d) ** 2
    q = 0.5 * (q_hot + q_cold) / A
    end = read_dump(work / "bed.dump")[-1]
    zc = np.asarray(end["z"])
    fractions = [((k + 1) ** 3 - k ** 3) / SHELLS ** 3 for k in range(SHELLS)]
    T_mean = sum(f * np.asarray(end[f"f_heat_shells[{k + 1}]"]) for k, f in enumerate(fractions))
    z1, z2 = INTERIOR_MARGIN * d, z_top - INTERIOR_MARGIN * d
    inside = (zc > z1) & (zc < z2)
    gradient = np.polyfit(zc[inside], T_mean[inside], 1)[0]
    psi = 1 - slab_volume(zc, r, z1, z2) / (A * (z2 - z1))
    k_eff = -q / gradient
    res = {"material": bed.material, "friction": bed.friction, "near_contact": near,
           "porosity": psi, "k_eff_W_per_mK": k_eff,
           "k_eff_over_lambda_g": k_eff / p.AIR_THERMAL_CONDUCTIVITY,
           "zbs": zbs_conductivity(psi, mat.thermal_conductivity / p.AIR_THERMAL_CONDUCTIVITY),
           "q_hot_W": q_hot, "q_cold_W": q_cold,
           "balance": abs(q_hot - q_cold) / abs(0.5 * (q_hot + q_cold)),
           "particles": int(len(zc)), "interior_particles": int(inside.sum()),
           "thermal_step_s": dt, "seconds": steps * dt, "top_plate_m": z_top}
    res["steady"] = bool(res["balance"] <= BALANCE)
    res["plate_quantile"] = plate_quantile
    res["touching_plate"] = int(np.sum(z + r > z_top))
    result.write_text(json.dumps(res, indent=1) + "\n")
    return res


COLUMNS = ["material", "friction", "porosity", "lambda_p_over_lambda_g", "zbs",
           "touching", "near", "touching_minus_zbs_percent", "near_minus_zbs_percent",
           "balance_touching", "balance_near"]


def cmd_table(a) -> int:
    out = Path(a.out)
    rows = []
    for material in a.materials:
        for friction in a.frictions:
            bed = settle(material, friction, out, a.ranks, particles=a.particles)
            res = {near: conduct(bed, near, out, a.ranks) for near in (0.0, a.near)}
            t, n = res[0.0], res[a.near]
            zbs = t["zbs"]
            rows.append([material, friction, f"{t['porosity']:.3f}",
                         f"{MATERIALS[material].thermal_conductivity / LAMBDA_GAS:.0f}",
                         f"{zbs:.2f}", f"{t['k_eff_over_lambda_g']:.2f}",
                         f"{n['k_eff_over_lambda_g']:.2f}",
                         f"{100 * (t['k_eff_over_lambda_g'] / zbs - 1):+.0f}",
                         f"{100 * (n['k_eff_over_lambda_g'] / zbs - 1):+.0f}",
                         f"{t['balance']:.3f}", f"{n['balance']:.3f}"])
            print(" ".join(str(v) for v in rows[-1]), flush=True)
    write_csv(out / "packed_bed.csv", COLUMNS, rows)
    print(f"wrote {out / 'packed_bed.csv'}")
    return 0


PLACEMENT_COLUMNS = ["material", "friction", "plate_quantile", "spheres_touching_plate",
                     "q_touching_W", "q_near_W", "k_eff_touching", "k_eff_near"]


def cmd_placement(a) -> int:
    """The heat through the bed as the cold plate is placed deeper: how many
    spheres touch it decides the touching-only bed's heat, not the near one's."""
    out = Path(a.out)
    bed = settle(a.material, a.friction, out, a.ranks, particles=a.particles)
    rows = []
    for quantile in PLACEMENTS:
        res = {near: conduct(bed, near, out, a.ranks, plate_quantile=quantile)
               for near in (0.0, a.near)}
        t, n = res[0.0], res[a.near]
        rows.append([a.material, a.friction, quantile, t["touching_plate"],
                     f"{0.5 * (t['q_hot_W'] + t['q_cold_W']):.4f}",
                     f"{0.5 * (n['q_hot_W'] + n['q_cold_W']):.4f}",
                     f"{t['k_eff_over_lambda_g']:.2f}", f"{n['k_eff_over_lambda_g']:.2f}"])
        print(" ".join(str(v) for v in rows[-1]), flush=True)
    write_csv(out / f"placement_{a.material}_mu{a.friction:g}.csv", PLACEMENT_COLUMNS, rows)
    return 0


def cmd_run(a) -> int:
    out = Path(a.out)
    bed = settle(a.material, a.friction, out, a.ranks, particles=a.particles)
    print(json.dumps(conduct(bed, a.near, out, a.ranks), indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.packed_bed",
                                 description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    for name, func in (("table", cmd_table), ("run", cmd_run), ("placement", cmd_placement)):
        s = sub.add_parser(name)
        s.add_argument("--out", default=str(ROOT))
        s.add_argument("--ranks", type=int, default=1)
        s.add_argument("--particles", type=int, default=BED_PARTICLES)
        s.set_defaults(func=func)
    t = sub.choices["table"]
    t.add_argument("--materials", nargs="+", default=list(MATERIALS), choices=list(MATERIALS))
    t.add_argument("--frictions", nargs="+", type=float, default=list(FRICTIONS))
    t.add_argument("--near", type=float, default=p.NEAR_CONTACT_CUTOFF,
                   help="near_contact cutoff of the second column")
    r = sub.choices["run"]
    r.add_argument("--material", choices=list(MATERIALS), required=True)
    r.add_argument("--friction", type=float, required=True)
    r.add_argument("--near", type=float, default=0.0)
    pl = sub.choices["placement"]
    pl.add_argument("--material", choices=list(MATERIALS), default="steel")
    pl.add_argument("--friction", type=float, default=0.3)
    pl.add_argument("--near", type=float, default=p.NEAR_CONTACT_CUTOFF)
    a = ap.parse_args(argv)
    return a.func(a)


if __name__ == "__main__":
    from postprocess.errors import command_line
    raise SystemExit(command_line("python -m cases.validation.packed_bed", main))
