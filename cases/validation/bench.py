"""make bench: the cost of the walls and of the thermal models on the real hearth deck.

In one invocation, on one prepared case (45 deg, loss mode), the heating run
of cases/hearth/in.hearth is timed for: the old deck's mechanics (every wall a
mesh, --walls mesh), the default deck's mechanics (analytic floor, shaft,
outer wall and lid, --walls fast), mechanics + fix heat/shells at its default
sub-cycling on the default deck, the same with 2 MPI ranks (the grid of
casedir.PROCESSOR_GRIDS), LIGGGHTS'
heat/gran/conduction on the mesh deck (it takes heat from meshes only), and
the orientation-resolved particles (cells 48) and the near contacts
(near_contact 0.4) on the default deck;
fix heat/shells on a floor of industrial size (INDUSTRIAL) at 1 and 2 ranks,
as particle-steps per second; and the fed floor (FED) coupled with its
recording against hearth-replay of that recording over the same steps.
Variants are interleaved over the repetitions so drifts of the machine hit
all alike; the time is LIGGGHTS' own "Loop time" of the heating run
(settling excluded).  Ratios, not absolute times, are the result.
"""
from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
from pathlib import Path

from cases import casedir
from cases import parameters as p
from cases.casedir import MPI_ENV, REPO
from cases.run import parser as run_parser
from cases.run import prepare
from cases.stages import RunOptions
from postprocess.case import CaseSpec
from postprocess.tables import write_csv

