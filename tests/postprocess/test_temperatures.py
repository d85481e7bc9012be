"""Temperature statistics on synthetic samples with known answers."""
import numpy as np
import pytest

from postprocess.dumps import DumpFormatError, DumpFrame, read_dump
from postprocess.temperatures import (
    count_peaks,
    facing_temperature,
    frequency_distribution,
    has_cells,
    surface_temperature,
    temperature_series,
    volume_mean_temperature,
)


def test_sigma_and_density_of_known_sample():
    rng = np.random.default_rng(7)
    T = 330.0 + 2.0 * rng.standard_normal(20000)
    c, d = frequency_distribution(T, bin_width=0.25)
    assert np.sum(d) * 0.25 == pytest.approx(1.0)           # a probability density
    assert T.std() == pytest.approx(2.0, rel=0.02)
    assert c[np.argmax(d)] == pytest.approx(330.0, abs=0.5)
    assert count_peaks(d) == 1


def test_two_known_peaks_are_found():
    rng = np.random.default_rng(3)
    T = np.concatenate([326.0 + 0.6 * rng.standard_normal(300),
                        331.0 + 0.6 * rng.standard_normal(300)])
    c, d = frequency_distribution(T, bin_width=0.25)
    assert count_peaks(d) == 2
    # sigma of an equal mixture: sqrt(0.6^2 + 2.5^2)
    assert T.std() == pytest.approx(np.hypot(0.6, 2.5), rel=0.05)


def test_volume_mean_weights_shells_by_volume():
    # two shells: core (1/8 of the volume) at 300 K, outer (7/8) at 340 K
    f = DumpFrame(0, np.zeros((3, 2)), {"f_heat_shells[1]": np.array([300.0]),
                                        "f_heat_shells[2]": np.array([340.0])})
    assert volume_mean_temperature(f)[0] == pytest.approx(300 / 8 + 340 * 7 / 8)
    assert surface_temperature(f)[0] == 340.0


def test_dump_without_temperatures_is_named(tmp_path):
    p = tmp_path / "d.txt"
    p.write_text("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n"
                 "0 1\n0 1\n0 1\nITEM: ATOMS id x y z\n1 0 0 0\n")
    frame = read_dump(p)[0]
    with pytest.raises(DumpFormatError, match="no temperatures"):
        surface_temperature(frame)


def test_truncated_dump_is_named(tmp_path):
    p = tmp_path / "d.txt"
    p.write_text("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS ff ff ff\n"
                 "0 1\n0 1\n0 1\nITEM: ATOMS id x y z\n1 0 0 0\n2 0 0 0\n")
    with pytest.raises(DumpFormatError, match=r"d.txt: truncated frame at step 5: 2 of 3"):
        read_dump(p)


def test_missing_dump_is_named(tmp_path):
    with pytest.raises(DumpFormatError, match="no such dump file"):
        read_dump(tmp_path / "none.txt")


def test_camera_facing_temperature_follows_the_orientation():
    """Three particles with 12 surface cells, the body's +z half at 330 K and
    the -z half at 300 K: upright it shows 330 K, upside down 300 K, turned
    90 deg about y the upward hemisphere holds half of each (the cells whose
    centroid points up, counted by hand from the centroids)."""
    import math

    from postprocess.sphere_cells import SphereCells, body_to_space, centroids
    n = 12
    c = centroids(SphereCells.of(n))
    hot = np.where(c[:, 2] > 0, 330.0, 300.0)
    quats = np.array([[1.0, 0, 0, 0], [0.0, 1, 0, 0],
                      [math.cos(math.pi / 4), 0, math.sin(math.pi / 4), 0]])
    cols = {"id": np.arange(1, 4), "f_Temp": np.full(3, 315.0)}
    for k in range(n):
        cols[f"f_heat_cells[{90 + k + 1}]"] = np.full(3, hot[k])
    for k in range(4):
        cols[f"f_heat_orientation[{k + 1}]"] = quats[:, k]
    frame = DumpFrame(100, np.zeros((3, 2)), cols)
    assert has_cells(frame)
    T = facing_temperature(frame)
    up = body_to_space(quats[2], c)[:, 2] > 0               # turned: which cells face up
    assert T[0] == pytest.approx(330.0) and T[1] == pytest.approx(300.0)
    assert T[2] == pytest.approx(hot[up].mean())
    assert 300.0 < T[2] < 330.0
    row = temperature_series([frame], 1e-3)[0]
    assert row.facing_mean_K == pytest.approx(T.mean())
    plain = DumpFrame(100, np.zeros((3, 2)), {"id": np.arange(1, 4), "f_Temp": np.full(3, 315.0)})
    assert not has_cells(plain)
    assert math.isnan(temperature_series([plain], 1e-3)[0].facing_mean_K)
    with pytest.raises(DumpFormatError, match="needs a run with --cells"):
        facing_temperature(plain)


