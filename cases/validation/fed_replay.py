"""The fed floor's replay against fully coupled fed runs (issue #32).

    python -m cases.validation.fed_replay table --coupled RUN RUN [...] --replayed RUN [...]
        [--from-min T] [--replayed-from-min T] [--out CSV]

Each run is a fed case directory (python -m cases.run --feed-rate R, coupled;
the replayed ones with --replay).  Over the steady window (T, end] each run
gives the hold-up, the residence-time distribution (mean, p10, p50, p90) and
the particles' discharge temperatures (volume mean: mean, sigma, p5, p95).
The replayed runs may be read over a later window (--replayed-from-min):
before their recordings' end a replay plays them as recorded, which is the
coupled run itself, so a window that judges the cycled replay starts after
it (refused otherwise).

The criterion, in the spirit of the batch replay's: a replayed run passes a
quantity when it is no farther from the coupled realisations' mean than the
coupled realisations are from each other (their largest pairwise distance),
and it passes when it passes every quantity.  With two coupled realisations
that distance is one draw of the spread, so the table also gives each
quantity's own sampling error (the standard error of the mean over the
window's particles) beside it.  The table ends with the criterion's own
calibration (independent_pass_rate): how often one more independent
coupled realisation would pass a quantity, and all of them.
"""
from __future__ import annotations

import argparse
import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.continuous import read_run, steady_state
from postprocess.errors import HearthError
from postprocess.tables import write_csv

#: name, what it is [unit]
QUANTITIES = (
    ("hold_up", "hold-up, time mean [particles]"),
    ("residence_mean_s", "residence time, mean W [s]"),
    ("residence_p10_s", "residence time, 10th percentile [s]"),
    ("residence_p50_s", "residence time, median [s]"),
    ("residence_p90_s", "residence time, 90th percentile [s]"),
    ("discharge_T_mean_K", "discharge temperature (volume mean), mean [K]"),
    ("discharge_T_sd_K", "discharge temperature, sigma [K]"),
    ("discharge_T_p5_K", "discharge temperature, 5th percentile [K]"),
    ("discharge_T_p95_K", "discharge temperature, 95th percentile [K]"),
)


class FedReplayError(HearthError, ValueError):
    """Runs that cannot be compared."""


@dataclass
class FloorWindow:
    """One fed run over its steady window: the quantities and their standard errors."""
    run: Path
    values: dict[str, float]
    errors: dict[str, float]
    discharged: int


def cycled_from_s(run: Path) -> float:
    """When a replayed fed run's replay starts cycling [s]: the end of the
    stretch it cycles, up to which it played its recordings as recorded
    (its ledger's header, "cycled steps a..b")."""
    import re

    from postprocess.case import read_case
    header = (run / "ledger.txt").read_text().split("\n", 1)[0]
    m = re.search(r"cycled steps (\d+)\.\.(\d+)", header)
    if not m:
        raise FedReplayError(f"{run / 'ledger.txt'}: not a replayed fed floor's ledger (no "
                             f"'cycled steps' in its header)")
    return int(m.group(2)) * read_case(run).time_step_s


def floor_window(run: Path, from_min: float, replayed: bool = False) -> FloorWindow:
    """The QUANTITIES of ``run`` over (from_min, end]; a ``replayed`` run's
    window must start where its replay cycles."""
    ledger, log, initial, _ = read_run(run)
    t_end = float(ledger["t_min"][-1] * 60)
    if replayed and from_min * 60 < cycled_from_s(run) - 1e-9:
        raise FedReplayError(f"--replayed-from-min {from_min:g}: {run} plays its recordings as "
                             f"recorded (the coupled run) up to "
                             f"{np.ceil(cycled_from_s(run) / 60 * 1000) / 1000:.3f} min; "
                             f"start the window there or later")
    st = steady_state(ledger, log, initial, from_min * 60, t_end)
    out = log.select((log.time_s > from_min * 60) & (log.time_s <= t_end))
    n = len(out)
    if n < 10:
        raise FedReplayError(f"{run}: {n} particle(s) discharged after {from_min:g} min; the "
                             f"window says nothing (run longer or start it earlier)")
    r, T = out.residence_s, out.T_mean_K
    values = {"hold_up": st.hold_up_mean, "residence_mean_s": st.residence_mean_s,
              "residence_p10_s": float(np.percentile(r, 10)),
              "residence_p50_s": float(np.percentile(r, 50)),
              "residence_p90_s": float(np.percentile(r, 90)),
              "discharge_T_mean_K": float(T.mean()), "discharge_T_sd_K": float(T.std(ddof=1)),
              "discharge_T_p5_K": float(np.percentile(T, 5)),
              "discharge_T_p95_K": float(np.percentile(T, 95))}
    sd_r, sd_T = float(r.std(ddof=1)), float(T.std(ddof=1))
    # standard errors: of a mean sd/sqrt(n); of a percentile about 1.25 sd/sqrt(n)
    # (normal theory), of sigma sd/sqrt(2(n-1)); of the hold-up's time mean its
    # Poisson count's sqrt(L) over the window's independent turnovers
    turnovers = max((t_end - from_min * 60) / max(st.residence_mean_s, 1e-9), 1.0)
    errors = {"hold_up": float(np.sqrt(st.hold_up_mean / turnovers)),
              "residence_mean_s": sd_r / np.sqrt(n),
              "residence_p10_s": 1.25 * sd_r / np.sqrt(n),
              "residence_p50_s": 1.25 * sd_r / np.sqrt(n),
              "residence_p90_s": 1.25 * sd_r / np.sqrt(n),
              "discharge_T_mean_K": sd_T / np.sqrt(n),
              "discharge_T_sd_K": sd_T / np.sqrt(2 * (n - 1)),
              "discharge_T_p5_K": 1.25 * sd_T / np.sqrt(n),
              "discharge_T_p95_K": 1.25 * sd_T / np.sqrt(n)}
    return FloorWindow(run, values, errors, n)


