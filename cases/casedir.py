"""One case directory (``results/<case>/``): what the runner, the replay and
the validation all know about it, stated once.

- its record, ``params.json``: :mod:`postprocess.case` (read_case,
  write_case), the one reader and writer;
- simulated seconds as steps of the deck: :func:`steps_of`;
- restart files and resuming: :func:`latest_restart`, the files that fix
  ave/time rewrites from a restart on (:func:`set_aside_resumed`,
  :func:`merge_resumed`) and the splicing of ledger-like files
  (:func:`splice_rows`);
- the launcher command of the hearth deck with MPI (:func:`deck_command`,
  :func:`launcher_command`) and running it (:func:`run_liggghts`,
  :func:`heating_end`).
"""
from __future__ import annotations

import math
import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from cases import parameters as p
from geometry.analytic_walls import BLADE_END_FACETS
from postprocess.case import CaseSpec, read_case, write_case
from postprocess.discharge import DISCHARGE_LOG, FEED_STREAM, JOIN_LOG
from postprocess.errors import HearthError
from postprocess.heat_loss import TABLE_2
from postprocess.layout import cell_columns, dump_columns, shell_columns
from postprocess.rig import rotation_sign
from postprocess.runfiles import file_step
from postprocess.tables import read_table

REPO = Path(__file__).resolve().parents[1]
CASES = REPO / "cases"
DECK = CASES / "hearth" / "in.hearth"
LAUNCHER = REPO / "build" / "liggghts-hearth"
REPLAY = REPO / "build" / "hearth-replay"
SUMMARY = "summary.json"
MODES = ("adiabatic", "loss")
#: fix heat/shells heat_loss_share: alpha*A over every particle (the paper's
#: one layer) or over those no other particle covers.
LOSS_SHARES = ("all", "exposed")
#: The hearth deck's wall models (cases/hearth/in.hearth, variable walls):
#: analytic floor, outer wall and lid (the default), or every part a mesh.
WALLS = ("fast", "mesh")
#: The deck's temperature variables (cases/conditions.in) and the record's
#: conditions field each comes from (the wall zones: T_zone1.. from T_wall_zones_K).
DECK_TEMPERATURES = {"T_floor": "T_floor_K", "T_blades": "T_blades_shaft_K",
                     "T_initial": "T_initial_K", "T_ambient": "T_ambient_K"}
#: LIGGGHTS' rolling friction models the deck takes between spheres (deck
#: variable rolling_model): cdt, the default (eq. A8 in LIGGGHTS' form), and
#: epsd2 (the same coefficient); the walls keep cdt (Debian's LIGGGHTS 3.8 has
#: no epsd2 wall model: "Invalid model specified").
ROLLING_MODELS = ("cdt", "epsd2")
#: Most surface cells per shell (fix heat/shells cells; hearth_sphere_cells.h kMaxCells).
MAX_CELLS = 10000
#: Ledger and progress interval [steps] (--thermo-steps).
DEFAULT_THERMO_STEPS = 10000
#: Open MPI refuses to start as root without these (CI and the machines here run as root).
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
#: Files that fix ave/time rewrites from the restart step on.
RESUMED_FILES = ("ledger", "contact_stats")


class CaseError(HearthError, ValueError):
    """A case cannot be set up or run (names the option and what is wrong)."""


# ------------------------------------------------------------------ steps

def check_cell_count(option: str, cells: int, radial_allowed: bool = False) -> None:
    """A count of surface cells per shell the sphere partition takes: 1, 2 or
    4..MAX_CELLS (0, the radial model, where ``radial_allowed``)."""
    if (cells == 0 and radial_allowed) or cells in (1, 2) or 4 <= cells <= MAX_CELLS:
        return
    zero = "0 (the radial model), " if radial_allowed else ""
    raise CaseError(f"{option} must be {zero}1, 2 or 4..{MAX_CELLS} surface cells per shell, "
                    f"got {cells}")


def steps_of(seconds: float) -> int:
    """Simulated seconds as time steps of the deck (conditions.in's dt)."""
    return round(seconds / p.TIME_STEP)


def paper_heat_loss_parameter(angle: float) -> float:
    """alpha*A of Table 2 for a tabulated angle [W/K]."""
    table = read_table(TABLE_2, ["angle_deg", "alpha_A_W_per_K"])
    match = np.flatnonzero(np.abs(table["angle_deg"] - angle) < 1e-9)
    if len(match):
        return float(table["alpha_A_W_per_K"][match[0]])
    angles = ", ".join(f"{a:g}" for a in table["angle_deg"])
    raise CaseError(f"--mode loss: Table 2 has no alpha*A for angle {angle} deg "
                    f"(has {angles}); give --alpha-A W/K")


