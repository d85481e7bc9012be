"""The replay of a fed floor (``python -m cases.run --feed-rate R --replay``).

A fed floor is an open system: particles are charged, conveyed and
discharged.  Its mechanics do not depend on its temperatures, so the
coupled deck runs only until the floor is steady and through one window,
recorded from t = 0 (fix heat/shells ``record``: who joins, who leaves,
every contact); ``build/hearth-replay`` then plays the recordings once, as
recorded, and the window cyclically to the end of the heating, each
particle at the window's end continuing along the recorded trajectory that
starts nearest to where it is (liggghts_plugin/replay/replay_open.h).

Stages (a resumed case skips what it has):
  1. coupled revolutions from t = 0, one LIGGGHTS run per revolution from
     --min-revolutions on (recorded as replay/segment.<step>), until the
     floor is steady: the initial bed gone a revolution before (at most
     FED_INITIAL_LEFT of the hold-up) and the revolution-mean hold-up changed over the last
     revolution by at most --steady-tolerance or FED_COUNT_SIGMAS / sqrt(hold-up);
  2. the window: --window-revolutions recorded (window.contacts);
  3. the replay from t = 0 to --minutes: ledger.txt, the discharge log and
     the dumps are the replay's (the coupled ones are kept under
     replay/coupled.*), then summary.json.  It is checkpointed every
     CHECKPOINT_MINUTES (cases/replay.py) and a resumed case continues from
     its checkpoint.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cases import casedir
from cases.casedir import REPLAY, CaseError
from cases.replay import (
    CHECKPOINT,
    REPLAY_PROGRESS,
    RESUME_HINT,
    SEGMENT,
    WINDOW,
    WINDOW_PREFIX,
    _finish,
    _log,
    checkpoint_options,
    checkpoint_resumes,
    coupled_segment,
    earlier_parts_seconds,
    record_text,
    recordings,
)
from cases.stages import CaseClock, RunOptions
from postprocess.case import CaseSpec, ReplayRecord, write_case
from postprocess.discharge import DISCHARGE_LOG, FEED_STREAM, JOIN_LOG, read_discharge_log
from postprocess.errors import HearthError
from postprocess.ledger import read_ledger
from postprocess.runfiles import file_step

#: The initial bed counts as gone when at most this share of the hold-up
#: is still from it (particles seen at step 0 not yet in the discharge log):
#: a few of the initial bed may stay for minutes (at 45 deg outward, 3 of
#: 606 were still on the floor after 12 revolutions).
FED_INITIAL_LEFT = 0.1
#: The hold-up's revolution means may move by this many Poisson standard
#: deviations of the count (or --steady-tolerance, the larger) when steady.
FED_COUNT_SIGMAS = 3.0
#: The assignment the open replay uses (the nearest recorded start; fixed).
FED_ASSIGNMENT = "stitched"


@dataclass
class FedSteadiness:
    """The fed floor after ``revolution`` revolutions."""
    revolution: int
    hold_up: float            # revolution-mean hold-up of the last revolution [particles]
    change: float             # its relative change over the last revolution
    initial_left: float       # particles of the initial bed on the floor a revolution ago
    steady: bool


def fed_steadiness(out: Path, spec: CaseSpec, revolution: int, tolerance: float) -> FedSteadiness:
    """Whether the fed floor in ``out`` is steady after ``revolution``
    revolutions: its ledger (hold-up) and discharge log (the initial bed)."""
    ledger = read_ledger(out / "ledger.txt")
    initial = spec.bed.particles
    held = initial + ledger["particles_charged"] - ledger["particles_gone"]
    steps = np.rint(ledger["t_min"] * 60 / spec.time_step_s)
    P = spec.steps_per_revolution
    means = [float(np.mean(held[(steps > (k - 1) * P) & (steps <= k * P)]))
             for k in (revolution - 1, revolution)]
    change = abs(means[1] - means[0]) / max(means[1], 1.0)
    log = read_discharge_log(out / DISCHARGE_LOG)
    # the initial bed gone a revolution ago: the last revolution is the fed floor's own
    left = initial - int(np.sum((log.step_seen == 0) & (log.step <= (revolution - 1) * P)))
    # a count of L fluctuates by about sqrt(L): a small hold-up's revolution
    # means move by more than a batch's contact statistics
    allowed = max(tolerance, FED_COUNT_SIGMAS / np.sqrt(max(means[1], 1.0)))
    steady = change <= allowed and left <= FED_INITIAL_LEFT * means[1]
    return FedSteadiness(revolution, means[1], change, float(left), steady)


def check_fed_replay(spec: CaseSpec, options: RunOptions) -> None:
    """What the fed replay does not do, named."""
    settings = options.replay
    if spec.cells:
        raise CaseError("--feed-rate --replay: the fed floor's replay is radial only; run a fed "
                        "floor with --cells fully coupled (without --replay)")
    if settings.window_realisations != 1 or settings.branch_revolutions is not None:
        raise CaseError("--feed-rate --replay: the fed floor's replay cycles its own window "
                        "(--window-realisations 1, no --branch-revolutions)")
    if settings.merged_updates not in (None, 1):
        raise CaseError("--feed-rate --replay: the fed floor's replay plays update by update "
                        "(no --merge-updates)")


def window_stage(out: Path, spec: CaseSpec, options: RunOptions,
                 clock: CaseClock | None) -> tuple[int, CaseSpec | None]:
    """Stages 1-2: (exit code, the record with its replay part; None when the
    heating ended within the coupled revolutions, summary.json written)."""
    settings = options.replay
    P, total, W = spec.steps_per_revolution, spec.total_steps, settings.window_revolutions
    t0 = time.time()
    restart = casedir.latest_restart(out) if options.resume else None
    done = file_step(restart) // P if restart else 0
    k = max(settings.min_revolutions, done)
    verdict = None
    while True:
        if (k + W) * P >= total:
            _log(out, options.quiet, f"the heating ends within {k + W} revolutions: fully "
                                     f"coupled to the end")
            return _finish(out, t0, coupled_segment(out, spec, options, total, record=None,
                                                    clock=clock)), None
        if k > done:
            rc = coupled_segment(out, spec, options, k * P, clock=clock)
            if rc:
                return rc, spec
            done = k
        verdict = fed_steadiness(out, spec, k, settings.steady_tolerance)
        _log(out, options.quiet,
             f"revolution {k}: hold-up {verdict.hold_up:.1f} (changed "
             f"{100 * verdict.change:.1f} %, tolerance {100 * settings.steady_tolerance:g} %), "
             f"{verdict.initial_left:.0f} of the initial bed left a revolution before: "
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
    if clock:
        clock.plan(coupled_steps=W * P, replay_steps=total)
    rc = coupled_segment(out, spec, options, end, record=WINDOW, clock=clock)
    if rc:
        return rc, spec
    now = time.time()
    info = ReplayRecord(window=[start, end], window_revolutions=W, realisations=1,
                        realisation_windows=[], assignment=FED_ASSIGNMENT, merged_updates=1,
                        recordings=[str(f.relative_to(out)) for f in recordings(out)],
                        steady=bool(verdict.steady), steady_revolution=k,
                        tolerance=settings.steady_tolerance, coupled_seconds=now - t0,
                        warmup_seconds=t_window - t0, window_seconds=now - t_window)
    spec = spec.replace(replay=info)
    write_case(out, spec)
    return 0, spec


#: The coupled run's outputs the replay writes anew, kept under replay/coupled.<name>.
COUPLED_OUTPUTS = ("ledger.txt", DISCHARGE_LOG, JOIN_LOG)


def replay_command(out: Path, spec: CaseSpec, options: RunOptions,
                   resume: bool = False) -> list[str]:
    """hearth-replay of the fed floor from t = 0 to the end of the heating,
    checkpointed (cases/replay.py CHECKPOINT_MINUTES); ``resume``: from the
    checkpoint in ``out``."""
    info = spec.replay
    first = out / "replay" / f"{SEGMENT}.0.start.state"
    cmd = []
    for f in info.recordings:
        cmd += ["--contacts", str(out / f)]
    P, total = spec.steps_per_revolution, spec.total_steps
    cmd += ["--state", str(first), "--until", str(total), "--out", str(out),
            "--dump-every", str(spec.steps_of(spec.dump_seconds)),
            "--ledger", str(out / "ledger.txt"), "--ledger-every", str(options.thermo_steps),
            "--discharge-log", str(out / DISCHARGE_LOG), "--join-log", str(out / JOIN_LOG),
            "--period", str(P),
            "--progress-every", str(max(P, total // 20 // P * P))]
    if spec.feed.stream:
        cmd += ["--feed-stream", str(out / FEED_STREAM)]
    cmd += checkpoint_options(out, spec, resume)
    return casedir.launcher_command(cmd, program=REPLAY)


def replay_stage(out: Path, spec: CaseSpec, options: RunOptions,
                 clock: CaseClock | None) -> int:
    """Stage 3: the replay from t = 0; an exit code."""
    t0 = time.time()
    if not REPLAY.exists():
        raise CaseError(f"{REPLAY} missing: run `make build`")
    for name in COUPLED_OUTPUTS:                 # the coupled ones, kept once
        kept = out / "replay" / f"coupled.{name}"
        if not kept.exists() and (out / name).exists():   # (no join log before this build)
            shutil.copy(out / name, kept)
    resume = checkpoint_resumes(out, options.resume)          # else from t = 0
    cmd = replay_command(out, spec, options, resume)
    _log(out, options.quiet, "replaying: " + " ".join(cmd))
    if clock:
        clock.plan(coupled_steps=0, replay_steps=spec.total_steps)
        clock.start("replay")
    with open(out / "replay.log", "a") as log:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                errors="replace")
        for line in proc.stdout:
            log.write(line)
            if line.startswith("hearth-replay: WARNING") and not options.quiet:
                print(f"[{out.name}] {line.strip()}", file=sys.stderr, flush=True)
            found = REPLAY_PROGRESS.match(line)
            if found and clock:
                clock.advanced(int(found.group(1)))
                if not options.quiet:
                    print(f"[{out.name}: replay] t = {float(found.group(2)):7.2f} of "
                          f"{spec.minutes:g} min, elapsed {(time.time() - t0) / 60:6.1f} min, "
                          f"{clock.left()}", flush=True)
        rc = proc.wait()
    if rc != 0:
        print(f"python -m cases.run: hearth-replay failed (exit {rc}); see {out / 'replay.log'}; "
              f"{RESUME_HINT}", file=sys.stderr)
        return rc
    (out / CHECKPOINT).unlink(missing_ok=True)
    spec.replay.replay_seconds = time.time() - t0 + earlier_parts_seconds(out / "replay.log",
                                                                          resume)
    write_case(out, spec)
    return 0


def _ledger_every(run: Path, spec: CaseSpec) -> int:
    """The interval of a run's ledger rows [steps] (its first two rows)."""
    t = read_ledger(run / "ledger.txt")["t_min"]
    return max(1, int(round((t[1] - t[0]) * 60 / spec.time_step_s))) if len(t) > 1 \
        else casedir.DEFAULT_THERMO_STEPS


