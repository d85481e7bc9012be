"""Continuous operation of a fed floor (particles charged at the rim and
discharged at the shaft): hold-up, throughput,
residence times, discharge temperatures, the floor's heat duty and Little's
law, from the ledger (fix heat/shells' turnover columns) and the discharge
log (postprocess.discharge)."""
from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from postprocess.case import PARAMS, CaseSpec, read_case
from postprocess.discharge import DISCHARGE_LOG, DischargeLog, read_discharge_log
from postprocess.errors import HearthError
from postprocess.ledger import WALL_COLUMNS, read_ledger
from postprocess.tables import TableFormatError, write_csv

#: the band around the steady window's mean hold-up that counts as arrived
#: (SteadyState.approach_s), relative
APPROACH_BAND = 0.10


class FedRunError(HearthError, ValueError):
    """A run that is not a fed case, or a steady window outside the run."""


@dataclass
class HoldUp:
    """Particles on the floor over time: initial + charged - gone."""
    t_s: np.ndarray
    particles: np.ndarray


def hold_up(ledger: dict[str, np.ndarray], initial: int) -> HoldUp:
    """The hold-up at every ledger row (``initial``: the bed at t = 0)."""
    n = initial + ledger["particles_charged"] - ledger["particles_gone"]
    return HoldUp(ledger["t_min"] * 60.0, n)


@dataclass
class SteadyState:
    """Time averages over the window (t0_s, t1_s] of a fed floor, and
    Little's law: the mean residence time W of the particles discharged in
    the window against hold-up / throughput, with their sampling errors."""
    t0_s: float
    t1_s: float
    hold_up_mean: float              # particles, time-mean
    hold_up_drift: float             # (last - first) / mean over the window
    approach_s: float                # from when on the hold-up stays within the band of its mean
    throughput_per_s: float          # particles discharged per second
    discharged: int                  # in the window
    initial_discharged: int          # of them from the initial bed (seen at t = 0)
    residence_mean_s: float          # W
    residence_sd_s: float
    residence_se_s: float            # standard error of W
    little_s: float                  # hold-up / throughput
    little_se_s: float               # its error from the Poisson count of the throughput
    littles_law_sigmas: float        # (W - L/lambda) in combined standard errors
    discharge_T_surface_mean_K: float
    discharge_T_surface_sd_K: float
    discharge_T_mean_mean_K: float
    discharge_T_mean_sd_K: float
    heat_duty_W: float               # walls' heat into the particles, per second
    loss_W: float
    enthalpy_out_minus_in_W: float   # (gone - charged) per second

    def row(self) -> dict:
        return asdict(self)


def _rate(t: np.ndarray, y: np.ndarray, t0: float, t1: float) -> float:
    """(y(t1) - y(t0)) / (t1 - t0), y interpolated linearly in t."""
    return float((np.interp(t1, t, y) - np.interp(t0, t, y)) / (t1 - t0))