# ------------------------------------------------------ restarts, resuming

def latest_restart(out: Path) -> Path | None:
    files = [f for f in (Path(out) / "restart").glob("hearth.*.restart")
             if re.fullmatch(r"hearth\.\d+\.restart", f.name)]
    return max(files, key=file_step) if files else None


def _rows(path: Path) -> tuple[list[str], list[str]]:
    """(comment lines, data lines) of a ledger-like text file."""
    lines = path.read_text().splitlines() if path.exists() else []
    return ([line for line in lines if line.startswith("#")],
            [line for line in lines if line.strip() and not line.startswith("#")])


def _row_step(line: str) -> int:
    return int(line.split()[0])


def splice_rows(target: Path, first: Path | None, until: int | None,
                second: Path | None = None, after: int | None = None,
                header_from_second: bool = False) -> None:
    """Rewrite ``target`` (a file of rows that start with a step) as: the rows
    of ``first`` with step <= ``until`` (all if None), then the rows of
    ``second`` with step > ``after`` (all if None).  The comment header is the
    first file's (``header_from_second``: the second's), else the other's.
    Written to a temporary file and renamed: a failure never leaves half a file."""
    h1, r1 = _rows(first) if first else ([], [])
    h2, r2 = _rows(second) if second else ([], [])
    rows = [row for row in r1 if until is None or _row_step(row) <= until]
    rows += [row for row in r2 if after is None or _row_step(row) > after]
    header = (h2 or h1) if header_from_second else (h1 or h2)
    tmp = target.with_name(target.name + ".tmp")
    tmp.write_text("\n".join(header + rows) + "\n")
    tmp.replace(target)


def set_aside_resumed(out: Path) -> None:
    """Before a resumed deck run: keep RESUMED_FILES as NAME.before_resume.txt."""
    for name in RESUMED_FILES:
        if (out / f"{name}.txt").exists():
            (out / f"{name}.txt").replace(out / f"{name}.before_resume.txt")


def merge_resumed(out: Path) -> None:
    """After it (or instead of it): NAME.txt = the rows set aside that are older
    than the new file's first row, then the new rows."""
    for name in RESUMED_FILES:
        before, current = out / f"{name}.before_resume.txt", out / f"{name}.txt"
        if not before.exists():
            continue
        new = _rows(current)[1]
        splice_rows(current, before, _row_step(new[0]) - 1 if new else None,
                    current if current.exists() else None, header_from_second=True)
        before.unlink()


# ------------------------------------------------------------ the launcher

#: The simulation box beyond the floor's rim and above the outer wall [m].
BOX_MARGIN, BOX_TOP_MARGIN = 0.010, 0.005


#: The environment variable that names the MPI launcher of multi-rank runs:
#: its words, with {ranks} where the rank count goes (a scheduler's own, e.g.
#: "srun -n {ranks}" inside a SLURM job).  Unset or empty: DEFAULT_MPI_LAUNCHER.
MPI_LAUNCHER_VARIABLE = "HEARTH_MPI_LAUNCHER"
DEFAULT_MPI_LAUNCHER = "mpirun --allow-run-as-root --oversubscribe -np {ranks}"


def mpi_launcher(ranks: int) -> list[str]:
    """The words that start ``ranks`` MPI ranks (HEARTH_MPI_LAUNCHER or the default)."""
    text = os.environ.get(MPI_LAUNCHER_VARIABLE, "").strip() or DEFAULT_MPI_LAUNCHER
    words = shlex.split(text)
    if not words or not any("{ranks}" in w for w in words):
        raise CaseError(f"{MPI_LAUNCHER_VARIABLE} must be a command with {{ranks}} where the "
                        f"number of MPI ranks goes (e.g. 'srun -n {{ranks}}'), got {text!r}")
    try:
        return [w.format(ranks=ranks) for w in words]
    except (KeyError, IndexError, ValueError) as exc:
        raise CaseError(f"{MPI_LAUNCHER_VARIABLE}: only {{ranks}} may stand in braces, got "
                        f"{text!r} ({exc})") from None


