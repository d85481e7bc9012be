"""How the heaps answer the mechanics' uncertain inputs (issue #30): RFSA
(straight top view and through the camera reading) and heap persistence,
one input at a time, from steady beds.

    python -m cases.validation.sensitivity plan [--angles A ...]
    python -m cases.validation.sensitivity point ID        # e.g. beta45_sliding_sphere_sphere_x1.67
    python -m cases.validation.sensitivity table [--out CSV]
    python -m cases.validation.sensitivity figure [--out PNG]
    python -m cases.validation.sensitivity memory          # the exposure memory of points measured before it
    make -j2 sensitivity [SENSITIVITY_ANGLES="45 60 90"]   # every point not committed yet, then the table

A *base* per angle is the default bed (Table A1, adiabatic) coupled for
BASE_REVOLUTIONS from t = 0 with a restart at its end.  A point changes one
input and continues the base from that restart for SETTLE_REVOLUTIONS, then
MEASURE_REVOLUTIONS with dumps every 1/DUMPS_PER_REVOLUTION revolution; the
*control* continues it unchanged.  Inputs that cannot change on a restart
(the rig, the rolling model; a collision time below Table A1's, which
shortens the time step)
run from t = 0 instead and are measured over the same number of revolutions
after SCRATCH_WARMUP_REVOLUTIONS.  Per measured revolution a point records
the mean RFSA of its dumps in the straight view (no opening) and through the
camera reading (a pinhole at postprocess.camera.CAMERA_HEIGHT, CAMERA_OPENING
opening: the reading of cases/validation/VALIDATION.md's RFSA section), and
the share of particles off the floor; over the measured window the lengths
of the particles' completed stays off and on the floor [revolutions] (heap
persistence; a stay cut by the window's ends is not counted) and the bed's
exposure memory, the correlation of the particles' floor exposure 1, 2, 3
revolutions apart (postprocess.persistence.exposure_memory: how long the bed
keeps the same particles off the floor).  Each point's
numbers are committed as one JSON file in cases/validation/sensitivity/
(small, so a campaign longer than a session resumes from the repository);
the runs themselves stay in results/sensitivity/.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from cases import casedir
from cases import parameters as p
from cases.casedir import REPO, CaseError
from postprocess.camera import CAMERA_HEIGHT
from postprocess.case import PARAMS, read_case
from postprocess.dumps import read_dump
from postprocess.errors import HearthError, report
from postprocess.persistence import exposure_memory, off_floor, revolution_exposures
from postprocess.rfsa import rfsa_of_run_openings
from postprocess.runfiles import dump_files, file_step
from postprocess.tables import write_csv

ROOT = REPO / "results" / "sensitivity"
ROWS = Path(__file__).with_name("sensitivity")
ANGLES = (45, 60, 90)
#: The default bed is steady after 2-3 revolutions (VALIDATION.md, RFSA section).
BASE_REVOLUTIONS = 4
SETTLE_REVOLUTIONS = 2
MEASURE_REVOLUTIONS = 4
SCRATCH_WARMUP_REVOLUTIONS = 3
DUMPS_PER_REVOLUTION = 8
#: The camera reading's narrowest gap counted as free floor: a 2 mm opening
#: radius (VALIDATION.md, RFSA section).
CAMERA_OPENING = 0.002


@dataclasses.dataclass(frozen=True)
class Input:
    """One uncertain input of the mechanics and its plausible range.

    ``contact``: GROUP.FIELD of cases/parameters.py CONTACT_GROUPS, the
    values factors on Table A1's value of each pair in the group (``factor``)
    or the value every pair in it takes; ``rig``: a RigParameters field or
    ``inclination``."""
    name: str
    what: str
    values: tuple
    contact: str | None = None
    rig: str | None = None
    factor: bool = True
    option: str | None = None       # a cases.run option set at t = 0

    def label(self, value) -> str:
        return f"x{value:g}" if self.contact and self.factor else f"{value}"


INPUTS = (
    Input("sliding_sphere_sphere", "sliding friction sphere-sphere (Table A1 0.3)", (0.2, 0.5),
          contact="sphere_sphere.sliding_friction", factor=False),
    Input("sliding_sphere_walls", "sliding friction sphere-walls, every wall (Table A1 0.3 / "
          "0.3 / 0.25)", (0.2, 0.5), contact="sphere_walls.sliding_friction", factor=False),
    Input("rolling_all", "rolling friction, every pair (Table A1 0.015 / 0.02)", (0.5, 2.0),
          contact="all.rolling_friction"),
    Input("rolling_model", "rolling friction model between spheres (LIGGGHTS cdt, the "
          "default; epsd2 with the same coefficient, the walls keep cdt)", ("epsd2",),
          option="--rolling-model"),
    Input("restitution_all", "restitution, every pair (Table A1 0.85 / 0.75)", (0.8, 1.1),
          contact="all.restitution"),
    Input("collision_time_all", "collision time, every pair (Table A1 6e-4 s)", (0.5, 2.0),
          contact="all.collision_time"),
    Input("blade_clearance", "blade-floor clearance [m] (assumed 0.002)", (0.0005, 0.005),
          rig="blade_clearance"),
    Input("blade_height", "blade height [m] (assumed 0.06)", (0.03, 0.1), rig="blade_height"),
    Input("inclination", "inclination sense (assumed inward)", ("outward",), rig="inclination"),
)
CONTROL = "control"
#: The calibrated variant's check (issue #30): RFSA at every angle of Table A2,
#: the default (paper) and the calibrated mechanics alike from t = 0, like the
#: inputs that cannot change on a restart.
CALIBRATED = Input("mechanics", "the named variants of the mechanics (cases.run --mechanics, "
                   "cases/parameters.py MECHANICS)", ("paper", "calibrated"),
                   option="--mechanics")
CALIBRATED_ANGLES = (0, 15, 30, 45, 60, 75, 90)


def point_ids(angles=ANGLES) -> list[str]:
    """Every point of the campaign: per angle the control, then each input's
    values; then the calibrated variant at each of CALIBRATED_ANGLES."""
    ids = []
    for a in angles:
        ids.append(f"beta{a:g}_{CONTROL}")
        ids += [f"beta{a:g}_{i.name}_{i.label(v)}" for i in INPUTS for v in i.values]
    return ids + [f"beta{a:g}_{CALIBRATED.name}_{v}" for v in reversed(CALIBRATED.values)
                  for a in CALIBRATED_ANGLES]


def parse_id(point: str) -> tuple[float, Input | None, object]:
    """(angle, input or None for the control, value) of a point id."""
    for angle in ANGLES + tuple(range(0, 91, 15)):
        prefix = f"beta{angle:g}_"
        if not point.startswith(prefix):
            continue
        rest = point[len(prefix):]
        if rest == CONTROL:
            return float(angle), None, None
        for i in (*INPUTS, CALIBRATED):
            for v in i.values:
                if rest == f"{i.name}_{i.label(v)}":
                    return float(angle), i, v
    raise CaseError(f"no sensitivity point '{point}' (python -m cases.validation.sensitivity plan "
                    f"lists them, e.g. {point_ids()[1]})")


def contact_overrides(i: Input, value: float) -> list[str]:
    """GROUP.FIELD=VALUE for each pair of the input's group: Table A1 x value
    (a factor) or the value itself."""
    group, field = i.contact.split(".")
    pairs = p.CONTACT_GROUPS[group]
    names = {pair: name for name, members in p.CONTACT_GROUPS.items()
             if len(members) == 1 for pair in members}
    return [f"{names[pair]}.{field}="
            f"{getattr(p.PAIR_CONTACT[pair], field) * value if i.factor else value:.6g}"
            for pair in pairs]


def restartable(i: Input | None, value) -> bool:
    """Whether the change can be made on the base's restart."""
    if i is None:
        return True
    if i.rig or i.option:
        return False
    return p.time_step_for(contact_overrides(i, value)) == p.TIME_STEP


