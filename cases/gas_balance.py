"""The gas between the floors of a multiple hearth furnace (issue #32): a
1-D counter-current energy balance for the reference temperature of each
floor's loss term.

Assumptions, stated once:

- gas of mass flow ṁ [kg/s] and constant heat capacity c_p [J/(kg K)]
  enters below the bottom floor at T_in and rises through every floor, the
  bottom one first (floors numbered from the top, 0 .. N-1, as the solids
  meet them); no gas enters or leaves between the floors;
- above each floor the gas is well mixed at T_g,k, which is the reference
  temperature of that floor's loss term, Q_k = αA_k (T̄_s,k - T_g,k) [W]
  from the solids to the gas (negative where the gas is hotter): the
  paper's heat-loss term standing in for convection, read per floor;
- nothing else heats the gas (no combustion, no wall losses, no
  radiation between floors): ṁ c_p (T_g,k - T_g,k+1) = Q_k, T_g,N = T_in.

The solids' mean temperature of a floor depends on the gas temperatures
(its own, through the loss; the floors above it, through the stream of
solids): ``solids(T_gas) -> T̄_s`` is a floor simulation in the furnace and
any callable here.  The floors are iterated to a fixed point: the gas
swept bottom-up at the solids' last temperatures (each floor implicit in
its own gas temperature), under-relaxed, until no gas temperature moves by
more than the tolerance.  Not CFD: one temperature per floor.

Computing only: ``sweep`` and ``solve``; the furnace module runs the floors.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from postprocess.errors import HearthError


class GasBalanceError(HearthError, ValueError):
    """A gas balance that cannot be set up or does not converge (names the
    quantity, its accepted range with units and the value given)."""


@dataclass(frozen=True)
class Gas:
    """The gas stream: mass flow [kg/s], heat capacity [J/(kg K)], inlet
    temperature below the bottom floor [K]."""
    mass_flow_kg_s: float
    heat_capacity_J_kgK: float
    inlet_temperature_K: float

    def __post_init__(self) -> None:
        for name, value, low in (("mass_flow_kg_s", self.mass_flow_kg_s, 0.0),
                                 ("heat_capacity_J_kgK", self.heat_capacity_J_kgK, 0.0),
                                 ("inlet_temperature_K", self.inlet_temperature_K, 0.0)):
            if not (np.isfinite(value) and value > low):
                raise GasBalanceError(f"gas {name} must be > {low:g}, got {value!r}")

    @property
    def capacity_rate_W_K(self) -> float:
        """ṁ c_p [W/K]."""
        return self.mass_flow_kg_s * self.heat_capacity_J_kgK


@dataclass
class GasBalance:
    """A converged balance: per floor (top first) the gas temperature above
    it [K], the solids' mean temperature [K] and the duty Q_k [W] (solids to
    gas); the iterations taken and the last largest change [K]."""
    gas_temperature_K: np.ndarray
    solids_temperature_K: np.ndarray
    duty_W: np.ndarray
    iterations: int
    last_change_K: float

    @property
    def outlet_temperature_K(self) -> float:
        """The gas leaving above the top floor [K]."""
        return float(self.gas_temperature_K[0])


def _loss_conductances(alpha_A_W_K) -> np.ndarray:
    a = np.asarray(alpha_A_W_K, dtype=float)
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise GasBalanceError(f"alpha*A per floor must be >= 0 W/K, one per floor, got {alpha_A_W_K!r}")
    return a


def sweep(solids_temperature_K, alpha_A_W_K, gas: Gas) -> np.ndarray:
    """The gas temperatures [K] above each floor (top first) for given
    solids' mean temperatures: bottom-up, each floor implicit in its own gas,
    T_g,k = (ṁc T_g,k+1 + αA_k T̄_s,k) / (ṁc + αA_k)."""
    a = _loss_conductances(alpha_A_W_K)
    Ts = np.asarray(solids_temperature_K, dtype=float)
    if Ts.shape != a.shape:
        raise GasBalanceError(f"solids' temperatures: one per floor ({a.size}), got {Ts.shape}")
    W = gas.capacity_rate_W_K
    Tg = np.empty_like(a)
    below = gas.inlet_temperature_K
    for k in range(a.size - 1, -1, -1):
        Tg[k] = (W * below + a[k] * Ts[k]) / (W + a[k])
        below = Tg[k]
    return Tg


def solve(solids: Callable[[np.ndarray], np.ndarray], alpha_A_W_K, gas: Gas,
          start_K: np.ndarray | float | None = None, tolerance_K: float = 1e-3,
          relaxation: float = 1.0, max_iterations: int = 50,
          progress: Callable[[int, float], None] | None = None) -> GasBalance:
    """The fixed point of the floors and the gas.

    Parameters
    ----------
    solids
        The solids' mean temperature per floor [K] (top first) for the gas
        temperatures above each floor [K] (a floor simulation each, in the furnace).
    alpha_A_W_K
        Each floor's loss conductance αA [W/K].
    gas
        The gas stream.
    start_K
        The first gas temperatures (default: the inlet's everywhere).
    tolerance_K
        Converged when no floor's gas temperature moves by more [K].
    relaxation
        In (0, 1]: the new gas temperatures are this share of the sweep's.
    max_iterations
        Sweeps before giving up (GasBalanceError names the last change).
    progress
        Called with (iteration, largest change [K]) after each sweep.
    """
    a = _loss_conductances(alpha_A_W_K)
    if not (tolerance_K > 0):
        raise GasBalanceError(f"tolerance must be > 0 K, got {tolerance_K!r}")
    if not (0 < relaxation <= 1):
        raise GasBalanceError(f"relaxation must be in (0, 1], got {relaxation!r}")
    if not (isinstance(max_iterations, int) and max_iterations >= 1):
        raise GasBalanceError(f"max_iterations must be an integer >= 1, got {max_iterations!r}")
    Tg = np.full(a.size, gas.inlet_temperature_K) if start_K is None else \
        np.broadcast_to(np.asarray(start_K, dtype=float), a.shape).copy()
    change = float("inf")
    for it in range(1, max_iterations + 1):
        Ts = np.asarray(solids(Tg.copy()), dtype=float)
        new = sweep(Ts, a, gas)
        step = relaxation * (new - Tg)
        change = float(np.max(np.abs(step)))
        Tg = Tg + step
        if progress is not None:
            progress(it, change)
        if change <= tolerance_K:
            Ts = np.asarray(solids(Tg.copy()), dtype=float)
            return GasBalance(Tg, Ts, a * (Ts - Tg), it, change)
    raise GasBalanceError(f"the gas balance did not converge in {max_iterations} sweeps: the last "
                          f"moved a gas temperature by {change:.3g} K (tolerance {tolerance_K:g} K); "
                          "lower the relaxation or raise max_iterations")
