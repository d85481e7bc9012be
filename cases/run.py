"""Run one case of the hearth study: geometry, bed, LIGGGHTS, summary.

    python -m cases.run --angle 45 --mode loss --minutes 100 [--mpi 2] ...

Results go to ``results/<case>/`` (outside the source tree): the LIGGGHTS log,
particle dumps, a VTK series, the energy ledger, restart files, ``params.json``
with every input and, only once the run has finished, ``summary.json``.
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from cases import casedir, mixture
from cases import parameters as p
from cases.casedir import (
    DEFAULT_THERMO_STEPS,
    MODES,
    REPO,
    ROLLING_MODELS,
    WALLS,
    CaseError,
    paper_heat_loss_parameter,
)
from cases.placement import Placement, place_layers
from cases.replay import (
    ASSIGNMENTS,
    FED_WINDOW_REVOLUTIONS,
    MAX_WINDOW_REALISATIONS,
    MERGED_RUN_SECONDS,
    MIN_REVOLUTIONS,
    WINDOW_REALISATIONS,
    WINDOW_REVOLUTIONS,
    case_clock,
    check_merged_updates,
    run_replayed,
)
from cases.stages import REFERENCE_STEPS_PER_SECOND, ReplaySettings, RunOptions, coupled_stage, prepare_case
from geometry.rig import ROTATIONS, RigParameters
from postprocess.case import PARAMS, Bed, CaseSpec, Conditions, Feed, is_case, read_case, run_name
from postprocess.discharge import DISCHARGE_LOG, FEED_STREAM, DischargeLogError, read_discharge_log
from postprocess.errors import HearthError, did_you_mean, report
from postprocess.probes import RUN_PROBES, probes_toml, read_probes

#: Fastest arm accepted [rpm], a range check at 7.5 times the paper's 8 rpm:
#: the contact parameters (Table A1) were not chosen for faster blades.
MAX_RPM = 60.0
#: Largest charge rate [particles/s]: one per 100 time steps at most.
MAX_FEED_RATE = 500.0
#: Most MPI ranks accepted for one case: the bed holds 606 particles, and
#: LIGGGHTS' sub-domains must stay wider than the neighbour cut-off.
MAX_RANKS = 64


def case_name(args: argparse.Namespace) -> str:
    """The run folder's name: the angle, the mode and every option that differs
    from the paper's case."""
    labels = [args.mode]
    if args.conductance != "total":
        labels.append(args.conductance)
    if args.pp == "off":
        labels.append("nopp")
    if args.lambda_factor != 1.0:
        labels.append(f"lambda{args.lambda_factor:g}")
    if args.inclination != "inward":
        labels.append(args.inclination)
    if args.rotation != "clockwise":
        labels.append("ccw")
    if args.rpm != p.ROTATION_RPM:
        labels.append(f"rpm{args.rpm:g}")
    if args.heat_capacity_factor != 1.0:
        labels.append(f"cp{args.heat_capacity_factor:g}")
    if args.rolling_torsion == "on":
        labels.append("torsion")
    if args.rolling_model not in (None, ROLLING_MODELS[0]):
        labels.append(args.rolling_model)
    if args.mechanics not in (None, MECHANICS_DEFAULT):
        labels.append(args.mechanics)
    for text in args.contact or []:
        labels.append(text.replace(".", "_").replace("=", ""))
    if args.walls != WALLS[0]:
        labels.append(f"{args.walls}walls")
    if args.replay:
        labels.append("replay")
    return run_name(args.angle, *labels)


def check_options(args: argparse.Namespace) -> None:
    """Ranges of the numeric options, checked before anything is written (the
    deck would refuse most of them only after the geometry and the bed)."""
    if not 0 <= args.angle <= 90:
        raise CaseError(f"--angle must be a blade angle in [0, 90] deg, got {args.angle}")
    if args.every is not None and not 1 <= args.every <= 1_000_000:
        raise CaseError(f"--every must be an integer in [1, 1000000] time steps, got {args.every}")
    if not 1 <= args.shells <= 1000:
        raise CaseError(f"--shells must be an integer in [1, 1000], got {args.shells}")
    casedir.check_cell_count("--cells", args.cells, radial_allowed=True)
    if not 0 <= args.near_contact <= 1:
        raise CaseError(f"--near-contact must be a cutoff gap over the smaller radius in [0, 1] "
                        f"(0: off), got {args.near_contact}")
    if args.cell_shells is not None and not 1 <= args.cell_shells <= args.shells:
        raise CaseError(f"--cell-shells must be an integer in [1, --shells = {args.shells}], "
                        f"got {args.cell_shells}")
    if not 0.002 <= args.particle_diameter <= 0.1:
        raise CaseError(f"--particle-diameter must be in [0.002, 0.1] m, got {args.particle_diameter}")
    if not 1 <= args.particles <= 10_000_000:
        raise CaseError(f"--particles must be an integer in [1, 10000000] per layer, "
                        f"got {args.particles}")
    if not 1 <= args.layers <= 10:
        raise CaseError(f"--layers must be an integer in [1, 10] layers of --particles, "
                        f"got {args.layers}")
    if args.thermo_steps < 1:
        raise CaseError(f"--thermo-steps must be an integer >= 1 time step, got {args.thermo_steps}")
    if not args.settle_time >= 0:
        raise CaseError(f"--settle-time must be >= 0 s, got {args.settle_time}")
    if not args.lambda_factor > 0:
        raise CaseError(f"--lambda-factor must be > 0 (scales the particle conductivity), "
                        f"got {args.lambda_factor}")
    if args.alpha_A is not None and args.alpha_A_eq13:
        raise CaseError("--alpha-A and --alpha-A-eq13: give one (alpha*A itself or eq. 13's inputs)")
    if args.alpha_A is not None and not args.alpha_A >= 0:
        raise CaseError(f"--alpha-A must be >= 0 W/K, got {args.alpha_A}")
    for name in ("dump_seconds", "vtk_seconds", "restart_seconds"):
        value = getattr(args, name)
        if not value >= p.TIME_STEP:
            raise CaseError(f"--{name.replace('_', '-')} must be at least one time step "
                            f"({p.TIME_STEP:g} s), got {value} s")


