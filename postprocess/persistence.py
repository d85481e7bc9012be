"""How long a particle keeps its exposure: the autocorrelation of "touches
the floor" over the dumps of a run (the replay validation's persistence
measure, cases/validation/VALIDATION.md)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from postprocess.dumps import read_dump
from postprocess.runfiles import dump_files, file_step

#: A sphere touches the floor when its centre is below this many radii.
FLOOR_CONTACT_RADII = 1.2


def heights(run: str | Path, after_step: int = -1) -> np.ndarray:
    """Particle centre heights z [m], (dumps, particles) by particle id, of the
    dumps after ``after_step``."""
    rows = []
    for f in dump_files(Path(run)):
        if file_step(f) > after_step:
            rows.append(read_dump(f)[0].sorted_by_id()["z"])
    return np.array(rows)


def off_floor(z: np.ndarray, radius: np.ndarray | float) -> np.ndarray:
    """Whether each particle is off the floor (in a heap): its centre at or
    above FLOOR_CONTACT_RADII radii.  The project's one such test."""
    return np.asarray(z, dtype=float) >= FLOOR_CONTACT_RADII * np.asarray(radius, dtype=float)


def off_floor_percent(z: np.ndarray, radius: np.ndarray | float) -> float:
    """Share of particles not touching the floor [%]: the bed's upper layers
    (heaps), which hide no floor of their own in a straight top view."""
    z = np.asarray(z, dtype=float)
    if z.size == 0:
        raise ValueError("off_floor_percent: no particles")
    return 100.0 * float(np.mean(off_floor(z, radius)))


def floor_contact_autocorrelation(z: np.ndarray, radius: float, max_lag: int) -> np.ndarray:
    """Autocorrelation of the floor-contact indicator at lags 0..max_lag dumps.

    Parameters
    ----------
    z : (n_dumps, n_particles) centre heights [m], equally spaced in time.
    radius : particle radius [m].
    max_lag : largest lag [dumps], < n_dumps.

    Returns
    -------
    C[k] = <a(t) a(t+k)> / <a(t)^2>, a the indicator minus each dump's
    bed-wide mean, averaged over particles and time origins; C[0] = 1.
    """
    z = np.asarray(z, dtype=float)
    if z.ndim != 2 or not 0 <= max_lag < z.shape[0]:
        raise ValueError(f"z must be (n_dumps, n_particles) with more than max_lag = {max_lag} "
                         f"dumps, got shape {z.shape}")
    a = (z < FLOOR_CONTACT_RADII * radius).astype(float)
    a -= a.mean(axis=1, keepdims=True)
    var = float(np.mean(a * a))
    if var == 0.0:
        raise ValueError("no particle changes its floor contact: the autocorrelation is undefined")
    n = z.shape[0]
    return np.array([np.mean(a[:n - k] * a[k:]) / var for k in range(max_lag + 1)])


def revolution_exposures(off: np.ndarray, dumps_per_revolution: int) -> np.ndarray:
    """(revolutions, particles) exposure: the share of each revolution's dumps
    in which a particle touches the floor, from (dumps, particles) off-floor
    booleans (:func:`off_floor`) of whole revolutions, oldest first."""
    off = np.asarray(off, dtype=bool)
    if off.ndim != 2 or dumps_per_revolution < 1 or off.shape[0] % dumps_per_revolution:
        raise ValueError(f"off must be (dumps, particles) of whole revolutions of "
                         f"{dumps_per_revolution} dumps, got shape {off.shape}")
    on = (~off).astype(float)
    return on.reshape(-1, dumps_per_revolution, off.shape[1]).mean(axis=1)


def exposure_memory(exposures: np.ndarray) -> np.ndarray:
    """How long the bed remembers which particles sit on the floor.

    Parameters
    ----------
    exposures : (revolutions, particles), :func:`revolution_exposures`.

    Returns
    -------
    rho[j - 1] for lags j = 1 .. revolutions - 1: the correlation over the
    particles of their exposures in revolutions n and n + j, averaged over n
    (1: the same particles on the floor, 0: a new draw; two unrelated beds of
    N particles stay below about 2/sqrt(N)).  NaN where no particle's
    exposure varies.
    """
    e = np.asarray(exposures, dtype=float)
    if e.ndim != 2 or e.shape[0] < 2:
        raise ValueError(f"exposures must be (revolutions >= 2, particles), got shape {e.shape}")

    def rho(a, b):
        if a.std() == 0 or b.std() == 0:
            return np.nan
        return float(np.corrcoef(a, b)[0, 1])
    n = e.shape[0]
    return np.array([np.mean([rho(e[k], e[k + j]) for k in range(n - j)]) for j in range(1, n)])
