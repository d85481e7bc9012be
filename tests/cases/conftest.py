"""Fixtures of the replay pipeline on the real deck, shared by tests/cases and
tests/cases/validation: at a fast arm (40 rpm: one revolution = 50,000
steps) so that it fits in a test, a replayed case and its fully coupled twin
continued from the window's end (made once per session)."""
from __future__ import annotations

import pytest

from cases.validation.replay_runs import coupled_twin
from tests.conftest import run_case

P = 50000                                   # steps per revolution at 40 rpm
FAST = ["--angle", "45", "--mode", "loss", "--rpm", "40", "--settle-time", "0.02",
        "--heat-capacity-factor", "0.01", "--dump-seconds", "0.375", "--vtk-seconds", "1.5",
        "--restart-seconds", "1.5", "--thermo-steps", "1000", "--quiet"]



@pytest.fixture(scope="session")
def replayed(tmp_path_factory):
    out = tmp_path_factory.mktemp("replay") / "beta45"
    # the case's own bed only: the coupled twin below follows exactly its mechanics
    proc = run_case(*FAST, "--minutes", "0.125", "--replay", "--min-revolutions", "2",
                    "--window-revolutions", "1", "--steady-tolerance", "0.5", "--pair-tolerance", "0.5",
                    "--window-realisations", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out


@pytest.fixture(scope="session")
def twin(replayed, tmp_path_factory):
    out = tmp_path_factory.mktemp("twin") / "beta45_coupled"
    coupled_twin(replayed, out)
    proc = run_case(*FAST, "--minutes", "0.125", "--resume", "--out", str(out))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out