def launcher_command(args: list[str], ranks: int = 1, program: Path = LAUNCHER) -> list[str]:
    """``program ARGS``, under the MPI launcher (:func:`mpi_launcher`) when
    RANKS > 1 (run with :data:`MPI_ENV` in the environment)."""
    if ranks < 1:
        raise CaseError(f"MPI ranks must be an integer >= 1, got {ranks}")
    cmd = [str(program), *map(str, args)]
    if ranks > 1:
        cmd = mpi_launcher(ranks) + cmd
    return cmd


def deck_copy(out: Path) -> Path:
    """The deck a run reads: a copy in its case directory.  LIGGGHTS reads its
    input file line by line as it goes, so an edit of cases/hearth/in.hearth
    while a case runs would derail that case after its `run` command; the copy
    also keeps the deck that made the results."""
    dst = out / DECK.name
    shutil.copyfile(DECK, dst)
    return dst


#: The box reaches this far below a fed floor's outlet [m].
BOX_BOTTOM_MARGIN = 0.01


def feed_charge_bound(rate_per_s: float, time_step_s: float, minutes: float) -> int:
    """The most particles a fed run charges (more with a chance below about
    1e-6): fix insert/rate/region inserts at step 0 and every
    E = round(1/(R dt)) steps (cases/hearth/in.hearth; LIGGGHTS' round,
    half away from zero) over round(minutes 60 / dt) steps, int(n + u)
    particles each time (LIGGGHTS 3.8 FixInsert, n = R dt E, u uniform in
    [0, 1)): floor(n), and one more with the chance frac(n); bounded by
    five standard deviations of that binomial count."""
    every = max(1, math.floor(1.0 / (rate_per_s * time_step_s) + 0.5))
    events = math.floor(minutes * 60.0 / time_step_s + 0.5) // every + 1
    n = round(rate_per_s * time_step_s * every, 9)      # 1.0000000000000002 is 1
    whole, f = math.floor(n), n - math.floor(n)
    extra = events * f + 5.0 * math.sqrt(events * f * (1.0 - f))
    return events * whole + math.ceil(extra - 1e-12)


def particle_diameter(spec: CaseSpec) -> float:
    """The case's particle diameter [m]; records from before the option: the paper's."""
    return spec.bed.particle_diameter_m or p.PARTICLE_DIAMETER


#: LIGGGHTS' processor grid by rank count, where it beats LIGGGHTS' own
#: choice on the hearth deck: on 2 ranks a cut across x is 6 % faster than
#: LIGGGHTS' cut across y (make bench --explore, cases/validation/VALIDATION.md,
#: "Cost of the walls and of the thermal models").  Other counts: LIGGGHTS' grid.
PROCESSOR_GRIDS = {2: "2 1 1"}


