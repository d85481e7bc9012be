"""A fed floor's discharge log and its steady-state averages,
against queues whose hold-up and residence times are known by construction."""
from __future__ import annotations

import numpy as np
import pytest

from postprocess.continuous import density, hold_up, residence_histogram, steady_state
from postprocess.discharge import DischargeLog, DischargeLogError, read_discharge_log
from postprocess.ledger import WALL_COLUMNS

DT = 3e-5          # s, the deck's time step (the log's steps)


def queue(charge_times: np.ndarray, residence: np.ndarray, t_end: float, every: float = 0.5,
          duty_W: float = 50.0, initial: int = 0):
    """A ledger (rows every ``every`` s) and a discharge log of particles
    charged at ``charge_times`` [s] that leave after ``residence`` [s]."""
    out = charge_times + residence
    t = np.arange(0.0, t_end + every / 2, every)
    charged = np.searchsorted(np.sort(charge_times), t, side="right").astype(float)
    gone = np.searchsorted(np.sort(out), t, side="right").astype(float)
    ledger = {"t_min": t / 60, "particles_charged": charged, "particles_gone": gone,
              "E_loss_J": 0.1 * t, "E_charged_J": 2.0 * charged, "E_gone_J": 3.0 * gone}
    for k, c in enumerate(WALL_COLUMNS):
        ledger[c] = duty_W * t if k == 0 else np.zeros_like(t)
    keep = out <= t_end
    order = np.argsort(out[keep])
    n = int(keep.sum())
    steps_out = np.round(out[keep][order] / DT)
    steps_in = np.round(charge_times[keep][order] / DT)
    log = DischargeLog(steps_out, steps_out * DT, np.arange(initial + 1, initial + n + 1),
                       steps_in, (steps_out - steps_in) * DT, np.full(n, 320.0),
                       np.linspace(310.0, 330.0, n), np.full(n, 0.006))
    return ledger, log


def test_a_fixed_residence_gives_hold_up_and_littles_law_exactly():
    """One particle a second, each 30 s on the floor: 30 on it in steady
    state, throughput 1/s, W = 30 s = L / lambda."""
    times = np.arange(1.0, 600.0, 1.0)
    ledger, log = queue(times, np.full(times.size, 30.0), t_end=600.0)
    h = hold_up(ledger, initial=0)
    assert np.all(h.particles[(h.t_s >= 31) & (h.t_s < 600)] == 30)   # the last left at 600
    st = steady_state(ledger, log, initial=0, t0_s=300.0, t1_s=600.0)
    assert st.throughput_per_s == pytest.approx(1.0, abs=1 / 300)
    assert st.residence_mean_s == pytest.approx(30.0, abs=1e-9)
    assert st.hold_up_mean == pytest.approx(30.0, abs=0.01)
    assert st.little_s == pytest.approx(30.0, abs=0.01)
    assert abs(st.littles_law_sigmas) < 0.01
    assert st.discharged == 300 and st.initial_discharged == 0
    # filling from t = 1 s: 29 on the floor (within 5 % of 30) from t = 29 s on
    assert steady_state(ledger, log, 0, 300.0, 600.0, band=0.05).approach_s == 29.0
    assert steady_state(ledger, log, 0, 300.0, 600.0, band=0.25).approach_s == 23.0
    assert st.heat_duty_W == pytest.approx(50.0)
    assert st.loss_W == pytest.approx(0.1)
    assert st.enthalpy_out_minus_in_W == pytest.approx(3.0 * 1.0 - 2.0 * 1.0, abs=0.02)
    assert st.discharge_T_mean_mean_K == pytest.approx(np.mean(log.T_mean_K[-300:]), abs=0.05)


def test_littles_law_within_its_sampling_error_for_random_residence_times():
    """Poisson arrivals, exponential residence times (an M/M/inf queue):
    the mean residence time of the particles leaving and hold-up over
    throughput agree within their combined standard error."""
    rng = np.random.default_rng(12345)
    times = np.cumsum(rng.exponential(0.5, size=6000))          # 2 per second
    ledger, log = queue(times, rng.exponential(40.0, size=times.size), t_end=times[-1])
    st = steady_state(ledger, log, initial=0, t0_s=600.0, t1_s=2800.0)
    assert st.hold_up_mean == pytest.approx(80.0, rel=0.15)        # lambda W
    assert abs(st.littles_law_sigmas) < 3.0
    assert st.residence_mean_s == pytest.approx(40.0, rel=0.1)
    edges, counts = residence_histogram(log, 10.0)
    assert edges[0] == 0.0 and counts.sum() == len(log)
    assert counts[0] > counts[3] > counts[8]                        # decaying


def test_steady_window_must_lie_inside_the_run():
    ledger, log = queue(np.arange(1.0, 60.0), np.full(59, 5.0), t_end=60.0)
    with pytest.raises(ValueError, match=r"steady window \(50, 70\] s must lie inside the run"):
        steady_state(ledger, log, initial=0, t0_s=50.0, t1_s=70.0)


def test_discharge_log_rows_and_errors(tmp_path):
    """A particle written twice (a run resumed from before its discharge)
    counts once, as last written; a tag given again to a particle that
    joined later is another particle; a short row is named."""
    path = tmp_path / "discharged.txt"
    path.write_text("# fix heat/shells heat: ...\n# step time_s tag ...\n"
                    "100 0.003 7 0 0.003 300 299 0.006\n"
                    "200 0.006 8 10 0.0057 301 300 0.006\n"
                    "150 0.0045 7 0 0.0045 302 301 0.006\n"
                    "400 0.012 7 250 0.0045 303 302 0.006\n")
    log = read_discharge_log(path)
    assert list(log.tag) == [7, 8, 7] and list(log.step) == [150, 200, 400]
    assert list(log.T_surface_K) == [302, 301, 303]
    path.write_text("100 0.003 7 0 0.003 300 299\n")
    with pytest.raises(DischargeLogError, match=r"discharged.txt:1: 7 columns, expected 8"):
        read_discharge_log(path)
    with pytest.raises(DischargeLogError, match="no such discharge log"):
        read_discharge_log(tmp_path / "missing.txt")


def test_density_by_hand():
    """Bins at multiples of the width; the density integrates to one."""
    c, d = density(np.array([300.1, 300.2, 300.7, 301.6]), 0.5)
    assert list(c) == pytest.approx([300.25, 300.75, 301.25, 301.75])
    assert list(d) == pytest.approx([2 / 2.0, 1 / 2.0, 0.0, 1 / 2.0])   # counts / (4 * 0.5)
    assert np.sum(d) * 0.5 == pytest.approx(1.0)
    assert density(np.array([]), 1.0)[0].size == 0


def test_a_hold_up_outside_its_band_at_the_end_has_not_settled():
    """Charged once a second for 60 s, each staying 200 s: the hold-up still
    rises at the window's end, so no time from which on it stays within
    the band: the approach is NaN (no index past the last row)."""
    ledger, log = queue(np.arange(0.0, 60.0), np.full(60, 200.0), t_end=60.0)
    st = steady_state(ledger, log, initial=0, t0_s=30.0)
    assert np.isnan(st.approach_s)
    assert st.hold_up_drift == pytest.approx((60 - 31) / st.hold_up_mean)   # 31 at 30 s, 60 at 60 s