def _run(cmd: list[str], what: str) -> None:
    print(f"[sensitivity] {what}: {' '.join(cmd)}", flush=True)
    if subprocess.run(cmd, cwd=REPO).returncode != 0:
        raise CaseError(f"{what} failed: {' '.join(cmd)}")


def base(angle: float) -> Path:
    """The angle's steady base bed (made if missing; points run side by side
    by make -j2 wait for the one that makes it)."""
    import fcntl
    out = ROOT / "base" / f"beta{angle:g}"
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out.parent / f".beta{angle:g}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if (out / casedir.SUMMARY).exists():
            return out
        T = p.ROTATION_PERIOD
        _run([sys.executable, "-m", "cases.run", "--angle", f"{angle:g}", "--mode", "adiabatic",
              "--minutes", f"{BASE_REVOLUTIONS * T / 60:.10g}", "--dump-seconds", f"{T:g}",
              "--vtk-seconds", "1e9", "--restart-seconds", f"{BASE_REVOLUTIONS * T:g}",
              "--quiet", "--out", str(out)], f"base {out.name}")
    return out


def continue_base(source: Path, out: Path, overrides: list[str]) -> int:
    """The base continued from its restart with ``overrides`` for the settle
    and measured revolutions; returns the step the measurement starts after."""
    spec = read_case(source)
    print(f"[sensitivity] {out.name}: {SETTLE_REVOLUTIONS + MEASURE_REVOLUTIONS} revolutions "
          f"from the restart of {source.name}", flush=True)
    _, start, _ = casedir.continue_case(
        source, out, SETTLE_REVOLUTIONS + MEASURE_REVOLUTIONS,
        spec.rotation_period_s / DUMPS_PER_REVOLUTION, contact_overrides=overrides or None)
    shutil.copy(source / "dump" / "particles.0.txt", out / "dump")    # FA_0 of RFSA
    return start + SETTLE_REVOLUTIONS * spec.steps_per_revolution