def deck_command(out: Path, spec: CaseSpec, *, ranks: int = 1, include: str | None = None,
                 thermo_steps: int = DEFAULT_THERMO_STEPS, heat_keywords: str | None = None,
                 extra_variables: dict | None = None) -> list[str]:
    """The launcher command that runs the hearth deck for the case in ``out``
    as ``spec`` describes it (``spec.resumed_from``: from that restart);
    ``heat_keywords``: fix heat/shells keywords of this run only (recording)."""
    variables = {
        "cases": CASES, "geom": out / "geometry", "bed": out / "bed.in", "out": out,
        "materials": out / "materials.in", "alpha_A": spec.alpha_A_W_per_K,
        "minutes": spec.minutes, "settle_time": spec.settle_time_s,
        "every": spec.every, "shells": spec.shells,
        "conductance": spec.conductance, "pp": spec.particle_particle,
        "dump_seconds": spec.dump_seconds, "vtk_seconds": spec.vtk_seconds,
        "restart_seconds": spec.restart_seconds, "thermo_steps": thermo_steps,
        "rotation_period": spec.rotation_period_s,
        "rolling_torsion": spec.rolling_torsion,
        "rolling_model": spec.rolling_model,
        "walls": spec.walls,
        # the blades' rounded ends as a facet group of their own in eq. 7
        "blade_end_facets": (out / "geometry" / BLADE_END_FACETS if spec.blade_ends == "curved"
                             else "none"),
    }
    if spec.time_step_s != p.TIME_STEP:          # ... and Table A1's t_n / 20
        variables["dt"] = spec.time_step_s
    c = spec.conditions                          # ... and conventions 4's temperatures
    for name, field in DECK_TEMPERATURES.items():
        if getattr(c, field) != p.CONDITION_TEMPERATURES[field]:
            variables[name] = getattr(c, field)
    for k, (t, default) in enumerate(zip(c.T_wall_zones_K, p.WALL_ZONE_TEMPERATURES), start=1):
        if t != default:
            variables[f"T_zone{k}"] = t
    if spec.bed.particles != p.PARTICLE_COUNT:   # conditions.in has the paper's count
        variables["particle_count"] = spec.bed.particles
    g = spec.geometry
    if g and rotation_sign(g) > 0:             # in.hearth's default: clockwise
        variables["rotation_axis_z"] = 1
    if g:                                      # the box around the rig
        variables["box_xy"] = f"{g['floor_diameter'] / 2 + BOX_MARGIN:.6g}"
        variables["box_top"] = f"{g['wall_height'] + BOX_TOP_MARGIN:.6g}"
    diameter = particle_diameter(spec)
    if diameter != p.PARTICLE_DIAMETER:        # ... and the paper's diameter
        variables["particle_diameter"] = diameter
    if spec.bed.types:                         # a mixture: bed.in sets the sizes
        variables["mixture"] = 1
        variables["atom_types"] = max(len(p.ATOM_TYPES), *(t.atom_type for t in spec.bed.types))
    cells = spec.cells
    if spec.shells != p.SHELLS or cells:       # outputs.in has the default's columns
        variables["dump_columns"] = dump_columns(shell_columns(spec.shells) + (
            " " + cell_columns(spec.shells, cells, cell_shells=spec.cell_shells)
            if cells else ""))
    if include:
        variables["has_extra"] = 1
        variables["extra"] = Path(include).resolve()
    # fix heat/shells keywords beyond the deck's: this run's, then the models'
    keywords = [heat_keywords] if heat_keywords else []
    if cells:
        keywords.append(f"cells {cells} cell_shells {spec.cell_shells or spec.shells}")
    if spec.loss_share != "all":
        keywords.append(f"heat_loss_share {spec.loss_share}")
    if spec.bed.types:
        from cases.mixture import heat_keywords as type_keywords
        keywords += type_keywords(spec.bed.types)
    if spec.near_contact > 0:
        keywords.append(f"near_contact {spec.near_contact:g}")
    feed = spec.feed
    if feed:                                   # a fed floor: charge and discharge
        charge = (f"feed_stream {out / FEED_STREAM}" if feed.stream
                  else f"feed_temperature {feed.temperature_K}")
        keywords.append(f"{charge} discharge_log {out / DISCHARGE_LOG} "
                        f"{feed.discharge_z_m} join_log {out / JOIN_LOG}")   # postprocess.discharge
        variables["feed_rate"] = feed.rate_per_s
        variables["box_bottom"] = f"{-g['outlet_depth'] - BOX_BOTTOM_MARGIN:.6g}"
    if keywords:
        if not heat_keywords:
            keywords.insert(0, "export_temp yes")     # the deck's default, kept
        variables["heat_keywords"] = " ".join(keywords)
    if spec.resumed_from:
        variables["resuming"] = 1
        variables["resume"] = spec.resumed_from
    if ranks in PROCESSOR_GRIDS:
        variables["processor_grid"] = PROCESSOR_GRIDS[ranks]
    variables.update(extra_variables or {})
    args = ["-in", deck_copy(out), "-log", out / "log.liggghts", "-echo", "none"]
    for k, v in variables.items():
        args += ["-var", k, v]
    return launcher_command(args, ranks)


def run_liggghts(cmd: list[str], out: Path, minutes: float, quiet: bool,
                 progress=None, label: str | None = None) -> int:
    """Run, keep the screen output in out/screen.txt, report progress: with
    ``progress`` (a function of the simulated minutes reached that returns
    the time left of the whole case) that time left instead of this run's,
    under ``label`` (default the case's name)."""
    env = dict(os.environ, **MPI_ENV)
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
                left = progress(t_min) if progress else f"left ~{eta / 60:6.1f} min"
                print(f"[{label or out.name}] t = {t_min:7.2f} of {minutes:g} min, rev "
                      f"{row['rev']:7.1f}{temp}, elapsed {elapsed / 60:6.1f} min, "
                      f"{left}", flush=True)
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


def continuation_dir(source: Path, out: Path) -> Path:
    """A new case directory ``out`` for a deck run that continues the case
    ``source`` from one of its restarts: empty dump/, vtk/, restart/ and
    replay/, and the source's geometry, bed and materials (an ``out`` there
    before is removed).  The caller writes its record."""
    if out.exists():
        shutil.rmtree(out)
    for part in ("dump", "vtk", "restart", "replay"):
        (out / part).mkdir(parents=True)
    shutil.copytree(source / "geometry", out / "geometry")
    for f in ("bed.in", "materials.in"):
        shutil.copy(source / f, out / f)
    return out