def case_from_args(args: argparse.Namespace) -> tuple[CaseSpec, RunOptions, Placement | None]:
    """The record, the run options and the bed's placement (None on --resume)
    of the command line, every value checked before anything is written."""
    out = Path(args.out or REPO / "results" / case_name(args)).resolve()
    if args.mode not in MODES:
        raise CaseError(f"--mode must be one of {', '.join(MODES)}, got '{args.mode}'")
    if args.minutes <= 0:
        raise CaseError(f"--minutes must be > 0 (simulated minutes), got {args.minutes}")
    check_options(args)
    check_temperatures(args)
    if not 1 <= args.mpi <= MAX_RANKS:
        raise CaseError(f"--mpi must be an integer number of MPI ranks in [1, {MAX_RANKS}], "
                        f"got {args.mpi}")
    if not 0 < args.rpm <= MAX_RPM:
        raise CaseError(f"--rpm must be in (0, {MAX_RPM:g}] revolutions per minute, got {args.rpm}")
    if not args.heat_capacity_factor > 0:
        raise CaseError(f"--heat-capacity-factor must be > 0, got {args.heat_capacity_factor}")
    replay = None
    if args.window_revolutions is None:      # a resumed case is fed as its record says
        fed = (read_case(out).feed is not None) if args.resume and is_case(out) \
            else args.feed_rate > 0
        args.window_revolutions = FED_WINDOW_REVOLUTIONS if fed else WINDOW_REVOLUTIONS
    if args.replay:
        if args.window_revolutions < 1:
            raise CaseError(f"--window-revolutions must be >= 1, got {args.window_revolutions}")
        if args.branch_revolutions is not None and not 0 <= args.branch_revolutions <= 100:
            raise CaseError(f"--branch-revolutions must be an integer in [0, 100] (revolutions "
                            f"a branched bed runs before its window), got {args.branch_revolutions}")
        if args.min_revolutions < 1:
            raise CaseError(f"--min-revolutions must be >= 1, got {args.min_revolutions}")
        if not 1 <= args.window_realisations <= MAX_WINDOW_REALISATIONS:
            raise CaseError(f"--window-realisations must be an integer in "
                            f"[1, {MAX_WINDOW_REALISATIONS}] (beds whose windows are cycled), "
                            f"got {args.window_realisations}")
        if args.max_revolutions < args.min_revolutions:
            raise CaseError(f"--max-revolutions must be >= --min-revolutions "
                            f"({args.min_revolutions}), got {args.max_revolutions}")
        for name, value in (("--steady-tolerance", args.steady_tolerance),
                            ("--pair-tolerance", args.pair_tolerance)):
            if not 0 < value < 1:
                raise CaseError(f"{name} must be in (0, 1) (relative change), got {value}")
        if args.merge_updates is not None:
            check_merged_updates(args.merge_updates)
        replay = ReplaySettings(args.replay_assignment, args.window_revolutions,
                                args.window_realisations, args.min_revolutions,
                                args.max_revolutions, args.steady_tolerance, args.pair_tolerance,
                                args.branch_revolutions, args.merge_updates)
    options = RunOptions(out=out, ranks=args.mpi, include=args.include,
                         thermo_steps=args.thermo_steps, resume=args.resume, quiet=args.quiet,
                         replay=replay)
    alpha_A = 0.0
    if args.mode == "loss":
        alpha_A = (args.alpha_A if args.alpha_A is not None
                   else eq13_heat_loss(args.alpha_A_eq13) if args.alpha_A_eq13
                   else paper_heat_loss_parameter(args.angle))
    overrides = {}
    for item in args.rig or []:
        name, _, value = item.partition("=")
        settable = [n for n in RigParameters.field_names()
                    if n not in ("blade_angle", "inclination", "rotation")]
        if name not in settable or not value:
            raise CaseError(f"--rig expects NAME=VALUE with NAME one of {', '.join(settable)}; "
                            f"got '{item}'")
        try:
            overrides[name] = int(value) if name in ("blade_count", "arm_count") else float(value)
        except ValueError:
            raise CaseError(f"--rig {name}: expected a number [m], got '{value}'") from None
    if not (0.0 <= args.feed_rate <= MAX_FEED_RATE):
        raise CaseError(f"--feed-rate must be in [0, {MAX_FEED_RATE:g}] particles per second "
                        f"(0: batch), got {args.feed_rate:g}")
    if args.feed_temperature != p.PARTICLE_INITIAL_TEMPERATURE and args.feed_rate == 0:
        raise CaseError(f"--feed-temperature {args.feed_temperature:g} K: a batch floor charges "
                        f"nothing; give --feed-rate too (particles per second)")
    if args.feed_stream is not None:
        if args.feed_rate == 0:
            raise CaseError(f"--feed-stream {args.feed_stream}: a batch floor charges nothing; "
                            f"give --feed-rate too (particles per second)")
        if args.feed_temperature != p.PARTICLE_INITIAL_TEMPERATURE:
            raise CaseError(f"--feed-stream {args.feed_stream} and --feed-temperature "
                            f"{args.feed_temperature:g} K: the stream sets every charged "
                            f"particle's state; give one of the two")
    if args.feed_rate > 0:
        overrides.setdefault("discharge_gap", p.DISCHARGE_GAP)
        if not 0 < args.feed_temperature < 2000:
            raise CaseError(f"--feed-temperature must be in (0, 2000) K, got "
                            f"{args.feed_temperature:g}")
    elif overrides.get("discharge_gap", 0) > 0:
        raise CaseError("--rig discharge_gap > 0 opens the floor: give --feed-rate too")
    rig = RigParameters(blade_angle=args.angle, inclination=args.inclination,
                        rotation=args.rotation, **overrides).validate()
    if rig.fed and rig.discharge_gap <= args.particle_diameter:
        raise CaseError(f"--rig discharge_gap must be wider than a particle "
                        f"({args.particle_diameter} m), got {rig.discharge_gap} m")
    if args.resume:
        # the record as it was prepared; a resumed run may be extended, switch
        # the rolling torsion and include a perturbation of the restart state
        spec = read_case(out) if is_case(out) else None
        if spec is None:
            raise CaseError(f"--resume: {out} holds no case record ({PARAMS})")
        spec = spec.replace(minutes=args.minutes)
        if args.every not in (None, spec.every):
            raise CaseError(f"--every {args.every}: {out} runs with every {spec.every} steps "
                            f"(its record, {out / PARAMS}); a resumed run keeps its "
                            f"sub-cycling: run the change from t = 0")
        given = [f"--{o.replace('_', '-')}" for o in TEMPERATURE_OPTIONS
                 if getattr(args, o) is not None]
        if given:
            raise CaseError(f"{' '.join(given)}: a resumed run keeps the temperatures of its "
                            f"record ({out / PARAMS}); run the change from t = 0")
        if args.contact is not None or args.mechanics is not None:
            mechanics = args.mechanics or spec.mechanics
            spec = spec.replace(mechanics=mechanics, contact_overrides=mechanics_overrides(
                mechanics, args.contact or []) or None)
            if p.time_step_for(spec.contact_overrides or ()) != spec.time_step_s:
                raise CaseError(f"--contact {' '.join(spec.contact_overrides)}: a collision time below "
                                f"Table A1's shortens the time step to "
                                f"{p.time_step_for(spec.contact_overrides):g} s; a resumed run "
                                f"keeps its {spec.time_step_s:g} s: run it from t = 0")
        if args.rolling_torsion is not None:
            spec = spec.replace(rolling_torsion=args.rolling_torsion)
        if args.rolling_model not in (None, spec.rolling_model):
            raise CaseError(f"--rolling-model {args.rolling_model}: {out} runs with "
                            f"{spec.rolling_model}; a restart's contact histories belong to its "
                            f"model: run it from t = 0")
        if args.blade_ends not in (None, spec.blade_ends):
            raise CaseError(f"--blade-ends {args.blade_ends} (the option or a case file's [walls] "
                            f"blade_ends): {out} runs with {spec.blade_ends} blade ends (its "
                            f"record, {out / PARAMS}); a run keeps its thermal model: run the "
                            f"change from t = 0")
        if args.include:
            spec = spec.replace(include_on_resume=str(Path(args.include).resolve()))
        return spec, options, None
    contacts = mechanics_overrides(args.mechanics or MECHANICS_DEFAULT, args.contact or [])
    types = particle_types(args)
    diameter = args.particle_diameter if types is None else types[0].diameter_m
    placement = place_layers(rig, args.particles, args.layers,
                             (args.particle_diameter if types is None
                              else mixture.largest_diameter(types)) / 2, args.seed)
    spec = CaseSpec(
        case=out.name, angle_deg=args.angle, mode=args.mode, minutes=args.minutes,
        alpha_A_W_per_K=alpha_A, settle_time_s=args.settle_time,
        every=p.thermal_every(args.cells) if args.every is None else args.every,
        shells=args.shells, cells=args.cells, cell_shells=args.cell_shells,
        loss_share=args.loss_share, near_contact=args.near_contact, conductance=args.conductance,
        particle_particle=args.pp, lambda_factor=args.lambda_factor,
        heat_capacity_factor=args.heat_capacity_factor,
        seed=args.seed, mpi_ranks=args.mpi, include=args.include,
        dump_seconds=args.dump_seconds, vtk_seconds=args.vtk_seconds,
        restart_seconds=args.restart_seconds, walls=args.walls,
        feed=(Feed(rate_per_s=args.feed_rate,
                   temperature_K=None if args.feed_stream else args.feed_temperature,
                   discharge_z_m=-p.DISCHARGE_DEPTH_DIAMETERS * args.particle_diameter,
                   stream=str(Path(args.feed_stream).resolve()) if args.feed_stream else None)
              if args.feed_rate > 0 else None),
        bed=Bed(particles=len(placement.positions), layers=args.layers,
                particle_diameter_m=diameter, lattice_sites=placement.sites,
                second_layer=placement.upper_layer, types=types),
        geometry=rig.to_dict(),
        conditions=Conditions(time_step_s=p.time_step_for(contacts),
                              rotation_period_s=60.0 / args.rpm,
                              rotation_rpm=args.rpm, **temperatures(args),
                              lambda_gas_W_per_mK=p.AIR_THERMAL_CONDUCTIVITY),
        rolling_torsion=args.rolling_torsion or "off",
        rolling_model=args.rolling_model or ROLLING_MODELS[0],
        blade_ends=args.blade_ends or p.BLADE_ENDS,
        mechanics=args.mechanics or MECHANICS_DEFAULT, contact_overrides=contacts or None,
        wall_materials=wall_materials(args.wall_material))
    if args.feed_stream is not None:
        check_feed_stream(Path(args.feed_stream), args.feed_rate, spec.time_step_s, args.minutes)
    return spec, options, placement