def from_scratch(angle: float, i: Input, value, out: Path) -> int:
    """The point run from t = 0; returns the step its measurement starts after."""
    T = p.ROTATION_PERIOD
    extra = []
    if i.option:
        extra = [i.option, str(value)]
    elif i.rig == "inclination":
        extra = ["--inclination", str(value)]
    elif i.rig:
        extra = ["--rig", f"{i.rig}={value}"]
    else:
        for text in contact_overrides(i, value):
            extra += ["--contact", text]
    revolutions = SCRATCH_WARMUP_REVOLUTIONS + MEASURE_REVOLUTIONS
    _run([sys.executable, "-m", "cases.run", "--angle", f"{angle:g}", "--mode", "adiabatic",
          "--minutes", f"{revolutions * T / 60:.10g}",
          "--dump-seconds", f"{T / DUMPS_PER_REVOLUTION:.10g}", "--vtk-seconds", "1e9",
          "--restart-seconds", "1e9", "--quiet", "--out", str(out), *extra], out.name)
    spec = read_case(out)
    return SCRATCH_WARMUP_REVOLUTIONS * spec.steps_per_revolution


def stays(off: np.ndarray) -> tuple[list[int], list[int]]:
    """Completed stays off and on the floor [dumps] of (dumps, particles)
    booleans: runs of equal values bounded by a change at both ends."""
    off_runs, on_runs = [], []
    for column in off.T:
        change = np.flatnonzero(column[1:] != column[:-1]) + 1
        for a, b in zip(change[:-1], change[1:], strict=True):
            (off_runs if column[a] else on_runs).append(int(b - a))
    return off_runs, on_runs


def stay_summary(runs: list[int], dumps_per_revolution: int) -> dict:
    r = np.asarray(runs, dtype=float) / dumps_per_revolution
    if r.size == 0:
        return {"count": 0, "mean": None, "median": None, "p90": None}
    return {"count": int(r.size), "mean": float(r.mean()), "median": float(np.median(r)),
            "p90": float(np.percentile(r, 90))}


