"""Fully coupled reference runs at the real heat capacity, resumable
across sessions and machines from what is committed.

    python -m cases.validation.reference run --angle A --member K --minutes M [--segment-minutes S]
    python -m cases.validation.reference collect --angle A --member K
    python -m cases.validation.reference status
    python -m cases.validation.reference replays --angle A --member K [--minutes M]
    python -m cases.validation.reference ensemble --angle A [--members 0 1 2] [--minutes M]
    python -m cases.validation.reference table [--until T]
    python -m cases.validation.reference single [--after T] [--until T]
    python -m cases.validation.reference pipeline --angle A --member K [replay settings]
    python -m cases.validation.reference figure [--mechanics M ...] [--study [M=]DIR ...]
    python -m cases.validation.reference spread [--mechanics M ...] [--study [M=]DIR ...]

A reference is a fully coupled loss-mode case of the default deck (fast
walls, αA of Table 2, no replay) from t = 0, member K placed with seed K + 1,
in ``results/reference/beta<A>_member<K>``.  ``run`` advances it in segments
of S simulated minutes (``python -m cases.run --resume --minutes ...``);
after each segment ``collect`` writes the committed data, and the latest
restart file is kept compressed next to it, so that a new machine continues
from there:

- ``cases/validation/reference/beta<A>_member<K>.temperatures.csv``: per dump
  (every 0.5 min) the mean, σ, min, max and 5/25/50/75/95th percentiles of
  the surface temperature [K];
- ``... .histogram.csv``: per dump, counts in 0.1 K bins;
- ``... .contacts.csv``: per revolution, the bed's contact statistics;
- ``state/beta<A>_member<K>/``: ``params.json``, ``restart.gz`` (the last
  restart), to resume on a machine without ``results/``.

Rows already committed are kept when a resumed run adds more (a new machine
has no earlier dumps).

Every command takes ``--mechanics NAME`` (cases/parameters.py MECHANICS):
``paper`` (the default, Table A1) as above; ``calibrated`` (issue #30) runs
the same cases with that variant in ``results/reference_calibrated/`` and
commits them to ``cases/validation/reference_calibrated/``, same layout, and
its replays and pipeline variants are held to those references.
"""
from __future__ import annotations

import argparse
import csv
import gzip
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from cases import casedir
from cases import parameters as p
from cases.casedir import REPO
from cases.replay import ASSIGNMENTS, MIN_REVOLUTIONS, WINDOW_REALISATIONS, WINDOW_REVOLUTIONS
from cases.stages import RunOptions, prepare_case
from cases.validation import reference_data
from cases.validation.reference_data import (
    DUMP_SECONDS,
    HISTOGRAM_COLUMNS,
    PAPER_MECHANICS,
    TEMPERATURE_COLUMNS,
    WINDOW_START_RESTART,
    data_dir,
    merge_csv,
    name,
    run_dir,
    state_dir,
    temperature_rows,
)
from postprocess.case import read_case, run_name, write_case
from postprocess.contact_stats import read_contact_stats, revolution_means
from postprocess.errors import HearthError, report

#: Restart interval [s]: a run stopped by the end of a session loses at most this.
RESTART_SECONDS = 60.0


def case_args(angle: float, member: int, minutes: float, dump_seconds: float = DUMP_SECONDS,
              restart_seconds: float = RESTART_SECONDS,
              mechanics: str = PAPER_MECHANICS) -> list[str]:
    return ["--angle", f"{angle:g}", "--mode", "loss", "--minutes", f"{minutes:.10g}",
            "--seed", str(member + 1), "--dump-seconds", f"{dump_seconds:g}",
            "--vtk-seconds", "600", "--restart-seconds", f"{restart_seconds:g}", "--quiet",
            "--mechanics", mechanics, "--blade-ends", reference_data.BLADE_ENDS,
            "--out", str(run_dir(angle, member, mechanics))]


def reached_minutes(out: Path) -> float:
    """Simulated minutes of the latest restart file (0 if none)."""
    restart = casedir.latest_restart(out)
    return 0.0 if restart is None else casedir.file_step(restart) * p.TIME_STEP / 60.0


