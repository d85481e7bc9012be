"""A multiple hearth furnace (issue #32): fed floors in series, the solids
falling floor by floor, the gas rising against them.

    python -m cases.furnace FURNACE.toml [--out DIR] [--dry-run] [--jobs N]

Floors are numbered from the top (0 .. N-1), as the solids meet them. Floor
0 charges particles at the feed temperature; floor k >= 1 charges what
floor k-1 discharged in its steady window, each particle with its whole
thermal state (``cases.run --feed-stream``), resampled at steady state: the
window's discharges in their order, repeated as often as floor k's run
needs (each repeat a new particle with the same state: the window stands
for the steady stream, its start-up does not). The blades convey inward and
outward in turn, from ``first_inclination`` on.

The gas (cases/gas_balance.py, its assumptions stated there) sets each
floor's loss reference temperature (``--ambient-temperature``); the floors
are run top-down at the gas temperatures of the last sweep, the balance
swept bottom-up from their losses, until no gas temperature moves by more
than the tolerance. A floor's mean solids temperature in the balance is
the one its loss implies, T_g + loss / alpha*A, with the loss the ledger's
over the steady window (exact for the fix's bed-wide loss term).

Each floor run is ``python -m cases.run`` in DIR/sweep<i>/floor<k>, fully
coupled; the floors of one sweep then run in series (each needs the one
above's discharge). With ``--replay`` in [run] args every floor's mechanics
is recorded once, DIR/mechanics/floor<k> (coupled until steady and through
a window, charged at the feed temperature: the mechanics do not depend on
what the charged particles carry), ``--jobs`` floors at once; every sweep,
the first included, then replays them at its gas temperatures and charges
(cases/fed_replay.py fed_variant, seconds a floor). A finished floor is not
run again, so the furnace resumes floor by floor, and a replayed floor
stopped midway continues from its replay's checkpoint; DIR/furnace.toml keeps the
furnace a directory belongs to, and another is refused. The report,
DIR/furnace.csv: per floor its gas and solids temperatures, the discharge
temperatures, hold-up, residence time and Little's law, duty, loss and
enthalpy, each floor run's ledger closure; the furnace's totals and the sum
of the floors' mean residence times are printed. DIR/furnace_ledger.csv:
the whole furnace's energy ledger over the floor runs and its closure.
Each particle is followed from the top floor's charge to the bottom
floor's discharge (the floors' join logs name the stream row each particle
took, coupled or replayed): DIR/furnace_residence.csv
and its figure, the time through the furnace against the floors' means
summed and the convolution of their distributions.
"""
from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cases import parameters as p
from cases.casedir import REPO, CaseError, feed_charge_bound
from cases.gas_balance import Gas, GasBalanceError, solve
from postprocess.case import read_case
from postprocess.continuous import SteadyState, read_run, steady_state
from postprocess.discharge import DISCHARGE_LOG, JOIN_LOG, DischargeLog, read_discharge_log, read_join_log
from postprocess.errors import HearthError, did_you_mean, report
from postprocess.tables import write_csv

INCLINATIONS = ("inward", "outward")
#: What a [[floor]] table may set, and the cases.run option it becomes.
FLOOR_OPTIONS = {"angle": "--angle", "floor_temperature": "--floor-temperature",
                 "blades_temperature": "--blades-temperature", "rpm": "--rpm",
                 "alpha_A": "--alpha-A", "inclination": "--inclination",
                 "wall_zone_temperatures": "--wall-zone-temperatures"}
FURNACE_KEYS = ("floors", "feed_rate", "feed_temperature", "minutes", "steady_from_minutes",
                "first_inclination", "seed")
GAS_KEYS = ("mass_flow_kg_s", "heat_capacity_J_kgK", "inlet_temperature_K", "tolerance_K",
            "relaxation", "max_iterations")
#: cases.run options the furnace sets itself: refused in [run] args.
FURNACE_SETS = ("--angle", "--mode", "--minutes", "--feed-rate", "--feed-temperature",
                "--feed-stream", "--inclination", "--ambient-temperature", "--out",
                "--resume", "--case", "--seed")
#: [gas] keys that do not change the floors a furnace runs: a directory may
#: go on with other values of them (a balance that did not converge).
RESUMABLE_GAS_KEYS = ("tolerance_K", "max_iterations")
RECORD = "furnace.toml"
REPORT = "furnace.csv"
FIGURE = "furnace_figure.png"       # and its data, furnace_figure.csv
STREAM = "stream.txt"
#: Replayed floors' recorded mechanics: DIR/mechanics/floor<k> (record_mechanics).
MECHANICS = "mechanics"
LEDGER_REPORT = "furnace_ledger.csv"
RESIDENCE_REPORT = "furnace_residence.csv"
RESIDENCE_FIGURE = "furnace_residence_figure.png"   # and its data, the .csv beside


class FurnaceError(CaseError):
    """A furnace file or run that cannot go on (names the file, key or floor)."""