def steady_state(ledger: dict[str, np.ndarray], log: DischargeLog, initial: int,
                 t0_s: float, t1_s: float | None = None,
                 band: float = APPROACH_BAND) -> SteadyState:
    """Averages over (t0_s, t1_s] (t1: the ledger's last time); the approach:
    the first ledger time from which on, to t1, the hold-up stays within
    ``band`` (relative) of its window mean (NaN: outside it at t1)."""
    h = hold_up(ledger, initial)
    t1_s = float(h.t_s[-1]) if t1_s is None else t1_s
    if not (h.t_s[0] <= t0_s < t1_s <= h.t_s[-1] + 1e-9):
        raise FedRunError(f"steady window ({t0_s:g}, {t1_s:g}] s must lie inside the run "
                         f"({h.t_s[0]:g}, {h.t_s[-1]:g}] s")
    inside = (h.t_s >= t0_s) & (h.t_s <= t1_s)
    # time-mean of the hold-up: trapezoids on the ledger rows inside
    ts, ns = h.t_s[inside], h.particles[inside]
    L = float(np.trapezoid(ns, ts) / (ts[-1] - ts[0])) if ts.size > 1 else float(ns.mean())
    drift = float((ns[-1] - ns[0]) / L) if L > 0 else 0.0
    upto = h.t_s <= t1_s
    outside = np.flatnonzero(np.abs(h.particles[upto] - L) > band * L)
    if not outside.size:
        approach = float(h.t_s[0])
    elif outside[-1] + 1 < np.count_nonzero(upto):
        approach = float(h.t_s[outside[-1] + 1])
    else:                        # outside the band at the window's end: not settled
        approach = float("nan")
    out = log.select((log.time_s > t0_s) & (log.time_s <= t1_s))
    T = t1_s - t0_s
    n = len(out)
    lam = n / T
    W = float(out.residence_s.mean()) if n else float("nan")
    sd = float(out.residence_s.std(ddof=1)) if n > 1 else float("nan")
    se = sd / np.sqrt(n) if n > 1 else float("nan")
    little = L / lam if lam > 0 else float("inf")
    little_se = little / np.sqrt(n) if n else float("nan")     # Poisson count of lambda
    sigmas = float((W - little) / np.hypot(se, little_se)) if n > 1 else float("nan")
    walls = sum(ledger[c] for c in WALL_COLUMNS)
    t = ledger["t_min"] * 60.0
    return SteadyState(
        t0_s, t1_s, L, drift, approach, lam, n, int(np.sum(out.step_seen == 0)), W, sd, se, little,
        little_se, sigmas,
        float(out.T_surface_K.mean()) if n else float("nan"),
        float(out.T_surface_K.std()) if n else float("nan"),
        float(out.T_mean_K.mean()) if n else float("nan"),
        float(out.T_mean_K.std()) if n else float("nan"),
        _rate(t, walls, t0_s, t1_s), _rate(t, ledger["E_loss_J"], t0_s, t1_s),
        _rate(t, ledger["E_gone_J"] - ledger["E_charged_J"], t0_s, t1_s))


