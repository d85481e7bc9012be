"""Making the replay validation's runs (python -m cases.validation.replay).

`run` makes, for one blade angle, (1) a replayed case (python -m cases.run
--replay) and (2) its fully coupled twin: a copy of (1) cut back to the end of
the recorded window and continued with the coupled deck from the restart
written there, so both share the mechanics up to the window's end.  The
particle heat capacity is scaled down (numerical device) so that heating
completes within an affordable run.  (3) The same window replayed with the
other assignments of particles to recorded histories (cases/replay.py).

The coupled mechanics are chaotic: one coupled run is one realisation.
`sister` (other MPI ranks) and `member --seed S` (velocities kicked by at most
casedir.MEMBER_KICK_VELOCITY) are more realisations from the same state at the
window's end; `draws` replays the window with other seeds of the default
assignment's draw; `extend` records a longer window.
"""
from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys
from pathlib import Path

from cases import casedir
from cases import parameters as p
from cases.casedir import REPO, check_member_seed, perturbation_include, steps_of
from cases.replay import ASSIGNMENTS, STITCH_SPREAD_DIAMETERS, assignment_options, replay_command
from cases.validation.naming import EXTENSION_NAME, extensions, run_dir
from postprocess.case import read_case, write_case
from postprocess.runfiles import dump_files, file_step

#: The replayed run uses the default assignment; these are replayed besides.
OTHER_ASSIGNMENTS = ASSIGNMENTS[1:]


def _cases_run(*args: str) -> None:
    cmd = [sys.executable, "-m", "cases.run", *args]
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=REPO, check=True)


def coupled_twin(replayed: Path, coupled: Path) -> None:
    """Copy of a replayed run cut back to its window's end (restart there)."""
    spec = read_case(replayed)
    end = spec.replay.window[1]
    if coupled.exists():
        shutil.rmtree(coupled)
    shutil.copytree(replayed, coupled, ignore=shutil.ignore_patterns("window.contacts"))
    for f in dump_files(coupled):
        if file_step(f) > end:
            f.unlink()
    for f in (coupled / "restart").glob("hearth.*.restart"):
        if file_step(f) > end:
            f.unlink()
    casedir.splice_rows(coupled / "ledger.txt", coupled / "ledger.txt", end)
    (coupled / casedir.SUMMARY).unlink(missing_ok=True)
    write_case(coupled, spec.replace(replay=None, case=coupled.name,
                                     coupled_twin_of=str(replayed)))


def other_replay(replayed: Path, assignment: str, minutes: float, dump_seconds: float,
                 options: list[str] | None = None) -> Path:
    """The replayed run's window again with another assignment, NAME_<assignment>
    (or with the hearth-replay ``options`` given, under that name)."""
    spec = read_case(replayed)
    total = steps_of(minutes * 60)
    other = replayed.with_name(replayed.name.replace("_replay", f"_{assignment}"))
    if other.exists():
        shutil.rmtree(other)
    (other / "dump").mkdir(parents=True)
    window = replayed / "replay" / "window"
    subprocess.run(replay_command([window.with_suffix(".contacts")], window.with_suffix(".end.state"),
                                  total, other, dump_every=steps_of(dump_seconds),
                                  ledger=other / "ledger.replay.txt",
                                  options=options or assignment_options(assignment, window)),
                   check=True, stdout=subprocess.DEVNULL)
    write_case(other, spec.replace(case=other.name))
    return other


def _case_args(angle: float, mode: str, minutes: float, heat_capacity_factor: float,
               dump_seconds: float) -> list[str]:
    """cases.run arguments shared by a validation case and its coupled runs."""
    return ["--angle", f"{angle:g}", "--mode", mode, "--minutes", f"{minutes:g}",
            "--heat-capacity-factor", f"{heat_capacity_factor:g}",
            "--dump-seconds", f"{dump_seconds:g}", "--vtk-seconds", "60",
            "--restart-seconds", "60", "--quiet"]


def run_angle(args) -> None:
    base = Path(args.out)
    replayed, coupled = run_dir(base, args.angle, "replay"), run_dir(base, args.angle, "coupled")
    common = _case_args(args.angle, args.mode, args.minutes, args.heat_capacity_factor,
                        args.dump_seconds)
    _cases_run(*common, "--replay", "--out", str(replayed))
    info = read_case(replayed).replay
    for assignment in OTHER_ASSIGNMENTS:
        other_replay(replayed, assignment, args.minutes, args.dump_seconds)
    coupled_twin(replayed, coupled)
    _cases_run(*common, "--resume", "--out", str(coupled))
    print(f"window {info.window} (steady: {info.steady})")


def run_variant(args) -> None:
    """The replayed run's window again with any hearth-replay options, as
    betaA_<name> (compared by `table` like the assignments)."""
    replayed = run_dir(args.out, args.angle, "replay")
    spec = read_case(replayed)
    if args.options[:1] == ["--"]:
        args.options = args.options[1:]
    if not args.options:
        raise SystemExit("variant: give the hearth-replay options after --")
    other_replay(replayed, args.name, spec.minutes, spec.dump_seconds, options=args.options)


