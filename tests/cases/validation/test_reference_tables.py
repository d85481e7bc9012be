"""The comparison of replays with the coupled references: hand-computed
cases, and the committed reference data read back consistently."""
from __future__ import annotations

import csv

import numpy as np
import pytest

from cases.casedir import CaseError
from cases.validation import reference_data as ref
from cases.validation import reference_tables as rt

WIDTH = 0.1


def test_wasserstein_of_point_masses_is_their_distance():
    a, b = np.zeros(20), np.zeros(20)
    a[3], b[11] = 5, 7                                 # counts, not normalised
    assert rt.wasserstein_1(a, b, WIDTH)[0] == pytest.approx(0.8)
    # half at bin 0 and half at bin 2 against all at bin 1: each half moves one bin
    c, d = np.zeros(3), np.zeros(3)
    c[[0, 2]] = 1
    d[1] = 2
    assert rt.wasserstein_1(c, d, WIDTH)[0] == pytest.approx(WIDTH)
    assert rt.wasserstein_1(c, c, WIDTH)[0] == 0.0


def series(name, t, mean, sigma, bins_at=None, n_bins=50):
    """A Series whose every quantity is mean (σ: sigma), 10 particles in one bin per time."""
    t = np.asarray(t, float)
    stats = {q: np.asarray(mean, float) + 0 * t for q in rt.QUANTITIES}
    stats["sigma_K"] = np.asarray(sigma, float) + 0 * t
    counts = np.zeros((t.size, n_bins))
    for i, b in enumerate(bins_at if bins_at is not None else [0] * t.size):
        counts[i, b] = 10
    return rt.Series(name, t, stats, 300 + WIDTH * np.arange(n_bins), counts)


def test_scale_is_the_farthest_realisation_from_the_mean_of_the_others():
    t = [0.5, 1.0]
    refs = [series("beta45_member0", t, [310.0, 320.0], [1.0, 1.0], [0, 0]),
            series("beta45_member1", t, [310.3, 320.0], [1.6, 1.0], [0, 0]),
            series("beta45_member2", t, [310.6, 320.0], [1.0, 1.0], [0, 9])]
    s = rt.ensemble_scale(refs, np.array(t))
    assert s.mean["mean_K"] == pytest.approx([310.3, 320.0])
    # member 0 against (310.3 + 310.6)/2 and member 2 against 310.15: 0.45 both
    assert s.farthest["mean_K"] == pytest.approx([0.45, 0.0])
    # sigma: member 1 is 0.6 from the others' 1.0
    assert s.farthest["sigma_K"] == pytest.approx([0.6, 0.0])
    # at t = 1 member 2 sits 9 bins from the pool of the others
    assert s.farthest_w1_K == pytest.approx([0.0, 0.9])

    inside = rt.compare_replay(series("r", t, [310.0, 320.25], [1.2, 1.25]), s)
    assert inside.deviation["mean_K"] == pytest.approx([0.3, 0.25])
    assert inside.allowed["mean_K"] == pytest.approx([0.45, rt.TOLERANCE_K])
    assert inside.passes()
    # sigma 0.31 K from the mean where the realisations agree: beyond 0.3 K
    outside = rt.compare_replay(series("r", t, [310.3, 320.0], [1.2, 1.31]), s)
    assert not outside.passes()
    assert outside.worst_excess("sigma_K") == pytest.approx(0.01)
    assert outside.worst_excess("mean_K") == pytest.approx(-0.3)


def test_one_realisation_is_no_ensemble():
    with pytest.raises(CaseError, match="at least 2"):
        rt.ensemble_scale([series("beta0_member0", [1.0], [300.0], [0.5])], np.array([1.0]))


def write(data, name, s):
    base = data / name
    stats = [[float(t), int(t * 2e6), *(float(s.stats[q][i]) for q in ("mean_K", "sigma_K")),
              0.0, 0.0, *(float(s.stats[f"p{q}_K"][i]) for q in ref.PERCENTILES)]
             for i, t in enumerate(s.t_min)]
    full = np.zeros((s.t_min.size, len(ref.HISTOGRAM_COLUMNS) - 2), int)
    full[:, :s.counts.shape[1]] = s.counts
    hist = [[float(t), int(t * 2e6), *map(int, full[i])] for i, t in enumerate(s.t_min)]
    ref.merge_csv(base.with_name(name + ".temperatures.csv"), ref.TEMPERATURE_COLUMNS, stats)
    ref.merge_csv(base.with_name(name + ".histogram.csv"), ref.HISTOGRAM_COLUMNS, hist)