def residence_histogram(log: DischargeLog, bin_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(left edges [s], counts) of the residence times in bins of ``bin_s``."""
    if len(log) == 0:
        return np.zeros(0), np.zeros(0, dtype=int)
    top = np.ceil(log.residence_s.max() / bin_s) * bin_s
    edges = np.arange(0.0, top + bin_s / 2, bin_s)
    counts, _ = np.histogram(log.residence_s, bins=edges)
    return edges[:-1], counts


def density(values: np.ndarray, bin_width: float) -> tuple[np.ndarray, np.ndarray]:
    """(bin centres, density per unit of ``values``) in bins of ``bin_width``
    aligned at its multiples; empty input gives empty arrays."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return np.zeros(0), np.zeros(0)
    lo = np.floor(values.min() / bin_width) * bin_width
    hi = (np.floor(values.max() / bin_width) + 1) * bin_width
    edges = np.arange(lo, hi + bin_width / 2, bin_width)
    counts, _ = np.histogram(values, bins=edges)
    return edges[:-1] + bin_width / 2, counts / (values.size * bin_width)


def read_run(run: str | Path) -> tuple[dict[str, np.ndarray], DischargeLog, int, CaseSpec]:
    """The ledger, the discharge log, the initial bed and the record of a fed case."""
    run = Path(run)
    spec = read_case(run)
    if not spec.feed:
        raise FedRunError(f"{run / PARAMS}: no 'feed', not a fed case "
                          f"(python -m cases.run ... --feed-rate R)")
    return (read_ledger(run / "ledger.txt"), read_discharge_log(run / DISCHARGE_LOG),
            spec.bed.particles, spec)


def continuous_of_run(run_dir: str | Path, from_min: float | None = None,
                      bin_seconds: float = 5.0) -> Path:
    """A fed floor's steady window from ``from_min`` [min] (default half the
    run) to its end: RUN/continuous.csv (the window's averages and Little's
    law), holdup.csv/.png, residence.csv/.png (bins of ``bin_seconds``);
    prints a summary line and continuous.csv's path."""
    from postprocess.plots import line_plot
    run = Path(run_dir)
    ledger, log, initial, spec = read_run(run)
    t_end = float(ledger["t_min"][-1] * 60)
    t0 = from_min * 60 if from_min is not None else t_end / 2
    st = steady_state(ledger, log, initial, t0, t_end)
    row = st.row()
    write_csv(run / "continuous.csv", ["case", "angle_deg", "feed_rate_per_s", "rpm", *row],
              [[run.name, spec.angle_deg, spec.feed.rate_per_s,
                spec.conditions.rotation_rpm, *row.values()]])
    h = hold_up(ledger, initial)
    line_plot({"particles on the floor": (h.t_s / 60, h.particles)}, run / "holdup.png",
              "t [min]", "hold-up [particles]", ["curve", "t_min", "particles"],
              f"{run.name}: hold-up (feed {spec.feed.rate_per_s:g}/s)")
    window = log.select((log.time_s > t0) & (log.time_s <= t_end))
    edges, counts = residence_histogram(window, bin_seconds)
    write_csv(run / "residence.csv", ["residence_from_s", "residence_to_s", "particles"],
              [[e, e + bin_seconds, int(c)] for e, c in zip(edges, counts)])
    line_plot({f"discharged after {t0 / 60:.3g} min": (edges + bin_seconds / 2, counts)},
              run / "residence.png", "residence time [s]", "particles per bin",
              ["curve", "residence_s", "particles"], f"{run.name}: residence times")
    print(f"{run.name}: hold-up {st.hold_up_mean:.1f} (drift {100 * st.hold_up_drift:+.1f} %, "
          f"within {100 * APPROACH_BAND:g} % from {st.approach_s:.0f} s), "
          f"throughput {st.throughput_per_s:.3f}/s, W = {st.residence_mean_s:.1f} "
          f"± {st.residence_se_s:.1f} s, L/lambda = {st.little_s:.1f} ± {st.little_se_s:.1f} s "
          f"({st.littles_law_sigmas:+.2f} sigma), discharge T_mean {st.discharge_T_mean_mean_K:.2f}"
          f" ± {st.discharge_T_mean_sd_K:.2f} K, heat duty {st.heat_duty_W:.1f} W")
    print(run / "continuous.csv")
    return run / "continuous.csv"


def continuous_table(runs, out: str | Path, bin_seconds: float = 5.0,
                     bin_kelvin: float = 0.5) -> tuple[Path, Path]:
    """The continuous.csv rows of several fed runs in one table, and beside it
    (STEM_figure.png, its data STEM_figure.csv) their hold-up, residence times
    and discharge temperatures over each run's steady window; prints both paths."""
    import csv

    from postprocess.plots import plot_continuous_sweep
    rows, header, sweep = [], None, {}
    for run in map(Path, runs):
        with open(run / "continuous.csv") as f:
            r = list(csv.reader(f))
        if header and r[0] != header:
            raise TableFormatError(f"{run / 'continuous.csv'}: other columns than {runs[0]}'s "
                                   f"(written by another version: run postprocess continuous "
                                   f"again)")
        header = header or r[0]
        rows.append(r[1])
        got = dict(zip(r[0], r[1]))
        ledger, log, initial, spec = read_run(run)
        t0, t1 = float(got["t0_s"]), float(got["t1_s"])
        window = log.select((log.time_s > t0) & (log.time_s <= t1))
        h = hold_up(ledger, initial)
        label = (f"β {float(got['angle_deg']):g}°, {float(got['feed_rate_per_s']):g}/s, "
                 f"{float(got['rpm']):g} rpm")
        sweep[label] = {"hold-up": (h.t_s / 60, h.particles),
                        "residence": density(window.residence_s, bin_seconds),
                        "discharge": density(window.T_mean_K, bin_kelvin)}
    path = Path(out)
    write_csv(path, header, rows)
    figure = plot_continuous_sweep(sweep, path.with_name(path.stem + "_figure.png"))
    print(path)
    print(figure)
    return path, figure