def spread_draws(args) -> None:
    """The default assignment with --count other seeds (betaA_spread_seedK):
    the replay's own realisations, for the ensemble comparison of `table`."""
    base = Path(args.out)
    replayed = run_dir(base, args.angle, "replay")
    spec = read_case(replayed)
    for seed in range(1, args.count + 1):
        options = ["--stitch", "yes", "--spread", str(STITCH_SPREAD_DIAMETERS), "--seed", str(seed)]
        other_replay(replayed, f"spread_seed{seed}", spec.minutes, spec.dump_seconds,
                     options=options)
        for ext in extensions(base, f"{args.angle:g}"):   # the longer windows of `extend` too
            replay_longer(ext, f"spread_seed{seed}", options)



def sister(args) -> None:
    """A second fully coupled run from the same restart at the window's end,
    on --mpi ranks: another domain decomposition changes the order of the
    force sums, the mechanics diverge (they are chaotic) and the sister is
    another realisation of the same bed.  How far two coupled runs differ is
    the floor for any replay's agreement with one of them."""
    _coupled_from_window_end(args, "sister", lambda run: ["--mpi", str(args.mpi)])


def _coupled_from_window_end(args, label: str, extra) -> None:
    """betaA_<label>: the replayed run cut back to its window's end
    (coupled_twin) and continued with the coupled deck, with the cases.run
    arguments extra(run directory)."""
    replayed = run_dir(args.out, args.angle, "replay")
    run = run_dir(args.out, args.angle, label)
    spec = read_case(replayed)
    coupled_twin(replayed, run)
    common = _case_args(args.angle, spec.mode, spec.minutes, spec.heat_capacity_factor,
                        spec.dump_seconds)
    _cases_run(*common, *extra(run), "--resume", "--out", str(run))


def member(args) -> None:
    """Another coupled realisation from the window's end (betaA_memberSEED):
    the velocities there kicked at random by up to 1e-9 m/s (casedir.MEMBER_KICK_VELOCITY), then the
    coupled deck on one rank.  Twin, sister and members form the ensemble
    that `table` compares the replay with."""
    check_member_seed(args.seed)                 # before anything is copied
    _coupled_from_window_end(args, f"member{args.seed}", lambda run: [
        "--include", str(perturbation_include(run / "perturbation.in", args.seed))])


def extend(args) -> None:
    """A longer window for the same angle: the replayed run's coupled deck goes
    on for --revolutions more from its window's end, recorded (betaA_NAME,
    NAME = --name, longer[N]), and the window plus that recording is replayed
    cyclically with every assignment (betaA_NAME_<assignment>), from the
    state at its end."""
    base = Path(args.out)
    src = run_dir(base, args.angle, "replay")
    if not EXTENSION_NAME.fullmatch(args.name):
        raise SystemExit(f"extend: --name must be 'longer' with an optional number, got {args.name!r}")
    dst = run_dir(base, args.angle, args.name)
    spec = read_case(src)
    start, end = spec.replay.window
    new_end = end + args.revolutions * spec.steps_per_revolution
    if dst.exists():
        shutil.rmtree(dst)
    dst.mkdir(parents=True)
    for sub in ("geometry", "restart"):
        shutil.copytree(src / sub, dst / sub)
    for f in ("bed.in", "materials.in"):
        shutil.copy(src / f, dst / f)
    for sub in ("dump", "vtk", "replay"):
        (dst / sub).mkdir()
    info = dataclasses.replace(spec.replay, window=[start, new_end],
                               window_revolutions=spec.replay.window_revolutions + args.revolutions)
    write_case(dst, spec.replace(case=dst.name, replay=info))
    seg = spec.replace(minutes=new_end * p.TIME_STEP / 60, restart_seconds=1e9,
                       resumed_from=str((dst / "restart" / f"hearth.{end}.restart").resolve()))
    keywords = (f"record {(dst / 'replay' / 'ext').resolve()} {end} {new_end} "
                f"record_positions {spec.every}")
    rc = casedir.run_liggghts(casedir.deck_command(dst.resolve(), seg, heat_keywords=keywords),
                              dst.resolve(), seg.minutes, True)
    if rc != 0 or casedir.heating_end(dst / "screen.txt") != (new_end, new_end):
        raise SystemExit(f"{dst}: the recording of the longer window failed; see log.liggghts")
    for assignment in ASSIGNMENTS:
        replay_longer(dst, assignment,
                      assignment_options(assignment, src / "replay" / "window"))



def replay_longer(dst: Path, name: str, options: list[str]) -> Path:
    """A longer window of `extend` (betaA_longer[N]) replayed cyclically with
    hearth-replay ``options`` from the state at its end, as betaA_longer[N]_NAME."""
    src = dst.with_name(dst.name.split("_")[0] + "_replay")
    longer = read_case(dst)
    total = longer.total_steps
    other = dst.with_name(f"{dst.name}_{name}")
    if other.exists():
        shutil.rmtree(other)
    (other / "dump").mkdir(parents=True)
    subprocess.run(replay_command([src / "replay" / "window.contacts",
                                   dst / "replay" / "ext.contacts"],
                                  dst / "replay" / "ext.end.state", total, other, cycle=2,
                                  dump_every=steps_of(longer.dump_seconds),
                                  ledger=other / "ledger.replay.txt", options=options),
                   check=True, stdout=subprocess.DEVNULL)
    write_case(other, longer.replace(case=other.name))
    return other