def test_summary_of_committed_files(tmp_path):
    (tmp_path / "replay").mkdir()
    t = [0.5, 1.0, 1.5]
    for k, m in enumerate([310.0, 310.2, 310.4]):
        write(tmp_path, f"beta90_member{k}", series("", t, [m] * 3, [2.0, 2.0, 2.0]))
    for k in range(3):   # good: at the mean; bad: sigma 0.5 K too high at the last time only
        write(tmp_path / "replay", f"beta90_member{k}_spread_w2",
              series("", t[1:], [310.2] * 2, [2.1, 2.1]))
        write(tmp_path / "replay", f"beta90_member{k}_own_w2",
              series("", t[1:], [310.2] * 2, [2.0, 2.5]))
    write(tmp_path / "replay", "beta90_member5_own_w2", series("", t, [400.0] * 3, [9.0] * 3))
    rows = {r["variant"]: r for r in rt.summarise(tmp_path)}
    assert set(rows) == {"spread_w2", "own_w2"}
    assert rows["spread_w2"]["passes"] and not rows["own_w2"]["passes"]
    assert rows["own_w2"]["replays"] == 3          # member 5 has no reference: left out
    assert rows["own_w2"]["times"] == 2 and rows["own_w2"]["last_t_min"] == 1.5
    assert rows["own_w2"]["sigma_K_excess"] == pytest.approx(0.2)
    assert rows["spread_w2"]["mean_K_scale"] == pytest.approx(0.3)
    assert rt.summarise(tmp_path, until_min=1.0)[0]["times"] == 1
    # a third realisation still running: left out when the table goes further than it
    write(tmp_path, "beta90_member3", series("", [0.5, 1.0], [310.2] * 2, [2.0] * 2))
    assert rt.summarise(tmp_path)[0]["last_t_min"] == 1.0
    assert rt.summarise(tmp_path, until_min=1.5)[0]["references"] == 3


def test_past_the_ensemble_each_replay_against_its_own_reference(tmp_path):
    """One realisation continued further: beyond --after its replays are held
    to it alone within 0.3 K; the others' replays have no reference there."""
    (tmp_path / "replay").mkdir()
    t = [10.0, 10.5, 11.0, 11.5]
    write(tmp_path, "beta45_member0", series("", t, [320.0, 320.5, 321.0, 321.4], [1.0] * 4))
    write(tmp_path, "beta45_member1", series("", t[:1], [320.1], [1.1]))
    write(tmp_path / "replay", "beta45_member0_spread_w4",
          series("", t, [320.0, 320.6, 321.2, 321.4], [1.0, 1.0, 1.25, 1.0]))
    write(tmp_path / "replay", "beta45_member0_own_w4",
          series("", t, [320.0, 320.5, 321.0, 321.4], [1.0, 1.4, 1.0, 1.0]))
    write(tmp_path / "replay", "beta45_member1_spread_w4", series("", t, [320.0] * 4, [1.0] * 4))
    rows = {(r["variant"], r["member"]): r for r in rt.summarise_single(tmp_path, after_min=10.0)}
    assert set(rows) == {("spread_w4", 0), ("own_w4", 0)}
    good, bad = rows[("spread_w4", 0)], rows[("own_w4", 0)]
    assert good["first_t_min"] == 10.5 and good["last_t_min"] == 11.5 and good["times"] == 3
    assert good["mean_K_worst"] == pytest.approx(0.2) and good["sigma_K_worst"] == pytest.approx(0.25)
    assert good["passes"] and not bad["passes"]
    assert bad["sigma_K_excess"] == pytest.approx(0.1)
    assert rt.summarise_single(tmp_path, after_min=10.0, until_min=10.5)[0]["times"] == 1


def test_committed_references_are_consistent():
    """Every committed reference: 606 particles per histogram, its mean and
    percentiles inside the histogram's range, the mean of the bin centres
    within half a bin of the committed mean."""
    refs, _ = rt.find_runs(ref.DATA)
    assert set(refs) >= {"0", "45", "90"}
    for bases in refs.values():
        for base in bases:
            s = rt.read_series(base)
            assert np.all(s.counts.sum(axis=1) == 606), base
            centres = s.bin_low_K + s.bin_width_K / 2
            from_hist = (s.counts * centres).sum(axis=1) / 606
            assert np.all(np.abs(from_hist - s.stats["mean_K"]) <= s.bin_width_K / 2), base
            assert np.all(np.diff(s.t_min) > 0)
            assert np.all(s.stats["p5_K"] <= s.stats["p50_K"]) and \
                np.all(s.stats["p50_K"] <= s.stats["p95_K"])