def measure(run: Path, after_step: int) -> dict:
    """Per measured revolution RFSA (straight, camera reading) and the share
    off the floor; the stays off and on the floor over the window."""
    spec = read_case(run)
    P, dt = spec.steps_per_revolution, spec.time_step_s
    straight = rfsa_of_run_openings(run, (0.0,), last_revolutions=MEASURE_REVOLUTIONS)[0.0]
    camera = rfsa_of_run_openings(run, (CAMERA_OPENING,), camera_height=CAMERA_HEIGHT,
                                  last_revolutions=MEASURE_REVOLUTIONS)[CAMERA_OPENING]
    steps = np.rint(straight.t_s / dt).astype(int)
    sel = steps > after_step
    rev = (steps[sel] - after_step - 1) // P
    per_rev = {"rfsa_straight_percent": straight.rfsa_percent[sel],
               "rfsa_camera_percent": camera.rfsa_percent[sel],
               "off_floor_percent": straight.off_floor_percent[sel]}
    revolutions = sorted(set(rev.tolist()))
    if len(revolutions) != MEASURE_REVOLUTIONS:
        raise CaseError(f"{run}: {len(revolutions)} measured revolutions in the dumps, "
                        f"expected {MEASURE_REVOLUTIONS}")
    off = off_floor_of(run, after_step)
    off_runs, on_runs = stays(off)
    return {
        "revolutions": [int(r) + 1 for r in revolutions],
        **{k: [float(np.mean(v[rev == r])) for r in revolutions] for k, v in per_rev.items()},
        "dumps_per_revolution": DUMPS_PER_REVOLUTION,
        "stays_off_floor_revolutions": stay_summary(off_runs, DUMPS_PER_REVOLUTION),
        "stays_on_floor_revolutions": stay_summary(on_runs, DUMPS_PER_REVOLUTION),
        "never_on_floor_percent": float(100.0 * np.mean(off.all(axis=0))),
        "exposure_memory": memory_of(off),
    }


def off_floor_of(run: Path, after_step: int) -> np.ndarray:
    """(dumps, particles) off-floor booleans of the dumps after ``after_step``."""
    frames = [read_dump(f)[0].sorted_by_id() for f in dump_files(run) if file_step(f) > after_step]
    return np.array([off_floor(f["z"], f["radius"]) for f in frames])


def memory_of(off: np.ndarray) -> list[float]:
    """The bed's exposure memory over the measured revolutions: the
    correlation of the particles' floor exposure one, two, three revolutions
    apart (postprocess.persistence.exposure_memory)."""
    try:
        return [float(x) for x in exposure_memory(revolution_exposures(off, DUMPS_PER_REVOLUTION))]
    except ValueError as exc:
        raise CaseError(f"exposure memory: {exc}") from None


def backfill_memory(point_id: str) -> bool:
    """Add the exposure memory to a committed point from its run's dumps
    (points measured before it existed); False if the run is not here."""
    row = ROWS / f"{point_id}.json"
    q = json.loads(row.read_text())
    run = ROOT / point_id
    if "exposure_memory" in q:
        return True
    if not (run / PARAMS).exists():
        return False
    spec = read_case(run)
    last = max(file_step(f) for f in dump_files(run))
    after = last - MEASURE_REVOLUTIONS * spec.steps_per_revolution
    if [int(r) for r in q["revolutions"]] != list(range(1, MEASURE_REVOLUTIONS + 1)):
        raise CaseError(f"{row}: measured revolutions {q['revolutions']}, expected "
                        f"1..{MEASURE_REVOLUTIONS}")
    q["exposure_memory"] = memory_of(off_floor_of(run, after))
    part = row.with_suffix(".json.part")
    part.write_text(json.dumps(q, indent=1) + "\n")
    part.rename(row)
    return True


def point(point_id: str) -> Path:
    """Run one point and commit its numbers: cases/validation/sensitivity/ID.json."""
    angle, i, value = parse_id(point_id)
    row = ROWS / f"{point_id}.json"
    out = ROOT / point_id
    t0 = time.time()
    overrides = contact_overrides(i, value) if i and i.contact else []
    if restartable(i, value):
        source = base(angle)
        after = continue_base(source, out, overrides)
        how = f"continued from {source.relative_to(REPO)} after {BASE_REVOLUTIONS} revolutions"
    else:
        after = from_scratch(angle, i, value, out)
        how = f"from t = 0, measured after {SCRATCH_WARMUP_REVOLUTIONS} revolutions"
    result = {"point": point_id, "angle_deg": angle, "input": i.name if i else CONTROL,
              "what": i.what if i else "Table A1 and the assumed rig, unchanged",
              "value": value, "contact_overrides": overrides, "how": how,
              "settle_revolutions": SETTLE_REVOLUTIONS if restartable(i, value) else
              SCRATCH_WARMUP_REVOLUTIONS, "camera_height_m": CAMERA_HEIGHT,
              "camera_opening_m": CAMERA_OPENING, **measure(out, after),
              "wall_seconds": time.time() - t0,
              "command": f"python -m cases.validation.sensitivity point {point_id}"}
    ROWS.mkdir(exist_ok=True)
    part = row.with_suffix(".json.part")
    part.write_text(json.dumps(result, indent=1) + "\n")
    part.rename(row)
    print(f"[sensitivity] {point_id}: RFSA {np.mean(result['rfsa_straight_percent']):.2f} % "
          f"straight, {np.mean(result['rfsa_camera_percent']):.2f} % camera -> {row}", flush=True)
    return row


