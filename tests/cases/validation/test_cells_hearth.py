"""The cells-against-radial table of the hearth (cases/validation/cells_hearth.py
row_of), on run directories written by hand: a cells run's camera curves and
its radial variant's series, with known differences."""
from __future__ import annotations

import json

import numpy as np
import pytest

from cases.validation import cells_hearth
from cases.validation.cells_hearth import CellsHearthError, DumpSeries, row_of
from postprocess.case import read_case, write_case
from postprocess.tables import write_csv
from tests.postprocess.test_case import REFERENCE_STATE

CAMERA = ["t_min", "points_mean_K", "surface_mean_K", "facing_surface_mean_K"]


def _run(path, cells, t, surface=None, camera=None, sigma=None, finished=True):
    """A 100-minute 45 deg loss case with ``cells``: its summary series (when
    finished) and, for a cells run, its camera curves."""
    path.mkdir()
    write_case(path, read_case(REFERENCE_STATE / "beta45_member0").replace(cells=cells,
                                                                            minutes=100.0))
    if finished:
        series = [{"t_min": a, "mean_surface_temperature_K": b, "sigma_K": c}
                  for a, b, c in zip(t, surface, sigma)]
        (path / "summary.json").write_text(json.dumps({"series": series}))
    if camera is not None:
        (path / "thermogram").mkdir()
        rows = [[a, p, s, s - 0.1] for a, p, s in zip(t, camera, surface)]
        write_csv(path / "thermogram" / "camera_curves.csv", CAMERA, rows)
    return path


def test_the_camera_against_radial_during_the_first_half_of_the_case(tmp_path):
    t = np.arange(0.0, 101.0, 1.0)
    radial_T = 298.15 + 30 * (1 - np.exp(-t / 20))
    cells_T = radial_T - 3.0 * np.exp(-((t - 15) / 10) ** 2) - 1.0
    camera = cells_T - 0.5
    camera[80] -= 9.0                     # after the heating half: not "during heating"
    radial = _run(tmp_path / "radial", 0, t, radial_T, sigma=np.full(t.size, 0.5))
    cells = _run(tmp_path / "cells", 48, t, cells_T, camera, sigma=np.full(t.size, 0.4))
    r = row_of(cells, radial)
    k = 3 + 3 * len(cells_hearth.TIMES_MIN)
    assert r[k:k + 3] == pytest.approx([-4.0, 15.0, -1.0])          # cells - radial
    assert r[k + 3:k + 6] == pytest.approx([-0.1, 0.0, -0.1])       # facing - all
    assert r[k + 6:k + 9] == pytest.approx([-4.5, 15.0, -1.5])      # camera - radial
    assert r[-1] == 100.0


def test_an_unfinished_cells_run_once_its_dumps_cover_the_heating(tmp_path, monkeypatch):
    t = np.arange(0.0, 61.0, 1.0)
    radial_T = 298.15 + 30 * (1 - np.exp(-np.arange(0.0, 101.0) / 20))
    radial = _run(tmp_path / "radial", 0, np.arange(0.0, 101.0), radial_T,
                  sigma=np.full(101, 0.5))
    cells_T = radial_T[:61] - 2.0
    camera = cells_T - 1.0
    camera[40] -= 5.0           # within the case's first half, past the frames' first half
    cells = _run(tmp_path / "cells", 48, t, cells_T, camera, finished=False)
    with pytest.raises(CellsHearthError, match="the run has not finished"):
        row_of(cells, radial)                   # without --partial, as before
    monkeypatch.setattr(cells_hearth, "dump_series", lambda run: DumpSeries(
        t, cells_T, cells_T - 0.1, np.full(t.size, 0.3), False))
    r = row_of(cells, radial, partial=True)
    n = len(cells_hearth.TIMES_MIN)
    assert r[3:3 + n][:3] == pytest.approx(list(np.interp([2, 10, 30], np.arange(0.0, 101.0),
                                                          radial_T) - 2.0))
    assert np.isnan(r[3 + n - 1])               # 100 min: past the last dump
    k = 3 + 3 * n
    assert r[k + 6:k + 9] == pytest.approx([-8.0, 40.0, -3.0])
    assert r[k + 9] == pytest.approx(0.3) and np.isnan(r[k + 10])   # sigma at 10 / 100 min
    assert r[-1] == 60.0
    short = _run(tmp_path / "short", 48, t[:40], cells_T[:40], cells_T[:40], finished=False)
    with pytest.raises(CellsHearthError, match=r"frames to 39 min; the heating needs frames to "
                                               r">= 50 min \(half of 100\)"):
        row_of(short, radial, partial=True)


