"""A case with the steady-state replay (``python -m cases.run ... --replay``).

1. The coupled deck (mechanics + fix heat/shells) runs whole revolutions of
   the arm, one more at a time from ``--min-revolutions`` on, until the bed's
   contact statistics have settled (postprocess.contact_stats.steady_state:
   the revolution means of the wall and the pair conductance change by less
   than ``--steady-tolerance``), at most ``--max-revolutions``.
2. It runs ``--window-revolutions`` more, still fully coupled, while fix
   heat/shells records every contact's normal force and every position at
   each thermal update (keyword ``record``).
3. ``build/hearth-replay`` advances the shells for the rest of the heating
   time by replaying that window cyclically, with the same thermal step and
   energy ledger, and writes dumps and ledger rows in the deck's format.
   ``--replay-assignment`` says which recorded history a particle follows in
   each cycle: ``matched`` (default) re-assigns them at every window start by
   surface-temperature rank, so that the hottest particle continues as the
   particle that was hottest at the window's start did; ``own`` keeps each
   particle's own history (it then repeats its window exposure forever and
   sigma grows too large); ``mixed`` assigns them at random (sigma too small).
"""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from cases import parameters as p
from postprocess.contact_stats import read_contact_stats, revolution_means, steady_state

REPO = Path(__file__).resolve().parents[1]
REPLAY = REPO / "build" / "hearth-replay"
WINDOW_PREFIX = "replay/window"


def steps_per_revolution(params: dict) -> int:
    return round(params["conditions"]["rotation_period_s"] / p.TIME_STEP)


#: How particles are assigned to the recorded histories at each window start
#: (hearth-replay; measured in cases/VALIDATION.md): "matched" by
#: surface-temperature rank, "own" each its own, "mixed" at random.
ASSIGNMENTS = ("matched", "own", "mixed")
MIX_SEED = 12345


def assignment_options(assignment: str, prefix: Path) -> list[str]:
    """hearth-replay options for an assignment of ASSIGNMENTS."""
    if assignment == "matched":
        return ["--match", f"{prefix}.start.state"]
    if assignment == "mixed":
        return ["--mix", str(MIX_SEED)]
    return []


def _log(out: Path, quiet: bool, message: str) -> None:
    line = f"[{out.name}] {message}"
    with open(out / "replay.log", "a") as f:
        f.write(line + "\n")
    if not quiet:
        print(line, flush=True)