def read_points(rows: Path = ROWS) -> list[dict]:
    return [json.loads(f.read_text()) for f in sorted(rows.glob("*.json"))]


TABLE_COLUMNS = ["angle_deg", "input", "value", "rfsa_straight_percent", "rfsa_straight_sd",
                 "rfsa_camera_percent", "rfsa_camera_sd", "camera_minus_control_pp",
                 "off_floor_percent", "stay_off_mean_rev", "stay_off_p90_rev",
                 "stay_on_mean_rev", "never_on_floor_percent", "exposure_memory_1rev",
                 "exposure_memory_3rev"]


def table_rows(points: list[dict]) -> list[list]:
    """Per point: the means over its measured revolutions and their
    revolution-to-revolution standard deviations, the camera reading's change
    against the angle's control, the stays."""
    controls = {q["angle_deg"]: float(np.mean(q["rfsa_camera_percent"]))
                for q in points if q["input"] == CONTROL}
    rows = []
    for q in sorted(points, key=lambda q: (q["angle_deg"], q["input"] != CONTROL, q["input"],
                                           str(q["value"]))):
        cam = float(np.mean(q["rfsa_camera_percent"]))
        control = controls.get(q["angle_deg"])
        rows.append([q["angle_deg"], q["input"], q["value"],
                     float(np.mean(q["rfsa_straight_percent"])),
                     float(np.std(q["rfsa_straight_percent"])), cam,
                     float(np.std(q["rfsa_camera_percent"])),
                     cam - control if control is not None else None,
                     float(np.mean(q["off_floor_percent"])),
                     q["stays_off_floor_revolutions"]["mean"],
                     q["stays_off_floor_revolutions"]["p90"],
                     q["stays_on_floor_revolutions"]["mean"], q["never_on_floor_percent"],
                     *((q["exposure_memory"][0], q["exposure_memory"][2])
                       if "exposure_memory" in q else (None, None))])
    return rows


#: The input calibrated (issue #30: the strongest at plausible values) and
#: the grid its value is fitted on (finer than the points do not resolve).
CALIBRATED_INPUT = "sliding_sphere_sphere"
CALIBRATION_GRID = 0.05


@dataclasses.dataclass(frozen=True)
class Calibration:
    value: float                      # the fitted input
    angles: tuple[float, ...]         # the angles fitted on
    predicted: tuple[float, ...]      # RFSA through the camera reading at ``value`` [%]
    targets: tuple[float, ...]        # Table A2 [%]


def calibrate(points: list[dict], targets: dict[float, float],
              name: str = CALIBRATED_INPUT, grid: float = CALIBRATION_GRID) -> Calibration:
    """The value of input ``name`` on a ``grid`` inside the range measured at
    every angle that minimises the squared deviations of RFSA through the
    camera reading from ``targets`` (angle -> %), piecewise linear between an
    angle's points (its control at Table A1's value among them)."""
    i = {x.name: x for x in INPUTS}[name]
    group, field = i.contact.split(".")
    values = {getattr(p.PAIR_CONTACT[pair], field) for pair in p.CONTACT_GROUPS[group]}
    if i.factor or len(values) != 1:
        raise CaseError(f"{name}: only an input that sets one Table A1 value can be fitted")
    table_a1 = values.pop()
    curves = {}
    for q in points:
        if q["input"] == name or q["input"] == CONTROL:
            x = table_a1 if q["input"] == CONTROL else float(q["value"])
            curves.setdefault(q["angle_deg"], {})[x] = float(np.mean(q["rfsa_camera_percent"]))
    curves = {a: c for a, c in curves.items() if len(c) >= 3 and a in targets}
    if not curves:
        raise CaseError(f"{ROWS}: no angle has the control and two values of {name} committed "
                        f"(python -m cases.validation.sensitivity plan --missing)")
    lo = max(min(c) for c in curves.values())
    hi = min(max(c) for c in curves.values())
    angles = sorted(curves)
    best = None
    for k in range(math.ceil(lo / grid - 1e-9), math.floor(hi / grid + 1e-9) + 1):
        x = k * grid
        pred = [float(np.interp(x, sorted(curves[a]), [curves[a][v] for v in sorted(curves[a])]))
                for a in angles]
        cost = sum((y - targets[a]) ** 2 for y, a in zip(pred, angles, strict=True))
        if best is None or cost < best[0] - 1e-12:
            best = (cost, round(x, 10), pred)
    return Calibration(best[1], tuple(angles), tuple(best[2]), tuple(targets[a] for a in angles))