def test_the_table_of_an_unfinished_run(tmp_path, monkeypatch, capsys):
    """main table --partial: the CSV's header and row alike in length, the
    printed row with – past the last frame and the run's reach in its last
    cell."""
    import csv
    t = np.arange(0.0, 61.0, 1.0)
    full = np.arange(0.0, 101.0)
    radial = _run(tmp_path / "radial", 0, full, 310.0 + 0 * full, sigma=np.full(101, 0.5))
    cells = _run(tmp_path / "cells", 48, t, 308.0 + 0 * t, 307.0 + 0 * t, finished=False)
    monkeypatch.setattr(cells_hearth, "dump_series", lambda run: DumpSeries(
        t, 308.0 + 0 * t, 307.9 + 0 * t, np.full(t.size, 0.3), False))
    out = tmp_path / "table.csv"
    assert cells_hearth.main(["table", "--cells", str(cells), "--radial", str(radial),
                              "--partial", "--out", str(out)]) == 0
    with open(out) as fh:
        header, row = list(csv.reader(fh))
    assert len(header) == len(row) == len(cells_hearth.HEADER) + 2 and header[-3] == "last_min"
    assert header[-2:] == ["alpha_A_W_per_K", "radial_alpha_A_W_per_K"]
    assert [float(v) for v in row[-2:]] == [2.66, 2.66]
    line = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("| 45°")][0]
    cols = [c.strip() for c in line.strip("|").split("|")]
    assert len(cols) == 10
    assert cols[2] == "308.00 / 308.00 / 308.00 / –"
    assert cols[7] == "-3.00 (0 min) / -3.00" and cols[8] == "6.0 / 0.05"
    assert cols[9] == "0.30 / 0.50, – / 0.50 (to 60 min)"


def _deck_run(path, cells, seed=None):
    """A case of the recorded 45 deg deck (tests/data/run_beta45's dumps) with
    ``cells``: cases.run's output, not a replayed variant."""
    import shutil

    from tests.postprocess.test_case import DATA
    spec = read_case(DATA).replace(case=path.name, cells=cells)
    path.mkdir()
    write_case(path, spec if seed is None else spec.replace(seed=seed))
    shutil.copytree(DATA / "dump", path / "dump")
    return path


def test_two_cases_of_one_deck_compare_when_their_particles_lie_alike(tmp_path, monkeypatch):
    from postprocess.runfiles import dump_files, file_step

    def series(run):                  # the radial dumps' times; temperatures by cell count
        spec = read_case(run)
        t = np.array([file_step(f) * spec.time_step_s / 60 for f in dump_files(run)])
        T = np.full(t.size, 300.0 - spec.cells / 96)
        return DumpSeries(t, T, T, np.full(t.size, 0.5), True)
    monkeypatch.setattr(cells_hearth, "dump_series", series)
    coarse, fine = _deck_run(tmp_path / "c48", 48), _deck_run(tmp_path / "c192", 192)
    rows, series = cells_hearth.resolution_rows(coarse, fine)
    assert [r[0] for r in rows] == pytest.approx(series.t_min) and len(rows) == 3
    assert [r[3] for r in rows] == pytest.approx([-1.5] * 3)   # fine - coarse

    def edit(run, step, column, change):            # the 5th particle's column in one dump
        path = run / "dump" / f"particles.{step}.txt"
        lines = path.read_text().splitlines()
        at = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS")) + 5
        v = lines[at].split()
        v[column] = change(v[column])
        lines[at] = " ".join(v)
        path.write_text("\n".join(lines) + "\n")
    t1 = read_case(fine).time_step_s * 5000 / 60
    edit(fine, 10000, 2, lambda x: repr(float(x) + 2e-6))    # 2 um off in x at the last dump
    with pytest.raises(CellsHearthError, match=r"positions differ by 2e-06 m at [\d.]+ min"):
        cells_hearth.resolution_rows(coarse, fine)
    # an unfinished fine run (no last dump): its first dump after t = 0 is checked
    (fine / "dump" / "particles.10000.txt").unlink()
    assert len(cells_hearth.resolution_rows(coarse, fine)[0]) == 2
    edit(fine, 5000, 4, lambda x: repr(float(x) - 3e-7))     # 0.3 um off in z
    with pytest.raises(CellsHearthError, match=f"positions differ by 3e-07 m at {t1:g} min"):
        cells_hearth.resolution_rows(coarse, fine)
    edit(fine, 5000, 0, lambda x: "99999")                    # another particle
    with pytest.raises(CellsHearthError, match=r"other particles \(606 and 606\)"):
        cells_hearth.resolution_rows(coarse, fine)
    other = _deck_run(tmp_path / "seed", 192, seed=read_case(coarse).seed + 1)
    with pytest.raises(CellsHearthError, match="nor two cases of one deck"):
        cells_hearth.resolution_rows(coarse, other)


