"""The study as jobs of an existing scheduler (SLURM): one job array, one
task per blade angle, and the table after it.

    python -m cases.submit [--dry-run] [--study-dir DIR] [--angles A ...] [--mpi N]
                           [--sbatch-option OPTION ...] [--make-args ARGS] [--matched]

make stays the one definition of a case: array task i runs ``make`` for the
files of angle ANGLES[i] (``beta<A>_loss``, ``beta<A>_adiabatic`` and,
with ``--matched``, ``beta<A>_loss_matched``, each a summary.json target of
the Makefile), and
the last job, started once every task has ended well
(``--dependency=afterok``), runs ``make study``, which finds every case done
and writes the table.  With ``--mpi N`` > 1 each task asks for N tasks and
starts LIGGGHTS by ``srun -n N`` (HEARTH_MPI_LAUNCHER, cases/casedir.py).
The job scripts go to ``DIR/submit/``; ``--dry-run`` writes them and prints
the sbatch commands instead of running them.  Run ``make setup`` once where
the jobs' nodes see the same checkout (a shared file system) before
submitting.  No scheduler of our own: without sbatch on PATH it stops.
"""
from __future__ import annotations

import argparse
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from cases.casedir import MPI_LAUNCHER_VARIABLE, REPO, CaseError
from postprocess.errors import HearthError, report

#: The paper's blade angles [deg], the Makefile's ANGLES.
ANGLES = (0, 15, 30, 45, 60, 75, 90)
#: The files one angle's task makes (Makefile targets under the study directory).
TARGETS = ("beta{a}_loss", "beta{a}_adiabatic")
MATCHED_TARGET = "beta{a}_loss_matched"     # make study STUDY_MATCHED=1
SRUN_LAUNCHER = "srun -n {ranks}"


def targets(matched: bool) -> tuple[str, ...]:
    return TARGETS + ((MATCHED_TARGET,) if matched else ())


def task_targets(study_dir: str, angle: int, matched: bool = False) -> list[str]:
    return [f"{study_dir}/{t.format(a=angle)}/summary.json" for t in targets(matched)]


def array_script(study_dir: str, angles: list[int], mpi: int, make_args: str,
                 options: list[str], matched: bool = False) -> str:
    """The job array's script: task i makes angle ``angles[i]``'s files."""
    lines = ["#!/bin/bash", "#SBATCH --job-name=hearth-study", f"#SBATCH --ntasks={mpi}",
             f"#SBATCH --output={study_dir}/submit/case-%a.out"]
    lines += [f"#SBATCH {o}" for o in options]
    lines += ["set -euo pipefail", f"cd {shlex.quote(str(REPO))}",
              f"angles=({' '.join(str(a) for a in angles)})",
              'angle=${angles[$SLURM_ARRAY_TASK_ID]}']
    if mpi > 1:
        lines.append(f"export {MPI_LAUNCHER_VARIABLE}={shlex.quote(SRUN_LAUNCHER)}")
    files = " ".join(t.replace("{a}", "${angle}") for t in
                     (f"{study_dir}/{x}/summary.json" for x in targets(matched)))
    lines.append(f"${{MAKE:-make}} STUDY_DIR={shlex.quote(study_dir)} MPI={mpi} {make_args} "
                 f"{files}".replace("  ", " "))
    return "\n".join(lines) + "\n"


def table_script(study_dir: str, make_args: str, options: list[str]) -> str:
    """The last job's script: make study (every case done: the table only)."""
    lines = ["#!/bin/bash", "#SBATCH --job-name=hearth-study-table", "#SBATCH --ntasks=1",
             f"#SBATCH --output={study_dir}/submit/table.out"]
    lines += [f"#SBATCH {o}" for o in options]
    lines += ["set -euo pipefail", f"cd {shlex.quote(str(REPO))}",
              f"${{MAKE:-make}} STUDY_DIR={shlex.quote(study_dir)} {make_args} study"
              .replace("  ", " ")]
    return "\n".join(lines) + "\n"


