"""The branch decorrelation measure (cases/validation/branching.py) on
exposures with known correlations, and its reading of dumps."""
from __future__ import annotations

import numpy as np
import pytest

from cases.validation.branching import decorrelation, exposures
from cases.validation.reference_pipeline import variant_name


def test_decorrelation_of_known_exposures():
    rng = np.random.default_rng(3)
    n = 4000
    base = rng.random((5, n))
    branch = base.copy()
    branch[2:] = rng.random((3, n))            # the same for two revolutions, then unrelated
    rows = decorrelation(base, branch)
    assert [r["revolution"] for r in rows] == [1, 2, 3, 4, 5]
    assert rows[0]["rho_branch"] == pytest.approx(1.0) and rows[1]["rho_branch"] == pytest.approx(1.0)
    assert all(abs(r["rho_branch"]) < 3 / np.sqrt(n) for r in rows[2:])
    assert rows[0]["rho_self_lag"] == 1.0
    assert all(abs(r["rho_self_lag"]) < 3 / np.sqrt(n) for r in rows[1:])   # independent revolutions
    assert rows[0]["unrelated_level"] == pytest.approx(2 / np.sqrt(n))
    # a bed whose exposure halves its memory each revolution: rho_self = 0.5^j (AR(1))
    a = np.empty((6, n))
    a[0] = rng.standard_normal(n)
    for k in range(1, 6):
        a[k] = 0.5 * a[k - 1] + np.sqrt(1 - 0.25) * rng.standard_normal(n)
    rows = decorrelation(a, a)
    for j, r in enumerate(rows):
        assert r["rho_self_lag"] == pytest.approx(0.5 ** j, abs=0.05)
        assert r["rho_branch"] == pytest.approx(1.0)


def test_exposures_read_per_revolution(tmp_path):
    """Dumps of 3 particles over 2 revolutions of 4 steps: particle 1 always
    on the floor, 2 never, 3 on it in the second revolution only."""
    r = 0.01
    (tmp_path / "dump").mkdir()
    heights = {1: [r, r, r, r], 2: [3 * r] * 4, 3: [3 * r] * 4}
    for step in range(1, 9):
        rows = []
        for pid in (3, 1, 2):                               # not sorted by id
            z = heights[pid][(step - 1) % 4] if not (pid == 3 and step > 4) else r
            rows.append(f"{pid} 1 0 0 {z} {r} 300")
        (tmp_path / "dump" / f"particles.{step}.txt").write_text(
            "ITEM: TIMESTEP\n" + f"{step}\n" + "ITEM: NUMBER OF ATOMS\n3\n"
            "ITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n-1 1\n"
            "ITEM: ATOMS id type x y z radius f_Temp\n" + "\n".join(rows) + "\n")
    e = exposures(tmp_path, 0, 4)
    assert e.shape == (2, 3)
    assert np.array_equal(e, [[1.0, 0.0, 0.0], [1.0, 0.0, 1.0]])


def test_pipeline_variant_names():
    assert variant_name(2, 8, 1) == "case_m2_w8_r1"
    assert variant_name(8, 4, 3, 2) == "case_m8_w4_r3_b2"
