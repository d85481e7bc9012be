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
