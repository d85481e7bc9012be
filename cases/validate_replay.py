"""Validation of the steady-state replay against the fully coupled run.

    python -m cases.validate_replay run --angle 45 [--minutes 2 --heat-capacity-factor 0.05]
    python -m cases.validate_replay table [results/replay_validation]

`run` makes, for one blade angle, (1) a replayed case (python -m cases.run
--replay) and (2) its fully coupled twin: a copy of (1) cut back to the end of
the recorded window and continued with the coupled deck from the restart
written there, so both share the mechanics up to the window's end.  The
particle heat capacity is scaled down (numerical device) so that heating
completes within an affordable run.  (3) The same window replayed with the
other assignments of particles to recorded histories (cases/replay.py).
`table` compares mean surface temperature and sigma at every common output
time after the window and writes replay_validation.csv next to the runs.

The coupled mechanics are chaotic: one coupled run is one realisation.
`sister` (other MPI ranks) and `member --seed S` (velocities kicked by at most
1e-9 m/s) are more realisations from the same state at the window's end;
`draws` replays the window with other seeds of the default assignment's draw.
`table` then also compares every replay with the mean of the coupled
realisations, and each realisation with the mean of the others
(replay_validation_ensemble.csv): the scale any replay can be held to.
"""
from __future__ import annotations

import argparse
import csv
import functools
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from cases import parameters as p
from cases.replay import ASSIGNMENTS, assignment_options, replay_command
from postprocess.dumps import read_dump
from postprocess.summary import dump_files, file_step

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUT = REPO / "results" / "replay_validation"
#: 0.3 K: the agreement asked of the replay (issue #6) at every output time.
TOLERANCE_K = 0.3
#: The replayed run uses the default assignment; these are replayed besides.
OTHER_ASSIGNMENTS = ASSIGNMENTS[1:]


def _cases_run(*args: str) -> None:
    cmd = [sys.executable, "-m", "cases.run", *args]
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=REPO, check=True)


def coupled_twin(replayed: Path, coupled: Path) -> None:
    """Copy of a replayed run cut back to its window's end (restart there)."""
    params = json.loads((replayed / "params.json").read_text())
    end = params["replay"]["window"][1]
    if coupled.exists():
        shutil.rmtree(coupled)
    shutil.copytree(replayed, coupled, ignore=shutil.ignore_patterns("window.contacts"))
    for f in dump_files(coupled):
        if file_step(f) > end:
            f.unlink()
    for f in (coupled / "restart").glob("hearth.*.restart"):
        if file_step(f) > end:
            f.unlink()
    lines = (coupled / "ledger.txt").read_text().splitlines()
    keep = [l for l in lines if l.startswith("#") or (l.strip() and int(l.split()[0]) <= end)]
    (coupled / "ledger.txt").write_text("\n".join(keep) + "\n")
    (coupled / "summary.json").unlink(missing_ok=True)
    params.pop("replay")
    params["case"] = coupled.name
    params["coupled_twin_of"] = str(replayed)
    (coupled / "params.json").write_text(json.dumps(params, indent=2) + "\n")


def other_replay(replayed: Path, assignment: str, minutes: float, dump_seconds: float,
                 options: list[str] | None = None) -> Path:
    """The replayed run's window again with another assignment, NAME_<assignment>
    (or with the hearth-replay ``options`` given, under that name)."""
    params = json.loads((replayed / "params.json").read_text())
    total = round(minutes * 60 / p.TIME_STEP)
    other = replayed.with_name(replayed.name.replace("_replay", f"_{assignment}"))
    if other.exists():
        shutil.rmtree(other)
    (other / "dump").mkdir(parents=True)
    window = replayed / "replay" / "window"
    subprocess.run(replay_command([window.with_suffix(".contacts")], window.with_suffix(".end.state"),
                                  total, other, dump_every=round(dump_seconds / p.TIME_STEP),
                                  ledger=other / "ledger.replay.txt",
                                  options=options or assignment_options(assignment, window)),
                   check=True, stdout=subprocess.DEVNULL)
    (other / "params.json").write_text(json.dumps(dict(params, case=other.name), indent=2) + "\n")
    return other


