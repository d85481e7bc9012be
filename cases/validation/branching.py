"""How soon a branched bed is another realisation (cases/replay.py
--branch-revolutions): the correlation of the particles' floor exposure
between a bed and its branch, revolution by revolution.

    python -m cases.validation.branching run --from CASE [--revolutions N] [--dump-seconds S]
    python -m cases.validation.branching table [DIR ...]

``run`` continues the case CASE from its latest restart twice for N
revolutions, on one rank each, with particle dumps every S seconds: once as
it is (``continued``) and once with every velocity kicked by at most
casedir.MEMBER_KICK_VELOCITY (``branch``, the kick of the branched beds),
in ``results/branching/<case>``.  Each particle's exposure in revolution n
is the share of that revolution's dumps in which it touches the floor
(postprocess.persistence.off_floor).  The table gives per revolution n after
the branch the correlation, over the particles, of the two beds' exposures,
rho_branch(n), beside the bed's own memory rho_self(j), the correlation of
a particle's exposure in revolution n with its own in revolution n + j
(averaged over n), and the level two unrelated beds reach, 2/sqrt(N)
(N particles; 95 % of unrelated pairs stay below it).  A branch counts as
another realisation from the first n with rho_branch(n) within that level
of rho_self at a lag as long as the run: the branch remembers the original
no more than the bed remembers itself.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cases import casedir
from cases.casedir import REPO
from cases.replay import BRANCH_SEEDS
from postprocess.case import read_case
from postprocess.dumps import read_dump
from postprocess.errors import HearthError, report
from postprocess.persistence import exposure_memory, off_floor
from postprocess.runfiles import dump_files, file_step
from postprocess.tables import write_csv

ROOT = REPO / "results" / "branching"
BEDS = ("continued", "branch")


def continue_case(source: Path, out: Path, revolutions: int, dump_seconds: float,
                  kick_seed: int | None) -> Path:
    """The case ``source`` continued from its latest restart for
    ``revolutions`` into ``out`` with dumps every ``dump_seconds`` (kicked
    with ``kick_seed``, unless None)."""
    casedir.continue_case(source, out, revolutions, dump_seconds, kick_seed)
    return out


def exposures(run: Path, first_step: int, steps_per_revolution: int) -> np.ndarray:
    """(revolutions, particles) share of each revolution's dumps after
    ``first_step`` in which a particle touches the floor, by particle id."""
    by_rev: dict[int, list[np.ndarray]] = {}
    for f in dump_files(run):
        step = file_step(f)
        if step <= first_step:
            continue
        frame = read_dump(f)[0].sorted_by_id()
        rev = (step - first_step - 1) // steps_per_revolution
        by_rev.setdefault(rev, []).append(~off_floor(frame["z"], frame["radius"]))
    return np.array([np.mean(by_rev[k], axis=0) for k in sorted(by_rev)])


def correlation(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.corrcoef(a, b)[0, 1])


def decorrelation(continued: np.ndarray, branch: np.ndarray) -> list[dict]:
    """Per revolution n (1-based) after the branch: rho_branch(n), and the
    bed's own memory rho_self(j = n) averaged over the continued run."""
    n_rev, n_particles = continued.shape
    memory = [1.0, *(exposure_memory(continued) if n_rev >= 2 else [])]
    rows = []
    for n in range(n_rev):
        rows.append({"revolution": n + 1,
                     "rho_branch": correlation(continued[n], branch[n]),
                     "rho_self_lag": float(memory[n]),
                     "unrelated_level": 2.0 / np.sqrt(n_particles)})
    return rows


def cmd_run(a) -> int:
    source = Path(a.source).resolve()
    out = ROOT / source.name
    spec = read_case(source)
    start = file_step(casedir.latest_restart(source))
    for bed, seed in zip(BEDS, (None, BRANCH_SEEDS[0]), strict=True):
        print(f"[{source.name}] {bed}: {a.revolutions} revolutions from step {start}", flush=True)
        continue_case(source, out / bed, a.revolutions, a.dump_seconds, seed)
    return table_of(out, start, spec.steps_per_revolution)


def table_of(out: Path, start: int, P: int) -> int:
    beds = [exposures(out / bed, start, P) for bed in BEDS]
    n = min(len(b) for b in beds)
    rows = decorrelation(beds[0][:n], beds[1][:n])
    write_csv(out / "decorrelation.csv", list(rows[0]), [list(r.values()) for r in rows])
    print(f"{out.name}: revolution  rho_branch  rho_self(lag)  unrelated level")
    for r in rows:
        print(f"{'':{len(out.name)}}  {r['revolution']:10d}  {r['rho_branch']:10.3f}  "
              f"{r['rho_self_lag']:13.3f}  {r['unrelated_level']:15.3f}")
    print(f"-> {out / 'decorrelation.csv'}")
    return 0


def cmd_table(a) -> int:
    dirs = [Path(d) for d in a.dirs] or sorted(d for d in ROOT.glob("*") if d.is_dir())
    for out in dirs:
        spec = read_case(out / BEDS[0])
        table_of(out, casedir.file_step(Path(spec.resumed_from)), spec.steps_per_revolution)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.branching",
                                 description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="continue a case and a kicked branch of it; the table")
    r.add_argument("--from", dest="source", required=True, help="a case with a restart file")
    r.add_argument("--revolutions", type=int, default=6)
    r.add_argument("--dump-seconds", type=float, default=0.25)
    r.set_defaults(func=cmd_run)
    t = sub.add_parser("table", help="the table of runs made before")
    t.add_argument("dirs", nargs="*")
    t.set_defaults(func=cmd_table)
    a = ap.parse_args(argv)
    try:
        return a.func(a)
    except HearthError as exc:
        return report("python -m cases.validation.branching", exc)


if __name__ == "__main__":
    raise SystemExit(main())
