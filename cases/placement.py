"""Initial bed of particles: a seeded, slightly jittered hexagonal lattice,
one layer or several.

conventions.md 2: 606 discs of 20 mm hide 80.8 % of the floor; a hexagonal
lattice of 20 mm pitch offers only about 600-615 sites clear of the blades,
so random sequential placement cannot reach that density.  The lattice is
rotated and shifted by a seeded random amount (the jitter); sites touching the
shaft, the outer wall or a blade are dropped; surplus sites are removed at
random, and a shortfall goes into a second layer, which is reported.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geometry.rig import RigParameters
from postprocess.errors import HearthError

#: Lattice pitch over particle diameter: a hair above 1 so no pair overlaps.
PITCH_FACTOR = 1.0005
#: Gap kept to walls and blades at placement [m].
WALL_GAP = 2e-4
#: Drop height of the first layer's centres above resting [m].
DROP_HEIGHT = 5e-5


class PlacementError(HearthError, ValueError):
    """The requested bed does not fit the rig."""


@dataclass
class Placement:
    positions: np.ndarray     # (n, 3) [m]
    upper_layer: int          # particles that did not fit the first layer
    sites: int                # lattice sites clear of walls and blades
    seed: int


def stadium_distance(xy: np.ndarray, centre: tuple[float, float], axis: tuple[float, float],
                     half_length: float, radius: float) -> np.ndarray:
    """Distance of points from a blade's footprint (negative inside)."""
    rel = xy - np.asarray(centre)
    u = np.asarray(axis)
    s = np.clip(rel @ u, -half_length, half_length)
    return np.linalg.norm(rel - s[:, None] * u[None, :], axis=1) - radius


def lattice(rig: RigParameters, particle_radius: float, rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """All sites of the jittered hexagonal lattice over the floor and its rotation [rad]."""
    pitch = 2 * particle_radius * PITCH_FACTOR
    theta = rng.uniform(0, math.pi / 3)
    shift = rng.uniform(0, 1, size=2)
    n = int(rig.floor_radius / pitch) + 3
    i, j = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1), indexing="ij")
    a = (i + shift[0] + 0.5 * (j + shift[1])) * pitch
    b = (j + shift[1]) * pitch * math.sqrt(3) / 2
    c, s = math.cos(theta), math.sin(theta)
    return np.stack([c * a - s * b, s * a + c * b], axis=-1).reshape(-1, 2), theta


def clear_of_walls(rig: RigParameters, xy: np.ndarray, particle_radius: float) -> np.ndarray:
    """The sites whose sphere touches neither the shaft, the outer wall nor a
    blade, and (a fed floor) lies wholly over the floor, not its opening."""
    rho = np.hypot(xy[:, 0], xy[:, 1])
    r_in, r_out = rig.heated_floor()
    keep = (rho >= r_in + particle_radius + WALL_GAP) & \
           (rho <= r_out - particle_radius - WALL_GAP)
    half = (rig.blade_length - rig.blade_thickness) / 2
    for xc, yc, bx, by in rig.blade_placements():
        keep &= stadium_distance(xy, (xc, yc), (bx, by), half,
                                 rig.blade_end_radius) >= particle_radius + WALL_GAP
    return xy[keep]


def lattice_sites(rig: RigParameters, particle_radius: float, rng: np.random.Generator) -> np.ndarray:
    return clear_of_walls(rig, lattice(rig, particle_radius, rng)[0], particle_radius)


def place_bed(rig: RigParameters, count: int, particle_radius: float, seed: int) -> Placement:
    """Positions of ``count`` spheres resting (almost) on the floor."""
    if count < 1:
        raise PlacementError(f"particle count must be >= 1, got {count}")
    rng = np.random.default_rng(seed)
    xy = lattice_sites(rig, particle_radius, rng)
    sites = len(xy)
    order = rng.permutation(sites)
    first = xy[order[:min(count, sites)]]
    z1 = particle_radius + DROP_HEIGHT
    pos = [np.column_stack([first, np.full(len(first), z1)])]
    extra = count - len(first)
    if extra > 0:
        if extra > len(first):
            raise PlacementError(
                f"--particles: {count} particles do not fit this floor's bed, which takes at "
                f"most {2 * sites} ({sites} lattice sites and as many resting on them); "
                f"give --particles <= {2 * sites}, or --layers N with <= {sites} per layer")
        # on top of random first-layer particles; they settle into the layer's hollows
        top = first[rng.choice(len(first), size=extra, replace=False)]
        pos.append(np.column_stack([top, np.full(extra, 3 * particle_radius + 2 * DROP_HEIGHT)]))
    return Placement(np.vstack(pos), max(extra, 0), sites, seed)


def create_atoms_include(placement: Placement, atom_type: int = 1,
                         atom_types: np.ndarray | None = None,
                         after: list[str] = ()) -> str:
    """LIGGGHTS commands creating the bed, one sphere per line, of
    ``atom_type`` or each of its own (``atom_types``, a mixture), then the
    commands ``after`` (a mixture's sizes)."""
    n = len(placement.positions)
    types = np.full(n, atom_type) if atom_types is None else np.asarray(atom_types)
    if types.shape != (n,):
        raise PlacementError(f"{len(types)} atom types for {n} placed particles")
    lines = [f"# {n} particles, seed {placement.seed}, "
             f"{placement.sites} lattice sites, {placement.upper_layer} in a second layer"]
    lines += [f"create_atoms {t} single {x:.9f} {y:.9f} {z:.9f} units box"
              for t, (x, y, z) in zip(types, placement.positions, strict=True)]
    return "\n".join([*lines, *after]) + "\n"


#: Vertical gap between stacked layers at placement [m]: each layer lies a
#: diameter plus this above the one below (no overlap whatever the offsets)
#: and settles into its hollows during settling.
LAYER_GAP = 5e-4
#: Draws of a layer's lattice jitter tried before giving up.
LAYER_TRIES = 50


def place_layers(rig: RigParameters, per_layer: int, layers: int, particle_radius: float,
                 seed: int) -> Placement:
    """``layers`` layers of ``per_layer`` spheres each: the first as
    :func:`place_bed`, every further one on a lattice of its own jitter, one
    diameter (plus LAYER_GAP) above the one below, to settle onto it."""
    if not 1 <= layers <= 10:
        raise PlacementError(f"layers must be an integer in [1, 10], got {layers}")
    first = place_bed(rig, per_layer, particle_radius, seed)
    if layers == 1:
        return first
    if first.upper_layer:
        raise PlacementError(f"{per_layer} particles do not fit one layer ({first.sites} sites): "
                             f"a multilayer bed needs full layers")
    rng = np.random.default_rng(seed + 7919)      # independent of the first layer's draws
    pos = [first.positions]
    for k in range(1, layers):
        for _ in range(LAYER_TRIES):
            xy = lattice_sites(rig, particle_radius, rng)
            if len(xy) >= per_layer:
                break
        else:
            raise PlacementError(f"layer {k + 1}: no lattice of {LAYER_TRIES} draws holds "
                                 f"{per_layer} particles")
        chosen = xy[rng.permutation(len(xy))[:per_layer]]
        z = particle_radius + DROP_HEIGHT + k * (2 * particle_radius + LAYER_GAP)
        pos.append(np.column_stack([chosen, np.full(per_layer, z)]))
    return Placement(np.vstack(pos), 0, first.sites, seed)