def _case_args(angle: float, mode: str, minutes: float, heat_capacity_factor: float,
               dump_seconds: float) -> list[str]:
    """cases.run arguments shared by a validation case and its coupled runs."""
    return ["--angle", f"{angle:g}", "--mode", mode, "--minutes", f"{minutes:g}",
            "--heat-capacity-factor", f"{heat_capacity_factor:g}",
            "--dump-seconds", f"{dump_seconds:g}", "--vtk-seconds", "60",
            "--restart-seconds", "60", "--quiet"]


def run_angle(args) -> None:
    base = Path(args.out)
    name = f"beta{args.angle:g}"
    replayed, coupled = base / f"{name}_replay", base / f"{name}_coupled"
    common = _case_args(args.angle, args.mode, args.minutes, args.heat_capacity_factor,
                        args.dump_seconds)
    _cases_run(*common, "--replay", "--out", str(replayed))
    params = json.loads((replayed / "params.json").read_text())
    info = params["replay"]
    for assignment in OTHER_ASSIGNMENTS:
        other_replay(replayed, assignment, args.minutes, args.dump_seconds)
    coupled_twin(replayed, coupled)
    _cases_run(*common, "--resume", "--out", str(coupled))
    print(f"window {info['window']} (steady: {info['steady']})")


def run_variant(args) -> None:
    """The replayed run's window again with any hearth-replay options, as
    betaA_<name> (compared by `table` like the assignments)."""
    params = json.loads((Path(args.out) / f"beta{args.angle:g}_replay" / "params.json").read_text())
    if args.options[:1] == ["--"]:
        args.options = args.options[1:]
    if not args.options:
        raise SystemExit("variant: give the hearth-replay options after --")
    other_replay(Path(args.out) / f"beta{args.angle:g}_replay", args.name, params["minutes"],
                 params["dump_seconds"], options=args.options)


def spread_draws(args) -> None:
    """The default assignment with --count other seeds (betaA_spread_seedK):
    the replay's own realisations, for the ensemble comparison of `table`."""
    from cases.replay import STITCH_SPREAD_DIAMETERS
    base = Path(args.out)
    replayed = base / f"beta{args.angle:g}_replay"
    params = json.loads((replayed / "params.json").read_text())
    for seed in range(1, args.count + 1):
        options = ["--stitch", "yes", "--spread", str(STITCH_SPREAD_DIAMETERS), "--seed", str(seed)]
        other_replay(replayed, f"spread_seed{seed}", params["minutes"], params["dump_seconds"],
                     options=options)
        for ext in extensions(base, f"{args.angle:g}"):   # the longer windows of `extend` too
            replay_longer(ext, f"spread_seed{seed}", options)


def persistence(args) -> None:
    """Floor-contact autocorrelation after 1..--revolutions revolutions for
    the twin, the sister and every replay of one angle (after the window)."""
    from postprocess.persistence import floor_contact_autocorrelation, heights
    base = Path(args.out)
    name = f"beta{args.angle:g}"
    params = json.loads((base / f"{name}_replay" / "params.json").read_text())
    end = params["replay"]["window"][1]
    per_rev = params["conditions"]["rotation_period_s"] / params["dump_seconds"]
    if abs(per_rev - round(per_rev)) > 1e-9:
        raise SystemExit(f"persistence: dumps every {params['dump_seconds']} s do not divide "
                         f"a revolution")
    per_rev = round(per_rev)
    print(f"{'run':>22}  floor-contact autocorrelation after 1..{args.revolutions} revolutions")
    for run in sorted(base.glob(f"{name}_*")):
        if is_extension(run) or not (run / "dump").is_dir():
            continue
        z = heights(run, end)
        if z.shape[0] <= args.revolutions * per_rev:
            continue
        C = floor_contact_autocorrelation(z, p.PARTICLE_DIAMETER / 2, args.revolutions * per_rev)
        label = run.name[len(name) + 1:]
        if label == "replay":
            label = params["replay"].get("assignment", "matched")
        print(f"{label:>22}  " +
              " ".join(f"{c:5.2f}" for c in C[per_rev::per_rev]))