def restore(angle: float, member: int, mechanics: str = PAPER_MECHANICS) -> bool:
    """Re-create the case directory from the committed state (geometry and
    bed are rebuilt from params.json's seed and angle); True if restored."""
    state = state_dir(angle, member, mechanics)
    out = run_dir(angle, member, mechanics)
    if casedir.latest_restart(out) is not None or not (state / "restart.gz").exists():
        return False
    spec = read_case(state)
    prepare_case(spec.replace(case=out.name, resumed_from=None),
                 RunOptions(out=out, quiet=True))
    step = json.loads((state / "restart.json").read_text())["step"]
    with gzip.open(state / "restart.gz", "rb") as src, \
            open(out / "restart" / f"hearth.{step}.restart", "wb") as dst:
        shutil.copyfileobj(src, dst)
    print(f"[{out.name}] restored from {state} at step {step}", flush=True)
    return True


def checkpoint(angle: float, member: int, mechanics: str = PAPER_MECHANICS) -> None:
    """Keep the latest restart (compressed) and params.json in the committed state."""
    out = run_dir(angle, member, mechanics)
    restart = casedir.latest_restart(out)
    if restart is None:
        return
    state = state_dir(angle, member, mechanics)
    state.mkdir(parents=True, exist_ok=True)
    tmp = state / "restart.gz.part"
    # mtime=0: the same restart compresses to the same bytes (no churn in git)
    with open(restart, "rb") as src, gzip.GzipFile(tmp, "wb", compresslevel=9, mtime=0) as dst:
        shutil.copyfileobj(src, dst)
    tmp.replace(state / "restart.gz")
    start = casedir.steps_of(reference_data.WINDOW_START_MINUTES * 60)
    first = out / "restart" / f"hearth.{start}.restart"
    if first.exists() and not (state / WINDOW_START_RESTART).exists():   # the replays start here
        with open(first, "rb") as src, gzip.GzipFile(tmp, "wb", compresslevel=9, mtime=0) as dst:
            shutil.copyfileobj(src, dst)
        tmp.replace(state / WINDOW_START_RESTART)
        (state / WINDOW_START_RESTART).with_suffix(".json").write_text(
            json.dumps({"step": start}) + "\n")
    (state / "restart.json").write_text(json.dumps({"step": casedir.file_step(restart)}) + "\n")
    write_case(state, read_case(out))


def collect(angle: float, member: int, mechanics: str = PAPER_MECHANICS) -> None:
    out = run_dir(angle, member, mechanics)
    data = data_dir(mechanics)
    data.mkdir(parents=True, exist_ok=True)
    stats, hist = temperature_rows(out)
    base = data / name(angle, member)
    merge_csv(base.with_name(base.name + ".temperatures.csv"), TEMPERATURE_COLUMNS, stats)
    merge_csv(base.with_name(base.name + ".histogram.csv"), HISTOGRAM_COLUMNS, hist)
    if (out / "contact_stats.txt").exists():
        means = revolution_means(read_contact_stats(out / "contact_stats.txt"),
                                 read_case(out).steps_per_revolution)
        merge_csv(base.with_name(base.name + ".contacts.csv"),
                  ["revolution", "wall_conductance_W_per_K", "pair_conductance_W_per_K",
                   "wall_contacts", "pair_contacts"],
                  [[m.revolution, m.wall_conductance_W_per_K, m.pair_conductance_W_per_K,
                    m.wall_contacts, m.pair_contacts] for m in means])
    checkpoint(angle, member, mechanics)


def cmd_run(a) -> int:
    out = run_dir(a.angle, a.member, a.mechanics)
    if a.from_start:
        if out.exists():
            shutil.rmtree(out)
    else:
        restore(a.angle, a.member, a.mechanics)
    while True:
        done = reached_minutes(out)
        if done >= a.minutes - 1e-9:
            print(f"[{out.name}] at {done:g} of {a.minutes:g} min: done", flush=True)
            collect(a.angle, a.member, a.mechanics)
            return 0
        target = min(a.minutes, (np.floor(done / a.segment_minutes + 1e-9) + 1) * a.segment_minutes)
        args = case_args(a.angle, a.member, target, a.dump_seconds, a.restart_seconds,
                         a.mechanics)
        if done > 0:
            args.append("--resume")
        print(f"[{out.name}] {done:g} -> {target:g} min", flush=True)
        rc = subprocess.call([sys.executable, "-m", "cases.run", *args], cwd=REPO)
        if rc != 0:
            return rc
        collect(a.angle, a.member, a.mechanics)