@dataclass
class FurnaceSpec:
    """A furnace of ``floors`` fed floors (top first) and its gas."""
    floors: int
    feed_rate: float                  # particles/s, through every floor
    feed_temperature: float           # K, into the top floor
    minutes: float                    # simulated per floor run
    steady_from_minutes: float        # each floor's steady window: from here to its end
    first_inclination: str
    gas: Gas
    seed: int = 1                     # floor k's bed placement: seed + k (its own realisation)
    tolerance_K: float = 0.5
    relaxation: float = 1.0
    max_iterations: int = 5
    floor_options: list[dict] = field(default_factory=list)   # per floor, [[floor]]
    run_args: list[str] = field(default_factory=list)         # [run] args, every floor

    def inclination(self, k: int) -> str:
        given = self.floor_options[k].get("inclination")
        if given:
            return given
        first = INCLINATIONS.index(self.first_inclination)
        return INCLINATIONS[(first + k) % 2]

    def angle(self, k: int) -> float:
        return float(self.floor_options[k].get("angle", 45.0))


def _need(ok: bool, path: Path, key: str, what: str, value) -> None:
    if not ok:
        raise FurnaceError(f"{path}: {key} must be {what}, got {value!r}")


def read_furnace(path: str | Path) -> FurnaceSpec:
    """The furnace of a TOML file: [furnace], [gas], [[floor]] (at most one
    per floor, top first), [run] args; every value checked with its unit."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise FurnaceError(f"{path}: no such furnace file") from None
    except tomllib.TOMLDecodeError as exc:
        raise FurnaceError(f"{path}: not TOML ({exc})") from None
    for table in data:
        if table not in ("furnace", "gas", "floor", "run"):
            raise FurnaceError(f"{path}: unknown table [{table}]"
                               f"{did_you_mean(table, ('furnace', 'gas', 'floor', 'run'))}")
    f, g = data.get("furnace", {}), data.get("gas", {})
    for table, keys, name in ((f, FURNACE_KEYS, "furnace"), (g, GAS_KEYS, "gas")):
        for key in table:
            if key not in keys:
                raise FurnaceError(f"{path}: unknown key [{name}] {key}{did_you_mean(key, keys)}")
    floors = f.get("floors")
    _need(isinstance(floors, int) and 1 <= floors <= 20, path, "[furnace] floors",
          "an integer in [1, 20]", floors)
    rate = f.get("feed_rate")
    _need(isinstance(rate, (int, float)) and 0 < rate <= 500, path, "[furnace] feed_rate",
          "in (0, 500] particles per second", rate)
    T0 = f.get("feed_temperature", p.PARTICLE_INITIAL_TEMPERATURE)
    _need(isinstance(T0, (int, float)) and 0 < T0 < 2000, path, "[furnace] feed_temperature",
          "in (0, 2000) K", T0)
    minutes = f.get("minutes")
    _need(isinstance(minutes, (int, float)) and minutes > 0, path, "[furnace] minutes",
          "> 0 min (simulated per floor)", minutes)
    steady = f.get("steady_from_minutes", minutes / 2 if isinstance(minutes, (int, float)) else 0)
    _need(isinstance(steady, (int, float)) and 0 <= steady < minutes, path,
          "[furnace] steady_from_minutes", f"in [0, {minutes:g}) min", steady)
    first = f.get("first_inclination", "inward")
    _need(first in INCLINATIONS, path, "[furnace] first_inclination", "inward or outward", first)
    seed = f.get("seed", 1)
    _need(isinstance(seed, int) and not isinstance(seed, bool) and seed >= 1, path,
          "[furnace] seed", "an integer >= 1 (floor k's bed placement: seed + k)", seed)
    try:
        gas = Gas(float(g.get("mass_flow_kg_s", 0)), float(g.get("heat_capacity_J_kgK", 0)),
                  float(g.get("inlet_temperature_K", 0)))
    except (TypeError, ValueError, GasBalanceError) as exc:
        raise FurnaceError(f"{path}: [gas] {exc}") from None
    options = data.get("floor", [])
    _need(isinstance(options, list) and len(options) <= floors, path, "[[floor]]",
          f"at most {floors} tables (one per floor, top first)", len(options))
    options = [dict(o) for o in options] + [{} for _ in range(floors - len(options))]
    for k, o in enumerate(options):
        for key, value in o.items():
            if key not in FLOOR_OPTIONS:
                raise FurnaceError(f"{path}: floor {k}: unknown key {key}"
                                   f"{did_you_mean(key, tuple(FLOOR_OPTIONS))}")
            if key == "inclination":
                _need(value in INCLINATIONS, path, f"floor {k} inclination", "inward or outward",
                      value)
            elif key == "wall_zone_temperatures":
                _need(isinstance(value, list) and len(value) == 4
                      and all(_number(v) and v > 0 for v in value), path,
                      f"floor {k} wall_zone_temperatures", "four temperatures > 0 K, bottom up",
                      value)
            else:
                _need(_number(value) and value >= 0, path, f"floor {k} {key}",
                      "a number >= 0 (K, deg, rpm or W/K)", value)
    run_args = data.get("run", {}).get("args", [])
    _need(isinstance(run_args, list) and all(isinstance(a, str) for a in run_args), path,
          "[run] args", "a list of cases.run options (strings)", run_args)
    taken = [a for a in run_args if a.split("=")[0] in FURNACE_SETS]
    _need(not taken, path, "[run] args", "free of the options the furnace sets itself ("
          + ", ".join(FURNACE_SETS) + ")", taken)
    tolerance = g.get("tolerance_K", 0.5)
    _need(_number(tolerance) and tolerance > 0, path, "[gas] tolerance_K", "> 0 K", tolerance)
    relaxation = g.get("relaxation", 1.0)
    _need(_number(relaxation) and 0 < relaxation <= 1, path, "[gas] relaxation", "in (0, 1]",
          relaxation)
    iterations = g.get("max_iterations", 5)
    _need(isinstance(iterations, int) and not isinstance(iterations, bool) and iterations >= 1,
          path, "[gas] max_iterations", "an integer >= 1", iterations)
    return FurnaceSpec(int(floors), float(rate), float(T0), float(minutes), float(steady), first,
                       gas, seed, float(tolerance), float(relaxation), iterations,
                       floor_options=options, run_args=run_args)


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)


def stream_origins(log: DischargeLog, from_s: float, count: int,
                   log_path: Path) -> tuple[np.ndarray, np.ndarray, int]:
    """The upstream rows a steady stream of ``count`` particles repeats: the
    discharges after ``from_s`` [s] in the order fix heat/shells takes them
    (step, tag), over and over.  Per stream row the index into ``log`` and
    its repeat c (its steps shifted by c x span), and the span [steps]."""
    keep = np.flatnonzero(log.time_s > from_s)
    if keep.size == 0:
        raise FurnaceError(f"{log_path}: no particle discharged after {from_s:g} s, the steady "
                           f"window: run the floors longer or start the window earlier")
    keep = keep[np.lexsort((log.tag[keep], log.step[keep]))]
    span = int(log.step[keep[-1]] - log.step[keep[0]]) + 1
    row = np.arange(count)
    return keep[row % keep.size], row // keep.size, span


def steady_stream(log_path: Path, from_s: float, count: int, out: Path,
                  time_step_s: float) -> Path:
    """The upstream floor's discharges after ``from_s`` [s] in the order fix
    heat/shells takes them (step, tag), repeated until ``count`` rows: each
    repeat shifted by the window's span in its step and joining step (and
    its time by span x ``time_step_s``), so that it is a new particle of the
    stream (``stream_origins``). Writes OUT (the log's format)."""
    log = read_discharge_log(log_path)
    origin, repeat, span = stream_origins(log, from_s, count, log_path)
    rows = []
    for i, c in zip(origin, repeat):
        shift = int(c) * span
        state = " ".join(f"{x:.17g}" for x in log.state_K[i])
        rows.append(f"{int(log.step[i]) + shift} {log.time_s[i] + shift * time_step_s:.17g} "
                    f"{int(log.tag[i])} "
                    f"{int(log.step_seen[i]) + shift} {log.residence_s[i]:.17g} "
                    f"{log.T_surface_K[i]:.17g} {log.T_mean_K[i]:.17g} {log.mass_kg[i]:.17g} "
                    f"{log.radius_m[i]:.17g} {int(log.type[i])} {log.state_K.shape[1]} {state}")
    part = out.with_name(out.name + ".part")
    part.write_text("# the steady stream of " + str(log_path) + "\n" + "\n".join(rows) + "\n")
    part.rename(out)
    return out


@dataclass
class FurnaceResidence:
    """The residence time through the whole furnace [s]: of every particle
    discharged from the bottom floor in its steady window that was charged
    at the top (followed floor by floor through the join logs and the
    streams), against the floors' own steady residence times."""
    through_s: np.ndarray                # per particle, top charge to bottom discharge
    floors_mean_s: float                 # the floors' steady means (charged particles) summed
    floors_se_s: float                   # its standard error
    convolution_s: np.ndarray            # sums of one independent draw per floor
    ancestor: np.ndarray                 # per particle, the top floor's discharge it descends from

    @property
    def mean_s(self) -> float:
        return float(self.through_s.mean())

    @property
    def se_s(self) -> float:
        """As if the particles were independent: the streams repeat their
        upstream window's discharges, so some share a past and this is a
        lower bound."""
        return float(self.through_s.std(ddof=1) / np.sqrt(self.through_s.size))

    @property
    def clustered_se_s(self) -> float:
        """The mean's standard error with the particles that descend from one
        top-floor discharge as one cluster (they share their past: the
        streams repeat their windows): sqrt(sum over clusters of their summed
        deviations squared) / n."""
        d = self.through_s - self.mean_s
        _, cluster = np.unique(self.ancestor, return_inverse=True)
        return float(np.sqrt(np.sum(np.bincount(cluster, weights=d) ** 2)) / d.size)

    @property
    def sigmas(self) -> float:
        """(mean - the floors' means summed) in combined standard errors
        (the clustered one of the mean)."""
        return float((self.mean_s - self.floors_mean_s) /
                     np.hypot(self.clustered_se_s, self.floors_se_s))


#: Draws of the floors' convolution (one residence time per floor, summed).
CONVOLUTION_DRAWS = 200_000
#: Percentiles of the residence distributions the report compares.
RESIDENCE_PERCENTILES = (10, 50, 90)


def furnace_residence(spec: FurnaceSpec, floors: list["FloorResult"], seed: int = 1) \
        -> FurnaceResidence | None:
    """Each particle followed from the top floor's charge to the bottom
    floor's discharge: floor k's join log (hearth-replay --join-log) names
    the stream row each particle took, ``stream_origins`` the upstream
    discharge that row repeats; a particle's time through is the sum of its
    residence on every floor.  Particles of a floor's initial bed (no
    charge: their residence starts at t = 0) are left out, and so is whoever
    descends from one; the floors' own means and distributions are of their
    charged particles alike.  None when
    fewer than 2 particles charged at the top left the bottom floor in its
    steady window."""
    from_s = spec.steady_from_minutes * 60.0
    through = root = None
    logs = [read_discharge_log(f.run / DISCHARGE_LOG) for f in floors]
    for k, (f, log) in enumerate(zip(floors, logs)):
        joins = read_join_log(f.run / JOIN_LOG)
        row_of = {(int(t), int(s)): int(r) for t, s, r in
                  zip(joins.tag, joins.step, joins.stream_row)}
        before = np.full(len(log), np.nan)            # time spent above this floor
        ancestor = np.full(len(log), -1)                # the top floor's row it descends from
        if k > 0:
            stream_path = f.run.parent / f"floor{k}_{STREAM}"
            stream = read_discharge_log(stream_path)
            upstream = logs[k - 1]
            origin, _, _ = stream_origins(upstream, from_s, len(stream), floors[k - 1].run)
            if not np.array_equal(stream.tag, upstream.tag[origin]) or \
                    not np.array_equal(stream.T_mean_K, upstream.T_mean_K[origin]):
                raise FurnaceError(f"{stream_path} is not the steady stream of "
                                   f"{floors[k - 1].run} (another furnace's floors?)")
        for j in range(len(log)):
            if log.step_seen[j] == 0:
                continue                               # the floor's initial bed
            r = row_of.get((int(log.tag[j]), int(log.step_seen[j])))
            if r is None:
                raise FurnaceError(f"{f.run / JOIN_LOG}: particle {int(log.tag[j])} joining "
                                   f"at step {int(log.step_seen[j])} is not in it")
            if k == 0:
                before[j], ancestor[j] = 0.0, j
            elif r > 0:
                before[j], ancestor[j] = through[origin[r - 1]], root[origin[r - 1]]
        through = before + log.residence_s
        root = ancestor
    last, bottom = floors[-1].state, logs[-1]
    window = (bottom.time_s > last.t0_s) & (bottom.time_s <= last.t1_s) & np.isfinite(through)
    if np.count_nonzero(window) < 2:
        return None                                    # too short a furnace to follow anyone
    # each floor's own charged particles (its initial bed left out, as above:
    # their residences start at t = 0, not at a charge)
    rng = np.random.default_rng(seed)
    draws = np.zeros(CONVOLUTION_DRAWS)
    mean, var = 0.0, 0.0
    for f, log in zip(floors, logs):
        own = log.residence_s[(log.time_s > f.state.t0_s) & (log.time_s <= f.state.t1_s) &
                              (log.step_seen > 0)]
        if own.size < 2:
            raise FurnaceError(f"{f.run}: fewer than 2 charged particles left it in its steady "
                               f"window: run the floors longer")
        draws += rng.choice(own, CONVOLUTION_DRAWS)
        mean += float(own.mean())
        var += float(own.var(ddof=1)) / own.size
    return FurnaceResidence(through_s=through[window], floors_mean_s=mean,
                            floors_se_s=float(np.sqrt(var)), convolution_s=draws,
                            ancestor=root[window])


#: A replayed floor charges at the rate of the window it cycles, which may
#: hold a particle more than the deck's insertion now and then (measured: a
#: 90 deg outward floor took 1,203 of 1,202 rows 4 s before its 4 min end):
#: its stream holds this share more than the deck could charge.
STREAM_MARGIN = 0.1


def stream_rows(spec: FurnaceSpec, time_step_s: float) -> int:
    """How many rows a floor's steady stream holds: the most the deck can
    charge over a floor run (cases/casedir.py feed_charge_bound) and
    STREAM_MARGIN more for a replayed floor's cycle."""
    bound = feed_charge_bound(spec.feed_rate, time_step_s, spec.minutes)
    return bound + int(np.ceil(STREAM_MARGIN * bound))


def floor_command(spec: FurnaceSpec, k: int, gas_K: float, out: Path,
                  stream: Path | None) -> list[str]:
    """The cases.run command of floor k at the gas temperature above it;
    each floor its own bed placement (seed + k), so that alike floors are
    independent realisations of their mechanics."""
    o = spec.floor_options[k]
    cmd = [sys.executable, "-m", "cases.run", "--angle", f"{spec.angle(k):g}", "--mode", "loss",
           "--minutes", f"{spec.minutes:g}", "--feed-rate", f"{spec.feed_rate:g}",
           "--inclination", spec.inclination(k), "--ambient-temperature", f"{gas_K:.6f}",
           "--seed", str(spec.seed + k), "--quiet", "--out", str(out)]
    cmd += ["--feed-stream", str(stream)] if stream else \
        ["--feed-temperature", f"{spec.feed_temperature:g}"]
    for key, value in o.items():
        if key in ("angle", "inclination"):
            continue
        values = value if isinstance(value, list) else [value]
        cmd += [FLOOR_OPTIONS[key], *(f"{v:g}" for v in values)]
    return cmd + spec.run_args


@dataclass
class FloorResult:
    run: Path
    alpha_A_W_K: float
    state: SteadyState


def replayed(spec: FurnaceSpec) -> bool:
    """Whether the floors are replayed ([run] args --replay): their mechanics
    are then recorded once (record_mechanics) and every sweep replays them."""
    return "--replay" in spec.run_args


def record_mechanics(spec: FurnaceSpec, out: Path, gas_K: np.ndarray, jobs: int = 1,
                     dry_run: bool = False) -> list[Path]:
    """Replayed floors: every floor's mechanics, DIR/mechanics/floor<k>, each
    coupled until steady and through its window, then replayed, charged at
    the feed temperature: a floor's mechanics do not depend on the states of
    the particles it charges (the fix moves nothing by temperature), so no
    floor waits for the one above and up to ``jobs`` run at once.  A
    finished floor is kept; an unfinished one starts again."""
    runs = [out / MECHANICS / f"floor{k}" for k in range(spec.floors)]
    cmds = [floor_command(spec, k, float(gas_K[k]), runs[k], None) for k in range(spec.floors)]
    if dry_run:
        for cmd in cmds:
            print(" ".join(cmd))
        return runs
    pending = [k for k in range(spec.floors) if not (runs[k] / "summary.json").exists()]
    running: dict[int, tuple[subprocess.Popen, float]] = {}
    try:
        while pending or running:
            while pending and len(running) < jobs:
                k = pending.pop(0)
                if runs[k].exists():
                    shutil.rmtree(runs[k])
                runs[k].parent.mkdir(parents=True, exist_ok=True)
                print(f"[furnace] mechanics of floor {k} of {spec.floors} ({spec.inclination(k)}, "
                      f"{spec.angle(k):g} deg){f', {len(running) + 1} at once' if jobs > 1 else ''}",
                      flush=True)
                # a session of its own: stopping it stops its LIGGGHTS and replay too
                running[k] = (subprocess.Popen(cmds[k], cwd=REPO, start_new_session=True),
                              time.time())
            time.sleep(0.2)
            for k, (proc, t0) in list(running.items()):
                if proc.poll() is None:
                    continue
                del running[k]
                if proc.returncode != 0:
                    raise FurnaceError(f"the mechanics of floor {k} failed: {' '.join(cmds[k])}")
                info = read_case(runs[k]).replay
                if not (info and info.window):
                    raise FurnaceError(f"floor {k}'s run ({runs[k]}) ended before its recorded "
                                       f"window: the floor run's minutes ({spec.minutes:g}) must "
                                       f"hold its coupled revolutions and the window "
                                       f"(--window-revolutions); give more minutes")
                print(f"[furnace] mechanics of floor {k} done in {time.time() - t0:.0f} s",
                      flush=True)
    finally:
        for proc, _ in running.values():          # a failure stops the others, whole
            try:
                os.killpg(proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            proc.wait()
    return runs


def run_floors(spec: FurnaceSpec, out: Path, sweep: int, gas_K: np.ndarray,
               dry_run: bool = False) -> list[FloorResult]:
    """Every floor top-down at the gas temperatures ``gas_K``, each charged
    by the one above; a finished floor is read, not run again.  Replayed
    floors replay their recorded mechanics (record_mechanics) at their gas
    temperature and charge, every sweep the first included."""
    results, upstream = [], None
    for k in range(spec.floors):
        run = out / f"sweep{sweep}" / f"floor{k}"
        stream = None
        if k > 0:
            stream = run.parent / f"floor{k}_{STREAM}"
            if not dry_run and not stream.exists():
                stream.parent.mkdir(parents=True, exist_ok=True)
                dt = read_case(upstream.run).time_step_s
                steady_stream(upstream.run / DISCHARGE_LOG, spec.steady_from_minutes * 60.0,
                              stream_rows(spec, dt), stream, dt)
        cmd = floor_command(spec, k, float(gas_K[k]), run, stream)
        variant = replayed(spec)
        if dry_run:
            print(f"then: floor {k} replayed from {out / MECHANICS / f'floor{k}'} at its gas "
                  f"temperature" + (f" and {stream.name}" if stream else "") if variant
                  else " ".join(cmd))
            continue
        if not (run / "summary.json").exists():
            t0 = time.time()
            print(f"[furnace] sweep {sweep}, floor {k} of {spec.floors} ({spec.inclination(k)}, "
                  f"{spec.angle(k):g} deg, gas {gas_K[k]:.2f} K"
                  f"{', replaying its mechanics' if variant else ''})", flush=True)
            if run.exists() and not variant:
                shutil.rmtree(run)                       # an unfinished floor starts again
            if variant:                                  # from its checkpoint, if it has one
                from cases.fed_replay import fed_variant
                rc = fed_variant(out / MECHANICS / f"floor{k}", run, float(gas_K[k]), stream,
                                 resume=True)
                if rc != 0:
                    raise FurnaceError(f"floor {k} of sweep {sweep}: its replay failed; see "
                                       f"{run / 'replay.log'}")
            else:
                proc = subprocess.run(cmd, cwd=REPO)
                if proc.returncode != 0:
                    raise FurnaceError(f"floor {k} of sweep {sweep} failed: {' '.join(cmd)}")
            print(f"[furnace] floor {k} done in {time.time() - t0:.0f} s", flush=True)
        ledger, log, initial, case = read_run(run)
        if variant and (case.replay is None or not case.replay.variant_of or
                        Path(case.replay.variant_of).parts[-2:] != (MECHANICS, f"floor{k}")):
            raise FurnaceError(f"{run} is not a replay of {MECHANICS}/floor{k} (a furnace "
                               f"directory from before the floors' mechanics were recorded "
                               f"apart, session 22); give another --out")
        if abs(case.conditions.T_ambient_K - gas_K[k]) > 1e-5:
            raise FurnaceError(f"{run} ran at the gas temperature {case.conditions.T_ambient_K:.6f} K"
                               f", the balance gives {gas_K[k]:.6f} K here: the directory holds "
                               f"another furnace's floors; give another --out")
        state = steady_state(ledger, log, initial, spec.steady_from_minutes * 60.0)
        results.append(FloorResult(run, case.alpha_A_W_per_K, state))
        upstream = results[-1]
    return results


def furnace_ledger(floors: list["FloorResult"]) -> dict[str, float]:
    """The whole furnace's energy ledger over its floor runs [J]: the walls'
    heat and the loss summed, the enthalpy charged at the top and gone at
    the bottom, the streams' resampling (what each floor charged less what
    the one above it let go over its run: the steady stream is the upstream
    window's discharges repeated, not the same particles at the same time),
    the change stored, and the pairs' net exchange (0 to round-off).  Its
    closure, stored - (walls - loss + pairs + charged - gone + resampled),
    is the floors' closures summed; relative to the wall heat."""
    from postprocess.ledger import WALL_COLUMNS, read_ledger
    led = [read_ledger(f.run / "ledger.txt") for f in floors]
    last = [{c: float(v[-1]) for c, v in ledger.items()} for ledger in led]
    walls = sum(sum(x[c] for c in WALL_COLUMNS) for x in last)
    loss = sum(x["E_loss_J"] for x in last)
    stored = sum(x["E_stored_J"] for x in last)
    resampled = sum(last[k]["E_charged_J"] - last[k - 1]["E_gone_J"]
                    for k in range(1, len(last)))
    charged, gone = last[0]["E_charged_J"], last[-1]["E_gone_J"]
    pairs = sum(x["E_particles_net_J"] for x in last)        # 0 to round-off
    closure = stored - (walls - loss + pairs + charged - gone + resampled)   # as the floors'
    return {"walls_J": walls, "loss_J": loss, "pairs_net_J": pairs, "charged_top_J": charged,
            "gone_bottom_J": gone, "streams_resampled_J": resampled, "stored_J": stored,
            "closure_J": closure,
            "closure_relative": abs(closure) / abs(walls) if walls else 0.0,
            "floors_closure_J": sum(x["E_closure_J"] for x in last)}


def run_furnace(spec: FurnaceSpec, out: Path, source: Path, dry_run: bool = False,
                jobs: int = 1) -> Path:
    """The furnace to its gas fixed point, then its report (DIR/furnace.csv).
    Sweep 0 runs at the inlet's gas temperature everywhere (it also gives
    each floor's alpha*A, Table 2 by angle or given); the balance then
    sweeps until converged, each sweep a run of every floor.  Replayed
    floors first record their mechanics, ``jobs`` floors at once."""
    if jobs < 1 or (jobs > 1 and not replayed(spec)):
        raise FurnaceError(f"--jobs must be 1, or more with replayed floors ([run] args "
                           f"--replay: their mechanics are recorded side by side; a coupled "
                           f"floor needs the one above's discharge), got {jobs}")
    inlet = np.full(spec.floors, spec.gas.inlet_temperature_K)
    if dry_run:
        if replayed(spec):
            record_mechanics(spec, out, inlet, jobs, True)
        run_floors(spec, out, 0, inlet, True)
        return out
    out.mkdir(parents=True, exist_ok=True)
    record = out / RECORD
    text = source.read_text()
    if record.exists() and _path_keys(tomllib.loads(record.read_text())) != \
            _path_keys(tomllib.loads(text)):
        raise FurnaceError(f"{out} belongs to another furnace ({record}); give another --out "
                           f"(only [gas] {' and '.join(RESUMABLE_GAS_KEYS)} may change)")
    record.write_text(text)
    if replayed(spec):
        record_mechanics(spec, out, inlet, jobs)
    first = [run_floors(spec, out, 0, inlet)]      # solve's first call is at the inlet too
    alpha = [f.alpha_A_W_K for f in first[0]]
    swept: list[list[FloorResult]] = []

    def solids(gas_K: np.ndarray) -> np.ndarray:
        swept.append(first.pop() if first else run_floors(spec, out, len(swept), gas_K))
        floors = swept[-1]
        return np.array([gas_K[k] + f.state.loss_W / f.alpha_A_W_K if f.alpha_A_W_K > 0
                         else gas_K[k] for k, f in enumerate(floors)])

    def progress(it: int, change: float) -> None:
        print(f"[furnace] gas sweep {it}: largest change {change:.3g} K "
              f"(tolerance {spec.tolerance_K:g} K)", flush=True)

    balance = solve(solids, alpha, spec.gas, start_K=inlet, tolerance_K=spec.tolerance_K,
                    relaxation=spec.relaxation, max_iterations=spec.max_iterations,
                    progress=progress)
    report_path = write_report(spec, out, swept[-1], balance)
    print_cost(out, len(swept))
    return report_path


def print_cost(out: Path, sweeps: int) -> float:
    """The furnace's cost: the wall time of every floor run of its sweeps
    (each run's summary.json), per sweep and in all [s]; returns the total."""
    import json

    def wall(directory: Path) -> float:
        return sum(json.loads(r.read_text()).get("wall_seconds", 0.0)
                   for r in sorted(directory.glob("floor*/summary.json")))
    mechanics = wall(out / MECHANICS)
    per_sweep = [wall(out / f"sweep{i}") for i in range(sweeps)]
    total = float(mechanics + sum(per_sweep))
    print(f"[furnace] cost: {total / 60:.1f} min of floor runs ("
          + (f"mechanics {mechanics / 60:.1f} min, " if mechanics else "")
          + ", ".join(f"sweep {i} {w / 60:.1f} min" for i, w in enumerate(per_sweep)) + ")",
          flush=True)
    return total


def _path_keys(data: dict) -> dict:
    """A furnace file's values that decide the floors it runs."""
    data = dict(data)
    data["gas"] = {k: v for k, v in data.get("gas", {}).items() if k not in RESUMABLE_GAS_KEYS}
    return data


def write_report(spec: FurnaceSpec, out: Path, floors: list[FloorResult], balance) -> Path:
    """DIR/furnace.csv (a row per floor) and DIR/furnace_figure.png (temperatures and
    residence against the floor); prints the furnace's totals over the
    floors' steady windows: the walls' duty, the loss to the gas, the
    enthalpy the solids carry out less what they bring in, and the largest
    ledger closure of a floor run (relative to its wall heat)."""
    from postprocess.ledger import energy_balance, read_ledger
    from postprocess.plots import plot_furnace
    header = ["floor", "inclination", "angle_deg", "alpha_A_W_K", "gas_K", "solids_K",
              "discharge_T_mean_K", "discharge_T_mean_sd_K", "hold_up", "throughput_per_s",
              "residence_mean_s", "residence_se_s", "little_s", "littles_law_sigmas",
              "heat_duty_W", "loss_W", "enthalpy_out_minus_in_W", "ledger_closure_relative",
              "run"]
    # what can stop the report (a floor without its join log's rows, a stream
    # of another furnace) before any of it is written
    res = furnace_residence(spec, floors) if all((f.run / JOIN_LOG).exists() for f in floors) \
        else None
    rows = []
    for k, f in enumerate(floors):
        s = f.state
        closure = energy_balance(read_ledger(f.run / "ledger.txt"))["closure_relative"]
        rows.append(dict(zip(header, [
            k, spec.inclination(k), spec.angle(k), f.alpha_A_W_K,
            float(balance.gas_temperature_K[k]), float(balance.solids_temperature_K[k]),
            s.discharge_T_mean_mean_K, s.discharge_T_mean_sd_K, s.hold_up_mean,
            s.throughput_per_s, s.residence_mean_s, s.residence_se_s, s.little_s,
            s.littles_law_sigmas, s.heat_duty_W, s.loss_W, s.enthalpy_out_minus_in_W, closure,
            str(f.run.relative_to(out))])))
    path = write_csv(out / REPORT, header, [list(r.values()) for r in rows])
    plot_furnace(rows, out / FIGURE, f"{out.name}: {spec.floors} floors, "
                 f"{spec.feed_rate:g} particles/s")
    W = sum(f.state.residence_mean_s for f in floors)
    se = float(np.sqrt(sum(f.state.residence_se_s ** 2 for f in floors)))
    total = {c: sum(r[c] for r in rows) for c in ("heat_duty_W", "loss_W",
                                                  "enthalpy_out_minus_in_W")}
    ledger = furnace_ledger(floors)
    write_csv(out / LEDGER_REPORT, ["part", "J"], [[k, v] for k, v in ledger.items()])
    print(f"[furnace] ledger over the floor runs: walls {ledger['walls_J']:.6g} J, loss "
          f"{ledger['loss_J']:.6g} J, charged at the top {ledger['charged_top_J']:.6g} J, gone at "
          f"the bottom {ledger['gone_bottom_J']:.6g} J, the streams' resampling "
          f"{ledger['streams_resampled_J']:.6g} J, stored {ledger['stored_J']:.6g} J: closure "
          f"{ledger['closure_J']:.3g} J ({ledger['closure_relative']:.1e} of the wall heat)",
          flush=True)
    if res is not None:
        header_r = ["quantity", "through_furnace_s", "floors_s"]
        rows_r = [["mean", res.mean_s, res.floors_mean_s], ["se", res.se_s, res.floors_se_s],
                  ["se_clustered", res.clustered_se_s, res.floors_se_s],
                  ["particles", res.through_s.size, float("nan")]]
        rows_r += [[f"p{q}", float(np.percentile(res.through_s, q)),
                    float(np.percentile(res.convolution_s, q))] for q in RESIDENCE_PERCENTILES]
        write_csv(out / RESIDENCE_REPORT, header_r, rows_r)
        from postprocess.plots import plot_furnace_residence
        plot_furnace_residence(res.through_s, res.convolution_s, out / RESIDENCE_FIGURE,
                               f"{out.name}: through {spec.floors} floors")
        print(f"[furnace] through the furnace ({res.through_s.size} particles followed from the "
              f"top): {res.mean_s:.1f} +- {res.clustered_se_s:.1f} s (those of one top-floor "
              f"discharge as one cluster; {res.se_s:.1f} as if independent) against the "
              f"floors' means of their charged particles summed "
              f"{res.floors_mean_s:.1f} +- {res.floors_se_s:.1f} s ({res.sigmas:+.2f} sigma); "
              + ", ".join(f"p{q} {np.percentile(res.through_s, q):.1f} s (convolution "
                          f"{np.percentile(res.convolution_s, q):.1f})"
                          for q in RESIDENCE_PERCENTILES), flush=True)
    else:
        print("[furnace] through the furnace: not followed (a floor run without a join log, of an "
              "older build, or fewer than 2 particles charged at the top left the bottom floor in "
              "its steady window)", flush=True)
    print(f"[furnace] converged after {balance.iterations} gas sweep(s) and "
          f"{balance.iterations + 1} runs of the floors (last change "
          f"{balance.last_change_K:.3g} K); gas out {balance.outlet_temperature_K:.2f} K; "
          f"solids out {floors[-1].state.discharge_T_mean_mean_K:.2f} K; residence "
          f"{W:.1f} +- {se:.1f} s over {spec.floors} floors (the floors' means summed); "
          f"walls {total['heat_duty_W']:.1f} W, loss {total['loss_W']:.1f} W, enthalpy out - in "
          f"{total['enthalpy_out_minus_in_W']:.1f} W; largest floor ledger closure "
          f"{max(abs(r['ledger_closure_relative']) for r in rows):.1e}", flush=True)
    print(path)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.furnace", description=__doc__.splitlines()[0])
    ap.add_argument("furnace", help="the furnace file (TOML: [furnace], [gas], [[floor]], [run])")
    ap.add_argument("--out", help="its directory (default results/furnace/<file stem>)")
    ap.add_argument("--dry-run", action="store_true",
                    help="print the first sweep's floor commands and run nothing")
    ap.add_argument("--jobs", type=int, default=1,
                    help="replayed floors: how many floors' mechanics are recorded at once "
                         "(default 1; each a core)")
    a = ap.parse_args(argv)
    try:
        source = Path(a.furnace)
        spec = read_furnace(source)
        out = Path(a.out) if a.out else REPO / "results" / "furnace" / source.stem
        run_furnace(spec, out.resolve(), source, a.dry_run, a.jobs)
    except (HearthError, OSError) as exc:
        return report("python -m cases.furnace", exc)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
