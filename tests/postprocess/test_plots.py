"""Figures write a PNG and, beside it, the CSV of exactly the data shown."""
import csv

import numpy as np

from postprocess.plots import plot_replay_against_ensemble


def test_replay_against_ensemble_writes_every_point(tmp_path):
    t = np.array([40.0, 45.0, 50.0])
    panels = {"β = 0°": {"coupled a": (t, np.zeros(3), np.ones(3)),
                         "replay, 2-revolution window": (t, np.full(3, 0.1), np.full(3, -0.2))},
              "β = 90°": {"coupled a": (t[:2], np.zeros(2), np.zeros(2))}}
    png = plot_replay_against_ensemble(panels, tmp_path / "ens.png", tolerance_K=0.3)
    assert png.stat().st_size > 10_000
    rows = list(csv.DictReader(open(png.with_suffix(".csv"))))
    assert len(rows) == 3 + 3 + 2
    replay = [r for r in rows if r["series"].startswith("replay")]
    assert [float(r["d_sigma_K"]) for r in replay] == [-0.2, -0.2, -0.2]
    assert {r["panel"] for r in rows} == {"β = 0°", "β = 90°"}