LOOP = re.compile(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps")
PAIR = re.compile(r"^Pair +time \(%\) = ([\d.eE+-]+)", re.M)
VARIANTS = [  # name, thermal_model, ranks, walls, deck variables
    ("mechanics_mesh_walls", 0, 1, "mesh", {}),
    ("mechanics", 0, 1, "fast", {}),
    ("heat_shells", 1, 1, "fast", {}),
    ("heat_shells_2ranks", 1, 2, "fast", {}),
    ("mechanics_2ranks", 0, 2, "fast", {}),
    ("heat_gran_conduction_mesh_walls", 2, 1, "mesh", {}),
    # orientation-resolved particles at 48 cells per shell, at their own
    # sub-cycling interval (parameters.THERMAL_EVERY_CELLS) and at the radial one's
    ("heat_shells_cells48", 1, 1, "fast", {"heat_keywords": "export_temp yes cells 48",
                                           "every": str(p.THERMAL_EVERY_CELLS)}),
    ("heat_shells_cells48_every100", 1, 1, "fast", {"heat_keywords": "export_temp yes cells 48",
                                                    "every": str(p.THERMAL_EVERY)}),
    # and at 192, the count the resting sphere's convergence justifies (issue #28)
    ("heat_shells_cells192", 1, 1, "fast", {"heat_keywords": "export_temp yes cells 192",
                                            "every": str(p.THERMAL_EVERY_CELLS)}),
    # ... with the innermost shell one node (half the conduction's sub-steps at 192)
    ("heat_shells_cells192_cs9", 1, 1, "fast",
     {"heat_keywords": "export_temp yes cells 192 cell_shells 9",
      "every": str(p.THERMAL_EVERY_CELLS)}),
    # gas conduction across gaps (near_contact, 0.4 r)
    ("heat_shells_near", 1, 1, "fast",
     {"heat_keywords": f"export_temp yes near_contact {p.NEAR_CONTACT_CUTOFF:g}"}),
]
# --explore: what LIGGGHTS offers for a small bed, on the default deck
EXPLORE = [
    ("heat_shells_2ranks_grid_liggghts", 1, 2, "fast", {"processor_grid": "* * *"}),
    ("heat_shells_2ranks_grid_2x1x1", 1, 2, "fast", {"processor_grid": "2 1 1"}),
    ("heat_shells_2ranks_grid_1x2x1", 1, 2, "fast", {"processor_grid": "1 2 1"}),
    ("heat_shells_skin_2mm", 1, 1, "fast", {"neighbor_skin": "0.002"}),
    ("heat_shells_skin_5mm", 1, 1, "fast", {"neighbor_skin": "0.005"}),
]
RATIOS = [  # label, numerator, denominator
    ("mesh walls / fast walls (mechanics, 1 rank)", "mechanics_mesh_walls", "mechanics"),
    ("heat_shells / mechanics (fast walls)", "heat_shells", "mechanics"),
    ("1 rank / 2 ranks (heat_shells)", "heat_shells", "heat_shells_2ranks"),
    ("1 rank / 2 ranks (mechanics)", "mechanics", "mechanics_2ranks"),
    ("heat_gran_conduction / mechanics (mesh walls)", "heat_gran_conduction_mesh_walls",
     "mechanics_mesh_walls"),
    ("heat_shells cells 48 / mechanics (fast walls)", "heat_shells_cells48", "mechanics"),
    ("heat_shells cells 48 / heat_shells radial", "heat_shells_cells48", "heat_shells"),
    (f"heat_shells cells 48 at every {p.THERMAL_EVERY} / mechanics (fast walls)",
     "heat_shells_cells48_every100", "mechanics"),
    ("heat_shells cells 192 / mechanics (fast walls)", "heat_shells_cells192", "mechanics"),
    ("heat_shells cells 192, cell_shells 9 / mechanics (fast walls)", "heat_shells_cells192_cs9",
     "mechanics"),
    ("heat_shells near_contact / heat_shells", "heat_shells_near", "heat_shells"),
    ("heat_shells near_contact / mechanics (fast walls)", "heat_shells_near", "mechanics"),
]
#: A floor of industrial size (our assumptions, not a furnace's
#: drawing): 2 m across, a 0.2 m shaft, four arms of six blades 120 mm long
#: and 20 mm thick, 10 mm spheres covering the floor as the paper's 606 cover
#: its 550 mm one (30,000 in one layer), walls 0.3 m high.
INDUSTRIAL = ["--rig", "floor_diameter=2.0", "--rig", "shaft_diameter=0.2",
              "--rig", "blade_length=0.12", "--rig", "blade_thickness=0.02",
              "--rig", "blade_spacing=0.135", "--rig", "wall_spacing=0.1",
              "--rig", "blade_count=6", "--rig", "arm_count=4", "--rig", "blade_height=0.1",
              "--rig", "wall_height=0.3", "--rig", "shaft_height=0.3",
              "--particle-diameter", "0.01", "--particles", "30000"]
INDUSTRIAL_RANKS = (1, 2)
EXPLORE_RATIOS = [
    ("1 rank / 2 ranks, LIGGGHTS' own grid", "heat_shells", "heat_shells_2ranks_grid_liggghts"),
    ("1 rank / 2 ranks, grid 2x1x1", "heat_shells", "heat_shells_2ranks_grid_2x1x1"),
    ("1 rank / 2 ranks, grid 1x2x1", "heat_shells", "heat_shells_2ranks_grid_1x2x1"),
    ("skin 3 mm / skin 2 mm (1 rank)", "heat_shells", "heat_shells_skin_2mm"),
    ("skin 3 mm / skin 5 mm (1 rank)", "heat_shells", "heat_shells_skin_5mm"),
]


def pair_work_of(variant: tuple) -> tuple:
    """What decides a variant's LIGGGHTS Pair work: its rank count, its
    neighbour lists' reach (skin, near contacts) and its processor grid.
    Ratios in Pair-time units are given between variants alike in these."""
    _, _, ranks, _, variables = variant
    return (ranks, variables.get("neighbor_skin"), variables.get("processor_grid"),
            "near_contact" in variables.get("heat_keywords", ""))


def case_args(seconds: float, out: Path, untimed: float = 0.0) -> list[str]:
    """cases.run options of a timed case: 45 deg, loss mode, ``untimed`` and
    then ``seconds`` of heating after a short settling, no output worth
    writing."""
    return ["--angle", "45", "--mode", "loss", "--minutes", f"{(untimed + seconds) / 60:.8f}",
            "--settle-time", "0.05", "--dump-seconds", "1000", "--vtk-seconds", "1000",
            "--restart-seconds", "1000", "--thermo-steps", "100000", "--quiet",
            "--out", str(out)]


def time_variant(out: Path, spec: CaseSpec, options: RunOptions, model: int, ranks: int,
                 walls: str, variables: dict, untimed_steps: int = 0) -> tuple[float, int, float]:
    """Loop seconds, steps and LIGGGHTS' Pair seconds of the variant's timed
    run: the heating, or with ``untimed_steps`` what follows that many steps
    of it (run apart)."""
    cmd = casedir.deck_command(out, spec.replace(walls=walls), ranks=ranks,
                               thermo_steps=options.thermo_steps,
                               extra_variables={"thermal_model": str(model),
                                                "untimed_steps": str(untimed_steps), **variables})
    proc = subprocess.run(cmd, cwd=out, capture_output=True, text=True, errors="replace",
                          env=dict(os.environ, **MPI_ENV))
    log = (out / "log.liggghts").read_text(errors="replace")
    loops = list(LOOP.finditer(log))
    expected = spec.total_steps - untimed_steps       # settling, [untimed,] the timed run
    if (proc.returncode != 0 or len(loops) < 2 + (untimed_steps > 0)
            or int(loops[-1].group(3)) != expected):
        raise RuntimeError(f"benchmark run failed (thermal_model {model}, {ranks} ranks, "
                           f"{walls} walls, {variables}; expected a last run of {expected} "
                           f"steps); see {out / 'log.liggghts'}\n"
                           f"{proc.stdout[-1500:]}{proc.stderr[-1500:]}")
    seconds, _, steps = loops[-1].groups()
    pair = PAIR.search(log, loops[-1].end())              # the timed run's own section
    if not pair or float(pair.group(1)) <= 0.0:
        raise RuntimeError(f"{out / 'log.liggghts'}: no Pair time after the last loop")
    return float(seconds), int(steps), float(pair.group(1))


def time_thermogram(case: Path, repetitions: int) -> float:
    """Median seconds to render and evaluate one 640 x 512 camera frame of the
    case's first dump (the settled bed, 606 particles; postprocess thermogram)."""
    import time

    from postprocess.camera import Camera, Scene
    from postprocess.dumps import read_dump
    from postprocess.radiometry import Radiometer
    from postprocess.runfiles import dump_files
    from postprocess.temperatures import surface_temperature
    from postprocess.thermogram import MeasuringPoints, evaluate
    frame = read_dump(dump_files(case)[0])[0]
    camera, scene, radiometer, points = Camera(), Scene.of_run(case), Radiometer(), MeasuringPoints()
    times = []
    for _ in range(max(3, repetitions)):
        t0 = time.perf_counter()
        evaluate(camera, scene, radiometer, points, 0.0, frame["x"], frame["y"], frame["z"],
                 frame["radius"], surface_temperature(frame))
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def time_industrial(out: Path, repetitions: int, seconds: float) -> list[tuple]:
    """The default deck with fix heat/shells on the INDUSTRIAL floor, at 1 and
    2 ranks, interleaved: (ranks, repetition, seconds, steps, particles,
    particle-steps per second) of the heating run."""
    base = case_args(seconds, out / "industrial") + INDUSTRIAL
    case, spec, options = prepare(run_parser().parse_args(base))
    n = spec.bed.particles
    rows = []
    for rep in range(repetitions):
        for ranks in INDUSTRIAL_RANKS:
            seconds_, steps, _ = time_variant(case, spec, options, 1, ranks, "fast", {})
            rows.append((ranks, rep, seconds_, steps, n, n * steps / seconds_))
            print(f"rep {rep}: industrial floor, {ranks} rank(s) {seconds_:8.2f} s for {steps} "
                  f"steps ({n * steps / seconds_:,.0f} particle-steps/s)", flush=True)
    return rows


#: The fed floor of the bench: the outward sweep's (cases/validation/VALIDATION.md,
#: "Outward conveying"), 5 particles per second from the batch bed of 606.
FED = ["--feed-rate", "5", "--inclination", "outward"]


def time_fed_replay(out: Path, repetitions: int, seconds: float) -> list[tuple]:
    """The fed floor coupled with its recording (fix heat/shells record, from
    t = 0), then hearth-replay of that recording over the same steps:
    (repetition, coupled loop seconds, replay seconds, steps) per repetition.
    The replay's time includes reading the recording."""
    import time

    from cases.replay import REPLAY
    base = case_args(seconds, out / "fed") + FED
    case, spec, options = prepare(run_parser().parse_args(base))
    total = spec.total_steps
    prefix = case / "fed_record"
    rows = []
    for rep in range(repetitions):
        cmd = casedir.deck_command(case, spec, thermo_steps=options.thermo_steps,
                                   heat_keywords=f"record {prefix} 0 {total} "
                                                 f"record_positions {spec.every}")
        proc = subprocess.run(cmd, cwd=case, capture_output=True, text=True, errors="replace",
                              env=dict(os.environ, **MPI_ENV))
        loops = LOOP.findall((case / "log.liggghts").read_text(errors="replace"))
        if proc.returncode != 0 or len(loops) < 2:
            raise RuntimeError(f"benchmark run failed (the fed floor, recorded); see "
                               f"{case / 'log.liggghts'}\n{proc.stdout[-1500:]}{proc.stderr[-1500:]}")
        coupled_s, _, steps = loops[-1]
        t0 = time.perf_counter()
        replay = subprocess.run([str(REPLAY), "--contacts", f"{prefix}.contacts", "--state",
                                 f"{prefix}.start.state", "--until", str(total), "--out",
                                 str(case / "fed_replay")], capture_output=True, text=True)
        replay_s = time.perf_counter() - t0
        if replay.returncode != 0:
            raise RuntimeError(f"benchmark replay failed: {replay.stdout[-1500:]}"
                               f"{replay.stderr[-1500:]}")
        rows.append((rep, float(coupled_s), replay_s, int(steps)))
        print(f"rep {rep}: fed floor coupled {float(coupled_s):8.2f} s, its replay "
              f"{replay_s:8.3f} s for {steps} steps ({float(coupled_s) / replay_s:.0f} x)",
              flush=True)
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.bench", description=__doc__.splitlines()[0])
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=1.5, help="simulated heating time per run [s]")
    ap.add_argument("--untimed-seconds", type=float, default=1.5,
                    help="heating run before the timed one [s] (one-off costs such as the "
                         "footprint tables' first fills out of the ratios; 0: time from the "
                         "start of the heating)")
    ap.add_argument("--out", default=str(REPO / "results" / "bench"))
    ap.add_argument("--industrial", action=argparse.BooleanOptionalAction, default=True,
                    help="also the industrial-size floor (INDUSTRIAL) at 1 and 2 ranks")
    ap.add_argument("--industrial-seconds", type=float, default=0.03,
                    help="simulated heating time of the industrial runs [s]")
    ap.add_argument("--fed", action=argparse.BooleanOptionalAction, default=True,
                    help="also the fed floor coupled against its replay (FED)")
    ap.add_argument("--explore", action="store_true",
                    help="also MPI processor grids and neighbour skins on the default deck")
    ap.add_argument("--variants", default="",
                    help="only these variants, comma-separated (e.g. mechanics,heat_shells_cells48); "
                         "the ratios between them")
    a = ap.parse_args(argv)
    out = Path(a.out)
    variants = VARIANTS + (EXPLORE if a.explore else [])
    if a.variants:
        names = [v[0] for v in variants]
        wanted = [w for w in a.variants.split(",") if w]
        unknown = [w for w in wanted if w not in names]
        if unknown:
            ap.error(f"--variants: unknown variant(s) {', '.join(unknown)}; "
                     f"known: {', '.join(names)}")
        variants = [v for v in variants if v[0] in wanted]
    if a.untimed_seconds < 0:
        ap.error(f"--untimed-seconds must be >= 0 s, got {a.untimed_seconds:g}")
    base = case_args(a.seconds, out / "case", a.untimed_seconds)
    case, spec, options = prepare(run_parser().parse_args(base))
    untimed_steps = spec.steps_of(a.untimed_seconds)
    rows = []
    for rep in range(a.repetitions):
        for name, model, ranks, walls, variables in variants:
            seconds, steps, pair = time_variant(case, spec, options, model, ranks, walls,
                                                variables, untimed_steps)
            rows.append((name, rep, seconds, steps, steps / seconds, pair))
            print(f"rep {rep}: {name:32s} {seconds:8.2f} s for {steps} steps "
                  f"({steps / seconds:7.0f} steps/s)", flush=True)
    write_csv(out / "bench.csv", ["variant", "repetition", "loop_seconds", "steps",
                                  "steps_per_second", "pair_seconds"], rows)
    by = {v[0]: [r[2] for r in rows if r[0] == v[0]] for v in variants}
    # each run's loop time in units of its own Pair time: between variants of
    # the same pair work (pair_work_of) a machine that slows down for a whole
    # run (a shared host) cancels
    per_pair = {v[0]: [r[2] / r[5] for r in rows if r[0] == v[0]] for v in variants}
    pair_work = {v[0]: pair_work_of(v) for v in variants}
    ratio_rows = []

    def add_ratio(label: str, num: list[float], den: list[float]) -> None:
        per_rep = [x / y for x, y in zip(num, den)]
        med = statistics.median(per_rep)
        ratio_rows.append([label, f"{med:.4f}", f"{min(per_rep):.4f}", f"{max(per_rep):.4f}"])
        print(f"{label:48s} {med:6.3f} {min(per_rep):7.3f} {max(per_rep):7.3f}")

    print(f"\n{'ratio':48s} median    min     max  (per repetition)")
    for label, num, den in RATIOS + (EXPLORE_RATIOS if a.explore else []):
        if num not in by or den not in by:
            continue
        add_ratio(label, by[num], by[den])
        if pair_work[num] == pair_work[den]:
            add_ratio(f"{label}, in Pair time", per_pair[num], per_pair[den])
    if "heat_shells" in by:
        frame_s = time_thermogram(case, a.repetitions)
        steps_per_s = statistics.median(r[4] for r in rows if r[0] == "heat_shells")
        revolution_s = spec.steps_per_revolution / steps_per_s
        label = "thermogram frame (640x512) / one revolution (heat_shells)"
        ratio_rows.append([label, f"{frame_s / revolution_s:.4f}", "", ""])
        print(f"{label:48s} {frame_s / revolution_s:6.3f}   ({frame_s:.3f} s per frame, "
              f"{revolution_s:.1f} s per revolution)")
    if a.industrial:
        rows_i = time_industrial(out, a.repetitions, a.industrial_seconds)
        write_csv(out / "industrial.csv", ["ranks", "repetition", "loop_seconds", "steps",
                                           "particles", "particle_steps_per_second"], rows_i)
        rate = {k: statistics.median(r[5] for r in rows_i if r[0] == k) for k in INDUSTRIAL_RANKS}
        for k in INDUSTRIAL_RANKS:
            print(f"industrial floor (30,000 particles), {k} rank(s): {rate[k]:,.0f} particle-steps/s")
        label = "industrial floor: 2 ranks / 1 rank (particle-steps per second)"
        ratio_rows.append([label, f"{rate[2] / rate[1]:.4f}", "", ""])
        print(f"{label:48s} {rate[2] / rate[1]:6.3f}")
    if a.fed:
        rows_f = time_fed_replay(out, a.repetitions, a.seconds)
        write_csv(out / "fed_replay.csv", ["repetition", "coupled_loop_seconds",
                                           "replay_seconds", "steps"], rows_f)
        per_rep = [c / r for _, c, r, _ in rows_f]
        label = "fed floor: coupled / replay (the same steps, from t = 0)"
        ratio_rows.append([label, f"{statistics.median(per_rep):.4f}", f"{min(per_rep):.4f}",
                           f"{max(per_rep):.4f}"])
        print(f"{label:48s} {statistics.median(per_rep):6.1f} {min(per_rep):7.1f} "
              f"{max(per_rep):7.1f}")
    write_csv(out / "ratios.csv", ["ratio", "median", "min", "max"], ratio_rows)
    print(f"\n{out / 'bench.csv'}\n{out / 'ratios.csv'}")
    return 0


if __name__ == "__main__":
    from postprocess.errors import command_line
    raise SystemExit(command_line("python -m cases.validation.bench", main))
