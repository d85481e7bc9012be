"""Run one case of the hearth study: geometry, bed, LIGGGHTS, summary.

    python -m cases.run --angle 45 --mode loss --minutes 100 [--mpi 2] ...

Results go to ``results/<case>/`` (outside the source tree): the LIGGGHTS log,
particle dumps, a VTK series, the energy ledger, restart files, ``params.json``
with every input and, only once the run has finished, ``summary.json``.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from cases import parameters as p
from cases.placement import create_atoms_include, place_bed
from cases.replay import ASSIGNMENTS
from geometry.build import build_rig
from geometry.rig import GeometryError, RigParameters
from postprocess.heat_loss import TABLE_2, read_table

REPO = Path(__file__).resolve().parents[1]
CASES = REPO / "cases"
DECK = CASES / "hearth" / "in.hearth"
LAUNCHER = REPO / "build" / "liggghts-hearth"
MODES = ("adiabatic", "loss")
SUMMARY = "summary.json"
#: Steps per second measured by `make bench` on the 2-core reference machine
#: (cases/VALIDATION.md): one rank, two ranks.  Only for the start-up estimate.
REFERENCE_STEPS_PER_SECOND = {1: 2240.0, 2: 3130.0}
#: Fastest arm accepted [rpm], a range check at 7.5 times the paper's 8 rpm:
#: the contact parameters (Table A1) were not chosen for faster blades.
MAX_RPM = 60.0
#: Ledger and progress interval [steps] (--thermo-steps).
DEFAULT_THERMO_STEPS = 10000


class CaseError(ValueError):
    """A case cannot be set up or run (names the option and what is wrong)."""


def paper_heat_loss_parameter(angle: float) -> float:
    """alpha*A of Table 2 for a tabulated angle [W/K]."""
    table = read_table(TABLE_2, ["angle_deg", "alpha_A_W_per_K"])
    match = np.flatnonzero(np.abs(table["angle_deg"] - angle) < 1e-9)
    if len(match):
        return float(table["alpha_A_W_per_K"][match[0]])
    angles = ", ".join(f"{a:g}" for a in table["angle_deg"])
    raise CaseError(f"--mode loss: Table 2 has no alpha*A for angle {angle} deg "
                    f"(has {angles}); give --alpha-A W/K")


def case_name(args: argparse.Namespace) -> str:
    name = f"beta{args.angle:g}_{args.mode}"
    if args.conductance != "total":
        name += f"_{args.conductance}"
    if args.pp == "off":
        name += "_nopp"
    if args.lambda_factor != 1.0:
        name += f"_lambda{args.lambda_factor:g}"
    if args.inclination != "inward":
        name += f"_{args.inclination}"
    if args.rpm != p.ROTATION_RPM:
        name += f"_rpm{args.rpm:g}"
    if args.heat_capacity_factor != 1.0:
        name += f"_cp{args.heat_capacity_factor:g}"
    if args.rolling_torsion == "on":
        name += "_torsion"
    if args.replay:
        name += "_replay"
    return name


def latest_restart(out: Path) -> Path | None:
    files = []
    for f in (out / "restart").glob("hearth.*.restart"):
        m = re.match(r"hearth\.(\d+)\.restart$", f.name)
        if m:
            files.append((int(m.group(1)), f))
    return max(files)[1] if files else None


def prepare(args: argparse.Namespace) -> tuple[Path, dict]:
    """Geometry, bed, includes and params.json; returns (out, params)."""
    out = Path(args.out or REPO / "results" / case_name(args)).resolve()
    if args.mode not in MODES:
        raise CaseError(f"--mode must be one of {', '.join(MODES)}, got '{args.mode}'")
    if args.minutes <= 0:
        raise CaseError(f"--minutes must be > 0 (simulated minutes), got {args.minutes}")
    if not 0 < args.rpm <= MAX_RPM:
        raise CaseError(f"--rpm must be in (0, {MAX_RPM:g}] revolutions per minute, got {args.rpm}")
    if not args.heat_capacity_factor > 0:
        raise CaseError(f"--heat-capacity-factor must be > 0, got {args.heat_capacity_factor}")
    if args.replay:
        if args.window_revolutions < 1:
            raise CaseError(f"--window-revolutions must be >= 1, got {args.window_revolutions}")
        if args.min_revolutions < 1:
            raise CaseError(f"--min-revolutions must be >= 1, got {args.min_revolutions}")
        if args.max_revolutions < args.min_revolutions:
            raise CaseError(f"--max-revolutions must be >= --min-revolutions "
                            f"({args.min_revolutions}), got {args.max_revolutions}")
        for name, value in (("--steady-tolerance", args.steady_tolerance),
                            ("--pair-tolerance", args.pair_tolerance)):
            if not 0 < value < 1:
                raise CaseError(f"{name} must be in (0, 1) (relative change), got {value}")
    alpha_A = 0.0
    if args.mode == "loss":
        alpha_A = args.alpha_A if args.alpha_A is not None else paper_heat_loss_parameter(args.angle)
    overrides = {}
    for item in args.rig or []:
        name, _, value = item.partition("=")
        if name not in RigParameters.field_names() or name in ("blade_angle", "inclination") or not value:
            raise CaseError(f"--rig expects NAME=VALUE with NAME one of "
                            f"{', '.join(n for n in RigParameters.field_names() if n not in ('blade_angle', 'inclination'))}; "
                            f"got '{item}'")
        try:
            overrides[name] = int(value) if name == "blade_count" else float(value)
        except ValueError:
            raise CaseError(f"--rig {name}: expected a number [m], got '{value}'") from None
    rig = RigParameters(blade_angle=args.angle, inclination=args.inclination, **overrides).validate()
    resume = None
    if args.resume:
        resume = latest_restart(out)
        if resume is None:
            raise CaseError(f"--resume: no restart file in {out / 'restart'}")
    else:
        if out.exists():
            shutil.rmtree(out)
    for sub in ("dump", "vtk", "restart"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    (out / SUMMARY).unlink(missing_ok=True)    # a run is complete only when this exists

    if not resume:
        build_rig(rig, out / "geometry")
        placement = place_bed(rig, p.PARTICLE_COUNT, p.PARTICLE_DIAMETER / 2, args.seed)
        (out / "bed.in").write_text(create_atoms_include(placement))
        (out / "materials.in").write_text(p.materials_include(args.lambda_factor,
                                                                   args.heat_capacity_factor))
    params_path = out / "params.json"
    params = json.loads(params_path.read_text()) if resume and params_path.exists() else {}
    if not resume:
        params = {
            "case": out.name, "angle_deg": args.angle, "mode": args.mode, "minutes": args.minutes,
            "alpha_A_W_per_K": alpha_A, "settle_time_s": args.settle_time,
            "every": args.every, "shells": args.shells, "conductance": args.conductance,
            "particle_particle": args.pp, "lambda_factor": args.lambda_factor,
            "heat_capacity_factor": args.heat_capacity_factor,
            "seed": args.seed, "mpi_ranks": args.mpi, "include": args.include,
            "dump_seconds": args.dump_seconds, "vtk_seconds": args.vtk_seconds,
            "restart_seconds": args.restart_seconds,
            "bed": {"particles": p.PARTICLE_COUNT, "lattice_sites": placement.sites,
                    "second_layer": placement.upper_layer},
            "geometry": rig.to_dict(),
            "conditions": {"time_step_s": p.TIME_STEP, "rotation_period_s": 60.0 / args.rpm,
                           "rotation_rpm": args.rpm,
                           "T_floor_K": p.FLOOR_TEMPERATURE,
                           "T_wall_zones_K": list(p.WALL_ZONE_TEMPERATURES),
                           "T_blades_shaft_K": p.BLADE_SHAFT_TEMPERATURE,
                           "T_initial_K": p.PARTICLE_INITIAL_TEMPERATURE,
                           "T_ambient_K": p.AMBIENT_TEMPERATURE,
                           "lambda_gas_W_per_mK": p.AIR_THERMAL_CONDUCTIVITY},
        }
    if args.rolling_torsion is not None:
        params["rolling_torsion"] = args.rolling_torsion   # a resumed run may switch it
    params.setdefault("rolling_torsion", "off")
    if resume:
        params["minutes"] = args.minutes          # a resumed run may also be extended
        if args.include:                          # e.g. a perturbation of the restart state
            params["include_on_resume"] = str(Path(args.include).resolve())
        set_aside_resumed(out)
    params["resumed_from"] = str(resume) if resume else None
    params_path.write_text(json.dumps(params, indent=2) + "\n")
    return out, params


def deck_copy(out: Path) -> Path:
    """The deck a run reads: a copy in its case directory.  LIGGGHTS reads its
    input file line by line as it goes, so an edit of cases/hearth/in.hearth
    while a case runs would derail that case after its `run` command; the copy
    also keeps the deck that made the results."""
    dst = out / DECK.name
    shutil.copyfile(DECK, dst)
    return dst


def command(args: argparse.Namespace, out: Path, params: dict) -> list[str]:
    variables = {
        "cases": CASES, "geom": out / "geometry", "bed": out / "bed.in", "out": out,
        "materials": out / "materials.in", "alpha_A": params["alpha_A_W_per_K"],
        "minutes": params["minutes"], "settle_time": params["settle_time_s"],
        "every": params["every"], "shells": params["shells"],
        "conductance": params["conductance"], "pp": params["particle_particle"],
        "dump_seconds": params["dump_seconds"], "vtk_seconds": params["vtk_seconds"],
        "restart_seconds": params["restart_seconds"], "thermo_steps": args.thermo_steps,
        "rotation_period": params["conditions"]["rotation_period_s"],
        "rolling_torsion": params.get("rolling_torsion", "off"),
    }
    if args.include:
        variables["has_extra"] = 1
        variables["extra"] = Path(args.include).resolve()
    if params.get("heat_keywords"):
        variables["heat_keywords"] = params["heat_keywords"]
    resume = params.get("resumed_from")
    if resume:
        variables["resuming"] = 1
        variables["resume"] = resume
    cmd = [str(LAUNCHER), "-in", str(deck_copy(out)), "-log", str(out / "log.liggghts"),
           "-echo", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    if args.mpi > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(args.mpi)] + cmd
    return cmd


def run_liggghts(cmd: list[str], out: Path, minutes: float, quiet: bool) -> int:
    """Run, keep the screen output in out/screen.txt, report progress."""
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    t0 = time.time()
    columns: list[str] = []        # header of the heating run's thermo table
    with open(out / "screen.txt", "a") as screen:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, errors="replace", env=env, cwd=out)
        for line in proc.stdout:
            screen.write(line)
            words = line.split()
            if words[:2] == ["Step", "t_min"]:
                columns = words
                continue
            if columns and len(words) == len(columns) and not quiet:
                try:
                    row = dict(zip(columns, map(float, words)))
                except ValueError:
                    continue
                t_min = row["t_min"]
                elapsed = time.time() - t0
                frac = t_min / minutes if minutes else 0
                eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
                temp = next((f", T_mean {row[c]:.2f} K" for c in ("heat", "gran_heat") if c in row), "")
                print(f"[{out.name}] t = {t_min:7.2f} of {minutes:g} min, rev "
                      f"{row['rev']:7.1f}{temp}, elapsed {elapsed / 60:6.1f} min, "
                      f"left ~{eta / 60:6.1f} min", flush=True)
            elif line.startswith("ERROR") and not quiet:
                print(f"[{out.name}] {line.rstrip()}", file=sys.stderr, flush=True)
        return proc.wait()


END_LINE = re.compile(r"^hearth: heating ended at step (\d+) of (\d+)", re.M)


def screen_size(screen: Path) -> int:
    """Bytes in screen.txt now: heating_end reads only what a run adds after."""
    return screen.stat().st_size if screen.exists() else 0


def heating_end(screen: Path, offset: int = 0) -> tuple[int, int] | None:
    """(step reached, steps asked) from the deck's last line, if this run got
    there (screen.txt grows across resumes: only bytes after ``offset``)."""
    if not screen.exists():
        return None
    with open(screen, "rb") as f:
        f.seek(offset)
        found = END_LINE.findall(f.read().decode(errors="replace"))
    return (int(found[-1][0]), int(found[-1][1])) if found else None


def merge_rows(out: Path, name: str) -> None:
    """NAME.txt after a resume: prepend the rows of NAME.before_resume.txt that
    are older than its first row (fix ave/time rewrites the file)."""
    before = out / f"{name}.before_resume.txt"
    current = out / f"{name}.txt"
    if not before.exists():
        return
    new = current.read_text().splitlines() if current.exists() else []
    old_lines = before.read_text().splitlines()
    header = [l for l in new if l.startswith("#")] or [l for l in old_lines if l.startswith("#")]
    rows = [l for l in new if l.strip() and not l.startswith("#")]
    first = int(rows[0].split()[0]) if rows else None
    old = [l for l in old_lines if l.strip() and not l.startswith("#")
           and (first is None or int(l.split()[0]) < first)]
    tmp = out / f"{name}.txt.tmp"
    tmp.write_text("\n".join(header + old + rows) + "\n")
    tmp.replace(current)
    before.unlink()


#: Files that fix ave/time rewrites from the restart step on.
RESUMED_FILES = ("ledger", "contact_stats")


def set_aside_resumed(out: Path) -> None:
    """Before a resumed deck run: keep RESUMED_FILES as NAME.before_resume.txt."""
    for name in RESUMED_FILES:
        if (out / f"{name}.txt").exists():
            (out / f"{name}.txt").replace(out / f"{name}.before_resume.txt")


def merge_resumed(out: Path) -> None:
    """After it (or instead of it): merge_rows for every RESUMED_FILES entry."""
    for name in RESUMED_FILES:
        merge_rows(out, name)


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m cases.run", description=__doc__.splitlines()[0])
    ap.add_argument("--angle", type=float, required=True, help="blade angle beta [deg], 0..90")
    ap.add_argument("--inclination", default="inward", choices=["inward", "outward"],
                    help="blade inclination sense (assumed; see geometry/README.md)")
    ap.add_argument("--rig", action="append", metavar="NAME=VALUE",
                    help="override a geometry parameter (python -m geometry --help), e.g. "
                         "--rig blade_height=0.1; repeatable")
    ap.add_argument("--mode", default="loss", help="adiabatic (no loss term) or loss (Table 2 alpha*A)")
    ap.add_argument("--minutes", type=float, default=100.0, help="simulated heating time [min]")
    ap.add_argument("--out", help="results directory (default results/<case>)")
    ap.add_argument("--mpi", type=int, default=1, help="MPI ranks for this case")
    ap.add_argument("--alpha-A", type=float, help="override bed-wide alpha*A [W/K] in loss mode")
    ap.add_argument("--every", type=int, default=100, help="thermal sub-cycling interval [steps]")
    ap.add_argument("--shells", type=int, default=p.SHELLS, help="radial shells per particle")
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
                         "(cases/replay.py; spread = stitched along the nearest recorded trajectory, drawn anew each cycle)")
    ap.add_argument("--window-revolutions", type=int, default=2,
                    help="--replay: revolutions of the recorded window")
    ap.add_argument("--min-revolutions", type=int, default=2,
                    help="--replay: coupled revolutions before the steady-state test")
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
    ap.add_argument("--rolling-torsion", choices=["on", "off"],
                    help="rolling friction also about the contact normal (eq. A8 as printed); "
                         "default off (LIGGGHTS' cdt); on --resume: switch it from the restart on")
    ap.add_argument("--settle-time", type=float, default=0.5, help="settling with the arm at rest [s]")
    ap.add_argument("--seed", type=int, default=1, help="seed of the bed placement")
    ap.add_argument("--dump-seconds", type=float, default=60.0, help="particle dump interval [s]")
    ap.add_argument("--vtk-seconds", type=float, default=60.0, help="VTK output interval [s]")
    ap.add_argument("--restart-seconds", type=float, default=60.0, help="restart file interval [s]")
    ap.add_argument("--thermo-steps", type=int, default=DEFAULT_THERMO_STEPS, help="progress/ledger interval [steps]")
    ap.add_argument("--include", help="LIGGGHTS file included after fix heat (extra thermal "
                                      "variants, diagnostics), e.g. cases/subcycling.in")
    ap.add_argument("--resume", action="store_true", help="continue from the latest restart file")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        out, params = prepare(args)
    except (CaseError, GeometryError) as exc:
        print(f"python -m cases.run: error: {exc}", file=sys.stderr)
        return 2
    if not args.quiet:
        steps = params["minutes"] * 60 / p.TIME_STEP
        rate = REFERENCE_STEPS_PER_SECOND.get(args.mpi, REFERENCE_STEPS_PER_SECOND[2])
        print(f"[{out.name}] {steps:.3g} steps; about {steps / rate / 3600:.2g} h at the reference "
              f"machine's {rate:.0f} steps/s ({args.mpi} rank(s)); results in {out}", flush=True)
    if args.replay:
        from cases.replay import run_replayed
        try:
            return run_replayed(args, out, params)
        except CaseError as exc:
            print(f"python -m cases.run: error: {exc}", file=sys.stderr)
            return 2
    t0 = time.time()
    offset = screen_size(out / "screen.txt")
    rc = run_liggghts(command(args, out, params), out, params["minutes"], args.quiet)
    if rc != 0:
        print(f"python -m cases.run: LIGGGHTS failed (exit {rc}); see {out / 'log.liggghts'}; "
              f"resume with --resume", file=sys.stderr)
        return rc
    merge_resumed(out)
    # LIGGGHTS ends a run stopped by SIGINT/SIGTERM without an error: check the end
    end = heating_end(out / "screen.txt", offset)
    if end is None or end[0] < end[1]:
        print(f"python -m cases.run: the run stopped early ({end or 'no end line'}); "
              f"resume with --resume", file=sys.stderr)
        return 1
    from postprocess.summary import write_summary
    write_summary(out, wall_seconds=time.time() - t0)
    print(f"[{out.name}] done: {out / SUMMARY}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