def cmd_collect(a) -> int:
    collect(a.angle, a.member, a.mechanics)
    return 0


def cmd_status(a) -> int:
    for path in sorted(data_dir(a.mechanics).glob("*.temperatures.csv")):
        with open(path) as f:
            rows = list(csv.reader(f))[1:]
        last = rows[-1] if rows else None
        print(f"{path.name.split('.')[0]:22s} {len(rows):4d} output times, last t = "
              f"{last[0] if last else '-'} min, mean {last[2] if last else '-'} K, "
              f"sigma {last[3] if last else '-'} K")
    return 0


def cmd_replays(a) -> int:
    """Replays of one reference from its own mechanics, committed (reference_replays)."""
    from cases.validation import reference_replays as rr
    for w, n, diff in rr.make(a.angle, a.member, a.minutes, a.mechanics):
        print(f"[{name(a.angle, a.member)}] window of {w} revolutions recorded from the "
              f"reference's restart at {reference_data.WINDOW_START_MINUTES:g} min: {n} dumps "
              f"shared with the reference, largest difference {diff:.3g} K", flush=True)
    print(f"[{name(a.angle, a.member)}] committed: "
          f"{', '.join(rr.collect(a.angle, a.member, a.mechanics))}")
    return 0


def cmd_ensemble(a) -> int:
    """Replays with the windows of every realisation of an angle, committed."""
    from cases.validation import reference_replays as rr
    for m in a.members:         # a new machine: the references' directories from their state
        restore(a.angle, m, a.mechanics)
    runs = rr.ensemble(a.angle, a.members, a.minutes, a.window_revolutions, a.assignment,
                       a.mechanics)
    for m in a.members:
        rr.collect(a.angle, m, a.mechanics)
    print(f"[{run_name(a.angle)}] committed: {', '.join(r.name for r in runs)}")
    return 0


def cmd_pipeline(a) -> int:
    """A replay setting through the whole cases.run --replay pipeline, committed."""
    from cases.validation import reference_pipeline as rp
    if a.shorten_to is not None:
        variant = rp.shorten(a.angle, a.member, a.min_revolutions, a.window_revolutions,
                             a.shorten_to, a.minutes, a.mechanics)
    else:
        variant = rp.run(a.angle, a.member, a.minutes, a.min_revolutions, a.window_revolutions,
                         a.window_realisations, a.branch_revolutions, a.mechanics)
    print(f"[{run_name(a.angle)}] committed: {variant}")
    return 0


def cmd_table(a) -> int:
    """Every committed replay variant against the references of its angle."""
    from cases.validation.reference_tables import summarise
    from postprocess.tables import write_csv
    rows = summarise(data_dir(a.mechanics), a.until)
    if not rows:
        print(f"{data_dir(a.mechanics)}: no replay with at least 2 references of its angle", file=sys.stderr)
        return 1
    print(f"{'beta':>4} {'variant':>14} {'n':>3} {'t':>5}   mean dev/scale/excess   "
          f"sigma dev/scale/excess   p5 dev  p95 dev  W1/scale   pass")
    for r in rows:
        print(f"{r['angle']:4g} {r['variant']:>14} {r['replays']:>3} {r['last_t_min']:5.1f}   "
              f"{r['mean_K_worst']:5.2f} {r['mean_K_scale']:5.2f} {r['mean_K_excess']:+6.2f}    "
              f"{r['sigma_K_worst']:5.2f} {r['sigma_K_scale']:5.2f} {r['sigma_K_excess']:+6.2f}    "
              f"{r['p5_K_worst']:5.2f}  {r['p95_K_worst']:5.2f}   {r['w1_worst_K']:4.2f}/"
              f"{r['w1_scale_K']:4.2f}   {'yes' if r['passes'] else 'no'}")
    out = REPO / "results" / ("reference_validation.csv" if a.mechanics == PAPER_MECHANICS
                              else f"reference_validation_{a.mechanics}.csv")
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(out, list(rows[0]), [list(r.values()) for r in rows])
    print(f"-> {out}")
    return 0


