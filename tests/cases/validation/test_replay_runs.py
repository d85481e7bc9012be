"""cases/validation/replay_runs.py: more coupled realisations of the fast
replay fixture (tests/cases/conftest.py)."""
from __future__ import annotations

import numpy as np
import pytest

from cases.casedir import MEMBER_KICK_VELOCITY, CaseError, perturbation_include
from cases.validation.replay_runs import coupled_twin
from postprocess.case import read_case
from postprocess.dumps import read_dump
from tests.cases.conftest import FAST, P
from tests.conftest import run_case


def test_ensemble_member_is_another_realisation(replayed, twin, tmp_path):
    """A member starts from the twin's state with velocities kicked by at
    most MEMBER_KICK_VELOCITY: the same bed (count, heating within the
    replay tolerance), other trajectories."""
    member = tmp_path / "beta45_member10007"
    coupled_twin(replayed, member)
    include = perturbation_include(member / "perturbation.in", 10007)
    assert f"random(-{MEMBER_KICK_VELOCITY:g},{MEMBER_KICK_VELOCITY:g},10007)" in include.read_text()
    proc = run_case(*FAST, "--minutes", "0.125", "--include", str(include), "--resume",
                    "--out", str(member))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert read_case(member).to_dict()["include_on_resume"] == str(include)
    end = read_dump(member / "dump" / f"particles.{5 * P}.txt")[0].sorted_by_id()
    ref = read_dump(twin / "dump" / f"particles.{5 * P}.txt")[0].sorted_by_id()
    assert end.natoms == ref.natoms == 606
    moved = np.hypot(end["x"] - ref["x"], end["y"] - ref["y"])
    assert np.max(moved) > 1e-4                   # m: the kick has grown, chaos
    assert abs(end["f_Temp"].mean() - ref["f_Temp"].mean()) < 0.3
    for bad in (11, 10001):                       # not above 10000; 73 x 137
        with pytest.raises(CaseError, match=f"seed must be a prime above 10000 .*got {bad}"):
            perturbation_include(tmp_path / "x.in", bad)
