"""What an infrared camera reads from a surface of known temperature.

A grey, opaque surface of emissivity ε_s at T_s sends the camera the band
radiance ε_s L(T_s) + (1 − ε_s) L(T_refl): its own emission and the
surroundings at T_refl reflected (no atmosphere over 1 m).  The camera, set
to an emissivity ε and the same reflected temperature, inverts that as if
every surface had ε:

    T_read = L⁻¹([S − (1 − ε) L(T_refl)] / ε),

so T_read = T_s wherever ε_s = ε, and a surface of lower true emissivity
(bare metal) reads colder than it is when hotter than its surroundings.
L is Planck's spectral radiance integrated over the camera's band.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from postprocess.errors import HearthError

PLANCK = 6.62607015e-34         # J s
LIGHT_SPEED = 299792458.0       # m/s
BOLTZMANN = 1.380649e-23        # J/K

#: The camera's spectral band [m]: InfraTec ImageIR 8300 series (InSb
#: detector), 2.0-5.7 µm (assumed; the paper names the camera, not its band).
CAMERA_BAND = (2.0e-6, 5.7e-6)
#: Emissivity of POM (section 4.1, conventions §6): the particles' and the
#: camera's setting.
POM_EMISSIVITY = 0.95
#: Reflected background temperature of the reading (conventions §6) [K].
REFLECTED_TEMPERATURE = 298.15
#: Temperatures the inversion covers [K].
TABLE_RANGE = (200.0, 600.0)


class RadiometryError(HearthError, ValueError):
    """An emissivity or temperature the reading cannot use."""


def band_radiance(T: np.ndarray, band: tuple[float, float] = CAMERA_BAND,
                  samples: int = 400) -> np.ndarray:
    """Planck's spectral radiance integrated over ``band`` [W/(m² sr)] at T [K]
    (Simpson's rule on ``samples`` intervals, even)."""
    T = np.asarray(T, dtype=float)
    lam = np.linspace(band[0], band[1], samples + 1)
    c1, c2 = 2 * PLANCK * LIGHT_SPEED ** 2, PLANCK * LIGHT_SPEED / BOLTZMANN
    spectral = c1 / lam ** 5 / np.expm1(c2 / (lam * T[..., None]))
    w = np.ones(samples + 1)
    w[1:-1:2], w[2:-1:2] = 4, 2
    return spectral @ w * (lam[1] - lam[0]) / 3


def check_emissivity(name: str, value: float) -> float:
    if not 0.0 < value <= 1.0:
        raise RadiometryError(f"{name} must be in (0, 1], got {value}")
    return value


@dataclass(frozen=True)
class Radiometer:
    """A camera's reading: its emissivity setting and reflected temperature."""
    emissivity: float = POM_EMISSIVITY
    reflected_temperature: float = REFLECTED_TEMPERATURE   # K
    band: tuple[float, float] = CAMERA_BAND

    def __post_init__(self):
        check_emissivity("emissivity", self.emissivity)
        if not TABLE_RANGE[0] <= self.reflected_temperature <= TABLE_RANGE[1]:
            raise RadiometryError(f"reflected temperature must be within {TABLE_RANGE} K, "
                                  f"got {self.reflected_temperature}")
        grid = np.linspace(*TABLE_RANGE, 4001)
        object.__setattr__(self, "_grid", grid)
        object.__setattr__(self, "_table", band_radiance(grid, self.band))

    def radiance(self, T: np.ndarray) -> np.ndarray:
        """Band radiance at T [K] from the table (linear in between)."""
        T = np.asarray(T, dtype=float)
        if np.any((T < TABLE_RANGE[0]) | (T > TABLE_RANGE[1])):
            raise RadiometryError(f"temperatures must be within {TABLE_RANGE} K, got "
                                  f"{np.nanmin(T):.2f}..{np.nanmax(T):.2f}")
        return np.interp(T, self._grid, self._table)

    def signal(self, T: np.ndarray, surface_emissivity: np.ndarray | float) -> np.ndarray:
        """Band radiance reaching the camera from surfaces at T [K]."""
        eps = np.asarray(surface_emissivity, dtype=float)
        return eps * self.radiance(T) + (1 - eps) * self.radiance(self.reflected_temperature)

    def reading(self, signal: np.ndarray) -> np.ndarray:
        """Temperature the camera shows for a signal [K]."""
        L = (np.asarray(signal) - (1 - self.emissivity) *
             self.radiance(self.reflected_temperature)) / self.emissivity
        return np.interp(L, self._table, self._grid)

    def read(self, T: np.ndarray, surface_emissivity: np.ndarray | float) -> np.ndarray:
        """The reading of surfaces at T [K] with their true emissivity."""
        return self.reading(self.signal(T, surface_emissivity))