def sister(args) -> None:
    """A second fully coupled run from the same restart at the window's end,
    on --mpi ranks: another domain decomposition changes the order of the
    force sums, the mechanics diverge (they are chaotic) and the sister is
    another realisation of the same bed.  How far two coupled runs differ is
    the floor for any replay's agreement with one of them."""
    _coupled_from_window_end(args, "sister", lambda run: ["--mpi", str(args.mpi)])


def _coupled_from_window_end(args, label: str, extra) -> None:
    """betaA_<label>: the replayed run cut back to its window's end
    (coupled_twin) and continued with the coupled deck, with the cases.run
    arguments extra(run directory)."""
    replayed = Path(args.out) / f"beta{args.angle:g}_replay"
    run = replayed.with_name(f"beta{args.angle:g}_{label}")
    params = json.loads((replayed / "params.json").read_text())
    coupled_twin(replayed, run)
    common = _case_args(args.angle, params["mode"], params["minutes"],
                        params["heat_capacity_factor"], params["dump_seconds"])
    _cases_run(*common, *extra(run), "--resume", "--out", str(run))


#: Largest random velocity added to each particle, per horizontal component,
#: to seed an ensemble member [m/s]: against the particles' own ~0.1 m/s
#: mechanically nothing, but the bed's chaotic mechanics carry it to another
#: realisation within revolutions.  (displace_atoms refuses to run after a
#: restart with per-atom data; LIGGGHTS' velocity has no create.)
MEMBER_KICK_VELOCITY = 1e-9


def check_member_seed(seed: int) -> None:
    if seed <= 10000 or any(seed % k == 0 for k in range(2, int(seed ** 0.5) + 1)):
        raise SystemExit(f"member: --seed must be a prime above 10000 (LIGGGHTS' random()), "
                         f"got {seed}")


def perturbation_include(path: Path, seed: int) -> Path:
    """A LIGGGHTS include adding uniform random velocities in
    [-MEMBER_KICK_VELOCITY, MEMBER_KICK_VELOCITY] to vx and vy of every
    particle (atom-style variables, LIGGGHTS' random(lo,hi,seed))."""
    check_member_seed(seed)
    v = f"{MEMBER_KICK_VELOCITY:g}"
    path.write_text("# ensemble member: a mechanically negligible perturbation\n"
                    f"variable member_kick_x atom random(-{v},{v},{seed})\n"
                    f"variable member_kick_y atom random(-{v},{v},{seed})\n"
                    "velocity all set v_member_kick_x v_member_kick_y NULL sum yes units box\n")
    return path


def member(args) -> None:
    """Another coupled realisation from the window's end (betaA_memberSEED):
    the velocities there kicked at random by up to 1e-9 m/s (MEMBER_KICK_VELOCITY), then the
    coupled deck on one rank.  Twin, sister and members form the ensemble
    that `table` compares the replay with."""
    check_member_seed(args.seed)                 # before anything is copied
    _coupled_from_window_end(args, f"member{args.seed}", lambda run: [
        "--include", str(perturbation_include(run / "perturbation.in", args.seed))])