def submit(study_dir: str, angles: list[int], mpi: int, options: list[str], make_args: str,
           dry_run: bool, matched: bool = False) -> list[list[str]]:
    """Write the scripts, then submit them (or print what would be): the
    sbatch commands, in order."""
    bad = [a for a in angles if a not in ANGLES]
    if bad:
        raise CaseError(f"--angles: the study's angles are {', '.join(map(str, ANGLES))} deg "
                        f"(the Makefile's ANGLES), got {', '.join(map(str, bad))}")
    if not 1 <= mpi <= 64:
        raise CaseError(f"--mpi must be an integer number of MPI ranks in [1, 64], got {mpi}")
    if not dry_run and shutil.which("sbatch") is None:
        raise CaseError("sbatch not found on PATH: submit from a SLURM login node, or use "
                        "--dry-run to see the jobs (make -j2 study runs them here)")
    folder = REPO / study_dir / "submit" if not Path(study_dir).is_absolute() \
        else Path(study_dir) / "submit"
    folder.mkdir(parents=True, exist_ok=True)
    cases, table = folder / "cases.sbatch", folder / "table.sbatch"
    if matched:
        make_args = f"STUDY_MATCHED=1 {make_args}".strip()
    cases.write_text(array_script(study_dir, angles, mpi, make_args, options, matched))
    table.write_text(table_script(study_dir, make_args, options))
    first = ["sbatch", "--parsable", f"--array=0-{len(angles) - 1}", str(cases)]
    if dry_run:
        second = ["sbatch", "--parsable", "--dependency=afterok:<array job id>", str(table)]
        print(f"would submit (scripts in {folder}):")
        for cmd in (first, second):
            print("  " + " ".join(cmd))
        for a_index, angle in enumerate(angles):
            print(f"  task {a_index}: angle {angle} deg -> "
                  f"{' '.join(task_targets(study_dir, angle, matched))}")
        return [first, second]
    job = subprocess.run(first, capture_output=True, text=True)
    if job.returncode != 0:
        raise CaseError(f"sbatch refused the job array ({' '.join(first)}): {job.stderr.strip()}")
    job_id = job.stdout.strip().split(";")[0]
    second = ["sbatch", "--parsable", f"--dependency=afterok:{job_id}", str(table)]
    last = subprocess.run(second, capture_output=True, text=True)
    if last.returncode != 0:
        raise CaseError(f"sbatch refused the table job ({' '.join(second)}): "
                        f"{last.stderr.strip()}")
    print(f"submitted: job array {job_id} ({len(angles)} angles), table job "
          f"{last.stdout.strip()} after it; logs in {folder}")
    return [first, second]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.submit", description=__doc__.splitlines()[0])
    ap.add_argument("--dry-run", action="store_true", help="write the scripts, print the commands")
    ap.add_argument("--study-dir", default="results/study")
    ap.add_argument("--angles", type=int, nargs="+", default=list(ANGLES))
    ap.add_argument("--mpi", type=int, default=1, help="MPI ranks per case (srun inside the job)")
    ap.add_argument("--sbatch-option", action="append", default=[], metavar="OPTION",
                    help="a #SBATCH line of both scripts, e.g. --sbatch-option=--time=02:00:00")
    ap.add_argument("--make-args", default="", help="more make variables, e.g. 'MINUTES=30'")
    ap.add_argument("--matched", action="store_true",
                    help="also the rank-matched replays (make study STUDY_MATCHED=1)")
    a = ap.parse_args(argv)
    try:
        submit(a.study_dir, a.angles, a.mpi, a.sbatch_option, a.make_args, a.dry_run, a.matched)
        return 0
    except HearthError as exc:
        return report("python -m cases.submit", exc)


if __name__ == "__main__":
    sys.exit(main())
