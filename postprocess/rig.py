"""The rig as the top view and the camera need it: floor, shaft, blades and
the arm's rotation, from a run's geometry/geometry.json [m, rad/s]."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np


def rotation_sign(parameters: Mapping) -> int:
    """The sign of the arm's angular velocity about +z from the rig's
    parameters: -1 clockwise seen from above (also records from before the
    option), +1 counterclockwise."""
    return 1 if parameters.get("rotation", "clockwise") == "counterclockwise" else -1


@dataclass(frozen=True)
class Rig:
    """What the top view needs of the geometry [m, rad/s]."""
    floor_radius: float
    shaft_radius: float
    blade_centres: tuple[float, ...]
    blade_axis: tuple[float, float]       # at t = 0
    blade_half_length: float               # (L - B)/2
    blade_end_radius: float                # B/2
    angular_velocity: float                # about +z; negative: clockwise from above
    blade_bottom: float = 0.0              # blade clearance above the floor
    blade_top: float = 0.0                 # clearance + blade height
    shaft_top: float = 0.0                 # shaft height (0: footprints only)
    arm_count: int = 1                     # arms, evenly spaced (blade_centres on each)

    @classmethod
    def from_geometry(cls, meta: Mapping, rotation_period: float) -> "Rig":
        """From a run's geometry metadata (postprocess.case.read_geometry) and
        the arm's period [s]."""
        g, d = meta["parameters"], meta["derived"]
        return cls(g["floor_diameter"] / 2, g["shaft_diameter"] / 2,
                   tuple(d["blade_centres"]), tuple(d["blade_axis_to_trailing_end"]),
                   (g["blade_length"] - g["blade_thickness"]) / 2, g["blade_thickness"] / 2,
                   rotation_sign(g) * 2 * math.pi / rotation_period, g["blade_clearance"],
                   g["blade_clearance"] + g["blade_height"], g["shaft_height"],
                   int(g.get("arm_count", 1)))

    def blades_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Blade centres (k, 2) and long-axis unit vectors (k, 2) at time t [s]."""
        centres, axes = [], []
        ux, uy = self.blade_axis
        for k in range(self.arm_count):
            a = self.angular_velocity * t + 2 * math.pi * k / self.arm_count
            c, s = math.cos(a), math.sin(a)
            centres += [[r * c, r * s] for r in self.blade_centres]
            axes += [[c * ux - s * uy, s * ux + c * uy]] * len(self.blade_centres)
        return np.array(centres), np.array(axes)

    @property
    def floor_area(self) -> float:
        return math.pi * (self.floor_radius ** 2 - self.shaft_radius ** 2)