#: The conditions' temperature options and the record field each sets
#: (defaults: cases/parameters.py CONDITION_TEMPERATURES, conventions 4).
TEMPERATURE_OPTIONS = {
    "floor_temperature": "T_floor_K", "wall_zone_temperatures": "T_wall_zones_K",
    "blades_temperature": "T_blades_shaft_K", "initial_temperature": "T_initial_K",
    "ambient_temperature": "T_ambient_K",
}
MAX_TEMPERATURE = 2000.0   # K: the options' upper bound (the models know no melting)


def temperatures(args: argparse.Namespace) -> dict:
    """The conditions' temperatures [K] from the options (defaults where not given)."""
    out = {}
    for option, field in TEMPERATURE_OPTIONS.items():
        value = getattr(args, option)
        value = p.CONDITION_TEMPERATURES[field] if value is None else value
        out[field] = list(value) if isinstance(value, list) else value   # not the module's list
    return out


def check_temperatures(args: argparse.Namespace) -> None:
    for option in TEMPERATURE_OPTIONS:
        value = getattr(args, option)
        for v in (value if isinstance(value, list) else [value]):
            if v is not None and not 0 < v < MAX_TEMPERATURE:
                raise CaseError(f"--{option.replace('_', '-')} must be in (0, "
                                f"{MAX_TEMPERATURE:g}) K, got {v:g}")