def comparison_rows(coupled: list[FloorWindow], replayed: list[FloorWindow]) -> list[list]:
    """Per quantity: the coupled realisations' values, their mean and largest
    pairwise distance, and per replayed run its value, distance and verdict."""
    if len(coupled) < 2:
        raise FedReplayError(f"--coupled: the criterion needs at least two coupled "
                             f"realisations, got {len(coupled)}")
    rows = []
    for name, _ in QUANTITIES:
        c = [w.values[name] for w in coupled]
        spread = max(abs(a - b) for a, b in itertools.combinations(c, 2))
        error = float(np.mean([w.errors[name] for w in coupled]))
        mean = float(np.mean(c))
        for w in replayed:
            d = abs(w.values[name] - mean)
            rows.append([name, *[f"{v:.4g}" for v in c], f"{mean:.4g}", f"{spread:.3g}",
                         f"{error:.3g}", w.run.name, f"{w.values[name]:.4g}", f"{d:.3g}",
                         "pass" if d <= spread else "fail"])
    return rows


def independent_pass_rate(coupled: int, samples: int = 1_000_000, seed: int = 1) -> float:
    """The criterion's own calibration: the probability that a realisation
    independent of ``coupled`` coupled ones, all drawn from one normal
    distribution, passes one quantity (its distance from their mean within
    their largest pairwise distance).  Monte Carlo, seeded; its standard
    error is sqrt(p (1 - p) / samples), 4e-4 at the default.  A replay as good
    as one more coupled realisation passes each quantity this often."""
    if coupled < 2:
        raise FedReplayError(f"the criterion needs at least two coupled realisations, "
                             f"got {coupled}")
    rng = np.random.default_rng(seed)
    x = rng.standard_normal((samples, coupled + 1))
    distance = np.abs(x[:, -1] - x[:, :-1].mean(axis=1))
    return float(np.mean(distance <= np.ptp(x[:, :-1], axis=1)))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.fed_replay",
                                 description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    t = sub.add_parser("table", help="the replayed runs against the coupled ones")
    t.add_argument("--coupled", nargs="+", required=True, help="fully coupled fed runs")
    t.add_argument("--replayed", nargs="+", required=True, help="fed runs with --replay")
    t.add_argument("--from-min", type=float, default=2.0,
                   help="the steady window starts here [min] (default 2)")
    t.add_argument("--replayed-from-min", type=float,
                   help="the replayed runs' steady window starts here [min], after their "
                        "recordings' end (default: --from-min)")
    t.add_argument("--out", help="CSV of the table (default: printed only)")
    a = ap.parse_args(argv)
    coupled = [floor_window(Path(r), a.from_min) for r in a.coupled]
    later = a.from_min if a.replayed_from_min is None else a.replayed_from_min
    replayed = [floor_window(Path(r), later, replayed=True) for r in a.replayed]
    rows = comparison_rows(coupled, replayed)
    header = ["quantity", *[f"coupled {w.run.name}" for w in coupled], "coupled mean",
              "coupled spread", "sampling error", "replayed", "value", "distance", "verdict"]
    if a.out:
        write_csv(Path(a.out), header, rows)
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for row in rows:
        print("| " + " | ".join(str(v) for v in row) + " |")
    for w in replayed:
        mine = [r for r in rows if r[-4] == w.run.name]
        failed = [r[0] for r in mine if r[-1] == "fail"]
        print(f"{w.run.name}: {'passes' if not failed else 'fails ' + ', '.join(failed)} "
              f"({len(mine) - len(failed)} of {len(mine)} quantities)")
    rate, k = independent_pass_rate(len(coupled)), len(QUANTITIES)
    print(f"the criterion's calibration: one more independent realisation (normal quantities) "
          f"passes a quantity with probability {rate:.3f} against {len(coupled)} coupled ones: "
          f"{rate * k:.1f} of {k} expected, all {k} with probability {rate ** k:.3f} "
          f"(if the quantities were independent)")
    return 0


if __name__ == "__main__":
    from postprocess.errors import command_line
    raise SystemExit(command_line("python -m cases.validation.fed_replay", main))
