"""The paper's evaluation on synthetic thermograms: measuring points in the
arm's frame, read on particles only."""
from __future__ import annotations

import math

import numpy as np
import pytest

from postprocess.camera import Camera
from postprocess.radiometry import Radiometer
from postprocess.thermogram import MeasuringPoints, arm_offset_deg, evaluate, heating_deviation
from tests.postprocess.test_camera import RIG, SCENE

POINTS = MeasuringPoints()


def test_points_follow_the_arm():
    at0 = POINTS.positions(0.0, -1.0)
    # conventions §6: P1-P4 15 deg ahead (clockwise: at -15 deg), P5-P8 45 deg
    assert np.hypot(*at0.T) == pytest.approx([0.07, 0.12, 0.18, 0.24] * 2)
    assert np.degrees(np.arctan2(at0[:, 1], at0[:, 0])) == pytest.approx([-15] * 4 + [-45] * 4)
    a = -2.0
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    assert POINTS.positions(a, -1.0) == pytest.approx(at0 @ rot.T)
    anticlockwise = POINTS.positions(0.0, 1.0)
    assert np.degrees(np.arctan2(anticlockwise[:, 1], anticlockwise[:, 0])) == \
        pytest.approx([15] * 4 + [45] * 4)


def test_a_particle_under_a_point_is_read_there_and_bare_floor_skipped():
    camera = Camera(1.0, (640, 512))
    t = 2.5                                    # the arm has turned -120 deg
    arm = RIG.angular_velocity * t
    xy = POINTS.positions(arm, -1.0)
    r = 0.01
    # particles resting under P5 and P2 (their tops at the points' marking height)
    x, y = [xy[4, 0], xy[1, 0]], [xy[4, 1], xy[1, 1]]
    T = [330.0, 312.5]
    frame = evaluate(camera, SCENE, Radiometer(0.95, 298.15), POINTS, t, x, y, [r, r],
                     [r, r], T)
    assert frame.points[4] == pytest.approx(330.0, abs=1e-6)
    assert frame.points[1] == pytest.approx(312.5, abs=1e-6)
    assert np.isnan(np.delete(frame.points, [1, 4])).all()
    assert frame.surface_mean == pytest.approx(321.25)
    assert frame.visible_fraction == 1.0
    assert frame.thermogram.arm_angle == pytest.approx(arm)


def test_a_hidden_particle_counts_in_the_surface_mean_only():
    camera = Camera(1.0, (320, 256))
    # a cold particle right below a hot one, on the camera's line of sight
    x, y, z = [0.1, 0.1 * (1 - 0.03) / (1 - 0.01)], [0.0, 0.0], [0.01, 0.03]
    frame = evaluate(camera, SCENE, Radiometer(), POINTS, 0.0, x, y, z, [0.01, 0.0101],
                     [300.0, 330.0])
    assert frame.visible_fraction == 0.5
    assert frame.visible_surface_mean == pytest.approx(330.0)
    assert frame.surface_mean == pytest.approx(315.0)
    assert frame.particle_pixels_mean == pytest.approx(330.0, abs=1e-6)


def test_arm_offset_and_heating_deviation():
    assert arm_offset_deg(math.radians(-360 * 3 - 2), 0.0) == pytest.approx(2.0)
    assert arm_offset_deg(math.radians(179), -179) == pytest.approx(2.0)
    t = np.array([0.0, 5.0, 10.0, 100.0])
    dev, at, end = heating_deviation(t, np.array([298, 310, 318, 328.1]),
                                     np.array([298, 314, 319, 328.6]))
    assert (dev, at, end) == pytest.approx((-4.0, 5.0, -0.5))


def test_a_mixtures_camera_reads_each_type_over_its_own_pixels():
    """Per type, the mean reading over the particle pixels showing a particle
    of that type; a type no pixel shows is NaN."""
    from types import SimpleNamespace

    from postprocess.camera import PARTICLE
    from postprocess.thermogram import type_pixel_means
    kind = np.array([[PARTICLE, PARTICLE, 0], [PARTICLE, 0, PARTICLE]])
    particle = np.array([[0, 1, -1], [1, -1, 2]])
    reading = np.array([[300.0, 310.0, 999.0], [320.0, 999.0, 330.0]])
    frame = SimpleNamespace(thermogram=SimpleNamespace(kind=kind, particle=particle),
                            reading=reading)
    types = np.array([1, 5, 5])                     # particle 0: type 1, particles 1, 2: type 5
    means = type_pixel_means(frame, types, [1, 5, 6])
    assert means[:2] == [300.0, pytest.approx((310.0 + 320.0 + 330.0) / 3)]
    assert np.isnan(means[2])
