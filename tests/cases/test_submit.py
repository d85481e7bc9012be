"""The study as SLURM jobs (cases/submit.py) and the settable MPI launcher
(cases/casedir.py): the job scripts run the Makefile's own targets for the
right angle, the jobs are chained by the array's id, errors name the input."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from cases import casedir
from cases.casedir import CaseError
from tests.conftest import REPO


def submit(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cases.submit", *args], cwd=REPO,
                          capture_output=True, text=True, env=env)


def make_dry(script, task: int | None = None) -> str:
    """What make would run for a job script (MAKE="make -n")."""
    env = dict(os.environ, MAKE="make -n")
    if task is not None:
        env["SLURM_ARRAY_TASK_ID"] = str(task)
    proc = subprocess.run(["bash", str(script)], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return proc.stdout


def test_dry_run_scripts_make_each_angle(tmp_path):
    study = tmp_path / "study"
    proc = submit("--dry-run", "--study-dir", str(study), "--mpi", "2",
                  "--sbatch-option=--time=02:00:00")
    assert proc.returncode == 0, proc.stderr
    assert "sbatch --parsable --array=0-6" in proc.stdout
    assert "--dependency=afterok:<array job id>" in proc.stdout
    cases = (study / "submit" / "cases.sbatch").read_text()
    assert "#SBATCH --ntasks=2" in cases and "#SBATCH --time=02:00:00" in cases
    assert "export HEARTH_MPI_LAUNCHER='srun -n {ranks}'" in cases
    for task, angle in ((0, 0), (3, 45), (6, 90)):
        plan = make_dry(study / "submit" / "cases.sbatch", task)
        assert f"cases.run --angle {angle} --mode loss --minutes 100 --mpi 2 --quiet --replay" \
            in plan
        assert f"--out {study}/beta{angle}_loss" in plan
        assert f"cases.replay --from {study}/beta{angle}_loss --mode adiabatic" in plan
        assert "_loss_matched" not in plan                   # make study STUDY_MATCHED=1 only
        others = {0, 45, 90} - {angle}
        assert not any(f"--angle {a} " in plan for a in others)
    assert "postprocess study-table " + str(study) in make_dry(study / "submit" / "table.sbatch")
    proc = submit("--dry-run", "--study-dir", str(study), "--matched", "--angles", "45")
    assert proc.returncode == 0, proc.stderr
    plan = make_dry(study / "submit" / "cases.sbatch", 0)
    assert f"--mode loss --assignment matched --quiet --out {study}/beta45_loss_matched" in \
        " ".join(plan.replace("\\\n", " ").split())


def test_submission_chains_the_table_to_the_array(tmp_path):
    """With a scheduler's sbatch on PATH (here a stand-in that logs its
    arguments and answers a job id, as `sbatch --parsable` does)."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    log = tmp_path / "sbatch.log"
    (bin_dir / "sbatch").write_text(f"#!/bin/bash\necho \"$@\" >> {log}\n"
                                    "echo $((4000 + $(wc -l < " + str(log) + ")))\n")
    (bin_dir / "sbatch").chmod(0o755)
    env = dict(os.environ, PATH=f"{bin_dir}:{os.environ['PATH']}")
    proc = submit("--study-dir", str(tmp_path / "study"), "--angles", "0", "90", env=env)
    assert proc.returncode == 0, proc.stderr
    calls = log.read_text().splitlines()
    assert calls[0].startswith("--parsable --array=0-1 ")
    assert calls[1].startswith("--parsable --dependency=afterok:4001 ")
    assert "job array 4001 (2 angles), table job 4002" in proc.stdout


def test_submit_errors_name_the_input(tmp_path):
    env = dict(os.environ, PATH="/usr/bin/nonexistent")
    proc = submit("--study-dir", str(tmp_path / "s"), env=env)
    assert proc.returncode == 1 and "sbatch not found on PATH" in proc.stderr
    proc = submit("--dry-run", "--study-dir", str(tmp_path / "s"), "--angles", "0", "50")
    assert proc.returncode == 1 and "--angles" in proc.stderr and "got 50" in proc.stderr
    proc = submit("--dry-run", "--study-dir", str(tmp_path / "s"), "--mpi", "0")
    assert proc.returncode == 1 and "--mpi must be" in proc.stderr and "got 0" in proc.stderr


def test_mpi_launcher_is_settable(monkeypatch):
    monkeypatch.delenv(casedir.MPI_LAUNCHER_VARIABLE, raising=False)
    assert casedir.launcher_command(["-in", "x"], ranks=1, program="prog") == ["prog", "-in", "x"]
    default = casedir.launcher_command(["-in", "x"], ranks=3, program="prog")
    assert default[0] == "mpirun" and default[-5:] == ["-np", "3", "prog", "-in", "x"]
    monkeypatch.setenv(casedir.MPI_LAUNCHER_VARIABLE, "srun --mpi=pmix -n {ranks}")
    assert casedir.launcher_command(["a"], ranks=4, program="prog") == \
        ["srun", "--mpi=pmix", "-n", "4", "prog", "a"]
    for bad in ("srun -n 4", "srun -n {nodes}"):
        monkeypatch.setenv(casedir.MPI_LAUNCHER_VARIABLE, bad)
        with pytest.raises(CaseError, match="HEARTH_MPI_LAUNCHER") as err:
            casedir.launcher_command(["a"], ranks=2, program="prog")
        assert repr(bad) in str(err.value)


def test_a_real_run_uses_the_launcher(tmp_path, monkeypatch):
    """LIGGGHTS on 2 ranks started through the variable: Open MPI's
    --tag-output marks every line of rank 0 and 1."""
    monkeypatch.setenv(casedir.MPI_LAUNCHER_VARIABLE,
                       "mpirun --allow-run-as-root --oversubscribe --tag-output -np {ranks}")
    deck = tmp_path / "in.tiny"
    deck.write_text("atom_style sphere\nregion box block 0 1 0 1 0 1\ncreate_box 1 box\n"
                    "print 'ranks ok'\n")
    cmd = casedir.launcher_command(["-in", str(deck), "-log", "none"], ranks=2)
    proc = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True,
                          env=dict(os.environ, **casedir.MPI_ENV))
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "[1,0]<stdout>:" in proc.stdout and "ranks ok" in proc.stdout
    assert "2 by 1 by 1" in proc.stdout or "1 by 2 by 1" in proc.stdout or \
        "1 by 1 by 2" in proc.stdout
