"""Shared helpers: run the real launcher on a deck in a temporary directory."""
from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
LAUNCHER = REPO / "build" / "liggghts-hearth"


def run_case(*args: str, timeout: float = 1200) -> subprocess.CompletedProcess:
    """`python -m cases.run ARGS` from the repository root, output captured."""
    return subprocess.run([sys.executable, "-m", "cases.run", *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout)


@dataclass
class DeckRun:
    returncode: int
    output: str
    workdir: Path

    def thermo_rows(self) -> list[list[float]]:
        """Numeric rows of every thermo table in the screen output: from its
        "Step" header to its "Loop time" line, rows of the header's width.
        A line another MPI rank wrote into the table (a warning) is skipped,
        not taken for the table's end."""
        rows, width = [], 0
        for line in self.output.splitlines():
            words = line.split()
            if words and words[0] == "Step":
                width = len(words)
                continue
            if line.startswith("Loop time"):
                width = 0
            if width and len(words) == width:
                try:
                    rows.append([float(w) for w in words])
                except ValueError:
                    pass
        return rows


def run_deck(deck: str, workdir: Path, nprocs: int = 1,
             variables: dict[str, str] | None = None,
             timeout: float = 600) -> DeckRun:
    """Write `deck` to workdir/in.deck and run build/liggghts-hearth on it."""
    if not LAUNCHER.exists():
        pytest.fail(f"{LAUNCHER} missing: run `make build`")
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.deck").write_text(deck)
    cmd = [str(LAUNCHER), "-in", "in.deck", "-log", "log.liggghts"]
    for name, value in (variables or {}).items():
        cmd += ["-var", name, str(value)]
    if nprocs > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe",
               "-np", str(nprocs)] + cmd
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    proc = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, errors="replace",
                          timeout=timeout, env=env)
    return DeckRun(proc.returncode, proc.stdout + proc.stderr, workdir)


@pytest.fixture
def deck_runner(tmp_path):
    def _run(deck: str, name: str = "run", **kw) -> DeckRun:
        return run_deck(deck, tmp_path / name, **kw)
    return _run
