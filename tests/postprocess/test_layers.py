"""Layers of a multilayer bed (postprocess/layers.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from postprocess.layers import layer_index, layer_means

R = 0.01


def test_close_packed_layers_are_found():
    pitch = 2 * R * math.sqrt(2 / 3)
    z = np.array([R, R + 0.001, R + pitch, R + pitch - 0.004, R + 2 * pitch, R + 2 * pitch + 0.005])
    assert list(layer_index(z, np.full(6, R))) == [0, 0, 1, 1, 2, 2]
    # a sphere slightly sunk into the floor is still in layer 0
    assert layer_index(np.array([R - 1e-4]), np.array([R]))[0] == 0


def test_layer_means():
    T = np.array([340.0, 338.0, 310.0, 300.0])
    m = layer_means(T, np.array([0, 0, 1, 3]), 3)
    assert m == pytest.approx([339.0, 310.0, 300.0])   # the particle above the top band: the top
    assert np.isnan(layer_means(T, np.array([0, 0, 0, 0]), 2)[1])    # an empty layer


def test_covered_by_the_plugins_rule():
    """A particle is covered by one in contact rising more than 30 deg from it:
    placed by hand at 31 and 29 deg, straight above, level and out of reach."""
    from postprocess.layers import covered
    d = 2 * R * (1 - 1e-4)                     # centre distance of touching spheres
    def at(angle_deg, base):
        a = math.radians(angle_deg)
        return (base[0] + d * math.cos(a), base[1], base[2] + d * math.sin(a))
    A, B, C, D = (0.0, 0.0, R), (0.2, 0.0, R), (0.4, 0.0, R), (0.6, 0.0, R)
    pts = [A, at(31, A), B, at(29, B), C, at(90, C), D, (0.6, 0.0, R + 2.01 * R)]
    x, y, z = (np.array(v) for v in zip(*pts))
    got = covered(x, y, z, np.full(len(pts), R))
    assert list(got) == [True, False, False, False, True, False, False, False]