def _write_dump(path, step, columns: dict) -> None:
    names = list(columns)
    n = len(columns[names[0]])
    rows = "\n".join(" ".join(f"{columns[c][i]:.10g}" for c in names) for i in range(n))
    path.write_text(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff ff\n"
                    f"0 1\n0 1\n0 1\nITEM: ATOMS {' '.join(names)}\n{rows}\n")


def test_subcycling_cells_table_against_hand_made_instances(tmp_path, capsys):
    """cases/subcycling_cells.in's comparison on hand-written dumps: two
    particles of 48 cells, upright; the every-10 instance 300 K with one
    312 K cell on particle 1; fix heat the same but 1.2 K more in an upward
    cell of particle 2; every 1000 all 0.5 K warmer. Differences by hand:
    fix heat +0.0125 K mean (1.2 / 48 / 2), -0.0125 K sigma (0.125 to
    0.1125), +0.6/n_up K facing, 0 hottest, 1.2/sqrt(96) K RMS; every 1000
    +0.5 K in all but sigma. A run of another model is refused."""
    import math

    from postprocess.case import read_case, write_case
    from postprocess.sphere_cells import SphereCells, centroids
    from postprocess.temperatures import SUBCYCLING_CELLS_EVERY, subcycling_cells_table
    from tests.postprocess.test_case import REFERENCE_STATE
    run = tmp_path / "run"
    (run / "dump").mkdir(parents=True)
    spec = read_case(REFERENCE_STATE / "beta45_member0").replace(cells=48, every=500)
    write_case(run, spec)
    up = np.flatnonzero(centroids(SphereCells.of(48))[:, 2] > 0)
    ref = np.full((2, 48), 300.0)
    ref[0, 0] = 312.0
    own = ref.copy()
    own[1, up[0]] += 1.2
    for step in (0, 1000):
        cols = {"id": np.array([1.0, 2.0])}
        cols.update({f"f_heat_cells[{432 + k + 1}]": own[:, k] for k in range(48)})
        cols.update({f"f_heat_orientation[{k + 1}]": np.array([1.0, 1.0]) * (k == 0)
                     for k in range(4)})
        _write_dump(run / "dump" / f"particles.{step}.txt", step, cols)
        for e in SUBCYCLING_CELLS_EVERY:
            T = ref + (0.5 if e == 1000 else 0.0)
            cols = {"id": np.array([2.0, 1.0])}                   # another order: matched by id
            cols.update({f"f_heat_e{e}_cells[{432 + k + 1}]": T[::-1, k] for k in range(48)})
            _write_dump(run / "dump" / f"subcycling_e{e}.{step}.txt", step, cols)
    worst = subcycling_cells_table(run)
    assert worst == pytest.approx(1.2 / math.sqrt(96), abs=1e-9)
    lines = [line.split(",") for line in capsys.readouterr().out.splitlines()
             if line.startswith("0.03")]                    # step 1000 at the record's dt
    fix = next(r for r in lines if r[1] == "every 500 (fix heat)")
    assert [float(v) for v in fix[6:]] == pytest.approx(
        [0.0125, -0.0125, 0.6 / up.size, 0.0, 1.2 / math.sqrt(96)], abs=2e-5)
    slow = next(r for r in lines if r[1] == "every 1000")
    assert [float(v) for v in slow[6:]] == pytest.approx([0.5, 0.0, 0.5, 0.5, 0.5], abs=2e-5)
    same = next(r for r in lines if r[1] == "every 100")
    assert [float(v) for v in same[6:]] == pytest.approx([0.0] * 5, abs=2e-5)
    (run / "dump" / "subcycling_e250.1000.txt").unlink()
    with pytest.raises(DumpFormatError, match=r"subcycling_e250\.1000\.txt: missing beside"):
        subcycling_cells_table(run)
    for f in (run / "dump").glob("subcycling_e10.*"):
        f.unlink()
    with pytest.raises(DumpFormatError, match="no subcycling_e10"):
        subcycling_cells_table(run)
    write_case(run, spec.replace(shells=5))
    with pytest.raises(DumpFormatError, match="48 cells in every one of 10 shells.*shells 5"):
        subcycling_cells_table(run)