def run_replayed(args, out: Path, params: dict) -> int:
    """Stages 1-3 above; returns an exit code (0: summary.json written)."""
    from cases import run as runner            # late: cases.run imports this module

    P = steps_per_revolution(params)
    every = params["every"]
    total = round(params["minutes"] * 60 / p.TIME_STEP)
    W = args.window_revolutions
    for name, value in (("--every", every), ("--thermo-steps", args.thermo_steps)):
        if P % value:
            raise runner.CaseError(f"--replay: {name} ({value} steps) must divide one revolution "
                                   f"({P} steps)")
    (out / "replay").mkdir(exist_ok=True)
    for name in runner.RESUMED_FILES:        # --resume set them aside for a deck run
        runner.merge_rows(out, name)
    t0 = time.time()

    def segment(end_step: int, keywords: str | None = None) -> int:
        """Run (or continue) the coupled deck up to end_step."""
        seg = dict(params, minutes=end_step * p.TIME_STEP / 60)
        restart = runner.latest_restart(out)
        seg["resumed_from"] = str(restart) if restart and int(restart.name.split(".")[1]) > 0 \
            else None
        if seg["resumed_from"]:
            for name in runner.RESUMED_FILES:
                if (out / f"{name}.txt").exists():
                    (out / f"{name}.txt").replace(out / f"{name}.before_resume.txt")
        if keywords:
            seg["heat_keywords"] = keywords
        offset = runner.screen_size(out / "screen.txt")
        rc = runner.run_liggghts(runner.command(args, out, seg), out, seg["minutes"], args.quiet)
        for name in runner.RESUMED_FILES:
            runner.merge_rows(out, name)
        end = runner.heating_end(out / "screen.txt", offset)
        if rc != 0 or end != (end_step, end_step):
            print(f"python -m cases.run: the coupled stage to step {end_step} failed "
                  f"(exit {rc}, {end or 'no end line'}); see {out / 'log.liggghts'}; "
                  f"resume with --resume", file=sys.stderr)
            return rc or 1
        return 0

    window_files = [out / f"{WINDOW_PREFIX}.{s}" for s in ("contacts", "end.state")]
    replay_info = params.get("replay") or {}
    if not (args.resume and all(f.exists() for f in window_files) and replay_info.get("window")):
        # -------------------------------------------- 1. until steady
        restart = runner.latest_restart(out) if args.resume else None
        done = int(restart.name.split(".")[1]) // P if restart else 0
        k = max(args.min_revolutions, done)
        verdict = None
        while True:
            if (k + W) * P >= total:
                _log(out, args.quiet, f"the heating ends within {k + W} revolutions: "
                                      f"fully coupled to the end")
                return _finish(args, out, params, t0, segment(total), None)
            if k * P > done * P:
                rc = segment(k * P)
                if rc:
                    return rc
                done = k
            means = revolution_means(read_contact_stats(out / "contact_stats.txt"), P)
            verdict = steady_state(means, args.steady_tolerance, args.min_revolutions)
            _log(out, args.quiet,
                 f"revolution {verdict.revolution}: wall conductance changed "
                 f"{100 * verdict.wall_change:.1f} %, pair conductance {100 * verdict.pair_change:.1f} %"
                 f" (tolerance {100 * args.steady_tolerance:g} %): "
                 f"{'steady' if verdict.steady else 'not steady'}")
            if verdict.steady or k >= args.max_revolutions:
                break
            k += 1
        if not verdict.steady:
            _log(out, args.quiet, f"WARNING: not steady after --max-revolutions "
                                  f"{args.max_revolutions}; recording the window anyway")
        # -------------------------------------------- 2. record the window
        start, end = k * P, (k + W) * P
        prefix = out / WINDOW_PREFIX
        _log(out, args.quiet, f"recording the window: steps {start}..{end} "
                              f"(revolutions {k}..{k + W})")
        rc = segment(end, f"record {prefix} {start} {end} record_positions {every}")
        if rc:
            return rc
        replay_info = {"window": [start, end], "window_revolutions": W,
                       "steady": bool(verdict.steady), "steady_revolution": k,
                       "wall_conductance_change": verdict.wall_change,
                       "pair_conductance_change": verdict.pair_change,
                       "tolerance": args.steady_tolerance,
                       "coupled_seconds": time.time() - t0}
        params["replay"] = replay_info
        (out / "params.json").write_text(json.dumps(params, indent=2) + "\n")
    # -------------------------------------------------- 3. replay
    start, end = replay_info["window"]
    if not REPLAY.exists():
        raise runner.CaseError(f"{REPLAY} missing: run `make build`")
    dump_steps = round(params["dump_seconds"] / p.TIME_STEP)
    cmd = [str(REPLAY), "--contacts", str(out / f"{WINDOW_PREFIX}.contacts"),
           "--state", str(out / f"{WINDOW_PREFIX}.end.state"), "--until", str(total),
           "--out", str(out), "--dump-every", str(dump_steps),
           "--ledger-every", str(args.thermo_steps), "--ledger", str(out / "ledger.replay.txt"),
           "--progress-every", str(max(P, (total - end) // 20 // P * P)),
           *assignment_options(args.replay_assignment, out / WINDOW_PREFIX)]
    _log(out, args.quiet, "replaying: " + " ".join(cmd))
    t1 = time.time()
    with open(out / "replay.log", "a") as log:
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
    if rc != 0:
        print(f"python -m cases.run: hearth-replay failed (exit {rc}); see {out / 'replay.log'}",
              file=sys.stderr)
        return rc
    replay_info["replay_seconds"] = time.time() - t1
    params["replay"] = replay_info
    (out / "params.json").write_text(json.dumps(params, indent=2) + "\n")
    _append_replay_ledger(out, end)
    return _finish(args, out, params, t0, 0, replay_info)


def _append_replay_ledger(out: Path, window_end: int) -> None:
    """ledger.txt = coupled rows up to the window's end + the replay's rows."""
    ledger = out / "ledger.txt"
    lines = ledger.read_text().splitlines()
    header = [l for l in lines if l.startswith("#")]
    coupled = [l for l in lines if l.strip() and not l.startswith("#")
               and int(l.split()[0]) <= window_end]
    replayed = [l for l in (out / "ledger.replay.txt").read_text().splitlines()
                if l.strip() and not l.startswith("#") and int(l.split()[0]) > window_end]
    tmp = out / "ledger.txt.tmp"
    tmp.write_text("\n".join(header + coupled + replayed) + "\n")
    tmp.replace(ledger)
    (out / "ledger.replay.txt").unlink()


def _finish(args, out: Path, params: dict, t0: float, rc: int, replay_info) -> int:
    if rc:
        return rc
    from postprocess.summary import write_summary
    write_summary(out, wall_seconds=time.time() - t0)
    print(f"[{out.name}] done: {out / 'summary.json'}", flush=True)
    return 0