#: The wall parts whose material a case may change (cases/parameters.py ATOM_TYPES).
WALL_PARTS = tuple(part for part in p.ATOM_TYPES if part != "particle")


def wall_materials(texts: list[str] | None) -> dict | None:
    """--wall-material PART=MATERIAL as {part: material}, checked (None: Table 1's)."""
    from cases.materials import LIBRARY
    out = {}
    for text in texts or []:
        part, sep, name = text.partition("=")
        if not sep or part not in WALL_PARTS:
            raise CaseError(f"--wall-material takes PART=MATERIAL with PART one of "
                            f"{', '.join(WALL_PARTS)}, got '{text}'")
        if name not in LIBRARY:
            raise CaseError(f"--wall-material {text}: no material '{name}' in the library"
                            f"{did_you_mean(name, LIBRARY, list_known=True)}")
        out[part] = name
    return out or None


def eq13_heat_loss(values: list[float]) -> float:
    """alpha*A [W/K] by eq. 13 (postprocess/heat_loss.py, its coefficient k)
    from --alpha-A-eq13 ALPHA_A_0 RFSA T_I T_0, each checked."""
    from postprocess.heat_loss import heat_loss_parameter
    alpha_0, rfsa, T_i, T_0 = values
    for name, value, lo, hi, unit in (("ALPHA_A_0", alpha_0, 0, 1e4, "W/K"),
                                      ("RFSA", rfsa, 0, 100, "%"),
                                      ("T_I", T_i, 0, MAX_TEMPERATURE, "K"),
                                      ("T_0", T_0, 0, MAX_TEMPERATURE, "K")):
        if not lo <= value <= hi or (name != "RFSA" and value == 0):
            raise CaseError(f"--alpha-A-eq13 {name} must be in ({lo:g}, {hi:g}] {unit}, "
                            f"got {value:g}")
    alpha = float(heat_loss_parameter(rfsa, T_i, T_0, alpha_0))
    if not alpha >= 0:
        raise CaseError(f"--alpha-A-eq13 {' '.join(f'{v:g}' for v in values)}: eq. 13 gives "
                        f"alpha*A = {alpha:.4g} W/K < 0; give --alpha-A")
    return alpha


