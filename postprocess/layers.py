"""Heating of a multilayer bed (issue 19): each layer's mean surface
temperature, and the particles seen from above.

A particle's layer is its height band: layer k (0 at the floor) holds the
centres within half a layer pitch of r + k p, p = d sqrt(2/3) the rise of a
close-packed layer over the one below (a settled bed sits near it; heaps
and loose packing blur the bands).  "Visible" is what the synthetic camera
(camera.py) sees of the particles: those with at least one pixel in view.
"Covered" is fix heat/shells' reading for heat_loss_share exposed: a
particle in contact with one whose centre lies more than 30 degrees above
the horizontal from its own (liggghts_plugin/physics/hearth_heat_kernels.h,
covers), recomputed here from the dumped positions.
"""
from __future__ import annotations

import math

import numpy as np

#: Rise of a close-packed layer over the one below, over the diameter.
LAYER_PITCH = math.sqrt(2.0 / 3.0)
#: fix heat/shells' covering rule (hearth_heat_kernels.h kCoverElevationDeg) [deg].
COVER_ELEVATION_DEG = 30.0


def covered(x: np.ndarray, y: np.ndarray, z: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Per particle whether another in contact (centres closer than the sum of
    the radii) lies on it: its centre higher by more than sin(30 deg) times
    that sum, as fix heat/shells heat_loss_share exposed decides."""
    from scipy.spatial import cKDTree
    pos = np.column_stack([x, y, z]).astype(float)
    r = np.asarray(radius, float)
    out = np.zeros(len(r), dtype=bool)
    rise = math.sin(math.radians(COVER_ELEVATION_DEG))
    for i, j in cKDTree(pos).query_pairs(2 * r.max()):
        d = pos[j] - pos[i]
        s = r[i] + r[j]
        if d @ d >= s * s:
            continue
        if d[2] > rise * s:
            out[i] = True
        elif -d[2] > rise * s:
            out[j] = True
    return out


def layer_index(z: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Layer of each particle by the height of its centre [m]: 0 at the floor."""
    z, r = np.asarray(z, float), np.asarray(radius, float)
    return np.maximum(np.floor((z - r) / (2 * r * LAYER_PITCH) + 0.5), 0).astype(int)


def layer_means(T: np.ndarray, layer: np.ndarray, layers: int) -> np.ndarray:
    """Mean of T over each layer 0..layers-1 (NaN where a layer is empty);
    particles above the top band count in the top layer."""
    layer = np.minimum(layer, layers - 1)
    out = np.full(layers, np.nan)
    for k in range(layers):
        sel = layer == k
        if sel.any():
            out[k] = T[sel].mean()
    return out
