"""Replays from each coupled reference's own mechanics.

The recorded window is cut from the reference's trajectory itself: the
reference's restart at WINDOW_START_MINUTES (kept compressed in its
committed state) is continued by the same deck for W revolutions with fix
heat/shells recording (keyword ``record``), W in WINDOW_REVOLUTIONS, each in
one LIGGGHTS run as the reference ran it, so the recorded mechanics and the
state at the window's end are the reference's (checked: the recording run's
dumps equal the reference's committed rows, `own_mechanics`).  Every
assignment of cases/replay.py then replays that window from its end to the
reference's last time.  The statistics are committed as
``cases/validation/reference/replay/beta<A>_member<K>_<assignment>_w<W>``
(.temperatures.csv, .histogram.csv), the columns of the references.

Windows from several realisations (``ensemble``): each reference's replay
plays its own window, then the same window of the other realisations of its
angle (hearth-replay --window), in turn; committed as
``..._<assignment>_w<W>_r<R>``, R the number of realisations cycled.
"""
from __future__ import annotations

import dataclasses
import gzip
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np

from cases import casedir
from cases import parameters as p
from cases.casedir import REPO, CaseError, steps_of
from cases.replay import ASSIGNMENTS, assignment_options, replay_command
from cases.validation import reference_data as ref
from postprocess.case import ReplayRecord, is_case, read_case, write_case

ROOT = REPO / "results" / "reference_replay"
#: Window lengths replayed [revolutions].
WINDOW_REVOLUTIONS = (2, 4, 8)
WINDOW_PREFIX = "replay/window"


PAPER = ref.PAPER_MECHANICS


def base_dir(angle: float, member: int, mechanics: str = PAPER) -> Path:
    root = ROOT if mechanics == PAPER else ROOT.with_name(f"{ROOT.name}_{mechanics}")
    return root / ref.name(angle, member)


def replay_data(angle: float, member: int, variant: str, mechanics: str = PAPER) -> Path:
    return ref.data_dir(mechanics) / "replay" / f"{ref.name(angle, member)}_{variant}"


def window_start_restart(angle: float, member: int, into: Path, mechanics: str = PAPER) -> Path:
    """The reference's restart at the window start: in its run directory, or
    unpacked from its committed state into ``into``."""
    step = steps_of(ref.WINDOW_START_MINUTES * 60)
    local = ref.run_dir(angle, member, mechanics) / "restart" / f"hearth.{step}.restart"
    if local.exists():
        return local
    packed = ref.state_dir(angle, member, mechanics) / ref.WINDOW_START_RESTART
    packed_step = (json.loads(packed.with_suffix(".json").read_text())["step"]
                   if packed.with_suffix(".json").exists() else None)
    if packed_step != step:
        raise CaseError(f"{ref.name(angle, member)}: no restart at {ref.WINDOW_START_MINUTES:g} min "
                        f"({local} or {packed}); run the reference that far first")
    into.mkdir(parents=True, exist_ok=True)
    out = into / local.name
    with gzip.open(packed, "rb") as src, open(out, "wb") as dst:
        shutil.copyfileobj(src, dst)
    return out


def revolution_steps(spec) -> int:
    """Steps of one revolution of the reference (a test shortens them)."""
    return spec.steps_per_revolution


def record_window(angle: float, member: int, revolutions: int, mechanics: str = PAPER) -> Path:
    """The reference continued from the window start for ``revolutions``,
    recorded: betaA_memberK/window<W> with replay/window.{contacts,start.state,end.state}."""
    src = ref.run_dir(angle, member, mechanics)
    if not is_case(src):     # a new machine: `run` rebuilds it from the state
        raise CaseError(f"{src}: missing; `python -m cases.validation.reference run --angle "
                        f"{angle:g} --member {member} --mechanics {mechanics}` restores it from "
                        f"the committed state")
    spec = read_case(src)
    out = casedir.continuation_dir(src, base_dir(angle, member, mechanics) / f"window{revolutions}")
    start = steps_of(ref.WINDOW_START_MINUTES * 60)
    end = start + revolutions * revolution_steps(spec)
    restart = window_start_restart(angle, member, out / "restart", mechanics)
    prefix = (out / WINDOW_PREFIX).resolve()
    seg = spec.replace(minutes=end * p.TIME_STEP / 60, resumed_from=str(restart.resolve()))
    info = ReplayRecord(window=[start, end], window_revolutions=revolutions,
                        recorded_from=str(src))
    write_case(out, spec.replace(case=out.name, replay=info))
    rc = casedir.run_liggghts(
        casedir.deck_command(out.resolve(), seg, heat_keywords=f"record {prefix} {start} {end} "
                                                               f"record_positions {spec.every}"),
        out.resolve(), seg.minutes, True)
    if rc != 0 or casedir.heating_end(out / "screen.txt") != (end, end):
        raise CaseError(f"{out}: the recording failed; see {out / 'log.liggghts'}")
    return out