def cmd_single(a) -> int:
    """Beyond the times two realisations reach: each replay against its own reference."""
    from cases.validation.reference_tables import summarise_single
    rows = summarise_single(data_dir(a.mechanics), a.after, a.until)
    if not rows:
        print(f"{data_dir(a.mechanics)}: no replay reaches past {a.after:g} min beside its reference",
              file=sys.stderr)
        return 1
    print(f"{'beta':>4} {'variant':>14} {'K':>2} {'t':>11}   mean dev   sigma dev   p5 dev  "
          f"p95 dev   W1   pass (within 0.3 K)")
    for r in rows:
        print(f"{r['angle']:4g} {r['variant']:>14} {r['member']:>2} {r['first_t_min']:5.1f}-"
              f"{r['last_t_min']:<5.1f}   {r['mean_K_worst']:6.2f}   {r['sigma_K_worst']:8.2f}   "
              f"{r['p5_K_worst']:6.2f}  {r['p95_K_worst']:6.2f}   {r['w1_worst_K']:4.2f}   "
              f"{'yes' if r['passes'] else 'no'}")
    return 0


def cmd_figure(a) -> int:
    """Fig. 12 style: per angle and time the study's distribution (its default
    replay), the pooled coupled references where they reach that time and
    the committed replays of --variants, for each of --mechanics (labels
    prefixed by it when there are several); each sigma in its legend, the
    paper's in the panel's title."""
    from cases.validation.reference_tables import density, find_runs, read_series
    from postprocess.plots import plot_distribution_grid
    from postprocess.study import paper_sigma
    from postprocess.temperatures import frequency_distribution
    studies = studies_by_mechanics(a.study, a.mechanics)
    runs = {m: find_runs(data_dir(m)) for m in a.mechanics}
    panels = {}
    for angle in a.angles:
        key = f"{angle:g}"
        for t in a.times:
            series = {}
            for mech in a.mechanics:
                tag = f"{mech}: " if len(a.mechanics) > 1 else ""
                refs, replays = runs[mech]
                have = [read_series(b) for b in refs.get(key, [])]
                have = [r for r in have if np.any(np.abs(r.t_min - t) < 1e-6)]
                if have:
                    sd = float(np.mean([r.stats["sigma_K"][np.abs(r.t_min - t) < 1e-6][0]
                                        for r in have]))
                    series[f"{tag}coupled ({len(have)})"] = (*density(have, t), sd)
                for variant in a.variants:
                    reps = [read_series(b) for b in replays.get((key, variant), [])]
                    reps = [r for r in reps if np.any(np.abs(r.t_min - t) < 1e-6)]
                    if reps:
                        series[f"{tag}replay {variant}, {len(reps)}"] = density(reps, t)
                T = study_surface_temperatures(studies[mech], angle, t) if mech in studies else None
                if T is not None:
                    series[f"{tag}make study"] = (*frequency_distribution(T, 0.5), float(T.std()))
            if not series:
                continue
            paper = paper_sigma(angle, t)
            panels[f"β = {key}°, t = {t:g} min" +
                   (f" (paper: σ {paper:.1f} K)" if np.isfinite(paper) else "")] = series
    if not panels:
        print("no reference or study output at the times asked", file=sys.stderr)
        return 1
    out = Path(a.out)
    plot_distribution_grid(panels, out, columns=len(a.times))
    print(out)
    return 0


def study_surface_temperatures(study: Path, angle: float, t_min: float) -> np.ndarray | None:
    """The surface temperatures [K] of make study's loss case at ``angle`` at
    the dump of ``t_min``, or None where the study has none."""
    from postprocess.dumps import read_dump
    from postprocess.runfiles import dump_files
    from postprocess.temperatures import surface_temperature
    case = study / run_name(angle, "loss")
    if not case.is_dir():
        return None
    frames = {round(read_dump(f)[0].timestep * p.TIME_STEP / 60, 6): f for f in dump_files(case)}
    if round(t_min, 6) not in frames:
        return None
    return surface_temperature(read_dump(frames[round(t_min, 6)])[0])


