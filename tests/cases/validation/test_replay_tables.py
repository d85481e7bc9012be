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
