"""The camera's radiometric reading."""
from __future__ import annotations

import math

import numpy as np
import pytest

from postprocess.radiometry import BOLTZMANN, LIGHT_SPEED, PLANCK, Radiometer, RadiometryError, band_radiance

STEFAN_BOLTZMANN = 5.670374419e-8   # W/(m^2 K^4), CODATA


def test_band_radiance_over_all_wavelengths_is_stefan_boltzmann():
    # nearly all of the emission at 330 K lies between 1 and 400 µm
    L = band_radiance(np.array([330.0]), (1e-6, 400e-6), samples=40000)[0]
    assert L == pytest.approx(STEFAN_BOLTZMANN * 330.0 ** 4 / math.pi, rel=2e-3)


def test_band_radiance_of_a_narrow_band_is_planck_times_width():
    lam, T, width = 4e-6, 310.0, 1e-9
    planck = 2 * PLANCK * LIGHT_SPEED ** 2 / lam ** 5 / math.expm1(
        PLANCK * LIGHT_SPEED / (lam * BOLTZMANN * T))
    L = band_radiance(np.array([T]), (lam - width / 2, lam + width / 2), samples=2)[0]
    assert L == pytest.approx(planck * width, rel=1e-6)


def test_reading_inverts_to_the_true_temperature():
    cam = Radiometer(0.95, 298.15)
    T = np.array([298.15, 305.3, 321.77, 343.15])
    assert cam.read(T, 0.95) == pytest.approx(T, abs=1e-6)
    # a black camera setting on a black surface: the same
    assert Radiometer(1.0, 290.0).read(T, 1.0) == pytest.approx(T, abs=1e-6)


def test_a_duller_surface_reads_colder_when_hotter_than_its_surroundings():
    cam = Radiometer(0.95, 298.15)
    hot, ambient = np.array([343.15]), np.array([298.15])
    assert cam.read(hot, 0.1)[0] < 343.15 - 20
    assert cam.read(ambient, 0.1)[0] == pytest.approx(298.15, abs=1e-6)
    # reading = L^-1(eps_s/eps L(T) + (1 - eps_s/eps) L(T_refl)): a hand value
    L = band_radiance(np.array([343.15, 298.15]))
    target = 0.1 / 0.95 * L[0] + (1 - 0.1 / 0.95) * L[1]
    assert band_radiance(cam.read(hot, 0.1))[0] == pytest.approx(target, rel=1e-4)


def test_bad_inputs_are_named():
    with pytest.raises(RadiometryError, match=r"emissivity must be in \(0, 1\], got 1.5"):
        Radiometer(1.5)
    with pytest.raises(RadiometryError, match="reflected temperature"):
        Radiometer(0.95, 50.0)
    with pytest.raises(RadiometryError, match="temperatures must be within"):
        Radiometer().read(np.array([1000.0]), 0.95)