def studies_by_mechanics(given: list[str], mechanics: list[str]) -> dict[str, Path]:
    """--study values MECHANICS=DIR (or a bare DIR, for the first mechanics)."""
    out = {}
    for item in given:
        mech, sep, path = item.partition("=")
        if not sep:
            mech, path = mechanics[0], item
        if mech not in mechanics:
            raise HearthError(f"--study {item}: mechanics '{mech}' is not among --mechanics "
                              f"({', '.join(mechanics)})")
        out[mech] = Path(path)
    return out


def cmd_spread(a) -> int:
    """Issue #30's table: sigma per angle and time, paper / each mechanics'
    references and study, the peaks, the share of the gap closed."""
    from cases.validation.reference_tables import spread_rows
    from postprocess.study import paper_sigma
    from postprocess.tables import write_csv
    from postprocess.temperatures import count_peaks, frequency_distribution
    papers = {(f"{angle:g}", t): paper_sigma(angle, t) for angle in a.angles for t in a.times}
    studies = studies_by_mechanics(a.study, a.mechanics)
    study_sigma = {}
    for mech, study in studies.items():
        for angle in a.angles:
            for t in a.times:
                T = study_surface_temperatures(study, angle, t)
                if T is not None:
                    _, d = frequency_distribution(T, 0.5)
                    study_sigma[(mech, f"{angle:g}", t)] = (float(T.std()), count_peaks(d))
    rows = spread_rows({m: data_dir(m) for m in a.mechanics}, a.angles, a.times, papers,
                       study_sigma)

    def f(x: float, fmt: str = "{:.2f}") -> str:
        return fmt.format(x) if np.isfinite(x) else "-"
    print("| β | t [min] | mechanics | paper σ | references σ (n, range) | peaks | study σ | peaks "
          "| gap closed |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        refs = (f"{f(r['ref_sigma_K'])} ({r['references']}, {f(r['ref_sigma_min_K'])}–"
                f"{f(r['ref_sigma_max_K'])})" if r["references"] else "-")
        print(f"| {r['angle']:g}° | {r['t_min']:g} | {r['mechanics']} | {f(r['paper_sigma_K'], '{:.1f}')} "
              f"| {refs} | {r['ref_peaks'] or '-'} | {f(r['study_sigma_K'])} | {r['study_peaks'] or '-'} "
              f"| {f(100 * r['gap_closed'], '{:.0f} %')} |")
    out = Path(a.out)
    write_csv(out, list(rows[0]), [list(r.values()) for r in rows])
    print(f"-> {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.reference",
                                 description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    for cmd, func in (("run", cmd_run), ("collect", cmd_collect)):
        s = sub.add_parser(cmd)
        s.add_argument("--angle", type=float, required=True)
        s.add_argument("--member", type=int, default=0, help="realisation: placement seed K + 1")
        if cmd == "run":
            s.add_argument("--minutes", type=float, default=10.0)
            s.add_argument("--segment-minutes", type=float, default=1.0,
                           help="simulated minutes between committed checkpoints")
            s.add_argument("--dump-seconds", type=float, default=DUMP_SECONDS,
                           help="output interval [s] (smaller only for tests)")
            s.add_argument("--restart-seconds", type=float, default=RESTART_SECONDS)
            s.add_argument("--from-start", action="store_true",
                           help="begin again at t = 0 (the run directory is wiped; the "
                                "committed state is overwritten at the first checkpoint)")
        s.set_defaults(func=func)
    sub.add_parser("status").set_defaults(func=cmd_status)
    r = sub.add_parser("replays", help="replays of one reference from its own mechanics: every "
                                       "assignment, windows of 2, 4, 8 revolutions; committed")
    r.add_argument("--angle", type=float, required=True)
    r.add_argument("--member", type=int, default=0)
    r.add_argument("--minutes", type=float, default=10.0)
    r.set_defaults(func=cmd_replays)
    e = sub.add_parser("ensemble", help="replays of every member with the windows of all members "
                                        "cycled in turn (hearth-replay --window); committed")
    e.add_argument("--angle", type=float, required=True)
    e.add_argument("--members", type=int, nargs="+", default=[0, 1, 2])
    e.add_argument("--minutes", type=float, default=10.0)
    e.add_argument("--window-revolutions", type=int, default=4)
    e.add_argument("--assignment", default="spread",
                   choices=[x for x in ASSIGNMENTS if x != "matched"],
                   help="matched ranks by the window's own start temperatures: one window only")
    e.set_defaults(func=cmd_ensemble)
    pl = sub.add_parser("pipeline", help="the reference's case through cases.run --replay with "
                                         "other replay settings, from t = 0; committed")
    pl.add_argument("--angle", type=float, required=True)
    pl.add_argument("--member", type=int, default=0)
    pl.add_argument("--minutes", type=float, default=10.0)
    pl.add_argument("--min-revolutions", type=int, default=MIN_REVOLUTIONS)
    pl.add_argument("--window-revolutions", type=int, default=WINDOW_REVOLUTIONS)
    pl.add_argument("--window-realisations", type=int, default=WINDOW_REALISATIONS)
    pl.add_argument("--branch-revolutions", type=int,
                    help="the other beds branch from the first (cases.run --branch-revolutions)")
    pl.add_argument("--shorten-to", type=int, metavar="W2",
                    help="after a run of one bed: the same case with the window's first W2 "
                         "revolutions as its window (no new mechanics; hearth-replay --window-end)")
    pl.set_defaults(func=cmd_pipeline)
    t = sub.add_parser("table", help="the committed replays against the committed references")
    t.add_argument("--until", type=float, help="compare up to this time [min] (default: the "
                                               "last time all runs of an angle reached)")
    t.set_defaults(func=cmd_table)
    s1 = sub.add_parser("single", help="past the times two realisations reach: each replay "
                                       "against its own reference (within 0.3 K)")
    s1.add_argument("--after", type=float, default=10.0, help="[min]")
    s1.add_argument("--until", type=float, help="[min] (default: the last common time)")
    s1.set_defaults(func=cmd_single)
    g = sub.add_parser("figure", help="distributions: the study, the references, the replays")
    sp = sub.add_parser("spread", help="issue #30: sigma per angle and time, the paper, each "
                                       "mechanics' references and study, their peaks")
    for parser in (g, sp):
        parser.add_argument("--study", action="append", default=[], metavar="[MECHANICS=]DIR",
                            help="directory of make study's cases (betaA_loss) run with that "
                                 "mechanics (bare DIR: the first of --mechanics); repeatable")
        parser.add_argument("--angles", type=float, nargs="+", default=[0.0, 45.0, 90.0])
        parser.add_argument("--times", type=float, nargs="+", default=[10.0, 15.0, 30.0, 100.0])
        parser.add_argument("--mechanics", nargs="+", default=[PAPER_MECHANICS],
                            choices=list(p.MECHANICS),
                            help="the references' mechanics, several side by side "
                                 "(cases/parameters.py MECHANICS)")
    g.add_argument("--variants", nargs="*", default=[], help="committed replays, e.g. spread_w4")
    g.add_argument("--out", default=str(REPO / "results" / "reference_distributions.png"))
    g.set_defaults(func=cmd_figure)
    sp.add_argument("--out", default=str(REPO / "results" / "spread.csv"))
    sp.set_defaults(func=cmd_spread)
    for command, parser in sub.choices.items():
        if command in ("figure", "spread"):
            continue
        parser.add_argument("--mechanics", default=PAPER_MECHANICS, choices=list(p.MECHANICS),
                            help="the references' mechanics (cases/parameters.py MECHANICS): "
                                 "paper (Table A1, cases/validation/reference/) or calibrated "
                                 "(cases/validation/reference_calibrated/)")
    a = ap.parse_args(argv)
    try:
        return a.func(a)
    except HearthError as exc:
        return report("python -m cases.validation.reference", exc)


if __name__ == "__main__":
    raise SystemExit(main())