def particle_types(args: argparse.Namespace) -> list | None:
    """The bed's particle types of --particle-type (None: one type, POM of
    --particle-diameter), checked against the options they exclude."""
    if not args.particle_type:
        return None
    if args.particle_diameter != p.PARTICLE_DIAMETER:
        raise CaseError(f"--particle-diameter {args.particle_diameter:g} with --particle-type: "
                        f"give each type's diameter in --particle-type MATERIAL:DIAMETER:SHARE")
    if args.replay:
        raise CaseError("--particle-type: the replay plays the recorded histories of one particle "
                        "type; run a mixture or another material fully coupled (without --replay; "
                        "a case file: [replay] enabled = false)")
    if args.feed_rate > 0:
        raise CaseError("--particle-type with --feed-rate: the feed charges the paper's POM spheres "
                        "only; run a mixture as a batch floor")
    return mixture.particle_types(args.particle_type, args.particles * args.layers)


#: The mechanics without --mechanics: Table A1 as stated.
MECHANICS_DEFAULT = "paper"


def mechanics_overrides(mechanics: str, texts: list[str]) -> list[str]:
    """The changes of Table A1 of the variant ``mechanics`` (cases/parameters.py
    MECHANICS) followed by the --contact GROUP.FIELD=VALUE options (a later
    change of the same value wins), each checked (parse_contact_override)."""
    if mechanics not in p.MECHANICS:
        raise CaseError(f"--mechanics must be one of {', '.join(p.MECHANICS)}, got '{mechanics}'")
    changes = [*p.MECHANICS[mechanics], *texts]
    for text in changes:
        p.parse_contact_override(text)
    return changes


def check_feed_stream(path: Path, rate_per_s: float, time_step_s: float, minutes: float) -> None:
    """Another floor's discharge log as this floor's charge, checked before
    anything is written: readable, with the particles' states (a log of
    this build), one row for every particle the run charges (fix
    heat/shells stops a stream that runs out; better said here)."""
    try:
        log = read_discharge_log(path)
    except DischargeLogError as exc:
        raise CaseError(f"--feed-stream: {exc}") from None
    if log.state_K.shape[1] == 0:
        raise CaseError(f"--feed-stream {path}: a log without the particles' states (written "
                        f"by an older build); run the upstream floor again")
    charged = casedir.feed_charge_bound(rate_per_s, time_step_s, minutes)
    if len(log) < charged:
        raise CaseError(f"--feed-stream {path}: {len(log)} particles discharged, the run charges "
                        f"up to {charged} ({rate_per_s:g} per second for {minutes:g} min): run "
                        f"the upstream floor longer or this one shorter")


