"""Multilayer batch beds: placement of 1, 2, 3 layers."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from cases import parameters as p
from cases.placement import PlacementError, clear_of_walls, place_bed, place_layers
from geometry.rig import RigParameters

R = p.PARTICLE_DIAMETER / 2


@pytest.mark.parametrize("layers", [1, 2, 3])
def test_layers_hold_their_particles_without_overlap(layers):
    rig = RigParameters(blade_angle=45.0)
    bed = place_layers(rig, p.PARTICLE_COUNT, layers, R, seed=1)
    assert len(bed.positions) == layers * p.PARTICLE_COUNT       # 606, 1212, 1818
    pairs = cKDTree(bed.positions).query_pairs(2 * R * 0.999)
    assert not pairs
    z = np.unique(np.round(bed.positions[:, 2], 6))
    assert len(z) == layers
    assert np.all(np.diff(z) >= 2 * R)                            # stacked: no overlap across layers
    # every sphere of every layer clear of the shaft, the wall and the blades
    assert len(clear_of_walls(rig, bed.positions[:, :2], R)) == len(bed.positions)
    if layers == 1:
        assert np.array_equal(bed.positions, place_bed(rig, p.PARTICLE_COUNT, R, 1).positions)


def test_layer_counts_are_checked():
    rig = RigParameters(blade_angle=45.0)
    with pytest.raises(PlacementError, match=r"layers must be an integer in \[1, 10\], got 0"):
        place_layers(rig, 606, 0, R, seed=1)
    with pytest.raises(PlacementError, match="do not fit one layer"):
        place_layers(rig, 700, 2, R, seed=1)
