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