def prepare(args: argparse.Namespace) -> tuple[Path, CaseSpec, RunOptions]:
    """The case directory of the command line: (out, record, run options)."""
    spec, options, placement = case_from_args(args)
    if spec.feed and options.replay:     # what the fed replay does not do, before anything is written
        from cases.fed_replay import check_fed_replay
        check_fed_replay(spec, options)
    probes = None
    if args.probes:              # checked against the floor before anything is written
        probes = read_probes(args.probes, spec.geometry["floor_diameter"] / 2)
    out, spec = prepare_case(spec, options, placement)
    if probes:
        (out / RUN_PROBES).write_text(probes_toml(probes))
    if spec.feed and spec.feed.stream and not (out / FEED_STREAM).exists():
        shutil.copyfile(spec.feed.stream, out / FEED_STREAM)    # the case keeps its charge
    return out, spec, options


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m cases.run", description=__doc__.splitlines()[0])
    ap.add_argument("--angle", type=float, required=True, help="blade angle beta [deg], 0..90")
    ap.add_argument("--inclination", default="inward", choices=["inward", "outward"],
                    help="blade inclination sense (assumed; see geometry/README.md)")
    ap.add_argument("--rotation", default="clockwise", choices=list(ROTATIONS),
                    help="the arm's sense seen from above (the paper's rig: clockwise); a "
                         "counterclockwise arm is the clockwise rig's mirror image")
    ap.add_argument("--case", metavar="FILE.toml",
                    help="a case file (cases/casefile.py; cases/paper.toml is the paper's floor): "
                         "its values first, the other options override them")
    ap.add_argument("--rig", action="append", metavar="NAME=VALUE",
                    help="override a geometry parameter (python -m geometry --help), e.g. "
                         "--rig blade_height=0.1; repeatable")
    ap.add_argument("--mode", default="loss", help="adiabatic (no loss term) or loss (Table 2 alpha*A)")
    ap.add_argument("--minutes", type=float, default=100.0, help="simulated heating time [min]")
    ap.add_argument("--out", help="results directory (default results/<case>)")
    ap.add_argument("--mpi", type=int, default=1,
                    help=f"MPI ranks for this case, 1..{MAX_RANKS}")
    ap.add_argument("--alpha-A", type=float, help="override bed-wide alpha*A [W/K] in loss mode")
    ap.add_argument("--alpha-A-eq13", type=float, nargs=4,
                    metavar=("ALPHA_A_0", "RFSA", "T_I", "T_0"),
                    help="loss mode: alpha*A by the paper's eq. 13 (postprocess/heat_loss.py, "
                         "k = 0.1 W/(K %%)) from the rig's reference alpha*A_0 [W/K], its RFSA "
                         "[%%] at this angle, the quasi-adiabatic temperature T_i and the "
                         "reference's T_0 [K]; default: Table 2 for the paper's angles")
    ap.add_argument("--every", type=int,
                    help=f"thermal sub-cycling interval [steps] (default {p.THERMAL_EVERY}, "
                         f"with --cells {p.THERMAL_EVERY_CELLS})")
    ap.add_argument("--shells", type=int, default=p.SHELLS, help="radial shells per particle")
    ap.add_argument("--cells", type=int, default=0,
                    help="orientation-resolved particles: cells per shell in the body frame "
                         "(0: the radial model; liggghts_plugin/README.md)")
    ap.add_argument("--layers", type=int, default=1,
                    help="the bed in this many layers of --particles each "
                         "(multilayer batch beds)")
    ap.add_argument("--particles", type=int, default=p.PARTICLE_COUNT,
                    help=f"particles per layer (paper: {p.PARTICLE_COUNT})")
    ap.add_argument("--particle-diameter", type=float, default=p.PARTICLE_DIAMETER,
                    help=f"[m] (paper: {p.PARTICLE_DIAMETER:g}); the stiffnesses follow the mass "
                         f"(the same collision time, so the same time step)")
    ap.add_argument("--wall-material", action="append", metavar="PART=MATERIAL",
                    help="a wall part's material from python -m cases.materials --library "
                         f"(parts: {', '.join(WALL_PARTS)}; default Table 1's: aluminium floor, "
                         "steel walls, blades and shaft), e.g. floor=alumina; repeat per part")
    ap.add_argument("--probes", metavar="FILE",
                    help="the probes of the case ([[probes]] of a TOML file, "
                         "postprocess/probes.py; a case file's own): checked against the floor "
                         "before anything is written, kept as RUN/probes.toml for "
                         "python -m postprocess compare")
    ap.add_argument("--particle-type", action="append", metavar="MATERIAL:DIAMETER:SHARE",
                    help="a particle type of the bed (repeat for a mixture; cases/mixture.py): a "
                         "material of python -m cases.materials --library, its diameter [m] and "
                         "its share of the particles (the shares sum to 1), e.g. "
                         "POM:0.02:0.7 --particle-type alumina:0.014:0.3; default: POM of "
                         "--particle-diameter; coupled only (no --replay)")
    ap.add_argument("--feed-rate", type=float, default=0.0,
                    help="continuous operation: particles charged per second "
                         f"(0: the batch floor); the floor gets an opening of --rig "
                         f"discharge_gap (default {p.DISCHARGE_GAP} m)")
    ap.add_argument("--floor-temperature", type=float, metavar="K",
                    help=f"the floor's temperature (default {p.FLOOR_TEMPERATURE}, conventions 4)")
    ap.add_argument("--wall-zone-temperatures", type=float, nargs=len(p.WALL_ZONE_TEMPERATURES),
                    metavar="K", help="the outer wall's zones, bottom up (default "
                    f"{' '.join(f'{t:g}' for t in p.WALL_ZONE_TEMPERATURES)})")
    ap.add_argument("--blades-temperature", type=float, metavar="K",
                    help=f"blades and shaft (default {p.BLADE_SHAFT_TEMPERATURE})")
    ap.add_argument("--initial-temperature", type=float, metavar="K",
                    help=f"every particle at t = 0 (default {p.PARTICLE_INITIAL_TEMPERATURE})")
    ap.add_argument("--ambient-temperature", type=float, metavar="K",
                    help=f"T_P0 of the loss term, eq. 12 (default {p.AMBIENT_TEMPERATURE})")
    ap.add_argument("--feed-temperature", type=float, default=p.PARTICLE_INITIAL_TEMPERATURE,
                    help=f"[K] of the charged particles (default {p.PARTICLE_INITIAL_TEMPERATURE})")
    ap.add_argument("--feed-stream", metavar="LOG",
                    help="charge the particles another floor discharged: each charged particle "
                         "takes the whole thermal state of the next row of that floor's "
                         f"discharge log (RUN/{DISCHARGE_LOG}), in its order (fix heat/shells "
                         f"feed_stream; copied to RUN/{FEED_STREAM}); with --feed-rate, "
                         "not with --feed-temperature")
    ap.add_argument("--loss-share", default="all", choices=casedir.LOSS_SHARES,
                    help="the bed-wide alpha*A over every particle (the paper's one layer) or "
                         "over those no other particle covers (fix heat/shells heat_loss_share)")
    ap.add_argument("--near-contact", type=float, default=0.0, metavar="F",
                    help="gas conduction across gaps below F times the smaller radius "
                         "(fix heat/shells near_contact; 0, the default: only touching "
                         "contacts, the paper's model)")
    ap.add_argument("--cell-shells", type=int,
                    help="--cells: how many outer shells have cells (default: all)")
    ap.add_argument("--conductance", default="total", choices=["total", "solid", "gas"])
    ap.add_argument("--pp", default="on", choices=["on", "off"], help="particle-particle conduction")
    ap.add_argument("--lambda-factor", type=float, default=1.0,
                    help="scale the particle conductivity (paper: 1000)")
    ap.add_argument("--rpm", type=float, default=p.ROTATION_RPM,
                    help=f"arm speed [rpm], clockwise from above (paper: {p.ROTATION_RPM:g})")
    ap.add_argument("--heat-capacity-factor", type=float, default=1.0,
                    help="scale the particle heat capacity (numerical device for the replay "
                         "validation: heating completes within a short run)")
    ap.add_argument("--replay", action="store_true",
                    help="steady-state replay: coupled until the contact statistics settle, "
                         "record a window, replay it for the rest (cases/replay.py)")
    ap.add_argument("--replay-assignment", default=ASSIGNMENTS[0], choices=ASSIGNMENTS,
                    help="--replay: which recorded history each particle follows per cycle "
                         "(cases/replay.py; spread = stitched along the nearest recorded "
                         "trajectory, drawn anew each cycle)")
    ap.add_argument("--window-revolutions", type=int,
                    help=f"--replay: revolutions of the recorded window (default "
                         f"{WINDOW_REVOLUTIONS}, a fed floor's {FED_WINDOW_REVOLUTIONS})")
    ap.add_argument("--window-realisations", type=int, default=WINDOW_REALISATIONS,
                    help=f"--replay: beds (placement seeds SEED, SEED+1, ...) whose recorded "
                         f"windows the replay cycles in turn (default {WINDOW_REALISATIONS}; "
                         f"cases/replay.py)")
    ap.add_argument("--branch-revolutions", type=int, metavar="D",
                    help="--replay: the other beds branch from the first bed's state at its "
                         "window start (velocities kicked by 1e-9 m/s), run D revolutions, then "
                         "record their windows; default: each bed from its own placement")
    ap.add_argument("--merge-updates", type=int, metavar="K",
                    help=f"--replay: recorded thermal updates the replay plays as one step, each "
                         f"contact's conductance averaged over them (default: those of "
                         f"{MERGED_RUN_SECONDS:g} s times --heat-capacity-factor, 20 at the "
                         f"defaults; 1: update by update; the cell model plays every update)")
    ap.add_argument("--min-revolutions", type=int, default=MIN_REVOLUTIONS,
                    help=f"--replay: coupled revolutions before the steady-state test "
                         f"(default {MIN_REVOLUTIONS})")
    ap.add_argument("--max-revolutions", type=int, default=12,
                    help="--replay: record the window after this many revolutions even if "
                         "the test still fails (a warning in replay.log and summary.json)")
    ap.add_argument("--steady-tolerance", type=float, default=0.05,
                    help="--replay: largest relative change of the revolution-mean wall and "
                         "pair conductance that counts as steady")
    ap.add_argument("--pair-tolerance", type=float, default=0.15,
                    help="--replay: the same for the pair conductance (looser: particle-particle "
                         "conduction carries < 0.01 %% of the heat for POM, paper 4.2, and its "
                         "revolution means scatter more)")
    ap.add_argument("--contact", action="append", metavar="GROUP.FIELD=VALUE",
                    help="change one input of Table A1's contacts, e.g. "
                         "sphere_sphere.sliding_friction=0.5 (groups: "
                         f"{', '.join(p.CONTACT_GROUPS)}; fields: "
                         f"{', '.join(p.CONTACT_FIELD_RANGES)}); repeat for more; with "
                         "--resume from the restart on (not a shorter collision time)")
    ap.add_argument("--mechanics", choices=list(p.MECHANICS),
                    help="a named variant of the mechanics (cases/parameters.py MECHANICS): "
                         "paper (the default, Table A1 as stated) or calibrated (issue #30: "
                         "sphere-sphere sliding friction "
                         f"{p.CALIBRATED_SPHERE_SPHERE_SLIDING_FRICTION:g} instead of "
                         f"{p.SPHERE_SPHERE.sliding_friction:g}, fitted "
                         "on Table A2's RFSA); --contact changes apply on top; with --resume "
                         "from the restart on")
    ap.add_argument("--rolling-model", choices=ROLLING_MODELS,
                    help="LIGGGHTS' rolling friction model between spheres: cdt (the default, "
                         "eq. A8) or epsd2 (elastic-plastic spring-dashpot, the same "
                         "coefficient; the walls keep cdt); set at t = 0 (a restart's contact "
                         "histories belong to its model)")
    ap.add_argument("--blade-ends", choices=["curved", "flat"],
                    help=f"eq. 7 at the blades' rounded ends (half-cylinders of radius B/2): "
                         f"curved, r_eff = 2 r R/(r + R), or flat like the rest of the blades "
                         f"(default {p.BLADE_ENDS}; the committed references are flat)")
    ap.add_argument("--rolling-torsion", choices=["on", "off"],
                    help="rolling friction also about the contact normal (eq. A8 as printed); "
                         "default off (LIGGGHTS' cdt); on --resume: switch it from the restart on")
    ap.add_argument("--walls", default=WALLS[0], choices=WALLS,
                    help="fast: floor, outer wall and lid as LIGGGHTS' analytic walls, the "
                         "shaft turning by its surface velocity (default); mesh: every part "
                         "a mesh, about three times slower (cases/README.md)")
    ap.add_argument("--settle-time", type=float, default=0.5, help="settling with the arm at rest [s]")
    ap.add_argument("--seed", type=int, default=1, help="seed of the bed placement")
    ap.add_argument("--dump-seconds", type=float, default=60.0, help="particle dump interval [s]")
    ap.add_argument("--vtk-seconds", type=float, default=60.0, help="VTK output interval [s]")
    ap.add_argument("--restart-seconds", type=float, default=60.0, help="restart file interval [s]")
    ap.add_argument("--thermo-steps", type=int, default=DEFAULT_THERMO_STEPS,
                    help="progress/ledger interval [steps]")
    ap.add_argument("--include", help="LIGGGHTS file included after fix heat (extra thermal "
                                      "variants, diagnostics), e.g. cases/subcycling.in")
    ap.add_argument("--resume", action="store_true", help="continue from the latest restart file")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    return ap