def extend(args) -> None:
    """A longer window for the same angle: the replayed run's coupled deck goes
    on for --revolutions more from its window's end, recorded (betaA_NAME,
    NAME = --name, longer[N]), and the window plus that recording is replayed
    cyclically with every assignment (betaA_NAME_<assignment>), from the
    state at its end."""
    from cases import run as runner
    from cases.replay import steps_per_revolution
    base = Path(args.out)
    src = base / f"beta{args.angle:g}_replay"
    if not EXTENSION_NAME.fullmatch(args.name):
        raise SystemExit(f"extend: --name must be 'longer' with an optional number, got {args.name!r}")
    dst = base / f"beta{args.angle:g}_{args.name}"
    params = json.loads((src / "params.json").read_text())
    start, end = params["replay"]["window"]
    new_end = end + args.revolutions * steps_per_revolution(params)
    if dst.exists():
        shutil.rmtree(dst)
    dst.mkdir(parents=True)
    for sub in ("geometry", "restart"):
        shutil.copytree(src / sub, dst / sub)
    for f in ("bed.in", "materials.in"):
        shutil.copy(src / f, dst / f)
    for sub in ("dump", "vtk", "replay"):
        (dst / sub).mkdir()
    info = dict(params["replay"], window=[start, new_end],
                window_revolutions=params["replay"]["window_revolutions"] + args.revolutions)
    longer = dict(params, case=dst.name, replay=info)
    (dst / "params.json").write_text(json.dumps(longer, indent=2) + "\n")
    seg = dict(params, minutes=new_end * p.TIME_STEP / 60, restart_seconds=1e9,
               resumed_from=str((dst / "restart" / f"hearth.{end}.restart").resolve()),
               heat_keywords=f"record {(dst / 'replay' / 'ext').resolve()} {end} {new_end} "
                             f"record_positions {params['every']}")
    run_args = runner.parser().parse_args(["--angle", f"{args.angle:g}", "--quiet"])
    rc = runner.run_liggghts(runner.command(run_args, dst.resolve(), seg), dst.resolve(),
                             seg["minutes"], True)
    if rc != 0 or runner.heating_end(dst / "screen.txt") != (new_end, new_end):
        raise SystemExit(f"{dst}: the recording of the longer window failed; see log.liggghts")
    for assignment in ASSIGNMENTS:
        replay_longer(dst, assignment,
                      assignment_options(assignment, src / "replay" / "window"))


#: Names of the longer-window recordings of `extend` (betaA_longer, betaA_longer8).
EXTENSION_NAME = re.compile(r"longer\d*")


def is_extension(run: Path) -> bool:
    """A longer-window recording of `extend` (not itself a replay)."""
    return (run / "replay" / "ext.contacts").exists()


def extensions(base: Path, angle: str) -> list[Path]:
    return [run for run in sorted(base.glob(f"beta{angle}_longer*")) if is_extension(run)]


def replay_longer(dst: Path, name: str, options: list[str]) -> Path:
    """A longer window of `extend` (betaA_longer[N]) replayed cyclically with
    hearth-replay ``options`` from the state at its end, as betaA_longer[N]_NAME."""
    src = dst.with_name(dst.name.split("_")[0] + "_replay")
    longer = json.loads((dst / "params.json").read_text())
    total = round(longer["minutes"] * 60 / p.TIME_STEP)
    other = dst.with_name(f"{dst.name}_{name}")
    if other.exists():
        shutil.rmtree(other)
    (other / "dump").mkdir(parents=True)
    subprocess.run(replay_command([src / "replay" / "window.contacts",
                                   dst / "replay" / "ext.contacts"],
                                  dst / "replay" / "ext.end.state", total, other, cycle=2,
                                  dump_every=round(longer["dump_seconds"] / p.TIME_STEP),
                                  ledger=other / "ledger.replay.txt", options=options),
                   check=True, stdout=subprocess.DEVNULL)
    (other / "params.json").write_text(json.dumps(dict(longer, case=other.name), indent=2) + "\n")
    return other


@functools.lru_cache(maxsize=None)
def _dump_stats(run: Path) -> dict[int, tuple[float, float]]:
    """Mean surface temperature and sigma [K] of every dump of a run, by step
    (read once: both tables compare the same runs)."""
    out = {}
    for f in dump_files(run):
        T = read_dump(f)[0]["f_Temp"]
        out[file_step(f)] = (float(np.mean(T)), float(np.std(T)))
    return out


def _stats(run: Path, after: int) -> dict[int, tuple[float, float]]:
    return {step: v for step, v in _dump_stats(run).items() if step > after}


