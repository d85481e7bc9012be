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
"""
from __future__ import annotations

import argparse
import csv
import json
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
        if run.name.endswith("_longer") or not (run / "dump").is_dir():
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
    base = Path(args.out)
    name = f"beta{args.angle:g}"
    replayed, twin = base / f"{name}_replay", base / f"{name}_sister"
    params = json.loads((replayed / "params.json").read_text())
    coupled_twin(replayed, twin)
    common = _case_args(args.angle, params["mode"], params["minutes"],
                        params["heat_capacity_factor"], params["dump_seconds"])
    _cases_run(*common, "--mpi", str(args.mpi), "--resume", "--out", str(twin))


def extend(args) -> None:
    """A longer window for the same angle: the replayed run's coupled deck goes
    on for --revolutions more from its window's end, recorded (betaA_longer),
    and the window plus that recording is replayed cyclically with every
    assignment (betaA_longer_<assignment>), from the state at its end."""
    from cases import run as runner
    from cases.replay import steps_per_revolution
    base = Path(args.out)
    src = base / f"beta{args.angle:g}_replay"
    dst = base / f"beta{args.angle:g}_longer"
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
    total = round(params["minutes"] * 60 / p.TIME_STEP)
    for assignment in ASSIGNMENTS:
        other = base / f"{dst.name}_{assignment}"
        if other.exists():
            shutil.rmtree(other)
        (other / "dump").mkdir(parents=True)
        subprocess.run(replay_command([src / "replay" / "window.contacts",
                                       dst / "replay" / "ext.contacts"],
                                      dst / "replay" / "ext.end.state", total, other, cycle=2,
                                      dump_every=round(params["dump_seconds"] / p.TIME_STEP),
                                      ledger=other / "ledger.replay.txt",
                                      options=assignment_options(assignment, src / "replay" / "window")),
                       check=True, stdout=subprocess.DEVNULL)
        (other / "params.json").write_text(json.dumps(dict(longer, case=other.name), indent=2) + "\n")


def _stats(run: Path, after: int) -> dict[int, tuple[float, float]]:
    out = {}
    for f in dump_files(run):
        step = file_step(f)
        if step > after:
            T = read_dump(f)[0]["f_Temp"]
            out[step] = (float(np.mean(T)), float(np.std(T)))
    return out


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
            if name not in ("replay", "coupled", "longer") and (run / "params.json").exists():
                variants.append((name.replace("longer_", ""), run))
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
    if rows:
        with open(base / "replay_validation.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    return rows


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
    angle_command("extend", extend, "a window longer by --revolutions, replayed with every "
                                    "assignment (after `run` for the angle)"
                  ).add_argument("--revolutions", type=int, default=2)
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
    print(f"{'angle':>5} {'window':>6} {'replay':>8} {'max|d mean| K':>14} {'max|d sigma| K':>15} "
          f"{'within ' + str(TOLERANCE_K) + ' K':>12}")
    keys = sorted({(r["angle_deg"], r["window_revolutions"], r["replay"]) for r in rows})
    for (angle, window, variant) in keys:
        sel = [r for r in rows if (r["angle_deg"], r["window_revolutions"], r["replay"]) ==
               (angle, window, variant)]
        dm = max(abs(r["d_mean_K"]) for r in sel)
        ds = max(abs(r["d_sigma_K"]) for r in sel)
        print(f"{angle:5g} {window:6d} {variant:>8} {dm:14.3f} {ds:15.3f} "
              f"{'yes' if max(dm, ds) <= TOLERANCE_K else 'no':>12}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