def expand_case_file(argv: list[str]) -> list[str]:
    """``--case FILE`` replaced by the options the case file stands for
    (cases/casefile.py), put first so that the other options override it."""
    from cases.casefile import case_arguments
    argv = list(argv)
    for k, word in enumerate(argv):
        if word == "--case" or word.startswith("--case="):
            if word == "--case":
                if k + 1 >= len(argv):
                    raise CaseError("--case needs a case file (TOML), e.g. cases/paper.toml")
                path, rest = argv[k + 1], argv[:k] + argv[k + 2:]
            else:
                path, rest = word.split("=", 1)[1], argv[:k] + argv[k + 1:]
            return case_arguments(path) + expand_case_file(rest)
    return argv


def main(argv: list[str] | None = None) -> int:
    try:
        argv = expand_case_file(sys.argv[1:] if argv is None else argv)
    except HearthError as exc:
        return report("python -m cases.run", exc)
    args = parser().parse_args(argv)
    try:
        out, spec, options = prepare(args)
        if not args.quiet:
            print(f"[{out.name}] {start_estimate(spec, options)}; results in {out}", flush=True)
        if options.replay and spec.feed:
            from cases.fed_replay import run_fed_replayed
            return run_fed_replayed(out, spec, options)
        if options.replay:
            return run_replayed(out, spec, options)
        return coupled_stage(out, spec, options)
    except (HearthError, OSError) as exc:
        return report("python -m cases.run", exc)


def start_estimate(spec: CaseSpec, options: RunOptions) -> str:
    """What the run will simulate and about how long it takes here."""
    rate = REFERENCE_STEPS_PER_SECOND.get(options.ranks, REFERENCE_STEPS_PER_SECOND[2])
    if options.replay is None:
        steps = spec.total_steps
        return (f"{steps:.3g} coupled steps; about {steps / rate / 3600:.2g} h at the reference "
                f"machine's {rate:.0f} steps/s ({options.ranks} rank(s))")
    r = options.replay
    clock = case_clock(options.out, spec, options)
    return (f"{spec.minutes:g} min replayed: about {clock.coupled_left:.3g} coupled steps "
            f"({r.window_realisations} bed(s) of at least {r.min_revolutions} + "
            f"{r.window_revolutions} revolutions), then the replay of {clock.replay_left:.3g} "
            f"steps; about {clock.left_seconds() / 60:.2g} min at the reference machine's rates "
            f"({rate:.0f} coupled steps/s on {options.ranks} rank(s))")

if __name__ == "__main__":
    raise SystemExit(main())
