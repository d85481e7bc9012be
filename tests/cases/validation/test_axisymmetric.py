"""The independent axisymmetric conduction reference."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from cases.validation.axisymmetric import Sphere, cap_heating

POM_SPHERE = Sphere(0.01, 0.292, 1420.0, 1460.0, 298.15)     # Table 1, 20 mm


def series_solution(sphere, h, T_f, t, terms=60):
    """Sphere at T_0 in surroundings at T_f with a surface conductance h
    [W/(m^2 K)]: the classical eigenfunction series (zeta cot zeta = 1 - Bi).
    Returns (volume mean, surface) temperatures [K]."""
    R, lam = sphere.radius, sphere.conductivity
    Bi, Fo = h * R / lam, sphere.diffusivity * t / R ** 2
    mean = surface = 0.0
    for n in range(1, terms + 1):
        z = brentq(lambda x: 1 - x / math.tan(x) - Bi, (n - 1) * math.pi + 1e-9, n * math.pi - 1e-9)
        C = 4 * (math.sin(z) - z * math.cos(z)) / (2 * z - math.sin(2 * z))
        decay = math.exp(-z * z * Fo)
        surface += C * decay * math.sin(z) / z
        mean += C * decay * 3 * (math.sin(z) - z * math.cos(z)) / z ** 3
    theta0 = sphere.T_initial - T_f
    return T_f + theta0 * mean, T_f + theta0 * surface


def test_whole_surface_is_the_series_solution():
    H = 0.02                                     # W/K over the whole surface
    res = cap_heating(POM_SPHERE, H, 343.15, math.pi, 600.0, 0.25, n_r=60, n_theta=6, every=240)
    h = H / (4 * math.pi * POM_SPHERE.radius ** 2)
    for t, vol, surf, top, bottom in zip(res.t_s[1:], res.volume_mean_K[1:], res.surface_mean_K[1:],
                                         res.top_pole_K[1:], res.contact_pole_K[1:]):
        mean_exact, surface_exact = series_solution(POM_SPHERE, h, 343.15, t)
        assert vol == pytest.approx(mean_exact, abs=0.01)
        assert surf == pytest.approx(surface_exact, abs=0.02)
        assert top == pytest.approx(bottom, abs=1e-9)            # no preferred direction
    assert res.volume_mean_K[-1] - 298.15 > 5                    # it did heat


def test_energy_balance_and_the_floor_bounds_the_contact():
    res = cap_heating(POM_SPHERE, 0.02, 343.15, math.radians(20), 600.0, 0.5, 30, 60,
                      g_loss=0.0044, every=100)
    assert res.stored_J == pytest.approx(res.heat_in_J, rel=1e-9, abs=1e-9)
    assert np.all(res.contact_pole_K < 343.15)
    assert np.all(np.diff(res.top_pole_K) >= -1e-9)
    assert res.contact_pole_K[-1] > res.surface_mean_K[-1] > res.top_pole_K[-1]


def test_grid_convergence():
    def run(n_r, n_theta, dt):
        r = cap_heating(POM_SPHERE, 0.02, 343.15, math.radians(20), 300.0, dt, n_r, n_theta,
                        every=10 ** 6)
        return np.array([r.contact_pole_K[-1], r.top_pole_K[-1], r.surface_mean_K[-1]])
    fine = run(64, 144, 0.25)
    errors = [np.abs(run(n, 9 * n // 4, 0.25 * 64 / n) - fine).max() for n in (16, 32)]
    assert errors[1] < 0.5 * errors[0]           # at least first order
    assert errors[1] < 0.1                       # K