def test_runs_against_a_reference_at_their_dumps(tmp_path, capsys):
    """postprocess against: run B minus reference A at 1 min, on hand-written
    radial runs of four particles: A at 300, 302, 304, 306 K, B 0.5 K warmer
    and its last particle 1.5 K (mean +0.75 K, sigma by hand); the camera's
    P1-P8 mean where both have camera curves, '–' for the facing mean of a
    radial run; a time without a dump is named."""
    import math

    from postprocess.case import read_case, write_case
    from postprocess.tables import read_table
    from postprocess.temperatures import runs_against
    from tests.postprocess.test_case import REFERENCE_STATE
    spec = read_case(REFERENCE_STATE / "beta45_member0")
    step_1min = round(60 / spec.time_step_s)
    base = np.array([300.0, 302.0, 304.0, 306.0])
    runs = {}
    for name, extra in (("a", np.zeros(4)), ("b", np.array([0.5, 0.5, 0.5, 1.5]))):
        run = tmp_path / name
        (run / "dump").mkdir(parents=True)
        write_case(run, spec)
        for step, T in ((0, np.full(4, 298.15)), (step_1min, base + extra)):
            _write_dump(run / "dump" / f"particles.{step}.txt", step,
                        {"id": np.arange(1.0, 5.0), "f_Temp": T})
        (run / "thermogram").mkdir()
        camera = 301.0 if name == "a" else 301.25
        (run / "thermogram" / "camera_curves.csv").write_text(
            f"t_min,points_mean_K\n0.0,298.15\n1.0,{camera}\n")
        runs[name] = run
    path = runs_against(runs["a"], [runs["b"]], times=[1.0], out=tmp_path / "against.csv")
    sigma_b = float(np.std(base + np.array([0.5, 0.5, 0.5, 1.5])))
    t = read_table(path, ["t_min", "mean_minus_reference_K", "sigma_minus_reference_K",
                          "facing_minus_reference_K", "camera_minus_reference_K"])
    assert t["t_min"][0] == 1.0
    assert t["mean_minus_reference_K"][0] == pytest.approx(0.75)
    assert t["sigma_minus_reference_K"][0] == pytest.approx(sigma_b - math.sqrt(5.0))
    assert math.isnan(t["facing_minus_reference_K"][0])
    assert t["camera_minus_reference_K"][0] == pytest.approx(0.25)
    assert "| b | +0.750 | " in capsys.readouterr().out
    with pytest.raises(DumpFormatError, match=r"no particle dump at 2 min \(dumps from 0 to 1 min\)"):
        runs_against(runs["a"], [runs["b"]], times=[2.0])