def table_a2_rfsa() -> dict[float, float]:
    from postprocess.heat_loss import TABLE_A2
    from postprocess.tables import read_table
    t = read_table(TABLE_A2, ["angle_deg", "rfsa_percent"])
    return {float(a): float(v) for a, v in zip(t["angle_deg"], t["rfsa_percent"], strict=True)}


def cmd_calibrate(a) -> int:
    c = calibrate(read_points(), table_a2_rfsa())
    print(f"{CALIBRATED_INPUT} fitted on Table A2 through the camera reading at "
          f"{', '.join(f'{x:g}' for x in c.angles)} deg: {c.value:g} "
          f"(cases/parameters.py has {p.CALIBRATED_SPHERE_SPHERE_SLIDING_FRICTION:g})")
    for angle, y, t in zip(c.angles, c.predicted, c.targets, strict=True):
        print(f"  {angle:g} deg: {y:.2f} % (Table A2 {t:g} %, {y - t:+.2f} pp)")
    return 0


CALIBRATION_COLUMNS = ["angle_deg", "table_a2_percent", "paper_straight_percent",
                       "paper_camera_percent", "calibrated_straight_percent",
                       "calibrated_camera_percent", "paper_camera_minus_a2_pp",
                       "calibrated_camera_minus_a2_pp"]


def calibration_rows(points: list[dict], targets: dict[float, float]) -> list[list]:
    """Per angle of CALIBRATED_ANGLES with both variants committed: Table A2,
    each variant's RFSA straight and through the camera reading, and the
    camera reading's deviation from Table A2."""
    got = {(q["angle_deg"], q["value"]): q for q in points if q["input"] == CALIBRATED.name}
    rows = []
    for angle in map(float, CALIBRATED_ANGLES):
        pair = [got.get((angle, v)) for v in ("paper", "calibrated")]
        if None in pair:
            continue
        (ps, pc), (cs, cc) = [(float(np.mean(q["rfsa_straight_percent"])),
                               float(np.mean(q["rfsa_camera_percent"]))) for q in pair]
        rows.append([angle, targets[angle], ps, pc, cs, cc, pc - targets[angle],
                     cc - targets[angle]])
    return rows


def cmd_calibrated(a) -> int:
    rows = calibration_rows(read_points(), table_a2_rfsa())
    if not rows:
        raise CaseError(f"{ROWS}: no angle has both mechanics variants committed yet")
    out = ROOT / "calibration_table.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(out, CALIBRATION_COLUMNS, rows)
    print("| β | Table A2 [%] | paper: straight / camera [%] | calibrated: straight / camera [%] "
          "| camera − Table A2: paper / calibrated [pp] |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]:g}° | {r[1]:g} | {r[2]:.2f} / {r[3]:.2f} | {r[4]:.2f} / {r[5]:.2f} "
              f"| {r[6]:+.2f} / {r[7]:+.2f} |")
    worst = max(abs(r[7]) for r in rows)
    print(f"largest deviation of the calibrated camera reading: {worst:.2f} pp "
          f"({len(rows)} of {len(CALIBRATED_ANGLES)} angles) -> {out}")
    return 0


def input_points() -> list[dict]:
    """The committed points of the inputs (the mechanics variants' check apart)."""
    return [q for q in read_points() if q["input"] != CALIBRATED.name]


