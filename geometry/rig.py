"""Dimensions of the rig: every number once, with its source (SI units)."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from postprocess.errors import HearthError


class GeometryError(HearthError, ValueError):
    """Parameters that describe no buildable rig (names the parameter and range)."""


#: The arm's senses of rotation seen from above.
ROTATIONS = ("clockwise", "counterclockwise")


@dataclass(frozen=True)
class RigParameters:
    """Rig dimensions [m, degrees]; defaults from conventions.md section 1.

    Parameters marked *assumed* are not stated in the paper.
    """
    blade_angle: float = 0.0            # beta [deg], 0 tangential .. 90 radial (stated)
    floor_diameter: float = 0.550       # d_f (stated)
    shaft_diameter: float = 0.050       # d_s (stated)
    blade_length: float = 0.060         # L, end to end (stated)
    blade_thickness: float = 0.010      # B; ends are half-cylinders of radius B/2 (stated)
    blade_spacing: float = 0.0675       # s, centre to centre along the arm (stated)
    wall_spacing: float = 0.0575        # t, shaft surface -> inner centre, outer centre -> wall (stated)
    blade_count: int = 3                # (stated)
    arm_count: int = 1                  # rabble arms, evenly spaced (the paper's rig: one)
    blade_height: float = 0.060         # assumed
    blade_clearance: float = 0.002      # gap blade-floor, assumed (< particle radius)
    wall_height: float = 0.150          # outer wall (steel blanket), assumed
    zone_heights: tuple[float, ...] = (0.020, 0.040, 0.060)  # wall zone limits, assumed (conventions 4)
    shaft_height: float = 0.150         # assumed equal to the wall height
    inclination: str = "inward"         # trailing blade end is the inner end (assumed)
    rotation: str = "clockwise"         # the arm's sense seen from above (the paper's rig: clockwise)
    # continuous operation: an annular opening of this width in the
    # floor, at the shaft for an inward-conveying floor, at the rim for an
    # outward one, where particles fall through (0: the batch floor, no opening)
    discharge_gap: float = 0.0
    feed_size: float = 0.030           # charge box: radial and tangential extent, assumed
    outlet_depth: float = 0.050         # particles are removed this far below the floor, assumed
    chordal_tolerance: float = 1e-4     # max facet-to-surface distance on curved parts (1 % of r_p)

    # --------------------------------------------------------------- derived
    @property
    def floor_radius(self) -> float:
        return self.floor_diameter / 2

    @property
    def shaft_radius(self) -> float:
        return self.shaft_diameter / 2

    @property
    def blade_end_radius(self) -> float:
        return self.blade_thickness / 2

    @property
    def fed(self) -> bool:
        """A floor with an opening: charged and discharged."""
        return self.discharge_gap > 0

    def heated_floor(self) -> tuple[float, float]:
        """(inner, outer) radius of the floor annulus [m]: the opening is at
        the shaft when the blades convey inward, at the rim when outward."""
        gap_in = self.discharge_gap if self.inclination == "inward" else 0.0
        gap_out = self.discharge_gap if self.inclination == "outward" else 0.0
        return self.shaft_radius + gap_in, self.floor_radius - gap_out

    def feed_box(self) -> tuple[float, float, float, float, float, float]:
        """(x0, x1, y0, y1, z0, z1) of the charge region [m]: above the
        blades on the side opposite the opening (the rim for inward
        conveying, the shaft for outward), on -x, where the arm is half a
        turn away at t = 0."""
        h = self.feed_size
        if self.inclination == "inward":
            r1 = self.floor_radius - h / 3
            r0 = r1 - h
        else:
            r0 = self.shaft_radius + h / 3
            r1 = r0 + h
        z0 = self.blade_clearance + self.blade_height + h / 3
        return (-r1, -r0, -h / 2, h / 2, z0, min(z0 + 2 * h, self.wall_height - h / 3))

    def blade_centres(self) -> list[float]:
        """Radii of the blade centres on the arm [m] (82.5, 150, 217.5 mm by default)."""
        r0 = self.shaft_radius + self.wall_spacing
        return [r0 + k * self.blade_spacing for k in range(self.blade_count)]

    def blade_placements(self) -> list[tuple[float, float, float, float]]:
        """Every blade of every arm at t = 0: (x, y) of its centre and its long
        axis (towards the trailing end); arm k lies at 360 k / arm_count deg
        from +x, each a copy of the first turned about the axis."""
        ux, uy = self.blade_axis()
        out = []
        for k in range(self.arm_count):
            a = 2 * math.pi * k / self.arm_count
            c, s = math.cos(a), math.sin(a)
            for r in self.blade_centres():
                out.append((r * c, r * s, c * ux - s * uy, s * ux + c * uy))
        return out

    def blade_axis(self) -> tuple[float, float]:
        """Unit vector of a blade's long axis, pointing to its trailing end.

        The arm lies along +x; turning clockwise seen from above, at t = 0 a
        blade moves toward -y and its trailing end is on the +y side.  A
        counterclockwise arm is its mirror image in the x axis: the trailing
        end on the -y side, the same inclination sense.
        """
        beta = math.radians(self.blade_angle)
        sx = -math.sin(beta) if self.inclination == "inward" else math.sin(beta)
        return (sx, math.cos(beta) if self.rotation == "clockwise" else -math.cos(beta))


    def radial_half_extent(self) -> float:
        """Half of a blade's extent along the arm: (L - B)/2 sin(beta) + B/2."""
        beta = math.radians(self.blade_angle)
        return (self.blade_length - self.blade_thickness) / 2 * math.sin(beta) + self.blade_end_radius

    def passage_between_blades(self) -> float:
        """b(beta) = s - B - (L - B) sin(beta) (conventions 1)."""
        return self.blade_spacing - 2 * self.radial_half_extent()

    def passage_inner(self) -> float:
        """t_i: shaft surface to the inner blade's nearest point, along the arm."""
        return self.blade_centres()[0] - self.radial_half_extent() - self.shaft_radius

    def passage_outer(self) -> float:
        """t_o: outer blade's farthest point to the outer wall, along the arm."""
        return self.floor_radius - (self.blade_centres()[-1] + self.radial_half_extent())

    def wall_zones(self) -> list[tuple[float, float]]:
        """(z_bottom, z_top) of each outer-wall zone, bottom up."""
        limits = [0.0, *self.zone_heights, self.wall_height]
        return list(zip(limits[:-1], limits[1:]))

    # ------------------------------------------------------------ checking
    def validate(self) -> "RigParameters":
        """Raise :class:`GeometryError` naming the first bad parameter."""
        def need(ok: bool, name: str, rule: str, unit: str = "m") -> None:
            if not ok:
                raise GeometryError(
                    f"parameter '{name}' must be {rule}; got {getattr(self, name)!r} {unit}".rstrip())
        need(0.0 <= self.blade_angle <= 90.0, "blade_angle", "in [0, 90]", "deg")
        for name in ("floor_diameter", "shaft_diameter", "blade_length", "blade_thickness",
                     "blade_spacing", "wall_spacing", "blade_height", "wall_height",
                     "shaft_height", "chordal_tolerance"):
            need(getattr(self, name) > 0, name, "> 0")
        need(self.blade_clearance >= 0, "blade_clearance", ">= 0")
        need(self.discharge_gap >= 0, "discharge_gap", ">= 0 (0: no opening)")
        need(self.feed_size > 0 and self.outlet_depth > 0, "feed_size", "> 0 (and outlet_depth)")
        if self.fed:
            room = self.wall_spacing if self.inclination == "inward" else self.passage_outer()
            need(self.discharge_gap < room, "discharge_gap",
                 f"< the room between the {'shaft' if self.inclination == 'inward' else 'wall'} "
                 f"and the nearest blade centre ({room:.6g} m)")
        need(isinstance(self.blade_count, int) and self.blade_count >= 1, "blade_count",
             "an integer >= 1", "")
        need(isinstance(self.arm_count, int) and 1 <= self.arm_count <= 12, "arm_count",
             "an integer in [1, 12]", "")
        need(self.inclination in ("inward", "outward"), "inclination", "'inward' or 'outward'", "")
        need(self.rotation in ROTATIONS, "rotation", " or ".join(f"'{r}'" for r in ROTATIONS), "")
        need(self.blade_length >= self.blade_thickness, "blade_length",
             f">= blade_thickness ({self.blade_thickness} m)")
        need(self.shaft_diameter < self.floor_diameter, "shaft_diameter",
             f"< floor_diameter ({self.floor_diameter} m)")
        z = (0.0, *self.zone_heights, self.wall_height)
        need(all(a < b for a, b in zip(z[:-1], z[1:])), "zone_heights",
             f"increasing and inside (0, wall_height = {self.wall_height} m)")
        need(self.chordal_tolerance < 0.1 * self.blade_end_radius, "chordal_tolerance",
             f"< 0.1 * blade end radius ({0.1 * self.blade_end_radius} m)")
        if self.passage_inner() <= 0:
            raise GeometryError(
                f"the inner blade cuts the shaft: passage t_i = {self.passage_inner():.6g} m "
                f"(blade_angle {self.blade_angle} deg, blade_length {self.blade_length} m, "
                f"wall_spacing {self.wall_spacing} m)")
        if self.passage_outer() <= 0:
            raise GeometryError(
                f"the outer blade cuts the outer wall: passage t_o = {self.passage_outer():.6g} m "
                f"(blade_angle {self.blade_angle} deg, blade_count {self.blade_count}, "
                f"blade_spacing {self.blade_spacing} m, floor_diameter {self.floor_diameter} m)")
        if self.blade_count > 1 and self.passage_between_blades() <= 0:
            raise GeometryError(
                f"neighbouring blades overlap: passage b = {self.passage_between_blades():.6g} m "
                f"(blade_angle {self.blade_angle} deg, blade_spacing {self.blade_spacing} m)")
        if self.arm_count > 1:
            # blades of neighbouring arms: centres farther apart than a blade
            # length cannot touch (a sufficient check)
            inner = 2 * self.blade_centres()[0] * math.sin(math.pi / self.arm_count)
            if inner <= self.blade_length:
                raise GeometryError(
                    f"parameter 'arm_count' {self.arm_count}: the inner blades of neighbouring "
                    f"arms lie {inner:.6g} m apart, not more than blade_length "
                    f"{self.blade_length} m; use fewer arms or a larger wall_spacing")
        if self.blade_clearance + self.blade_height > self.wall_height:
            raise GeometryError(
                f"parameter 'blade_height' must be <= wall_height - blade_clearance "
                f"({self.wall_height - self.blade_clearance} m); got {self.blade_height} m")
        return self

    def to_dict(self) -> dict:
        d = asdict(self)
        d["zone_heights"] = list(self.zone_heights)
        return d

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in fields(cls)]