def fed_variant(source: Path, out: Path, ambient_K: float | None = None,
                stream: Path | None = None, quiet: bool = True, resume: bool = False) -> int:
    """Another thermal run of a replayed fed floor on its very mechanics: its
    recordings from t = 0 played with the loss term's reference ``ambient_K``
    and the charge from ``stream`` (another floor's discharge log, copied to
    OUT/feed_stream.txt; None: the source's feed).  OUT gets the case record
    (replay.variant_of: the source), ledger.txt, the discharge log, the dumps
    and summary.json, as a run of its own; an exit code.  The replay is
    checkpointed (cases/replay.py CHECKPOINT_MINUTES); ``resume``: an
    unfinished OUT of the same record and stream continues from its
    checkpoint, any other OUT starts again."""
    import dataclasses
    import filecmp

    from postprocess.case import is_case, read_case
    from postprocess.discharge import read_discharge_log as read_log
    source, out = Path(source).resolve(), Path(out).resolve()
    spec = read_case(source) if is_case(source) else None
    if spec is None or not spec.feed or not spec.replay or not spec.replay.recordings or \
            not (source / "summary.json").exists():
        raise CaseError(f"{source}: not a finished replayed fed floor "
                        f"(python -m cases.run --feed-rate R --replay)")
    if stream is not None:
        charged = int(read_ledger(source / "ledger.txt")["particles_charged"][-1])
        rows = len(read_log(Path(stream)))
        if rows < charged:
            raise CaseError(f"{stream}: {rows} particles, the floor {source.name} charges "
                            f"{charged} over its run: give a longer stream")
    feed = spec.feed
    if stream is not None:
        feed = dataclasses.replace(feed, stream=str(Path(stream).resolve()), temperature_K=None)
    conditions = spec.conditions if ambient_K is None else \
        dataclasses.replace(spec.conditions, T_ambient_K=float(ambient_K))
    variant = spec.replace(case=out.name, conditions=conditions, feed=feed,
                           replay=dataclasses.replace(spec.replay, variant_of=str(source)),
                           resumed_from=None)
    feed_file = Path(stream) if stream is not None else source / FEED_STREAM
    try:
        resume = (resume and (out / CHECKPOINT).exists() and is_case(out) and
                  record_text(read_case(out)) == record_text(variant) and
                  (not feed.stream or filecmp.cmp(feed_file, out / FEED_STREAM, shallow=False)))
    except (OSError, HearthError):      # a record or stream not there, or unreadable
        resume = False
    if not resume:
        if out.exists():
            shutil.rmtree(out)
        (out / "dump").mkdir(parents=True)
        (out / CHECKPOINT).parent.mkdir()
        shutil.copytree(source / "geometry", out / "geometry")
        if feed.stream:
            shutil.copyfile(feed_file, out / FEED_STREAM)
        write_case(out, variant)
    cmd = []
    for f in spec.replay.recordings:
        cmd += ["--contacts", str(source / f)]
    P, total = spec.steps_per_revolution, spec.total_steps
    cmd += ["--state", str(source / "replay" / f"{SEGMENT}.0.start.state"), "--until", str(total),
            "--out", str(out), "--dump-every", str(spec.steps_of(spec.dump_seconds)),
            "--ledger", str(out / "ledger.txt"),
            "--ledger-every", str(_ledger_every(source, spec)),
            "--discharge-log", str(out / DISCHARGE_LOG), "--join-log", str(out / JOIN_LOG),
            "--ambient", f"{conditions.T_ambient_K:.9g}", "--period", str(P),
            "--progress-every", str(max(P, total // 20 // P * P))]
    if feed.stream:
        cmd += ["--feed-stream", str(out / FEED_STREAM)]
    cmd += checkpoint_options(out, variant, resume)
    t0 = time.time()
    with open(out / "replay.log", "a" if resume else "w") as log:
        log.write("replaying: " + " ".join(cmd) + "\n")
        log.flush()
        rc = subprocess.run(casedir.launcher_command(cmd, program=REPLAY), stdout=log,
                            stderr=subprocess.STDOUT).returncode
    if rc != 0 and resume:               # a checkpoint hearth-replay refused: from the start
        print(f"hearth-replay did not continue {out} from its checkpoint (see "
              f"{out / 'replay.log'}); replaying it from the start", file=sys.stderr)
        return fed_variant(source, out, ambient_K, stream, quiet, resume=False)
    if rc != 0:
        print(f"hearth-replay failed (exit {rc}); see {out / 'replay.log'}", file=sys.stderr)
        return rc
    (out / CHECKPOINT).unlink(missing_ok=True)
    from postprocess.summary import write_summary
    write_summary(out, wall_seconds=time.time() - t0 +
                  earlier_parts_seconds(out / "replay.log", resume))
    if not quiet:
        print(f"[{out.name}] done: {out / 'summary.json'}", flush=True)
    return 0


def run_fed_replayed(out: Path, spec: CaseSpec, options: RunOptions) -> int:
    """The stages in turn; an exit code (0: summary.json written)."""
    P = spec.steps_per_revolution
    for name, value in (("--every", spec.every), ("--thermo-steps", options.thermo_steps)):
        if P % value:
            raise CaseError(f"--replay: {name} ({value} steps) must divide one revolution "
                            f"({P} steps)")
    (out / "replay").mkdir(exist_ok=True)
    casedir.merge_resumed(out)
    t0 = time.time()
    settings = options.replay
    coupled = min(spec.total_steps, (settings.min_revolutions + settings.window_revolutions) * P)
    clock = CaseClock(coupled, spec.total_steps, spec.bed.particles, options.ranks)
    window = out / f"{WINDOW_PREFIX}.end.state"
    if not (options.resume and spec.replay and spec.replay.window and window.exists()):
        rc, spec = window_stage(out, spec, options, clock)
        if rc or spec is None:
            return rc
    rc = replay_stage(out, spec, options, clock)
    if rc == 0:
        _log(out, options.quiet, f"replayed to {spec.minutes:g} min in "
                                 f"{(time.time() - t0) / 60:.1f} min")
    return _finish(out, t0, rc)