def test_refit_puts_the_camera_on_the_radial_end_by_hand(tmp_path, capsys):
    """The end of a 45 deg cells run (Table 2's 2.66 W/K): mean 323.15 K
    (25 K above the ambient, 20 K below the floor), camera 0.5 K below it;
    the radial end 327.65 K.  By hand: G = 2.66 * 25 / 20 = 3.325 W/K, the
    target mean 327.65 + 0.5 = 328.15 K (30 K above, 15 K below), alpha*A' =
    3.325 * 15 / 30 = 1.6625 W/K."""
    t = np.arange(0.0, 101.0, 1.0)
    ramp = np.minimum(t / 50, 1.0)        # at the end exactly the values above
    radial = _run(tmp_path / "radial", 0, t, 298.15 + 29.5 * ramp, sigma=np.full(t.size, 0.5))
    cells_T = 298.15 + 25.0 * ramp
    cells = _run(tmp_path / "cells", 48, t, cells_T, cells_T - 0.5, sigma=np.full(t.size, 0.4))
    assert read_case(cells).alpha_A_W_per_K == pytest.approx(2.66)
    e = cells_hearth.refit(cells, radial)
    assert e.intake_W_per_K == pytest.approx(3.325, rel=1e-6)
    assert e.target_mean_K == pytest.approx(328.15, abs=1e-6)
    assert e.heat_loss_parameter_W_per_K == pytest.approx(1.6625, rel=1e-6)
    assert cells_hearth.main(["refit", "--cells", str(cells), "--radial", str(radial)]) == 0
    printed = capsys.readouterr().out.split("alpha*A' ")[1].split()[0]
    assert float(printed) == pytest.approx(1.6625, abs=6e-4)
    with pytest.raises(CellsHearthError, match="not a cells run and its radial variant"):
        cells_hearth.refit(radial, cells)
    short = _run(tmp_path / "short", 48, t[:61], cells_T[:61], cells_T[:61] - 0.5,
                 sigma=np.full(61, 0.4))
    with pytest.raises(CellsHearthError, match="frames to 60 of 100 min; the refit needs the end"):
        cells_hearth.refit(short, radial)
    refitted = tmp_path / "refitted"         # the table says a run's other alpha*A
    refitted.mkdir()
    (refitted / "thermogram").mkdir()
    write_case(refitted, read_case(cells).replace(alpha_A_W_per_K=1.75))
    for name in ("summary.json", "thermogram/camera_curves.csv"):
        (refitted / name).write_bytes((cells / name).read_bytes())
    assert cells_hearth.main(["table", "--cells", str(cells), str(refitted),
                              "--radial", str(radial), str(radial)]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("| 45°")]
    assert [ln.split("|")[2].strip() for ln in lines] == ["48", "48 (αA 1.750 W/K, radial 2.660)"]
    hot = _run(tmp_path / "hot", 48, t, 298.15 + 50.0 * ramp, 298.15 + 50.0 * ramp,
               sigma=np.full(t.size, 0.4))
    with pytest.raises(CellsHearthError, match=r"the cells run's end 348\.\d\d K is outside "
                                               r"\(298\.15, 343\.15\) K"):
        cells_hearth.refit(hot, radial)
    warm = _run(tmp_path / "warm", 0, t, 298.15 + 50.0 * ramp, sigma=np.full(t.size, 0.5))
    with pytest.raises(CellsHearthError, match=r"the target 348\.65 K is outside"):
        cells_hearth.refit(cells, warm)          # 348.15 + the camera's 0.5 K
    adiabatic = tmp_path / "adiabatic"
    adiabatic.mkdir()
    write_case(adiabatic, read_case(radial).replace(mode="adiabatic", alpha_A_W_per_K=0.0))
    (adiabatic / "summary.json").write_bytes((radial / "summary.json").read_bytes())
    with pytest.raises(CellsHearthError, match=r"adiabatic: mode adiabatic, alpha\*A 0 W/K; the "
                                               r"refit needs loss cases"):
        cells_hearth.refit(cells, adiabatic)