def cmd_table(a) -> int:
    points = input_points()
    if not points:
        raise CaseError(f"{ROWS}: no sensitivity points committed yet")
    rows = table_rows(points)
    out = Path(a.out) if a.out else ROOT / "sensitivity_table.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(out, TABLE_COLUMNS, rows)

    def f(x, d=2):
        return "–" if x is None else (f"{x:.{d}f}" if isinstance(x, float) else str(x))
    print("| β | input | value | RFSA straight [%] | camera reading [%] | camera − control [pp] "
          "| off floor [%] | stay off: mean / p90 [rev] | stay on: mean [rev] | never on [%] "
          "| memory after 1 / 3 rev |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    inputs = {i.name: i for i in INPUTS}

    def shown(name, value):
        if value is None:
            return "–"
        i = inputs.get(name)
        return f"×{value:g}" if i is not None and i.contact and i.factor else f"{value}"
    for r in rows:
        print(f"| {r[0]:g}° | {r[1]} | {shown(r[1], r[2])} | {f(r[3])} ± {f(r[4])} "
              f"| {f(r[5])} ± {f(r[6])} | {f(r[7])} | {f(r[8], 1)} | {f(r[9])} / {f(r[10])} "
              f"| {f(r[11])} | {f(r[12], 1)} | {f(r[13])} / {f(r[14])} |")
    print(f"-> {out}")
    return 0


def cmd_figure(a) -> int:
    """RFSA through the camera reading per point, per angle, beside the control
    and Table A2, and the stays off the floor (heap persistence)."""
    from postprocess.plots import plot_sensitivity
    points = input_points()
    if not points:
        raise CaseError(f"{ROWS}: no sensitivity points committed yet")
    by_angle: dict = {}
    inputs = {i.name: i for i in INPUTS}
    for r in table_rows(points):
        i = inputs.get(r[1])
        label = r[1] if r[2] is None else f"{r[1]} {i.label(r[2]) if i else r[2]}"
        by_angle.setdefault(r[0], []).append((label, r[5], r[6], r[9], r[10]))
    targets = table_a2_rfsa()
    out = Path(a.out) if a.out else ROOT / "sensitivity.png"
    plot_sensitivity(by_angle, out, targets)
    print(out)
    return 0


def cmd_memory(a) -> int:
    missing = [q["point"] for q in read_points() if not backfill_memory(q["point"])]
    for pid in missing:
        print(f"[sensitivity] {pid}: no run in {ROOT} (run the point again for its memory)")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.sensitivity",
                                 description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    pl = sub.add_parser("plan", help="every point id (those committed marked)")
    pl.add_argument("--angles", type=float, nargs="+", default=list(ANGLES))
    pl.add_argument("--missing", action="store_true", help="only points not committed yet")
    pt = sub.add_parser("point", help="run one point and commit its numbers")
    pt.add_argument("id")
    tb = sub.add_parser("table", help="the table of the committed points")
    tb.add_argument("--out", help=f"CSV (default {ROOT / 'sensitivity_table.csv'})")
    fg = sub.add_parser("figure", help="RFSA through the camera reading per point and angle")
    fg.add_argument("--out", help=f"PNG (default {ROOT / 'sensitivity.png'})")
    sub.add_parser("calibrate", help=f"fit {CALIBRATED_INPUT} on Table A2 (camera reading)")
    sub.add_parser("calibrated", help="both mechanics variants at every angle beside Table A2")
    sub.add_parser("memory", help="add the exposure memory to committed points measured "
                                  "before it, from their runs in results/sensitivity")
    a = ap.parse_args(argv)
    try:
        if a.command == "plan":
            for pid in point_ids(tuple(a.angles)):
                if not (a.missing and (ROWS / f"{pid}.json").exists()):
                    print(pid)
            return 0
        if a.command == "point":
            point(a.id)
            return 0
        if a.command == "calibrate":
            return cmd_calibrate(a)
        if a.command == "calibrated":
            return cmd_calibrated(a)
        if a.command == "figure":
            return cmd_figure(a)
        if a.command == "memory":
            return cmd_memory(a)
        return cmd_table(a)
    except HearthError as exc:
        return report("python -m cases.validation.sensitivity", exc)


if __name__ == "__main__":
    raise SystemExit(main())
