"""A case with the steady-state replay (``python -m cases.run ... --replay``).

Its stages, each known to be done from the case directory and its record, so
that ``--resume`` continues with the first that is not:

1. (window_stage) The coupled deck (mechanics + fix heat/shells) runs whole revolutions of
   the arm, one more at a time from ``--min-revolutions`` on, until the bed's
   contact statistics have settled (postprocess.contact_stats.steady_state:
   the revolution means of the wall and the pair conductance change by less
   than ``--steady-tolerance``), at most ``--max-revolutions``.
2. It runs ``--window-revolutions`` more, still fully coupled, while fix
   heat/shells records every contact's normal force and every position at
   each thermal update (keyword ``record``).
   (beds_stage) With ``--window-realisations R`` (default WINDOW_REALISATIONS) R - 1 more
   beds (placement seeds SEED + 1, ...) run the same coupled deck to the
   window's end and record the same revolutions (replay/realisation<k>/).
3. (replay_stage) ``build/hearth-replay`` advances the shells for the rest of the heating
   time by replaying the windows cyclically, the case's own first, then each
   other bed's in turn (--window), with the same thermal step and energy
   ledger, and writes dumps and ledger rows in the deck's format.
   ``--replay-assignment`` says which recorded history a particle follows in
   each cycle: ``spread`` (default) draws, at every window start, an
   assignment in which the particle ending at x continues the history of a
   particle whose recorded trajectory started near x (Gaussian kernel of
   STITCH_SPREAD_DIAMETERS), so histories mix as the bed does and no particle
   is locked into one exposure; ``stitched`` is the same without the draw (one
   fixed least-squares assignment: particles in short cycles of it repeat
   their exposure forever); ``matched`` re-assigns by surface-temperature rank
   (the coldest particle always continues the coldest history: sigma stays
   high at long times); ``own`` keeps each particle's own history; ``mixed``
   assigns at random.  Measured against coupled runs, and coupled runs
   against each other, in cases/validation/VALIDATION.md.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from cases import casedir
from cases import parameters as p
from cases.casedir import LOSS_SHARES, MODES, REPLAY, CaseError, paper_heat_loss_parameter
from cases.stages import CaseClock, RunOptions, prepare_case
from postprocess.case import CaseSpec, ReplayRecord, is_case, read_case, write_case
from postprocess.contact_stats import read_contact_stats, revolution_means, steady_state
from postprocess.errors import HearthError, report
from postprocess.runfiles import file_step

WINDOW = "window"
WINDOW_PREFIX = f"replay/{WINDOW}"
SEGMENT = "segment"          # coupled segments before the window: replay/segment.<step>


#: How particles are assigned to the recorded histories at each window start
#: (hearth-replay; measured in cases/validation/VALIDATION.md): "stitched" along the
#: trajectory that starts nearest to where the particle is, "spread" likewise
#: but drawn anew each cycle from a Gaussian kernel around that place,
#: "matched" by surface-temperature rank, "own" each its own, "mixed" at random.
ASSIGNMENTS = ("spread", "matched", "stitched", "own", "mixed")
MIX_SEED = 12345
#: Kernel width of "spread" [particle diameters]: about the median distance
#: between a particle's place at the window's end and the nearest recorded
#: start, below which the recording cannot tell which history continues a
#: particle (measured in cases/validation/VALIDATION.md, "spread").
STITCH_SPREAD_DIAMETERS = 0.5
SPREAD_SEED = 7
#: The default replay (issue #29, measured in cases/validation/VALIDATION.md,
#: "The study's coupled cost"): one bed, coupled from MIN_REVOLUTIONS on until
#: its contact statistics settle (revolution 2-4), then one recorded window of
#: WINDOW_REVOLUTIONS.  Run through the whole pipeline against the fully
#: coupled references (python -m cases.validation.reference pipeline), windows
#: of 8, 10, 11 and 12 revolutions from one bed met the ensemble criterion at
#: 0, 45 and 90 deg to 10 min, and at 45 deg to 30 min, as well as the former
#: default (8 coupled revolutions, then three beds' 4-revolution windows:
#: 36 coupled revolutions a case); 8 is the cheapest, about 11 coupled
#: revolutions a case.  Branching the other beds from the first does not pay:
#: a branch's floor exposure stays correlated with the first bed's as long as
#: the bed's own memory lasts (rho 0.25 after 6 revolutions at 90 deg,
#: python -m cases.validation.branching).
WINDOW_REVOLUTIONS = 8
#: A fed floor's window (cases/fed_replay.py): its hold-up wanders by about
#: +-12 % over half-minutes, and a cycled stretch keeps the hold-up it was
#: recorded with; 8 revolutions sampled one phase of it and failed the
#: comparison with coupled fed runs, 16 brought the hold-up inside the coupled
#: spread (cases/validation/VALIDATION.md, "The fed floor's replay with a
#: longer window").
FED_WINDOW_REVOLUTIONS = 16
MIN_REVOLUTIONS = 2
#: Beds whose windows the replay cycles, by default (--window-realisations):
#: one window of WINDOW_REVOLUTIONS from the case's own bed.  More beds
#: (placement seeds + 1, ...) or branches (--branch-revolutions) remain options.
WINDOW_REALISATIONS = 1
MAX_WINDOW_REALISATIONS = 8
REALISATION = "realisation"   # replay/realisation<k>: the other beds
#: How long a run of recorded thermal updates hearth-replay plays as one step
#: (--merge-updates) by default [s], at the real heat capacity: 20 updates of
#: 100 steps of 3e-5 s.  Each contact's conductance is averaged over the run,
#: one implicit step over its time.  Against the update-by-update replay of
#: the study's windows at 0, 45 and 90 deg (same assignments), the mean
#: surface temperature moved by at most 0.8 mK, sigma by 0.1 mK and no
#: particle by more than 1.7 mK over 100 min, at a tenth of the time
#: (cases/validation/VALIDATION.md, "Merged thermal updates").  The error
#: grows with the run over the particles' thermal time scales, which scale
#: with the heat capacity: the default run shrinks with --heat-capacity-factor.
MERGED_RUN_SECONDS = 0.06
#: The longest run hearth-replay accepts (its kMaxMergedUpdates, replay_options.h).
MAX_MERGED_UPDATES = 1000


def assignment_options(assignment: str, prefix: Path) -> list[str]:
    """hearth-replay options for an assignment of ASSIGNMENTS."""
    if assignment == "stitched":
        return ["--stitch", "yes"]
    if assignment == "spread":
        return ["--stitch", "yes", "--spread", str(STITCH_SPREAD_DIAMETERS), "--seed", str(SPREAD_SEED)]
    if assignment == "matched":
        return ["--match", "self" if str(prefix) == "self" else f"{prefix}.start.state"]
    if assignment == "mixed":
        return ["--mix", str(MIX_SEED)]
    return []


def default_merged_updates(spec: CaseSpec) -> int:
    """Recorded updates per replayed step for ``spec`` by default: as many as
    fit in MERGED_RUN_SECONDS times the heat-capacity factor, at least 1."""
    update_seconds = spec.every * spec.time_step_s
    runs = int(MERGED_RUN_SECONDS * spec.heat_capacity_factor / update_seconds + 1e-9)
    return max(1, min(MAX_MERGED_UPDATES, runs))


def check_merged_updates(requested: int) -> int:
    """--merge-updates K within [1, MAX_MERGED_UPDATES], else a CaseError."""
    if not 1 <= requested <= MAX_MERGED_UPDATES:
        raise CaseError(f"--merge-updates must be an integer in [1, {MAX_MERGED_UPDATES}] "
                        f"(recorded thermal updates per replayed step), got {requested}")
    return requested


def merged_updates_for(spec: CaseSpec, requested: int | None, radial: bool = False) -> int:
    """The runs of updates a replay of ``spec`` merges: ``requested`` (None:
    default_merged_updates) for the radial model, 1 for a recording with
    cells played by the cells (their contacts' directions change within a run)."""
    requested = check_merged_updates(
        default_merged_updates(spec) if requested is None else requested)
    return 1 if spec.cells and not radial else requested


#: Simulated minutes between a replay's checkpoints (hearth-replay --checkpoint):
#: a replay stopped (a session's end, a crash) continues from the last one with
#: --resume, exactly as if it had run through.  At 192 cells a minute of the
#: hearth costs about 2 min of wall here (VALIDATION.md), so this loses at most ~10 min.
CHECKPOINT_MINUTES = 5.0
#: The checkpoint of a replay in its case directory; removed when the replay is done.
CHECKPOINT = "replay/replay.checkpoint"


def checkpoint_resumes(out: Path, resume: bool) -> bool:
    """Whether the replay in ``out`` continues from its checkpoint (``resume``
    asked and the checkpoint there); otherwise a checkpoint an earlier replay
    left there is removed, as it is not this replay's."""
    if resume and (out / CHECKPOINT).exists():
        return True
    (out / CHECKPOINT).unlink(missing_ok=True)
    return False


def checkpoint_options(out: Path, spec: CaseSpec, resume: bool) -> list[str]:
    """hearth-replay's checkpoint options for the case in ``out``: every
    CHECKPOINT_MINUTES, and --resume from the one there if ``resume``."""
    checkpoint = out / CHECKPOINT
    every = max(spec.steps_of(CHECKPOINT_MINUTES * 60), 1)
    return (["--checkpoint", str(checkpoint), "--checkpoint-every", str(every)] +
            (["--resume", str(checkpoint)] if resume else []))


def replay_command(contacts: list[Path], state: Path, until: int, out: Path, *,
                   dump_every: int, ledger: Path, options: list[str] = (), cycle: int = 1,
                   ledger_every: int | None = None, progress_every: int | None = None,
                   windows: list[Path] = (), merged_updates: int = 1) -> list[str]:
    """The hearth-replay command line: ``contacts`` in time order (the last
    ``cycle`` of them form the window), then ``windows`` (recordings of other
    realisations, cycled after it in turn), from ``state`` to step ``until``,
    ``merged_updates`` recorded updates per step (merged_updates_for)."""
    cmd = []
    for f in contacts:
        cmd += ["--contacts", str(f)]
    for f in windows:
        cmd += ["--window", str(f)]
    if cycle != 1:
        cmd += ["--cycle", str(cycle)]
    cmd += ["--state", str(state), "--until", str(until), "--out", str(out),
            "--dump-every", str(dump_every), "--ledger", str(ledger)]
    if ledger_every:
        cmd += ["--ledger-every", str(ledger_every)]
    if progress_every:
        cmd += ["--progress-every", str(progress_every)]
    if merged_updates != 1:
        cmd += ["--merge-updates", str(merged_updates)]
    return casedir.launcher_command(cmd + list(options), program=REPLAY)


def realisation_windows(out: Path, spec: CaseSpec) -> list[Path]:
    """The windows of the other beds of a replayed case (their contacts)."""
    info = spec.replay or ReplayRecord()
    return [out / w for w in info.realisation_windows or []]


def record_realisation(out: Path, spec: CaseSpec, options: RunOptions, k: int, start: int,
                       end: int, clock: CaseClock | None = None, label: str | None = None) -> Path:
    """Bed k (placement seed + k) through the coupled deck to step ``end``,
    recording (start, end] as the case's own window: its contacts."""
    sub = out / "replay" / f"{REALISATION}{k}"
    contacts = sub / f"{WINDOW_PREFIX}.contacts"
    if (sub / f"{WINDOW_PREFIX}.end.state").exists():
        return contacts                            # recorded before a resume
    # the case's own record, another placement, coupled to the window's end
    bed = spec.replace(case=sub.name, seed=spec.seed + k, minutes=end * p.TIME_STEP / 60,
                       restart_seconds=2 * spec.minutes * 60, vtk_seconds=1e9, replay=None,
                       resumed_from=None)
    bed_options = RunOptions(out=sub, ranks=options.ranks, include=options.include,
                             thermo_steps=options.thermo_steps, quiet=True)
    sub_dir, sub_spec = prepare_case(bed, bed_options)
    (sub_dir / "replay").mkdir(exist_ok=True)
    return record_bed(sub_dir, sub_spec, options, start, end, spec.every, clock, label,
                      first_step=0, what=f"bed {k} of --window-realisations")


def record_bed(sub: Path, bed: CaseSpec, options: RunOptions, first: int, end: int, every: int,
               clock: CaseClock | None, label: str | None, first_step: int, what: str,
               include: str | None = None) -> Path:
    """The coupled deck of another bed (its directory ``sub``, record ``bed``)
    to step ``end``, recording (first, end] as its window; only the
    recording is kept: its contacts."""
    rc = casedir.run_liggghts(casedir.deck_command(
        sub.resolve(), bed, ranks=options.ranks, include=include,
        thermo_steps=options.thermo_steps,
        heat_keywords=f"record {(sub / WINDOW_PREFIX).resolve()} {first} {end} "
                      f"record_positions {every}"),
        sub, bed.minutes, options.quiet or clock is None,
        progress=clock_of(clock, "bed", first_step, bed.time_step_s), label=label)
    if rc != 0 or casedir.heating_end(sub / "screen.txt") != (end, end):
        raise CaseError(f"{what}: the coupled run to step {end} failed (exit {rc}); "
                        f"see {sub / 'log.liggghts'}")
    for junk in ("dump", "vtk", "restart"):       # only the recording is needed
        shutil.rmtree(sub / junk, ignore_errors=True)
    return sub / f"{WINDOW_PREFIX}.contacts"


#: Seeds of the branched beds' velocity kicks (casedir.perturbation_include;
#: primes above 10000, one per bed k = 1 .. MAX_WINDOW_REALISATIONS - 1).
BRANCH_SEEDS = (10007, 10009, 10037, 10039, 10061, 10067, 10069)


def branch_window(start: int, branch_revolutions: int, window_revolutions: int,
                  steps_per_revolution: int) -> tuple[int, int]:
    """The steps (first, last] a branched bed records: it leaves the case's
    state at the window start ``start``, runs ``branch_revolutions``
    unrecorded, then records ``window_revolutions``."""
    first = start + branch_revolutions * steps_per_revolution
    return first, first + window_revolutions * steps_per_revolution


def record_branch(out: Path, spec: CaseSpec, options: RunOptions, k: int, start: int,
                  branch_revolutions: int, clock: CaseClock | None = None,
                  label: str | None = None) -> Path:
    """Bed k branched from the case's own state at its window start: the
    restart there, every velocity kicked by at most casedir.MEMBER_KICK_VELOCITY
    (seed BRANCH_SEEDS[k - 1]), the coupled deck for ``branch_revolutions``
    (the chaos carries it to another realisation), then its window of the
    case's length recorded: its contacts."""
    P, W = spec.steps_per_revolution, spec.replay.window_revolutions
    first, end = branch_window(start, branch_revolutions, W, P)
    sub = out / "replay" / f"{REALISATION}{k}"
    contacts = sub / f"{WINDOW_PREFIX}.contacts"
    if (sub / f"{WINDOW_PREFIX}.end.state").exists():
        return contacts                            # recorded before a resume
    restart = out / "restart" / f"hearth.{start}.restart"
    if not restart.exists():
        raise CaseError(f"bed {k} of --window-realisations: the case's restart at its window "
                        f"start ({restart}) is missing; run the case again without --resume")
    casedir.continuation_dir(out, sub)             # a branch cut short starts again
    kick = casedir.perturbation_include(sub / "branch.in", BRANCH_SEEDS[k - 1], options.include)
    bed = spec.replace(case=sub.name, minutes=end * p.TIME_STEP / 60, vtk_seconds=1e9,
                       restart_seconds=2 * spec.minutes * 60, replay=None,
                       resumed_from=str(restart.resolve()))
    write_case(sub, bed)
    return record_bed(sub, bed, options, first, end, spec.every, clock, label, first_step=start,
                      what=f"bed {k} of --window-realisations (branched)", include=str(kick))


def recordings(out: Path) -> list[Path]:
    """The contact recordings of a replayed case in time order, window last."""
    segments = sorted((out / "replay").glob(f"{SEGMENT}.*.contacts"),
                      key=file_step)
    return segments + [out / f"{WINDOW_PREFIX}.contacts"]


def _log(out: Path, quiet: bool, message: str) -> None:
    line = f"[{out.name}] {message}"
    with open(out / "replay.log", "a") as f:
        f.write(line + "\n")
    if not quiet:
        print(line, flush=True)


def clock_of(clock: CaseClock | None, stage: str, first_step: int, dt: float):
    """run_liggghts' progress function of a coupled run that starts at heating
    step ``first_step``: the steps booked on ``clock``, the stage and the
    case's time left."""
    if clock is None:
        return None
    clock.start("coupled")

    def progress(t_min: float) -> str:
        clock.advanced(round(t_min * 60 / dt) - first_step)
        return clock.left()
    return progress


def coupled_segment(out: Path, spec: CaseSpec, options: RunOptions, end_step: int,
                    record: str | None = SEGMENT, clock: CaseClock | None = None) -> int:
    """Run (or continue) the coupled deck up to ``end_step``, recording the
    contacts of the segment under replay/<record>.<first step> (the window:
    replay/window); an exit code."""
    # no periodic restarts: a resume starts where a segment ended
    restart = casedir.latest_restart(out)
    first = file_step(restart) if restart else 0
    seg = spec.replace(minutes=end_step * p.TIME_STEP / 60,
                       restart_seconds=2 * spec.minutes * 60,
                       resumed_from=str(restart) if first > 0 else None)
    if seg.resumed_from:
        casedir.set_aside_resumed(out)
    keywords = None
    if record:
        name = WINDOW_PREFIX if record == WINDOW else f"replay/{record}.{first}"
        keywords = f"record {out / name} {first} {end_step} record_positions {spec.every}"
    offset = casedir.screen_size(out / "screen.txt")
    cmd = casedir.deck_command(out, seg, ranks=options.ranks, include=options.include,
                               thermo_steps=options.thermo_steps, heat_keywords=keywords)
    stage = "window" if record == WINDOW else "warm-up"
    rc = casedir.run_liggghts(cmd, out, seg.minutes, options.quiet,
                              progress=clock_of(clock, stage, first, spec.time_step_s),
                              label=f"{out.name}: {stage}" if clock else None)
    casedir.merge_resumed(out)
    end = casedir.heating_end(out / "screen.txt", offset)
    if rc != 0 or end != (end_step, end_step):
        print(f"python -m cases.run: the coupled stage to step {end_step} failed "
              f"(exit {rc}, {end or 'no end line'}); see {out / 'log.liggghts'}; "
              f"resume with --resume", file=sys.stderr)
        return rc or 1
    return 0


# ------------------------------------------------------------------ stages
# Each stage of a replayed case knows from the case directory and its record
# whether it is done, so that --resume continues with the first that is not.

def window_done(out: Path, spec: CaseSpec) -> bool:
    """Stages 1-2: the bed is steady and its window recorded."""
    files = [out / f"{WINDOW_PREFIX}.{s}" for s in ("contacts", "end.state")]
    return bool(spec.replay and spec.replay.window) and all(f.exists() for f in files)


def window_stage(out: Path, spec: CaseSpec, options: RunOptions,
                 clock: CaseClock | None = None) -> tuple[int, CaseSpec | None]:
    """Coupled revolutions until the contact statistics settle, then the
    recorded window: (exit code, the record with its replay part; None when
    the heating ended within the coupled revolutions, summary.json written)."""
    settings = options.replay
    P, total, W = spec.steps_per_revolution, spec.total_steps, settings.window_revolutions
    t0 = time.time()
    restart = casedir.latest_restart(out) if options.resume else None
    done = file_step(restart) // P if restart else 0
    k = max(settings.min_revolutions, done)
    verdict = None
    while True:
        if (k + W) * P >= total:
            _log(out, options.quiet, f"the heating ends within {k + W} revolutions: "
                                     f"fully coupled to the end")
            if clock:
                clock.plan(coupled_steps=total - done * P, replay_steps=0)
            return _finish(out, t0, coupled_segment(out, spec, options, total, record=None,
                                                    clock=clock)), None
        if k * P > done * P:
            rc = coupled_segment(out, spec, options, k * P, clock=clock)
            if rc:
                return rc, spec
            done = k
        means = revolution_means(read_contact_stats(out / "contact_stats.txt"), P)
        verdict = steady_state(means, settings.steady_tolerance, settings.min_revolutions,
                               settings.pair_tolerance)
        _log(out, options.quiet,
             f"revolution {verdict.revolution}: wall conductance changed "
             f"{100 * verdict.wall_change:.1f} % (tolerance {100 * settings.steady_tolerance:g} %), "
             f"pair conductance {100 * verdict.pair_change:.1f} % "
             f"({100 * settings.pair_tolerance:g} %): "
             f"{'steady' if verdict.steady else 'not steady'}")
        if verdict.steady or k >= settings.max_revolutions:
            break
        k += 1
    if not verdict.steady:
        _log(out, options.quiet, f"WARNING: not steady after --max-revolutions "
                                 f"{settings.max_revolutions}; recording the window anyway")
    start, end = k * P, (k + W) * P
    t_window = time.time()
    _log(out, options.quiet, f"recording the window: steps {start}..{end} "
                             f"(revolutions {k}..{k + W})")
    if clock:       # now known: the window's end, for this bed and the others
        clock.plan(coupled_steps=W * P + other_beds_steps(settings, end, P),
                   replay_steps=total - end)
    rc = coupled_segment(out, spec, options, end, record=WINDOW, clock=clock)
    if rc:
        return rc, spec
    now = time.time()
    info = ReplayRecord(window=[start, end], window_revolutions=W,
                        realisations=settings.window_realisations, realisation_windows=[],
                        assignment=settings.assignment,
                        branch_revolutions=settings.branch_revolutions,
                        merged_updates=merged_updates_for(spec, settings.merged_updates),
                        recordings=[str(f.relative_to(out)) for f in recordings(out)],
                        steady=bool(verdict.steady), steady_revolution=k,
                        wall_conductance_change=verdict.wall_change,
                        pair_conductance_change=verdict.pair_change,
                        tolerance=settings.steady_tolerance,
                        pair_tolerance=settings.pair_tolerance,
                        coupled_seconds=now - t0, warmup_seconds=t_window - t0,
                        window_seconds=now - t_window)
    spec = spec.replace(replay=info)
    write_case(out, spec)
    return 0, spec


def beds_done(spec: CaseSpec) -> bool:
    """Stage 2b: every other bed's window recorded."""
    info = spec.replay
    return len(info.realisation_windows or []) + 1 >= (info.realisations or 1)


def beds_stage(out: Path, spec: CaseSpec, options: RunOptions,
               clock: CaseClock | None = None) -> None:
    """The other beds' windows, one by one, each booked in the record as it ends."""
    info = spec.replay
    start, end = info.window
    R = info.realisations or 1
    if info.realisation_windows is None:        # a record from before the other beds
        info.realisation_windows = []
    D = info.branch_revolutions
    for k in range(len(info.realisation_windows) + 1, R):
        t0 = time.time()
        label = f"{out.name}: bed {k} of {R - 1}"
        if D is None:
            _log(out, options.quiet, f"bed {k} of {R - 1} more (seed {spec.seed + k}): "
                                     f"recording steps {start}..{end}")
            window = record_realisation(out, spec, options, k, start, end, clock=clock,
                                        label=label)
        else:
            first, last = branch_window(start, D, info.window_revolutions,
                                        spec.steps_per_revolution)
            _log(out, options.quiet, f"bed {k} of {R - 1} more, branched at step {start} "
                                     f"(kick seed {BRANCH_SEEDS[k - 1]}): {D} revolutions, then "
                                     f"recording steps {first}..{last}")
            window = record_branch(out, spec, options, k, start, D, clock=clock, label=label)
        info.realisation_windows.append(str(window.relative_to(out)))
        info.beds_seconds = (info.beds_seconds or 0.0) + time.time() - t0
        write_case(out, spec)


#: hearth-replay's progress line: the step reached.
REPLAY_PROGRESS = re.compile(r"^hearth-replay: step (\d+) \(t = ([\d.]+) min\), T_mean ([\d.]+) K")
#: hearth-replay's line on resuming: the wall time of the replay's earlier parts.
REPLAY_RESUMED = re.compile(r"^hearth-replay: resumed from .* at step \d+, after ([\d.]+) s of wall$")
#: What a failed replay's message adds (a checkpoint may be there to continue from).
RESUME_HINT = (f"continue it with --resume (from {CHECKPOINT}), or delete that file to "
               f"replay from the start")


def earlier_parts_seconds(log: Path, resumed: bool) -> float:
    """The wall time of a resumed replay's earlier parts, from its last
    resume line in ``log`` (0 for a replay that did not resume); the caller
    adds the part it timed itself, on the clock of the case's own wall time."""
    if not resumed:
        return 0.0
    found = [REPLAY_RESUMED.match(line) for line in log.read_text(errors="replace").splitlines()]
    found = [m for m in found if m]
    return float(found[-1].group(1)) if found else 0.0


def replay_stage(out: Path, spec: CaseSpec, options: RunOptions,
                 clock: CaseClock | None = None) -> int:
    """hearth-replay from the window's end to the end of the heating, then the
    ledger spliced and summary.json: an exit code."""
    t0 = time.time()
    settings, info = options.replay, spec.replay
    P, total, end = spec.steps_per_revolution, spec.total_steps, info.window[1]
    if not REPLAY.exists():
        raise CaseError(f"{REPLAY} missing: run `make build`")
    dump_steps = spec.steps_of(spec.dump_seconds)
    resume = checkpoint_resumes(out, options.resume)          # else from the window's end
    cmd = replay_command([out / f"{WINDOW_PREFIX}.contacts"], out / f"{WINDOW_PREFIX}.end.state",
                         total, out, dump_every=dump_steps, ledger=out / "ledger.replay.txt",
                         ledger_every=options.thermo_steps,
                         windows=windows_for(settings.assignment, realisation_windows(out, spec)),
                         progress_every=max(P, (total - end) // 20 // P * P),
                         merged_updates=info.merged_updates or 1,
                         options=assignment_options(settings.assignment, out / WINDOW_PREFIX) +
                         checkpoint_options(out, spec, resume))
    _log(out, options.quiet, "replaying: " + " ".join(cmd))
    if clock:
        clock.plan(coupled_steps=0, replay_steps=total - end)
        clock.start("replay")
    with open(out / "replay.log", "a") as log:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                errors="replace")
        for line in proc.stdout:
            log.write(line)
            found = REPLAY_PROGRESS.match(line)
            if found and clock:
                clock.advanced(int(found.group(1)) - end)
                if not options.quiet:
                    print(f"[{out.name}: replay] t = {float(found.group(2)):7.2f} of "
                          f"{spec.minutes:g} min, T_mean {float(found.group(3)):.2f} K, elapsed "
                          f"{(time.time() - t0) / 60:6.1f} min, {clock.left()}", flush=True)
        rc = proc.wait()
    if rc != 0:
        print(f"python -m cases.run: hearth-replay failed (exit {rc}); see {out / 'replay.log'}; "
              f"{RESUME_HINT}", file=sys.stderr)
        return rc
    (out / CHECKPOINT).unlink(missing_ok=True)
    info.replay_seconds = time.time() - t0 + earlier_parts_seconds(out / "replay.log", resume)
    info.assignment = settings.assignment
    write_case(out, spec)
    # ledger.txt = the coupled rows up to the window's end + the replay's rows
    ledger = out / "ledger.txt"
    casedir.splice_rows(ledger, ledger, end, out / "ledger.replay.txt", end)
    (out / "ledger.replay.txt").unlink()
    return 0


def run_replayed(out: Path, spec: CaseSpec, options: RunOptions) -> int:
    """The stages above in turn, each skipped where a resumed case has done
    it; returns an exit code (0: summary.json written)."""
    P = spec.steps_per_revolution
    for name, value in (("--every", spec.every), ("--thermo-steps", options.thermo_steps)):
        if P % value:
            raise CaseError(f"--replay: {name} ({value} steps) must divide one revolution "
                            f"({P} steps)")
    (out / "replay").mkdir(exist_ok=True)
    casedir.merge_resumed(out)               # --resume set them aside for a deck run
    t0 = time.time()
    clock = case_clock(out, spec, options)
    if not (options.resume and window_done(out, spec)):
        rc, spec = window_stage(out, spec, options, clock)
        if rc or spec is None:
            return rc
    if not beds_done(spec):
        beds_stage(out, spec, options, clock)
    rc = replay_stage(out, spec, options, clock)
    if rc == 0:
        _log(out, options.quiet, f"replayed to {spec.minutes:g} min in "
                                 f"{(time.time() - t0) / 60:.1f} min")
    return _finish(out, t0, rc)


def case_clock(out: Path, spec: CaseSpec, options: RunOptions) -> CaseClock:
    """What the replayed case still has to run, as far as its record and
    directory tell: the coupled steps of the beds to their windows' ends
    (at least --min-revolutions + --window-revolutions), then the replay."""
    settings, P, total = options.replay, spec.steps_per_revolution, spec.total_steps
    info = spec.replay
    if info and info.window:
        end = info.window[1]
        recorded = len(info.realisation_windows or [])
        coupled = other_beds_steps(settings, end, P, recorded)
    else:
        end = min(total, (settings.min_revolutions + settings.window_revolutions) * P)
        restart = casedir.latest_restart(out) if options.resume else None
        done = file_step(restart) if restart else 0
        coupled = end - done + other_beds_steps(settings, end, P) if end < total \
            else total - done
    return CaseClock(coupled, max(total - end, 0), spec.bed.particles, options.ranks)


def other_beds_steps(settings, end: int, P: int, recorded: int = 0) -> int:
    """Coupled steps of the other beds still to record (``recorded`` done):
    each from t = 0 to the window's end ``end``, or, branched, its
    --branch-revolutions and its window."""
    beds = max(settings.window_realisations - 1 - recorded, 0)
    if settings.branch_revolutions is None:
        return beds * end
    return beds * (settings.branch_revolutions + settings.window_revolutions) * P


def windows_for(assignment: str, windows: list[Path]) -> list[Path]:
    """The other beds' windows an assignment plays: all but with ``matched``,
    which ranks by the own window's start temperatures (one window only)."""
    return [] if assignment == "matched" else windows


def _finish(out: Path, t0: float, rc: int) -> int:
    return rc or casedir.finish(out, t0)


# ------------------------------------------------------- thermal variants

def replay_variant(source: Path, out: Path, mode: str, alpha_A: float | None = None,
                   quiet: bool = False, assignment: str | None = None,
                   flat_walls: bool = False, loss_share: str | None = None,
                   near_contact: float | None = None, radial: bool = False,
                   merged_updates: int | None = None, flat_blade_ends: bool = False,
                   cells: int | None = None, resume: bool = False,
                   cell_shells: int | None = None) -> int:
    """Another thermal mode of a finished replayed case, from its recordings.

    The recordings cover the coupled phase from t = 0 (segments) and the
    window, so hearth-replay plays them once from the initial state with the
    other loss term (exactly what the coupled deck would give: same contacts,
    same thermal step) and then the window cyclically, as the case itself.
    ``loss_share`` reads the loss term over every particle ('all') or the
    exposed ones; a case recorded with 'exposed' holds the exposure of every
    update and so gives both.  ``near_contact`` lowers the near contacts'
    cutoff of a case run with --near-contact (0: touching contacts only, the
    same mechanics without the lens).  ``radial`` plays a case run with
    --cells by the radial model (cells − radial on the same mechanics);
    ``cells`` by another number of cells per shell (the resolution on the same
    mechanics; the start at t = 0 is uniform over each shell, so it regrids
    exactly), ``cell_shells`` with cells in that many outer shells only (the
    inner ones one node each).  ``flat_blade_ends``: the blades' rounded ends flat in eq. 7 (a source run
    with curved ends), the rest as recorded.  ``resume``: continue the variant
    in ``out`` from its replay's last checkpoint (written every
    CHECKPOINT_MINUTES), given the same arguments.
    """
    from postprocess.summary import write_summary

    source = Path(source).resolve()
    out = Path(out).resolve()
    spec = read_case(source) if is_case(source) else None
    info = spec.replay if spec else None
    if not (source / casedir.SUMMARY).exists() or not info:
        raise CaseError(f"--from {source}: not a finished replayed case "
                               f"(python -m cases.run ... --replay)")
    if flat_blade_ends and spec.blade_ends != "curved":
        raise CaseError(f"--flat-blade-ends: {source} was run with --blade-ends "
                        f"{spec.blade_ends}; its blades' ends are flat already")
    files = [source / r for r in info.recordings or []]
    first = source / "replay" / f"{SEGMENT}.0.start.state"
    if not files or not all(f.exists() for f in files) or not first.exists():
        raise CaseError(f"--from {source}: its recordings from t = 0 are missing "
                               f"(recorded by this version of cases/replay.py?)")
    assignment = assignment or info.assignment or ASSIGNMENTS[0]
    if assignment not in ASSIGNMENTS:
        raise CaseError(f"--assignment must be one of {', '.join(ASSIGNMENTS)}, "
                               f"got '{assignment}'")
    if mode not in MODES:
        raise CaseError(f"--mode must be one of {', '.join(MODES)}, got '{mode}'")
    recorded_share = spec.loss_share
    loss_share = loss_share or recorded_share
    if loss_share not in LOSS_SHARES:
        raise CaseError(f"--loss-share must be one of {', '.join(LOSS_SHARES)}, got '{loss_share}'")
    if loss_share == "exposed" and recorded_share != "exposed":
        raise CaseError(f"--loss-share exposed: {source} was run with --loss-share "
                        f"{recorded_share}, its recordings hold no exposure")
    if near_contact is not None and not 0 <= near_contact <= spec.near_contact:
        raise CaseError(f"--near-contact must be in [0, {spec.near_contact:g}] (what {source} "
                        f"recorded, its --near-contact), got {near_contact:g}")
    if near_contact is None:
        near_contact = spec.near_contact
    if radial and not spec.cells:
        raise CaseError(f"--radial: {source} was run with the radial model already (no --cells)")
    if cells is not None:
        if radial:
            raise CaseError("--cells and --radial exclude each other")
        if not spec.cells:
            raise CaseError(f"--cells: {source} was run with the radial model (no --cells): "
                            f"its recordings hold no orientations")
        casedir.check_cell_count("--cells", cells)
    if cell_shells is not None:
        recorded = spec.cell_shells or spec.shells
        if radial or not spec.cells:
            raise CaseError(f"--cell-shells: {source} must be a case run with --cells, played "
                            f"with cells (not --radial)")
        if not 1 <= cell_shells <= recorded:
            raise CaseError(f"--cell-shells must be in [1, {recorded}] (the shells with cells "
                            f"{source} recorded), got {cell_shells}")
    merged_updates = merged_updates_for(
        spec, merged_updates if merged_updates is not None else info.merged_updates, radial)
    if mode == "adiabatic":
        alpha_A = 0.0
    elif alpha_A is None:
        alpha_A = paper_heat_loss_parameter(spec.angle_deg)
    if resume:
        if not (out / CHECKPOINT).exists():
            raise CaseError(f"--resume: {out / CHECKPOINT} is missing (the variant was not "
                            f"started, finished, or ran before checkpoints); run it without "
                            f"--resume")
    else:
        if out.exists():
            shutil.rmtree(out)
        (out / "replay").mkdir(parents=True)
        (out / "dump").mkdir()
        shutil.copytree(source / "geometry", out / "geometry")
        zero = source / "dump" / "particles.0.txt"           # t = 0: the same for all modes
        if cells is not None or cell_shells is not None:     # ... on the variant's cells
            first_dump_on_cells(zero, out / "dump" / zero.name, spec.shells,
                                cells or spec.cells, cell_shells or spec.cell_shells)
        else:
            shutil.copy(zero, out / "dump")
    total = spec.total_steps
    dump_steps = spec.steps_of(spec.dump_seconds)
    P = spec.steps_per_revolution
    windows = windows_for(assignment, realisation_windows(source, spec))
    if not all(w.exists() for w in windows):
        raise CaseError(f"--from {source}: the other beds' windows are missing: "
                        f"{', '.join(str(w) for w in windows if not w.exists())}")
    cmd = replay_command(files, first, total, out, dump_every=dump_steps, ledger=out / "ledger.txt",
                         ledger_every=casedir.DEFAULT_THERMO_STEPS, windows=windows,
                         merged_updates=merged_updates,
                         progress_every=max(P, total // 20 // P * P),
                         options=["--alpha-A", str(alpha_A), "--ambient", str(spec.conditions.T_ambient_K),
                                  "--loss-share", loss_share,
                                  *assignment_options(assignment, Path("self")),
                                  *(["--flat-walls", "yes"] if flat_walls else
                                    ["--flat-walls", "facets"] if flat_blade_ends else []),
                                  *(["--near-contact", f"{near_contact:g}"]
                                    if near_contact != spec.near_contact else []),
                                  *(["--radial", "yes"] if radial else []),
                                  *(["--cells", str(cells)] if cells is not None else []),
                                  *(["--cell-shells", str(cell_shells)]
                                    if cell_shells is not None else []),
                                  *checkpoint_options(out, spec, resume)])
    import dataclasses
    variant = spec.replace(case=out.name, mode=mode, alpha_A_W_per_K=alpha_A, loss_share=loss_share,
                           near_contact=near_contact,
                           blade_ends="flat" if flat_blade_ends or flat_walls else spec.blade_ends,
                           **({"cells": 0, "cell_shells": None} if radial else
                              {"cells": cells} if cells is not None else {}),
                           **({"cell_shells": cell_shells} if cell_shells is not None else {}),
                           replay=dataclasses.replace(
                               info, variant_of=str(source), assignment=assignment,
                               flat_walls=flat_walls, merged_updates=merged_updates,
                               realisation_windows=[str(w) for w in windows]))
    if resume and record_text(read_case(out)) != record_text(variant):
        raise CaseError(f"--resume: {out} holds a variant made with other arguments; give the "
                        f"same ones, or run it anew without --resume")
    write_case(out, variant)
    t0 = time.time()
    with open(out / "replay.log", "a" if resume else "w") as log:
        log.write("replaying: " + " ".join(cmd) + "\n")
        log.flush()
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        print(f"python -m cases.replay: hearth-replay failed (exit {rc}); see {out / 'replay.log'}"
              f"; {RESUME_HINT}", file=sys.stderr)
        return rc
    (out / CHECKPOINT).unlink()
    write_summary(out, wall_seconds=time.time() - t0 +
                  earlier_parts_seconds(out / "replay.log", resume))
    if not quiet:
        print(f"[{out.name}] done: {out / 'summary.json'}", flush=True)
    return 0


def first_dump_on_cells(source: Path, out: Path, shells: int, cells: int,
                        cell_shells: int | None, fix: str = "heat") -> None:
    """The source's t = 0 dump with its surface cells on another partition
    (``cells`` per shell, cells in ``cell_shells`` outer shells): every
    particle's cells are one value at t = 0 (refused otherwise, naming the
    particle), which each of the variant's cells takes, under the variant's
    column names (postprocess/layout.py cell_columns)."""
    from postprocess.layout import cell_columns
    lines = source.read_text().splitlines()
    at = next((i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS")), None)
    if at is None:
        raise CaseError(f"{source}: no ITEM: ATOMS line (not a LIGGGHTS dump)")
    names = lines[at].split()[2:]
    cols = [k for k, n in enumerate(names) if n.startswith(f"f_{fix}_cells[")]
    if not cols or cols != list(range(cols[0], cols[-1] + 1)):
        raise CaseError(f"{source}: no contiguous f_{fix}_cells[..] columns")
    new = [n for n in cell_columns(shells, cells, fix, cell_shells).split()
           if n.startswith(f"f_{fix}_cells[")]
    head = lines[:at] + ["ITEM: ATOMS " + " ".join(names[:cols[0]] + new + names[cols[-1] + 1:])]
    rows = []
    for ln in lines[at + 1:]:
        v = ln.split()
        values = [float(x) for x in v[cols[0]:cols[-1] + 1]]
        if max(values) - min(values) > 1e-9:
            raise CaseError(f"{source}: particle {v[0]}'s surface cells differ by "
                            f"{max(values) - min(values):.3g} K: only a uniform start regrids")
        rows.append(" ".join(v[:cols[0]] + [v[cols[0]]] * len(new) + v[cols[-1] + 1:]))
    out.write_text("\n".join(head + rows) + "\n")


def record_text(spec: CaseSpec) -> str:
    """The record as params.json holds it (to compare a resumed variant's)."""
    import json
    return json.dumps(spec.replace(schema_version=None).to_dict(), sort_keys=True)


def main(argv: list[str] | None = None) -> int:
    import argparse
    ap = argparse.ArgumentParser(prog="python -m cases.replay",
                                 description="another thermal mode of a finished replayed case "
                                             "(the same mechanics, from its recordings)")
    ap.add_argument("--from", dest="source", required=True, help="finished case run with --replay")
    ap.add_argument("--mode", required=True, help="adiabatic or loss")
    ap.add_argument("--alpha-A", type=float, help="loss mode: alpha*A [W/K] (default: Table 2)")
    ap.add_argument("--assignment", help="particles to recorded histories (default: as the "
                                         f"source case; one of {', '.join(ASSIGNMENTS)})")
    ap.add_argument("--out", required=True, help="results directory of the variant")
    ap.add_argument("--flat-walls", action="store_true",
                    help="eq. 7 with every wall flat (r_eff = 2 r), the form before the walls' "
                         "curvature counted: its effect on the same mechanics")
    ap.add_argument("--flat-blade-ends", action="store_true",
                    help="eq. 7 flat at the blades' rounded ends only (a source run with "
                         "--blade-ends curved): their curvature's effect on the same mechanics")
    ap.add_argument("--loss-share", choices=LOSS_SHARES,
                    help="alpha*A over every particle (all) or the exposed ones (default: as "
                         "the source; exposed needs a source run with --loss-share exposed)")
    ap.add_argument("--near-contact", type=float, metavar="F",
                    help="the near contacts' cutoff, at most the source's --near-contact (0: "
                         "touching contacts only, on the same mechanics)")
    ap.add_argument("--radial", action="store_true",
                    help="a case run with --cells, played by the radial model (the same mechanics)")
    ap.add_argument("--cells", type=int, metavar="C",
                    help="a case run with --cells, played by C cells per shell (the same "
                         "mechanics: the resolution's effect)")
    ap.add_argument("--merge-updates", type=int, metavar="K",
                    help="recorded thermal updates played as one step, each contact's "
                         "conductance averaged over them (default: as the source, else "
                         f"those of {MERGED_RUN_SECONDS:g} s times the heat-capacity factor; "
                         "1: update by update)")
    ap.add_argument("--cell-shells", type=int, metavar="M",
                    help="a case run with --cells, played with cells in the outer M shells only "
                         "(the inner ones one node each; M = shells - 1 halves the conduction's "
                         "cost at 192 cells)")
    ap.add_argument("--resume", action="store_true",
                    help="continue the variant in --out from its replay's last checkpoint "
                         f"(every {CHECKPOINT_MINUTES:g} simulated min), with the same arguments")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    try:
        return replay_variant(Path(args.source), Path(args.out), args.mode, args.alpha_A,
                              args.quiet, args.assignment, args.flat_walls, args.loss_share,
                              args.near_contact, args.radial, args.merge_updates,
                              args.flat_blade_ends, args.cells, args.resume, args.cell_shells)
    except (HearthError, OSError) as exc:
        return report("python -m cases.replay", exc)


if __name__ == "__main__":
    raise SystemExit(main())