def write_materials(out: Path, spec: CaseSpec) -> None:
    """``materials.in`` of the record: its conductivity and heat-capacity
    factors, particle diameter and contact changes (cases/parameters.py)."""
    if spec.bed.types or spec.wall_materials:
        from cases.mixture import materials_include
        from postprocess.case import ParticleType
        types = spec.bed.types or [ParticleType(p.ATOM_TYPES["particle"], p.POM.name,
                                                particle_diameter(spec), spec.bed.particles)]
        text = materials_include(types, spec.lambda_factor, spec.heat_capacity_factor,
                                 spec.contact_overrides or (), spec.wall_materials)
    else:
        text = p.materials_include(spec.lambda_factor, spec.heat_capacity_factor,
                                   particle_diameter(spec), spec.contact_overrides or ())
    (out / "materials.in").write_text(text)


def continue_case(source: Path, out: Path, revolutions: int, dump_seconds: float,
                  kick_seed: int | None = None, **changes) -> tuple[CaseSpec, int, int]:
    """The case ``source`` continued from its latest restart for
    ``revolutions`` into ``out`` (continuation_dir) on one rank, with dumps
    every ``dump_seconds``, no VTK and no restarts, velocities kicked with
    ``kick_seed`` (unless None) and the record's ``changes`` (materials.in
    written from it).  Returns (its record, the restart's step, the end step)."""
    restart = latest_restart(source)
    if restart is None:
        raise CaseError(f"{source}: no restart file to continue from")
    spec = read_case(source)
    start = file_step(restart)
    end = start + revolutions * spec.steps_per_revolution
    continuation_dir(source, out)
    include = (str(perturbation_include(out / "branch.in", kick_seed))
               if kick_seed is not None else None)
    run = spec.replace(**{"case": out.name, "minutes": end * spec.time_step_s / 60,
                          "dump_seconds": dump_seconds, "vtk_seconds": 1e9,
                          "restart_seconds": 1e9, "replay": None,
                          "resumed_from": str(restart.resolve()), **changes})
    write_materials(out, run)
    write_case(out, run)
    rc = run_liggghts(deck_command(out.resolve(), run, include=include), out, run.minutes, True)
    if rc != 0 or heating_end(out / "screen.txt") != (end, end):
        raise CaseError(f"{out}: the continued run failed (exit {rc}); see {out / 'log.liggghts'}")
    return run, start, end


#: Largest random velocity added to each particle, per horizontal component,
#: to start another realisation of a bed from the same state [m/s]: against
#: the particles' own ~0.1 m/s mechanically nothing, but the bed's chaotic
#: mechanics carry it to another realisation within revolutions (the
#: branched beds of cases/replay.py, the replay validation's members).
#: (displace_atoms refuses to run after a restart with per-atom data;
#: LIGGGHTS' velocity has no create.)
MEMBER_KICK_VELOCITY = 1e-9


def check_member_seed(seed: int) -> None:
    """LIGGGHTS' random(lo,hi,seed) wants a prime above 10000."""
    if seed <= 10000 or any(seed % k == 0 for k in range(2, int(seed ** 0.5) + 1)):
        raise CaseError(f"the kick's seed must be a prime above 10000 (LIGGGHTS' random()), "
                        f"got {seed}")


def perturbation_include(path: Path, seed: int, include: str | None = None) -> Path:
    """A LIGGGHTS include adding uniform random velocities in
    [-MEMBER_KICK_VELOCITY, MEMBER_KICK_VELOCITY] to vx and vy of every
    particle (atom-style variables, LIGGGHTS' random(lo,hi,seed)), after
    ``include`` (a run's own include file) if given."""
    check_member_seed(seed)
    v = f"{MEMBER_KICK_VELOCITY:g}"
    own = f"include {Path(include).resolve()}\n" if include else ""
    path.write_text("# another realisation: a mechanically negligible perturbation\n" + own +
                    f"variable member_kick_x atom random(-{v},{v},{seed})\n"
                    f"variable member_kick_y atom random(-{v},{v},{seed})\n"
                    "velocity all set v_member_kick_x v_member_kick_y NULL sum yes units box\n")
    return path


def finish(out: Path, t0: float) -> int:
    """summary.json for a run that reached its end: the mark of a complete run."""
    from postprocess.summary import write_summary
    write_summary(out, wall_seconds=time.time() - t0)
    print(f"[{out.name}] done: {out / SUMMARY}", flush=True)
    return 0
