"""cases/validation/fed_replay.py: the criterion's calibration against an
independent computation (quadrature over the range's distribution)."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate, stats

from cases.validation.fed_replay import FedReplayError, independent_pass_rate


def pass_rate_by_quadrature(n: int) -> float:
    """P(|x - mean(c)| <= range(c)) for x and the n values c iid N(0, 1):
    x - mean(c) ~ N(0, 1 + 1/n) is independent of the range R of c (the
    sample mean of normal values is independent of their deviations), and R
    has the density n (n - 1) int phi(u) phi(u + r) (Phi(u + r) - Phi(u))^(n-2) du."""
    sd = np.sqrt(1.0 + 1.0 / n)

    def range_density(r: float) -> float:
        def inner(u: float) -> float:
            return stats.norm.pdf(u) * stats.norm.pdf(u + r) * \
                (stats.norm.cdf(u + r) - stats.norm.cdf(u)) ** (n - 2)
        return n * (n - 1) * integrate.quad(inner, -np.inf, np.inf, epsabs=1e-12)[0]

    def integrand(r: float) -> float:
        return range_density(r) * (2.0 * stats.norm.cdf(r / sd) - 1.0)

    return integrate.quad(integrand, 0.0, np.inf, epsabs=1e-10)[0]


@pytest.mark.parametrize("n", [2, 3, 5])
def test_the_calibration_is_the_quadrature(n):
    p = independent_pass_rate(n, samples=400_000)
    exact = pass_rate_by_quadrature(n)
    # Monte Carlo: standard error sqrt(p (1 - p) / 400000) <= 8e-4
    assert abs(p - exact) < 4e-3, (p, exact)
    assert 0.5 < exact < 0.95


def test_two_coupled_realisations_in_closed_form():
    """n = 2: |x - (a + b)/2| <= |a - b| is |Z1| sqrt(3/2) <= |Z2| sqrt(2), a
    ratio of normals (Cauchy): P = (2 / pi) arctan(sqrt(4/3))."""
    assert pass_rate_by_quadrature(2) == pytest.approx(2 / np.pi * np.arctan(np.sqrt(4 / 3)),
                                                       abs=1e-8)


def test_three_coupled_realisations_reject_a_fourth_one_in_four():
    """What the session-22 tables rest on: with 3 coupled realisations one
    more independent one fails a quantity about a quarter of the time."""
    assert pass_rate_by_quadrature(3) == pytest.approx(0.7595, abs=1e-3)


def test_fewer_than_two_coupled_is_refused():
    with pytest.raises(FedReplayError, match="at least two coupled realisations, got 1"):
        independent_pass_rate(1)
