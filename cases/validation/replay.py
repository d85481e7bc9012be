"""Validation of the steady-state replay against fully coupled runs.

    python -m cases.validation.replay run --angle 45 [--minutes 2 --heat-capacity-factor 0.05]
    python -m cases.validation.replay table [results/replay_validation]

Making runs: cases/validation/replay_runs.py; comparing them:
replay_tables.py; folder names: naming.py.  `table` compares mean surface
temperature and sigma at every common output time after the window
(replay_validation.csv), and every replay with the mean of the coupled
realisations, each realisation with the mean of the others
(replay_validation_ensemble.csv): the scale any replay can be held to.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cases.casedir import REPO
from cases.validation.replay_runs import extend, member, run_angle, run_variant, sister, spread_draws
from cases.validation.replay_tables import (
    ensemble_table,
    persistence,
    print_wall_conductances,
    print_worst,
    table,
)

DEFAULT_OUT = REPO / "results" / "replay_validation"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.replay",
                                 description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)

    def angle_command(name: str, func, help: str) -> argparse.ArgumentParser:
        c = sub.add_parser(name, help=help)
        c.add_argument("--angle", type=float, required=True)
        c.add_argument("--out", default=str(DEFAULT_OUT))
        c.set_defaults(func=func)
        return c

    r = angle_command("run", run_angle,
                      "replayed run, its other assignments and its coupled twin, one angle")
    r.add_argument("--mode", default="loss")
    r.add_argument("--minutes", type=float, default=2.0)
    r.add_argument("--heat-capacity-factor", type=float, default=0.05)
    r.add_argument("--dump-seconds", type=float, default=3.75)
    x = angle_command("extend", extend, "a window longer by --revolutions, replayed with every "
                                        "assignment (after `run` for the angle)")
    x.add_argument("--revolutions", type=int, default=2)
    x.add_argument("--name", default="longer", help="longer[N]: betaA_NAME (default longer)")
    angle_command("persistence", persistence, "floor-contact autocorrelation of every run of "
                                              "one angle"
                  ).add_argument("--revolutions", type=int, default=5)
    v = angle_command("variant", run_variant, "the window replayed with other hearth-replay "
                                              "options, e.g. variant --angle 90 --name spread0.5 "
                                              "-- --stitch yes --spread 0.5")
    v.add_argument("--name", required=True)
    v.add_argument("options", nargs=argparse.REMAINDER)
    angle_command("sister", sister, "a second coupled run from the window's end on other MPI "
                                    "ranks (after `run`): the realisations' spread"
                  ).add_argument("--mpi", type=int, default=2)
    angle_command("draws", spread_draws, "the default replay with --count other seeds of its "
                                         "assignment draws, both windows (after `run`)"
                  ).add_argument("--count", type=int, default=10)
    angle_command("member", member, "one more coupled realisation from the window's end, "
                                    "seeded by a ~1e-9 m/s random velocity "
                                    "(after `run`; --seed: a prime > 10000)"
                  ).add_argument("--seed", type=int, required=True)
    t = sub.add_parser("table", help="compare mean and sigma; write replay_validation.csv")
    t.add_argument("out", nargs="?", default=str(DEFAULT_OUT))
    args = ap.parse_args(argv)
    if args.command != "table":
        args.func(args)
        return 0
    rows = table(Path(args.out))
    if not rows:
        print(f"{args.out}: no finished validation runs", file=sys.stderr)
        return 1
    print_worst(rows, "against the coupled twin")
    ens = ensemble_table(Path(args.out))
    if ens:
        print()
        print_worst(ens, "against the mean of the coupled realisations (twin, sister, members; "
                          "window 0 = one realisation against the others)")
        print()
        print_wall_conductances(Path(args.out))
    return 0


if __name__ == "__main__":
    from postprocess.errors import command_line
    raise SystemExit(command_line("python -m cases.validation.replay", main))
