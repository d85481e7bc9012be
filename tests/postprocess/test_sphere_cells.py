"""The Python reading of the plugin's cell partition (postprocess/sphere_cells.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from postprocess.sphere_cells import (
    CellsError,
    SphereCells,
    body_to_space,
    centroids,
    space_to_body,
    upward_mean,
)


@pytest.mark.parametrize("n", [1, 2, 4, 12, 48, 192])
def test_equal_areas_and_lookup(n):
    cells = SphereCells.of(n)
    assert sum(cells.zone_cells) == n
    area = 4 * math.pi / n
    for z, m in enumerate(cells.zone_cells):
        zone_area = 2 * math.pi * (math.cos(cells.limits[z]) - math.cos(cells.limits[z + 1]))
        assert zone_area == pytest.approx(m * area, rel=1e-9)
    c = centroids(cells)
    assert np.array_equal(cells.cell_of(*c.T), np.arange(n))
    rng = np.random.default_rng(3)
    v = rng.normal(size=(20000 * n, 3))
    counts = np.bincount(cells.cell_of(*v.T), minlength=n)
    assert np.all(np.abs(counts - 20000) < 6 * math.sqrt(20000))


def test_quaternions_and_the_upward_hemisphere():
    q = np.array([math.cos(math.pi / 4), 0, math.sin(math.pi / 4), 0])   # 90 deg about y
    assert body_to_space(q, np.array([0, 0, 1.0])) == pytest.approx([1, 0, 0], abs=1e-15)
    assert space_to_body(q, np.array([1.0, 0, 0])) == pytest.approx([0, 0, 1], abs=1e-15)
    cells = SphereCells.of(48)
    T = np.where(centroids(cells)[:, 2] > 0, 330.0, 300.0)[None, :]       # hot +z half
    assert upward_mean(cells, np.array([[1.0, 0, 0, 0]]), T)[0] == pytest.approx(330.0)
    flipped = np.array([[0.0, 1, 0, 0]])                                 # 180 deg about x
    assert upward_mean(cells, flipped, T)[0] == pytest.approx(300.0)
    with pytest.raises(CellsError, match="got 3"):
        SphereCells.of(3)
