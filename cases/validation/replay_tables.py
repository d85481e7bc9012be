"""Comparing the replay validation's runs: the replays against the coupled
twin and against the ensemble of coupled realisations, the windows' wall
conductance, the floor-contact persistence (python -m cases.validation.replay
table / persistence).
"""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from cases import parameters as p
from cases.casedir import SUMMARY
from cases.validation.naming import _label, coupled_realisations, extensions, is_extension, run_dir
from postprocess.case import is_case, read_case, run_name, run_prefix
from postprocess.dumps import read_dump
from postprocess.runfiles import dump_files, file_step
from postprocess.tables import write_csv

#: 0.3 K: the agreement asked of the replay at every output time, against one
#: coupled run and against the ensemble of coupled realisations.
TOLERANCE_K = 0.3


def persistence(args) -> None:
    """Floor-contact autocorrelation after 1..--revolutions revolutions for
    the twin, the sister and every replay of one angle (after the window)."""
    from postprocess.persistence import floor_contact_autocorrelation, heights
    base = Path(args.out)
    name = run_name(args.angle)
    spec = read_case(run_dir(base, args.angle, "replay"))
    end = spec.replay.window[1]
    per_rev = spec.rotation_period_s / spec.dump_seconds
    if abs(per_rev - round(per_rev)) > 1e-9:
        raise SystemExit(f"persistence: dumps every {spec.dump_seconds} s do not divide "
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
            label = spec.replay.assignment or "matched"
        print(f"{label:>22}  " +
              " ".join(f"{c:5.2f}" for c in C[per_rev::per_rev]))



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
    from postprocess.contact_stats import read_contact_stats, revolution_means
    P = read_case(run).steps_per_revolution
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
    for replayed in sorted(base.glob("beta*_replay")):
        angle = replayed.name[4:-len("_replay")]
        realisations = coupled_realisations(base, angle)
        if not realisations:
            continue
        spec = read_case(replayed)
        P = spec.steps_per_revolution
        start, end = (s // P for s in spec.replay.window)
        last = spec.total_steps // P
        window = {f"window {start}-{end}": wall_conductance(replayed, start + 1, end)}
        for longer in extensions(base, angle):
            e = read_case(longer).replay.window[1] // P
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



def _write_rows(path: Path, rows: list[dict]) -> None:
    if rows:
        write_csv(path, list(rows[0]), [list(r.values()) for r in rows])


def table(base: Path) -> list[dict]:
    rows = []
    for replayed in sorted(base.glob("beta*_replay")):
        angle = replayed.name[4:-len("_replay")]
        coupled = run_dir(base, angle, "coupled")
        if not (coupled / SUMMARY).exists():
            continue
        prefix = run_prefix(angle)
        own_info = read_case(replayed).replay
        variants = [(own_info.assignment or "matched", replayed)]
        for run in sorted(base.glob(prefix + "*")):
            name = run.name[len(prefix):]
            if name not in ("replay", "coupled") and not is_extension(run) and \
                    is_case(run):
                variants.append((_label(name), run))
        window_end = own_info.window[1]
        coupled_stats = _stats(coupled, window_end)
        for variant, run in variants:
            info = read_case(run).replay
            if info is None:
                if not (run / SUMMARY).exists():
                    continue
                info = own_info                     # a sister: coupled from the window's end
            end = max(info.window[1], window_end)
            ref = {k: v for k, v in coupled_stats.items() if k > end}
            got = _stats(run, end)
            for step in sorted(set(ref) & set(got)):
                rows.append({"angle_deg": float(angle), "replay": variant,
                             "window_revolutions": info.window_revolutions,
                             "t_s": step * p.TIME_STEP,
                             "coupled_mean_K": ref[step][0], "replay_mean_K": got[step][0],
                             "coupled_sigma_K": ref[step][1], "replay_sigma_K": got[step][1],
                             "d_mean_K": got[step][0] - ref[step][0],
                             "d_sigma_K": got[step][1] - ref[step][1]})
    _write_rows(base / "replay_validation.csv", rows)
    return rows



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
        own = read_case(replayed).replay
        end = own.window[1]
        stats = {name: _stats(run, end) for name, run in realisations.items()}
        ens = ensemble(stats)
        candidates = [(own.assignment or "matched", own.window_revolutions, replayed)]
        for run in sorted(base.glob(run_prefix(angle) + "*")):
            name = run.name[len(run_prefix(angle)):]
            if name == "replay" or name in realisations or is_extension(run) or \
                    not is_case(run):
                continue
            info = read_case(run).replay
            if info:
                candidates.append((_label(name), info.window_revolutions, run))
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
    _write_rows(base / "replay_validation_ensemble.csv", rows)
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


def print_worst(rows: list[dict], title: str) -> None:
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
