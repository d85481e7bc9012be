"""Floor-contact autocorrelation against hand-computed series."""
import numpy as np
import pytest

from postprocess.persistence import floor_contact_autocorrelation, off_floor_percent

R = 0.01
ON, OFF = 0.5 * R, 3 * R


def test_periodic_and_frozen_and_alternating_beds():
    # two particles swapping floor contact every dump: a = +-1/2, C = 1, -1, 1, ...
    z = np.array([[ON, OFF], [OFF, ON]] * 4)
    assert np.allclose(floor_contact_autocorrelation(z, R, 3), [1, -1, 1, -1])
    # one particle on, one off, for ever: C = 1 at every lag
    z = np.array([[ON, OFF]] * 6)
    assert np.allclose(floor_contact_autocorrelation(z, R, 4), 1.0)
    # period 3 for particle 0 against a fixed particle 1: by hand
    z = np.array([[ON, ON], [OFF, ON], [OFF, ON]] * 3)
    a = np.array([[0, 0], [-0.5, 0.5], [-0.5, 0.5]] * 3)
    var = np.mean(a * a)
    want = [np.mean(a[:9 - k] * a[k:]) / var for k in range(4)]
    got = floor_contact_autocorrelation(z, R, 3)
    assert np.allclose(got, want) and got[3] == pytest.approx(1.0)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="more than max_lag = 5"):
        floor_contact_autocorrelation(np.zeros((3, 2)), R, 5)
    with pytest.raises(ValueError, match="undefined"):
        floor_contact_autocorrelation(np.full((4, 3), ON), R, 2)


def test_off_floor_percent_counts_the_upper_layers():
    r = 0.01
    # on the floor (z = r, slightly pressed), in a hollow of three (2.63 r), on a blade edge
    z = np.array([r, 0.99995 * r, 2.633 * r, 1.9 * r, r])
    assert off_floor_percent(z, r) == pytest.approx(40.0)
    assert off_floor_percent(z, np.full(5, r)) == pytest.approx(40.0)
    with pytest.raises(ValueError, match="no particles"):
        off_floor_percent(np.array([]), r)


def test_off_floor_is_one_test_for_summary_and_rfsa():
    """A centre at or above 1.2 radii is off the floor, for the summary's count
    and the RFSA's heap share alike."""
    from postprocess.persistence import FLOOR_CONTACT_RADII, off_floor, off_floor_percent
    r = 0.01
    z = np.array([r, 1.19 * r, FLOOR_CONTACT_RADII * r, 2 * r])
    assert off_floor(z, r).tolist() == [False, False, True, True]
    assert off_floor_percent(z, r) == 50.0


def test_exposure_memory_of_a_fixed_a_redrawn_and_a_swapping_bed():
    """Revolution exposures from dumps, and their correlation at lags of whole
    revolutions: a bed whose particles keep their places remembers them (1),
    one redrawn every revolution does not (about 0, within 2/sqrt(N)), one
    whose halves swap every revolution anticorrelates at odd lags."""
    from postprocess.persistence import exposure_memory, revolution_exposures
    rng = np.random.default_rng(3)
    n, dumps = 4000, 4
    # every particle touches the floor in a fixed share of its dumps
    share = rng.integers(0, dumps + 1, n)
    fixed = np.array([[d >= s for s in share] for d in range(dumps)] * 5)    # 5 revolutions
    e = revolution_exposures(fixed, dumps)
    assert e.shape == (5, n)
    assert np.allclose(e, share / dumps)       # off from dump share on: share dumps on the floor
    assert np.allclose(exposure_memory(e), 1.0)
    redrawn = rng.random((5 * dumps, n)) < 0.3
    assert np.all(np.abs(exposure_memory(revolution_exposures(redrawn, dumps))) < 2 / np.sqrt(n))
    half = np.arange(n) < n // 2
    swapping = np.array([half if (d // dumps) % 2 else ~half for d in range(4 * dumps)])
    assert exposure_memory(revolution_exposures(swapping, dumps)) == pytest.approx([-1, 1, -1])
    with pytest.raises(ValueError, match="whole revolutions of 4 dumps"):
        revolution_exposures(fixed[:-1], dumps)
    with pytest.raises(ValueError, match="revolutions >= 2"):
        exposure_memory(e[:1])