@functools.lru_cache(maxsize=None)
def _revolutions(run: Path) -> list:
    """Revolution means of a coupled run's contact statistics (read once)."""
    from cases.replay import steps_per_revolution
    from postprocess.contact_stats import read_contact_stats, revolution_means
    P = steps_per_revolution(json.loads((run / "params.json").read_text()))
    return revolution_means(read_contact_stats(run / "contact_stats.txt"), P)


def wall_conductance(run: Path, first: int, last: int) -> float:
    """Mean wall conductance [W/K] of a coupled run over revolutions
    first..last (contact_stats.txt): the quantity that drives the heating."""
    means = [m.wall_conductance_W_per_K for m in _revolutions(run)
             if first <= m.revolution <= last]
    return float(np.mean(means)) if means else float("nan")


def print_wall_conductances(base: Path) -> None:
    """Per angle: the recorded windows' wall conductance against each coupled
    realisation's mean over the compared revolutions after the window."""
    from cases.replay import steps_per_revolution
    for replayed in sorted(base.glob("beta*_replay")):
        angle = replayed.name[4:-len("_replay")]
        realisations = coupled_realisations(base, angle)
        if not realisations:
            continue
        params = json.loads((replayed / "params.json").read_text())
        P = steps_per_revolution(params)
        start, end = (s // P for s in params["replay"]["window"])
        last = round(params["minutes"] * 60 / p.TIME_STEP) // P
        window = {f"window {start}-{end}": wall_conductance(replayed, start + 1, end)}
        for longer in extensions(base, angle):
            e = json.loads((longer / "params.json").read_text())["replay"]["window"][1] // P
            window[f"window {start}-{e}"] = (wall_conductance(replayed, start + 1, end) *
                                             (end - start) + wall_conductance(longer, end + 1, e) *
                                             (e - end)) / (e - start)
        after = {name: wall_conductance(run, end + 1, last) for name, run in realisations.items()}
        print(f"{angle:>5} deg wall conductance [W/K]: " +
              ", ".join(f"{k} {v:.3f}" for k, v in window.items()) +
              f"; coupled, revolutions {end + 1}-{last}: " +
              ", ".join(f"{k} {v:.3f}" for k, v in after.items()) +
              f" (mean {np.mean(list(after.values())):.3f})")
        if len(after) > 1:
            # if the revolutions were independent, their n-revolution means
            # would scatter by (revolution-to-revolution sd) / sqrt(n)
            n = last - end
            per_rev = [m.wall_conductance_W_per_K for run in realisations.values()
                       for m in _revolutions(run) if end < m.revolution <= last]
            rev_sd = float(np.std(per_rev, ddof=1))
            print(f"      {n}-revolution means scatter by {np.std(list(after.values()), ddof=1):.3f}"
                  f" W/K across the realisations; single revolutions by {rev_sd:.3f}, "
                  f"independent ones would give {rev_sd / np.sqrt(n):.3f}")


def _write_csv(path: Path, rows: list[dict]) -> None:
    if rows:
        with open(path, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


def _label(run_name: str) -> str:
    """A variant's label from its directory name after betaA_."""
    name = re.sub(r"^longer\d*_", "", run_name)
    if name.startswith("spread_seed"):
        return f"spread draw {name[len('spread_seed'):]}"
    return name


def table(base: Path) -> list[dict]:
    rows = []
    for replayed in sorted(base.glob("beta*_replay")):
        angle = replayed.name[4:-len("_replay")]
        coupled = base / f"beta{angle}_coupled"
        if not (coupled / "summary.json").exists():
            continue
        prefix = f"beta{angle}_"
        own_info = json.loads((replayed / "params.json").read_text())["replay"]
        variants = [(own_info.get("assignment", "matched"), replayed)]
        for run in sorted(base.glob(prefix + "*")):
            name = run.name[len(prefix):]
            if name not in ("replay", "coupled") and not is_extension(run) and \
                    (run / "params.json").exists():
                variants.append((_label(name), run))
        window_end = own_info["window"][1]
        coupled_stats = _stats(coupled, window_end)
        for variant, run in variants:
            params = json.loads((run / "params.json").read_text())
            if "replay" in params:
                info = params["replay"]
            elif (run / "summary.json").exists():          # a sister: coupled from the window's end
                info = own_info
            else:
                continue
            end = max(info["window"][1], window_end)
            ref = {k: v for k, v in coupled_stats.items() if k > end}
            got = _stats(run, end)
            for step in sorted(set(ref) & set(got)):
                rows.append({"angle_deg": float(angle), "replay": variant,
                             "window_revolutions": info["window_revolutions"],
                             "t_s": step * p.TIME_STEP,
                             "coupled_mean_K": ref[step][0], "replay_mean_K": got[step][0],
                             "coupled_sigma_K": ref[step][1], "replay_sigma_K": got[step][1],
                             "d_mean_K": got[step][0] - ref[step][0],
                             "d_sigma_K": got[step][1] - ref[step][1]})
    _write_csv(base / "replay_validation.csv", rows)
    return rows


def coupled_realisations(base: Path, angle: str) -> dict[str, Path]:
    """The finished fully coupled runs of one angle from the same state at the
    window's end: the twin, the sister and the members, by name."""
    runs = {}
    for run in sorted(base.glob(f"beta{angle}_*")):
        label = run.name[len(f"beta{angle}_"):]
        if (label in ("coupled", "sister") or label.startswith("member")) and \
                (run / "summary.json").exists():
            runs[label] = run
    return runs


def ensemble(stats: dict[str, dict[int, tuple[float, float]]]) -> dict[int, dict]:
    """Per output step common to all realisations: their number K, the
    ensemble mean of the mean surface temperature and of sigma [K], and the
    standard deviation of each across the realisations (ddof 1) [K]."""
    steps = sorted(set.intersection(*(set(s) for s in stats.values())))
    out = {}
    for step in steps:
        m = np.array([s[step][0] for s in stats.values()])
        sg = np.array([s[step][1] for s in stats.values()])
        out[step] = {"members": len(m), "mean_K": float(m.mean()), "sigma_K": float(sg.mean()),
                     "sd_mean_K": float(m.std(ddof=1)) if len(m) > 1 else float("nan"),
                     "sd_sigma_K": float(sg.std(ddof=1)) if len(sg) > 1 else float("nan")}
    return out


def ensemble_table(base: Path) -> list[dict]:
    """Every replay of an angle against the mean of its coupled realisations
    (at least 2), and each realisation against the mean of the others; writes
    replay_validation_ensemble.csv next to the runs."""
    rows = []
    for replayed in sorted(base.glob("beta*_replay")):
        angle = replayed.name[4:-len("_replay")]
        realisations = coupled_realisations(base, angle)
        if len(realisations) < 2:
            continue
        own = json.loads((replayed / "params.json").read_text())["replay"]
        end = own["window"][1]
        stats = {name: _stats(run, end) for name, run in realisations.items()}
        ens = ensemble(stats)
        candidates = [(own.get("assignment", "matched"), own["window_revolutions"], replayed)]
        for run in sorted(base.glob(f"beta{angle}_*")):
            name = run.name[len(f"beta{angle}_"):]
            if name == "replay" or name in realisations or is_extension(run) or \
                    not (run / "params.json").exists():
                continue
            info = json.loads((run / "params.json").read_text()).get("replay")
            if info:
                candidates.append((_label(name), info["window_revolutions"], run))
        compared = [(n, w, _stats(r, end), ens) for n, w, r in candidates]
        for window in sorted({c[1] for c in compared}):   # the replay's ensemble mean
            draws = {c[0]: c[2] for c in compared if c[0].startswith("spread draw ") and
                     c[1] == window}
            if len(draws) > 1:
                mean = ensemble(draws)
                compared.append((f"spread, mean of {len(draws)} draws", window,
                                 {k: (v["mean_K"], v["sigma_K"]) for k, v in mean.items()}, ens))
        for name in realisations:               # a realisation against the others' mean
            others = ensemble({k: v for k, v in stats.items() if k != name})
            compared.append((f"coupled:{name}", 0, stats[name], others))
        for name, window, got, ref in compared:
            for step in sorted(set(got) & set(ref)):
                e = ref[step]
                rows.append({"angle_deg": float(angle), "replay": name,
                             "window_revolutions": window, "t_s": step * p.TIME_STEP,
                             "members": e["members"], "ensemble_mean_K": e["mean_K"],
                             "ensemble_sigma_K": e["sigma_K"], "sd_mean_K": e["sd_mean_K"],
                             "sd_sigma_K": e["sd_sigma_K"],
                             "replay_mean_K": got[step][0], "replay_sigma_K": got[step][1],
                             "d_mean_K": got[step][0] - e["mean_K"],
                             "d_sigma_K": got[step][1] - e["sigma_K"]})
    _write_csv(base / "replay_validation_ensemble.csv", rows)
    _plot_ensemble(base / "replay_against_ensemble.png", rows)     # + .csv of the plotted lines
    return rows


def _plot_ensemble(png: Path, rows: list[dict]) -> None:
    """The realisations' and the spread draws' mean deviations over time."""
    from postprocess.plots import plot_replay_against_ensemble
    panels = {}
    for r in rows:
        name, window = r["replay"], r["window_revolutions"]
        if name.startswith("coupled:"):
            label = f"coupled {name[len('coupled:'):]}"
        elif name.startswith("spread, mean of"):
            label = f"replay, {window}-revolution window ({name[len('spread, '):]})"
        else:
            continue
        series = panels.setdefault(f"β = {r['angle_deg']:g}°", {}).setdefault(label, ([], [], []))
        for k, key in enumerate(("t_s", "d_mean_K", "d_sigma_K")):
            series[k].append(r[key])
    if panels:
        plot_replay_against_ensemble({p_: {k: tuple(np.array(v) for v in s) for k, s in d.items()}
                                      for p_, d in panels.items()}, png, TOLERANCE_K)


def _print_worst(rows: list[dict], title: str) -> None:
    """Largest |d mean| and |d sigma| per angle, window and replay; the single
    spread draws in one line: the median of their largest deviations and how
    many of them stay within TOLERANCE_K."""
    print(title)
    print(f"{'angle':>5} {'window':>6} {'replay':>26} {'max|d mean| K':>14} {'max|d sigma| K':>15} "
          f"{'within ' + str(TOLERANCE_K) + ' K':>12}")
    worst = {}
    for r in rows:
        key = (r["angle_deg"], r["window_revolutions"], r["replay"])
        dm, ds = worst.get(key, (0.0, 0.0))
        worst[key] = (max(dm, abs(r["d_mean_K"])), max(ds, abs(r["d_sigma_K"])))
    draws = {}
    for (angle, window, variant), d in sorted(worst.items()):
        if variant.startswith("spread draw "):
            draws.setdefault((angle, window), []).append(d)
            continue
        print(f"{angle:5g} {window:6d} {variant:>26} {d[0]:14.3f} {d[1]:15.3f} "
              f"{'yes' if max(d) <= TOLERANCE_K else 'no':>12}")
    for (angle, window), d in sorted(draws.items()):
        d = np.array(d)
        ok = int(np.sum(d.max(axis=1) <= TOLERANCE_K))
        print(f"{angle:5g} {window:6d} {f'spread, {len(d)} draws, median':>26} "
              f"{np.median(d[:, 0]):14.3f} {np.median(d[:, 1]):15.3f} {f'{ok} of {len(d)}':>12}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validate_replay", description=__doc__.splitlines()[0])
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
                                    "seeded by a ~1e-9 m/s random velocity (after `run`; --seed: a prime > 10000)"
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
    _print_worst(rows, "against the coupled twin")
    ens = ensemble_table(Path(args.out))
    if ens:
        print()
        _print_worst(ens, "against the mean of the coupled realisations (twin, sister, members; "
                          "window 0 = one realisation against the others)")
        print()
        print_wall_conductances(Path(args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
