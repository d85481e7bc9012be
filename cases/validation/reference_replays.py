"""Replays from each coupled reference's own mechanics (issue 16).

A reference (reference.py) is the default loss-mode deck from t = 0 with
placement seed K + 1.  The mechanics do not depend on the temperatures, so
the replayed case ``python -m cases.run ... --seed K+1 --replay`` is that
same run up to the end of its recorded window (checked: shared_rows), and
replays from there.  For every assignment (cases/replay.py) and windows of
2, 4 and 8 revolutions (replay_runs.extend), its statistics are committed
as ``cases/validation/reference/replay/beta<A>_member<K>_<assignment>_w<W>``
(.temperatures.csv, .histogram.csv), the same columns as the references.
"""
from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np

from cases.casedir import REPO, read_params
from cases.replay import ASSIGNMENTS
from cases import parameters as p
from cases.validation import reference_data as ref
from cases.validation.naming import is_extension, run_dir
from cases.validation.replay_runs import _cases_run, extend, other_replay
from cases.validation.replay_tables import _label

ROOT = REPO / "results" / "reference_replay"
#: Windows longer than the default 2 revolutions, made by `extend`: (name, extra revolutions).
LONGER_WINDOWS = (("longer", 2), ("longer8", 6))


def base_dir(member: int) -> Path:
    return ROOT / f"member{member}"


def replay_data(angle: float, member: int, variant: str) -> Path:
    return ref.DATA / "replay" / f"{ref.name(angle, member)}_{variant}"


def make(angle: float, member: int, minutes: float) -> Path:
    """The replayed case of a reference, its other assignments and longer windows."""
    base = base_dir(member)
    replayed = run_dir(base, angle, "replay")
    if replayed.exists():
        shutil.rmtree(replayed)
    _cases_run("--angle", f"{angle:g}", "--mode", "loss", "--minutes", f"{minutes:g}",
               "--seed", str(member + 1), "--dump-seconds", f"{ref.DUMP_SECONDS:g}",
               "--vtk-seconds", "600", "--restart-seconds", "60", "--quiet",
               "--replay", "--out", str(replayed))
    for assignment in ASSIGNMENTS:
        if assignment != read_params(replayed)["replay"]["assignment"]:
            other_replay(replayed, assignment, minutes, ref.DUMP_SECONDS)
    for name, revolutions in LONGER_WINDOWS:
        extend(argparse.Namespace(out=str(base), angle=angle, revolutions=revolutions, name=name))
    return base


def variants(base: Path, angle: float) -> dict[str, Path]:
    """The replay folders of one angle by variant name <assignment>_w<W>."""
    out = {}
    prefix = f"beta{angle:g}_"
    for run in sorted(base.glob(prefix + "*")):
        if is_extension(run) or not (run / "dump").is_dir():
            continue
        params = read_params(run)
        label = run.name[len(prefix):]
        assignment = params["replay"]["assignment"] if label == "replay" else _label(label)
        out[f"{assignment}_w{params['replay']['window_revolutions']}"] = run
    return out


def shared_rows(angle: float, member: int, replayed: Path) -> tuple[int, float]:
    """Output times up to the window's end, shared by the replayed case and
    its reference, and the largest difference of any statistic there [K]
    (0 when both are the same run, as they should be)."""
    end_min = read_params(replayed)["replay"]["window"][1] * p.TIME_STEP / 60
    mine = {round(r[0], 6): r for r in ref.temperature_rows(replayed)[0] if r[0] <= end_min + 1e-9}
    path = ref.DATA / f"{ref.name(angle, member)}.temperatures.csv"
    theirs = {}
    if path.exists():
        rows = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        theirs = {round(r[0], 6): r for r in rows}
    common = sorted(set(mine) & set(theirs))
    diff = max((float(np.max(np.abs(np.array(mine[t][2:], float) - theirs[t][2:])))
                for t in common), default=float("nan"))
    return len(common), diff


def collect(angle: float, member: int) -> list[str]:
    """Commit the statistics of every replay of one reference."""
    (ref.DATA / "replay").mkdir(parents=True, exist_ok=True)
    names = []
    for variant, run in variants(base_dir(member), angle).items():
        end = read_params(run)["replay"]["window"][1]     # before it: the reference itself
        stats, hist = ref.temperature_rows(run)
        stats, hist = [r for r in stats if r[1] >= end], [r for r in hist if r[1] >= end]
        base = replay_data(angle, member, variant)
        ref.merge_csv(base.with_name(base.name + ".temperatures.csv"), ref.TEMPERATURE_COLUMNS, stats)
        ref.merge_csv(base.with_name(base.name + ".histogram.csv"), ref.HISTOGRAM_COLUMNS, hist)
        names.append(variant)
    return names
