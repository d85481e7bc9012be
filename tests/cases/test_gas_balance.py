"""The 1-D counter-current gas balance of cases/gas_balance.py against
hand-computed balances and a direct linear solve."""
from __future__ import annotations

import numpy as np
import pytest

from cases.gas_balance import Gas, GasBalanceError, solve, sweep

GAS = Gas(mass_flow_kg_s=0.02, heat_capacity_J_kgK=1100.0, inlet_temperature_K=293.15)
W = 0.02 * 1100.0                       # ṁ c_p [W/K]


def test_one_floor_by_hand():
    # 22 W/K of gas and 2.66 W/K of loss over solids at 330 K:
    # T_g = (22 * 293.15 + 2.66 * 330) / 24.66
    Tg = sweep([330.0], [2.66], GAS)
    assert Tg[0] == pytest.approx((W * 293.15 + 2.66 * 330.0) / (W + 2.66), rel=1e-15)
    assert W * (Tg[0] - 293.15) == pytest.approx(2.66 * (330.0 - Tg[0]), rel=1e-12)


def test_the_sweep_runs_bottom_up_and_conserves_energy():
    Ts, aA = np.array([310.0, 330.0, 350.0, 360.0]), np.array([2.0, 3.0, 4.0, 5.0])
    Tg = sweep(Ts, aA, GAS)
    # the bottom floor sees the inlet gas, the top floor the gas of every floor below
    assert Tg[3] == pytest.approx((W * 293.15 + 5.0 * 360.0) / (W + 5.0))
    assert Tg[2] == pytest.approx((W * Tg[3] + 4.0 * 350.0) / (W + 4.0))
    duty = aA * (Ts - Tg)
    assert W * (Tg[0] - 293.15) == pytest.approx(duty.sum(), rel=1e-12)
    # the gas warms as it rises, until the top floor, colder than the gas
    # reaching it, takes heat back (a negative duty)
    assert Tg[3] < Tg[2] < Tg[1] and Tg[0] < Tg[1] and duty[0] < 0 < duty[1:].min()


def test_affine_floors_without_coupling_have_a_closed_fixed_point():
    """T̄_s,k = a_k + b_k T_g,k (the thermal model is linear): per floor
    T_g,k = (ṁc T_g,k+1 + αA_k a_k) / (ṁc + αA_k (1 - b_k))."""
    a_k, b_k, aA = np.array([250.0, 200.0, 150.0]), np.array([0.2, 0.4, 0.5]), np.array([3.0, 4.0, 6.0])
    result = solve(lambda Tg: a_k + b_k * Tg, aA, GAS, tolerance_K=1e-10)
    expected = np.empty(3)
    below = 293.15
    for k in (2, 1, 0):
        expected[k] = (W * below + aA[k] * a_k[k]) / (W + aA[k] * (1 - b_k[k]))
        below = expected[k]
    assert result.gas_temperature_K == pytest.approx(expected, abs=1e-8)
    assert result.solids_temperature_K == pytest.approx(a_k + b_k * expected, abs=1e-8)
    assert W * (result.outlet_temperature_K - 293.15) == pytest.approx(result.duty_W.sum(), rel=1e-9)
    assert 1 < result.iterations < 50 and result.last_change_K <= 1e-10


def test_counter_current_coupling_against_a_linear_solve():
    """Each floor's solids depend on the gas above the floors they passed
    (the solids' stream, top down): T̄_s = c + B T_g with B lower triangular.
    The fixed point is the solution of the linear system of the balance."""
    n = 4
    rng = np.random.default_rng(3)
    B = np.tril(rng.uniform(0.02, 0.1, (n, n)))
    c = rng.uniform(250.0, 300.0, n)
    aA = rng.uniform(2.0, 6.0, n)
    seen = []
    result = solve(lambda Tg: c + B @ Tg, aA, GAS, tolerance_K=1e-11, relaxation=0.8,
                   progress=lambda it, change: seen.append((it, change)))
    # the balance: W (T_g,k - T_g,k+1) = aA_k (c_k + (B T_g)_k - T_g,k), T_g,n = T_in
    M, rhs = np.zeros((n, n)), np.zeros(n)
    for k in range(n):
        M[k, k] += W + aA[k]
        M[k] -= aA[k] * B[k]
        rhs[k] = aA[k] * c[k]
        if k + 1 < n:
            M[k, k + 1] -= W
        else:
            rhs[k] += W * 293.15
    assert result.gas_temperature_K == pytest.approx(np.linalg.solve(M, rhs), abs=1e-8)
    assert [it for it, _ in seen] == list(range(1, result.iterations + 1))
    assert seen[-1][1] <= 1e-11 < seen[0][1]


def test_bad_input_and_no_convergence_are_named():
    with pytest.raises(GasBalanceError, match="gas mass_flow_kg_s must be > 0, got -1"):
        Gas(-1.0, 1100.0, 293.15)
    with pytest.raises(GasBalanceError, match="alpha\\*A per floor must be >= 0 W/K"):
        sweep([300.0], [-2.0], GAS)
    with pytest.raises(GasBalanceError, match="one per floor \\(2\\)"):
        sweep([300.0], [2.0, 3.0], GAS)
    with pytest.raises(GasBalanceError, match="relaxation must be in \\(0, 1\\], got 1.5"):
        solve(lambda Tg: Tg, [2.0], GAS, relaxation=1.5)
    # solids that follow the gas by more than it can carry: a sweep overshoots
    # every time (undamped), and two sweeps are not enough
    with pytest.raises(GasBalanceError, match="did not converge in 2 sweeps"):
        solve(lambda Tg: 400.0 - 5.0 * (Tg - 293.15), [50.0], GAS, max_iterations=2)
