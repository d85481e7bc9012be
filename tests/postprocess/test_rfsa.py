"""RFSA on arrangements whose free area is known analytically."""
import math

import numpy as np
import pytest

from postprocess.rfsa import free_area, rfsa
from postprocess.rig import Rig

R_FLOOR, R_SHAFT = 0.275, 0.025
ANNULUS = math.pi * (R_FLOOR ** 2 - R_SHAFT ** 2)
STADIUM = 0.050 * 0.010 + math.pi * 0.005 ** 2     # blade footprint (L-B) B + pi (B/2)^2


def rig(blades=(0.0825, 0.150, 0.2175), axis=(0.0, 1.0)):
    return Rig(R_FLOOR, R_SHAFT, tuple(blades), axis, 0.025, 0.005, -2 * math.pi / 7.5)


def test_empty_floor_is_the_annulus():
    fa = free_area(rig(blades=()), 0.0, [], [], [])
    assert fa == pytest.approx(ANNULUS, rel=2e-3)


def test_discs_and_blades_hide_their_area():
    x = np.array([0.05, -0.1, 0.0])
    y = np.array([0.05, 0.0, -0.2])
    r = np.full(3, 0.01)
    fa = free_area(rig(), 0.0, x, y, r)
    assert fa == pytest.approx(ANNULUS - 3 * math.pi * 0.01 ** 2 - 3 * STADIUM, rel=2e-3)


def test_blades_turn_clockwise():
    """After a quarter turn the blades lie along -y: a disc there is hidden by one."""
    r = rig()
    centres, axis = r.blades_at(7.5 / 4)
    assert centres[0] == pytest.approx([0.0, -0.0825], abs=1e-12)
    assert axis[0] == pytest.approx([1.0, 0.0], abs=1e-12)     # tangential rotates too
    # a disc sitting on the middle blade adds no hidden area beyond the overlap
    fa_free = free_area(r, 7.5 / 4, [0.1], [0.1], [0.01])
    fa_on_blade = free_area(r, 7.5 / 4, [0.0], [-0.150], [0.004])
    assert fa_on_blade - fa_free == pytest.approx(math.pi * 0.01 ** 2, rel=0.02)


def hex_pack(xmin, xmax, ymin, ymax, r):
    pts = []
    j = 0
    y = ymin + r
    while y <= ymax - r:
        x = xmin + r + (r if j % 2 else 0)
        while x <= xmax - r:
            pts.append((x, y))
            x += 2 * r
        y += r * math.sqrt(3)
        j += 1
    return np.array(pts)


def test_opening_removes_interstitial_gaps():
    """A packed layer: gaps are free at opening 0, gone at opening 2 mm."""
    r = 0.01
    pts = hex_pack(-0.15, 0.15, 0.05, 0.25, r)
    region = rig(blades=())
    fa0 = free_area(region, 0.0, pts[:, 0], pts[:, 1], np.full(len(pts), r))
    covered_exact = len(pts) * math.pi * r * r
    assert fa0 == pytest.approx(ANNULUS - covered_exact, rel=2e-3)
    fa_open = free_area(region, 0.0, pts[:, 0], pts[:, 1], np.full(len(pts), r),
                        opening_radius=0.002)
    # the hexagonal interstices (inscribed radius 0.155 r = 1.5 mm) vanish;
    # wide free floor outside the pack keeps almost all its area
    # per disc one hexagonal cell 2 sqrt(3) r^2 minus the disc pi r^2
    interstices = len(pts) * (2 * math.sqrt(3) - math.pi) * r * r
    removed = fa0 - fa_open
    assert removed == pytest.approx(interstices, rel=0.15)   # + notches at the pack edge
    assert removed > 0.9 * interstices


def test_rfsa_formula():
    assert rfsa(0.03, 0.02, 0.2) == pytest.approx(5.0)


def test_two_arms_hide_twice_the_blades():
    """arm_count 2: every blade again on the opposite side; at t = 0 the
    second arm's blades lie at (-x, -y) of the first's with the axis turned."""
    two = Rig(R_FLOOR, R_SHAFT, (0.0825, 0.150, 0.2175), (0.0, 1.0), 0.025, 0.005,
              -2 * math.pi / 7.5, arm_count=2)
    centres, axes = two.blades_at(0.0)
    assert centres[:3] == pytest.approx(np.array([[0.0825, 0], [0.150, 0], [0.2175, 0]]), abs=1e-12)
    assert centres[3:] == pytest.approx(-centres[:3], abs=1e-12)
    assert axes[3:] == pytest.approx(-axes[:3], abs=1e-12)
    fa = free_area(two, 0.0, [], [], [])
    assert fa == pytest.approx(ANNULUS - 6 * STADIUM, rel=2e-3)


def test_a_mixture_hides_the_floor_type_by_type():
    """Two 20 mm discs of type 1 and one 12 mm disc of type 5, apart, and a
    12 mm disc of type 5 half on the shaft: each type's share of the annulus
    (blades do not count)."""
    from postprocess.rfsa import floor_hidden_by_type
    x = np.array([0.05, -0.1, 0.0, R_SHAFT])
    y = np.array([0.05, 0.0, -0.2, 0.0])
    r = np.array([0.01, 0.01, 0.006, 0.006])
    types = np.array([1, 1, 5, 5])
    hidden = floor_hidden_by_type(rig(), x, y, r, types, [1, 5], pixel=2.5e-4)
    assert hidden[0] == pytest.approx(100 * 2 * math.pi * 0.01 ** 2 / ANNULUS, rel=1e-2)
    # the disc on the shaft's edge: the part outside the shaft circle (lens area)
    d, a, b = R_SHAFT, R_SHAFT, 0.006
    lens = (a ** 2 * math.acos((d ** 2 + a ** 2 - b ** 2) / (2 * d * a))
            + b ** 2 * math.acos((d ** 2 + b ** 2 - a ** 2) / (2 * d * b))
            - 0.5 * math.sqrt((-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b)))
    outside = math.pi * b ** 2 - lens
    assert hidden[1] == pytest.approx(100 * (math.pi * b ** 2 + outside) / ANNULUS, rel=1e-2)
    assert hidden[1] < 0.95 * 100 * 2 * math.pi * b ** 2 / ANNULUS      # the shaft hides its part
