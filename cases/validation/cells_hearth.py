"""The hearth with orientation-resolved particles against the radial model on
the same mechanics, and its synthetic camera against the paper (issue #28).

    python -m cases.validation.cells_hearth table --cells RUN [RUN ...] --radial RUN [RUN ...]
        [--partial] [--out CSV]
    python -m cases.validation.cells_hearth resolution --coarse RUN --fine RUN [--out CSV]
    python -m cases.validation.cells_hearth refit --cells RUN --radial RUN

Each --cells run is a replayed loss case run with --cells C and evaluated
by ``python -m postprocess thermogram RUN``; the --radial run at the same
place in the list is ``python -m cases.replay --from RUN --mode loss --radial``
of it: the very contacts, the radial model.  Per angle: the mean surface
temperature with cells (every surface, and the camera-facing hemispheres)
and radial at TIMES_MIN; cells - radial and facing - all, largest and at the
end; the camera (the mean of P1-P8, each pixel coloured by its own cell)
against the radial all-surface mean, which is what the paper compared its
camera with; sigma at 10 and 100 min, both models.  "During heating" is the first half
of the case; the camera frames must cover it.  ``--partial``: a cells run
may be unfinished (``postprocess thermogram`` on it as it is); its sigma
then comes from its dumps, times past its last frame are empty, "at end"
is at its last frame, and the row says to when.

``resolution``: one cell count against another on the very same mechanics
(``python -m cases.replay --from RUN --mode loss --cells C``, or two cases
run from one deck with other --cells, whose particles must then lie at the
same places at the shared dumps checked): the mean
surface temperature (every surface, the camera-facing hemispheres) and
sigma of both at every dump they share, fine - coarse; the fine run may be
unfinished (its dumps so far; said so).

``refit``: the heat-loss parameter that would put a finished cells run's
camera at its last frame on the radial variant's mean, which is what Table
2's alpha*A was fitted to (the paper's simulated end against its camera).  A
one-step estimate from the steady balance of eq. 12 with the floor as the
one hot wall (the floor's and the ambient's temperatures as the case
ran them): the cells run's intake conductance G = alpha*A (T - T_P0) /
(T_floor - T) at its end, then alpha*A' = G (T_floor - T') / (T' - T_P0) for
the target mean T' (the radial end plus the cells run's mean - camera
offset).  ``python -m cases.replay --from RUN --mode loss --alpha-A A'``
then measures how near that lands.
"""
from __future__ import annotations

import argparse
import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from postprocess.case import read_case
from postprocess.errors import HearthError
from postprocess.tables import write_csv
from postprocess.thermogram import PAPER_CAMERA_DEVIATION_K

#: The times of the table [min].
TIMES_MIN = (2.0, 10.0, 30.0, 100.0)
SIGMA_TIMES_MIN = (10.0, 100.0)


class CellsHearthError(HearthError, ValueError):
    """Runs that do not pair up."""