def own_mechanics(angle: float, member: int, recording: Path,
                  mechanics: str = PAPER) -> tuple[int, float]:
    """Dumps of the recording run after the window start that the reference
    also has, and the largest difference of any statistic there [K]: 0 when
    the recording is the reference's own trajectory."""
    start = steps_of(ref.WINDOW_START_MINUTES * 60)
    mine = {r[1]: r for r in ref.temperature_rows(recording)[0] if r[1] > start}
    path = ref.data_dir(mechanics) / f"{ref.name(angle, member)}.temperatures.csv"
    rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2) if path.exists() else np.empty((0, 11))
    theirs = {int(r[1]): r for r in rows}
    common = sorted(set(mine) & set(theirs))
    # as committed: 6 decimals
    diff = max((float(np.max(np.abs(np.array([float(f"{v:.6f}") for v in mine[s][2:]])
                                    - theirs[s][2:]))) for s in common), default=float("nan"))
    return len(common), diff


def replay_window(recording: Path, assignment: str, until_step: int,
                  others: list[Path] = ()) -> Path:
    """The recorded window replayed cyclically from its end with one
    assignment; with ``others`` (recordings of other realisations) their
    windows are cycled after it, in turn."""
    spec = read_case(recording)
    suffix = f"_r{1 + len(others)}" if others else ""
    out = recording.with_name(f"{recording.name}_{assignment}{suffix}")
    if out.exists():
        shutil.rmtree(out)
    (out / "dump").mkdir(parents=True)
    window = recording / WINDOW_PREFIX
    more = [(o / WINDOW_PREFIX).with_suffix(".contacts") for o in others]
    subprocess.run(replay_command([window.with_suffix(".contacts")], window.with_suffix(".end.state"),
                                  until_step, out, dump_every=steps_of(spec.dump_seconds),
                                  ledger=out / "ledger.replay.txt", windows=more,
                                  options=assignment_options(assignment, window)),
                   check=True, stdout=subprocess.DEVNULL)
    info = dataclasses.replace(spec.replay, assignment=assignment)
    if others:
        info.realisations = 1 + len(others)
        info.other_windows = [str(m) for m in more]
    write_case(out, spec.replace(case=out.name, replay=info))
    return out


def make(angle: float, member: int, minutes: float,
         mechanics: str = PAPER) -> list[tuple[int, int, float]]:
    """Every window length recorded from the reference and replayed with
    every assignment to ``minutes``; returns (W, shared dumps, largest
    difference [K]) of each recording against the reference."""
    checks = []
    for w in WINDOW_REVOLUTIONS:
        rec = record_window(angle, member, w, mechanics)
        checks.append((w, *own_mechanics(angle, member, rec, mechanics)))
        for assignment in ASSIGNMENTS:
            replay_window(rec, assignment, steps_of(minutes * 60))
    return checks


#: The contact recordings this build's hearth-replay reads: the magic's kind
#: and its versions (liggghts_plugin/physics/hearth_record.h kContactsMagic,
#: read_contacts_header).
CONTACTS_KIND, CONTACTS_VERSIONS = b"HEARTH-CONTACTS", b"3456"


def recording(angle: float, member: int, revolutions: int, mechanics: str = PAPER) -> Path:
    """The window of ``revolutions`` recorded from one reference: the one
    already there if this build reads it, else recorded now (on a new
    machine the reference's directory must be restored first: reference.restore)."""
    rec = base_dir(angle, member, mechanics) / f"window{revolutions}"
    window = rec / WINDOW_PREFIX
    if window.with_suffix(".end.state").exists():
        with open(window.with_suffix(".contacts"), "rb") as f:
            magic = f.read(len(CONTACTS_KIND) + 1)
        if magic[:-1] == CONTACTS_KIND and magic[-1:] in CONTACTS_VERSIONS:
            return rec
    return record_window(angle, member, revolutions, mechanics)


def ensemble(angle: float, members: list[int], minutes: float, revolutions: int,
             assignment: str, mechanics: str = PAPER) -> list[Path]:
    """Each member's window replayed with the others' windows cycled after it."""
    recs = {m: recording(angle, m, revolutions, mechanics) for m in members}
    out = []
    for k, m in enumerate(members):
        others = [recs[o] for o in members[k + 1:] + members[:k]]
        out.append(replay_window(recs[m], assignment, steps_of(minutes * 60), others))
    return out


def collect(angle: float, member: int, mechanics: str = PAPER) -> list[str]:
    """Commit the statistics of every replay of one reference (from its window's end)."""
    (ref.data_dir(mechanics) / "replay").mkdir(parents=True, exist_ok=True)
    names = []
    for run in sorted(base_dir(angle, member, mechanics).glob("window*_*")):
        info = read_case(run).replay
        variant = f"{info.assignment}_w{info.window_revolutions}"
        if info.realisations:
            variant += f"_r{info.realisations}"
        stats, hist = ref.temperature_rows(run)      # its dumps start after the window's end
        base = replay_data(angle, member, variant, mechanics)
        ref.merge_csv(base.with_name(base.name + ".temperatures.csv"), ref.TEMPERATURE_COLUMNS, stats)
        ref.merge_csv(base.with_name(base.name + ".histogram.csv"), ref.HISTOGRAM_COLUMNS, hist)
        names.append(variant)
    return names