def test_changed_columns_are_refused(tmp_path):
    path = tmp_path / "x.histogram.csv"
    path.write_text("t_min,step,298.00,298.25\n0.0,0,606,0\n")
    with pytest.raises(CaseError, match="x.histogram.csv: columns .* would be lost"):
        ref.merge_csv(path, ref.HISTOGRAM_COLUMNS, [])


def test_density_of_pooled_histograms():
    # 10 particles at bin 3 (300.3-300.4 K) in one run, 10 at bin 4 in the other
    a = series("beta45_member0", [1.0], [300.0], [0.1], [3])
    b = series("beta45_member1", [1.0], [300.0], [0.1], [4])
    c, d = rt.density([a, b], 1.0, bin_width=0.5)
    # 0.5 K bins from 300.0: both in the first (300.0-300.5 K), one empty bin after
    assert c == pytest.approx([300.25, 300.75])
    assert d == pytest.approx([2.0, 0.0])          # all mass in one 0.5 K bin: 1 / 0.5 K
    assert rt.peak_count([a, b], 1.0) == 1
    far = series("beta45_member1", [1.0], [300.0], [0.1], [40])
    assert rt.peak_count([a, far], 1.0) == 2         # 300.3 and 304.0 K: bimodal
    with pytest.raises(CaseError, match="multiple of 0.1 K"):
        rt.density([a], 1.0, bin_width=0.25)


def test_figure_of_committed_files(tmp_path, monkeypatch):
    from cases.validation import reference
    (tmp_path / "replay").mkdir()
    for k, m in enumerate([310.0, 310.4]):
        write(tmp_path, f"beta45_member{k}", series("", [10.0], [m], [1.0], [3 + 4 * k]))
    write(tmp_path / "replay", "beta45_member0_spread_w2", series("", [10.0], [310.1], [1.0], [5]))
    monkeypatch.setattr(ref, "DATA", tmp_path)
    png = tmp_path / "dist.png"
    assert reference.main(["figure", "--angles", "45", "--times", "10", "15",
                           "--variants", "spread_w2", "--out", str(png)]) == 0
    with open(png.with_suffix(".csv")) as f:
        rows = list(csv.reader(f))[1:]
    panels = {r[0] for r in rows}
    assert len(panels) == 1 and "paper: σ 2.8 K" in next(iter(panels))   # no output at 15 min: no panel
    assert {r[1] for r in rows} == {"coupled (2)", "replay spread_w2, 1"}


def test_spread_rows_of_two_mechanics(tmp_path):
    """σ per mechanics from the committed references reaching each time, the
    pooled peaks (two heaps of particles 2 K apart: bimodal), the share of
    the first mechanics' gap to the paper the second closes."""
    paper_dir, cal_dir = tmp_path / "paper", tmp_path / "calibrated"
    paper_dir.mkdir()
    cal_dir.mkdir()
    t = [5.0, 10.0]
    for k, sig in enumerate([0.9, 1.1]):
        write(paper_dir, f"beta45_member{k}", series("", t, [320.0] * 2, [1.2, sig]))
    # calibrated: one reference, two heaps 2 K apart at t = 10 (bins 0 and 20)
    two = series("", t, [321.0] * 2, [1.4, 2.0], bins_at=[0, 0])
    two.counts[1, 20] = 10
    write(cal_dir, "beta45_member0", two)
    write(cal_dir, "beta45_member1", series("", t[:1], [321.0], [1.6]))   # only to 5 min
    rows = rt.spread_rows({"paper": paper_dir, "calibrated": cal_dir}, [45.0], t,
                          {("45", 10.0): 2.8}, {("calibrated", "45", 10.0): (1.9, 2)})
    by = {(r["mechanics"], r["t_min"]): r for r in rows}
    assert by[("paper", 10.0)]["ref_sigma_K"] == pytest.approx(1.0)
    assert (by[("paper", 10.0)]["ref_sigma_min_K"], by[("paper", 10.0)]["ref_sigma_max_K"]) == (0.9, 1.1)
    assert by[("paper", 10.0)]["ref_peaks"] == 1
    assert by[("calibrated", 5.0)]["references"] == 2
    assert by[("calibrated", 5.0)]["ref_sigma_K"] == pytest.approx(1.5)
    assert by[("calibrated", 10.0)]["references"] == 1
    assert by[("calibrated", 10.0)]["ref_peaks"] == 2
    assert by[("calibrated", 10.0)]["study_sigma_K"] == 1.9
    # (2.0 - 1.0) / (2.8 - 1.0) of the gap, from the references
    assert by[("calibrated", 10.0)]["gap_closed"] == pytest.approx(1.0 / 1.8)
    assert np.isnan(by[("paper", 10.0)]["gap_closed"])
    assert np.isnan(by[("calibrated", 5.0)]["gap_closed"])   # no paper σ at 5 min