def _camera(run: Path) -> dict[str, np.ndarray]:
    path = run / "thermogram" / "camera_curves.csv"
    if not path.is_file():
        raise CellsHearthError(f"{path}: missing (python -m postprocess thermogram {run})")
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def _series(run: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    path = run / "summary.json"
    if not path.is_file():
        raise CellsHearthError(f"{path}: missing (the run has not finished)")
    s = json.loads(path.read_text())["series"]
    return (np.array([r["t_min"] for r in s]), np.array([r["mean_surface_temperature_K"] for r in s]),
            np.array([r["sigma_K"] for r in s]))


def _largest(t: np.ndarray, d: np.ndarray) -> tuple[float, float]:
    """The signed difference of largest magnitude and its time [min]."""
    k = int(np.argmax(np.abs(d)))
    return float(d[k]), float(t[k])


def _cells_and_radial(cells: Path, radial: Path):
    """The two runs' case records, once they are a cells run and a radial run
    of one angle."""
    spec, rspec = read_case(cells), read_case(radial)
    if not spec.cells or rspec.cells or spec.angle_deg != rspec.angle_deg:
        raise CellsHearthError(f"{cells} (cells {spec.cells}, {spec.angle_deg:g} deg) and {radial} "
                               f"(cells {rspec.cells}, {rspec.angle_deg:g} deg): not a cells run "
                               f"and its radial variant")
    return spec, rspec


def row_of(cells: Path, radial: Path, partial: bool = False) -> list:
    """One angle's row (cells run, its radial variant).  The camera frames
    must cover the heating (the first half of the case).  ``partial``: the
    cells run may be unfinished; then its sigma comes from its dumps, values
    past its last camera frame are NaN and "at end" is at that frame
    (``last_min``)."""
    spec, rspec = _cells_and_radial(cells, radial)
    cam = _camera(cells)
    t = cam["t_min"]
    if t[-1] < 0.5 * spec.minutes - 1e-9:
        raise CellsHearthError(f"{cells / 'thermogram' / 'camera_curves.csv'}: frames to "
                               f"{t[-1]:g} min; the heating needs frames to >= "
                               f"{0.5 * spec.minutes:g} min (half of {spec.minutes:g}): python -m "
                               f"postprocess thermogram {cells} again")
    tr, Tr, sr = _series(radial)
    unfinished = partial and not (cells / "summary.json").is_file()
    if unfinished:
        dumps = dump_series(cells)
        tc, sc = dumps.t_min, dumps.sigma_K
    elif not (cells / "summary.json").is_file():
        raise CellsHearthError(f"{cells / 'summary.json'}: missing (the run has not finished; "
                               f"--partial takes it as far as it got)")
    else:
        tc, _, sc = _series(cells)
    radial_T = np.interp(t, tr, Tr)

    def at(y, when, tt=t):            # an unfinished run: NaN past its last value
        past = unfinished and when > tt[-1] + 1e-9
        return float("nan") if past else float(np.interp(when, tt, y))
    all_T, facing = cam["surface_mean_K"], cam["facing_surface_mean_K"]
    d_cr, t_cr = _largest(t, all_T - radial_T)
    d_fa, t_fa = _largest(t, facing - all_T)
    heating = t <= 0.5 * spec.minutes   # "during heating": the first half of the case
    d_cam, t_cam = _largest(t[heating], (cam["points_mean_K"] - radial_T)[heating])
    paper = PAPER_CAMERA_DEVIATION_K.get(round(spec.angle_deg), (None, None))
    return [spec.angle_deg, spec.cells, cells.name,
            *[at(all_T, m) for m in TIMES_MIN], *[at(facing, m) for m in TIMES_MIN],
            *[float(np.interp(m, tr, Tr)) for m in TIMES_MIN],
            d_cr, t_cr, float(all_T[-1] - radial_T[-1]), d_fa, t_fa, float(facing[-1] - all_T[-1]),
            d_cam, t_cam, float(cam["points_mean_K"][-1] - radial_T[-1]),
            *[at(sc, m, tc) for m in SIGMA_TIMES_MIN],
            *[float(np.interp(m, tr, sr)) for m in SIGMA_TIMES_MIN],
            "" if paper[0] is None else paper[0], "" if paper[1] is None else paper[1],
            float(t[-1])]


HEADER = (["angle_deg", "cells", "run"]
          + [f"cells_all_{m:g}min_K" for m in TIMES_MIN]
          + [f"cells_facing_{m:g}min_K" for m in TIMES_MIN]
          + [f"radial_{m:g}min_K" for m in TIMES_MIN]
          + ["cells_minus_radial_largest_K", "at_min", "cells_minus_radial_end_K",
             "facing_minus_all_largest_K", "at_min", "facing_minus_all_end_K",
             "camera_minus_radial_largest_heating_K", "at_min", "camera_minus_radial_end_K"]
          + [f"sigma_cells_{m:g}min_K" for m in SIGMA_TIMES_MIN]
          + [f"sigma_radial_{m:g}min_K" for m in SIGMA_TIMES_MIN]
          + ["paper_camera_largest_K", "paper_camera_end_K", "last_min"])


@dataclass
class DumpSeries:
    """A run's dumps: time [min], mean surface and camera-facing temperature
    and sigma of the surface temperatures [K]."""
    t_min: np.ndarray
    surface_K: np.ndarray
    facing_K: np.ndarray
    sigma_K: np.ndarray
    finished: bool


def dump_series(run: Path) -> DumpSeries:
    """Every dump of ``run`` (an unfinished one: those written so far)."""
    from postprocess.dumps import read_dump
    from postprocess.runfiles import dump_files, file_step
    from postprocess.temperatures import facing_temperature, surface_temperature
    spec = read_case(run)
    rows = []
    for path in dump_files(run):
        frame = read_dump(path)[-1]
        T = surface_temperature(frame)
        rows.append((file_step(path) * spec.time_step_s / 60.0, T.mean(),
                     facing_temperature(frame).mean(), T.std()))
    if not rows:
        raise CellsHearthError(f"{run}: no dumps")
    a = np.array(rows)
    return DumpSeries(a[:, 0], a[:, 1], a[:, 2], a[:, 3], (run / "summary.json").is_file())


#: What two cases of one deck may differ in (cases.run --cells, --cell-shells):
#: the heat inside the particles, never the mechanics.
CELL_FIELDS = ("case", "cells", "cell_shells", "resumed_from")
#: Positions of two runs of one deck at a shared dump, largest difference [m]:
#: the mechanics run bit for bit alike, so any difference means other contacts.
SAME_POSITION_M = 1e-12


def one_deck(a, b) -> bool:
    """Two cases run by cases.run from one deck apart from CELL_FIELDS (not
    variants replayed from a case)."""
    if (a.replay and a.replay.variant_of) or (b.replay and b.replay.variant_of):
        return False
    da, db = a.to_dict(), b.to_dict()
    for d in (da, db):
        for k in CELL_FIELDS:
            d.pop(k, None)
        for k in [k for k in d.get("replay", {}) if k.endswith("_seconds")]:  # wall times
            d["replay"].pop(k)
    return da == db


def same_positions(coarse: Path, fine: Path, c: "DumpSeries", f: "DumpSeries") -> None:
    """Two cases of one deck: their particles at the first shared dump after
    t = 0 and at the last shared dump lie within SAME_POSITION_M, else they did
    not see the same contacts and are refused."""
    from postprocess.dumps import read_dump
    from postprocess.runfiles import dump_files
    shared = sorted(set(np.round(c.t_min, 9)) & set(np.round(f.t_min, 9)))
    moved = [t for t in shared if t > 0.0]
    if not moved:
        raise CellsHearthError(f"{coarse} and {fine}: no dump after t = 0 at a common time")
    for t in sorted({moved[0], moved[-1]}):
        frames = []
        for run, series in ((coarse, c), (fine, f)):
            k = int(np.flatnonzero(np.isclose(series.t_min, t, rtol=0, atol=1e-9))[0])
            frames.append(read_dump(dump_files(run)[k])[-1].sorted_by_id())
        if not np.array_equal(frames[0]["id"], frames[1]["id"]):
            raise CellsHearthError(f"{frames[0].where} and {frames[1].where}: other particles "
                                   f"({frames[0].natoms} and {frames[1].natoms}); not two runs "
                                   f"of one bed")
        p, q = (np.column_stack([fr[x] for x in "xyz"]) for fr in frames)
        gap = float(np.abs(p - q).max())
        if gap > SAME_POSITION_M:
            raise CellsHearthError(f"{coarse} and {fine}: positions differ by {gap:.3g} m at "
                                   f"{t:g} min (allowed {SAME_POSITION_M:g} m): not the same "
                                   f"mechanics (another build, rank count or machine?); replay "
                                   f"one from the other with python -m cases.replay --cells C")


RESOLUTION_HEADER = ["t_min", "coarse_surface_K", "fine_surface_K", "fine_minus_coarse_K",
                     "coarse_facing_K", "fine_facing_K", "coarse_sigma_K", "fine_sigma_K"]


def resolution_rows(coarse: Path, fine: Path) -> tuple[list[list[float]], DumpSeries]:
    """Per dump both runs have: the RESOLUTION_HEADER columns."""
    a, b = read_case(coarse), read_case(fine)

    def source(run: Path, spec) -> str:            # the case whose recordings it plays
        return str(Path(spec.replay.variant_of or run).resolve()) if spec.replay else ""
    one_case = bool(source(coarse, a)) and source(coarse, a) == source(fine, b)
    if not a.cells or not b.cells or a.cells >= b.cells or a.angle_deg != b.angle_deg or \
            a.minutes != b.minutes or not (one_case or one_deck(a, b)):
        raise CellsHearthError(f"{coarse} (cells {a.cells}, {a.angle_deg:g} deg) and {fine} "
                               f"(cells {b.cells}, {b.angle_deg:g} deg): not two cell counts of "
                               f"one case, coarse then fine (python -m cases.replay --from "
                               f"{coarse} --cells C), nor two cases of one deck apart from "
                               f"--cells and --cell-shells")
    c, f = dump_series(coarse), dump_series(fine)
    if not one_case:
        same_positions(coarse, fine, c, f)
    rows = []
    for k, t in enumerate(f.t_min):
        j = np.flatnonzero(np.isclose(c.t_min, t, rtol=0, atol=1e-9))
        if j.size:
            i = int(j[0])
            rows.append([float(t), c.surface_K[i], f.surface_K[k], f.surface_K[k] - c.surface_K[i],
                         c.facing_K[i], f.facing_K[k], c.sigma_K[i], f.sigma_K[k]])
    if not rows:
        raise CellsHearthError(f"{coarse} and {fine}: no dump at a common time")
    return rows, f


@dataclass(frozen=True)
class Refit:
    """``refit``'s estimate; temperatures [K], conductances [W/K]."""
    alpha_A_W_per_K: float           # the cells run's (Table 2, or as run)
    intake_W_per_K: float            # G of the cells run at its end
    cells_mean_K: float              # the cells run's all-surface mean at its end
    camera_K: float                  # its camera (P1-P8) at its end
    target_mean_K: float             # T': the radial end + (mean - camera)
    heat_loss_parameter_W_per_K: float   # alpha*A'


def refit(cells: Path, radial: Path) -> Refit:
    """The one-step alpha*A refit (module docstring) of a finished cells run
    against its radial variant."""
    spec, rspec = _cells_and_radial(cells, radial)
    for run, sp in ((cells, spec), (radial, rspec)):
        if sp.mode != "loss" or sp.alpha_A_W_per_K <= 0:
            raise CellsHearthError(f"{run}: mode {sp.mode}, alpha*A {sp.alpha_A_W_per_K:g} W/K; "
                                   f"the refit needs loss cases (alpha*A > 0)")
    if abs(spec.minutes - rspec.minutes) > 1e-9:
        raise CellsHearthError(f"{cells} ({spec.minutes:g} min) and {radial} "
                               f"({rspec.minutes:g} min): not the same case length")
    cam = _camera(cells)
    if cam["t_min"][-1] < spec.minutes - 1e-9:
        raise CellsHearthError(f"{cells / 'thermogram' / 'camera_curves.csv'}: frames to "
                               f"{cam['t_min'][-1]:g} of {spec.minutes:g} min; the refit needs "
                               f"the end")
    tr, Tr, _ = _series(radial)
    T, camera = float(cam["surface_mean_K"][-1]), float(cam["points_mean_K"][-1])
    Tw, Ta = spec.conditions.T_floor_K, spec.conditions.T_ambient_K
    target = float(np.interp(cam["t_min"][-1], tr, Tr)) + T - camera   # as the table's "at end"
    for name, v in (("the cells run's end", T), ("the target", target)):
        if not Ta < v < Tw:
            raise CellsHearthError(f"{cells}: {name} {v:.2f} K is outside ({Ta:g}, {Tw:g}) K, "
                                   f"the ambient and the floor: no steady balance to fit")
    G = spec.alpha_A_W_per_K * (T - Ta) / (Tw - T)
    return Refit(spec.alpha_A_W_per_K, G, T, camera, target, G * (Tw - target) / (target - Ta))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cases.validation.cells_hearth",
                                 description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    t = sub.add_parser("table", help="cells against radial, and the camera, per angle")
    t.add_argument("--cells", nargs="+", required=True)
    t.add_argument("--radial", nargs="+", required=True)
    t.add_argument("--partial", action="store_true",
                   help="cells runs may be unfinished once their camera frames cover the heating "
                        "half (thermogram them as they are); 'at end' is then at the last frame")
    t.add_argument("--out")
    r = sub.add_parser("resolution", help="one cell count against another, the same mechanics")
    r.add_argument("--coarse", required=True)
    r.add_argument("--fine", required=True)
    r.add_argument("--out")
    f = sub.add_parser("refit", help="the alpha*A that puts a cells run's camera on the radial "
                                     "mean at the end (one-step estimate)")
    f.add_argument("--cells", required=True)
    f.add_argument("--radial", required=True)
    a = ap.parse_args(argv)
    if a.command == "refit":
        e = refit(Path(a.cells), Path(a.radial))
        print(f"{Path(a.cells).name}: alpha*A {e.alpha_A_W_per_K:.3f} W/K, intake G "
              f"{e.intake_W_per_K:.3f} W/K at the end (mean {e.cells_mean_K:.2f} K, camera "
              f"{e.camera_K:.2f} K); for the mean {e.target_mean_K:.2f} K (the camera on "
              f"{Path(a.radial).name}'s end): alpha*A' {e.heat_loss_parameter_W_per_K:.3f} W/K")
        return 0
    if a.command == "resolution":
        rows, fine = resolution_rows(Path(a.coarse), Path(a.fine))
        if a.out:
            write_csv(Path(a.out), RESOLUTION_HEADER, rows)
        d = np.array([row[3] for row in rows])
        k = int(np.argmax(np.abs(d)))
        print(f"{Path(a.fine).name} - {Path(a.coarse).name}: mean surface temperature "
              f"{d[k]:+.3f} K at most ({rows[k][0]:g} min), {d[-1]:+.3f} K at {rows[-1][0]:g} min"
              + ("" if fine.finished else " (the fine run unfinished: its dumps so far)"))
        for row in rows:
            if any(abs(row[0] - m) < 1e-9 for m in (1, 2, 5, 10, 15, 20, 30, 45, 60, 80, 100)):
                print("  " + ", ".join(f"{h} {v:.3f}" for h, v in zip(RESOLUTION_HEADER, row)))
        return 0
    if len(a.cells) != len(a.radial):
        raise CellsHearthError(f"--cells names {len(a.cells)} run(s), --radial {len(a.radial)}: "
                               f"one radial variant per cells run")
    rows = [row_of(Path(c), Path(r), a.partial) for c, r in zip(a.cells, a.radial)]
    specs = [(read_case(Path(c)), read_case(Path(rr))) for c, rr in zip(a.cells, a.radial)]
    minutes = [spec.minutes for spec, _ in specs]
    alphas = [[spec.alpha_A_W_per_K, rspec.alpha_A_W_per_K] for spec, rspec in specs]
    labels = []                # a cells run at another alpha*A than its radial variant says so
    for (aa, ar), row in zip(alphas, rows):
        labels.append(f"{row[1]}" if abs(aa - ar) < 1e-12 else
                      f"{row[1]} (αA {aa:.3f} W/K, radial {ar:.3f})")
    if a.out:
        write_csv(Path(a.out), HEADER + ["alpha_A_W_per_K", "radial_alpha_A_W_per_K"],
                  [row + al for row, al in zip(rows, alphas)])
    f = lambda v: "–" if np.isnan(v) else f"{v:.2f}"  # noqa: E731  (– past an unfinished run)
    print("| β | cells | cells, all surfaces | cells, camera-facing | radial (same mechanics) | "
          "cells − radial, largest / at end | facing − all, largest / at end | "
          "camera − radial, largest during heating / at end | paper | σ cells / radial, 10 / 100 "
          "min |")
    print("|" + "---|" * 10)
    n = len(TIMES_MIN)
    for r, case_minutes, label in zip(rows, minutes, labels):
        base = 3
        cells_all = " / ".join(f(v) for v in r[base:base + n])
        facing = " / ".join(f(v) for v in r[base + n:base + 2 * n])
        radial = " / ".join(f(v) for v in r[base + 2 * n:base + 3 * n])
        k = base + 3 * n
        print(f"| {r[0]:g}° | {label} | {cells_all} | {facing} | {radial} | "
              f"{r[k]:+.2f} ({r[k + 1]:g} min) / {r[k + 2]:+.2f} | "
              f"{r[k + 3]:+.2f} ({r[k + 4]:g} min) / {r[k + 5]:+.2f} | "
              f"{r[k + 6]:+.2f} ({r[k + 7]:g} min) / {r[k + 8]:+.2f} | "
              f"{r[-3] or '–'} / {r[-2] or '–'} | "
              f"{f(r[k + 9])} / {f(r[k + 11])}, {f(r[k + 10])} / {f(r[k + 12])}"
              + ("" if r[-1] >= case_minutes - 1e-9 else f" (to {r[-1]:g} min)") + " |")
    if a.out:
        print(a.out)
    return 0


if __name__ == "__main__":
    from postprocess.errors import command_line
    raise SystemExit(command_line("python -m cases.validation.cells_hearth", main))
