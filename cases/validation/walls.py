"""The fast walls against the mesh walls on the real deck (issue 15): RFSA and
the contact statistics per revolution.

    python -m cases.validation.walls run --angle A --walls fast|mesh [--revolutions 10]
    python -m cases.validation.walls table [--first 6]

``run`` is a quasi-adiabatic case of the hearth deck with four dumps per
revolution (``python -m cases.run --mode adiabatic --dump-seconds T/4``) in
``results/walls/<walls>_beta<A>``; ``table`` compares, for every angle run
with both decks, the means over revolutions FIRST..last of RFSA (per
revolution: the mean of its dumps) and of the four contact statistics, and
the mesh deck's revolution-to-revolution scatter (the standard deviation of
its revolution means).  A quantity agrees when the two means differ by no
more than twice that scatter.  Output: ``results/walls/walls_comparison.csv``.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from cases import parameters as p
from cases.casedir import REPO, WALLS
from postprocess.contact_stats import COLUMNS, read_contact_stats, revolution_means
from postprocess.plots import write_csv

ROOT = REPO / "results" / "walls"
STATS = COLUMNS[2:]                     # wall/pair conductance, wall/pair contacts


def run_dir(walls: str, angle: float) -> Path:
    return ROOT / f"{walls}_beta{angle:g}"


def cmd_run(a) -> int:
    period = p.ROTATION_PERIOD
    cmd = [sys.executable, "-m", "cases.run", "--angle", f"{a.angle:g}", "--mode", "adiabatic",
           "--minutes", f"{a.revolutions * period / 60:.10g}", "--walls", a.walls,
           "--dump-seconds", f"{period / 4:g}", "--vtk-seconds", f"{5 * period:g}",
           "--restart-seconds", f"{4 * period:g}", "--quiet", "--out", str(run_dir(a.walls, a.angle))]
    print(" ".join(cmd), flush=True)
    return subprocess.call(cmd, cwd=REPO)


def revolution_values(run: Path) -> dict[str, np.ndarray]:
    """Per complete revolution: RFSA [%] (mean of its dumps) and the contact statistics."""
    from postprocess.rfsa import rfsa_of_run
    params = json.loads((run / "params.json").read_text())
    period = params["conditions"]["rotation_period_s"]
    dt = params["conditions"]["time_step_s"]
    series = rfsa_of_run(run)
    revs = np.ceil(series.t_s / period - 1e-9).astype(int)   # dump at t in ((k-1)T, kT] -> k
    means = revolution_means(read_contact_stats(run / "contact_stats.txt"),
                             int(round(period / dt)))
    n = len(means)
    out = {"revolution": np.arange(1, n + 1),
           "rfsa_percent": np.array([series.rfsa_percent[revs == k].mean() for k in range(1, n + 1)])}
    for c in STATS:
        out[c] = np.array([getattr(m, c) for m in means])
    return out


def compare(mesh: dict[str, np.ndarray], fast: dict[str, np.ndarray], first: int) -> list[tuple]:
    rows = []
    for q in ("rfsa_percent", *STATS):
        a = mesh[q][mesh["revolution"] >= first]
        b = fast[q][fast["revolution"] >= first]
        scatter = float(np.std(a, ddof=1)) if len(a) > 1 else float("nan")
        diff = float(b.mean() - a.mean())
        rows.append((q, float(a.mean()), scatter, float(b.mean()),
                     float(np.std(b, ddof=1)) if len(b) > 1 else float("nan"), diff,
                     abs(diff) <= 2 * scatter))
    return rows


def cmd_table(a) -> int:
    rows = []
    for mesh_run in sorted(ROOT.glob("mesh_beta*")):
        angle = float(mesh_run.name.split("beta")[1])
        fast_run = run_dir("fast", angle)
        if not ((mesh_run / "summary.json").exists() and (fast_run / "summary.json").exists()):
            print(f"skipping {angle:g} deg: both decks must have finished", file=sys.stderr)
            continue
        mesh, fast = revolution_values(mesh_run), revolution_values(fast_run)
        last = int(min(mesh["revolution"][-1], fast["revolution"][-1]))
        for q, m, s, f, sf, d, ok in compare(mesh, fast, a.first):
            rows.append((angle, a.first, last, q, m, s, f, sf, d, ok))
            print(f"{angle:4g} deg revs {a.first}-{last} {q:28s} mesh {m:10.4g} +- {s:8.3g}  "
                  f"fast {f:10.4g} +- {sf:8.3g}  diff {d:+9.3g}  {'within' if ok else 'OUTSIDE'} 2 sigma")
    if not rows:
        print(f"no angle with both decks finished in {ROOT}", file=sys.stderr)
        return 1
    out = ROOT / "walls_comparison.csv"
    write_csv(out, ["angle_deg", "first_revolution", "last_revolution", "quantity", "mesh_mean",
                    "mesh_revolution_std", "fast_mean", "fast_revolution_std", "fast_minus_mesh",
                    "within_2_mesh_std"], rows)
    print(out)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.walls",
                                 description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="one quasi-adiabatic case with four dumps per revolution")
    r.add_argument("--angle", type=float, required=True)
    r.add_argument("--walls", choices=WALLS, required=True)
    r.add_argument("--revolutions", type=int, default=10)
    r.set_defaults(func=cmd_run)
    t = sub.add_parser("table", help="compare the decks at every angle run with both")
    t.add_argument("--first", type=int, default=6, help="first revolution of the means")
    t.set_defaults(func=cmd_table)
    a = ap.parse_args(argv)
    return a.func(a)


if __name__ == "__main__":
    raise SystemExit(main())
