"""cases/validation/replay_tables.py: the ensemble statistics by hand."""
from __future__ import annotations

import pytest

from cases.validation.replay_tables import ensemble


def test_ensemble_statistics_by_hand():
    stats = {"a": {1: (300.0, 1.0), 2: (301.0, 2.0)},
             "b": {1: (302.0, 3.0), 2: (303.0, 2.0), 3: (0.0, 0.0)},
             "c": {1: (304.0, 2.0), 2: (305.0, 2.0)}}
    e = ensemble(stats)
    assert sorted(e) == [1, 2]                     # steps common to all
    assert e[1] == pytest.approx({"members": 3, "mean_K": 302.0, "sigma_K": 2.0,
                                  "sd_mean_K": 2.0, "sd_sigma_K": 1.0})
    assert e[2]["sd_sigma_K"] == 0.0 and e[2]["mean_K"] == 303.0


def test_ensemble_table_on_runs_read_from_their_records(tmp_path):
    """ensemble_table over a replayed run and two coupled realisations, all
    copies of one small real run: every deviation from the ensemble is 0,
    and each realisation is compared with the other."""
    import shutil

    from cases.validation.replay_tables import ensemble_table
    from postprocess.case import ReplayRecord, read_case, write_case
    from tests.conftest import REPO
    data = REPO / "tests" / "data" / "run_beta45"
    for name in ("beta45_replay", "beta45_coupled", "beta45_member10007"):
        shutil.copytree(data, tmp_path / name)
    replayed = tmp_path / "beta45_replay"
    write_case(replayed, read_case(replayed).replace(
        replay=ReplayRecord(window=[0, 0], window_revolutions=1, assignment="spread")))
    rows = ensemble_table(tmp_path)
    names = {r["replay"] for r in rows}
    assert names == {"spread", "coupled:coupled", "coupled:member10007"}
    assert sorted({r["t_s"] for r in rows}) == pytest.approx([5000 * 3e-5, 10000 * 3e-5])
    assert all(r["d_mean_K"] == 0.0 and r["d_sigma_K"] == 0.0 for r in rows)
    assert (tmp_path / "replay_validation_ensemble.csv").is_file()
